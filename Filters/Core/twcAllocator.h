// SPDX-License-Identifier: BSD-3-Clause
// Model-based bit allocation across the 3(N+1) coordinate subbands (paper
// §5.2-5.3). Each subband's rate R(q) and distortion D(q) come from its
// generalized Gaussian model; for a Lagrange multiplier lambda every subband
// takes the step minimising g D(q) + lambda R(q) (the paper's (6a), in which
// the subband's share a of the samples cancels), and lambda is found by
// bisection until the total rate sum(a R) or distortion sum(a g D) meets its
// target (6b).
#ifndef twcAllocator_h
#define twcAllocator_h

#include "twcGGDModel.h"

#include <array>
#include <cstddef>
#include <vector>

namespace twc
{

/// What the allocator knows of one coordinate subband.
struct SubbandModel
{
  GGDModel model;     ///< of the symbols coded (differences, for the approximation)
  double gain = 1;    ///< reconstruction MSE per unit of coefficient MSE (synthesis gain)
  double share = 0;   ///< fraction of all coded coefficients (sums to 1 over the subbands)
  /// The distortion model: the approximation is coded as differences, but
  /// its distortion is that of quantizing the coefficients themselves, which
  /// at the fine steps it always gets is q^2/12.
  bool fineDistortion = false;
};

class Allocator
{
public:
  /// The subbands, band-major (band 0 x, y, z, band 1 x, ...).
  explicit Allocator(std::vector<SubbandModel> subbands);

  struct Result
  {
    std::vector<double> steps; ///< one per subband
    double rate = 0;           ///< predicted bits per coefficient, sum(a R)
    double distortion = 0;     ///< predicted reconstruction MSE per coefficient, sum(a g D)
  };

  /// The steps for one lambda (bits traded against squared error).
  Result forLambda(double lambda) const;
  /// Bisection on lambda for a predicted rate (bits per coefficient).
  Result forRate(double bitsPerCoefficient, double* lambda = nullptr) const;
  /// Bisection on lambda for a predicted distortion (MSE per coefficient).
  Result forDistortion(double mse, double* lambda = nullptr) const;

  /// Multiplies the rate curve of subband i by factor[i]: the correction
  /// from the model's zeroth-order entropy to what the real coder spends.
  void scaleRates(const std::vector<double>& factor);
  /// The model's rate (bits per coefficient of subband i) at step q.
  double rateAt(std::size_t i, double q) const;
  /// The same before any correction (scaleRates, correctRates).
  double modelRateAt(std::size_t i, double q) const;
  /// Sets subband i's rate curve to the model's own times
  /// exp(logFactor + slope (log2 q - log2At)), log2 q held within
  /// [log2From, log2To] (constant beyond): a correction measured on the real
  /// coder at up to two steps, whose saving over the model's zeroth-order
  /// entropy changes with the step. Replaces earlier ones.
  void correctRates(std::size_t i, double logFactor, double slope, double log2At, double log2From, double log2To);

  /// The lambda range worth searching: from near-lossless to all-zero.
  double minLambda() const { return MinLambda; }
  double maxLambda() const { return MaxLambda; }

private:
  struct Curve
  {
    std::vector<double> logStep, rate, distortion; // on a log2 grid
    std::vector<double> modelRate;                 // rate before any correction
  };
  std::vector<SubbandModel> Subbands;
  std::vector<Curve> Curves;
  double MinLambda = 0, MaxLambda = 0;
};

} // namespace twc

#endif
