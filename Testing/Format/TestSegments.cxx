// SPDX-License-Identifier: BSD-3-Clause
// Time segments (format 2.0): the whole-file encoder, the random-access
// decoder, the streaming encoder and its two-pass rate control, threads, and
// damaged segmented files.
#include "twcCodec.h"
#include "twcContainer.h"
#include "twcDecoder.h"
#include "twcFormat.h"
#include "twcMetrics.h"
#include "twcParallel.h"
#include "twcSegment.h"
#include "twcStreamEncoder.h"
#include "twcTestSheet.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <unistd.h>

namespace
{

namespace fs = std::filesystem;
using twc::test::makeSheet;

/// Frames [first, last) of `s`, arrays included.
twc::Sequence slice(const twc::Sequence& s, std::size_t first, std::size_t last)
{
  twc::Sequence r = s;
  const std::size_t fs = 3 * s.numPoints;
  r.numFrames = last - first;
  r.points32.assign(s.points32.begin() + first * fs, s.points32.begin() + last * fs);
  r.times.assign(s.times.begin() + first, s.times.begin() + last);
  for (twc::DataArray& a : r.arrays)
    if (a.timeVarying)
    {
      const std::size_t fb = a.values.size() / s.numFrames;
      a.values.assign(a.values.begin() + first * fb, a.values.begin() + last * fb);
    }
  return r;
}

std::vector<std::uint8_t> readAll(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {});
}

std::string temporaryPath(const std::string& name)
{
  return (fs::temp_directory_path() / ("twc-segments-" + std::to_string(::getpid()) + "-" + name)).string();
}

TEST(Segments, SplitKeepsFullSegmentsAndJoinsAShortRemainder)
{
  auto frames = [](std::size_t T, std::size_t L) {
    std::vector<std::size_t> f;
    for (const twc::SegmentSpan& s : twc::splitSegments(T, L, 4))
      f.push_back(s.frames);
    return f;
  };
  EXPECT_EQ(frames(100, 32), (std::vector<std::size_t>{ 32, 32, 36 })); // 4 < 16 joins
  EXPECT_EQ(frames(120, 32), (std::vector<std::size_t>{ 32, 32, 32, 24 }));
  EXPECT_EQ(frames(40, 32), (std::vector<std::size_t>{ 40 }));
  EXPECT_EQ(frames(64, 32), (std::vector<std::size_t>{ 32, 32 }));
  EXPECT_EQ(frames(10, 0), (std::vector<std::size_t>{ 10 }));
  EXPECT_EQ(twc::splitSegments(100, 32, 4).back().levels, 4);
  EXPECT_EQ(twc::splitSegments(120, 32, 5).back().levels, 4); // 24 frames allow 4
}

TEST(Segments, TheGroupedCoderMakesVersion5Files)
{
  const twc::Sequence s = makeSheet(12, 10, 100);
  twc::EncoderOptions opt;
  opt.control = twc::RateControl::MaxError;
  opt.maxError = 0.002;
  for (std::size_t L : { std::size_t(0), std::size_t(32) })
  {
    opt.segmentFrames = L;
    const twc::EncodeResult r = twc::encode(s, opt);
    EXPECT_EQ(r.bytes[8], twc::format::GroupedMajor);
    const twc::FileInfo info = twc::inspect(r.bytes.data(), r.bytes.size());
    EXPECT_EQ(info.segments.size(), L ? 3u : 1u);
    // The steps of one segment are in the result's header as for a 1.0 file.
    EXPECT_EQ(r.header.quantizers.size(), L ? 0u : static_cast<std::size_t>(r.header.levels + 1));
    const twc::DecodeResult d = twc::decode(r.bytes.data(), r.bytes.size());
    EXPECT_LE(twc::compareSequences(s, d.sequence).maxError, 0.002);
  }
}

TEST(Segments, OneSegmentIsAVersion1FileAndSeveralAreVersion2)
{
  // With the binary band coder; the grouped one makes 5.0 files of any
  // number of segments (Segments.TheGroupedCoderMakesVersion5Files).
  const twc::Sequence s = makeSheet(12, 10, 100);
  twc::EncoderOptions opt;
  opt.control = twc::RateControl::Step;
  opt.step = 0.002;
  opt.bandCoder = twc::BandCoder::Binary;
  const twc::EncodeResult one = twc::encode(s, opt);
  EXPECT_EQ(one.bytes[8], 1);
  opt.segmentFrames = 100; // as long as the sequence: one segment, the same bytes
  EXPECT_EQ(twc::encode(s, opt).bytes, one.bytes);
  opt.segmentFrames = 32;
  const twc::EncodeResult seg = twc::encode(s, opt);
  EXPECT_EQ(seg.bytes[8], 2);
  const twc::FileInfo info = twc::inspect(seg.bytes.data(), seg.bytes.size());
  ASSERT_EQ(info.segments.size(), 3u);
  EXPECT_EQ(info.segments[2].first, 64u);
  EXPECT_EQ(info.segments[2].frames, 36u);
  EXPECT_EQ(info.header.segmentFrames, 32u);
  // The end marker points at the index, which lists the segments.
  const std::vector<twc::Section> sections = twc::parseContainer(seg.bytes.data(), seg.bytes.size());
  EXPECT_EQ(sections.back().tag, twc::format::TagEnd);
  EXPECT_EQ(sections[sections.size() - 2].tag, twc::format::TagIndex);
  std::uint64_t indexOffset = 0;
  std::memcpy(&indexOffset, sections.back().data, 8);
  EXPECT_EQ(indexOffset + twc::format::SectionHeaderSize, sections[sections.size() - 2].offset);
}

