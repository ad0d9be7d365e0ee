// SPDX-License-Identifier: BSD-3-Clause
#include "twcSegment.h"

#include "twcByteIO.h"
#include "twcFormat.h"
#include "twcHeader.h"
#include "twcLifting.h"

#include <algorithm>

namespace twc
{

std::vector<SegmentSpan> splitSegments(std::size_t numFrames, std::size_t segmentFrames, int levels)
{
  const std::size_t length = segmentFrames == 0 ? numFrames : segmentFrames;
  std::vector<SegmentSpan> spans;
  for (std::size_t first = 0; first < numFrames; first += length)
  {
    SegmentSpan s;
    s.first = first;
    s.frames = std::min(length, numFrames - first);
    // A remainder shorter than half a segment joins the last full one: a
    // short segment codes poorly (its approximation starts afresh for few
    // frames), and one of up to 1.5 L costs a reader little more.
    const std::size_t rest = numFrames - first - s.frames;
    if (rest > 0 && 2 * rest < length)
      s.frames += rest;
    s.levels = std::min(levels, maxLevels(s.frames));
    spans.push_back(s);
    first += s.frames - std::min(s.frames, length);
  }
  return spans;
}

void writeSegment(const SegmentSpan& span, const std::vector<std::array<QuantizerParams, 3>>& quantizers,
  const std::vector<const std::vector<std::uint8_t>*>& bands,
  const std::vector<const std::vector<std::uint8_t>*>& arrays, std::vector<std::uint8_t>& out)
{
  ByteWriter w(out);
  w.u64(span.first);
  w.u64(span.frames);
  w.u8(static_cast<std::uint8_t>(span.levels));
  for (const auto& q : quantizers)
    writeQuantizers(w, q);
  for (const auto* b : bands)
  {
    w.varint(b->size());
    w.bytes(b->data(), b->size());
  }
  w.varint(arrays.size());
  for (const auto* a : arrays)
  {
    w.varint(a->size());
    w.bytes(a->data(), a->size());
  }
}

SegmentData readSegment(const std::uint8_t* data, std::size_t size, const Header& h,
  const SegmentSpan& expected)
{
  ByteReader r(data, size, "time segment");
  SegmentData s;
  s.span.first = r.u64();
  s.span.frames = r.u64();
  s.span.levels = r.u8();
  if (s.span.first != expected.first || s.span.frames != expected.frames ||
    s.span.levels != std::min(h.levels, maxLevels(s.span.frames)))
  {
    throw Error("The time segment at frame " + std::to_string(expected.first) +
      " does not match the file's index: the file is corrupt.");
  }
  s.quantizers.resize(s.span.levels + 1);
  for (auto& q : s.quantizers)
    readQuantizers(r, q);
  const auto piece = [&r](const char* what) {
    const std::uint64_t n = r.varint();
    if (n > r.remaining())
    {
      throw Error(std::string("A time segment's ") + what + " claims " + std::to_string(n) +
        " bytes but only " + std::to_string(r.remaining()) + " remain: the file is corrupt.");
    }
    SegmentData::Piece p;
    p.size = static_cast<std::size_t>(n);
    p.data = r.take(p.size);
    return p;
  };
  for (int b = 0; b <= s.span.levels; ++b)
    s.bands.push_back(piece("subband"));
  const std::uint64_t numArrays = r.varint();
  if (numArrays > r.remaining())
  {
    throw Error("A time segment claims more data arrays than it has bytes: the file is corrupt.");
  }
  for (std::uint64_t i = 0; i < numArrays; ++i)
    s.arrays.push_back(piece("data array"));
  if (r.remaining() != 0)
  {
    throw Error("A time segment has " + std::to_string(r.remaining()) +
      " bytes after its data: the file is corrupt.");
  }
  return s;
}

void writeIndex(const FileIndex& index, std::vector<std::uint8_t>& out)
{
  ByteWriter w(out);
  w.varint(index.segments.size());
  for (const SegmentEntry& e : index.segments)
  {
    w.u64(e.offset);
    w.u64(e.size);
    w.u64(e.first);
    w.u64(e.frames);
  }
  w.u64(index.timeOffset);
}

FileIndex readIndex(const std::uint8_t* data, std::size_t size, const Header& h,
  std::uint64_t indexOffset)
{
  ByteReader r(data, size, "segment index");
  const std::uint64_t n = r.varint();
  // The count the header implies, checked against the index's bytes before
  // the spans are made: a forged header could ask for 2^24 segments of one
  // step, and listing them would take seconds for a file of a few bytes.
  const std::uint64_t length = h.segmentFrames == 0 ? h.numFrames : h.segmentFrames;
  if (n > r.remaining() / format::IndexEntrySize || r.remaining() != n * format::IndexEntrySize + 8 ||
    (length > 0 && h.numFrames / length > n + 1))
  {
    throw Error("The segment index lists " + std::to_string(n) + " segments where " +
      std::to_string(h.numFrames) + " time steps in segments of " + std::to_string(h.segmentFrames) +
      " make about " + std::to_string(length > 0 ? h.numFrames / length : 0) + ": the file is corrupt.");
  }
  const std::vector<SegmentSpan> spans = splitSegments(
    static_cast<std::size_t>(h.numFrames), static_cast<std::size_t>(h.segmentFrames), h.levels);
  const std::uint64_t expected = spans.size();
  if (n != expected || r.remaining() != n * format::IndexEntrySize + 8)
  {
    throw Error("The segment index lists " + std::to_string(n) + " segments where " +
      std::to_string(h.numFrames) + " time steps in segments of " +
      std::to_string(h.segmentFrames) + " make " + std::to_string(expected) +
      ": the file is corrupt.");
  }
  FileIndex index;
  index.segments.resize(static_cast<std::size_t>(n));
  std::uint64_t nextFrame = 0, nextByte = format::PreambleSize;
  for (std::size_t k = 0; k < index.segments.size(); ++k)
  {
    SegmentEntry& e = index.segments[k];
    e.offset = r.u64();
    e.size = r.u64();
    e.first = r.u64();
    e.frames = r.u64();
    if (e.first != nextFrame || e.first != spans[k].first || e.frames != spans[k].frames ||
      e.offset < nextByte || e.size > indexOffset ||
      e.offset + format::SectionHeaderSize > indexOffset - e.size)
    {
      throw Error("The segment index is inconsistent at frame " + std::to_string(nextFrame) +
        ": the file is corrupt.");
    }
    nextFrame += e.frames;
    nextByte = e.offset + format::SectionHeaderSize + e.size;
  }
  index.timeOffset = r.u64();
  if (index.timeOffset < nextByte || index.timeOffset + format::SectionHeaderSize +
      8 * h.numFrames > indexOffset)
  {
    throw Error("The segment index puts the time values outside the file: it is corrupt.");
  }
  return index;
}

} // namespace twc
