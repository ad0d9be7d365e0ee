// SPDX-License-Identifier: BSD-3-Clause
// The whole-file decoder on raw bytes: what `twc decode` and the reader do
// with a file from a stranger. Most mutations stop at a CRC check here;
// fuzz_decode_crcfix gets past them.
#include "twcFuzz.h"

TWC_FUZZ_WHOLE_FILE_BUDGET

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  twcfuzz::beginInput();
  twcfuzz::decodeAll(data, size);
  return 0;
}
