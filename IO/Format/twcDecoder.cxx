// SPDX-License-Identifier: BSD-3-Clause
#include "twcDecoder.h"

#include "twcArrayCoder.h"
#include "twcBandCoder.h"
#include "twcBlocks.h"
#include "twcGroupCoder.h"
#include "twcByteIO.h"
#include "twcCodingOrder.h"
#include "twcConnectivityCoder.h"
#include "twcContainer.h"
#include "twcDisplacement.h"
#include "twcFieldCoder.h"
#include "twcFormat.h"
#include "twcMemory.h"
#include "twcParallel.h"
#include "twcPieces.h"
#include "twcQuantizer.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <mutex>
#include <optional>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace twc
{

namespace
{

using Piece = SegmentData::Piece;

/// The bands of one segment (1.x: of the file) decoded, dequantized and
/// inverse transformed into `out` (span.frames reduced to the kept bands).
template <class Real>
void decodeBands(const Header& file, const SegmentSpan& span,
  const std::vector<std::array<QuantizerParams, 3>>& quantizers, const std::vector<Piece>& bands,
  const CodingOrder* mesh, int keptBands, std::vector<Real>& out)
{
  const SubbandLayout layout(span.frames, span.levels);
  const std::size_t fs = 3 * file.numPoints;
  std::vector<std::int32_t> q(layout.framesUpToBand(keptBands - 1) * fs);
  out.assign(q.size(), Real(0));
  const std::vector<std::size_t> order = largestFirst(
    std::vector<std::size_t>(layout.count.begin(), layout.count.begin() + keptBands));
  parallelFor(keptBands, 1, [&](std::size_t k0, std::size_t k1) {
    for (std::size_t k = k0; k < k1; ++k)
    {
      const std::size_t b = order[k];
      const Piece& s = bands[b];
      const std::size_t first = layout.begin[b] * fs;
      const BandView view{ layout.count[b], file.numPoints };
      if (s.data[1] == static_cast<std::uint8_t>(format::BandCoding::Grouped))
        decodeGroupedBand(s.data + 2, s.size - 2, view, *mesh, q.data() + first);
      else
      {
        const bool meshCoded = (s.data[1] & format::BandCodingMeshBit) != 0;
        const bool counted = (s.data[1] & format::BandCodingCountedBit) != 0;
        decodeBand(s.data + 2, s.size - 2, view, b == 0, q.data() + first, meshCoded ? mesh : nullptr, counted);
      }
      dequantize(q.data() + first, layout.count[b] * fs, quantizers[b].data(), out.data() + first);
    }
  });
  q = std::vector<std::int32_t>(); // the transform's scratch copy takes its place
  inverseTransform(out.data(), span.frames, fs, file.scheme, span.levels, keptBands);
  // The encoder never writes steps that take a coordinate past its precision
  // (checkTransformRange): a file whose reconstruction is not finite is
  // damaged or forged, and its frames would poison every consumer.
  const auto bad = std::find_if(out.begin(), out.end(), [](Real v) { return !std::isfinite(v); });
  if (bad != out.end())
  {
    const std::size_t i = static_cast<std::size_t>(bad - out.begin());
    throw Error("The file decodes to a coordinate that is not a finite number (point " +
      std::to_string((i % fs) / 3) + ", frame " + std::to_string(span.first + i / fs) +
      "): its quantization steps are corrupt.");
  }
}

/// Checks that band b's payload names its index and a coding the file's
/// version `major` has, and that its bytes can hold the values it declares,
/// before anything is allocated.
void checkBands(
  const Header& file, int major, const SegmentSpan& span, const std::vector<Piece>& bands, int keptBands)
{
  const SubbandLayout layout(span.frames, span.levels);
  const auto newest = major >= format::GroupedMajor ? format::BandCoding::Grouped : format::BandCoding::MeshCounted;
  for (int b = 0; b < keptBands; ++b)
  {
    const Piece& s = bands[b];
    if (s.size < format::BandPreambleSize || s.data[0] != b || s.data[1] > static_cast<std::uint8_t>(newest))
    {
      throw Error("Subband section " + std::to_string(b) +
        " is out of order or uses an unknown coding: the file is corrupt.");
    }
    const BandView view{ layout.count[b], file.numPoints };
    if (s.data[1] == static_cast<std::uint8_t>(format::BandCoding::Grouped))
      checkGroupedBandStream(s.data + 2, s.size - 2, view);
    else
      checkBandStream(s.data + 2, s.size - 2, view);
  }
}

/// Whether band payload `b` codes its points in the mesh coding order.
bool meshCodedBand(const Piece& b)
{
  return (b.data[1] & format::BandCodingMeshBit) != 0 ||
    b.data[1] == static_cast<std::uint8_t>(format::BandCoding::Grouped);
}

/// The coding order of the mesh coding: the valence coder's traversal when
/// it codes the cells, else breadth first over the mesh edges.
CodingOrder meshOrder(const CellArray& cells, std::size_t numPoints,
  const std::vector<std::int64_t>& traversal)
{
  return traversal.empty() ? makeCodingOrder(cells, numPoints)
                           : makeCodingOrder(cells, numPoints, traversal);
}

} // namespace

struct FileDecoder::Internal
{
  // Where the bytes come from: memory (Memory, Size), or a file read with
  // pread (Fd) section by section.
  const std::uint8_t* Memory = nullptr;
  std::vector<std::uint8_t> Owned; ///< a 1.x file read whole
  int Fd = -1;
  std::string Path;
  std::uint64_t Base = 0; ///< of a piece of a 4.x file: where its bytes start in Fd
  std::uint64_t Size = 0;
  std::uint64_t Limit = 0;
  bool CheckEverySection = false; ///< opened from memory: every CRC first, as a whole decode did

  int Major = 1;
  Header Head;
  std::vector<double> Times;
  CellArray Cells;
  std::vector<std::int64_t> Traversal;
  bool Renumbered = false;
  std::vector<DataArray> Static;
  std::vector<DataArray> VaryingDescriptions;
  /// 3.x: the points are what the bands give + this array (its index
  /// among the file's arrays; twcDisplacement.h).
  std::optional<std::size_t> Displacement;
  std::vector<Block> Blocks; ///< 3.x: the block table of a composite input
  /// The arrays in the file's order: (time-varying, index in Static or the
  /// time-varying ones). A 2.x file holds the static ones first.
  std::vector<std::pair<bool, std::size_t>> ArrayOrder;
  std::vector<SegmentSpan> Spans;
  FileIndex Index;
  // 1.x: the bands and the time-varying arrays as pieces of Memory.
  std::vector<Piece> Bands1, Arrays1;

  // 4.x: the pieces opened (Parts), the one that describes the file when
  // none is (Meta: the first opened, else piece 0), and their merge.
  std::size_t FilePieces = 1;
  PieceRange Opened{ 0, 1 };
  std::uint64_t DatasetPoints = 0; ///< 4.x: the whole dataset's (else Head's)
  std::vector<std::unique_ptr<FileDecoder>> Parts;
  std::unique_ptr<FileDecoder> MetaOnly;
  std::unique_ptr<PieceMerger> Merger;
  const FileDecoder& meta() const { return Parts.empty() ? *MetaOnly : *Parts.front(); }

  mutable std::once_flag MeshOnce, PointFieldsOnce, CellFieldsOnce;
  mutable CodingOrder Mesh;
  mutable FieldOrderSet PointFields, CellFields;

  ~Internal()
  {
    if (Fd >= 0)
      ::close(Fd);
  }

  /// n bytes at `offset`: a pointer into memory, or read into `buffer`.
  const std::uint8_t* read(std::uint64_t offset, std::uint64_t n, std::vector<std::uint8_t>& buffer) const
  {
    if (offset > Size || n > Size - offset)
    {
      throw Error("The file ends before the " + std::to_string(n) + " bytes at byte " +
        std::to_string(offset) + " that its index points to: it is truncated or corrupt.");
    }
    if (Memory)
      return Memory + offset;
    checkAllocation(static_cast<double>(n), "Reading a section of '" + Path + "'", Limit);
    buffer.resize(static_cast<std::size_t>(n));
    std::size_t done = 0;
    while (done < n)
    {
      const ssize_t got =
        ::pread(Fd, buffer.data() + done, n - done, static_cast<off_t>(Base + offset + done));
      if (got < 0 && errno == EINTR)
        continue;
      if (got <= 0)
      {
        throw Error("Cannot read '" + Path + "' at byte " + std::to_string(Base + offset + done) + ": " +
          (got < 0 ? std::strerror(errno) : "the file became shorter while it was read") + ".");
      }
      done += static_cast<std::size_t>(got);
    }
    return buffer.data();
  }

  /// The section whose header starts at `offset`, its CRC checked; its tag
  /// must be `tag`. Returns the payload (pointer into memory or `buffer`).
  Piece section(std::uint64_t offset, std::uint32_t tag, std::vector<std::uint8_t>& buffer) const
  {
    std::vector<std::uint8_t> head;
    const std::uint8_t* h = read(offset, format::SectionHeaderSize, head);
    std::uint8_t header[format::SectionHeaderSize];
    std::copy_n(h, format::SectionHeaderSize, header);
    const SectionHeader sh = readSectionHeader(header);
    if (sh.tag != tag)
    {
      throw Error("The file's index points to a " + tagName(sh.tag) + " section at byte " +
        std::to_string(offset) + " where a " + tagName(tag) + " section should be: it is corrupt.");
    }
    Piece p;
    p.size = static_cast<std::size_t>(sh.size);
    p.data = read(offset + format::SectionHeaderSize, sh.size, buffer);
    checkSection(header, p.data, p.size, offset);
    return p;
  }

  void open(PieceRange pieces, bool isPiece = false);
  /// The HEAD of the file of `size` bytes at `offset` (a piece not opened),
  /// read alone: its preamble and first section, the CRC checked.
  Header headerAt(std::uint64_t offset, std::uint64_t size) const
  {
    std::vector<std::uint8_t> pre, buffer;
    if (size < format::PreambleSize + format::SectionHeaderSize)
      throw Error("A piece of the file is too short to hold a header: the file is corrupt.");
    const int major = readPreamble(read(offset, format::PreambleSize, pre), format::PreambleSize);
    if (major == format::PiecesMajor)
      throw Error("A piece of the file is itself a file of pieces: the file is corrupt.");
    const Piece head = section(offset + format::PreambleSize, format::TagHeader, buffer);
    if (format::PreambleSize + format::SectionHeaderSize + head.size > size)
      throw Error("A piece's header runs past the piece: the file is corrupt.");
    return readHeader(head.data, head.size, major);
  }
  void openSegmented();
  void openWhole();
  void openPieces(PieceRange pieces);
  DecodeResult decodePieces(std::size_t first, std::size_t last, const DecoderOptions& opt) const;
  std::size_t segmentOf(std::size_t frame) const
  {
    if (frame >= Head.numFrames)
    {
      throw Error("The file has " + std::to_string(Head.numFrames) + " time steps; there is no step " +
        std::to_string(frame) + ".");
    }
    return Head.segmentFrames ? std::min<std::size_t>(frame / Head.segmentFrames, Spans.size() - 1) : 0;
  }
  void decodeGlobals(const Piece& conn);
  const CodingOrder& mesh() const
  {
    std::call_once(MeshOnce, [this] { Mesh = meshOrder(Cells, Head.numPoints, Traversal); });
    return Mesh;
  }
  /// The coding orders of the lossy arrays (3.x).
  TupleOrders orders() const
  {
    return [this](DataArray::Association a) -> FieldOrders {
      if (a == DataArray::Association::Point)
      {
        std::call_once(PointFieldsOnce,
          [this] { PointFields = makeFieldOrders(Cells, Head.numPoints, false, Traversal); });
        return PointFields.pointers();
      }
      std::call_once(CellFieldsOnce, [this] { CellFields = makeFieldOrders(Cells, Head.numPoints, true); });
      return CellFields.pointers();
    };
  }
  template <class Real>
  void decodeSegment(std::size_t k, int detailLevels, Sequence& seq, std::vector<std::size_t>& frames) const;
};

void FileDecoder::Internal::decodeGlobals(const Piece& conn)
{
  Cells = decodeConnectivity(conn.data, conn.size, Head.numPoints, &Traversal, &Renumbered, Limit);
}

/// 1.x: the whole file in memory, parsed as before segments existed.
void FileDecoder::Internal::openWhole()
{
  const std::vector<Section> sections = parseContainer(Memory, static_cast<std::size_t>(Size));
  const Section *head = nullptr, *times = nullptr, *conn = nullptr;
  std::vector<const Section*> arrays;
  if (sections.empty() || sections[0].tag != format::TagHeader)
  {
    throw Error("The file does not start with a header section: it is corrupt.");
  }
  for (const Section& s : sections)
  {
    const Section** slot = nullptr;
    if (s.tag == format::TagHeader)
      slot = &head;
    else if (s.tag == format::TagTimes)
      slot = &times;
    else if (s.tag == format::TagConnectivity)
      slot = &conn;
    else if (s.tag == format::TagBand)
    {
      Bands1.push_back(Piece{ s.data, s.size });
      continue;
    }
    else if (s.tag == format::TagArray)
    {
      arrays.push_back(&s);
      continue;
    }
    else
      continue; // a section of a later minor version: skipped
    if (*slot)
    {
      throw Error("The file has two " + tagName(s.tag) + " sections: it is corrupt.");
    }
    *slot = &s;
  }
  if (!times || !conn)
  {
    throw Error(std::string("The file has no ") + (times ? "connectivity" : "time") +
      " section: it is corrupt.");
  }
  Head = readHeader(head->data, head->size, 1);
  if (Bands1.size() != static_cast<std::size_t>(Head.numBands()))
  {
    throw Error("The file should hold " + std::to_string(Head.numBands()) + " subbands but holds " +
      std::to_string(Bands1.size()) + ": it is corrupt.");
  }
  Times = readTimes(times->data, times->size, Head.numFrames);
  Spans = { SegmentSpan{ 0, static_cast<std::size_t>(Head.numFrames), Head.levels } };
  Head.segmentFrames = 0;
  // What the smallest decode (the approximation alone) needs is checked
  // before the cells are decoded: a header that claims absurd sizes is
  // refused before anything is allocated for it. decodeFrames checks again
  // for the frames it decodes.
  const SubbandLayout layout(Head.numFrames, Head.levels);
  const std::size_t realSize = Head.scalar == ScalarKind::Float32 ? 4 : 8;
  checkAllocation(3.0 * static_cast<double>(Head.numPoints) * static_cast<double>(layout.count[0]) *
      (2 * realSize + 4),
    "Decoding this file", Limit,
    std::to_string(Head.numPoints) + " points and " + std::to_string(Head.numFrames) +
      (Head.numFrames == 1 ? " time step" : " time steps"));
  decodeGlobals(Piece{ conn->data, conn->size });
  for (const Section* s : arrays)
  {
    // Described now (cheap); decoded with the frames, as before.
    DataArray a = describeArray(s->data, s->size);
    ArrayOrder.emplace_back(a.timeVarying, a.timeVarying ? Arrays1.size() : Static.size());
    if (a.timeVarying)
    {
      Arrays1.push_back(Piece{ s->data, s->size });
      VaryingDescriptions.push_back(a);
    }
    else
    {
      Static.push_back(decodeArray(s->data, s->size, Head.numPoints, Cells.numCells(),
        Head.numFrames, Limit));
    }
  }
}

/// 2.x: the preamble, the sections before the first segment, the end marker,
/// the index and the time values; no segment is read.
void FileDecoder::Internal::openSegmented()
{
  std::vector<std::uint8_t> buffer, endBuffer;
  const std::uint64_t endSize = format::SectionHeaderSize + format::EndPayloadSize;
  if (Size < format::PreambleSize + endSize)
  {
    throw Error("The file is too short to hold its end marker: it is truncated.");
  }
  {
    std::vector<std::uint8_t> hb;
    if (readSectionHeader(read(Size - endSize, format::SectionHeaderSize, hb)).tag != format::TagEnd)
    {
      throw Error("The file does not end with its end marker: it is truncated (or corrupt).");
    }
  }
  const Piece end = section(Size - endSize, format::TagEnd, endBuffer);
  ByteReader er(end.data, end.size, "end marker");
  const std::uint64_t indexOffset = er.u64();
  if (end.size != format::EndPayloadSize || indexOffset < format::PreambleSize ||
    indexOffset > Size - endSize)
  {
    throw Error("The end marker points outside the file: it is truncated or corrupt.");
  }

  // HEAD, CONN and the static ARRY sections come first, then the segments.
  std::uint64_t offset = format::PreambleSize;
  bool haveHead = false, haveConn = false;
  std::vector<std::uint8_t> head;
  for (;;)
  {
    std::vector<std::uint8_t> hb;
    if (offset + format::SectionHeaderSize > indexOffset)
    {
      throw Error("The file has no time segment before its index: it is corrupt.");
    }
    const std::uint8_t* h = read(offset, format::SectionHeaderSize, hb);
    const SectionHeader sh = readSectionHeader(h);
    if (sh.tag == format::TagSegment)
      break;
    if (sh.size > indexOffset - offset - format::SectionHeaderSize)
    {
      throw Error("Section " + tagName(sh.tag) + " at byte " + std::to_string(offset) +
        " runs past the file's index: the file is truncated or corrupt.");
    }
    if (sh.tag == format::TagDisplacement && Major >= 3)
    {
      if (!haveConn || Displacement)
        throw Error("The displacement section is out of place or repeated: the file is corrupt.");
      const Piece p = section(offset, sh.tag, buffer);
      Displacement = readDisplacement(p.data, p.size);
    }
    else if (sh.tag == format::TagHeader || sh.tag == format::TagConnectivity || sh.tag == format::TagArray ||
      (sh.tag == format::TagBlocks && Major >= 3))
    {
      const Piece p = section(offset, sh.tag, buffer);
      if (sh.tag == format::TagHeader)
      {
        if (haveHead || offset != format::PreambleSize)
          throw Error("The file does not start with one header section: it is corrupt.");
        Head = readHeader(p.data, p.size, Major);
        haveHead = true;
      }
      else if (!haveHead)
      {
        throw Error("The file does not start with a header section: it is corrupt.");
      }
      else if (sh.tag == format::TagConnectivity)
      {
        if (haveConn)
          throw Error("The file has two CONN sections: it is corrupt.");
        decodeGlobals(p);
        haveConn = true;
      }
      else if (sh.tag == format::TagBlocks)
      {
        if (!haveConn || !Blocks.empty())
          throw Error("The file's block table is not where it belongs (once, after the cells): "
                      "it is corrupt.");
        Blocks = readBlocks(p.data, p.size, Head.numPoints, Cells);
      }
      else
      {
        if (!haveConn)
          throw Error("A data array comes before the cells: the file is corrupt.");
        DataArray a = decodeArray(p.data, p.size, Head.numPoints, Cells.numCells(), 1, Limit);
        if (a.timeVarying)
          throw Error("A time-varying array lies outside the time segments: the file is corrupt.");
        ArrayOrder.emplace_back(false, Static.size());
        Static.push_back(std::move(a));
      }
    }
    // Any other section is of a later minor version: skipped.
    offset += format::SectionHeaderSize + sh.size;
  }
  if (!haveHead || !haveConn)
  {
    throw Error(std::string("The file has no ") + (haveHead ? "connectivity" : "header") +
      " section before its segments: it is corrupt.");
  }
  const Piece index = section(indexOffset, format::TagIndex, buffer);
  Index = readIndex(index.data, index.size, Head, indexOffset);
  if (Index.segments.front().offset != offset)
  {
    throw Error("The file's index does not start at its first segment: it is corrupt.");
  }
  const Piece times = section(Index.timeOffset, format::TagTimes, buffer);
  Times = readTimes(times.data, times.size, Head.numFrames);
  for (const SegmentEntry& e : Index.segments)
  {
    Spans.push_back(SegmentSpan{ static_cast<std::size_t>(e.first), static_cast<std::size_t>(e.frames),
      std::min(Head.levels, maxLevels(static_cast<std::size_t>(e.frames))) });
  }
  // The time-varying arrays are described by the first segment's.
  std::vector<std::uint8_t> first;
  const SegmentEntry& e = Index.segments.front();
  const Piece seg = section(e.offset, format::TagSegment, first);
  const SegmentData d = readSegment(seg.data, seg.size, Head, Spans.front());
  for (const Piece& a : d.arrays)
  {
    ArrayOrder.emplace_back(true, VaryingDescriptions.size());
    VaryingDescriptions.push_back(describeArray(a.data, a.size));
  }
}

template <class Real>
void FileDecoder::Internal::decodeSegment(
  std::size_t k, int detailLevels, Sequence& seq, std::vector<std::size_t>& frames) const
{
  const SegmentSpan& span = Spans[k];
  std::vector<std::uint8_t> buffer;
  SegmentData d;
  if (Major == 1)
  {
    d.span = span;
    d.quantizers = Head.quantizers;
    d.bands = Bands1;
    d.arrays = Arrays1;
  }
  else
  {
    const SegmentEntry& e = Index.segments[k];
    const Piece p = section(e.offset, format::TagSegment, buffer);
    if (p.size != e.size)
    {
      throw Error("Time segment " + std::to_string(k) + " is " + std::to_string(p.size) +
        " bytes where the index says " + std::to_string(e.size) + ": the file is corrupt.");
    }
    d = readSegment(p.data, p.size, Head, span);
    if (d.arrays.size() != VaryingDescriptions.size())
    {
      throw Error("Time segment " + std::to_string(k) + " holds " + std::to_string(d.arrays.size()) +
        " data arrays where the first holds " + std::to_string(VaryingDescriptions.size()) +
        ": the file is corrupt.");
    }
  }
  // Levels dropped: the same number in every segment, as far as each has them.
  const int dropped = detailLevels < 0 ? 0 : Head.levels - detailLevels;
  const int kept = std::max(0, span.levels - dropped);
  const int skipped = span.levels - kept;
  checkBands(Head, Major, span, d.bands, kept + 1);
  const bool meshCoded = std::any_of(d.bands.begin(), d.bands.begin() + kept + 1, meshCodedBand);
  decodeBands<Real>(Head, span, d.quantizers, d.bands, meshCoded ? &mesh() : nullptr, kept + 1,
    pointsOf<Real>(seq));
  seq.numFrames = pointsOf<Real>(seq).size() / (3 * Head.numPoints);
  for (std::size_t m = 0; m < seq.numFrames; ++m)
  {
    frames.push_back(span.first + (m << skipped));
    seq.times.push_back(Times[span.first + (m << skipped)]);
  }
  for (std::size_t i = 0; i < d.arrays.size(); ++i)
  {
    DataArray a = decodeArray(d.arrays[i].data, d.arrays[i].size, Head.numPoints, Cells.numCells(),
      span.frames, Limit, Major >= 3 ? orders() : TupleOrders());
    const DataArray& ref = VaryingDescriptions[i];
    if (!a.timeVarying || a.name != ref.name || a.association != ref.association ||
      a.vtkType != ref.vtkType || a.components != ref.components)
    {
      throw Error("Time segment " + std::to_string(k) + " holds data array '" + a.name +
        "', which differs from the first segment's: the file is corrupt.");
    }
    if (skipped > 0)
    {
      // The frames of the reduced frame rate only.
      const std::size_t fb = a.values.size() / span.frames;
      std::vector<std::uint8_t> keptValues(fb * seq.numFrames);
      for (std::size_t m = 0; m < seq.numFrames; ++m)
        std::copy_n(a.values.begin() + (m << skipped) * fb, fb, keptValues.begin() + m * fb);
      a.values = std::move(keptValues);
    }
    seq.arrays.push_back(std::move(a));
  }
}

/// Reads the preamble and opens what the version says: a 1.x file whole, a
/// 2.x or 3.x one by its sections, a 4.x one by its pieces.
void FileDecoder::Internal::open(PieceRange pieces, bool isPiece)
{
  std::vector<std::uint8_t> pre;
  const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(Size, format::PreambleSize));
  Major = readPreamble(read(0, n, pre), n);
  if (Major == format::PiecesMajor && isPiece)
  {
    // Refused before it is opened: pieces within pieces would recurse as deep
    // as a forged file nests them.
    throw Error("A piece of the file is itself a file of pieces: the file is corrupt.");
  }
  if (Major == format::PiecesMajor)
  {
    if (CheckEverySection)
      parseContainer(Memory, static_cast<std::size_t>(Size));
    openPieces(pieces);
    return;
  }
  if (pieces.first > 0 && pieces.count > 0)
  {
    throw Error("The file holds one piece; piece " + std::to_string(pieces.first) + " cannot be opened.");
  }
  Opened = PieceRange{ 0, pieces.count > 0 ? std::size_t(1) : std::size_t(0) };
  if (Major == 1)
  {
    if (!Memory)
    {
      // One segment: the file is read whole, as it always was.
      read(0, Size, Owned);
      ::close(Fd);
      Fd = -1;
      Memory = Owned.data();
    }
    openWhole();
    return;
  }
  if (CheckEverySection)
    parseContainer(Memory, static_cast<std::size_t>(Size)); // every section checked once
  openSegmented();
}

