// SPDX-License-Identifier: BSD-3-Clause
#include "vtkTWCWriter.h"

#include "vtkTWCCoefficients.h"
#include "vtkTWCTemporalGather.h"

#include "twcCodec.h"
#include "twcDecoder.h"
#include "twcInputCheck.h"
#include "twcMemory.h"
#include "twcMetrics.h"
#include "twcParallel.h"
#include "twcSegment.h"
#include "twcStreamEncoder.h"
#include "twcVTKParallel.h"
#include "twcVTKPieces.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkMultiProcessController.h"
#include "vtkPointData.h"
#include "twcVTKSequence.h"

#include "vtkDataObject.h"
#include "vtkDemandDrivenPipeline.h"
#include "vtkErrorCode.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"
#include "vtkOutputWindow.h"
#include "vtkPointSet.h"
#include "vtkStreamingDemandDrivenPipeline.h"

#include <algorithm>
#include <iomanip>
#include <memory>
#include <sstream>

namespace
{

/// The segment length the writer uses unless told otherwise: the codec's.
constexpr int DefaultSegmentLength =
  twc::DefaultSegmentFrames > 0 ? static_cast<int>(twc::DefaultSegmentFrames) : 64;

/// "time step 3 (t = 0.3)", as the codec names steps.
std::string stepName(std::size_t k, double t)
{
  return "time step " + std::to_string(k) + " (t = " + twc::formatNumber(t) + ")";
}

/// A streamed write in progress: what the passes over the input build.
struct StreamedWrite
{
  enum Pass
  {
    Scan,    ///< the arrays that change, the outliers, and the rate plan if any
    Replan,  ///< a rate plan again, with the arrays that change (rate targets)
    Encode,  ///< every step into the StreamEncoder
    Measure, ///< the file decoded segment by segment against the steps
  };
  std::vector<Pass> Passes;
  std::size_t PassIndex = 0;
  std::size_t Steps = 0; // time steps of the input
  twc::EncoderOptions Options;
  bool KeepArrays = true;
  twc::ArraySelection Selection = twc::ArraySelection::All;

  // Step 0: the mesh, and every array with its values at step 0.
  twc::Sequence Layout;
  std::vector<bool> Changes; // per array of Layout
  // What the encoder gets: the static arrays with values, the changing ones described.
  twc::Sequence Final;
  std::unique_ptr<twc::RatePlan> Plan;
  std::unique_ptr<twc::StreamEncoder> Encoder;
  twc::StreamEncoder::Result Result;
  bool Encoded = false;

  std::unique_ptr<twc::FileDecoder> Written;
  twc::Sequence Chunk; // the steps of the segment being measured
  std::size_t Segment = 0;
  twc::ErrorAccumulator Errors;
  twc::ErrorStats Stats;

  twc::OutlierReport Outliers;

  Pass Current() const { return this->Passes[this->PassIndex]; }

  /// `one` (one step) against step 0: the same mesh and arrays; in the
  /// precision of step 0 (a float step in a double sequence is widened).
  void Check(twc::Sequence& one, std::size_t k, double t) const
  {
    std::string where = stepName(k, t);
    where[0] = 'T';
    const std::string same = "; TWC needs the same points and cells at every time step.";
    if (one.kind != this->Layout.kind)
    {
      throw twc::Error(where + " is " +
        (one.kind == twc::DatasetKind::PolyData ? "polydata" : "an unstructured grid") +
        " but time step 0 is " +
        (this->Layout.kind == twc::DatasetKind::PolyData ? "polydata" : "an unstructured grid") +
        same);
    }
    if (one.numPoints != this->Layout.numPoints)
    {
      throw twc::Error(where + " has " + std::to_string(one.numPoints) + " points but time step 0 has " +
        std::to_string(this->Layout.numPoints) + same);
    }
    if (!(one.cells == this->Layout.cells))
    {
      throw twc::Error(where + " has different cells from time step 0" + same);
    }
    if (one.scalar != this->Layout.scalar)
    {
      if (this->Layout.scalar == twc::ScalarKind::Float64)
      {
        one.points64.assign(one.points32.begin(), one.points32.end());
        one.points32 = std::vector<float>();
        one.scalar = twc::ScalarKind::Float64;
      }
      else
      {
        throw twc::Error(where + " has double coordinates where time step 0 has float ones: "
                                 "a sequence this long is written a step at a time and must keep "
                                 "the precision of its first step.");
      }
    }
    for (const twc::DataArray& want : this->Layout.arrays)
    {
      const char* kind = want.association == twc::DataArray::Association::Point ? "point" : "cell";
      const auto it = std::find_if(one.arrays.begin(), one.arrays.end(),
        [&want](const twc::DataArray& a)
        { return a.name == want.name && a.association == want.association; });
      if (it == one.arrays.end())
      {
        throw twc::Error(where + " has no " + kind + " array '" + want.name +
          "' but time step 0 has; TWC needs the same data arrays at every time step.");
      }
      if (it->vtkType != want.vtkType || it->components != want.components ||
        it->values.size() != want.values.size())
      {
        throw twc::Error(where + " has the " + kind + " array '" + want.name +
          "' with another type, number of components or size than time step 0; TWC needs the "
          "same data arrays at every time step.");
      }
    }
  }

