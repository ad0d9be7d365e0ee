// SPDX-License-Identifier: BSD-3-Clause
// Uniform dead-zone scalar quantization of one coordinate subband (paper §4):
// q = sign(c) floor(|c| / step + rounding), reconstructed at
// sign(q) (|q| + offset) step. rounding = 1/2 is the plain uniform quantizer;
// smaller values widen the zero bin (the dead zone). offset <= 0 moves the
// reconstruction towards zero, where the mass of a peaked (Laplacian-like)
// distribution lies within each bin.
#ifndef twcQuantizer_h
#define twcQuantizer_h

#include <cstddef>
#include <cstdint>

namespace twc
{

/// The largest quantization index the codec handles; steps that would need
/// more are refused (the step is absurdly small for the data).
constexpr std::int32_t MaxQuantizedMagnitude = (1 << 30) - 1;

struct QuantizerParams
{
  double step = 1.0;
  double rounding = 0.5; ///< encoder only: 1/2 = uniform, < 1/2 = dead zone
  double offset = 0.0;   ///< reconstruction offset in steps, in [-1/2, 0]

  /// The worst absolute error of one coefficient: half the wider of the
  /// zero bin and the other bins, plus the reconstruction shift.
  double maxError() const;
};

/// Quantizes n interleaved xyz values with one quantizer per coordinate
/// (params[i % 3]); returns false (and leaves q unspecified) if an index
/// would exceed MaxQuantizedMagnitude.
template <class Real>
bool quantize(const Real* values, std::size_t n, const QuantizerParams params[3], std::int32_t* q);

/// The inverse: values[i] = reconstruction of q[i] with params[i % 3].
template <class Real>
void dequantize(const std::int32_t* q, std::size_t n, const QuantizerParams params[3], Real* values);

} // namespace twc

#endif
