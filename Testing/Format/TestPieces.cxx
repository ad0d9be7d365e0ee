// SPDX-License-Identifier: BSD-3-Clause
// Spatial pieces (format 4.0): a dataset split into pieces, each coded on
// its own under one target, merged back into the dataset on decoding; a
// share of the pieces opened alone; damaged files refused.
#include "twcCodec.h"
#include "twcDecoder.h"
#include "twcFormat.h"
#include "twcMetrics.h"
#include "twcParallel.h"
#include "twcPieces.h"
#include "twcTestSheet.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include <unistd.h>

namespace
{

using twc::test::makeSheet;

/// Cells in P bands along y (the sheet's cells run row by row): a spatial
/// partition, as a partitioner would give, without VTK.
std::vector<std::uint32_t> rowBands(const twc::Sequence& s, std::size_t P)
{
  const std::size_t C = s.cells.numCells();
  std::vector<std::uint32_t> piece(C);
  for (std::size_t c = 0; c < C; ++c)
    piece[c] = static_cast<std::uint32_t>(c * P / C);
  return piece;
}

/// The sheet with a cell array too (cell data must follow the cells).
twc::Sequence sheetWithCellData(std::size_t nx, std::size_t ny, std::size_t T)
{
  twc::Sequence s = makeSheet(nx, ny, T);
  twc::DataArray area;
  area.name = "area";
  area.association = twc::DataArray::Association::Cell;
  area.vtkType = 11;
  for (std::size_t c = 0; c < s.cells.numCells(); ++c)
  {
    const double v = 0.5 + 0.001 * static_cast<double>(c);
    const auto* b = reinterpret_cast<const std::uint8_t*>(&v);
    area.values.insert(area.values.end(), b, b + 8);
  }
  s.arrays.push_back(area);
  return s;
}

double maxAbsDifference(const twc::Sequence& a, const twc::Sequence& b)
{
  double m = 0;
  for (std::size_t t = 0; t < a.numFrames; ++t)
    for (std::size_t v = 0; v < a.numPoints; ++v)
      for (int c = 0; c < 3; ++c)
        m = std::max(m, std::abs(a.coordinate(t, v, c) - b.coordinate(t, v, c)));
  return m;
}

TEST(Pieces, SplitAndMergeAreInverse)
{
  const twc::Sequence s = sheetWithCellData(17, 13, 6);
  for (std::size_t P : { 1, 2, 5 })
  {
    const twc::PieceSplit split = twc::splitPieces(s, rowBands(s, P), P);
    ASSERT_EQ(split.pieces.size(), P);
    std::size_t cells = 0, points = 0;
    std::vector<std::size_t> indices, counts;
    std::vector<const twc::CellArray*> cellArrays;
    for (std::size_t p = 0; p < P; ++p)
    {
      cells += split.pieces[p].cells.numCells();
      points += split.pieces[p].numPoints;
      indices.push_back(p);
      counts.push_back(split.pieces[p].numPoints);
      cellArrays.push_back(&split.pieces[p].cells);
    }
    EXPECT_EQ(cells, s.cells.numCells());
    // Bands of rows share one row of points with each neighbour.
    EXPECT_GT(points, s.numPoints - (P > 1 ? 0 : 1));
    EXPECT_LE(points, s.numPoints + (P - 1) * 2 * 17);
    const twc::PieceMerger merger(split.map, indices, counts, cellArrays);
    const twc::Sequence back = merger.merge(split.pieces);
    EXPECT_EQ(back.numPoints, s.numPoints);
    EXPECT_TRUE(back.cells == s.cells);
    EXPECT_EQ(back.points32, s.points32);
    ASSERT_EQ(back.arrays.size(), s.arrays.size());
    for (std::size_t i = 0; i < s.arrays.size(); ++i)
      EXPECT_EQ(back.arrays[i].values, s.arrays[i].values) << s.arrays[i].name;
  }
}

TEST(Pieces, MaxErrorHoldsInEveryPieceAndTheMergeIsTheDataset)
{
  const twc::Sequence s = sheetWithCellData(40, 30, 64);
  twc::EncoderOptions opt;
  opt.control = twc::RateControl::MaxError;
  opt.maxError = 2e-3;
  const twc::EncodeResult r = twc::encodePieces(s, rowBands(s, 4), 4, opt);
  EXPECT_EQ(r.bytes[8], twc::format::PiecesMajor);
  const twc::FileDecoder file(r.bytes.data(), r.bytes.size());
  EXPECT_EQ(file.versionMajor(), 4);
  EXPECT_EQ(file.numPieces(), 4u);
  EXPECT_EQ(file.header().numPoints, s.numPoints);
  EXPECT_TRUE(file.cells() == s.cells);
  const twc::DecodeResult d = twc::decode(r.bytes.data(), r.bytes.size());
  ASSERT_EQ(d.sequence.numPoints, s.numPoints);
  ASSERT_EQ(d.sequence.numFrames, s.numFrames);
  EXPECT_EQ(d.sequence.times, s.times);
  const double err = maxAbsDifference(s, d.sequence);
  EXPECT_LE(err, opt.maxError);
  EXPECT_GT(err, 0.3 * opt.maxError); // the bound is used, not wasted
  // Exact arrays come back exactly, in the dataset's numbering (a segmented
  // file lists its static arrays first).
  ASSERT_EQ(d.sequence.arrays.size(), s.arrays.size());
  for (const twc::DataArray& a : s.arrays)
  {
    const auto back = std::find_if(d.sequence.arrays.begin(), d.sequence.arrays.end(),
      [&a](const twc::DataArray& b) { return b.name == a.name && b.association == a.association; });
    ASSERT_NE(back, d.sequence.arrays.end()) << a.name;
    EXPECT_EQ(back->values, a.values) << a.name;
  }
  // Deterministic.
  EXPECT_EQ(twc::encodePieces(s, rowBands(s, 4), 4, opt).bytes, r.bytes);
}

TEST(Pieces, RateAndKGTargetsHoldForTheWholeFile)
{
  twc::Sequence s = makeSheet(40, 30, 64);
  s.arrays.clear(); // the geometry's rate alone
  twc::EncoderOptions opt;
  opt.rate = 3;
  const twc::EncodeResult one = twc::encode(s, opt);
  for (std::size_t P : { 2, 4 })
  {
    const twc::EncodeResult r = twc::encodePieces(s, rowBands(s, P), P, opt);
    const double bpvf = twc::bitsPerVertexPerFrame(r.bytes.size(), s.numPoints, s.numFrames);
    EXPECT_NEAR(bpvf, 3.0, 0.03) << P << " pieces";
    const double kgOne = twc::compareSequences(s, twc::decode(one.bytes.data(), one.bytes.size()).sequence).kgError;
    const double kg = twc::compareSequences(s, twc::decode(r.bytes.data(), r.bytes.size()).sequence).kgError;
    std::printf("%zu pieces at 3 bpvf: KG %.4f %% (one piece %.4f %%)\n", P, kg, kgOne);
    // Pieces cost (each has its own cells, time values and models to learn:
    // 1.7 and 3.5 times the error at 300 to 600 points a piece here, far
    // less on real sizes, docs/BENCHMARKS.md), but the rate holds.
    EXPECT_LT(kg, 5.0 * kgOne);
  }
  twc::EncoderOptions kgOpt;
  kgOpt.control = twc::RateControl::KGError;
  kgOpt.kgError = 0.5;
  const twc::EncodeResult r = twc::encodePieces(s, rowBands(s, 3), 3, kgOpt);
  const double kg = twc::compareSequences(s, twc::decode(r.bytes.data(), r.bytes.size()).sequence).kgError;
  std::printf("3 pieces at KG 0.5 %%: KG %.4f %%\n", kg);
  EXPECT_LE(kg, 0.5 * 1.01);
  EXPECT_GE(kg, 0.5 * 0.99); // the cut points counted once, as the merged file holds them
}

TEST(Pieces, OneLambdaPutsTheBitsWhereTheMotionIs)
{
  // The sheet's lower half moves as before, its upper half ten times less:
  // one lambda over the file gives the upper piece far fewer bytes, where
  // pieces coded each at the file's rate would split them evenly.
  twc::Sequence s = makeSheet(40, 30, 64);
  s.arrays.clear();
  for (std::size_t t = 0; t < s.numFrames; ++t)
    for (std::size_t v = s.numPoints / 2; v < s.numPoints; ++v)
      for (int c = 0; c < 3; ++c)
      {
        float& x = s.points32[(t * s.numPoints + v) * 3 + c];
        const float x0 = s.points32[v * 3 + c];
        x = x0 + 0.1f * (x - x0);
      }
  twc::EncoderOptions opt;
  opt.rate = 3;
  const std::size_t P = 2;
  const twc::EncodeResult shared = twc::encodePieces(s, rowBands(s, P), P, opt);
  const double bpvf = twc::bitsPerVertexPerFrame(shared.bytes.size(), s.numPoints, s.numFrames);
  EXPECT_NEAR(bpvf, 3.0, 0.03); // (2.983 with the grouped coder: the search's last pass)
  const twc::FileDecoder file(shared.bytes.data(), shared.bytes.size(), 0);
  const double moving = static_cast<double>(file.piece(0).fileBytes()),
               still = static_cast<double>(file.piece(1).fileBytes());
  // Each piece on its own at the file's rate, as before one lambda.
  const twc::PieceSplit split = twc::splitPieces(s, rowBands(s, P), P);
  twc::Sequence alone = s;
  double aloneBytes = 0;
  for (std::size_t k = 0; k < P; ++k)
  {
    twc::EncoderOptions own = opt;
    own.rate = opt.rate * static_cast<double>(s.numPoints) /
      static_cast<double>(split.pieces[0].numPoints + split.pieces[1].numPoints);
    const twc::EncodeResult r = twc::encode(split.pieces[k], own);
    aloneBytes += static_cast<double>(r.bytes.size());
    const twc::Sequence back = twc::decode(r.bytes.data(), r.bytes.size()).sequence;
    for (std::size_t t = 0; t < s.numFrames; ++t)
      for (std::size_t i = 0; i < back.numPoints; ++i)
        for (int c = 0; c < 3; ++c)
          alone.points32[(t * s.numPoints + split.map.points[k][i]) * 3 + c] =
            back.points32[(t * back.numPoints + i) * 3 + c];
  }
  const double kgShared =
    twc::compareSequences(s, twc::decode(shared.bytes.data(), shared.bytes.size()).sequence).kgError;
  const double kgAlone = twc::compareSequences(s, alone).kgError;
  std::printf("moving piece %.0f bytes, still piece %.0f; KG %.4f %% under one lambda, %.4f %% with "
              "each piece at the rate (%.0f bytes against %zu)\n",
    moving, still, kgShared, kgAlone, aloneBytes, shared.bytes.size());
  // (Each piece's cells and headers take the same bytes either way; the
  // binary band coder gave 1.5 times, the grouped one 1.36.)
  EXPECT_GT(moving, 1.25 * still);
  EXPECT_LT(kgShared, 0.85 * kgAlone);
  EXPECT_LE(static_cast<double>(shared.bytes.size()), aloneBytes * 1.02);
}

TEST(Pieces, ThreadsDoNotChangeTheBytesOfPiecesCodedSideBySide)
{
  // The pieces meet at sums added in piece order, whatever thread reaches
  // them first: 1, 2 or 3 of them computing at once give the same file.
  twc::Sequence s = makeSheet(30, 24, 40);
  s.arrays.clear();
  for (const twc::RateControl control : { twc::RateControl::Rate, twc::RateControl::KGError })
  {
    twc::EncoderOptions opt;
    opt.control = control;
    opt.rate = 4;
    opt.kgError = 0.2;
    std::vector<std::vector<std::uint8_t>> files;
    for (int threads : { 1, 2, 3 })
    {
      twc::setThreads(threads);
      files.push_back(twc::encodePieces(s, rowBands(s, 3), 3, opt).bytes);
    }
    twc::setThreads(1);
    EXPECT_EQ(files[0], files[1]);
    EXPECT_EQ(files[0], files[2]);
  }
}

TEST(Pieces, AShareOfThePiecesOpensAlone)
{
  const twc::Sequence s = sheetWithCellData(24, 20, 40);
  twc::EncoderOptions opt;
  opt.control = twc::RateControl::MaxError;
  opt.maxError = 1e-3;
  const std::size_t P = 4;
  const twc::PieceSplit split = twc::splitPieces(s, rowBands(s, P), P);
  const twc::EncodeResult r = twc::encodePieces(s, rowBands(s, P), P, opt);
  const twc::DecodeResult whole = twc::decode(r.bytes.data(), r.bytes.size());
  // Through the disk too: pieces are read from their offsets in the file.
  const std::string path = (std::filesystem::temp_directory_path() /
    ("twc-pieces-" + std::to_string(::getpid()) + ".twc")).string();
  {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(r.bytes.data()), static_cast<std::streamsize>(r.bytes.size()));
  }
  for (const twc::PieceRange range : { twc::PieceRange{ 1, 2 }, twc::PieceRange{ 3, 1 }, twc::PieceRange{ 0, 4 } })
  {
    const twc::FileDecoder share(path, 0, range);
    EXPECT_EQ(share.numPieces(), P);
    EXPECT_EQ(share.openedPieces().count, range.count);
    std::vector<std::uint64_t> expected;
    for (std::size_t k = range.first; k < range.first + range.count; ++k)
      expected.insert(expected.end(), split.map.points[k].begin(), split.map.points[k].end());
    std::sort(expected.begin(), expected.end());
    expected.erase(std::unique(expected.begin(), expected.end()), expected.end());
    EXPECT_EQ(share.globalPointIds(), expected);
    const twc::DecodeResult d = share.decodeFrames(0, s.numFrames);
    ASSERT_EQ(d.sequence.numPoints, expected.size());
    // Each point as the whole file decodes it, but for the points the share
    // has from another piece than the whole's first one holding them: both
    // are within the bound then.
    double diff = 0;
    for (std::size_t t = 0; t < s.numFrames; ++t)
      for (std::size_t i = 0; i < expected.size(); ++i)
        for (int c = 0; c < 3; ++c)
          diff = std::max(diff, std::abs(d.sequence.coordinate(t, i, c) -
                                  whole.sequence.coordinate(t, static_cast<std::size_t>(expected[i]), c)));
    if (range.first == 0)
      EXPECT_EQ(diff, 0.0);
    else
      EXPECT_LE(diff, 2 * opt.maxError);
    std::vector<std::uint64_t> ids = share.globalPointIds();
    double err = 0;
    for (std::size_t t = 0; t < s.numFrames; ++t)
      for (std::size_t i = 0; i < ids.size(); ++i)
        for (int c = 0; c < 3; ++c)
          err = std::max(err, std::abs(d.sequence.coordinate(t, i, c) - s.coordinate(t, static_cast<std::size_t>(ids[i]), c)));
    EXPECT_LE(err, opt.maxError);
    EXPECT_EQ(d.sequence.arrays.size(), s.arrays.size());
  }
  // A rank past the pieces: no point, every time step, the arrays named.
  const twc::FileDecoder none(path, 0, twc::PieceRange{ 4, 1 });
  EXPECT_EQ(none.openedPieces().count, 0u);
  EXPECT_EQ(none.header().numPoints, 0u);
  const twc::DecodeResult d = none.decodeFrames(0, s.numFrames);
  EXPECT_EQ(d.sequence.numPoints, 0u);
  EXPECT_EQ(d.sequence.times, s.times);
  EXPECT_EQ(d.sequence.arrays.size(), s.arrays.size());
  EXPECT_THROW(twc::FileDecoder(path, 0, twc::PieceRange{ 5, 1 }), twc::Error);
  std::filesystem::remove(path);
}