  /// The values of Layout's array i in `one` (checked to be there).
  static const twc::DataArray& ArrayOf(const twc::Sequence& one, const twc::DataArray& want)
  {
    return *std::find_if(one.arrays.begin(), one.arrays.end(), [&want](const twc::DataArray& a)
      { return a.name == want.name && a.association == want.association; });
  }

  /// Adds the outliers of step k to the report.
  void AddOutliers(const twc::Sequence& one, std::size_t k)
  {
    twc::OutlierReport r = twc::findOutliers(one);
    if (r.empty())
    {
      return;
    }
    for (twc::Outlier& o : r.outliers)
    {
      o.frame = k;
    }
    if (this->Outliers.empty() || r.outliers.front().extents > this->Outliers.outliers.front().extents)
    {
      this->Outliers.extent = r.extent;
    }
    this->Outliers.count += r.count;
    this->Outliers.outliers.insert(this->Outliers.outliers.end(), r.outliers.begin(), r.outliers.end());
    std::stable_sort(this->Outliers.outliers.begin(), this->Outliers.outliers.end(),
      [](const twc::Outlier& a, const twc::Outlier& b) { return a.extents > b.extents; });
    if (this->Outliers.outliers.size() > 5)
    {
      this->Outliers.outliers.resize(5);
    }
  }

  /// The layout the encoder gets, once the first pass found which arrays change.
  void MakeFinal()
  {
    this->Final = this->Layout;
    this->Final.arrays.clear();
    for (std::size_t i = 0; i < this->Layout.arrays.size(); ++i)
    {
      twc::DataArray a = this->Layout.arrays[i];
      a.timeVarying = this->Changes[i];
      if (a.timeVarying && this->Selection == twc::ArraySelection::Static)
      {
        continue;
      }
      if (a.timeVarying)
      {
        a.values.clear();
      }
      this->Final.arrays.push_back(std::move(a));
    }
  }

  bool AnyChange() const { return std::find(this->Changes.begin(), this->Changes.end(), true) != this->Changes.end(); }
};

} // namespace

class vtkTWCWriter::vtkInternals
{
public:
  explicit vtkInternals(vtkAlgorithm* owner)
    : Gather(owner, "The TWC writer")
  {
  }
  vtkTWCTemporalGather Gather;
  std::unique_ptr<StreamedWrite> Stream;
  std::vector<std::pair<std::string, std::string>> FieldBounds; ///< SetFieldBound's, in order
};

vtkStandardNewMacro(vtkTWCWriter);

vtkTWCWriter::vtkTWCWriter()
  : SegmentLength(DefaultSegmentLength)
  , Internals(new vtkInternals(this))
{
}

vtkTWCWriter::~vtkTWCWriter()
{
  this->SetFileName(nullptr);
  this->SetDefaultFieldBound(nullptr);
  delete this->Internals;
}

