// SPDX-License-Identifier: BSD-3-Clause
// twc_bench INPUT [--rate BPVF] [--repeat N]: speed of the codec on a real
// sequence, in MB/s of raw float32 input (V T 12 bytes), beside a memcpy of a
// buffer of the same size in the same process; and the coder's bits against
// the zeroth-order entropy of the same quantization indices, per subband class.
// The stages (transform, quantization, entropy coding of the bands) are also
// timed alone, on one thread, and the transform on two.
#include "twcBandCoder.h"
#include "twcGroupCoder.h"
#include "twcCodec.h"
#include "twcConnectivityCoder.h"
#include "twcFormat.h"
#include "twcLifting.h"
#include "twcMetrics.h"
#include "twcParallel.h"
#include "twcQuantizer.h"
#include "twcVTKSequence.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

namespace
{
using Clock = std::chrono::steady_clock;

/// Best of `repeat` runs, in seconds: the least disturbed measurement.
template <class F>
double best(int repeat, F&& f)
{
  double t = 1e300;
  for (int i = 0; i < repeat; ++i)
  {
    const auto t0 = Clock::now();
    f();
    t = std::min(t, std::chrono::duration<double>(Clock::now() - t0).count());
  }
  return t;
}

/// Best of `repeat` runs of f() only, each after an untimed prepare().
template <class P, class F>
double bestPrepared(int repeat, P&& prepare, F&& f)
{
  double t = 1e300;
  for (int i = 0; i < repeat; ++i)
  {
    prepare();
    const auto t0 = Clock::now();
    f();
    t = std::min(t, std::chrono::duration<double>(Clock::now() - t0).count());
  }
  return t;
}

/// Seconds of each stage alone, best of the repeats.
struct StageTimes
{
  double forward = 0, inverse = 0, forward2 = 0, inverse2 = 0, quantize = 0, dequantize = 0;
  double encodeBands = 0, decodeBands = 0;
  bool encoderSteps = false; ///< the encoder's steps, else a uniform one
};
} // namespace

/// The stages of the codec alone, in the input's precision, on the
/// transform of `enc`'s scheme and levels; quantized with the encoder's
/// steps when it has one quantizer per band (one segment), else with one
/// uniform step. The codec copies the input into its coefficient buffer
/// before it transforms (twcRateControl's Bands), but that copy is no part
/// of the transform: it is made untimed here, before each run.
namespace
{
StageTimes stageTimes(const twc::Sequence& seq, const twc::EncodeResult& enc, int repeat)
{
  StageTimes st;
  const std::size_t T = seq.numFrames, fs = seq.valuesPerFrame();
  const twc::WaveletScheme scheme = enc.header.scheme;
  const int levels = enc.header.levels;
  const twc::SubbandLayout layout(T, levels);
  twc::visitPoints(seq, [&](const auto& points) {
    using Real = typename std::decay_t<decltype(points)>::value_type;
    std::vector<Real> coeffs(points.size());
    const auto fresh = [&] { std::copy(points.begin(), points.end(), coeffs.begin()); };
    const auto forward = [&] { twc::forwardTransform(coeffs.data(), T, fs, scheme, levels); };
    st.forward = bestPrepared(repeat, fresh, forward);
    fresh();
    forward();
    const std::vector<Real> transformed = coeffs;
    const auto again = [&] { std::copy(transformed.begin(), transformed.end(), coeffs.begin()); };
    const auto inverse = [&] { twc::inverseTransform(coeffs.data(), T, fs, scheme, levels); };
    st.inverse = bestPrepared(repeat, again, inverse);

    std::vector<std::array<twc::QuantizerParams, 3>> params(layout.numBands());
    st.encoderSteps = enc.header.quantizers.size() == params.size();
    for (int b = 0; b < layout.numBands(); ++b)
      for (int c = 0; c < 3; ++c)
        params[b][c] = st.encoderSteps ? enc.header.quantizers[b][c] : twc::QuantizerParams{ 1e-3, 0.5, 0 };
    std::vector<std::int32_t> q(transformed.size());
    std::vector<Real> r(transformed.size());
    const auto eachBand = [&](auto&& f) {
      for (int b = 0; b < layout.numBands(); ++b)
        f(b, layout.begin[b] * fs, layout.count[b] * fs);
    };
    st.quantize = best(repeat, [&] {
      eachBand([&](int b, std::size_t first, std::size_t n) {
        if (!twc::quantize(transformed.data() + first, n, params[b].data(), q.data() + first))
          throw twc::Error("twc_bench: the step is too fine to quantize");
      });
    });
    st.dequantize = best(repeat, [&] {
      eachBand([&](int b, std::size_t first, std::size_t n) {
        twc::dequantize(q.data() + first, n, params[b].data(), r.data() + first);
      });
    });
    // Entropy coding in breadth-first order (no mesh prediction), cold models.
    std::vector<std::vector<std::uint8_t>> payloads(layout.numBands());
    st.encodeBands = best(repeat, [&] {
      eachBand([&](int b, std::size_t first, std::size_t) {
        payloads[b].clear();
        twc::encodeBand(q.data() + first, twc::BandView{ layout.count[b], seq.numPoints }, b == 0, payloads[b]);
      });
    });
    std::vector<std::int32_t> back(q.size());
    st.decodeBands = best(repeat, [&] {
      eachBand([&](int b, std::size_t first, std::size_t) {
        twc::decodeBand(payloads[b].data(), payloads[b].size(), twc::BandView{ layout.count[b], seq.numPoints },
          b == 0, back.data() + first);
      });
    });
    if (back != q)
      throw twc::Error("twc_bench: the bands decode to other indices than were coded");

    twc::setThreads(2);
    st.forward2 = bestPrepared(repeat, fresh, forward);
    st.inverse2 = bestPrepared(repeat, again, inverse);
    twc::setThreads(1);
  });
  return st;
}
} // namespace

