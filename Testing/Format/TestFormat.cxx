// SPDX-License-Identifier: BSD-3-Clause
// The .twc format: arithmetic coder, band coder, connectivity, container and
// the whole codec, including hostile input.
#include "twcBandCoder.h"
#include "twcCodec.h"
#include "twcConnectivityCoder.h"
#include "twcContainer.h"
#include "twcFormat.h"
#include "twcHeader.h"
#include "twcMemory.h"
#include "twcMetrics.h"
#include "twcQuantizer.h"
#include "twcRangeCoder.h"

#include <gtest/gtest.h>

#include <zlib.h>
#include <zstd.h>

#include <cmath>
#include <cstring>
#include <numeric>
#include <random>
#include <set>

namespace
{

/// A small deforming sheet: nx*ny points, triangles, T frames of a wave.
twc::Sequence makeSheet(std::size_t nx, std::size_t ny, std::size_t T,
  twc::ScalarKind scalar = twc::ScalarKind::Float32)
{
  twc::Sequence s;
  s.scalar = scalar;
  s.numPoints = nx * ny;
  s.numFrames = T;
  s.allocatePoints();
  for (std::size_t t = 0; t < T; ++t)
  {
    s.times.push_back(0.5 * t);
    for (std::size_t j = 0; j < ny; ++j)
    {
      for (std::size_t i = 0; i < nx; ++i)
      {
        const double x = double(i) / nx, y = double(j) / ny, ph = 0.15 * t;
        const double p[3] = { x + 0.05 * std::sin(3 * y + ph), y,
          0.2 * std::sin(6 * x + ph) * std::cos(4 * y - 0.5 * ph) };
        for (int c = 0; c < 3; ++c)
        {
          const std::size_t k = (t * s.numPoints + j * nx + i) * 3 + c;
          if (scalar == twc::ScalarKind::Float32)
            s.points32[k] = static_cast<float>(p[c]);
          else
            s.points64[k] = p[c];
        }
      }
    }
  }
  for (std::size_t j = 0; j + 1 < ny; ++j)
  {
    for (std::size_t i = 0; i + 1 < nx; ++i)
    {
      const std::int64_t a = j * nx + i, b = a + 1, c = a + nx, d = c + 1;
      for (auto tri : { std::array<std::int64_t, 3>{ a, b, d }, std::array<std::int64_t, 3>{ a, d, c } })
      {
        s.cells.types.push_back(5);
        s.cells.connectivity.insert(s.cells.connectivity.end(), tri.begin(), tri.end());
        s.cells.offsets.push_back(static_cast<std::int64_t>(s.cells.connectivity.size()));
      }
    }
  }
  return s;
}

std::vector<std::int32_t> roundTripBand(const std::vector<std::int32_t>& q, const twc::BandView& v,
  bool differential, std::size_t* bytes = nullptr)
{
  std::vector<std::uint8_t> out;
  twc::encodeBand(q.data(), v, differential, out);
  if (bytes)
  {
    *bytes = out.size();
  }
  std::vector<std::int32_t> back(q.size(), 12345);
  twc::decodeBand(out.data(), out.size(), v, differential, back.data());
  return back;
}

/// Adds a static cell array (int32), a static point array (float64) and a
/// time-varying point vector (float32) to s.
void addArrays(twc::Sequence& s)
{
  twc::DataArray material{ "material", twc::DataArray::Association::Cell, 6, 1, false, {} };
  for (std::size_t c = 0; c < s.cells.numCells(); ++c)
  {
    const std::int32_t v = static_cast<std::int32_t>(c % 3) - 1;
    const auto* b = reinterpret_cast<const std::uint8_t*>(&v);
    material.values.insert(material.values.end(), b, b + 4);
  }
  twc::DataArray id{ "GlobalNodeId", twc::DataArray::Association::Point, 11, 1, false, {} };
  for (std::size_t v = 0; v < s.numPoints; ++v)
  {
    const double x = 1000.0 + static_cast<double>(v);
    const auto* b = reinterpret_cast<const std::uint8_t*>(&x);
    id.values.insert(id.values.end(), b, b + 8);
  }
  twc::DataArray vel{ "velocity", twc::DataArray::Association::Point, 10, 3, true, {} };
  for (std::size_t t = 0; t < s.numFrames; ++t)
    for (std::size_t v = 0; v < s.numPoints; ++v)
      for (int c = 0; c < 3; ++c)
      {
        const float x = static_cast<float>(std::sin(0.1 * t + v) * (c + 1));
        const auto* b = reinterpret_cast<const std::uint8_t*>(&x);
        vel.values.insert(vel.values.end(), b, b + 4);
      }
  s.arrays = { material, id, vel };
}

} // namespace

