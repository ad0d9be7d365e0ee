// SPDX-License-Identifier: BSD-3-Clause
#include "vtkTWCReader.h"

#include "vtkTWCThreads.h"

#include "twcCodec.h"
#include "twcDecoder.h"
#include "twcFormat.h"
#include "twcMetrics.h"
#include "twcVTKSequence.h"

#include "vtkCellData.h"
#include "vtkDataObject.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIdTypeArray.h"
#include "vtkIntArray.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPointSet.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkUnstructuredGrid.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <list>
#include <memory>
#include <string>
#include <vector>

class vtkTWCReader::vtkInternals
{
public:
  // The file as last opened: the decoder holds its header, time values,
  // cells, static arrays and segment index (a 1.x file: its bytes, which
  // are small); the segments are read from the disk when decoded.
  std::string Name;
  std::filesystem::file_time_type WriteTime{};
  std::uintmax_t Size = 0;
  std::unique_ptr<twc::FileDecoder> Decoder;
  bool Loaded = false;
  bool Warned = false; // the renumbered-points warning, once per file
  std::size_t ShareCount = 1; // the pieces of the file this rank decodes

  // The steps published for the current detail levels: their time, the
  // stored frame each stands for, the segment that holds it and its index
  // among the frames a decode of that segment gives.
  struct Step
  {
    double Time = 0;
    std::size_t Original = 0;
    std::size_t Segment = 0;
    std::size_t Local = 0;
  };
  std::vector<Step> Steps;
  int StepLevels = -2;
  // A file with a block table: the blocks made from the decoded frames.
  std::unique_ptr<twc::BlockSplitter> Splitter;

  // Decoded segments, the most recently used first, all at CacheLevels.
  struct Segment
  {
    std::size_t Index = 0;
    std::vector<vtkSmartPointer<vtkPointSet>> Frames;
  };
  std::list<Segment> Cache;
  int CacheLevels = -2;
  // The frame whose cells every decoded frame shares (the first decoded).
  vtkSmartPointer<vtkPointSet> CellSource;

  void DropDecoded()
  {
    this->Cache.clear();
    this->CacheLevels = -2;
  }
  void DropFile()
  {
    this->DropDecoded();
    this->Steps.clear();
    this->StepLevels = -2;
    this->CellSource = nullptr;
    this->Splitter.reset();
    this->Decoder.reset();
    this->Loaded = false;
    this->Warned = false;
  }

  /// The steps a decode at `levels` detail levels gives, segment by segment:
  /// those FileDecoder::decodeFrames returns (each segment drops the same
  /// number of levels, as far as it has them).
  void ComputeSteps(int levels)
  {
    if (this->StepLevels == levels)
    {
      return;
    }
    this->Steps.clear();
    const twc::FileDecoder& file = *this->Decoder;
    const int dropped = file.header().levels - levels;
    const std::vector<double>& times = file.times();
    for (std::size_t s = 0; s < file.numSegments(); ++s)
    {
      const twc::SegmentSpan& span = file.segment(s);
      const int kept = std::max(0, span.levels - dropped);
      const int skipped = span.levels - kept;
      const std::size_t n = twc::SubbandLayout(span.frames, span.levels).framesUpToBand(kept);
      for (std::size_t m = 0; m < n; ++m)
      {
        const std::size_t original = span.first + (m << skipped);
        if (original >= times.size())
        {
          break; // a corrupt index: decoding the segment will say so
        }
        this->Steps.push_back(Step{ times[original], original, s, m });
      }
    }
    this->StepLevels = levels;
  }
};

vtkStandardNewMacro(vtkTWCReader);

vtkTypeBool vtkTWCReader::ProcessRequest(
  vtkInformation* request, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  return vtkTWCProcessRequest(request, this->NumberOfThreads,
    [&] { return this->Superclass::ProcessRequest(request, inputVector, outputVector); });
}

vtkTWCReader::vtkTWCReader()
  : Internals(new vtkInternals)
{
  this->SetNumberOfInputPorts(0);
}

vtkTWCReader::~vtkTWCReader()
{
  this->SetFileName(nullptr);
  delete this->Internals;
}

int vtkTWCReader::CanReadFile(const char* fileName)
{
  if (!fileName)
  {
    return 0;
  }
  std::ifstream in(fileName, std::ios::binary);
  char magic[sizeof(twc::format::Magic)];
  if (!in.read(magic, sizeof magic))
  {
    return 0;
  }
  return std::memcmp(magic, twc::format::Magic, sizeof magic) == 0 ? 1 : 0;
}

