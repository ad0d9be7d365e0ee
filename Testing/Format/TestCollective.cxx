// SPDX-License-Identifier: BSD-3-Clause
// The meeting of the encoders of a file's pieces (twcCollective): the same
// sums on every participant, and a failure that stops them all instead of
// leaving them waiting.
#include "twcCollective.h"
#include "twcSequence.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>
#include <thread>

TEST(Collective, EveryParticipantGetsTheSameSumsInOneOrder)
{
  const std::size_t n = 5;
  std::vector<std::vector<double>> seen(n);
  std::vector<std::vector<double>> gathered(n);
  twc::runTogether(n, 2, [&](std::size_t k, twc::Collective& c) {
    EXPECT_EQ(c.size(), static_cast<int>(n));
    EXPECT_EQ(c.rank(), static_cast<int>(k));
    // Values whose sum depends on the order of the additions.
    for (int round = 0; round < 20; ++round)
      seen[k].push_back(c.sum(k == 0 ? 1e16 : 1.0 + 0.1 * round));
    gathered[k] = c.gather({ static_cast<double>(k), -static_cast<double>(k) });
    c.done();
  });
  for (std::size_t k = 0; k < n; ++k)
  {
    EXPECT_EQ(seen[k], seen[0]) << "participant " << k;
    EXPECT_EQ(gathered[k], (std::vector<double>{ 0, -0.0, 1, -1, 2, -2, 3, -3, 4, -4 }));
  }
  // In participant order: 1e16 first, then four small terms, each lost.
  EXPECT_EQ(seen[0][0], 1e16 + 1.0 + 1.0 + 1.0 + 1.0);
}

TEST(Collective, AtMostTheGivenNumberOfParticipantsComputeAtOnce)
{
  for (int threads : { 1, 2 })
  {
    std::atomic<int> running{ 0 }, most{ 0 };
    twc::runTogether(4, threads, [&](std::size_t, twc::Collective& c) {
      for (int round = 0; round < 5; ++round)
      {
        const int now = ++running;
        int m = most.load();
        while (now > m && !most.compare_exchange_weak(m, now))
        {
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
        --running;
        c.sum(1.0);
      }
      c.done();
    });
    EXPECT_LE(most.load(), threads);
    EXPECT_GE(most.load(), 1);
  }
}

TEST(Collective, AFailureStopsEveryParticipantWithItsOwnWords)
{
  std::atomic<int> heard{ 0 };
  try
  {
    twc::runTogether(4, 0, [&](std::size_t k, twc::Collective& c) {
      c.sum(1.0);
      if (k == 2)
        throw twc::Error("piece 3 ran out of disk");
      try
      {
        c.sum(2.0); // the others wait here: they must hear of it, not hang
      }
      catch (const twc::Error& e)
      {
        EXPECT_NE(std::string(e.what()).find("piece 3 of 4 failed"), std::string::npos) << e.what();
        ++heard;
        throw;
      }
      ADD_FAILURE() << "participant " << k << " went on";
    });
    FAIL() << "no error";
  }
  catch (const twc::Error& e)
  {
    EXPECT_STREQ(e.what(), "piece 3 ran out of disk"); // the cause, not its echoes
  }
  EXPECT_EQ(heard.load(), 3);
}

TEST(Collective, AParticipantThatLeavesEarlyIsNotWaitedFor)
{
  try
  {
    twc::runTogether(3, 0, [&](std::size_t k, twc::Collective& c) {
      if (k == 1)
        return; // a path the others did not take
      c.sum(1.0);
      c.done();
    });
    FAIL() << "no error";
  }
  catch (const twc::Error& e)
  {
    EXPECT_NE(std::string(e.what()).find("piece 2 of 3 stopped before the others"), std::string::npos) << e.what();
  }
  // Done after its last gather, a participant may leave: nobody waits.
  std::vector<double> sums(3);
  twc::runTogether(3, 0, [&](std::size_t k, twc::Collective& c) {
    sums[k] = c.sum(static_cast<double>(k));
    c.done();
    if (k == 0)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
  });
  EXPECT_EQ(sums, (std::vector<double>{ 3, 3, 3 }));
}
