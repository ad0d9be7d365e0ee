// SPDX-License-Identifier: BSD-3-Clause
#include "twcGGDModel.h"

#include <boost/math/special_functions/gamma.hpp>

#include <algorithm>
#include <cmath>

namespace twc
{

namespace
{
/// Boost's special functions in double throughout: by default they work in
/// long double (x87, several times slower), which the models do not need
/// (their rates are corrected on the real coder anyway), and which made the
/// rate-distortion curves 30 % of a cow encoding.
using DoublePolicy = boost::math::policies::policy<boost::math::policies::promote_double<false>>;
double lgamma(double x)
{
  return boost::math::lgamma(x, DoublePolicy());
}

constexpr double MinShape = 0.25, MaxShape = 4.0;
/// Below this step (in units of sigma) the high-resolution formulas are
/// within a few percent and far cheaper than summing bins.
constexpr double HighResolution = 0.5;

/// (E|x|)^2 / E[x^2] of a GGD of shape a: increasing from 0 (a -> 0)
/// through 1/2 (Laplacian) and 2/pi (Gaussian) towards 3/4.
double momentRatio(double a)
{
  return std::exp(2 * lgamma(2 / a) - lgamma(1 / a) - lgamma(3 / a));
}

/// The unit-variance GGD of shape a: beta, and the partial moments
/// G_n(t) = integral over [0, t] of x^n p(x) dx, n = 0, 1, 2.
struct UnitGGD
{
  explicit UnitGGD(double a)
    : a(a)
  {
    beta = std::exp(0.5 * (lgamma(1 / a) - lgamma(3 / a)));
    for (int n = 0; n < 3; ++n)
    {
      scale[n] = std::pow(beta, n) * std::exp(lgamma((n + 1) / a) - lgamma(1 / a)) / 2;
    }
  }
  double partial(int n, double t) const
  {
    return t <= 0 ? 0.0 : scale[n] * boost::math::gamma_p((n + 1) / a, std::pow(t / beta, a), DoublePolicy());
  }
  double a, beta, scale[3];
};
} // namespace

template <class Real>
GGDModel GGDModel::fit(const Real* values, std::size_t n, std::size_t stride)
{
  GGDModel m;
  double s1 = 0, s2 = 0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; i += stride, ++count)
  {
    const double x = static_cast<double>(values[i]);
    s1 += std::abs(x);
    s2 += x * x;
  }
  if (count == 0 || s2 <= 0)
  {
    return m; // sigma 0: every step gives rate 0 and distortion 0
  }
  m.sigma = std::sqrt(s2 / count);
  const double ratio = (s1 / count) * (s1 / count) / (s2 / count);
  // momentRatio increases with the shape: bisect in log(shape).
  double lo = std::log(MinShape), hi = std::log(MaxShape);
  for (int it = 0; it < 50; ++it)
  {
    const double mid = 0.5 * (lo + hi);
    (momentRatio(std::exp(mid)) < ratio ? lo : hi) = mid;
  }
  m.shape = std::exp(0.5 * (lo + hi));
  return m;
}

namespace
{
/// Rate (bits) and distortion (MSE) of the uniform quantizer of step d on
/// the unit-variance GGD of shape a, summed bin by bin until the tail mass
/// left is negligible.
void unitRateDistortion(double a, double d, double& rate, double& dist)
{
  const UnitGGD g(a);
  const double p0 = 2 * g.partial(0, d / 2);
  rate = p0 > 0 ? -p0 * std::log2(p0) : 0;
  dist = 2 * g.partial(2, d / 2);
  double mass = p0;
  double lo[3] = { g.partial(0, d / 2), g.partial(1, d / 2), g.partial(2, d / 2) };
  for (int k = 1; k < 200000 && 1 - mass > 1e-10; ++k)
  {
    const double v = (k + 0.5) * d, c = k * d;
    double hi[3];
    for (int n = 0; n < 3; ++n)
    {
      hi[n] = g.partial(n, v);
    }
    const double p = hi[0] - lo[0];
    if (p > 0)
    {
      rate -= 2 * p * std::log2(p);
    }
    dist += 2 * ((hi[2] - lo[2]) - 2 * c * (hi[1] - lo[1]) + c * c * p);
    mass += 2 * p;
    std::copy(hi, hi + 3, lo);
  }
}
} // namespace

void GGDModel::rateDistortion(double q, double& rate, double& distortion) const
{
  if (sigma <= 0)
  {
    rate = distortion = 0;
    return;
  }
  const double d = q / sigma;
  if (d < HighResolution)
  {
    // Fine steps: the high-resolution limits h(X) - log2(d) and q^2 / 12,
    // h the differential entropy of the unit-variance GGD in bits.
    const UnitGGD g(shape);
    const double h =
      (1 / shape - std::log(shape / (2 * g.beta * boost::math::tgamma(1 / shape, DoublePolicy())))) / std::log(2.0);
    rate = std::max(0.0, h - std::log2(d));
    distortion = q * q / 12;
    return;
  }
  unitRateDistortion(shape, d, rate, distortion);
  distortion *= sigma * sigma;
}

double GGDModel::rate(double q) const
{
  double r, d;
  rateDistortion(q, r, d);
  return r;
}

double GGDModel::distortion(double q) const
{
  double r, d;
  rateDistortion(q, r, d);
  return d;
}

template GGDModel GGDModel::fit<float>(const float*, std::size_t, std::size_t);
template GGDModel GGDModel::fit<double>(const double*, std::size_t, std::size_t);

} // namespace twc
