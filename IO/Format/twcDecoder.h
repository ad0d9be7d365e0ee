// SPDX-License-Identifier: BSD-3-Clause
// Random access to a .twc file: the header, time values, cells and static
// arrays are read when it opens; frames are decoded on request, and only the
// time segments that hold them are read from the disk and decoded. A 1.x
// file is one segment: asking for any of its frames decodes all of them.
#ifndef twcDecoder_h
#define twcDecoder_h

#include "twcCodec.h"
#include "twcSegment.h"

#include <memory>
#include <string>
#include <vector>

namespace twc
{

/// The spatial pieces of a 4.x file to open (twcPieces.h): `count` of them
/// from `first` (fewer where the file has fewer). All of them by default; a
/// rank of a parallel run opens its share. A file of one piece (1.x-3.x) is
/// its piece 0.
struct PieceRange
{
  std::size_t first = 0;
  std::size_t count = static_cast<std::size_t>(-1);
};

class FileDecoder
{
public:
  /// Opens a file on disk. A 2.x file is read a section at a time (the
  /// segments when they are decoded); a 1.x file is read whole; of a 4.x
  /// file only the pieces in `pieces`. `maxMemory` as in DecoderOptions
  /// bounds what opening it may allocate.
  explicit FileDecoder(const std::string& path, std::uint64_t maxMemory = 0, PieceRange pieces = {});
  /// A file already in memory; the bytes must outlive the decoder.
  FileDecoder(const std::uint8_t* data, std::size_t size, std::uint64_t maxMemory = 0,
    PieceRange pieces = {});
  ~FileDecoder();
  FileDecoder(const FileDecoder&) = delete;
  FileDecoder& operator=(const FileDecoder&) = delete;

  int versionMajor() const;
  /// The spatial pieces the file holds (1 for 1.x-3.x), and those opened.
  /// The opened ones are seen as one dataset: merged into the dataset they
  /// were split from when the file has a piece map (its numbering, shared
  /// points once), else one after the other. With none opened (a rank past
  /// the file's pieces) the dataset is empty but has the time steps.
  std::size_t numPieces() const;
  PieceRange openedPieces() const;
  /// Of a file with a piece map: the points' ids in the whole dataset (the
  /// same as their indices when every piece is opened); else empty.
  const std::vector<std::uint64_t>& globalPointIds() const;
  const std::vector<std::uint64_t>& globalCellIds() const;
  /// The points of the whole dataset (all pieces, shared points once when
  /// the file has a piece map), whichever pieces are opened: what a rate
  /// is counted over.
  std::uint64_t datasetPoints() const;
  /// Piece k's own file, its bytes and its points (k among those opened).
  const FileDecoder& piece(std::size_t k) const;
  /// For a 2.x file `quantizers` is empty (each segment has its own).
  const Header& header() const;
  const std::vector<double>& times() const;
  const CellArray& cells() const;
  /// The static data arrays (described and with their values).
  const std::vector<DataArray>& staticArrays() const;
  /// The time-varying arrays, described (values empty).
  std::vector<DataArray> timeVaryingArrays() const;
  /// The same, with what every segment holds of each (bytes, largest
  /// errors): reads the whole file.
  std::vector<DataArray> describeTimeVaryingArrays() const;
  /// The array the points are rebuilt from (reference + array), or empty.
  std::string displacementArray() const;
  bool renumbered() const;
  /// The block table of a composite input (3.x), empty for one dataset.
  const std::vector<Block>& blocks() const;
  std::size_t fileBytes() const;

  std::size_t numSegments() const;
  const SegmentSpan& segment(std::size_t k) const;
  /// The segment that holds frame t.
  std::size_t segmentOf(std::size_t frame) const;

  /// The frames [first, last) of the sequence (original numbering), with
  /// every array; with opt.detailLevels < the levels, those of them that the
  /// reduced frame rate keeps. Only the segments that hold them are read and
  /// decoded, in parallel (twc::parallelFor); the memory they need is checked
  /// against opt.maxMemory before any is allocated.
  DecodeResult decodeFrames(std::size_t first, std::size_t last, const DecoderOptions& opt = {}) const;

  struct Internal;

private:
  /// A piece of a 4.x file: `size` bytes at `offset` of `parent`'s.
  FileDecoder(const Internal& parent, std::uint64_t offset, std::uint64_t size);
  std::unique_ptr<Internal> I;
};

} // namespace twc

#endif
