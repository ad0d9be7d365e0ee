// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkTemporalErrorFilter
 * @brief   per-point error of an animated mesh against a reference, and its KG error
 *
 * Input 0 is the sequence to judge (a decoded .twc, the output of forward ->
 * quantize -> inverse), input 1 the reference (the original). Both must have
 * the same points in the same order. The filter reads every time step of
 * input 0 and the reference at the same time values (a reduced frame rate
 * decode is compared with the frames it stands for), and outputs input 0 with:
 *   point data  "Error" (this minus reference, a vector) and "ErrorMagnitude"
 *   field data  "KGError" (percent, over all the steps, Karni & Gotsman as in
 *               the paper), "RMSE", "MaxError" (largest coordinate error),
 *               "MaxErrorRelative" (to the reference's bounding-box diagonal),
 *               all computed by the codec's twc::compareSequences, and per
 *               step "FrameRMSE" and "FrameMaxErrorMagnitude"; for each data
 *               array both have, "NAME MaxError" and "NAME RMSError" (one
 *               value per component: a lossy field's bound is on the first).
 *
 * Both inputs are point sets (vtkPolyData, vtkUnstructuredGrid, or another
 * vtkPointSet such as a structured grid). Anything else is refused in
 * RequestData with an error that says which input is what and what to do: a
 * composite dataset (Exodus, glTF, Group Datasets; apply vtkMergeBlocks
 * first: coding each block is for later), image data, a table.
 */
#ifndef vtkTemporalErrorFilter_h
#define vtkTemporalErrorFilter_h

#include "TWCFiltersModule.h" // for export macro
#include "vtkPassInputTypeAlgorithm.h"

class vtkAlgorithmOutput;
class vtkDataObject;

class TWCFILTERS_EXPORT vtkTemporalErrorFilter : public vtkPassInputTypeAlgorithm
{
public:
  static vtkTemporalErrorFilter* New();
  vtkTypeMacro(vtkTemporalErrorFilter, vtkPassInputTypeAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /** The reference sequence (input port 1). */
  void SetReferenceConnection(vtkAlgorithmOutput* output);
  void SetReferenceData(vtkDataObject* data);
  ///@}

  ///@{
  /** The errors over all steps after the last update (also in the field data). */
  vtkGetMacro(KGErrorValue, double);
  vtkGetMacro(RMSE, double);
  vtkGetMacro(MaxErrorValue, double);
  ///@}

protected:
  vtkTemporalErrorFilter();
  ~vtkTemporalErrorFilter() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestUpdateExtent(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  double KGErrorValue = 0.0;
  double RMSE = 0.0;
  double MaxErrorValue = 0.0;

private:
  vtkTemporalErrorFilter(const vtkTemporalErrorFilter&) = delete;
  void operator=(const vtkTemporalErrorFilter&) = delete;


  class vtkInternals;
  vtkInternals* Internals;
};

#endif
