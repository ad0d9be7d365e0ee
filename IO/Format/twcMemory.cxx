// SPDX-License-Identifier: BSD-3-Clause
#include "twcMemory.h"

#include "twcSequence.h" // twc::Error

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include <unistd.h>

namespace twc
{

std::uint64_t availableMemory()
{
  // MemAvailable counts the page cache the kernel would give back; the free
  // pages alone understate it (a machine that has read a big file looks full).
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  std::uint64_t kib = 0;
  while (meminfo >> key >> kib)
  {
    if (key == "MemAvailable:")
    {
      return kib * 1024;
    }
    meminfo.ignore(256, '\n');
  }
  const long pages = sysconf(_SC_AVPHYS_PAGES), pageSize = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && pageSize > 0
    ? static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(pageSize)
    : 0;
}

std::uint64_t defaultMemoryLimit()
{
  if (const char* env = std::getenv("TWC_MAX_MEMORY"))
  {
    if (*env)
    {
      return parseByteSize(env);
    }
  }
  return availableMemory() / 2;
}

std::uint64_t parseByteSize(const std::string& text)
{
  const auto bad = [&]() {
    return Error("'" + text + "' is not a memory size: give bytes or a number with K, M, G or "
                              "T, such as 4G.");
  };
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end == text.c_str() || !std::isfinite(v) || v <= 0)
  {
    throw bad();
  }
  std::string unit(end);
  for (char& c : unit)
  {
    c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  }
  double scale = 1;
  if (!unit.empty() && unit != "B")
  {
    const std::string prefixes = "KMGT";
    const std::size_t p = prefixes.find(unit[0]);
    const std::string rest = unit.substr(1);
    if (p == std::string::npos || !(rest.empty() || rest == "B" || rest == "IB"))
    {
      throw bad();
    }
    scale = std::pow(1024.0, static_cast<double>(p + 1));
  }
  const double bytes = v * scale;
  if (bytes < 1 || bytes > 1.8e19)
  {
    throw bad();
  }
  return static_cast<std::uint64_t>(bytes);
}

std::string formatBytes(double bytes)
{
  static const char* const units[] = { "bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB" };
  int u = 0;
  while (bytes >= 1024 && u < 6)
  {
    bytes /= 1024;
    ++u;
  }
  char buf[48];
  if (u == 0)
    std::snprintf(buf, sizeof buf, "%.0f bytes", bytes);
  else
    std::snprintf(buf, sizeof buf, "%.3g %s", bytes, units[u]);
  return buf;
}

void checkAllocation(double bytes, const std::string& what, std::uint64_t limit,
  const std::string& claim)
{
  if (limit == 0)
  {
    limit = defaultMemoryLimit();
  }
  if (limit == 0 || bytes <= static_cast<double>(limit))
  {
    return;
  }
  throw Error(what + (claim.empty() ? "" : " (the file claims " + claim + ")") + " needs " +
    formatBytes(bytes) + ", more than the " + formatBytes(static_cast<double>(limit)) +
    " the decoder may use (by default half of the memory available now; --max-memory or "
    "TWC_MAX_MEMORY sets it): the file is corrupt, or too large for this machine.");
}

} // namespace twc
