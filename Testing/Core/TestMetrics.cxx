// SPDX-License-Identifier: BSD-3-Clause
// Unit tests of the error measures (twcMetrics): KG error, RMSE, max error,
// bounding-box diagonal, frame matching, size checks.
#include "twcMetrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace
{

using twc::Sequence;

/// The hand-made sequence: 3 points, 2 frames.
///   frame 0: (0,0,0) (1,0,0) (0,2,0)      time 0
///   frame 1: (0,0,1) (1,0,1) (0,2,1)      time 0.5
Sequence handMade(twc::ScalarKind kind)
{
  Sequence s;
  s.scalar = kind;
  s.numPoints = 3;
  s.numFrames = 2;
  s.times = { 0.0, 0.5 };
  s.allocatePoints();
  const double p[18] = { 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 1, 1, 0, 1, 0, 2, 1 };
  twc::visitPoints(s, [&](auto& v) {
    for (int i = 0; i < 18; ++i)
    {
      v[i] = static_cast<typename std::decay_t<decltype(v)>::value_type>(p[i]);
    }
  });
  return s;
}

void set(Sequence& s, std::size_t t, std::size_t v, int c, double x)
{
  const std::size_t i = (t * s.numPoints + v) * 3 + c;
  if (s.scalar == twc::ScalarKind::Float32)
  {
    s.points32[i] = static_cast<float>(x);
  }
  else
  {
    s.points64[i] = x;
  }
}

// ||G - E(G)||^2 of the hand-made sequence: per frame, the means are
// x 1/3, y 2/3 (z is constant), so x contributes (1/9 + 4/9 + 1/9) = 6/9 and
// y (4/9 + 4/9 + 16/9) = 24/9: 30/9 per frame, 60/9 in all.
constexpr double HandDevSq = 60.0 / 9.0;

TEST(Metrics, IdenticalSequencesHaveNoError)
{
  for (auto kind : { twc::ScalarKind::Float32, twc::ScalarKind::Float64 })
  {
    const Sequence a = handMade(kind);
    const twc::ErrorStats st = twc::compareSequences(a, a);
    EXPECT_EQ(st.kgError, 0.0);
    EXPECT_EQ(st.rmse, 0.0);
    EXPECT_EQ(st.maxError, 0.0);
    EXPECT_EQ(st.frames, 2u);
    EXPECT_EQ(st.points, 3u);
    EXPECT_DOUBLE_EQ(st.diagonal, std::sqrt(6.0)); // box [0,1] x [0,2] x [0,1]
  }
}

TEST(Metrics, HandMadeErrors)
{
  const Sequence a = handMade(twc::ScalarKind::Float64);
  Sequence b = a;
  set(b, 0, 1, 0, 1.0 + 0.3);  // point 1, frame 0, x + 0.3
  set(b, 1, 2, 2, 1.0 - 0.4);  // point 2, frame 1, z - 0.4
  const twc::ErrorStats st = twc::compareSequences(a, b);
  // Sum of squares 0.09 + 0.16 = 0.25 over V T = 6 points.
  EXPECT_NEAR(st.rmse, std::sqrt(0.25 / 6), 1e-15);
  EXPECT_NEAR(st.maxError, 0.4, 1e-15);
  EXPECT_DOUBLE_EQ(st.diagonal, std::sqrt(6.0));
  EXPECT_NEAR(st.maxErrorRelative(), 0.4 / std::sqrt(6.0), 1e-15);
  EXPECT_NEAR(st.kgError, 100 * std::sqrt(0.25 / HandDevSq), 1e-12); // 19.3649...
  EXPECT_NEAR(st.kgError, 19.364916731037084, 1e-9);
  // The measure is relative to the original: swapping the roles changes it.
  const twc::ErrorStats back = twc::compareSequences(b, a);
  EXPECT_NEAR(back.rmse, st.rmse, 1e-15);
  EXPECT_NE(back.kgError, st.kgError);
}

TEST(Metrics, ConstantOffsetGivesKnownKG)
{
  for (auto kind : { twc::ScalarKind::Float32, twc::ScalarKind::Float64 })
  {
    const Sequence a = handMade(kind);
    Sequence b = a;
    const double d[3] = { 0.125, -0.25, 0.25 }; // exact in float; |d|^2 = 0.140625
    for (std::size_t t = 0; t < 2; ++t)
    {
      for (std::size_t v = 0; v < 3; ++v)
      {
        for (int c = 0; c < 3; ++c)
        {
          set(b, t, v, c, a.coordinate(t, v, c) + d[c]);
        }
      }
    }
    const twc::ErrorStats st = twc::compareSequences(a, b);
    // KG = 100 sqrt(V T |d|^2 / ||G - E(G)||^2) = 100 sqrt(6 * 0.140625 * 9 / 60).
    EXPECT_NEAR(st.kgError, 100 * std::sqrt(6 * 0.140625 / HandDevSq), 1e-9);
    EXPECT_NEAR(st.kgError, 35.57562367689427, 1e-9);
    EXPECT_NEAR(st.rmse, std::sqrt(0.140625), 1e-12); // |d| = 0.375
    EXPECT_NEAR(st.maxError, 0.25, 1e-12);
  }
}

TEST(Metrics, KGOfARandomSequenceMatchesTheDefinition)
{
  // V = 50, T = 7, random points and random errors; KG recomputed here from
  // its definition with G a 3V x T matrix and E(G) the per-frame means.
  std::mt19937 rng(17);
  std::normal_distribution<double> g(0.0, 1.0);
  Sequence a;
  a.scalar = twc::ScalarKind::Float64;
  a.numPoints = 50;
  a.numFrames = 7;
  a.allocatePoints();
  for (double& x : a.points64)
  {
    x = 3 * g(rng) + 10;
  }
  Sequence b = a;
  for (double& x : b.points64)
  {
    x += 0.01 * g(rng);
  }
  double num = 0, den = 0, worst = 0;
  for (std::size_t t = 0; t < 7; ++t)
  {
    for (int c = 0; c < 3; ++c)
    {
      double mean = 0;
      for (std::size_t v = 0; v < 50; ++v)
      {
        mean += a.coordinate(t, v, c) / 50;
      }
      for (std::size_t v = 0; v < 50; ++v)
      {
        const double e = a.coordinate(t, v, c) - b.coordinate(t, v, c);
        num += e * e;
        worst = std::max(worst, std::abs(e));
        den += (a.coordinate(t, v, c) - mean) * (a.coordinate(t, v, c) - mean);
      }
    }
  }
  const twc::ErrorStats st = twc::compareSequences(a, b);
  EXPECT_NEAR(st.kgError, 100 * std::sqrt(num / den), 1e-9);
  EXPECT_NEAR(st.rmse, std::sqrt(num / (50 * 7)), 1e-12);
  EXPECT_EQ(st.maxError, worst);
  // KG ignores a common translation of each frame of the original: the
  // deviation from the mean does not change (shift frame 3 of both).
  Sequence a2 = a, b2 = b;
  for (std::size_t v = 0; v < 50; ++v)
  {
    for (int c = 0; c < 3; ++c)
    {
      a2.points64[(3 * 50 + v) * 3 + c] += 100;
      b2.points64[(3 * 50 + v) * 3 + c] += 100;
    }
  }
  EXPECT_NEAR(twc::compareSequences(a2, b2).kgError, st.kgError, 1e-9);
}

TEST(Metrics, SumsOverPartsGiveTheWholesErrors)
{
  // The ranks of a parallel run each add up their points (ErrorSums); the
  // sums of 3 uneven parts give compareSequences of the whole, though each
  // part's own means differ from the whole's.
  std::mt19937 rng(23);
  std::normal_distribution<double> g(0.0, 1.0);
  Sequence a;
  a.scalar = twc::ScalarKind::Float64;
  a.numPoints = 60;
  a.numFrames = 5;
  a.allocatePoints();
  for (std::size_t i = 0; i < a.points64.size(); ++i)
    a.points64[i] = 2 * g(rng) + (i % 3 == 0 ? 40 : 5); // far from the origin in x
  Sequence b = a;
  for (double& x : b.points64)
    x += 0.02 * g(rng);
  const auto part = [](const Sequence& s, std::size_t first, std::size_t count) {
    Sequence p = s;
    p.numPoints = count;
    p.points64.clear();
    for (std::size_t t = 0; t < s.numFrames; ++t)
      p.points64.insert(p.points64.end(), s.points64.begin() + (t * s.numPoints + first) * 3,
        s.points64.begin() + (t * s.numPoints + first + count) * 3);
    return p;
  };
  twc::ErrorSums total(5);
  for (const auto& [first, count] : { std::pair<std::size_t, std::size_t>{ 0, 7 }, { 7, 40 }, { 47, 13 } })
  {
    twc::ErrorSums one(5);
    one.add(part(a, first, count), part(b, first, count));
    for (std::size_t i = 0; i < total.added.size(); ++i)
      total.added[i] += one.added[i];
    for (std::size_t i = 0; i < total.largest.size(); ++i)
      total.largest[i] = std::max(total.largest[i], one.largest[i]);
  }
  const twc::ErrorStats whole = twc::compareSequences(a, b), added = total.stats();
  EXPECT_NEAR(added.kgError / whole.kgError, 1.0, 1e-9);
  EXPECT_NEAR(added.rmse / whole.rmse, 1.0, 1e-12);
  EXPECT_EQ(added.maxError, whole.maxError);
  EXPECT_NEAR(added.diagonal, whole.diagonal, 1e-12);
  EXPECT_EQ(added.points, 60u);
  // A part that is the whole: the same errors.
  twc::ErrorSums all(5);
  all.add(a, b);
  EXPECT_NEAR(all.stats().kgError / whole.kgError, 1.0, 1e-9);
  EXPECT_THROW(all.add(part(a, 0, 3), b), twc::Error);
}

TEST(Metrics, DegenerateOriginal)
{
  // All points at one place: ||G - E(G)|| = 0; KG is 0 if equal, else 100.
  Sequence a;
  a.scalar = twc::ScalarKind::Float64;
  a.numPoints = 2;
  a.numFrames = 1;
  a.allocatePoints();
  EXPECT_EQ(twc::compareSequences(a, a).kgError, 0.0);
  Sequence b = a;
  b.points64[0] = 1e-3;
  EXPECT_EQ(twc::compareSequences(a, b).kgError, 100.0);
  EXPECT_EQ(twc::compareSequences(a, b).diagonal, 0.0);
  EXPECT_EQ(twc::compareSequences(a, b).maxErrorRelative(), 0.0);
}

TEST(Metrics, FrameMapComparesReducedFrameRate)
{
  const Sequence a = handMade(twc::ScalarKind::Float64);
  // A decoded sequence of one frame standing for original frame 1.
  Sequence d;
  d.scalar = twc::ScalarKind::Float64;
  d.numPoints = 3;
  d.numFrames = 1;
  d.times = { 0.5 };
  d.points64.assign(a.points64.begin() + 9, a.points64.end());
  const twc::ErrorStats same = twc::compareSequences(a, d, { 1 });
  EXPECT_EQ(same.frames, 1u);
  EXPECT_EQ(same.kgError, 0.0);
  EXPECT_EQ(same.rmse, 0.0);
  // Against frame 0 every point is off by 1 in z: rmse 1, max 1,
  // KG = 100 sqrt(3 / (30/9)).
  const twc::ErrorStats other = twc::compareSequences(a, d, { 0 });
  EXPECT_NEAR(other.rmse, 1.0, 1e-15);
  EXPECT_NEAR(other.maxError, 1.0, 1e-15);
  EXPECT_NEAR(other.kgError, 100 * std::sqrt(3.0 / (30.0 / 9.0)), 1e-12);
  // The diagonal is the original's over all frames.
  EXPECT_DOUBLE_EQ(other.diagonal, std::sqrt(6.0));
}

TEST(Metrics, MismatchedSizesThrow)
{
  const Sequence a = handMade(twc::ScalarKind::Float64);
  Sequence fewerPoints = a;
  fewerPoints.numPoints = 2;
  fewerPoints.points64.resize(12);
  EXPECT_THROW(twc::compareSequences(a, fewerPoints), twc::Error);
  Sequence oneFrame = a;
  oneFrame.numFrames = 1;
  oneFrame.times.resize(1);
  oneFrame.points64.resize(9);
  EXPECT_THROW(twc::compareSequences(a, oneFrame), twc::Error);
  EXPECT_THROW(twc::compareSequences(a, oneFrame, { 0, 1 }), twc::Error); // map too long
  EXPECT_THROW(twc::compareSequences(a, oneFrame, { 2 }), twc::Error);    // past the end
  EXPECT_NO_THROW(twc::compareSequences(a, oneFrame, { 1 }));
  // twc::Error is a std::runtime_error with a sentence.
  try
  {
    twc::compareSequences(a, fewerPoints);
    FAIL() << "no exception";
  }
  catch (const std::runtime_error& e)
  {
    EXPECT_NE(std::string(e.what()).find("points"), std::string::npos) << e.what();
  }
}

TEST(Metrics, MatchFramesByTime)
{
  const std::vector<double> orig = { 0.0, 1.0, 2.0, 3.0, 10.0 };
  EXPECT_EQ(twc::matchFramesByTime(orig, orig), (std::vector<std::size_t>{ 0, 1, 2, 3, 4 }));
  EXPECT_EQ(twc::matchFramesByTime(orig, { 0.0, 2.0, 10.0 }),
    (std::vector<std::size_t>{ 0, 2, 4 }));
  // Nearest, on either side, and clamped at both ends.
  EXPECT_EQ(twc::matchFramesByTime(orig, { 0.4, 0.6, 2.49, 2.51, 6.4, 6.6, -5.0, 99.0 }),
    (std::vector<std::size_t>{ 0, 1, 2, 3, 3, 4, 0, 4 }));
  EXPECT_TRUE(twc::matchFramesByTime(orig, {}).empty());
  EXPECT_EQ(twc::matchFramesByTime({ 7.0 }, { 1.0, 7.0, 9.0 }),
    (std::vector<std::size_t>{ 0, 0, 0 }));
}

TEST(Metrics, BitsPerVertexPerFrame)
{
  // 1000 bytes for 100 vertices over 20 frames: 8000 / 2000 = 4 bpvf.
  EXPECT_DOUBLE_EQ(twc::bitsPerVertexPerFrame(1000, 100, 20), 4.0);
  EXPECT_DOUBLE_EQ(twc::bitsPerVertexPerFrame(3, 2, 3), 4.0);
}

} // namespace
