// SPDX-License-Identifier: BSD-3-Clause
#include "vtkTWCTemporalGather.h"

#include "twcVTKSequence.h"

#include "vtkAlgorithm.h"
#include "vtkCompositeDataSet.h"
#include "vtkDataObject.h"
#include "vtkDataSet.h"
#include "vtkDemandDrivenPipeline.h"
#include "vtkExecutive.h"
#include "vtkFieldData.h"
#include "vtkInformationExecutivePortKey.h"
#include "vtkInformationExecutivePortVectorKey.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkPointSet.h"
#include "vtkStreamingDemandDrivenPipeline.h"

#include <algorithm>
#include <cmath>
#include <utility>

vtkTWCTemporalGather::vtkTWCTemporalGather(
  vtkAlgorithm* owner, const char* label, std::vector<std::string> portNames)
  : Owner(owner)
  , Label(label)
  , PortNames(std::move(portNames))
{
}

std::string vtkTWCTemporalGather::WrongInputType(
  const std::string& label, const std::string& input, vtkDataObject* data)
{
  std::string is = data ? std::string("is a ") + data->GetClassName() : "has produced no data";
  if (data && vtkDataSet::SafeDownCast(data))
  {
    is += ", whose points lie on an implicit grid and cannot move (Clean to Grid turns it into "
          "an unstructured grid)";
  }
  else if (data)
  {
    is += ", which has no points";
  }
  return label +
    " takes polydata, unstructured grids (and other point sets) and multiblock or partitioned "
    "collections of them; its " + input + " " + is + ".";
}

bool vtkTWCTemporalGather::CheckInputTypes(vtkInformationVector** inputVector)
{
  for (int port = 0; port < this->Owner->GetNumberOfInputPorts(); ++port)
  {
    vtkInformation* inInfo = inputVector[port]->GetInformationObject(0);
    vtkDataObject* data = inInfo ? inInfo->Get(vtkDataObject::DATA_OBJECT()) : nullptr;
    if (!vtkPointSet::SafeDownCast(data) && !vtkCompositeDataSet::SafeDownCast(data))
    {
      const std::string name = port < static_cast<int>(this->PortNames.size())
        ? this->PortNames[port]
        : (port == 0 ? std::string("input") : "input " + std::to_string(port));
      this->Error = WrongInputType(this->Label, name, data);
      return false;
    }
  }
  return true;
}

void vtkTWCTemporalGather::DeclareInputTypes(vtkInformation* info)
{
  // What is accepted is vtkPointSet and vtkCompositeDataSet (of point sets),
  // but the port declares vtkDataObject: with those two declared, VTK's
  // executive refuses an image or a table itself ("... is of type
  // vtkImageData, but a vtkPointSet is required"), before the owner can say
  // that composites are taken too and what to do with an image (measured
  // in pvpython, 5.11). CheckInputTypes refuses the other types in the
  // owner's words, at every pass, before anything is read; the ParaView XML
  // domains (vtkPointSet, composite_data_supported) keep the GUI from
  // offering the filters for them at all.
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkDataObject");
}

const std::vector<twc::Block>& vtkTWCTemporalGather::GetBlocks(int port) const
{
  static const std::vector<twc::Block> none;
  return port >= 0 && port < static_cast<int>(this->Blocks.size()) ? this->Blocks[port] : none;
}

void vtkTWCTemporalGather::Abandon()
{
  this->Gathering = false;
  this->Release();
}

