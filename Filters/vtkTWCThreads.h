// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file   vtkTWCThreads.h
 * @brief  The NumberOfThreads of TWC's VTK classes, for their data requests.
 *
 * A TWC algorithm runs its data request with the codec on the threads its
 * NumberOfThreads asks for (twc::runWithThreads: 0 every core, 1 the calling
 * thread); the other requests, and the rest of the pipeline, keep the
 * application's setting.
 */
#ifndef vtkTWCThreads_h
#define vtkTWCThreads_h

#include "vtkType.h"

#include <functional>

class vtkInformation;

/// `call()` (the algorithm's Superclass::ProcessRequest), on `threads`
/// threads if `request` is a data request.
vtkTypeBool vtkTWCProcessRequest(
  vtkInformation* request, int threads, const std::function<vtkTypeBool()>& call);

#endif
