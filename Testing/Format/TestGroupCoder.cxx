// SPDX-License-Identifier: BSD-3-Clause
// The grouped band coder (format 5.0, twcGroupCoder.h): exact round trips
// of any indices, damaged streams refused in words, and the same quality as
// the binary coder at a rate.
#include "twcBandCoder.h"
#include "twcCodec.h"
#include "twcCodingOrder.h"
#include "twcFormat.h"
#include "twcGroupCoder.h"
#include "twcMeshPrediction.h"
#include "twcMetrics.h"
#include "twcQuantizer.h"
#include "twcTestSheet.h"

#include <gtest/gtest.h>

#include <random>

namespace
{

using twc::test::makeSheet;

/// Indices of a band as the transform leaves them: mostly zero, runs of
/// small values, now and then a large one, some of them at the format's
/// limits; coordinate `silent` all zero.
std::vector<std::int32_t> someIndices(const twc::BandView& band, std::uint32_t seed, int silent)
{
  std::mt19937 rng(seed);
  std::vector<std::int32_t> q(band.size(), 0);
  std::geometric_distribution<int> small(0.6);
  for (std::size_t i = 0; i < q.size(); ++i)
  {
    if (static_cast<int>(i % 3) == silent)
      continue;
    const std::uint32_t r = rng() % 1000;
    std::int32_t v = 0;
    if (r < 250)
      v = small(rng) + 1;
    else if (r < 252)
      v = static_cast<std::int32_t>(rng() % twc::MaxQuantizedMagnitude);
    else if (r < 253)
      v = twc::MaxQuantizedMagnitude;
    q[i] = rng() % 2 ? v : -v;
  }
  return q;
}

} // namespace

TEST(GroupCoder, AnyIndicesComeBackExactly)
{
  const twc::Sequence s = makeSheet(23, 17, 2);
  const twc::CodingOrder order = twc::makeCodingOrder(s.cells, s.numPoints);
  for (std::size_t frames : { 1, 2, 9 })
    for (int silent : { -1, 0, 2 })
    {
      const twc::BandView band{ frames, s.numPoints };
      const std::vector<std::int32_t> q = someIndices(band, static_cast<std::uint32_t>(frames * 7 + silent), silent);
      std::vector<std::uint8_t> bytes;
      twc::encodeGroupedBand(q.data(), band, order, bytes);
      EXPECT_EQ(bytes[0], silent == 0 ? 0 : 1);
      EXPECT_EQ(bytes[2], silent == 2 ? 0 : 1);
      twc::checkGroupedBandStream(bytes.data(), bytes.size(), band);
      std::vector<std::int32_t> back(band.size(), 7);
      twc::decodeGroupedBand(bytes.data(), bytes.size(), band, order, back.data());
      EXPECT_EQ(back, q) << frames << " frames, coordinate " << silent << " silent";
    }
}

TEST(GroupCoder, SmoothIndicesTakeWhatTheBinaryCoderTakes)
{
  // The indices the codec quantizes, on both coders, in the same mesh order.
  const twc::Sequence s = makeSheet(40, 30, 64);
  twc::EncoderOptions opt;
  opt.rate = 2;
  opt.bandCoder = twc::BandCoder::Binary;
  const twc::EncodeResult binary = twc::encode(s, opt);
  const twc::DecodeResult d = twc::decode(binary.bytes.data(), binary.bytes.size());
  opt.bandCoder = twc::BandCoder::Grouped;
  const twc::EncodeResult grouped = twc::encode(s, opt);
  const twc::DecodeResult g = twc::decode(grouped.bytes.data(), grouped.bytes.size());
  EXPECT_EQ(grouped.bytes[8], twc::format::GroupedMajor);
  const double kgBinary = twc::compareSequences(s, d.sequence).kgError;
  const double kgGrouped = twc::compareSequences(s, g.sequence).kgError;
  std::printf("sheet at 2 bpvf: KG %.4f %% grouped (%zu bytes), %.4f %% binary (%zu bytes)\n", kgGrouped,
    grouped.bytes.size(), kgBinary, binary.bytes.size());
  EXPECT_NEAR(grouped.bitsPerVertexPerFrame(), 2.0, 0.01);
  EXPECT_LT(kgGrouped, 1.01 * kgBinary);
}

