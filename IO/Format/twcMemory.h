// SPDX-License-Identifier: BSD-3-Clause
// The memory budget of the decoders. A file from a stranger may declare any
// size; a decoder about to allocate because a file says so first checks the
// amount against this budget, so that an absurd or hostile size is an error
// in words, not a process killed by the kernel's out-of-memory killer.
#ifndef twcMemory_h
#define twcMemory_h

#include <cstdint>
#include <string>

namespace twc
{

/// A limit for the encoder's own streams, which decode data already in memory.
constexpr std::uint64_t NoMemoryLimit = ~std::uint64_t(0);

/// The memory this machine has available now (MemAvailable of
/// /proc/meminfo: free memory plus what the kernel can reclaim), in bytes;
/// the free physical pages where that is not known.
std::uint64_t availableMemory();

/// The default budget of a decoder: the environment's TWC_MAX_MEMORY if set
/// (a size as parseByteSize reads it), else half of availableMemory(), so
/// that a decode leaves the rest of the machine room to work.
std::uint64_t defaultMemoryLimit();

/// "2G", "512M", "1.5GiB", "100000000": bytes (K, M, G, T are powers of
/// 1024, with or without "iB"/"B"). Throws twc::Error on anything else.
std::uint64_t parseByteSize(const std::string& text);

/// "3.21 GiB", "512 MiB", "800 bytes".
std::string formatBytes(double bytes);

/// Throws twc::Error in words if `bytes` exceed `limit` (0: the default
/// limit). `what` names the work ("Decoding this file"); `claim` says what
/// the file declares ("700000000 points and 1 time step"), may be empty.
void checkAllocation(double bytes, const std::string& what, std::uint64_t limit = 0,
  const std::string& claim = std::string());

} // namespace twc

#endif
