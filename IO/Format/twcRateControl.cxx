// SPDX-License-Identifier: BSD-3-Clause
#include "twcRateControl.h"

#include "twcCollective.h"

#include "twcAllocator.h"
#include "twcBandCoder.h"
#include "twcGroupCoder.h"
#include "twcCodingOrder.h"
#include "twcFormat.h"
#include "twcParallel.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>
#include <string>

namespace twc
{

namespace
{

/// The paper's Table 1 weights turned into per-coefficient gains: w_i / a_i
/// with a_0 = 2^-N and a_i = 2^-(N-i+1), w_0 = wlf^N, w_i = whf wlf^(N-i).
std::vector<double> paperGains(WaveletScheme scheme, int levels)
{
  const SchemeInfo& s = schemeInfo(scheme);
  std::vector<double> g(levels + 1);
  g[0] = std::pow(s.wlf, levels) * std::exp2(levels);
  for (int b = 1; b <= levels; ++b)
  {
    g[b] = s.whf * std::pow(s.wlf, levels - b) * std::exp2(levels - b + 1);
  }
  return g;
}

/// The transformed sequence and everything needed to quantize, code and
/// reconstruct it for any set of steps. The sequence may be split into time
/// segments, each transformed on its own in place (its bands lie within its
/// frames); every band of every segment is then one entry of `Refs`, and the
/// allocation and the search treat them all as one set of subbands, so that
/// one lambda serves the whole file.
template <class Real>
class Bands
{
public:
  /// One subband of one segment.
  struct BandRef
  {
    int segment = 0;
    int local = 0;          ///< its index within the segment (0: approximation)
    std::size_t begin = 0;  ///< first frame in the buffer
    std::size_t count = 0;  ///< frames
    double gain = 1;        ///< synthesis gain
    double paperGain = 1;   ///< the paper's Table 1 weight as a gain
  };

  /// `counted`: the bands of a 2.x file, whose models start as counts.
  /// `consume`: the coordinates of `seq` to transform in place (moved
  /// out of it, which then must not be measured against: rate and step
  /// targets only), instead of a copy.
  Bands(const Sequence& seq, const EncoderOptions& opt, const std::vector<SegmentSpan>& segments,
    const CodingOrder* mesh, bool counted, Sequence* consume = nullptr)
    : Seq(seq)
    , Opt(opt)
    , Segments(segments)
    , FrameSize(seq.valuesPerFrame())
    , Mesh(mesh)
    , Counted(counted)
  {
    if (consume)
      Coefficients = std::move(pointsOf<Real>(*consume));
    else
      Coefficients = pointsOf<Real>(seq);
    parallelFor(segments.size(), 1, [&](std::size_t s0, std::size_t s1) {
      for (std::size_t s = s0; s < s1; ++s)
      {
        const SegmentSpan& g = segments[s];
        forwardTransform(Coefficients.data() + g.first * FrameSize, g.frames, FrameSize,
          opt.scheme, g.levels);
      }
    });
    for (std::size_t s = 0; s < segments.size(); ++s)
    {
      const SegmentSpan& g = segments[s];
      const SubbandLayout layout(g.frames, g.levels);
      const std::vector<double> gains = synthesisGains(g.frames, opt.scheme, g.levels);
      const std::vector<double> paper = paperGains(opt.scheme, g.levels);
      for (int b = 0; b < layout.numBands(); ++b)
      {
        Refs.push_back(BandRef{ static_cast<int>(s), b, g.first + layout.begin[b], layout.count[b],
          gains[b], paper[b] });
      }
    }
    Indices.resize(Coefficients.size());
    Payloads.resize(Refs.size());
    Quantizers.resize(Refs.size());
  }

  int numBands() const { return static_cast<int>(Refs.size()); }
  int numSubbands() const { return 3 * numBands(); }

  /// The models the allocator works from, one per coordinate subband.
  std::vector<SubbandModel> models() const
  {
    std::vector<SubbandModel> m(numSubbands());
    parallelFor(m.size(), 1, [&](std::size_t i0, std::size_t i1) {
      for (std::size_t i = i0; i < i1; ++i)
      {
        const BandRef& ref = Refs[i / 3];
        const int c = static_cast<int>(i % 3);
        const Real* first = Coefficients.data() + ref.begin * FrameSize;
        const std::size_t n = ref.count * FrameSize;
        SubbandModel& s = m[i];
        s.gain = Opt.paperWeights ? ref.paperGain : ref.gain;
        s.share = static_cast<double>(ref.count) / (3.0 * Seq.numFrames);
        if (ref.local == 0)
        {
          // The approximation is coded as differences: along the points in
          // the paper's coding, from the mean of the neighbours coded before
          // in the mesh coding.
          const std::vector<double> d =
            Mesh ? neighbourResiduals(first, n, c) : vertexDifferences(first, n, c);
          s.model = GGDModel::fit(d.data(), d.size());
          s.fineDistortion = true;
        }
        else
        {
          s.model = GGDModel::fit(first + c, n - c, 3);
        }
      }
    });
    return m;
  }

  std::vector<double> vertexDifferences(const Real* first, std::size_t n, int c) const
  {
    std::vector<double> d;
    d.reserve(n / 3);
    for (std::size_t i = 3 + c; i < n; i += 3)
    {
      if (i % FrameSize >= 3)
        d.push_back(double(first[i]) - double(first[i - 3]));
    }
    return d;
  }

  std::vector<double> neighbourResiduals(const Real* first, std::size_t n, int c) const
  {
    std::vector<double> d;
    d.reserve(n / 3);
    for (std::size_t f = 0; f < n / FrameSize; ++f)
    {
      const Real* x = first + f * FrameSize;
      const CodingOrder& m = *Mesh;
      for (std::size_t i = 1; i < m.size(); ++i)
      {
        double sum = 0;
        std::size_t k = 0;
        for (std::uint32_t j = m.priorBegin[i]; j < m.priorBegin[i + 1]; ++j, ++k)
          sum += x[3 * std::size_t(m.prior[j]) + c];
        const double pred = k ? sum / double(k) : x[3 * std::size_t(m.order[i - 1]) + c];
        d.push_back(double(x[3 * std::size_t(m.order[i]) + c]) - pred);
      }
    }
    return d;
  }

  /// Steps of the uniform allocation for global step q.
  std::vector<double> uniformSteps(double q) const
  {
    std::vector<double> steps(numSubbands());
    for (int i = 0; i < numSubbands(); ++i)
    {
      steps[i] = q / std::sqrt(Refs[i / 3].gain);
    }
    return steps;
  }

  /// Quantizes every band with `steps`; false if a step is too fine.
  bool quantizeAll(const std::vector<double>& steps)
  {
    CodedSteps.clear(); // the payloads no longer match the indices
    const int nb = numBands();
    for (int b = 0; b < nb; ++b)
      for (int c = 0; c < 3; ++c)
        Quantizers[b][c] = QuantizerParams{ steps[3 * b + c], Opt.rounding, 0.0 };
    // In chunks, not a band a task: the finest band holds half the
    // coefficients and would keep one thread busy while the others wait.
    const std::vector<Chunk> chunks = bandChunks();
    std::vector<char> ok(chunks.size(), 1);
    parallelFor(chunks.size(), 1, [&](std::size_t k0, std::size_t k1) {
      for (std::size_t k = k0; k < k1; ++k)
      {
        const Chunk& h = chunks[k];
        ok[k] = quantize(Coefficients.data() + h.first, h.size, Quantizers[h.band].data(),
          Indices.data() + h.first);
      }
    });
    return std::all_of(ok.begin(), ok.end(), [](char x) { return x != 0; });
  }

