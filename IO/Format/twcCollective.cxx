// SPDX-License-Identifier: BSD-3-Clause
#include "twcCollective.h"

#include "twcParallel.h"
#include "twcSequence.h" // twc::Error

#include <condition_variable>
#include <exception>
#include <mutex>
#include <string>
#include <thread>

namespace twc
{

std::vector<double> Collective::gather(const std::vector<double>& values)
{
  const std::vector<std::vector<double>> all = exchange(Ready, values);
  std::vector<double> out;
  for (std::size_t k = 0; k < all.size(); ++k)
  {
    if (all[k].empty() || all[k][0] != Ready)
    {
      // Every participant learns of it in this same round: none gathers again.
      Done = Heard = true;
      throw Error("The encoder of piece " + std::to_string(k + 1) + " of " + std::to_string(all.size()) +
        (!all[k].empty() && all[k][0] == Gone ? " stopped before the others" : " failed") +
        ", so the pieces' common target cannot be met.");
    }
    if (all[k].size() != values.size() + 1)
      throw Error("The pieces' encoders disagree on what they add up (an internal error).");
    out.insert(out.end(), all[k].begin() + 1, all[k].end());
  }
  return out;
}

std::vector<double> Collective::sum(const std::vector<double>& values)
{
  const std::vector<double> all = gather(values);
  std::vector<double> out(values.size(), 0.0);
  for (std::size_t k = 0; k * values.size() < all.size(); ++k)
    for (std::size_t i = 0; i < values.size(); ++i)
      out[i] += all[k * values.size() + i];
  return out;
}

void Collective::failed()
{
  if (Done)
    return;
  Done = true;
  exchange(Failed, {});
}

void Collective::leave()
{
  if (Done)
    return;
  Done = true;
  exchange(Gone, {});
}

namespace
{

/// Where the threads of runTogether meet: a barrier that carries each one's
/// values, and the turns to compute (at most `turns` threads outside it).
class Meeting
{
public:
  Meeting(std::size_t n, int turns)
    : Slots(n)
    , FreeTurns(turns)
  {
  }

  std::vector<std::vector<double>> exchange(std::size_t k, std::vector<double> entry)
  {
    std::unique_lock<std::mutex> lock(M);
    Slots[k] = std::move(entry);
    release(); // waiting, it leaves its turn to another
    if (++Count == Slots.size())
    {
      Published = Slots;
      Count = 0;
      ++Round;
      Arrived.notify_all();
    }
    else
    {
      const std::uint64_t round = Round;
      Arrived.wait(lock, [&] { return Round != round; });
    }
    std::vector<std::vector<double>> out = Published;
    take(lock);
    return out;
  }

  void takeTurn()
  {
    std::unique_lock<std::mutex> lock(M);
    take(lock);
  }
  void giveTurn()
  {
    std::lock_guard<std::mutex> lock(M);
    release();
  }

private:
  void take(std::unique_lock<std::mutex>& lock)
  {
    Turn.wait(lock, [&] { return FreeTurns > 0; });
    --FreeTurns;
  }
  void release()
  {
    ++FreeTurns;
    Turn.notify_one();
  }

  std::mutex M;
  std::condition_variable Arrived, Turn;
  std::vector<std::vector<double>> Slots, Published;
  std::size_t Count = 0;
  std::uint64_t Round = 0;
  int FreeTurns;
};

class ThreadCollective : public Collective
{
public:
  ThreadCollective(Meeting& meeting, std::size_t k, std::size_t n)
    : Where(meeting)
    , K(k)
    , N(n)
  {
  }
  int size() const override { return static_cast<int>(N); }
  int rank() const override { return static_cast<int>(K); }

protected:
  std::vector<std::vector<double>> exchange(double status, const std::vector<double>& values) override
  {
    std::vector<double> entry{ status };
    entry.insert(entry.end(), values.begin(), values.end());
    return Where.exchange(K, std::move(entry));
  }

private:
  Meeting& Where;
  std::size_t K, N;
};

} // namespace

void runTogether(std::size_t n, int threads, const std::function<void(std::size_t, Collective&)>& body)
{
  const int turns = threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  Meeting meeting(n, turns);
  std::vector<std::exception_ptr> errors(n);
  std::vector<bool> own(n, false); // the error is the participant's own, not a report of another's
  std::vector<std::thread> workers;
  workers.reserve(n);
  for (std::size_t k = 0; k < n; ++k)
  {
    workers.emplace_back([&, k] {
      ThreadCollective collective(meeting, k, n);
      meeting.takeTurn();
      try
      {
        // Its turn is its only thread: the codec's loops run inline here.
        const SerialScope serial;
        body(k, collective);
        collective.leave();
      }
      catch (...)
      {
        errors[k] = std::current_exception();
        own[k] = !collective.heardOfAFailure();
        try
        {
          collective.failed();
        }
        catch (...)
        {
        }
      }
      meeting.giveTurn();
    });
  }
  for (std::thread& w : workers)
    w.join();
  for (std::size_t k = 0; k < n; ++k)
    if (errors[k] && own[k])
      std::rethrow_exception(errors[k]);
  for (std::size_t k = 0; k < n; ++k)
    if (errors[k])
      std::rethrow_exception(errors[k]);
}

} // namespace twc
