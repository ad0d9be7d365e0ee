// SPDX-License-Identifier: BSD-3-Clause
#include "vtkTWCThreads.h"

#include "twcParallel.h"

#include "vtkDemandDrivenPipeline.h"
#include "vtkInformation.h"

vtkTypeBool vtkTWCProcessRequest(
  vtkInformation* request, int threads, const std::function<vtkTypeBool()>& call)
{
  if (!request->Has(vtkDemandDrivenPipeline::REQUEST_DATA()))
  {
    return call();
  }
  vtkTypeBool result = 0;
  twc::runWithThreads(threads, [&] { result = call(); });
  return result;
}