  /// A part of one band's coefficients (whole points), for the element-wise passes.
  struct Chunk
  {
    int band = 0;
    std::size_t first = 0, size = 0;
  };
  std::vector<Chunk> bandChunks() const
  {
    constexpr std::size_t Values = 3 * 21846; // about 256 KiB of floats
    std::vector<Chunk> chunks;
    for (int b = 0; b < numBands(); ++b)
    {
      const std::size_t first = Refs[b].begin * FrameSize, n = Refs[b].count * FrameSize;
      for (std::size_t i = 0; i < n; i += Values)
        chunks.push_back(Chunk{ b, first + i, std::min(Values, n - i) });
    }
    return chunks;
  }

  /// Codes the quantized bands; returns the bytes of all payloads.
  std::size_t codeAll()
  {
    std::vector<std::size_t> sizes;
    for (const BandRef& r : Refs)
      sizes.push_back(r.count);
    const std::vector<std::size_t> order = largestFirst(sizes);
    parallelFor(numBands(), 1, [&](std::size_t k0, std::size_t k1) {
      for (std::size_t k = k0; k < k1; ++k)
      {
        const std::size_t b = order[k];
        std::vector<std::uint8_t>& out = Payloads[b];
        out.clear();
        out.push_back(static_cast<std::uint8_t>(Refs[b].local));
        const std::size_t first = Refs[b].begin * FrameSize;
        const BandView view{ Refs[b].count, FrameSize / 3 };
        if (Mesh && Opt.groupedBands())
        {
          out.push_back(static_cast<std::uint8_t>(format::BandCoding::Grouped));
          encodeGroupedBand(Indices.data() + first, view, *Mesh, out);
          continue;
        }
        out.push_back(static_cast<std::uint8_t>((Mesh ? format::BandCodingMeshBit : 0) |
          (Counted ? format::BandCodingCountedBit : 0)));
        encodeBand(Indices.data() + first, view, Refs[b].local == 0, out, Mesh, Counted);
      }
    });
    for (int b = 0; b < numBands(); ++b)
      for (int c = 0; c < 3; ++c)
        CodedSteps.push_back(Quantizers[b][c].step);
    return payloadBytes();
  }

  /// The bytes the payloads take in the file: in the 2.x layout (Counted)
  /// each follows its length as a varint inside its segment's section,
  /// which the caller's fixed bytes leave out (1 to 5 bytes a band: an
  /// estimate there missed a 0.5 % rate target on a small grid).
  std::size_t payloadBytes() const
  {
    std::size_t bytes = 0;
    for (const auto& p : Payloads)
    {
      bytes += p.size();
      for (std::size_t n = p.size(); Counted; n >>= 7)
      {
        ++bytes;
        if (n < 0x80)
          break;
      }
    }
    return bytes;
  }

  /// The steps the payloads were coded with (empty if they are stale): the
  /// search's last probe is often its answer, which then need not be coded again.
  std::vector<double> CodedSteps;

  /// The reconstruction of the quantized bands, exactly as the decoder
  /// computes it, compared with the original: squared error and maximum error.
  void measureError(double& squaredError, double& maxError, const std::vector<std::uint8_t>& counted = {})
  {
    // One buffer for every pass of a search (a new one would be paged in each time).
    std::vector<Real>& r = Reconstruction;
    r.resize(Coefficients.size());
    const std::vector<Chunk> chunks = bandChunks();
    parallelFor(chunks.size(), 1, [&](std::size_t k0, std::size_t k1) {
      for (std::size_t k = k0; k < k1; ++k)
      {
        const Chunk& h = chunks[k];
        dequantize(Indices.data() + h.first, h.size, Quantizers[h.band].data(), r.data() + h.first);
      }
    });
    parallelFor(Segments.size(), 1, [&](std::size_t s0, std::size_t s1) {
      for (std::size_t s = s0; s < s1; ++s)
      {
        const SegmentSpan& g = Segments[s];
        inverseTransform(r.data() + g.first * FrameSize, g.frames, FrameSize, Opt.scheme, g.levels);
      }
    });
    const std::vector<Real>& x = pointsOf<Real>(Seq);
    double sse = 0, mx = 0;
    if (counted.empty())
      for (std::size_t i = 0; i < r.size(); ++i)
      {
        const double e = static_cast<double>(x[i]) - static_cast<double>(r[i]);
        sse += e * e;
        mx = std::max(mx, std::abs(e));
      }
    else
      // Only the points that count (of a piece: those the merged file takes
      // from it); the largest error is still over all.
      for (std::size_t i = 0; i < r.size(); ++i)
      {
        const double e = static_cast<double>(x[i]) - static_cast<double>(r[i]);
        sse += counted[(i % FrameSize) / 3] ? e * e : 0.0;
        mx = std::max(mx, std::abs(e));
      }
    squaredError = sse;
    maxError = mx;
  }

  /// Per band, the squared error of the quantized coefficients.
  std::vector<double> bandSquaredErrors() const
  {
    std::vector<double> sse(numBands(), 0.0);
    parallelFor(numBands(), 1, [&](std::size_t b0, std::size_t b1) {
      for (std::size_t b = b0; b < b1; ++b)
      {
        // Chunk by chunk in a small buffer that stays in cache, in the
        // order of the coefficients (the same sum as over one buffer).
        const std::size_t first = Refs[b].begin * FrameSize, n = Refs[b].count * FrameSize;
        constexpr std::size_t Values = 3 * 1366;
        Real r[Values];
        for (std::size_t i0 = 0; i0 < n; i0 += Values)
        {
          const std::size_t m = std::min(Values, n - i0);
          dequantize(Indices.data() + first + i0, m, Quantizers[b].data(), r);
          for (std::size_t i = 0; i < m; ++i)
          {
            const double e = double(Coefficients[first + i0 + i]) - double(r[i]);
            sse[b] += e * e;
          }
        }
      }
    });
    return sse;
  }

  /// sum over frames and points of |p - E(frame)|^2: the KG error's denominator.
  double deviation() const
  {
    double dev = 0;
    const std::vector<Real>& x = pointsOf<Real>(Seq);
    for (std::size_t t = 0; t < Seq.numFrames; ++t)
    {
      const Real* f = x.data() + t * FrameSize;
      for (int c = 0; c < 3; ++c)
      {
        double mean = 0;
        for (std::size_t i = c; i < FrameSize; i += 3)
          mean += f[i];
        mean /= static_cast<double>(FrameSize / 3);
        for (std::size_t i = c; i < FrameSize; i += 3)
          dev += (f[i] - mean) * (f[i] - mean);
      }
    }
    return dev;
  }

