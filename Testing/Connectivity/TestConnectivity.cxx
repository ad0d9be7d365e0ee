// SPDX-License-Identifier: BSD-3-Clause
// Round trips of the connectivity coders (Touma-Gotsman valence coder and
// general cell coder) on synthetic meshes of known topology and on every
// sequence of ../shared/data: exact cells, exact point order; and decoders
// that reject truncated, extended and damaged streams with twc::Error.
#include "twcCellCoder.h"
#include "twcConnectivityData.h"
#include "twcValenceCoder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <set>

using namespace twc;
using namespace twc::testing;

namespace
{

bool isPermutation(const std::vector<std::int64_t>& order, std::size_t n)
{
  std::vector<std::int64_t> sorted(order);
  std::sort(sorted.begin(), sorted.end());
  std::vector<std::int64_t> identity(n);
  std::iota(identity.begin(), identity.end(), std::int64_t(0));
  return sorted == identity;
}

/// Each cell as (type, its ids rotated to start at the smallest): equal
/// multisets mean the same cells in any order and rotation.
std::multiset<std::vector<std::int64_t>> canonicalCells(const CellArray& cells)
{
  std::multiset<std::vector<std::int64_t>> out;
  for (std::size_t c = 0; c < cells.numCells(); ++c)
  {
    std::vector<std::int64_t> ids(cells.connectivity.begin() + cells.offsets[c],
      cells.connectivity.begin() + cells.offsets[c + 1]);
    std::rotate(ids.begin(), std::min_element(ids.begin(), ids.end()), ids.end());
    ids.insert(ids.begin(), cells.types[c]);
    out.insert(ids);
  }
  return out;
}

/// Decoded cells in original ids: decoded point d.order[i] is traversal
/// vertex i, which is original point original[i].
CellArray inOriginalIds(const ValenceDecoding& d, const std::vector<std::int64_t>& original)
{
  std::vector<std::int64_t> traversalOf(d.order.size());
  for (std::size_t i = 0; i < d.order.size(); ++i)
  {
    traversalOf[d.order[i]] = static_cast<std::int64_t>(i);
  }
  CellArray cells = d.cells;
  for (auto& id : cells.connectivity)
  {
    id = original[traversalOf[id]];
  }
  return cells;
}

/// The valence coder with every option gives back what each promises.
void checkValence(const TestMesh& m)
{
  SCOPED_TRACE(m.name);
  const ValenceEncoding e = encodeValence(m.cells, m.numPoints);
  ASSERT_TRUE(isPermutation(e.order, m.numPoints));
  const ValenceDecoding d = decodeValence(e.bytes.data(), e.bytes.size(), m.numPoints);
  EXPECT_TRUE(d.cells == m.cells) << "cells differ";
  EXPECT_EQ(d.order, e.order);
  EXPECT_EQ(e.cost.total(), e.bytes.size());

  ValenceOptions traversal;
  traversal.keepPointIds = false;
  const ValenceEncoding et = encodeValence(m.cells, m.numPoints, traversal);
  EXPECT_EQ(et.order, e.order); // the traversal does not depend on the options
  const ValenceDecoding dt = decodeValence(et.bytes.data(), et.bytes.size(), m.numPoints);
  EXPECT_TRUE(isPermutation(dt.order, m.numPoints));
  EXPECT_TRUE(inOriginalIds(dt, et.order) == m.cells) << "cells in traversal ids differ";

  ValenceOptions canonical = traversal;
  canonical.keepCellOrder = false;
  const ValenceEncoding ec = encodeValence(m.cells, m.numPoints, canonical);
  const ValenceDecoding dc = decodeValence(ec.bytes.data(), ec.bytes.size(), m.numPoints);
  EXPECT_EQ(canonicalCells(inOriginalIds(dc, ec.order)), canonicalCells(m.cells))
    << "canonical cells differ";

  ValenceOptions idsOnly;
  idsOnly.keepCellOrder = false;
  const ValenceEncoding ei = encodeValence(m.cells, m.numPoints, idsOnly);
  const ValenceDecoding di = decodeValence(ei.bytes.data(), ei.bytes.size(), m.numPoints);
  EXPECT_EQ(di.order, e.order);
  EXPECT_EQ(canonicalCells(di.cells), canonicalCells(m.cells));
  // Dropping what is not needed never costs more.
  EXPECT_LE(et.cost.total(), e.cost.total());
  EXPECT_LE(ec.cost.total(), et.cost.total());
  EXPECT_LE(ei.cost.total(), e.cost.total());
}

void checkGeneral(const TestMesh& m)
{
  SCOPED_TRACE(m.name);
  std::vector<std::uint8_t> bytes;
  const CellCodingCost cost = encodeCells(m.cells, m.numPoints, bytes);
  EXPECT_EQ(cost.total(), bytes.size());
  EXPECT_TRUE(decodeCells(bytes.data(), bytes.size(), m.numPoints) == m.cells);
}

/// Every strict prefix and an extension must be rejected with twc::Error;
/// damaged bytes must give twc::Error or cells, never anything else.
template <class Decode>
void checkDamage(const std::vector<std::uint8_t>& bytes, Decode decode)
{
  const std::size_t step = std::max<std::size_t>(1, bytes.size() / 300);
  for (std::size_t n = 0; n < bytes.size(); n += step)
  {
    std::vector<std::uint8_t> prefix(bytes.begin(), bytes.begin() + n);
    EXPECT_THROW(decode(prefix), Error) << "prefix of " << n << " bytes accepted";
  }
  std::vector<std::uint8_t> longer(bytes);
  longer.push_back(0);
  EXPECT_THROW(decode(longer), Error) << "trailing byte accepted";
  std::uint32_t s = 12345;
  for (int trial = 0; trial < 300; ++trial)
  {
    std::vector<std::uint8_t> damaged(bytes);
    s = s * 1664525u + 1013904223u;
    damaged[(s >> 8) % damaged.size()] ^= static_cast<std::uint8_t>(1u << ((s >> 4) & 7));
    try
    {
      decode(damaged);
    }
    catch (const Error&)
    {
    }
  }
}

/// The smallest surfaces: one triangle, two, a tetrahedron, a hexagon.
std::vector<TestMesh> tinySurfaces()
{
  std::vector<TestMesh> out(4);
  const std::vector<std::vector<std::int64_t>> cells[4] = { { { 0, 1, 2 } }, { { 0, 1, 2 }, { 2, 1, 3 } },
    { { 0, 2, 1 }, { 0, 1, 3 }, { 1, 2, 3 }, { 2, 0, 3 } }, { { 0, 1, 2, 3, 4, 5 } } };
  for (int i = 0; i < 4; ++i)
  {
    out[i].name = "tiny" + std::to_string(i);
    for (const auto& c : cells[i])
    {
      out[i].cells.types.push_back(c.size() == 3 ? 5 : 7);
      out[i].cells.connectivity.insert(out[i].cells.connectivity.end(), c.begin(), c.end());
      out[i].cells.offsets.push_back(static_cast<std::int64_t>(out[i].cells.connectivity.size()));
      for (std::int64_t id : c)
        out[i].numPoints = std::max<std::size_t>(out[i].numPoints, static_cast<std::size_t>(id) + 1);
    }
    out[i].points.assign(3 * out[i].numPoints, 0.0);
  }
  return out;
}

std::vector<TestMesh> surfaces()
{
  return { icosphere(3), torus(12, 8), doubleTorus(8), sheet(9, 7), merged(merged(icosphere(2), torus(9, 6)), sheet(4, 4)),
    withIsolatedPoints(icosphere(2), 7), bowTie(), book(), mobius(12), withFlippedCells(sheet(8, 8), 5),
    quadSheet(10, 8, false), quadSheet(11, 9, true), shuffled(quadSheet(11, 9, true), 7), shuffled(torus(10, 7), 3),
    shuffled(withIsolatedPoints(withFlippedCells(merged(bowTie(), doubleTorus(6)), 3), 5), 11) };
}

} // namespace

