// SPDX-License-Identifier: BSD-3-Clause
#include "twcContainer.h"

#include "twcByteIO.h"
#include "twcFormat.h"

#include <zlib.h>

#include <algorithm>

namespace twc
{

namespace
{
std::uint32_t crc32Of(const std::uint8_t* p, std::size_t n)
{
  uLong crc = crc32(0L, Z_NULL, 0);
  // zlib takes uInt lengths: feed large payloads in pieces.
  while (n > 0)
  {
    const uInt piece = static_cast<uInt>(std::min<std::size_t>(n, 1u << 30));
    crc = crc32(crc, p, piece);
    p += piece;
    n -= piece;
  }
  return static_cast<std::uint32_t>(crc);
}
} // namespace

std::string tagName(std::uint32_t tag)
{
  std::string s;
  for (int i = 0; i < 4; ++i)
  {
    const char c = static_cast<char>((tag >> (8 * i)) & 0xFF);
    s += (c >= 32 && c < 127) ? c : '?';
  }
  return s;
}

void writePreamble(std::vector<std::uint8_t>& out, std::uint16_t major, std::uint16_t minor)
{
  ByteWriter w(out);
  w.bytes(format::Magic, sizeof(format::Magic));
  w.u16(major);
  w.u16(minor);
  w.u32(crc32Of(out.data() + out.size() - 12, 12));
}

/// The CRC of a section covers its tag and size as well as its payload, so
/// that damage to a tag cannot turn a section into one a reader skips.
std::uint32_t sectionCrc(const std::uint8_t* tagAndSize, const std::uint8_t* payload, std::size_t size)
{
  uLong crc = crc32(0L, Z_NULL, 0);
  crc = crc32(crc, tagAndSize, 12);
  while (size > 0)
  {
    const uInt piece = static_cast<uInt>(std::min<std::size_t>(size, 1u << 30));
    crc = crc32(crc, payload, piece);
    payload += piece;
    size -= piece;
  }
  return static_cast<std::uint32_t>(crc);
}

void appendSection(
  std::vector<std::uint8_t>& out, std::uint32_t tag, const std::uint8_t* payload, std::size_t size)
{
  ByteWriter w(out);
  w.u32(tag);
  w.u64(size);
  w.u32(sectionCrc(out.data() + out.size() - 12, payload, size));
  w.bytes(payload, size);
}

void appendEnd(std::vector<std::uint8_t>& out)
{
  appendSection(out, format::TagEnd, nullptr, 0);
}

void appendEnd(std::vector<std::uint8_t>& out, std::uint64_t indexOffset)
{
  std::vector<std::uint8_t> payload;
  ByteWriter(payload).u64(indexOffset);
  appendSection(out, format::TagEnd, payload.data(), payload.size());
}

std::uint16_t readPreamble(const std::uint8_t* data, std::size_t size, std::uint16_t* minorOut)
{
  if (size < format::PreambleSize ||
    !std::equal(format::Magic, format::Magic + sizeof(format::Magic), data))
  {
    throw Error("This is not a .twc file (its first bytes are not the TWC signature).");
  }
  ByteReader r(data, size, "file");
  r.take(sizeof(format::Magic));
  const std::uint16_t major = r.u16();
  const std::uint16_t minor = r.u16();
  if (r.u32() != crc32Of(data, 12))
  {
    throw Error("The first bytes of this .twc file are damaged (their checksum does not match).");
  }
  if (major < format::OldestMajor || major > format::VersionMajor)
  {
    throw Error("This .twc file has format version " + std::to_string(major) + "." +
      std::to_string(minor) + "; this reader reads versions " + std::to_string(format::OldestMajor) +
      ".x to " + std::to_string(format::VersionMajor) + ".x.");
  }
  if (minorOut)
    *minorOut = minor;
  return major;
}

SectionHeader readSectionHeader(const std::uint8_t* header)
{
  ByteReader r(header, format::SectionHeaderSize, "section header");
  SectionHeader h;
  h.tag = r.u32();
  h.size = r.u64();
  h.crc = r.u32();
  return h;
}

std::size_t containerOverhead(std::size_t numSections)
{
  return format::PreambleSize + (numSections + 1) * format::SectionHeaderSize;
}

std::vector<Section> parseContainer(const std::uint8_t* data, std::size_t size)
{
  const std::uint16_t major = readPreamble(data, size);
  ByteReader r(data, size, "file");
  r.take(format::PreambleSize);
  std::vector<Section> sections;
  for (;;)
  {
    if (r.remaining() < format::SectionHeaderSize)
    {
      throw Error("The file ends in the middle of a section header: it is truncated.");
    }
    Section s;
    const std::uint8_t* tagAndSize = data + r.position();
    s.tag = r.u32();
    const std::uint64_t n = r.u64();
    const std::uint32_t crc = r.u32();
    if (n > r.remaining())
    {
      throw Error("Section " + tagName(s.tag) + " claims " + std::to_string(n) +
        " bytes but only " + std::to_string(r.remaining()) +
        " remain: the file is truncated or corrupt.");
    }
    s.offset = r.position();
    s.size = static_cast<std::size_t>(n);
    s.data = r.take(s.size);
    if (sectionCrc(tagAndSize, s.data, s.size) != crc)
    {
      throw Error("Section " + tagName(s.tag) + " at byte " + std::to_string(s.offset) +
        " is damaged (its checksum does not match).");
    }
    if (s.tag == format::TagEnd && major > 1)
    {
      sections.push_back(s); // its payload locates the index
    }
    if (s.tag == format::TagEnd)
    {
      if (s.size != (major == 1 ? 0 : format::EndPayloadSize) || r.remaining() != 0)
      {
        throw Error("There are " + std::to_string(r.remaining()) +
          " unexpected bytes after the end of the .twc data.");
      }
      return sections;
    }
    sections.push_back(s);
  }
}

void checkSection(const std::uint8_t* header, const std::uint8_t* payload, std::size_t size,
  std::uint64_t offset)
{
  const SectionHeader h = readSectionHeader(header);
  if (h.size != size || sectionCrc(header, payload, size) != h.crc)
  {
    throw Error("Section " + tagName(h.tag) + " at byte " + std::to_string(offset) +
      " is damaged (its checksum does not match).");
  }
}

} // namespace twc
