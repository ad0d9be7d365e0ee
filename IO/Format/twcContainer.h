// SPDX-License-Identifier: BSD-3-Clause
// The .twc container: a preamble (magic, version) and a list of sections,
// each with its size and a CRC-32, so that a reader can skip what it does not
// need (the finer subbands, for a lower frame rate) and detect any damage.
#ifndef twcContainer_h
#define twcContainer_h

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace twc
{

struct Section
{
  std::uint32_t tag = 0;
  std::size_t offset = 0; ///< of the payload in the file
  std::size_t size = 0;
  const std::uint8_t* data = nullptr;
};

/// "HEAD", "BAND", ... for messages and `twc info`.
std::string tagName(std::uint32_t tag);

/// Writing: the preamble, then sections in order, then the end marker.
void writePreamble(std::vector<std::uint8_t>& out);
void appendSection(std::vector<std::uint8_t>& out, std::uint32_t tag, const std::uint8_t* payload,
  std::size_t size);
void appendEnd(std::vector<std::uint8_t>& out);
/// Bytes the container adds around payloads: preamble, section headers, end.
std::size_t containerOverhead(std::size_t numSections);

/// Reading: checks the magic, the version, that every section lies inside
/// the file, every CRC, and that the end marker closes the file. Throws
/// twc::Error in words otherwise. The sections point into `data`.
std::vector<Section> parseContainer(const std::uint8_t* data, std::size_t size);

} // namespace twc

#endif
