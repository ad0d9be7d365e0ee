// SPDX-License-Identifier: BSD-3-Clause
#include "twcRateControl.h"

#include "twcAllocator.h"
#include "twcBandCoder.h"
#include "twcFormat.h"
#include "twcParallel.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>

namespace twc
{

namespace
{

std::string str(double v)
{
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

void report(const EncoderOptions& o, double fraction)
{
  if (o.progress)
  {
    o.progress(std::min(1.0, fraction));
  }
}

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
/// reconstruct it for any set of steps.
template <class Real>
class Bands
{
public:
  Bands(const Sequence& seq, const EncoderOptions& opt, int levels)
    : Seq(seq)
    , Opt(opt)
    , Layout(seq.numFrames, levels)
    , FrameSize(seq.valuesPerFrame())
  {
    Coefficients = pointsOf<Real>(seq);
    forwardTransform(Coefficients.data(), seq.numFrames, FrameSize, opt.scheme, levels);
    Gains = synthesisGains(seq.numFrames, opt.scheme, levels);
    Indices.resize(Coefficients.size());
    Payloads.resize(Layout.numBands());
    Quantizers.resize(Layout.numBands());
  }

  int numSubbands() const { return 3 * Layout.numBands(); }

  /// The models the allocator works from, one per coordinate subband.
  std::vector<SubbandModel> models() const
  {
    const std::vector<double> gains =
      Opt.paperWeights ? paperGains(Opt.scheme, Layout.levels) : Gains;
    std::vector<SubbandModel> m(numSubbands());
    parallelFor(m.size(), 1, [&](std::size_t i0, std::size_t i1) {
      for (std::size_t i = i0; i < i1; ++i)
      {
        const int b = static_cast<int>(i / 3), c = static_cast<int>(i % 3);
        const Real* first = Coefficients.data() + Layout.begin[b] * FrameSize;
        const std::size_t n = Layout.count[b] * FrameSize;
        SubbandModel& s = m[i];
        s.gain = gains[b];
        s.share = static_cast<double>(Layout.count[b]) / (3.0 * Layout.numFrames);
        if (b == 0)
        {
          // The approximation is coded as differences along the vertices.
          std::vector<Real> d;
          d.reserve(n / 3);
          for (std::size_t i = 3 + c; i < n; i += 3)
          {
            if (i % FrameSize >= 3)
            {
              d.push_back(first[i] - first[i - 3]);
            }
          }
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

  /// Steps of the uniform allocation for global step q.
  std::vector<double> uniformSteps(double q) const
  {
    std::vector<double> steps(numSubbands());
    for (int i = 0; i < numSubbands(); ++i)
    {
      steps[i] = q / std::sqrt(Gains[i / 3]);
    }
    return steps;
  }

  /// Quantizes every band with `steps`; false if a step is too fine.
  bool quantizeAll(const std::vector<double>& steps)
  {
    const int nb = Layout.numBands();
    std::vector<char> ok(nb, 1);
    parallelFor(nb, 1, [&](std::size_t b0, std::size_t b1) {
      for (std::size_t b = b0; b < b1; ++b)
      {
        for (int c = 0; c < 3; ++c)
        {
          Quantizers[b][c] = QuantizerParams{ steps[3 * b + c], Opt.rounding, 0.0 };
        }
        const std::size_t first = Layout.begin[b] * FrameSize, n = Layout.count[b] * FrameSize;
        ok[b] = quantize(Coefficients.data() + first, n, Quantizers[b].data(), Indices.data() + first);
      }
    });
    return std::all_of(ok.begin(), ok.end(), [](char x) { return x != 0; });
  }

  /// Codes the quantized bands; returns the bytes of all payloads.
  std::size_t codeAll()
  {
    parallelFor(Layout.numBands(), 1, [&](std::size_t b0, std::size_t b1) {
      for (std::size_t b = b0; b < b1; ++b)
      {
        std::vector<std::uint8_t>& out = Payloads[b];
        out.clear();
        out.push_back(static_cast<std::uint8_t>(b));
        out.push_back(static_cast<std::uint8_t>(format::BandCoding::Contextual));
        const std::size_t first = Layout.begin[b] * FrameSize;
        encodeBand(Indices.data() + first, BandView{ Layout.count[b], FrameSize / 3 }, b == 0, out);
      }
    });
    std::size_t bytes = 0;
    for (const auto& p : Payloads)
    {
      bytes += p.size();
    }
    return bytes;
  }

  /// The reconstruction of the quantized bands, exactly as the decoder
  /// computes it, compared with the original: squared error and maximum error.
  void measureError(double& squaredError, double& maxError)
  {
    std::vector<Real> r(Coefficients.size());
    parallelFor(Layout.numBands(), 1, [&](std::size_t b0, std::size_t b1) {
      for (std::size_t b = b0; b < b1; ++b)
      {
        const std::size_t first = Layout.begin[b] * FrameSize, n = Layout.count[b] * FrameSize;
        dequantize(Indices.data() + first, n, Quantizers[b].data(), r.data() + first);
      }
    });
    inverseTransform(r.data(), Layout.numFrames, FrameSize, Opt.scheme, Layout.levels);
    const std::vector<Real>& x = pointsOf<Real>(Seq);
    double sse = 0, mx = 0;
    for (std::size_t i = 0; i < r.size(); ++i)
    {
      const double e = static_cast<double>(x[i]) - static_cast<double>(r[i]);
      sse += e * e;
      mx = std::max(mx, std::abs(e));
    }
    squaredError = sse;
    maxError = mx;
  }

  /// sum over frames and points of |p - E(frame)|^2: the KG error's denominator.
  double deviation() const
  {
    double dev = 0;
    const std::vector<Real>& x = pointsOf<Real>(Seq);
    for (std::size_t t = 0; t < Layout.numFrames; ++t)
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
  /// of the approximation coefficients.
  double spread() const
  {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::size_t i = 0; i < Layout.count[0] * FrameSize; ++i)
    {
      lo = std::min(lo, double(Coefficients[i]));
      hi = std::max(hi, double(Coefficients[i]));
    }
    return hi > lo ? hi - lo : 1.0;
  }

  const Sequence& Seq;
  const EncoderOptions& Opt;
  SubbandLayout Layout;
  std::size_t FrameSize;
  std::vector<Real> Coefficients;
  std::vector<double> Gains;
  std::vector<std::int32_t> Indices;
  std::vector<std::vector<std::uint8_t>> Payloads;
  std::vector<std::array<QuantizerParams, 3>> Quantizers;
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
template <class Measure>
double searchParameter(double x0, double target, bool increasing, double tolerance, bool atMost,
  int maxPasses, int& passes, Measure&& measure, const EncoderOptions& opt)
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
    Probe p{ u, measure(std::exp(u)) };
    probes.push_back(p);
    ++passes;
    report(opt, 0.1 + 0.85 * passes / maxPasses);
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
  while (!good(p) && passes < maxPasses)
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
      if (hi.u - lo.u < 1e-9)
        break;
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
  return std::exp(best->u);
}

template <class Real>
CodedBands codeBandsTyped(
  const Sequence& seq, const EncoderOptions& opt, int levels, std::size_t fixedBytes)
{
  Bands<Real> bands(seq, opt, levels);
  report(opt, 0.05);
  const double vt = static_cast<double>(seq.numPoints) * static_cast<double>(seq.numFrames);
  const double numCoefficients = 3 * vt;

  const bool model = opt.allocation == Allocation::Model && opt.control != RateControl::Step;
  std::unique_ptr<Allocator> allocator;
  if (model)
  {
    allocator = std::make_unique<Allocator>(bands.models());
  }
  auto steps = [&](double x) {
    return model ? allocator->forLambda(x).steps : bands.uniformSteps(x);
  };

  CodedBands out;
  double x = 0;
  const int maxPasses = 40;
  switch (opt.control)
  {
    case RateControl::Step:
      x = opt.step;
      break;
    case RateControl::Rate:
    {
      const double target = opt.rate * vt / 8.0;
      if (target <= static_cast<double>(fixedBytes))
      {
        throw Error("A rate of " + str(opt.rate) +
          " bits per vertex per frame cannot be met: the header, time values and connectivity "
          "alone take " +
          str(8.0 * fixedBytes / vt) + ".");
      }
      const double bandBits = 8.0 * (target - static_cast<double>(fixedBytes));
      double x0 = 1e-3 * bands.spread();
      if (model)
      {
        // The context coder spends less than the zeroth-order entropy the
        // models predict, by a factor that differs from band to band: code
        // once near the target, scale each band's rate curves by what it
        // really took, and allocate again. (The search below corrects
        // whatever remains.)
        allocator->forRate(bandBits / numCoefficients / 0.6, &x0);
        for (int round = 0; round < 2; ++round)
        {
          const std::vector<double> s = steps(x0);
          if (!bands.quantizeAll(s))
            break;
          bands.codeAll();
          ++out.passes;
          std::vector<double> factor(s.size(), 1.0);
          for (int b = 0; b < bands.Layout.numBands(); ++b)
          {
            double predicted = 0;
            for (int c = 0; c < 3; ++c)
              predicted += allocator->rateAt(3 * b + c, s[3 * b + c]);
            predicted *= static_cast<double>(bands.Layout.count[b] * seq.numPoints);
            const double actual = 8.0 * static_cast<double>(bands.Payloads[b].size());
            for (int c = 0; c < 3; ++c)
              factor[3 * b + c] = predicted > 0 ? std::clamp(actual / predicted, 0.05, 2.0) : 1.0;
          }
          allocator->scaleRates(factor);
          allocator->forRate(bandBits / numCoefficients, &x0);
        }
      }
      x = searchParameter(x0, target, false, opt.rateTolerance, false, maxPasses, out.passes,
        [&](double p) {
          if (!bands.quantizeAll(steps(p)))
            return std::numeric_limits<double>::quiet_NaN();
          return static_cast<double>(fixedBytes + bands.codeAll());
        },
        opt);
      break;
    }
    case RateControl::KGError:
    case RateControl::MaxError:
    {
      const bool kg = opt.control == RateControl::KGError;
      const double target = kg ? opt.kgError : opt.maxError;
      if (!(target > 0))
      {
        throw Error(kg ? "The KG error target must be a positive percentage."
                       : "The maximum error must be a positive distance.");
      }
      const double deviation = bands.deviation();
      if (kg && !(deviation > 0))
      {
        throw Error("The KG error is undefined for a sequence whose frames are single points "
                    "(no deviation from the mean).");
      }
      // The per-coefficient MSE the target stands for, to start the search.
      const double mse = kg ? std::pow(target / 100, 2) * deviation / numCoefficients
                            : target * target / 12;
      const double x0 = model ? [&] {
        double l;
        allocator->forDistortion(mse, &l);
        return l;
      }()
                              : std::sqrt(12 * mse);
      x = searchParameter(x0, target, true, kg ? 0.01 : 0.03, !kg, maxPasses, out.passes,
        [&](double p) {
          if (!bands.quantizeAll(steps(p)))
            return std::numeric_limits<double>::quiet_NaN();
          double sse, mx;
          bands.measureError(sse, mx);
          return kg ? 100 * std::sqrt(sse / deviation) : mx;
        },
        opt);
      break;
    }
  }
  if (!bands.quantizeAll(steps(x)))
  {
    throw Error("The step " + str(x) + " is too small for these coordinates: choose a larger one.");
  }
  out.bytes = bands.codeAll();
  ++out.passes;
  out.parameter = x;
  out.quantizers = bands.Quantizers;
  out.payloads = std::move(bands.Payloads);
  return out;
}

/// What the model predicts for `levels`: the reconstruction MSE at the
/// target rate, or the rate at the target distortion (lower is better).
template <class Real>
double predictedCost(const Sequence& seq, const EncoderOptions& opt, int levels)
{
  Bands<Real> bands(seq, opt, levels);
  const Allocator allocator(bands.models());
  const double numCoefficients = 3.0 * seq.numPoints * seq.numFrames;
  switch (opt.control)
  {
    case RateControl::Rate:
      return allocator.forRate(opt.rate / 3 / 0.6).distortion;
    case RateControl::KGError:
      return allocator.forDistortion(std::pow(opt.kgError / 100, 2) * bands.deviation() / numCoefficients).rate;
    case RateControl::MaxError:
      return allocator.forDistortion(opt.maxError * opt.maxError / 12).rate;
    case RateControl::Step:
      break;
  }
  const std::vector<double> s = bands.uniformSteps(opt.step);
  double rate = 0;
  const std::vector<SubbandModel> m = bands.models();
  for (std::size_t i = 0; i < m.size(); ++i)
    rate += m[i].share * m[i].model.rate(s[i]);
  return rate;
}

} // namespace

CodedBands codeBands(const Sequence& seq, const EncoderOptions& opt, int levels, std::size_t fixedBytes)
{
  return seq.scalar == ScalarKind::Float32 ? codeBandsTyped<float>(seq, opt, levels, fixedBytes)
                                           : codeBandsTyped<double>(seq, opt, levels, fixedBytes);
}

int chooseLevels(const Sequence& seq, const EncoderOptions& opt)
{
  // The paper found 4 levels best for short sequences and 7 for a long one;
  // the models decide between 1 and min(8, floor(log2 T)).
  const int top = std::min(8, maxLevels(seq.numFrames));
  int best = 0;
  double bestCost = std::numeric_limits<double>::infinity();
  for (int n = 1; n <= top; ++n)
  {
    const double cost = seq.scalar == ScalarKind::Float32 ? predictedCost<float>(seq, opt, n)
                                                          : predictedCost<double>(seq, opt, n);
    if (cost < bestCost)
    {
      bestCost = cost;
      best = n;
    }
  }
  return best;
}

} // namespace twc