  /// A first global step for the uniform allocation: 1/1000 of the spread
  /// of the approximation coefficients (of the first segment: they all
  /// cover the same shape).
  double spread() const
  {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::size_t i = 0; i < Refs[0].count * FrameSize; ++i)
    {
      lo = std::min(lo, double(Coefficients[i]));
      hi = std::max(hi, double(Coefficients[i]));
    }
    return hi > lo ? hi - lo : 1.0;
  }

  const Sequence& Seq;
  const EncoderOptions& Opt;
  std::vector<SegmentSpan> Segments;
  std::vector<BandRef> Refs;
  std::size_t FrameSize;
  std::vector<Real> Coefficients;
  std::vector<std::int32_t> Indices;
  std::vector<Real> Reconstruction; ///< measureError's, kept between passes
  std::vector<std::vector<std::uint8_t>> Payloads;
  std::vector<std::array<QuantizerParams, 3>> Quantizers;
  const CodingOrder* Mesh; ///< null: the paper's coding
  bool Counted;            ///< the models start as counts (2.x)
};

/// One measurement of the search: at log-parameter u, the measured value
/// (NaN where the steps are too fine for the quantizer).
struct Probe
{
  double u;
  double value;
};

/// Finds the parameter x (searched in log x) whose measured value meets
/// `target`, value being monotonic in x (increasing or not): brackets the
/// target in steps of a factor 4, then interpolates in log-log space
/// (regula falsi, Illinois variant) until within `tolerance`. With
/// `atMost`, the answer must not exceed the target (a guarantee); otherwise
/// it is the closest measured. Throws if no probe is acceptable.
struct SearchResult
{
  double best = 0;          ///< the parameter of the answer
  bool met = false;         ///< within the tolerance
  double below = 0, above = 0; ///< the last bracket (0 where the target was not bracketed)
};

template <class Measure>
SearchResult searchParameter(double x0, double target, bool increasing, double tolerance,
  bool atMost, int maxPasses, int& passes, Measure&& measure, const EncoderOptions& opt)
{
  std::vector<Probe> probes;
  // g < 0: x too small for the target; g > 0: too large.
  auto g = [&](const Probe& p) {
    if (std::isnan(p.value))
      return -1e300; // steps too fine: x must grow
    const double d = std::log(std::max(p.value, 1e-300)) - std::log(target);
    return increasing ? d : -d;
  };
  auto eval = [&](double u) {
    opt.reportPhase("rate control, pass " + std::to_string(passes + 1));
    Probe p{ u, measure(std::exp(u)) };
    probes.push_back(p);
    ++passes;
    opt.reportPasses(passes);
    return p;
  };
  auto good = [&](const Probe& p) {
    if (std::isnan(p.value))
      return false;
    const double rel = p.value / target - 1;
    return atMost ? (rel <= 0 && rel >= -tolerance) : std::abs(rel) <= tolerance;
  };

  Probe lo{ 0, 0 }, hi{ 0, 0 };
  bool haveLo = false, haveHi = false;
  Probe p = eval(std::log(x0));
  const double factor = std::log(4.0);
  while (!good(p) && static_cast<int>(probes.size()) < maxPasses)
  {
    if (g(p) < 0)
    {
      lo = p;
      haveLo = true;
    }
    else
    {
      hi = p;
      haveHi = true;
    }
    double u;
    if (!haveLo)
      u = hi.u - factor;
    else if (!haveHi)
      u = lo.u + factor;
    else
    {
      if (hi.u - lo.u < 1e-3)
        break; // bracketed to 0.1 % of the parameter and still off: the family jumps here
      const double glo = g(lo), ghi = g(hi);
      u = (glo <= -1e299 || ghi >= 1e299) ? 0.5 * (lo.u + hi.u)
                                          : lo.u - glo * (hi.u - lo.u) / (ghi - glo);
      // Keep clear of the ends so that the bracket always shrinks.
      const double margin = 0.05 * (hi.u - lo.u);
      u = std::clamp(u, lo.u + margin, hi.u - margin);
    }
    if (std::abs(u) > 700)
      break; // the parameter ran out of range: the target cannot be met
    p = eval(u);
  }

  // The answer among the probes.
  const Probe* best = nullptr;
  for (const Probe& q : probes)
  {
    if (std::isnan(q.value) || (atMost && q.value > target))
      continue;
    const double d = std::abs(std::log(q.value / target));
    if (!best || d < std::abs(std::log(best->value / target)))
      best = &q;
  }
  if (!best)
  {
    throw Error("No quantization could be found that meets the target.");
  }
  SearchResult r;
  r.best = std::exp(best->u);
  r.met = good(*best);
  if (haveLo && haveHi)
  {
    r.below = std::exp(lo.u);
    r.above = std::exp(hi.u);
  }
  return r;
}

/// A one-parameter family of step sets: steps(x) for the parameter x that
/// the search moves (a global step, lambda, or a multiplier).
using StepFamily = std::function<std::vector<double>(double)>;

/// The target of the encoder as one measurable, monotonic quantity.
template <class Real>
class TargetSolver
{
public:
  TargetSolver(Bands<Real>& bands, const EncoderOptions& opt, std::size_t fixedBytes, int& passes)
    : B(bands)
    , Opt(opt)
    , Fixed(fixedBytes)
    , Passes(passes)
  {
    const double vt = static_cast<double>(bands.Seq.numPoints) * bands.Seq.numFrames;
    NumCoefficients = AllCoefficients = 3 * vt;
    if (opt.sharesTarget())
    {
      // The pieces' target: the whole file's bytes, or its squared error
      // against the whole dataset's deviation.
      Shared = opt.shared.collective;
      AllCoefficients = opt.shared.coefficients;
      if (opt.control == RateControl::Rate)
      {
        Target = opt.shared.bytes;
        AllFixed = Shared->sum(static_cast<double>(fixedBytes));
        if (Target <= AllFixed)
        {
          // (opt.rate is a lone piece's share here, not the rate asked.)
          throw Error("The rate asked cannot be met in these pieces: their headers, time values, "
            "connectivity and data arrays alone take " + formatNumber(8.0 * AllFixed / (AllCoefficients / 3)) +
            " bits per stored vertex per frame.");
        }
      }
      else
      {
        Target = opt.shared.kgError;
        Deviation = opt.shared.deviation;
        if (!opt.shared.counted.empty() && opt.shared.counted.size() != bands.Seq.numPoints)
          throw Error("The points that count in the pieces' error do not match this piece's (an internal error).");
        if (!(Target > 0) || !(Deviation > 0))
          throw Error("The KG error target must be a positive percentage of a dataset that moves.");
      }
      return;
    }
    switch (opt.control)
    {
      case RateControl::Rate:
        Target = opt.rate * vt / 8.0;
        if (Target <= static_cast<double>(fixedBytes))
        {
          throw Error("A rate of " + formatNumber(opt.rate) +
            " bits per vertex per frame cannot be met: the header, time values, connectivity and "
            "data arrays alone take " +
            formatNumber(8.0 * fixedBytes / vt) + ".");
        }
        break;
      case RateControl::KGError:
        Target = opt.kgError;
        if (!(Target > 0))
          throw Error("The KG error target must be a positive percentage.");
        Deviation = bands.deviation();
        if (!(Deviation > 0))
          throw Error("The KG error is undefined for a sequence whose frames are single points "
                      "(no deviation from the mean).");
        break;
      case RateControl::MaxError:
        Target = opt.maxError;
        if (!(Target > 0))
          throw Error("The maximum error must be a positive distance.");
        break;
      case RateControl::Step:
        break;
    }
  }