TEST(Segments, FramesDecodeAloneAsTheyDoInTheWholeFile)
{
  const twc::Sequence s = makeSheet(12, 10, 100);
  twc::EncoderOptions opt;
  opt.control = twc::RateControl::Rate;
  opt.rate = 14;
  opt.segmentFrames = 32;
  const twc::EncodeResult r = twc::encode(s, opt);
  // The rate holds for the whole file: within 1 % on this sheet of 120
  // points, whose bytes jump with the lambda (13.91 with the grouped coder:
  // the search ends on its last pass; real sequences land within 0.5 %).
  EXPECT_NEAR(r.bitsPerVertexPerFrame(), 14.0, 0.14);
  const twc::DecodeResult all = twc::decode(r.bytes.data(), r.bytes.size());
  ASSERT_EQ(all.sequence.numFrames, 100u);
  const twc::FileDecoder file(r.bytes.data(), r.bytes.size());
  ASSERT_EQ(file.numSegments(), 3u);
  EXPECT_EQ(file.segmentOf(31), 0u);
  EXPECT_EQ(file.segmentOf(32), 1u);
  EXPECT_EQ(file.segmentOf(99), 2u);
  // Frames 40..45, from the second segment only, equal the whole decode's.
  const twc::DecodeResult part = file.decodeFrames(40, 46);
  ASSERT_EQ(part.sequence.numFrames, 6u);
  EXPECT_EQ(part.originalFrames, (std::vector<std::size_t>{ 40, 41, 42, 43, 44, 45 }));
  const twc::Sequence expected = slice(all.sequence, 40, 46);
  EXPECT_EQ(part.sequence.points32, expected.points32);
  EXPECT_EQ(part.sequence.times, expected.times);
  ASSERT_EQ(part.sequence.arrays.size(), 2u);
  EXPECT_EQ(part.sequence.arrays[0].name, "id");
  EXPECT_EQ(part.sequence.arrays[1].values, expected.arrays[1].values);
  // The arrays travel exactly; the static one stays static.
  EXPECT_EQ(all.sequence.arrays[0].values, s.arrays[0].values);
  EXPECT_FALSE(all.sequence.arrays[0].timeVarying);
  EXPECT_EQ(all.sequence.arrays[1].values, s.arrays[1].values);
  // Across a segment boundary.
  const twc::DecodeResult across = file.decodeFrames(30, 34);
  EXPECT_EQ(across.sequence.points32, slice(all.sequence, 30, 34).points32);
  // A reduced frame rate keeps every other frame in every segment.
  twc::DecoderOptions half;
  half.detailLevels = r.header.levels - 1;
  const twc::DecodeResult h = file.decodeFrames(0, 100, half);
  EXPECT_EQ(h.sequence.numFrames, 50u);
  EXPECT_EQ(h.originalFrames[16], 32u);
  EXPECT_EQ(h.sequence.times[16], s.times[32]);
}

TEST(Segments, TheSegmentBoundariesCostLittleError)
{
  // At one step, segments of 32 frames decode within the error of one segment.
  const twc::Sequence s = makeSheet(12, 10, 100);
  twc::EncoderOptions opt;
  opt.control = twc::RateControl::MaxError;
  opt.maxError = 0.001;
  opt.segmentFrames = 32;
  const twc::EncodeResult r = twc::encode(s, opt);
  const twc::ErrorStats e = twc::compareSequences(s, twc::decode(r.bytes.data(), r.bytes.size()).sequence);
  EXPECT_LE(e.maxError, 0.001);
  EXPECT_GT(e.maxError, 0.0003);
}

