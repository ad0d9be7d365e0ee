// SPDX-License-Identifier: BSD-3-Clause
// Touma-Gotsman valence coding of surface connectivity (Touma and Gotsman,
// "Triangle mesh compression", Graphics Interface 1998), the connectivity
// coder of Payan and Antonini's animated-mesh codec.
//
// The encoder conquers the mesh from a seed triangle, keeping the boundary of
// the conquered region as cyclic "active lists"; around one focus vertex at a
// time it meets each new vertex and writes its valence (ADD), or meets a
// vertex already on the current list (SPLIT, with its offset) or on a list
// put aside (MERGE, for genus > 0). The next focus is the vertex with the
// fewest free edges near the last one (after Alliez and Desbrun), which keeps
// SPLITs rare. Boundaries are closed by one dummy vertex per boundary loop;
// components are coded one after the other. The symbols
// are coded with adaptive binary arithmetic coding (twcRangeCoder.h), the
// valences with contexts from the previous valence. The order in which
// vertices are met is the traversal order: it is spatially coherent and is
// the order in which a codec should code coordinates.
//
// On top of that, so that decoding gives back exactly the input cells:
// - surfaces made of triangles, quads and polygons are coded (polygons as
//   triangle fans whose grouping is implied, not coded);
// - surfaces that are not manifold or not consistently oriented are repaired
//   in a way that keeps the geometry: non-manifold edges and orientation
//   conflicts become cuts, faces are flipped to agree with their neighbours,
//   and a point used by several fans is duplicated; what is needed to undo
//   the repair (flip bits, which vertices are copies) is stored;
// - the original point ids (a permutation of the traversal order) and the
//   original cell order, rotation and orientation are coded compactly from
//   what the decoder already knows; either can be dropped (ValenceOptions).
// Meshes this coder cannot take (other cell types, degenerate or duplicate
// faces, repairs that do not give a manifold) are for the general coder
// (twcCellCoder.h); analyzeForValence says which in words.
//
// docs/CONNECTIVITY.md gives the stream format.
#ifndef twcValenceCoder_h
#define twcValenceCoder_h

#include "twcSequence.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace twc
{

/// What the decoder must give back beyond the connectivity itself. The coder
/// keeps more where that is smaller (original ids can make the cell order
/// cheaper to code, the original order of quads cheaper than their place in
/// the traversal); the decoder returns what was kept (see ValenceDecoding).
struct ValenceOptions
{
  /// Decoded cells use the original point ids (else ids are the traversal
  /// order: point i is the i-th point met, the points no cell uses last).
  bool keepPointIds = true;
  /// Decoded cells come in their original order, each starting at its
  /// original first point (else in traversal order, each starting where the
  /// traversal met it). Orientation is kept in both cases.
  bool keepCellOrder = true;
};

/// Whether the valence coder applies to a set of cells, and the repairs it
/// needs. Computed without geometry, in linear time.
struct ValenceAnalysis
{
  bool applicable = false;
  std::string reason; ///< why not, in words (empty if applicable)

  std::size_t numCells = 0;
  std::size_t numFaces = 0;            ///< triangles after fanning polygons
  std::size_t numUsedPoints = 0;       ///< points some cell uses
  std::size_t numIsolatedPoints = 0;   ///< points no cell uses
  std::size_t nonManifoldEdges = 0;    ///< edges with more than two faces (cut)
  std::size_t orientationCuts = 0;     ///< edges cut because no flip makes both faces agree
  std::size_t flippedCells = 0;        ///< cells flipped to agree with their neighbours
  std::size_t duplicatedPoints = 0;    ///< extra vertices made for points used by several fans
  std::size_t boundaryLoops = 0;       ///< after the repairs
  std::size_t components = 0;          ///< after the repairs
  bool needsRepair() const
  {
    return nonManifoldEdges + orientationCuts + flippedCells + duplicatedPoints > 0;
  }
  /// One paragraph in words.
  std::string describe() const;
};

/// Checks the cells; never throws for a mesh the coder cannot take (it says
/// why in `reason`), only for cells inconsistent with numPoints.
ValenceAnalysis analyzeForValence(const CellArray& cells, std::size_t numPoints);

/// Sizes of the parts of a valence stream, for reports.
struct ValenceCost
{
  std::size_t headerBytes = 0;
  std::size_t valenceBytes = 0; ///< the Touma-Gotsman symbols (valences, splits, merges)
  std::size_t pointBytes = 0;   ///< copies of duplicated points and the point-id permutation
  std::size_t cellBytes = 0;    ///< cell kinds, order, rotation and orientation
  std::size_t total() const { return headerBytes + valenceBytes + pointBytes + cellBytes; }
};

/// Counts of the traversal, for reports and tests.
struct ValenceStats
{
  std::size_t vertices = 0;   ///< coded vertices, copies included, dummies not
  std::size_t dummies = 0;    ///< one per boundary loop
  std::size_t splits = 0;
  std::size_t merges = 0;
  std::size_t components = 0;
};

struct ValenceEncoding
{
  std::vector<std::uint8_t> bytes;
  /// order[i] = original id of the i-th point met in the traversal, the
  /// points no cell uses last, ascending: a permutation of [0, numPoints).
  std::vector<std::int64_t> order;
  ValenceCost cost;
  ValenceStats stats;
  ValenceAnalysis analysis;
};

/// Encodes the cells (triangles, quads, polygons: VTK types 5, 9, 7) of a
/// surface with numPoints points. Throws twc::Error with analysis.reason when
/// the coder does not apply (check analyzeForValence first to choose).
ValenceEncoding encodeValence(
  const CellArray& cells, std::size_t numPoints, const ValenceOptions& options = {});

struct ValenceDecoding
{
  /// In the original order and rotations when that was kept (always with
  /// keepCellOrder), else in traversal order. Point ids: see `order`.
  CellArray cells;
  /// Point order[i] of `cells` is the i-th point of the traversal (the
  /// order in which a codec codes coordinates). With the original ids kept
  /// this is ValenceEncoding::order and the cells use the original ids; else
  /// it is the identity and the cells use traversal ids.
  std::vector<std::int64_t> order;
  /// The stream kept the original point ids (else `cells` use traversal ids).
  bool keptPointIds = true;
};

/// The inverse. Checks every size against the bytes there, and the memory
/// the decoding takes against `memoryLimit` (bytes; 0 for
/// defaultMemoryLimit()), before allocating; throws twc::Error in words on
/// a truncated, damaged or inconsistent stream.
ValenceDecoding decodeValence(
  const std::uint8_t* data, std::size_t size, std::size_t numPoints, std::uint64_t memoryLimit = 0);

} // namespace twc

#endif
