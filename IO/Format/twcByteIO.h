// SPDX-License-Identifier: BSD-3-Clause
// Little-endian byte writing and bounds-checked reading. The reader throws
// twc::Error on any read past the end, so decoders never trust a size they
// have not checked against the bytes actually there.
#ifndef twcByteIO_h
#define twcByteIO_h

#include "twcSequence.h" // twc::Error

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace twc
{

class ByteWriter
{
public:
  explicit ByteWriter(std::vector<std::uint8_t>& out)
    : Out(out)
  {
  }
  void u8(std::uint8_t v) { Out.push_back(v); }
  void u16(std::uint16_t v) { put(v, 2); }
  void u32(std::uint32_t v) { put(v, 4); }
  void u64(std::uint64_t v) { put(v, 8); }
  void f64(double v)
  {
    std::uint64_t b;
    std::memcpy(&b, &v, 8);
    u64(b);
  }
  /// LEB128: 7 bits a byte, low first.
  void varint(std::uint64_t v)
  {
    while (v >= 0x80)
    {
      Out.push_back(static_cast<std::uint8_t>(v | 0x80));
      v >>= 7;
    }
    Out.push_back(static_cast<std::uint8_t>(v));
  }
  void bytes(const std::uint8_t* p, std::size_t n) { Out.insert(Out.end(), p, p + n); }
  std::size_t size() const { return Out.size(); }

private:
  void put(std::uint64_t v, int n)
  {
    for (int i = 0; i < n; ++i)
    {
      Out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
    }
  }
  std::vector<std::uint8_t>& Out;
};

class ByteReader
{
public:
  ByteReader(const std::uint8_t* data, std::size_t size, const char* what)
    : Data(data)
    , Size(size)
    , What(what)
  {
  }
  std::uint8_t u8() { return static_cast<std::uint8_t>(get(1)); }
  std::uint16_t u16() { return static_cast<std::uint16_t>(get(2)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(get(4)); }
  std::uint64_t u64() { return get(8); }
  double f64()
  {
    const std::uint64_t b = get(8);
    double v;
    std::memcpy(&v, &b, 8);
    return v;
  }
  std::uint64_t varint()
  {
    std::uint64_t v = 0;
    for (int shift = 0; shift < 64; shift += 7)
    {
      const std::uint8_t b = u8();
      v |= std::uint64_t(b & 0x7F) << shift;
      if (!(b & 0x80))
      {
        return v;
      }
    }
    throw Error(std::string("The ") + What + " holds an over-long number: the file is corrupt.");
  }
  const std::uint8_t* take(std::size_t n)
  {
    need(n);
    const std::uint8_t* p = Data + Pos;
    Pos += n;
    return p;
  }
  std::size_t position() const { return Pos; }
  std::size_t remaining() const { return Size - Pos; }
  void need(std::size_t n) const
  {
    if (n > Size - Pos)
    {
      throw Error(std::string("The ") + What + " ends early: the file is truncated or corrupt.");
    }
  }

private:
  std::uint64_t get(int n)
  {
    const std::uint8_t* p = take(static_cast<std::size_t>(n));
    std::uint64_t v = 0;
    for (int i = 0; i < n; ++i)
    {
      v |= std::uint64_t(p[i]) << (8 * i);
    }
    return v;
  }
  const std::uint8_t* Data;
  std::size_t Size;
  std::size_t Pos = 0;
  const char* What;
};

} // namespace twc

#endif
