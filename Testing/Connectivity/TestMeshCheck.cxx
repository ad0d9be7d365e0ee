// SPDX-License-Identifier: BSD-3-Clause
// The CGAL mesh check on meshes whose answers are known.
#include "twcConnectivityData.h"
#include "twcMeshCheck.h"

#include <gtest/gtest.h>

using namespace twc;
using namespace twc::testing;

namespace
{
MeshReport check(const TestMesh& m, bool selfIntersections = false)
{
  return checkMesh(m.cells, m.numPoints, m.points.data(), selfIntersections);
}
} // namespace

TEST(MeshCheck, ClosedSurfacesOfKnownGenus)
{
  const MeshReport s = check(icosphere(3), true);
  EXPECT_TRUE(s.validPolygonMesh);
  EXPECT_TRUE(s.edgeManifold() && s.vertexManifold() && s.consistentlyOriented());
  ASSERT_EQ(s.components.size(), 1u);
  EXPECT_TRUE(s.components[0].closed());
  EXPECT_EQ(s.components[0].genus, 0);
  EXPECT_EQ(s.components[0].euler, 2);
  EXPECT_EQ(s.boundaryLoops, 0u);
  EXPECT_EQ(s.degenerateFaces, 0u);
  EXPECT_TRUE(s.selfIntersectionsChecked);
  EXPECT_EQ(s.selfIntersections, 0u);
  EXPECT_TRUE(s.valence.applicable);
  EXPECT_EQ(std::string(s.coder()), "valence (Touma-Gotsman)");
  EXPECT_EQ(check(torus(12, 8)).components.at(0).genus, 1);
  EXPECT_EQ(check(doubleTorus(8)).components.at(0).genus, 2);
}

TEST(MeshCheck, BoundariesComponentsAndUnusedPoints)
{
  const MeshReport s = check(sheet(6, 5));
  EXPECT_TRUE(s.validPolygonMesh);
  EXPECT_EQ(s.boundaryLoops, 1u);
  EXPECT_EQ(s.boundaryEdges, 2u * (6 + 5));
  EXPECT_EQ(s.components.at(0).genus, 0);
  const MeshReport m = check(withIsolatedPoints(merged(merged(icosphere(1), torus(8, 6)), sheet(3, 3)), 4));
  EXPECT_EQ(m.components.size(), 3u);
  EXPECT_EQ(m.unreferencedPoints, 4u);
  EXPECT_NE(m.describe().find("4 points are used by no cell"), std::string::npos) << m.describe();
}

TEST(MeshCheck, NonManifoldAndInconsistentMeshes)
{
  const MeshReport bow = check(bowTie());
  EXPECT_FALSE(bow.validPolygonMesh);
  EXPECT_TRUE(bow.edgeManifold());
  EXPECT_EQ(bow.nonManifoldVertices, 1u);
  EXPECT_TRUE(bow.valence.applicable);
  EXPECT_EQ(bow.valence.duplicatedPoints, 1u);
  const MeshReport bk = check(book());
  EXPECT_FALSE(bk.validPolygonMesh);
  EXPECT_EQ(bk.nonManifoldEdges, 1u);
  const MeshReport fl = check(withFlippedCells(sheet(6, 6), 4));
  EXPECT_FALSE(fl.validPolygonMesh);
  EXPECT_FALSE(fl.consistentlyOriented());
  EXPECT_GT(fl.inconsistentEdges, 0u);
  EXPECT_EQ(fl.components.size(), 1u);
  const MeshReport mo = check(mobius(12));
  EXPECT_FALSE(mo.consistentlyOriented());
}

TEST(MeshCheck, DegenerateDuplicateAndIntersectingFaces)
{
  TestMesh m = sheet(3, 3);
  // A sliver of zero area, a face using a point twice, a copy of face 0.
  m.points[3 * 1 + 0] = 0.5 * (m.points[0] + m.points[3 * 2]);
  m.points[3 * 1 + 1] = m.points[1];
  m.points[3 * 1 + 2] = 0.5 * (m.points[2] + m.points[3 * 2 + 2]);
  m.cells.types.insert(m.cells.types.end(), { 5, 5, 5 });
  m.cells.connectivity.insert(m.cells.connectivity.end(), { 0, 1, 2, 5, 5, 6, 0, 1, 5 });
  for (int i = 0; i < 3; ++i)
    m.cells.offsets.push_back(m.cells.offsets.back() + 3);
  const MeshReport r = check(m);
  EXPECT_GE(r.degenerateFaces, 2u);
  EXPECT_EQ(r.duplicateFaces, 1u);
  EXPECT_FALSE(r.valence.applicable);
  EXPECT_EQ(std::string(r.coder()), "general");

  // Two triangles crossing each other.
  TestMesh x;
  x.numPoints = 6;
  x.points = { 0, 0, 0, 2, 0, 0, 0, 2, 0, 0.5, 0.5, -1, 0.5, 0.5, 1, 3, 3, 0 };
  x.cells.types = { 5, 5 };
  x.cells.connectivity = { 0, 1, 2, 3, 4, 5 };
  x.cells.offsets = { 0, 3, 6 };
  const MeshReport xr = check(x, true);
  EXPECT_EQ(xr.selfIntersections, 1u);
}

TEST(MeshCheck, VolumeCellsAreCountedAndLeftToTheGeneralCoder)
{
  const MeshReport h = check(merged(hexGrid(2, 2, 2), tetGrid(1, 1, 1)));
  EXPECT_EQ(h.cellTypes.at(12), 8u);
  EXPECT_EQ(h.cellTypes.at(10), 6u);
  EXPECT_EQ(h.surfaceCells, 0u);
  EXPECT_FALSE(h.valence.applicable);
  EXPECT_NE(h.describe().find("8 hexahedra"), std::string::npos) << h.describe();
  EXPECT_NE(h.describe().find("general"), std::string::npos);
}

TEST(MeshCheck, WorksWithoutPoints)
{
  const TestMesh m = torus(8, 5);
  const MeshReport r = checkMesh(m.cells, m.numPoints, nullptr, true);
  EXPECT_EQ(r.components.at(0).genus, 1);
  EXPECT_FALSE(r.selfIntersectionsChecked);
}
