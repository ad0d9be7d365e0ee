// SPDX-License-Identifier: BSD-3-Clause
#include "twcVTKParallel.h"

#include "twcDecoder.h"
#include "twcFieldCoder.h"
#include "twcMemory.h"
#include "twcOutput.h"
#include "twcPieces.h"
#include "vtkTWCRanks.h"

#include "vtkCommunicator.h"
#include "vtkMultiProcessController.h"
#include "vtkSmartPointer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace twc
{

vtkMultiProcessController* parallelPeers()
{
  return vtk::peers();
}

namespace
{

using vtk::Agreement;

/// Rank 0 receives each rank's piece in rank order; MPI counts are ints, so
/// the bytes go in chunks of 1 GiB.
constexpr int PieceTag = 73170, MaskTag = 73171;
constexpr std::size_t Chunk = std::size_t(1) << 30;

void sendChunked(vtkMultiProcessController* c, const void* data, std::size_t n, int to, int tag)
{
  const char* bytes = static_cast<const char*>(data);
  for (std::size_t at = 0; at < n; at += Chunk)
    c->Send(bytes + at, static_cast<vtkIdType>(std::min(Chunk, n - at)), to, tag);
}

void receiveChunked(
  vtkMultiProcessController* c, void* data, std::size_t n, int from, int tag, const std::string& missing)
{
  char* bytes = static_cast<char*>(data);
  for (std::size_t at = 0; at < n; at += Chunk)
    if (!c->Receive(bytes + at, static_cast<vtkIdType>(std::min(Chunk, n - at)), from, tag))
      throw Error(missing);
}

/// This rank's points that count once in the merged file (countedPoints
/// over the ranks in order): rank 0 gathers every rank's global ids, works
/// the masks out and sends each rank its own. Collective.
std::vector<std::uint8_t> countedOnRanks(
  vtkMultiProcessController* c, Agreement& agree, const std::vector<std::uint64_t>& ids)
{
  const int rank = c->GetLocalProcessId(), ranks = c->GetNumberOfProcesses();
  std::vector<double> sizes(static_cast<std::size_t>(ranks), 0.0);
  sizes[rank] = static_cast<double>(ids.size());
  sizes = agree.sum(sizes);
  std::vector<std::uint8_t> mine;
  agree.run([&] {
    if (rank != 0)
    {
      sendChunked(c, ids.data(), 8 * ids.size(), 0, MaskTag);
      mine.resize(ids.size());
      receiveChunked(c, mine.data(), mine.size(), 0, MaskTag, "Rank 0 did not send which of this rank's points count.");
      return;
    }
    std::vector<std::vector<std::uint64_t>> all(static_cast<std::size_t>(ranks));
    all[0] = ids;
    for (int r = 1; r < ranks; ++r)
    {
      all[r].resize(static_cast<std::size_t>(sizes[r]));
      receiveChunked(c, all[r].data(), 8 * all[r].size(), r, MaskTag,
        "Rank " + std::to_string(r) + "'s point ids did not arrive.");
    }
    std::vector<std::vector<std::uint8_t>> masks = countedPoints(all);
    for (int r = 1; r < ranks; ++r)
      sendChunked(c, masks[r].data(), masks[r].size(), r, MaskTag);
    mine = std::move(masks[0]);
  });
  return mine;
}

} // namespace

ParallelWriteResult writeParallel(vtkMultiProcessController* c,
  const std::function<std::optional<LocalPiece>()>& local, std::size_t frames,
  const EncoderOptions& opt, const std::string& path, bool measureErrors)
{
  const int rank = c->GetLocalProcessId(), ranks = c->GetNumberOfProcesses();
  Agreement agree(c, "write its piece, so nothing was written");
  std::optional<Sequence> seq;
  std::vector<std::uint64_t> pointIds, cellIds;
  agree.run([&] {
    std::optional<LocalPiece> piece = local();
    if (piece && !piece->sequence.blocks.empty())
    {
      // A composite dataset's leaves merge piece after piece, not by global
      // ids (Exodus' node ids repeat in every block that shares a node).
      piece->pointIds.clear();
      piece->cellIds.clear();
    }
    if (piece)
    {
      pointIds = std::move(piece->pointIds);
      cellIds = std::move(piece->cellIds);
      // Numbered by its global ids, as the piece map needs.
      seq = pointIds.empty() ? std::move(piece->sequence) : orderedByIds(piece->sequence, pointIds, cellIds);
    }
    if (seq && seq->numFrames != frames)
      throw Error("This rank's piece has " + std::to_string(seq->numFrames) + " time steps where the pipeline has " +
        std::to_string(frames) + ".");
  });
  const double composites = agree.sum({ seq && !seq->blocks.empty() ? 1.0 : 0.0 })[0];

  // What the target needs of the whole dataset: the points, each frame's
  // coordinate sums (the KG error's means), and the data arrays' ranges (a
  // relative bound is relative to the whole array's range).
  std::vector<double> head(3 + 3 * frames, 0.0);
  if (seq)
  {
    head[0] = 1;
    head[1] = static_cast<double>(seq->numPoints);
    head[2] = pointIds.empty() ? 0 : 1;
    const std::vector<double> s = coordinateSums(*seq);
    std::copy(s.begin(), s.end(), head.begin() + 3);
  }
  head = agree.sum(head);
  const std::size_t pieces = static_cast<std::size_t>(head[0]);
  const double points = head[1];
  if (pieces == 0)
    throw Error("No rank holds any point: there is nothing to write.");
  agree.run([&] {
    if (composites > 0 && composites != static_cast<double>(pieces))
      throw Error("Some ranks hold composite datasets and others do not: every rank's piece must be the same kind "
                  "of dataset.");
  });
  std::vector<double> means(head.begin() + 3, head.end());
  for (double& m : means)
    m /= points;
  // With global ids on every piece the file merges the pieces into the
  // dataset they number, and the rate is counted over its points; else over
  // every rank's.
  const double largestId =
    agree.max({ pointIds.empty() ? 0.0 : static_cast<double>(pointIds.back()) + 1 })[0];
  const bool mapped = head[2] == static_cast<double>(pieces) && pieces > 1;
  const double datasetPoints = mapped ? largestId : points;
  // Array ranges: as many values on every rank (the ranks with points have
  // the same arrays; the others contribute nothing).
  std::size_t rangeValues = 0;
  if (seq)
    for (const DataArray& a : seq->arrays)
      rangeValues += 2 * static_cast<std::size_t>(a.components);
  const std::size_t agreedValues = static_cast<std::size_t>(agree.max({ static_cast<double>(rangeValues) })[0]);
  std::vector<std::vector<double>> ranges;
  {
    // max of (-lo, hi) gives the whole dataset's (lo, hi).
    std::vector<double> r(agreedValues, -std::numeric_limits<double>::infinity());
    agree.run([&] {
      if (seq && rangeValues != agreedValues)
        throw Error("The ranks' pieces hold different data arrays: give every rank the same arrays.");
      std::size_t k = 0;
      if (seq)
        for (const DataArray& a : seq->arrays)
        {
          const std::vector<double> one = componentRanges(a);
          for (std::size_t i = 0; i < one.size(); i += 2)
          {
            r[k++] = -one[i];
            r[k++] = one[i + 1];
          }
        }
    });
    r = agree.max(r);
    if (seq)
    {
      std::size_t k = 0;
      for (const DataArray& a : seq->arrays)
      {
        std::vector<double> one;
        for (int i = 0; i < a.components; ++i, k += 2)
        {
          one.push_back(-r[k]);
          one.push_back(r[k + 1]);
        }
        ranges.push_back(one);
      }
    }
  }
  PieceTotals totals;
  totals.pieces = pieces;
  totals.frames = frames;
  totals.datasetPoints = datasetPoints;
  totals.piecePoints = points;
  // The piece map, when there will be one: about what each rank's ids take
  // packed on their own.
  double mapBytes = 0;
  if (mapped)
  {
    double own = 0;
    if (seq)
    {
      PieceMap one;
      one.numPoints = static_cast<std::uint64_t>(largestId);
      one.numCells = cellIds.empty() ? seq->cells.numCells() : cellIds.back() + 1;
      one.points = { pointIds };
      one.cells = { cellIds };
      if (cellIds.empty())
      {
        one.cells[0].resize(seq->cells.numCells());
        std::iota(one.cells[0].begin(), one.cells[0].end(), 0);
      }
      std::vector<std::uint8_t> bytes;
      writePieceMap(one, bytes);
      own = static_cast<double>(bytes.size());
    }
    mapBytes = agree.sum({ own })[0];
  }
  totals.outsideBytes = pieces > 1 ? outsideBytes(pieces, static_cast<std::size_t>(mapBytes)) : 0;
  // A KG error target counts each point of the merged file once: a point
  // on a cut where the merge takes it from, the lowest rank that holds it.
  std::vector<std::uint8_t> counted;
  if (opt.control == RateControl::KGError)
  {
    if (mapped)
    {
      counted = countedOnRanks(c, agree, pointIds);
      std::vector<double> h(1 + 3 * frames, 0.0);
      if (seq)
      {
        h[0] = static_cast<double>(std::count(counted.begin(), counted.end(), 1));
        const std::vector<double> s = coordinateSums(*seq, counted);
        std::copy(s.begin(), s.end(), h.begin() + 1);
      }
      h = agree.sum(h);
      for (std::size_t i = 0; i < means.size(); ++i)
        means[i] = h[1 + i] / h[0];
    }
    totals.deviation = agree.sum({ seq ? deviationSquared(*seq, means, counted) : 0.0 })[0];
  }

  // Each rank codes its piece; a rate or KG error target is met by one
  // lambda for them all, searched together by the ranks that hold points.
  const vtkSmartPointer<vtkMultiProcessController> coders = vtk::coders(c, seq.has_value());
  EncodeResult coded;
  agree.run([&] {
    if (!seq)
      return;
    EncoderOptions po = pieceOptions(absoluteFieldBounds(*seq, opt, ranges), totals);
    po.shared.counted = std::move(counted);
    if (rank != 0)
    {
      po.progress = nullptr; // rank 0 speaks for all
      po.phase = nullptr;
    }
    coded = vtk::encodeAmongRanks(coders, po, [&](const EncoderOptions& o) { return encode(*seq, o); });
  });

  // Rank 0 writes the pieces in rank order, with a piece map when every
  // piece's points carry global ids.
  std::vector<double> sizes(4 * static_cast<std::size_t>(ranks), 0.0);
  sizes[4 * rank] = static_cast<double>(coded.bytes.size());
  sizes[4 * rank + 1] = static_cast<double>(pointIds.size());
  sizes[4 * rank + 2] = static_cast<double>(cellIds.size());
  sizes[4 * rank + 3] = seq ? static_cast<double>(seq->cells.numCells()) : 0.0;
  sizes = agree.sum(sizes);
  {
    double total = totals.outsideBytes;
    for (int r = 0; r < ranks; ++r)
      total += sizes[4 * r];
    checkPiecesRate(total, opt, totals);
  }
  const auto send = [&](const std::uint8_t* data, std::size_t n) { sendChunked(c, data, n, 0, PieceTag); };
  const auto receive = [&](std::uint8_t* data, std::size_t n, int from) {
    receiveChunked(c, data, n, from, PieceTag, "Rank " + std::to_string(from) + "'s piece did not arrive.");
  };
  double written = 0, merged = 0;
  std::string unmerged;
  agree.run([&] {
    if (rank != 0)
    {
      send(coded.bytes.data(), coded.bytes.size());
      send(reinterpret_cast<const std::uint8_t*>(pointIds.data()), 8 * pointIds.size());
      send(reinterpret_cast<const std::uint8_t*>(cellIds.data()), 8 * cellIds.size());
      return;
    }
    std::vector<std::vector<std::uint8_t>> files;
    PieceMap map;
    std::vector<std::size_t> cellCounts;
    for (int r = 0; r < ranks; ++r)
    {
      const std::size_t size = static_cast<std::size_t>(sizes[4 * r]);
      if (size == 0)
        continue;
      std::vector<std::uint64_t> pts(static_cast<std::size_t>(sizes[4 * r + 1]));
      std::vector<std::uint64_t> cls(static_cast<std::size_t>(sizes[4 * r + 2]));
      cellCounts.push_back(static_cast<std::size_t>(sizes[4 * r + 3]));
      if (r == 0)
      {
        files.push_back(coded.bytes);
        pts = pointIds;
        cls = cellIds;
      }
      else
      {
        std::vector<std::uint8_t> bytes(size);
        receive(bytes.data(), size, r);
        receive(reinterpret_cast<std::uint8_t*>(pts.data()), 8 * pts.size(), r);
        receive(reinterpret_cast<std::uint8_t*>(cls.data()), 8 * cls.size(), r);
        files.push_back(std::move(bytes));
      }
      map.points.push_back(std::move(pts));
      map.cells.push_back(std::move(cls));
    }
    if (files.size() > 1)
      map = mapFromIds(std::move(map.points), std::move(map.cells), cellCounts, unmerged);
    if (composites > 0)
      unmerged = "the pieces are composite datasets, whose leaves are joined piece after piece";
    // One piece in all (the others empty): the file a serial write gives.
    const std::vector<std::uint8_t> file = files.size() == 1 ? files[0] : assemblePieces(files, map);
    writeFileAtomically(path, file);
    written = static_cast<double>(file.size());
    merged = map.empty() ? 0 : 1;
  });
  ParallelWriteResult result;
  result.fileBytes = static_cast<std::uint64_t>(agree.sum({ written })[0]);
  result.pieces = pieces;
  result.points = datasetPoints;
  result.rate = 8.0 * static_cast<double>(result.fileBytes) / (datasetPoints * static_cast<double>(frames));
  result.levels = static_cast<int>(agree.max({ seq ? static_cast<double>(coded.header.levels) : 0.0 })[0]);
  result.merged = agree.max({ merged })[0] > 0;
  result.segments = static_cast<int>(agree.max({ seq && !coded.bytes.empty()
      ? static_cast<double>(FileDecoder(coded.bytes.data(), coded.bytes.size(), NoMemoryLimit).numSegments())
      : 0.0 })[0]);
  result.unmerged = unmerged; // rank 0's words

  if (!measureErrors)
    return result;

  // The errors of the file over every rank: each decodes its own piece.
  std::vector<double> sums(2, 0.0), largest(1, 0.0);
  agree.run([&] {
    if (!seq)
      return;
    const DecodeResult d = decode(coded.bytes.data(), coded.bytes.size());
    const Sequence& back = d.sequence;
    for (std::size_t t = 0; t < frames; ++t)
      for (std::size_t v = 0; v < seq->numPoints; ++v)
        for (int k = 0; k < 3; ++k)
        {
          const double x = seq->coordinate(t, v, k), e = back.coordinate(t, v, k) - x;
          const double dev = x - means[3 * t + k];
          sums[0] += e * e;
          sums[1] += dev * dev;
          largest[0] = std::max(largest[0], std::abs(e));
        }
  });
  sums = agree.sum(sums);
  largest = agree.max(largest);
  result.kgError = sums[1] > 0 ? 100 * std::sqrt(sums[0] / sums[1]) : 0;
  result.maxError = largest[0];
  return result;
}

} // namespace twc
