// SPDX-License-Identifier: BSD-3-Clause
// Block tables (format 3.0, section BLKS): a composite input's leaves through
// encode and decode, through the stream encoder, and hostile tables.
#include "twcBlocks.h"
#include "twcCodec.h"
#include "twcContainer.h"
#include "twcDecoder.h"
#include "twcFormat.h"
#include "twcPieces.h"
#include "twcStreamEncoder.h"

#include <array>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include <unistd.h>

namespace
{

/// Two blocks of a sheet each (polydata of triangles, then an unstructured
/// grid of quads), T frames; a point array only the first block has and a
/// cell array both have (the second's its global ids).
twc::Sequence twoBlocks(std::size_t T)
{
  const std::size_t n = 6; // n x n points per block
  twc::Sequence s;
  s.kind = twc::DatasetKind::UnstructuredGrid;
  s.numPoints = 2 * n * n;
  s.numFrames = T;
  s.allocatePoints();
  for (std::size_t t = 0; t < T; ++t)
  {
    s.times.push_back(0.5 * t);
    for (std::size_t b = 0; b < 2; ++b)
      for (std::size_t j = 0; j < n; ++j)
        for (std::size_t i = 0; i < n; ++i)
        {
          const std::size_t v = b * n * n + j * n + i;
          const double x = double(i) / n + 2.0 * b, y = double(j) / n;
          const double p[3] = { x, y, 0.1 * std::sin(4 * x + 0.3 * t) * std::cos(3 * y) };
          for (int c = 0; c < 3; ++c)
            s.points32[(t * s.numPoints + v) * 3 + c] = static_cast<float>(p[c]);
        }
  }
  for (std::size_t b = 0; b < 2; ++b)
  {
    twc::Block k;
    k.path = { "Element Blocks", b == 0 ? "skin" : "core" };
    k.flatIndex = static_cast<std::uint32_t>(2 + b);
    k.kind = b == 0 ? twc::DatasetKind::PolyData : twc::DatasetKind::UnstructuredGrid;
    k.firstPoint = b * n * n;
    k.numPoints = n * n;
    k.firstCell = s.cells.numCells();
    for (std::size_t j = 0; j + 1 < n; ++j)
      for (std::size_t i = 0; i + 1 < n; ++i)
      {
        const std::int64_t a = static_cast<std::int64_t>(k.firstPoint + j * n + i), c = a + n;
        if (b == 0)
        {
          for (const auto& tri : { std::array<std::int64_t, 3>{ a, a + 1, c + 1 },
                 std::array<std::int64_t, 3>{ a, c + 1, c } })
          {
            s.cells.types.push_back(5);
            s.cells.connectivity.insert(s.cells.connectivity.end(), tri.begin(), tri.end());
            s.cells.offsets.push_back(static_cast<std::int64_t>(s.cells.connectivity.size()));
          }
        }
        else
        {
          s.cells.types.push_back(9);
          for (std::int64_t id : { a, a + 1, c + 1, c })
            s.cells.connectivity.push_back(id);
          s.cells.offsets.push_back(static_cast<std::int64_t>(s.cells.connectivity.size()));
        }
      }
    k.numCells = s.cells.numCells() - k.firstCell;
    k.arrays.push_back({ "ids", 1, b == 1 });
    if (b == 0)
      k.arrays.push_back({ "heat", 0, false });
    s.blocks.push_back(k);
  }
  twc::DataArray heat;
  heat.name = "heat";
  heat.timeVarying = true;
  for (std::size_t t = 0; t < T; ++t)
    for (std::size_t v = 0; v < s.numPoints; ++v)
    {
      const float x = v < n * n ? static_cast<float>(std::sin(0.1 * v + 0.2 * t)) : 0.0f;
      const auto* p = reinterpret_cast<const std::uint8_t*>(&x);
      heat.values.insert(heat.values.end(), p, p + 4);
    }
  s.arrays.push_back(heat);
  twc::DataArray ids;
  ids.name = "ids";
  ids.association = twc::DataArray::Association::Cell;
  ids.vtkType = 6;
  for (std::size_t c = 0; c < s.cells.numCells(); ++c)
  {
    const std::int32_t x = static_cast<std::int32_t>(c + 1);
    const auto* p = reinterpret_cast<const std::uint8_t*>(&x);
    ids.values.insert(ids.values.end(), p, p + 4);
  }
  s.arrays.push_back(ids);
  return s;
}

twc::EncoderOptions kgOptions()
{
  twc::EncoderOptions opt;
  opt.control = twc::RateControl::KGError;
  opt.kgError = 1.0;
  return opt;
}

/// The offset and size of the BLKS payload in a file.
std::pair<std::size_t, std::size_t> blocksSection(const std::vector<std::uint8_t>& file)
{
  std::size_t offset = twc::format::PreambleSize;
  while (offset + twc::format::SectionHeaderSize <= file.size())
  {
    const twc::SectionHeader h = twc::readSectionHeader(file.data() + offset);
    if (h.tag == twc::format::TagBlocks)
      return { offset + twc::format::SectionHeaderSize, static_cast<std::size_t>(h.size) };
    offset += twc::format::SectionHeaderSize + h.size;
  }
  return { 0, 0 };
}

} // namespace

