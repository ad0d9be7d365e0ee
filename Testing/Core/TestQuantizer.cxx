// SPDX-License-Identifier: BSD-3-Clause
// Unit tests of the dead-zone scalar quantizer (twcQuantizer).
#include "twcQuantizer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

namespace
{

using twc::QuantizerParams;

QuantizerParams make(double step, double rounding, double offset)
{
  QuantizerParams p;
  p.step = step;
  p.rounding = rounding;
  p.offset = offset;
  return p;
}

TEST(Quantizer, MaxErrorFormula)
{
  // Uniform: half a step.
  EXPECT_DOUBLE_EQ(make(1.0, 0.5, 0.0).maxError(), 0.5);
  EXPECT_DOUBLE_EQ(make(0.25, 0.5, 0.0).maxError(), 0.125);
  // Dead zone 0.3: zero bin |c| < 0.7 step; bins [q - 0.3, q + 0.7) rebuilt
  // at q + offset. offset 0: max(0.7, 0.3, 0.7) = 0.7; offset -0.1:
  // max(0.7, 0.2, 0.8) = 0.8.
  EXPECT_DOUBLE_EQ(make(2.0, 0.3, 0.0).maxError(), 1.4);
  EXPECT_DOUBLE_EQ(make(2.0, 0.3, -0.1).maxError(), 1.6);
  // Offset -1/2 with rounding 1/2: bin [q - 1/2, q + 1/2) rebuilt at q - 1/2: one step.
  EXPECT_DOUBLE_EQ(make(1.0, 0.5, -0.5).maxError(), 1.0);
}

TEST(Quantizer, KnownIndices)
{
  const QuantizerParams uni[3] = { make(1.0, 0.5, 0.0), make(0.5, 0.5, 0.0), make(2.0, 0.25, 0.0) };
  // x: step 1, rounding 1/2; y: step 1/2; z: step 2 with a dead zone (|c| < 1.5 -> 0).
  const double v[12] = {
    0.49, 0.2, 1.49,  //
    0.5, 0.25, 1.5,   //
    -0.5, -0.76, -1.5, //
    -2.6, 10.0, 4.4,  //
  };
  const std::int32_t expected[12] = {
    0, 0, 0,   //
    1, 1, 1,   //
    -1, -2, -1, //
    -3, 20, 2, //
  };
  std::int32_t q[12];
  ASSERT_TRUE(twc::quantize(v, 12, uni, q));
  for (int i = 0; i < 12; ++i)
  {
    EXPECT_EQ(q[i], expected[i]) << "i=" << i;
  }
  double back[12];
  twc::dequantize(q, 12, uni, back);
  const double rebuilt[12] = {
    0, 0, 0,      //
    1, 0.5, 2,    //
    -1, -1, -2,   //
    -3, 10, 4,    //
  };
  for (int i = 0; i < 12; ++i)
  {
    EXPECT_EQ(back[i], rebuilt[i]) << "i=" << i;
  }
}

template <class Real>
void checkBound(const QuantizerParams& p, double spread, unsigned seed, double* worstRatio)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(-spread, spread);
  const std::size_t n = 3 * 20000;
  std::vector<Real> v(n), back(n);
  for (Real& x : v)
  {
    x = static_cast<Real>(uni(rng));
  }
  const QuantizerParams ps[3] = { p, p, p };
  std::vector<std::int32_t> q(n);
  ASSERT_TRUE(twc::quantize(v.data(), n, ps, q.data()));
  twc::dequantize(q.data(), n, ps, back.data());
  const double bound = p.maxError();
  // fp slack: the reconstruction is rounded to Real.
  const double slack = 4 * std::numeric_limits<Real>::epsilon() * (spread + p.step);
  double worst = 0;
  for (std::size_t i = 0; i < n; ++i)
  {
    const double e = std::abs(static_cast<double>(back[i]) - static_cast<double>(v[i]));
    ASSERT_LE(e, bound + slack) << "value " << v[i] << " step " << p.step << " rounding "
                                << p.rounding << " offset " << p.offset;
    worst = std::max(worst, e);
  }
  *worstRatio = worst / bound;
}

TEST(Quantizer, ErrorWithinMaxErrorForRandomValues)
{
  const double steps[] = { 1e-3, 0.037, 0.5, 3.0 };
  const double roundings[] = { 0.5, 0.4, 0.3, 0.2 };
  const double offsets[] = { 0.0, -0.05, -0.2, -0.5 };
  unsigned seed = 1;
  for (double step : steps)
  {
    for (double r : roundings)
    {
      for (double o : offsets)
      {
        double worst = 0;
        const QuantizerParams p = make(step, r, o);
        checkBound<double>(p, 40 * step, seed++, &worst);
        // 20000 uniform values over 80 bins find the worst case closely.
        EXPECT_GT(worst, 0.98) << "step " << step << " rounding " << r << " offset " << o;
        checkBound<float>(p, 40 * step, seed++, &worst);
        EXPECT_GT(worst, 0.98) << "float, step " << step << " rounding " << r << " offset " << o;
      }
    }
  }
}