void vtkTWCWriter::SetFieldBound(const char* name, const char* bound)
{
  if (!name || !bound)
    return;
  for (auto& [n, b] : this->Internals->FieldBounds)
    if (n == name)
    {
      if (b != bound)
      {
        b = bound;
        this->Modified();
      }
      return;
    }
  this->Internals->FieldBounds.emplace_back(name, bound);
  this->Modified();
}

void vtkTWCWriter::ClearFieldBounds()
{
  if (!this->Internals->FieldBounds.empty())
  {
    this->Internals->FieldBounds.clear();
    this->Modified();
  }
}

namespace
{
/// The writer's field bounds in the encoder options (twc::Error for a bad one).
void setFieldOptions(twc::EncoderOptions& options,
  const std::vector<std::pair<std::string, std::string>>& bounds, const char* others)
{
  const auto parse = [](const std::string& name, const std::string& text) {
    try
    {
      return twc::FieldBound::parse(text);
    }
    catch (const twc::Error& e)
    {
      throw twc::Error("the field bound of " + name + ": " + e.what());
    }
  };
  for (const auto& [name, bound] : bounds)
    options.fieldBounds.emplace_back(name, parse("'" + name + "'", bound));
  if (others && *others)
    options.otherFields = parse("the other arrays", others);
}
}

int vtkTWCWriter::FillInputPortInformation(int, vtkInformation* info)
{
  // Point sets and composite datasets of them (the gather joins the blocks),
  // handed over whole by vtkCompositeDataPipeline; another type is refused
  // by the gather in words (DeclareInputTypes says why the port is open).
  vtkTWCTemporalGather::DeclareInputTypes(info);
  return 1;
}

vtkTypeBool vtkTWCWriter::ProcessRequest(
  vtkInformation* request, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  // vtkWriter answers only REQUEST_DATA; a writer that walks through time
  // must also see the information and update-extent passes (as
  // vtkExodusIIWriter does).
  if (request->Has(vtkDemandDrivenPipeline::REQUEST_INFORMATION()))
  {
    return this->RequestInformation(request, inputVector, outputVector);
  }
  if (request->Has(vtkStreamingDemandDrivenPipeline::REQUEST_UPDATE_EXTENT()))
  {
    return this->RequestUpdateExtent(request, inputVector, outputVector);
  }
  if (request->Has(vtkDemandDrivenPipeline::REQUEST_DATA()))
  {
    int result = 0;
    twc::runWithThreads(
      this->NumberOfThreads, [&] { result = this->RequestData(request, inputVector, outputVector); });
    return result;
  }
  return this->Superclass::ProcessRequest(request, inputVector, outputVector);
}

int vtkTWCWriter::RequestInformation(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector*)
{
  vtkTWCTemporalGather& gather = this->Internals->Gather;
  gather.RequestInformation(inputVector);
  // Steps for more than one segment (a remainder under half a segment joins
  // the last, so up to 1.5 SegmentLength make one): streamed, whatever was
  // left of an earlier write dropped. One segment is gathered: the same file
  // as StreamEncoder would write, in one pass over the input.
  const bool segmented = this->SegmentLength > 0 &&
    twc::splitSegments(gather.GetNumberOfSteps(), static_cast<std::size_t>(this->SegmentLength), 1)
        .size() > 1;
  // Streaming costs some quality (the targets are met through a plan from
  // a first reading, not by a search over the whole file): a sequence that
  // fits in memory is gathered unless streaming is asked for. Its size is
  // estimated from the input's points now (the data of the last update).
  // Under MPI each rank's piece is held whole (twcVTKParallel.h).
  bool streamed = segmented && this->Streaming != STREAMING_NEVER && !twc::parallelPeers();
  if (streamed && this->Streaming == STREAMING_AUTOMATIC)
  {
    vtkInformation* inInfo = inputVector[0]->GetInformationObject(0);
    auto* points = vtkPointSet::SafeDownCast(inInfo ? inInfo->Get(vtkDataObject::DATA_OBJECT()) : nullptr);
    if (points && points->GetPoints() && points->GetNumberOfPoints() > 0)
    {
      // Held whole, the encoder takes about five times the raw coordinates.
      const double raw = 3.0 * static_cast<double>(points->GetNumberOfPoints()) *
        static_cast<double>(gather.GetNumberOfSteps()) *
        static_cast<double>(points->GetPoints()->GetData()->GetDataTypeSize());
      streamed = 5 * raw > static_cast<double>(twc::defaultMemoryLimit());
    }
  }
  gather.SetStreaming(streamed);
  this->Internals->Stream.reset();
  return 1;
}