/// 4.x: the piece table and map; each piece opened is a file of its own,
/// and the file is what their merge gives.
void FileDecoder::Internal::openPieces(PieceRange range)
{
  const PieceTable table = readPieceTable(
    Size, [this](std::uint64_t o, std::uint64_t n, std::vector<std::uint8_t>& b) { return read(o, n, b); },
    Limit);
  FilePieces = table.pieces.size();
  if (range.first > FilePieces)
  {
    throw Error("The file holds " + std::to_string(FilePieces) + " pieces; piece " +
      std::to_string(range.first) + " cannot be opened.");
  }
  Opened.first = range.first;
  Opened.count = std::min(range.count, FilePieces - range.first);
  std::vector<std::size_t> indices, points;
  std::vector<const CellArray*> cells;
  std::vector<const std::vector<Block>*> blocks;
  const auto openOne = [&](std::size_t k) {
    const PieceEntry& e = table.pieces[k];
    auto part = std::unique_ptr<FileDecoder>(new FileDecoder(*this, e.offset, e.size));
    const FileDecoder& f = *part;
    if (f.numPieces() != 1 || f.versionMajor() == format::PiecesMajor)
      throw Error("Piece " + std::to_string(k) + " of the file is itself a file of pieces: the file is corrupt.");
    if (f.renumbered())
      throw Error("Piece " + std::to_string(k) + " of the file holds renumbered points, which this reader cannot "
                  "merge with other pieces.");
    if (!table.map.empty() &&
      (f.header().numPoints != table.map.points[k].size() || f.cells().numCells() != table.map.cells[k].size()))
    {
      throw Error("Piece " + std::to_string(k) + " does not hold the points and cells the piece map gives it: "
        "the file is corrupt.");
    }
    return part;
  };
  for (std::size_t k = Opened.first; k < Opened.first + Opened.count; ++k)
  {
    Parts.push_back(openOne(k));
    indices.push_back(k);
    points.push_back(Parts.back()->header().numPoints);
    cells.push_back(&Parts.back()->cells());
    blocks.push_back(&Parts.back()->blocks());
  }
  if (Parts.empty())
    MetaOnly = openOne(0);
  // The pieces must be pieces of one time-varying dataset.
  const FileDecoder& m = meta();
  const Header& h = m.header();
  for (const auto& part : Parts)
  {
    const Header& o = part->header();
    bool same = o.kind == h.kind && o.scalar == h.scalar && o.scheme == h.scheme && o.levels == h.levels &&
      o.numFrames == h.numFrames && o.segmentFrames == h.segmentFrames && part->times() == m.times() &&
      part->numSegments() == m.numSegments();
    for (std::size_t s = 0; same && s < m.numSegments(); ++s)
      same = part->segment(s).first == m.segment(s).first && part->segment(s).frames == m.segment(s).frames &&
        part->segment(s).levels == m.segment(s).levels;
    if (!same)
    {
      throw Error("The file's pieces differ in their kind, precision, wavelet, time steps or time segments: "
                  "the file is corrupt.");
    }
  }
  Merger = std::make_unique<PieceMerger>(table.map, indices, points, cells, blocks);
  Blocks = Merger->blocks();
  if (Parts.empty())
  {
    // No piece opened (a rank of more ranks than pieces): the leaves of the
    // first piece, each empty, so that every rank has the same tree.
    Blocks = m.blocks();
    for (Block& b : Blocks)
      b.firstPoint = b.numPoints = b.firstCell = b.numCells = 0;
  }
  // Without a map the pieces' points simply add up; those not opened are
  // counted from their headers.
  DatasetPoints = table.map.numPoints;
  if (table.map.empty())
    for (std::size_t k = 0; k < FilePieces; ++k)
      DatasetPoints += k >= Opened.first && k < Opened.first + Opened.count
        ? Parts[k - Opened.first]->header().numPoints
        : headerAt(table.pieces[k].offset, table.pieces[k].size).numPoints;
  Head = h;
  Head.quantizers.clear();
  Head.numPoints = Merger->numPoints();
  Times = m.times();
  Cells = Merger->cells();
  std::vector<std::vector<DataArray>> statics;
  for (const auto& part : Parts)
    statics.push_back(part->staticArrays());
  if (statics.empty())
  {
    // No piece opened: the arrays, without tuples.
    for (DataArray a : m.staticArrays())
    {
      a.values.clear();
      Static.push_back(std::move(a));
    }
  }
  else
    Static = Merger->mergeArrays(statics);
  VaryingDescriptions = m.timeVaryingArrays();
  Spans.clear();
  for (std::size_t s = 0; s < m.numSegments(); ++s)
    Spans.push_back(m.segment(s));
}