void vtkTWCTemporalGather::RequestInformation(vtkInformationVector** inputVector)
{
  vtkInformation* inInfo = inputVector[0]->GetInformationObject(0);
  std::vector<double> steps;
  if (inInfo && inInfo->Has(vtkStreamingDemandDrivenPipeline::TIME_STEPS()))
  {
    const double* values = inInfo->Get(vtkStreamingDemandDrivenPipeline::TIME_STEPS());
    steps.assign(values, values + inInfo->Length(vtkStreamingDemandDrivenPipeline::TIME_STEPS()));
  }
  this->HasTime = !steps.empty();
  if (steps.empty())
  {
    steps.push_back(0.0); // a static input: one step
  }
  if (steps != this->TimeSteps)
  {
    this->TimeSteps = steps;
    this->Release();
  }
  // A gathering interrupted by an error must not resume half-way, and none
  // starts on inputs of the wrong type (RequestData reports them).
  if (this->Gathering || !this->CheckInputTypes(inputVector))
  {
    this->Abandon();
  }
}

namespace
{
/// True if every output above this input connection feeds one consumer only.
bool exclusiveUpstream(vtkInformation* inInfo)
{
  if (vtkExecutive::CONSUMERS()->Length(inInfo) > 1)
  {
    return false;
  }
  vtkExecutive* producer = nullptr;
  int producerPort = 0;
  vtkExecutive::PRODUCER()->Get(inInfo, producer, producerPort);
  if (!producer)
  {
    return true;
  }
  for (int port = 0; port < producer->GetNumberOfInputPorts(); ++port)
  {
    for (int c = 0; c < producer->GetNumberOfInputConnections(port); ++c)
    {
      if (!exclusiveUpstream(producer->GetInputInformation(port, c)))
      {
        return false;
      }
    }
  }
  return true;
}
}

vtkMTimeType vtkTWCTemporalGather::UpstreamMTime() const
{
  // Each executive stores its pipeline MTime while the update computes it,
  // before any REQUEST_UPDATE_EXTENT: the largest over the inputs tells
  // whether anything upstream changed since the steps were gathered. The
  // owner's own MTime is left out on purpose: a property of the owner changes
  // what it computes from the steps, not the steps.
  vtkMTimeType latest = 0;
  for (int port = 0; port < this->Owner->GetNumberOfInputPorts(); ++port)
  {
    for (int c = 0; c < this->Owner->GetNumberOfInputConnections(port); ++c)
    {
      if (auto* executive =
            vtkDemandDrivenPipeline::SafeDownCast(this->Owner->GetInputExecutive(port, c)))
      {
        latest = std::max(latest, executive->GetPipelineMTime());
      }
    }
  }
  return latest;
}

void vtkTWCTemporalGather::RequestUpdateExtent(vtkInformationVector** inputVector)
{
  const int ports = this->Owner->GetNumberOfInputPorts();
  if (!this->CheckInputTypes(inputVector))
  {
    // Leave the inputs the time asked downstream: stepping a composite
    // source through its steps would only read them for nothing.
    this->Abandon();
    return;
  }
  if (!this->Gathering)
  {
    const vtkMTimeType upstream = this->UpstreamMTime();
    if (this->Complete && upstream == this->UpstreamTime)
    {
      // Nothing changed upstream. Where this algorithm alone reads the
      // pipeline above an input, that input is asked for the step it already
      // holds, so that nothing above executes. Elsewhere the inputs keep the
      // time the executive copied from downstream, as any filter asks:
      // anything else would fight with the other consumers, whose requests
      // land in the same output information (the error filter's reference is
      // often also the transform's input, and in ParaView every source feeds
      // a representation).
      for (int port = 0; port < ports && this->HasTime; ++port)
      {
        vtkInformation* inInfo = inputVector[port]->GetInformationObject(0);
        vtkDataObject* data = inInfo ? inInfo->Get(vtkDataObject::DATA_OBJECT()) : nullptr;
        if (data && data->GetInformation()->Has(vtkDataObject::DATA_TIME_STEP()) &&
          exclusiveUpstream(inInfo))
        {
          inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP(),
            data->GetInformation()->Get(vtkDataObject::DATA_TIME_STEP()));
        }
      }
      return;
    }
    this->Release();
    this->Frames.assign(ports, {});
    this->Blocks.assign(ports, {});
    this->Structures.assign(ports, nullptr);
    this->Gathering = true;
    this->Index = 0;
    this->Retries = 0;
    this->Pass = 1;
    this->UpstreamTime = upstream;
    this->Error.clear();
  }
  if (this->HasTime)
  {
    for (int port = 0; port < ports; ++port)
    {
      if (vtkInformation* inInfo = inputVector[port]->GetInformationObject(0))
      {
        inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP(),
          this->TimeSteps[this->Index]);
      }
    }
  }
}