TEST(Arrays, SurviveExactlyAndFollowReducedFrameRates)
{
  twc::Sequence s = makeSheet(9, 8, 20);
  addArrays(s);
  twc::EncoderOptions opt;
  opt.kgError = 1;
  opt.control = twc::RateControl::KGError;
  opt.levels = 2;
  const twc::EncodeResult r = twc::encode(s, opt);
  const twc::DecodeResult d = twc::decode(r.bytes.data(), r.bytes.size());
  ASSERT_EQ(d.sequence.arrays.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i)
  {
    EXPECT_EQ(d.sequence.arrays[i].name, s.arrays[i].name);
    EXPECT_EQ(d.sequence.arrays[i].association, s.arrays[i].association);
    EXPECT_EQ(d.sequence.arrays[i].vtkType, s.arrays[i].vtkType);
    EXPECT_EQ(d.sequence.arrays[i].components, s.arrays[i].components);
    EXPECT_EQ(d.sequence.arrays[i].timeVarying, s.arrays[i].timeVarying);
    EXPECT_EQ(d.sequence.arrays[i].values, s.arrays[i].values) << s.arrays[i].name;
  }
  // At half the frame rate the time-varying array keeps frames 0, 2, 4...
  twc::DecoderOptions half;
  half.detailLevels = 1;
  const twc::DecodeResult h = twc::decode(r.bytes.data(), r.bytes.size(), half);
  ASSERT_EQ(h.sequence.numFrames, 10u);
  const std::size_t fb = 12 * s.numPoints;
  const std::vector<std::uint8_t>& v = h.sequence.arrays[2].values;
  ASSERT_EQ(v.size(), 10 * fb);
  for (std::size_t m = 0; m < 10; ++m)
    EXPECT_TRUE(std::equal(v.begin() + m * fb, v.begin() + (m + 1) * fb,
      s.arrays[2].values.begin() + 2 * m * fb));
  EXPECT_NO_THROW(h.sequence.validate());
  const twc::FileInfo info = twc::inspect(r.bytes.data(), r.bytes.size());
  ASSERT_EQ(info.arrays.size(), 3u);
  EXPECT_EQ(info.arrays[2].name, "velocity");
  EXPECT_TRUE(info.arrays[2].values.empty());
}

TEST(Arrays, WrongSizesAndTypesAreRefused)
{
  twc::Sequence s = makeSheet(5, 5, 4);
  addArrays(s);
  s.arrays[1].values.pop_back();
  twc::EncoderOptions opt;
  EXPECT_THROW(twc::encode(s, opt), twc::Error);
  addArrays(s);
  s.arrays[0].vtkType = 13; // VTK_STRING
  EXPECT_THROW(twc::encode(s, opt), twc::Error);
}

TEST(RangeCoder, RoundTripsSkewedAndDirectBits)
{
  std::mt19937 rng(7);
  for (double p1 : { 0.0, 0.001, 0.05, 0.5, 0.9, 0.9999, 1.0 })
  {
    std::bernoulli_distribution bit(p1);
    std::vector<int> bits(20000);
    for (int& b : bits)
      b = bit(rng);
    std::vector<std::uint8_t> out;
    {
      twc::RangeEncoder enc(out);
      twc::BitModel m[4];
      for (std::size_t i = 0; i < bits.size(); ++i)
      {
        if (i % 7 == 3)
          enc.encodeDirect(bits[i]);
        else
          enc.encode(m[i % 4], bits[i]);
      }
      enc.finish();
    }
    twc::RangeDecoder dec(out.data(), out.size());
    twc::BitModel m[4];
    for (std::size_t i = 0; i < bits.size(); ++i)
    {
      const int b = i % 7 == 3 ? dec.decodeDirect() : dec.decode(m[i % 4]);
      ASSERT_EQ(b, bits[i]) << "p1=" << p1 << " i=" << i;
    }
    EXPECT_FALSE(dec.overrun());
    // A constant stream costs little: the models adapt to near-certainty.
    if (p1 == 0.0 || p1 == 1.0)
    {
      EXPECT_LT(out.size(), 20000 / 7 / 8 + 200u);
    }
  }
}

