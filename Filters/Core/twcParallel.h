// SPDX-License-Identifier: BSD-3-Clause
// One entry point for the codec's threads. The implementation hands the work
// to vtkSMPTools (VTK's thread pool, so the codec shares ParaView's threads
// and honours VTK_SMP_MAX_THREADS); the interface stays free of VTK types.
#ifndef twcParallel_h
#define twcParallel_h

#include <cstddef>
#include <functional>
#include <vector>

namespace twc
{

/// Calls body(begin, end) on disjoint sub-ranges covering [0, n), possibly in
/// parallel. grain is the smallest range worth a task.
void parallelFor(std::size_t n, std::size_t grain,
  const std::function<void(std::size_t, std::size_t)>& body);

/// The order in which to hand out tasks of these sizes, largest first: the
/// pool takes them in order, so that the large ones start at once and the
/// small ones fill the gaps (the finest subband alone holds half of the
/// coefficients; taken last, it would run alone while the others wait).
std::vector<std::size_t> largestFirst(const std::vector<std::size_t>& sizes);

/// Runs the codec on `n` threads (0: one per core), by selecting
/// vtkSMPTools' STDThread backend: Debian's VTK starts on its Sequential one,
/// which runs everything on the caller's thread. The output does not depend
/// on the number of threads. For programs (the command-line tool); inside
/// ParaView the application's own setting is left alone.
void setThreads(int n);

/// Runs body() with the codec on `n` threads, as a VTK class's
/// NumberOfThreads asks, and restores the application's setting after:
/// 0 takes the backend's default number (every core), on the application's
/// backend unless that is the Sequential one (Debian's ParaView starts on
/// it, which would leave the codec on one core), then on STDThread; 1 runs
/// on the caller's thread. The output does not depend on it.
void runWithThreads(int n, const std::function<void()>& body);

/// The threads parallelFor may use now.
int threads();

/// While one lives, parallelFor runs its whole range on this thread: for
/// threads that are the parallelism themselves (the pieces of a file coded
/// side by side, twc::runTogether).
class SerialScope
{
public:
  SerialScope();
  ~SerialScope();
  SerialScope(const SerialScope&) = delete;
  SerialScope& operator=(const SerialScope&) = delete;

private:
  bool Outer;
};

} // namespace twc

#endif