vtkTWCTemporalGather::Status vtkTWCTemporalGather::RequestData(
  vtkInformation* request, vtkInformationVector** inputVector)
{
  // Checked at every step: a source may change its output's type between two.
  if (!this->CheckInputTypes(inputVector))
  {
    request->Remove(vtkStreamingDemandDrivenPipeline::CONTINUE_EXECUTING());
    this->Abandon();
    return Failed;
  }
  if (!this->Gathering)
  {
    return this->Complete ? Ready : Failed;
  }
  const int ports = this->Owner->GetNumberOfInputPorts();
  // When an input's output also feeds another algorithm that walks through
  // time inside this same update (a transform gathering its steps from the
  // reader that is also this filter's reference), that algorithm may have
  // moved the shared request on after this one was made: then the input
  // answered for another time. Ask for the step again; the other algorithm
  // is cached by then and leaves the request alone.
  for (int port = 0; port < ports && this->HasTime; ++port)
  {
    vtkInformation* inInfo = inputVector[port]->GetInformationObject(0);
    if (inInfo && inInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP()) &&
      inInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP()) !=
        this->TimeSteps[this->Index])
    {
      if (++this->Retries > 4)
      {
        this->Error = "Input " + std::to_string(port) +
          " keeps answering for another time than the one asked: is its output also "
          "read by another filter that moves through time?";
        request->Remove(vtkStreamingDemandDrivenPipeline::CONTINUE_EXECUTING());
        this->Abandon();
        return Failed;
      }
      request->Set(vtkStreamingDemandDrivenPipeline::CONTINUE_EXECUTING(), 1);
      return Continue;
    }
  }
  this->Retries = 0;
  for (int port = 0; port < ports; ++port)
  {
    vtkInformation* inInfo = inputVector[port]->GetInformationObject(0);
    vtkDataObject* input = inInfo ? inInfo->Get(vtkDataObject::DATA_OBJECT()) : nullptr;
    if (!input)
    {
      this->Error = "Input " + std::to_string(port) + " produced no data at time " +
        std::to_string(this->TimeSteps[this->Index]) + ".";
      request->Remove(vtkStreamingDemandDrivenPipeline::CONTINUE_EXECUTING());
      this->Abandon();
      return Failed;
    }
    // A shallow copy: sources build new arrays at each step, so sharing them
    // costs no memory and stays valid after the input moves on. A composite
    // step is joined into one point set (its blocks in a table), the same
    // at every step.
    vtkSmartPointer<vtkDataObject> copy;
    if (vtkCompositeDataSet::SafeDownCast(input))
    {
      std::vector<twc::Block> blocks;
      const std::string where = this->Label + ": the " +
        (port < static_cast<int>(this->PortNames.size()) ? this->PortNames[port]
                                                         : std::string("input")) +
        " at time " + twc::formatNumber(this->TimeSteps[this->Index]);
      try
      {
        copy = twc::flattenDataObject(input, blocks, where);
      }
      catch (const std::exception& e)
      {
        this->Error = e.what();
        request->Remove(vtkStreamingDemandDrivenPipeline::CONTINUE_EXECUTING());
        this->Abandon();
        return Failed;
      }
      const bool first = this->Index == 0;
      if (first)
      {
        this->Blocks[port] = blocks;
        vtkSmartPointer<vtkDataObject> structure;
        structure.TakeReference(input->NewInstance());
        structure->ShallowCopy(input);
        this->Structures[port] = structure;
        if (port == 0)
          this->Splitter = std::make_shared<twc::BlockSplitter>(blocks);
      }
      else if (blocks != this->Blocks[port])
      {
        this->Error = where + " has other blocks (or blocks with other points, cells or arrays) "
          "than at the first time step; TWC needs the same points and cells at every time step.";
        request->Remove(vtkStreamingDemandDrivenPipeline::CONTINUE_EXECUTING());
        this->Abandon();
        return Failed;
      }
    }
    else
    {
      if (this->Index == 0)
      {
        this->Blocks[port].clear();
        this->Structures[port] = nullptr;
        if (port == 0)
          this->Splitter.reset();
      }
      else if (!this->Blocks[port].empty())
      {
        this->Error = this->Label + ": the input changed from a composite dataset to a " +
          input->GetClassName() + " between two time steps.";
        request->Remove(vtkStreamingDemandDrivenPipeline::CONTINUE_EXECUTING());
        this->Abandon();
        return Failed;
      }
      copy.TakeReference(input->NewInstance());
      copy->ShallowCopy(input);
    }
    if (this->Streaming)
    {
      this->Frames[port].clear(); // only the step just produced
    }
    this->Frames[port].push_back(copy);
  }
  if (this->Streaming)
  {
    this->Current = this->Index++;
    if (this->Index < this->TimeSteps.size())
    {
      request->Set(vtkStreamingDemandDrivenPipeline::CONTINUE_EXECUTING(), 1);
    }
    else
    {
      // The end of a pass: the loop ends here unless the owner rewinds.
      request->Remove(vtkStreamingDemandDrivenPipeline::CONTINUE_EXECUTING());
      this->Gathering = false;
    }
    return Step;
  }
  ++this->Index;
  if (this->Index < this->TimeSteps.size())
  {
    request->Set(vtkStreamingDemandDrivenPipeline::CONTINUE_EXECUTING(), 1);
    return Continue;
  }
  request->Remove(vtkStreamingDemandDrivenPipeline::CONTINUE_EXECUTING());
  this->Gathering = false;
  this->Complete = true;
  this->GatherStamp.Modified();
  return Ready;
}

