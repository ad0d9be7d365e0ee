// SPDX-License-Identifier: BSD-3-Clause
#include "twcFieldCoder.h"

#include "twcBandCoder.h"
#include "twcByteIO.h"
#include "twcLifting.h"
#include "twcMemory.h"
#include "twcParallel.h"
#include "twcQuantizer.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <cstdio>
#include <limits>

namespace twc
{

namespace
{
/// The lifting scheme of the fields: the paper's choice for geometry.
constexpr WaveletScheme FieldScheme = WaveletScheme::W42;
/// The most levels a field track is lifted by: beyond 4, the approximation
/// frames are few and far apart in time, and the coarse details cost more
/// than they save at the bounds scientists ask for.
constexpr int MaxFieldLevels = 4;
/// The wavelet steps tried, as the RMS error they leave in units of the
/// final quantizer's step (twice the bound): the residual layer corrects
/// what exceeds the bound; finer steps cost more in the bands and less in
/// the residual, and the best mix depends on the field.
constexpr double StepMultipliers[] = { 0.5, 0.7, 1.0, 1.4 };
/// Coded track modes.
constexpr std::uint8_t TrackDirect = 0; ///< the values quantized to the bound, mesh-predicted
constexpr std::uint8_t TrackLifted = 1; ///< wavelet bands, then the residual to the bound

std::size_t valueBytes(int vtkType) { return DataArray::valueSize(vtkType); }

double loadValue(const DataArray& a, std::size_t i) { return a.realValue(i); }

/// Stores `v` in the array's type; returns the value stored, as read back.
double storeValue(DataArray& a, std::size_t i, double v)
{
  if (a.vtkType == 10)
  {
    const float f = static_cast<float>(v);
    std::memcpy(a.values.data() + 4 * i, &f, 4);
    return f;
  }
  std::memcpy(a.values.data() + 8 * i, &v, 8);
  return v;
}

/// The decoded value, computed by this one function in the encoder and the
/// decoder so that both get the same bits (the bound is checked on it).
[[gnu::noinline]] double fieldValue(double center, double twoBound, double lifted, std::int32_t residual)
{
  return center + twoBound * (lifted + static_cast<double>(residual));
}

/// The components coded together as one track (up to three), and the rest
/// of the layout of a track's buffer: frames x tuples x 3, a padded slot 0.
struct Track
{
  std::vector<int> components; ///< which array components fill slots 0, 1, 2
};

std::vector<Track> makeTracks(const std::vector<std::uint8_t>& constant)
{
  std::vector<Track> tracks;
  for (std::size_t c = 0; c < constant.size(); ++c)
  {
    if (constant[c])
      continue;
    if (tracks.empty() || tracks.back().components.size() == 3)
      tracks.emplace_back();
    tracks.back().components.push_back(static_cast<int>(c));
  }
  return tracks;
}

/// The wavelet reconstruction of a lifted track's indices (zeros for a
/// direct track), shared by encoder and decoder.
void reconstructLifted(const std::int32_t* q, std::size_t frames, std::size_t tuples, int levels,
  const std::vector<double>& steps, std::vector<double>& lifted)
{
  const std::size_t fs = 3 * tuples;
  lifted.assign(frames * fs, 0.0);
  if (levels == 0)
    return;
  const SubbandLayout layout(frames, levels);
  for (int b = 0; b < layout.numBands(); ++b)
  {
    const QuantizerParams p{ steps[b], 0.5, 0.0 };
    const QuantizerParams params[3] = { p, p, p };
    dequantize(q + layout.begin[b] * fs, layout.count[b] * fs, params, lifted.data() + layout.begin[b] * fs);
  }
  inverseTransform(lifted.data(), frames, fs, FieldScheme, levels);
}

/// Rounds to the nearest integer; false if it exceeds the coder's range.
bool roundAll(const double* v, std::size_t n, std::int32_t* q)
{
  for (std::size_t i = 0; i < n; ++i)
  {
    const double r = std::nearbyint(v[i]);
    if (!(std::fabs(r) <= MaxQuantizedMagnitude))
      return false;
    q[i] = static_cast<std::int32_t>(r);
  }
  return true;
}

/// One way of coding a track, and what it takes.
struct TrackCoding
{
  std::uint8_t mode = TrackDirect;
  std::uint8_t order = 0; ///< which coding order (FieldOrders)
  int multiplier = -1;    ///< lifted: the index in StepMultipliers
  int levels = 0;
  std::vector<double> steps;
  std::vector<std::vector<std::uint8_t>> bands; ///< lifted: the wavelet bands, coarse to fine
  std::vector<std::uint8_t> residual;           ///< the values (direct) or the residual
  std::vector<double> lifted;                   ///< the wavelet reconstruction (lifted)
  std::vector<std::int32_t> residualIndices;
  std::size_t bytes = std::numeric_limits<std::size_t>::max();
};

TrackCoding codeDirect(const std::vector<double>& y, std::size_t frames, std::size_t tuples,
  const CodingOrder& order)
{
  TrackCoding c;
  c.residualIndices.resize(y.size());
  if (!roundAll(y.data(), y.size(), c.residualIndices.data()))
    return c; // bytes stays at its maximum: not codable this way
  encodeBand(c.residualIndices.data(), BandView{ frames, tuples }, false, c.residual, &order, true, true);
  c.lifted.assign(y.size(), 0.0);
  c.bytes = c.residual.size();
  return c;
}

TrackCoding codeLifted(const std::vector<double>& y, const std::vector<double>& transformed,
  std::size_t frames, std::size_t tuples, int levels, const std::vector<double>& gains,
  double multiplier, const CodingOrder& order)
{
  TrackCoding c;
  c.mode = TrackLifted;
  c.levels = levels;
  const SubbandLayout layout(frames, levels);
  const std::size_t fs = 3 * tuples;
  std::vector<std::int32_t> q(y.size());
  for (int b = 0; b < layout.numBands(); ++b)
  {
    c.steps.push_back(multiplier / std::sqrt(gains[b]));
    const QuantizerParams p{ c.steps.back(), 0.5, 0.0 };
    const QuantizerParams params[3] = { p, p, p };
    if (!quantize(transformed.data() + layout.begin[b] * fs, layout.count[b] * fs, params,
          q.data() + layout.begin[b] * fs))
      return TrackCoding{};
  }
  std::size_t bytes = 0;
  for (int b = 0; b < layout.numBands(); ++b)
  {
    c.bands.emplace_back();
    encodeBand(q.data() + layout.begin[b] * fs, BandView{ layout.count[b], tuples }, false,
      c.bands.back(), &order, true, true);
    bytes += c.bands.back().size() + 4 + 8;
  }
  reconstructLifted(q.data(), frames, tuples, levels, c.steps, c.lifted);
  std::vector<double> rest(y.size());
  for (std::size_t i = 0; i < y.size(); ++i)
    rest[i] = y[i] - c.lifted[i];
  c.residualIndices.resize(y.size());
  if (!roundAll(rest.data(), rest.size(), c.residualIndices.data()))
    return TrackCoding{};
  encodeBand(c.residualIndices.data(), BandView{ frames, tuples }, false, c.residual, &order, true, true);
  c.bytes = bytes + c.residual.size();
  return c;
}

/// The per-component header of a coded field.
struct ComponentHeader
{
  double bound = 0, center = 0, maxError = 0;
  std::uint8_t constant = 0;
};

void readComponents(ByteReader& r, DataArray& a, std::vector<ComponentHeader>& comps)
{
  comps.resize(static_cast<std::size_t>(a.components));
  a.coding.lossy = true;
  a.coding.bound.clear();
  a.coding.maxError.clear();
  for (ComponentHeader& c : comps)
  {
    c.bound = r.f64();
    c.center = r.f64();
    c.maxError = r.f64();
    c.constant = r.u8();
    if (!(std::isfinite(c.bound) && c.bound >= 0 && std::isfinite(c.center) &&
          std::isfinite(c.maxError) && c.maxError >= 0 && c.constant <= 1 &&
          (c.bound > 0 || c.constant)))
    {
      throw Error("The lossy data array '" + a.name + "' has a damaged bound: the file is corrupt.");
    }
    a.coding.bound.push_back(c.bound);
    a.coding.maxError.push_back(c.maxError);
  }
}
} // namespace

FieldBound FieldBound::parse(const std::string& text)
{
  FieldBound b;
  if (text == "lossless" || text == "exact")
    return b;
  if (text == "drop")
  {
    b.kind = Kind::Drop;
    return b;
  }
  const std::size_t colon = text.find(':');
  const std::string kind = text.substr(0, colon);
  if (colon != std::string::npos && (kind == "abs" || kind == "rel"))
  {
    const std::string number = text.substr(colon + 1);
    char* end = nullptr;
    b.value = std::strtod(number.c_str(), &end);
    if (!number.empty() && end && *end == '\0' && std::isfinite(b.value) && b.value > 0)
    {
      b.kind = kind == "abs" ? Kind::Absolute : Kind::Relative;
      return b;
    }
    throw Error("The bound in '" + text + "' must be a positive number (abs:0.01, rel:1e-3); "
      "'lossless' keeps the values exactly.");
  }
  throw Error("'" + text + "' is not a field bound: give abs:E (every value within E), rel:E "
    "(within E times the range of each component over all steps), lossless or drop.");
}

std::string FieldBound::describe() const
{
  switch (kind)
  {
    case Kind::Absolute:
    {
      if (components.empty())
        return "abs:" + formatNumber(value);
      std::string s = "abs:";
      for (std::size_t c = 0; c < components.size(); ++c)
        s += (c ? "," : "") + formatNumber(components[c]);
      return s;
    }
    case Kind::Relative:
      return "rel:" + formatNumber(value);
    case Kind::Drop:
      return "drop";
    default:
      return "lossless";
  }
}

bool lossyCodable(const DataArray& a)
{
  return a.timeVarying && (a.vtkType == 10 || a.vtkType == 11);
}

std::vector<double> absoluteBounds(const DataArray& a, std::size_t tuples, const FieldBound& bound)
{
  const std::size_t nc = static_cast<std::size_t>(a.components);
  if (bound.kind == FieldBound::Kind::Absolute && !bound.components.empty())
  {
    if (bound.components.size() != nc)
      throw Error("The data array '" + a.name + "' has " + std::to_string(nc) + " components, not " +
        std::to_string(bound.components.size()) + " as its bounds.");
    return bound.components;
  }
  std::vector<double> out(nc, bound.value);
  if (bound.kind != FieldBound::Kind::Relative)
    return out;
  const std::vector<double> r = componentRanges(a);
  for (std::size_t c = 0; c < nc; ++c)
    out[c] = r[2 * c + 1] > r[2 * c] ? bound.value * (r[2 * c + 1] - r[2 * c]) : 0.0;
  (void)tuples;
  return out;
}

std::vector<double> componentRanges(const DataArray& a)
{
  const std::size_t nc = static_cast<std::size_t>(a.components);
  std::vector<double> r;
  for (std::size_t c = 0; c < nc; ++c)
  {
    r.push_back(std::numeric_limits<double>::infinity());
    r.push_back(-std::numeric_limits<double>::infinity());
  }
  if (!(a.vtkType == 10 || a.vtkType == 11))
    return r;
  const std::size_t n = a.values.size() / valueBytes(a.vtkType);
  for (std::size_t i = 0; i < n; ++i)
  {
    const double v = loadValue(a, i);
    if (!std::isfinite(v))
      continue;
    const std::size_t c = i % nc;
    r[2 * c] = std::min(r[2 * c], v);
    r[2 * c + 1] = std::max(r[2 * c + 1], v);
  }
  return r;
}

void encodeFieldValues(const DataArray& a, std::size_t tuples, std::size_t frames,
  const std::vector<double>& bounds, const FieldOrders& orders, std::vector<std::uint8_t>& out,
  std::vector<double>& maxError)
{
  const std::size_t nc = static_cast<std::size_t>(a.components);
  const std::size_t total = tuples * frames * nc;
  // Per component: the centre of its finite values (so that the indices stay
  // small whatever the offset of the data) and whether it is one number.
  std::vector<ComponentHeader> comps(nc);
  {
    std::vector<double> lo(nc, std::numeric_limits<double>::infinity()), hi(nc, -lo[0]);
    for (std::size_t i = 0; i < total; ++i)
    {
      const double v = loadValue(a, i);
      if (std::isfinite(v))
      {
        lo[i % nc] = std::min(lo[i % nc], v);
        hi[i % nc] = std::max(hi[i % nc], v);
      }
    }
    for (std::size_t c = 0; c < nc; ++c)
    {
      comps[c].bound = bounds[c];
      comps[c].center = lo[c] <= hi[c] ? lo[c] + 0.5 * (hi[c] - lo[c]) : 0.0;
      if (lo[c] <= hi[c] && lo[c] == hi[c])
      {
        comps[c].center = lo[c];
        comps[c].constant = 1;
      }
      else if (!(bounds[c] > 0))
      {
        throw Error("The data array '" + a.name + "' has a bound of 0 on component " +
          std::to_string(c) + ", whose values differ: keep it lossless instead.");
      }
    }
  }
  std::vector<std::uint8_t> constant(nc);
  for (std::size_t c = 0; c < nc; ++c)
    constant[c] = comps[c].constant;
  const std::vector<Track> tracks = makeTracks(constant);

  // Each track coded every way, in parallel; the smallest kept.
  const int levels = std::min(MaxFieldLevels, maxLevels(frames));
  const std::vector<double> gains = levels > 0 ? synthesisGains(frames, FieldScheme, levels)
                                               : std::vector<double>();
  const std::size_t fs = 3 * tuples;
  std::vector<std::vector<double>> normalized(tracks.size());
  std::vector<TrackCoding> best(tracks.size());
  for (std::size_t k = 0; k < tracks.size(); ++k)
  {
    std::vector<double>& y = normalized[k];
    y.assign(frames * fs, 0.0);
    for (std::size_t t = 0; t < frames; ++t)
      for (std::size_t v = 0; v < tuples; ++v)
        for (std::size_t s = 0; s < tracks[k].components.size(); ++s)
        {
          const std::size_t c = static_cast<std::size_t>(tracks[k].components[s]);
          const double x = loadValue(a, (t * tuples + v) * nc + c);
          // A value that is not finite is stored exactly below; the track
          // carries the centre in its place.
          y[(t * tuples + v) * 3 + s] =
            std::isfinite(x) ? (x - comps[c].center) / (2 * comps[c].bound) : 0.0;
        }
  }
  std::vector<std::vector<double>> transformed(tracks.size());
  parallelFor(tracks.size(), 1, [&](std::size_t k0, std::size_t k1) {
    for (std::size_t k = k0; k < k1; ++k)
      if (levels > 0)
      {
        transformed[k] = normalized[k];
        forwardTransform(transformed[k].data(), frames, fs, FieldScheme, levels);
      }
  });
  // The search, each stage in parallel over the tracks: the values coded
  // directly in each order; the order that codes them smaller then lifted
  // at the two middle steps; then one step further the way that won (the
  // bytes are close to unimodal in the step).
  const auto better = [](const TrackCoding& x, const TrackCoding& y) { return x.bytes < y.bytes; };
  const auto stage = [&](std::size_t perTrack, const std::function<TrackCoding(std::size_t, std::size_t)>& code) {
    std::vector<TrackCoding> tried(tracks.size() * perTrack);
    parallelFor(tried.size(), 1, [&](std::size_t i0, std::size_t i1) {
      for (std::size_t i = i0; i < i1; ++i)
        tried[i] = code(i / perTrack, i % perTrack);
    });
    for (std::size_t k = 0; k < tracks.size(); ++k)
      for (std::size_t w = 0; w < perTrack; ++w)
      {
        if (better(tried[k * perTrack + w], best[k]))
          best[k] = std::move(tried[k * perTrack + w]);
      }
  };
  stage(NumFieldOrders, [&](std::size_t k, std::size_t o) {
    TrackCoding c = codeDirect(normalized[k], frames, tuples, *orders[o]);
    c.order = static_cast<std::uint8_t>(o);
    return c;
  });
  std::vector<std::uint8_t> order(tracks.size());
  for (std::size_t k = 0; k < tracks.size(); ++k)
    order[k] = best[k].order;
  const auto lifted = [&](std::size_t k, int m) {
    TrackCoding c = codeLifted(normalized[k], transformed[k], frames, tuples, levels, gains,
      StepMultipliers[m], *orders[order[k]]);
    c.order = order[k];
    c.multiplier = m;
    return c;
  };
  if (levels > 0)
  {
    stage(2, [&](std::size_t k, std::size_t w) { return lifted(k, static_cast<int>(w) + 1); });
    stage(1, [&](std::size_t k, std::size_t) {
      // Past the better middle step, if lifting won at all.
      const int m = best[k].mode == TrackLifted ? (best[k].multiplier == 1 ? 0 : 3) : -1;
      return m < 0 ? TrackCoding{} : lifted(k, m);
    });
  }
  for (std::size_t k = 0; k < tracks.size(); ++k)
    if (best[k].bytes == std::numeric_limits<std::size_t>::max())
    {
      throw Error("The data array '" + a.name + "' cannot be coded within its bound: its values "
        "span more than 2^30 times the bound. Give a larger bound or keep it lossless.");
    }

  // The values the decoder will produce, checked against the bound: those
  // that rounding (or a value that is not finite) puts outside are stored
  // exactly.
  DataArray decoded = a;
  for (std::size_t k = 0; k < tracks.size(); ++k)
  {
    const TrackCoding& tc = best[k];
    for (std::size_t t = 0; t < frames; ++t)
      for (std::size_t v = 0; v < tuples; ++v)
        for (std::size_t s = 0; s < tracks[k].components.size(); ++s)
        {
          const std::size_t c = static_cast<std::size_t>(tracks[k].components[s]);
          const std::size_t i = (t * tuples + v) * nc + c, j = (t * tuples + v) * 3 + s;
          storeValue(decoded, i,
            fieldValue(comps[c].center, 2 * comps[c].bound, tc.lifted[j], tc.residualIndices[j]));
        }
  }
  maxError.assign(nc, 0.0);
  std::vector<std::size_t> exceptions;
  for (std::size_t i = 0; i < total; ++i)
  {
    const std::size_t c = i % nc;
    const double x = loadValue(a, i);
    if (comps[c].constant)
      storeValue(decoded, i, comps[c].center);
    const double d = loadValue(decoded, i);
    const double e = std::fabs(x - d);
    if (!std::isfinite(x) || !(e <= comps[c].bound))
    {
      exceptions.push_back(i);
      continue;
    }
    maxError[c] = std::max(maxError[c], e);
  }

  ByteWriter o(out);
  for (std::size_t c = 0; c < nc; ++c)
  {
    o.f64(comps[c].bound);
    o.f64(comps[c].center);
    o.f64(maxError[c]);
    o.u8(comps[c].constant);
  }
  for (std::size_t k = 0; k < tracks.size(); ++k)
  {
    const TrackCoding& tc = best[k];
    o.u8(tc.mode);
    o.u8(tc.order);
    if (tc.mode == TrackLifted)
    {
      o.u8(static_cast<std::uint8_t>(tc.levels));
      for (std::size_t b = 0; b < tc.bands.size(); ++b)
      {
        o.f64(tc.steps[b]);
        o.varint(tc.bands[b].size());
        o.bytes(tc.bands[b].data(), tc.bands[b].size());
      }
    }
    o.varint(tc.residual.size());
    o.bytes(tc.residual.data(), tc.residual.size());
  }
  o.varint(exceptions.size());
  const std::size_t w = valueBytes(a.vtkType);
  std::size_t previous = 0;
  for (std::size_t i : exceptions)
  {
    o.varint(i - previous);
    o.bytes(a.values.data() + i * w, w);
    previous = i + 1;
  }
}

void describeFieldValues(ByteReader& r, DataArray& a)
{
  std::vector<ComponentHeader> comps;
  readComponents(r, a, comps);
}

void decodeFieldValues(ByteReader& r, DataArray& a, std::size_t tuples, std::size_t frames,
  const FieldOrders& orders)
{
  if (!(a.vtkType == 10 || a.vtkType == 11) || !a.timeVarying)
  {
    throw Error("The lossy data array '" + a.name + "' is not of float values: the file is corrupt.");
  }
  std::vector<ComponentHeader> comps;
  readComponents(r, a, comps);
  const std::size_t nc = static_cast<std::size_t>(a.components);
  const std::size_t total = tuples * frames * nc;
  if (orders[0]->size() != tuples || orders[1]->size() != tuples)
  {
    throw Error("The lossy data array '" + a.name + "' does not match the mesh: the file is corrupt.");
  }
  std::vector<std::uint8_t> constant(nc);
  for (std::size_t c = 0; c < nc; ++c)
    constant[c] = comps[c].constant;
  const std::vector<Track> tracks = makeTracks(constant);
  const std::size_t fs = 3 * tuples;
  a.values.assign(total * valueBytes(a.vtkType), 0);
  for (std::size_t c = 0; c < nc; ++c)
    if (comps[c].constant)
      for (std::size_t i = c; i < total; i += nc)
        storeValue(a, i, comps[c].center);
  std::vector<std::int32_t> q, residual;
  std::vector<double> lifted;
  for (const Track& track : tracks)
  {
    const std::uint8_t mode = r.u8();
    const std::uint8_t which = r.u8();
    if (which >= NumFieldOrders)
      throw Error("The lossy data array '" + a.name + "' uses an unknown coding order: the file is corrupt.");
    const CodingOrder& order = *orders[which];
    int levels = 0;
    std::vector<double> steps;
    q.assign(frames * fs, 0);
    if (mode == TrackLifted)
    {
      levels = r.u8();
      if (levels < 1 || levels > std::min(MaxFieldLevels, maxLevels(frames)))
        throw Error("The lossy data array '" + a.name + "' has a damaged track: the file is corrupt.");
      const SubbandLayout layout(frames, levels);
      for (int b = 0; b < layout.numBands(); ++b)
      {
        steps.push_back(r.f64());
        if (!(std::isfinite(steps.back()) && steps.back() > 0))
          throw Error("The lossy data array '" + a.name + "' has a damaged step: the file is corrupt.");
        const std::uint64_t n = r.varint();
        r.need(static_cast<std::size_t>(n));
        const std::uint8_t* p = r.take(static_cast<std::size_t>(n));
        const BandView view{ layout.count[b], tuples };
        checkBandStream(p, static_cast<std::size_t>(n), view);
        decodeBand(p, static_cast<std::size_t>(n), view, false, q.data() + layout.begin[b] * fs, &order, true, true);
      }
    }
    else if (mode != TrackDirect)
    {
      throw Error("The lossy data array '" + a.name + "' uses an unknown coding: the file is corrupt.");
    }
    reconstructLifted(q.data(), frames, tuples, levels, steps, lifted);
    const std::uint64_t n = r.varint();
    r.need(static_cast<std::size_t>(n));
    const std::uint8_t* p = r.take(static_cast<std::size_t>(n));
    const BandView view{ frames, tuples };
    checkBandStream(p, static_cast<std::size_t>(n), view);
    residual.assign(frames * fs, 0);
    decodeBand(p, static_cast<std::size_t>(n), view, false, residual.data(), &order, true, true);
    for (std::size_t t = 0; t < frames; ++t)
      for (std::size_t v = 0; v < tuples; ++v)
        for (std::size_t s = 0; s < track.components.size(); ++s)
        {
          const std::size_t c = static_cast<std::size_t>(track.components[s]);
          const std::size_t j = (t * tuples + v) * 3 + s;
          const double value = fieldValue(comps[c].center, 2 * comps[c].bound, lifted[j], residual[j]);
          if (!std::isfinite(value))
            throw Error("The lossy data array '" + a.name + "' decodes to a value that is not finite: "
              "the file is corrupt.");
          storeValue(a, (t * tuples + v) * nc + c, value);
        }
  }
  const std::uint64_t count = r.varint();
  const std::size_t w = valueBytes(a.vtkType);
  if (count > total || count > r.remaining() / (w + 1))
  {
    throw Error("The lossy data array '" + a.name + "' lists more exact values than it can hold: the "
      "file is corrupt.");
  }
  std::size_t next = 0;
  for (std::uint64_t e = 0; e < count; ++e)
  {
    const std::uint64_t gap = r.varint();
    if (gap >= total - next)
      throw Error("The lossy data array '" + a.name + "' has a damaged exact value: the file is corrupt.");
    const std::size_t i = next + static_cast<std::size_t>(gap);
    std::memcpy(a.values.data() + i * w, r.take(w), w);
    next = i + 1;
  }
}

namespace
{
/// Lines between the cells that share a face: the cells' own mesh.
CellArray cellLinks(const CellArray& cells, std::size_t numPoints)
{
  const std::size_t nc = cells.numCells();
  // The points' cells, then for each cell the cells that share enough of
  // its points to share a face.
  std::vector<std::uint32_t> begin(numPoints + 1, 0), incident;
  for (std::int64_t id : cells.connectivity)
    ++begin[static_cast<std::size_t>(id) + 1];
  for (std::size_t p = 0; p < numPoints; ++p)
    begin[p + 1] += begin[p];
  incident.resize(cells.connectivity.size());
  {
    std::vector<std::uint32_t> fill(begin.begin(), begin.end() - 1);
    for (std::size_t c = 0; c < nc; ++c)
      for (std::int64_t k = cells.offsets[c]; k < cells.offsets[c + 1]; ++k)
        incident[fill[static_cast<std::size_t>(cells.connectivity[static_cast<std::size_t>(k)])]++] =
          static_cast<std::uint32_t>(c);
  }
  const auto shared = [](std::uint8_t type) {
    switch (type)
    {
      case 10: case 11: case 12: case 13: case 14: case 15: case 16: case 24: case 25: case 26:
      case 27: case 29: case 32: case 33: case 42:
        return 3; // volume cells: a face has at least 3 points
      case 1: case 2: case 3: case 4: case 21:
        return 1;
      default:
        return 2; // surface cells share an edge
    }
  };
  CellArray links;
  std::vector<std::uint32_t> count(nc, 0), touched;
  for (std::size_t c = 0; c < nc; ++c)
  {
    touched.clear();
    for (std::int64_t k = cells.offsets[c]; k < cells.offsets[c + 1]; ++k)
    {
      const std::size_t p = static_cast<std::size_t>(cells.connectivity[static_cast<std::size_t>(k)]);
      for (std::uint32_t j = begin[p]; j < begin[p + 1]; ++j)
      {
        const std::uint32_t d = incident[j];
        if (d <= c)
          continue;
        if (count[d]++ == 0)
          touched.push_back(d);
      }
    }
    const int need = std::min(shared(cells.types[c]), static_cast<int>(cells.offsets[c + 1] - cells.offsets[c]));
    for (std::uint32_t d : touched)
    {
      if (static_cast<int>(count[d]) >= std::min(need, shared(cells.types[d])))
      {
        links.types.push_back(3); // a line between the two cells
        links.connectivity.push_back(static_cast<std::int64_t>(c));
        links.connectivity.push_back(static_cast<std::int64_t>(d));
        links.offsets.push_back(static_cast<std::int64_t>(links.connectivity.size()));
      }
      count[d] = 0;
    }
  }
  return links;
}
} // namespace

FieldOrderSet makeFieldOrders(const CellArray& cells, std::size_t numPoints, bool cellData,
  const std::vector<std::int64_t>& traversal)
{
  FieldOrderSet set;
  const CellArray links = cellData ? cellLinks(cells, numPoints) : CellArray();
  const CellArray& mesh = cellData ? links : cells;
  const std::size_t n = cellData ? cells.numCells() : numPoints;
  set.orders[0] = !cellData && !traversal.empty() ? makeCodingOrder(mesh, n, traversal) : makeCodingOrder(mesh, n);
  std::vector<std::int64_t> identity(n);
  for (std::size_t i = 0; i < n; ++i)
    identity[i] = static_cast<std::int64_t>(i);
  set.orders[1] = makeCodingOrder(mesh, n, identity);
  return set;
}

} // namespace twc
