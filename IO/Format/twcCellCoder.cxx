// SPDX-License-Identifier: BSD-3-Clause
#include "twcCellCoder.h"

#include "twcByteIO.h"
#include "twcMemory.h"

#include <algorithm>
#include <array>
#include <string>

namespace twc
{

// ---------------------------------------------------------------------------
// Adaptive integer binarizations
// ---------------------------------------------------------------------------

void UIntModel::encode(RangeEncoder& rc, std::uint64_t n)
{
  const std::uint64_t v = n + 1;
  int length = 0;
  while ((v >> length) > 1)
  {
    ++length;
  }
  // `length` is now the number of bits below the leading one.
  if (length >= MaxLength)
  {
    throw Error("An integer too large for the connectivity coder was met.");
  }
  for (int i = 0; i < length; ++i)
  {
    rc.encode(Prefix[i], 1);
  }
  rc.encode(Prefix[length], 0);
  for (int b = length - 1; b >= 0; --b)
  {
    const int bit = static_cast<int>((v >> b) & 1);
    if (b == length - 1)
    {
      rc.encode(Top[length], bit);
    }
    else if (b == length - 2)
    {
      rc.encode(Second[length][(v >> (length - 1)) & 1], bit);
    }
    else
    {
      rc.encodeDirect(bit);
    }
  }
}

std::uint64_t UIntModel::decode(RangeDecoder& rd)
{
  int length = 0;
  while (rd.decode(Prefix[length]))
  {
    if (++length >= MaxLength)
    {
      throw Error("The connectivity stream holds an over-long number: the file is corrupt.");
    }
  }
  std::uint64_t v = 1;
  for (int b = length - 1; b >= 0; --b)
  {
    int bit;
    if (b == length - 1)
    {
      bit = rd.decode(Top[length]);
    }
    else if (b == length - 2)
    {
      bit = rd.decode(Second[length][v & 1]);
    }
    else
    {
      bit = rd.decodeDirect();
    }
    v = (v << 1) | static_cast<std::uint64_t>(bit);
  }
  return v - 1;
}

void SIntModel::encode(RangeEncoder& rc, std::int64_t v)
{
  const std::uint64_t magnitude =
    v < 0 ? std::uint64_t(0) - static_cast<std::uint64_t>(v) : static_cast<std::uint64_t>(v);
  Magnitude.encode(rc, magnitude);
  if (v != 0)
  {
    rc.encode(Sign, v < 0 ? 1 : 0);
  }
}

std::int64_t SIntModel::decode(RangeDecoder& rd)
{
  const std::int64_t magnitude = static_cast<std::int64_t>(Magnitude.decode(rd));
  if (magnitude != 0 && rd.decode(Sign))
  {
    return -magnitude;
  }
  return magnitude;
}

void ChoiceModel::encode(RangeEncoder& rc, std::size_t index, std::size_t count)
{
  for (std::size_t i = 0; i + 1 < count; ++i)
  {
    const int more = index > i ? 1 : 0;
    rc.encode(Stop[std::min<std::size_t>(i, Positions - 1)], more);
    if (!more)
    {
      return;
    }
  }
}

std::size_t ChoiceModel::decode(RangeDecoder& rd, std::size_t count)
{
  if (count == 0)
  {
    throw Error("The connectivity stream chooses among no candidates: the file is corrupt.");
  }
  std::size_t i = 0;
  while (i + 1 < count && rd.decode(Stop[std::min<std::size_t>(i, Positions - 1)]))
  {
    ++i;
  }
  return i;
}

// ---------------------------------------------------------------------------
// The general cell coder
// ---------------------------------------------------------------------------

namespace
{

/// No more cells or point ids than this in one stream (as the zstd coder).
constexpr std::uint64_t MaxCellValues = std::uint64_t(1) << 34;
/// Recently used points kept for prediction, most recent first.
constexpr std::size_t CacheSize = 32;
/// Corners beyond this share their models (no common cell has more).
constexpr std::size_t CornerClasses = 8;

/// The number of points of a VTK cell type whose size is fixed, else 0.
std::size_t canonicalSize(std::uint8_t type)
{
  switch (type)
  {
    case 1: return 1;   // vertex
    case 3: return 2;   // line
    case 5: return 3;   // triangle
    case 8: return 4;   // pixel
    case 9: return 4;   // quad
    case 10: return 4;  // tetra
    case 11: return 8;  // voxel
    case 12: return 8;  // hexahedron
    case 13: return 6;  // wedge
    case 14: return 5;  // pyramid
    case 15: return 10; // pentagonal prism
    case 16: return 12; // hexagonal prism
    case 21: return 3;  // quadratic edge
    case 22: return 6;  // quadratic triangle
    case 23: return 8;  // quadratic quad
    case 24: return 10; // quadratic tetra
    case 25: return 20; // quadratic hexahedron
    case 26: return 15; // quadratic wedge
    case 27: return 13; // quadratic pyramid
    default: return 0;
  }
}

/// How one point id is predicted. The encoder takes the first that holds, in
/// this order; each is tried only where the decoder can form it too.
enum Mode : std::uint8_t
{
  Translate = 0, ///< corner j of the previous cell, moved as this cell's corner 0 moved
  Fresh = 1,     ///< the smallest id not met yet (ids numbered in first-use order)
  Adjacent = 2,  ///< a neighbour of the previous id of the cell in the last cell that used it
  Recent = 3,    ///< an id among the CacheSize most recently used
  Explicit = 4,  ///< a signed difference to the previous id of the cell
};
constexpr int Modes = 5;

/// For each point, its neighbours in the last cell that used it (the ids
/// before and after it there): a cell that shares an edge with an earlier
/// one names the second point of the edge from the first. A direct-mapped
/// table of at most 2^20 entries tagged with the id, so that memory stays
/// bounded whatever a stream declares; a collision only loses a prediction.
class NeighbourTable
{
public:
  explicit NeighbourTable(std::size_t numPoints)
  {
    std::size_t n = 1;
    while (n < numPoints && n < (std::size_t(1) << 20))
    {
      n <<= 1;
    }
    Entries.assign(n, { -1, -1, -1 });
  }
  /// The neighbours before and after `id`, -1 where unknown.
  std::array<std::int64_t, 2> of(std::int64_t id) const
  {
    const auto& e = Entries[static_cast<std::size_t>(id) & (Entries.size() - 1)];
    return e[0] == id ? std::array<std::int64_t, 2>{ e[1], e[2] } : std::array<std::int64_t, 2>{ -1, -1 };
  }
  void set(std::int64_t id, std::int64_t before, std::int64_t after)
  {
    Entries[static_cast<std::size_t>(id) & (Entries.size() - 1)] = { id, before, after };
  }

private:
  std::vector<std::array<std::int64_t, 3>> Entries;
};

std::size_t cornerClass(std::size_t j);

/// The state both sides keep, the models, and the coding of one point id,
/// in one place so that the encoder and the decoder cannot drift apart.
struct CellContext
{
  std::size_t numPoints = 0;
  // Previous cell: its ids, and the step its corner 0 made from the one before.
  std::vector<std::int64_t> previous;
  std::int64_t stride = 1;
  std::array<std::uint8_t, CornerClasses> previousMode{};
  std::int64_t maxSeen = -1;
  std::vector<std::int64_t> cache; // most recent first, distinct ids
  NeighbourTable neighbours;
  std::uint8_t previousType = 5;
  std::array<std::uint64_t, 256> lastSize{};

