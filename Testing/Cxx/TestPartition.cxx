// SPDX-License-Identifier: BSD-3-Clause
// twc::partitionCells (IO/twcVTKPartition.h), the pieces of `twc encode
// --pieces`: on the generated wave example and on hexahedral grids built here,
// the pieces must cover every cell once, be balanced and be spatial (few
// points on the cuts, where a random split would put nearly all of them).
#include "twcVTKPartition.h"
#include "twcVTKSequence.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

using namespace twc;

namespace
{
/// nx x ny x nz unit hexahedra (VTK_HEXAHEDRON = 12), one frame, or every
/// point at the origin when `collapsed`.
Sequence hexGrid(int nx, int ny, int nz, bool collapsed = false)
{
  Sequence s;
  s.kind = DatasetKind::UnstructuredGrid;
  s.scalar = ScalarKind::Float64;
  s.numFrames = 1;
  s.times = { 0.0 };
  s.numPoints = static_cast<std::size_t>(nx + 1) * (ny + 1) * (nz + 1);
  s.allocatePoints();
  auto id = [&](int i, int j, int k)
  { return (static_cast<std::int64_t>(k) * (ny + 1) + j) * (nx + 1) + i; };
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i)
      {
        double* p = &s.points64[3 * id(i, j, k)];
        p[0] = collapsed ? 0 : i;
        p[1] = collapsed ? 0 : j;
        p[2] = collapsed ? 0 : k;
      }
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
      {
        s.cells.types.push_back(12);
        for (const std::int64_t v : { id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k),
               id(i, j + 1, k), id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1),
               id(i, j + 1, k + 1) })
        {
          s.cells.connectivity.push_back(v);
        }
        s.cells.offsets.push_back(static_cast<std::int64_t>(s.cells.connectivity.size()));
      }
  return s;
}

/// The message of the twc::Error that `f` throws, or "" if it throws none.
std::string errorOf(const std::function<void()>& f)
{
  try
  {
    f();
  }
  catch (const Error& e)
  {
    return e.what();
  }
  return "";
}

/// The requirements of `--pieces` on `seq` for 2, 3, 4, 5, 6 and 8 pieces
/// (VTK's kd-tree makes powers of two; the others group its leaves), with
/// the figures printed for the record.
void checkPieces(const Sequence& seq, const std::string& name)
{
  const std::size_t cells = seq.cells.numCells();
  for (const std::size_t pieces : { 2u, 3u, 4u, 5u, 6u, 8u })
  {
    SCOPED_TRACE(name + ", " + std::to_string(pieces) + " pieces");
    const auto start = std::chrono::steady_clock::now();
    const std::vector<std::uint32_t> piece = partitionCells(seq, pieces);
    const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ASSERT_EQ(piece.size(), cells);

    std::vector<std::size_t> size(pieces, 0);
    for (const std::uint32_t p : piece)
    {
      ASSERT_LT(p, pieces);
      ++size[p];
    }
    for (std::size_t p = 0; p < pieces; ++p)
    {
      EXPECT_GT(size[p], 0u) << "piece " << p << " is empty";
    }
    const std::size_t largest = *std::max_element(size.begin(), size.end());
    const double balance = static_cast<double>(largest) * pieces / cells;
    EXPECT_LE(balance, 1.5) << "the largest piece holds " << largest << " of " << cells << " cells";

    // A point is on a cut when cells of two pieces use it.
    constexpr std::uint32_t None = 0xFFFFFFFFu;
    std::vector<std::uint32_t> owner(seq.numPoints, None);
    std::vector<bool> onCut(seq.numPoints, false);
    for (std::size_t c = 0; c < cells; ++c)
    {
      for (std::int64_t i = seq.cells.offsets[c]; i < seq.cells.offsets[c + 1]; ++i)
      {
        const auto v = static_cast<std::size_t>(seq.cells.connectivity[i]);
        if (owner[v] == None)
          owner[v] = piece[c];
        else if (owner[v] != piece[c])
          onCut[v] = true;
      }
    }
    const double shared =
      static_cast<double>(std::count(onCut.begin(), onCut.end(), true)) / seq.numPoints;
    EXPECT_LT(shared, 0.25) << "a spatial split leaves few points on its cuts";

    EXPECT_EQ(partitionCells(seq, pieces), piece) << "two calls disagree";

    std::cout << name << ": " << cells << " cells, " << seq.numPoints << " points, P = " << pieces
              << ": largest piece " << balance << " x cells/P, points on cuts " << 100 * shared
              << " %, " << 1000 * seconds << " ms\n";
  }
}
} // namespace

TEST(Partition, WaveExample)
{
  const std::string file = std::string(TWC_EXAMPLES_DIR) + "/wave.pvd";
  if (!std::filesystem::exists(file))
  {
    GTEST_SKIP() << file << " was not generated (Data/ needs numpy and VTK's Python modules).";
  }
  checkPieces(readSequence(file), "wave");
}

TEST(Partition, HexahedralGrid)
{
  checkPieces(hexGrid(16, 16, 16), "grid 16^3");
}

TEST(Partition, OnePieceIsEveryCell)
{
  const Sequence grid = hexGrid(3, 2, 2);
  EXPECT_EQ(partitionCells(grid, 1), std::vector<std::uint32_t>(grid.cells.numCells(), 0));
}

TEST(Partition, ErrorsInWords)
{
  const Sequence grid = hexGrid(2, 2, 2); // 8 cells
  EXPECT_NE(errorOf([&] { partitionCells(grid, 0); }).find("0 pieces"), std::string::npos);
  const std::string tooMany = errorOf([&] { partitionCells(grid, 16); });
  EXPECT_NE(tooMany.find("Cannot split 8 cells into 16 pieces"), std::string::npos) << tooMany;
  // 3 pieces of 8 cells: 8 leaves grouped 3, 3, 2.
  std::vector<std::size_t> three(3, 0);
  for (const std::uint32_t p : partitionCells(grid, 3))
    ++three.at(p);
  EXPECT_EQ(*std::max_element(three.begin(), three.end()), 3u);
  const std::string few = errorOf([&] { partitionCells(hexGrid(3, 1, 1), 3); });
  EXPECT_NE(few.find("too few cells"), std::string::npos) << few;

  Sequence noFrames = grid;
  noFrames.numFrames = 0;
  noFrames.times.clear();
  noFrames.points64.clear();
  EXPECT_NE(errorOf([&] { partitionCells(noFrames, 2); }).find("no frames"), std::string::npos);

  // Every centre at one place: the kd-tree has nothing to cut, so the filter
  // makes one piece, which must be an error rather than fewer pieces.
  const std::string collapsed = errorOf([&] { partitionCells(hexGrid(2, 2, 2, true), 2); });
  EXPECT_NE(collapsed.find("non-empty pieces instead of 2"), std::string::npos) << collapsed;
}