TEST(Quantizer, UniformBoundIsHalfAStepAndIsReached)
{
  const QuantizerParams p = make(0.1, 0.5, 0.0);
  EXPECT_DOUBLE_EQ(p.maxError(), 0.05);
  double worst = 0;
  checkBound<double>(p, 100.0, 42u, &worst);
  EXPECT_GT(worst, 0.49 / 0.5);
}

TEST(Quantizer, RefusesIndicesAboveTheMaximum)
{
  const QuantizerParams p[3] = { make(1.0, 0.5, 0.0), make(1.0, 0.5, 0.0), make(1.0, 0.5, 0.0) };
  std::int32_t q[3];
  const double maxQ = static_cast<double>(twc::MaxQuantizedMagnitude);
  {
    const double v[3] = { maxQ, -maxQ, 0.0 }; // exactly the largest index
    ASSERT_TRUE(twc::quantize(v, 3, p, q));
    EXPECT_EQ(q[0], twc::MaxQuantizedMagnitude);
    EXPECT_EQ(q[1], -twc::MaxQuantizedMagnitude);
  }
  {
    const double v[3] = { 0.0, maxQ + 0.5, 0.0 }; // rounds to 2^30
    EXPECT_FALSE(twc::quantize(v, 3, p, q));
  }
  {
    const double v[3] = { 0.0, 0.0, -1e12 };
    EXPECT_FALSE(twc::quantize(v, 3, p, q));
  }
  {
    const float v[3] = { 0.0f, std::numeric_limits<float>::infinity(), 0.0f };
    EXPECT_FALSE(twc::quantize(v, 3, p, q));
  }
  {
    // A tiny step makes an ordinary value overflow.
    const QuantizerParams tiny[3] = { make(1e-12, 0.5, 0.0), make(1.0, 0.5, 0.0),
      make(1.0, 0.5, 0.0) };
    const double v[6] = { 0.0, 5.0, 5.0, 0.01, 5.0, 5.0 };
    std::int32_t q6[6];
    EXPECT_FALSE(twc::quantize(v, 6, tiny, q6));
  }
}

TEST(Quantizer, PerCoordinateParameters)
{
  // The same value in x, y, z with steps 1, 10, 100: params[i % 3].
  const QuantizerParams p[3] = { make(1.0, 0.5, 0.0), make(10.0, 0.5, 0.0),
    make(100.0, 0.5, -0.25) };
  const double v[9] = { 345.0, 345.0, 345.0, -72.0, -72.0, -72.0, 7.0, 7.0, 7.0 };
  std::int32_t q[9];
  ASSERT_TRUE(twc::quantize(v, 9, p, q));
  const std::int32_t expected[9] = { 345, 35, 3, -72, -7, -1, 7, 1, 0 };
  for (int i = 0; i < 9; ++i)
  {
    EXPECT_EQ(q[i], expected[i]) << "i=" << i;
  }
  float back[9];
  twc::dequantize(q, 9, p, back);
  const float rebuilt[9] = { 345, 350, 275, -72, -70, -75, 7, 10, 0 };
  for (int i = 0; i < 9; ++i)
  {
    EXPECT_FLOAT_EQ(back[i], rebuilt[i]) << "i=" << i;
  }
}

TEST(Quantizer, ZeroStaysZeroAndSignIsSymmetric)
{
  const QuantizerParams p[3] = { make(0.3, 0.5, -0.1), make(0.7, 0.35, -0.2),
    make(1.1, 0.2, 0.0) };
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(-20.0, 20.0);
  const std::size_t n = 3000;
  std::vector<double> v(n), neg(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    v[i] = i < 6 ? (i < 3 ? 0.0 : -0.0) : uni(rng);
    neg[i] = -v[i];
  }
  std::vector<std::int32_t> q(n), qn(n);
  ASSERT_TRUE(twc::quantize(v.data(), n, p, q.data()));
  ASSERT_TRUE(twc::quantize(neg.data(), n, p, qn.data()));
  std::vector<double> back(n), backn(n);
  twc::dequantize(q.data(), n, p, back.data());
  twc::dequantize(qn.data(), n, p, backn.data());
  for (std::size_t i = 0; i < 6; ++i)
  {
    EXPECT_EQ(q[i], 0);
    EXPECT_EQ(back[i], 0.0);
  }
  for (std::size_t i = 0; i < n; ++i)
  {
    ASSERT_EQ(qn[i], -q[i]) << v[i];
    ASSERT_EQ(backn[i], -back[i]) << v[i];
    // The index has the sign of the value (or is 0).
    ASSERT_TRUE(q[i] == 0 || (q[i] > 0) == (v[i] > 0)) << v[i];
  }
}

} // namespace