  BitModel sameType;
  std::array<BitModel, 256> typeTree;
  std::array<BitModel, 256> sameSize;
  UIntModel size;
  BitModel mode[CornerClasses][Modes][Modes - 1];
  BitModel after[CornerClasses];
  UIntModel recent[2];
  SIntModel delta[2];

  explicit CellContext(std::size_t n)
    : numPoints(n)
    , neighbours(n)
  {
    for (int t = 0; t < 256; ++t)
    {
      lastSize[t] = canonicalSize(static_cast<std::uint8_t>(t));
    }
    cache.reserve(CacheSize + 1);
  }

  bool inRange(std::int64_t id) const { return id >= 0 && id < static_cast<std::int64_t>(numPoints); }

  /// The Translate prediction of corner j of the cell whose corner 0 is
  /// `first` (when j > 0), or -1 when there is none.
  std::int64_t translated(std::size_t j, std::int64_t first) const
  {
    if (j >= previous.size())
    {
      return -1;
    }
    const std::int64_t p = j == 0 ? previous[0] + stride : previous[j] + (first - previous[0]);
    return inRange(p) ? p : -1;
  }

  /// Codes ids[j] (ids[0..j) are known to the decoder); returns its mode.
  std::uint8_t encodeId(RangeEncoder& rc, const std::int64_t* ids, std::size_t j)
  {
    const std::int64_t id = ids[j];
    BitModel* m = mode[cornerClass(j)][previousMode[cornerClass(j)]];
    const std::int64_t t = translated(j, j > 0 ? ids[0] : 0);
    const std::int64_t fresh = maxSeen + 1;
    const auto near = j > 0 ? neighbours.of(ids[j - 1]) : std::array<std::int64_t, 2>{ -1, -1 };
    const bool adjacent = near[0] >= 0 || near[1] >= 0;
    const auto hit = std::find(cache.begin(), cache.end(), id);
    std::uint8_t chosen = Explicit;
    if (t >= 0 && id == t)
      chosen = Translate;
    else if (inRange(fresh) && id == fresh)
      chosen = Fresh;
    else if (adjacent && (id == near[0] || id == near[1]))
      chosen = Adjacent;
    else if (hit != cache.end())
      chosen = Recent;
    if (t >= 0)
      rc.encode(m[0], chosen != Translate);
    if (chosen > Translate && inRange(fresh))
      rc.encode(m[1], chosen != Fresh);
    if (chosen > Fresh && adjacent)
      rc.encode(m[2], chosen != Adjacent);
    if (chosen > Adjacent && !cache.empty())
      rc.encode(m[3], chosen != Recent);
    if (chosen == Adjacent && near[0] >= 0 && near[1] >= 0 && near[0] != near[1])
    {
      rc.encode(after[cornerClass(j)], id == near[1] && id != near[0]);
    }
    else if (chosen == Recent)
    {
      recent[j > 0].encode(rc, static_cast<std::uint64_t>(hit - cache.begin()));
    }
    else if (chosen == Explicit)
    {
      delta[j > 0].encode(rc, id - reference(ids, j));
    }
    use(id);
    return chosen;
  }
  /// The inverse: decodes ids[j]; throws twc::Error on an impossible id.
  std::uint8_t decodeId(RangeDecoder& rd, std::int64_t* ids, std::size_t j)
  {
    BitModel* m = mode[cornerClass(j)][previousMode[cornerClass(j)]];
    const std::int64_t t = translated(j, j > 0 ? ids[0] : 0);
    const std::int64_t fresh = maxSeen + 1;
    const auto near = j > 0 ? neighbours.of(ids[j - 1]) : std::array<std::int64_t, 2>{ -1, -1 };
    const bool adjacent = near[0] >= 0 || near[1] >= 0;
    std::uint8_t chosen = Explicit;
    if (t >= 0 && !rd.decode(m[0]))
      chosen = Translate;
    else if (inRange(fresh) && !rd.decode(m[1]))
      chosen = Fresh;
    else if (adjacent && !rd.decode(m[2]))
      chosen = Adjacent;
    else if (!cache.empty() && !rd.decode(m[3]))
      chosen = Recent;
    std::int64_t id;
    switch (chosen)
    {
      case Translate:
        id = t;
        break;
      case Fresh:
        id = fresh;
        break;
      case Adjacent:
        if (near[0] >= 0 && near[1] >= 0 && near[0] != near[1])
          id = rd.decode(after[cornerClass(j)]) ? near[1] : near[0];
        else
          id = near[0] >= 0 ? near[0] : near[1];
        break;
      case Recent:
      {
        const std::uint64_t index = recent[j > 0].decode(rd);
        if (index >= cache.size())
        {
          throw Error("The cell connectivity stream refers to a point it has not used: the file is corrupt.");
        }
        id = cache[static_cast<std::size_t>(index)];
        break;
      }
      default:
        id = reference(ids, j) + delta[j > 0].decode(rd);
        if (!inRange(id))
        {
          throw Error("The cell connectivity stream holds a point id out of range: the file is corrupt.");
        }
    }
    ids[j] = id;
    use(id);
    return chosen;
  }

