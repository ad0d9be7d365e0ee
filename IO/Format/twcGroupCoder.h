// SPDX-License-Identifier: BSD-3-Clause
// The grouped band coder: the mesh coding's residuals (the same predictors
// as twcBandCoder's mesh coding, twcMeshPrediction.h) coded with one adaptive
// multi-symbol decision per group of 16 points and per nonzero residual,
// where the binary context coder takes several decisions for every residual,
// zero or not. Most residuals are zero at the rates TWC is used at (67-96 %,
// and 26-79 % of the groups of 16 all zero on the shared sequences), and a
// group class skips a zero group in one decision.
//
// Per coordinate and frame the residuals in the coding order are cut into
// groups of 16; a group's class is the bit length of its largest |residual|
// (0: all zero), coded under the classes of the same group in the previous
// frame and of the group before it; in a nonzero group each magnitude is
// coded under the class and the same point's residual in the previous frame
// (above class 5 the top 5 bits, the rest raw), and each sign under the signs
// of the same point in the previous frame and of the point coded before it.
// Each coordinate is a stream of its own: the contexts never look across
// coordinates (the study in docs/BENCHMARKS.md measured the previous
// coordinate's context worth 0.06 %), so that coordinates can be decoded side
// by side.
//
// Band coding 4 of format 5.0 (docs/FORMAT.md), the geometry's default;
// `twc_bench` times it beside the binary coder.
#ifndef twcGroupCoder_h
#define twcGroupCoder_h

#include "twcBandCoder.h"
#include "twcCodingOrder.h"

#include <cstdint>
#include <vector>

namespace twc
{

/// Appends the coded band: a flag byte per coordinate (0: every index zero),
/// the byte lengths of the coded coordinates' streams but the last (varints),
/// then the streams. `q` as for encodeBand; the points go in `order`'s order.
void encodeGroupedBand(
  const std::int32_t* q, const BandView& band, const CodingOrder& order, std::vector<std::uint8_t>& out);

/// What decodeGroupedBand checks before it decodes: the coordinate flags,
/// the streams' lengths against the bytes, and that no stream is far too
/// short for the groups it codes. Throws twc::Error if not. For a decoder to
/// call on every band before it allocates the bands.
void checkGroupedBandStream(const std::uint8_t* data, std::size_t size, const BandView& band);

/// The inverse; q must hold band.size() values. Throws twc::Error if the
/// bytes cannot be what encodeGroupedBand wrote for this band, before
/// decoding when their sizes say so, else when a stream runs out.
void decodeGroupedBand(
  const std::uint8_t* data, std::size_t size, const BandView& band, const CodingOrder& order, std::int32_t* q);

} // namespace twc

#endif
