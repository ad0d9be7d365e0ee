// SPDX-License-Identifier: BSD-3-Clause
// Adaptive multi-symbol range coding: one decision per symbol of an alphabet
// of up to 32, where the binary coder (twcRangeCoder.h) takes one per bit of
// a binarization. The models are frequency counts that adapt fast (+24 a use,
// halved past a total of 2048): the grouped band coder's study
// (docs/BENCHMARKS.md) measured that halving later loses 1.8 % of the bytes,
// as the statistics along a band drift. The bytes are the binary coder's
// (RangeEncoderBase: LZMA's carry handling).
#ifndef twcSymbolCoder_h
#define twcSymbolCoder_h

#include "twcRangeCoder.h" // the byte side, shared

#include <cstddef>
#include <cstdint>
#include <vector>

namespace twc
{

/// The frequencies of an alphabet of N symbols (N <= 32), each at least 1.
template <int N>
struct SymbolModel
{
  static_assert(N >= 2 && N <= 32, "an alphabet of 2 to 32 symbols");
  static constexpr std::uint32_t Increment = 24;
  static constexpr std::uint32_t Limit = 2048; ///< the total that halves every count
  std::uint16_t freq[N];
  std::uint32_t total = N;

  SymbolModel()
  {
    for (int s = 0; s < N; ++s)
      freq[s] = 1;
  }
  void update(int s)
  {
    freq[s] = static_cast<std::uint16_t>(freq[s] + Increment);
    total += Increment;
    if (total > Limit)
    {
      total = 0;
      for (int k = 0; k < N; ++k)
      {
        freq[k] = static_cast<std::uint16_t>((freq[k] + 1) >> 1);
        total += freq[k];
      }
    }
  }
};

namespace detail
{
/// floor(2^32 / t) for the totals a model reaches (2 to Limit): the range
/// coder's Range / total as a multiplication, the same in encoder and decoder.
struct Reciprocals
{
  std::uint32_t of[2049];
  constexpr Reciprocals()
    : of{}
  {
    of[0] = of[1] = 0xFFFFFFFFu;
    for (std::uint32_t t = 2; t <= 2048; ++t)
      of[t] = static_cast<std::uint32_t>((std::uint64_t(1) << 32) / t);
  }
};
inline constexpr Reciprocals reciprocals{};
/// Range / total, rounded down, or a little less: r * total <= Range always.
inline std::uint32_t share(std::uint32_t range, std::uint32_t total)
{
  return static_cast<std::uint32_t>((static_cast<std::uint64_t>(range) * reciprocals.of[total]) >> 32);
}
} // namespace detail

/// The most a symbol can be sure of: a model's total never exceeds Limit
/// when it codes and every other symbol keeps a count of 1, so a symbol
/// costs at least -log2((Limit - 1) / Limit) bits, which bounds how many
/// symbols n bytes can hold (a decoder's check of a header's sizes).
constexpr double MinBitsPerSymbol = 0.0007;

class SymbolEncoder : public RangeEncoderBase
{
public:
  explicit SymbolEncoder(std::vector<std::uint8_t>& out)
    : RangeEncoderBase(out)
  {
  }
  template <int N>
  void encode(SymbolModel<N>& m, int s)
  {
    std::uint32_t cum = 0;
    for (int k = 0; k < s; ++k)
      cum += m.freq[k];
    const std::uint32_t r = detail::share(Range, m.total);
    Low += static_cast<std::uint64_t>(r) * cum;
    Range = r * m.freq[s];
    m.update(s);
    normalize();
  }
  /// `bits` (1 to 16) raw bits of `value`, each with probability 1/2.
  void encodeBits(std::uint32_t value, int bits)
  {
    Range >>= bits;
    Low += static_cast<std::uint64_t>(Range) * (value & ((1u << bits) - 1));
    normalize();
  }
};

/// Decodes what SymbolEncoder wrote. A stream no encoder wrote decodes to
/// some symbols, never out of bounds: overrun() and damaged() tell the
/// caller the file is corrupt.
class SymbolDecoder : public RangeDecoderBase
{
public:
  SymbolDecoder(const std::uint8_t* data, std::size_t size)
    : RangeDecoderBase(data, size)
  {
  }
  template <int N>
  int decode(SymbolModel<N>& m)
  {
    // The symbol whose interval [r cum, r (cum + freq)) holds Code, found
    // without a division: the common symbols come first in small alphabets.
    const std::uint32_t r = detail::share(Range, m.total);
    int s = 0;
    std::uint32_t cum = 0;
    while (s < N - 1 && r * (cum + m.freq[s]) <= Code)
      cum += m.freq[s++];
    if (r * (cum + m.freq[s]) <= Code)
      Damaged = true; // past the last interval: no encoder wrote this
    Code -= r * cum;
    Range = r * m.freq[s];
    m.update(s);
    normalize();
    return s;
  }
  std::uint32_t decodeBits(int bits)
  {
    Range >>= bits;
    std::uint32_t v = Code / Range;
    if (v >> bits)
    {
      Damaged = true;
      v = (1u << bits) - 1;
    }
    Code -= Range * v;
    normalize();
    return v;
  }
  bool damaged() const { return Damaged; }

private:
  bool Damaged = false;
};

} // namespace twc

#endif