TEST(Segments, TheStreamingEncoderWritesWhatTheWholeFileEncoderWrites)
{
  // With a step (the same for every segment), pushing the frames one at a
  // time gives the very bytes of the encoder that holds them all.
  const twc::Sequence s = makeSheet(12, 10, 100);
  twc::EncoderOptions opt;
  opt.control = twc::RateControl::Step;
  opt.step = 0.001;
  opt.segmentFrames = 32;
  const twc::EncodeResult whole = twc::encode(s, opt);
  twc::Sequence layout = slice(s, 0, 1);
  layout.arrays[1].values.clear(); // described: its frames come with addFrames
  const std::string path = temporaryPath("stream.twc");
  twc::StreamEncoder encoder(path, layout, opt);
  for (std::size_t t = 0; t < s.numFrames; ++t)
  {
    twc::Sequence frame = slice(s, t, t + 1);
    frame.arrays.erase(frame.arrays.begin()); // the static array need not come again
    encoder.addFrames(frame);
  }
  const twc::StreamEncoder::Result r = encoder.finish();
  EXPECT_EQ(r.segments, 3u);
  const std::vector<std::uint8_t> bytes = readAll(path);
  EXPECT_EQ(r.fileBytes, bytes.size());
  EXPECT_EQ(bytes, whole.bytes);
  // The file on disk is read a segment at a time.
  const twc::FileDecoder file(path);
  EXPECT_EQ(file.decodeFrames(70, 71).sequence.points32,
    slice(twc::decode(whole.bytes.data(), whole.bytes.size()).sequence, 70, 71).points32);
  fs::remove(path);
}

TEST(Segments, TwoPassesMeetARateAndAKGErrorForTheWholeFile)
{
  const twc::Sequence s = makeSheet(20, 16, 200);
  twc::Sequence layout = slice(s, 0, 1);
  layout.arrays.clear();
  twc::Sequence frames = s;
  frames.arrays.clear();
  for (const twc::RateControl control : { twc::RateControl::Rate, twc::RateControl::KGError })
  {
    twc::EncoderOptions opt;
    opt.control = control;
    opt.rate = 3;
    opt.kgError = 0.5;
    opt.segmentFrames = 32;
    twc::RatePlan plan(layout, opt);
    for (std::size_t t = 0; t < frames.numFrames; t += 10)
      plan.addFrames(slice(frames, t, t + 10));
    plan.finish();
    const std::string path = temporaryPath("planned.twc");
    twc::StreamEncoder encoder(path, layout, opt, &plan);
    for (std::size_t t = 0; t < frames.numFrames; t += 10)
      encoder.addFrames(slice(frames, t, t + 10));
    const twc::StreamEncoder::Result r = encoder.finish();
    EXPECT_EQ(r.segments, 6u);
    const std::vector<std::uint8_t> bytes = readAll(path);
    const twc::ErrorStats e = twc::compareSequences(frames, twc::decode(bytes.data(), bytes.size()).sequence);
    if (control == twc::RateControl::Rate)
      EXPECT_NEAR(r.bitsPerVertexPerFrame(), 3.0, 0.06) << "rate";
    else
      EXPECT_NEAR(e.kgError, 0.5, 0.02) << "KG error";
    fs::remove(path);
  }
}

TEST(Segments, ThreadsDoNotChangeTheBytes)
{
  const twc::Sequence s = makeSheet(16, 12, 150);
  twc::EncoderOptions opt;
  opt.rate = 10;
  opt.segmentFrames = 32;
  twc::setThreads(1);
  const twc::EncodeResult one = twc::encode(s, opt);
  const twc::DecodeResult d1 = twc::decode(one.bytes.data(), one.bytes.size());
  twc::setThreads(2);
  const twc::EncodeResult two = twc::encode(s, opt);
  const twc::DecodeResult d2 = twc::decode(two.bytes.data(), two.bytes.size());
  twc::setThreads(1);
  EXPECT_EQ(one.bytes, two.bytes);
  EXPECT_EQ(d1.sequence.points32, d2.sequence.points32);
}

TEST(Segments, DamagedSegmentedFilesAreRefusedInWords)
{
  const twc::Sequence s = makeSheet(12, 10, 100);
  twc::EncoderOptions opt;
  opt.control = twc::RateControl::Step;
  opt.step = 0.002;
  opt.segmentFrames = 32;
  const std::vector<std::uint8_t> good = twc::encode(s, opt).bytes;
  const std::string path = temporaryPath("damaged.twc");
  auto refused = [&](std::vector<std::uint8_t> bytes, const char* words) {
    {
      std::ofstream out(path, std::ios::binary);
      out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    }
    try
    {
      const twc::FileDecoder file(path);
      file.decodeFrames(0, file.header().numFrames);
      ADD_FAILURE() << "accepted, expected: " << words;
    }
    catch (const twc::Error& e)
    {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  // Truncated anywhere: the end marker is not where it must be.
  for (std::size_t cut : { good.size() - 1, good.size() - 30, good.size() / 2, std::size_t(40) })
    refused(std::vector<std::uint8_t>(good.begin(), good.begin() + cut), "truncated");
  // A flipped byte inside a segment: its checksum, found when it is read.
  std::vector<std::uint8_t> flipped = good;
  const twc::FileDecoder file(good.data(), good.size());
  (void)file;
  flipped[good.size() / 2] ^= 0x40;
  refused(flipped, "damaged");
  // An end marker pointing elsewhere (its CRC recomputed by re-appending).
  std::vector<std::uint8_t> moved(good.begin(), good.end() - 24);
  twc::appendEnd(moved, 16);
  refused(moved, "corrupt");
  fs::remove(path);
}

} // namespace