TEST(ValenceCoder, ExactRoundTripOnSurfaces)
{
  for (const TestMesh& m : surfaces())
  {
    checkValence(m);
  }
  for (const TestMesh& m : tinySurfaces())
  {
    checkValence(m);
    checkGeneral(m);
  }
}

TEST(ValenceCoder, TopologyIsWhatItShouldBe)
{
  const ValenceEncoding sphere = encodeValence(icosphere(3).cells, icosphere(3).numPoints);
  EXPECT_EQ(sphere.stats.merges, 0u);
  EXPECT_EQ(sphere.stats.dummies, 0u);
  EXPECT_EQ(sphere.stats.components, 1u);
  EXPECT_FALSE(sphere.analysis.needsRepair());
  const TestMesh t = torus(12, 8);
  EXPECT_EQ(encodeValence(t.cells, t.numPoints).stats.merges, 1u); // genus 1
  const TestMesh dt = doubleTorus(8);
  EXPECT_EQ(encodeValence(dt.cells, dt.numPoints).stats.merges, 2u); // genus 2
  const TestMesh s = sheet(9, 7);
  const ValenceEncoding se = encodeValence(s.cells, s.numPoints);
  EXPECT_EQ(se.stats.dummies, 1u);
  EXPECT_EQ(se.analysis.boundaryLoops, 1u);
  const TestMesh three = merged(merged(icosphere(2), torus(9, 6)), sheet(4, 4));
  EXPECT_EQ(encodeValence(three.cells, three.numPoints).stats.components, 3u);
  const TestMesh iso = withIsolatedPoints(icosphere(2), 7);
  EXPECT_EQ(analyzeForValence(iso.cells, iso.numPoints).numIsolatedPoints, 7u);
}

