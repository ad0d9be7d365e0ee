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
/// Files of one time segment are 1.0; of several, 2.0 (docs/FORMAT.md).
void writePreamble(std::vector<std::uint8_t>& out, std::uint16_t major = 1, std::uint16_t minor = 0);
void appendSection(std::vector<std::uint8_t>& out, std::uint32_t tag, const std::uint8_t* payload,
  std::size_t size);
/// The 1.x end marker (empty)...
void appendEnd(std::vector<std::uint8_t>& out);
/// ... and the 2.x one, which holds the offset of the INDX section's header
/// so that a reader finds the segments from the file's last 24 bytes.
void appendEnd(std::vector<std::uint8_t>& out, std::uint64_t indexOffset);

/// Random access: the version in a preamble (checked: magic, CRC, a major
/// this reader knows), and one section's 16 header bytes. checkSection
/// compares the CRC once the payload has been read.
struct SectionHeader
{
  std::uint32_t tag = 0;
  std::uint64_t size = 0;
  std::uint32_t crc = 0;
};
std::uint16_t readPreamble(const std::uint8_t* data, std::size_t size, std::uint16_t* minor = nullptr);
SectionHeader readSectionHeader(const std::uint8_t* header);
void checkSection(const std::uint8_t* header, const std::uint8_t* payload, std::size_t size,
  std::uint64_t offset);
/// Bytes the container adds around payloads: preamble, section headers, end.
std::size_t containerOverhead(std::size_t numSections);

/// Reading: checks the magic, the version, that every section lies inside
/// the file, every CRC, and that the end marker closes the file. Throws
/// twc::Error in words otherwise. The sections point into `data`.
std::vector<Section> parseContainer(const std::uint8_t* data, std::size_t size);

} // namespace twc

#endif
