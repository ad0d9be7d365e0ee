// SPDX-License-Identifier: BSD-3-Clause
// The mesh put to work for the geometry: an order in which to code the points
// (breadth first over the mesh edges, so that each point follows points it
// is connected to) and, for every point, its neighbours coded before it. The
// band coder predicts and chooses its contexts from those neighbours; the
// decoder rebuilds the same order from the cells it has already decoded.
#ifndef twcCodingOrder_h
#define twcCodingOrder_h

#include "twcSequence.h"

#include <cstdint>
#include <vector>

namespace twc
{

struct CodingOrder
{
  /// order[i]: the point coded i-th. Every point appears once.
  std::vector<std::uint32_t> order;
  /// For coding position i, prior[priorBegin[i] .. priorBegin[i+1]) are the
  /// mesh neighbours of point order[i] that come before it in the order
  /// (as point ids, which is how the coder looks them up).
  std::vector<std::uint32_t> priorBegin;
  std::vector<std::uint32_t> prior;
  /// The same neighbours as coding positions (priorRank[j] < i), for coders
  /// that keep a frame in the coding order: their neighbours are then near
  /// in memory, where point ids scatter them over the frame.
  std::vector<std::uint32_t> priorRank;

  std::size_t size() const { return order.size(); }
};

/// Edges come from the cells: polygon sides, line segments, strip
/// triangles, and the edges of the linear 3D cells (tetrahedron, voxel,
/// hexahedron, wedge, pyramid); other cells join consecutive points. Points
/// in no cell come where the breadth-first search reaches them: each new
/// search starts at the lowest-numbered point not yet ordered.
CodingOrder makeCodingOrder(const CellArray& cells, std::size_t numPoints);
/// The same with the order given (a permutation of the points), for example
/// the traversal of the valence coder.
CodingOrder makeCodingOrder(
  const CellArray& cells, std::size_t numPoints, const std::vector<std::int64_t>& order);

} // namespace twc

#endif
