// SPDX-License-Identifier: BSD-3-Clause
// Adaptive binary arithmetic (range) coding: the entropy coder behind every
// quantized coefficient. The carry handling is LZMA's (a byte cache plus a
// count of pending 0xFF bytes), which is simple and proven; each binary
// decision has an adaptive probability that mixes a fast and a slow estimate,
// so that a context both learns quickly and settles precisely.
#ifndef twcRangeCoder_h
#define twcRangeCoder_h

#include <cstddef>
#include <cstdint>
#include <vector>

namespace twc
{

/// The probability that the next bit is 0, in 1/2^15, kept as the mean of two
/// estimates adapting at rates 1/16 and 1/128.
struct BitModel
{
  static constexpr int Bits = 15;
  static constexpr std::uint32_t One = 1u << Bits;
  /// Updates seen while warming up; Settled once the rates are 1/16 and 1/128.
  static constexpr std::uint8_t Settled = 255;
  std::uint16_t fast = One / 2;
  std::uint16_t slow = One / 2;
  std::uint8_t seen = Settled;

  std::uint32_t p0() const { return (std::uint32_t(fast) + slow) >> 1; }
  /// Starts the model learning as a count would (format 2.x bands): the
  /// n-th update moves both estimates by 1/(n+1) of the way (the fast one
  /// never by less than 1/16), so that a model knows its statistics after a
  /// few dozen bits instead of a few hundred. A file of many time segments
  /// restarts every model in every segment, and the fixed rates alone would
  /// spend the first hundred bits of each relearning what it knew.
  void warm() { seen = 0; }
  void update(int bit)
  {
    if (seen != Settled)
    {
      warmUpdate(bit);
      return;
    }
    if (bit)
    {
      fast -= fast >> 4;
      slow -= slow >> 7;
    }
    else
    {
      fast += (One - fast) >> 4;
      slow += (One - slow) >> 7;
    }
  }
  void warmUpdate(int bit)
  {
    const std::uint32_t ds = std::uint32_t(seen) + 2, df = ds < 16 ? ds : 16;
    if (bit)
    {
      fast = static_cast<std::uint16_t>(fast - fast / df);
      slow = static_cast<std::uint16_t>(slow - slow / ds);
    }
    else
    {
      fast = static_cast<std::uint16_t>(fast + (One - fast) / df);
      slow = static_cast<std::uint16_t>(slow + (One - slow) / ds);
    }
    seen = ds + 1 >= 128 ? Settled : static_cast<std::uint8_t>(seen + 1);
  }
  /// The smallest and largest probability a model reaches: each decision
  /// costs at least -log2(1 - MinP) bits, which bounds how many decisions a
  /// stream of n bytes can hold (used to reject absurd sizes in a header).
  static constexpr double MinProbability = 72.0 / One;
};

/// At least this many bits per binary decision, whatever the data.
constexpr double MinBitsPerDecision = 0.0031;

/// The byte side of a range encoder, shared by the binary coder below and
/// the multi-symbol one (twcSymbolCoder.h): a 32-bit range, a 64-bit low
/// whose carry propagates through a cached byte and a count of pending 0xFF
/// bytes (LZMA's scheme), renormalised a byte at a time below 2^24.
class RangeEncoderBase
{
public:
  /// Writes the 5 bytes that end the stream.
  void finish()
  {
    for (int i = 0; i < 5; ++i)
    {
      shiftLow();
    }
  }

protected:
  explicit RangeEncoderBase(std::vector<std::uint8_t>& out)
    : Out(out)
  {
  }
  void normalize()
  {
    while (Range < (1u << 24))
    {
      Range <<= 8;
      shiftLow();
    }
  }
  void shiftLow()
  {
    if (static_cast<std::uint32_t>(Low) < 0xFF000000u || (Low >> 32) != 0)
    {
      const std::uint8_t carry = static_cast<std::uint8_t>(Low >> 32);
      std::uint8_t byte = Cache;
      do
      {
        Out.push_back(static_cast<std::uint8_t>(byte + carry));
        byte = 0xFF;
      } while (--CacheSize != 0);
      Cache = static_cast<std::uint8_t>(Low >> 24);
    }
    ++CacheSize;
    Low = (Low & 0x00FFFFFFu) << 8;
  }

  std::vector<std::uint8_t>& Out;
  std::uint64_t Low = 0;
  std::uint32_t Range = 0xFFFFFFFFu;
  std::uint8_t Cache = 0;
  std::uint64_t CacheSize = 1;
};

class RangeEncoder : public RangeEncoderBase
{
public:
  explicit RangeEncoder(std::vector<std::uint8_t>& out)
    : RangeEncoderBase(out)
  {
  }

  void encode(BitModel& m, int bit)
  {
    const std::uint32_t bound = (Range >> BitModel::Bits) * m.p0();
    if (bit)
    {
      Low += bound;
      Range -= bound;
    }
    else
    {
      Range = bound;
    }
    m.update(bit);
    normalize();
  }
  /// A bit with probability 1/2 and no model (sign bits, low mantissa bits).
  void encodeDirect(int bit)
  {
    Range >>= 1;
    if (bit)
    {
      Low += Range;
    }
    normalize();
  }
};

/// The byte side of a range decoder (RangeEncoderBase's inverse). Reading
/// past the end of the stream yields zero bytes rather than undefined
/// behaviour; overrun() tells the caller that the stream was too short for
/// what was decoded (a corrupt file).
class RangeDecoderBase
{
public:
  /// True if decoding needed more bytes than the stream has.
  bool overrun() const { return Pos > Size; }

protected:
  RangeDecoderBase(const std::uint8_t* data, std::size_t size)
    : Data(data)
    , Size(size)
  {
    for (int i = 0; i < 5; ++i)
    {
      Code = (Code << 8) | next();
    }
  }
  std::uint32_t next() { return Pos < Size ? Data[Pos++] : (++Pos, 0u); }
  void normalize()
  {
    while (Range < (1u << 24))
    {
      Range <<= 8;
      Code = (Code << 8) | next();
    }
  }

  const std::uint8_t* Data;
  std::size_t Size;
  std::size_t Pos = 0;
  std::uint32_t Code = 0;
  std::uint32_t Range = 0xFFFFFFFFu;
};

/// Decodes what RangeEncoder wrote.
class RangeDecoder : public RangeDecoderBase
{
public:
  RangeDecoder(const std::uint8_t* data, std::size_t size)
    : RangeDecoderBase(data, size)
  {
  }

  int decode(BitModel& m)
  {
    const std::uint32_t bound = (Range >> BitModel::Bits) * m.p0();
    int bit;
    if (Code < bound)
    {
      Range = bound;
      bit = 0;
    }
    else
    {
      Code -= bound;
      Range -= bound;
      bit = 1;
    }
    m.update(bit);
    normalize();
    return bit;
  }
  int decodeDirect()
  {
    Range >>= 1;
    const int bit = Code >= Range ? 1 : 0;
    if (bit)
    {
      Code -= Range;
    }
    normalize();
    return bit;
  }
};

} // namespace twc

#endif