TEST(ValenceCoder, RepairsAreCountedAndUndone)
{
  const TestMesh bow = bowTie();
  const ValenceAnalysis b = analyzeForValence(bow.cells, bow.numPoints);
  EXPECT_TRUE(b.applicable) << b.reason;
  EXPECT_EQ(b.duplicatedPoints, 1u);
  const TestMesh bk = book();
  const ValenceAnalysis k = analyzeForValence(bk.cells, bk.numPoints);
  EXPECT_TRUE(k.applicable) << k.reason;
  EXPECT_EQ(k.nonManifoldEdges, 1u);
  const TestMesh mo = mobius(12);
  const ValenceAnalysis mb = analyzeForValence(mo.cells, mo.numPoints);
  EXPECT_TRUE(mb.applicable) << mb.reason;
  EXPECT_GE(mb.orientationCuts, 1u);
  const TestMesh fl = withFlippedCells(sheet(8, 8), 5);
  const ValenceAnalysis f = analyzeForValence(fl.cells, fl.numPoints);
  EXPECT_EQ(f.flippedCells, (fl.cells.numCells() + 4) / 5);
  EXPECT_EQ(f.orientationCuts, 0u);
  EXPECT_NE(f.describe().find("flipped"), std::string::npos);
}

TEST(ValenceCoder, SaysWhyItDoesNotApply)
{
  const TestMesh hex = hexGrid(2, 2, 2);
  const ValenceAnalysis h = analyzeForValence(hex.cells, hex.numPoints);
  EXPECT_FALSE(h.applicable);
  EXPECT_NE(h.reason.find("hexahedron"), std::string::npos) << h.reason;
  EXPECT_THROW(encodeValence(hex.cells, hex.numPoints), Error);

  TestMesh degenerate = sheet(3, 3);
  degenerate.cells.connectivity[1] = degenerate.cells.connectivity[0];
  const ValenceAnalysis d = analyzeForValence(degenerate.cells, degenerate.numPoints);
  EXPECT_FALSE(d.applicable);
  EXPECT_NE(d.reason.find("twice"), std::string::npos) << d.reason;

  TestMesh duplicate = sheet(3, 3);
  duplicate.cells.types.push_back(5);
  duplicate.cells.connectivity.insert(duplicate.cells.connectivity.end(), { 0, 1, 5 });
  duplicate.cells.offsets.push_back(static_cast<std::int64_t>(duplicate.cells.connectivity.size()));
  const ValenceAnalysis u = analyzeForValence(duplicate.cells, duplicate.numPoints);
  EXPECT_FALSE(u.applicable);
  EXPECT_NE(u.reason.find("duplicate"), std::string::npos) << u.reason;
}

TEST(GeneralCoder, ExactRoundTripOnAnyCells)
{
  for (const TestMesh& m : surfaces())
  {
    checkGeneral(m);
  }
  for (const TestMesh& m : { hexGrid(5, 4, 3), tetGrid(3, 3, 2), shuffled(hexGrid(4, 4, 4), 5),
         merged(hexGrid(2, 2, 2), merged(tetGrid(2, 1, 1), quadSheet(3, 3, true))) })
  {
    checkGeneral(m);
  }
  // Unusual but legal input: no cells, cells of unknown type, big ids.
  TestMesh empty;
  empty.numPoints = 5;
  checkGeneral(empty);
  TestMesh odd = quadSheet(3, 3, false);
  odd.cells.types[2] = 200;
  odd.numPoints += 1000000;
  odd.cells.connectivity.back() = static_cast<std::int64_t>(odd.numPoints - 1);
  checkGeneral(odd);
}

