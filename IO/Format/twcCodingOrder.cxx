// SPDX-License-Identifier: BSD-3-Clause
#include "twcCodingOrder.h"

#include <algorithm>
#include <utility>

namespace twc
{

namespace
{
// Edges of the linear 3D cells as pairs of local point indices (VTK order).
constexpr int TetraEdges[][2] = { { 0, 1 }, { 1, 2 }, { 2, 0 }, { 0, 3 }, { 1, 3 }, { 2, 3 } };
constexpr int VoxelEdges[][2] = { { 0, 1 }, { 2, 3 }, { 4, 5 }, { 6, 7 }, { 0, 2 }, { 1, 3 },
  { 4, 6 }, { 5, 7 }, { 0, 4 }, { 1, 5 }, { 2, 6 }, { 3, 7 } };
constexpr int HexaEdges[][2] = { { 0, 1 }, { 1, 2 }, { 2, 3 }, { 3, 0 }, { 4, 5 }, { 5, 6 },
  { 6, 7 }, { 7, 4 }, { 0, 4 }, { 1, 5 }, { 2, 6 }, { 3, 7 } };
constexpr int WedgeEdges[][2] = { { 0, 1 }, { 1, 2 }, { 2, 0 }, { 3, 4 }, { 4, 5 }, { 5, 3 },
  { 0, 3 }, { 1, 4 }, { 2, 5 } };
constexpr int PyramidEdges[][2] = { { 0, 1 }, { 1, 2 }, { 2, 3 }, { 3, 0 }, { 0, 4 }, { 1, 4 },
  { 2, 4 }, { 3, 4 } };

template <std::size_t N>
void tableEdges(const int (&table)[N][2], const std::int64_t* p, std::size_t n,
  std::vector<std::pair<std::uint32_t, std::uint32_t>>& edges)
{
  for (const auto& e : table)
  {
    if (static_cast<std::size_t>(std::max(e[0], e[1])) < n)
    {
      edges.emplace_back(static_cast<std::uint32_t>(p[e[0]]), static_cast<std::uint32_t>(p[e[1]]));
    }
  }
}

/// The edges of one cell, by VTK cell type.
void cellEdges(std::uint8_t type, const std::int64_t* p, std::size_t n,
  std::vector<std::pair<std::uint32_t, std::uint32_t>>& edges)
{
  auto link = [&](std::size_t a, std::size_t b) {
    edges.emplace_back(static_cast<std::uint32_t>(p[a]), static_cast<std::uint32_t>(p[b]));
  };
  switch (type)
  {
    case 1: // vertex
    case 2: // poly-vertex
      return;
    case 3: // line
    case 4: // poly-line
      for (std::size_t i = 0; i + 1 < n; ++i)
        link(i, i + 1);
      return;
    case 6: // triangle strip
      for (std::size_t i = 0; i + 1 < n; ++i)
        link(i, i + 1);
      for (std::size_t i = 0; i + 2 < n; ++i)
        link(i, i + 2);
      return;
    case 10:
      return tableEdges(TetraEdges, p, n, edges);
    case 11:
      return tableEdges(VoxelEdges, p, n, edges);
    case 12:
      return tableEdges(HexaEdges, p, n, edges);
    case 13:
      return tableEdges(WedgeEdges, p, n, edges);
    case 14:
      return tableEdges(PyramidEdges, p, n, edges);
    default: // triangle, polygon, pixel-free quad, and anything else: a closed loop
      for (std::size_t i = 0; i < n && n > 1; ++i)
        link(i, (i + 1) % n);
      return;
  }
}
} // namespace

namespace
{
CodingOrder build(const CellArray& cells, std::size_t numPoints, const std::vector<std::int64_t>* given)
{
  // The adjacency in compressed rows, neighbours sorted and unique.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
  edges.reserve(cells.connectivity.size() * 2);
  for (std::size_t c = 0; c < cells.numCells(); ++c)
  {
    const std::int64_t* p = cells.connectivity.data() + cells.offsets[c];
    cellEdges(cells.types[c], p, static_cast<std::size_t>(cells.offsets[c + 1] - cells.offsets[c]), edges);
  }
  std::vector<std::uint32_t> begin(numPoints + 1, 0), adjacency;
  {
    std::vector<std::pair<std::uint32_t, std::uint32_t>> both;
    both.reserve(2 * edges.size());
    for (const auto& e : edges)
    {
      if (e.first != e.second)
      {
        both.emplace_back(e.first, e.second);
        both.emplace_back(e.second, e.first);
      }
    }
    std::sort(both.begin(), both.end());
    both.erase(std::unique(both.begin(), both.end()), both.end());
    adjacency.reserve(both.size());
    for (const auto& e : both)
    {
      ++begin[e.first + 1];
      adjacency.push_back(e.second);
    }
    for (std::size_t v = 0; v < numPoints; ++v)
    {
      begin[v + 1] += begin[v];
    }
  }

  CodingOrder o;
  o.order.reserve(numPoints);
  constexpr std::uint32_t Unvisited = UINT32_MAX;
  std::vector<std::uint32_t> position(numPoints, Unvisited);
  if (given)
  {
    for (std::int64_t v : *given)
    {
      if (v < 0 || static_cast<std::size_t>(v) >= numPoints || position[v] != Unvisited)
        throw Error("The coding order is not a permutation of the points.");
      position[v] = static_cast<std::uint32_t>(o.order.size());
      o.order.push_back(static_cast<std::uint32_t>(v));
    }
    if (o.order.size() != numPoints)
      throw Error("The coding order is not a permutation of the points.");
  }
  std::size_t head = given ? numPoints : 0;
  for (std::size_t root = 0; root < numPoints && !given; ++root)
  {
    if (position[root] != Unvisited)
    {
      continue;
    }
    position[root] = static_cast<std::uint32_t>(o.order.size());
    o.order.push_back(static_cast<std::uint32_t>(root));
    for (; head < o.order.size(); ++head)
    {
      const std::uint32_t v = o.order[head];
      for (std::uint32_t k = begin[v]; k < begin[v + 1]; ++k)
      {
        const std::uint32_t w = adjacency[k];
        if (position[w] == Unvisited)
        {
          position[w] = static_cast<std::uint32_t>(o.order.size());
          o.order.push_back(w);
        }
      }
    }
  }

  o.priorBegin.assign(numPoints + 1, 0);
  for (std::size_t i = 0; i < numPoints; ++i)
  {
    const std::uint32_t v = o.order[i];
    for (std::uint32_t k = begin[v]; k < begin[v + 1]; ++k)
    {
      if (position[adjacency[k]] < i)
      {
        o.prior.push_back(adjacency[k]);
        o.priorRank.push_back(position[adjacency[k]]);
      }
    }
    o.priorBegin[i + 1] = static_cast<std::uint32_t>(o.prior.size());
  }
  return o;
}
} // namespace

CodingOrder makeCodingOrder(const CellArray& cells, std::size_t numPoints)
{
  return build(cells, numPoints, nullptr);
}

CodingOrder makeCodingOrder(
  const CellArray& cells, std::size_t numPoints, const std::vector<std::int64_t>& order)
{
  return build(cells, numPoints, &order);
}

} // namespace twc