TEST(Pieces, WithoutAMapThePiecesFollowEachOther)
{
  // Pieces that came as pieces (no map): merged one after the other, and a
  // share knows the whole dataset's points from the other pieces' headers.
  const twc::Sequence s = sheetWithCellData(10, 8, 12);
  twc::EncoderOptions opt;
  opt.control = twc::RateControl::MaxError;
  opt.maxError = 1e-3;
  const twc::PieceSplit split = twc::splitPieces(s, rowBands(s, 3), 3);
  std::vector<std::vector<std::uint8_t>> files;
  std::size_t points = 0, cells = 0;
  for (const twc::Sequence& p : split.pieces)
  {
    files.push_back(twc::encode(p, opt).bytes);
    points += p.numPoints;
    cells += p.cells.numCells();
  }
  const std::vector<std::uint8_t> bytes = twc::assemblePieces(files, twc::PieceMap{});
  const twc::FileDecoder whole(bytes.data(), bytes.size());
  EXPECT_EQ(whole.header().numPoints, points);
  EXPECT_EQ(whole.cells().numCells(), cells);
  EXPECT_TRUE(whole.globalPointIds().empty());
  const twc::FileDecoder share(bytes.data(), bytes.size(), 0, twc::PieceRange{ 1, 1 });
  EXPECT_EQ(share.header().numPoints, split.pieces[1].numPoints);
  EXPECT_EQ(share.datasetPoints(), points);
  const twc::DecodeResult d = whole.decodeFrames(0, s.numFrames);
  // Piece 1's points come after piece 0's, as it decodes alone.
  const twc::DecodeResult one = twc::decode(files[1].data(), files[1].size());
  const std::size_t at = split.pieces[0].numPoints;
  for (std::size_t v = 0; v < split.pieces[1].numPoints; ++v)
    EXPECT_EQ(d.sequence.coordinate(5, at + v, 2), one.sequence.coordinate(5, v, 2));
}