TEST(BandCoder, ExactRoundTripsOnRandomAndAdversarialInput)
{
  const twc::BandView v{ 9, 101 };
  std::mt19937 rng(11);
  std::vector<std::vector<std::int32_t>> cases;
  {
    std::vector<std::int32_t> q(v.size(), 0);
    cases.push_back(q); // all zeros
    q[v.size() / 2] = twc::MaxQuantizedMagnitude; // one huge value
    cases.push_back(q);
    q[v.size() / 2 + 1] = -twc::MaxQuantizedMagnitude; // the largest difference of all
    cases.push_back(q);
    for (std::size_t i = 0; i < q.size(); ++i) // alternating signs
      q[i] = (i % 2 ? 1 : -1) * static_cast<std::int32_t>(1 + i % 5);
    cases.push_back(q);
    for (std::size_t i = 0; i < q.size(); ++i) // long runs
      q[i] = static_cast<std::int32_t>((i / 500) % 3) - 1;
    cases.push_back(q);
    std::geometric_distribution<int> geo(0.3); // Laplacian-like
    for (auto& x : q)
      x = geo(rng) * (rng() % 2 ? 1 : -1);
    cases.push_back(q);
    std::uniform_int_distribution<std::int32_t> any(-twc::MaxQuantizedMagnitude, twc::MaxQuantizedMagnitude);
    for (auto& x : q)
      x = any(rng);
    cases.push_back(q);
  }
  for (std::size_t k = 0; k < cases.size(); ++k)
  {
    for (bool differential : { false, true })
    {
      EXPECT_EQ(roundTripBand(cases[k], v, differential), cases[k])
        << "case " << k << " differential " << differential;
    }
  }
}

TEST(BandCoder, CostsNoMoreThanTheZerothOrderEntropyOnIidData)
{
  // On memoryless data contexts cannot help; the adaptive coder must still
  // come within a few percent of the entropy (the models' learning cost).
  const twc::BandView v{ 20, 2000 };
  std::mt19937 rng(5);
  std::geometric_distribution<int> geo(0.4);
  std::vector<std::int32_t> q(v.size());
  for (auto& x : q)
    x = geo(rng) * (rng() % 2 ? 1 : -1);
  std::size_t bytes = 0;
  roundTripBand(q, v, false, &bytes);
  const double entropy = twc::zerothOrderEntropyBits(q.data(), v, false);
  EXPECT_LT(8.0 * bytes, 1.03 * entropy);
  EXPECT_GT(8.0 * bytes, 0.97 * entropy);
}

TEST(BandCoder, RejectsTruncatedStreams)
{
  const twc::BandView v{ 4, 300 };
  std::mt19937 rng(3);
  std::geometric_distribution<int> geo(0.2);
  std::vector<std::int32_t> q(v.size());
  for (auto& x : q)
    x = geo(rng);
  std::vector<std::uint8_t> out;
  twc::encodeBand(q.data(), v, false, out);
  std::vector<std::int32_t> back(q.size());
  int rejected = 0;
  for (std::size_t n = 0; n + 8 < out.size(); ++n) // the last bytes may be padding
  {
    try
    {
      twc::decodeBand(out.data(), n, v, false, back.data());
    }
    catch (const twc::Error&)
    {
      ++rejected;
    }
  }
  EXPECT_EQ(rejected, static_cast<int>(out.size()) - 8);
}

TEST(BandCoder, RefusesAbsurdSymbolCounts)
{
  // Three bytes of flags and two of stream cannot hold 10^9 coded values.
  const std::uint8_t tiny[] = { 1, 1, 1, 0, 0 };
  std::vector<std::int32_t> q(1);
  EXPECT_THROW(twc::decodeBand(tiny, sizeof tiny, twc::BandView{ 1000, 1000000 }, false, q.data()),
    twc::Error);
}

TEST(Connectivity, RoundTripsMixedCellsExactly)
{
  twc::CellArray cells;
  std::mt19937 rng(2);
  const std::uint8_t types[] = { 5, 9, 7, 10, 12, 13, 14, 3, 1 };
  const int sizes[] = { 3, 4, 6, 4, 8, 6, 5, 2, 1 };
  for (int c = 0; c < 500; ++c)
  {
    const int k = c % 9;
    cells.types.push_back(types[k]);
    for (int i = 0; i < sizes[k]; ++i)
      cells.connectivity.push_back(static_cast<std::int64_t>(rng() % 1000));
    cells.offsets.push_back(static_cast<std::int64_t>(cells.connectivity.size()));
  }
  for (auto coder : { twc::format::ConnectivityCoder::Zstd, twc::format::ConnectivityCoder::Cells })
  {
    std::vector<std::uint8_t> out;
    twc::encodeConnectivity(cells, 1000, out, &coder);
    EXPECT_EQ(out[0], static_cast<std::uint8_t>(coder));
    EXPECT_EQ(twc::decodeConnectivity(out.data(), out.size(), 1000), cells);
    EXPECT_THROW(twc::decodeConnectivity(out.data(), out.size(), 999), twc::Error);
    for (std::size_t n = 0; n < out.size(); ++n)
    {
      EXPECT_THROW(twc::decodeConnectivity(out.data(), n, 1000), twc::Error) << n;
    }
  }
  // Volume cells: the valence coder does not apply, and asking for it says so.
  std::vector<std::uint8_t> out;
  const auto valence = twc::format::ConnectivityCoder::Valence;
  EXPECT_THROW(twc::encodeConnectivity(cells, 1000, out, &valence), twc::Error);
  // Left to choose, the encoder keeps the smallest stream that applies.
  out.clear();
  const twc::ConnectivityChoice c = twc::encodeConnectivity(cells, 1000, out);
  EXPECT_EQ(c.valenceBytes, 0u);
  EXPECT_EQ(c.bytes, std::min(c.cellBytes, c.zstdBytes));
  EXPECT_EQ(twc::decodeConnectivity(out.data(), out.size(), 1000), cells);
}

