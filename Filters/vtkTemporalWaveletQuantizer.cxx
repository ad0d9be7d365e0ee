// SPDX-License-Identifier: BSD-3-Clause
#include "vtkTemporalWaveletQuantizer.h"

#include "vtkTWCCoefficients.h"
#include "vtkTWCRanks.h"
#include "vtkTWCTemporalGather.h"
#include "vtkTWCThreads.h"

#include "twcCodec.h"
#include "twcContainer.h"
#include "twcFormat.h"
#include "twcLifting.h"
#include "twcMetrics.h"
#include "twcPieces.h"
#include "twcQuantizer.h"
#include "twcSequence.h"

#include "vtkDataObject.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkIdTypeArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPointSet.h"
#include "vtkNew.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkStringArray.h"
#include "vtkTimeStamp.h"

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <vector>

class vtkTemporalWaveletQuantizer::vtkInternals
{
public:
  explicit vtkInternals(vtkAlgorithm* owner)
    : Gather(owner, "Temporal Wavelet Quantizer")
  {
  }
  vtkTWCTemporalGather Gather;
  std::vector<vtkSmartPointer<vtkPointSet>> Results;
  vtkTimeStamp ResultTime;
};

vtkStandardNewMacro(vtkTemporalWaveletQuantizer);

vtkTypeBool vtkTemporalWaveletQuantizer::ProcessRequest(
  vtkInformation* request, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  return vtkTWCProcessRequest(request, this->NumberOfThreads,
    [&] { return this->Superclass::ProcessRequest(request, inputVector, outputVector); });
}

vtkTemporalWaveletQuantizer::vtkTemporalWaveletQuantizer()
  : Internals(new vtkInternals(this))
{
}

vtkTemporalWaveletQuantizer::~vtkTemporalWaveletQuantizer()
{
  delete this->Internals;
}

int vtkTemporalWaveletQuantizer::FillInputPortInformation(int, vtkInformation* info)
{
  // Point sets and composite datasets of them (the gather joins the blocks),
  // handed over whole by vtkCompositeDataPipeline; another type is refused
  // by the gather in words (DeclareInputTypes says why the port is open).
  vtkTWCTemporalGather::DeclareInputTypes(info);
  return 1;
}

int vtkTemporalWaveletQuantizer::RequestInformation(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector*)
{
  this->Internals->Gather.RequestInformation(inputVector);
  return 1;
}

int vtkTemporalWaveletQuantizer::RequestUpdateExtent(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector*)
{
  this->Internals->Gather.RequestUpdateExtent(inputVector);
  return 1;
}

