// SPDX-License-Identifier: BSD-3-Clause
// Lossless coding of the data arrays that travel with a sequence (one ARRY
// section each). Values are not interpreted: a time-varying array has each
// frame's bytes XORed with the previous frame's (unchanged values become
// zeros), then the bytes are regrouped by their position within a value
// (all first bytes, then all second bytes...: sign and exponent bytes of
// floats line up), and zstd compresses the result.
#ifndef twcArrayCoder_h
#define twcArrayCoder_h

#include "twcCodingOrder.h"
#include "twcFieldCoder.h"
#include "twcSequence.h"

#include <cstdint>
#include <functional>
#include <vector>

namespace twc
{

/// Appends the ARRY payload of `a` (with `tuples` tuples per frame and
/// `frames` frames if time-varying) to `out`, exactly.
void encodeArray(const DataArray& a, std::size_t tuples, std::size_t frames,
  std::vector<std::uint8_t>& out);

/// The same, lossily (coding 2, format 3.0): every value within `bounds`
/// (one per component) of the original, the tuples coded in `order`
/// (twcFieldCoder.h). `maxError` receives the error reached per component.
void encodeLossyArray(const DataArray& a, std::size_t tuples, std::size_t frames,
  const std::vector<double>& bounds, const FieldOrders& orders, std::vector<std::uint8_t>& out,
  std::vector<double>& maxError);

/// The coding order of the points or of the cells, for lossy arrays; built
/// by the caller when first asked for.
using TupleOrders = std::function<FieldOrders(DataArray::Association)>;

/// The inverse. `numPoints`, `numCells` and `numFrames` are the sequence's;
/// every size is checked against them, and the memory needed against
/// `memoryLimit` (bytes; 0 for defaultMemoryLimit()), before anything is
/// allocated.
/// A lossy array needs `orders`; without them it is refused as corrupt.
DataArray decodeArray(const std::uint8_t* data, std::size_t size, std::size_t numPoints,
  std::size_t numCells, std::size_t numFrames, std::uint64_t memoryLimit = 0,
  const TupleOrders& orders = {});

/// The array's description only (values left empty), for `twc info`.
DataArray describeArray(const std::uint8_t* data, std::size_t size);

} // namespace twc

#endif
