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

template <class Real>
bool quantize(const Real* values, std::size_t n, const QuantizerParams params[3], std::int32_t* q)
{
  if (n % 3 != 0)
  {
    throw Error("Coordinates come in xyz triples; " + std::to_string(n) + " values do not.");
  }
  const double inv[3] = { 1.0 / params[0].step, 1.0 / params[1].step, 1.0 / params[2].step };
  const double rnd[3] = { params[0].rounding, params[1].rounding, params[2].rounding };
  const double limit = static_cast<double>(MaxQuantizedMagnitude);
  bool ok = true;
  for (std::size_t i = 0; i < n; i += 3)
  {
    for (int c = 0; c < 3; ++c)
    {
      const double v = static_cast<double>(values[i + c]);
      const double m = std::floor(std::abs(v) * inv[c] + rnd[c]);
      // NaN fails the comparison too: it is clamped, never cast.
      const bool fits = m <= limit;
      ok &= fits;
      const std::int32_t qm = static_cast<std::int32_t>(fits ? m : limit);
      q[i + c] = v < 0 ? -qm : qm;
    }
  }
  return ok;
}

template <class Real>
void dequantize(const std::int32_t* q, std::size_t n, const QuantizerParams params[3], Real* values)
{
  if (n % 3 != 0)
  {
    throw Error("Coordinates come in xyz triples; " + std::to_string(n) + " values do not.");
  }
  for (std::size_t i = 0; i < n; i += 3)
  {
    for (int c = 0; c < 3; ++c)
    {
      const std::int32_t s = q[i + c];
      const double m = s == 0 ? 0.0 : (std::abs(static_cast<double>(s)) + params[c].offset);
      values[i + c] = static_cast<Real>((s < 0 ? -m : m) * params[c].step);
    }
  }
}

template bool quantize<float>(const float*, std::size_t, const QuantizerParams[3], std::int32_t*);
template bool quantize<double>(const double*, std::size_t, const QuantizerParams[3], std::int32_t*);
template void dequantize<float>(const std::int32_t*, std::size_t, const QuantizerParams[3], float*);
template void dequantize<double>(const std::int32_t*, std::size_t, const QuantizerParams[3], double*);

} // namespace twc