namespace
{
void putVarint(std::vector<std::uint8_t>& out, std::uint64_t v)
{
  for (; v >= 0x80; v >>= 7)
    out.push_back(static_cast<std::uint8_t>(v | 0x80));
  out.push_back(static_cast<std::uint8_t>(v));
}

/// A CONN payload of the zstd coder (docs/FORMAT.md) with the given raw streams.
std::vector<std::uint8_t> zstdConnectivity(std::uint64_t numCells, std::uint64_t numIds,
  const std::vector<std::uint8_t>& raw)
{
  std::vector<std::uint8_t> out{ 0 };
  putVarint(out, numCells);
  putVarint(out, numIds);
  putVarint(out, raw.size());
  std::vector<std::uint8_t> z(ZSTD_compressBound(raw.size()));
  z.resize(ZSTD_compress(z.data(), z.size(), raw.data(), raw.size(), 1));
  out.insert(out.end(), z.begin(), z.end());
  return out;
}
} // namespace

TEST(Connectivity, ZstdIdDifferencesThatWouldOverflowAreRejected)
{
  // One line whose two ids are the zigzag differences +2^63-1 and +2^63-1:
  // summed in int64 they overflow (undefined behaviour, caught by UBSan),
  // and neither is a point of a 10-point mesh.
  std::vector<std::uint8_t> raw{ 3 /* VTK_LINE */, 2 };
  putVarint(raw, ~std::uint64_t(0) - 1);
  putVarint(raw, ~std::uint64_t(0) - 1);
  const std::vector<std::uint8_t> conn = zstdConnectivity(1, 2, raw);
  try
  {
    twc::decodeConnectivity(conn.data(), conn.size(), 10);
    FAIL() << "a hostile id difference was accepted";
  }
  catch (const twc::Error& e)
  {
    EXPECT_NE(std::string(e.what()).find("point that does not exist"), std::string::npos) << e.what();
  }
  // A difference that steps below 0 is refused the same way.
  raw = { 3, 2, 2 /* +1 */, 5 /* -3 */ };
  const std::vector<std::uint8_t> below = zstdConnectivity(1, 2, raw);
  EXPECT_THROW(twc::decodeConnectivity(below.data(), below.size(), 10), twc::Error);
  // And a valid one still decodes.
  raw = { 3, 2, 2 /* +1 */, 6 /* +3 */ };
  const std::vector<std::uint8_t> good = zstdConnectivity(1, 2, raw);
  const twc::CellArray cells = twc::decodeConnectivity(good.data(), good.size(), 10);
  ASSERT_EQ(cells.connectivity.size(), 2u);
  EXPECT_EQ(cells.connectivity[0], 1);
  EXPECT_EQ(cells.connectivity[1], 4);
}

TEST(Header, TimesThatDoNotIncreaseAreRejected)
{
  const auto bytesOf = [](std::vector<double> t) {
    std::vector<std::uint8_t> out(8 * t.size());
    std::memcpy(out.data(), t.data(), out.size());
    return out;
  };
  const std::vector<std::uint8_t> good = bytesOf({ 0, 0.5, 2 });
  EXPECT_EQ(twc::readTimes(good.data(), good.size(), 3)[2], 2.0);
  for (const auto& bad : { bytesOf({ 0, 0.5, 0.5 }), bytesOf({ 0, 1, 0.5 }),
         bytesOf({ 0, std::nan(""), 2 }), bytesOf({ 0, 1, HUGE_VAL }) })
  {
    EXPECT_THROW(twc::readTimes(bad.data(), bad.size(), 3), twc::Error);
  }
}

