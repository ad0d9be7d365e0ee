// SPDX-License-Identifier: BSD-3-Clause
#include "twcConnectivityCoder.h"

#include "twcByteIO.h"
#include "twcCellCoder.h"
#include "twcFormat.h"
#include "twcMemory.h"
#include "twcParallel.h"
#include "twcValenceCoder.h"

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

namespace
{
/// The zstd streams, without the coder byte.
void encodeZstd(const CellArray& cells, std::vector<std::uint8_t>& out)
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
  o.varint(cells.numCells());
  o.varint(cells.connectivity.size());
  o.varint(raw.size());
  o.bytes(packed.data(), n);
}

CellArray decodeZstd(
  const std::uint8_t* data, std::size_t size, std::size_t numPoints, std::uint64_t memoryLimit)
{
  ByteReader r(data, size, "connectivity section");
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
  // The raw streams, the types, the offsets and the ids.
  checkAllocation(static_cast<double>(rawSize) + 9.0 * static_cast<double>(numCells) +
      8.0 * static_cast<double>(numIds),
    "Decoding the cells", memoryLimit,
    std::to_string(numCells) + " cells of " + std::to_string(numIds) + " point ids");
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
  // Differences of ids from a hostile file may take the sum anywhere: it is
  // kept in range at every step, so that it never overflows.
  std::int64_t previous = 0;
  for (std::uint64_t i = 0; i < numIds; ++i)
  {
    const std::int64_t d = unzigzag(s.varint());
    if (d < -previous || d >= static_cast<std::int64_t>(numPoints) - previous)
    {
      throw Error("A cell in the connectivity data refers to a point that does not exist: the "
                  "file is corrupt.");
    }
    previous += d;
    cells.connectivity[i] = previous;
  }
  if (s.remaining() != 0)
  {
    throw Error("The connectivity data has trailing bytes: the file is corrupt.");
  }
  cells.validate(numPoints);
  return cells;
}
} // namespace

const char* connectivityCoderName(format::ConnectivityCoder coder)
{
  switch (coder)
  {
    case format::ConnectivityCoder::Valence:
      return "valence (Touma-Gotsman)";
    case format::ConnectivityCoder::Cells:
      return "general cell coder";
    case format::ConnectivityCoder::Zstd:
      break;
  }
  return "zstd";
}

ConnectivityChoice encodeConnectivity(const CellArray& cells, std::size_t numPoints,
  std::vector<std::uint8_t>& out, const format::ConnectivityCoder* onlyCoder, bool renumber,
  bool reorderCells)
{
  using Coder = format::ConnectivityCoder;
  ConnectivityChoice choice;
  std::vector<std::uint8_t> valence, general, zstd;
  std::vector<std::int64_t> traversal;
  auto wanted = [&](Coder c) { return !onlyCoder || *onlyCoder == c; };
  // The three coders are independent: side by side on the codec's threads,
  // each into its own stream. (On vlasic-crane the valence coder takes most
  // of the 0.08 s they take together, so that little is gained: the others
  // no longer wait behind it.)
  parallelFor(3, 1, [&](std::size_t k0, std::size_t k1) {
    for (std::size_t k = k0; k < k1; ++k)
    {
      if (k == 0 && wanted(Coder::Valence))
      {
        const ValenceAnalysis a = analyzeForValence(cells, numPoints);
        if (a.applicable)
        {
          ValenceOptions options;
          options.keepPointIds = !renumber;
          options.keepCellOrder = !reorderCells;
          ValenceEncoding v = encodeValence(cells, numPoints, options);
          valence = std::move(v.bytes);
          traversal = std::move(v.order);
          choice.valenceBytes = valence.size() + 1;
        }
        else if (onlyCoder)
        {
          throw Error("The valence coder does not apply to these cells: " + a.reason);
        }
      }
      if (k == 1 && wanted(Coder::Cells))
      {
        encodeCells(cells, numPoints, general);
        choice.cellBytes = general.size() + 1;
      }
      if (k == 2 && wanted(Coder::Zstd))
      {
        encodeZstd(cells, zstd);
        choice.zstdBytes = zstd.size() + 1;
      }
    }
  });
  // The smallest stream that applies.
  const std::vector<std::uint8_t>* best = nullptr;
  for (auto [coder, bytes] : { std::pair<Coder, const std::vector<std::uint8_t>*>{ Coder::Valence, &valence },
         { Coder::Cells, &general }, { Coder::Zstd, &zstd } })
  {
    const bool applies = coder == Coder::Valence ? choice.valenceBytes > 0
      : coder == Coder::Cells                    ? choice.cellBytes > 0
                                                 : choice.zstdBytes > 0;
    if (applies && (!best || bytes->size() < best->size()))
    {
      best = bytes;
      choice.coder = coder;
    }
  }
  out.push_back(static_cast<std::uint8_t>(choice.coder));
  out.insert(out.end(), best->begin(), best->end());
  choice.bytes = best->size() + 1;
  if (choice.coder == Coder::Valence)
  {
    choice.traversal = std::move(traversal);
    // The encoder keeps the ids where that is smaller; the decoder says.
    if (renumber)
    {
      // Our own stream, for data already in memory: no budget applies.
      decodeConnectivity(out.data() + out.size() - choice.bytes, choice.bytes, numPoints, nullptr,
        &choice.renumbered, NoMemoryLimit);
    }
  }
  return choice;
}

format::ConnectivityCoder connectivityCoderOf(const std::uint8_t* data, std::size_t size)
{
  if (size < 1 || data[0] > static_cast<std::uint8_t>(format::ConnectivityCoder::Cells))
  {
    throw Error("The connectivity is coded with a coder this version does not know.");
  }
  return static_cast<format::ConnectivityCoder>(data[0]);
}

CellArray decodeConnectivity(const std::uint8_t* data, std::size_t size, std::size_t numPoints,
  std::vector<std::int64_t>* traversal, bool* renumbered, std::uint64_t memoryLimit)
{
  // The coders keep tables of a few dozen bytes per point (valences, labels,
  // neighbour tables); the cells themselves are bounded by the stream's bytes.
  checkAllocation(64.0 * static_cast<double>(numPoints) + 64.0 * static_cast<double>(size),
    "Decoding the cells", memoryLimit, std::to_string(numPoints) + " points");
  CellArray cells;
  if (traversal)
  {
    traversal->clear();
  }
  if (renumbered)
  {
    *renumbered = false;
  }
  switch (connectivityCoderOf(data, size))
  {
    case format::ConnectivityCoder::Valence:
    {
      ValenceDecoding d = decodeValence(data + 1, size - 1, numPoints, memoryLimit);
      cells = std::move(d.cells);
      if (traversal)
        *traversal = std::move(d.order);
      if (renumbered)
        *renumbered = !d.keptPointIds;
      break;
    }
    case format::ConnectivityCoder::Cells:
      cells = decodeCells(data + 1, size - 1, numPoints, memoryLimit);
      break;
    case format::ConnectivityCoder::Zstd:
      return decodeZstd(data + 1, size - 1, numPoints, memoryLimit);
  }
  cells.validate(numPoints);
  return cells;
}

} // namespace twc
