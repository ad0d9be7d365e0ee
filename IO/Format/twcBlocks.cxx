// SPDX-License-Identifier: BSD-3-Clause
#include "twcBlocks.h"

#include "twcByteIO.h"

#include <map>
#include <string>
#include <utility>

namespace twc
{
namespace
{

void writeString(ByteWriter& w, const std::string& s)
{
  w.varint(s.size());
  w.bytes(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
}

std::string readString(ByteReader& r)
{
  const std::uint64_t n = r.varint();
  r.need(n); // before allocating
  const std::uint8_t* p = r.take(static_cast<std::size_t>(n));
  return std::string(reinterpret_cast<const char*>(p), static_cast<std::size_t>(n));
}

/// A count read from the file, checked against the bytes that must follow
/// (each item takes at least `least` bytes).
std::size_t readCount(ByteReader& r, std::size_t least, const char* what)
{
  const std::uint64_t n = r.varint();
  if (n > r.remaining() / least)
  {
    throw Error(std::string("The block table claims more ") + what +
      " than its bytes can hold: the file is corrupt.");
  }
  return static_cast<std::size_t>(n);
}

} // namespace

void writeBlocks(const std::vector<Block>& blocks, const std::vector<DataArray>& arrays,
  std::vector<std::uint8_t>& out)
{
  ByteWriter w(out);
  std::map<std::pair<std::uint8_t, std::string>, std::size_t> index;
  for (std::size_t i = 0; i < arrays.size(); ++i)
    index.emplace(std::make_pair(static_cast<std::uint8_t>(arrays[i].association), arrays[i].name), i);
  // The arrays' names once, then references to them per block.
  w.varint(arrays.size());
  for (const DataArray& a : arrays)
  {
    w.u8(static_cast<std::uint8_t>(a.association));
    writeString(w, a.name);
  }
  w.varint(blocks.size());
  for (const Block& b : blocks)
  {
    w.u8(static_cast<std::uint8_t>(b.kind));
    w.varint(b.path.size());
    for (const std::string& name : b.path)
      writeString(w, name);
    w.u32(b.piece);
    w.varint(b.flatIndex);
    w.varint(b.numPoints);
    w.varint(b.numCells);
    std::vector<std::pair<std::size_t, std::uint8_t>> refs;
    for (const Block::Array& a : b.arrays)
    {
      const auto found = index.find(std::make_pair(a.association, a.name));
      if (found != index.end())
        refs.emplace_back(found->second, static_cast<std::uint8_t>(a.globalIds ? 1 : 0));
    }
    w.varint(refs.size());
    for (const auto& [i, flags] : refs)
    {
      w.varint(i);
      w.u8(flags);
    }
  }
}

std::vector<Block> readBlocks(
  const std::uint8_t* data, std::size_t size, std::size_t numPoints, const CellArray& cells)
{
  ByteReader r(data, size, "block table");
  struct Name
  {
    std::string name;
    std::uint8_t association;
  };
  std::vector<Name> arrays(readCount(r, 2, "arrays"));
  for (Name& a : arrays)
  {
    a.association = r.u8();
    if (a.association > static_cast<std::uint8_t>(DataArray::Association::Cell))
      throw Error("The block table names an array of an unknown association: the file is corrupt.");
    a.name = readString(r);
  }
  // A block takes at least 1 + 1 + 4 + 1 + 1 + 1 + 1 bytes.
  const std::size_t count = readCount(r, 10, "blocks");
  if (count == 0)
    throw Error("The block table lists no block: the file is corrupt.");
  std::vector<Block> blocks;
  blocks.reserve(count);
  std::size_t point = 0, cell = 0;
  for (std::size_t k = 0; k < count; ++k)
  {
    Block b;
    const std::uint8_t kind = r.u8();
    if (kind > static_cast<std::uint8_t>(DatasetKind::UnstructuredGrid))
      throw Error("Block " + std::to_string(k) + " has an unknown dataset kind: the file is corrupt.");
    b.kind = static_cast<DatasetKind>(kind);
    const std::size_t depth = readCount(r, 1, "names");
    for (std::size_t d = 0; d < depth; ++d)
      b.path.push_back(readString(r));
    b.piece = r.u32();
    const std::uint64_t flat = r.varint();
    const std::uint64_t points = r.varint(), cellCount = r.varint();
    if (flat > 0xFFFFFFFFu || points > numPoints - point || cellCount > cells.numCells() - cell)
      throw Error("Block " + std::to_string(k) + " claims more points or cells than the file has: "
        "the file is corrupt.");
    b.flatIndex = static_cast<std::uint32_t>(flat);
    b.firstPoint = point;
    b.numPoints = static_cast<std::size_t>(points);
    b.firstCell = cell;
    b.numCells = static_cast<std::size_t>(cellCount);
    point += b.numPoints;
    cell += b.numCells;
    const std::size_t refs = readCount(r, 2, "arrays");
    for (std::size_t a = 0; a < refs; ++a)
    {
      const std::uint64_t i = r.varint();
      const std::uint8_t flags = r.u8();
      if (i >= arrays.size() || flags > 1)
        throw Error("Block " + std::to_string(k) + " refers to a data array the file does not "
          "hold: the file is corrupt.");
      b.arrays.push_back(Block::Array{ arrays[i].name, arrays[i].association, flags == 1 });
    }
    blocks.push_back(std::move(b));
  }
  if (r.remaining() != 0)
    throw Error("The block table has bytes after its last block: the file is corrupt.");
  validateBlocks(blocks, numPoints, cells);
  return blocks;
}

} // namespace twc