TEST(Memory, BudgetRefusesInWordsBeforeAllocating)
{
  EXPECT_EQ(twc::parseByteSize("4G"), 4ull << 30);
  EXPECT_EQ(twc::parseByteSize("512M"), 512ull << 20);
  EXPECT_EQ(twc::parseByteSize("1.5KiB"), 1536u);
  EXPECT_EQ(twc::parseByteSize("1000"), 1000u);
  EXPECT_THROW(twc::parseByteSize("lots"), twc::Error);
  EXPECT_THROW(twc::parseByteSize("-1G"), twc::Error);
  EXPECT_THROW(twc::parseByteSize("3X"), twc::Error);
  EXPECT_GT(twc::availableMemory(), 0u);
  EXPECT_NO_THROW(twc::checkAllocation(1000, "Decoding", 1000));
  try
  {
    twc::checkAllocation(3.0 * (1ull << 30), "Decoding this file", 1ull << 30, "7 points");
    FAIL() << "3 GiB passed a 1 GiB budget";
  }
  catch (const twc::Error& e)
  {
    const std::string m = e.what();
    EXPECT_NE(m.find("the file claims 7 points"), std::string::npos) << m;
    EXPECT_NE(m.find("needs 3 GiB, more than the 1 GiB"), std::string::npos) << m;
  }
  // A whole file whose header claims more than the budget: refused by decode.
  const twc::Sequence seq = [] {
    twc::Sequence s;
    s.numPoints = 1000;
    s.numFrames = 8;
    s.allocatePoints();
    for (std::size_t i = 0; i < s.points32.size(); ++i)
      s.points32[i] = static_cast<float>(std::sin(0.01 * static_cast<double>(i)));
    for (int t = 0; t < 8; ++t)
      s.times.push_back(t);
    return s;
  }();
  twc::EncoderOptions opt;
  opt.control = twc::RateControl::Step;
  opt.step = 0.01;
  const twc::EncodeResult r = twc::encode(seq, opt);
  twc::DecoderOptions small;
  small.maxMemory = 100000; // the coordinates alone take 8 frames x 3000 x 12 bytes
  EXPECT_THROW(twc::decode(r.bytes.data(), r.bytes.size(), small), twc::Error);
  small.maxMemory = 10000000;
  EXPECT_EQ(twc::decode(r.bytes.data(), r.bytes.size(), small).sequence.numFrames, 8u);
}

TEST(Codec, DecodesExactlyTheQuantizedCoefficients)
{
  // The decoded coordinates must equal, bit for bit, the inverse transform of
  // the dequantized indices computed here without the file.
  for (auto scalar : { twc::ScalarKind::Float32, twc::ScalarKind::Float64 })
  {
    const twc::Sequence s = makeSheet(13, 11, 37, scalar);
    twc::EncoderOptions opt;
    opt.control = twc::RateControl::Step;
    opt.step = 2e-3;
    opt.levels = 3;
    const twc::EncodeResult r = twc::encode(s, opt);
    const twc::DecodeResult d = twc::decode(r.bytes.data(), r.bytes.size());
    ASSERT_EQ(d.sequence.numFrames, s.numFrames);
    EXPECT_EQ(d.sequence.times, s.times);
    EXPECT_EQ(d.sequence.cells, s.cells);

    auto check = [&](auto real) {
      using Real = decltype(real);
      std::vector<Real> c = twc::pointsOf<Real>(s);
      twc::forwardTransform(c.data(), s.numFrames, s.valuesPerFrame(), opt.scheme, opt.levels);
      const twc::SubbandLayout layout(s.numFrames, opt.levels);
      std::vector<std::int32_t> q(c.size());
      for (int b = 0; b < layout.numBands(); ++b)
      {
        const std::size_t first = layout.begin[b] * s.valuesPerFrame();
        const std::size_t n = layout.count[b] * s.valuesPerFrame();
        ASSERT_TRUE(twc::quantize(c.data() + first, n, r.header.quantizers[b].data(), q.data() + first));
        twc::dequantize(q.data() + first, n, r.header.quantizers[b].data(), c.data() + first);
      }
      twc::inverseTransform(c.data(), s.numFrames, s.valuesPerFrame(), opt.scheme, opt.levels);
      EXPECT_EQ(0, std::memcmp(c.data(), twc::pointsOf<Real>(d.sequence).data(), c.size() * sizeof(Real)));
    };
    if (scalar == twc::ScalarKind::Float32)
      check(float());
    else
      check(double());
  }
}

TEST(Codec, MeshCodingBeatsThePapersCodingAndBothRoundTrip)
{
  const twc::Sequence s = makeSheet(40, 30, 64);
  double kg[2];
  for (int paper = 0; paper < 2; ++paper)
  {
    twc::EncoderOptions opt;
    opt.rate = 2;
    opt.paperCoding = paper == 1;
    opt.bandCoder = twc::BandCoder::Binary; // a 1.0 file: its bands are top-level sections
    const twc::EncodeResult r = twc::encode(s, opt);
    const twc::Section band0 = twc::parseContainer(r.bytes.data(), r.bytes.size())[3];
    EXPECT_EQ(band0.data[1], paper ? 0 : 1); // the coding named in the band
    const twc::DecodeResult d = twc::decode(r.bytes.data(), r.bytes.size());
    kg[paper] = twc::compareSequences(s, d.sequence).kgError;
  }
  EXPECT_LT(kg[0], 0.8 * kg[1]);
}

