// SPDX-License-Identifier: BSD-3-Clause
// twc_bench INPUT [--rate BPVF] [--repeat N]: speed of the codec on a real
// sequence, in MB/s of raw float32 input (V T 12 bytes), beside a memcpy of a
// buffer of the same size in the same process; and the coder's bits against
// the zeroth-order entropy of the same quantization indices, per subband class.
#include "twcBandCoder.h"
#include "twcCodec.h"
#include "twcConnectivityCoder.h"
#include "twcFormat.h"
#include "twcLifting.h"
#include "twcMetrics.h"
#include "twcVTKSequence.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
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
} // namespace

int main(int argc, char** argv)
{
  if (argc < 2)
  {
    std::fprintf(stderr, "usage: twc_bench INPUT [--rate BPVF] [--repeat N]\n");
    return 2;
  }
  double rate = 2;
  int repeat = 5;
  for (int i = 2; i + 1 < argc; i += 2)
  {
    if (!std::strcmp(argv[i], "--rate"))
      rate = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--repeat"))
      repeat = std::max(1, std::atoi(argv[i + 1]));
  }
  try
  {
    const twc::Sequence seq = twc::readSequence(argv[1]);
    const double rawMB = 12.0 * seq.numPoints * seq.numFrames / 1e6;

    std::vector<float> a(seq.numValues(), 1.0f), b(seq.numValues());
    const double tCopy = best(repeat, [&] { std::memcpy(b.data(), a.data(), a.size() * 4); });
    // The transform alone, in the input's precision as the codec runs it.
    const double tLift = best(repeat, [&] {
      twc::visitPoints(seq, [&](const auto& points) {
        auto coeffs = points;
        twc::forwardTransform(coeffs.data(), seq.numFrames, seq.valuesPerFrame(),
          twc::WaveletScheme::W42, twc::defaultLevels(seq.numFrames));
      });
    });
    twc::EncoderOptions opt;
    opt.rate = rate;
    twc::EncodeResult enc;
    const double tEnc = best(repeat, [&] { enc = twc::encode(seq, opt); });
    twc::DecodeResult dec;
    const double tDec = best(repeat, [&] { dec = twc::decode(enc.bytes.data(), enc.bytes.size()); });
    const twc::ErrorStats e = twc::compareSequences(seq, dec.sequence);

    std::printf("input            %s: V=%zu T=%zu, %.2f MB raw float32 (computed in %s)\n", argv[1],
      seq.numPoints, seq.numFrames, rawMB,
      seq.scalar == twc::ScalarKind::Float32 ? "float32" : "float64");
    std::printf("rate             %.4f bpvf (target %.2f), KG %.4f %%, %d coding passes\n",
      enc.bitsPerVertexPerFrame(), rate, e.kgError, enc.iterations);
    std::printf("memcpy           %9.1f MB/s\n", rawMB / tCopy);
    std::printf("forward [4,2]    %9.1f MB/s  (%.3f of memcpy)\n", rawMB / tLift, tCopy / tLift);
    std::printf("encode           %9.1f MB/s  (%.4f of memcpy; %.1f MB/s per coding pass)\n",
      rawMB / tEnc, tCopy / tEnc, rawMB * enc.iterations / tEnc);
    std::printf("decode           %9.1f MB/s  (%.4f of memcpy)\n", rawMB / tDec, tCopy / tDec);
    std::printf("allocation       %.4f s of %.4f s encoding (%.1f %%; transform %.4f s)\n",
      enc.allocationSeconds, tEnc, 100 * enc.allocationSeconds / tEnc, enc.transformSeconds);

    // Coder bits against the zeroth-order entropy of the same indices.
    const std::vector<twc::Section> sections = twc::parseContainer(enc.bytes.data(), enc.bytes.size());
    const twc::SubbandLayout layout(seq.numFrames, enc.header.levels);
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
    for (const twc::Section& s : sections)
    {
      if (s.tag != twc::format::TagBand)
        continue;
      const twc::BandView view{ layout.count[band], seq.numPoints };
      std::vector<std::int32_t> q(view.size());
      const bool mesh = (s.data[1] & twc::format::BandCodingMeshBit) != 0;
      twc::decodeBand(s.data + 2, s.size - 2, view, band == 0, q.data(), mesh ? &order : nullptr);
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
  }
  catch (const std::exception& ex)
  {
    std::fprintf(stderr, "twc_bench: %s\n", ex.what());
    return 1;
  }
  return 0;
}