TEST(GeneralCoder, FirstUseOrder)
{
  const TestMesh m = withIsolatedPoints(sheet(3, 3), 3);
  const std::vector<std::int64_t> order = firstUseOrder(m.cells, m.numPoints);
  EXPECT_TRUE(isPermutation(order, m.numPoints));
  EXPECT_EQ(order[0], m.cells.connectivity[0]);
}

TEST(Decoders, RejectDamagedStreams)
{
  const TestMesh m = shuffled(withIsolatedPoints(withFlippedCells(merged(bowTie(), torus(8, 6)), 4), 3), 9);
  const ValenceEncoding e = encodeValence(m.cells, m.numPoints);
  checkDamage(e.bytes, [&](const std::vector<std::uint8_t>& b) { decodeValence(b.data(), b.size(), m.numPoints); });
  ValenceOptions canonical;
  canonical.keepPointIds = false;
  canonical.keepCellOrder = false;
  const ValenceEncoding ec = encodeValence(quadSheet(9, 9, true).cells, quadSheet(9, 9, true).numPoints, canonical);
  checkDamage(ec.bytes, [&](const std::vector<std::uint8_t>& b) {
    decodeValence(b.data(), b.size(), quadSheet(9, 9, true).numPoints);
  });
  const TestMesh v = merged(hexGrid(3, 3, 2), quadSheet(4, 4, true));
  std::vector<std::uint8_t> g;
  encodeCells(v.cells, v.numPoints, g);
  checkDamage(g, [&](const std::vector<std::uint8_t>& b) { decodeCells(b.data(), b.size(), v.numPoints); });
  // The wrong number of points is an error, not a misreading.
  EXPECT_THROW(decodeValence(e.bytes.data(), e.bytes.size(), m.numPoints + 1), Error);
  EXPECT_THROW(decodeCells(g.data(), g.size(), v.numPoints - 1), Error);
}

TEST(Decoders, RejectAbsurdSizesBeforeAllocating)
{
  // Headers that declare 2^40 cells or vertices in a few bytes.
  std::vector<std::uint8_t> cells = { 0x80, 0x80, 0x80, 0x80, 0x80, 0x20, 0x05, 0x05, 0x01, 0, 0, 0, 0, 0 };
  EXPECT_THROW(decodeCells(cells.data(), cells.size(), 5), Error);
  std::vector<std::uint8_t> valence = { 3, 5, 1, 0x80, 0x80, 0x80, 0x80, 0x80, 0x20, 0, 2, 1, 1, 1, 1 };
  EXPECT_THROW(decodeValence(valence.data(), valence.size(), 5), Error);
}

TEST(SharedData, EverySequenceRoundTrips)
{
  const std::vector<TestMesh> meshes = sharedMeshes(TWC_SHARED_DATA_DIR);
  if (meshes.empty())
  {
    GTEST_SKIP() << "The shared data folder " << TWC_SHARED_DATA_DIR
                 << " is absent: set TWC_SHARED_DATA_DIR to test on the real sequences.";
  }
  for (const TestMesh& m : meshes)
  {
    checkGeneral(m);
    const ValenceAnalysis a = analyzeForValence(m.cells, m.numPoints);
    if (a.applicable)
    {
      checkValence(m);
    }
    else
    {
      // Only the volume meshes are left to the general coder.
      EXPECT_NE(a.reason.find("hexahedron"), std::string::npos) << m.name << ": " << a.reason;
    }
  }
}

TEST(SharedData, ValencesOfClosedGenusZeroMeshesCostAboutTwoBits)
{
  const std::vector<TestMesh> meshes = sharedMeshes(TWC_SHARED_DATA_DIR);
  if (meshes.empty())
  {
    GTEST_SKIP() << "The shared data folder " << TWC_SHARED_DATA_DIR << " is absent.";
  }
  for (const TestMesh& m : meshes)
  {
    if (m.name == "cow" || m.name == "dance" || m.name == "gltf-cesiumman" || m.name == "vlasic-crane")
    {
      const ValenceEncoding e = encodeValence(m.cells, m.numPoints);
      EXPECT_LT(8.0 * double(e.cost.valenceBytes) / double(m.numPoints), 2.25) << m.name;
    }
  }
}
