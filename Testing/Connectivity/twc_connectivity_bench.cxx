// SPDX-License-Identifier: BSD-3-Clause
// twc_connectivity_bench [DATA_DIR]: connectivity bits per vertex on every
// sequence of the shared data: Touma-Gotsman (valence stream; point
// permutation and cell order reported apart), the general cell coder, and
// zstd -19 of the index arrays as stored (int32); then what the CGAL mesh
// check reports for each (self-intersections included).
#include "twcCellCoder.h"
#include "twcConnectivityData.h"
#include "twcMeshCheck.h"
#include "twcValenceCoder.h"

#include <zstd.h>

#include <chrono>
#include <cstdio>
#include <cstring>

using namespace twc;

namespace
{
/// zstd -19 of the point ids as int32 (and, if the cells are not all of one
/// size, of their int32 offsets and uint8 types after them).
std::size_t zstdBytes(const CellArray& cells)
{
  std::vector<std::int32_t> raw(cells.connectivity.begin(), cells.connectivity.end());
  std::vector<std::uint8_t> bytes(reinterpret_cast<const std::uint8_t*>(raw.data()),
    reinterpret_cast<const std::uint8_t*>(raw.data() + raw.size()));
  bool uniform = true;
  for (std::size_t c = 1; c < cells.numCells(); ++c)
  {
    uniform = uniform && cells.types[c] == cells.types[0] &&
      cells.offsets[c + 1] - cells.offsets[c] == cells.offsets[1] - cells.offsets[0];
  }
  if (!uniform)
  {
    for (std::int64_t o : cells.offsets)
    {
      const std::int32_t v = static_cast<std::int32_t>(o);
      bytes.insert(bytes.end(), reinterpret_cast<const std::uint8_t*>(&v), reinterpret_cast<const std::uint8_t*>(&v) + 4);
    }
    bytes.insert(bytes.end(), cells.types.begin(), cells.types.end());
  }
  std::vector<std::uint8_t> out(ZSTD_compressBound(bytes.size()));
  return ZSTD_compress(out.data(), out.size(), bytes.data(), bytes.size(), 19);
}
} // namespace

int main(int argc, char** argv)
{
  const std::string dir = argc > 1 ? argv[1] : TWC_SHARED_DATA_DIR;
  const auto meshes = testing::sharedMeshes(dir);
  if (meshes.empty())
  {
    std::fprintf(stderr, "No shared data in %s: nothing to measure.\n", dir.c_str());
    return 77;
  }
  std::printf("Connectivity in bits per vertex (8 bytes / V).\n"
              "Touma-Gotsman, exact: TG = the valence stream, perm = point ids, order = cell order and\n"
              "  rotation, exact = the whole stream (header included); TGtrav = the whole stream when\n"
              "  point ids need not be kept, TGcan = when neither ids nor the cell order need be kept.\n"
              "general = the general cell coder; zstd19 = zstd -19 of the int32 point ids as stored\n"
              "  (with int32 offsets and uint8 types after them where the cells are mixed).\n\n");
  std::printf("%-24s %6s %6s | %6s %6s %6s %6s | %6s %6s | %7s %7s | %s\n", "mesh", "V", "cells", "TG", "perm",
    "order", "exact", "TGtrav", "TGcan", "general", "zstd19", "TG traversal");
  for (const auto& m : meshes)
  {
    const double v = double(m.numPoints);
    auto bpv = [&](std::size_t bytes) { return 8.0 * double(bytes) / v; };
    std::vector<std::uint8_t> general;
    encodeCells(m.cells, m.numPoints, general);
    if (!(decodeCells(general.data(), general.size(), m.numPoints) == m.cells))
      std::printf("GENERAL ROUND TRIP FAILED on %s\n", m.name.c_str());
    const std::size_t z = zstdBytes(m.cells);
    const ValenceAnalysis a = analyzeForValence(m.cells, m.numPoints);
    if (!a.applicable)
    {
      std::printf("%-24s %6zu %6zu | %6s %6s %6s %6s | %6s %6s | %7.2f %7.2f | %s\n", m.name.c_str(), m.numPoints,
        m.cells.numCells(), "-", "-", "-", "-", "-", "-", bpv(general.size()), bpv(z), a.reason.c_str());
      continue;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const ValenceEncoding e = encodeValence(m.cells, m.numPoints);
    const auto t1 = std::chrono::steady_clock::now();
    const ValenceDecoding d = decodeValence(e.bytes.data(), e.bytes.size(), m.numPoints);
    const auto t2 = std::chrono::steady_clock::now();
    if (!(d.cells == m.cells) || d.order != e.order)
      std::printf("VALENCE ROUND TRIP FAILED on %s\n", m.name.c_str());
    ValenceOptions trav;
    trav.keepPointIds = false;
    ValenceOptions canon = trav;
    canon.keepCellOrder = false;
    const ValenceEncoding et = encodeValence(m.cells, m.numPoints, trav);
    const ValenceEncoding ec = encodeValence(m.cells, m.numPoints, canon);
    std::printf("%-24s %6zu %6zu | %6.3f %6.2f %6.2f %6.2f | %6.2f %6.2f | %7.2f %7.2f | splits %zu merges %zu dummies %zu, %.1f/%.1f ms\n",
      m.name.c_str(), m.numPoints, m.cells.numCells(), bpv(e.cost.valenceBytes), bpv(e.cost.pointBytes),
      bpv(e.cost.cellBytes), bpv(e.cost.total()), bpv(et.cost.total()), bpv(ec.cost.total()), bpv(general.size()),
      bpv(z), e.stats.splits, e.stats.merges, e.stats.dummies,
      std::chrono::duration<double, std::milli>(t1 - t0).count(), std::chrono::duration<double, std::milli>(t2 - t1).count());
  }
  std::printf("\n");
  for (const auto& m : meshes)
  {
    const auto t0 = std::chrono::steady_clock::now();
    const MeshReport r = checkMesh(m.cells, m.numPoints, m.points.data(), true);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::printf("== %s (checked in %.0f ms)\n%s\n", m.name.c_str(), ms, r.describe().c_str());
  }
  return 0;
}
