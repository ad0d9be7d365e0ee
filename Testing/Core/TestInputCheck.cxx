// SPDX-License-Identifier: BSD-3-Clause
// Input checks before coding: coordinates the transform cannot carry, outliers,
// and a quantizer that never casts a NaN.
#include "twcInputCheck.h"
#include "twcQuantizer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace
{
twc::Sequence ring(std::size_t points, std::size_t frames, twc::ScalarKind scalar)
{
  twc::Sequence s;
  s.scalar = scalar;
  s.numPoints = points;
  s.numFrames = frames;
  s.allocatePoints();
  twc::visitPoints(s, [&](auto& p) {
    for (std::size_t t = 0; t < frames; ++t)
      for (std::size_t i = 0; i < points; ++i)
      {
        const double a = 6.283185307179586 * static_cast<double>(i) / static_cast<double>(points);
        p[(t * points + i) * 3 + 0] = static_cast<float>(std::cos(a));
        p[(t * points + i) * 3 + 1] = static_cast<float>(std::sin(a));
        p[(t * points + i) * 3 + 2] = static_cast<float>(0.1 * std::sin(0.3 * static_cast<double>(t) + a));
      }
  });
  for (std::size_t t = 0; t < frames; ++t)
    s.times.push_back(static_cast<double>(t));
  return s;
}
} // namespace

TEST(InputCheck, GrowthBoundsTheTransform)
{
  // [2,0]: |h| <= 2 M per level, no update.
  EXPECT_DOUBLE_EQ(twc::transformGrowth(twc::WaveletScheme::W20, 1), 2.0);
  // [4,2]: sum|P| = 1.25, so |h| <= 2.25 M and |l| <= (1 + 0.5 * 2.25) M.
  EXPECT_DOUBLE_EQ(twc::transformGrowth(twc::WaveletScheme::W42, 2), 2.25 * 2.25);
  // The bound holds on the real transform of the worst input: +-M alternating.
  std::vector<double> x(64 * 3);
  for (std::size_t i = 0; i < x.size(); ++i)
    x[i] = (i / 3) % 2 ? -1.0 : 1.0;
  twc::forwardTransform(x.data(), 64, 3, twc::WaveletScheme::W62, 4);
  double largest = 0;
  for (double v : x)
    largest = std::max(largest, std::abs(v));
  EXPECT_LE(largest, twc::transformGrowth(twc::WaveletScheme::W62, 4));
}

TEST(InputCheck, CoordinatesBeyondTheFloatTransformAreRefused)
{
  twc::Sequence s = ring(50, 16, twc::ScalarKind::Float32);
  EXPECT_NO_THROW(twc::checkTransformRange(s, twc::WaveletScheme::W42, 4));
  s.points32[(3 * 50 + 7) * 3 + 1] = 3.0e38f;
  try
  {
    twc::checkTransformRange(s, twc::WaveletScheme::W42, 4);
    FAIL() << "3e38 passed";
  }
  catch (const twc::Error& e)
  {
    EXPECT_NE(std::string(e.what()).find("Point 7 of time step 3"), std::string::npos) << e.what();
  }
  // In float64 the same magnitude is carried.
  twc::Sequence d = ring(50, 16, twc::ScalarKind::Float64);
  d.points64[(3 * 50 + 7) * 3 + 1] = 3.0e38;
  EXPECT_NO_THROW(twc::checkTransformRange(d, twc::WaveletScheme::W42, 4));
}

TEST(InputCheck, OutliersAreFoundWithTheirPointAndFrame)
{
  twc::Sequence s = ring(200, 20, twc::ScalarKind::Float64);
  EXPECT_TRUE(twc::findOutliers(s).empty());
  s.points64[(7 * 200 + 11) * 3 + 1] = 1.0e30;
  s.points64[(2 * 200 + 5) * 3 + 0] = -5.0e3;
  const twc::OutlierReport r = twc::findOutliers(s);
  ASSERT_EQ(r.count, 2u);
  ASSERT_EQ(r.outliers.size(), 2u);
  EXPECT_EQ(r.outliers[0].frame, 7u);
  EXPECT_EQ(r.outliers[0].point, 11u);
  EXPECT_EQ(r.outliers[0].coordinate, 1);
  EXPECT_EQ(r.outliers[1].point, 5u);
  EXPECT_NEAR(r.extent, 2.0, 0.05);
  EXPECT_NE(r.describe().find("Point 11 of time step 7 has y = 1e+30"), std::string::npos)
    << r.describe();
  // A point 50 extents away is not flagged at the default factor of 100.
  s.points64[(7 * 200 + 11) * 3 + 1] = 100.0;
  s.points64[(2 * 200 + 5) * 3 + 0] = 0.5;
  EXPECT_TRUE(twc::findOutliers(s).empty());
}

TEST(InputCheck, QuantizerClampsNaNAndHugeValues)
{
  const twc::QuantizerParams q[3] = { { 1e-3, 0.5, 0 }, { 1e-3, 0.5, 0 }, { 1e-3, 0.5, 0 } };
  const float v[3] = { std::numeric_limits<float>::quiet_NaN(), 3.0e38f, -3.0e38f };
  std::int32_t out[3];
  EXPECT_FALSE(twc::quantize(v, 3, q, out));
  EXPECT_EQ(out[1], twc::MaxQuantizedMagnitude);
  EXPECT_EQ(out[2], -twc::MaxQuantizedMagnitude);
}