int vtkTWCReader::GetNumberOfCachedSegments() const
{
  return static_cast<int>(this->Internals->Cache.size());
}

int vtkTWCReader::FillOutputPortInformation(int, vtkInformation* info)
{
  // A polydata, an unstructured grid, or a multiblock of them for a file
  // with a block table: RequestDataObject makes the one the file holds.
  info->Set(vtkDataObject::DATA_TYPE_NAME(), "vtkDataObject");
  return 1;
}

bool vtkTWCReader::LoadFile()
{
  vtkInternals& internals = *this->Internals;
  if (!this->FileName || !*this->FileName)
  {
    vtkErrorMacro(<< "Give the reader a file name (FileName) first.");
    return false;
  }
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_time_type writeTime = fs::last_write_time(this->FileName, ec);
  const std::uintmax_t size = ec ? 0 : fs::file_size(this->FileName, ec);
  if (ec)
  {
    vtkErrorMacro(<< "Cannot open " << this->FileName << ": " << ec.message() << ".");
    return false;
  }
  if (internals.Loaded && internals.Name == this->FileName && internals.WriteTime == writeTime &&
    internals.Size == size)
  {
    return true;
  }
  internals.DropFile();
  try
  {
    // Of a file of pieces, the first only: enough for the time steps and the
    // levels; RequestData opens the share of the piece asked for.
    internals.Decoder = std::make_unique<twc::FileDecoder>(this->FileName, 0, twc::PieceRange{ 0, 1 });
  }
  catch (const std::exception& e) // twc::Error in words; also std::bad_alloc on huge inputs
  {
    vtkErrorMacro(<< "Cannot read " << this->FileName << ": " << e.what());
    internals.DropFile();
    return false;
  }
  internals.Name = this->FileName;
  internals.WriteTime = writeTime;
  internals.Size = size;
  internals.Loaded = true;
  const twc::FileDecoder& file = *internals.Decoder;
  const twc::Header& h = file.header();
  this->NumberOfLevels = h.levels;
  this->NumberOfStoredFrames = static_cast<vtkIdType>(h.numFrames);
  this->NumberOfSegments = static_cast<int>(file.numSegments());
  this->SegmentLength = file.numSegments() > 1 ? static_cast<vtkIdType>(h.segmentFrames) : 0;
  this->FileRate = twc::bitsPerVertexPerFrame(file.fileBytes(), file.datasetPoints(), h.numFrames);
  this->NumberOfFilePieces = static_cast<int>(file.numPieces());
  return true;
}

bool vtkTWCReader::OpenShare(int piece, int numPieces)
{
  // File piece p goes to rank floor(p K / P): rank r takes the pieces
  // [ceil(r P / K), ceil((r + 1) P / K)), all of them in a serial session;
  // with fewer pieces than ranks, the first ranks one each (a file of one
  // piece on rank 0, as ParaView gives a serial reader's data).
  vtkInternals& internals = *this->Internals;
  const std::size_t P = internals.Decoder->numPieces();
  const std::size_t K = static_cast<std::size_t>(std::max(1, numPieces));
  const std::size_t r = static_cast<std::size_t>(std::max(0, std::min(piece, numPieces - 1)));
  const auto start = [&](std::size_t rank) { return (rank * P + K - 1) / K; };
  const twc::PieceRange share{ start(r), start(r + 1) - start(r) };
  internals.ShareCount = share.count;
  const twc::PieceRange opened = internals.Decoder->openedPieces();
  if (share.count == 0 || (opened.first == share.first && opened.count == share.count))
  {
    return true;
  }
  try
  {
    internals.Decoder = std::make_unique<twc::FileDecoder>(this->FileName, 0, share);
  }
  catch (const std::exception& e)
  {
    vtkErrorMacro(<< "Cannot read " << this->FileName << ": " << e.what());
    internals.DropFile();
    return false;
  }
  internals.DropDecoded();
  internals.CellSource = nullptr;
  return true;
}

namespace
{
/// `ids` as a VTK id array named `name`, or null when empty.
vtkSmartPointer<vtkIdTypeArray> idArray(const char* name, const std::vector<std::uint64_t>& ids)
{
  if (ids.empty())
    return nullptr;
  auto a = vtkSmartPointer<vtkIdTypeArray>::New();
  a->SetName(name);
  a->SetNumberOfTuples(static_cast<vtkIdType>(ids.size()));
  for (std::size_t i = 0; i < ids.size(); ++i)
    a->SetValue(static_cast<vtkIdType>(i), static_cast<vtkIdType>(ids[i]));
  return a;
}

/// The detail levels a decode uses for the property value `requested`.
int effectiveLevels(int requested, int fileLevels)
{
  return requested < 0 || requested > fileLevels ? fileLevels : requested;
}
}

