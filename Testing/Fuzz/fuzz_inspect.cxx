// SPDX-License-Identifier: BSD-3-Clause
// twc::inspect (`twc info`) on raw bytes: the header, times, cells and array
// descriptions without the bands, and the valence analysis of the cells.
#include "twcFuzz.h"

#include "twcCodec.h"

TWC_FUZZ_WHOLE_FILE_BUDGET

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  twcfuzz::beginInput();
  twcfuzz::attempt("inspect ok", "inspect refused", [&] { twc::inspect(data, size); });
  return 0;
}
