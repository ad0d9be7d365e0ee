// SPDX-License-Identifier: BSD-3-Clause
#include "twcFuzz.h"

#include "twcCodec.h"
#include "twcFormat.h"

#include <zlib.h>

#include <cstring>

// The counters the generated wrappers (twcFuzzWrap.S) update: per counted
// decoder, the inputs that reached it, its calls, and the last input that
// reached it. Plain integers: libFuzzer runs one input at a time, and the
// decoders' parallel loops run on one thread (VTK's Sequential backend).
#include "twcFuzzCounted.h" // CountedNames
namespace
{
constexpr std::size_t NumCounted = sizeof(CountedNames) / sizeof(CountedNames[0]);
}
extern "C"
{
  std::uint64_t twc_fuzz_input = 0;
  std::uint64_t twc_fuzz_inputs[NumCounted];
  std::uint64_t twc_fuzz_calls[NumCounted];
  std::uint64_t twc_fuzz_last[NumCounted];
}

namespace twcfuzz
{

namespace
{
struct Event
{
  const char* name;
  std::uint64_t inputs, last;
};
constexpr std::size_t MaxEvents = 64;
Event Events[MaxEvents];
std::size_t NumEvents = 0;

void printStats()
{
  // One line per counter, easy to grep from a campaign's log.
  std::fprintf(stderr, "twc-fuzz-stats: inputs %llu\n", static_cast<unsigned long long>(twc_fuzz_input));
  for (std::size_t i = 0; i < NumEvents; ++i)
  {
    std::fprintf(stderr, "twc-fuzz-stats: event %s %llu\n", Events[i].name,
      static_cast<unsigned long long>(Events[i].inputs));
  }
  for (std::size_t i = 0; i < NumCounted; ++i)
  {
    std::fprintf(stderr, "twc-fuzz-stats: reached %s %llu inputs %llu calls\n", CountedNames[i],
      static_cast<unsigned long long>(twc_fuzz_inputs[i]),
      static_cast<unsigned long long>(twc_fuzz_calls[i]));
  }
}

std::uint32_t crcOf(std::uint32_t crc, const std::uint8_t* p, std::size_t n)
{
  while (n > 0)
  {
    const uInt piece = static_cast<uInt>(n < (1u << 30) ? n : (1u << 30));
    crc = static_cast<std::uint32_t>(crc32(crc, p, piece));
    p += piece;
    n -= piece;
  }
  return crc;
}

void putU32(std::uint8_t* p, std::uint32_t v)
{
  for (int i = 0; i < 4; ++i)
  {
    p[i] = static_cast<std::uint8_t>(v >> (8 * i));
  }
}

std::uint64_t getLE(const std::uint8_t* p, int n)
{
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i)
  {
    v |= std::uint64_t(p[i]) << (8 * i);
  }
  return v;
}
} // namespace

void beginInput()
{
  ++twc_fuzz_input;
}

void count(const char* name)
{
  std::size_t i = 0;
  while (i < NumEvents && Events[i].name != name)
  {
    ++i;
  }
  if (i == NumEvents)
  {
    if (NumEvents == MaxEvents)
    {
      return;
    }
    Events[NumEvents++] = { name, 0, 0 };
  }
  if (Events[i].last != twc_fuzz_input)
  {
    Events[i].last = twc_fuzz_input;
    ++Events[i].inputs;
  }
}

void fail(const char* what)
{
  std::fprintf(stderr, "twc fuzz: %s\n", what);
  std::abort();
}

void note(const char* name, const std::string& detail)
{
  std::size_t i = 0;
  while (i < NumEvents && Events[i].name != name)
  {
    ++i;
  }
  if (i == NumEvents)
  {
    std::fprintf(stderr, "twc fuzz: note (%s): %s\n", name, detail.c_str());
  }
  count(name);
}

