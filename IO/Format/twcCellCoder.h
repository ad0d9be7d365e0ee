// SPDX-License-Identifier: BSD-3-Clause
// The general lossless cell coder: any VTK cell types (triangles, quads,
// polygons, tetrahedra, hexahedra, wedges, pyramids, lines, mixed), cells in
// their own order with their own point ids. Each point id is predicted from
// what the decoder already has (the same corner of the previous cell moved as
// the cell moved, the next point never seen, a neighbour of the previous
// point in the last cell that used it, a recently used point) and only the
// choice and a small correction are arithmetic coded, with adaptive models.
// docs/CONNECTIVITY.md gives the stream format.
//
// This header also holds the adaptive integer binarizations that the
// Touma-Gotsman coder (twcValenceCoder.h) shares.
#ifndef twcCellCoder_h
#define twcCellCoder_h

#include "twcRangeCoder.h"
#include "twcSequence.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace twc
{

/// Unsigned integers as adaptive Exp-Golomb codes: the bit length L of n + 1
/// in unary (a model per position), then the L - 1 bits below its leading one,
/// high first; the first two have models per length (they carry most of the
/// skew of a geometric-like distribution), the rest are direct bits.
class UIntModel
{
public:
  /// Values up to 2^MaxLength - 2.
  static constexpr int MaxLength = 40;

  void encode(RangeEncoder& rc, std::uint64_t n);
  /// Throws twc::Error if the unary prefix runs past MaxLength (a corrupt stream).
  std::uint64_t decode(RangeDecoder& rd);

private:
  BitModel Prefix[MaxLength];
  BitModel Top[MaxLength + 1];
  BitModel Second[MaxLength + 1][2];
};

/// Signed integers: the magnitude as a UIntModel, then the sign (a model).
class SIntModel
{
public:
  void encode(RangeEncoder& rc, std::int64_t v);
  std::int64_t decode(RangeDecoder& rd);

private:
  UIntModel Magnitude;
  BitModel Sign;
};

/// An index in [0, count) with count known to both sides: truncated unary,
/// a model per position (capped), so that a skewed choice costs little.
class ChoiceModel
{
public:
  static constexpr int Positions = 16;
  void encode(RangeEncoder& rc, std::size_t index, std::size_t count);
  /// Throws twc::Error if count is 0.
  std::size_t decode(RangeDecoder& rd, std::size_t count);

private:
  BitModel Stop[Positions];
};

/// Sizes of the parts of a general-coder stream, for reports.
struct CellCodingCost
{
  std::size_t headerBytes = 0;
  std::size_t streamBytes = 0;
  std::size_t total() const { return headerBytes + streamBytes; }
};

/// Appends the general-coder stream for `cells` (the payload after the coder
/// id byte of a CONN section) to `out` and returns its cost. Throws twc::Error
/// if the cells are inconsistent (CellArray::validate).
CellCodingCost encodeCells(const CellArray& cells, std::size_t numPoints, std::vector<std::uint8_t>& out);

/// The inverse. Checks every declared size against the bytes there, and the
/// memory the cells take against `memoryLimit` (bytes; 0 for
/// defaultMemoryLimit()), before allocating, and every decoded id against
/// numPoints; throws twc::Error in words on a truncated, damaged or
/// trailing-garbage stream.
CellArray decodeCells(
  const std::uint8_t* data, std::size_t size, std::size_t numPoints, std::uint64_t memoryLimit = 0);

/// Point ids in the order the cells first use them, then the points no cell
/// uses, ascending: order[i] = id of the i-th point met. Both sides of a codec
/// can compute it from the cells, so it costs nothing to transmit, and it is
/// spatially coherent, which the coding of coordinates along it exploits.
std::vector<std::int64_t> firstUseOrder(const CellArray& cells, std::size_t numPoints);

} // namespace twc

#endif
