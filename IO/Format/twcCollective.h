// SPDX-License-Identifier: BSD-3-Clause
// One target for several encoders at once. The pieces of a file are coded
// each by its own encoder (on its own thread, or on its own MPI rank), and a
// rate or KG error target for the whole file needs one lambda for all of
// them: the rate control's search then measures the whole file, each probe
// adding up what every piece took. The encoders meet at those sums, each
// running the same search on the same figures, so that they take the same
// path and end on the same lambda.
//
// A participant that fails must not leave the others waiting: it calls
// failed(), and the others' next gather throws in words.
#ifndef twcCollective_h
#define twcCollective_h

#include <cstddef>
#include <functional>
#include <memory>
#include <vector>

namespace twc
{

class Collective
{
public:
  virtual ~Collective() = default;
  virtual int size() const = 0;
  virtual int rank() const = 0;

  /// Every participant's `values` (of one length on all of them), in
  /// participant order. Throws twc::Error when another participant failed.
  std::vector<double> gather(const std::vector<double>& values);
  /// The sums of `values` over the participants, added in participant
  /// order (so that every participant gets the very same doubles).
  std::vector<double> sum(const std::vector<double>& values);
  double sum(double value) { return sum(std::vector<double>{ value })[0]; }

  /// This participant stops on an error: unless it is done(), the others'
  /// next gather throws instead of waiting for it.
  void failed();
  /// This participant has finished: if it is not done, the others are
  /// told (their next gather throws) rather than left waiting.
  void leave();
  /// This participant will gather no more (and neither will the others,
  /// which take the same path): a failure after this one concerns nobody.
  void done() { Done = true; }
  bool isDone() const { return Done; }
  /// A gather threw because another participant failed or left.
  bool heardOfAFailure() const { return Heard; }

protected:
  /// A participant's status in a round: on the common path, failed, or
  /// gone without being done (a path the others did not take).
  static constexpr double Ready = 1, Failed = 0, Gone = 2;
  /// One round: every participant's status and values (`values` is empty
  /// unless Ready). The result holds, per participant, its status then its
  /// values, those of the others only when every one was Ready.
  virtual std::vector<std::vector<double>> exchange(double status, const std::vector<double>& values) = 0;

private:
  bool Done = false, Heard = false;
};

/// Runs body(k, collective) for k in [0, n) on n threads that meet through
/// their collectives; at most `threads` of them compute at any time (0: one
/// per core), the others waiting for their turn, and the codec's parallel
/// loops run on each body's own thread. Rethrows the first error (a
/// participant's own, not the others' "piece k failed").
void runTogether(std::size_t n, int threads, const std::function<void(std::size_t, Collective&)>& body);

} // namespace twc

#endif