/// 4.x: each piece opened decodes the frames, and they are merged.
DecodeResult FileDecoder::Internal::decodePieces(
  std::size_t first, std::size_t last, const DecoderOptions& opt) const
{
  DecodeResult result;
  if (!Parts.empty())
  {
    // Each piece checks what its own decode takes; the pieces' frames and
    // their merge are held together, checked here before any is decoded.
    double frames = 0, piecePoints = 0;
    for (std::size_t k = segmentOf(first); k <= segmentOf(last - 1); ++k)
      frames += static_cast<double>(Spans[k].frames);
    for (const auto& part : Parts)
      piecePoints += static_cast<double>(part->header().numPoints);
    const double realSize = Head.scalar == ScalarKind::Float32 ? 4 : 8;
    checkAllocation(3 * frames * realSize * (piecePoints + static_cast<double>(Head.numPoints)),
      "Decoding this file's pieces", opt.maxMemory ? opt.maxMemory : Limit,
      std::to_string(Parts.size()) + " pieces of " + std::to_string(Head.numPoints) + " points and " +
        std::to_string(static_cast<std::size_t>(frames)) + " time steps");
  }
  std::vector<Sequence> parts;
  for (const auto& part : Parts)
  {
    DecodeResult d = part->decodeFrames(first, last, opt);
    if (parts.empty())
      result.originalFrames = d.originalFrames;
    parts.push_back(std::move(d.sequence));
  }
  if (!parts.empty())
  {
    result.sequence = Merger->merge(parts);
    return result;
  }
  // No piece: the time steps the decode would give, and the arrays without
  // tuples, so that a rank past the pieces has what the others have.
  const int dropped = opt.detailLevels < 0 ? 0 : Head.levels - opt.detailLevels;
  for (const SegmentSpan& span : Spans)
  {
    const int skipped = span.levels - std::max(0, span.levels - dropped);
    const std::size_t n = (span.frames + (std::size_t(1) << skipped) - 1) >> skipped;
    for (std::size_t m = 0; m < n; ++m)
    {
      const std::size_t f = span.first + (m << skipped);
      if (f >= first && f < last)
        result.originalFrames.push_back(f);
    }
  }
  Sequence& seq = result.sequence;
  seq.kind = Head.kind;
  seq.scalar = Head.scalar;
  seq.numFrames = result.originalFrames.size();
  for (std::size_t f : result.originalFrames)
    seq.times.push_back(Times[f]);
  seq.arrays = Static;
  for (const DataArray& a : VaryingDescriptions)
    seq.arrays.push_back(a);
  seq.blocks = Blocks;
  return result;
}

