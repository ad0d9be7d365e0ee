// SPDX-License-Identifier: BSD-3-Clause
#include "vtkTWCCoefficients.h"

#include "twcCodec.h"
#include "twcLifting.h"
#include "twcSequence.h"
#include "twcVTKSequence.h"

#include "vtkAOSDataArrayTemplate.h"
#include "vtkDataArray.h"
#include "vtkDataObject.h"
#include "vtkFieldData.h"
#include "vtkPointData.h"
#include "vtkPointSet.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace twc
{
namespace vtk
{

std::vector<std::size_t> coefficientOrder(std::size_t numFrames, int levels)
{
  // Each level splits the first n frames of the buffer into [evens | odds]
  // (twc::forwardTransform's analysis step); following the frame indices
  // through the same splits gives where each input frame's coefficient ends.
  std::vector<std::size_t> order(numFrames);
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::size_t n = numFrames;
  std::vector<std::size_t> head;
  for (int level = 0; level < levels && n > 1; ++level)
  {
    head.assign(order.begin(), order.begin() + n);
    const std::size_t evens = (n + 1) / 2;
    for (std::size_t i = 0; i < n; ++i)
    {
      order[i % 2 == 0 ? i / 2 : evens + i / 2] = head[i];
    }
    n = evens;
  }
  return order;
}

std::vector<vtkPointSet*> pointSets(const std::vector<vtkDataObject*>& frames)
{
  std::vector<vtkPointSet*> out;
  out.reserve(frames.size());
  for (std::size_t k = 0; k < frames.size(); ++k)
  {
    auto* pointSet = vtkPointSet::SafeDownCast(frames[k]);
    if (!pointSet)
    {
      throw Error("Time step " + std::to_string(k) + " is a " +
        (frames[k] ? frames[k]->GetClassName() : std::string("missing dataset")) +
        ", not a point set (polydata or unstructured grid). Multiblock data: apply Merge "
        "Blocks first.");
    }
    out.push_back(pointSet);
  }
  return out;
}

bool allEmpty(const std::vector<vtkPointSet*>& frames)
{
  return std::all_of(
    frames.begin(), frames.end(), [](vtkPointSet* f) { return f->GetNumberOfPoints() == 0; });
}

std::vector<vtkSmartPointer<vtkPointSet>> copiesOf(const std::vector<vtkPointSet*>& frames)
{
  std::vector<vtkSmartPointer<vtkPointSet>> copies;
  for (vtkPointSet* frame : frames)
  {
    copies.push_back(copyOf(frame));
  }
  return copies;
}

namespace
{
bool intField(vtkPointSet* frame, const char* name, int& value)
{
  vtkDataArray* array = frame->GetFieldData()->GetArray(name);
  if (!array || array->GetNumberOfTuples() < 1)
  {
    return false;
  }
  value = static_cast<int>(array->GetTuple1(0));
  return true;
}

const char* const NotCoefficients =
  " The input must be the output of the Temporal Wavelet filter (Forward direction), "
  "possibly through the Temporal Wavelet Quantizer, with all its time steps.";
}

CoefficientInfo readCoefficientInfo(const std::vector<vtkPointSet*>& frames)
{
  CoefficientInfo info;
  if (frames.empty())
  {
    throw Error("The input has no time steps.");
  }
  if (!intField(frames[0], WaveletName, info.wavelet) ||
    !intField(frames[0], LevelsName, info.levels))
  {
    throw Error(std::string("The input holds no wavelet coefficients.") + NotCoefficients);
  }
  if (info.wavelet < 0 || info.wavelet >= NumWaveletSchemes || info.levels < 0 ||
    info.levels > maxLevels(frames.size()))
  {
    throw Error("The input's wavelet (" + std::to_string(info.wavelet) + ") or levels (" +
      std::to_string(info.levels) + ") do not fit its " + std::to_string(frames.size()) +
      " time steps." + NotCoefficients);
  }
  vtkDataArray* first = frames[0]->GetPointData()->GetArray(CoefficientsName);
  info.doublePrecision = first && first->GetDataType() == VTK_DOUBLE;

  // Every frame must be the coefficient frame expected at its place: a
  // resampled or reordered sequence would be inverted into garbage.
  const std::vector<std::size_t> order = coefficientOrder(frames.size(), info.levels);
  const SubbandLayout layout(frames.size(), info.levels);
  for (std::size_t p = 0, b = 0; p < order.size(); ++p)
  {
    while (p >= layout.begin[b] + layout.count[b])
    {
      ++b;
    }
    vtkPointSet* frame = frames[order[p]];
    int band = -1, wavelet = -1, levels = -1;
    if (!intField(frame, BandName, band) || !intField(frame, WaveletName, wavelet) ||
      !intField(frame, LevelsName, levels) || band != static_cast<int>(b) ||
      wavelet != info.wavelet || levels != info.levels)
    {
      throw Error("Time step " + std::to_string(order[p]) +
        " does not hold the coefficients expected there (band " + std::to_string(b) + ")." +
        NotCoefficients);
    }
    vtkDataArray* array = frame->GetPointData()->GetArray(CoefficientsName);
    if (!array || array->GetNumberOfComponents() != 3 ||
      array->GetNumberOfTuples() != frames[0]->GetNumberOfPoints())
    {
      throw Error("Time step " + std::to_string(order[p]) + " has no 3-component \"" +
        CoefficientsName + "\" point array with one tuple per point." + NotCoefficients);
    }
  }
  return info;
}

namespace
{
template <class Real>
void gatherTyped(const std::vector<vtkPointSet*>& frames, const CoefficientInfo& info,
  std::vector<Real>& out)
{
  const std::size_t frameSize = 3 * static_cast<std::size_t>(frames[0]->GetNumberOfPoints());
  const std::vector<std::size_t> order = coefficientOrder(frames.size(), info.levels);
  out.resize(frameSize * frames.size());
  for (std::size_t p = 0; p < order.size(); ++p)
  {
    vtkDataArray* array = frames[order[p]]->GetPointData()->GetArray(CoefficientsName);
    Real* dst = out.data() + p * frameSize;
    if (auto* aos = vtkAOSDataArrayTemplate<Real>::FastDownCast(array))
    {
      std::copy(aos->GetPointer(0), aos->GetPointer(0) + frameSize, dst);
    }
    else
    {
      for (std::size_t i = 0; i < frameSize; ++i)
      {
        dst[i] = static_cast<Real>(array->GetComponent(i / 3, static_cast<int>(i % 3)));
      }
    }
  }
}

template <class Real>
vtkSmartPointer<vtkDataArray> vectorArrayTyped(const char* name, const Real* values, std::size_t n)
{
  auto array = vtkSmartPointer<vtkAOSDataArrayTemplate<Real>>::New();
  array->SetName(name);
  array->SetNumberOfComponents(3);
  array->SetNumberOfTuples(static_cast<vtkIdType>(n));
  std::copy(values, values + 3 * n, array->GetPointer(0));
  return array;
}
}

void gatherCoefficients(const std::vector<vtkPointSet*>& frames, const CoefficientInfo& info,
  std::vector<float>& out32, std::vector<double>& out64)
{
  if (info.doublePrecision)
  {
    gatherTyped(frames, info, out64);
  }
  else
  {
    gatherTyped(frames, info, out32);
  }
}

vtkSmartPointer<vtkDataArray> vectorArray(const char* name, const float* values, std::size_t n)
{
  return vectorArrayTyped(name, values, n);
}

vtkSmartPointer<vtkDataArray> vectorArray(const char* name, const double* values, std::size_t n)
{
  return vectorArrayTyped(name, values, n);
}

vtkSmartPointer<vtkDataArray> magnitudeArray(const char* name, vtkDataArray* vectors)
{
  vtkSmartPointer<vtkDataArray> magnitude;
  magnitude.TakeReference(vtkDataArray::CreateDataArray(vectors->GetDataType()));
  magnitude->SetName(name);
  magnitude->SetNumberOfComponents(1);
  magnitude->SetNumberOfTuples(vectors->GetNumberOfTuples());
  for (vtkIdType i = 0; i < vectors->GetNumberOfTuples(); ++i)
  {
    double v[3];
    vectors->GetTuple(i, v);
    magnitude->SetTuple1(i, std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
  }
  return magnitude;
}

vtkSmartPointer<vtkPointSet> copyOf(vtkPointSet* frame)
{
  vtkSmartPointer<vtkPointSet> copy;
  copy.TakeReference(frame->NewInstance());
  copy->ShallowCopy(frame);
  return copy;
}

void setTarget(EncoderOptions& options, int mode, double rate, double kgError, double maxError,
  double step)
{
  switch (mode)
  {
    case 0:
      options.control = RateControl::Step;
      options.step = step;
      break;
    case 2:
      options.control = RateControl::KGError;
      options.kgError = kgError;
      break;
    case 3:
      options.control = RateControl::MaxError;
      options.maxError = maxError;
      break;
    default:
      options.control = RateControl::Rate;
      options.rate = rate;
  }
}

Sequence sequenceOf(const std::vector<vtkPointSet*>& frames, const std::vector<double>& times,
  std::vector<float>&& points32, std::vector<double>&& points64)
{
  // The adapter reads cells and arrays exactly as the writer does; only the
  // points are then replaced.
  std::vector<vtkSmartPointer<vtkPointSet>> copies;
  std::vector<vtkPointSet*> plain;
  for (vtkPointSet* frame : frames)
  {
    copies.push_back(copyOf(frame));
    removeCoefficientArrays(copies.back());
    plain.push_back(copies.back());
  }
  Sequence seq = fromVTKDatasets(plain, times);
  if (points32.empty() && points64.empty())
  {
    return seq;
  }
  seq.scalar = points64.empty() ? ScalarKind::Float32 : ScalarKind::Float64;
  seq.points32 = std::move(points32);
  seq.points64 = std::move(points64);
  return seq;
}

void removeCoefficientArrays(vtkPointSet* frame)
{
  frame->GetPointData()->RemoveArray(CoefficientsName);
  frame->GetPointData()->RemoveArray(CoefficientMagnitudeName);
  for (const char* name :
    { BandName, LevelName, KindName, BandFrameName, WaveletName, LevelsName, GainName })
  {
    frame->GetFieldData()->RemoveArray(name);
  }
}

} // namespace vtk
} // namespace twc
