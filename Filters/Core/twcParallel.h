// SPDX-License-Identifier: BSD-3-Clause
// One entry point for the codec's threads. The implementation hands the work
// to vtkSMPTools (VTK's thread pool, so the codec shares ParaView's threads
// and honours VTK_SMP_MAX_THREADS); the interface stays free of VTK types.
#ifndef twcParallel_h
#define twcParallel_h

#include <cstddef>
#include <functional>

namespace twc
{

/// Calls body(begin, end) on disjoint sub-ranges covering [0, n), possibly in
/// parallel. grain is the smallest range worth a task.
void parallelFor(std::size_t n, std::size_t grain,
  const std::function<void(std::size_t, std::size_t)>& body);

} // namespace twc

#endif
