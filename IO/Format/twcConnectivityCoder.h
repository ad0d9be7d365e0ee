// SPDX-License-Identifier: BSD-3-Clause
// Lossless coding of the shared cells (the CONN section): its first byte
// names the coder. The encoder tries those that apply and keeps the
// smallest stream: the Touma-Gotsman valence coder for surfaces (with its
// repairs for non-manifold or inconsistently oriented ones,
// twcValenceCoder), the general cell coder for any cell types
// (twcCellCoder), and the plain delta + varint + zstd streams kept here.
// Every coder returns exactly the original cells, in order, with the
// original point ids.
#ifndef twcConnectivityCoder_h
#define twcConnectivityCoder_h

#include "twcFormat.h"
#include "twcSequence.h"

#include <cstdint>
#include <vector>

namespace twc
{

/// What the encoder chose.
struct ConnectivityChoice
{
  format::ConnectivityCoder coder = format::ConnectivityCoder::Zstd;
  std::size_t bytes = 0; ///< of the CONN payload
  /// The sizes the candidate coders gave (0: did not apply), for reports.
  std::size_t valenceBytes = 0, cellBytes = 0, zstdBytes = 0;
  /// With the valence coder: its traversal order of the points (original
  /// ids), in which the geometry is coded; the decoder gets it back too.
  std::vector<std::int64_t> traversal;
  /// The decoder numbers the points in traversal order (the point ids were
  /// dropped); decoded point i is original point traversal[i].
  bool renumbered = false;
};

/// Appends the smallest CONN payload for `cells` to `out`. With
/// `onlyCoder` set, uses that coder (throws twc::Error if it does not apply).
/// With `renumber`, the valence coder may drop the point ids (the decoder
/// then numbers the points in traversal order, which `traversal` gives in
/// original ids) and, with `reorderCells` too, the cell order.
ConnectivityChoice encodeConnectivity(const CellArray& cells, std::size_t numPoints,
  std::vector<std::uint8_t>& out, const format::ConnectivityCoder* onlyCoder = nullptr,
  bool renumber = false, bool reorderCells = false);

/// The inverse; checks every size against the data and every point id
/// against numPoints, throwing twc::Error in words if the data is corrupt.
/// `traversal`, if given, receives the valence coder's traversal order (left
/// empty for the other coders); `renumbered`, whether the point ids were
/// dropped (the cells then number the points in traversal order). The
/// memory the cells need is checked against `memoryLimit` (bytes; 0 for
/// defaultMemoryLimit()) before it is allocated.
CellArray decodeConnectivity(const std::uint8_t* data, std::size_t size, std::size_t numPoints,
  std::vector<std::int64_t>* traversal = nullptr, bool* renumbered = nullptr,
  std::uint64_t memoryLimit = 0);

/// The coder a CONN payload names (throws on an unknown one).
format::ConnectivityCoder connectivityCoderOf(const std::uint8_t* data, std::size_t size);
/// "valence (Touma-Gotsman)", "general cell coder", "zstd".
const char* connectivityCoderName(format::ConnectivityCoder coder);

} // namespace twc

#endif