TEST(Codec, RenumberingKeepsTheMeshAndItsMotion)
{
  // A sheet whose points are numbered at random: keeping those ids is
  // costly, so the valence coder drops them when allowed.
  twc::Sequence s = makeSheet(30, 20, 16);
  {
    std::vector<std::int64_t> newId(s.numPoints);
    std::iota(newId.begin(), newId.end(), 0);
    std::shuffle(newId.begin(), newId.end(), std::mt19937(4));
    const std::vector<float> old = s.points32;
    for (std::size_t t = 0; t < s.numFrames; ++t)
      for (std::size_t v = 0; v < s.numPoints; ++v)
        for (int c = 0; c < 3; ++c)
          s.points32[(t * s.numPoints + newId[v]) * 3 + c] = old[(t * s.numPoints + v) * 3 + c];
    for (auto& id : s.cells.connectivity)
      id = newId[id];
  }
  twc::EncoderOptions opt;
  opt.control = twc::RateControl::Step;
  opt.step = 1e-4;
  const twc::EncodeResult kept = twc::encode(s, opt);
  opt.renumberPoints = true;
  const twc::EncodeResult r = twc::encode(s, opt);
  ASSERT_EQ(r.pointOrder.size(), s.numPoints);
  EXPECT_LT(r.bytes.size(), kept.bytes.size()); // the permutation is not paid for
  const twc::DecodeResult d = twc::decode(r.bytes.data(), r.bytes.size());
  EXPECT_TRUE(d.renumbered);
  EXPECT_FALSE(twc::decode(kept.bytes.data(), kept.bytes.size()).renumbered);
  // Decoded point i is original point pointOrder[i], within the step.
  double worst = 0;
  for (std::size_t t = 0; t < s.numFrames; ++t)
    for (std::size_t i = 0; i < s.numPoints; ++i)
      for (int c = 0; c < 3; ++c)
        worst = std::max(worst, std::abs(d.sequence.coordinate(t, i, c) -
                                  s.coordinate(t, static_cast<std::size_t>(r.pointOrder[i]), c)));
  EXPECT_LT(worst, 5e-4);
  // The same cells, in original ids, each with its orientation.
  auto canonical = [](std::vector<std::int64_t> c) {
    std::rotate(c.begin(), std::min_element(c.begin(), c.end()), c.end());
    return c;
  };
  std::multiset<std::vector<std::int64_t>> original, decoded;
  for (std::size_t c = 0; c < s.cells.numCells(); ++c)
  {
    original.insert(canonical({ s.cells.connectivity.begin() + s.cells.offsets[c],
      s.cells.connectivity.begin() + s.cells.offsets[c + 1] }));
    std::vector<std::int64_t> cell;
    for (auto k = d.sequence.cells.offsets[c]; k < d.sequence.cells.offsets[c + 1]; ++k)
      cell.push_back(r.pointOrder[static_cast<std::size_t>(d.sequence.cells.connectivity[k])]);
    decoded.insert(canonical(cell));
  }
  EXPECT_EQ(original, decoded);
}

TEST(Codec, MeetsTheRateTarget)
{
  const twc::Sequence s = makeSheet(40, 30, 64);
  for (double rate : { 1.0, 3.0, 8.0 })
  {
    twc::EncoderOptions opt;
    opt.rate = rate;
    opt.allocation = rate == 3.0 ? twc::Allocation::Uniform : twc::Allocation::Model;
    const twc::EncodeResult r = twc::encode(s, opt);
    EXPECT_NEAR(r.bitsPerVertexPerFrame(), rate, 0.02 * rate) << rate;
    const twc::DecodeResult d = twc::decode(r.bytes.data(), r.bytes.size());
    const double kg = twc::compareSequences(s, d.sequence).kgError;
    EXPECT_GT(kg, 0.0);
    EXPECT_LT(kg, 20.0 / rate); // more bits, less error (loose, data-independent bound)
  }
  twc::EncoderOptions tooLow;
  tooLow.rate = 0.01; // less than the connectivity alone
  EXPECT_THROW(twc::encode(s, tooLow), twc::Error);
}

