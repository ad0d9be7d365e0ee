// SPDX-License-Identifier: BSD-3-Clause
#include "vtkTemporalErrorFilter.h"

#include "vtkTWCCoefficients.h"
#include "vtkTWCRanks.h"
#include "vtkTWCTemporalGather.h"

#include "twcMetrics.h"
#include "twcSequence.h"
#include "twcVTKSequence.h"

#include "vtkAlgorithmOutput.h"
#include "vtkDataObject.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "twcArrayMetrics.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPointSet.h"
#include "vtkSmartPointer.h"
#include "vtkStringArray.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkTimeStamp.h"

#include <algorithm>
#include <cmath>
#include <vector>

class vtkTemporalErrorFilter::vtkInternals
{
public:
  explicit vtkInternals(vtkAlgorithm* owner)
    : Gather(owner, "Temporal Error", { "input", "Reference input" })
  {
  }
  vtkTWCTemporalGather Gather;
  std::vector<vtkSmartPointer<vtkPointSet>> Results;
  vtkTimeStamp ResultTime;
};

vtkStandardNewMacro(vtkTemporalErrorFilter);

vtkTemporalErrorFilter::vtkTemporalErrorFilter()
  : Internals(new vtkInternals(this))
{
  this->SetNumberOfInputPorts(2);
}

vtkTemporalErrorFilter::~vtkTemporalErrorFilter()
{
  delete this->Internals;
}

void vtkTemporalErrorFilter::SetReferenceConnection(vtkAlgorithmOutput* output)
{
  this->SetInputConnection(1, output);
}

void vtkTemporalErrorFilter::SetReferenceData(vtkDataObject* data)
{
  this->SetInputData(1, data);
}

int vtkTemporalErrorFilter::FillInputPortInformation(int, vtkInformation* info)
{
  // Point sets and composite datasets of them (the gather joins the blocks),
  // handed over whole by vtkCompositeDataPipeline; another type is refused
  // by the gather in words (DeclareInputTypes says why the port is open).
  vtkTWCTemporalGather::DeclareInputTypes(info);
  return 1;
}

int vtkTemporalErrorFilter::RequestInformation(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector*)
{
  // The output has input 0's time steps (the pipeline copies them from port 0).
  this->Internals->Gather.RequestInformation(inputVector);
  return 1;
}

int vtkTemporalErrorFilter::RequestUpdateExtent(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector*)
{
  this->Internals->Gather.RequestUpdateExtent(inputVector);
  return 1;
}

namespace
{

vtkSmartPointer<vtkDoubleArray> scalar(const char* name, double value)
{
  auto array = vtkSmartPointer<vtkDoubleArray>::New();
  array->SetName(name);
  array->InsertNextValue(value);
  return array;
}

} // namespace

