// SPDX-License-Identifier: BSD-3-Clause
#include "twcValenceCoder.h"

#include "twcByteIO.h"
#include "twcCellCoder.h"
#include "twcMemory.h"
#include "twcRangeCoder.h"

#include <algorithm>
#include <array>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace twc
{

namespace
{

using u32 = std::uint32_t;
using u64 = std::uint64_t;
constexpr u32 None = ~u32(0);

/// VTK cell types the coder takes.
constexpr std::uint8_t VtkTriangle = 5;
constexpr std::uint8_t VtkPolygon = 7;
constexpr std::uint8_t VtkQuad = 9;

/// The coder keeps indices in 32 bits: no more fan triangles than this.
constexpr std::size_t MaxFaces = std::size_t(1) << 30;

// Half-edge h = 3 f + i runs from corner i of face f to corner i + 1.
inline u32 nextHe(u32 h) { return h % 3 == 2 ? h - 2 : h + 1; }
inline u32 prevHe(u32 h) { return h % 3 == 0 ? h + 2 : h - 1; }

inline u64 edgeKey(u64 a, u64 b) { return a < b ? (a << 32) | b : (b << 32) | a; }

std::string cellTypeName(std::uint8_t type)
{
  switch (type)
  {
    case 1: return "vertex";
    case 2: return "poly-vertex";
    case 3: return "line";
    case 4: return "poly-line";
    case 6: return "triangle strip";
    case 8: return "pixel";
    case 10: return "tetrahedron";
    case 11: return "voxel";
    case 12: return "hexahedron";
    case 13: return "wedge";
    case 14: return "pyramid";
    default: return "cell of VTK type " + std::to_string(type);
  }
}

/// Union-find with path halving, over a dense index range.
struct DisjointSets
{
  std::vector<u32> parent;
  explicit DisjointSets(std::size_t n)
    : parent(n)
  {
    std::iota(parent.begin(), parent.end(), u32(0));
  }
  u32 find(u32 x)
  {
    while (parent[x] != x)
    {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  }
  void unite(u32 a, u32 b)
  {
    a = find(a);
    b = find(b);
    if (a != b)
    {
      parent[std::max(a, b)] = std::min(a, b);
    }
  }
};

// ===========================================================================
// Preparation: from cells to the closed, oriented, simplicial manifold that
// the traversal codes, with the repairs and what undoes them.
// ===========================================================================

/// The coded surface. Faces [0, numRealFaces) are the fan triangles of the
/// cells in cell order, oriented so that neighbours agree; dummy faces (one
/// per boundary edge, around one dummy vertex per boundary loop) follow.
/// Vertices [0, numRealVertices) are the fans of the points (a point used by
/// k separate fans gives k vertices); dummies follow.
struct Prepared
{
  ValenceAnalysis analysis;
  std::vector<u32> corner; ///< 3 per face
  std::vector<u32> twin;   ///< per half-edge; every half-edge has one once closed
  u32 numRealFaces = 0;
  u32 numRealVertices = 0;
  u32 numDummies = 0;
  std::vector<std::int64_t> pointOf; ///< per real vertex, the point it is a fan of
  std::vector<u32> faceCell;         ///< per real face
  std::vector<u32> faceFan;          ///< per real face: j of the fan triangle (v0, v_j+1, v_j+2)
  std::vector<u32> cellFace;         ///< per cell, its fan triangle j = 0
  std::vector<std::uint8_t> cellFlip;
};

Prepared notApplicable(Prepared p, std::string why)
{
  p.analysis.applicable = false;
  p.analysis.reason = std::move(why);
  return p;
}

/// Half-edges grouped by undirected edge: order[] sorted by key, groups as
/// [start[g], start[g+1]).
struct EdgeGroups
{
  std::vector<std::pair<u64, u32>> byKey; // (edge key, half-edge)
  std::vector<u32> start;

  EdgeGroups(const std::vector<u32>& corner)
  {
    const u32 numHe = static_cast<u32>(corner.size());
    byKey.resize(numHe);
    for (u32 h = 0; h < numHe; ++h)
    {
      byKey[h] = { edgeKey(corner[h], corner[nextHe(h)]), h };
    }
    std::sort(byKey.begin(), byKey.end());
    for (u32 i = 0; i < numHe; ++i)
    {
      if (i == 0 || byKey[i].first != byKey[i - 1].first)
      {
        start.push_back(i);
      }
    }
    start.push_back(numHe);
  }
  std::size_t size() const { return start.size() - 1; }
  u32 count(std::size_t g) const { return start[g + 1] - start[g]; }
  u32 he(std::size_t g, u32 i) const { return byKey[start[g] + i].second; }
};

Prepared prepare(const CellArray& cells, std::size_t numPoints)
{
  cells.validate(numPoints);
  Prepared p;
  ValenceAnalysis& a = p.analysis;
  a.numCells = cells.numCells();
  if (cells.numCells() == 0)
  {
    return notApplicable(std::move(p), "There are no cells.");
  }
  if (numPoints > (std::size_t(1) << 31))
  {
    return notApplicable(std::move(p), "The valence coder takes at most 2^31 points.");
  }

  // Cell kinds, sizes and repeated points; the fan triangles.
  std::size_t numFaces = 0;
  for (std::size_t c = 0; c < cells.numCells(); ++c)
  {
    const std::uint8_t type = cells.types[c];
    const std::size_t k = static_cast<std::size_t>(cells.offsets[c + 1] - cells.offsets[c]);
    if (type != VtkTriangle && type != VtkQuad && type != VtkPolygon)
    {
      return notApplicable(std::move(p), "Cell " + std::to_string(c) + " is a " + cellTypeName(type) +
          ": the valence coder takes triangles, quads and polygons only.");
    }
    if ((type == VtkTriangle && k != 3) || (type == VtkQuad && k != 4) || k < 3)
    {
      return notApplicable(std::move(p), "Cell " + std::to_string(c) + " has " + std::to_string(k) +
          " points, which its type does not allow.");
    }
    const std::int64_t* ids = cells.connectivity.data() + cells.offsets[c];
    std::vector<std::int64_t> sorted(ids, ids + k);
    std::sort(sorted.begin(), sorted.end());
    if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end())
    {
      return notApplicable(std::move(p), "Cell " + std::to_string(c) +
          " uses a point twice (a degenerate face): the valence coder needs proper faces.");
    }
    numFaces += k - 2;
    if (numFaces > MaxFaces)
    {
      return notApplicable(std::move(p), "The mesh has more than 2^30 faces, more than the valence coder takes.");
    }
  }
  a.numFaces = numFaces;
  const u32 numF = static_cast<u32>(numFaces);
  // Unoriented fans (v0, v_j+1, v_j+2): corners in original point ids.
  std::vector<u32> fan(3 * std::size_t(numF));
  p.faceCell.resize(numF);
  p.faceFan.resize(numF);
  p.cellFace.resize(cells.numCells());
  {
    u32 f = 0;
    for (std::size_t c = 0; c < cells.numCells(); ++c)
    {
      const std::int64_t* ids = cells.connectivity.data() + cells.offsets[c];
      const std::size_t k = static_cast<std::size_t>(cells.offsets[c + 1] - cells.offsets[c]);
      p.cellFace[c] = f;
      for (std::size_t j = 0; j + 2 < k; ++j, ++f)
      {
        fan[3 * f] = static_cast<u32>(ids[0]);
        fan[3 * f + 1] = static_cast<u32>(ids[j + 1]);
        fan[3 * f + 2] = static_cast<u32>(ids[j + 2]);
        p.faceCell[f] = static_cast<u32>(c);
        p.faceFan[f] = static_cast<u32>(j);
      }
    }
  }
  std::vector<std::uint8_t> used(numPoints, 0);
  for (u32 v : fan)
  {
    used[v] = 1;
  }
  a.numUsedPoints = static_cast<std::size_t>(std::count(used.begin(), used.end(), 1));
  a.numIsolatedPoints = numPoints - a.numUsedPoints;

  // Two faces on the same three points cannot both be coded by valences.
  {
    std::vector<std::array<u32, 3>> sets(numF);
    for (u32 f = 0; f < numF; ++f)
    {
      sets[f] = { fan[3 * f], fan[3 * f + 1], fan[3 * f + 2] };
      std::sort(sets[f].begin(), sets[f].end());
    }
    std::sort(sets.begin(), sets.end());
    const auto dup = std::adjacent_find(sets.begin(), sets.end());
    if (dup != sets.end())
    {
      return notApplicable(std::move(p), "Two faces use the same points " + std::to_string((*dup)[0]) + ", " +
          std::to_string((*dup)[1]) + " and " + std::to_string((*dup)[2]) +
          " (duplicate faces): the valence coder needs distinct faces.");
    }
  }

  // Orientation: flip whole cells so that the two faces of each manifold
  // edge run it in opposite directions; where no flip can (a Moebius band, or
  // a cycle of contradicting neighbours) the edge becomes a cut.
  {
    const EdgeGroups groups(fan);
    struct Link
    {
      u32 other;
      std::uint8_t sameDirection;
    };
    std::vector<std::vector<Link>> links(cells.numCells());
    for (std::size_t g = 0; g < groups.size(); ++g)
    {
      if (groups.count(g) > 2)
      {
        ++a.nonManifoldEdges;
        continue;
      }
      if (groups.count(g) != 2)
      {
        continue;
      }
      const u32 h1 = groups.he(g, 0), h2 = groups.he(g, 1);
      const u32 c1 = p.faceCell[h1 / 3], c2 = p.faceCell[h2 / 3];
      if (c1 == c2)
      {
        continue; // a diagonal of a polygon fan: opposite by construction
      }
      const std::uint8_t same = fan[h1] == fan[h2] ? 1 : 0;
      links[c1].push_back({ c2, same });
      links[c2].push_back({ c1, same });
    }
    p.cellFlip.assign(cells.numCells(), 0);
    std::vector<std::uint8_t> assigned(cells.numCells(), 0);
    std::vector<u32> component;
    for (u32 seed = 0; seed < cells.numCells(); ++seed)
    {
      if (assigned[seed])
      {
        continue;
      }
      component.assign(1, seed);
      assigned[seed] = 1;
      std::size_t flipped = 0;
      for (std::size_t i = 0; i < component.size(); ++i)
      {
        const u32 c = component[i];
        for (const Link& l : links[c])
        {
          const std::uint8_t want = p.cellFlip[c] ^ l.sameDirection;
          if (!assigned[l.other])
          {
            assigned[l.other] = 1;
            p.cellFlip[l.other] = want;
            flipped += want;
            component.push_back(l.other);
          }
          else if (p.cellFlip[l.other] != want && c < l.other)
          {
            ++a.orientationCuts; // counted once per edge, from its lower cell
          }
        }
      }
      // Keep the orientation most of the component has: fewer flips to store.
      if (2 * flipped > component.size())
      {
        for (u32 c : component)
        {
          p.cellFlip[c] ^= 1;
        }
      }
    }
    a.flippedCells = static_cast<std::size_t>(std::count(p.cellFlip.begin(), p.cellFlip.end(), 1));
  }

  // Oriented faces; pair the half-edges of every edge with exactly two faces
  // running it in opposite directions. The others (boundary edges, the edges
  // of more than two faces, the orientation cuts) stay unpaired.
  std::vector<u32> oriented(fan);
  for (u32 f = 0; f < numF; ++f)
  {
    if (p.cellFlip[p.faceCell[f]])
    {
      std::swap(oriented[3 * f + 1], oriented[3 * f + 2]);
    }
  }
  std::vector<u32> twin(3 * std::size_t(numF), None);
  {
    const EdgeGroups groups(oriented);
    for (std::size_t g = 0; g < groups.size(); ++g)
    {
      if (groups.count(g) != 2)
      {
        continue;
      }
      const u32 h1 = groups.he(g, 0), h2 = groups.he(g, 1);
      if (oriented[h1] != oriented[h2])
      {
        twin[h1] = h2;
        twin[h2] = h1;
      }
    }
  }
  for (std::size_t c = 0; c < cells.numCells(); ++c)
  {
    // The diagonals (v0, v_j+2) between consecutive fan triangles.
    const u32 first = p.cellFace[c];
    const u32 last = c + 1 < cells.numCells() ? p.cellFace[c + 1] : numF;
    for (u32 f = first; f + 1 < last; ++f)
    {
      const u32 h = p.cellFlip[c] ? 3 * f : 3 * f + 2; // the half-edge on (v0, v_j+2)
      if (twin[h] == None || twin[h] / 3 != f + 1)
      {
        return notApplicable(std::move(p), "A diagonal of polygon cell " + std::to_string(c) +
            " is also an edge of other faces: the valence coder cannot split it into triangles.");
      }
    }
  }

  // Vertices: the corners of a point linked across paired edges form its
  // fans; each fan is one vertex of the coded surface (a point where several
  // fans meet, not a manifold vertex, is duplicated).
  DisjointSets fans(3 * std::size_t(numF));
  for (u32 h = 0; h < 3 * numF; ++h)
  {
    const u32 t = twin[h];
    if (t != None && h < t)
    {
      fans.unite(h, nextHe(t)); // the corners at the origin of h
      fans.unite(nextHe(h), t); // the corners at its target
    }
  }
  std::vector<u32> vertexOfRoot(3 * std::size_t(numF), None);
  p.corner.resize(3 * std::size_t(numF));
  for (u32 h = 0; h < 3 * numF; ++h)
  {
    const u32 root = fans.find(h);
    if (vertexOfRoot[root] == None)
    {
      vertexOfRoot[root] = static_cast<u32>(p.pointOf.size());
      p.pointOf.push_back(oriented[h]);
    }
    p.corner[h] = vertexOfRoot[root];
  }
  p.numRealFaces = numF;
  p.numRealVertices = static_cast<u32>(p.pointOf.size());
  a.duplicatedPoints = p.pointOf.size() - a.numUsedPoints;

  // Two different edges between the same two vertices (left by a cut whose
  // ends were not separated) would make valences ambiguous.
  {
    std::vector<u64> keys;
    keys.reserve(3 * std::size_t(numF));
    for (u32 h = 0; h < 3 * numF; ++h)
    {
      if (twin[h] == None || h < twin[h])
      {
        keys.push_back(edgeKey(p.corner[h], p.corner[nextHe(h)]));
      }
    }
    std::sort(keys.begin(), keys.end());
    const auto dup = std::adjacent_find(keys.begin(), keys.end());
    if (dup != keys.end())
    {
      // The words first: the order in which a call evaluates its arguments
      // is unspecified, and moving p into notApplicable may come first.
      std::string why = "After the repairs, points " + std::to_string(p.pointOf[*dup >> 32]) + " and " +
        std::to_string(p.pointOf[*dup & 0xFFFFFFFFu]) +
        " are still joined by two different edges: the valence coder cannot take this mesh.";
      return notApplicable(std::move(p), std::move(why));
    }
  }

  // Boundary loops. A fan is a disk or a sector, so a vertex has at most one
  // unpaired half-edge leaving it and the loops are simple; and as no two
  // edges join the same two vertices, every loop has three edges or more,
  // which a dummy vertex closes into a proper fan.
  std::vector<u32> boundaryOut(p.numRealVertices, None);
  for (u32 h = 0; h < 3 * numF; ++h)
  {
    if (twin[h] == None)
    {
      boundaryOut[p.corner[h]] = h;
    }
  }
  std::vector<std::vector<u32>> loops;
  {
    std::vector<std::uint8_t> done(3 * std::size_t(numF), 0);
    for (u32 h = 0; h < 3 * numF; ++h)
    {
      if (twin[h] != None || done[h])
      {
        continue;
      }
      std::vector<u32> loop;
      for (u32 g = h; !done[g]; g = boundaryOut[p.corner[nextHe(g)]])
      {
        done[g] = 1;
        loop.push_back(g);
      }
      loops.push_back(std::move(loop));
    }
  }
  a.boundaryLoops = loops.size();

  // Components of the repaired surface.
  {
    DisjointSets parts(numF);
    for (u32 h = 0; h < 3 * numF; ++h)
    {
      if (twin[h] != None)
      {
        parts.unite(h / 3, twin[h] / 3);
      }
    }
    for (u32 f = 0; f < numF; ++f)
    {
      a.components += parts.find(f) == f;
    }
  }

  // Close every boundary loop with a dummy vertex d: boundary half-edge
  // u -> v gets the face (v, u, d), whose half-edge v -> u is its twin.
  std::size_t numDummyFaces = 0;
  for (const auto& loop : loops)
  {
    numDummyFaces += loop.size();
  }
  if (numFaces + numDummyFaces > MaxFaces)
  {
    return notApplicable(std::move(p), "The mesh has more than 2^30 faces, more than the valence coder takes.");
  }
  p.numDummies = static_cast<u32>(loops.size());
  p.corner.resize(3 * (numFaces + numDummyFaces));
  twin.resize(3 * (numFaces + numDummyFaces), None);
  u32 f = numF;
  for (std::size_t l = 0; l < loops.size(); ++l)
  {
    const u32 d = p.numRealVertices + static_cast<u32>(l);
    const u32 first = f;
    const u32 n = static_cast<u32>(loops[l].size());
    for (u32 i = 0; i < n; ++i, ++f)
    {
      const u32 h = loops[l][i];
      p.corner[3 * f] = p.corner[nextHe(h)];
      p.corner[3 * f + 1] = p.corner[h];
      p.corner[3 * f + 2] = d;
      twin[3 * f] = h;
      twin[h] = 3 * f;
      // (d -> v) here pairs with (v -> d) in the face of the next boundary edge.
      const u32 next = first + (i + 1) % n;
      twin[3 * f + 2] = 3 * next + 1;
      twin[3 * next + 1] = 3 * f + 2;
    }
  }
  p.twin = std::move(twin);
  a.applicable = true;
  return p;
}

// ===========================================================================
// The Touma-Gotsman traversal, encoder and decoder side by side.
//
// Active lists are cycles of slots (a vertex can be in several: a SPLIT or a
// MERGE puts the vertex it meets in two). The focus F, with successor N and
// predecessor P on the current list, conquers the face T beyond its boundary
// edge F -> N; T's third vertex w is:
//   - P's vertex, when F's wedge holds T only: F leaves the list;
//   - the successor of N, when N's wedge holds T only: N leaves the list;
//   - a new vertex: ADD (its valence), inserted between F and N;
//   - a vertex of the current list: SPLIT (its offset), which cuts the list
//     in two; one is put aside on a stack;
//   - a vertex of a list put aside: MERGE (the list and the offset), which
//     joins the two lists (each merge adds a handle: genus > 0).
// The first two cases cost nothing when the decoder can tell them from the
// valences: a vertex all of whose edges are known (free degree 0) has only
// one face left, so its wedge is T; a vertex with free edges and a single
// slot has more. Only a vertex in several slots needs a bit. When the list
// is 3 slots long and F's wedge holds T only, T closes the list, and the
// next list is taken from the stack.
// ===========================================================================

struct ValenceModels
{
  // Valences are coded around the regular 6: "is it 6", "is it less", then
  // unary away from 6 (a model per step) and an Exp-Golomb escape from 15 on.
  // The first two decisions carry most of the information and take the
  // previous valence (3 to 9 and above) as context; more contexts only slow
  // the learning down on meshes of a few thousand vertices.
  static constexpr int Contexts = 7;
  BitModel regular[Contexts];
  BitModel below[Contexts];
  BitModel down[2]; ///< 5, 4 (else 3)
  BitModel up[8];   ///< 7 to 14
  UIntModel far;
  u32 previousValence = 6;

  BitModel dummy;
  BitModel single[2]; ///< F's wedge holds T only; N's wedge holds T only
  BitModel add[2];    ///< the symbol is an ADD, given whether the previous one was
  BitModel merge;     ///< a MERGE rather than a SPLIT
  BitModel backward[2];
  UIntModel splitOffset;
  UIntModel mergeList;
  UIntModel mergeOffset;
  int previousAdd = 1;

  int context() const { return static_cast<int>(std::min<u32>(previousValence, 9) - 3); }

  void encodeValence(RangeEncoder& rc, u32 d)
  {
    const int c = context();
    previousValence = std::min<u32>(d, 15);
    rc.encode(regular[c], d == 6 ? 0 : 1);
    if (d == 6)
    {
      return;
    }
    rc.encode(below[c], d < 6 ? 1 : 0);
    if (d < 6)
    {
      for (u32 v = 5; v > 3; --v)
      {
        rc.encode(down[5 - v], d == v ? 0 : 1);
        if (d == v)
        {
          return;
        }
      }
      return;
    }
    for (u32 v = 7; v < 15; ++v)
    {
      rc.encode(up[v - 7], d == v ? 0 : 1);
      if (d == v)
      {
        return;
      }
    }
    far.encode(rc, d - 15);
  }
  std::uint64_t decodeValence(RangeDecoder& rd)
  {
    const int c = context();
    std::uint64_t d = 6;
    if (rd.decode(regular[c]))
    {
      if (rd.decode(below[c]))
      {
        for (d = 5; d > 3 && rd.decode(down[5 - d]); --d)
        {
        }
      }
      else
      {
        for (d = 7; d < 15 && rd.decode(up[d - 7]); ++d)
        {
        }
        if (d == 15)
        {
          d += far.decode(rd);
        }
      }
    }
    previousValence = static_cast<u32>(std::min<std::uint64_t>(d, 15));
    return d;
  }
};

/// A slot of an active list. `list` and `out` (the boundary half-edge F -> N)
/// are the encoder's: the decoder has no half-edges.
struct Slot
{
  u32 vertex;
  u32 prev;
  u32 next;
  u32 list;
  u32 out;
};

/// A list put aside: one of its slots, its length, and (encoder) its id.
struct Aside
{
  u32 anchor;
  u32 length;
  u32 id;
};

/// What the decoder reconstructs, and the encoder therefore knows too: the
/// vertices in the order met and the real faces in the order conquered, in
/// met ids, each starting at the focus that conquered it.
struct Conquest
{
  std::vector<std::uint8_t> dummy; ///< per met vertex
  std::vector<u32> parent;         ///< per met vertex: the focus it was met from (None: a seed)
  std::vector<u32> faces;          ///< 3 per real face
  ValenceStats stats;
  u32 numMet() const { return static_cast<u32>(dummy.size()); }
};

struct EncodedTraversal
{
  Conquest conquest;
  std::vector<u32> metOf;       ///< per prepared vertex, its met id
  std::vector<u32> preparedOf;  ///< per met id, the prepared vertex
  std::vector<u32> faceRank;    ///< per real prepared face, its conquest rank
  std::vector<std::uint8_t> faceRotation; ///< per real prepared face: its corner that comes first
};

/// How far the next focus is looked for on each side of the one removed.
constexpr u32 FocusWindow = 8;

/// The next focus once F has left the list between P and N: the vertex with
/// the fewest free edges among the FocusWindow slots on either side (P first,
/// then backwards, then N onwards). Conquering the most constrained vertex
/// first keeps the list convex and SPLITs rare (Alliez and Desbrun 2001); a
/// bounded window keeps the search constant time.
u32 nextFocus(u32 sp, u32 sn, const std::vector<Slot>& slots, const std::vector<u32>& valence,
  const std::vector<u32>& edgesDone)
{
  auto freeEdges = [&](u32 s) { return valence[slots[s].vertex] - edgesDone[slots[s].vertex]; };
  u32 best = sp, fewest = freeEdges(sp);
  u32 s = slots[sp].prev;
  for (u32 i = 0; i < FocusWindow && s != sp; ++i, s = slots[s].prev)
  {
    if (freeEdges(s) < fewest)
    {
      best = s;
      fewest = freeEdges(s);
    }
  }
  s = sn;
  for (u32 i = 0; i < FocusWindow && s != sp; ++i, s = slots[s].next)
  {
    if (freeEdges(s) < fewest)
    {
      best = s;
      fewest = freeEdges(s);
    }
  }
  return best;
}

[[noreturn]] void internalError(const char* what)
{
  throw std::logic_error(std::string("valence coder: ") + what);
}

EncodedTraversal encodeTraversal(const Prepared& p, std::vector<std::uint8_t>& stream)
{
  const u32 numV = p.numRealVertices + p.numDummies;
  const u32 numF = static_cast<u32>(p.corner.size() / 3);
  const std::vector<u32>& corner = p.corner;
  const std::vector<u32>& twin = p.twin;
  std::vector<u32> valence(numV, 0);
  for (u32 v : corner)
  {
    ++valence[v];
  }
  EncodedTraversal e;
  Conquest& q = e.conquest;
  e.metOf.assign(numV, None);
  e.faceRank.assign(p.numRealFaces, None);
  e.faceRotation.assign(p.numRealFaces, 0);
  std::vector<std::uint8_t> processed(numF, 0);
  std::vector<u32> edgesDone(numV, 0), slotCount(numV, 0);
  std::vector<Slot> slots;
  std::vector<u32> slotOfOut(3 * std::size_t(numF), None);
  std::vector<Aside> stack;
  RangeEncoder rc(stream);
  ValenceModels m;

  auto meet = [&](u32 v, u32 from) {
    e.metOf[v] = static_cast<u32>(e.preparedOf.size());
    e.preparedOf.push_back(v);
    q.dummy.push_back(v >= p.numRealVertices ? 1 : 0);
    q.parent.push_back(from == None ? None : e.metOf[from]);
    m.encodeValence(rc, valence[v]);
  };
  auto conquer = [&](u32 h) {
    const u32 t = h / 3;
    processed[t] = 1;
    if (t < p.numRealFaces)
    {
      e.faceRank[t] = static_cast<u32>(q.faces.size() / 3);
      e.faceRotation[t] = static_cast<std::uint8_t>(h % 3);
      for (u32 i = 0, g = h; i < 3; ++i, g = nextHe(g))
      {
        q.faces.push_back(e.metOf[corner[g]]);
      }
    }
  };
  auto bump = [&](u32 v, u32 by) {
    edgesDone[v] += by;
    if (edgesDone[v] > valence[v])
    {
      internalError("more edges than the valence");
    }
  };
  auto newSlot = [&](u32 v, u32 out, u32 list) {
    const u32 s = static_cast<u32>(slots.size());
    slots.push_back({ v, None, None, list, out });
    slotOfOut[out] = s;
    ++slotCount[v];
    return s;
  };
  auto setOut = [&](u32 s, u32 out) {
    slots[s].out = out;
    slotOfOut[out] = s;
  };
  auto link = [&](u32 a, u32 b) {
    slots[a].next = b;
    slots[b].prev = a;
  };
  auto relabel = [&](u32 from, u32 count, u32 id) {
    for (u32 i = 0, s = from; i < count; ++i, s = slots[s].next)
    {
      slots[s].list = id;
    }
  };
  // Whether a wedge holds T only, as the decoder will learn it.
  auto codeSingle = [&](int which, u32 v, bool single) {
    if (edgesDone[v] == valence[v])
    {
      if (!single)
      {
        internalError("a full vertex with faces left");
      }
    }
    else if (slotCount[v] > 1)
    {
      rc.encode(m.single[which], single ? 1 : 0);
    }
    else if (single)
    {
      internalError("a vertex with one slot and free edges has a single-face wedge");
    }
  };

  u32 nextId = 0;
  for (u32 seed = 0; seed < p.numRealFaces; ++seed)
  {
    if (processed[seed])
    {
      continue;
    }
    ++q.stats.components;
    // The seed face (a, b, c): its boundary, seen from outside, is a -> c -> b.
    const u32 a = corner[3 * seed], b = corner[3 * seed + 1], c = corner[3 * seed + 2];
    meet(a, None);
    meet(b, None);
    meet(c, None);
    edgesDone[a] = edgesDone[b] = edgesDone[c] = 2;
    conquer(3 * seed);
    u32 current = nextId++;
    const u32 sa = newSlot(a, twin[3 * seed + 2], current);
    const u32 sc = newSlot(c, twin[3 * seed + 1], current);
    const u32 sb = newSlot(b, twin[3 * seed], current);
    link(sa, sc);
    link(sc, sb);
    link(sb, sa);
    u32 focus = sa, length = 3;
    while (true)
    {
      const u32 h = slots[focus].out; // f -> n
      const u32 h1 = nextHe(h);         // n -> w
      const u32 h2 = prevHe(h);         // w -> f
      const u32 sn = slots[focus].next, sp = slots[focus].prev;
      const u32 f = slots[focus].vertex, n = slots[sn].vertex, w = corner[h2];

      const bool focusSingle = h2 == slots[sp].out;
      codeSingle(0, f, focusSingle);
      if (focusSingle)
      {
        conquer(h);
        if (length == 3)
        {
          --slotCount[f];
          --slotCount[n];
          --slotCount[w];
          if (stack.empty())
          {
            break;
          }
          focus = stack.back().anchor;
          length = stack.back().length;
          current = stack.back().id;
          stack.pop_back();
          continue;
        }
        bump(n, 1);
        bump(w, 1);
        setOut(sp, twin[h1]);
        link(sp, sn);
        --slotCount[f];
        --length;
        focus = nextFocus(sp, sn, slots, valence, edgesDone);
        continue;
      }
      if (length > 3)
      {
        const bool nextSingle = h1 == slots[sn].out;
        codeSingle(1, n, nextSingle);
        if (nextSingle)
        {
          conquer(h);
          const u32 snn = slots[sn].next;
          bump(f, 1);
          bump(w, 1);
          setOut(focus, twin[h2]);
          link(focus, snn);
          --slotCount[n];
          --length;
          continue;
        }
      }
      const bool canSplit = length >= 5, canMerge = !stack.empty();
      if (e.metOf[w] == None)
      {
        if (canSplit || canMerge)
        {
          rc.encode(m.add[m.previousAdd], 1);
        }
        m.previousAdd = 1;
        rc.encode(m.dummy, w >= p.numRealVertices ? 1 : 0);
        meet(w, f);
        edgesDone[w] = 2;
        bump(f, 1);
        bump(n, 1);
        conquer(h);
        const u32 sw = newSlot(w, twin[h1], current);
        setOut(focus, twin[h2]);
        link(focus, sw);
        link(sw, sn);
        ++length;
        continue;
      }
      // w is on a list: its slot is the one whose wedge holds T, found by
      // turning around w from T to the first conquered face.
      u32 g = h2;
      while (!processed[twin[g] / 3])
      {
        g = nextHe(twin[g]);
      }
      const u32 sw = slotOfOut[g];
      if (sw == None || slots[sw].out != g || !(canSplit || canMerge))
      {
        internalError("the vertex met is on no list");
      }
      rc.encode(m.add[m.previousAdd], 0);
      m.previousAdd = 0;
      const u32 sx = slots[sw].prev;
      if (slots[sw].list == current)
      {
        // SPLIT: offset of w from N forwards (N is 0) or from F backwards
        // (P is 1), whichever is shorter; 2 <= offset <= length - 3.
        if (canMerge)
        {
          rc.encode(m.merge, 0);
        }
        u32 forward = 0;
        {
          u32 fs = sn, bs = sp, i = 0;
          while (fs != sw && bs != sw)
          {
            fs = slots[fs].next;
            bs = slots[bs].prev;
            ++i;
          }
          forward = fs == sw ? i : length - 2 - i;
        }
        const u32 backward = length - 1 - forward;
        const bool back = backward < forward;
        rc.encode(m.backward[0], back ? 1 : 0);
        m.splitOffset.encode(rc, (back ? backward : forward) - 2);
        ++q.stats.splits;
        // After the split: A = F, W, ..., P (length - forward slots) stays
        // current; B = W', N, ..., X (forward + 1 slots) is put aside.
        conquer(h);
        const u32 swb = newSlot(w, twin[h1], current);
        bump(f, 1);
        bump(n, 1);
        bump(w, 2);
        setOut(focus, twin[h2]);
        link(sx, swb);
        link(swb, sn);
        link(focus, sw);
        const u32 lengthA = length - forward, lengthB = forward + 1;
        // Only the shorter part takes a new list id, so relabelling stays cheap.
        const u32 id = nextId++;
        if (lengthB <= lengthA)
        {
          relabel(swb, lengthB, id);
          stack.push_back({ swb, lengthB, id });
        }
        else
        {
          relabel(focus, lengthA, id);
          stack.push_back({ swb, lengthB, current });
          current = id;
        }
        length = lengthA;
        continue;
      }
      // MERGE: which list (from the top of the stack) and the offset of w
      // from its anchor, forwards or backwards.
      if (canSplit)
      {
        rc.encode(m.merge, 1);
      }
      std::size_t index = stack.size();
      while (index > 0 && stack[index - 1].id != slots[sw].list)
      {
        --index;
      }
      if (index == 0)
      {
        internalError("the list of the vertex met is not on the stack");
      }
      const Aside other = stack[index - 1];
      m.mergeList.encode(rc, stack.size() - index);
      {
        u32 fs = other.anchor, bs = other.anchor, i = 0;
        while (fs != sw && bs != sw)
        {
          fs = slots[fs].next;
          bs = slots[bs].prev;
          ++i;
        }
        rc.encode(m.backward[1], fs == sw ? 0 : 1);
        m.mergeOffset.encode(rc, i);
      }
      ++q.stats.merges;
      relabel(other.anchor, other.length, current);
      stack.erase(stack.begin() + static_cast<std::ptrdiff_t>(index - 1));
      conquer(h);
      const u32 swb = newSlot(w, twin[h1], current);
      bump(f, 1);
      bump(n, 1);
      bump(w, 2);
      setOut(focus, twin[h2]);
      link(sx, swb);
      link(swb, sn);
      link(focus, sw);
      length += other.length + 1;
    }
  }
  rc.finish();
  if (e.preparedOf.size() != numV)
  {
    internalError("vertices left unmet");
  }
  for (u32 v = 0; v < numV; ++v)
  {
    if (edgesDone[v] != valence[v])
    {
      internalError("a vertex left with free edges");
    }
  }
  q.stats.vertices = p.numRealVertices;
  q.stats.dummies = p.numDummies;
  return e;
}

Error corrupt(const std::string& what)
{
  return Error("The valence-coded connectivity " + what + ": the file is corrupt.");
}

Conquest decodeTraversal(const std::uint8_t* data, std::size_t size, u32 numVertices, u32 numDummies,
  u32 numFaces, u32 numComponents)
{
  const u32 numV = numVertices + numDummies;
  RangeDecoder rd(data, size);
  ValenceModels m;
  Conquest q;
  std::vector<u32> valence, edgesDone, slotCount;
  valence.reserve(numV);
  edgesDone.reserve(numV);
  slotCount.reserve(numV);
  q.dummy.reserve(numV);
  q.parent.reserve(numV);
  q.faces.reserve(3 * std::size_t(numFaces));
  std::vector<Slot> slots;
  std::vector<Aside> stack;
  u32 dummies = 0;

  auto meet = [&](bool dummy, u32 from) {
    if (q.numMet() == numV || (dummy && dummies == numDummies) || (!dummy && q.numMet() - dummies == numVertices))
    {
      throw corrupt("meets more vertices than it declares");
    }
    const std::uint64_t d = m.decodeValence(rd);
    if (d >= numV)
    {
      throw corrupt("holds a valence larger than the number of vertices");
    }
    dummies += dummy;
    valence.push_back(static_cast<u32>(d));
    edgesDone.push_back(0);
    slotCount.push_back(0);
    q.dummy.push_back(dummy ? 1 : 0);
    q.parent.push_back(from);
    return q.numMet() - 1;
  };
  auto conquer = [&](u32 a, u32 b, u32 c) {
    if (q.dummy[a] || q.dummy[b] || q.dummy[c])
    {
      return;
    }
    if (q.faces.size() == 3 * std::size_t(numFaces))
    {
      throw corrupt("holds more faces than it declares");
    }
    q.faces.push_back(a);
    q.faces.push_back(b);
    q.faces.push_back(c);
  };
  auto bump = [&](u32 v, u32 by) {
    edgesDone[v] += by;
    if (edgesDone[v] > valence[v])
    {
      throw corrupt("gives a vertex more edges than its valence");
    }
  };
  auto newSlot = [&](u32 v) {
    slots.push_back({ v, None, None, 0, 0 });
    ++slotCount[v];
    return static_cast<u32>(slots.size() - 1);
  };
  auto link = [&](u32 a, u32 b) {
    slots[a].next = b;
    slots[b].prev = a;
  };
  auto single = [&](int which, u32 v) {
    if (edgesDone[v] == valence[v])
    {
      return true;
    }
    return slotCount[v] > 1 && rd.decode(m.single[which]) == 1;
  };

  for (u32 component = 0; component < numComponents; ++component)
  {
    const u32 a = meet(false, None), b = meet(false, None), c = meet(false, None);
    edgesDone[a] = edgesDone[b] = edgesDone[c] = 2;
    conquer(a, b, c);
    const u32 sa = newSlot(a), sc = newSlot(c), sb = newSlot(b);
    link(sa, sc);
    link(sc, sb);
    link(sb, sa);
    u32 focus = sa, length = 3;
    while (true)
    {
      if (rd.overrun())
      {
        throw Error("The valence-coded connectivity ends early: the file is truncated or corrupt.");
      }
      const u32 sn = slots[focus].next, sp = slots[focus].prev;
      const u32 f = slots[focus].vertex, n = slots[sn].vertex;
      if (single(0, f))
      {
        const u32 w = slots[sp].vertex;
        conquer(f, n, w);
        if (length == 3)
        {
          --slotCount[f];
          --slotCount[n];
          --slotCount[w];
          if (stack.empty())
          {
            break;
          }
          focus = stack.back().anchor;
          length = stack.back().length;
          stack.pop_back();
          continue;
        }
        bump(n, 1);
        bump(w, 1);
        link(sp, sn);
        --slotCount[f];
        --length;
        focus = nextFocus(sp, sn, slots, valence, edgesDone);
        continue;
      }
      if (length > 3 && single(1, n))
      {
        const u32 snn = slots[sn].next;
        const u32 w = slots[snn].vertex;
        conquer(f, n, w);
        bump(f, 1);
        bump(w, 1);
        link(focus, snn);
        --slotCount[n];
        --length;
        continue;
      }
      const bool canSplit = length >= 5, canMerge = !stack.empty();
      const bool add = !(canSplit || canMerge) || rd.decode(m.add[m.previousAdd]) == 1;
      m.previousAdd = add ? 1 : 0;
      if (add)
      {
        const bool dummy = rd.decode(m.dummy) == 1;
        const u32 w = meet(dummy, f);
        edgesDone[w] = 2;
        bump(f, 1);
        bump(n, 1);
        conquer(f, n, w);
        const u32 sw = newSlot(w);
        link(focus, sw);
        link(sw, sn);
        ++length;
        continue;
      }
      const bool merge = canMerge && (!canSplit || rd.decode(m.merge) == 1);
      u32 sw = None, lengthB = 0;
      Aside other{ 0, 0, 0 };
      if (!merge)
      {
        const bool back = rd.decode(m.backward[0]) == 1;
        const std::uint64_t offset = m.splitOffset.decode(rd) + 2;
        if (offset > length - 3)
        {
          throw corrupt("splits a list at an impossible offset");
        }
        sw = back ? focus : sn;
        for (std::uint64_t i = 0; i < offset; ++i)
        {
          sw = back ? slots[sw].prev : slots[sw].next;
        }
        const u32 forward = back ? length - 1 - static_cast<u32>(offset) : static_cast<u32>(offset);
        lengthB = forward + 1;
        ++q.stats.splits;
      }
      else
      {
        const std::uint64_t index = m.mergeList.decode(rd);
        if (index >= stack.size())
        {
          throw corrupt("merges with a list that does not exist");
        }
        const std::size_t at = stack.size() - 1 - static_cast<std::size_t>(index);
        other = stack[at];
        const bool back = rd.decode(m.backward[1]) == 1;
        const std::uint64_t offset = m.mergeOffset.decode(rd);
        if (offset >= other.length)
        {
          throw corrupt("merges at an offset beyond the list");
        }
        sw = other.anchor;
        for (std::uint64_t i = 0; i < offset; ++i)
        {
          sw = back ? slots[sw].prev : slots[sw].next;
        }
        stack.erase(stack.begin() + static_cast<std::ptrdiff_t>(at));
        ++q.stats.merges;
      }
      const u32 w = slots[sw].vertex;
      const u32 sx = slots[sw].prev;
      conquer(f, n, w);
      const u32 swb = newSlot(w);
      bump(f, 1);
      bump(n, 1);
      bump(w, 2);
      link(sx, swb);
      link(swb, sn);
      link(focus, sw);
      if (!merge)
      {
        stack.push_back({ swb, lengthB, 0 });
        length = length + 1 - lengthB;
      }
      else
      {
        length += other.length + 1;
      }
    }
  }
  if (rd.overrun())
  {
    throw Error("The valence-coded connectivity ends early: the file is truncated or corrupt.");
  }
  if (q.numMet() != numV || dummies != numDummies || q.faces.size() != 3 * std::size_t(numFaces))
  {
    throw corrupt("does not hold the vertices and faces it declares");
  }
  for (u32 v = 0; v < numV; ++v)
  {
    if (edgesDone[v] != valence[v])
    {
      throw corrupt("leaves a vertex with edges unknown");
    }
  }
  q.stats.components = numComponents;
  q.stats.vertices = numVertices;
  q.stats.dummies = numDummies;
  return q;
}

// ===========================================================================
// Point ids. The traversal gives every coded vertex a met id; this stream
// says which point each is: whether it is a copy (a further fan of a point
// met before: which one), and, when the original ids are kept, the point id
// as a difference to a prediction from the ids of its neighbours met before
// it (IdPredictor). The points no cell uses are the ids left over, in
// increasing order: they cost nothing.
// ===========================================================================

struct PointModels
{
  BitModel copy;
  UIntModel copyOf;
  SIntModel delta[2]; ///< per predictor
};

/// The twin of every half-edge of the real faces of a conquest (None on a
/// boundary), found by sorting the directed edges.
std::vector<u32> twinsOf(const Conquest& q)
{
  const u32 numHe = static_cast<u32>(q.faces.size());
  std::vector<std::pair<u64, u32>> directed(numHe);
  for (u32 h = 0; h < numHe; ++h)
  {
    directed[h] = { (u64(q.faces[h]) << 32) | q.faces[nextHe(h)], h };
  }
  std::sort(directed.begin(), directed.end());
  std::vector<u32> twin(numHe, None);
  for (u32 h = 0; h < numHe; ++h)
  {
    const u64 reverse = (u64(q.faces[nextHe(h)]) << 32) | q.faces[h];
    const auto it = std::lower_bound(directed.begin(), directed.end(), std::make_pair(reverse, u32(0)));
    if (it != directed.end() && it->first == reverse)
    {
      twin[h] = it->second;
    }
  }
  return twin;
}

/// For each met vertex w, three vertices met before it whose ids predict
/// its own: in the first real face (x, y, w) that holds w, x and y, and the
/// vertex o across the edge x y: a parallelogram, id(w) ~ id(x) + id(y) - id(o),
/// exact where ids run along a grid and close wherever neighbours have close
/// ids. None where such vertices were not met before w.
struct IdPredictors
{
  std::vector<std::array<u32, 3>> xyo;
  IdPredictors(const Conquest& q, const std::vector<u32>& twin)
    : xyo(q.numMet(), { None, None, None })
  {
    std::vector<std::uint8_t> seen(q.numMet(), 0);
    for (u32 h = 0; h < q.faces.size(); ++h)
    {
      const u32 w = q.faces[h];
      if (seen[w])
      {
        continue;
      }
      seen[w] = 1;
      const u32 x = q.faces[nextHe(h)], y = q.faces[prevHe(h)];
      const u32 t = twin[nextHe(h)]; // y -> x, across the edge x -> y
      const u32 o = t == None ? None : q.faces[prevHe(t)];
      if (x < w && y < w)
      {
        xyo[w] = { x, y, o != None && o < w ? o : None };
      }
    }
  }
};

/// Labels: with kept ids the point ids, else the rank of each point in the
/// traversal. Copies take the label of their point; dummies have none (-1).
struct PointLabels
{
  std::vector<std::int64_t> label;
  std::vector<std::int64_t> order;
};

/// Two predictions of the id of met vertex i, and which has done better
/// lately: the parallelogram x + y - o (good where ids follow a grid or a
/// smooth numbering) and the id of the vertex it was met from (good where
/// ids are only locally close). Each side scores both after every id, so the
/// choice costs nothing to transmit; in integers, so that every platform
/// makes the same choice.
struct IdPredictor
{
  const Conquest& q;
  IdPredictors ip;
  std::int64_t score[2] = { 0, 0 };
  std::int64_t previous = -1;

  IdPredictor(const Conquest& conquest, const std::vector<u32>& twin)
    : q(conquest)
    , ip(conquest, twin)
  {
  }
  std::array<std::int64_t, 2> predictions(const std::vector<std::int64_t>& label, u32 i) const
  {
    const auto& p = ip.xyo[i];
    auto known = [&](u32 v) { return v != None && label[v] >= 0; };
    const u32 from = q.parent[i];
    const std::int64_t near = from != None && label[from] >= 0 ? label[from]
      : known(p[0])                                           ? label[p[0]]
                                                              : previous + 1;
    const std::int64_t parallelogram =
      known(p[0]) && known(p[1]) && known(p[2]) ? label[p[0]] + label[p[1]] - label[p[2]] : near;
    return { parallelogram, near };
  }
  int choice() const { return score[1] < score[0] ? 1 : 0; }
  /// Score: a running sum, decaying by 1/128 an id, of the bit length of
  /// each miss (in 1/256 of a bit).
  void learn(const std::array<std::int64_t, 2>& p, std::int64_t id)
  {
    for (int k = 0; k < 2; ++k)
    {
      std::uint64_t miss = static_cast<std::uint64_t>(id > p[k] ? id - p[k] : p[k] - id);
      std::int64_t bits = 0;
      while (miss)
      {
        ++bits;
        miss >>= 1;
      }
      score[k] += (bits << 8) - (score[k] >> 7);
    }
    previous = id;
  }
};

PointLabels encodePoints(const Conquest& q, const std::vector<u32>& twin, const std::vector<std::int64_t>& pointOfMet,
  bool keepIds, bool hasCopies, std::size_t numPoints, std::vector<std::uint8_t>& stream)
{
  RangeEncoder rc(stream);
  PointModels m;
  IdPredictor predictor(q, twin);
  PointLabels out;
  out.label.assign(q.numMet(), -1);
  std::vector<u32> rankOf(numPoints, None);
  std::vector<std::int64_t> primaries; // point ids in the order met
  for (u32 i = 0; i < q.numMet(); ++i)
  {
    if (q.dummy[i])
    {
      continue;
    }
    const std::int64_t point = pointOfMet[i];
    const bool copy = rankOf[point] != None;
    if (hasCopies)
    {
      rc.encode(m.copy, copy ? 1 : 0);
    }
    if (copy)
    {
      m.copyOf.encode(rc, primaries.size() - 1 - rankOf[point]);
      out.label[i] = keepIds ? point : rankOf[point];
      continue;
    }
    if (keepIds)
    {
      const auto p = predictor.predictions(out.label, i);
      const int k = predictor.choice();
      m.delta[k].encode(rc, point - p[k]);
      predictor.learn(p, point);
    }
    rankOf[point] = static_cast<u32>(primaries.size());
    out.label[i] = keepIds ? point : static_cast<std::int64_t>(primaries.size());
    primaries.push_back(point);
  }
  rc.finish();
  // The encoder's order is in original ids whether or not they are kept.
  out.order = std::move(primaries);
  for (std::size_t v = 0; v < numPoints; ++v)
  {
    if (rankOf[v] == None)
    {
      out.order.push_back(static_cast<std::int64_t>(v));
    }
  }
  return out;
}

PointLabels decodePoints(const std::uint8_t* data, std::size_t size, const Conquest& q, const std::vector<u32>& twin,
  bool keepIds, bool hasCopies, std::size_t numPoints)
{
  RangeDecoder rd(data, size);
  PointModels m;
  IdPredictor predictor(q, twin);
  PointLabels out;
  out.label.assign(q.numMet(), -1);
  std::vector<std::uint8_t> used(keepIds ? numPoints : 0, 0);
  std::vector<std::int64_t> primaries;
  for (u32 i = 0; i < q.numMet(); ++i)
  {
    if (q.dummy[i])
    {
      continue;
    }
    if (hasCopies && rd.decode(m.copy))
    {
      const std::uint64_t back = m.copyOf.decode(rd);
      if (back >= primaries.size())
      {
        throw corrupt("copies a point not met yet");
      }
      const std::size_t rank = primaries.size() - 1 - static_cast<std::size_t>(back);
      out.label[i] = keepIds ? primaries[rank] : static_cast<std::int64_t>(rank);
      continue;
    }
    if (primaries.size() == numPoints)
    {
      throw corrupt("holds more points than there are");
    }
    std::int64_t label = static_cast<std::int64_t>(primaries.size());
    if (keepIds)
    {
      const auto p = predictor.predictions(out.label, i);
      const int k = predictor.choice();
      label = p[k] + m.delta[k].decode(rd);
      if (label < 0 || label >= static_cast<std::int64_t>(numPoints) || used[label])
      {
        throw corrupt("holds a point id out of range or twice");
      }
      used[label] = 1;
      predictor.learn(p, label);
    }
    out.label[i] = label;
    primaries.push_back(label);
    if (rd.overrun())
    {
      throw Error("The valence-coded point ids end early: the file is truncated or corrupt.");
    }
  }
  if (rd.overrun())
  {
    throw Error("The valence-coded point ids end early: the file is truncated or corrupt.");
  }
  out.order = std::move(primaries);
  if (keepIds)
  {
    for (std::size_t v = 0; v < numPoints; ++v)
    {
      if (!used[v])
      {
        out.order.push_back(static_cast<std::int64_t>(v));
      }
    }
  }
  else
  {
    for (std::size_t v = out.order.size(); v < numPoints; ++v)
    {
      out.order.push_back(static_cast<std::int64_t>(v));
    }
  }
  return out;
}

// ===========================================================================
// Cells. From the conquered faces and the labels, the cells are rebuilt:
// polygons are fans of conquered triangles around their first point v0 (only
// the first triangle of a fan is coded; the others lie across the diagonals),
// flips restore each cell's own orientation, and with the cell order kept
// each cell is named by an anchor (one of its first three points, predicted
// from the cells before it) and its first triangle among the free ones
// around that point; without it, cells come in the order the traversal met
// their triangles.
// ===========================================================================

/// The decoded surface seen from its real faces, as both sides build it.
struct SurfaceView
{
  std::vector<u32> twin;                  ///< per half-edge of the real faces, None on a boundary
  std::vector<u32> cornerStart, corners;  ///< per met vertex, its corners 3 q + d
  std::vector<u32> firstOfLabel, nextOfLabel;

  SurfaceView(const Conquest& q, std::vector<u32> twins, const std::vector<std::int64_t>& label, std::size_t numPoints)
    : twin(std::move(twins))
  {
    const u32 numHe = static_cast<u32>(q.faces.size());
    cornerStart.assign(q.numMet() + 1, 0);
    for (u32 v : q.faces)
    {
      ++cornerStart[v + 1];
    }
    std::partial_sum(cornerStart.begin(), cornerStart.end(), cornerStart.begin());
    corners.resize(numHe);
    std::vector<u32> fill(cornerStart.begin(), cornerStart.end() - 1);
    for (u32 h = 0; h < numHe; ++h)
    {
      corners[fill[q.faces[h]]++] = h;
    }
    firstOfLabel.assign(numPoints, None);
    nextOfLabel.assign(q.numMet(), None);
    for (u32 v = q.numMet(); v-- > 0;)
    {
      if (label[v] >= 0)
      {
        nextOfLabel[v] = firstOfLabel[label[v]];
        firstOfLabel[label[v]] = v;
      }
    }
  }
};

/// A corner of a fan: face q, with the apex v0 at its corner d.
struct FanCorner
{
  u32 face;
  u32 d;
};

/// The fan triangle after (cell orientation) the one at c, across the
/// diagonal it ends with; before, across the one it starts with. A cell
/// running against the coded orientation turns the other way.
FanCorner acrossEnd(const SurfaceView& s, FanCorner c, bool flip)
{
  const u32 t = flip ? s.twin[3 * c.face + c.d] : s.twin[prevHe(3 * c.face + c.d)];
  if (t == None)
  {
    throw corrupt("continues a polygon across a boundary");
  }
  return { t / 3, flip ? nextHe(t) % 3 : t % 3 };
}
FanCorner acrossStart(const SurfaceView& s, FanCorner c, bool flip)
{
  return acrossEnd(s, c, !flip);
}

/// The corners after v0 of fan triangle c, in the cell's orientation.
inline u32 fanSecond(FanCorner c, bool flip) { return 3 * c.face + (flip ? (c.d + 2) % 3 : (c.d + 1) % 3); }
inline u32 fanThird(FanCorner c, bool flip) { return 3 * c.face + (flip ? (c.d + 1) % 3 : (c.d + 2) % 3); }

/// How the decoder is told where a cell is, in order of preference: its
/// first point is the previous cell's (cells in fans around a point), or
/// that plus one, or the smallest
/// id no cell has used yet (cells sorted by point, or points numbered in
/// first use); or one of its first three points, the anchor, is among the
/// RecentLabels points the last cells used (its index there and its place
/// in the cell); or, failing all, its first point as a difference to the
/// previous cell's.
enum AnchorKind : int
{
  Same = 0,
  Successor = 1,
  Fresh = 2,
  Recent = 3,
  Explicit = 4,
};
constexpr std::size_t RecentLabels = 32;

struct CellModels
{
  BitModel sameKind;
  BitModel triangle;
  BitModel quad;
  UIntModel polygonSize;
  BitModel flip[2];
  BitModel anchor[5][4]; ///< per previous kind: not the Same, not a Successor, not Fresh, not Recent
  UIntModel recentIndex[2];
  ChoiceModel place[2][2]; ///< triangles, polygons; the anchor is the most recent point or not
  SIntModel v0Delta;
  ChoiceModel firstFace[8];
  ChoiceModel apex;
  UIntModel fanIndex;
};

/// Where the anchor of a cell is: its label and its place (0, 1, 2) in the cell.
struct Anchor
{
  std::int64_t label;
  u32 place;
};

/// The state both sides of the cell stream keep, and its steps, shared so
/// that the encoder and the decoder cannot drift apart.
struct CellCoding
{
  const Conquest& q;
  const std::vector<std::int64_t>& label;
  const SurfaceView& view;
  std::size_t numPoints;
  bool hasFlips;
  CellModels m;
  std::vector<std::uint8_t> used;
  std::uint8_t kindType = VtkTriangle;
  std::size_t kindSize = 3;
  int previousFlip = 0;
  int previousAnchor = Explicit;
  std::vector<std::int64_t> previousCell;
  std::vector<std::int64_t> recent; ///< most recent first, distinct
  std::int64_t previousV0 = -1;
  std::int64_t maxLabel = -1;
  CellArray cells;

  CellCoding(const Conquest& conquest, const std::vector<std::int64_t>& labels, const SurfaceView& v,
    std::size_t points, bool flips)
    : q(conquest)
    , label(labels)
    , view(v)
    , numPoints(points)
    , hasFlips(flips)
    , used(q.faces.size() / 3, 0)
  {
    recent.reserve(RecentLabels + 1);
  }

  std::int64_t labelAt(u32 h) const { return label[q.faces[h]]; }
  bool possible(std::int64_t l) const { return l >= 0 && l < static_cast<std::int64_t>(numPoints); }

  /// Free fan triangles whose corner at `place` has label `a`, as the fan
  /// corner of their v0; most likely first: those whose other points the
  /// previous cell has, or that bring the next unseen id, then by the labels
  /// that follow v0.
  std::vector<FanCorner> candidates(Anchor a, bool flip) const
  {
    struct Keyed
    {
      int score;
      std::int64_t second, third;
      FanCorner c;
    };
    auto scoreOf = [&](std::int64_t l) {
      return int(std::find(previousCell.begin(), previousCell.end(), l) != previousCell.end()) +
        int(l == maxLabel + 1);
    };
    std::vector<Keyed> found;
    for (u32 v = view.firstOfLabel[a.label]; v != None; v = view.nextOfLabel[v])
    {
      for (u32 i = view.cornerStart[v]; i < view.cornerStart[v + 1]; ++i)
      {
        const u32 face = view.corners[i] / 3, d = view.corners[i] % 3;
        if (used[face])
        {
          continue;
        }
        // In the cell's orientation v_r follows v0 by r corners.
        const FanCorner c{ face, flip ? (d + a.place) % 3 : (d + 3 - a.place) % 3 };
        const std::int64_t second = labelAt(fanSecond(c, flip)), third = labelAt(fanThird(c, flip));
        found.push_back({ scoreOf(second) + scoreOf(third), second, third, c });
      }
    }
    std::sort(found.begin(), found.end(), [](const Keyed& x, const Keyed& y) {
      if (x.score != y.score)
        return x.score > y.score;
      if (x.second != y.second)
        return x.second < y.second;
      if (x.third != y.third)
        return x.third < y.third;
      return x.c.face < y.c.face;
    });
    std::vector<FanCorner> out;
    out.reserve(found.size());
    for (const Keyed& k : found)
    {
      out.push_back(k.c);
    }
    return out;
  }

  /// Appends the cell whose fan triangle j (of k - 2) is at c, marking its
  /// triangles used. Throws if the fan runs into a used or missing triangle.
  void emit(std::uint8_t type, std::size_t k, FanCorner c, std::size_t j, bool flip)
  {
    for (std::size_t i = 0; i < j; ++i)
    {
      c = acrossStart(view, c, flip);
    }
    cells.types.push_back(type);
    const std::size_t first = cells.connectivity.size();
    cells.connectivity.push_back(labelAt(3 * c.face + c.d));
    cells.connectivity.push_back(labelAt(fanSecond(c, flip)));
    for (std::size_t i = 0; i + 2 < k; ++i)
    {
      if (i > 0)
      {
        c = acrossEnd(view, c, flip);
      }
      if (used[c.face])
      {
        throw corrupt("puts a triangle in two cells");
      }
      used[c.face] = 1;
      cells.connectivity.push_back(labelAt(fanThird(c, flip)));
    }
    cells.offsets.push_back(static_cast<std::int64_t>(cells.connectivity.size()));
    previousCell.assign(cells.connectivity.begin() + static_cast<std::ptrdiff_t>(first), cells.connectivity.end());
    previousV0 = previousCell[0];
    // Last corner first, so that v0 ends at the front: a fan around one
    // point is then index 0 again and again.
    for (auto l = previousCell.rbegin(); l != previousCell.rend(); ++l)
    {
      maxLabel = std::max(maxLabel, *l);
      const auto it = std::find(recent.begin(), recent.end(), *l);
      if (it != recent.end())
      {
        std::rotate(recent.begin(), it, it + 1);
      }
      else
      {
        recent.insert(recent.begin(), *l);
        if (recent.size() > RecentLabels)
        {
          recent.pop_back();
        }
      }
    }
  }

  // The kind of a cell: its VTK type and size.
  void encodeKind(RangeEncoder& rc, std::uint8_t type, std::size_t k)
  {
    const bool same = type == kindType && k == kindSize;
    rc.encode(m.sameKind, same ? 0 : 1);
    if (same)
    {
      return;
    }
    rc.encode(m.triangle, type == VtkTriangle ? 1 : 0);
    if (type != VtkTriangle)
    {
      rc.encode(m.quad, type == VtkQuad ? 1 : 0);
      if (type == VtkPolygon)
      {
        m.polygonSize.encode(rc, k - 3);
      }
    }
    kindType = type;
    kindSize = k;
  }
  void decodeKind(RangeDecoder& rd)
  {
    if (!rd.decode(m.sameKind))
    {
      return;
    }
    if (rd.decode(m.triangle))
    {
      kindType = VtkTriangle;
      kindSize = 3;
    }
    else if (rd.decode(m.quad))
    {
      kindType = VtkQuad;
      kindSize = 4;
    }
    else
    {
      kindType = VtkPolygon;
      const std::uint64_t k = m.polygonSize.decode(rd) + 3;
      if (k - 2 > q.faces.size() / 3)
      {
        throw corrupt("holds a polygon larger than the mesh");
      }
      kindSize = static_cast<std::size_t>(k);
    }
  }

  void encodeFlip(RangeEncoder& rc, bool flip)
  {
    if (hasFlips)
    {
      rc.encode(m.flip[previousFlip], flip ? 1 : 0);
      previousFlip = flip;
    }
  }
  bool decodeFlip(RangeDecoder& rd)
  {
    if (!hasFlips)
    {
      return false;
    }
    previousFlip = rd.decode(m.flip[previousFlip]);
    return previousFlip == 1;
  }

  // The anchor of a cell whose first labels (in its own order) are given.
  Anchor encodeAnchor(RangeEncoder& rc, const std::int64_t* labels, std::size_t k)
  {
    BitModel* flags = m.anchor[previousAnchor];
    const std::int64_t successor = previousV0 + 1, fresh = maxLabel + 1;
    const bool freshOffered = possible(fresh) && fresh != successor;
    std::size_t index = RecentLabels, place = 0;
    for (std::size_t r = 0; r < std::min<std::size_t>(k, 3); ++r)
    {
      const std::size_t i = static_cast<std::size_t>(std::find(recent.begin(), recent.end(), labels[r]) - recent.begin());
      if (i < index)
      {
        index = i;
        place = r;
      }
    }
    // Between a far recent point and a near difference, the shorter code
    // (their Exp-Golomb lengths, the place counted as 2 bits).
    auto length = [](std::uint64_t n) {
      int l = 0;
      while ((n + 1) >> (l + 1))
        ++l;
      return 2 * l + 1;
    };
    const std::int64_t delta = labels[0] - std::max<std::int64_t>(previousV0, 0);
    int kind = Explicit;
    if (previousV0 >= 0 && labels[0] == previousV0)
      kind = Same;
    else if (possible(successor) && labels[0] == successor)
      kind = Successor;
    else if (freshOffered && labels[0] == fresh)
      kind = Fresh;
    else if (index < recent.size() && length(index) + 2 <= length(static_cast<std::uint64_t>(std::llabs(delta))) + 1)
      kind = Recent;
    if (previousV0 >= 0)
    {
      rc.encode(flags[0], kind != Same);
    }
    if (kind > Same && possible(successor))
    {
      rc.encode(flags[1], kind != Successor);
    }
    if (kind > Successor && freshOffered)
    {
      rc.encode(flags[2], kind != Fresh);
    }
    if (kind > Fresh && !recent.empty())
    {
      rc.encode(flags[3], kind != Recent);
    }
    if (kind == Recent)
    {
      m.recentIndex[previousAnchor == Recent].encode(rc, index);
      m.place[k > 3][index == 0].encode(rc, place, std::min<std::size_t>(k, 3));
    }
    else if (kind == Explicit)
    {
      m.v0Delta.encode(rc, delta);
    }
    previousAnchor = kind;
    return kind == Recent ? Anchor{ labels[place], static_cast<u32>(place) } : Anchor{ labels[0], 0 };
  }
  Anchor decodeAnchor(RangeDecoder& rd, std::size_t k)
  {
    BitModel* flags = m.anchor[previousAnchor];
    const std::int64_t successor = previousV0 + 1, fresh = maxLabel + 1;
    const bool freshOffered = possible(fresh) && fresh != successor;
    Anchor a{ 0, 0 };
    int kind = Explicit;
    if (previousV0 >= 0 && !rd.decode(flags[0]))
      kind = Same;
    else if (possible(successor) && !rd.decode(flags[1]))
      kind = Successor;
    else if (freshOffered && !rd.decode(flags[2]))
      kind = Fresh;
    else if (!recent.empty() && !rd.decode(flags[3]))
      kind = Recent;
    if (kind == Same)
    {
      a.label = previousV0;
    }
    else if (kind == Successor)
    {
      a.label = successor;
    }
    else if (kind == Fresh)
    {
      a.label = fresh;
    }
    else if (kind == Recent)
    {
      const std::uint64_t index = m.recentIndex[previousAnchor == Recent].decode(rd);
      if (index >= recent.size())
      {
        throw corrupt("starts a cell at a point it has not used");
      }
      a.label = recent[static_cast<std::size_t>(index)];
      a.place = static_cast<u32>(m.place[k > 3][index == 0].decode(rd, std::min<std::size_t>(k, 3)));
    }
    else
    {
      a.label = std::max<std::int64_t>(previousV0, 0) + m.v0Delta.decode(rd);
      if (!possible(a.label))
      {
        throw corrupt("starts a cell at a point id out of range");
      }
    }
    previousAnchor = kind;
    return a;
  }
  ChoiceModel& firstFaceModel(std::size_t count) { return m.firstFace[std::min<std::size_t>(count, 8) - 1]; }
};

/// The truth the encoder codes, per cell: its first fan triangle (conquest
/// rank and the corner of v0 there) and its flip.
struct CellTruth
{
  const CellArray& cells;
  const Prepared& p;
  const EncodedTraversal& t;
  FanCorner first(std::size_t c) const
  {
    const u32 f = p.cellFace[c];
    return { t.faceRank[f], (3u - t.faceRotation[f]) % 3 };
  }
};

void encodeCellStream(CellCoding& cc, const CellTruth& truth, bool keepOrder, std::vector<std::uint8_t>& stream)
{
  RangeEncoder rc(stream);
  const CellArray& cells = truth.cells;
  if (keepOrder)
  {
    for (std::size_t c = 0; c < cells.numCells(); ++c)
    {
      const std::size_t k = static_cast<std::size_t>(cells.offsets[c + 1] - cells.offsets[c]);
      const bool flip = truth.p.cellFlip[c] != 0;
      cc.encodeKind(rc, cells.types[c], k);
      cc.encodeFlip(rc, flip);
      const FanCorner first = truth.first(c);
      // The cell's labels, as the decoder will see them, locate its anchor.
      const std::int64_t labels[3] = { cc.labelAt(3 * first.face + first.d), cc.labelAt(fanSecond(first, flip)),
        cc.labelAt(fanThird(first, flip)) };
      const std::vector<FanCorner> options = cc.candidates(cc.encodeAnchor(rc, labels, k), flip);
      std::size_t index = 0;
      while (index < options.size() && options[index].face != first.face)
      {
        ++index;
      }
      if (index == options.size())
      {
        internalError("the first triangle of a cell is not a candidate");
      }
      cc.firstFaceModel(options.size()).encode(rc, index, options.size());
      cc.emit(cells.types[c], k, first, 0, flip);
    }
  }
  else
  {
    std::vector<u32> faceOfRank(truth.t.faceRank.size());
    for (u32 f = 0; f < faceOfRank.size(); ++f)
    {
      faceOfRank[truth.t.faceRank[f]] = f;
    }
    for (u32 rank = 0; rank < faceOfRank.size(); ++rank)
    {
      if (cc.used[rank])
      {
        continue;
      }
      const u32 f = faceOfRank[rank];
      const std::size_t c = truth.p.faceCell[f];
      const std::size_t k = static_cast<std::size_t>(cells.offsets[c + 1] - cells.offsets[c]);
      const bool flip = truth.p.cellFlip[c] != 0;
      cc.encodeKind(rc, cells.types[c], k);
      cc.encodeFlip(rc, flip);
      // A triangle starts where the traversal met it; a polygon needs its
      // apex and the place of this triangle in its fan.
      FanCorner at{ rank, 0 };
      std::size_t j = 0;
      if (k > 3)
      {
        at.d = (3u - truth.t.faceRotation[f]) % 3;
        j = truth.p.faceFan[f];
        cc.m.apex.encode(rc, at.d, 3);
        cc.m.fanIndex.encode(rc, j);
      }
      cc.emit(cells.types[c], k, at, j, flip);
    }
  }
  rc.finish();
}

CellArray decodeCellStream(
  CellCoding& cc, const std::uint8_t* data, std::size_t size, std::size_t numCells, bool keepOrder)
{
  RangeDecoder rd(data, size);
  const std::size_t numFaces = cc.used.size();
  std::size_t facesDone = 0;
  auto check = [&](std::size_t k) {
    facesDone += k - 2;
    if (facesDone > numFaces || cc.cells.numCells() == numCells)
    {
      throw corrupt("holds more cells than it declares");
    }
    if (rd.overrun())
    {
      throw Error("The valence-coded cells end early: the file is truncated or corrupt.");
    }
  };
  if (keepOrder)
  {
    for (std::size_t c = 0; c < numCells; ++c)
    {
      cc.decodeKind(rd);
      const bool flip = cc.decodeFlip(rd);
      const Anchor anchor = cc.decodeAnchor(rd, cc.kindSize);
      const std::vector<FanCorner> options = cc.candidates(anchor, flip);
      if (options.empty())
      {
        throw corrupt("starts a cell where no triangle is free");
      }
      const std::size_t index = cc.firstFaceModel(options.size()).decode(rd, options.size());
      check(cc.kindSize);
      cc.emit(cc.kindType, cc.kindSize, options[index], 0, flip);
    }
  }
  else
  {
    for (u32 rank = 0; rank < numFaces; ++rank)
    {
      if (cc.used[rank])
      {
        continue;
      }
      cc.decodeKind(rd);
      const bool flip = cc.decodeFlip(rd);
      FanCorner at{ rank, 0 };
      std::uint64_t j = 0;
      if (cc.kindSize > 3)
      {
        at.d = static_cast<u32>(cc.m.apex.decode(rd, 3));
        j = cc.m.fanIndex.decode(rd);
        if (j > cc.kindSize - 3)
        {
          throw corrupt("places a triangle beyond the end of its polygon");
        }
      }
      check(cc.kindSize);
      cc.emit(cc.kindType, cc.kindSize, at, static_cast<std::size_t>(j), flip);
    }
  }
  if (rd.overrun())
  {
    throw Error("The valence-coded cells end early: the file is truncated or corrupt.");
  }
  if (cc.cells.numCells() != numCells || facesDone != numFaces)
  {
    throw corrupt("does not hold the cells it declares");
  }
  return std::move(cc.cells);
}

} // namespace

// ===========================================================================
// The public interface
// ===========================================================================

namespace
{
/// Flags byte of a valence stream.
constexpr std::uint8_t FlagKeepPointIds = 1;
constexpr std::uint8_t FlagKeepCellOrder = 2;
constexpr std::uint8_t FlagCopies = 4;
constexpr std::uint8_t FlagFlips = 8;
} // namespace

std::string ValenceAnalysis::describe() const
{
  std::ostringstream s;
  if (!applicable)
  {
    s << "The valence (Touma-Gotsman) coder does not apply: " << reason;
    return s.str();
  }
  s << "The valence (Touma-Gotsman) coder applies: " << numCells << (numCells == 1 ? " cell, " : " cells, ")
    << numFaces << (numFaces == 1 ? " triangle, " : " triangles, ") << numUsedPoints << " points used";
  if (numIsolatedPoints)
  {
    s << " and " << numIsolatedPoints << " unused";
  }
  s << "; " << components << (components == 1 ? " component, " : " components, ") << boundaryLoops
    << (boundaryLoops == 1 ? " boundary loop" : " boundary loops");
  if (!needsRepair())
  {
    s << "; an oriented manifold, no repair needed.";
    return s.str();
  }
  s << "; after repairs that keep the geometry and are undone on decoding:";
  const char* sep = " ";
  auto item = [&](std::size_t n, const char* what) {
    if (n)
    {
      s << sep << n << ' ' << what;
      sep = ", ";
    }
  };
  item(nonManifoldEdges, "non-manifold edges cut");
  item(orientationCuts, "edges cut where no orientation agrees");
  item(flippedCells, "cells flipped to agree with their neighbours");
  item(duplicatedPoints, "points duplicated where several fans meet");
  s << '.';
  return s.str();
}

ValenceAnalysis analyzeForValence(const CellArray& cells, std::size_t numPoints)
{
  return prepare(cells, numPoints).analysis;
}

ValenceEncoding encodeValence(const CellArray& cells, std::size_t numPoints, const ValenceOptions& options)
{
  const Prepared p = prepare(cells, numPoints);
  if (!p.analysis.applicable)
  {
    throw Error(p.analysis.reason);
  }
  std::vector<std::uint8_t> valenceStream;
  const EncodedTraversal t = encodeTraversal(p, valenceStream);
  const Conquest& q = t.conquest;
  std::vector<std::int64_t> pointOfMet(q.numMet(), -1);
  for (u32 i = 0; i < q.numMet(); ++i)
  {
    if (!q.dummy[i])
    {
      pointOfMet[i] = p.pointOf[t.preparedOf[i]];
    }
  }
  const bool hasCopies = p.analysis.duplicatedPoints > 0;
  const bool hasFlips = p.analysis.flippedCells > 0;
  const std::vector<u32> twin = twinsOf(q);

  auto assemble = [&](bool keepIds, bool keepOrder) {
    ValenceEncoding out;
    out.analysis = p.analysis;
    out.stats = q.stats;
    std::vector<std::uint8_t> pointStream, cellStream;
    PointLabels labels = encodePoints(q, twin, pointOfMet, keepIds, hasCopies, numPoints, pointStream);
    const SurfaceView view(q, twin, labels.label, numPoints);
    CellCoding cc(q, labels.label, view, numPoints, hasFlips);
    encodeCellStream(cc, CellTruth{ cells, p, t }, keepOrder, cellStream);
    out.order = std::move(labels.order);
    ByteWriter w(out.bytes);
    w.u8(static_cast<std::uint8_t>((keepIds ? FlagKeepPointIds : 0) | (keepOrder ? FlagKeepCellOrder : 0) |
      (hasCopies ? FlagCopies : 0) | (hasFlips ? FlagFlips : 0)));
    w.varint(numPoints);
    w.varint(cells.numCells());
    w.varint(p.numRealVertices);
    w.varint(p.numDummies);
    w.varint(p.numRealFaces);
    w.varint(q.stats.components);
    w.varint(valenceStream.size());
    w.varint(pointStream.size());
    w.varint(cellStream.size());
    out.cost.headerBytes = out.bytes.size();
    w.bytes(valenceStream.data(), valenceStream.size());
    w.bytes(pointStream.data(), pointStream.size());
    w.bytes(cellStream.data(), cellStream.size());
    out.cost.valenceBytes = valenceStream.size();
    out.cost.pointBytes = pointStream.size();
    out.cost.cellBytes = cellStream.size();
    return out;
  };
  // What is not required may still be kept where that is smaller: original
  // ids help predict the cell order (cells are often sorted by them), and
  // the original order of quads can cost less than their place in the
  // traversal. The decoder returns what was kept, which the caller handles
  // the same way (through `order`).
  ValenceEncoding out = assemble(options.keepPointIds, options.keepCellOrder);
  for (int variant = 1; variant < 4; ++variant)
  {
    const bool keepIds = options.keepPointIds || (variant & 1);
    const bool keepOrder = options.keepCellOrder || (variant & 2);
    if (keepIds == options.keepPointIds && keepOrder == options.keepCellOrder)
    {
      continue;
    }
    ValenceEncoding other = assemble(keepIds, keepOrder);
    if (other.bytes.size() < out.bytes.size())
    {
      out = std::move(other);
    }
  }
  return out;
}

ValenceDecoding decodeValence(
  const std::uint8_t* data, std::size_t size, std::size_t numPoints, std::uint64_t memoryLimit)
{
  ByteReader r(data, size, "valence-coded connectivity");
  const std::uint8_t flags = r.u8();
  if (flags & ~(FlagKeepPointIds | FlagKeepCellOrder | FlagCopies | FlagFlips))
  {
    throw Error("The valence-coded connectivity uses options this version does not know.");
  }
  const std::uint64_t declaredPoints = r.varint();
  if (declaredPoints != numPoints)
  {
    throw Error("The valence-coded connectivity was written for " + std::to_string(declaredPoints) +
      " points, not " + std::to_string(numPoints) + ": the file is corrupt.");
  }
  const std::uint64_t numCells = r.varint();
  const std::uint64_t numVertices = r.varint();
  const std::uint64_t numDummies = r.varint();
  const std::uint64_t numFaces = r.varint();
  const std::uint64_t numComponents = r.varint();
  const std::uint64_t valenceBytes = r.varint();
  const std::uint64_t pointBytes = r.varint();
  const std::uint64_t cellBytes = r.varint();
  if (valenceBytes > r.remaining() || pointBytes > r.remaining() - valenceBytes ||
    cellBytes != r.remaining() - valenceBytes - pointBytes)
  {
    throw Error("The valence-coded connectivity does not have the length it declares: the file is truncated or corrupt.");
  }
  // Every met vertex costs at least one binary decision (its valence), every
  // handle a merge; a closed surface has at most 2 V + 4 g faces. Checked
  // before anything is allocated.
  const double decisions = 8.0 * (double(valenceBytes) + 2.0) / MinBitsPerDecision;
  const double metVertices = double(numVertices) + double(numDummies);
  if (metVertices > decisions || metVertices >= double(MaxFaces) || numVertices < 3 ||
    double(numFaces) > 2.0 * metVertices + 4.0 * decisions || numFaces >= MaxFaces || numFaces == 0 ||
    numComponents == 0 || 3 * numComponents > numVertices || numCells == 0 || numCells > numFaces)
  {
    throw Error("The valence-coded connectivity declares impossible sizes: the file is corrupt.");
  }
  // Those bounds still let a stream of n bytes declare about 10000 n faces
  // (the models can make a decision nearly free), and the traversal
  // reserves its faces up front: a 100 kB stream could claim 12 GB. Per
  // face its corners, twins (and their sort), corner lists, use flag and
  // decoded id; per met vertex the traversal's state, slots and labels; per
  // point the id maps; per cell its type, offset and first two ids.
  checkAllocation(96.0 * double(numFaces) + 96.0 * metVertices + 16.0 * double(numPoints) +
      32.0 * double(numCells),
    "Decoding the cells", memoryLimit,
    std::to_string(numFaces) + " faces on " + std::to_string(numVertices) + " vertices");
  const std::uint8_t* stream = data + r.position();
  const Conquest q = decodeTraversal(stream, static_cast<std::size_t>(valenceBytes), static_cast<u32>(numVertices),
    static_cast<u32>(numDummies), static_cast<u32>(numFaces), static_cast<u32>(numComponents));
  stream += valenceBytes;
  const bool keepIds = flags & FlagKeepPointIds;
  std::vector<u32> twin = twinsOf(q);
  PointLabels labels = decodePoints(stream, static_cast<std::size_t>(pointBytes), q, twin, keepIds,
    (flags & FlagCopies) != 0, numPoints);
  stream += pointBytes;
  const SurfaceView view(q, std::move(twin), labels.label, numPoints);
  CellCoding cc(q, labels.label, view, numPoints, (flags & FlagFlips) != 0);
  ValenceDecoding out;
  out.keptPointIds = keepIds;
  out.cells = decodeCellStream(cc, stream, static_cast<std::size_t>(cellBytes), static_cast<std::size_t>(numCells),
    (flags & FlagKeepCellOrder) != 0);
  out.order = std::move(labels.order);
  return out;
}

} // namespace twc
