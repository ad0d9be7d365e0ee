// SPDX-License-Identifier: BSD-3-Clause
// The generalized Gaussian model and the model-based allocator.
#include "twcAllocator.h"
#include "twcGGDModel.h"
#include "twcQuantizer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

namespace
{
std::vector<double> laplacian(std::size_t n, double scale, unsigned seed)
{
  std::mt19937 rng(seed);
  std::exponential_distribution<double> e(1 / scale);
  std::vector<double> v(n);
  for (double& x : v)
    x = e(rng) * (rng() % 2 ? 1 : -1);
  return v;
}

std::vector<double> gaussian(std::size_t n, double sigma, unsigned seed)
{
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, sigma);
  std::vector<double> v(n);
  for (double& x : v)
    x = g(rng);
  return v;
}

/// Entropy (bits per value) and MSE of quantizing v with step q, measured.
void measure(const std::vector<double>& v, double q, double& rate, double& mse)
{
  const twc::QuantizerParams p[3] = { { q, 0.5, 0 }, { q, 0.5, 0 }, { q, 0.5, 0 } };
  std::vector<std::int32_t> idx(v.size());
  ASSERT_TRUE(twc::quantize(v.data(), v.size(), p, idx.data()));
  std::vector<double> back(v.size());
  twc::dequantize(idx.data(), idx.size(), p, back.data());
  std::map<std::int32_t, std::size_t> h;
  mse = 0;
  for (std::size_t i = 0; i < v.size(); ++i)
  {
    ++h[idx[i]];
    mse += (v[i] - back[i]) * (v[i] - back[i]);
  }
  mse /= static_cast<double>(v.size());
  rate = 0;
  for (const auto& kv : h)
  {
    const double pr = double(kv.second) / double(v.size());
    rate -= pr * std::log2(pr);
  }
}
} // namespace

TEST(GGDModel, MomentMatchingRecoversTheShape)
{
  const twc::GGDModel lap = twc::GGDModel::fit(laplacian(200000, 2.0, 1).data(), 200000);
  EXPECT_NEAR(lap.shape, 1.0, 0.03);
  EXPECT_NEAR(lap.sigma, 2.0 * std::sqrt(2.0), 0.03);
  const twc::GGDModel gau = twc::GGDModel::fit(gaussian(200000, 0.5, 2).data(), 200000);
  EXPECT_NEAR(gau.shape, 2.0, 0.08);
  EXPECT_NEAR(gau.sigma, 0.5, 0.005);
  // Every third value only: one coordinate of interleaved xyz.
  std::vector<double> xyz(300000, 1e6);
  const std::vector<double> g = gaussian(100000, 3.0, 3);
  for (std::size_t i = 0; i < g.size(); ++i)
    xyz[3 * i + 1] = g[i];
  EXPECT_NEAR(twc::GGDModel::fit(xyz.data() + 1, xyz.size() - 1, 3).sigma, 3.0, 0.05);
  // A constant-zero subband has no spread: no bits, no error.
  const std::vector<double> zeros(100, 0.0);
  const twc::GGDModel z = twc::GGDModel::fit(zeros.data(), zeros.size());
  EXPECT_EQ(z.sigma, 0.0);
  EXPECT_EQ(z.rate(0.1), 0.0);
  EXPECT_EQ(z.distortion(0.1), 0.0);
}

TEST(GGDModel, PredictsTheRateAndDistortionOfTheQuantizer)
{
  for (int kind = 0; kind < 2; ++kind)
  {
    const std::vector<double> v = kind ? gaussian(399999, 1.0, 4) : laplacian(399999, 1.0, 5);
    const twc::GGDModel m = twc::GGDModel::fit(v.data(), v.size());
    for (double q : { 0.05, 0.3, 1.0, 2.0, 5.0 })
    {
      double rate = 0, mse = 0;
      measure(v, q, rate, mse);
      EXPECT_NEAR(m.rate(q), rate, 0.02 + 0.02 * rate) << "kind " << kind << " q " << q;
      EXPECT_NEAR(m.distortion(q), mse, 0.05 * mse) << "kind " << kind << " q " << q;
    }
    // Rate falls and distortion grows with the step; a huge step codes nothing.
    EXPECT_GT(m.rate(0.1), m.rate(0.2));
    EXPECT_LT(m.distortion(0.1), m.distortion(0.2));
    EXPECT_LT(m.rate(1000), 1e-6);
    EXPECT_NEAR(m.distortion(1000), m.sigma * m.sigma, 1e-3);
  }
}

TEST(Allocator, MeetsItsTargetsAndSpendsBitsWhereTheyPay)
{
  // Three subbands: a large-variance important one, a small one, and one
  // that counts little in the reconstruction.
  std::vector<twc::SubbandModel> s(3);
  s[0].model = twc::GGDModel::fit(laplacian(50000, 4.0, 6).data(), 50000);
  s[1].model = twc::GGDModel::fit(laplacian(50000, 0.5, 7).data(), 50000);
  s[2].model = twc::GGDModel::fit(laplacian(50000, 4.0, 8).data(), 50000);
  s[0].gain = 2.0;
  s[1].gain = 1.0;
  s[2].gain = 0.1;
  s[0].share = 0.2;
  s[1].share = 0.4;
  s[2].share = 0.4;
  const twc::Allocator a(s);

  double previous = 1e300;
  for (double bits : { 0.25, 0.5, 1.0, 2.0, 4.0 })
  {
    const twc::Allocator::Result r = a.forRate(bits);
    EXPECT_NEAR(r.rate, bits, 0.01 * bits);
    EXPECT_LT(r.distortion, previous); // more bits, less distortion
    previous = r.distortion;
    // At equal statistics, the subband that counts less gets the coarser step.
    EXPECT_GT(r.steps[2], r.steps[0]);
  }
  const twc::Allocator::Result d = a.forDistortion(0.05);
  EXPECT_NEAR(d.distortion, 0.05, 0.005);

  // The optimum beats any other split of the same bits: moving bits from
  // one subband to another at equal total rate increases the distortion.
  const twc::Allocator::Result r = a.forRate(1.0);
  auto rateOf = [&](const std::vector<double>& q) {
    double rate = 0;
    for (int i = 0; i < 3; ++i)
      rate += s[i].share * s[i].model.rate(q[i]);
    return rate;
  };
  auto distortionOf = [&](const std::vector<double>& q) {
    double d = 0;
    for (int i = 0; i < 3; ++i)
      d += s[i].share * s[i].gain * s[i].model.distortion(q[i]);
    return d;
  };
  const double rate = rateOf(r.steps);
  EXPECT_NEAR(rate, 1.0, 0.02);
  EXPECT_NEAR(distortionOf(r.steps), r.distortion, 0.01 * r.distortion);
  for (double f : { 0.8, 0.9, 1.1, 1.25 })
  {
    // Subband 0's step times f, subband 2's re-balanced to the same rate.
    std::vector<double> q = r.steps;
    q[0] *= f;
    double lo = r.steps[2] / 100, hi = r.steps[2] * 100;
    for (int it = 0; it < 200; ++it)
    {
      q[2] = std::sqrt(lo * hi);
      (rateOf(q) > rate ? lo : hi) = q[2];
    }
    ASSERT_NEAR(rateOf(q), rate, 1e-6) << "factor " << f;
    EXPECT_GT(distortionOf(q), distortionOf(r.steps) * 0.999) << "factor " << f;
  }
}