TEST(Blocks, RoundTripThroughEncodeAndDecode)
{
  const twc::Sequence s = twoBlocks(16);
  s.validate();
  twc::EncoderOptions binary = kgOptions();
  binary.bandCoder = twc::BandCoder::Binary;
  // A block table makes a 3.0 file even for one segment (5.0 with the
  // grouped band coder, the default).
  EXPECT_EQ(twc::encode(s, binary).bytes[8], 3);
  const twc::EncodeResult r = twc::encode(s, kgOptions());
  EXPECT_EQ(r.bytes[8], twc::format::GroupedMajor);
  EXPECT_EQ(r.bytes[10], 0);
  EXPECT_NE(blocksSection(r.bytes).second, 0u);
  const twc::DecodeResult d = twc::decode(r.bytes.data(), r.bytes.size());
  ASSERT_EQ(d.sequence.blocks.size(), 2u);
  EXPECT_EQ(d.sequence.blocks, s.blocks);
  EXPECT_EQ(d.sequence.blocks[1].label(), "Element Blocks/core");
}

TEST(Blocks, WithoutATableFilesStayAsBefore)
{
  twc::Sequence s = twoBlocks(16);
  s.blocks.clear();
  twc::EncoderOptions opt = kgOptions();
  opt.bandCoder = twc::BandCoder::Binary;
  const twc::EncodeResult r = twc::encode(s, opt);
  EXPECT_EQ(r.bytes[8], 1); // one segment, no lossy array: 1.0
  EXPECT_EQ(blocksSection(r.bytes).second, 0u);
}

TEST(Blocks, DroppedArraysLeaveTheTable)
{
  twc::Sequence s = twoBlocks(16);
  twc::EncoderOptions opt = kgOptions();
  twc::FieldBound drop;
  drop.kind = twc::FieldBound::Kind::Drop;
  opt.fieldBounds.emplace_back("heat", drop);
  const twc::EncodeResult r = twc::encode(s, opt);
  const twc::DecodeResult d = twc::decode(r.bytes.data(), r.bytes.size());
  ASSERT_EQ(d.sequence.blocks.size(), 2u);
  ASSERT_EQ(d.sequence.blocks[0].arrays.size(), 1u);
  EXPECT_EQ(d.sequence.blocks[0].arrays[0].name, "ids");
}