  /// Bits the bands may take (rate targets): with a shared target, this
  /// piece's share by its coefficients (a first guess, which the search
  /// over the whole file then corrects).
  double bandBits() const
  {
    return Shared ? 8.0 * (Target - AllFixed) * NumCoefficients / AllCoefficients
                  : 8.0 * (Target - static_cast<double>(Fixed));
  }
  /// The reconstruction MSE per coefficient the target stands for (for a
  /// first guess; exact for KG targets).
  double targetMSE() const
  {
    return Opt.control == RateControl::KGError ? std::pow(Target / 100, 2) * Deviation / AllCoefficients
                                               : Target * Target / 12;
  }
  double numCoefficients() const { return NumCoefficients; }
  /// The KG error's denominator (KG targets).
  double deviation() const { return Deviation; }

  /// Where a shared search starts: the pieces' own guesses `x`, averaged
  /// in log weighted by their coefficients (the same on every piece).
  double commonStart(double x) const
  {
    if (!Shared)
      return x;
    const std::vector<double> s = Shared->sum({ NumCoefficients * std::log(x), NumCoefficients });
    return std::exp(s[0] / s[1]);
  }

  /// The measured quantity for one step set: file bytes, KG error or max
  /// error; NaN if a step is too fine for the quantizer. With a shared
  /// target, that of the whole file: every piece measures its own part
  /// (a NaN too) and they add them up.
  double measure(const std::vector<double>& steps)
  {
    double local = std::numeric_limits<double>::quiet_NaN();
    double mx = 0;
    if (B.quantizeAll(steps))
    {
      if (Opt.control == RateControl::Rate)
        local = static_cast<double>(Fixed + B.codeAll());
      else
        B.measureError(local, mx, Shared ? Opt.shared.counted : NoMask);
    }
    if (Shared)
      local = Shared->sum(local);
    if (Opt.control == RateControl::Rate || std::isnan(local))
      return local;
    return Opt.control == RateControl::KGError ? 100 * std::sqrt(local / Deviation) : mx;
  }

  /// The steps of `family`, searched from x0, that meet the target.
  /// A family can jump: the model's best step for a subband may leap
  /// between two distant minima of a non-convex curve as lambda crosses a
  /// value, and a target inside the jump is then met by no lambda. The
  /// search then bridges the two step sets on either side of the jump
  /// (geometric interpolation), which moves continuously.
  std::vector<double> solve(const StepFamily& family, double x0)
  {
    const bool rate = Opt.control == RateControl::Rate;
    const bool atMost = Opt.control == RateControl::MaxError; // a guarantee
    const double tolerance =
      rate ? Opt.rateTolerance : (Opt.control == RateControl::KGError ? 0.01 : 0.03);
    const SearchResult r = searchParameter(x0, Target, !rate, tolerance, atMost, 40, Passes,
      [&](double x) { return measure(family(x)); }, Opt);
    Parameter = r.best;
    if (r.met || r.below <= 0 || r.above / r.below > 1.01)
    {
      return family(r.best);
    }
    const std::vector<double> a = family(r.below), b = family(r.above);
    const StepFamily bridge = [&](double x) {
      const double t = std::clamp(x - 1, 0.0, 1.0); // x in [1, 2]: the search works in log x
      std::vector<double> s(a.size());
      for (std::size_t i = 0; i < s.size(); ++i)
        s[i] = std::exp((1 - t) * std::log(a[i]) + t * std::log(b[i]));
      return s;
    };
    const SearchResult rb = searchParameter(1.5, Target, !rate, tolerance, atMost, 20, Passes,
      [&](double x) { return measure(bridge(x)); }, Opt);
    return bridge(rb.best);
  }

  /// The steps of the model family (lambda to the allocator's steps) that
  /// meet the target, the model's own prediction steering the search. The
  /// measured value of a probe over the model's prediction at its lambda
  /// (bytes, or the KG error) is a correction that changes slowly along the
  /// family; the next lambda is where the prediction times the correction
  /// (through the last two probes, in log lambda) meets the target. Probes
  /// land within the tolerance in one to three passes where the bracketing
  /// of solve() took three to five. Falls back on solve(), from the probe
  /// nearest the target, where the correction does not converge. Rate and
  /// KG targets of one piece: a maximum error has no prediction, and the
  /// pieces' shared target keeps solve() (every piece must probe alike).
  std::vector<double> solveModel(const Allocator& allocator, const StepFamily& family, double lambda0)
  {
    const bool rate = Opt.control == RateControl::Rate;
    if (Shared || !(rate || Opt.control == RateControl::KGError))
      return solve(family, lambda0);
    const double tolerance = rate ? Opt.rateTolerance : 0.01;
    // log of the model's prediction of the measured value at log lambda u.
    const auto predicted = [&](double u) {
      const Allocator::Result r = allocator.forLambda(std::exp(u));
      return rate ? std::log(static_cast<double>(Fixed) + r.rate * NumCoefficients / 8)
                  : std::log(100 * std::sqrt(std::max(r.distortion, 1e-300) * NumCoefficients / Deviation));
    };
    struct ModelProbe
    {
      double u, correction, value;
    };
    std::vector<ModelProbe> probes;
    constexpr int MaxProbes = 6;
    double u = std::log(lambda0);
    for (int k = 0; k < MaxProbes; ++k)
    {
      Opt.reportPhase("rate control, pass " + std::to_string(Passes + 1));
      const double value = measure(family(std::exp(u)));
      ++Passes;
      Opt.reportPasses(Passes);
      if (std::isnan(value) || !(value > 0))
        break;
      probes.push_back({ u, std::log(value) - predicted(u), value });
      if (std::abs(value / Target - 1) <= tolerance)
      {
        Parameter = std::exp(u);
        return family(Parameter);
      }
      // The correction through the last two probes, its slope bounded (a
      // steep one would be noise: the value itself moves by about 0.3 per
      // unit of log lambda); constant with one probe.
      const ModelProbe& a = probes.back();
      double slope = 0;
      if (probes.size() > 1)
      {
        const ModelProbe& b = probes[probes.size() - 2];
        if (std::abs(a.u - b.u) > 1e-9)
          slope = std::clamp((a.correction - b.correction) / (a.u - b.u), -0.15, 0.15);
      }
      const auto miss = [&](double x) {
        const double d = predicted(x) + a.correction + slope * (x - a.u) - std::log(Target);
        return rate ? -d : d; // increasing in x
      };
      // Bisection over 20 e-folds either side (the value moves by a few
      // percent per e-fold near the target).
      double lo = a.u - 20, hi = a.u + 20;
      if (miss(lo) > 0 || miss(hi) < 0)
        break;
      for (int it = 0; it < 60; ++it)
      {
        const double m = 0.5 * (lo + hi);
        (miss(m) < 0 ? lo : hi) = m;
      }
      const double next = 0.5 * (lo + hi);
      if (std::abs(next - u) < 1e-6)
        break;
      u = next;
    }
    // The probe nearest the target starts the bracketing search.
    double start = lambda0;
    double nearest = std::numeric_limits<double>::infinity();
    for (const ModelProbe& q : probes)
      if (std::abs(std::log(q.value / Target)) < nearest)
      {
        nearest = std::abs(std::log(q.value / Target));
        start = std::exp(q.u);
      }
    return solve(family, start);
  }

