// SPDX-License-Identifier: BSD-3-Clause
// How wavelet coefficients travel through a VTK pipeline between
// vtkTemporalWaveletFilter (forward), vtkTemporalWaveletQuantizer and
// vtkTemporalWaveletFilter (inverse). Private to the TWC modules, not wrapped.
//
// The forward transform of T frames gives T coefficient frames. Each one
// stands for exactly one input frame: the approximation frame m of level N
// for frame m 2^N, the detail frame m of level j for frame (2m+1) 2^(j-1)
// (the "in place" order of the lifting scheme). So the coefficients are
// output at the input's own time values, coefficient frame of frame k at
// time t_k, on a copy of frame k (its points, cells and arrays), with:
//   point data  "Coefficients" (3 components, the precision of the points)
//               "CoefficientMagnitude"
//   field data  "TWCBand", "TWCLevel", "TWCKind", "TWCBandFrame" (where the
//               frame lies in the subband layout), "TWCWavelet", "TWCLevels"
//               (what the inverse needs), "TWCGain" (the band's synthesis gain)
// The pipeline keeps the time values, so nothing else has to be carried.
#ifndef vtkTWCCoefficients_h
#define vtkTWCCoefficients_h

#include "TWCFiltersModule.h" // for export macro

#include "vtkSmartPointer.h"

#include <cstddef>
#include <string>
#include <vector>

class vtkDataArray;
class vtkDataObject;
class vtkPointSet;

namespace twc
{
struct EncoderOptions;
struct Sequence;

namespace vtk
{

constexpr const char* CoefficientsName = "Coefficients";
constexpr const char* CoefficientMagnitudeName = "CoefficientMagnitude";
constexpr const char* BandName = "TWCBand";
constexpr const char* LevelName = "TWCLevel";
constexpr const char* KindName = "TWCKind";
constexpr const char* BandFrameName = "TWCBandFrame";
constexpr const char* WaveletName = "TWCWavelet";
constexpr const char* LevelsName = "TWCLevels";
constexpr const char* GainName = "TWCGain";

/// order[p] = the input frame whose coefficient lies at frame p of the
/// transformed buffer (SubbandLayout order); a permutation of 0..T-1.
TWCFILTERS_EXPORT std::vector<std::size_t> coefficientOrder(std::size_t numFrames, int levels);

/// The gathered frames as point sets; throws twc::Error naming a frame that is not one.
TWCFILTERS_EXPORT std::vector<vtkPointSet*> pointSets(const std::vector<vtkDataObject*>& frames);

/// True if no frame has a point: the empty piece a parallel run gives the
/// ranks that hold no data (the gathering filters pass it through, silently).
TWCFILTERS_EXPORT bool allEmpty(const std::vector<vtkPointSet*>& frames);
/// Copies of the frames, for such an empty piece.
TWCFILTERS_EXPORT std::vector<vtkSmartPointer<vtkPointSet>> copiesOf(
  const std::vector<vtkPointSet*>& frames);

/// The wavelet and levels the forward transform recorded in frame 0, checked
/// against every frame; throws twc::Error with what to do when they are missing.
struct TWCFILTERS_EXPORT CoefficientInfo
{
  int wavelet = 0;
  int levels = 0;
  bool doublePrecision = false;
};
TWCFILTERS_EXPORT CoefficientInfo readCoefficientInfo(const std::vector<vtkPointSet*>& frames);

/// Gathers the "Coefficients" arrays into the transformed buffer (float or
/// double, as info says), in SubbandLayout order.
TWCFILTERS_EXPORT void gatherCoefficients(const std::vector<vtkPointSet*>& frames,
  const CoefficientInfo& info, std::vector<float>& out32, std::vector<double>& out64);

/// A 3-component array of n tuples holding values[0 .. 3n).
TWCFILTERS_EXPORT vtkSmartPointer<vtkDataArray> vectorArray(
  const char* name, const float* values, std::size_t n);
TWCFILTERS_EXPORT vtkSmartPointer<vtkDataArray> vectorArray(
  const char* name, const double* values, std::size_t n);
/// The per-tuple norm of a 3-component array.
TWCFILTERS_EXPORT vtkSmartPointer<vtkDataArray> magnitudeArray(const char* name, vtkDataArray* vectors);

/// A copy of `frame` (shallow: arrays shared) that the caller may add arrays to.
TWCFILTERS_EXPORT vtkSmartPointer<vtkPointSet> copyOf(vtkPointSet* frame);

/// Sets the target of `options` from the writer's and quantizer's properties:
/// mode 0 step, 1 rate (bits per vertex per frame), 2 KG error (%), 3 max error.
TWCFILTERS_EXPORT void setTarget(EncoderOptions& options, int mode, double rate, double kgError,
  double maxError, double step);

/// The coefficient frames as the sequence they stand for: their cells and
/// data arrays (the transform's own removed) as the writer would read them
/// from the original, with the given coordinates (T frames of 3V values,
/// float or double) in place of the frames' points, or the frames' own
/// points when both vectors are empty.
TWCFILTERS_EXPORT Sequence sequenceOf(const std::vector<vtkPointSet*>& frames,
  const std::vector<double>& times, std::vector<float>&& points32,
  std::vector<double>&& points64);

/// Removes the transform's point and field arrays (what the inverse consumes).
TWCFILTERS_EXPORT void removeCoefficientArrays(vtkPointSet* frame);

} // namespace vtk
} // namespace twc

#endif