TEST(GroupCoder, AZeroBandIsItsFlags)
{
  const twc::Sequence s = makeSheet(5, 4, 2);
  const twc::CodingOrder order = twc::makeCodingOrder(s.cells, s.numPoints);
  const twc::BandView band{ 3, s.numPoints };
  const std::vector<std::int32_t> zero(band.size(), 0);
  std::vector<std::uint8_t> bytes;
  twc::encodeGroupedBand(zero.data(), band, order, bytes);
  EXPECT_EQ(bytes, (std::vector<std::uint8_t>{ 0, 0, 0 }));
  std::vector<std::int32_t> back(band.size(), 9);
  twc::decodeGroupedBand(bytes.data(), bytes.size(), band, order, back.data());
  EXPECT_EQ(back, zero);
  bytes.push_back(0); // a byte after nothing
  EXPECT_THROW(twc::decodeGroupedBand(bytes.data(), bytes.size(), band, order, back.data()), twc::Error);
}

TEST(GroupCoder, DamagedStreamsAreRefusedInWords)
{
  const twc::Sequence s = makeSheet(12, 9, 2);
  const twc::CodingOrder order = twc::makeCodingOrder(s.cells, s.numPoints);
  const twc::BandView band{ 6, s.numPoints };
  const std::vector<std::int32_t> q = someIndices(band, 11, -1);
  std::vector<std::uint8_t> bytes;
  twc::encodeGroupedBand(q.data(), band, order, bytes);
  std::vector<std::int32_t> back(band.size());
  // Every truncation is refused: the streams' lengths, or a stream that
  // runs out before its symbols.
  int refused = 0;
  for (std::size_t n = 0; n < bytes.size(); ++n)
  {
    try
    {
      twc::decodeGroupedBand(bytes.data(), n, band, order, back.data());
    }
    catch (const twc::Error&)
    {
      ++refused;
    }
  }
  EXPECT_EQ(refused, static_cast<int>(bytes.size()));
  // A changed byte is refused or decodes to indices in range, never more.
  for (std::size_t i = 0; i < bytes.size(); ++i)
    for (std::uint8_t x : { std::uint8_t(0x01), std::uint8_t(0x80), std::uint8_t(0xFF) })
    {
      std::vector<std::uint8_t> bad = bytes;
      bad[i] ^= x;
      try
      {
        twc::decodeGroupedBand(bad.data(), bad.size(), band, order, back.data());
        for (std::int32_t v : back)
          ASSERT_LE(std::abs(static_cast<std::int64_t>(v)), twc::MaxQuantizedMagnitude);
      }
      catch (const twc::Error&)
      {
      }
    }
  // A huge band in a few bytes is refused before anything is decoded.
  const twc::BandView huge{ 1u << 20, s.numPoints };
  EXPECT_THROW(twc::checkGroupedBandStream(bytes.data(), bytes.size(), huge), twc::Error);
}

TEST(Prediction, TheRoundedMeanIsTheIntegerDivisionsEverywhere)
{
  // The multiplication by 1/n stands for the division the format defines:
  // every n it takes, dividends around each multiple of n and up to its
  // limit of 2^40, and the division beyond.
  const auto exact = [](std::int64_t sum, std::int64_t n) {
    return sum >= 0 ? (sum + n / 2) / n : -((-sum + n / 2) / n);
  };
  std::mt19937_64 rng(7);
  std::size_t checked = 0;
  for (std::int64_t n = 1; n <= 70; ++n)
  {
    for (std::int64_t sum = -5000; sum <= 5000; ++sum, ++checked)
      ASSERT_EQ(twc::prediction::roundedMean(sum, n), exact(sum, n)) << sum << " / " << n;
    for (int k = 0; k < 20000; ++k, ++checked)
    {
      const std::int64_t m = static_cast<std::int64_t>(rng() % ((std::int64_t(1) << 40) / n));
      for (std::int64_t d : { -1, 0, 1 })
      {
        const std::int64_t sum = (m * n + d - n / 2) * (k % 2 ? 1 : -1);
        ASSERT_EQ(twc::prediction::roundedMean(sum, n), exact(sum, n)) << sum << " / " << n;
      }
    }
    const std::int64_t far = std::int64_t(1) << 45;
    ASSERT_EQ(twc::prediction::roundedMean(far + 3, n), exact(far + 3, n));
  }
  EXPECT_GT(checked, 1000000u);
}
