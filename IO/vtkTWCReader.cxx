// SPDX-License-Identifier: BSD-3-Clause
#include "vtkTWCReader.h"

#include "twcCodec.h"
#include "twcFormat.h"
#include "twcMetrics.h"
#include "twcVTKSequence.h"

#include "vtkDataObject.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkObjectFactory.h"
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
#include <string>
#include <vector>

class vtkTWCReader::vtkInternals
{
public:
  // The file as last read: its bytes (compressed, small) stay in memory so
  // that decoding later does not read the file again.
  std::string Name;
  std::filesystem::file_time_type WriteTime{};
  std::uintmax_t Size = 0;
  std::vector<std::uint8_t> Bytes;
  twc::FileInfo Info;
  bool Loaded = false;

  // The decoded sequence, one dataset per decoded frame, all sharing their cells.
  std::vector<vtkSmartPointer<vtkPointSet>> Frames;
  std::vector<double> Times;
  int DecodedLevels = -2;

  void DropDecoded()
  {
    this->Frames.clear();
    this->Times.clear();
    this->DecodedLevels = -2;
  }
};

vtkStandardNewMacro(vtkTWCReader);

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

int vtkTWCReader::FillOutputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkDataObject::DATA_TYPE_NAME(), "vtkPointSet");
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
  internals.Loaded = false;
  internals.DropDecoded();
  try
  {
    internals.Bytes = twc::readFileBytes(this->FileName);
    internals.Info = twc::inspect(internals.Bytes.data(), internals.Bytes.size());
  }
  catch (const std::exception& e) // twc::Error in words; also std::bad_alloc on huge inputs
  {
    vtkErrorMacro(<< "Cannot read " << this->FileName << ": " << e.what());
    internals.Bytes.clear();
    return false;
  }
  internals.Name = this->FileName;
  internals.WriteTime = writeTime;
  internals.Size = size;
  internals.Loaded = true;
  const twc::Header& h = internals.Info.header;
  this->NumberOfLevels = h.levels;
  this->NumberOfStoredFrames = static_cast<vtkIdType>(h.numFrames);
  this->FileRate = twc::bitsPerVertexPerFrame(internals.Bytes.size(), h.numPoints, h.numFrames);
  return true;
}

namespace
{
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
  const bool polyData = this->Internals->Info.header.kind == twc::DatasetKind::PolyData;
  vtkDataObject* output = vtkDataObject::GetData(outInfo);
  if (!output || (polyData ? !vtkPolyData::SafeDownCast(output)
                           : !vtkUnstructuredGrid::SafeDownCast(output)))
  {
    vtkSmartPointer<vtkPointSet> created;
    if (polyData)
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
  // The time values of the frames a decode at this many levels keeps:
  // frame m stands for stored frame m 2^(N-k) (twc::decode's originalFrames).
  const twc::FileInfo& info = this->Internals->Info;
  const int N = info.header.levels;
  const int k = effectiveLevels(this->DetailLevels, N);
  const twc::SubbandLayout layout(info.header.numFrames, N);
  std::vector<double> times;
  for (std::size_t m = 0; m < layout.framesUpToBand(k); ++m)
  {
    times.push_back(info.times[m << (N - k)]);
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
  const int levels = effectiveLevels(this->DetailLevels, internals.Info.header.levels);
  if (internals.DecodedLevels != levels)
  {
    internals.DropDecoded();
    this->UpdateProgress(0.05);
    try
    {
      twc::DecoderOptions options;
      options.detailLevels = levels;
      twc::DecodeResult decoded =
        twc::decode(internals.Bytes.data(), internals.Bytes.size(), options);
      ++this->NumberOfDecodes;
      this->UpdateProgress(0.8);
      std::vector<vtkSmartPointer<vtkPointSet>> frames = twc::toVTKDatasets(decoded.sequence);
      vtkNew<vtkDoubleArray> rate;
      rate->SetName("TWCRate");
      rate->InsertNextValue(this->FileRate);
      // Files written with renumbered points (twc encode --renumber) do not
      // keep the original point ids: say so where filters can see it.
      vtkNew<vtkIntArray> renumbered;
      renumbered->SetName("TWCRenumbered");
      renumbered->InsertNextValue(decoded.renumbered ? 1 : 0);
      if (decoded.renumbered)
      {
        vtkWarningMacro(<< this->FileName << " was written with its points renumbered (twc "
                        << "encode --renumber): point ids differ from the original's.");
      }
      for (std::size_t m = 0; m < frames.size(); ++m)
      {
        vtkNew<vtkIntArray> original;
        original->SetName("TWCOriginalFrame");
        original->InsertNextValue(static_cast<int>(decoded.originalFrames[m]));
        frames[m]->GetFieldData()->AddArray(rate);
        frames[m]->GetFieldData()->AddArray(renumbered);
        frames[m]->GetFieldData()->AddArray(original);
      }
      internals.Frames = std::move(frames);
      internals.Times = std::move(decoded.sequence.times);
      internals.DecodedLevels = levels;
    }
    catch (const std::exception& e) // twc::Error in words; also std::bad_alloc on huge inputs
    {
      vtkErrorMacro(<< "Cannot decode " << this->FileName << ": " << e.what());
      internals.DropDecoded();
      return 0;
    }
  }

  if (internals.Frames.empty() || internals.Frames.size() != internals.Times.size())
  {
    // The decoder gives one frame per time value, at least one; a file that
    // does not must not index past the end below.
    vtkErrorMacro(<< "Cannot decode " << this->FileName << ": it gave "
                  << internals.Frames.size() << " frames for " << internals.Times.size()
                  << " time values.");
    internals.DropDecoded();
    return 0;
  }

  // The step nearest the time asked; the first when no time is asked (a
  // plain Update()), the first or the last for times out of range or NaN.
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  std::size_t k = 0;
  if (outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP()))
  {
    const double t = outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP());
    const std::vector<double>& times = internals.Times;
    const auto above = std::lower_bound(times.begin(), times.end(), t);
    if (above == times.end())
    {
      k = times.size() - 1;
    }
    else if (above != times.begin())
    {
      k = static_cast<std::size_t>(above - times.begin());
      if (std::abs(t - times[k - 1]) <= std::abs(times[k] - t))
      {
        --k;
      }
    }
  }
  vtkPointSet* output = vtkPointSet::GetData(outInfo);
  if (!output || output->GetDataObjectType() != internals.Frames[k]->GetDataObjectType())
  {
    // The file was replaced by one of another kind since the output was made.
    vtkErrorMacro(<< this->FileName << " changed while it was open: reload it.");
    return 0;
  }
  output->ShallowCopy(internals.Frames[k]);
  output->GetInformation()->Set(vtkDataObject::DATA_TIME_STEP(), internals.Times[k]);
  return 1;
}

void vtkTWCReader::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
  os << indent << "DetailLevels: " << this->DetailLevels
     << (this->DetailLevels < 0 ? " (all)" : "") << "\n";
  os << indent << "NumberOfLevels: " << this->NumberOfLevels << "\n";
  os << indent << "NumberOfStoredFrames: " << this->NumberOfStoredFrames << "\n";
  os << indent << "FileRate: " << this->FileRate << "\n";
  os << indent << "NumberOfDecodes: " << this->NumberOfDecodes << "\n";
}