int vtkTWCWriter::RequestUpdateExtent(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector*)
{
  this->Internals->Gather.RequestUpdateExtent(inputVector);
  if (vtkMultiProcessController* peers = twc::parallelPeers())
  {
    // Each rank writes the piece of the dataset it holds.
    vtkInformation* inInfo = inputVector[0]->GetInformationObject(0);
    inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER(), peers->GetLocalProcessId());
    inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES(), peers->GetNumberOfProcesses());
  }
  return 1;
}

int vtkTWCWriter::RequestData(
  vtkInformation* request, vtkInformationVector** inputVector, vtkInformationVector*)
{
  if (!this->FileName || !*this->FileName)
  {
    vtkErrorMacro(<< "Give the writer a file name (FileName) before writing.");
    this->SetErrorCode(vtkErrorCode::NoFileNameError);
    this->Internals->Gather.Stop(request);
    this->Internals->Stream.reset();
    return 0;
  }
  return this->Internals->Gather.GetStreaming() ? this->WriteStreamed(request, inputVector)
                                                : this->WriteGathered(request, inputVector);
}

namespace
{
twc::EncoderOptions encoderOptions(int wavelet, int levels, int mode, double rate, double kgError,
  double maxError, double step, int bandCoder)
{
  twc::EncoderOptions options;
  options.scheme = static_cast<twc::WaveletScheme>(wavelet);
  options.bandCoder =
    bandCoder == vtkTWCWriter::BAND_CODER_BINARY ? twc::BandCoder::Binary : twc::BandCoder::Grouped;
  options.levels = levels < 0 ? -1 : levels;
  options.autoLevels = levels == vtkTWCWriter::LEVELS_AUTO;
  twc::vtk::setTarget(options, mode, rate, kgError, maxError, step);
  return options;
}
}

