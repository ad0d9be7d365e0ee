// SPDX-License-Identifier: BSD-3-Clause
#include "twcArrayCoder.h"

#include "twcByteIO.h"
#include "twcFieldCoder.h"
#include "twcFormat.h"
#include "twcMemory.h"

#include <zstd.h>

namespace twc
{

namespace
{
constexpr int ZstdLevel = 9; // arrays can be large: a good ratio at a fair speed
constexpr std::size_t MaxNameLength = 4096;
/// The third byte of an ARRY payload.
constexpr std::uint8_t CodingStatic = 0, CodingVarying = 1, CodingLossy = 2;

void writeDescription(const DataArray& a, std::uint8_t coding, std::size_t tuples,
  std::size_t frames, ByteWriter& o)
{
  o.u8(static_cast<std::uint8_t>(a.association));
  o.u8(static_cast<std::uint8_t>(a.vtkType));
  o.u8(coding);
  o.varint(static_cast<std::uint64_t>(a.components));
  o.varint(a.name.size());
  o.bytes(reinterpret_cast<const std::uint8_t*>(a.name.data()), a.name.size());
  o.varint(tuples);
  o.varint(coding == CodingStatic ? 1 : frames);
}

/// XOR of each frame with the previous one (in place, last frame first).
void xorFrames(std::vector<std::uint8_t>& v, std::size_t frameBytes)
{
  for (std::size_t i = v.size(); i-- > frameBytes;)
  {
    v[i] ^= v[i - frameBytes];
  }
}

/// The inverse (first frame first).
void unxorFrames(std::vector<std::uint8_t>& v, std::size_t frameBytes)
{
  for (std::size_t i = frameBytes; i < v.size(); ++i)
  {
    v[i] ^= v[i - frameBytes];
  }
}

/// Byte k of every value goes to plane k.
std::vector<std::uint8_t> shuffle(const std::vector<std::uint8_t>& v, std::size_t w)
{
  const std::size_t n = v.size() / w;
  std::vector<std::uint8_t> out(v.size());
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = 0; k < w; ++k)
      out[k * n + i] = v[i * w + k];
  return out;
}

std::vector<std::uint8_t> unshuffle(const std::vector<std::uint8_t>& v, std::size_t w)
{
  const std::size_t n = v.size() / w;
  std::vector<std::uint8_t> out(v.size());
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = 0; k < w; ++k)
      out[i * w + k] = v[k * n + i];
  return out;
}
} // namespace

void encodeArray(const DataArray& a, std::size_t tuples, std::size_t frames,
  std::vector<std::uint8_t>& out)
{
  const std::size_t w = DataArray::valueSize(a.vtkType);
  std::vector<std::uint8_t> raw = a.values;
  if (a.timeVarying)
  {
    xorFrames(raw, a.frameBytes(tuples));
  }
  raw = shuffle(raw, w);
  std::vector<std::uint8_t> packed(ZSTD_compressBound(raw.size()));
  const std::size_t n = ZSTD_compress(packed.data(), packed.size(), raw.data(), raw.size(), ZstdLevel);
  if (ZSTD_isError(n))
  {
    throw Error("Compressing the data array '" + a.name + "' failed: " + ZSTD_getErrorName(n));
  }
  ByteWriter o(out);
  writeDescription(a, a.timeVarying ? CodingVarying : CodingStatic, tuples, frames, o);
  o.bytes(packed.data(), n);
}

void encodeLossyArray(const DataArray& a, std::size_t tuples, std::size_t frames,
  const std::vector<double>& bounds, const FieldOrders& orders, std::vector<std::uint8_t>& out,
  std::vector<double>& maxError)
{
  if (!lossyCodable(a) || bounds.size() != static_cast<std::size_t>(a.components))
  {
    throw Error("The data array '" + a.name + "' cannot be coded lossily: only time-varying "
      "float32 and float64 arrays can.");
  }
  ByteWriter o(out);
  writeDescription(a, CodingLossy, tuples, frames, o);
  encodeFieldValues(a, tuples, frames, bounds, orders, out, maxError);
}

