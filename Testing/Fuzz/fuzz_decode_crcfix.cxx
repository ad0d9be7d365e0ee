// SPDX-License-Identifier: BSD-3-Clause
// The whole-file decoder and twc::inspect on the input with every CRC of
// its container recomputed: a mutation of a payload then reaches the
// section decoders instead of the checksum test (which fuzz_decode covers).
#include "twcFuzz.h"

#include "twcCodec.h"

TWC_FUZZ_WHOLE_FILE_BUDGET

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  twcfuzz::beginInput();
  const std::vector<std::uint8_t> fixed = twcfuzz::withFixedCrcs(data, size);
  twcfuzz::attempt("inspect ok", "inspect refused", [&] { twc::inspect(fixed.data(), fixed.size()); });
  twcfuzz::decodeAll(fixed.data(), fixed.size());
  return 0;
}
