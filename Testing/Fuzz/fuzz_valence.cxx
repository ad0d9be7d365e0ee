// SPDX-License-Identifier: BSD-3-Clause
// The Touma-Gotsman valence decoder alone (decodeValence). The input is
//   numPoints u32 | valence stream (a CONN payload after its coder byte 1)
#include "twcFuzz.h"
#include "twcFuzzCells.h"

#include "twcValenceCoder.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  twcfuzz::beginInput();
  const std::size_t numPoints = twcfuzz::takeU32(data, size);
  twc::ValenceDecoding d;
  if (twcfuzz::attempt("valence ok", "valence refused", [&] { d = twc::decodeValence(data, size, numPoints); }))
  {
    twcfuzz::checkDecodedCells(d.cells, numPoints, d.order, twc::format::ConnectivityCoder::Valence);
  }
  return 0;
}
