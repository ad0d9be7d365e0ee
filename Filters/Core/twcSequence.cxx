// SPDX-License-Identifier: BSD-3-Clause
#include "twcSequence.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>

namespace twc
{

std::string formatNumber(double value)
{
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", value);
  return buf;
}

std::string formatExactly(double value)
{
  std::array<char, 32> text{};
  const auto result = std::to_chars(text.data(), text.data() + text.size(), value);
  return std::string(text.data(), result.ptr);
}

void CellArray::validate(std::size_t numPoints) const
{
  if (offsets.size() != types.size() + 1 || offsets.front() != 0)
  {
    throw Error("The cell offsets do not match the number of cells.");
  }
  for (std::size_t c = 0; c + 1 < offsets.size(); ++c)
  {
    if (offsets[c + 1] < offsets[c])
    {
      throw Error("Cell " + std::to_string(c) + " has a negative number of points.");
    }
  }
  if (static_cast<std::size_t>(offsets.back()) != connectivity.size())
  {
    throw Error("The cell offsets do not match the connectivity array.");
  }
  for (std::int64_t id : connectivity)
  {
    if (id < 0 || static_cast<std::size_t>(id) >= numPoints)
    {
      throw Error("A cell refers to point " + std::to_string(id) + " but there are only " +
        std::to_string(numPoints) + " points.");
    }
  }
}

std::size_t DataArray::valueSize(int vtkType)
{
  switch (vtkType)
  {
    case 2:  // VTK_CHAR
    case 3:  // VTK_UNSIGNED_CHAR
    case 15: // VTK_SIGNED_CHAR
      return 1;
    case 4: // VTK_SHORT
    case 5: // VTK_UNSIGNED_SHORT
      return 2;
    case 6:  // VTK_INT
    case 7:  // VTK_UNSIGNED_INT
    case 10: // VTK_FLOAT
      return 4;
    case 8:  // VTK_LONG (LP64)
    case 9:  // VTK_UNSIGNED_LONG
    case 11: // VTK_DOUBLE
    case 12: // VTK_ID_TYPE (64-bit ids)
    case 16: // VTK_LONG_LONG
    case 17: // VTK_UNSIGNED_LONG_LONG
      return 8;
    default:
      return 0;
  }
}

void Sequence::keepArrays(ArraySelection which)
{
  if (which == ArraySelection::None)
  {
    arrays.clear();
  }
  else if (which == ArraySelection::Static)
  {
    arrays.erase(std::remove_if(arrays.begin(), arrays.end(),
                   [](const DataArray& d) { return d.timeVarying; }),
      arrays.end());
  }
}

void Sequence::allocatePoints()
{
  points32.clear();
  points64.clear();
  visitPoints(*this, [&](auto& p) { p.assign(numValues(), 0); });
}

void Sequence::validate() const
{
  if (numFrames == 0)
  {
    throw Error("The sequence has no time steps.");
  }
  if (numPoints == 0)
  {
    throw Error("The sequence has no points.");
  }
  if (times.size() != numFrames)
  {
    throw Error("The sequence has " + std::to_string(numFrames) + " frames but " +
      std::to_string(times.size()) + " time values.");
  }
  for (std::size_t t = 0; t < times.size(); ++t)
  {
    if (!std::isfinite(times[t]))
    {
      throw Error("The time value of step " + std::to_string(t) + " is not a finite number.");
    }
  }
  for (std::size_t t = 1; t < times.size(); ++t)
  {
    if (!(times[t] > times[t - 1]))
    {
      throw Error("The time values must increase; step " + std::to_string(t) + " (" +
        std::to_string(times[t]) + ") does not.");
    }
  }
  const std::size_t stored = scalar == ScalarKind::Float32 ? points32.size() : points64.size();
  if (stored != numValues())
  {
    throw Error("The sequence should hold " + std::to_string(numValues()) +
      " coordinates but holds " + std::to_string(stored) + ".");
  }
  visitPoints(*this, [&](const auto& p) {
    for (std::size_t i = 0; i < p.size(); ++i)
    {
      if (!std::isfinite(p[i]))
      {
        const std::size_t frame = i / valuesPerFrame();
        const std::size_t point = (i % valuesPerFrame()) / 3;
        throw Error("Point " + std::to_string(point) + " of time step " + std::to_string(frame) +
          " has a coordinate that is not a finite number (NaN or infinity).");
      }
    }
  });
  cells.validate(numPoints);
  if (!blocks.empty())
    validateBlocks(blocks, numPoints, cells);
  for (const DataArray& a : arrays)
  {
    if (DataArray::valueSize(a.vtkType) == 0)
    {
      throw Error("The data array '" + a.name + "' has a value type (VTK type " +
        std::to_string(a.vtkType) + ") that cannot be stored; only numeric arrays can.");
    }
    if (a.components < 1)
    {
      throw Error("The data array '" + a.name + "' has no components.");
    }
    const std::size_t tuples =
      a.association == DataArray::Association::Point ? numPoints : cells.numCells();
    const std::size_t expected = a.frameBytes(tuples) * (a.timeVarying ? numFrames : 1);
    if (a.values.size() != expected)
    {
      throw Error("The data array '" + a.name + "' holds " + std::to_string(a.values.size()) +
        " bytes where " + std::to_string(expected) + " are expected.");
    }
  }
}

std::string Block::label() const
{
  std::string out;
  for (const std::string& name : path)
    out += (out.empty() ? "" : "/") + (name.empty() ? std::string("(unnamed)") : name);
  if (piece != NoPiece)
    out += "[" + std::to_string(piece) + "]";
  return out.empty() ? "(root)" : out;
}

Sequence blockPoints(const Sequence& seq, const Block& b)
{
  if (b.firstPoint > seq.numPoints || b.numPoints > seq.numPoints - b.firstPoint)
    throw Error("The block " + b.label() + " lies outside the sequence's points.");
  Sequence out;
  out.kind = seq.kind;
  out.scalar = seq.scalar;
  out.numPoints = b.numPoints;
  out.numFrames = seq.numFrames;
  out.times = seq.times;
  visitPoints(out, [&](auto& points) {
    const auto& all = pointsOf<typename std::decay_t<decltype(points)>::value_type>(seq);
    points.reserve(3 * b.numPoints * seq.numFrames);
    for (std::size_t t = 0; t < seq.numFrames; ++t)
    {
      const auto begin = all.begin() + static_cast<std::ptrdiff_t>((t * seq.numPoints + b.firstPoint) * 3);
      points.insert(points.end(), begin, begin + static_cast<std::ptrdiff_t>(b.numPoints * 3));
    }
  });
  return out;
}

void validateBlocks(const std::vector<Block>& blocks, std::size_t numPoints, const CellArray& cells)
{
  std::size_t point = 0, cell = 0;
  for (std::size_t b = 0; b < blocks.size(); ++b)
  {
    const Block& k = blocks[b];
    if (k.firstPoint != point || k.firstCell != cell || k.numPoints > numPoints - point ||
      k.numCells > cells.numCells() - cell)
    {
      throw Error("Block " + std::to_string(b) + " (" + k.label() +
        ") does not follow the previous block's points and cells.");
    }
    if (k.kind != DatasetKind::PolyData && k.kind != DatasetKind::UnstructuredGrid)
      throw Error("Block " + std::to_string(b) + " (" + k.label() + ") has an unknown dataset kind.");
    for (std::size_t c = k.firstCell; c < k.firstCell + k.numCells; ++c)
    {
      for (std::int64_t i = cells.offsets[c]; i < cells.offsets[c + 1]; ++i)
      {
        const std::int64_t id = cells.connectivity[static_cast<std::size_t>(i)];
        if (id < static_cast<std::int64_t>(k.firstPoint) ||
          id >= static_cast<std::int64_t>(k.firstPoint + k.numPoints))
        {
          throw Error("Cell " + std::to_string(c - k.firstCell) + " of block " + std::to_string(b) +
            " (" + k.label() + ") uses a point of another block.");
        }
      }
    }
    point += k.numPoints;
    cell += k.numCells;
  }
  if (point != numPoints || cell != cells.numCells())
  {
    throw Error("The blocks hold " + std::to_string(point) + " points and " + std::to_string(cell) +
      " cells, but the sequence " + std::to_string(numPoints) + " and " +
      std::to_string(cells.numCells()) + ".");
  }
}

} // namespace twc
