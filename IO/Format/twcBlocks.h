// SPDX-License-Identifier: BSD-3-Clause
// The block table of a composite input (section BLKS of a 3.x file, after
// CONN): where each leaf's points and cells lie in the one point set the codec
// codes, its place and name in the hierarchy, and which data arrays it has.
// Layout in docs/FORMAT.md.
#ifndef twcBlocks_h
#define twcBlocks_h

#include "twcSequence.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace twc
{

/// Appends the BLKS payload of `blocks` to `out`: the names of `arrays` (the
/// data arrays the file holds) once, then each block with references to
/// those it has; a block's arrays that are not among them (dropped) are
/// left out.
void writeBlocks(const std::vector<Block>& blocks, const std::vector<DataArray>& arrays,
  std::vector<std::uint8_t>& out);

/// Reads a BLKS payload, checking every count against the bytes before
/// allocating and the blocks against the file's points and cells
/// (validateBlocks). Throws twc::Error with a sentence on anything corrupt.
std::vector<Block> readBlocks(
  const std::uint8_t* data, std::size_t size, std::size_t numPoints, const CellArray& cells);

} // namespace twc

#endif
