// SPDX-License-Identifier: BSD-3-Clause
#include "twcConnectivityCoder.h"

#include "twcByteIO.h"
#include "twcFormat.h"

#include <zstd.h>

namespace twc
{

namespace
{
constexpr int ZstdLevel = 19;
/// No more cells or point ids than this in one file (2^34: 128 GiB of ids).
constexpr std::uint64_t MaxCellValues = std::uint64_t(1) << 34;

std::uint64_t zigzag(std::int64_t v)
{
  return (static_cast<std::uint64_t>(v) << 1) ^ static_cast<std::uint64_t>(v >> 63);
}
std::int64_t unzigzag(std::uint64_t v)
{
  return static_cast<std::int64_t>(v >> 1) ^ -static_cast<std::int64_t>(v & 1);
}
} // namespace

void encodeConnectivity(const CellArray& cells, std::vector<std::uint8_t>& out)
{
  // Raw streams: types, sizes, then each id as the difference to the one
  // before (meshes number neighbouring points closely, so deltas are small).
  std::vector<std::uint8_t> raw(cells.types.begin(), cells.types.end());
  ByteWriter w(raw);
  for (std::size_t c = 0; c < cells.numCells(); ++c)
  {
    w.varint(static_cast<std::uint64_t>(cells.offsets[c + 1] - cells.offsets[c]));
  }
  std::int64_t previous = 0;
  for (std::int64_t id : cells.connectivity)
  {
    w.varint(zigzag(id - previous));
    previous = id;
  }
  std::vector<std::uint8_t> packed(ZSTD_compressBound(raw.size()));
  const std::size_t n = ZSTD_compress(packed.data(), packed.size(), raw.data(), raw.size(), ZstdLevel);
  if (ZSTD_isError(n))
  {
    throw Error(std::string("Compressing the connectivity failed: ") + ZSTD_getErrorName(n));
  }
  ByteWriter o(out);
  o.u8(static_cast<std::uint8_t>(format::ConnectivityCoder::Zstd));
  o.varint(cells.numCells());
  o.varint(cells.connectivity.size());
  o.varint(raw.size());
  o.bytes(packed.data(), n);
}

CellArray decodeConnectivity(const std::uint8_t* data, std::size_t size, std::size_t numPoints)
{
  ByteReader r(data, size, "connectivity section");
  if (r.u8() != static_cast<std::uint8_t>(format::ConnectivityCoder::Zstd))
  {
    throw Error("The connectivity is coded with a coder this version does not know.");
  }
  const std::uint64_t numCells = r.varint();
  const std::uint64_t numIds = r.varint();
  const std::uint64_t rawSize = r.varint();
  // Every cell takes a type byte and at least one size byte; every id at
  // least one byte and at most ten.
  if (numCells > MaxCellValues || numIds > MaxCellValues ||
    rawSize < 2 * numCells + numIds || rawSize > 11 * numCells + 10 * numIds)
  {
    throw Error("The connectivity section declares impossible sizes: the file is corrupt.");
  }
  const unsigned long long declared = ZSTD_getFrameContentSize(data + r.position(), r.remaining());
  if (declared != rawSize)
  {
    throw Error("The connectivity data is damaged: the file is corrupt.");
  }
  std::vector<std::uint8_t> raw(rawSize);
  const std::size_t n = ZSTD_decompress(raw.data(), raw.size(), data + r.position(), r.remaining());
  if (ZSTD_isError(n) || n != rawSize)
  {
    throw Error("The connectivity data is damaged: the file is corrupt.");
  }
  CellArray cells;
  cells.types.assign(raw.begin(), raw.begin() + numCells);
  ByteReader s(raw.data() + numCells, raw.size() - numCells, "connectivity data");
  cells.offsets.resize(numCells + 1);
  cells.offsets[0] = 0;
  for (std::uint64_t c = 0; c < numCells; ++c)
  {
    const std::uint64_t k = s.varint();
    if (k > numIds)
    {
      throw Error("A cell in the connectivity data has an impossible size: the file is corrupt.");
    }
    cells.offsets[c + 1] = cells.offsets[c] + static_cast<std::int64_t>(k);
  }
  if (static_cast<std::uint64_t>(cells.offsets.back()) != numIds)
  {
    throw Error("The cell sizes do not add up to the point ids: the file is corrupt.");
  }
  cells.connectivity.resize(numIds);
  std::int64_t previous = 0;
  for (std::uint64_t i = 0; i < numIds; ++i)
  {
    previous += unzigzag(s.varint());
    cells.connectivity[i] = previous;
  }
  if (s.remaining() != 0)
  {
    throw Error("The connectivity data has trailing bytes: the file is corrupt.");
  }
  cells.validate(numPoints);
  return cells;
}

} // namespace twc
