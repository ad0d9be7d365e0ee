// SPDX-License-Identifier: BSD-3-Clause
// What the TWC classes do together on the ranks of a parallel ParaView
// (pvbatch, pvserver): agree that a step worked everywhere, add up figures,
// and share one rate or KG error target between the ranks' pieces. Used by
// the quantizer, the error filter and the parallel writer of TWC::IO.
#ifndef vtkTWCRanks_h
#define vtkTWCRanks_h

#include "twcCodec.h"
#include "twcCollective.h"
#include "twcMetrics.h"
#include "twcSequence.h"

#include "vtkCommunicator.h"
#include "vtkMultiProcessController.h"
#include "vtkSmartPointer.h"

#include <exception>
#include <string>
#include <vector>

namespace twc
{
namespace vtk
{

/// The global controller when this process runs with others, else null.
vtkMultiProcessController* peers();

/// Every step runs on every rank; a failure on one is made known to all at
/// the end of the step, so that none waits for the others.
class Agreement
{
public:
  /// `what` names the work in the others' message ("write its piece").
  Agreement(vtkMultiProcessController* c, std::string what)
    : C(c)
    , What(std::move(what))
  {
  }
  /// Runs `step`; then all ranks learn whether it worked on every one, and
  /// throw twc::Error (their own words where they failed) if not.
  template <class F>
  void run(F&& step)
  {
    double failed = 0;
    try
    {
      step();
    }
    catch (const std::exception& e) // twc::Error in words; also std::bad_alloc
    {
      Message = e.what();
      failed = 1;
    }
    if (max({ failed })[0] > 0)
    {
      throw Error(failed > 0 ? Message
                             : "Another rank could not " + What + " (its own error says why).");
    }
  }
  std::vector<double> sum(std::vector<double> v) { return reduce(std::move(v), vtkCommunicator::SUM_OP); }
  std::vector<double> max(std::vector<double> v) { return reduce(std::move(v), vtkCommunicator::MAX_OP); }
  /// The sums behind the errors (twc::ErrorSums) over every rank.
  void add(ErrorSums& sums);

private:
  std::vector<double> reduce(std::vector<double> v, int op);
  vtkMultiProcessController* C;
  std::string What, Message;
};

/// The ranks that code a piece, meeting through their own controller (the
/// ranks without points take no part in the search).
class RanksCollective : public Collective
{
public:
  explicit RanksCollective(vtkMultiProcessController* c)
    : C(c)
  {
  }
  int size() const override { return C->GetNumberOfProcesses(); }
  int rank() const override { return C->GetLocalProcessId(); }

protected:
  std::vector<std::vector<double>> exchange(double status, const std::vector<double>& values) override;

private:
  vtkMultiProcessController* C;
};

/// Collective on `c`: the controller of the ranks for which `holdsPoints`
/// (null on the others, and when fewer than two ranks hold points).
vtkSmartPointer<vtkMultiProcessController> coders(vtkMultiProcessController* c, bool holdsPoints);

/// `encode(seq, opt)` as one of the ranks of `coders` (which may be null: a
/// target of its own), sharing the target that `opt.shared` describes; a
/// failure here is told to the others before it is thrown.
template <class Encode>
auto encodeAmongRanks(vtkMultiProcessController* coders, EncoderOptions opt, Encode&& encode)
{
  if (!coders)
    return encode(opt);
  RanksCollective together(coders);
  opt.shared.collective = &together;
  try
  {
    auto result = encode(opt);
    together.leave();
    return result;
  }
  catch (...)
  {
    if (!together.heardOfAFailure())
      together.failed(); // the others must not wait for this rank
    throw;
  }
}

} // namespace vtk
} // namespace twc

#endif
