// SPDX-License-Identifier: BSD-3-Clause
#include "twcPieces.h"

#include "twcByteIO.h"
#include "twcCollective.h"
#include "twcContainer.h"
#include "twcFormat.h"
#include "twcMemory.h"
#include "twcParallel.h"

#include <zstd.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>
#include <optional>

namespace twc
{

namespace
{

/// The number of tuples `a` has per frame.
std::size_t tuplesOf(const DataArray& a, std::size_t numPoints, std::size_t numCells)
{
  return a.association == DataArray::Association::Point ? numPoints : numCells;
}

/// `a` without its values (copying them only to drop them would copy the
/// whole dataset's array for every piece), with how a file holds it.
DataArray describedLike(const DataArray& a)
{
  DataArray out = a.described();
  out.coding = a.coding;
  return out;
}

/// `a` restricted to the tuples `ids` (in that order), frame by frame.
DataArray gatherTuples(const DataArray& a, std::size_t tuples, std::size_t frames,
  const std::vector<std::uint64_t>& ids)
{
  DataArray out = describedLike(a);
  const std::size_t tb = a.frameBytes(1);
  out.values.resize(frames * ids.size() * tb);
  std::uint8_t* dst = out.values.data();
  for (std::size_t f = 0; f < frames; ++f)
  {
    const std::uint8_t* src = a.values.data() + f * tuples * tb;
    for (std::uint64_t id : ids)
    {
      std::copy_n(src + id * tb, tb, dst);
      dst += tb;
    }
  }
  return out;
}

/// Writes ids as the first, then the gaps minus one: a piece's ids increase,
/// and a spatial piece of a mesh numbered along its surface has long runs
/// of consecutive ids (gaps of 0), which zstd then packs.
void putIncreasing(ByteWriter& w, const std::vector<std::uint64_t>& ids)
{
  for (std::size_t i = 0; i < ids.size(); ++i)
    w.varint(i == 0 ? ids[0] : ids[i] - ids[i - 1] - 1);
}

std::vector<std::uint64_t> getIncreasing(ByteReader& r, std::size_t n, std::uint64_t bound, const char* what)
{
  std::vector<std::uint64_t> ids(n);
  std::uint64_t next = 0;
  for (std::size_t i = 0; i < n; ++i)
  {
    const std::uint64_t gap = r.varint();
    if (gap >= bound - next)
      throw Error(std::string("The piece map names a ") + what + " past the dataset's: the file is corrupt.");
    ids[i] = next + gap;
    next = ids[i] + 1;
  }
  return ids;
}

} // namespace

// ------------------------------------------------------------------ split
PieceSplit splitPieces(const Sequence& seq, const std::vector<std::uint32_t>& cellPiece, std::size_t numPieces)
{
  const std::size_t V = seq.numPoints, C = seq.cells.numCells();
  if (numPieces == 0)
    throw Error("The number of pieces must be 1 or more.");
  if (cellPiece.size() != C)
  {
    throw Error("The partition gives a piece to " + std::to_string(cellPiece.size()) + " cells of " +
      std::to_string(C) + ".");
  }
  PieceSplit split;
  PieceMap& map = split.map;
  map.numPoints = V;
  map.numCells = C;
  map.points.resize(numPieces);
  map.cells.resize(numPieces);
  for (std::size_t c = 0; c < C; ++c)
  {
    if (cellPiece[c] >= numPieces)
    {
      throw Error("The partition puts cell " + std::to_string(c) + " in piece " +
        std::to_string(cellPiece[c]) + " of " + std::to_string(numPieces) + ".");
    }
    map.cells[cellPiece[c]].push_back(c);
  }
  // A point belongs to every piece that has a cell using it; a point that no
  // cell uses goes to piece 0, so that none is lost.
  std::vector<std::uint32_t> mark(V, std::uint32_t(-1));
  for (std::size_t p = 0; p < numPieces; ++p)
  {
    if (map.cells[p].empty())
    {
      throw Error("Piece " + std::to_string(p) + " of " + std::to_string(numPieces) +
        " would hold no cell: ask for fewer pieces.");
    }
    for (std::uint64_t c : map.cells[p])
      for (std::int64_t k = seq.cells.offsets[c]; k < seq.cells.offsets[c + 1]; ++k)
      {
        const std::size_t v = static_cast<std::size_t>(seq.cells.connectivity[k]);
        if (mark[v] != p)
        {
          mark[v] = static_cast<std::uint32_t>(p);
          map.points[p].push_back(v);
        }
      }
  }
  for (std::size_t v = 0; v < V; ++v)
    if (mark[v] == std::uint32_t(-1))
      map.points[0].push_back(v);
  for (std::vector<std::uint64_t>& pts : map.points)
    std::sort(pts.begin(), pts.end());

  // Each piece as a sequence of its own, its points and cells in the order
  // of the whole one.
  // (A composite's leaves each keep their share of the piece's points and
  // cells: a leaf's points and cells are runs of the whole's, and the
  // piece's are in increasing order.)
  for (std::size_t p = 0; p < numPieces; ++p)
  {
    split.pieces.push_back(subsetSequence(seq, map.points[p], map.cells[p]));
    if (!seq.blocks.empty())
      split.pieces.back().blocks = subsetBlocks(seq.blocks, map.points[p], map.cells[p]);
  }
  return split;
}

Sequence subsetSequence(const Sequence& seq, const std::vector<std::uint64_t>& pts,
  const std::vector<std::uint64_t>& cls)
{
  const std::size_t V = seq.numPoints, C = seq.cells.numCells();
  std::vector<std::int64_t> local(V, -1);
  for (std::size_t i = 0; i < pts.size(); ++i)
    local[pts[i]] = static_cast<std::int64_t>(i);
  Sequence piece;
  piece.kind = seq.kind;
  piece.scalar = seq.scalar;
  piece.numPoints = pts.size();
  piece.numFrames = seq.numFrames;
  piece.times = seq.times;
  visitPoints(piece, [&](auto& dst) {
    using Real = typename std::decay_t<decltype(dst)>::value_type;
    const std::vector<Real>& src = pointsOf<Real>(seq);
    dst.resize(3 * pts.size() * seq.numFrames);
    Real* out = dst.data();
    for (std::size_t t = 0; t < seq.numFrames; ++t)
      for (std::uint64_t v : pts)
      {
        const Real* in = src.data() + (t * V + v) * 3;
        *out++ = in[0];
        *out++ = in[1];
        *out++ = in[2];
      }
  });
  CellArray& cells = piece.cells;
  cells.types.reserve(cls.size());
  cells.offsets.reserve(cls.size() + 1);
  for (std::uint64_t c : cls)
  {
    cells.types.push_back(seq.cells.types[c]);
    for (std::int64_t k = seq.cells.offsets[c]; k < seq.cells.offsets[c + 1]; ++k)
    {
      const std::int64_t v = local[static_cast<std::size_t>(seq.cells.connectivity[k])];
      if (v < 0)
        throw Error("Cell " + std::to_string(c) + " uses a point the piece does not hold.");
      cells.connectivity.push_back(v);
    }
    cells.offsets.push_back(static_cast<std::int64_t>(cells.connectivity.size()));
  }
  for (const DataArray& a : seq.arrays)
  {
    const bool point = a.association == DataArray::Association::Point;
    piece.arrays.push_back(gatherTuples(a, tuplesOf(a, V, C), a.timeVarying ? seq.numFrames : 1,
      point ? pts : cls));
  }
  return piece;
}

Sequence orderedByIds(const Sequence& seq, std::vector<std::uint64_t>& pointIds, std::vector<std::uint64_t>& cellIds)
{
  const auto order = [](const std::vector<std::uint64_t>& ids, std::size_t n, const char* what) {
    if (!ids.empty() && ids.size() != n)
      throw Error(std::string("The global ") + what + " ids are not one per " + what + ".");
    std::vector<std::uint64_t> o(n);
    std::iota(o.begin(), o.end(), 0);
    if (!ids.empty())
    {
      std::stable_sort(o.begin(), o.end(), [&](std::uint64_t a, std::uint64_t b) { return ids[a] < ids[b]; });
      for (std::size_t i = 1; i < n; ++i)
        if (ids[o[i]] == ids[o[i - 1]])
          throw Error(std::string("Two ") + what + "s have the global id " + std::to_string(ids[o[i]]) + ".");
    }
    return o;
  };
  const std::vector<std::uint64_t> po = order(pointIds, seq.numPoints, "point");
  const std::vector<std::uint64_t> co = order(cellIds, seq.cells.numCells(), "cell");
  const auto permute = [](std::vector<std::uint64_t>& ids, const std::vector<std::uint64_t>& o) {
    if (ids.empty())
      return;
    std::vector<std::uint64_t> sorted(o.size());
    for (std::size_t i = 0; i < o.size(); ++i)
      sorted[i] = ids[o[i]];
    ids = std::move(sorted);
  };
  permute(pointIds, po);
  permute(cellIds, co);
  Sequence out = subsetSequence(seq, po, co);
  out.blocks = seq.blocks;
  return out;
}

// ------------------------------------------------------------------ merge
PieceMerger::PieceMerger(const PieceMap& map, const std::vector<std::size_t>& pieces,
  const std::vector<std::size_t>& numPoints, const std::vector<const CellArray*>& cells,
  const std::vector<const std::vector<Block>*>& blocks)
{
  const std::size_t n = pieces.size();
  std::vector<std::vector<std::uint64_t>> pointTo(n);
  const bool composite = std::any_of(blocks.begin(), blocks.end(), [](const auto* b) { return !b->empty(); });
  std::optional<LeafUnion> leaves;
  if (composite)
    leaves.emplace(blocks);
  if (map.empty() && composite)
  {
    leaves->concatenate(PointSource, CellSource);
    for (std::size_t k = 0; k < n; ++k)
      pointTo[k].resize(numPoints[k]);
    for (std::size_t i = 0; i < PointSource.size(); ++i)
      pointTo[PointSource[i].piece][PointSource[i].index] = i;
  }
  else if (map.empty())
  {
    // The pieces came as pieces: they follow each other.
    for (std::size_t k = 0; k < n; ++k)
    {
      for (std::size_t i = 0; i < numPoints[k]; ++i)
      {
        pointTo[k].push_back(PointSource.size());
        PointSource.push_back(Source{ static_cast<std::uint32_t>(k), i });
      }
      for (std::size_t j = 0; j < cells[k]->numCells(); ++j)
        CellSource.push_back(Source{ static_cast<std::uint32_t>(k), j });
    }
  }
  else
  {
    // Numbered as in the dataset they were split from: the union of their
    // ids in increasing order, a shared point taken from the first piece.
    std::vector<std::pair<std::uint64_t, Source>> all;
    for (std::size_t k = 0; k < n; ++k)
    {
      const std::vector<std::uint64_t>& ids = map.points[pieces[k]];
      for (std::size_t i = 0; i < ids.size(); ++i)
        all.push_back({ ids[i], Source{ static_cast<std::uint32_t>(k), i } });
    }
    std::stable_sort(all.begin(), all.end(),
      [](const auto& a, const auto& b) { return a.first < b.first; });
    for (std::size_t i = 0; i < all.size(); ++i)
      if (i == 0 || all[i].first != all[i - 1].first)
      {
        GlobalPoints.push_back(all[i].first);
        PointSource.push_back(all[i].second);
      }
    for (std::size_t k = 0; k < n; ++k)
      for (std::uint64_t id : map.points[pieces[k]])
        pointTo[k].push_back(static_cast<std::uint64_t>(
          std::lower_bound(GlobalPoints.begin(), GlobalPoints.end(), id) - GlobalPoints.begin()));
    std::vector<std::pair<std::uint64_t, Source>> cellIds;
    for (std::size_t k = 0; k < n; ++k)
    {
      const std::vector<std::uint64_t>& ids = map.cells[pieces[k]];
      for (std::size_t j = 0; j < ids.size(); ++j)
        cellIds.push_back({ ids[j], Source{ static_cast<std::uint32_t>(k), j } });
    }
    std::sort(cellIds.begin(), cellIds.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& c : cellIds)
    {
      GlobalCells.push_back(c.first);
      CellSource.push_back(c.second);
    }
    if (composite)
      leaves->measure(PointSource, CellSource); // the map's order keeps each leaf together
  }
  if (composite)
    Blocks = leaves->leaves();
  Cells.types.reserve(CellSource.size());
  for (const Source& s : CellSource)
  {
    const CellArray& from = *cells[s.piece];
    Cells.types.push_back(from.types[s.index]);
    for (std::int64_t k = from.offsets[s.index]; k < from.offsets[s.index + 1]; ++k)
      Cells.connectivity.push_back(static_cast<std::int64_t>(
        pointTo[s.piece][static_cast<std::size_t>(from.connectivity[k])]));
    Cells.offsets.push_back(static_cast<std::int64_t>(Cells.connectivity.size()));
  }
  PieceTuples.resize(n);
  for (std::size_t k = 0; k < n; ++k)
    PieceTuples[k] = { numPoints[k], cells[k]->numCells() };
}

DataArray PieceMerger::mergeArray(const std::vector<const DataArray*>& parts, std::size_t frames) const
{
  const DataArray& first = *parts[0];
  for (const DataArray* a : parts)
  {
    if (a->name != first.name || a->association != first.association || a->vtkType != first.vtkType ||
      a->components != first.components || a->timeVarying != first.timeVarying)
    {
      throw Error("The file's pieces hold different data arrays ('" + first.name + "' and '" + a->name +
        "'): the file is corrupt.");
    }
  }
  const bool point = first.association == DataArray::Association::Point;
  const std::vector<Source>& sources = point ? PointSource : CellSource;
  DataArray out = describedLike(first);
  const std::size_t tb = first.frameBytes(1);
  out.values.resize(frames * sources.size() * tb);
  std::uint8_t* dst = out.values.data();
  for (std::size_t f = 0; f < frames; ++f)
    for (const Source& s : sources)
    {
      const std::size_t tuples = point ? PieceTuples[s.piece].first : PieceTuples[s.piece].second;
      const std::vector<std::uint8_t>& src = parts[s.piece]->values;
      const std::size_t at = (f * tuples + s.index) * tb;
      if (at + tb > src.size())
        throw Error("The data array '" + first.name + "' of a piece is shorter than its piece: the file is corrupt.");
      std::copy_n(src.data() + at, tb, dst);
      dst += tb;
    }
  out.coding.bytes = 0;
  for (const DataArray* a : parts)
  {
    out.coding.bytes += a->coding.bytes;
    for (std::size_t c = 0; c < a->coding.maxError.size() && c < out.coding.maxError.size(); ++c)
      out.coding.maxError[c] = std::max(out.coding.maxError[c], a->coding.maxError[c]);
  }
  return out;
}

std::vector<DataArray> PieceMerger::mergeArrays(const std::vector<std::vector<DataArray>>& parts) const
{
  std::vector<DataArray> out;
  for (std::size_t i = 0; i < parts[0].size(); ++i)
  {
    std::vector<const DataArray*> one;
    for (const std::vector<DataArray>& p : parts)
    {
      if (p.size() != parts[0].size())
        throw Error("The file's pieces hold different numbers of data arrays: the file is corrupt.");
      one.push_back(&p[i]);
    }
    out.push_back(mergeArray(one, 1));
  }
  return out;
}

Sequence PieceMerger::merge(const std::vector<Sequence>& parts) const
{
  const Sequence& first = parts[0];
  Sequence out;
  out.kind = first.kind;
  out.scalar = first.scalar;
  out.numPoints = PointSource.size();
  out.numFrames = first.numFrames;
  out.times = first.times;
  out.cells = Cells;
  for (const Sequence& p : parts)
  {
    if (p.numFrames != first.numFrames || p.scalar != first.scalar || p.arrays.size() != first.arrays.size())
      throw Error("The file's pieces decode to different time steps or arrays: the file is corrupt.");
  }
  visitPoints(out, [&](auto& dst) {
    using Real = typename std::decay_t<decltype(dst)>::value_type;
    dst.resize(3 * out.numPoints * out.numFrames);
    Real* o = dst.data();
    for (std::size_t t = 0; t < out.numFrames; ++t)
      for (const Source& s : PointSource)
      {
        const Real* in = pointsOf<Real>(parts[s.piece]).data() + (t * parts[s.piece].numPoints + s.index) * 3;
        *o++ = in[0];
        *o++ = in[1];
        *o++ = in[2];
      }
  });
  for (std::size_t i = 0; i < first.arrays.size(); ++i)
  {
    std::vector<const DataArray*> one;
    for (const Sequence& p : parts)
      one.push_back(&p.arrays[i]);
    out.arrays.push_back(mergeArray(one, first.arrays[i].timeVarying ? out.numFrames : 1));
  }
  out.blocks = Blocks;
  return out;
}

// -------------------------------------------------------------- the map
void writePieceMap(const PieceMap& map, std::vector<std::uint8_t>& out)
{
  ByteWriter w(out);
  w.varint(map.numPoints);
  w.varint(map.numCells);
  w.varint(map.points.size());
  for (std::size_t p = 0; p < map.points.size(); ++p)
  {
    w.varint(map.points[p].size());
    w.varint(map.cells[p].size());
  }
  std::vector<std::uint8_t> raw;
  ByteWriter r(raw);
  for (std::size_t p = 0; p < map.points.size(); ++p)
  {
    putIncreasing(r, map.points[p]);
    putIncreasing(r, map.cells[p]);
  }
  std::vector<std::uint8_t> packed(ZSTD_compressBound(raw.size()));
  const std::size_t n = ZSTD_compress(packed.data(), packed.size(), raw.data(), raw.size(), 19);
  if (ZSTD_isError(n))
    throw Error(std::string("Compressing the piece map failed: ") + ZSTD_getErrorName(n) + ".");
  w.bytes(packed.data(), n);
}

PieceMap readPieceMap(const std::uint8_t* data, std::size_t size, std::uint64_t memoryLimit)
{
  ByteReader r(data, size, "piece map");
  PieceMap map;
  map.numPoints = r.varint();
  map.numCells = r.varint();
  const std::uint64_t P = r.varint();
  if (map.numPoints == 0 || map.numPoints > format::MaxPoints || map.numCells > format::MaxValues ||
    P == 0 || P > r.remaining() / 2)
  {
    throw Error("The piece map's counts are out of range: the file is corrupt.");
  }
  std::vector<std::pair<std::uint64_t, std::uint64_t>> counts(static_cast<std::size_t>(P));
  double ids = 0, pointsHeld = 0, cellsHeld = 0;
  for (auto& [np, nc] : counts)
  {
    np = r.varint();
    nc = r.varint();
    if (np > map.numPoints || nc > map.numCells)
      throw Error("A piece of the piece map is larger than the dataset: the file is corrupt.");
    ids += static_cast<double>(np) + static_cast<double>(nc);
    pointsHeld += static_cast<double>(np);
    cellsHeld += static_cast<double>(nc);
  }
  // Each cell in exactly one piece, each point in one at least: checked on
  // the counts before anything the size of the dataset is allocated.
  if (cellsHeld != static_cast<double>(map.numCells) || pointsHeld < static_cast<double>(map.numPoints))
    throw Error("The piece map's pieces do not cover the dataset's points and cells: the file is corrupt.");
  // Every id takes at least one byte of the stream zstd unpacks, at most ten.
  const unsigned long long declared = ZSTD_getFrameContentSize(data + r.position(), r.remaining());
  if (declared == ZSTD_CONTENTSIZE_ERROR || declared == ZSTD_CONTENTSIZE_UNKNOWN ||
    static_cast<double>(declared) < ids || static_cast<double>(declared) > 10 * ids)
  {
    throw Error("The piece map is damaged: the file is corrupt.");
  }
  checkAllocation(static_cast<double>(declared) + 9 * ids, "Reading the piece map", memoryLimit);
  std::vector<std::uint8_t> raw(static_cast<std::size_t>(declared));
  const std::size_t n = ZSTD_decompress(raw.data(), raw.size(), data + r.position(), r.remaining());
  if (ZSTD_isError(n) || n != raw.size())
    throw Error("The piece map is damaged: the file is corrupt.");
  ByteReader ir(raw.data(), raw.size(), "piece map");
  std::vector<std::uint8_t> pointSeen(static_cast<std::size_t>(map.numPoints), 0);
  std::vector<std::uint8_t> cellSeen(static_cast<std::size_t>(map.numCells), 0);
  for (const auto& [np, nc] : counts)
  {
    map.points.push_back(getIncreasing(ir, static_cast<std::size_t>(np), map.numPoints, "point"));
    map.cells.push_back(getIncreasing(ir, static_cast<std::size_t>(nc), map.numCells, "cell"));
    for (std::uint64_t v : map.points.back())
      pointSeen[v] = 1;
    for (std::uint64_t c : map.cells.back())
    {
      if (cellSeen[c])
        throw Error("The piece map puts cell " + std::to_string(c) + " in two pieces: the file is corrupt.");
      cellSeen[c] = 1;
    }
  }
  if (ir.remaining() != 0 || std::find(pointSeen.begin(), pointSeen.end(), 0) != pointSeen.end() ||
    std::find(cellSeen.begin(), cellSeen.end(), 0) != cellSeen.end())
  {
    throw Error("The piece map leaves points or cells of the dataset out: the file is corrupt.");
  }
  return map;
}

// ------------------------------------------------------- the container
std::vector<std::uint8_t> assemblePieces(
  const std::vector<std::vector<std::uint8_t>>& pieces, const PieceMap& map)
{
  std::vector<std::uint8_t> out;
  writePreamble(out, format::PiecesMajor, 0);
  std::vector<std::uint8_t> table;
  ByteWriter t(table);
  t.varint(pieces.size());
  for (const std::vector<std::uint8_t>& p : pieces)
  {
    t.u64(out.size());
    t.u64(p.size());
    appendSection(out, format::TagPiece, p.data(), p.size());
  }
  std::uint64_t mapOffset = 0;
  if (!map.empty())
  {
    std::vector<std::uint8_t> m;
    writePieceMap(map, m);
    mapOffset = out.size();
    appendSection(out, format::TagPieceMap, m.data(), m.size());
  }
  t.u64(mapOffset);
  const std::uint64_t tableOffset = out.size();
  appendSection(out, format::TagPieceTable, table.data(), table.size());
  appendEnd(out, tableOffset);
  return out;
}

PieceTable readPieceTable(std::uint64_t fileSize, const ReadAt& read, std::uint64_t memoryLimit)
{
  // The section at `offset`, its tag and CRC checked, within [.., end).
  const auto section = [&](std::uint64_t offset, std::uint64_t end, std::uint32_t tag,
                         std::vector<std::uint8_t>& buffer) -> std::pair<const std::uint8_t*, std::size_t> {
    std::vector<std::uint8_t> hb;
    if (offset > end || end - offset < format::SectionHeaderSize)
      throw Error("The file's piece table points outside the file: it is truncated or corrupt.");
    std::uint8_t header[format::SectionHeaderSize];
    std::copy_n(read(offset, format::SectionHeaderSize, hb), format::SectionHeaderSize, header);
    const SectionHeader sh = readSectionHeader(header);
    if (sh.tag != tag || sh.size > end - offset - format::SectionHeaderSize)
    {
      throw Error("The file has a " + tagName(sh.tag) + " section at byte " + std::to_string(offset) +
        " where its " + tagName(tag) + " section should be: it is truncated or corrupt.");
    }
    checkAllocation(static_cast<double>(sh.size), "Reading the piece table", memoryLimit);
    const std::uint8_t* p = read(offset + format::SectionHeaderSize, sh.size, buffer);
    checkSection(header, p, static_cast<std::size_t>(sh.size), offset);
    return { p, static_cast<std::size_t>(sh.size) };
  };
  const std::uint64_t endSize = format::SectionHeaderSize + format::EndPayloadSize;
  if (fileSize < format::PreambleSize + endSize)
    throw Error("The file is too short to hold its end marker: it is truncated.");
  std::vector<std::uint8_t> eb, tb, mb;
  const auto [end, endBytes] = section(fileSize - endSize, fileSize, format::TagEnd, eb);
  ByteReader er(end, endBytes, "end marker");
  const std::uint64_t tableOffset = er.u64();
  if (endBytes != format::EndPayloadSize || tableOffset < format::PreambleSize || tableOffset > fileSize - endSize)
    throw Error("The end marker points outside the file: it is truncated or corrupt.");
  const auto [table, tableBytes] = section(tableOffset, fileSize - endSize, format::TagPieceTable, tb);
  ByteReader r(table, tableBytes, "piece table");
  const std::uint64_t P = r.varint();
  if (P == 0 || P > r.remaining() / 16)
    throw Error("The piece table's count of pieces is out of range: the file is corrupt.");
  PieceTable out;
  std::uint64_t next = format::PreambleSize;
  for (std::uint64_t k = 0; k < P; ++k)
  {
    PieceEntry e;
    const std::uint64_t header = r.u64();
    e.size = r.u64();
    // The pieces follow each other from the preamble on.
    if (header != next || e.size > tableOffset - header - format::SectionHeaderSize ||
      tableOffset - header < format::SectionHeaderSize)
      throw Error("Piece " + std::to_string(k) + " does not lie where the piece table says: the file is corrupt.");
    e.offset = header + format::SectionHeaderSize;
    next = e.offset + e.size;
    out.pieces.push_back(e);
  }
  const std::uint64_t mapOffset = r.u64();
  if (r.remaining() != 0)
    throw Error("The piece table has bytes after its entries: the file is corrupt.");
  if (mapOffset == 0)
  {
    if (next != tableOffset)
      throw Error("The file has bytes between its pieces and its piece table: it is corrupt.");
    return out;
  }
  if (mapOffset != next)
    throw Error("The piece map does not follow the pieces: the file is corrupt.");
  const auto [map, mapBytes] = section(mapOffset, tableOffset, format::TagPieceMap, mb);
  if (mapOffset + format::SectionHeaderSize + mapBytes != tableOffset)
    throw Error("The file has bytes between its piece map and its piece table: it is corrupt.");
  out.map = readPieceMap(map, mapBytes, memoryLimit);
  if (out.map.points.size() != P)
    throw Error("The piece map and the piece table count different pieces: the file is corrupt.");
  return out;
}

// --------------------------------------------------------------- encode
double outsideBytes(std::size_t numPieces, std::size_t mapBytes)
{
  return static_cast<double>(format::PreambleSize + numPieces * format::SectionHeaderSize +
    (mapBytes ? format::SectionHeaderSize + mapBytes : 0) + format::SectionHeaderSize + 10 +
    16 * numPieces + 8 + format::SectionHeaderSize + format::EndPayloadSize);
}

std::vector<double> coordinateSums(const Sequence& seq, const std::vector<std::uint8_t>& counted)
{
  std::vector<double> sums(3 * seq.numFrames, 0.0);
  for (std::size_t t = 0; t < seq.numFrames; ++t)
    for (std::size_t v = 0; v < seq.numPoints; ++v)
      if (counted.empty() || counted[v])
        for (int c = 0; c < 3; ++c)
          sums[3 * t + c] += seq.coordinate(t, v, c);
  return sums;
}

double deviationSquared(const Sequence& seq, const std::vector<double>& means, const std::vector<std::uint8_t>& counted)
{
  std::vector<double> m = means;
  if (m.empty())
  {
    m = coordinateSums(seq);
    for (double& x : m)
      x /= static_cast<double>(std::max<std::size_t>(seq.numPoints, 1));
  }
  double sum = 0;
  for (std::size_t t = 0; t < seq.numFrames; ++t)
    for (std::size_t v = 0; v < seq.numPoints; ++v)
      if (counted.empty() || counted[v])
        for (int c = 0; c < 3; ++c)
        {
          const double d = seq.coordinate(t, v, c) - m[3 * t + c];
          sum += d * d;
        }
  return sum;
}

std::vector<std::vector<std::uint8_t>> countedPoints(const std::vector<std::vector<std::uint64_t>>& pointIds)
{
  std::uint64_t n = 0;
  for (const auto& ids : pointIds)
    for (std::uint64_t g : ids)
      n = std::max(n, g + 1);
  std::vector<std::uint8_t> seen(static_cast<std::size_t>(n), 0);
  std::vector<std::vector<std::uint8_t>> counted(pointIds.size());
  for (std::size_t k = 0; k < pointIds.size(); ++k)
  {
    counted[k].resize(pointIds[k].size());
    for (std::size_t i = 0; i < pointIds[k].size(); ++i)
    {
      std::uint8_t& s = seen[static_cast<std::size_t>(pointIds[k][i])];
      counted[k][i] = s ? 0 : 1;
      s = 1;
    }
  }
  return counted;
}

EncoderOptions absoluteFieldBounds(const Sequence& seq, const EncoderOptions& opt,
  const std::vector<std::vector<double>>& ranges)
{
  // A relative bound is relative to the whole array's range, not a piece's.
  EncoderOptions po = opt;
  po.fieldBounds.clear();
  for (std::size_t i = 0; i < seq.arrays.size(); ++i)
  {
    const DataArray& a = seq.arrays[i];
    FieldBound b = opt.boundOf(a);
    if (b.kind == FieldBound::Kind::Relative && lossyCodable(a))
    {
      b.components.clear();
      for (int c = 0; c < a.components; ++c)
      {
        const double lo = ranges[i][2 * c], hi = ranges[i][2 * c + 1];
        b.components.push_back(hi >= lo ? b.value * (hi - lo) : 0.0);
      }
      b.kind = FieldBound::Kind::Absolute;
    }
    po.fieldBounds.emplace_back(a.name, b);
  }
  po.otherFields = opt.otherFields;
  return po;
}

EncoderOptions pieceOptions(const EncoderOptions& opt, const PieceTotals& totals)
{
  // What a reader could not merge: pieces numbered each its own way, or with
  // levels each chose for itself.
  if (totals.pieces > 1 && opt.renumberPoints)
    throw Error("Pieces keep their point ids (the piece map relies on them): leave out --renumber.");
  if (totals.pieces > 1 && opt.autoLevels)
    throw Error("Pieces share one number of wavelet levels: give --levels N (or the default), not auto.");
  EncoderOptions po = opt;
  const double T = static_cast<double>(totals.frames);
  po.shared.coefficients = 3 * totals.piecePoints * T;
  if (opt.control == RateControl::Rate)
  {
    // One rate over every piece's points: the pieces' bytes add up to the
    // file's budget less what lies outside them.
    const double budget = opt.rate * totals.datasetPoints * T / 8;
    if (budget <= totals.outsideBytes)
    {
      throw Error("A rate of " + std::to_string(opt.rate) + " bits per vertex per frame does not even hold the " +
        std::to_string(totals.pieces) + " pieces' table (" +
        std::to_string(static_cast<long long>(totals.outsideBytes)) +
        " bytes): ask for fewer pieces or a higher rate.");
    }
    po.shared.bytes = budget - totals.outsideBytes;
    po.rate = po.shared.bytes * 8 / (totals.piecePoints * T); // that of a lone piece
  }
  else if (opt.control == RateControl::KGError)
  {
    po.shared.kgError = opt.kgError;
    po.shared.deviation = totals.deviation;
    // The points rebuilt from a displacement would be measured against
    // their references' spread, not the dataset's.
    if (totals.pieces > 1)
      po.rebuildFromDisplacement = false;
  }
  return po;
}

void checkPiecesRate(double fileBytes, const EncoderOptions& opt, const PieceTotals& totals)
{
  const double V = totals.datasetPoints, T = static_cast<double>(totals.frames);
  if (opt.control == RateControl::Rate && totals.pieces > 1 && fileBytes > 1.05 * opt.rate * V * T / 8)
  {
    throw Error("A rate of " + formatNumber(opt.rate) +
      " bits per vertex per frame cannot be met in " + std::to_string(totals.pieces) +
      " pieces: even the coarsest quantization needs " + formatNumber(8 * fileBytes / (V * T)) +
      ". Ask for at least that, or for fewer pieces.");
  }
}

/// Each piece encoded with `po` (freed once coded), the reports added up.
/// A rate or KG error target is shared: the pieces are coded side by side
/// (twc::runTogether) under one lambda, measured on the whole file.
struct PiecesResult : EncodeResult
{
  std::vector<std::vector<std::uint8_t>> pieceFiles;
};
PiecesResult encodeEach(std::vector<Sequence>& pieces, const EncoderOptions& po, const EncoderOptions& opt,
  std::vector<std::vector<std::uint8_t>> counted)
{
  const std::size_t numPieces = pieces.size();
  std::vector<EncodeResult> coded(numPieces);
  if (numPieces > 1 && (po.control == RateControl::Rate || po.control == RateControl::KGError))
  {
    opt.reportPhase("the " + std::to_string(numPieces) + " pieces, side by side under one target");
    runTogether(numPieces, threads(), [&](std::size_t p, Collective& together) {
      EncoderOptions mine = po;
      mine.shared.collective = &together;
      if (po.control == RateControl::KGError && p < counted.size())
        mine.shared.counted = std::move(counted[p]);
      if (p == 0)
      {
        // The first piece speaks for all (one thread calls the callbacks).
        mine.phase = opt.phase;
        mine.progress = [&](double f) { opt.reportProgress(0.95 * f); };
      }
      else
        mine.phase = nullptr;
      coded[p] = encode(pieces[p], mine);
      pieces[p] = Sequence(); // its memory back
    });
  }
  else
    for (std::size_t p = 0; p < numPieces; ++p)
    {
      opt.reportPhase("piece " + std::to_string(p + 1) + " of " + std::to_string(numPieces));
      coded[p] = encode(pieces[p], po);
      pieces[p] = Sequence();
      opt.reportProgress(0.95 * static_cast<double>(p + 1) / static_cast<double>(numPieces));
    }
  PiecesResult out;
  for (std::size_t p = 0; p < numPieces; ++p)
  {
    EncodeResult& r = coded[p];
    out.iterations = std::max(out.iterations, r.iterations); // side by side, or each its own
    out.transformSeconds += r.transformSeconds;
    out.allocationSeconds += r.allocationSeconds;
    if (p == 0)
    {
      out.header = r.header;
      out.arrays = r.arrays;
      out.step = r.step;
      out.pointsFrom = r.pointsFrom;
    }
    else
    {
      for (std::size_t i = 0; i < out.arrays.size() && i < r.arrays.size(); ++i)
      {
        out.arrays[i].bytes += r.arrays[i].bytes;
        out.arrays[i].values += r.arrays[i].values;
        for (std::size_t c = 0; c < out.arrays[i].maxError.size() && c < r.arrays[i].maxError.size(); ++c)
          out.arrays[i].maxError[c] = std::max(out.arrays[i].maxError[c], r.arrays[i].maxError[c]);
      }
      if (r.pointsFrom != out.pointsFrom)
        out.pointsFrom.clear();
    }
    out.pieceFiles.push_back(std::move(r.bytes));
  }
  return out;
}

PieceMap mapFromIds(std::vector<std::vector<std::uint64_t>> pointIds,
  std::vector<std::vector<std::uint64_t>> cellIds, const std::vector<std::size_t>& cellCounts,
  std::string& why)
{
  PieceMap map;
  why.clear();
  const bool points = std::none_of(pointIds.begin(), pointIds.end(), [](const auto& v) { return v.empty(); });
  if (!points)
  {
    why = "the points carry no global ids; the pieces are stored one after the other";
    return map;
  }
  const bool cells = std::none_of(cellIds.begin(), cellIds.end(), [](const auto& v) { return v.empty(); });
  std::uint64_t next = 0;
  for (std::size_t k = 0; k < pointIds.size(); ++k)
  {
    if (!cells)
    {
      // Cells without global ids are numbered piece after piece.
      cellIds[k].resize(cellCounts[k]);
      std::iota(cellIds[k].begin(), cellIds[k].end(), next);
      next += cellCounts[k];
    }
    for (std::uint64_t v : pointIds[k])
      map.numPoints = std::max(map.numPoints, v + 1);
    for (std::uint64_t c : cellIds[k])
      map.numCells = std::max(map.numCells, c + 1);
  }
  map.points = std::move(pointIds);
  map.cells = std::move(cellIds);
  try
  {
    // The reader's checks: every point and cell covered, each cell once.
    std::vector<std::uint8_t> bytes;
    writePieceMap(map, bytes);
    readPieceMap(bytes.data(), bytes.size(), NoMemoryLimit);
  }
  catch (const Error& e)
  {
    why = std::string("the global ids do not number the dataset (") + e.what() +
      "); the pieces are stored one after the other";
    return PieceMap{};
  }
  return map;
}

namespace
{
/// True when the piece's points (and cells) already come in increasing order
/// of their ids, or have none: then orderedByIds would only copy it.
bool inIdOrder(const GivenPiece& p)
{
  const auto increasing = [](const std::vector<std::uint64_t>& ids) {
    return std::adjacent_find(ids.begin(), ids.end(), std::greater_equal<std::uint64_t>()) == ids.end();
  };
  return p.pointIds.empty() ||
    (p.pointIds.size() == p.sequence.numPoints && increasing(p.pointIds) &&
      (p.cellIds.empty() || (p.cellIds.size() == p.sequence.cells.numCells() && increasing(p.cellIds))));
}

/// Pieces of a composite dataset are merged leaf by leaf, not by global ids:
/// ids such as Exodus' node ids repeat across the blocks that share a node,
/// and ordering by them would mix the leaves. Returns why there is no map.
std::string withoutIdsIfComposite(std::vector<GivenPiece>& pieces)
{
  if (std::none_of(pieces.begin(), pieces.end(), [](const GivenPiece& p) { return !p.sequence.blocks.empty(); }))
    return {};
  for (GivenPiece& p : pieces)
  {
    p.pointIds.clear();
    p.cellIds.clear();
  }
  return "the pieces are composite datasets, whose leaves are joined piece after piece";
}
} // namespace

Sequence mergeGivenPieces(std::vector<GivenPiece> pieces)
{
  std::vector<std::vector<std::uint64_t>> pointIds, cellIds;
  std::vector<std::size_t> counts, points, indices;
  std::vector<const CellArray*> cells;
  std::vector<const std::vector<Block>*> blocks;
  withoutIdsIfComposite(pieces);
  for (GivenPiece& p : pieces)
  {
    if (!inIdOrder(p))
      p.sequence = orderedByIds(p.sequence, p.pointIds, p.cellIds);
    pointIds.push_back(p.pointIds);
    cellIds.push_back(p.cellIds);
    counts.push_back(p.sequence.cells.numCells());
  }
  std::string why;
  const PieceMap map = pieces.size() > 1 ? mapFromIds(pointIds, cellIds, counts, why) : PieceMap{};
  std::vector<Sequence> sequences;
  for (std::size_t k = 0; k < pieces.size(); ++k)
  {
    indices.push_back(k);
    points.push_back(pieces[k].sequence.numPoints);
    sequences.push_back(std::move(pieces[k].sequence));
  }
  for (const Sequence& s : sequences)
  {
    cells.push_back(&s.cells);
    blocks.push_back(&s.blocks);
  }
  const PieceMerger merger(map, indices, points, cells, blocks);
  return merger.merge(sequences);
}

namespace
{
/// encodeGivenPieces; `composite` says why composite pieces have no map
/// (empty for pieces that are not composite, or whose ids are the places a
/// split gave them, which keep each leaf together).
EncodeResult encodeNumberedPieces(
  std::vector<GivenPiece> pieces, const EncoderOptions& opt, std::string& why, const std::string& composite)
{
  if (pieces.empty())
    throw Error("There is no piece to encode.");
  std::vector<std::vector<std::uint64_t>> pointIds, cellIds;
  std::vector<std::size_t> cellCounts;
  PieceTotals totals;
  totals.pieces = pieces.size();
  totals.frames = pieces[0].sequence.numFrames;
  std::vector<std::vector<double>> ranges;
  for (GivenPiece& p : pieces)
  {
    p.sequence.validate();
    if (p.sequence.numFrames != totals.frames || p.sequence.times != pieces[0].sequence.times)
      throw Error("The pieces have different time steps: every piece needs the same.");
    if (!composite.empty() && p.sequence.blocks.empty())
      throw Error("Some pieces are composite datasets and others are not: every piece must be the same kind of "
                  "dataset.");
    if (!inIdOrder(p))
      p.sequence = orderedByIds(p.sequence, p.pointIds, p.cellIds);
    pointIds.push_back(p.pointIds);
    cellIds.push_back(p.cellIds);
    cellCounts.push_back(p.sequence.cells.numCells());
    totals.piecePoints += static_cast<double>(p.sequence.numPoints);
    // The data arrays' ranges over every piece (lo, hi per component).
    for (std::size_t i = 0; i < p.sequence.arrays.size(); ++i)
    {
      const std::vector<double> r = componentRanges(p.sequence.arrays[i]);
      if (ranges.size() <= i)
        ranges.push_back(r);
      else if (ranges[i].size() != r.size())
        throw Error("The pieces hold different data arrays: every piece needs the same.");
      else
        for (std::size_t c = 0; c < r.size(); c += 2)
        {
          ranges[i][c] = std::min(ranges[i][c], r[c]);
          ranges[i][c + 1] = std::max(ranges[i][c + 1], r[c + 1]);
        }
    }
  }
  const PieceMap map = pieces.size() > 1 ? mapFromIds(pointIds, cellIds, cellCounts, why) : PieceMap{};
  if (!composite.empty())
    why = composite;
  std::vector<std::uint8_t> mapBytes;
  if (!map.empty())
    writePieceMap(map, mapBytes);
  totals.datasetPoints = map.empty() ? totals.piecePoints : static_cast<double>(map.numPoints);
  totals.outsideBytes = pieces.size() > 1 ? outsideBytes(pieces.size(), mapBytes.size()) : 0;
  // A KG error target counts each point of the merged file once: a point on
  // a cut where the merge takes it from (its first piece), in its errors and
  // in the deviation alike.
  std::vector<std::vector<std::uint8_t>> counted;
  if (opt.control == RateControl::KGError)
  {
    if (!map.empty())
      counted = countedPoints(map.points);
    std::vector<double> means(3 * totals.frames, 0.0);
    double n = 0;
    for (std::size_t k = 0; k < pieces.size(); ++k)
    {
      const std::vector<std::uint8_t>& mask = counted.empty() ? std::vector<std::uint8_t>{} : counted[k];
      const std::vector<double> s = coordinateSums(pieces[k].sequence, mask);
      for (std::size_t i = 0; i < s.size(); ++i)
        means[i] += s[i];
      n += mask.empty() ? static_cast<double>(pieces[k].sequence.numPoints)
                        : static_cast<double>(std::count(mask.begin(), mask.end(), 1));
    }
    for (double& m : means)
      m /= n;
    for (std::size_t k = 0; k < pieces.size(); ++k)
      totals.deviation += deviationSquared(pieces[k].sequence, means, counted.empty() ? std::vector<std::uint8_t>{} : counted[k]);
  }
  std::vector<Sequence> sequences;
  for (GivenPiece& p : pieces)
    sequences.push_back(std::move(p.sequence));
  EncoderOptions po = pieceOptions(absoluteFieldBounds(sequences[0], opt, ranges), totals);
  po.progress = nullptr; // reported piece by piece
  PiecesResult out = encodeEach(sequences, po, opt, std::move(counted));
  out.header.numPoints = static_cast<std::size_t>(totals.datasetPoints);
  out.bytes = out.pieceFiles.size() == 1 ? std::move(out.pieceFiles[0]) : assemblePieces(out.pieceFiles, map);
  checkPiecesRate(static_cast<double>(out.bytes.size()), opt, totals);
  return std::move(static_cast<EncodeResult&>(out));
}
} // namespace

EncodeResult encodeGivenPieces(std::vector<GivenPiece> pieces, const EncoderOptions& opt, std::string& why)
{
  const std::string composite = withoutIdsIfComposite(pieces);
  return encodeNumberedPieces(std::move(pieces), opt, why, composite);
}

EncodeResult encodePieces(const Sequence& seq, const std::vector<std::uint32_t>& cellPiece,
  std::size_t numPieces, const EncoderOptions& opt)
{
  seq.validate();
  // The split's pieces are pieces whose ids are where they lie in `seq`.
  PieceSplit split = splitPieces(seq, cellPiece, numPieces);
  std::vector<GivenPiece> pieces(numPieces);
  for (std::size_t p = 0; p < numPieces; ++p)
  {
    pieces[p].sequence = std::move(split.pieces[p]);
    pieces[p].pointIds = std::move(split.map.points[p]);
    pieces[p].cellIds = std::move(split.map.cells[p]);
  }
  std::string why;
  return encodeNumberedPieces(std::move(pieces), opt, why, {});
}

} // namespace twc