FileDecoder::FileDecoder(const std::string& path, std::uint64_t maxMemory, PieceRange pieces)
  : I(new Internal)
{
  I->Path = path;
  I->Limit = maxMemory ? maxMemory : defaultMemoryLimit();
  if (I->Limit == 0)
    I->Limit = NoMemoryLimit;
  const std::uint64_t size = regularFileSize(path);
  I->Fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (I->Fd < 0)
  {
    throw Error("Cannot open '" + path + "': " + std::strerror(errno) + ".");
  }
  I->Size = size;
  I->open(pieces);
}

FileDecoder::FileDecoder(const std::uint8_t* data, std::size_t size, std::uint64_t maxMemory, PieceRange pieces)
  : I(new Internal)
{
  I->Path = "the .twc data";
  I->Memory = data;
  I->Size = size;
  I->Limit = maxMemory ? maxMemory : defaultMemoryLimit();
  if (I->Limit == 0)
    I->Limit = NoMemoryLimit;
  I->CheckEverySection = true;
  I->open(pieces);
}

FileDecoder::FileDecoder(const Internal& parent, std::uint64_t offset, std::uint64_t size)
  : I(new Internal)
{
  I->Path = parent.Path;
  I->Limit = parent.Limit;
  I->Size = size;
  if (parent.Memory)
  {
    // The whole file's sections were checked when it opened.
    I->Memory = parent.Memory + offset;
  }
  else
  {
    I->Base = parent.Base + offset;
    I->Fd = ::fcntl(parent.Fd, F_DUPFD_CLOEXEC, 0);
    if (I->Fd < 0)
      throw Error("Cannot open '" + parent.Path + "' again: " + std::strerror(errno) + ".");
  }
  I->open(PieceRange{}, true);
}

