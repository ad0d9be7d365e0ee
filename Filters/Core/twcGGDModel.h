// SPDX-License-Identifier: BSD-3-Clause
// The generalized Gaussian model of a subband (paper §5.4, after Payan &
// Antonini 2005): p(x) = a / (2 b G(1/a)) exp(-(|x| / b)^a), shape a, scale b.
// Fitted by moment matching, it predicts the rate (zeroth-order entropy of
// the indices) and the distortion (MSE) of the uniform quantizer at any step
// without another pass over the data: the allocator evaluates every lambda
// from these curves alone.
#ifndef twcGGDModel_h
#define twcGGDModel_h

#include <cstddef>

namespace twc
{

struct GGDModel
{
  double shape = 2;    ///< alpha: 1 Laplacian, 2 Gaussian
  double sigma = 0;    ///< root mean square about 0, where the quantizer is centred

  /// Moment matching about 0: sigma from the second moment, alpha from
  /// (E|x|)^2 / E[x^2] = G(2/a)^2 / (G(1/a) G(3/a)). `stride` picks every
  /// stride-th value (one coordinate of interleaved xyz data).
  template <class Real>
  static GGDModel fit(const Real* values, std::size_t n, std::size_t stride = 1);

  /// The uniform quantizer of step q (rounding 1/2, reconstruction at the
  /// bin centre) on this source: its rate, the entropy of its indices in bits
  /// per coefficient, and its distortion, the mean squared error.
  void rateDistortion(double q, double& rate, double& distortion) const;
  double rate(double q) const;
  double distortion(double q) const;
};

} // namespace twc

#endif
