// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkTemporalWaveletFilter
 * @brief   temporal lifting wavelet transform of an animated mesh, forward or inverse
 *
 * The transform of Payan & Antonini (2007): every point's trajectory is
 * lifted along time with the scheme [2,0], [2,2], [4,2] or [6,2], Levels
 * times over the approximation. The input is a temporal vtkPolyData or
 * vtkUnstructuredGrid whose points move while its cells stay the same; the
 * filter reads every time step of it (vtkTemporalStatistics style) and keeps
 * them until the input changes.
 *
 * Forward: the output has the input's time steps. At time t_k it is a copy of
 * input step k (its points, cells and arrays) with the coefficient frame that
 * stands for step k: the approximation frame m of level N stands for step
 * m 2^N, the detail frame m of level j for step (2m+1) 2^(j-1). The
 * coefficients are the point array "Coefficients" (and its norm
 * "CoefficientMagnitude"); field data names the band ("TWCBand", 0 = the
 * approximation, then details coarse to fine), its level ("TWCLevel"), its
 * kind ("TWCKind": approximation or detail), the frame's index in the band
 * ("TWCBandFrame"), the band's synthesis gain ("TWCGain"), and what the
 * inverse needs ("TWCWavelet", "TWCLevels").
 *
 * Inverse: the input is such a coefficient sequence (possibly quantized by
 * vtkTemporalWaveletQuantizer); the output is the reconstructed sequence at
 * the same time values, the input's other arrays passed through.
 *
 * The transform itself is twc::forwardTransform / twc::inverseTransform of
 * the VTK-free core; this class only moves data in and out of VTK.
 *
 * The input must be a point set (vtkPolyData, vtkUnstructuredGrid, or another
 * vtkPointSet such as a structured grid). Anything else is refused in
 * RequestData with an error that says what the input is and what to do: a
 * composite dataset (Exodus, glTF, Group Datasets; apply vtkMergeBlocks
 * first: coding each block is for later), image data, a table.
 */
#ifndef vtkTemporalWaveletFilter_h
#define vtkTemporalWaveletFilter_h

#include "TWCFiltersModule.h" // for export macro
#include "vtkPassInputTypeAlgorithm.h"

class TWCFILTERS_EXPORT vtkTemporalWaveletFilter : public vtkPassInputTypeAlgorithm
{
public:
  static vtkTemporalWaveletFilter* New();
  vtkTypeMacro(vtkTemporalWaveletFilter, vtkPassInputTypeAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum Directions
  {
    FORWARD = 0,
    INVERSE = 1,
  };
  ///@{
  /**
   * FORWARD (default): positions to coefficients. INVERSE: coefficients to
   * positions.
   */
  vtkSetClampMacro(Direction, int, FORWARD, INVERSE);
  vtkGetMacro(Direction, int);
  void SetDirectionToForward() { this->SetDirection(FORWARD); }
  void SetDirectionToInverse() { this->SetDirection(INVERSE); }
  ///@}

  enum Wavelets
  {
    WAVELET_2_0 = 0,
    WAVELET_2_2 = 1,
    WAVELET_4_2 = 2,
    WAVELET_6_2 = 3,
  };
  ///@{
  /**
   * The lifting scheme of the forward transform (the paper's Table 2):
   * WAVELET_4_2 by default, the paper's best. The inverse reads the scheme
   * from its input and ignores this.
   */
  vtkSetClampMacro(Wavelet, int, WAVELET_2_0, WAVELET_6_2);
  vtkGetMacro(Wavelet, int);
  ///@}

  ///@{
  /**
   * Decomposition levels of the forward transform; -1 (default) chooses 4,
   * or 7 from 1024 time steps, never more than floor(log2 T). The inverse
   * reads the levels from its input and ignores this.
   */
  vtkSetClampMacro(Levels, int, -1, 24);
  vtkGetMacro(Levels, int);
  ///@}

  ///@{
  /**
   * Threads the codec runs on: 0 (the default) every core, on the
   * application's SMP backend, or on STDThread where that is the Sequential
   * one (Debian's ParaView starts on it); 1 the calling thread only; N at
   * most N. The result does not depend on it, byte for byte.
   */
  vtkSetClampMacro(NumberOfThreads, int, 0, 1024);
  vtkGetMacro(NumberOfThreads, int);
  ///@}

  /// Runs the data request with NumberOfThreads.
  vtkTypeBool ProcessRequest(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

protected:
  vtkTemporalWaveletFilter();
  ~vtkTemporalWaveletFilter() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestUpdateExtent(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  int Direction = FORWARD;
  int Wavelet = WAVELET_4_2;
  int Levels = -1;
  int NumberOfThreads = 0;

private:
  vtkTemporalWaveletFilter(const vtkTemporalWaveletFilter&) = delete;
  void operator=(const vtkTemporalWaveletFilter&) = delete;

  class vtkInternals;
  vtkInternals* Internals;
};

#endif
