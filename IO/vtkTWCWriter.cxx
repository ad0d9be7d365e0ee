// SPDX-License-Identifier: BSD-3-Clause
#include "vtkTWCWriter.h"

#include "vtkTWCCoefficients.h"
#include "vtkTWCTemporalGather.h"

#include "twcCodec.h"
#include "twcInputCheck.h"
#include "twcMetrics.h"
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
#include <sstream>

class vtkTWCWriter::vtkInternals
{
public:
  explicit vtkInternals(vtkAlgorithm* owner)
    : Gather(owner, "The TWC writer")
  {
  }
  vtkTWCTemporalGather Gather;
};

vtkStandardNewMacro(vtkTWCWriter);

vtkTWCWriter::vtkTWCWriter()
  : Internals(new vtkInternals(this))
{
}

vtkTWCWriter::~vtkTWCWriter()
{
  this->SetFileName(nullptr);
  delete this->Internals;
}

int vtkTWCWriter::FillInputPortInformation(int, vtkInformation* info)
{
  // Any data object, not only vtkPointSet: with a required type, the
  // composite pipeline refuses a multiblock input (Exodus, glTF) with "Can not
  // execute simple algorithm without output ports", which tells a user
  // nothing. The gather checks the type itself and says what to do.
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkDataObject");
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
    return this->RequestData(request, inputVector, outputVector);
  }
  return this->Superclass::ProcessRequest(request, inputVector, outputVector);
}

int vtkTWCWriter::RequestInformation(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector*)
{
  this->Internals->Gather.RequestInformation(inputVector);
  return 1;
}

int vtkTWCWriter::RequestUpdateExtent(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector*)
{
  this->Internals->Gather.RequestUpdateExtent(inputVector);
  return 1;
}

int vtkTWCWriter::RequestData(
  vtkInformation* request, vtkInformationVector** inputVector, vtkInformationVector*)
{
  this->SetErrorCode(vtkErrorCode::NoError);
  if (!this->FileName || !*this->FileName)
  {
    vtkErrorMacro(<< "Give the writer a file name (FileName) before writing.");
    this->SetErrorCode(vtkErrorCode::NoFileNameError);
    return 0;
  }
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
      break;
  }
  vtkTWCTemporalGather::ProgressScope progress(gather);

  int ok = 1;
  try
  {
    std::vector<vtkDataObject*> frames;
    for (std::size_t k = 0; k < gather.GetNumberOfSteps(); ++k)
    {
      frames.push_back(gather.GetFrame(0, k));
    }
    twc::Sequence seq = twc::fromVTKDatasets(twc::vtk::pointSets(frames), gather.GetTimeSteps());
    seq.keepArrays(static_cast<twc::ArraySelection>(std::clamp(this->Arrays, 0, 2)));
    // A point far outside the others costs every other point its precision:
    // said, as twc encode says it, and the file is still written.
    const twc::OutlierReport outliers = twc::findOutliers(seq);
    if (!outliers.empty())
    {
      vtkWarningMacro(<< outliers.describe());
    }
    twc::EncoderOptions options;
    options.scheme = static_cast<twc::WaveletScheme>(this->Wavelet);
    options.levels = this->Levels < 0 ? -1 : this->Levels;
    options.autoLevels = this->Levels == LEVELS_AUTO;
    twc::vtk::setTarget(
      options, this->TargetMode, this->Rate, this->KGError, this->MaxError, this->Step);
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
    std::ostringstream message;
    message << "TWC writer: " << this->FileName << ": " << this->WrittenBytes << " bytes, "
            << std::setprecision(6) << this->WrittenRate << " bits per vertex per frame ("
            << seq.numPoints << " points, " << seq.numFrames << " time steps, "
            << result.header.levels << " levels)";
    if (this->MeasureErrors)
    {
      message << ", KG error " << this->WrittenKGError << " %, maximum error "
              << this->WrittenMaxError;
    }
    message << ".\n";
    vtkOutputWindowDisplayText(message.str().c_str());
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
  os << indent << "Rate: " << this->Rate << "\n";
  os << indent << "KGError: " << this->KGError << "\n";
  os << indent << "MaxError: " << this->MaxError << "\n";
  os << indent << "Step: " << this->Step << "\n";
  os << indent << "Wavelet: " << this->Wavelet << "\n";
  os << indent << "Levels: " << this->Levels << "\n";
  os << indent << "WrittenRate: " << this->WrittenRate << "\n";
  os << indent << "MeasureErrors: " << this->MeasureErrors << "\n";
  os << indent << "WrittenBytes: " << this->WrittenBytes << "\n";
  os << indent << "WrittenKGError: " << this->WrittenKGError << "\n";
  os << indent << "WrittenMaxError: " << this->WrittenMaxError << "\n";
}