int vtkTWCReader::RequestDataObject(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  if (!this->LoadFile())
  {
    return 0;
  }
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  const bool polyData = this->Internals->Decoder->header().kind == twc::DatasetKind::PolyData;
  // A file with a block table (a composite input) gives a multiblock of the
  // same structure and names; one without gives the dataset, as before.
  const bool blocks = !this->Internals->Decoder->blocks().empty();
  vtkDataObject* output = vtkDataObject::GetData(outInfo);
  if (!output ||
    (blocks ? !vtkMultiBlockDataSet::SafeDownCast(output)
            : polyData ? !vtkPolyData::SafeDownCast(output)
                       : !vtkUnstructuredGrid::SafeDownCast(output)))
  {
    vtkSmartPointer<vtkDataObject> created;
    if (blocks)
    {
      created = vtkSmartPointer<vtkMultiBlockDataSet>::New();
    }
    else if (polyData)
    {
      created = vtkSmartPointer<vtkPolyData>::New();
    }
    else
    {
      created = vtkSmartPointer<vtkUnstructuredGrid>::New();
    }
    outInfo->Set(vtkDataObject::DATA_OBJECT(), created);
  }
  return 1;
}

int vtkTWCReader::RequestInformation(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  if (!this->LoadFile())
  {
    return 0;
  }
  // The time values of the frames a decode at this many levels keeps: in
  // each segment, frame m stands for its stored frame m 2^(levels dropped)
  // (FileDecoder::decodeFrames's originalFrames).
  vtkInternals& internals = *this->Internals;
  internals.ComputeSteps(effectiveLevels(this->DetailLevels, this->NumberOfLevels));
  std::vector<double> times;
  times.reserve(internals.Steps.size());
  for (const vtkInternals::Step& step : internals.Steps)
  {
    times.push_back(step.Time);
  }
  if (times.empty())
  {
    // The header check refuses a file of 0 frames; this keeps front() below safe.
    vtkErrorMacro(<< this->FileName << " holds no time steps.");
    return 0;
  }
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  outInfo->Set(vtkStreamingDemandDrivenPipeline::TIME_STEPS(), times.data(),
    static_cast<int>(times.size()));
  const double range[2] = { times.front(), times.back() };
  outInfo->Set(vtkStreamingDemandDrivenPipeline::TIME_RANGE(), range, 2);
  // Each rank decodes its share of a file's pieces (a file of one piece:
  // rank 0 all of it, the others nothing).
  outInfo->Set(vtkAlgorithm::CAN_HANDLE_PIECE_REQUEST(), 1);
  return 1;
}

