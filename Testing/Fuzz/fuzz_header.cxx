// SPDX-License-Identifier: BSD-3-Clause
// The HEAD payload (readHeader) and the TIME payload (readTimes) alone. The
// input is one payload; it is read as both.
#include "twcFuzz.h"

#include "twcHeader.h"
#include "twcLifting.h"

#include <cstring>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  twcfuzz::beginInput();
  twcfuzz::attempt("header ok", "header refused", [&] {
    const twc::Header h = twc::readHeader(data, size);
    // What the decoder does next with it: the layout of the subbands.
    const twc::SubbandLayout layout(h.numFrames, h.levels);
    std::uint64_t frames = 0;
    for (int b = 0; b < layout.numBands(); ++b)
    {
      frames += layout.count[b];
    }
    if (frames != h.numFrames || static_cast<int>(h.quantizers.size()) != h.numBands())
    {
      twcfuzz::fail("readHeader: the subbands do not hold the frames");
    }
    // A header that reads writes back as the same bytes: every field is
    // checked and none is lost.
    std::vector<std::uint8_t> again;
    twc::writeHeader(h, again);
    if (again.size() != size || std::memcmp(again.data(), data, size) != 0)
    {
      twcfuzz::fail("readHeader: the header does not write back as it was read");
    }
  });
  // A frame count that fits the size when it is a multiple of 8, else not.
  twcfuzz::attempt("times ok", "times refused",
    [&] { twc::readTimes(data, size, (static_cast<std::uint64_t>(size) + 7) / 8); });
  return 0;
}