  /// What an explicit id is the difference to: the previous id of the cell,
  /// or for corner 0 the previous cell's corner 0.
  std::int64_t reference(const std::int64_t* ids, std::size_t j) const
  {
    return j > 0 ? ids[j - 1] : (previous.empty() ? 0 : previous[0]);
  }

  void use(std::int64_t id)
  {
    maxSeen = std::max(maxSeen, id);
    auto it = std::find(cache.begin(), cache.end(), id);
    if (it != cache.end())
    {
      std::rotate(cache.begin(), it, it + 1);
      return;
    }
    cache.insert(cache.begin(), id);
    if (cache.size() > CacheSize)
    {
      cache.pop_back();
    }
  }
  void endCell(const std::int64_t* ids, std::size_t k, const std::uint8_t* modes)
  {
    if (!previous.empty() && k > 0)
    {
      stride = ids[0] - previous[0];
    }
    previous.assign(ids, ids + k);
    for (std::size_t j = 0; j < CornerClasses; ++j)
    {
      previousMode[j] = j < k ? modes[j] : std::uint8_t(Explicit);
    }
    for (std::size_t j = 0; j < k; ++j)
    {
      neighbours.set(ids[j], ids[(j + k - 1) % k], ids[(j + 1) % k]);
    }
  }
};

std::size_t cornerClass(std::size_t j)
{
  return std::min(j, CornerClasses - 1);
}

} // namespace

CellCodingCost encodeCells(const CellArray& cells, std::size_t numPoints, std::vector<std::uint8_t>& out)
{
  cells.validate(numPoints);
  CellCodingCost cost;
  const std::size_t start = out.size();
  ByteWriter w(out);
  w.varint(cells.numCells());
  w.varint(cells.connectivity.size());
  w.varint(numPoints);

  std::vector<std::uint8_t> stream;
  RangeEncoder rc(stream);
  CellContext cx(numPoints);
  std::vector<std::uint8_t> modes;
  for (std::size_t c = 0; c < cells.numCells(); ++c)
  {
    const std::uint8_t type = cells.types[c];
    rc.encode(cx.sameType, type == cx.previousType ? 0 : 1);
    if (type != cx.previousType)
    {
      // The 8 bits of the type, high first, down a binary tree of models.
      unsigned node = 1;
      for (int b = 7; b >= 0; --b)
      {
        const int bit = (type >> b) & 1;
        rc.encode(cx.typeTree[node], bit);
        node = (node << 1) | static_cast<unsigned>(bit);
      }
      cx.previousType = type;
    }
    const std::int64_t* ids = cells.connectivity.data() + cells.offsets[c];
    const std::size_t k = static_cast<std::size_t>(cells.offsets[c + 1] - cells.offsets[c]);
    rc.encode(cx.sameSize[type], k == cx.lastSize[type] ? 0 : 1);
    if (k != cx.lastSize[type])
    {
      cx.size.encode(rc, k);
      cx.lastSize[type] = k;
    }
    modes.assign(k, Explicit);
    for (std::size_t j = 0; j < k; ++j)
    {
      modes[j] = cx.encodeId(rc, ids, j);
    }
    cx.endCell(ids, k, modes.data());
  }
  rc.finish();
  // The stream's own length, so that trailing bytes are recognised as damage.
  w.varint(stream.size());
  cost.headerBytes = out.size() - start;
  w.bytes(stream.data(), stream.size());
  cost.streamBytes = stream.size();
  return cost;
}

CellArray decodeCells(
  const std::uint8_t* data, std::size_t size, std::size_t numPoints, std::uint64_t memoryLimit)
{
  ByteReader r(data, size, "cell connectivity stream");
  const std::uint64_t numCells = r.varint();
  const std::uint64_t numIds = r.varint();
  const std::uint64_t declaredPoints = r.varint();
  if (declaredPoints != numPoints)
  {
    throw Error("The cell connectivity stream was written for " + std::to_string(declaredPoints) +
      " points, not " + std::to_string(numPoints) + ": the file is corrupt.");
  }
  if (r.varint() != r.remaining())
  {
    throw Error("The cell connectivity stream does not have the length it declares: the file is truncated or corrupt.");
  }
  // Every cell takes at least two binary decisions (type and size) and every
  // id at least one: a stream of n bytes cannot hold more than that bound.
  const double maxDecisions = 8.0 * (double(r.remaining()) + 2.0) / MinBitsPerDecision;
  if (numCells > MaxCellValues || numIds > MaxCellValues ||
    2.0 * double(numCells) + double(numIds) > maxDecisions)
  {
    throw Error("The cell connectivity stream declares more cells than it can hold: the file is corrupt.");
  }
  // The bound above still lets a stream of n bytes declare about 2600 n ids
  // (the models can make a decision nearly free): a 100 kB stream could
  // have the cells below take gigabytes before a single id is decoded. A
  // type and an offset per cell, an id per id, and the neighbour table.
  checkAllocation(9.0 * double(numCells) + 8.0 * double(numIds) +
      24.0 * double(std::min<std::size_t>(numPoints, std::size_t(1) << 20)),
    "Decoding the cells", memoryLimit,
    std::to_string(numCells) + " cells with " + std::to_string(numIds) + " point ids");
  RangeDecoder rd(data + r.position(), r.remaining());
  CellContext cx(numPoints);
  CellArray cells;
  cells.types.resize(numCells);
  cells.offsets.resize(numCells + 1);
  cells.offsets[0] = 0;
  cells.connectivity.resize(numIds);
  std::vector<std::uint8_t> modes;
  std::uint64_t used = 0;
  for (std::uint64_t c = 0; c < numCells; ++c)
  {
    if (rd.decode(cx.sameType))
    {
      unsigned node = 1;
      for (int b = 7; b >= 0; --b)
      {
        node = (node << 1) | static_cast<unsigned>(rd.decode(cx.typeTree[node]));
      }
      cx.previousType = static_cast<std::uint8_t>(node & 0xFF);
    }
    const std::uint8_t type = cx.previousType;
    cells.types[c] = type;
    if (rd.decode(cx.sameSize[type]))
    {
      cx.lastSize[type] = cx.size.decode(rd);
    }
    const std::uint64_t k = cx.lastSize[type];
    if (k > numIds - used)
    {
      throw Error("The cell connectivity stream holds more point ids than it declares: the file is corrupt.");
    }
    std::int64_t* ids = cells.connectivity.data() + used;
    modes.assign(k, Explicit);
    for (std::size_t j = 0; j < k; ++j)
    {
      modes[j] = cx.decodeId(rd, ids, j);
    }
    cx.endCell(ids, k, modes.data());
    used += k;
    cells.offsets[c + 1] = static_cast<std::int64_t>(used);
    if (rd.overrun())
    {
      throw Error("The cell connectivity stream ends early: the file is truncated or corrupt.");
    }
  }
  if (used != numIds)
  {
    throw Error("The cell sizes in the cell connectivity stream do not add up: the file is corrupt.");
  }
  return cells;
}

std::vector<std::int64_t> firstUseOrder(const CellArray& cells, std::size_t numPoints)
{
  cells.validate(numPoints);
  std::vector<std::int64_t> order;
  order.reserve(numPoints);
  std::vector<std::uint8_t> met(numPoints, 0);
  for (std::int64_t id : cells.connectivity)
  {
    if (!met[id])
    {
      met[id] = 1;
      order.push_back(id);
    }
  }
  for (std::size_t v = 0; v < numPoints; ++v)
  {
    if (!met[v])
    {
      order.push_back(static_cast<std::int64_t>(v));
    }
  }
  return order;
}

} // namespace twc