TEST(Codec, MeetsKGErrorAndMaxErrorTargets)
{
  const twc::Sequence s = makeSheet(40, 30, 64);
  for (twc::Allocation al : { twc::Allocation::Model, twc::Allocation::Uniform })
  {
    for (double kg : { 0.2, 1.0, 5.0 })
    {
      twc::EncoderOptions opt;
      opt.allocation = al;
      opt.control = twc::RateControl::KGError;
      opt.kgError = kg;
      const twc::EncodeResult r = twc::encode(s, opt);
      const twc::DecodeResult d = twc::decode(r.bytes.data(), r.bytes.size());
      EXPECT_NEAR(twc::compareSequences(s, d.sequence).kgError, kg, 0.01 * kg) << kg;
    }
    double previousRate = 0;
    for (double bound : { 1e-2, 1e-3, 1e-4 })
    {
      twc::EncoderOptions opt;
      opt.allocation = al;
      opt.control = twc::RateControl::MaxError;
      opt.maxError = bound;
      const twc::EncodeResult r = twc::encode(s, opt);
      const twc::DecodeResult d = twc::decode(r.bytes.data(), r.bytes.size());
      const double err = twc::compareSequences(s, d.sequence).maxError;
      EXPECT_LE(err, bound); // guaranteed
      EXPECT_GT(err, 0.5 * bound); // and not wastefully tighter
      EXPECT_GT(r.bitsPerVertexPerFrame(), previousRate); // tighter costs more
      previousRate = r.bitsPerVertexPerFrame();
    }
  }
}

TEST(Codec, ChoosesLevelsAutomatically)
{
  const twc::Sequence s = makeSheet(30, 30, 100);
  twc::EncoderOptions opt;
  opt.rate = 2;
  opt.autoLevels = true;
  const twc::EncodeResult r = twc::encode(s, opt);
  EXPECT_GE(r.header.levels, 1);
  EXPECT_LE(r.header.levels, twc::maxLevels(100));
  EXPECT_NEAR(r.bitsPerVertexPerFrame(), 2.0, 0.02 * 2);
}

TEST(Codec, HandlesOneFrameTwoFramesAndOddLengths)
{
  for (std::size_t T : { 1, 2, 3, 17 })
  {
    const twc::Sequence s = makeSheet(6, 5, T);
    twc::EncoderOptions opt;
    opt.control = twc::RateControl::Step;
    opt.step = 1e-4;
    const twc::EncodeResult r = twc::encode(s, opt);
    const twc::DecodeResult d = twc::decode(r.bytes.data(), r.bytes.size());
    const twc::ErrorStats e = twc::compareSequences(s, d.sequence);
    EXPECT_EQ(d.sequence.numFrames, T);
    EXPECT_LT(e.maxError, 5e-4) << "T=" << T;
  }
}

TEST(Codec, DecodesAtReducedFrameRates)
{
  const twc::Sequence s = makeSheet(20, 20, 50);
  twc::EncoderOptions opt;
  opt.control = twc::RateControl::Step;
  opt.step = 1e-4;
  opt.levels = 3;
  const twc::EncodeResult r = twc::encode(s, opt);
  for (int k = 0; k <= 3; ++k)
  {
    twc::DecoderOptions dopt;
    dopt.detailLevels = k;
    const twc::DecodeResult d = twc::decode(r.bytes.data(), r.bytes.size(), dopt);
    const std::size_t expected = (50 + (1u << (3 - k)) - 1) >> (3 - k);
    ASSERT_EQ(d.sequence.numFrames, expected) << k;
    for (std::size_t m = 0; m < expected; ++m)
    {
      ASSERT_EQ(d.originalFrames[m], m << (3 - k));
      ASSERT_EQ(d.sequence.times[m], s.times[m << (3 - k)]);
    }
    // The smooth wave is well approximated by its low-pass frames.
    EXPECT_LT(twc::compareSequences(s, d.sequence, d.originalFrames).kgError, k == 3 ? 0.1 : 10.0);
  }
  twc::DecoderOptions tooMany;
  tooMany.detailLevels = 4;
  EXPECT_THROW(twc::decode(r.bytes.data(), r.bytes.size(), tooMany), twc::Error);
}

TEST(Codec, RejectsBadSequences)
{
  twc::Sequence s = makeSheet(5, 5, 4);
  s.points32[7] = std::nanf("");
  twc::EncoderOptions opt;
  EXPECT_THROW(twc::encode(s, opt), twc::Error);
  s.points32[7] = INFINITY;
  EXPECT_THROW(twc::encode(s, opt), twc::Error);
  twc::Sequence empty;
  EXPECT_THROW(twc::encode(empty, opt), twc::Error);
  twc::Sequence tooManyLevels = makeSheet(5, 5, 4);
  opt.levels = 3;
  EXPECT_THROW(twc::encode(tooManyLevels, opt), twc::Error);
}