TEST(Blocks, TheStreamEncoderWritesTheTable)
{
  const twc::Sequence s = twoBlocks(24);
  const std::string path =
    (std::filesystem::temp_directory_path() / ("twc_blocks_" + std::to_string(::getpid()) + ".twc")).string();
  twc::EncoderOptions opt;
  opt.control = twc::RateControl::Step;
  opt.step = 1e-3;
  opt.segmentFrames = 8;
  {
    twc::Sequence layout = s;
    layout.arrays[0].values.clear(); // the time-varying array described only
    twc::StreamEncoder encoder(path, layout, opt);
    encoder.addFrames(s);
    encoder.finish();
  }
  const twc::FileDecoder file(path);
  EXPECT_EQ(file.versionMajor(), twc::format::GroupedMajor);
  EXPECT_EQ(file.blocks(), s.blocks);
  EXPECT_EQ(file.numSegments(), 3u);
  std::filesystem::remove(path);
}

TEST(Blocks, RenumberingIsRefused)
{
  twc::EncoderOptions opt = kgOptions();
  opt.renumberPoints = true;
  EXPECT_THROW(twc::encode(twoBlocks(8), opt), twc::Error);
}

TEST(Blocks, BlocksThatDoNotCoverThePointsAreRefused)
{
  twc::Sequence s = twoBlocks(8);
  s.blocks[1].numPoints -= 1;
  EXPECT_THROW(s.validate(), twc::Error);
  s = twoBlocks(8);
  // A cell of block 1 that uses a point of block 0.
  s.cells.connectivity[s.cells.offsets[s.blocks[1].firstCell]] = 0;
  EXPECT_THROW(s.validate(), twc::Error);
}

TEST(Blocks, HostileTablesAreRefusedInWords)
{
  const twc::Sequence s = twoBlocks(8);
  std::vector<std::uint8_t> payload;
  writeBlocks(s.blocks, s.arrays, payload);
  EXPECT_EQ(twc::readBlocks(payload.data(), payload.size(), s.numPoints, s.cells), s.blocks);
  // Every truncation, and a byte more.
  for (std::size_t n = 0; n < payload.size(); ++n)
    EXPECT_THROW(twc::readBlocks(payload.data(), n, s.numPoints, s.cells), twc::Error) << n;
  std::vector<std::uint8_t> longer = payload;
  longer.push_back(0);
  EXPECT_THROW(twc::readBlocks(longer.data(), longer.size(), s.numPoints, s.cells), twc::Error);
  // Every byte changed: a table that reads must still be valid.
  for (std::size_t i = 0; i < payload.size(); ++i)
    for (std::uint8_t v : { std::uint8_t(0), std::uint8_t(0x7f), std::uint8_t(0xff) })
    {
      std::vector<std::uint8_t> bad = payload;
      bad[i] = v;
      try
      {
        const std::vector<twc::Block> b = twc::readBlocks(bad.data(), bad.size(), s.numPoints, s.cells);
        twc::validateBlocks(b, s.numPoints, s.cells);
      }
      catch (const twc::Error&)
      {
      }
    }
  // A huge count is refused before anything is allocated for it.
  const std::vector<std::uint8_t> huge = { 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0x7f };
  EXPECT_THROW(twc::readBlocks(huge.data(), huge.size(), s.numPoints, s.cells), twc::Error);
}

TEST(Blocks, AFileWithItsTableDamagedIsRefused)
{
  const twc::EncodeResult r = twc::encode(twoBlocks(16), kgOptions());
  const auto [offset, size] = blocksSection(r.bytes);
  ASSERT_GT(size, 0u);
  std::vector<std::uint8_t> bad = r.bytes;
  bad[offset + size / 2] ^= 0x55; // the CRC catches it
  EXPECT_THROW(twc::decode(bad.data(), bad.size()), twc::Error);
}

// ------------------------------------------------- composite datasets in pieces

