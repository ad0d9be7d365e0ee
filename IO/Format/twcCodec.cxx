// SPDX-License-Identifier: BSD-3-Clause
#include "twcCodec.h"

#include "twcArrayCoder.h"
#include "twcBandCoder.h"
#include "twcBlocks.h"
#include "twcByteIO.h"
#include "twcCodingOrder.h"
#include "twcConnectivityCoder.h"
#include "twcDecoder.h"
#include "twcDisplacement.h"
#include "twcFormat.h"
#include "twcInputCheck.h"
#include "twcMemory.h"
#include "twcMetrics.h"
#include "twcParallel.h"
#include "twcQuantizer.h"
#include "twcRateControl.h"
#include "twcSegment.h"
#include "twcValenceCoder.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>

#include <sys/stat.h>
#include <unistd.h>

namespace twc
{

double EncodeResult::bitsPerVertexPerFrame() const
{
  return twc::bitsPerVertexPerFrame(bytes.size(), header.numPoints, header.numFrames);
}

namespace
{

/// The coding order of the mesh coding: the valence coder's traversal when
/// it codes the cells, else breadth first over the mesh edges.
CodingOrder meshOrder(const CellArray& cells, std::size_t numPoints,
  const std::vector<std::int64_t>& traversal)
{
  return traversal.empty() ? makeCodingOrder(cells, numPoints)
                           : makeCodingOrder(cells, numPoints, traversal);
}

/// The frames [first, first + frames) of a time-varying array.
DataArray sliceFrames(const DataArray& a, std::size_t tuples, std::size_t first, std::size_t frames)
{
  DataArray s = a;
  const std::size_t fb = a.frameBytes(tuples);
  s.values.assign(a.values.begin() + first * fb, a.values.begin() + (first + frames) * fb);
  return s;
}

/// The bytes a 2.x file spends around the band payloads of its segments:
/// each SEGM's section header, span, quantizers and the count of its
/// arrays (4 bytes, at most what its varint takes), and the TIME and INDX
/// sections at the end. The bands' length varints are not in it: the rate
/// control counts them with the payloads (exactly, as it measures them).
std::size_t segmentedOverhead(const std::vector<SegmentSpan>& segments, std::size_t numFrames)
{
  std::size_t bytes = 2 * format::SectionHeaderSize + 8 * numFrames + 8 + 4 +
    segments.size() * format::IndexEntrySize + format::EndPayloadSize;
  for (const SegmentSpan& g : segments)
  {
    // (each band's length varint is counted with its payload, codeBands)
    bytes += format::SectionHeaderSize + 17 + (g.levels + 1) * 3 * format::HeaderPerQuantizer + 4;
  }
  return bytes;
}

EncodeResult encodeWithLevels(const Sequence& seq, const EncoderOptions& opt, int levels,
  const std::vector<std::uint8_t>& conn, const CodingOrder* mesh,
  const std::vector<std::int64_t>& traversal)
{
  EncodeResult result;
  Header& h = result.header;
  h.kind = seq.kind;
  h.scalar = seq.scalar;
  h.scheme = opt.scheme;
  h.levels = levels;
  h.numPoints = seq.numPoints;
  h.numFrames = seq.numFrames;
  // Which arrays are kept, and which lossily (those go in a 3.0 file).
  bool lossy = false;
  std::vector<std::vector<double>> bounds(seq.arrays.size());
  for (std::size_t i = 0; i < seq.arrays.size(); ++i)
  {
    const DataArray& a = seq.arrays[i];
    const FieldBound& b = opt.boundOf(a);
    ArrayReport r;
    r.name = a.name;
    r.association = a.association;
    r.components = a.components;
    r.timeVarying = a.timeVarying;
    r.dropped = b.kind == FieldBound::Kind::Drop;
    r.lossy = !r.dropped && b.kind != FieldBound::Kind::Lossless && lossyCodable(a);
    if (r.lossy)
    {
      const std::size_t tuples =
        a.association == DataArray::Association::Point ? seq.numPoints : seq.cells.numCells();
      bounds[i] = absoluteBounds(a, tuples, b);
      r.bound = bounds[i];
      lossy = true;
    }
    result.arrays.push_back(std::move(r));
  }
  // The coding orders of the lossy arrays, of points and of cells.
  FieldOrderSet pointOrders, cellOrders;
  const auto lossyOf = [&](DataArray::Association as) {
    return std::any_of(result.arrays.begin(), result.arrays.end(),
      [&](const ArrayReport& r) { return r.lossy && r.association == as; });
  };
  if (lossyOf(DataArray::Association::Point))
    pointOrders = makeFieldOrders(seq.cells, seq.numPoints, false, traversal);
  if (lossyOf(DataArray::Association::Cell))
    cellOrders = makeFieldOrders(seq.cells, seq.numPoints, true);

  // One segment is a 1.x file, byte for byte what the codec wrote before
  // segments existed; several make a 2.x file, and lossy arrays a 3.x one
  // (with the 2.x layout, even for one segment).
  std::vector<SegmentSpan> segments = splitSegments(seq.numFrames, opt.segmentFrames, levels);
  // A displacement array that is the points' motion may carry them (3.x):
  // tried for every target but a rate, which asks for a size, not a quality.
  std::optional<std::size_t> displacement;
  if (opt.rebuildFromDisplacement && opt.control != RateControl::Rate)
  {
    displacement = findDisplacement(seq);
    if (displacement && result.arrays[*displacement].dropped)
      displacement.reset();
  }
  // A block table (a composite input) makes a 3.x file too.
  const bool hasBlocks = !seq.blocks.empty();
  // The grouped band coder makes a 5.x file (with the 2.x layout, even for
  // one segment).
  const bool grouped = opt.groupedBands();
  const bool segmented = segments.size() > 1 || lossy || displacement || hasBlocks || grouped;
  if (segments.size() == 1)
    segments = splitSegments(seq.numFrames, 0, levels);
  h.segmentFrames = !segmented ? 0
    : segments.size() > 1      ? opt.segmentFrames
                               : seq.numFrames;
  h.quantizers.resize(segmented ? 0 : levels + 1);

  std::vector<std::uint8_t> head, times;
  writeHeader(h, head); // its size does not depend on the steps
  writeTimes(seq.times, times);
  // Static arrays once; time-varying ones once in a 1.x file, a slice in
  // every segment of a 2.x one.
  std::vector<std::vector<std::uint8_t>> arrays;
  std::vector<std::vector<std::vector<std::uint8_t>>> segmentArrays(segments.size());
  std::size_t arrayBytes = 0;
  for (std::size_t i = 0; i < seq.arrays.size(); ++i)
  {
    const DataArray& a = seq.arrays[i];
    ArrayReport& report = result.arrays[i];
    if (report.dropped)
      continue;
    const std::size_t tuples =
      a.association == DataArray::Association::Point ? seq.numPoints : seq.cells.numCells();
    if (segmented && a.timeVarying)
    {
      report.maxError.assign(report.lossy ? a.components : 0, 0.0);
      for (std::size_t k = 0; k < segments.size(); ++k)
      {
        segmentArrays[k].emplace_back();
        const DataArray slice = sliceFrames(a, tuples, segments[k].first, segments[k].frames);
        if (report.lossy)
        {
          opt.reportPhase("coding the data array '" + a.name + "' within " +
            opt.boundOf(a).describe() + (segments.size() > 1
              ? ", segment " + std::to_string(k + 1) + " of " + std::to_string(segments.size()) : ""));
          std::vector<double> reached;
          encodeLossyArray(slice, tuples, segments[k].frames, bounds[i],
            (a.association == DataArray::Association::Point ? pointOrders : cellOrders).pointers(),
            segmentArrays[k].back(), reached);
          for (std::size_t c = 0; c < reached.size(); ++c)
            report.maxError[c] = std::max(report.maxError[c], reached[c]);
        }
        else
          encodeArray(slice, tuples, segments[k].frames, segmentArrays[k].back());
        report.bytes += segmentArrays[k].back().size();
        arrayBytes += segmentArrays[k].back().size() + 4;
      }
      report.values = tuples * static_cast<std::size_t>(a.components) * seq.numFrames;
      continue;
    }
    arrays.emplace_back();
    encodeArray(a, tuples, seq.numFrames, arrays.back());
    arrayBytes += arrays.back().size();
    report.bytes = arrays.back().size();
    report.values = tuples * static_cast<std::size_t>(a.components) * (a.timeVarying ? seq.numFrames : 1);
  }
  // The points as reference + the displacement as decoded: the bands then
  // code the reference coordinates, the same in every frame (about one frame
  // of geometry), within what the geometry's target leaves once the
  // displacement's own error is counted.
  std::vector<std::uint8_t> disp;
  Sequence references;
  EncoderOptions referenceOptions = opt;
  if (displacement)
  {
    const DataArray& d = seq.arrays[*displacement];
    DataArray decoded = d;
    if (result.arrays[*displacement].lossy)
    {
      // Its segments decoded back, in order.
      decoded.values.clear();
      std::size_t k = 0; // its place among the segments' arrays
      for (std::size_t i = 0; i < *displacement; ++i)
        k += seq.arrays[i].timeVarying && !result.arrays[i].dropped ? 1 : 0;
      for (std::size_t g = 0; g < segments.size(); ++g)
      {
        const std::vector<std::uint8_t>& piece = segmentArrays[g][k];
        const DataArray part = decodeArray(piece.data(), piece.size(), seq.numPoints, seq.cells.numCells(),
          segments[g].frames, NoMemoryLimit, [&](DataArray::Association) { return pointOrders.pointers(); });
        decoded.values.insert(decoded.values.end(), part.values.begin(), part.values.end());
      }
    }
    references = referenceSequence(seq, d);
    Sequence rebuilt = references;
    addDisplacement(rebuilt, decoded);
    const ErrorStats e = compareSequences(seq, rebuilt);
    bool usable = false;
    if (opt.control == RateControl::KGError && e.kgError < opt.kgError)
    {
      // The two errors add in squares; the reference's KG error counts
      // against its own spread, the target against the moving points'.
      usable = true;
      referenceOptions.kgError = std::sqrt(opt.kgError * opt.kgError - e.kgError * e.kgError) *
        spread(seq) / spread(references);
    }
    else if (opt.control == RateControl::MaxError && e.maxError < opt.maxError)
    {
      usable = true;
      referenceOptions.maxError = opt.maxError - e.maxError;
    }
    else if (opt.control == RateControl::Step)
      usable = true;
    if (usable)
    {
      // Its place among the file's arrays: the static ones come first, then
      // the time-varying ones in their order.
      std::size_t index = 0;
      for (std::size_t i = 0; i < seq.arrays.size(); ++i)
        if (!result.arrays[i].dropped && (!seq.arrays[i].timeVarying || i < *displacement))
          ++index;
      writeDisplacement(index, disp);
      arrayBytes += disp.size() + format::SectionHeaderSize;
      result.pointsFrom = d.name;
    }
    else
      displacement.reset();
  }
  std::vector<std::uint8_t> blocks;
  if (hasBlocks)
  {
    std::vector<DataArray> kept; // described: the block table needs the names
    for (std::size_t i = 0; i < seq.arrays.size(); ++i)
    {
      if (result.arrays[i].dropped)
        continue;
      kept.emplace_back();
      kept.back().name = seq.arrays[i].name;
      kept.back().association = seq.arrays[i].association;
    }
    writeBlocks(seq.blocks, kept, blocks);
  }
  std::size_t fixed = head.size() + conn.size() + arrayBytes + blocks.size() +
    (segmented ? containerOverhead(2 + arrays.size() + (hasBlocks ? 1 : 0)) +
        segmentedOverhead(segments, seq.numFrames)
               : containerOverhead(3 + h.numBands() + arrays.size()) + times.size());

  // A rate target below what the file takes whatever the quantization is
  // refused before any coding, with the parts named and what would shrink them.
  const auto bpvf = [&](std::size_t bytes) {
    return formatNumber(bitsPerVertexPerFrame(bytes, seq.numPoints, seq.numFrames));
  };
  const double target = opt.rate * static_cast<double>(seq.numPoints * seq.numFrames) / 8.0;
  // Only the suggestions that would matter: a part worth a tenth of the target.
  const std::string shrink = std::string(static_cast<double>(arrayBytes) > 0.1 * target
      ? "; the data arrays take " + bpvf(arrayBytes) + " (--fields rel:1e-3 or a coarser bound codes them within a bound; --arrays static or none drops them)"
      : "") +
    (!opt.renumberPoints && static_cast<double>(conn.size()) > 0.1 * target
        ? "; the connectivity takes " + bpvf(conn.size()) +
          ", mostly the point ids (--renumber drops them)"
        : "");
  // A piece of a shared target is judged with the others (TargetSolver).
  const bool ownRate = opt.control == RateControl::Rate && !opt.sharesTarget();
  if (ownRate && target <= static_cast<double>(fixed))
  {
    throw Error("A rate of " + formatNumber(opt.rate) +
      " bits per vertex per frame cannot be met: the header, time values, connectivity and data "
      "arrays alone take " + bpvf(fixed) + ". Ask for more than that" + shrink + ".");
  }
  // With the points rebuilt from a displacement the bands code the reference.
  CodedBands bands = displacement ? codeBands(references, referenceOptions, segments, fixed, mesh, segmented)
                                  : codeBands(seq, opt, segments, fixed, mesh, segmented);
  result.step = bands.parameter;
  result.iterations = bands.passes;
  result.transformSeconds = bands.transformSeconds;
  result.allocationSeconds = bands.allocationSeconds;
  if (ownRate && static_cast<double>(fixed + bands.bytes) > 1.05 * target)
  {
    throw Error("A rate of " + formatNumber(opt.rate) +
      " bits per vertex per frame cannot be met: even the coarsest quantization needs " +
      bpvf(fixed + bands.bytes) + ". Ask for at least that" + shrink + ".");
  }

  std::vector<std::uint8_t>& out = result.bytes;
  out.reserve(fixed + bands.bytes);
  if (!segmented)
  {
    h.quantizers = bands.quantizers;
    head.clear();
    writeHeader(h, head);
    writePreamble(out);
    appendSection(out, format::TagHeader, head.data(), head.size());
    appendSection(out, format::TagTimes, times.data(), times.size());
    appendSection(out, format::TagConnectivity, conn.data(), conn.size());
    for (const auto& p : bands.payloads)
    {
      appendSection(out, format::TagBand, p.data(), p.size());
    }
    for (const auto& p : arrays)
    {
      appendSection(out, format::TagArray, p.data(), p.size());
    }
    appendEnd(out);
    opt.reportProgress(1.0);
    return result;
  }
  writePreamble(out, grouped ? format::GroupedMajor : lossy || displacement || hasBlocks ? 3 : 2, 0);
  appendSection(out, format::TagHeader, head.data(), head.size());
  appendSection(out, format::TagConnectivity, conn.data(), conn.size());
  if (hasBlocks)
    appendSection(out, format::TagBlocks, blocks.data(), blocks.size());
  if (displacement)
    appendSection(out, format::TagDisplacement, disp.data(), disp.size());
  for (const auto& p : arrays)
  {
    appendSection(out, format::TagArray, p.data(), p.size());
  }
  FileIndex index;
  std::size_t band = 0;
  std::vector<std::uint8_t> payload;
  for (std::size_t k = 0; k < segments.size(); ++k)
  {
    const SegmentSpan& g = segments[k];
    std::vector<std::array<QuantizerParams, 3>> quantizers;
    std::vector<const std::vector<std::uint8_t>*> bandPayloads, arrayPayloads;
    for (int b = 0; b <= g.levels; ++b, ++band)
    {
      quantizers.push_back(bands.quantizers[band]);
      bandPayloads.push_back(&bands.payloads[band]);
    }
    for (const auto& a : segmentArrays[k])
      arrayPayloads.push_back(&a);
    payload.clear();
    writeSegment(g, quantizers, bandPayloads, arrayPayloads, payload);
    index.segments.push_back(SegmentEntry{ out.size(), payload.size(), g.first, g.frames });
    appendSection(out, format::TagSegment, payload.data(), payload.size());
  }
  // A file of one segment: its steps in the result's header too, as a 1.0
  // file's header holds them (the quantizer filter and twc_bench use them;
  // the header written has none).
  if (segments.size() == 1)
    h.quantizers = bands.quantizers;
  index.timeOffset = out.size();
  appendSection(out, format::TagTimes, times.data(), times.size());
  const std::uint64_t indexOffset = out.size();
  payload.clear();
  writeIndex(index, payload);
  appendSection(out, format::TagIndex, payload.data(), payload.size());
  appendEnd(out, indexOffset);
  opt.reportProgress(1.0);
  return result;
}

/// The coding order, the levels, and the file, with the cells coded.
EncodeResult encodeCoded(const Sequence& seq, const EncoderOptions& opt, int levels,
  const std::vector<std::uint8_t>& conn, const std::vector<std::int64_t>& traversal)
{
  CodingOrder order;
  if (!opt.paperCoding)
  {
    order = meshOrder(seq.cells, seq.numPoints, traversal);
  }
  const CodingOrder* mesh = opt.paperCoding ? nullptr : &order;
  // Auto levels never exceed what the segments allow (`levels` is that most).
  return encodeWithLevels(seq, opt,
    opt.autoLevels ? std::min(chooseLevels(seq, opt, mesh), maxLevels(
      splitSegments(seq.numFrames, opt.segmentFrames, 0).size() > 1 ? opt.segmentFrames : seq.numFrames))
                   : levels,
    conn, mesh, traversal);
}

} // namespace

/// `seq` with its points renumbered: new point i is old point order[i];
/// `cells` are the cells in the new numbering.
Sequence renumberedSequence(const Sequence& seq, const std::vector<std::int64_t>& order, CellArray cells)
{
  Sequence r = seq;
  r.cells = std::move(cells);
  visitPoints(r, [&](auto& points) {
    const auto& old = pointsOf<typename std::decay_t<decltype(points)>::value_type>(seq);
    for (std::size_t t = 0; t < seq.numFrames; ++t)
      for (std::size_t i = 0; i < seq.numPoints; ++i)
        for (int c = 0; c < 3; ++c)
          points[(t * seq.numPoints + i) * 3 + c] = old[(t * seq.numPoints + order[i]) * 3 + c];
  });
  for (DataArray& a : r.arrays)
  {
    if (a.association != DataArray::Association::Point)
      continue;
    const std::size_t w = a.frameBytes(1), frames = a.timeVarying ? seq.numFrames : 1;
    const std::vector<std::uint8_t> old = a.values;
    for (std::size_t t = 0; t < frames; ++t)
      for (std::size_t i = 0; i < seq.numPoints; ++i)
        std::copy_n(old.begin() + (t * seq.numPoints + order[i]) * w, w,
          a.values.begin() + (t * seq.numPoints + i) * w);
  }
  return r;
}

EncodeResult encode(const Sequence& seq, const EncoderOptions& opt)
{
  seq.validate();
  // The levels fit the segments (HEAD's levels are at most floor(log2 L)).
  const bool manySegments = splitSegments(seq.numFrames, opt.segmentFrames, 0).size() > 1;
  const std::size_t spanFrames = manySegments ? opt.segmentFrames : seq.numFrames;
  const int levels = opt.levels < 0 ? defaultLevels(spanFrames) : opt.levels;
  if (levels > maxLevels(spanFrames))
  {
    throw Error((manySegments ? "Time segments of " + std::to_string(spanFrames) + " time steps allow"
                              : "A sequence of " + std::to_string(seq.numFrames) + " time steps allows") +
      " at most " + std::to_string(maxLevels(spanFrames)) + " wavelet levels, not " +
      std::to_string(levels) + ".");
  }
  // Auto levels may take up to the most the length allows.
  checkTransformRange(seq, opt.scheme, opt.autoLevels ? maxLevels(seq.numFrames) : levels);
  if (opt.control == RateControl::Step && !(std::isfinite(opt.step) && opt.step > 0))
  {
    throw Error("The quantization step must be a positive number.");
  }
  if (opt.control == RateControl::Rate && !(std::isfinite(opt.rate) && opt.rate > 0))
  {
    throw Error("The target rate must be a positive number of bits per vertex per frame.");
  }
  if (!(opt.rounding > 0 && opt.rounding <= 0.5))
  {
    throw Error("The quantizer rounding must lie in (0, 1/2].");
  }
  for (const auto& named : opt.fieldBounds)
  {
    const std::string& name = named.first; // (a structured binding cannot be captured in C++17)
    if (std::none_of(seq.arrays.begin(), seq.arrays.end(), [&](const DataArray& a) { return a.name == name; }))
    {
      std::string names;
      for (const DataArray& a : seq.arrays)
        names += (names.empty() ? "'" : ", '") + a.name + "'";
      throw Error("A bound is given for the data array '" + name + "', which the input does not have (" +
        (names.empty() ? std::string("it has none") : "it has " + names) + ").");
    }
  }
  if (!seq.blocks.empty() && opt.renumberPoints)
  {
    throw Error("The input has " + std::to_string(seq.blocks.size()) +
      " blocks, whose points would be mixed by renumbering: leave out --renumber (or apply Merge "
      "Blocks first).");
  }
  const bool cellArrays = std::any_of(seq.arrays.begin(), seq.arrays.end(), [&](const DataArray& a) {
    return a.association == DataArray::Association::Cell && opt.boundOf(a).kind != FieldBound::Kind::Drop;
  });
  std::vector<std::uint8_t> conn;
  const ConnectivityChoice choice = encodeConnectivity(
    seq.cells, seq.numPoints, conn, nullptr, opt.renumberPoints, opt.renumberPoints && !cellArrays);
  if (choice.renumbered)
  {
    // The points, their arrays and the cells as the decoder will have them.
    Sequence renumbered = renumberedSequence(seq, choice.traversal,
      decodeConnectivity(conn.data(), conn.size(), seq.numPoints, nullptr, nullptr, NoMemoryLimit));
    // The decoder's traversal of the renumbered points is 0, 1, 2...
    std::vector<std::int64_t> identity(seq.numPoints);
    std::iota(identity.begin(), identity.end(), 0);
    EncodeResult r = encodeCoded(renumbered, opt, levels, conn, identity);
    r.pointOrder = choice.traversal;
    return r;
  }
  return encodeCoded(seq, opt, levels, conn, choice.traversal);
}

DecodeResult decode(const std::uint8_t* data, std::size_t size, const DecoderOptions& opt)
{
  const FileDecoder file(data, size, opt.maxMemory);
  return file.decodeFrames(0, file.header().numFrames, opt);
}

FileInfo inspect(const std::uint8_t* data, std::size_t size, std::uint64_t maxMemory)
{
  FileInfo info;
  info.sections = parseContainer(data, size);
  info.versionMajor = data[8] | data[9] << 8; // the preamble parseContainer checked
  info.versionMinor = data[10] | data[11] << 8;
  const FileDecoder file(data, size, maxMemory);
  info.header = file.header();
  info.times = file.times();
  info.renumbered = file.renumbered();
  info.blocks = file.blocks();
  info.pointsFrom = file.displacementArray();
  for (std::size_t k = 0; k < file.numPieces(); ++k)
    info.pieces.emplace_back(file.piece(k).header().numPoints, file.piece(k).cells().numCells());
  info.pieceMap = !file.globalPointIds().empty();
  const CellArray& cells = file.cells();
  info.numCells = cells.numCells();
  info.mesh = analyzeForValence(cells, info.header.numPoints).describe();
  for (std::size_t k = 0; k < file.numSegments(); ++k)
  {
    info.segments.push_back(file.segment(k));
  }
  for (const Section& s : info.sections)
  {
    if (s.tag == format::TagArray)
      info.arrays.push_back(describeArray(s.data, s.size));
  }
  if (info.versionMajor == format::PiecesMajor)
  {
    // The static arrays live in the pieces.
    for (const DataArray& a : file.staticArrays())
    {
      DataArray d = a;
      d.values.clear();
      info.arrays.push_back(std::move(d));
    }
  }
  if (info.versionMajor > 1)
  {
    // The time-varying arrays live in the segments.
    for (const DataArray& a : file.describeTimeVaryingArrays())
      info.arrays.push_back(a);
  }
  info.fileBytes = size;
  return info;
}

std::uint64_t regularFileSize(const std::string& path)
{
  // A folder opens as an ifstream whose size reads as 2^63, and a device or a
  // pipe has no size: only regular files are read.
  struct stat st;
  if (::stat(path.c_str(), &st) != 0)
  {
    throw Error("Cannot open '" + path + "': " + std::strerror(errno) + ".");
  }
  if (S_ISDIR(st.st_mode))
  {
    throw Error("'" + path + "' is a folder, not a .twc file.");
  }
  if (!S_ISREG(st.st_mode))
  {
    throw Error("'" + path + "' is not a regular file (a device, a pipe or a socket): give a .twc file.");
  }
  return static_cast<std::uint64_t>(st.st_size);
}

std::vector<std::uint8_t> readFileBytes(const std::string& path, std::uint64_t maxMemory)
{
  // The size is checked before the buffer is allocated.
  const std::uint64_t size = regularFileSize(path);
  checkAllocation(static_cast<double>(size), "Reading '" + path + "'", maxMemory);
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    throw Error("Cannot open '" + path + "': " + std::strerror(errno) + ".");
  }
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
  if (!bytes.empty() && !in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size)))
  {
    throw Error("Cannot read '" + path + "': " + std::strerror(errno) + ".");
  }
  if (in.peek() != std::char_traits<char>::eof())
  {
    throw Error("'" + path + "' changed while it was read.");
  }
  return bytes;
}

} // namespace twc
