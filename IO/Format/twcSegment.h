// SPDX-License-Identifier: BSD-3-Clause
// Time segments (format 2.x): the frames are coded in consecutive runs of L
// frames, each transformed, quantized and coded on its own (the lifting's
// symmetric extension at both ends of the run, the approximation starting
// afresh), so that a reader decodes the frames it shows and nothing else,
// and an encoder holds a few segments, whatever the length of the sequence.
// The cells and the static arrays are stored once, before the segments; an
// index at the end of the file says where each segment is.
#ifndef twcSegment_h
#define twcSegment_h

#include "twcQuantizer.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace twc
{

struct Header;

/// The frames of one segment and its transform's levels.
struct SegmentSpan
{
  std::size_t first = 0;  ///< the first frame of the sequence it holds
  std::size_t frames = 0; ///< how many
  int levels = 0;         ///< min(the file's levels, floor(log2 frames))
};

/// Splits T frames into segments of `segmentFrames` (0: one segment of all
/// of them); the last one takes what is left.
std::vector<SegmentSpan> splitSegments(std::size_t numFrames, std::size_t segmentFrames, int levels);

/// A SEGM payload: the span, a quantizer per band and coordinate, the BAND
/// payloads (as in 1.x) and the ARRY payloads of the time-varying arrays
/// (their frames this segment's).
struct SegmentData
{
  SegmentSpan span;
  std::vector<std::array<QuantizerParams, 3>> quantizers;
  struct Piece
  {
    const std::uint8_t* data = nullptr;
    std::size_t size = 0;
  };
  std::vector<Piece> bands;
  std::vector<Piece> arrays;
};

void writeSegment(const SegmentSpan& span, const std::vector<std::array<QuantizerParams, 3>>& quantizers,
  const std::vector<const std::vector<std::uint8_t>*>& bands,
  const std::vector<const std::vector<std::uint8_t>*>& arrays, std::vector<std::uint8_t>& out);
/// Parses and checks a SEGM payload against the header (`expected`: the span
/// the index gives it); the pieces point into `data`.
SegmentData readSegment(const std::uint8_t* data, std::size_t size, const Header& h,
  const SegmentSpan& expected);

/// The INDX section: where each segment's section starts (the offset of its
/// 16-byte header), its payload size and its frames, and where TIME is.
struct SegmentEntry
{
  std::uint64_t offset = 0;
  std::uint64_t size = 0;
  std::uint64_t first = 0;
  std::uint64_t frames = 0;
};
struct FileIndex
{
  std::vector<SegmentEntry> segments;
  std::uint64_t timeOffset = 0; ///< of the TIME section's header
};
void writeIndex(const FileIndex& index, std::vector<std::uint8_t>& out);
/// Checks that the segments follow each other in the file and in time, cover
/// the header's frames in runs of its segment length, and lie before
/// `indexOffset` (where INDX starts).
FileIndex readIndex(const std::uint8_t* data, std::size_t size, const Header& h,
  std::uint64_t indexOffset);

} // namespace twc

#endif