int main(int argc, char** argv)
{
  if (argc < 2)
  {
    std::fprintf(stderr, "usage: twc_bench INPUT [--rate BPVF] [--repeat N] [--segment L]\n");
    return 2;
  }
  double rate = 2;
  int repeat = 5;
  long segment = -1; // the codec's default
  for (int i = 2; i + 1 < argc; i += 2)
  {
    if (!std::strcmp(argv[i], "--rate"))
      rate = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--repeat"))
      repeat = std::max(1, std::atoi(argv[i + 1]));
    else if (!std::strcmp(argv[i], "--segment"))
      segment = std::atol(argv[i + 1]);
  }
  try
  {
    const twc::Sequence seq = twc::readSequence(argv[1]);
    const double rawMB = 12.0 * seq.numPoints * seq.numFrames / 1e6;

    std::vector<float> a(seq.numValues(), 1.0f), b(seq.numValues());
    const double tCopy = best(repeat, [&] { std::memcpy(b.data(), a.data(), a.size() * 4); });
    // Everything on one thread (the stage figures below say which run on two).
    twc::setThreads(1);
    twc::EncoderOptions opt;
    opt.rate = rate;
    if (segment >= 0)
      opt.segmentFrames = static_cast<std::size_t>(segment);
    twc::EncodeResult enc;
    const double tEnc = best(repeat, [&] { enc = twc::encode(seq, opt); });
    twc::DecodeResult dec;
    const double tDec = best(repeat, [&] { dec = twc::decode(enc.bytes.data(), enc.bytes.size()); });
    const twc::ErrorStats e = twc::compareSequences(seq, dec.sequence);
    // The same with the binary band coder of formats 1.0-3.0, in one segment
    // (a 1.0 file: its BAND sections and steps are what the stage figures
    // and the coders' comparison below work on).
    twc::EncoderOptions binaryOpt = opt;
    binaryOpt.bandCoder = twc::BandCoder::Binary;
    binaryOpt.segmentFrames = 0;
    twc::EncodeResult binary;
    const double tEncB = best(repeat, [&] { binary = twc::encode(seq, binaryOpt); });
    const double tDecB = best(repeat, [&] { dec = twc::decode(binary.bytes.data(), binary.bytes.size()); });
    const twc::ErrorStats eB = twc::compareSequences(seq, dec.sequence);

    std::printf("input            %s: V=%zu T=%zu, %.2f MB raw float32 (computed in %s)\n", argv[1],
      seq.numPoints, seq.numFrames, rawMB,
      seq.scalar == twc::ScalarKind::Float32 ? "float32" : "float64");
    std::printf("rate             %.4f bpvf (target %.2f), KG %.4f %%, %d coding passes\n",
      enc.bitsPerVertexPerFrame(), rate, e.kgError, enc.iterations);
    std::printf("binary coder     %.4f bpvf, KG %.4f %%, %d coding passes (one segment, format 1.0)\n",
      binary.bitsPerVertexPerFrame(), eB.kgError, binary.iterations);
    std::printf("memcpy           %9.1f MB/s\n", rawMB / tCopy);
    const StageTimes st = stageTimes(seq, binary, repeat);
    const double tLift = st.forward;
    std::printf("forward [4,2]    %9.1f MB/s  (%.3f of memcpy)\n", rawMB / tLift, tCopy / tLift);
    const auto stage = [&](const char* name, double t) {
      std::printf("%-16s %9.1f MB/s  (%.3f of memcpy)\n", name, rawMB / t, tCopy / t);
    };
    stage("inverse [4,2]", st.inverse);
    stage("forward 2 thr", st.forward2);
    stage("inverse 2 thr", st.inverse2);
    stage(st.encoderSteps ? "quantize (enc.)" : "quantize (unif.)", st.quantize);
    stage("dequantize", st.dequantize);
    stage("encode bands", st.encodeBands);
    stage("decode bands", st.decodeBands);
    std::printf("encode           %9.1f MB/s  (%.4f of memcpy; %.1f MB/s per coding pass)\n",
      rawMB / tEnc, tCopy / tEnc, rawMB * enc.iterations / tEnc);
    std::printf("decode           %9.1f MB/s  (%.4f of memcpy)\n", rawMB / tDec, tCopy / tDec);
    std::printf("encode (binary)  %9.1f MB/s  (%.4f of memcpy; %.1f MB/s per coding pass)\n",
      rawMB / tEncB, tCopy / tEncB, rawMB * binary.iterations / tEncB);
    std::printf("decode (binary)  %9.1f MB/s  (%.4f of memcpy)\n", rawMB / tDecB, tCopy / tDecB);
    std::printf("allocation       %.4f s of %.4f s encoding (%.1f %%; transform %.4f s)\n",
      enc.allocationSeconds, tEnc, 100 * enc.allocationSeconds / tEnc, enc.transformSeconds);

    // Coder bits against the zeroth-order entropy of the same indices.
    const std::vector<twc::Section> sections = twc::parseContainer(binary.bytes.data(), binary.bytes.size());
    const twc::SubbandLayout layout(seq.numFrames, binary.header.levels);
    // The coding order the decoder uses: the valence coder's traversal when
    // it coded the cells, else breadth first.
    std::vector<std::int64_t> traversal;
    for (const twc::Section& s : sections)
      if (s.tag == twc::format::TagConnectivity)
        twc::decodeConnectivity(s.data, s.size, seq.numPoints, &traversal);
    const twc::CodingOrder order = traversal.empty()
      ? twc::makeCodingOrder(seq.cells, seq.numPoints)
      : twc::makeCodingOrder(seq.cells, seq.numPoints, traversal);
    double coded[2] = { 0, 0 }, entropy[2] = { 0, 0 };
    int band = 0;
    // The mesh-coded bands of the file (one segment: BAND sections), for the
    // grouped coder's comparison below.
    std::vector<std::vector<std::int32_t>> meshBands;
    std::vector<twc::BandView> meshViews;
    std::vector<std::vector<std::uint8_t>> meshPayloads;
    for (const twc::Section& s : sections)
    {
      if (s.tag != twc::format::TagBand)
        continue;
      const twc::BandView view{ layout.count[band], seq.numPoints };
      std::vector<std::int32_t> q(view.size());
      const bool mesh = (s.data[1] & twc::format::BandCodingMeshBit) != 0;
      twc::decodeBand(s.data + 2, s.size - 2, view, band == 0, q.data(), mesh ? &order : nullptr);
      if (mesh && !(s.data[1] & twc::format::BandCodingCountedBit))
      {
        meshBands.push_back(q);
        meshViews.push_back(view);
        meshPayloads.emplace_back(s.data + 2, s.data + s.size);
      }
      const int cls = band == 0 ? 0 : 1;
      coded[cls] += 8.0 * (s.size - 2);
      entropy[cls] += twc::zerothOrderEntropyBits(q.data(), view, band == 0, mesh ? &order : nullptr);
      ++band;
    }
    const double vt = double(seq.numPoints) * seq.numFrames;
    // (the entropy of the symbols the coder codes: prediction residuals in
    // the mesh coding, vertex differences or indices in the paper's)
    const char* names[2] = { "approximation", "detail" };
    for (int c = 0; c < 2; ++c)
    {
      std::printf("%-16s coder %.4f bpvf, zeroth-order entropy %.4f bpvf (coder/entropy %.3f)\n",
        names[c], coded[c] / vt, entropy[c] / vt, entropy[c] > 0 ? coded[c] / entropy[c] : 0.0);
    }

    // The grouped coder (twcGroupCoder.h, not yet a coding of the format)
    // beside the binary coder on the same bands, in the same mesh order.
    if (meshBands.empty())
    {
      std::printf("grouped coder    (no mesh-coded band to compare: --paper input?)\n");
      return 0;
    }
    std::size_t binaryBytes = 0, groupedBytes = 0;
    std::vector<std::vector<std::uint8_t>> grouped(meshBands.size());
    std::vector<std::int32_t> back;
    const auto binaryDecode = best(repeat, [&] {
      for (std::size_t k = 0; k < meshBands.size(); ++k)
      {
        back.resize(meshViews[k].size());
        twc::decodeBand(meshPayloads[k].data(), meshPayloads[k].size(), meshViews[k], false, back.data(), &order);
      }
    });
    const auto binaryEncode = best(repeat, [&] {
      for (std::size_t k = 0; k < meshBands.size(); ++k)
      {
        std::vector<std::uint8_t> out;
        twc::encodeBand(meshBands[k].data(), meshViews[k], false, out, &order);
      }
    });
    const auto groupedEncode = best(repeat, [&] {
      for (std::size_t k = 0; k < meshBands.size(); ++k)
      {
        grouped[k].clear();
        twc::encodeGroupedBand(meshBands[k].data(), meshViews[k], order, grouped[k]);
      }
    });
    const auto groupedDecode = best(repeat, [&] {
      for (std::size_t k = 0; k < meshBands.size(); ++k)
      {
        back.resize(meshViews[k].size());
        twc::decodeGroupedBand(grouped[k].data(), grouped[k].size(), meshViews[k], order, back.data());
      }
    });
    for (std::size_t k = 0; k < meshBands.size(); ++k)
    {
      back.resize(meshViews[k].size());
      twc::decodeGroupedBand(grouped[k].data(), grouped[k].size(), meshViews[k], order, back.data());
      if (back != meshBands[k])
        throw twc::Error("twc_bench: the grouped coder decodes other indices than were coded");
      binaryBytes += meshPayloads[k].size();
      groupedBytes += grouped[k].size();
    }
    std::printf("binary bands     %zu bytes of mesh bands; encode %.1f MB/s, decode %.1f MB/s\n", binaryBytes,
      rawMB / binaryEncode, rawMB / binaryDecode);
    std::printf("grouped bands    %zu bytes (%+.2f %%); encode %.1f MB/s, decode %.1f MB/s (%.2f and %.2f "
                "times the binary coder)\n",
      groupedBytes, 100.0 * (double(groupedBytes) / double(binaryBytes) - 1), rawMB / groupedEncode,
      rawMB / groupedDecode, binaryEncode / groupedEncode, binaryDecode / groupedDecode);
  }
  catch (const std::exception& ex)
  {
    std::fprintf(stderr, "twc_bench: %s\n", ex.what());
    return 1;
  }
  return 0;
}
