// SPDX-License-Identifier: BSD-3-Clause
#include "twcParallel.h"

#include <vtkSMPTools.h>

#include <algorithm>
#include <exception>
#include <thread>
#include <mutex>
#include <string>

namespace twc
{

namespace
{
thread_local bool Serial = false;
} // namespace

SerialScope::SerialScope()
  : Outer(Serial)
{
  Serial = true;
}

SerialScope::~SerialScope()
{
  Serial = Outer;
}

void parallelFor(std::size_t n, std::size_t grain,
  const std::function<void(std::size_t, std::size_t)>& body)
{
  if (n == 0)
  {
    return;
  }
  if (n <= grain || Serial)
  {
    body(0, n);
    return;
  }
  // An exception must not escape a worker thread (that would terminate the
  // program): keep the first one and rethrow it in the caller's thread.
  std::exception_ptr failure;
  std::mutex lock;
  vtkSMPTools::For(static_cast<vtkIdType>(0), static_cast<vtkIdType>(n),
    static_cast<vtkIdType>(grain), [&](vtkIdType b, vtkIdType e) {
      try
      {
        body(static_cast<std::size_t>(b), static_cast<std::size_t>(e));
      }
      catch (...)
      {
        std::lock_guard<std::mutex> guard(lock);
        if (!failure)
        {
          failure = std::current_exception();
        }
      }
    });
  if (failure)
  {
    std::rethrow_exception(failure);
  }
}

std::vector<std::size_t> largestFirst(const std::vector<std::size_t>& sizes)
{
  std::vector<std::size_t> order(sizes.size());
  for (std::size_t i = 0; i < order.size(); ++i)
    order[i] = i;
  std::stable_sort(order.begin(), order.end(),
    [&](std::size_t a, std::size_t b) { return sizes[a] > sizes[b]; });
  return order;
}

void setThreads(int n)
{
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int wanted = n > 0 ? n : cores;
  if (wanted > 1)
  {
    vtkSMPTools::SetBackend("STDThread");
    // Segments are decoded in parallel and each one's bands too: without
    // nesting, a group with fewer segments than threads would run alone.
    vtkSMPTools::SetNestedParallelism(true);
  }
  vtkSMPTools::Initialize(wanted);
}

void runWithThreads(int n, const std::function<void()>& body)
{
  const std::string current = vtkSMPTools::GetBackend() ? vtkSMPTools::GetBackend() : "Sequential";
  const std::string backend = n == 1 ? "Sequential" : (current == "Sequential" ? "STDThread" : current);
  // LocalScope restores the configuration when the body returns; an
  // exception is carried past it so that the restore always runs.
  std::exception_ptr failure;
  vtkSMPTools::LocalScope(vtkSMPTools::Config{ std::max(n, 0), backend, true }, [&] {
    try
    {
      body();
    }
    catch (...)
    {
      failure = std::current_exception();
    }
  });
  if (failure)
    std::rethrow_exception(failure);
}

int threads()
{
  if (Serial)
    return 1;
  return vtkSMPTools::GetEstimatedNumberOfThreads();
}

} // namespace twc