  /// The parameter of the last solve (before any bridge), for reports.
  double Parameter = 0;

private:
  Bands<Real>& B;
  const EncoderOptions& Opt;
  std::size_t Fixed;
  int& Passes;
  double Target = 0, Deviation = 0, NumCoefficients = 0;
  Collective* Shared = nullptr;
  double AllCoefficients = 0, AllFixed = 0; ///< over the pieces of a shared target
  const std::vector<std::uint8_t> NoMask;
};

/// Seconds since `t0`.
double since(std::chrono::steady_clock::time_point t0)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Per band, the bits its stream took at steps `s` (without the band's fixed
/// bytes and the coder's flush) over the bits rateAt(subband, step) (per
/// coefficient) predicts; -1 where the prediction is under 256 bits: a band
/// the steps leave (nearly) empty tells nothing about its curve, and its
/// overhead would read as a huge factor that keeps it empty. `median`: the
/// median over the detail bands measured (-1 if none), for the others.
template <class Real, class RateAt>
std::vector<double> codedOverPredicted(
  const Bands<Real>& bands, const std::vector<double>& s, RateAt&& rateAt, double& median)
{
  const int nb = bands.numBands();
  std::vector<double> ratio(nb, -1.0), known;
  for (int b = 0; b < nb; ++b)
  {
    double predicted = 0;
    for (int c = 0; c < 3; ++c)
      predicted += rateAt(3 * b + c, s[3 * b + c]);
    predicted *= static_cast<double>(bands.Refs[b].count * bands.Seq.numPoints);
    const double overhead = 8.0 * (format::BandPreambleSize + 5);
    const double actual = std::max(0.0, 8.0 * static_cast<double>(bands.Payloads[b].size()) - overhead);
    if (predicted < 256)
      continue;
    ratio[b] = actual / predicted;
    if (bands.Refs[b].local > 0)
      known.push_back(ratio[b]);
  }
  median = -1;
  if (!known.empty())
  {
    std::nth_element(known.begin(), known.begin() + known.size() / 2, known.end());
    median = known[known.size() / 2];
  }
  return ratio;
}

/// Corrects the allocator's rate curves by what the real coder spends: the
/// context coder takes less than the zeroth-order entropy the models
/// predict, by a factor that differs from band to band. Codes once with the
/// steps of `lambda` and scales each band's curves by what it really took.
/// Returns false if those steps are too fine to quantize.
template <class Real>
bool calibrateAt(Bands<Real>& bands, Allocator& allocator, double lambda, int& passes,
  double& codingSeconds)
{
  const std::vector<double> s = allocator.forLambda(lambda).steps;
  const auto t0 = std::chrono::steady_clock::now();
  bands.Opt.reportPhase("calibrating the models, pass " + std::to_string(passes + 1));
  const bool ok = bands.quantizeAll(s);
  if (ok)
    bands.codeAll();
  codingSeconds += since(t0);
  if (!ok)
    return false;
  ++passes;
  bands.Opt.reportPasses(passes);
  // A band's factor: its stream's bits over the model's; a band the steps
  // leave (nearly) empty takes the median of the detail bands' factors.
  const int nb = bands.numBands();
  double median;
  const std::vector<double> ratio = codedOverPredicted(
    bands, s, [&](std::size_t i, double q) { return allocator.rateAt(i, q); }, median);
  std::vector<double> bandFactor(nb, 0.0);
  for (int b = 0; b < nb; ++b)
    if (ratio[b] >= 0)
      bandFactor[b] = std::clamp(ratio[b], 0.05, 2.0);
  median = median >= 0 ? std::clamp(median, 0.05, 2.0) : 1.0;
  std::vector<double> factor(s.size(), 1.0);
  for (int b = 0; b < nb; ++b)
    for (int c = 0; c < 3; ++c)
      factor[3 * b + c] = bandFactor[b] > 0 ? bandFactor[b] : median;
  allocator.scaleRates(factor);
  return true;
}

/// The model-based allocation for a rate or KG target with the real coder
/// in the loop. Each pass codes the allocation the model gives for the
/// target (a rate, or the MSE of the KG error) and measures it (bytes, or
/// the reconstruction's error); unless it meets the target, every band's
/// rate curve is corrected by what the band really took against the model's
/// own prediction, through its last two passes in log step (the coder's
/// saving over the model's zeroth-order entropy grows as the steps coarsen:
/// a constant factor measured at one rate is 10-40 % off at another), and the
/// next pass codes the corrected model's allocation. Two or three passes
/// meet the target where a factor measured twice and a bracketing search
/// took five or six, and the correction is measured where the answer lies
/// (the allocation trades the bands better: KG 0-4 % lower at equal rate).
/// Returns the steps coded last (bands.CodedSteps) if they meet the target
/// within the tolerance, else empty: `lambda` is then the corrected model's
/// for the target, and `quantized` false if a pass's steps were too fine to
/// quantize (the corrections went astray).
template <class Real>
std::vector<double> meetTargetByModel(Bands<Real>& bands, Allocator& allocator, const TargetSolver<Real>& solver,
  double fixedBytes, int maxPasses, double& lambda, bool& quantized, int& passes, double& codingSeconds)
{
  quantized = true;
  const int nb = bands.numBands();
  const bool rate = bands.Opt.control == RateControl::Rate;
  const double numCoefficients = solver.numCoefficients();
  const double bandBits = solver.bandBits(), mse = solver.targetMSE();
  const double target = rate ? fixedBytes + bandBits / 8 : bands.Opt.kgError;
  const double tolerance = rate ? bands.Opt.rateTolerance : 0.01;
  // The MSE asked of the model for a KG target: the target's own,
  // corrected by each pass's measured error (the distortion model is a few
  // percent off in some sequences, and the rate corrections do not move it).
  double mseGoal = mse;
  const auto chooseLambda = [&](double guess) {
    if (rate)
      allocator.forRate(bandBits / numCoefficients / guess, &lambda);
    else
      allocator.forDistortion(mseGoal, &lambda);
  };
  // Per band, the last two measurements: mean log2 step, log(actual / model).
  struct Measured
  {
    double x, logFactor;
  };
  std::vector<std::vector<Measured>> history(nb);
  // A first guess: the coder spends about a quarter of the model's entropy
  // up to 2 bpvf on the shared sequences, a larger share above (0.35 at 4
  // bpvf, 0.5 at 8: fewer groups of zeros to skip).
  chooseLambda(0.25 * std::pow(std::max(1.0, 1.5 * bandBits / numCoefficients), 0.55));
  for (int pass = 0; pass < maxPasses; ++pass)
  {
    const std::vector<double> s = allocator.forLambda(lambda).steps;
    const auto t0 = std::chrono::steady_clock::now();
    bands.Opt.reportPhase("rate control, pass " + std::to_string(passes + 1));
    const bool ok = bands.quantizeAll(s);
    double value = ok ? fixedBytes + static_cast<double>(bands.codeAll()) : 0;
    codingSeconds += since(t0);
    if (ok && !rate)
    {
      double sse = 0, largest = 0;
      bands.measureError(sse, largest);
      value = 100 * std::sqrt(sse / solver.deviation());
    }
    if (!ok)
    {
      quantized = false;
      return {};
    }
    ++passes;
    bands.Opt.reportPasses(passes);
    // Each band's mean log2 step, and how far the steps moved since the
    // pass before (a mean over the bands weighted by their bytes).
    std::vector<double> xs(nb, 0.0);
    double moved = 0, weight = 0;
    for (int b = 0; b < nb; ++b)
    {
      for (int c = 0; c < 3; ++c)
        xs[b] += std::log2(s[3 * b + c]) / 3;
      if (!history[b].empty())
      {
        const double w = static_cast<double>(bands.Payloads[b].size());
        moved += w * std::abs(xs[b] - history[b].back().x);
        weight += w;
      }
    }
    moved = weight > 0 ? moved / weight : 0;
    // Met: unless this is the first pass, whose allocation by the model
    // alone trades the bands worse (it only measures), or the steps moved
    // far from where the corrections were measured (then the corrections
    // at these steps are measured too, one pass more, unless this is the
    // last: a KG target accepted there took 3 % more bytes on vlasic-crane).
    if (pass > 0 && std::abs(value / target - 1) <= tolerance && (moved <= 0.35 || pass + 1 == maxPasses))
      return s;
    if (!rate && value > 0)
      mseGoal *= target / value; // half the correction in KG: the rates move it too
    // What each band took against the model's own curve; a band the steps
    // leave (nearly) empty takes the median of the detail bands.
    double median;
    const std::vector<double> ratio = codedOverPredicted(
      bands, s, [&](std::size_t i, double q) { return allocator.modelRateAt(i, q); }, median);
    for (int b = 0; b < nb; ++b)
    {
      if (ratio[b] < 0)
        continue;
      std::vector<Measured>& h = history[b];
      if (h.size() == 2)
        h.erase(h.begin());
      h.push_back({ xs[b], std::log(std::clamp(ratio[b], 0.02, 3.0)) });
    }
    median = std::log(median >= 0 ? std::clamp(median, 0.02, 3.0) : 0.3);
    for (int b = 0; b < nb; ++b)
    {
      // The factor through the band's last two passes, held constant
      // beyond half an octave outside them: the allocator seeks out
      // whatever a curve gets wrong, and an extrapolated slope would send a
      // band's step far from anything measured. The slope is bounded to the
      // one physical direction, the saving growing as the steps coarsen
      // (and slightly the other way, for the bands' fixed bytes).
      const std::vector<Measured>& h = history[b];
      double f = median, slope = 0, at = 0, from = -1e9, to = 1e9;
      if (!h.empty())
      {
        f = h.back().logFactor;
        at = h.back().x;
        // One pass: the slope the shared sequences show (-0.12 to -0.20 per
        // octave of step in detail bands, -0.02 to -0.06 in the
        // approximation), which halves the second pass's miss.
        slope = bands.Refs[b].local > 0 ? -0.15 : -0.04;
        from = at - 1.5;
        to = at + 1.5;
        if (h.size() == 2 && std::abs(h[1].x - h[0].x) > 0.05)
        {
          slope = std::clamp((h[1].logFactor - h[0].logFactor) / (h[1].x - h[0].x), -0.5, 0.1);
          from = std::min(h[0].x, h[1].x) - 0.5;
          to = std::max(h[0].x, h[1].x) + 0.5;
        }
      }
      for (int c = 0; c < 3; ++c)
        allocator.correctRates(3 * b + c, f, slope, at, from, to);
    }
    chooseLambda(1.0);
  }
  return {};
}

/// The model-based allocation for a rate, calibrated on the real coder near
/// that rate (`rounds` times; the first guess assumes the coder takes 0.6 of
/// the entropy). Returns the lambda to start the search from.
template <class Real>
double calibrateModel(Bands<Real>& bands, Allocator& allocator, double bitsPerCoefficient,
  int rounds, int& passes, double& codingSeconds)
{
  double lambda;
  allocator.forRate(bitsPerCoefficient / 0.6, &lambda);
  for (int round = 0; round < rounds; ++round)
  {
    if (!calibrateAt(bands, allocator, lambda, passes, codingSeconds))
      break;
    allocator.forRate(bitsPerCoefficient, &lambda);
  }
  return lambda;
}

/// The operational allocation: each band coded at 33 steps around `around`
/// (two octaves either way), its real bits and its coefficient error times
/// its synthesis gain measured, and for each lambda the best step of every
/// band taken from these measurements. Returns the steps whose predicted
/// total (bits, or reconstruction squared error) meets `bandBits` or
/// `squaredError` (whichever is positive).
template <class Real>
std::vector<double> operationalSteps(Bands<Real>& bands, const std::vector<double>& around,
  double bandBits, double squaredError, int& passes)
{
  constexpr int Half = 16, PointsPerOctave = 8;
  const int nb = bands.numBands();
  std::vector<std::vector<double>> bits(nb), dist(nb);
  for (int k = -Half; k <= Half; ++k)
  {
    std::vector<double> s = around;
    for (double& q : s)
      q *= std::exp2(double(k) / PointsPerOctave);
    if (!bands.quantizeAll(s))
    {
      for (int b = 0; b < nb; ++b)
      {
        bits[b].push_back(std::numeric_limits<double>::infinity());
        dist[b].push_back(0);
      }
      continue;
    }
    bands.codeAll();
    ++passes;
    std::vector<double> sse = bands.bandSquaredErrors();
    for (int b = 0; b < nb; ++b)
    {
      bits[b].push_back(8.0 * static_cast<double>(bands.Payloads[b].size()));
      dist[b].push_back(bands.Refs[b].gain * sse[b]);
    }
  }
  auto choose = [&](double lambda, double& totalBits, double& totalDist) {
    std::vector<int> pick(nb);
    totalBits = totalDist = 0;
    for (int b = 0; b < nb; ++b)
    {
      int best = 0;
      for (int k = 1; k <= 2 * Half; ++k)
        if (dist[b][k] + lambda * bits[b][k] < dist[b][best] + lambda * bits[b][best])
          best = k;
      pick[b] = best;
      totalBits += bits[b][best];
      totalDist += dist[b][best];
    }
    return pick;
  };
  // Bisection on log(lambda): the bits fall and the error grows with it.
  double lo = -80, hi = 80, tb, td;
  for (int it = 0; it < 200; ++it)
  {
    const double m = 0.5 * (lo + hi);
    choose(std::exp(m), tb, td);
    const bool tooMuch = bandBits > 0 ? tb > bandBits : td < squaredError;
    (tooMuch ? lo : hi) = m;
  }
  const std::vector<int> pick = choose(std::exp(hi), tb, td);
  std::vector<double> steps = around;
  for (int b = 0; b < nb; ++b)
    for (int c = 0; c < 3; ++c)
      steps[3 * b + c] *= std::exp2(double(pick[b] - Half) / PointsPerOctave);
  return steps;
}

template <class Real>
CodedBands codeBandsTyped(const Sequence& seq, const EncoderOptions& opt,
  const std::vector<SegmentSpan>& segments, std::size_t fixedBytes, const CodingOrder* mesh,
  bool counted, Sequence* consume)
{
  CodedBands out;
  out.segments = segments;
  auto t0 = std::chrono::steady_clock::now();
  opt.reportPhase("forward transform, " + std::to_string(segments.front().levels) + " levels" +
    (segments.size() > 1 ? ", " + std::to_string(segments.size()) + " time segments" : ""));
  const bool measured = opt.control == RateControl::KGError || opt.control == RateControl::MaxError;
  Bands<Real> bands(seq, opt, segments, mesh, counted, measured ? nullptr : consume);
  out.transformSeconds = since(t0);
  opt.reportProgress(0.05);
  if (opt.control != RateControl::Step && opt.allocation == Allocation::Model)
    opt.reportPhase("model-based allocation");
  std::vector<double> steps;
  if (opt.control == RateControl::Step)
  {
    steps = bands.uniformSteps(opt.step);
  }
  else
  {
    TargetSolver<Real> solver(bands, opt, fixedBytes, out.passes);
    const bool rate = opt.control == RateControl::Rate;
    const StepFamily uniform = [&](double q) { return bands.uniformSteps(q); };
    const double q0 = solver.commonStart(rate ? 1e-3 * bands.spread() : std::sqrt(12 * solver.targetMSE()));
    switch (opt.allocation)
    {
      case Allocation::Uniform:
        steps = solver.solve(uniform, q0);
        break;
      case Allocation::Model:
      {
        t0 = std::chrono::steady_clock::now();
        Allocator allocator(bands.models());
        double lambda, coding = 0; // the calibration's coding passes are the coder's time
        // A rate or KG target of one piece: the corrected model in the loop.
        // (The pieces' shared target keeps the calibration and the search,
        // which every piece runs alike.)
        bool byModel = !opt.sharesTarget() && (rate || opt.control == RateControl::KGError);
        bool quantized = true;
        if (byModel)
        {
          steps = meetTargetByModel(bands, allocator, solver, static_cast<double>(fixedBytes), 3, lambda,
            quantized, out.passes, coding);
          if (!steps.empty())
          {
            out.parameter = lambda;
            out.allocationSeconds = since(t0) - coding;
            break;
          }
          // Not met in 3 passes (a family that jumps near the target): the
          // search below, on the corrected model. Steps too fine to
          // quantize: the corrections went astray, and the calibration
          // starts again on a fresh model.
          if (!quantized)
          {
            allocator = Allocator(bands.models());
            byModel = false;
          }
        }
        if (!byModel && rate)
          lambda = calibrateModel(bands, allocator, solver.bandBits() / solver.numCoefficients(),
            2, out.passes, coding);
        else if (!byModel)
        {
          // Calibrated too: the trade between subbands rests on their rate
          // curves, which the raw models put off by a factor that differs
          // from band to band (uncalibrated, a KG target took 1-6 % more
          // bytes than a rate target reaching the same error).
          allocator.forDistortion(solver.targetMSE(), &lambda);
          for (int round = 0; round < 2; ++round)
          {
            if (!calibrateAt(bands, allocator, lambda, out.passes, coding))
              break;
            allocator.forDistortion(solver.targetMSE(), &lambda);
          }
        }
        out.allocationSeconds = since(t0) - coding;
        const StepFamily model = [&](double l) {
          const auto t1 = std::chrono::steady_clock::now();
          std::vector<double> s = allocator.forLambda(l).steps;
          out.allocationSeconds += since(t1);
          return s;
        };
        steps = solver.solveModel(allocator, model, solver.commonStart(lambda));
        break;
      }
      case Allocation::Operational:
      {
        // Around the uniform solution, measured band by band; then the
        // steps scaled together to meet the target exactly.
        std::vector<double> base = solver.solve(uniform, q0);
        if (opt.control != RateControl::MaxError) // the max error does not add up over bands
        {
          base = operationalSteps(bands, base, rate ? solver.bandBits() : 0,
            rate ? 0 : solver.targetMSE() * solver.numCoefficients(), out.passes);
        }
        const StepFamily scaled = [&](double m) {
          std::vector<double> s = base;
          for (double& x : s)
            x *= m;
          return s;
        };
        steps = solver.solve(scaled, 1.0);
        break;
      }
    }
    out.parameter = solver.Parameter;
  }
  if (opt.shared.collective)
    opt.shared.collective->done(); // what follows is this piece's own
  if (bands.CodedSteps == steps)
  {
    out.bytes = bands.payloadBytes();
  }
  else
  {
    opt.reportPhase("coding the subbands");
    if (!bands.quantizeAll(steps))
    {
      throw Error("The quantization steps are too small for these coordinates: choose a larger "
                  "step or a lower rate.");
    }
    out.bytes = bands.codeAll();
    ++out.passes;
    opt.reportPasses(out.passes);
  }
  out.quantizers = bands.Quantizers;
  out.payloads = std::move(bands.Payloads);
  return out;
}

/// What the model, calibrated on one coding pass, predicts for `levels`:
/// the reconstruction MSE at the target rate, or the rate at the target
/// distortion (lower is better).
template <class Real>
double predictedCost(
  const Sequence& seq, const EncoderOptions& opt, int levels, const CodingOrder* mesh)
{
  const std::vector<SegmentSpan> spans = splitSegments(seq.numFrames,
    opt.segmentFrames < seq.numFrames ? opt.segmentFrames : 0, levels);
  Bands<Real> bands(seq, opt, spans, mesh, spans.size() > 1);
  Allocator allocator(bands.models());
  const double numCoefficients = 3.0 * seq.numPoints * seq.numFrames;
  int passes = 0;
  double coding = 0;
  if (opt.control == RateControl::Rate)
  {
    const double bits = opt.rate / 3;
    return allocator.forLambda(calibrateModel(bands, allocator, bits, 1, passes, coding)).distortion;
  }
  const double mse = opt.control == RateControl::KGError
    ? std::pow(opt.kgError / 100, 2) * bands.deviation() / numCoefficients
    : opt.control == RateControl::MaxError ? opt.maxError * opt.maxError / 12
                                           : opt.step * opt.step / 12;
  double lambda;
  allocator.forDistortion(mse, &lambda);
  calibrateAt(bands, allocator, lambda, passes, coding);
  return allocator.forDistortion(mse).rate;
}

template <class Real>
SegmentModel modelSegmentTyped(const Sequence& seq, const EncoderOptions& opt, int levels,
  const CodingOrder* mesh, double bitsPerCoefficient, double anchorLambda, Sequence* consume)
{
  // A rate target measures bytes only: the coordinates may be transformed
  // in place. A distortion target compares with them.
  const bool rate = bitsPerCoefficient > 0;
  SegmentModel m;
  m.coefficients = 3.0 * static_cast<double>(seq.numPoints) * static_cast<double>(seq.numFrames);
  Bands<Real> bands(seq, opt, { SegmentSpan{ 0, seq.numFrames, levels } }, mesh, true,
    rate ? consume : nullptr);
  m.allocator = std::make_unique<Allocator>(bands.models());
  m.deviation = rate && consume ? 0.0 : bands.deviation();
  int passes = 0;
  double coding = 0;
  // One calibration near the target, then one pass coded with the
  // calibrated family at the lambda it gives for the target: that pass is
  // the anchor of the predictions (predictedBytes), measured in the very
  // family of steps the second pass takes its steps from.
  const double mse = opt.control == RateControl::KGError
    ? std::pow(opt.kgError / 100, 2) * m.deviation / m.coefficients
    : opt.control == RateControl::MaxError ? opt.maxError * opt.maxError / 12
                                           : opt.step * opt.step / 12;
  double lambda = anchorLambda;
  if (anchorLambda > 0)
    calibrateAt(bands, *m.allocator, lambda, passes, coding);
  else if (bitsPerCoefficient > 0)
    m.allocator->forRate(bitsPerCoefficient / 0.6, &lambda);
  else
    m.allocator->forDistortion(mse, &lambda);
  if (anchorLambda <= 0 && calibrateAt(bands, *m.allocator, lambda, passes, coding))
  {
    if (bitsPerCoefficient > 0)
      m.allocator->forRate(bitsPerCoefficient, &lambda);
    else
      m.allocator->forDistortion(mse, &lambda);
  }
  const auto anchorAt = [&](double l) {
    m.lambda = l;
    if (bands.quantizeAll(m.allocator->forLambda(l).steps))
    {
      m.anchorBytes = static_cast<double>(bands.codeAll());
      if (!rate)
      {
        double mx;
        bands.measureError(m.anchorSquaredError, mx);
      }
    }
  };
  anchorAt(lambda);
  // A segment anchored on its own target (the first one) must be anchored
  // near it: a first guess off by half would misjudge every segment after.
  const double target = bitsPerCoefficient * m.coefficients / 8;
  for (int round = 0; round < 2 && anchorLambda <= 0 && bitsPerCoefficient > 0 && m.anchorBytes > 0 &&
       std::abs(m.anchorBytes / target - 1) > 0.03;
       ++round)
  {
    const double r0 = m.allocator->forLambda(m.lambda).rate, r1 = m.allocator->forLambda(1.1 * m.lambda).rate;
    const double slope = std::log(r1 / r0) / std::log(1.1);
    if (!(slope < -0.01))
      break;
    const double next = m.lambda * std::pow(target / m.anchorBytes, 1 / slope);
    calibrateAt(bands, *m.allocator, next, passes, coding);
    anchorAt(next);
  }
  return m;
}

} // namespace

SegmentModel modelSegment(const Sequence& segment, const EncoderOptions& opt, int levels,
  const CodingOrder* mesh, double bitsPerCoefficient, double anchorLambda, Sequence* consume)
{
  return segment.scalar == ScalarKind::Float32
    ? modelSegmentTyped<float>(segment, opt, levels, mesh, bitsPerCoefficient, anchorLambda, consume)
    : modelSegmentTyped<double>(segment, opt, levels, mesh, bitsPerCoefficient, anchorLambda, consume);
}

double SegmentModel::predictedBytes(double lambda) const
{
  // The models' curve, through what the coder took at the anchor.
  const double model = allocator->forLambda(lambda).rate;
  const double at = allocator->forLambda(this->lambda).rate;
  return anchorBytes > 0 && at > 0 ? anchorBytes * model / at : model / 8 * coefficients;
}

double SegmentModel::predictedSquaredError(double lambda) const
{
  const double model = allocator->forLambda(lambda).distortion;
  const double at = allocator->forLambda(this->lambda).distortion;
  return anchorSquaredError > 0 && at > 0 ? anchorSquaredError * model / at : model * coefficients;
}

/// SegmentCoder's two precisions behind one interface.
struct SegmentCoder::Internal
{
  virtual ~Internal() = default;
  virtual CodedBands code(const std::vector<double>& steps, double* squaredError) = 0;
};

namespace
{
template <class Real>
struct TypedSegmentCoder : SegmentCoder::Internal
{
  TypedSegmentCoder(const Sequence& seq, const EncoderOptions& opt, int levels,
    const CodingOrder* mesh, Sequence* consume)
    : Span{ SegmentSpan{ 0, seq.numFrames, levels } }
    , B(seq, opt, Span, mesh, true, consume)
    , Consumed(consume != nullptr)
  {
  }
  CodedBands code(const std::vector<double>& steps, double* squaredError) override
  {
    CodedBands out;
    out.segments = Span;
    if (!B.quantizeAll(steps))
    {
      throw Error("The quantization steps are too small for these coordinates: choose a larger "
                  "step or a lower rate.");
    }
    out.bytes = B.codeAll();
    out.passes = 1;
    if (squaredError)
    {
      if (Consumed)
        throw Error("Internal error: the error of a segment whose coordinates were consumed.");
      double mx;
      B.measureError(*squaredError, mx);
    }
    out.quantizers = B.Quantizers;
    out.payloads = B.Payloads; // kept: the coder may be asked again
    return out;
  }
  std::vector<SegmentSpan> Span;
  Bands<Real> B;
  bool Consumed;
};
} // namespace

SegmentCoder::SegmentCoder(const Sequence& segment, const EncoderOptions& opt, int levels,
  const CodingOrder* mesh, Sequence* consume)
{
  if (segment.scalar == ScalarKind::Float32)
    I = std::make_unique<TypedSegmentCoder<float>>(segment, opt, levels, mesh, consume);
  else
    I = std::make_unique<TypedSegmentCoder<double>>(segment, opt, levels, mesh, consume);
}

SegmentCoder::~SegmentCoder() = default;

CodedBands SegmentCoder::code(const std::vector<double>& steps, double* squaredError)
{
  return I->code(steps, squaredError);
}

CodedBands codeBands(const Sequence& seq, const EncoderOptions& opt,
  const std::vector<SegmentSpan>& segments, std::size_t fixedBytes, const CodingOrder* mesh,
  bool counted, Sequence* consume)
{
  return seq.scalar == ScalarKind::Float32
    ? codeBandsTyped<float>(seq, opt, segments, fixedBytes, mesh, counted, consume)
    : codeBandsTyped<double>(seq, opt, segments, fixedBytes, mesh, counted, consume);
}

int chooseLevels(const Sequence& seq, const EncoderOptions& opt, const CodingOrder* mesh)
{
  // The paper found 4 levels best for short sequences and 7 for a long one;
  // the models decide between 1 and min(8, floor(log2 T)) (T of a segment).
  const std::size_t span = opt.segmentFrames ? std::min(opt.segmentFrames, seq.numFrames) : seq.numFrames;
  const int top = std::min(8, maxLevels(span));
  int best = 0;
  double bestCost = std::numeric_limits<double>::infinity();
  for (int n = 1; n <= top; ++n)
  {
    const double cost = seq.scalar == ScalarKind::Float32
      ? predictedCost<float>(seq, opt, n, mesh)
      : predictedCost<double>(seq, opt, n, mesh);
    if (cost < bestCost)
    {
      bestCost = cost;
      best = n;
    }
  }
  return best;
}

} // namespace twc
