// SPDX-License-Identifier: BSD-3-Clause
// Encode then decode small sequences built from the input: a few points and
// frames on a grid, torus, cylinder or random cells (triangles, quads,
// polygons, lines, vertices, 3D cells), float32 or float64, with data
// arrays, and random codec options (wavelet, levels, allocation, coding,
// renumbering, rounding; --step, --rate, --kg-error or --max-error; not
// --levels auto, too slow under the sanitizers).
//
// The decoded sequence must equal, bit for bit, what the encoder's own
// reconstruction gives: the transform, the quantizers the encoder reports
// (EncodeResult::header, with their rounding), dequantization and the
// inverse transform, as twcRateControl.cxx measures its error. On top of
// that: the cells, times and arrays come back exactly, every coordinate is
// within opt.maxError for --max-error, every coefficient within its
// quantizer's maxError() and the steps are step / sqrt(gain) for --step,
// a rate target is met within the encoder's 5 %, and every lower frame rate
// decodes to the reconstruction from its bands. The encoder may refuse a
// target (twc::Error); the decoder may not refuse the encoder's file.
#include "twcFuzz.h"

#include "twcCodec.h"
#include "twcLifting.h"
#include "twcQuantizer.h"

#include <fuzzer/FuzzedDataProvider.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

namespace
{

using twcfuzz::fail;

void addCell(twc::CellArray& cells, std::uint8_t type, std::initializer_list<std::int64_t> ids)
{
  cells.types.push_back(type);
  cells.connectivity.insert(cells.connectivity.end(), ids.begin(), ids.end());
  cells.offsets.push_back(static_cast<std::int64_t>(cells.connectivity.size()));
}

/// A w x h grid of points, its squares as quads or two triangles, wrapped
/// around in x (a cylinder: two boundary loops) and in y too (a torus:
/// genus 1, which takes the valence coder's merges); `flips` reverses the
/// orientation of some cells (the valence coder's repairs).
void grid(twc::Sequence& s, FuzzedDataProvider& in, bool quads, bool wrapX, bool wrapY)
{
  const std::size_t w = in.ConsumeIntegralInRange<std::size_t>(wrapX ? 3 : 1, 6);
  const std::size_t h = in.ConsumeIntegralInRange<std::size_t>(wrapY ? 3 : 1, 6);
  const std::uint32_t flips = in.ConsumeBool() ? in.ConsumeIntegral<std::uint32_t>() : 0;
  s.numPoints = w * h;
  const std::size_t cw = wrapX ? w : w - 1, ch = wrapY ? h : h - 1;
  int c = 0;
  for (std::size_t y = 0; y < ch; ++y)
  {
    for (std::size_t x = 0; x < cw; ++x, ++c)
    {
      auto id = [&](std::size_t i, std::size_t j) { return static_cast<std::int64_t>((j % h) * w + i % w); };
      const std::int64_t a = id(x, y), b = id(x + 1, y), d = id(x + 1, y + 1), e = id(x, y + 1);
      const bool flip = (flips >> (c % 32)) & 1;
      if (quads)
        flip ? addCell(s.cells, 9, { a, e, d, b }) : addCell(s.cells, 9, { a, b, d, e });
      else
      {
        flip ? addCell(s.cells, 5, { a, d, b }) : addCell(s.cells, 5, { a, b, d });
        addCell(s.cells, 5, { a, d, e });
      }
    }
  }
}

/// Random cells of any type over up to 24 points: degenerate, repeated and
/// non-manifold ones included (the general and zstd coders take anything).
void randomCells(twc::Sequence& s, FuzzedDataProvider& in, bool surfaceOnly)
{
  s.numPoints = in.ConsumeIntegralInRange<std::size_t>(1, 24);
  const int n = in.ConsumeIntegralInRange(0, 16);
  auto id = [&] { return in.ConsumeIntegralInRange<std::int64_t>(0, static_cast<std::int64_t>(s.numPoints) - 1); };
  struct Kind
  {
    std::uint8_t type;
    int minSize, maxSize;
  };
  static constexpr Kind Surface[] = { { 5, 3, 3 }, { 9, 4, 4 }, { 7, 3, 7 } };
  static constexpr Kind All[] = { { 5, 3, 3 }, { 9, 4, 4 }, { 7, 3, 7 }, { 1, 1, 1 }, { 2, 1, 4 },
    { 3, 2, 2 }, { 4, 2, 5 }, { 6, 3, 5 }, { 8, 4, 4 }, { 10, 4, 4 }, { 12, 8, 8 }, { 13, 6, 6 },
    { 14, 5, 5 }, { 11, 8, 8 }, { 42, 4, 9 } };
  for (int c = 0; c < n; ++c)
  {
    const Kind k = surfaceOnly ? Surface[in.ConsumeIntegralInRange(0, 2)]
                               : All[in.ConsumeIntegralInRange<int>(0, sizeof(All) / sizeof(All[0]) - 1)];
    const int size = in.ConsumeIntegralInRange(k.minSize, k.maxSize);
    s.cells.types.push_back(k.type);
    for (int j = 0; j < size; ++j)
      s.cells.connectivity.push_back(id());
    s.cells.offsets.push_back(static_cast<std::int64_t>(s.cells.connectivity.size()));
  }
}

template <class Real>
void fillPoints(twc::Sequence& s, FuzzedDataProvider& in, std::vector<Real>& p)
{
  // Base positions, a smooth motion, and jitter from the input; the scale
  // and the offset move the values through the float's precision.
  const double scale = std::pow(10.0, in.ConsumeIntegralInRange(-3, 4));
  const double offset = in.ConsumeBool() ? std::pow(10.0, in.ConsumeIntegralInRange(0, 4)) : 0.0;
  const double amplitude = in.ConsumeIntegralInRange(0, 8) / 4.0, omega = in.ConsumeIntegralInRange(0, 16) / 8.0;
  std::vector<double> base(3 * s.numPoints);
  for (std::size_t v = 0; v < s.numPoints; ++v)
    for (int c = 0; c < 3; ++c)
      base[3 * v + c] = c == 2 ? 0.0 : double(c == 0 ? v % 7 : v / 7) + in.ConsumeIntegral<std::int8_t>() / 256.0;
  p.resize(s.numValues());
  for (std::size_t t = 0; t < s.numFrames; ++t)
    for (std::size_t v = 0; v < s.numPoints; ++v)
      for (int c = 0; c < 3; ++c)
      {
        const double motion = amplitude * std::sin(omega * double(t) + double(v) + c);
        const double jitter = in.ConsumeIntegral<std::int8_t>() / 512.0;
        p[(t * s.numPoints + v) * 3 + c] = static_cast<Real>(offset + scale * (base[3 * v + c] + motion + jitter));
      }
}

twc::DataArray randomArray(const twc::Sequence& s, FuzzedDataProvider& in)
{
  static constexpr int Types[] = { 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 15, 16, 17 };
  twc::DataArray a;
  a.name = in.ConsumeRandomLengthString(8);
  a.association = in.ConsumeBool() ? twc::DataArray::Association::Cell : twc::DataArray::Association::Point;
  a.vtkType = Types[in.ConsumeIntegralInRange<int>(0, sizeof(Types) / sizeof(Types[0]) - 1)];
  a.components = in.ConsumeIntegralInRange(1, 3);
  a.timeVarying = in.ConsumeBool();
  const std::size_t tuples = a.association == twc::DataArray::Association::Point ? s.numPoints : s.cells.numCells();
  a.values.resize(a.frameBytes(tuples) * (a.timeVarying ? s.numFrames : 1));
  // Mostly repeated bytes (what zstd finds in real arrays), some from the input.
  const std::uint8_t fill = in.ConsumeIntegral<std::uint8_t>();
  for (std::size_t i = 0; i < a.values.size(); ++i)
    a.values[i] = (i % 5 == 0 && in.remaining_bytes() > 0) ? in.ConsumeIntegral<std::uint8_t>()
                                                          : static_cast<std::uint8_t>(fill + i / 7);
  return a;
}

/// What the encoder's reconstruction is (twcRateControl.cxx, Bands::
/// measureError) from bands 0..keptBands-1: the coordinates `x` (in the
/// order the encoder coded them), transformed, quantized with the header's
/// quantizers, dequantized and transformed back. Also checks each
/// coefficient against its quantizer's error bound (`checkBound`).
template <class Real>
std::vector<Real> reconstruct(const std::vector<Real>& x, std::size_t numFrames, std::size_t fs,
  const twc::Header& h, int keptBands, bool checkBound)
{
  std::vector<Real> c = x;
  twc::forwardTransform(c.data(), numFrames, fs, h.scheme, h.levels);
  const twc::SubbandLayout layout(numFrames, h.levels);
  std::vector<std::int32_t> q(c.size());
  std::vector<Real> r(layout.framesUpToBand(keptBands - 1) * fs, Real(0));
  for (int b = 0; b < keptBands; ++b)
  {
    const std::size_t first = layout.begin[b] * fs, n = layout.count[b] * fs;
    if (!twc::quantize(c.data() + first, n, h.quantizers[b].data(), q.data() + first))
      fail("roundtrip: the encoder's quantizers overflow on its own coefficients");
    twc::dequantize(q.data() + first, n, h.quantizers[b].data(), r.data() + first);
    if (checkBound)
    {
      for (std::size_t i = 0; i < n; ++i)
      {
        const twc::QuantizerParams& p = h.quantizers[b][i % 3];
        const std::int32_t k = q[first + i];
        const double m = k == 0 ? 0.0 : (std::abs(double(k)) + p.offset) * p.step;
        const double error = std::abs(double(c[first + i]) - (k < 0 ? -m : m));
        if (!(error <= p.maxError() * (1 + 1e-9)))
          fail("roundtrip: a coefficient is quantized beyond its quantizer's maxError()");
      }
    }
  }
  twc::inverseTransform(r.data(), numFrames, fs, h.scheme, h.levels, keptBands);
  return r;
}

bool sameBits(const void* a, const void* b, std::size_t n)
{
  return n == 0 || std::memcmp(a, b, n) == 0;
}

/// Cells as a sorted list of (type, ids rotated to start at their smallest
/// id, orientation kept), with ids mapped through `map` (identity if empty).
std::vector<std::vector<std::int64_t>> canonicalCells(const twc::CellArray& cells, const std::vector<std::int64_t>& map)
{
  std::vector<std::vector<std::int64_t>> out;
  for (std::size_t c = 0; c < cells.numCells(); ++c)
  {
    std::vector<std::int64_t> ids(cells.connectivity.begin() + cells.offsets[c],
      cells.connectivity.begin() + cells.offsets[c + 1]);
    for (std::int64_t& v : ids)
      v = map.empty() ? v : map[v];
    std::rotate(ids.begin(), std::min_element(ids.begin(), ids.end()), ids.end());
    ids.insert(ids.begin(), cells.types[c]);
    out.push_back(std::move(ids));
  }
  std::sort(out.begin(), out.end());
  return out;
}

template <class Real>
void check(const twc::Sequence& s, const twc::EncoderOptions& opt, const twc::EncodeResult& e,
  FuzzedDataProvider& in)
{
  const twc::Header& h = e.header;
  const std::size_t V = s.numPoints, T = s.numFrames, fs = 3 * V;
  const std::vector<std::int64_t>& order = e.pointOrder; // decoded point i is original order[i]
  if (!order.empty() && order.size() != V)
    fail("roundtrip: the encoder's point order is not one id per point");
  // The coordinates in the order the encoder coded them.
  const std::vector<Real>& original = twc::pointsOf<Real>(s);
  std::vector<Real> x = original;
  if (!order.empty())
    for (std::size_t t = 0; t < T; ++t)
      for (std::size_t i = 0; i < V; ++i)
        for (int c = 0; c < 3; ++c)
          x[(t * V + i) * 3 + c] = original[(t * V + static_cast<std::size_t>(order[i])) * 3 + c];

  twc::DecodeResult d;
  try
  {
    d = twc::decode(e.bytes.data(), e.bytes.size());
  }
  catch (const twc::Error& error)
  {
    std::fprintf(stderr, "twc fuzz: %s\n", error.what());
    fail("roundtrip: the decoder refuses the encoder's file");
  }
  const twc::Sequence& r = d.sequence;
  if (r.numPoints != V || r.numFrames != T || r.kind != s.kind || r.scalar != s.scalar ||
    d.renumbered != !order.empty() || !sameBits(r.times.data(), s.times.data(), 8 * T) || r.times.size() != T)
    fail("roundtrip: sizes, kinds, renumbering or times differ");
  if (order.empty() ? !(r.cells == s.cells) : canonicalCells(r.cells, order) != canonicalCells(s.cells, {}))
    fail("roundtrip: the cells differ");
  if (r.arrays.size() != s.arrays.size())
    fail("roundtrip: the data arrays differ in number");
  // (A file of the 2.x layout, every 5.0 file, lists its static arrays
  // before the time-varying ones: matched by name and association, in the
  // order the decoder gives, one each.)
  std::vector<bool> matched(r.arrays.size(), false);
  for (std::size_t i = 0; i < s.arrays.size(); ++i)
  {
    const twc::DataArray& a = s.arrays[i];
    std::size_t j = 0;
    while (j < r.arrays.size() && (matched[j] || r.arrays[j].name != a.name || r.arrays[j].association != a.association))
      ++j;
    if (j == r.arrays.size())
      fail("roundtrip: a data array is missing");
    matched[j] = true;
    const twc::DataArray& b = r.arrays[j];
    if (a.name != b.name || a.association != b.association || a.vtkType != b.vtkType ||
      a.components != b.components || a.timeVarying != b.timeVarying || a.values.size() != b.values.size())
      fail("roundtrip: a data array's description differs");
    std::vector<std::uint8_t> expected = a.values;
    if (!order.empty() && a.association == twc::DataArray::Association::Point)
    {
      const std::size_t w = a.frameBytes(1), frames = a.timeVarying ? T : 1;
      for (std::size_t t = 0; t < frames; ++t)
        for (std::size_t p = 0; p < V; ++p)
          std::memcpy(&expected[(t * V + p) * w], &a.values[(t * V + static_cast<std::size_t>(order[p])) * w], w);
    }
    if (expected != b.values)
      fail("roundtrip: a data array's values differ");
  }

  // The coordinates: the encoder's reconstruction, bit for bit.
  const std::vector<Real> expected = reconstruct(x, T, fs, h, h.numBands(), opt.control == twc::RateControl::Step);
  const std::vector<Real>& decoded = twc::pointsOf<Real>(r);
  if (decoded.size() != expected.size() || !sameBits(decoded.data(), expected.data(), sizeof(Real) * expected.size()))
    fail("roundtrip: the decoded coordinates differ from the encoder's reconstruction");
  for (int b = 0; b < h.numBands(); ++b)
    for (int c = 0; c < 3; ++c)
      if (h.quantizers[b][c].rounding != opt.rounding || h.quantizers[b][c].offset != 0.0)
        fail("roundtrip: a quantizer does not have the options' rounding");
  switch (opt.control)
  {
    case twc::RateControl::MaxError:
      for (std::size_t i = 0; i < x.size(); ++i)
        if (!(std::abs(double(x[i]) - double(decoded[i])) <= opt.maxError))
          fail("roundtrip: a coordinate is off by more than --max-error");
      break;
    case twc::RateControl::Step:
    {
      const std::vector<double> gains = twc::synthesisGains(T, h.scheme, h.levels);
      for (int b = 0; b < h.numBands(); ++b)
        for (int c = 0; c < 3; ++c)
          if (h.quantizers[b][c].step != opt.step / std::sqrt(gains[b]))
            fail("roundtrip: a step is not --step / sqrt(gain)");
      break;
    }
    case twc::RateControl::Rate:
      if (static_cast<double>(e.bytes.size()) > 1.05 * opt.rate * double(V * T) / 8.0)
        fail("roundtrip: the file misses its rate target by more than the encoder allows");
      break;
    case twc::RateControl::KGError:
      break;
  }

  // A lower frame rate: the reconstruction from its bands.
  const int k = in.ConsumeIntegralInRange(0, h.levels);
  twc::DecoderOptions lower;
  lower.detailLevels = k;
  twc::DecodeResult dl;
  try
  {
    dl = twc::decode(e.bytes.data(), e.bytes.size(), lower);
  }
  catch (const twc::Error&)
  {
    fail("roundtrip: the decoder refuses a lower frame rate of the encoder's file");
  }
  const std::vector<Real> expectedLow = reconstruct(x, T, fs, h, k + 1, false);
  const std::vector<Real>& low = twc::pointsOf<Real>(dl.sequence);
  const twc::SubbandLayout layout(T, h.levels);
  if (dl.sequence.numFrames != layout.framesUpToBand(k) || low.size() != expectedLow.size() ||
    !sameBits(low.data(), expectedLow.data(), sizeof(Real) * low.size()))
    fail("roundtrip: a lower frame rate differs from the reconstruction from its bands");
  for (std::size_t m = 0; m < dl.sequence.numFrames; ++m)
    if (dl.originalFrames[m] != (m << (h.levels - k)) || !sameBits(&dl.sequence.times[m], &s.times[m << (h.levels - k)], 8))
      fail("roundtrip: a lower frame rate has the wrong frames or times");

  // twc info on the same file.
  twc::FileInfo info;
  try
  {
    info = twc::inspect(e.bytes.data(), e.bytes.size());
  }
  catch (const twc::Error&)
  {
    fail("roundtrip: inspect refuses the encoder's file");
  }
  if (info.header.levels != h.levels || info.header.scheme != h.scheme || info.numCells != s.cells.numCells() ||
    info.header.numPoints != V || info.header.numFrames != T || info.arrays.size() != s.arrays.size())
    fail("roundtrip: inspect disagrees with the encoder");
  // (A 1.0 file's header holds the steps; a segmented one's segments do.)
  if (info.versionMajor == 1)
    for (int b = 0; b < h.numBands(); ++b)
      for (int c = 0; c < 3; ++c)
        if (info.header.quantizers[b][c].step != h.quantizers[b][c].step)
          fail("roundtrip: inspect reads other steps than the encoder wrote");
  twcfuzz::count(opt.control == twc::RateControl::Step ? "checked step"
      : opt.control == twc::RateControl::Rate          ? "checked rate"
      : opt.control == twc::RateControl::KGError       ? "checked kg-error"
                                                       : "checked max-error");
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  twcfuzz::beginInput();
  FuzzedDataProvider in(data, size);
  twc::Sequence s;
  switch (in.ConsumeIntegralInRange(0, 7))
  {
    case 0: grid(s, in, false, false, false); break;
    case 1: grid(s, in, true, false, false); break;
    case 2: grid(s, in, in.ConsumeBool(), true, false); break;
    case 3: grid(s, in, in.ConsumeBool(), true, true); break;
    case 4: randomCells(s, in, true); break;
    case 5: randomCells(s, in, false); break;
    case 6: s.numPoints = in.ConsumeIntegralInRange<std::size_t>(1, 16); break; // points only
    default: grid(s, in, false, false, false); s.numPoints += in.ConsumeIntegralInRange(1, 3); break; // unused points
  }
  s.numFrames = in.ConsumeIntegralInRange<std::size_t>(1, 20);
  const bool anyVolume = std::any_of(s.cells.types.begin(), s.cells.types.end(), [](std::uint8_t t) { return t >= 10; });
  s.kind = anyVolume || in.ConsumeBool() ? twc::DatasetKind::UnstructuredGrid : twc::DatasetKind::PolyData;
  s.scalar = in.ConsumeBool() ? twc::ScalarKind::Float64 : twc::ScalarKind::Float32;
  double t = in.ConsumeIntegralInRange(-1000, 1000) / 8.0;
  for (std::size_t f = 0; f < s.numFrames; ++f, t += 1 + in.ConsumeIntegralInRange(0, 15) / 16.0)
    s.times.push_back(t);

  twc::EncoderOptions opt;
  opt.scheme = static_cast<twc::WaveletScheme>(in.ConsumeIntegralInRange(0, twc::NumWaveletSchemes - 1));
  opt.levels = in.ConsumeBool() ? -1 : in.ConsumeIntegralInRange(0, twc::maxLevels(s.numFrames));
  // Mostly the uniform allocation: the model's (the paper's generalized
  // Gaussian curves) takes about 0.3 s a sequence under the sanitizers, and
  // --levels auto, which fits it for every level count, seconds: over the
  // runs' -timeout=1. The decoder reads all the same.
  switch (in.ConsumeIntegralInRange(0, 7))
  {
    case 0: opt.allocation = twc::Allocation::Model; break;
    case 1: opt.allocation = twc::Allocation::Operational; break;
    default: opt.allocation = twc::Allocation::Uniform; break;
  }
  opt.paperWeights = in.ConsumeBool();
  opt.paperCoding = in.ConsumeBool();
  opt.bandCoder = in.ConsumeBool() ? twc::BandCoder::Binary : twc::BandCoder::Grouped;
  opt.renumberPoints = in.ConsumeBool();
  static constexpr double Roundings[] = { 0.5, 0.45, 0.375, 0.25, 0.1 };
  opt.rounding = Roundings[in.ConsumeIntegralInRange(0, 4)];
  opt.control = static_cast<twc::RateControl>(in.ConsumeIntegralInRange(0, 3));
  const int e = in.ConsumeIntegralInRange(0, 20);
  const int arrays = in.ConsumeIntegralInRange(0, 2);

  if (s.scalar == twc::ScalarKind::Float32)
    fillPoints(s, in, s.points32);
  else
    fillPoints(s, in, s.points64);
  for (int i = 0; i < arrays; ++i)
    s.arrays.push_back(randomArray(s, in));
  // The extent of the coordinates sets the scale of --step and --max-error.
  double lo = INFINITY, hi = -INFINITY;
  for (std::size_t i = 0; i < s.numValues(); ++i)
  {
    const double v = s.coordinate(i / (3 * s.numPoints), (i / 3) % s.numPoints, static_cast<int>(i % 3));
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  const double extent = hi > lo ? hi - lo : 1.0;
  opt.step = extent * std::exp2(-e);
  opt.maxError = extent * std::exp2(-e);
  opt.rate = 0.25 * std::exp2(e / 2.0);
  opt.kgError = 0.01 * std::exp2(e / 2.0);

  twc::EncodeResult result;
  if (!twcfuzz::attempt("encoded", "encoder refused", [&] { result = twc::encode(s, opt); }))
    return 0;
  if (s.scalar == twc::ScalarKind::Float32)
    check<float>(s, opt, result, in);
  else
    check<double>(s, opt, result, in);
  return 0;
}