/// Recomputes the CRC of section s (over its tag, size and payload).
void fixCrc(std::vector<std::uint8_t>& b, const twc::Section& s)
{
  uLong crc = crc32(0, b.data() + s.offset - 16, 12);
  crc = crc32(crc, b.data() + s.offset, static_cast<uInt>(s.size));
  for (int i = 0; i < 4; ++i)
    b[s.offset - 4 + i] = static_cast<std::uint8_t>(crc >> (8 * i));
}

class CorruptFile : public ::testing::Test
{
protected:
  void SetUp() override
  {
    twc::EncoderOptions opt;
    opt.control = twc::RateControl::Step;
    opt.step = 1e-3;
    twc::Sequence s = makeSheet(8, 7, 12);
    addArrays(s);
    Bytes = twc::encode(s, opt).bytes;
  }
  std::vector<std::uint8_t> Bytes;
};

TEST_F(CorruptFile, EveryTruncationIsRejected)
{
  for (std::size_t n = 0; n < Bytes.size(); ++n)
  {
    EXPECT_THROW(twc::decode(Bytes.data(), n), twc::Error) << "prefix of " << n << " bytes";
  }
}

TEST_F(CorruptFile, TrailingGarbageIsRejected)
{
  std::vector<std::uint8_t> b = Bytes;
  b.push_back(0);
  EXPECT_THROW(twc::decode(b.data(), b.size()), twc::Error);
}

TEST_F(CorruptFile, EveryBitFlipIsRejected)
{
  std::vector<std::uint8_t> b = Bytes;
  for (std::size_t i = 0; i < b.size(); ++i)
  {
    for (int bit = 0; bit < 8; ++bit)
    {
      b[i] ^= static_cast<std::uint8_t>(1u << bit);
      EXPECT_THROW(twc::decode(b.data(), b.size()), twc::Error) << "byte " << i << " bit " << bit;
      b[i] = Bytes[i];
    }
  }
}

TEST_F(CorruptFile, DamageBehindAValidChecksumNeverCrashes)
{
  // Mutate payload bytes and recompute the section CRC, as a fuzzer that
  // knows the container would: the decoder must answer with twc::Error or a
  // sequence, never crash, hang or allocate absurdly.
  const std::vector<twc::Section> sections = twc::parseContainer(Bytes.data(), Bytes.size());
  std::mt19937 rng(99);
  int decoded = 0, rejected = 0;
  for (int trial = 0; trial < 400; ++trial)
  {
    std::vector<std::uint8_t> b = Bytes;
    const twc::Section& s = sections[rng() % sections.size()];
    if (s.size == 0)
      continue;
    for (int k = 0; k < 1 + static_cast<int>(rng() % 3); ++k)
      b[s.offset + rng() % s.size] ^= static_cast<std::uint8_t>(1 + rng() % 255);
    fixCrc(b, s);
    try
    {
      twc::decode(b.data(), b.size());
      ++decoded;
    }
    catch (const twc::Error&)
    {
      ++rejected;
    }
  }
  EXPECT_GT(rejected, 0);
}

TEST_F(CorruptFile, AbsurdHeaderSizesAreRefusedBeforeAllocating)
{
  // Rewrite the point count as 2^31 with a valid CRC: the subbands cannot
  // hold that many values, and the decoder must say so instead of trying.
  std::vector<std::uint8_t> b = Bytes;
  const twc::Section head = twc::parseContainer(b.data(), b.size())[0];
  const std::uint64_t huge = std::uint64_t(1) << 31;
  for (int i = 0; i < 8; ++i)
    b[head.offset + 4 + i] = static_cast<std::uint8_t>(huge >> (8 * i));
  fixCrc(b, head);
  EXPECT_THROW(twc::decode(b.data(), b.size()), twc::Error);
}

TEST(Container, RejectsOtherFilesAndVersions)
{
  const std::uint8_t text[] = "solid ascii stl file, not twc";
  EXPECT_THROW(twc::parseContainer(text, sizeof text), twc::Error);
  std::vector<std::uint8_t> b;
  twc::writePreamble(b);
  b[8] = 6; // major version 6 (5.0 is read since the grouped band coder), with a valid checksum
  const std::uint32_t crc = static_cast<std::uint32_t>(crc32(0, b.data(), 12));
  for (int i = 0; i < 4; ++i)
    b[12 + i] = static_cast<std::uint8_t>(crc >> (8 * i));
  twc::appendEnd(b);
  try
  {
    twc::parseContainer(b.data(), b.size());
    FAIL() << "version 6 accepted";
  }
  catch (const twc::Error& e)
  {
    EXPECT_NE(std::string(e.what()).find("version 6"), std::string::npos) << e.what();
  }
}