int vtkTWCWriter::WriteGathered(vtkInformation* request, vtkInformationVector** inputVector)
{
  this->SetErrorCode(vtkErrorCode::NoError);
  vtkTWCTemporalGather& gather = this->Internals->Gather;
  switch (gather.RequestData(request, inputVector))
  {
    case vtkTWCTemporalGather::Failed:
      vtkErrorMacro(<< gather.GetError());
      this->SetErrorCode(vtkErrorCode::UnknownError);
      return 0;
    case vtkTWCTemporalGather::Continue:
      gather.ReportProgress(0.5 * gather.GetProgress());
      return 1;
    case vtkTWCTemporalGather::Ready:
    case vtkTWCTemporalGather::Step: // not streaming: does not happen
      break;
  }
  vtkTWCTemporalGather::ProgressScope progress(gather);

  if (vtkMultiProcessController* peers = twc::parallelPeers())
  {
    const int ok = this->WriteParallel(peers);
    gather.Release();
    return ok;
  }
  int ok = 1;
  try
  {
    std::vector<vtkDataObject*> frames;
    for (std::size_t k = 0; k < gather.GetNumberOfSteps(); ++k)
    {
      frames.push_back(gather.GetFrame(0, k));
    }
    twc::Sequence seq = twc::fromVTKDatasets(twc::vtk::pointSets(frames), gather.GetTimeSteps());
    seq.blocks = gather.GetBlocks(0); // a composite input's leaves (the frames are joined)
    seq.keepArrays(static_cast<twc::ArraySelection>(std::clamp(this->Arrays, 0, 2)));
    // A point far outside the others costs every other point its precision:
    // said, as twc encode says it, and the file is still written.
    const twc::OutlierReport outliers = twc::findOutliers(seq);
    if (!outliers.empty())
    {
      vtkWarningMacro(<< outliers.describe());
    }
    twc::EncoderOptions options = encoderOptions(this->Wavelet, this->Levels, this->TargetMode,
      this->Rate, this->KGError, this->MaxError, this->Step, this->BandCoder);
    options.segmentFrames = static_cast<std::size_t>(this->SegmentLength);
    setFieldOptions(options, this->Internals->FieldBounds, this->DefaultFieldBound);
    // Reading the steps is the first half; encoding most of the rest, and
    // decoding the file to measure it the last tenth.
    const double encodeShare = this->MeasureErrors ? 0.4 : 0.5;
    options.progress = [&gather, encodeShare](double f)
    { gather.ReportProgress(0.5 + encodeShare * f); };
    const twc::EncodeResult result = twc::encode(seq, options);
    twc::writeFileAtomically(this->FileName, result.bytes);
    this->WrittenRate = result.bitsPerVertexPerFrame();
    this->WrittenBytes = static_cast<vtkIdType>(result.bytes.size());
    this->WrittenKGError = -1;
    this->WrittenMaxError = -1;
    this->WrittenSegments = static_cast<int>(
      twc::FileDecoder(result.bytes.data(), result.bytes.size(), twc::NoMemoryLimit).numSegments());
    this->InputPasses = 1;
    if (this->MeasureErrors)
    {
      // The errors of what a reader of this file will see: the bytes just
      // written decoded, as `twc compare` does, not the encoder's estimate.
      const twc::DecodeResult decoded = twc::decode(result.bytes.data(), result.bytes.size());
      const twc::ErrorStats stats = twc::compareSequences(seq, decoded.sequence);
      this->WrittenKGError = stats.kgError;
      this->WrittenMaxError = stats.maxError;
      gather.ReportProgress(1.0);
    }
    this->ReportWritten(seq.numPoints, seq.numFrames, result.header.levels);
  }
  catch (const std::exception& e) // twc::Error in words; also std::bad_alloc on huge inputs
  {
    vtkErrorMacro(<< "Cannot write " << this->FileName << ": " << e.what());
    this->SetErrorCode(vtkErrorCode::UnknownError);
    ok = 0;
  }
  // The steps are not kept: a writer is used once, and holding a copy of the
  // whole sequence until it is deleted would double the memory it needs.
  gather.Release();
  return ok;
}

int vtkTWCWriter::WriteParallel(vtkMultiProcessController* peers)
{
  vtkTWCTemporalGather& gather = this->Internals->Gather;
  twc::EncoderOptions options = encoderOptions(this->Wavelet, this->Levels, this->TargetMode,
    this->Rate, this->KGError, this->MaxError, this->Step, this->BandCoder);
  options.segmentFrames = static_cast<std::size_t>(this->SegmentLength);
  setFieldOptions(options, this->Internals->FieldBounds, this->DefaultFieldBound);
  options.progress = [&gather](double f) { gather.ReportProgress(0.5 + 0.45 * f); };
  const auto local = [&]() -> std::optional<twc::LocalPiece> {
    std::vector<vtkDataObject*> frames;
    for (std::size_t k = 0; k < gather.GetNumberOfSteps(); ++k)
    {
      frames.push_back(gather.GetFrame(0, k));
    }
    const std::vector<vtkPointSet*> points = twc::vtk::pointSets(frames);
    if (twc::vtk::allEmpty(points))
    {
      return std::nullopt; // a rank without a piece
    }
    twc::LocalPiece piece;
    piece.sequence = twc::fromVTKDatasets(points, gather.GetTimeSteps());
    piece.sequence.blocks = gather.GetBlocks(0);
    piece.sequence.keepArrays(static_cast<twc::ArraySelection>(std::clamp(this->Arrays, 0, 2)));
    // Global ids (of the first step: the points and cells do not change)
    // let a reader merge the ranks' pieces into one dataset again.
    piece.pointIds = twc::globalIdsOf(points[0]->GetPointData()->GetGlobalIds(), points[0]->GetNumberOfPoints());
    piece.cellIds = twc::globalIdsOf(points[0]->GetCellData()->GetGlobalIds(), points[0]->GetNumberOfCells());
    return piece;
  };
  try
  {
    const twc::ParallelWriteResult r = twc::writeParallel(
      peers, local, gather.GetNumberOfSteps(), options, this->FileName, this->MeasureErrors != 0);
    this->WrittenRate = r.rate;
    this->WrittenBytes = static_cast<vtkIdType>(r.fileBytes);
    this->WrittenKGError = r.kgError;
    this->WrittenMaxError = r.maxError;
    this->WrittenSegments = r.segments;
    this->InputPasses = 1;
    this->WrittenPieces = static_cast<int>(r.pieces);
    if (peers->GetLocalProcessId() == 0 && r.pieces > 1 && !r.merged)
    {
      vtkWarningMacro(<< this->FileName << ": " << r.unmerged << " (decoded, the points on the cuts "
                      << "between the ranks come once per piece).");
    }
    if (peers->GetLocalProcessId() == 0)
    {
      this->ReportWritten(static_cast<std::size_t>(r.points), gather.GetNumberOfSteps(), r.levels);
    }
    gather.ReportProgress(1.0);
  }
  catch (const std::exception& e)
  {
    vtkErrorMacro(<< "Cannot write " << this->FileName << ": " << e.what());
    this->SetErrorCode(vtkErrorCode::UnknownError);
    return 0;
  }
  return 1;
}

