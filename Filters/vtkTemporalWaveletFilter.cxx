// SPDX-License-Identifier: BSD-3-Clause
#include "vtkTemporalWaveletFilter.h"

#include "vtkTWCCoefficients.h"
#include "vtkTWCTemporalGather.h"
#include "vtkTWCThreads.h"

#include "twcLifting.h"
#include "twcSequence.h"
#include "twcVTKSequence.h"

#include "vtkAOSDataArrayTemplate.h"
#include "vtkDataObject.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPointSet.h"
#include "vtkPoints.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkStringArray.h"
#include "vtkTimeStamp.h"

#include <vector>

class vtkTemporalWaveletFilter::vtkInternals
{
public:
  explicit vtkInternals(vtkAlgorithm* owner)
    : Gather(owner, "Temporal Wavelet Transform")
  {
  }
  vtkTWCTemporalGather Gather;
  std::vector<vtkSmartPointer<vtkPointSet>> Results; // one per input time step
  vtkTimeStamp ResultTime;
};

vtkStandardNewMacro(vtkTemporalWaveletFilter);

vtkTypeBool vtkTemporalWaveletFilter::ProcessRequest(
  vtkInformation* request, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  return vtkTWCProcessRequest(request, this->NumberOfThreads,
    [&] { return this->Superclass::ProcessRequest(request, inputVector, outputVector); });
}

vtkTemporalWaveletFilter::vtkTemporalWaveletFilter()
  : Internals(new vtkInternals(this))
{
}

vtkTemporalWaveletFilter::~vtkTemporalWaveletFilter()
{
  delete this->Internals;
}

namespace
{

template <class T>
vtkSmartPointer<vtkDataArray> field(const char* name, T value)
{
  vtkSmartPointer<vtkDataArray> array;
  if constexpr (std::is_integral<T>::value)
  {
    array = vtkSmartPointer<vtkIntArray>::New();
  }
  else
  {
    array = vtkSmartPointer<vtkDoubleArray>::New();
  }
  array->SetName(name);
  array->SetNumberOfTuples(1);
  array->SetTuple1(0, static_cast<double>(value));
  return array;
}

/// The forward transform: coefficient frames on copies of the input frames.
std::vector<vtkSmartPointer<vtkPointSet>> forward(const std::vector<vtkPointSet*>& frames,
  const std::vector<double>& times, int wavelet, int requestedLevels)
{
  twc::Sequence seq = twc::fromVTKDatasets(frames, times);
  seq.validate();
  const std::size_t T = seq.numFrames, fs = seq.valuesPerFrame();
  const int levels = requestedLevels < 0 ? twc::defaultLevels(T) : requestedLevels;
  if (levels > twc::maxLevels(T))
  {
    throw twc::Error("A sequence of " + std::to_string(T) + " time steps allows at most " +
      std::to_string(twc::maxLevels(T)) + " wavelet levels, not " + std::to_string(levels) + ".");
  }
  const auto scheme = static_cast<twc::WaveletScheme>(wavelet);
  twc::visitPoints(seq, [&](auto& values) { twc::forwardTransform(values.data(), T, fs, scheme, levels); });

  const twc::SubbandLayout layout(T, levels);
  const std::vector<double> gains = twc::synthesisGains(T, scheme, levels);
  const std::vector<std::size_t> order = twc::vtk::coefficientOrder(T, levels);
  std::vector<vtkSmartPointer<vtkPointSet>> results(T);
  for (int b = 0; b < layout.numBands(); ++b)
  {
    for (std::size_t m = 0; m < layout.count[b]; ++m)
    {
      const std::size_t p = layout.begin[b] + m, k = order[p];
      vtkSmartPointer<vtkPointSet> out = twc::vtk::copyOf(frames[k]);
      vtkSmartPointer<vtkDataArray> coefficients = twc::visitPoints(seq, [&](const auto& values) {
        return twc::vtk::vectorArray(twc::vtk::CoefficientsName, values.data() + p * fs, fs / 3);
      });
      out->GetPointData()->AddArray(coefficients);
      out->GetPointData()->AddArray(
        twc::vtk::magnitudeArray(twc::vtk::CoefficientMagnitudeName, coefficients));
      vtkFieldData* fd = out->GetFieldData();
      fd->AddArray(field(twc::vtk::BandName, b));
      fd->AddArray(field(twc::vtk::LevelName, layout.levelOfBand(b)));
      fd->AddArray(field(twc::vtk::BandFrameName, static_cast<int>(m)));
      fd->AddArray(field(twc::vtk::WaveletName, wavelet));
      fd->AddArray(field(twc::vtk::LevelsName, levels));
      fd->AddArray(field(twc::vtk::GainName, gains[b]));
      vtkNew<vtkStringArray> kind;
      kind->SetName(twc::vtk::KindName);
      kind->InsertNextValue(b == 0 ? "approximation" : "detail");
      fd->AddArray(kind);
      results[k] = out;
    }
  }
  return results;
}

/// The inverse transform: reconstructed points on copies of the coefficient frames.
std::vector<vtkSmartPointer<vtkPointSet>> inverse(const std::vector<vtkPointSet*>& frames)
{
  const twc::vtk::CoefficientInfo info = twc::vtk::readCoefficientInfo(frames);
  std::vector<float> c32;
  std::vector<double> c64;
  twc::vtk::gatherCoefficients(frames, info, c32, c64);
  const std::size_t T = frames.size();
  const std::size_t fs = 3 * static_cast<std::size_t>(frames[0]->GetNumberOfPoints());
  const auto scheme = static_cast<twc::WaveletScheme>(info.wavelet);
  std::vector<vtkSmartPointer<vtkPointSet>> results(T);
  auto rebuild = [&](auto& values) {
    twc::inverseTransform(values.data(), T, fs, scheme, info.levels);
    for (std::size_t k = 0; k < T; ++k)
    {
      vtkSmartPointer<vtkPointSet> out = twc::vtk::copyOf(frames[k]);
      vtkNew<vtkPoints> points;
      points->SetData(twc::vtk::vectorArray("Points", values.data() + k * fs, fs / 3));
      out->SetPoints(points);
      twc::vtk::removeCoefficientArrays(out);
      results[k] = out;
    }
  };
  if (info.doublePrecision)
  {
    rebuild(c64);
  }
  else
  {
    rebuild(c32);
  }
  return results;
}

} // namespace

