// SPDX-License-Identifier: BSD-3-Clause
#include "twcCodec.h"

#include "twcArrayCoder.h"
#include "twcBandCoder.h"
#include "twcByteIO.h"
#include "twcCodingOrder.h"
#include "twcConnectivityCoder.h"
#include "twcFormat.h"
#include "twcInputCheck.h"
#include "twcMemory.h"
#include "twcMetrics.h"
#include "twcParallel.h"
#include "twcQuantizer.h"
#include "twcRateControl.h"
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

EncodeResult encodeWithLevels(const Sequence& seq, const EncoderOptions& opt, int levels,
  const std::vector<std::uint8_t>& conn, const CodingOrder* mesh)
{
  EncodeResult result;
  Header& h = result.header;
  h.kind = seq.kind;
  h.scalar = seq.scalar;
  h.scheme = opt.scheme;
  h.levels = levels;
  h.numPoints = seq.numPoints;
  h.numFrames = seq.numFrames;
  h.quantizers.resize(levels + 1);

  std::vector<std::uint8_t> head, times;
  writeHeader(h, head); // its size does not depend on the steps
  writeTimes(seq.times, times);
  std::vector<std::vector<std::uint8_t>> arrays(seq.arrays.size());
  std::size_t fixed = containerOverhead(3 + h.numBands() + arrays.size()) + head.size() +
    times.size() + conn.size();
  for (std::size_t i = 0; i < arrays.size(); ++i)
  {
    const DataArray& a = seq.arrays[i];
    encodeArray(a,
      a.association == DataArray::Association::Point ? seq.numPoints : seq.cells.numCells(),
      seq.numFrames, arrays[i]);
    fixed += arrays[i].size();
  }

  // A rate target below what the file takes whatever the quantization is
  // refused before any coding, with the parts named and what would shrink them.
  const auto bpvf = [&](std::size_t bytes) {
    return formatNumber(bitsPerVertexPerFrame(bytes, seq.numPoints, seq.numFrames));
  };
  std::size_t arrayBytes = 0;
  for (const auto& a : arrays)
    arrayBytes += a.size();
  const double target = opt.rate * static_cast<double>(seq.numPoints * seq.numFrames) / 8.0;
  // Only the suggestions that would matter: a part worth a tenth of the target.
  const std::string shrink = std::string(static_cast<double>(arrayBytes) > 0.1 * target
      ? "; the data arrays take " + bpvf(arrayBytes) + " (--arrays static or none drops them)"
      : "") +
    (!opt.renumberPoints && static_cast<double>(conn.size()) > 0.1 * target
        ? "; the connectivity takes " + bpvf(conn.size()) +
          ", mostly the point ids (--renumber drops them)"
        : "");
  if (opt.control == RateControl::Rate && target <= static_cast<double>(fixed))
  {
    throw Error("A rate of " + formatNumber(opt.rate) +
      " bits per vertex per frame cannot be met: the header, time values, connectivity and data "
      "arrays alone take " + bpvf(fixed) + ". Ask for more than that" + shrink + ".");
  }
  CodedBands bands = codeBands(seq, opt, levels, fixed, mesh);
  result.step = bands.parameter;
  result.iterations = bands.passes;
  result.transformSeconds = bands.transformSeconds;
  result.allocationSeconds = bands.allocationSeconds;
  if (opt.control == RateControl::Rate && static_cast<double>(fixed + bands.bytes) > 1.05 * target)
  {
    throw Error("A rate of " + formatNumber(opt.rate) +
      " bits per vertex per frame cannot be met: even the coarsest quantization needs " +
      bpvf(fixed + bands.bytes) + ". Ask for at least that" + shrink + ".");
  }

  h.quantizers = bands.quantizers;
  head.clear();
  writeHeader(h, head);
  std::vector<std::uint8_t>& out = result.bytes;
  out.reserve(fixed + bands.bytes);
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

/// The sections of a parsed file, by role, checked for order and count.
struct FileSections
{
  const Section* head = nullptr;
  const Section* times = nullptr;
  const Section* conn = nullptr;
  std::vector<const Section*> bands;
  std::vector<const Section*> arrays;
};

FileSections classify(const std::vector<Section>& sections)
{
  FileSections f;
  if (sections.empty() || sections[0].tag != format::TagHeader)
  {
    throw Error("The file does not start with a header section: it is corrupt.");
  }
  for (const Section& s : sections)
  {
    const Section** slot = nullptr;
    if (s.tag == format::TagHeader)
      slot = &f.head;
    else if (s.tag == format::TagTimes)
      slot = &f.times;
    else if (s.tag == format::TagConnectivity)
      slot = &f.conn;
    else if (s.tag == format::TagBand)
    {
      f.bands.push_back(&s);
      continue;
    }
    else if (s.tag == format::TagArray)
    {
      f.arrays.push_back(&s);
      continue;
    }
    else
    {
      continue; // a section of a later minor version: skipped
    }
    if (*slot)
    {
      throw Error("The file has two " + tagName(s.tag) + " sections: it is corrupt.");
    }
    *slot = &s;
  }
  if (!f.times || !f.conn)
  {
    throw Error(std::string("The file has no ") + (f.times ? "connectivity" : "time") +
      " section: it is corrupt.");
  }
  return f;
}

template <class Real>
void decodeBands(const Header& h, const FileSections& f, const CellArray& cells,
  const std::vector<std::int64_t>& traversal, int keptBands, std::vector<Real>& out)
{
  const SubbandLayout layout(h.numFrames, h.levels);
  const std::size_t fs = 3 * h.numPoints;
  // The mesh coding order, built once from the cells if any band needs it.
  CodingOrder mesh;
  for (int b = 0; b < keptBands; ++b)
  {
    const Section& s = *f.bands[b];
    if (s.size < format::BandPreambleSize || s.data[0] != b ||
      s.data[1] > static_cast<std::uint8_t>(format::BandCoding::Mesh))
    {
      throw Error("Subband section " + std::to_string(b) +
        " is out of order or uses an unknown coding: the file is corrupt.");
    }
    // A band whose bytes cannot hold the values it declares is refused
    // here, before the coefficients of every point are allocated and the
    // mesh coding order is built over them.
    checkBandStream(s.data + 2, s.size - 2, BandView{ layout.count[b], h.numPoints });
  }
  for (int b = 0; b < keptBands; ++b)
  {
    if (f.bands[b]->data[1] == static_cast<std::uint8_t>(format::BandCoding::Mesh))
    {
      mesh = meshOrder(cells, h.numPoints, traversal);
      break;
    }
  }
  std::vector<std::int32_t> q(layout.framesUpToBand(keptBands - 1) * fs);
  out.assign(q.size(), Real(0));
  parallelFor(keptBands, 1, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t b = b0; b < b1; ++b)
    {
      const Section& s = *f.bands[b];
      const bool meshCoded = s.data[1] == static_cast<std::uint8_t>(format::BandCoding::Mesh);
      const std::size_t first = layout.begin[b] * fs;
      decodeBand(s.data + 2, s.size - 2, BandView{ layout.count[b], h.numPoints }, b == 0,
        q.data() + first, meshCoded ? &mesh : nullptr);
      dequantize(q.data() + first, layout.count[b] * fs, h.quantizers[b].data(), out.data() + first);
    }
  });
  inverseTransform(out.data(), h.numFrames, fs, h.scheme, h.levels, keptBands);
  // The encoder never writes steps that take a coordinate past its precision
  // (checkTransformRange): a file whose reconstruction is not finite is
  // damaged or forged, and its frames would poison every consumer.
  const auto bad = std::find_if(out.begin(), out.end(), [](Real v) { return !std::isfinite(v); });
  if (bad != out.end())
  {
    const std::size_t i = static_cast<std::size_t>(bad - out.begin());
    throw Error("The file decodes to a coordinate that is not a finite number (point " +
      std::to_string((i % fs) / 3) + ", frame " + std::to_string(i / fs) +
      "): its quantization steps are corrupt.");
  }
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
  return encodeWithLevels(
    seq, opt, opt.autoLevels ? chooseLevels(seq, opt, mesh) : levels, conn, mesh);
}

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

} // namespace

