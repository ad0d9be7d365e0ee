// SPDX-License-Identifier: BSD-3-Clause
// An ARRY payload alone (decodeArray, describeArray). The input is
//   numPoints u32 | numCells u32 | numFrames u32 | payload
// (the sequence's sizes the decoder checks the array against).
#include "twcFuzz.h"

#include "twcArrayCoder.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  twcfuzz::beginInput();
  const std::size_t numPoints = twcfuzz::takeU32(data, size);
  const std::size_t numCells = twcfuzz::takeU32(data, size);
  const std::size_t numFrames = twcfuzz::takeU32(data, size);
  twc::DataArray described;
  const bool describedOk = twcfuzz::attempt(
    "describe ok", "describe refused", [&] { described = twc::describeArray(data, size); });
  twc::DataArray a;
  if (!twcfuzz::attempt("array ok", "array refused",
        [&] { a = twc::decodeArray(data, size, numPoints, numCells, numFrames); }))
  {
    return 0;
  }
  if (!describedOk || described.name != a.name || described.vtkType != a.vtkType ||
    described.components != a.components || described.association != a.association ||
    described.timeVarying != a.timeVarying)
  {
    twcfuzz::fail("describeArray disagrees with decodeArray");
  }
  const std::size_t tuples = a.association == twc::DataArray::Association::Point ? numPoints : numCells;
  const std::size_t frames = a.timeVarying ? numFrames : 1;
  if (a.values.size() != a.frameBytes(tuples) * frames)
  {
    twcfuzz::fail("decodeArray: the values do not have the declared size");
  }
  // Lossless: coded again, the same array comes back.
  std::vector<std::uint8_t> again;
  twc::encodeArray(a, tuples, numFrames, again);
  twc::DataArray b;
  try
  {
    b = twc::decodeArray(again.data(), again.size(), numPoints, numCells, numFrames);
  }
  catch (const twc::Error&)
  {
    twcfuzz::fail("decodeArray refuses what encodeArray wrote");
  }
  if (b.values != a.values || b.name != a.name || b.vtkType != a.vtkType || b.components != a.components)
  {
    twcfuzz::fail("a data array does not survive encodeArray then decodeArray");
  }
  twcfuzz::count("array re-encoded");
  return 0;
}