FileDecoder::~FileDecoder() = default;

int FileDecoder::versionMajor() const { return I->Major; }
std::size_t FileDecoder::numPieces() const { return I->FilePieces; }
std::uint64_t FileDecoder::datasetPoints() const
{
  return I->Major == format::PiecesMajor ? I->DatasetPoints : I->Head.numPoints;
}
PieceRange FileDecoder::openedPieces() const { return I->Opened; }
const std::vector<std::uint64_t>& FileDecoder::globalPointIds() const
{
  static const std::vector<std::uint64_t> none;
  return I->Merger ? I->Merger->globalPointIds() : none;
}
const std::vector<std::uint64_t>& FileDecoder::globalCellIds() const
{
  static const std::vector<std::uint64_t> none;
  return I->Merger ? I->Merger->globalCellIds() : none;
}
const FileDecoder& FileDecoder::piece(std::size_t k) const
{
  if (I->Parts.empty())
  {
    if (k == 0 && I->Opened.count == 1)
      return *this;
    throw Error("Piece " + std::to_string(k) + " is not open.");
  }
  return *I->Parts.at(k);
}
const Header& FileDecoder::header() const { return I->Head; }
const std::vector<double>& FileDecoder::times() const { return I->Times; }
const CellArray& FileDecoder::cells() const { return I->Cells; }
const std::vector<DataArray>& FileDecoder::staticArrays() const { return I->Static; }
std::vector<DataArray> FileDecoder::timeVaryingArrays() const { return I->VaryingDescriptions; }