void decodeAll(const std::uint8_t* data, std::size_t size)
{
  twc::DecodeResult full;
  if (!attempt("decode ok", "decode refused", [&] { full = twc::decode(data, size); }))
  {
    return;
  }
  const twc::Sequence& s = full.sequence;
  try
  {
    s.validate();
  }
  catch (const twc::Error& e)
  {
    note("decoded sequence fails validate()", e.what());
  }
  if (full.originalFrames.size() != s.numFrames)
  {
    fail("decode: one original frame index per decoded frame");
  }
  twc::DecoderOptions lowest;
  lowest.detailLevels = 0;
  twc::DecodeResult low;
  try
  {
    low = twc::decode(data, size, lowest);
  }
  catch (const twc::Error& e)
  {
    std::fprintf(stderr, "twc fuzz: %s\n", e.what());
    fail("decode: the lowest frame rate of a file that decodes in full is refused");
  }
  count("decode lowest ok");
  const twc::Sequence& l = low.sequence;
  if (l.numFrames > s.numFrames || l.numFrames == 0 || l.numPoints != s.numPoints ||
    !(l.cells == s.cells) || l.arrays.size() != s.arrays.size() ||
    low.originalFrames.size() != l.numFrames)
  {
    fail("decode: the lowest frame rate disagrees with the full decode");
  }
  for (std::size_t m = 0; m < l.numFrames; ++m)
  {
    const std::size_t t = low.originalFrames[m];
    // The times of the kept frames, bit for bit (NaN included).
    if (t >= s.numFrames || std::memcmp(&l.times[m], &s.times[t], sizeof(double)) != 0)
    {
      fail("decode: a frame of the lowest frame rate has the wrong time");
    }
  }
}

std::vector<std::uint8_t> withFixedCrcs(const std::uint8_t* data, std::size_t size)
{
  std::vector<std::uint8_t> out(data, data + size);
  if (size < twc::format::PreambleSize)
  {
    return out;
  }
  putU32(out.data() + 12, crcOf(crcOf(0, nullptr, 0), out.data(), 12));
  std::size_t pos = twc::format::PreambleSize;
  while (size - pos >= twc::format::SectionHeaderSize)
  {
    const std::uint64_t n = getLE(out.data() + pos + 4, 8);
    if (n > size - pos - twc::format::SectionHeaderSize)
    {
      break; // a size past the end: the container check is what is left to test
    }
    // Over the tag and the size, then the payload (twcContainer.cxx).
    std::uint32_t crc = crcOf(crcOf(0, nullptr, 0), out.data() + pos, 12);
    crc = crcOf(crc, out.data() + pos + twc::format::SectionHeaderSize, static_cast<std::size_t>(n));
    putU32(out.data() + pos + 12, crc);
    pos += twc::format::SectionHeaderSize + static_cast<std::size_t>(n);
  }
  return out;
}

std::uint32_t takeU32(const std::uint8_t*& data, std::size_t& size)
{
  std::uint8_t b[4] = { 0, 0, 0, 0 };
  const std::size_t n = size < 4 ? size : 4;
  if (n > 0)
  {
    std::memcpy(b, data, n);
  }
  data += n;
  size -= n;
  return static_cast<std::uint32_t>(getLE(b, 4));
}

std::uint8_t takeU8(const std::uint8_t*& data, std::size_t& size)
{
  if (size == 0)
  {
    return 0;
  }
  --size;
  return *data++;
}

} // namespace twcfuzz

/// The decoders' memory budget (twc::checkAllocation), in bytes: 1 GiB,
/// well under the runs' -malloc_limit_mb=2048, so that an allocation above
/// that is a size a decoder did not check. The whole-file targets define
/// their own, smaller one (twcFuzz.h).
/// (A weak function, not a weak constant: the compiler may fold a constant's
/// initializer into this file's code, never a weak function's result.)
extern "C" __attribute__((weak, noinline)) const char* twc_fuzz_memory_limit()
{
  return "1073741824";
}

/// Before the first input: the decoders' memory budget, and the counters'
/// report at exit (libFuzzer leaves through exit() when a run ends).
extern "C" int LLVMFuzzerInitialize(int*, char***)
{
  // TWC_FUZZ_MAX_MEMORY replaces the target's budget, to reproduce a
  // finding under another one.
  const char* limit = std::getenv("TWC_FUZZ_MAX_MEMORY");
  setenv("TWC_MAX_MEMORY", limit && *limit ? limit : twc_fuzz_memory_limit(), 1);
  if (std::getenv("TWC_FUZZ_STATS") && *std::getenv("TWC_FUZZ_STATS"))
  {
    std::atexit(twcfuzz::printStats);
  }
  return 0;
}