int vtkTWCWriter::WriteStreamed(vtkInformation* request, vtkInformationVector** inputVector)
{
  vtkTWCTemporalGather& gather = this->Internals->Gather;
  std::unique_ptr<StreamedWrite>& stream = this->Internals->Stream;
  switch (gather.RequestData(request, inputVector))
  {
    case vtkTWCTemporalGather::Failed:
      vtkErrorMacro(<< gather.GetError());
      this->SetErrorCode(vtkErrorCode::UnknownError);
      stream.reset();
      gather.EndProgress();
      return 0;
    case vtkTWCTemporalGather::Continue: // the same step asked again
      return 1;
    case vtkTWCTemporalGather::Ready: // not streaming: does not happen
    case vtkTWCTemporalGather::Step:
      break;
  }
  const std::size_t k = gather.GetCurrentStep();
  const double t = gather.GetTimeSteps()[k];
  try
  {
    if (gather.GetPass() == 1 && k == 0)
    {
      // A new write: the passes it needs.
      this->SetErrorCode(vtkErrorCode::NoError);
      stream = std::make_unique<StreamedWrite>();
      StreamedWrite& s = *stream;
      s.Steps = gather.GetNumberOfSteps();
      s.Selection = static_cast<twc::ArraySelection>(std::clamp(this->Arrays, 0, 2));
      s.KeepArrays = s.Selection != twc::ArraySelection::None;
      s.Options = encoderOptions(this->Wavelet, this->Levels, this->TargetMode, this->Rate,
        this->KGError, this->MaxError, this->Step, this->BandCoder);
      s.Options.segmentFrames = static_cast<std::size_t>(this->SegmentLength);
      setFieldOptions(s.Options, this->Internals->FieldBounds, this->DefaultFieldBound);
    }
    if (!stream)
    {
      throw twc::Error("the time steps came in out of order (the write was interrupted); write again.");
    }
    StreamedWrite& s = *stream;
    vtkPointSet* frame = vtkPointSet::SafeDownCast(gather.GetCurrentFrame(0));
    twc::Sequence one;
    try
    {
      one = twc::fromVTKDatasets({ frame }, { t });
      one.blocks = gather.GetBlocks(0);
    }
    catch (const twc::Error& e)
    {
      throw twc::Error(stepName(k, t) + ": " + e.what());
    }
    if (!s.KeepArrays)
    {
      one.arrays.clear();
    }
    if (s.Passes.empty())
    {
      // Step 0 of the first pass sets the mesh and the arrays.
      s.Layout = one;
      s.Changes.assign(s.Layout.arrays.size(), false);
      const bool planned = s.Options.control == twc::RateControl::Rate ||
        s.Options.control == twc::RateControl::KGError;
      if (planned || !s.Layout.arrays.empty())
      {
        s.Passes.push_back(StreamedWrite::Scan);
        if (planned)
        {
          // Every array as if static: right unless one changes, which only
          // a rate target needs to know before planning (its bytes count).
          s.Plan = std::make_unique<twc::RatePlan>(s.Layout, s.Options);
        }
      }
      else
      {
        s.MakeFinal();
      }
      s.Passes.push_back(StreamedWrite::Encode);
      if (this->MeasureErrors)
      {
        s.Passes.push_back(StreamedWrite::Measure);
      }
    }
    s.Check(one, k, t);
    if (s.PassIndex == 0)
    {
      s.AddOutliers(one, k);
    }

    const bool last = gather.IsLastStep();
    switch (s.Current())
    {
      case StreamedWrite::Scan:
        for (std::size_t i = 0; i < s.Layout.arrays.size(); ++i)
        {
          const std::vector<std::uint8_t>& first = s.Layout.arrays[i].values;
          const std::vector<std::uint8_t>& now = StreamedWrite::ArrayOf(one, s.Layout.arrays[i]).values;
          s.Changes[i] = s.Changes[i] || !std::equal(first.begin(), first.end(), now.begin());
        }
        if (s.Plan)
        {
          s.Plan->addFrames(one);
        }
        if (last)
        {
          s.MakeFinal();
          if (s.Plan && s.Options.control == twc::RateControl::Rate && s.AnyChange())
          {
            // The plan counted the changing arrays once: planned again with
            // their bytes in every segment.
            s.Plan = std::make_unique<twc::RatePlan>(s.Final, s.Options);
            s.Passes.insert(s.Passes.begin() + 1, StreamedWrite::Replan);
          }
          else if (s.Plan)
          {
            s.Plan->finish();
          }
        }
        break;
      case StreamedWrite::Replan:
        s.Plan->addFrames(one);
        if (last)
        {
          s.Plan->finish();
        }
        break;
      case StreamedWrite::Encode:
        if (k == 0)
        {
          if (!s.Outliers.empty())
          {
            // Said once, before the coding, as twc encode says it; the file is still written.
            vtkWarningMacro(<< s.Outliers.describe());
          }
          s.Encoder = std::make_unique<twc::StreamEncoder>(this->FileName, s.Final, s.Options, s.Plan.get());
        }
        for (const twc::DataArray& a : s.Final.arrays)
        {
          if (!a.timeVarying && !(StreamedWrite::ArrayOf(one, a).values == a.values))
          {
            throw twc::Error("the array '" + a.name + "' of " + stepName(k, t) +
              " differs from what the first reading of the steps gave: the input must give the "
              "same data each time it is asked for a step.");
          }
        }
        s.Encoder->addFrames(one);
        if (last)
        {
          s.Result = s.Encoder->finish();
          s.Encoder.reset();
          s.Plan.reset();
          s.Encoded = true;
        }
        break;
      case StreamedWrite::Measure:
        if (k == 0)
        {
          s.Written = std::make_unique<twc::FileDecoder>(this->FileName);
          s.Chunk.kind = s.Layout.kind;
          s.Chunk.scalar = s.Layout.scalar;
          s.Chunk.numPoints = s.Layout.numPoints;
        }
        {
          twc::Sequence& c = s.Chunk;
          c.times.push_back(t);
          ++c.numFrames;
          twc::visitPoints(c, [&one](auto& p) {
            using Real = typename std::decay_t<decltype(p)>::value_type;
            const std::vector<Real>& src = twc::pointsOf<Real>(one);
            p.insert(p.end(), src.begin(), src.end());
          });
          if (s.Segment >= s.Written->numSegments())
          {
            throw twc::Error("the file written holds fewer time steps than the input.");
          }
          const twc::SegmentSpan& span = s.Written->segment(s.Segment);
          if (c.numFrames == span.frames)
          {
            const twc::DecodeResult d = s.Written->decodeFrames(span.first, span.first + span.frames);
            s.Errors.add(c, d.sequence);
            c.times.clear();
            c.points32.clear();
            c.points64.clear();
            c.numFrames = 0;
            ++s.Segment;
          }
        }
        if (last)
        {
          s.Stats = s.Errors.result();
          s.Written.reset();
        }
        break;
    }
    const double passes = static_cast<double>(s.Passes.size());
    gather.ReportProgress((s.PassIndex + (k + 1.0) / s.Steps) / passes);
    if (!last)
    {
      return 1;
    }
    if (++s.PassIndex < s.Passes.size())
    {
      gather.Rewind(request);
      return 1;
    }
    // Every pass done.
    this->WrittenBytes = static_cast<vtkIdType>(s.Result.fileBytes);
    this->WrittenRate = s.Result.bitsPerVertexPerFrame();
    this->WrittenKGError = this->MeasureErrors ? s.Stats.kgError : -1;
    this->WrittenMaxError = this->MeasureErrors ? s.Stats.maxError : -1;
    this->WrittenSegments = static_cast<int>(s.Result.segments);
    this->InputPasses = static_cast<int>(s.Passes.size());
    this->ReportWritten(s.Layout.numPoints, s.Steps, s.Result.header.levels);
    gather.ReportProgress(1.0);
  }
  catch (const std::exception& e) // twc::Error in words; also std::bad_alloc on huge inputs
  {
    vtkErrorMacro(<< "Cannot write " << this->FileName << ": " << e.what());
    this->SetErrorCode(vtkErrorCode::UnknownError);
    gather.Stop(request);
    stream.reset(); // an unfinished StreamEncoder removes its temporary file
    gather.EndProgress();
    return 0;
  }
  stream.reset();
  gather.Release();
  gather.EndProgress();
  return 1;
}

