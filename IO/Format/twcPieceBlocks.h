// SPDX-License-Identifier: BSD-3-Clause
// The block tables of pieces of a composite dataset (a multiblock or a
// partitioned dataset collection in spatial pieces: Exodus or OpenFOAM output
// on the ranks of a parallel run, or `twc encode --pieces` of a composite
// input). Each piece is a flattened composite of its own with its own block
// table (BLKS); these are the two directions between one table and the
// pieces' tables, so that a split piece keeps its leaves and a merge gives
// back one table whose leaves are again contiguous runs of points and cells.
#ifndef twcPieceBlocks_h
#define twcPieceBlocks_h

#include "twcSequence.h"

#include <cstdint>
#include <vector>

namespace twc
{

/// The block table of the subset of a flattened composite holding the
/// points `points` and the cells `cells` (indices into the whole, each list
/// increasing, as splitPieces gives them): every leaf kept, in order, with
/// the number of its points and cells in the subset (0 where none).
std::vector<Block> subsetBlocks(
  const std::vector<Block>& blocks, const std::vector<std::uint64_t>& points, const std::vector<std::uint64_t>& cells);

/// Where a merged point or cell comes from: piece (its place among the
/// pieces merged) and index there.
struct MergeSource
{
  std::uint32_t piece;
  std::uint64_t index;
};

/// The leaves of several pieces as one table: a leaf is the same leaf in
/// every piece that has it when its path and partition index are (its kind
/// must be too), in the order the pieces first give them; a merged leaf keeps
/// the arrays every piece's copy of it has.
class LeafUnion
{
public:
  /// Throws twc::Error when the pieces' tables cannot be merged: one piece
  /// with blocks and another without, or a leaf of two kinds.
  explicit LeafUnion(const std::vector<const std::vector<Block>*>& pieces);
  const std::vector<Block>& leaves() const { return Leaves; }
  /// The merged leaf of piece k's block j.
  std::size_t leafOf(std::size_t k, std::size_t j) const { return LeafOf[k][j]; }

  /// Leaf after leaf, each piece's run of it in piece order: the merge of
  /// pieces that came as pieces (no piece map). Fills the sources of the
  /// merged points and cells and sets the leaves' ranges.
  void concatenate(std::vector<MergeSource>& points, std::vector<MergeSource>& cells);
  /// The leaves' ranges of a merge in an order already made (by a piece
  /// map's ids): throws twc::Error unless each leaf's points and cells come
  /// together there, leaf after leaf.
  void measure(const std::vector<MergeSource>& points, const std::vector<MergeSource>& cells);

private:
  std::vector<const std::vector<Block>*> Pieces;
  std::vector<Block> Leaves;
  std::vector<std::vector<std::size_t>> LeafOf;
};

} // namespace twc

#endif
