// SPDX-License-Identifier: BSD-3-Clause
// What the fuzz targets share: the outcome of one input (a twc::Error is an
// accepted answer to hostile bytes; anything else escapes to libFuzzer as a
// finding), counters printed at exit with TWC_FUZZ_STATS=1, and the
// container CRC fix-up that lets mutations reach the section decoders.
#ifndef twcFuzz_h
#define twcFuzz_h

#include "twcSequence.h" // twc::Error

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace twcfuzz
{

/// Starts an input: the decoders' counters count it once however many
/// times it calls them. Every LLVMFuzzerTestOneInput calls this first.
void beginInput();

/// Counts an event of this input under `name` (a string literal: counters
/// are told apart by its address).
void count(const char* name);

/// Runs `f`; true if it returned, false if it threw twc::Error (counted as
/// "<what> ok" or "<what> refused"). Other exceptions are findings and go on.
template <class F>
bool attempt(const char* okName, const char* refusedName, F&& f)
{
  try
  {
    f();
  }
  catch (const twc::Error&)
  {
    count(refusedName);
    return false;
  }
  count(okName);
  return true;
}

/// A broken invariant of a round trip: printed, then abort() so that
/// libFuzzer saves the input as a crash.
[[noreturn]] void fail(const char* what);

/// Notes, once per kind, a decoded result that is not what a valid file
/// gives (counted as `name`; printed the first time with `detail`). Not a
/// crash: such results are reported for a person to judge.
void note(const char* name, const std::string& detail);

/// twc::decode at the full frame rate and, if that succeeds, at the lowest
/// (which reads a subset of the same file and must succeed too); checks the
/// results against each other and twc::Sequence::validate().
void decodeAll(const std::uint8_t* data, std::size_t size);

/// A whole-file target's memory budget. A valid file can make the decoder
/// fill its budget (all-zero bands code nothing, so a few hundred bytes
/// can stand for a sequence of any size), and under the sanitizers
/// decoding 1 GiB takes seconds: the whole-file targets use 64 MiB, so that
/// an input over -timeout=1 is slow work, not a big valid output.
#define TWC_FUZZ_WHOLE_FILE_BUDGET                                                                   \
  extern "C" const char* twc_fuzz_memory_limit()                                                   \
  {                                                                                                \
    return "67108864";                                                                             \
  }

/// The input with the preamble's CRC and every section's CRC recomputed, as
/// far as the section sizes lie within the input (docs/FORMAT.md).
std::vector<std::uint8_t> withFixedCrcs(const std::uint8_t* data, std::size_t size);

/// Little-endian reads from the front of an input, advancing it (0 past the end).
std::uint32_t takeU32(const std::uint8_t*& data, std::size_t& size);
std::uint8_t takeU8(const std::uint8_t*& data, std::size_t& size);

} // namespace twcfuzz

#endif