int vtkTemporalErrorFilter::RequestData(
  vtkInformation* request, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkInternals& internals = *this->Internals;
  int result;
  if (!internals.Gather.Gathered(request, inputVector, 0.9, result))
  {
    return result;
  }
  vtkTWCTemporalGather::ProgressScope progress(internals.Gather);

  if (internals.Results.empty() || internals.Gather.Stale(internals.ResultTime))
  {
    internals.Results.clear();
    try
    {
      const std::size_t T = internals.Gather.GetNumberOfSteps();
      std::vector<vtkDataObject*> objects[2];
      for (std::size_t k = 0; k < T; ++k)
      {
        objects[0].push_back(internals.Gather.GetFrame(0, k));
        objects[1].push_back(internals.Gather.GetFrame(1, k));
      }
      const std::vector<vtkPointSet*> frames = twc::vtk::pointSets(objects[0]);
      const std::vector<double>& times = internals.Gather.GetTimeSteps();
      // In a parallel run each rank compares the points it holds, and the
      // sums behind the errors are added up over the ranks (twc::ErrorSums),
      // so that every rank reports the whole dataset's errors.
      vtkMultiProcessController* peers = twc::vtk::peers();
      const bool empty = twc::vtk::allEmpty(frames);
      if (empty && !peers)
      {
        internals.Results = twc::vtk::copiesOf(frames);
        internals.ResultTime.Modified();
        return internals.Gather.OutputStep(outputVector, internals.Results);
      }
      twc::Sequence judged, reference;
      twc::ErrorSums sums(T);
      const auto read = [&] {
        if (empty)
          return;
        vtkDataArray* renumbered = frames[0]->GetFieldData()->GetArray("TWCRenumbered");
        if (renumbered && renumbered->GetTuple1(0) != 0)
        {
          throw twc::Error("the input was read from a .twc file written with its points "
                           "renumbered, so its point ids do not match the reference's.");
        }
        judged = twc::fromVTKDatasets(frames, times);
        reference = twc::fromVTKDatasets(twc::vtk::pointSets(objects[1]), times);
        if (peers)
          sums.add(reference, judged);
      };
      if (!peers)
        read();
      else
      {
        // Said after every rank knows, so that none waits.
        twc::vtk::Agreement agree(peers, "compare its points");
        agree.run(read);
        agree.add(sums);
      }
      // Throws in words if the point counts differ.
      const twc::ErrorStats stats = peers ? sums.stats() : twc::compareSequences(reference, judged);
      this->KGErrorValue = stats.kgError;
      this->RMSE = stats.rmse;
      this->MaxErrorValue = stats.maxError;
      if (empty)
      {
        // A rank without points: the dataset's errors, on empty frames.
        internals.Results = twc::vtk::copiesOf(frames);
        for (std::size_t k = 0; k < T; ++k)
        {
          vtkFieldData* fields = internals.Results[k]->GetFieldData();
          fields->AddArray(scalar("KGError", stats.kgError));
          fields->AddArray(scalar("RMSE", stats.rmse));
          fields->AddArray(scalar("MaxError", stats.maxError));
          fields->AddArray(scalar("MaxErrorRelative", stats.maxErrorRelative()));
          fields->AddArray(scalar("FrameRMSE", sums.frameRMSE(k)));
          fields->AddArray(scalar("FrameMaxErrorMagnitude", sums.frameMaxError(k)));
        }
        internals.ResultTime.Modified();
        return internals.Gather.OutputStep(outputVector, internals.Results);
      }

      const std::size_t V = judged.numPoints;
      std::vector<vtkSmartPointer<vtkAbstractArray>> globals = { scalar("KGError", stats.kgError),
        scalar("RMSE", stats.rmse), scalar("MaxError", stats.maxError),
        scalar("MaxErrorRelative", stats.maxErrorRelative()) };
      // A composite input: the KG error and the largest error of each block
      // (in the order of the blocks, named in BlockNames), each against its
      // own mean, as if it were coded alone.
      const std::vector<twc::Block>& blocks = internals.Gather.GetBlocks(0);
      if (!blocks.empty())
      {
        vtkNew<vtkDoubleArray> blockKG, blockMax;
        blockKG->SetName("BlockKGError");
        blockMax->SetName("BlockMaxError");
        vtkNew<vtkStringArray> names;
        names->SetName("BlockNames");
        for (const twc::Block& b : blocks)
        {
          names->InsertNextValue(b.label());
          if (b.numPoints == 0)
          {
            blockKG->InsertNextValue(0);
            blockMax->InsertNextValue(0);
            continue;
          }
          const twc::ErrorStats one =
            twc::compareSequences(twc::blockPoints(reference, b), twc::blockPoints(judged, b));
          blockKG->InsertNextValue(one.kgError);
          blockMax->InsertNextValue(one.maxError);
        }
        globals.push_back(blockKG.Get());
        globals.push_back(blockMax.Get());
        globals.push_back(names.Get());
      }
      // Each data array both have: its largest and RMS error per component
      // (a lossy field's bound is on the first), "NAME MaxError" and
      // "NAME RMSError", one tuple of as many components as the array.
      for (const twc::ArrayError& a : twc::compareArrays(reference, judged))
      {
        if (a.name == "Error" || a.name == "ErrorMagnitude")
          continue; // this filter's own output, fed back
        for (const bool largest : { true, false })
        {
          vtkNew<vtkDoubleArray> x;
          x->SetName((a.name + (largest ? " MaxError" : " RMSError")).c_str());
          x->SetNumberOfComponents(a.components);
          x->InsertNextTuple(largest ? a.maxError.data() : a.rmsError.data());
          globals.push_back(x.Get());
        }
      }
      for (std::size_t k = 0; k < T; ++k)
      {
        vtkSmartPointer<vtkPointSet> out = twc::vtk::copyOf(frames[k]);
        vtkNew<vtkDoubleArray> error;
        error->SetName("Error");
        error->SetNumberOfComponents(3);
        error->SetNumberOfTuples(static_cast<vtkIdType>(V));
        vtkNew<vtkDoubleArray> magnitude;
        magnitude->SetName("ErrorMagnitude");
        magnitude->SetNumberOfTuples(static_cast<vtkIdType>(V));
        double* e = error->GetPointer(0);
        double sum = 0, largest = 0;
        for (std::size_t v = 0; v < V; ++v)
        {
          double m = 0;
          for (int c = 0; c < 3; ++c)
          {
            e[3 * v + c] = judged.coordinate(k, v, c) - reference.coordinate(k, v, c);
            m += e[3 * v + c] * e[3 * v + c];
          }
          sum += m;
          m = std::sqrt(m);
          largest = std::max(largest, m);
          magnitude->SetValue(static_cast<vtkIdType>(v), m);
        }
        out->GetPointData()->AddArray(error);
        out->GetPointData()->AddArray(magnitude);
        out->GetPointData()->SetActiveScalars("ErrorMagnitude");
        for (auto& array : globals)
        {
          out->GetFieldData()->AddArray(array);
        }
        out->GetFieldData()->AddArray(scalar("FrameRMSE", peers ? sums.frameRMSE(k) : V ? std::sqrt(sum / V) : 0.0));
        out->GetFieldData()->AddArray(scalar("FrameMaxErrorMagnitude", peers ? sums.frameMaxError(k) : largest));
        internals.Results.push_back(out);
        internals.Gather.ReportProgress(0.9 + 0.1 * (k + 1) / T);
      }
    }
    catch (const std::exception& e) // twc::Error in words; also std::bad_alloc on huge inputs
    {
      vtkErrorMacro(<< "Cannot compare the sequences: " << e.what());
      internals.Results.clear();
      return 0;
    }
    internals.ResultTime.Modified();
  }

  return internals.Gather.OutputStep(outputVector, internals.Results);
}

void vtkTemporalErrorFilter::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "KGError: " << this->KGErrorValue << "\n";
  os << indent << "RMSE: " << this->RMSE << "\n";
  os << indent << "MaxError: " << this->MaxErrorValue << "\n";
}