void vtkTWCWriter::ReportWritten(std::size_t numPoints, std::size_t numFrames, int levels)
{
  std::ostringstream message;
  message << "TWC writer: " << this->FileName << ": " << this->WrittenBytes << " bytes, "
          << std::setprecision(6) << this->WrittenRate << " bits per vertex per frame ("
          << numPoints << " points, " << numFrames << " time steps, " << levels << " levels";
  if (this->WrittenPieces > 1)
  {
    message << ", " << this->WrittenPieces << " pieces, one from each rank";
  }
  if (this->WrittenSegments > 1)
  {
    message << ", " << this->WrittenSegments << " segments of " << this->SegmentLength
            << " time steps, streamed in " << this->InputPasses << " passes";
  }
  message << ")";
  if (this->MeasureErrors)
  {
    message << ", KG error " << this->WrittenKGError << " %, maximum error "
            << this->WrittenMaxError;
  }
  message << ".\n";
  vtkOutputWindowDisplayText(message.str().c_str());
}

void vtkTWCWriter::WriteData()
{
  // Everything happens in RequestData, once all the time steps are in.
}

void vtkTWCWriter::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  static const char* const modes[] = { "Step", "Rate", "KGError", "MaxError" };
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
  os << indent << "TargetMode: " << modes[this->TargetMode] << "\n";
  os << indent << "Arrays: " << this->Arrays << "\n";
  os << indent << "DefaultFieldBound: " << (this->DefaultFieldBound ? this->DefaultFieldBound : "lossless") << "\n";
  for (const auto& [name, bound] : this->Internals->FieldBounds)
    os << indent << "FieldBound " << name << ": " << bound << "\n";
  os << indent << "Rate: " << this->Rate << "\n";
  os << indent << "KGError: " << this->KGError << "\n";
  os << indent << "MaxError: " << this->MaxError << "\n";
  os << indent << "Step: " << this->Step << "\n";
  os << indent << "Wavelet: " << this->Wavelet << "\n";
  os << indent << "BandCoder: " << (this->BandCoder == BAND_CODER_BINARY ? "binary" : "grouped") << "\n";
  os << indent << "Levels: " << this->Levels << "\n";
  os << indent << "SegmentLength: " << this->SegmentLength << "\n";
  os << indent << "WrittenRate: " << this->WrittenRate << "\n";
  os << indent << "MeasureErrors: " << this->MeasureErrors << "\n";
  os << indent << "WrittenBytes: " << this->WrittenBytes << "\n";
  os << indent << "WrittenKGError: " << this->WrittenKGError << "\n";
  os << indent << "WrittenMaxError: " << this->WrittenMaxError << "\n";
  os << indent << "WrittenSegments: " << this->WrittenSegments << "\n";
  os << indent << "InputPasses: " << this->InputPasses << "\n";
}