int vtkTWCReader::RequestData(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  vtkInternals& internals = *this->Internals;
  if (!internals.Loaded && !this->LoadFile())
  {
    return 0;
  }
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  const int piece = outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER())
    ? outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER())
    : 0;
  const int numPieces = outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES())
    ? outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES())
    : 1;
  if (!this->OpenShare(piece, numPieces))
  {
    return 0;
  }
  const twc::FileDecoder& file = *internals.Decoder;
  const int levels = effectiveLevels(this->DetailLevels, file.header().levels);
  internals.ComputeSteps(levels);
  const std::vector<vtkInternals::Step>& steps = internals.Steps;
  if (steps.empty())
  {
    vtkErrorMacro(<< this->FileName << " holds no time steps.");
    return 0;
  }
  if (internals.CacheLevels != levels)
  {
    internals.DropDecoded();
    internals.CacheLevels = levels;
  }

  // The step nearest the time asked; the first when no time is asked (a
  // plain Update()), the first or the last for times out of range or NaN.
  std::size_t k = 0;
  if (outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP()))
  {
    const double t = outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP());
    const auto above = std::lower_bound(steps.begin(), steps.end(), t,
      [](const vtkInternals::Step& s, double value) { return s.Time < value; });
    if (above == steps.end())
    {
      k = steps.size() - 1;
    }
    else if (above != steps.begin())
    {
      k = static_cast<std::size_t>(above - steps.begin());
      if (std::abs(t - steps[k - 1].Time) <= std::abs(steps[k].Time - t))
      {
        --k;
      }
    }
  }
  const vtkInternals::Step step = steps[k];
  if (internals.ShareCount == 0)
  {
    // A rank without a piece: an empty dataset of the file's kind, at the
    // time asked, as ParaView's readers give.
    vtkDataObject* output = vtkDataObject::GetData(outInfo);
    if (output)
    {
      output->Initialize();
      const std::vector<twc::Block>& blocks = file.blocks();
      if (!blocks.empty())
      {
        // A composite file: the tree every rank has, its leaves empty.
        std::vector<vtkSmartPointer<vtkPointSet>> leaves;
        for (const twc::Block& b : blocks)
          leaves.push_back(b.kind == twc::DatasetKind::PolyData
              ? vtkSmartPointer<vtkPointSet>(vtkSmartPointer<vtkPolyData>::New())
              : vtkSmartPointer<vtkPointSet>(vtkSmartPointer<vtkUnstructuredGrid>::New()));
        output->ShallowCopy(twc::assembleBlocks(leaves, blocks));
      }
      output->GetInformation()->Set(vtkDataObject::DATA_TIME_STEP(), step.Time);
    }
    return 1;
  }

  // The segment that holds it: from the cache (moved to the front), or decoded.
  auto cached = std::find_if(internals.Cache.begin(), internals.Cache.end(),
    [&step](const vtkInternals::Segment& s) { return s.Index == step.Segment; });
  if (cached != internals.Cache.end())
  {
    internals.Cache.splice(internals.Cache.begin(), internals.Cache, cached);
  }
  else
  {
    // Make room first: the segment dropped is freed before the new one is decoded.
    while (!internals.Cache.empty() &&
      static_cast<int>(internals.Cache.size()) >= std::max(1, this->SegmentCacheSize))
    {
      internals.Cache.pop_back();
    }
    this->UpdateProgress(0.05);
    try
    {
      const twc::SegmentSpan& span = file.segment(step.Segment);
      twc::DecoderOptions options;
      options.detailLevels = levels;
      twc::DecodeResult decoded = file.decodeFrames(span.first, span.first + span.frames, options);
      ++this->NumberOfDecodes;
      this->UpdateProgress(0.8);
      std::size_t expected = 0;
      for (const vtkInternals::Step& s : steps)
      {
        expected += s.Segment == step.Segment ? 1 : 0;
      }
      if (decoded.originalFrames.size() != expected || decoded.sequence.numFrames != expected)
      {
        // The decoder gives the frames its index announces; a file that does
        // not must not index past the end below.
        throw twc::Error("time segment " + std::to_string(step.Segment) + " gave " +
          std::to_string(decoded.sequence.numFrames) + " frames where its index announces " +
          std::to_string(expected) + ".");
      }
      const std::vector<twc::DataArray>& arrays = decoded.sequence.arrays;
      if (internals.CellSource &&
        std::none_of(arrays.begin(), arrays.end(), [](const twc::DataArray& a)
          { return a.association == twc::DataArray::Association::Cell; }))
      {
        // The frames take the cells of the segments decoded before: not
        // built again (cell arrays need them to check their size).
        decoded.sequence.cells = twc::CellArray{};
      }
      std::vector<vtkSmartPointer<vtkPointSet>> frames = twc::toVTKDatasets(decoded.sequence);
      // A file with a piece map: the points' and cells' ids in the whole
      // dataset, as VTK's global ids, so that ParaView's filters (ghost
      // cells, Redistribute DataSet) and a parallel write see one dataset.
      vtkSmartPointer<vtkIdTypeArray> pointIds = idArray("GlobalPointIds", file.globalPointIds());
      vtkSmartPointer<vtkIdTypeArray> cellIds = idArray("GlobalCellIds", file.globalCellIds());
      for (const auto& frame : frames)
      {
        if (pointIds && pointIds->GetNumberOfTuples() == frame->GetNumberOfPoints())
          frame->GetPointData()->SetGlobalIds(pointIds);
        if (cellIds && cellIds->GetNumberOfTuples() == frame->GetNumberOfCells())
          frame->GetCellData()->SetGlobalIds(cellIds);
      }
      vtkNew<vtkDoubleArray> rate;
      rate->SetName("TWCRate");
      rate->InsertNextValue(this->FileRate);
      // Files written with renumbered points (twc encode --renumber) do not
      // keep the original point ids: say so where filters can see it.
      vtkNew<vtkIntArray> renumbered;
      renumbered->SetName("TWCRenumbered");
      renumbered->InsertNextValue(decoded.renumbered ? 1 : 0);
      if (decoded.renumbered && !internals.Warned)
      {
        vtkWarningMacro(<< this->FileName << " was written with its points renumbered (twc "
                        << "encode --renumber): point ids differ from the original's.");
        internals.Warned = true;
      }
      if (!internals.CellSource && !frames.empty())
      {
        // The cells of the first frame decoded, without its points and
        // arrays: every frame of every segment is made from it, so that all
        // share the same cell objects (same MTime).
        internals.CellSource.TakeReference(frames[0]->NewInstance());
        internals.CellSource->ShallowCopy(frames[0]);
        internals.CellSource->SetPoints(nullptr);
        internals.CellSource->GetPointData()->Initialize();
        internals.CellSource->GetCellData()->Initialize();
        internals.CellSource->GetFieldData()->Initialize();
      }
      vtkInternals::Segment segment;
      segment.Index = step.Segment;
      for (std::size_t m = 0; m < frames.size(); ++m)
      {
        vtkSmartPointer<vtkPointSet> frame;
        frame.TakeReference(internals.CellSource->NewInstance());
        frame->ShallowCopy(internals.CellSource);
        frame->SetPoints(frames[m]->GetPoints());
        frame->GetPointData()->ShallowCopy(frames[m]->GetPointData());
        frame->GetCellData()->ShallowCopy(frames[m]->GetCellData());
        vtkNew<vtkFieldData> fields; // its own: ShallowCopy shares the source's
        fields->ShallowCopy(frames[m]->GetFieldData());
        vtkNew<vtkIntArray> original;
        original->SetName("TWCOriginalFrame");
        original->InsertNextValue(static_cast<int>(decoded.originalFrames[m]));
        fields->AddArray(rate);
        fields->AddArray(renumbered);
        fields->AddArray(original);
        frame->SetFieldData(fields);
        segment.Frames.push_back(frame);
      }
      frames.clear();
      internals.Cache.push_front(std::move(segment));
    }
    catch (const std::exception& e) // twc::Error in words; also std::bad_alloc on huge inputs
    {
      vtkErrorMacro(<< "Cannot decode " << this->FileName << ": " << e.what());
      internals.DropDecoded();
      return 0;
    }
  }
  // A smaller cache asked since the last decode.
  while (static_cast<int>(internals.Cache.size()) > std::max(1, this->SegmentCacheSize))
  {
    internals.Cache.pop_back();
  }

  const vtkInternals::Segment& segment = internals.Cache.front();
  vtkDataObject* output = vtkDataObject::GetData(outInfo);
  const std::vector<twc::Block>& blocks = file.blocks();
  if (!output || step.Local >= segment.Frames.size() ||
    (blocks.empty() ? output->GetDataObjectType() != segment.Frames[step.Local]->GetDataObjectType()
                    : !vtkMultiBlockDataSet::SafeDownCast(output)))
  {
    // The file was replaced by one of another kind since the output was made.
    vtkErrorMacro(<< this->FileName << " changed while it was open: reload it.");
    return 0;
  }
  if (blocks.empty())
  {
    output->ShallowCopy(segment.Frames[step.Local]);
  }
  else
  {
    try
    {
      // The blocks' cells are made once from the shared cells, and shared
      // by every frame in turn.
      if (!internals.Splitter || internals.Splitter->blocks() != blocks)
        internals.Splitter = std::make_unique<twc::BlockSplitter>(blocks);
      vtkPointSet* flat = segment.Frames[step.Local];
      vtkSmartPointer<vtkDataObject> composite =
        twc::assembleBlocks(internals.Splitter->split(flat), blocks);
      output->ShallowCopy(composite);
      output->GetFieldData()->ShallowCopy(flat->GetFieldData());
    }
    catch (const std::exception& e)
    {
      vtkErrorMacro(<< "Cannot decode " << this->FileName << ": " << e.what());
      return 0;
    }
  }
  output->GetInformation()->Set(vtkDataObject::DATA_TIME_STEP(), step.Time);
  return 1;
}

void vtkTWCReader::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
  os << indent << "DetailLevels: " << this->DetailLevels
     << (this->DetailLevels < 0 ? " (all)" : "") << "\n";
  os << indent << "SegmentCacheSize: " << this->SegmentCacheSize << "\n";
  os << indent << "NumberOfLevels: " << this->NumberOfLevels << "\n";
  os << indent << "NumberOfStoredFrames: " << this->NumberOfStoredFrames << "\n";
  os << indent << "NumberOfSegments: " << this->NumberOfSegments << "\n";
  os << indent << "SegmentLength: " << this->SegmentLength << "\n";
  os << indent << "FileRate: " << this->FileRate << "\n";
  os << indent << "NumberOfDecodes: " << this->NumberOfDecodes << "\n";
}
