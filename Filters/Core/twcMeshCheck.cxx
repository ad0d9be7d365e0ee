// SPDX-License-Identifier: BSD-3-Clause
#include "twcMeshCheck.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/shape_predicates.h>
#include <CGAL/Polygon_mesh_processing/triangulate_faces.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <iterator>
#include <numeric>
#include <sstream>

namespace twc
{

namespace
{

namespace PMP = CGAL::Polygon_mesh_processing;
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Polygon = std::vector<std::size_t>;

/// Counts what CGAL meets while it orients a soup (it reports a non-manifold
/// edge once per face, so edges are counted apart).
struct OrientationCounter : public PMP::Default_orientation_visitor
{
  std::size_t* nonManifoldVertices;
  std::size_t* reversed;
  void non_manifold_vertex(std::size_t, std::size_t) { ++*nonManifoldVertices; }
  void polygon_orientation_reversed(std::size_t) { ++*reversed; }
};

const char* typeName(std::uint8_t type)
{
  switch (type)
  {
    case 1: return "vertices";
    case 2: return "poly-vertices";
    case 3: return "lines";
    case 4: return "poly-lines";
    case 5: return "triangles";
    case 6: return "triangle strips";
    case 7: return "polygons";
    case 8: return "pixels";
    case 9: return "quads";
    case 10: return "tetrahedra";
    case 11: return "voxels";
    case 12: return "hexahedra";
    case 13: return "wedges";
    case 14: return "pyramids";
    case 15: return "pentagonal prisms";
    case 16: return "hexagonal prisms";
    default: return nullptr;
  }
}

/// "1 face", "2 faces".
std::string count(std::size_t n, const char* one, const char* many)
{
  return std::to_string(n) + ' ' + (n == 1 ? one : many);
}

} // namespace

MeshReport checkMesh(const CellArray& cells, std::size_t numPoints, const double* firstFramePoints,
  bool selfIntersections)
{
  cells.validate(numPoints);
  MeshReport r;
  r.numPoints = numPoints;
  r.numCells = cells.numCells();
  std::vector<std::uint8_t> used(numPoints, 0);
  for (std::int64_t id : cells.connectivity)
  {
    used[id] = 1;
  }
  r.unreferencedPoints = static_cast<std::size_t>(std::count(used.begin(), used.end(), 0));

  // The surface soup; faces that use a point twice are counted and left out
  // (CGAL's soup functions require proper polygons).
  std::vector<Polygon> polygons;
  for (std::size_t c = 0; c < cells.numCells(); ++c)
  {
    const std::uint8_t type = cells.types[c];
    ++r.cellTypes[type];
    if (type != 5 && type != 7 && type != 9)
    {
      continue;
    }
    ++r.surfaceCells;
    Polygon p(cells.connectivity.begin() + cells.offsets[c], cells.connectivity.begin() + cells.offsets[c + 1]);
    Polygon sorted(p);
    std::sort(sorted.begin(), sorted.end());
    if (p.size() < 3 || std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end())
    {
      ++r.degenerateFaces;
      continue;
    }
    polygons.push_back(std::move(p));
  }
  r.valence = analyzeForValence(cells, numPoints);
  if (polygons.empty())
  {
    return r;
  }

  // Faces on the same points, and the edges: how many faces each has and in
  // which directions they run it.
  {
    std::vector<Polygon> sets;
    sets.reserve(polygons.size());
    for (const Polygon& p : polygons)
    {
      sets.emplace_back(p);
      std::sort(sets.back().begin(), sets.back().end());
    }
    std::sort(sets.begin(), sets.end());
    for (std::size_t i = 1; i < sets.size(); ++i)
    {
      r.duplicateFaces += sets[i] == sets[i - 1];
    }
    std::vector<std::pair<std::pair<std::size_t, std::size_t>, int>> edges; // (min, max), +1 if min -> max
    for (const Polygon& p : polygons)
    {
      for (std::size_t i = 0; i < p.size(); ++i)
      {
        const std::size_t a = p[i], b = p[(i + 1) % p.size()];
        edges.push_back({ std::minmax(a, b), a < b ? 1 : -1 });
      }
    }
    std::sort(edges.begin(), edges.end());
    for (std::size_t i = 0; i < edges.size();)
    {
      std::size_t j = i;
      int forward = 0;
      while (j < edges.size() && edges[j].first == edges[i].first)
      {
        forward += edges[j].second > 0;
        ++j;
      }
      const std::size_t n = j - i;
      r.boundaryEdges += n == 1;
      r.nonManifoldEdges += n > 2;
      r.inconsistentEdges += n == 2 && (forward == 0 || forward == 2);
      i = j;
    }
  }

  std::vector<Point> points(numPoints, Point(0, 0, 0));
  if (firstFramePoints)
  {
    for (std::size_t v = 0; v < numPoints; ++v)
    {
      points[v] = Point(firstFramePoints[3 * v], firstFramePoints[3 * v + 1], firstFramePoints[3 * v + 2]);
    }
  }
  r.validPolygonMesh = PMP::is_polygon_soup_a_polygon_mesh(polygons);

  // CGAL orients the soup, reversing faces and duplicating points where it
  // must (non-manifold points and edges); the result is a valid mesh whose
  // components, boundaries and genus are those of the surface.
  std::vector<Point> orientedPoints(points);
  std::vector<Polygon> oriented(polygons);
  OrientationCounter counter;
  counter.nonManifoldVertices = &r.nonManifoldVertices;
  counter.reversed = &r.facesToReverse;
  PMP::orient_polygon_soup(orientedPoints, oriented, CGAL::parameters::visitor(counter));
  r.pointsDuplicated = orientedPoints.size() - points.size();
  Mesh mesh;
  PMP::polygon_soup_to_polygon_mesh(orientedPoints, oriented, mesh);

  auto componentOf = mesh.add_property_map<Mesh::Face_index, std::size_t>("f:component", 0).first;
  const std::size_t numComponents = PMP::connected_components(mesh, componentOf);
  r.components.resize(numComponents);
  for (Mesh::Face_index f : mesh.faces())
  {
    ++r.components[componentOf[f]].faces;
  }
  for (Mesh::Vertex_index v : mesh.vertices())
  {
    const Mesh::Halfedge_index h = mesh.halfedge(v);
    if (h != Mesh::null_halfedge())
    {
      const Mesh::Face_index f = mesh.is_border(h) ? mesh.face(mesh.opposite(h)) : mesh.face(h);
      ++r.components[componentOf[f]].vertices;
    }
  }
  for (Mesh::Edge_index e : mesh.edges())
  {
    const Mesh::Halfedge_index h = mesh.halfedge(e);
    const Mesh::Face_index f = mesh.is_border(h) ? mesh.face(mesh.opposite(h)) : mesh.face(h);
    ++r.components[componentOf[f]].edges;
  }
  std::vector<Mesh::Halfedge_index> cycles;
  PMP::extract_boundary_cycles(mesh, std::back_inserter(cycles));
  r.boundaryLoops = cycles.size();
  for (Mesh::Halfedge_index h : cycles)
  {
    ++r.components[componentOf[mesh.face(mesh.opposite(h))]].boundaryLoops;
  }
  for (SurfaceComponent& c : r.components)
  {
    c.euler = long(c.vertices) - long(c.edges) + long(c.faces);
    c.genus = (2 - c.euler - long(c.boundaryLoops)) / 2;
  }
  std::stable_sort(r.components.begin(), r.components.end(),
    [](const SurfaceComponent& a, const SurfaceComponent& b) { return a.faces > b.faces; });

  if (firstFramePoints)
  {
    for (Mesh::Face_index f : mesh.faces())
    {
      if (CGAL::is_triangle(mesh.halfedge(f), mesh) && PMP::is_degenerate_triangle_face(f, mesh))
      {
        ++r.degenerateFaces;
      }
    }
    if (selfIntersections)
    {
      // CGAL intersects triangles: polygons are triangulated first (in a copy).
      Mesh triangles(mesh);
      PMP::triangulate_faces(triangles);
      std::vector<std::pair<Mesh::Face_index, Mesh::Face_index>> pairs;
      PMP::self_intersections(triangles, std::back_inserter(pairs));
      r.selfIntersections = pairs.size();
      r.selfIntersectionsChecked = true;
    }
  }
  return r;
}

std::string MeshReport::describe() const
{
  std::ostringstream s;
  s << count(numPoints, "point", "points") << ", " << count(numCells, "cell", "cells") << ":";
  const char* sep = " ";
  for (const auto& t : cellTypes)
  {
    const char* name = typeName(t.first);
    s << sep << t.second << ' ';
    if (name)
      s << name;
    else
      s << "cells of VTK type " << int(t.first);
    sep = ", ";
  }
  s << ".\n";
  if (unreferencedPoints)
  {
    s << count(unreferencedPoints, "point is", "points are") << " used by no cell.\n";
  }
  if (surfaceCells == 0)
  {
    s << "There is no surface (no triangles, quads or polygons).\n";
  }
  else
  {
    s << "Surface: " << count(surfaceCells, "face", "faces") << "; "
      << (validPolygonMesh ? "a valid polygon mesh (oriented 2-manifold)" : "not a valid polygon mesh as it is")
      << ".\n";
    s << "  edge-manifold: " << (edgeManifold() ? "yes" : "no");
    if (!edgeManifold())
      s << " (" << count(nonManifoldEdges, "edge", "edges") << " with more than two faces)";
    s << "; vertex-manifold: " << (vertexManifold() ? "yes" : "no");
    if (!vertexManifold())
      s << " (" << count(nonManifoldVertices, "point", "points") << " where several fans meet)";
    s << "; consistently oriented: " << (consistentlyOriented() ? "yes" : "no");
    if (!consistentlyOriented())
      s << " (" << count(inconsistentEdges, "edge", "edges") << " run the same way by both faces; "
        << count(facesToReverse, "face", "faces") << " to reverse)";
    s << ".\n";
    if (pointsDuplicated)
      s << "  CGAL duplicates " << count(pointsDuplicated, "point", "points") << " to make it a manifold.\n";
    s << "  " << count(boundaryLoops, "boundary loop", "boundary loops") << " ("
      << count(boundaryEdges, "boundary edge", "boundary edges") << "), "
      << count(components.size(), "component", "components") << ":";
    const std::size_t shown = std::min<std::size_t>(components.size(), 8);
    for (std::size_t i = 0; i < shown; ++i)
    {
      const SurfaceComponent& c = components[i];
      s << (i ? "; " : " ") << count(c.faces, "face", "faces") << ", " << (c.closed() ? "closed" : "open")
        << ", genus " << c.genus;
      if (!c.closed())
        s << " with " << count(c.boundaryLoops, "hole", "holes");
    }
    if (shown < components.size())
      s << "; and " << components.size() - shown << " more";
    s << ".\n";
    s << "  degenerate faces: " << degenerateFaces << "; duplicate faces: " << duplicateFaces;
    if (selfIntersectionsChecked)
      s << "; self-intersections: " << count(selfIntersections, "pair", "pairs") << " of triangles";
    s << ".\n";
  }
  s << "Connectivity coder: " << coder() << ". " << valence.describe() << '\n';
  return s.str();
}

} // namespace twc