namespace
{
twc::EncoderOptions maxErrorOptions(double bound)
{
  twc::EncoderOptions opt;
  opt.control = twc::RateControl::MaxError;
  opt.maxError = bound;
  return opt;
}

const twc::DataArray& arrayNamed(const twc::Sequence& s, const std::string& name)
{
  for (const twc::DataArray& a : s.arrays)
    if (a.name == name)
      return a;
  throw twc::Error("no array " + name);
}

double largestDifference(const twc::Sequence& a, std::size_t va, const twc::Sequence& b, std::size_t vb,
  std::size_t count)
{
  double m = 0;
  for (std::size_t t = 0; t < a.numFrames; ++t)
    for (std::size_t i = 0; i < count; ++i)
      for (int c = 0; c < 3; ++c)
        m = std::max(m, std::abs(a.coordinate(t, va + i, c) - b.coordinate(t, vb + i, c)));
  return m;
}
} // namespace

TEST(Blocks, SplitIntoPiecesEachLeafKeepsItsShareAndTheMergeIsTheDataset)
{
  // Three pieces in cell order (the skin's 50 triangles, then the core's 25
  // quads): the middle one holds cells of both leaves.
  const twc::Sequence s = twoBlocks(24);
  const std::size_t C = s.cells.numCells(), P = 3;
  ASSERT_EQ(C, 75u);
  std::vector<std::uint32_t> cellPiece(C);
  for (std::size_t c = 0; c < C; ++c)
    cellPiece[c] = c < 20 ? 0 : c < 60 ? 1 : 2;
  const twc::PieceSplit split = twc::splitPieces(s, cellPiece, P);
  ASSERT_EQ(split.pieces[1].blocks.size(), 2u);
  EXPECT_GT(split.pieces[1].blocks[0].numCells, 0u);
  EXPECT_GT(split.pieces[1].blocks[1].numCells, 0u);
  EXPECT_EQ(split.pieces[0].blocks[1].numPoints, 0u); // the first piece holds none of the core
  for (const twc::Sequence& p : split.pieces)
    EXPECT_NO_THROW(p.validate());

  const twc::EncoderOptions opt = maxErrorOptions(1e-3);
  const twc::EncodeResult r = twc::encodePieces(s, cellPiece, P, opt);
  EXPECT_EQ(r.bytes[8], twc::format::PiecesMajor);
  const twc::DecodeResult d = twc::decode(r.bytes.data(), r.bytes.size());
  // The piece map gives back the dataset: its table, cells, exact arrays.
  EXPECT_EQ(d.sequence.blocks, s.blocks);
  EXPECT_TRUE(d.sequence.cells == s.cells);
  ASSERT_EQ(d.sequence.arrays.size(), s.arrays.size());
  EXPECT_EQ(arrayNamed(d.sequence, "ids").values, arrayNamed(s, "ids").values);
  EXPECT_LE(largestDifference(d.sequence, 0, s, 0, s.numPoints), opt.maxError);

  // A share of the pieces: each leaf holds what those pieces have of it.
  const twc::FileDecoder share(r.bytes.data(), r.bytes.size(), 0, twc::PieceRange{ 1, 2 });
  const std::vector<twc::Block>& b = share.blocks();
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[0].path, s.blocks[0].path);
  const twc::DecodeResult part = share.decodeFrames(0, s.numFrames);
  EXPECT_NO_THROW(part.sequence.validate());
  EXPECT_EQ(b[1].numPoints, s.blocks[1].numPoints); // the core lies in pieces 1 and 2 only
  EXPECT_LT(b[0].numPoints, s.blocks[0].numPoints);
  EXPECT_EQ(part.sequence.blocks, b);
  // A rank past the pieces: the same tree, every leaf empty.
  const twc::FileDecoder none(r.bytes.data(), r.bytes.size(), 0, twc::PieceRange{ 3, 1 });
  ASSERT_EQ(none.blocks().size(), 2u);
  EXPECT_EQ(none.blocks()[1].path, s.blocks[1].path);
  EXPECT_EQ(none.blocks()[1].numPoints + none.blocks()[1].numCells, 0u);
  EXPECT_EQ(none.decodeFrames(0, s.numFrames).sequence.blocks, none.blocks());
}