void vtkTWCTemporalGather::SetStreaming(bool streaming)
{
  if (streaming != this->Streaming)
  {
    this->Streaming = streaming;
    this->Abandon();
  }
}

vtkDataObject* vtkTWCTemporalGather::GetCurrentFrame(int port) const
{
  if (!this->Streaming || port < 0 || port >= static_cast<int>(this->Frames.size()) ||
    this->Frames[port].empty())
  {
    return nullptr;
  }
  return this->Frames[port].back();
}

void vtkTWCTemporalGather::Rewind(vtkInformation* request)
{
  if (!this->Streaming)
  {
    return;
  }
  this->Gathering = true;
  this->Index = 0;
  this->Retries = 0;
  ++this->Pass;
  request->Set(vtkStreamingDemandDrivenPipeline::CONTINUE_EXECUTING(), 1);
}

void vtkTWCTemporalGather::Stop(vtkInformation* request)
{
  request->Remove(vtkStreamingDemandDrivenPipeline::CONTINUE_EXECUTING());
  this->Abandon();
}

vtkDataObject* vtkTWCTemporalGather::GetFrame(int port, std::size_t k) const
{
  if (!this->Complete || port < 0 || port >= static_cast<int>(this->Frames.size()) ||
    k >= this->Frames[port].size())
  {
    return nullptr;
  }
  return this->Frames[port][k];
}

double vtkTWCTemporalGather::GetProgress() const
{
  if (this->Complete)
  {
    return 1.0;
  }
  return this->TimeSteps.empty() ? 0.0
                                 : static_cast<double>(this->Index) / this->TimeSteps.size();
}