std::string FileDecoder::displacementArray() const
{
  if (I->Major == format::PiecesMajor)
    return I->meta().displacementArray();
  if (!I->Displacement || *I->Displacement >= I->ArrayOrder.size())
    return {};
  const auto& [varying, index] = I->ArrayOrder[*I->Displacement];
  return varying ? I->VaryingDescriptions[index].name : I->Static[index].name;
}

std::vector<DataArray> FileDecoder::describeTimeVaryingArrays() const
{
  std::vector<DataArray> all = I->VaryingDescriptions;
  if (I->Major == 1)
    return all;
  if (I->Major == format::PiecesMajor)
  {
    // What every piece opened holds of each.
    for (std::size_t k = 0; k < I->Parts.size(); ++k)
    {
      const std::vector<DataArray> one = I->Parts[k]->describeTimeVaryingArrays();
      for (std::size_t i = 0; i < one.size() && i < all.size(); ++i)
      {
        all[i].coding.bytes = (k == 0 ? 0 : all[i].coding.bytes) + one[i].coding.bytes;
        for (std::size_t c = 0; c < one[i].coding.maxError.size() && c < all[i].coding.maxError.size(); ++c)
          all[i].coding.maxError[c] = std::max(k == 0 ? 0.0 : all[i].coding.maxError[c], one[i].coding.maxError[c]);
      }
    }
    return all;
  }
  for (DataArray& a : all)
  {
    a.coding.bytes = 0;
    std::fill(a.coding.maxError.begin(), a.coding.maxError.end(), 0.0);
  }
  std::vector<std::uint8_t> buffer;
  for (std::size_t k = 0; k < I->Index.segments.size(); ++k)
  {
    const SegmentEntry& e = I->Index.segments[k];
    const Piece p = I->section(e.offset, format::TagSegment, buffer);
    const SegmentData d = readSegment(p.data, p.size, I->Head, I->Spans[k]);
    for (std::size_t i = 0; i < d.arrays.size() && i < all.size(); ++i)
    {
      const DataArray one = describeArray(d.arrays[i].data, d.arrays[i].size);
      all[i].coding.bytes += one.coding.bytes;
      for (std::size_t c = 0; c < one.coding.maxError.size() && c < all[i].coding.maxError.size(); ++c)
        all[i].coding.maxError[c] = std::max(all[i].coding.maxError[c], one.coding.maxError[c]);
    }
  }
  return all;
}
bool FileDecoder::renumbered() const { return I->Renumbered; }
const std::vector<Block>& FileDecoder::blocks() const { return I->Blocks; }
std::size_t FileDecoder::fileBytes() const { return static_cast<std::size_t>(I->Size); }
std::size_t FileDecoder::numSegments() const { return I->Spans.size(); }
const SegmentSpan& FileDecoder::segment(std::size_t k) const { return I->Spans.at(k); }

