// SPDX-License-Identifier: BSD-3-Clause
#include "vtkTWCRanks.h"

namespace twc
{
namespace vtk
{

vtkMultiProcessController* peers()
{
  vtkMultiProcessController* c = vtkMultiProcessController::GetGlobalController();
  return c && c->GetNumberOfProcesses() > 1 ? c : nullptr;
}

std::vector<double> Agreement::reduce(std::vector<double> v, int op)
{
  std::vector<double> out(v.size());
  if (!v.empty())
    C->AllReduce(v.data(), out.data(), static_cast<vtkIdType>(v.size()), op);
  return out;
}

void Agreement::add(ErrorSums& sums)
{
  sums.added = sum(std::move(sums.added));
  sums.largest = max(std::move(sums.largest));
}

std::vector<std::vector<double>> RanksCollective::exchange(double status, const std::vector<double>& values)
{
  // First what each rank brings, then (when all are ready) the values.
  const int n = size();
  const double head[2] = { status, static_cast<double>(values.size()) };
  std::vector<double> heads(2 * static_cast<std::size_t>(n));
  C->AllGather(head, heads.data(), 2);
  std::vector<std::vector<double>> out(n);
  bool all = true;
  for (int k = 0; k < n; ++k)
  {
    out[k] = { heads[2 * k] };
    all = all && heads[2 * k] == Ready && heads[2 * k + 1] == static_cast<double>(values.size());
  }
  if (!all)
  {
    for (int k = 0; k < n; ++k)
      if (heads[2 * k] == Ready)
        out[k].clear(); // ready, but not alike: gather calls that a failure
    return out;
  }
  std::vector<double> everything(values.size() * static_cast<std::size_t>(n));
  if (!values.empty())
    C->AllGather(values.data(), everything.data(), static_cast<vtkIdType>(values.size()));
  for (int k = 0; k < n; ++k)
    out[k].insert(out[k].end(), everything.begin() + k * values.size(), everything.begin() + (k + 1) * values.size());
  return out;
}

vtkSmartPointer<vtkMultiProcessController> coders(vtkMultiProcessController* c, bool holdsPoints)
{
  if (!c)
    return nullptr;
  double holding = holdsPoints ? 1 : 0, count = 0;
  c->AllReduce(&holding, &count, 1, vtkCommunicator::SUM_OP);
  if (count < 2)
    return nullptr;
  vtkSmartPointer<vtkMultiProcessController> group;
  group.TakeReference(c->PartitionController(holdsPoints ? 1 : 0, c->GetLocalProcessId()));
  if (!group)
    throw Error("The ranks could not form a group to share the target (the controller cannot be partitioned).");
  return holdsPoints ? group : nullptr;
}

} // namespace vtk
} // namespace twc
