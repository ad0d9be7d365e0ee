// SPDX-License-Identifier: BSD-3-Clause
// Lossy coding of a time-varying point or cell array within an error bound
// per component (format 3.0, ARRY coding 2): what scientists ask of zfp and
// SZ3, with the geometry's tools. The components are coded in tracks of
// three, as coordinates are: either quantized directly to the bound and
// coded with the mesh predictors (each value from its neighbours, or from
// its own previous frame plus its neighbours' change), or lifted along time
// ([4,2] wavelets, per-subband steps from the synthesis gains), quantized,
// coded, reconstructed, and the residual then quantized to the bound and
// coded the same way. The encoder codes each track both ways at a few steps
// and keeps the smallest; the bound holds for every value by construction
// and is checked on the values the decoder will produce (a value that
// rounding would take past it is stored exactly).
#ifndef twcFieldCoder_h
#define twcFieldCoder_h

#include "twcCodingOrder.h"
#include "twcSequence.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace twc
{

class ByteReader;

/// The coding orders a field track may use: 0, the mesh's (breadth first,
/// as the geometry's); 1, the tuples' own order (the solver's numbering,
/// often a structured sweep that keeps equal values together), each with
/// its mesh neighbours coded before it. The encoder tries both.
constexpr std::size_t NumFieldOrders = 2;
using FieldOrders = std::array<const CodingOrder*, NumFieldOrders>;

/// What the user asked for one array (`--field NAME=...`, `--fields ...`).
struct FieldBound
{
  enum class Kind : std::uint8_t
  {
    Lossless = 0, ///< every value exactly (the default)
    Absolute = 1, ///< every decoded value within `value` of the original
    Relative = 2, ///< within `value` times the component's range over all steps
    Drop = 3,     ///< not stored
  };
  Kind kind = Kind::Lossless;
  double value = 0;
  /// Absolute only: one bound per component instead of `value` (what a first
  /// pass over a stream makes of a relative bound, once it knows the ranges).
  std::vector<double> components;

  /// Parses "abs:E", "rel:E", "lossless" or "drop"; throws twc::Error in words.
  static FieldBound parse(const std::string& text);
  /// "abs:0.001", "rel:1e-3", "lossless", "drop".
  std::string describe() const;
};

/// True if the array can be coded lossily: a float32 or float64 array
/// (integer and id arrays stay exact whatever is asked).
bool lossyCodable(const DataArray& a);

/// The smallest and largest finite value of each component over all the
/// array's values: lo0, hi0, lo1, hi1... (+inf, -inf for a component with none).
std::vector<double> componentRanges(const DataArray& a);

/// The absolute bound per component of `a` (`tuples` tuples a frame, all its
/// frames) for `bound` (Absolute or Relative): for Relative, `value` times the
/// range of the component's finite values over every frame.
std::vector<double> absoluteBounds(const DataArray& a, std::size_t tuples, const FieldBound& bound);

/// Appends the lossy coding of `a` (`tuples` tuples, `frames` frames, values
/// of float32 or float64) to `out`: what follows the array's description in
/// an ARRY payload of coding 2. `bounds` holds one absolute bound per
/// component (> 0; 0 only for a component whose values are all one number);
/// `orders` are the coding orders of the tuples (points through their
/// edges, cells through their faces). `maxError` receives the largest error of
/// each component on the values the decoder will produce.
void encodeFieldValues(const DataArray& a, std::size_t tuples, std::size_t frames,
  const std::vector<double>& bounds, const FieldOrders& orders, std::vector<std::uint8_t>& out,
  std::vector<double>& maxError);

/// The inverse: reads from `r` (positioned after the description, tuples and
/// frames) into a.values, every size checked against the bytes before
/// anything is allocated. Fills a.coding's bounds and errors.
void decodeFieldValues(ByteReader& r, DataArray& a, std::size_t tuples, std::size_t frames,
  const FieldOrders& orders);

/// Reads the bounds and errors only (for `twc info`), leaving the values.
void describeFieldValues(ByteReader& r, DataArray& a);

/// The coding orders of a field: of the points (`numPoints`) or, with
/// `cellData`, of the cells, through cells that share a face (3 points for
/// volume cells, 2 for surface cells, 1 for lines and vertices). Order 0 of
/// the points is the geometry's coding order (`traversal`, the valence
/// coder's, when it is not empty; else breadth first).
struct FieldOrderSet
{
  std::array<CodingOrder, NumFieldOrders> orders;
  FieldOrders pointers() const { return { &orders[0], &orders[1] }; }
};
FieldOrderSet makeFieldOrders(const CellArray& cells, std::size_t numPoints, bool cellData,
  const std::vector<std::int64_t>& traversal = {});

} // namespace twc

#endif