std::size_t FileDecoder::segmentOf(std::size_t frame) const
{
  return I->segmentOf(frame);
}

DecodeResult FileDecoder::decodeFrames(std::size_t first, std::size_t last, const DecoderOptions& opt) const
{
  const Header& h = I->Head;
  if (opt.detailLevels > h.levels)
  {
    throw Error("The file has " + std::to_string(h.levels) + " detail levels; " +
      std::to_string(opt.detailLevels) + " cannot be decoded.");
  }
  if (first >= last || last > h.numFrames)
  {
    throw Error("Frames " + std::to_string(first) + " to " + std::to_string(last) +
      " do not lie within the file's " + std::to_string(h.numFrames) + " time steps (0 to " +
      std::to_string(h.numFrames) + ", the last excluded).");
  }
  if (I->Major == format::PiecesMajor)
    return I->decodePieces(first, last, opt);
  const std::size_t s0 = segmentOf(first), s1 = segmentOf(last - 1) + 1;
  // Coefficients, indices and the transform's copy of the segments decoded,
  // checked against the budget before anything is allocated.
  std::uint64_t limit = opt.maxMemory ? opt.maxMemory : I->Limit;
  const std::size_t realSize = h.scalar == ScalarKind::Float32 ? 4 : 8;
  double frames = 0;
  for (std::size_t k = s0; k < s1; ++k)
    frames += static_cast<double>(I->Spans[k].frames);
  const double pointBytes = 3.0 * static_cast<double>(h.numPoints) * frames * (2 * realSize + 4);
  checkAllocation(pointBytes, "Decoding this file", limit,
    std::to_string(h.numPoints) + " points and " + std::to_string(static_cast<std::size_t>(frames)) +
      (frames == 1 ? " time step" : " time steps"));

  std::vector<Sequence> parts(s1 - s0);
  std::vector<std::vector<std::size_t>> partFrames(s1 - s0);
  parallelFor(parts.size(), 1, [&](std::size_t a, std::size_t b) {
    for (std::size_t k = a; k < b; ++k)
    {
      Sequence& part = parts[k];
      part.scalar = h.scalar;
      if (h.scalar == ScalarKind::Float32)
        I->decodeSegment<float>(s0 + k, opt.detailLevels, part, partFrames[k]);
      else
        I->decodeSegment<double>(s0 + k, opt.detailLevels, part, partFrames[k]);
    }
  });

  DecodeResult result;
  result.renumbered = I->Renumbered;
  Sequence& seq = result.sequence;
  seq.kind = h.kind;
  seq.scalar = h.scalar;
  seq.numPoints = h.numPoints;
  seq.cells = I->Cells;
  seq.blocks = I->Blocks;
  // The frames asked for, in order, from the segments decoded.
  std::vector<std::pair<std::size_t, std::size_t>> keep; // (part, frame within it)
  for (std::size_t k = 0; k < parts.size(); ++k)
    for (std::size_t m = 0; m < partFrames[k].size(); ++m)
      if (partFrames[k][m] >= first && partFrames[k][m] < last)
        keep.emplace_back(k, m);
  // At a reduced frame rate the range may hold no decoded frame: the result
  // then has none (callers that asked for one say so).
  const std::size_t fs = 3 * h.numPoints;
  seq.numFrames = keep.size();
  visitPoints(seq, [&](auto& points) {
    using Real = typename std::decay_t<decltype(points)>::value_type;
    if (parts.size() == 1 && keep.size() == parts[0].numFrames)
    {
      points = std::move(pointsOf<Real>(parts[0]));
      return;
    }
    // Part by part, each released once copied: the peak is the parts and
    // one more, not twice them.
    points.reserve(keep.size() * fs);
    std::size_t i = 0;
    for (std::size_t k = 0; k < parts.size(); ++k)
    {
      std::vector<Real>& src = pointsOf<Real>(parts[k]);
      for (; i < keep.size() && keep[i].first == k; ++i)
        points.insert(points.end(), src.begin() + keep[i].second * fs, src.begin() + (keep[i].second + 1) * fs);
      src = std::vector<Real>();
    }
  });
  for (const auto& [k, m] : keep)
  {
    result.originalFrames.push_back(partFrames[k][m]);
    seq.times.push_back(parts[k].times[m]);
  }
  // The arrays in the file's order.
  for (const auto& [varying, index] : I->ArrayOrder)
  {
    if (!varying)
    {
      seq.arrays.push_back(I->Static[index]);
      continue;
    }
    DataArray a = I->VaryingDescriptions[index];
    const std::size_t fb = a.frameBytes(
      a.association == DataArray::Association::Point ? h.numPoints : I->Cells.numCells());
    a.values.resize(keep.size() * fb);
    for (std::size_t i = 0; i < keep.size(); ++i)
    {
      const DataArray& src = parts[keep[i].first].arrays[index];
      std::copy_n(src.values.begin() + keep[i].second * fb, fb, a.values.begin() + i * fb);
    }
    // How the segments decoded hold it: their bytes, their largest errors.
    a.coding.bytes = 0;
    for (const Sequence& part : parts)
    {
      const DataArray::Coding& c = part.arrays[index].coding;
      a.coding.bytes += c.bytes;
      for (std::size_t k = 0; k < c.maxError.size() && k < a.coding.maxError.size(); ++k)
        a.coding.maxError[k] = std::max(a.coding.maxError[k], c.maxError[k]);
    }
    seq.arrays.push_back(std::move(a));
  }
  if (I->Displacement)
  {
    // The bands hold the reference coordinates.
    const std::size_t k = *I->Displacement;
    if (k >= seq.arrays.size() || !seq.arrays[k].timeVarying || seq.arrays[k].components != 3 ||
      seq.arrays[k].association != DataArray::Association::Point ||
      !(seq.arrays[k].vtkType == 10 || seq.arrays[k].vtkType == 11))
      throw Error("The displacement section names an array that cannot be the points' motion: the file is corrupt.");
    addDisplacement(seq, seq.arrays[k]);
  }
  return result;
}

} // namespace twc
