// SPDX-License-Identifier: BSD-3-Clause
#include "twcLifting.h"

#include "twcParallel.h"
#include "twcSequence.h" // twc::Error

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>

namespace twc
{

namespace
{
constexpr SchemeInfo Schemes[NumWaveletSchemes] = {
  { "[2,0]", 2, { -0.5, -0.5 }, 0, { 0.0, 0.0 }, 0.75, 0.5 },
  { "[2,2]", 2, { -0.5, -0.5 }, 2, { 0.25, 0.25 }, 0.75, 0.359375 },
  { "[4,2]", 4, { 1.0 / 16, -9.0 / 16, -9.0 / 16, 1.0 / 16 }, 2, { 0.25, 0.25 }, 0.8203125,
    0.3410644531 },
  { "[6,2]", 6,
    { -3.0 / 256, 25.0 / 256, -75.0 / 128, -75.0 / 128, 25.0 / 256, -3.0 / 256 }, 2,
    { 0.25, 0.25 }, 0.85299682, 0.3359718323 },
};

/// Whole-sample symmetric extension of an index into a signal of n samples:
/// x[-i] = x[i] and x[n-1+i] = x[n-1-i], repeated for very short signals.
std::ptrdiff_t reflect(std::ptrdiff_t i, std::ptrdiff_t n)
{
  if (n == 1)
  {
    return 0;
  }
  const std::ptrdiff_t period = 2 * (n - 1);
  i %= period;
  if (i < 0)
  {
    i += period;
  }
  return i > n - 1 ? period - i : i;
}

// The transform runs on blocks of columns: the values [c, c+W) of every frame
// (a few hundred trajectories) are gathered into a scratch of T rows of W,
// lifted through all the levels there while they stay in L2, and the bands
// written out to their final frames. Each value is read from memory once and
// written once, however many levels; lifting frame by frame instead passes
// over the whole buffer twice per level (lift, copy back) and out of cache
// once it exceeds it. Blocks are independent: the natural parallel split.
// Every coefficient is computed as before (same taps, same order of the
// additions), so the output does not depend on the block width.

/// The scratch of one block, in bytes: half of a 1 MiB L2 (the machines
/// measured), the rest for the output rows and the other buffers.
constexpr std::size_t BlockBytes = 512 * 1024;
/// Block widths are multiples of this many values (whole cache lines).
constexpr std::size_t BlockQuantum = 16;
/// And never narrower than this, even when T is so long that the block then
/// outgrows L2: rows of a cache line or two make short gathers and kernel
/// loops that cost more than the misses of a block that lives in L3 (at
/// T = 1400, 128 values ran 20-30 % faster than 64).
constexpr std::size_t BlockMinWidth = 128;

/// The row tables of one lifting level on n frames, the same for every
/// block: reflect() runs once per level and tap, not per frame and block.
struct LevelRows
{
  std::size_t n = 0, ne = 0, no = 0;
  /// no x predictTaps: the frame of x (an even one) under each tap of detail k.
  std::vector<std::size_t> predict;
  /// ne x updateTaps: the detail under each tap of approximation m.
  std::vector<std::size_t> update;
  /// The details that must exist before approximation m (its last tap + 1),
  /// and the evens before detail k: what lets one sweep over the frames
  /// interleave the two steps, while their rows are still in L1.
  std::vector<std::size_t> detailsBefore, evensBefore;
};

LevelRows levelRows(std::size_t n, const SchemeInfo& s)
{
  LevelRows r;
  r.n = n;
  r.ne = (n + 1) / 2;
  r.no = n / 2;
  const std::ptrdiff_t nn = static_cast<std::ptrdiff_t>(n);
  const std::ptrdiff_t first = -(s.predictTaps / 2 - 1);
  // Predict: h[k] = x[2k+1] + sum_j P_j x[2(k+first+j)].
  for (std::size_t k = 0; k < r.no; ++k)
  {
    for (int j = 0; j < s.predictTaps; ++j)
    {
      r.predict.push_back(static_cast<std::size_t>(
        reflect(2 * (static_cast<std::ptrdiff_t>(k) + first + j), nn)));
    }
  }
  // Update: l[m] = x[2m] + U_0 h[m-1] + U_1 h[m] (h extended symmetrically).
  for (std::size_t m = 0; m < r.ne; ++m)
  {
    std::size_t before = 0;
    for (int j = 0; j < s.updateTaps; ++j)
    {
      r.update.push_back(static_cast<std::size_t>(
        reflect(2 * (static_cast<std::ptrdiff_t>(m) - 1 + j) + 1, nn) / 2));
      before = std::max(before, r.update.back() + 1);
    }
    r.detailsBefore.push_back(before);
  }
  for (std::size_t k = 0; k < r.no; ++k)
  {
    std::size_t before = 0;
    for (int j = 0; j < s.predictTaps; ++j)
    {
      before = std::max(before, r.predict[k * s.predictTaps + j] / 2 + 1);
    }
    r.evensBefore.push_back(before);
  }
  return r;
}

// out = a + c0 b0 + c1 b1 + ..., added left to right as the frame-wise loop
// `s = a; s += c[j] * b[j]` did (no FMA: see -ffp-contract=off in CMake).
// One kernel per tap count, on restrict pointers, so that the compiler
// vectorises each without alias checks (taps may share a row: reads only).
template <class Real>
void lift2(Real* __restrict o, const Real* __restrict a, const Real* __restrict b0,
  const Real* __restrict b1, Real c0, Real c1, std::size_t w)
{
  for (std::size_t i = 0; i < w; ++i)
    o[i] = a[i] + c0 * b0[i] + c1 * b1[i];
}

template <class Real>
void lift4(Real* __restrict o, const Real* __restrict a, const Real* __restrict b0,
  const Real* __restrict b1, const Real* __restrict b2, const Real* __restrict b3, const Real* c,
  std::size_t w)
{
  const Real c0 = c[0], c1 = c[1], c2 = c[2], c3 = c[3];
  for (std::size_t i = 0; i < w; ++i)
    o[i] = a[i] + c0 * b0[i] + c1 * b1[i] + c2 * b2[i] + c3 * b3[i];
}

template <class Real>
void lift6(Real* __restrict o, const Real* __restrict a, const Real* __restrict b0,
  const Real* __restrict b1, const Real* __restrict b2, const Real* __restrict b3,
  const Real* __restrict b4, const Real* __restrict b5, const Real* c, std::size_t w)
{
  const Real c0 = c[0], c1 = c[1], c2 = c[2], c3 = c[3], c4 = c[4], c5 = c[5];
  for (std::size_t i = 0; i < w; ++i)
    o[i] = a[i] + c0 * b0[i] + c1 * b1[i] + c2 * b2[i] + c3 * b3[i] + c4 * b4[i] + c5 * b5[i];
}

/// One lifting step on one row of a block: out = a + sum_j c[j] b[j].
template <class Real>
void liftRow(int taps, Real* out, const Real* a, const Real* const* b, const Real* c, std::size_t w)
{
  switch (taps)
  {
    case 2:
      lift2(out, a, b[0], b[1], c[0], c[1], w);
      break;
    case 4:
      lift4(out, a, b[0], b[1], b[2], b[3], c, w);
      break;
    case 6:
      lift6(out, a, b[0], b[1], b[2], b[3], b[4], b[5], c, w);
      break;
    default:
      std::memcpy(out, a, w * sizeof(Real));
  }
}

/// Splits the frameSize columns into blocks of about BlockBytes of scratch
/// (`rows` rows of Real) and runs block(begin, width, scratch) on each, in
/// parallel; each task allocates its scratch once for all its blocks.
template <class Real, class Block>
void forEachColumnBlock(std::size_t frameSize, std::size_t rows, Block&& block)
{
  const std::size_t fit = BlockBytes / (rows * sizeof(Real)) / BlockQuantum * BlockQuantum;
  const std::size_t widest = std::max(BlockMinWidth, fit);
  const std::size_t workers = static_cast<std::size_t>(std::max(1, threads()));
  // At least a block per thread while blocks stay a few cache lines wide.
  const std::size_t blocks = std::max((frameSize + widest - 1) / widest,
    std::min(workers, frameSize / (8 * BlockQuantum)));
  const std::size_t width =
    ((frameSize + blocks - 1) / blocks + BlockQuantum - 1) / BlockQuantum * BlockQuantum;
  const std::size_t count = (frameSize + width - 1) / width;
  parallelFor(count, std::max<std::size_t>(1, count / (4 * workers)),
    [&](std::size_t b0, std::size_t b1) {
      // (uninitialised: every row is written before it is read)
      const std::unique_ptr<Real[]> scratch(new Real[rows * std::min(width, frameSize)]);
      for (std::size_t b = b0; b < b1; ++b)
      {
        const std::size_t begin = b * width;
        block(begin, std::min(frameSize, begin + width) - begin, scratch.get());
      }
    });
}

void checkLevels(std::size_t numFrames, int levels)
{
  if (levels < 0 || levels > maxLevels(numFrames))
  {
    throw Error("A sequence of " + std::to_string(numFrames) + " frames can have 0 to " +
      std::to_string(maxLevels(numFrames)) + " wavelet levels, not " + std::to_string(levels) +
      ".");
  }
}
} // namespace

const SchemeInfo& schemeInfo(WaveletScheme scheme)
{
  const int i = static_cast<int>(scheme);
  if (i < 0 || i >= NumWaveletSchemes)
  {
    throw Error("Unknown wavelet scheme " + std::to_string(i) + ".");
  }
  return Schemes[i];
}

WaveletScheme parseWaveletScheme(const std::string& text)
{
  std::string digits;
  for (char c : text)
  {
    if (c >= '0' && c <= '9')
    {
      digits += c;
    }
    else if (c != '[' && c != ']' && c != ',' && c != ' ')
    {
      digits = "?";
      break;
    }
  }
  if (digits == "20")
    return WaveletScheme::W20;
  if (digits == "22")
    return WaveletScheme::W22;
  if (digits == "42")
    return WaveletScheme::W42;
  if (digits == "62")
    return WaveletScheme::W62;
  throw Error("Unknown wavelet '" + text + "': choose one of 2,0  2,2  4,2  6,2.");
}

double transformGrowth(WaveletScheme scheme, int levels)
{
  const SchemeInfo& s = schemeInfo(scheme);
  double p = 0, u = 0;
  for (int k = 0; k < s.predictTaps; ++k)
    p += std::abs(s.predict[k]);
  for (int k = 0; k < s.updateTaps; ++k)
    u += std::abs(s.update[k]);
  const double detail = 1 + p, approximation = 1 + u * detail;
  return std::pow(std::max(detail, approximation), levels);
}

int maxLevels(std::size_t numFrames)
{
  int l = 0;
  while (numFrames >= (std::size_t(2) << l))
  {
    ++l;
  }
  return l;
}

int defaultLevels(std::size_t numFrames)
{
  return std::min(maxLevels(numFrames), numFrames >= 1024 ? 7 : 4);
}

SubbandLayout::SubbandLayout(std::size_t frames, int lv)
  : numFrames(frames)
  , levels(lv)
{
  checkLevels(frames, lv);
  // Lengths of l^(j): n_0 = T, n_j = ceil(n_{j-1} / 2); h^(j) has floor(n_{j-1} / 2).
  std::vector<std::size_t> n(levels + 1);
  n[0] = numFrames;
  for (int j = 1; j <= levels; ++j)
  {
    n[j] = (n[j - 1] + 1) / 2;
  }
  begin.resize(levels + 1);
  count.resize(levels + 1);
  begin[0] = 0;
  count[0] = n[levels];
  for (int b = 1; b <= levels; ++b)
  {
    const int j = levels - b + 1;
    begin[b] = begin[b - 1] + count[b - 1];
    count[b] = n[j - 1] / 2;
  }
}

template <class Real>
void forwardTransform(Real* frames, std::size_t numFrames, std::size_t frameSize,
  WaveletScheme scheme, int levels)
{
  checkLevels(numFrames, levels);
  const SchemeInfo& s = schemeInfo(scheme);
  if (levels == 0 || frameSize == 0)
  {
    return;
  }
  std::vector<LevelRows> plan;
  for (std::size_t n = numFrames; plan.size() < static_cast<std::size_t>(levels); n = (n + 1) / 2)
  {
    plan.push_back(levelRows(n, s));
  }
  Real p[6], u[2] = { Real(s.update[0]), Real(s.update[1]) };
  for (int j = 0; j < s.predictTaps; ++j)
  {
    p[j] = Real(s.predict[j]);
  }
  const std::size_t T = numFrames, half = (T + 1) / 2, fs = frameSize;
  // Scratch: x (the block's frames, then each level's approximation) and the
  // next approximation, ping-pong; the details go straight to their frames.
  forEachColumnBlock<Real>(fs, T + half, [&](std::size_t c, std::size_t w, Real* scratch) {
    Real* x = scratch;
    Real* next = scratch + T * w;
    for (std::size_t t = 0; t < T; ++t)
    {
      std::memcpy(x + t * w, frames + t * fs + c, w * sizeof(Real));
    }
    for (int j = 0; j < levels; ++j)
    {
      const LevelRows& r = plan[j];
      // h[k] is band frame ne + k, final: written to the output at once.
      const auto h = [&](std::size_t k) { return frames + (r.ne + k) * fs + c; };
      // The last level's approximation is band 0, also final.
      const bool last = j + 1 == levels;
      // One sweep: each l[m] as soon as its details exist, so that the rows
      // it reads were just read or written by the predictions.
      std::size_t m = 0;
      const auto updateWhile = [&](std::size_t details) {
        for (; m < r.ne && r.detailsBefore[m] <= details; ++m)
        {
          const Real* taps[2];
          for (int i = 0; i < s.updateTaps; ++i)
          {
            taps[i] = h(r.update[m * s.updateTaps + i]);
          }
          Real* l = last ? frames + m * fs + c : next + m * w;
          liftRow(s.updateTaps, l, x + 2 * m * w, taps, u, w);
        }
      };
      for (std::size_t k = 0; k < r.no; ++k)
      {
        const Real* taps[6];
        for (int i = 0; i < s.predictTaps; ++i)
        {
          taps[i] = x + r.predict[k * s.predictTaps + i] * w;
        }
        liftRow(s.predictTaps, h(k), x + (2 * k + 1) * w, taps, p, w);
        updateWhile(k + 1);
      }
      updateWhile(r.no);
      std::swap(x, next);
    }
  });
}

template <class Real>
void inverseTransform(Real* frames, std::size_t numFrames, std::size_t frameSize,
  WaveletScheme scheme, int levels, int keptBands)
{
  const SubbandLayout layout(numFrames, levels);
  const SchemeInfo& s = schemeInfo(scheme);
  if (keptBands < 0)
  {
    keptBands = layout.numBands();
  }
  if (keptBands < 1 || keptBands > layout.numBands())
  {
    throw Error("Cannot keep " + std::to_string(keptBands) + " of " +
      std::to_string(layout.numBands()) + " subbands.");
  }
  if (keptBands == 1 || frameSize == 0)
  {
    return;
  }
  // Band b = 1 .. keptBands-1 undoes the level that made l^(level(b)) and
  // h^(level(b)) out of the framesUpToBand(b) frames of l^(level(b)-1).
  std::vector<LevelRows> plan;
  for (int b = 1; b < keptBands; ++b)
  {
    plan.push_back(levelRows(layout.framesUpToBand(b), s));
  }
  Real p[6], u[2] = { Real(-s.update[0]), Real(-s.update[1]) };
  for (int j = 0; j < s.predictTaps; ++j)
  {
    p[j] = Real(-s.predict[j]);
  }
  const std::size_t rows = plan.back().n, fs = frameSize;
  // Scratch: each level's output and the previous one (its l), ping-pong;
  // the details are read from their frames, the first l too.
  forEachColumnBlock<Real>(fs, 2 * rows, [&](std::size_t c, std::size_t w, Real* scratch) {
    Real* x = scratch;
    Real* prev = scratch + rows * w;
    bool first = true;
    for (const LevelRows& r : plan)
    {
      const auto h = [&](std::size_t k) { return frames + (r.ne + k) * fs + c; };
      // Undo the update: x[2m] = l[m] - U_0 h[m-1] - U_1 h[m]; in one sweep
      // with the predictions, each even just before the first odd to need it.
      std::size_t m = 0;
      const auto evensWhile = [&](std::size_t evens) {
        for (; m < r.ne && m < evens; ++m)
        {
          const Real* taps[2];
          for (int i = 0; i < s.updateTaps; ++i)
          {
            taps[i] = h(r.update[m * s.updateTaps + i]);
          }
          const Real* l = first ? frames + m * fs + c : prev + m * w;
          liftRow(s.updateTaps, x + 2 * m * w, l, taps, u, w);
        }
      };
      // Undo the prediction: x[2k+1] = h[k] - sum_j P_j x[2(k+first+j)].
      for (std::size_t k = 0; k < r.no; ++k)
      {
        evensWhile(r.evensBefore[k]);
        const Real* taps[6];
        for (int i = 0; i < s.predictTaps; ++i)
        {
          taps[i] = x + r.predict[k * s.predictTaps + i] * w;
        }
        liftRow(s.predictTaps, x + (2 * k + 1) * w, h(k), taps, p, w);
      }
      evensWhile(r.ne);
      first = false;
      std::swap(x, prev);
    }
    // The last level read its details from the frames it rebuilds: it wrote
    // to scratch, copied out now.
    for (std::size_t t = 0; t < rows; ++t)
    {
      std::memcpy(frames + t * fs + c, prev + t * w, w * sizeof(Real));
    }
  });
}

std::vector<double> synthesisGains(std::size_t numFrames, WaveletScheme scheme, int levels)
{
  const SubbandLayout layout(numFrames, levels);
  // The synthesis function of a coefficient is found by transforming back a
  // unit impulse; many impulses go at once, as the "points" of one frame.
  // Away from the ends of a band every coefficient has the same synthesis
  // energy (the transform is shift-invariant there), so a long band needs
  // only its Edge first and last coefficients and one from the middle.
  constexpr std::size_t Edge = 16;
  std::vector<double> gains(layout.numBands(), 0.0);
  for (int b = 0; b < layout.numBands(); ++b)
  {
    const std::size_t count = layout.count[b];
    std::vector<std::size_t> picked;
    if (count <= 2 * Edge + 1)
    {
      for (std::size_t k = 0; k < count; ++k)
        picked.push_back(k);
    }
    else
    {
      for (std::size_t k = 0; k < Edge; ++k)
      {
        picked.push_back(k);
        picked.push_back(count - 1 - k);
      }
      picked.push_back(count / 2);
    }
    const std::size_t n = picked.size();
    std::vector<double> buf(numFrames * n, 0.0);
    for (std::size_t s = 0; s < n; ++s)
    {
      buf[(layout.begin[b] + picked[s]) * n + s] = 1.0;
    }
    inverseTransform(buf.data(), numFrames, n, scheme, levels);
    std::vector<double> energy(n, 0.0);
    for (std::size_t i = 0; i < buf.size(); ++i)
    {
      energy[i % n] += buf[i] * buf[i];
    }
    double total = 0;
    for (std::size_t s = 0; s < n; ++s)
    {
      // The middle coefficient stands for every interior one.
      const bool interior = count > 2 * Edge + 1 && s + 1 == n;
      total += energy[s] * (interior ? static_cast<double>(count - 2 * Edge) : 1.0);
    }
    gains[b] = total / static_cast<double>(count);
  }
  return gains;
}

template void forwardTransform<float>(float*, std::size_t, std::size_t, WaveletScheme, int);
template void forwardTransform<double>(double*, std::size_t, std::size_t, WaveletScheme, int);
template void inverseTransform<float>(float*, std::size_t, std::size_t, WaveletScheme, int, int);
template void inverseTransform<double>(
  double*, std::size_t, std::size_t, WaveletScheme, int, int);

} // namespace twc
