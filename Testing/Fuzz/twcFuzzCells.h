// SPDX-License-Identifier: BSD-3-Clause
// Checks the connectivity targets share: what a decoder returns is a valid
// CellArray, a traversal is a permutation, and the decoder's next step (the
// mesh coding order) and the encoders take the cells back.
#ifndef twcFuzzCells_h
#define twcFuzzCells_h

#include "twcFuzz.h"

#include "twcCodingOrder.h"
#include "twcConnectivityCoder.h"

#include <algorithm>
#include <vector>

namespace twcfuzz
{

/// Below this many points the harness also runs what is O(points) on the
/// decoded cells (coding order, re-encoding): the decoders themselves are
/// fuzzed with any count, but the harness must not be what runs out of memory.
constexpr std::size_t MaxCheckedPoints = std::size_t(1) << 20;
/// Cells with more ids than this are not coded again: the three encoders
/// take milliseconds on a real mesh, which would slow the fuzzing a
/// hundredfold; mutations of small meshes test them as well.
constexpr std::size_t MaxReencodedIds = 4096;

inline void checkPermutation(const std::vector<std::int64_t>& order, std::size_t numPoints, const char* who)
{
  if (order.size() != numPoints)
  {
    fail(who);
  }
  std::vector<std::uint8_t> seen(numPoints, 0);
  for (std::int64_t v : order)
  {
    if (v < 0 || static_cast<std::size_t>(v) >= numPoints || seen[v])
    {
      fail(who);
    }
    seen[v] = 1;
  }
}

/// Cells a decoder returned for numPoints points, with the traversal it
/// gave (empty: breadth first): valid, usable for the mesh coding, and
/// coded again by `coder` (the one that decoded them: each encoder takes
/// its time, the zstd one's level 19 most) to the same cells.
inline void checkDecodedCells(const twc::CellArray& cells, std::size_t numPoints,
  const std::vector<std::int64_t>& traversal, twc::format::ConnectivityCoder coder)
{
  try
  {
    cells.validate(numPoints);
  }
  catch (const twc::Error&)
  {
    fail("a connectivity decoder returned invalid cells");
  }
  if (!traversal.empty())
  {
    checkPermutation(traversal, numPoints, "the valence decoder's traversal is not a permutation");
  }
  if (numPoints > MaxCheckedPoints)
  {
    return;
  }
  const twc::CodingOrder order = traversal.empty() ? twc::makeCodingOrder(cells, numPoints)
                                                   : twc::makeCodingOrder(cells, numPoints, traversal);
  if (order.size() != numPoints)
  {
    fail("makeCodingOrder: not one position per point");
  }
  if (cells.connectivity.size() > MaxReencodedIds)
  {
    return;
  }
  std::vector<std::uint8_t> bytes;
  try
  {
    twc::encodeConnectivity(cells, numPoints, bytes, &coder);
  }
  catch (const twc::Error&)
  {
    if (coder == twc::format::ConnectivityCoder::Valence)
    {
      // Decoded valence streams need not be what the encoder takes (a
      // hostile one can give degenerate or duplicate faces); the general
      // coder takes anything.
      count("valence cells the valence encoder refuses");
      coder = twc::format::ConnectivityCoder::Cells;
      bytes.clear();
      try
      {
        twc::encodeConnectivity(cells, numPoints, bytes, &coder);
      }
      catch (const twc::Error&)
      {
        fail("encodeConnectivity (general coder) refuses valid cells");
      }
    }
    else
    {
      fail("encodeConnectivity refuses valid cells");
    }
  }
  twc::CellArray again;
  try
  {
    again = twc::decodeConnectivity(bytes.data(), bytes.size(), numPoints);
  }
  catch (const twc::Error&)
  {
    fail("decodeConnectivity refuses what encodeConnectivity wrote");
  }
  if (!(again == cells))
  {
    fail("the connectivity does not survive encodeConnectivity then decodeConnectivity");
  }
  count("cells re-encoded");
}

} // namespace twcfuzz

#endif
