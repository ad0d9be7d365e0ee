// SPDX-License-Identifier: BSD-3-Clause
#include "twcParallel.h"

#include <vtkSMPTools.h>

namespace twc
{

void parallelFor(std::size_t n, std::size_t grain,
  const std::function<void(std::size_t, std::size_t)>& body)
{
  if (n == 0)
  {
    return;
  }
  if (n <= grain)
  {
    body(0, n);
    return;
  }
  vtkSMPTools::For(static_cast<vtkIdType>(0), static_cast<vtkIdType>(n),
    static_cast<vtkIdType>(grain), [&](vtkIdType b, vtkIdType e) {
      body(static_cast<std::size_t>(b), static_cast<std::size_t>(e));
    });
}

} // namespace twc
