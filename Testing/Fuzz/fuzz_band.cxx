// SPDX-License-Identifier: BSD-3-Clause
// One BAND stream alone (decodeBand, decodeGroupedBand), every coding. The
// input is
//   frames u8 | width u8 | height u8 | flags u8 | payload
// frames = 1 + frames % 32; the points are a width x height grid (1 to 16
// each) of triangles, which gives the mesh coding its CodingOrder; flags:
// bit 0 the mesh coding, bit 1 differential (the approximation band of the
// paper's coding), bit 2 the valence coder's traversal order instead of
// breadth first (as when the CONN section uses the valence coder), bit 3
// the grouped coder (format 5.0; mesh order). The payload is what the
// decoder reads: 3 flags, then the stream(s).
// make_corpus.py writes the same grids, encoded, as seeds.
#include "twcFuzz.h"

#include "twcBandCoder.h"
#include "twcCodingOrder.h"
#include "twcGroupCoder.h"
#include "twcQuantizer.h"
#include "twcValenceCoder.h"

#include <array>
#include <map>
#include <memory>
#include <tuple>

namespace
{

constexpr std::size_t MaxReencodedValues = 4096;

/// The grid's triangles: each square (x, y) split along the same diagonal
/// (make_corpus.py writes the same cells).
twc::CellArray gridCells(std::size_t w, std::size_t h)
{
  twc::CellArray cells;
  for (std::size_t y = 0; y + 1 < h; ++y)
  {
    for (std::size_t x = 0; x + 1 < w; ++x)
    {
      const std::int64_t v = static_cast<std::int64_t>(y * w + x), W = static_cast<std::int64_t>(w);
      for (const std::array<std::int64_t, 3>& t :
        { std::array<std::int64_t, 3>{ v, v + 1, v + W + 1 }, std::array<std::int64_t, 3>{ v, v + W + 1, v + W } })
      {
        cells.types.push_back(5);
        cells.connectivity.insert(cells.connectivity.end(), t.begin(), t.end());
        cells.offsets.push_back(static_cast<std::int64_t>(cells.connectivity.size()));
      }
    }
  }
  return cells;
}

/// The coding orders, built once per grid and kind.
const twc::CodingOrder& codingOrder(std::size_t w, std::size_t h, bool traversal)
{
  static std::map<std::tuple<std::size_t, std::size_t, bool>, std::unique_ptr<twc::CodingOrder>> cache;
  auto& slot = cache[{ w, h, traversal }];
  if (!slot)
  {
    const twc::CellArray cells = gridCells(w, h);
    const std::size_t n = w * h;
    slot = std::make_unique<twc::CodingOrder>(traversal && cells.numCells() > 0
        ? twc::makeCodingOrder(cells, n, twc::encodeValence(cells, n).order)
        : twc::makeCodingOrder(cells, n));
  }
  return *slot;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  twcfuzz::beginInput();
  if (size < 4)
  {
    return 0;
  }
  const std::size_t frames = 1 + data[0] % 32, w = 1 + data[1] % 16, h = 1 + data[2] % 16;
  const bool grouped = data[3] & 8;
  const bool mesh = (data[3] & 1) || grouped, differential = data[3] & 2, traversal = data[3] & 4;
  const twc::BandView band{ frames, w * h };
  const twc::CodingOrder* order = mesh ? &codingOrder(w, h, traversal) : nullptr;
  std::vector<std::int32_t> q(band.size(), 0x5a5a5a5a);
  if (grouped)
  {
    if (!twcfuzz::attempt("grouped band ok", "grouped band refused",
          [&] { twc::decodeGroupedBand(data + 4, size - 4, band, *order, q.data()); }))
      return 0;
    for (std::int32_t v : q)
      if (v > twc::MaxQuantizedMagnitude || v < -twc::MaxQuantizedMagnitude)
        twcfuzz::fail("decodeGroupedBand: returned an index out of range");
    if (band.size() > MaxReencodedValues)
      return 0;
    std::vector<std::uint8_t> again;
    twc::encodeGroupedBand(q.data(), band, *order, again);
    std::vector<std::int32_t> q2(band.size(), 0);
    try
    {
      twc::decodeGroupedBand(again.data(), again.size(), band, *order, q2.data());
    }
    catch (const twc::Error&)
    {
      twcfuzz::fail("decodeGroupedBand: refuses what encodeGroupedBand wrote");
    }
    if (q2 != q)
      twcfuzz::fail("decodeGroupedBand: encodeGroupedBand then decodeGroupedBand changes the indices");
    twcfuzz::count("grouped band re-encoded");
    return 0;
  }
  const bool ok = twcfuzz::attempt(mesh ? "mesh band ok" : "paper band ok",
    mesh ? "mesh band refused" : "paper band refused",
    [&] { twc::decodeBand(data + 4, size - 4, band, differential, q.data(), order); });
  if (!ok)
  {
    return 0;
  }
  // The encoder never makes larger indices (twc::quantize refuses them);
  // the paper's coding reads them, the mesh coding refuses them.
  for (std::int32_t v : q)
  {
    if (v > twc::MaxQuantizedMagnitude || v < -twc::MaxQuantizedMagnitude)
    {
      if (mesh)
      {
        twcfuzz::fail("decodeBand: the mesh coding returned an index out of range");
      }
      twcfuzz::count("paper band with indices beyond MaxQuantizedMagnitude");
      return 0;
    }
  }
  // What decodes encodes back to a stream that decodes to the same indices
  // (small bands only: coding a large one again would halve the speed of
  // the fuzzing, and small ones take the encoder through the same paths).
  if (band.size() > MaxReencodedValues)
  {
    return 0;
  }
  std::vector<std::uint8_t> again;
  twc::encodeBand(q.data(), band, differential, again, order);
  std::vector<std::int32_t> q2(band.size(), 0);
  try
  {
    twc::decodeBand(again.data(), again.size(), band, differential, q2.data(), order);
  }
  catch (const twc::Error&)
  {
    twcfuzz::fail("decodeBand: refuses what encodeBand wrote");
  }
  if (q2 != q)
  {
    twcfuzz::fail("decodeBand: encodeBand then decodeBand changes the indices");
  }
  twcfuzz::count("band re-encoded");
  return 0;
}
