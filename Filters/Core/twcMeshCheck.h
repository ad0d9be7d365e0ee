// SPDX-License-Identifier: BSD-3-Clause
// Validation of the shared cells before coding, with CGAL (Surface_mesh and
// Polygon Mesh Processing): what the cells are, whether their surface part is
// a valid, manifold, consistently oriented polygon mesh, its boundaries,
// components and genus, degenerate and duplicate faces, points no cell uses,
// optionally self-intersections; and which connectivity coder applies.
// twcMeshCheck.cxx is the only translation unit that includes CGAL (it takes
// about 12 s and 1 GB to compile); this header is CGAL-free.
#ifndef twcMeshCheck_h
#define twcMeshCheck_h

#include "twcSequence.h"
#include "twcValenceCoder.h"

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace twc
{

/// One connected component of the surface (after CGAL has oriented it).
struct SurfaceComponent
{
  std::size_t faces = 0;
  std::size_t vertices = 0;
  std::size_t edges = 0;
  std::size_t boundaryLoops = 0;
  /// Euler characteristic V - E + F and genus (2 - chi - boundaries) / 2.
  long euler = 0;
  long genus = 0;
  bool closed() const { return boundaryLoops == 0; }
};

struct MeshReport
{
  std::size_t numPoints = 0;
  std::size_t numCells = 0;
  std::map<std::uint8_t, std::size_t> cellTypes; ///< VTK cell type -> count
  std::size_t unreferencedPoints = 0;

  // The surface: the triangles, quads and polygons (VTK 5, 9, 7).
  std::size_t surfaceCells = 0;
  std::size_t degenerateFaces = 0;  ///< a point used twice, or (with points) zero area
  std::size_t duplicateFaces = 0;   ///< faces on the same points as an earlier one
  bool validPolygonMesh = false;    ///< CGAL: the soup is an oriented 2-manifold as it is
  std::size_t nonManifoldEdges = 0; ///< edges of more than two faces
  std::size_t nonManifoldVertices = 0;
  std::size_t inconsistentEdges = 0; ///< edges run in the same direction by both their faces
  std::size_t facesToReverse = 0;    ///< CGAL reverses these to orient the surface
  std::size_t pointsDuplicated = 0;  ///< CGAL duplicates these to make it manifold
  std::size_t boundaryEdges = 0;
  std::size_t boundaryLoops = 0;
  std::vector<SurfaceComponent> components; ///< largest first

  bool selfIntersectionsChecked = false;
  std::size_t selfIntersections = 0; ///< pairs of intersecting triangles

  bool edgeManifold() const { return nonManifoldEdges == 0; }
  bool vertexManifold() const { return nonManifoldVertices == 0; }
  bool consistentlyOriented() const { return inconsistentEdges == 0 && facesToReverse == 0; }

  /// Which connectivity coder applies, and the repairs the valence coder makes.
  ValenceAnalysis valence;
  const char* coder() const { return valence.applicable ? "valence (Touma-Gotsman)" : "general"; }

  /// The report in words, one fact a line.
  std::string describe() const;
};

/// Checks `cells` over numPoints points. With firstFramePoints (3 numPoints
/// values, xyz) degenerate faces include those of zero area, and
/// self-intersections (slower, O(F log F) with a box tree) can be checked.
/// Throws twc::Error if the cells are inconsistent with numPoints.
MeshReport checkMesh(const CellArray& cells, std::size_t numPoints, const double* firstFramePoints,
  bool selfIntersections);

} // namespace twc

#endif
