// SPDX-License-Identifier: BSD-3-Clause
#include "twcPieceBlocks.h"

#include <algorithm>
#include <string>

namespace twc
{

std::vector<Block> subsetBlocks(
  const std::vector<Block>& blocks, const std::vector<std::uint64_t>& points, const std::vector<std::uint64_t>& cells)
{
  std::vector<Block> out;
  std::size_t p = 0, c = 0; // the first of `points` / `cells` not yet given to a leaf
  for (const Block& b : blocks)
  {
    Block leaf = b;
    leaf.firstPoint = p;
    leaf.firstCell = c;
    while (p < points.size() && points[p] < b.firstPoint + b.numPoints)
      ++p;
    while (c < cells.size() && cells[c] < b.firstCell + b.numCells)
      ++c;
    leaf.numPoints = p - leaf.firstPoint;
    leaf.numCells = c - leaf.firstCell;
    out.push_back(std::move(leaf));
  }
  return out;
}

LeafUnion::LeafUnion(const std::vector<const std::vector<Block>*>& pieces)
  : Pieces(pieces)
{
  const bool any = std::any_of(pieces.begin(), pieces.end(), [](const auto* b) { return !b->empty(); });
  LeafOf.resize(pieces.size());
  for (std::size_t k = 0; k < pieces.size(); ++k)
  {
    if (any && pieces[k]->empty() && pieces.size() > 1)
      throw Error("Some pieces are composite datasets and others are not: every piece must be the same kind of "
                  "dataset.");
    for (const Block& b : *pieces[k])
    {
      auto same = std::find_if(Leaves.begin(), Leaves.end(),
        [&b](const Block& l) { return l.path == b.path && l.piece == b.piece; });
      if (same == Leaves.end())
      {
        Leaves.push_back(b);
        same = Leaves.end() - 1;
      }
      else if (same->kind != b.kind)
        throw Error("The block " + b.label() + " is a polydata in one piece and an unstructured grid in another.");
      else
      {
        // The arrays of the leaf that every piece has.
        std::vector<Block::Array>& keep = same->arrays;
        keep.erase(std::remove_if(keep.begin(), keep.end(),
                     [&b](const Block::Array& a)
                     { return std::find(b.arrays.begin(), b.arrays.end(), a) == b.arrays.end(); }),
          keep.end());
      }
      LeafOf[k].push_back(static_cast<std::size_t>(same - Leaves.begin()));
    }
  }
}

void LeafUnion::concatenate(std::vector<MergeSource>& points, std::vector<MergeSource>& cells)
{
  points.clear();
  cells.clear();
  for (std::size_t m = 0; m < Leaves.size(); ++m)
  {
    Leaves[m].firstPoint = points.size();
    Leaves[m].firstCell = cells.size();
    for (std::size_t k = 0; k < Pieces.size(); ++k)
      for (std::size_t j = 0; j < Pieces[k]->size(); ++j)
      {
        if (LeafOf[k][j] != m)
          continue;
        const Block& b = (*Pieces[k])[j];
        for (std::size_t i = 0; i < b.numPoints; ++i)
          points.push_back(MergeSource{ static_cast<std::uint32_t>(k), b.firstPoint + i });
        for (std::size_t i = 0; i < b.numCells; ++i)
          cells.push_back(MergeSource{ static_cast<std::uint32_t>(k), b.firstCell + i });
      }
    Leaves[m].numPoints = points.size() - Leaves[m].firstPoint;
    Leaves[m].numCells = cells.size() - Leaves[m].firstCell;
  }
}

void LeafUnion::measure(const std::vector<MergeSource>& points, const std::vector<MergeSource>& cells)
{
  // The merged leaf of piece k's point (or cell) i: the block whose range holds it.
  const auto leafAt = [this](const MergeSource& s, bool point) {
    const std::vector<Block>& blocks = *Pieces[s.piece];
    const auto after = std::upper_bound(blocks.begin(), blocks.end(), s.index,
      [point](std::uint64_t i, const Block& b) { return i < (point ? b.firstPoint : b.firstCell); });
    return LeafOf[s.piece][static_cast<std::size_t>(after - blocks.begin()) - 1];
  };
  const auto ranges = [&](const std::vector<MergeSource>& sources, bool point) {
    std::vector<std::size_t> count(Leaves.size(), 0);
    std::size_t current = 0;
    for (const MergeSource& s : sources)
    {
      const std::size_t leaf = leafAt(s, point);
      if (leaf < current)
        throw Error(std::string("The piece map does not keep the ") + (point ? "points" : "cells") +
          " of each block together: the file is corrupt.");
      current = leaf;
      ++count[leaf];
    }
    std::size_t first = 0;
    for (std::size_t m = 0; m < Leaves.size(); ++m)
    {
      (point ? Leaves[m].firstPoint : Leaves[m].firstCell) = first;
      (point ? Leaves[m].numPoints : Leaves[m].numCells) = count[m];
      first += count[m];
    }
  };
  ranges(points, true);
  ranges(cells, false);
}

} // namespace twc