int vtkTemporalWaveletFilter::FillInputPortInformation(int, vtkInformation* info)
{
  // Point sets and composite datasets of them (the gather joins the blocks),
  // handed over whole by vtkCompositeDataPipeline; another type is refused
  // by the gather in words (DeclareInputTypes says why the port is open).
  vtkTWCTemporalGather::DeclareInputTypes(info);
  return 1;
}

int vtkTemporalWaveletFilter::RequestInformation(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector*)
{
  // The output keeps the input's time steps (the pipeline copies them).
  this->Internals->Gather.RequestInformation(inputVector);
  return 1;
}

int vtkTemporalWaveletFilter::RequestUpdateExtent(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector*)
{
  this->Internals->Gather.RequestUpdateExtent(inputVector);
  return 1;
}

int vtkTemporalWaveletFilter::RequestData(
  vtkInformation* request, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkInternals& internals = *this->Internals;
  // Reading the steps is most of the work when the input is a reader.
  int result;
  if (!internals.Gather.Gathered(request, inputVector, 0.8, result))
  {
    return result;
  }
  vtkTWCTemporalGather::ProgressScope progress(internals.Gather);

  if (internals.Results.empty() || internals.Gather.Stale(internals.ResultTime))
  {
    internals.Results.clear();
    std::vector<vtkDataObject*> frames;
    for (std::size_t k = 0; k < internals.Gather.GetNumberOfSteps(); ++k)
    {
      frames.push_back(internals.Gather.GetFrame(0, k));
    }
    try
    {
      const std::vector<vtkPointSet*> pointSets = twc::vtk::pointSets(frames);
      internals.Gather.ReportProgress(0.85);
      if (twc::vtk::allEmpty(pointSets))
      {
        internals.Results = twc::vtk::copiesOf(pointSets);
      }
      else
      {
        internals.Results = this->Direction == FORWARD
          ? forward(pointSets, internals.Gather.GetTimeSteps(), this->Wavelet, this->Levels)
          : inverse(pointSets);
      }
    }
    catch (const std::exception& e) // twc::Error in words; also std::bad_alloc on huge inputs
    {
      vtkErrorMacro(<< (this->Direction == FORWARD ? "Forward" : "Inverse")
                    << " wavelet transform failed: " << e.what());
      internals.Results.clear();
      return 0;
    }
    internals.ResultTime.Modified();
  }

  return internals.Gather.OutputStep(outputVector, internals.Results);
}

void vtkTemporalWaveletFilter::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Direction: " << (this->Direction == FORWARD ? "Forward" : "Inverse") << "\n";
  os << indent << "Wavelet: " << twc::schemeInfo(static_cast<twc::WaveletScheme>(this->Wavelet)).name
     << "\n";
  os << indent << "Levels: " << this->Levels << (this->Levels < 0 ? " (automatic)" : "") << "\n";
}
