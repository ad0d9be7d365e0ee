// SPDX-License-Identifier: BSD-3-Clause
// Context-based arithmetic coding of the quantization indices of one subband
// (paper §4, after Payan & Antonini's context coder). Each index is binarized
// as zero flag, sign, "greater than 1", "greater than 2", then an Exp-Golomb
// remainder, which also serves as the escape for arbitrarily large values.
// The contexts come from indices already coded: the same vertex in the
// previous frame of the band, the previous vertex, and the previous
// coordinate of the same vertex.
#ifndef twcBandCoder_h
#define twcBandCoder_h

#include "twcCodingOrder.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace twc
{

/// The indices of one subband: `frames` frames of `points` xyz triples,
/// frame-major, as the transform lays them out.
struct BandView
{
  std::size_t frames = 0;
  std::size_t points = 0;
  std::size_t size() const { return frames * points * 3; }
};

/// Appends the coded band to `out`: a flag byte per coordinate (0: every
/// index is zero, nothing more is coded for it) and one range-coded stream.
/// Without `mesh` this is the paper's coding: points in their own order,
/// and with `differential` the indices of each frame coded as differences
/// along it (§5.5, for the approximation frames). With `mesh` the points go
/// in its coding order, each predicted from its mesh neighbours (or their
/// motion since the previous frame) as the encoder finds best per frame and
/// coordinate, with contexts from the neighbours ("differential" is unused).
/// With `warm` every model starts learning as a count does
/// (BitModel::warm; the 2.x "counted" codings). With `similar` (mesh
/// coding of field bands, 3.x) a fourth predictor may be chosen: the
/// previous frame moved as the neighbour closest to the point there moved.
void encodeBand(const std::int32_t* q, const BandView& band, bool differential,
  std::vector<std::uint8_t>& out, const CodingOrder* mesh = nullptr, bool warm = false,
  bool similar = false);

/// What decodeBand checks before it decodes: the coordinate flags, and that
/// the stream is not far too short for the values they say it codes.
/// Throws twc::Error if not; returns the flags. For a decoder to call on
/// every band before it allocates the bands and builds their coding order,
/// so that a short file declaring many points is refused at once.
std::array<bool, 3> checkBandStream(const std::uint8_t* data, std::size_t size, const BandView& band);

/// The inverse; q must hold band.size() values. Throws twc::Error if the
/// data cannot be what encodeBand wrote for this band (too short for the
/// symbols it claims, or ending early).
void decodeBand(const std::uint8_t* data, std::size_t size, const BandView& band, bool differential,
  std::int32_t* q, const CodingOrder* mesh = nullptr, bool warm = false, bool similar = false);

/// The zeroth-order entropy, in bits, of the symbols encodeBand codes (the
/// indices, or their differences): the yardstick for the coder's contexts.
double zerothOrderEntropyBits(const std::int32_t* q, const BandView& band, bool differential,
  const CodingOrder* mesh = nullptr);

} // namespace twc

#endif