namespace
{
/// Reads the description that precedes the values; leaves `r` at the tuples.
DataArray readDescription(ByteReader& r)
{
  DataArray a;
  const std::uint8_t association = r.u8();
  a.vtkType = r.u8();
  const std::uint8_t timeVarying = r.u8();
  const std::uint64_t components = r.varint();
  const std::uint64_t nameLength = r.varint();
  if (association > 1 || timeVarying > CodingLossy || DataArray::valueSize(a.vtkType) == 0 ||
    components < 1 || components > 1u << 16 || nameLength > MaxNameLength ||
    (timeVarying == CodingLossy && a.vtkType != 10 && a.vtkType != 11))
  {
    throw Error("A data array section is damaged: the file is corrupt.");
  }
  a.association = static_cast<DataArray::Association>(association);
  a.timeVarying = timeVarying != CodingStatic;
  a.coding.lossy = timeVarying == CodingLossy;
  a.components = static_cast<int>(components);
  const std::uint8_t* name = r.take(static_cast<std::size_t>(nameLength));
  a.name.assign(reinterpret_cast<const char*>(name), static_cast<std::size_t>(nameLength));
  return a;
}
} // namespace

DataArray describeArray(const std::uint8_t* data, std::size_t size)
{
  ByteReader r(data, size, "data array section");
  DataArray a = readDescription(r);
  if (a.coding.lossy)
  {
    r.varint(); // tuples
    r.varint(); // frames
    describeFieldValues(r, a);
  }
  a.coding.bytes = size;
  return a;
}

DataArray decodeArray(const std::uint8_t* data, std::size_t size, std::size_t numPoints,
  std::size_t numCells, std::size_t numFrames, std::uint64_t memoryLimit, const TupleOrders& orders)
{
  ByteReader r(data, size, "data array section");
  DataArray a = readDescription(r);
  const std::uint64_t components = static_cast<std::uint64_t>(a.components);
  const std::uint64_t tuples = r.varint();
  const std::uint64_t frames = r.varint();
  const std::size_t expectedTuples =
    a.association == DataArray::Association::Point ? numPoints : numCells;
  if (tuples != expectedTuples || frames != (a.timeVarying ? numFrames : 1))
  {
    throw Error("The data array '" + a.name + "' does not match the sequence's size: the file "
                                               "is corrupt.");
  }
  checkAllocation(static_cast<double>(expectedTuples) * static_cast<double>(components) *
      static_cast<double>(frames) *
      // a lossy array: its values, and one track's indices, residuals and
      // wavelet reconstruction (3 components of 4 + 4 + 8 bytes)
      (a.coding.lossy ? static_cast<double>(DataArray::valueSize(a.vtkType)) + 48.0 / static_cast<double>(components)
                      : 2.0 * static_cast<double>(DataArray::valueSize(a.vtkType))),
    "Decoding the data array '" + a.name + "'", memoryLimit,
    std::to_string(tuples) + " tuples of " + std::to_string(components) + " components in " +
      std::to_string(frames) + (frames == 1 ? " frame" : " frames"));
  a.coding.bytes = size;
  if (a.coding.lossy)
  {
    if (!orders)
      throw Error("The lossy data array '" + a.name + "' lies where only exact arrays can: the file is corrupt.");
    decodeFieldValues(r, a, expectedTuples, static_cast<std::size_t>(frames), orders(a.association));
    if (r.remaining() != 0)
      throw Error("The lossy data array '" + a.name + "' has bytes after its values: the file is corrupt.");
    return a;
  }
  const std::size_t rawSize = a.frameBytes(expectedTuples) * static_cast<std::size_t>(frames);
  const unsigned long long declared = ZSTD_getFrameContentSize(data + r.position(), r.remaining());
  if (declared != rawSize)
  {
    throw Error("The data array '" + a.name + "' is damaged: the file is corrupt.");
  }
  std::vector<std::uint8_t> raw(rawSize);
  const std::size_t n = ZSTD_decompress(raw.data(), raw.size(), data + r.position(), r.remaining());
  if (ZSTD_isError(n) || n != rawSize)
  {
    throw Error("The data array '" + a.name + "' is damaged: the file is corrupt.");
  }
  a.values = unshuffle(raw, DataArray::valueSize(a.vtkType));
  if (a.timeVarying)
  {
    unxorFrames(a.values, a.frameBytes(expectedTuples));
  }
  return a;
}

} // namespace twc