void vtkTWCTemporalGather::ReportProgress(double fraction)
{
  if (!(fraction >= 0)) // NaN too
  {
    fraction = 0;
  }
  this->ProgressReported = std::max(this->ProgressReported, std::min(fraction, 1.0));
  this->Owner->UpdateProgress(this->ProgressReported);
}

void vtkTWCTemporalGather::EndProgress()
{
  this->ProgressReported = 0;
}

std::size_t vtkTWCTemporalGather::NearestStep(double t) const
{
  if (this->TimeSteps.empty())
  {
    return 0;
  }
  const auto above = std::lower_bound(this->TimeSteps.begin(), this->TimeSteps.end(), t);
  if (above == this->TimeSteps.begin())
  {
    return 0;
  }
  if (above == this->TimeSteps.end())
  {
    return this->TimeSteps.size() - 1;
  }
  const std::size_t k = static_cast<std::size_t>(above - this->TimeSteps.begin());
  return std::abs(this->TimeSteps[k] - t) < std::abs(t - this->TimeSteps[k - 1]) ? k : k - 1;
}

std::size_t vtkTWCTemporalGather::RequestedStep(vtkInformation* outInfo) const
{
  if (outInfo && outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP()))
  {
    return this->NearestStep(outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP()));
  }
  return 0;
}

bool vtkTWCTemporalGather::Gathered(
  vtkInformation* request, vtkInformationVector** inputVector, double share, int& result)
{
  switch (this->RequestData(request, inputVector))
  {
    case Failed:
      vtkErrorWithObjectMacro(this->Owner, << this->Error);
      this->EndProgress();
      result = 0;
      return false;
    case Continue:
      this->ReportProgress(share * this->GetProgress());
      result = 1;
      return false;
    case Ready:
    case Step: // streaming: the owner takes the step
      break;
  }
  return true;
}

bool vtkTWCTemporalGather::Stale(vtkMTimeType resultTime) const
{
  return resultTime < this->Owner->GetMTime() || resultTime < this->GetGatherTime();
}

int vtkTWCTemporalGather::OutputStep(vtkInformationVector* outputVector,
  const std::vector<vtkSmartPointer<vtkPointSet>>& results)
{
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  const std::size_t k = this->RequestedStep(outInfo);
  vtkDataObject* output = vtkDataObject::GetData(outInfo);
  if (!output || k >= results.size() || !results[k])
  {
    vtkErrorWithObjectMacro(this->Owner, << this->Label << " has no result for time step " << k << ".");
    return 0;
  }
  vtkDataObject* structure = this->Structures.empty() ? nullptr : this->Structures[0].Get();
  if (structure && this->Splitter && vtkCompositeDataSet::SafeDownCast(output))
  {
    try
    {
      vtkSmartPointer<vtkDataObject> composite =
        twc::assembleBlocks(this->Splitter->split(results[k]), this->Splitter->blocks(), structure);
      output->ShallowCopy(composite);
      // The results' records (band, level, errors...) on the root.
      output->GetFieldData()->ShallowCopy(results[k]->GetFieldData());
    }
    catch (const std::exception& e)
    {
      vtkErrorWithObjectMacro(this->Owner, << this->Label << ": " << e.what());
      return 0;
    }
  }
  else if (vtkPointSet::SafeDownCast(output) && !structure)
  {
    output->ShallowCopy(results[k]);
  }
  else
  {
    vtkErrorWithObjectMacro(this->Owner, << this->Label << " cannot give a "
                                         << results[k]->GetClassName() << " as a "
                                         << output->GetClassName() << ".");
    return 0;
  }
  output->GetInformation()->Set(vtkDataObject::DATA_TIME_STEP(), this->TimeSteps[k]);
  return 1;
}

void vtkTWCTemporalGather::Release()
{
  for (auto& port : this->Frames)
  {
    port.clear();
  }
  this->Complete = false;
}