TEST(Pieces, RefusedInWords)
{
  const twc::Sequence s = makeSheet(6, 5, 8);
  EXPECT_THROW(twc::splitPieces(s, rowBands(s, 2), 0), twc::Error);
  std::vector<std::uint32_t> lopsided(s.cells.numCells(), 0);
  try
  {
    twc::splitPieces(s, lopsided, 2);
    FAIL() << "an empty piece was accepted";
  }
  catch (const twc::Error& e)
  {
    EXPECT_NE(std::string(e.what()).find("would hold no cell"), std::string::npos) << e.what();
  }
  twc::EncoderOptions opt;
  opt.renumberPoints = true;
  EXPECT_THROW(twc::encodePieces(s, rowBands(s, 2), 2, opt), twc::Error);
}

TEST(Pieces, DamagedFilesAreRefused)
{
  const twc::Sequence s = sheetWithCellData(6, 5, 8);
  twc::EncoderOptions opt;
  opt.control = twc::RateControl::Step;
  opt.step = 0.01;
  const std::vector<std::uint8_t> good = twc::encodePieces(s, rowBands(s, 2), 2, opt).bytes;
  for (std::size_t n = 0; n < good.size(); ++n)
    EXPECT_THROW(twc::decode(good.data(), n), twc::Error) << "truncated to " << n;
  std::mt19937 rng(5);
  int refused = 0;
  for (int k = 0; k < 300; ++k)
  {
    std::vector<std::uint8_t> bad = good;
    bad[rng() % bad.size()] ^= static_cast<std::uint8_t>(1 + rng() % 255);
    try
    {
      twc::decode(bad.data(), bad.size());
    }
    catch (const twc::Error&)
    {
      ++refused;
    }
  }
  EXPECT_EQ(refused, 300); // every byte lies under a CRC
  // A piece that is itself a file of pieces is refused before it is opened.
  const std::vector<std::uint8_t> nested = twc::assemblePieces({ good, good }, twc::PieceMap{});
  try
  {
    twc::decode(nested.data(), nested.size());
    FAIL() << "a file of pieces within pieces was accepted";
  }
  catch (const twc::Error& e)
  {
    EXPECT_NE(std::string(e.what()).find("itself a file of pieces"), std::string::npos) << e.what();
  }
  // A piece map whose counts claim a huge dataset is refused before allocating.
  twc::PieceMap big;
  big.numPoints = 3;
  big.numCells = 1;
  big.points = { { 0, 1, 2 } };
  big.cells = { { 0 } };
  std::vector<std::uint8_t> bytes;
  twc::writePieceMap(big, bytes);
  EXPECT_NO_THROW(twc::readPieceMap(bytes.data(), bytes.size(), 0));
  bytes[1] = 0xFF; // numCells becomes a varint of more bytes: counts no longer cover it
  EXPECT_THROW(twc::readPieceMap(bytes.data(), bytes.size(), 0), twc::Error);
}

} // namespace