EncodeResult encode(const Sequence& seq, const EncoderOptions& opt)
{
  seq.validate();
  const int levels = opt.levels < 0 ? defaultLevels(seq.numFrames) : opt.levels;
  if (levels > maxLevels(seq.numFrames))
  {
    throw Error("A sequence of " + std::to_string(seq.numFrames) + " time steps allows at most " +
      std::to_string(maxLevels(seq.numFrames)) + " wavelet levels, not " + std::to_string(levels) +
      ".");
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
  const bool cellArrays = std::any_of(seq.arrays.begin(), seq.arrays.end(),
    [](const DataArray& a) { return a.association == DataArray::Association::Cell; });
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
  const std::vector<Section> sections = parseContainer(data, size);
  const FileSections f = classify(sections);
  const Header h = readHeader(f.head->data, f.head->size);
  if (f.bands.size() != static_cast<std::size_t>(h.numBands()))
  {
    throw Error("The file should hold " + std::to_string(h.numBands()) + " subbands but holds " +
      std::to_string(f.bands.size()) + ": it is corrupt.");
  }
  if (opt.detailLevels > h.levels)
  {
    throw Error("The file has " + std::to_string(h.levels) + " detail levels; " +
      std::to_string(opt.detailLevels) + " cannot be decoded.");
  }
  const int keptBands = opt.detailLevels < 0 ? h.numBands() : opt.detailLevels + 1;
  const SubbandLayout layout(h.numFrames, h.levels);
  const std::size_t outFrames = layout.framesUpToBand(keptBands - 1);
  const std::size_t realSize = h.scalar == ScalarKind::Float32 ? 4 : 8;
  // Coefficients, indices and the transform's scratch copy, checked against
  // the budget before anything is allocated; the cells and the arrays then
  // get what is left of it.
  std::uint64_t limit = opt.maxMemory ? opt.maxMemory : defaultMemoryLimit();
  if (limit == 0)
  {
    limit = NoMemoryLimit; // the machine would not say what it has
  }
  const double pointBytes =
    3.0 * static_cast<double>(h.numPoints) * static_cast<double>(outFrames) * (2 * realSize + 4);
  checkAllocation(pointBytes, "Decoding this file", limit,
    std::to_string(h.numPoints) + " points and " + std::to_string(h.numFrames) +
      (h.numFrames == 1 ? " time step" : " time steps"));
  std::uint64_t left = limit - static_cast<std::uint64_t>(pointBytes);
  const auto spend = [&left](std::uint64_t bytes) { left -= std::min(left, bytes); };

  DecodeResult result;
  Sequence& seq = result.sequence;
  const std::vector<double> times = readTimes(f.times->data, f.times->size, h.numFrames);
  std::vector<std::int64_t> traversal;
  seq.cells = decodeConnectivity(
    f.conn->data, f.conn->size, h.numPoints, &traversal, &result.renumbered, std::max<std::uint64_t>(left, 1));
  spend(8 * (2 * seq.cells.numCells() + seq.cells.connectivity.size()));
  seq.kind = h.kind;
  seq.scalar = h.scalar;
  seq.numPoints = h.numPoints;
  seq.numFrames = outFrames;
  if (h.scalar == ScalarKind::Float32)
  {
    decodeBands(h, f, seq.cells, traversal, keptBands, seq.points32);
  }
  else
  {
    decodeBands(h, f, seq.cells, traversal, keptBands, seq.points64);
  }
  const int skipped = h.levels - (keptBands - 1); // frame m stands for frame m * 2^skipped
  for (std::size_t m = 0; m < outFrames; ++m)
  {
    result.originalFrames.push_back(m << skipped);
    seq.times.push_back(times[m << skipped]);
  }
  for (const Section* s : f.arrays)
  {
    DataArray a = decodeArray(s->data, s->size, h.numPoints, seq.cells.numCells(), h.numFrames,
      std::max<std::uint64_t>(left, 1));
    spend(a.values.size());
    if (a.timeVarying && skipped > 0)
    {
      // The frames of the reduced frame rate only.
      const std::size_t fb = a.values.size() / h.numFrames;
      std::vector<std::uint8_t> kept(fb * outFrames);
      for (std::size_t m = 0; m < outFrames; ++m)
        std::copy_n(a.values.begin() + (m << skipped) * fb, fb, kept.begin() + m * fb);
      a.values = std::move(kept);
    }
    seq.arrays.push_back(std::move(a));
  }
  return result;
}

FileInfo inspect(const std::uint8_t* data, std::size_t size, std::uint64_t maxMemory)
{
  FileInfo info;
  info.sections = parseContainer(data, size);
  info.versionMajor = data[8] | data[9] << 8; // the preamble parseContainer checked
  info.versionMinor = data[10] | data[11] << 8;
  const FileSections f = classify(info.sections);
  info.header = readHeader(f.head->data, f.head->size);
  info.times = readTimes(f.times->data, f.times->size, info.header.numFrames);
  const CellArray cells =
    decodeConnectivity(f.conn->data, f.conn->size, info.header.numPoints, nullptr, &info.renumbered, maxMemory);
  info.numCells = cells.numCells();
  info.mesh = analyzeForValence(cells, info.header.numPoints).describe();
  for (const Section* s : f.arrays)
  {
    info.arrays.push_back(describeArray(s->data, s->size));
  }
  info.fileBytes = size;
  return info;
}

std::vector<std::uint8_t> readFileBytes(const std::string& path, std::uint64_t maxMemory)
{
  // A folder opens as an ifstream whose size reads as 2^63, and a device or a
  // pipe has no size: only regular files are read, and their size is checked
  // before the buffer is allocated.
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
  checkAllocation(static_cast<double>(st.st_size), "Reading '" + path + "'", maxMemory);
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    throw Error("Cannot open '" + path + "': " + std::strerror(errno) + ".");
  }
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(st.st_size));
  if (!bytes.empty() && !in.read(reinterpret_cast<char*>(bytes.data()), st.st_size))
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
