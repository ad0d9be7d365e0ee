// SPDX-License-Identifier: BSD-3-Clause
#include "twcQuantizer.h"

#include "twcSequence.h" // twc::Error

#include <algorithm>
#include <cmath>
#include <string>

namespace twc
{

double QuantizerParams::maxError() const
{
  // Zero bin: |c| < (1 - rounding) step, reconstructed at 0.
  // Bin q >= 1: [q - rounding, q + 1 - rounding) step, reconstructed at q + offset.
  const double zero = 1.0 - rounding;
  const double below = rounding + offset;       // distance to the lower edge
  const double above = 1.0 - rounding - offset; // distance to the upper edge
  return step * std::max({ zero, std::abs(below), std::abs(above) });
}

namespace
{
// The values are interleaved xyz, the parameters per coordinate. The loops
// run over chunks of Chunk values against parameter tables repeated to that
// length: a plain loop over a few restrict streams, which the compiler
// vectorises (a loop that picks params[i % 3] it does not). Each value is
// computed by the same operations as one at a time.
constexpr std::size_t Chunk = 3 * 128;

/// params[i % 3].*field for i < n (at most Chunk).
void repeatTriples(const QuantizerParams params[3], double QuantizerParams::*field, double* table,
  std::size_t n)
{
  for (std::size_t i = 0; i < n; ++i)
  {
    table[i] = params[i % 3].*field;
  }
}

/// The one-value-at-a-time quantizer: the definition, and the path for the
/// calls the vectorised loop leaves to it.
template <class Real>
bool quantizeScalar(const Real* values, std::size_t n, const double inv[3], const double rnd[3],
  std::int32_t* q)
{
  const double limit = static_cast<double>(MaxQuantizedMagnitude);
  bool ok = true;
  for (std::size_t i = 0; i < n; i += 3)
  {
    for (int c = 0; c < 3; ++c)
    {
      const double v = static_cast<double>(values[i + c]);
      const double m = std::floor(std::abs(v) * inv[c] + rnd[c]);
      // NaN fails the comparisons too, and so does a negative magnitude
      // (a negative step or rounding, which no encoder sets): either is
      // clamped, never cast (casting -inf is undefined).
      const bool fits = m >= 0 && m <= limit;
      ok &= fits;
      const std::int32_t qm = static_cast<std::int32_t>(fits ? m : limit);
      q[i + c] = v < 0 ? -qm : qm;
    }
  }
  return ok;
}

/// One chunk: false if some value needs the scalar path.
template <class Real>
bool quantizeChunk(const Real* __restrict v, std::size_t n, const double* __restrict inv,
  const double* __restrict rnd, std::int32_t* __restrict q)
{
  // For 0 <= x < 2^30 = MaxQuantizedMagnitude + 1, floor(x) fits and equals
  // the conversion's truncation, which SSE2 vectorises (floor it does not).
  const double bound = static_cast<double>(MaxQuantizedMagnitude) + 1.0;
  std::int32_t unusual = 0;
  for (std::size_t i = 0; i < n; ++i)
  {
    const double x = std::abs(static_cast<double>(v[i])) * inv[i] + rnd[i];
    const bool usual = x >= 0.0 && x < bound;
    unusual |= !usual;
    const std::int32_t qm = static_cast<std::int32_t>(usual ? x : 0.0);
    q[i] = v[i] < 0 ? -qm : qm;
  }
  return !unusual;
}

/// One chunk of the reconstruction `s == 0 ? 0 : sign(s) (|s| + offset) step`,
/// written without a floating-point selection, which the compiler would not
/// vectorise: for s == 0 the offset is multiplied by 0 (|s| + (+-0) = +0) and
/// the sign is 0 (+0 times the step, as before); otherwise the factors are 1
/// and +-1, both exact. Equal to the bit for every finite offset and step.
template <class Real>
void dequantizeChunk(const std::int32_t* __restrict q, std::size_t n, const double* __restrict offset,
  const double* __restrict step, Real* __restrict values)
{
  for (std::size_t i = 0; i < n; ++i)
  {
    const std::int32_t s = q[i];
    const double nonzero = static_cast<double>(static_cast<std::int32_t>(s != 0));
    const double sign =
      static_cast<double>(static_cast<std::int32_t>(s > 0) - static_cast<std::int32_t>(s < 0));
    const double m = std::abs(static_cast<double>(s)) + offset[i] * nonzero;
    values[i] = static_cast<Real>(m * sign * step[i]);
  }
}
} // namespace

template <class Real>
bool quantize(const Real* values, std::size_t n, const QuantizerParams params[3], std::int32_t* q)
{
  if (n % 3 != 0)
  {
    throw Error("Coordinates come in xyz triples; " + std::to_string(n) + " values do not.");
  }
  const double inv[3] = { 1.0 / params[0].step, 1.0 / params[1].step, 1.0 / params[2].step };
  const double rnd[3] = { params[0].rounding, params[1].rounding, params[2].rounding };
  const std::size_t len = std::min(n, Chunk);
  double invC[Chunk], rndC[Chunk];
  for (std::size_t i = 0; i < len; ++i)
  {
    invC[i] = inv[i % 3];
    rndC[i] = rnd[i % 3];
  }
  for (std::size_t i = 0; i < n; i += Chunk)
  {
    if (!quantizeChunk(values + i, std::min(Chunk, n - i), invC, rndC, q + i))
    {
      // An index too large, NaN, or a negative x (negative step or
      // rounding): the definition clamps and reports it as it always did.
      return quantizeScalar(values, n, inv, rnd, q);
    }
  }
  return true;
}

template <class Real>
void dequantize(const std::int32_t* q, std::size_t n, const QuantizerParams params[3], Real* values)
{
  if (n % 3 != 0)
  {
    throw Error("Coordinates come in xyz triples; " + std::to_string(n) + " values do not.");
  }
  const std::size_t len = std::min(n, Chunk);
  double offC[Chunk], stepC[Chunk];
  repeatTriples(params, &QuantizerParams::offset, offC, len);
  repeatTriples(params, &QuantizerParams::step, stepC, len);
  for (std::size_t i = 0; i < n; i += Chunk)
  {
    dequantizeChunk(q + i, std::min(Chunk, n - i), offC, stepC, values + i);
  }
}

template bool quantize<float>(const float*, std::size_t, const QuantizerParams[3], std::int32_t*);
template bool quantize<double>(const double*, std::size_t, const QuantizerParams[3], std::int32_t*);
template void dequantize<float>(const std::int32_t*, std::size_t, const QuantizerParams[3], float*);
template void dequantize<double>(const std::int32_t*, std::size_t, const QuantizerParams[3], double*);

} // namespace twc