TEST(Blocks, CompositePiecesThatCameAsPiecesJoinLeafByLeaf)
{
  // Two ranks' composites (as Exodus gives them on 2 ranks): each the two
  // leaves, the second rank's with fewer frames' worth of motion. Their
  // global ids repeat across leaves (a node shared by two blocks) and are
  // not used: the leaves are joined piece after piece.
  const twc::Sequence s = twoBlocks(24);
  const std::size_t C = s.cells.numCells();
  std::vector<std::uint32_t> cellPiece(C);
  for (std::size_t c = 0; c < C; ++c)
    cellPiece[c] = (c % 7) < 3 ? 0 : 1; // both pieces hold cells of both leaves
  twc::PieceSplit split = twc::splitPieces(s, cellPiece, 2);
  std::vector<twc::GivenPiece> given(2);
  for (std::size_t k = 0; k < 2; ++k)
  {
    given[k].sequence = split.pieces[k];
    for (std::size_t i = 0; i < given[k].sequence.numPoints; ++i)
      given[k].pointIds.push_back(i % 5); // repeated: would be refused as ids
  }
  const twc::EncoderOptions opt = maxErrorOptions(1e-3);
  std::string why;
  const twc::EncodeResult r = twc::encodeGivenPieces(given, opt, why);
  EXPECT_NE(why.find("composite"), std::string::npos) << why;
  const twc::FileDecoder file(r.bytes.data(), r.bytes.size());
  EXPECT_TRUE(file.globalPointIds().empty());
  const std::vector<twc::Block>& b = file.blocks();
  ASSERT_EQ(b.size(), 2u);
  const twc::Sequence& p0 = split.pieces[0];
  const twc::Sequence& p1 = split.pieces[1];
  EXPECT_EQ(b[0].numPoints, p0.blocks[0].numPoints + p1.blocks[0].numPoints);
  EXPECT_EQ(b[1].firstPoint, b[0].numPoints);
  EXPECT_EQ(b[1].numCells, p0.blocks[1].numCells + p1.blocks[1].numCells);
  const twc::DecodeResult d = file.decodeFrames(0, s.numFrames);
  EXPECT_NO_THROW(d.sequence.validate());
  EXPECT_EQ(d.sequence.blocks, b);
  // The core of piece 1 follows the core of piece 0, as each decodes alone.
  const twc::Sequence a = file.piece(0).decodeFrames(0, s.numFrames).sequence;
  const twc::Sequence c = file.piece(1).decodeFrames(0, s.numFrames).sequence;
  EXPECT_EQ(largestDifference(d.sequence, b[1].firstPoint, a, p0.blocks[1].firstPoint, p0.blocks[1].numPoints), 0.0);
  EXPECT_EQ(largestDifference(d.sequence, b[1].firstPoint + p0.blocks[1].numPoints, c, p1.blocks[1].firstPoint,
              p1.blocks[1].numPoints), 0.0);
  EXPECT_LE(largestDifference(c, 0, p1, 0, p1.numPoints), opt.maxError);
  // The exact cell array, leaf by leaf.
  std::vector<std::uint8_t> ids;
  for (std::size_t leaf = 0; leaf < 2; ++leaf)
    for (const twc::Sequence* p : { &p0, &p1 })
    {
      const twc::Block& k = p->blocks[leaf];
      const std::vector<std::uint8_t>& from = arrayNamed(*p, "ids").values;
      ids.insert(ids.end(), from.begin() + 4 * k.firstCell, from.begin() + 4 * (k.firstCell + k.numCells));
    }
  EXPECT_EQ(arrayNamed(d.sequence, "ids").values, ids);

  // Composite pieces beside a plain one are refused in words.
  given[1].sequence.blocks.clear();
  EXPECT_THROW(twc::encodeGivenPieces(given, opt, why), twc::Error);
}
