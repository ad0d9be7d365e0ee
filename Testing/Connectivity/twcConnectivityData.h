// SPDX-License-Identifier: BSD-3-Clause
// Meshes for the connectivity tests and benchmark: synthetic surfaces and
// volumes with known topology, and the cells of the real sequences in
// ../shared/data (read in place, never copied: the .npz arrays with a small
// npz reader, the legacy VTK, Exodus and VTKHDF originals through VTK).
#ifndef twcConnectivityData_h
#define twcConnectivityData_h

#include "twcSequence.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace twc
{
namespace testing
{

struct TestMesh
{
  std::string name;
  CellArray cells;
  std::size_t numPoints = 0;
  std::vector<double> points; ///< first frame, 3 per point
};

/// An int32 or float32 array of an .npz file (numpy's zip of .npy files),
/// with its shape; values widened to int64 or double.
struct NpyArray
{
  std::vector<std::size_t> shape;
  std::vector<std::int64_t> ints;
  std::vector<double> reals;
};
/// Throws twc::Error if the file or the array is missing or not int32/int64/float32/float64.
NpyArray readNpz(const std::string& path, const std::string& array);

/// Synthetic meshes, each with coordinates so that geometric checks apply.
TestMesh icosphere(int subdivisions);
TestMesh torus(int rings, int sides);                // genus 1
TestMesh doubleTorus(int resolution);                // genus 2
TestMesh sheet(int nx, int ny);                      // a disk: one boundary loop
TestMesh quadSheet(int nx, int ny, bool mixed);      // quads, or quads and triangles mixed
TestMesh hexGrid(int nx, int ny, int nz);
TestMesh tetGrid(int nx, int ny, int nz);            // each cube in 6 tetrahedra
TestMesh bowTie();                                   // two fans sharing one point
TestMesh book();                                     // three faces on one edge
TestMesh mobius(int segments);                       // not orientable
/// Several components, points no cell uses, some faces flipped.
TestMesh withIsolatedPoints(TestMesh m, std::size_t extra);
TestMesh merged(const TestMesh& a, const TestMesh& b);
TestMesh withFlippedCells(TestMesh m, std::size_t every);
/// Cells shuffled, rotated and points renumbered, deterministically.
TestMesh shuffled(TestMesh m, std::uint32_t seed);

/// The cells of every sequence of `dir` (../shared/data): empty if the
/// folder is absent. Each name is the folder's, plus a suffix where a folder
/// gives several meshes (wavy: its triangles and its quads).
std::vector<TestMesh> sharedMeshes(const std::string& dir);

} // namespace testing
} // namespace twc

#endif
