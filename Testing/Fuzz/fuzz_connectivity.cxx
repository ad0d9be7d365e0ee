// SPDX-License-Identifier: BSD-3-Clause
// A CONN payload alone (decodeConnectivity: the coder byte, then the zstd,
// valence or general cell stream). The input is
//   numPoints u32 | payload
#include "twcFuzz.h"
#include "twcFuzzCells.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  twcfuzz::beginInput();
  const std::size_t numPoints = twcfuzz::takeU32(data, size);
  std::vector<std::int64_t> traversal;
  bool renumbered = false;
  twc::CellArray cells;
  if (twcfuzz::attempt("connectivity ok", "connectivity refused", [&] {
        cells = twc::decodeConnectivity(data, size, numPoints, &traversal, &renumbered);
      }))
  {
    twcfuzz::checkDecodedCells(cells, numPoints, traversal, twc::connectivityCoderOf(data, size));
  }
  return 0;
}