namespace
{

vtkSmartPointer<vtkDoubleArray> doubles(const char* name, int components, const std::vector<double>& v)
{
  auto array = vtkSmartPointer<vtkDoubleArray>::New();
  array->SetName(name);
  array->SetNumberOfComponents(components);
  array->SetNumberOfTuples(static_cast<vtkIdType>(v.size() / components));
  std::copy(v.begin(), v.end(), array->GetPointer(0));
  return array;
}

/// The one of two coordinate vectors that holds Real.
template <class Real>
std::vector<Real>& pick(std::vector<float>& v32, std::vector<double>& v64)
{
  if constexpr (std::is_same<Real, float>::value)
    return v32;
  else
    return v64;
}

struct Quantized
{
  std::vector<vtkSmartPointer<vtkPointSet>> frames;
  double rate = 0, predictedKG = 0, kg = 0;
  /// What the ranks of a parallel run add up: the file's bytes, the sums
  /// behind the errors, the squared error the coefficients predict.
  double bytes = 0, predictedSquaredError = 0;
  twc::ErrorSums sums{ 0 };
};

/// The sequence the coefficients stand for, and whether it is the input's
/// points exactly (see referenceTyped).
struct Reference
{
  twc::Sequence sequence;
  bool exact = false;
};

template <class Real>
Reference referenceTyped(const std::vector<vtkPointSet*>& frames, const std::vector<double>& times,
  const twc::vtk::CoefficientInfo& info, const std::vector<Real>& coefficients, int arrays)
{
  const std::size_t T = frames.size();
  const std::size_t V = static_cast<std::size_t>(frames[0]->GetNumberOfPoints());
  const std::size_t fs = 3 * V;
  const auto scheme = static_cast<twc::WaveletScheme>(info.wavelet);

  // The sequence these coefficients stand for: the codec chooses its steps
  // on it, with its own allocation and rate control, in the same precision.
  // The forward transform's output carries its input's points: when they
  // transform into exactly these coefficients (nothing changed them on the
  // way), they are that sequence, bit for bit, and the steps are the ones a
  // writer given the original would choose. The reconstruction differs from
  // them by rounding, which can tip the rate control into another step set.
  twc::Sequence reference = twc::vtk::sequenceOf(frames, times, {}, {});
  bool exact = reference.scalar == (std::is_same<Real, float>::value ? twc::ScalarKind::Float32
                                                                     : twc::ScalarKind::Float64);
  if (exact)
  {
    std::vector<Real> check = twc::pointsOf<Real>(reference);
    twc::forwardTransform(check.data(), T, fs, scheme, info.levels);
    exact = check == coefficients;
  }
  if (!exact)
  {
    std::vector<Real> positions = coefficients;
    twc::inverseTransform(positions.data(), T, fs, scheme, info.levels);
    std::vector<float> p32;
    std::vector<double> p64;
    pick<Real>(p32, p64) = std::move(positions);
    reference = twc::vtk::sequenceOf(frames, times, std::move(p32), std::move(p64));
  }
  reference.keepArrays(static_cast<twc::ArraySelection>(std::clamp(arrays, 0, 2)));
  return { std::move(reference), exact };
}

/// Quantizes the coefficients with the steps the encoder chooses for the
/// reference; `coders` (null in a serial run) are the ranks that share the
/// target, as options.shared describes it.
template <class Real>
Quantized quantizeTyped(const std::vector<vtkPointSet*>& frames, const twc::vtk::CoefficientInfo& info,
  std::vector<Real>& coefficients, const Reference& ref, twc::EncoderOptions& options,
  vtkMultiProcessController* coders)
{
  const std::size_t T = frames.size();
  const std::size_t V = static_cast<std::size_t>(frames[0]->GetNumberOfPoints());
  const std::size_t fs = 3 * V;
  const auto scheme = static_cast<twc::WaveletScheme>(info.wavelet);
  const twc::Sequence& reference = ref.sequence;
  const bool exact = ref.exact;
  options.scheme = scheme;
  options.levels = info.levels;
  options.autoLevels = false;
  // The quantizer shows what quantization does to the coefficients it is
  // given: points rebuilt from a displacement array (format 3.0 DISP) would
  // code no coefficients at all ("The encoder chose another decomposition
  // than the input's" on the beam example, whose points are reference +
  // displacement).
  options.rebuildFromDisplacement = false;
  const twc::EncodeResult encoded = twc::vtk::encodeAmongRanks(
    coders, options, [&](const twc::EncoderOptions& o) { return twc::encode(reference, o); });
  const auto& quantizers = encoded.header.quantizers;
  const twc::SubbandLayout layout(T, info.levels);
  if (encoded.header.levels != info.levels ||
    quantizers.size() != static_cast<std::size_t>(layout.numBands()))
  {
    throw twc::Error("The encoder chose another decomposition than the input's.");
  }

  // Quantize and dequantize each band with the encoder's quantizers: the
  // values a decoder of that file would reconstruct the coefficients to.
  std::vector<Real> dequantized(coefficients.size());
  std::vector<std::int32_t> indices;
  std::vector<double> steps, bandSquaredError(layout.numBands(), 0.0);
  for (int b = 0; b < layout.numBands(); ++b)
  {
    const std::size_t first = layout.begin[b] * fs, n = layout.count[b] * fs;
    indices.resize(n);
    if (!twc::quantize(coefficients.data() + first, n, quantizers[b].data(), indices.data()))
    {
      throw twc::Error("The quantization steps are too small for these coefficients.");
    }
    twc::dequantize(indices.data(), n, quantizers[b].data(), dequantized.data() + first);
    for (std::size_t i = first; i < first + n; ++i)
    {
      const double e = double(coefficients[i]) - double(dequantized[i]);
      bandSquaredError[b] += e * e;
    }
    for (int c = 0; c < 3; ++c)
    {
      steps.push_back(quantizers[b][c].step);
    }
  }

  // The coded size of each band, from the file the encoder made.
  std::vector<double> bandBytes, bandRate;
  for (const twc::Section& s : twc::parseContainer(encoded.bytes.data(), encoded.bytes.size()))
  {
    if (s.tag == twc::format::TagBand)
    {
      bandBytes.push_back(static_cast<double>(s.size));
      bandRate.push_back(twc::bitsPerVertexPerFrame(s.size, V, T));
    }
  }

  // Exact errors of the reconstruction, and the prediction from the
  // coefficient errors alone: a band's squared error shows in the
  // reconstruction multiplied by its synthesis gain.
  std::vector<Real> reconstructed = dequantized;
  twc::inverseTransform(reconstructed.data(), T, fs, scheme, info.levels);
  twc::Sequence lossy; // points only: all compareSequences reads
  lossy.numPoints = V;
  lossy.numFrames = T;
  lossy.scalar = reference.scalar;
  twc::pointsOf<Real>(lossy) = std::move(reconstructed);
  const twc::ErrorStats stats = twc::compareSequences(reference, lossy);
  const std::vector<double> gains = twc::synthesisGains(T, scheme, info.levels);
  double predictedSquaredError = 0;
  for (int b = 0; b < layout.numBands(); ++b)
  {
    predictedSquaredError += gains[b] * bandSquaredError[b];
  }
  const double squaredError = stats.rmse * stats.rmse * static_cast<double>(V * T);
  Quantized out;
  out.rate = encoded.bitsPerVertexPerFrame();
  out.kg = stats.kgError;
  out.predictedKG = squaredError > 0 ? stats.kgError * std::sqrt(predictedSquaredError / squaredError) : 0.0;
  out.bytes = static_cast<double>(encoded.bytes.size());
  out.predictedSquaredError = predictedSquaredError;
  out.sums = twc::ErrorSums(T);
  out.sums.add(reference, lossy);

  vtkSmartPointer<vtkFieldData> summary = vtkSmartPointer<vtkFieldData>::New();
  summary->AddArray(doubles("TWCSteps", 3, steps));
  summary->AddArray(doubles("TWCSubbandBytes", 1, bandBytes));
  summary->AddArray(doubles("TWCSubbandRate", 1, bandRate));
  summary->AddArray(doubles("TWCRate", 1, { out.rate }));
  summary->AddArray(doubles("TWCPredictedKGError", 1, { out.predictedKG }));
  summary->AddArray(doubles("TWCKGError", 1, { out.kg }));
  summary->AddArray(doubles("TWCMaxError", 1, { stats.maxError }));
  vtkNew<vtkStringArray> source;
  source->SetName("TWCQuantizedFrom");
  source->InsertNextValue(exact ? "input points" : "reconstruction");
  summary->AddArray(source);

  const std::vector<std::size_t> order = twc::vtk::coefficientOrder(T, info.levels);
  out.frames.resize(T);
  for (std::size_t p = 0; p < T; ++p)
  {
    const std::size_t k = order[p];
    vtkSmartPointer<vtkPointSet> frame = twc::vtk::copyOf(frames[k]);
    vtkSmartPointer<vtkDataArray> values =
      twc::vtk::vectorArray(twc::vtk::CoefficientsName, dequantized.data() + p * fs, V);
    frame->GetPointData()->AddArray(values); // replaces the input's
    frame->GetPointData()->AddArray(
      twc::vtk::magnitudeArray(twc::vtk::CoefficientMagnitudeName, values));
    for (int a = 0; a < summary->GetNumberOfArrays(); ++a)
    {
      frame->GetFieldData()->AddArray(summary->GetAbstractArray(a));
    }
    out.frames[k] = frame;
  }
  return out;
}

/// The target of the whole dataset for this rank's piece: the points, the
/// frame means and the deviation added up over the ranks (collective).
void shareTarget(twc::vtk::Agreement& agree, const twc::Sequence& seq, std::size_t T, bool holds,
  twc::EncoderOptions& options)
{
  std::vector<double> head(1 + 3 * T, 0.0);
  if (holds)
  {
    head[0] = static_cast<double>(seq.numPoints);
    const std::vector<double> sums = twc::coordinateSums(seq);
    std::copy(sums.begin(), sums.end(), head.begin() + 1);
  }
  head = agree.sum(head);
  const double V = head[0];
  std::vector<double> means(head.begin() + 1, head.end());
  for (double& m : means)
    m /= std::max(V, 1.0);
  options.shared.coefficients = 3 * V * static_cast<double>(T);
  options.shared.bytes = options.rate * V * static_cast<double>(T) / 8; // each rank's file, no table
  options.shared.kgError = options.kgError;
  if (options.control == twc::RateControl::KGError) // the same on every rank
    options.shared.deviation = agree.sum({ holds ? twc::deviationSquared(seq, means) : 0.0 })[0];
}

/// The whole dataset's rate and errors, on every rank (collective); they
/// replace this rank's own in its frames' summary.
void addUpOverRanks(twc::vtk::Agreement& agree, Quantized& q, std::size_t T, bool holds)
{
  if (!holds)
    q.sums = twc::ErrorSums(T);
  const double V = holds && !q.frames.empty() ? static_cast<double>(q.frames[0]->GetNumberOfPoints()) : 0.0;
  const std::vector<double> added = agree.sum({ V, q.bytes, q.predictedSquaredError });
  agree.add(q.sums);
  const twc::ErrorStats stats = q.sums.stats();
  const double squaredError = stats.rmse * stats.rmse * added[0] * static_cast<double>(T);
  q.rate = twc::bitsPerVertexPerFrame(static_cast<std::size_t>(added[1]), static_cast<std::size_t>(added[0]), T);
  q.kg = stats.kgError;
  q.predictedKG = squaredError > 0 ? stats.kgError * std::sqrt(added[2] / squaredError) : 0.0;
  if (q.frames.empty())
    return;
  vtkFieldData* summary = q.frames[0]->GetFieldData(); // its arrays are every frame's
  const auto set = [&](const char* name, double value) {
    if (vtkDataArray* a = summary->GetArray(name))
      a->SetTuple1(0, value);
  };
  set("TWCRate", q.rate);
  set("TWCKGError", q.kg);
  set("TWCPredictedKGError", q.predictedKG);
  set("TWCMaxError", stats.maxError);
}

} // namespace

