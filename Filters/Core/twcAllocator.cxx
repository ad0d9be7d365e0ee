// SPDX-License-Identifier: BSD-3-Clause
#include "twcAllocator.h"

#include "twcParallel.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace twc
{

namespace
{
// Each curve spans steps from sigma / 2^24 (near-lossless) to sigma * 2^6
// (every index zero), at 8 points an octave.
constexpr double OctavesBelow = 24, OctavesAbove = 6;
constexpr int PointsPerOctave = 8;
} // namespace

Allocator::Allocator(std::vector<SubbandModel> subbands)
  : Subbands(std::move(subbands))
  , Curves(Subbands.size())
{
  MinLambda = std::numeric_limits<double>::infinity();
  MaxLambda = 0;
  parallelFor(Subbands.size(), 1, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t i = b0; i < b1; ++i)
    {
      const SubbandModel& s = Subbands[i];
      Curve& c = Curves[i];
      if (s.model.sigma <= 0)
      {
        continue;
      }
      const int n = static_cast<int>((OctavesBelow + OctavesAbove) * PointsPerOctave) + 1;
      for (int k = 0; k < n; ++k)
      {
        const double l = std::log2(s.model.sigma) - OctavesBelow + double(k) / PointsPerOctave;
        double r, d;
        s.model.rateDistortion(std::exp2(l), r, d);
        if (s.fineDistortion)
        {
          d = std::exp2(2 * l) / 12;
        }
        c.logStep.push_back(l);
        c.rate.push_back(r);
        c.modelRate.push_back(r);
        c.distortion.push_back(d);
      }
    }
  });
  for (std::size_t i = 0; i < Subbands.size(); ++i)
  {
    if (Curves[i].logStep.empty())
    {
      continue;
    }
    // At fine steps -dD/dR = 2 ln2 q^2 / 12 per unit gain; the range of lambda
    // runs from the finest step's slope to well past the coarsest's.
    const double g = Subbands[i].gain, q0 = std::exp2(Curves[i].logStep.front());
    const double q1 = std::exp2(Curves[i].logStep.back());
    MinLambda = std::min(MinLambda, 0.01 * g * q0 * q0);
    MaxLambda = std::max(MaxLambda, 100 * g * q1 * q1);
  }
  if (!(MinLambda < MaxLambda))
  {
    MinLambda = 1e-30;
    MaxLambda = 1;
  }
}

void Allocator::scaleRates(const std::vector<double>& factor)
{
  for (std::size_t i = 0; i < Curves.size() && i < factor.size(); ++i)
  {
    for (double& r : Curves[i].rate)
    {
      r *= factor[i];
    }
  }
}

namespace
{
/// Linear interpolation of a curve on the log2 step grid, clamped at its ends.
double interpolate(const std::vector<double>& logStep, const std::vector<double>& y, double q, double pointsPerOctave)
{
  if (logStep.empty())
  {
    return 0;
  }
  const double pos = std::clamp((std::log2(q) - logStep.front()) * pointsPerOctave, 0.0,
    static_cast<double>(logStep.size() - 1));
  const std::size_t k0 = std::min(static_cast<std::size_t>(pos), logStep.size() - 2);
  const double f = pos - static_cast<double>(k0);
  return y[k0] + f * (y[k0 + 1] - y[k0]);
}
} // namespace

double Allocator::rateAt(std::size_t i, double q) const
{
  return interpolate(Curves[i].logStep, Curves[i].rate, q, PointsPerOctave);
}

double Allocator::modelRateAt(std::size_t i, double q) const
{
  return interpolate(Curves[i].logStep, Curves[i].modelRate, q, PointsPerOctave);
}

void Allocator::correctRates(
  std::size_t i, double logFactor, double slope, double log2At, double log2From, double log2To)
{
  Curve& c = Curves[i];
  for (std::size_t k = 0; k < c.rate.size(); ++k)
  {
    const double l = std::clamp(c.logStep[k], log2From, log2To);
    c.rate[k] = c.modelRate[k] * std::clamp(std::exp(logFactor + slope * (l - log2At)), 0.02, 3.0);
  }
}

Allocator::Result Allocator::forLambda(double lambda) const
{
  Result res;
  res.steps.resize(Subbands.size(), 1.0);
  for (std::size_t i = 0; i < Subbands.size(); ++i)
  {
    const Curve& c = Curves[i];
    const SubbandModel& s = Subbands[i];
    if (c.logStep.empty())
    {
      continue; // a constant-zero subband: any step, no bits, no error
    }
    const std::size_t n = c.logStep.size();
    auto cost = [&](std::size_t k) { return s.gain * c.distortion[k] + lambda * c.rate[k]; };
    std::size_t best = 0;
    for (std::size_t k = 1; k < n; ++k)
    {
      if (cost(k) < cost(best))
      {
        best = k;
      }
    }
    // A parabola through the best grid point and its neighbours places the
    // step between grid points, so that the steps move continuously with lambda.
    double pos = static_cast<double>(best);
    if (best > 0 && best + 1 < n)
    {
      const double a = cost(best - 1), b = cost(best), d = cost(best + 1);
      const double curvature = a - 2 * b + d;
      if (curvature > 0)
      {
        pos += std::clamp(0.5 * (a - d) / curvature, -0.5, 0.5);
      }
    }
    const std::size_t k0 = std::min(static_cast<std::size_t>(pos), n - 2);
    const double f = pos - static_cast<double>(k0);
    const double l = c.logStep[k0] + f * (c.logStep[k0 + 1] - c.logStep[k0]);
    const double r = c.rate[k0] + f * (c.rate[k0 + 1] - c.rate[k0]);
    const double d = c.distortion[k0] + f * (c.distortion[k0 + 1] - c.distortion[k0]);
    res.steps[i] = std::exp2(l);
    res.rate += s.share * r;
    res.distortion += s.share * s.gain * d;
  }
  return res;
}

namespace
{
/// Bisection in log(lambda) for a quantity that grows with lambda.
template <class F>
double bisectLambda(double lo, double hi, double target, F&& value)
{
  double a = std::log(lo), b = std::log(hi);
  for (int it = 0; it < 80; ++it)
  {
    const double m = 0.5 * (a + b);
    (value(std::exp(m)) < target ? a : b) = m;
  }
  return std::exp(0.5 * (a + b));
}
} // namespace

Allocator::Result Allocator::forRate(double bitsPerCoefficient, double* lambda) const
{
  // The rate falls as lambda grows: bisect on minus the rate.
  const double l = bisectLambda(MinLambda, MaxLambda, -bitsPerCoefficient,
    [&](double x) { return -forLambda(x).rate; });
  if (lambda)
  {
    *lambda = l;
  }
  return forLambda(l);
}

Allocator::Result Allocator::forDistortion(double mse, double* lambda) const
{
  const double l =
    bisectLambda(MinLambda, MaxLambda, mse, [&](double x) { return forLambda(x).distortion; });
  if (lambda)
  {
    *lambda = l;
  }
  return forLambda(l);
}

} // namespace twc
