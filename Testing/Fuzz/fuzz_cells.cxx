// SPDX-License-Identifier: BSD-3-Clause
// The general cell decoder alone (decodeCells). The input is
//   numPoints u32 | cell stream (a CONN payload after its coder byte 2)
#include "twcFuzz.h"
#include "twcFuzzCells.h"

#include "twcCellCoder.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  twcfuzz::beginInput();
  const std::size_t numPoints = twcfuzz::takeU32(data, size);
  twc::CellArray cells;
  if (twcfuzz::attempt("cells ok", "cells refused", [&] { cells = twc::decodeCells(data, size, numPoints); }))
  {
    twcfuzz::checkDecodedCells(cells, numPoints, {}, twc::format::ConnectivityCoder::Cells);
  }
  return 0;
}