int vtkTemporalWaveletQuantizer::RequestData(
  vtkInformation* request, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkInternals& internals = *this->Internals;
  int result;
  if (!internals.Gather.Gathered(request, inputVector, 0.3, result))
  {
    return result;
  }
  vtkTWCTemporalGather::ProgressScope progress(internals.Gather);

  if (internals.Results.empty() || internals.Gather.Stale(internals.ResultTime))
  {
    internals.Results.clear();
    try
    {
      std::vector<vtkDataObject*> objects;
      for (std::size_t k = 0; k < internals.Gather.GetNumberOfSteps(); ++k)
      {
        objects.push_back(internals.Gather.GetFrame(0, k));
      }
      const std::vector<vtkPointSet*> frames = twc::vtk::pointSets(objects);
      // In a parallel run the ranks that hold points share one target (one
      // lambda for all, the rate and KG error those of the whole dataset)
      // and report the whole dataset's figures.
      vtkMultiProcessController* peers = twc::vtk::peers();
      const bool empty = twc::vtk::allEmpty(frames);
      if (empty && !peers)
      {
        internals.Results = twc::vtk::copiesOf(frames);
        internals.ResultTime.Modified();
        return internals.Gather.OutputStep(outputVector, internals.Results);
      }
      twc::EncoderOptions options;
      twc::vtk::setTarget(
        options, this->TargetMode, this->Rate, this->KGError, this->MaxError, this->Step);
      options.progress = [&internals](double f) { internals.Gather.ReportProgress(0.3 + 0.6 * f); };
      const std::vector<double>& times = internals.Gather.GetTimeSteps();
      twc::vtk::CoefficientInfo info;
      std::vector<float> c32;
      std::vector<double> c64;
      Reference ref;
      const auto prepare = [&] {
        if (empty)
          return;
        info = twc::vtk::readCoefficientInfo(frames);
        twc::vtk::gatherCoefficients(frames, info, c32, c64);
        ref = info.doublePrecision ? referenceTyped(frames, times, info, c64, this->Arrays)
                                   : referenceTyped(frames, times, info, c32, this->Arrays);
      };
      Quantized q;
      vtkSmartPointer<vtkMultiProcessController> coders;
      const auto quantize = [&] {
        if (!empty)
          q = info.doublePrecision ? quantizeTyped(frames, info, c64, ref, options, coders)
                                   : quantizeTyped(frames, info, c32, ref, options, coders);
      };
      if (!peers)
      {
        prepare();
        quantize();
      }
      else
      {
        twc::vtk::Agreement agree(peers, "quantize its points");
        agree.run(prepare);
        shareTarget(agree, ref.sequence, times.size(), !empty, options);
        coders = twc::vtk::coders(peers, !empty);
        agree.run(quantize);
        addUpOverRanks(agree, q, times.size(), !empty);
        if (empty)
          q.frames = twc::vtk::copiesOf(frames);
      }
      internals.Results = std::move(q.frames);
      this->AchievedRate = q.rate;
      this->PredictedKGError = q.predictedKG;
      this->AchievedKGError = q.kg;
    }
    catch (const std::exception& e) // twc::Error in words; also std::bad_alloc on huge inputs
    {
      vtkErrorMacro(<< "Quantization failed: " << e.what());
      internals.Results.clear();
      return 0;
    }
    internals.ResultTime.Modified();
  }

  return internals.Gather.OutputStep(outputVector, internals.Results);
}

void vtkTemporalWaveletQuantizer::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  static const char* const modes[] = { "Step", "Rate", "KGError", "MaxError" };
  os << indent << "TargetMode: " << modes[this->TargetMode] << "\n";
  os << indent << "Arrays: " << this->Arrays << "\n";
  os << indent << "Rate: " << this->Rate << "\n";
  os << indent << "KGError: " << this->KGError << "\n";
  os << indent << "MaxError: " << this->MaxError << "\n";
  os << indent << "Step: " << this->Step << "\n";
  os << indent << "AchievedRate: " << this->AchievedRate << "\n";
  os << indent << "PredictedKGError: " << this->PredictedKGError << "\n";
  os << indent << "AchievedKGError: " << this->AchievedKGError << "\n";
}
