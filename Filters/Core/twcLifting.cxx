// SPDX-License-Identifier: BSD-3-Clause
#include "twcLifting.h"

#include "twcParallel.h"
#include "twcSequence.h" // twc::Error

#include <algorithm>
#include <cmath>
#include <cstring>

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

/// out = a + sum_j c[j] * b[j], elementwise over n values: one lifting step on
/// one frame. The tap count is a template parameter so that the loop is a
/// single vectorised pass over memory.
template <int Taps, class Real>
void liftFrame(Real* __restrict out, const Real* __restrict a, const Real* const* b,
  const Real* c, std::size_t n)
{
  const Real* bp[Taps > 0 ? Taps : 1];
  Real cc[Taps > 0 ? Taps : 1];
  for (int j = 0; j < Taps; ++j)
  {
    bp[j] = b[j];
    cc[j] = c[j];
  }
  for (std::size_t i = 0; i < n; ++i)
  {
    Real s = a[i];
    for (int j = 0; j < Taps; ++j)
    {
      s += cc[j] * bp[j][i];
    }
    out[i] = s;
  }
}

template <class Real>
void liftFrameAnyTaps(int taps, Real* out, const Real* a, const Real* const* b, const Real* c,
  std::size_t n)
{
  switch (taps)
  {
    case 2:
      liftFrame<2>(out, a, b, c, n);
      break;
    case 4:
      liftFrame<4>(out, a, b, c, n);
      break;
    case 6:
      liftFrame<6>(out, a, b, c, n);
      break;
    default:
      std::memcpy(out, a, n * sizeof(Real));
  }
}

/// Runs step(frame, begin, end) over `frames` frames of frameSize values,
/// split into chunks so that both few long frames and many short ones keep
/// every thread busy.
template <class Step>
void forEachFrameChunk(std::size_t frames, std::size_t frameSize, Step&& step)
{
  constexpr std::size_t Chunk = 1 << 14;
  const std::size_t chunks = (frameSize + Chunk - 1) / Chunk;
  parallelFor(frames * chunks, 1, [&](std::size_t b, std::size_t e) {
    for (std::size_t w = b; w < e; ++w)
    {
      const std::size_t f = w / chunks;
      const std::size_t begin = (w % chunks) * Chunk;
      step(f, begin, std::min(frameSize, begin + Chunk) - begin);
    }
  });
}

/// One analysis level on the first n frames of `x`, written to `y` as
/// [l (ceil(n/2) frames) | h (floor(n/2) frames)].
template <class Real>
void analyse(const Real* x, Real* y, std::size_t n, std::size_t fs, const SchemeInfo& s)
{
  const std::ptrdiff_t nn = static_cast<std::ptrdiff_t>(n);
  const std::size_t ne = (n + 1) / 2, no = n / 2;
  Real p[6], u[2] = { Real(s.update[0]), Real(s.update[1]) };
  for (int j = 0; j < s.predictTaps; ++j)
  {
    p[j] = Real(s.predict[j]);
  }
  const std::ptrdiff_t first = -(s.predictTaps / 2 - 1);
  // Predict: h[k] = x[2k+1] + sum_j P_j x[2(k+first+j)].
  forEachFrameChunk(no, fs, [&](std::size_t k, std::size_t b, std::size_t len) {
    const Real* taps[6];
    for (int j = 0; j < s.predictTaps; ++j)
    {
      const std::ptrdiff_t xi = reflect(2 * (static_cast<std::ptrdiff_t>(k) + first + j), nn);
      taps[j] = x + xi * fs + b;
    }
    liftFrameAnyTaps(s.predictTaps, y + (ne + k) * fs + b, x + (2 * k + 1) * fs + b, taps, p, len);
  });
  // Update: l[m] = x[2m] + U_0 h[m-1] + U_1 h[m] (h extended symmetrically).
  forEachFrameChunk(ne, fs, [&](std::size_t m, std::size_t b, std::size_t len) {
    const Real* taps[2];
    if (s.updateTaps == 2)
    {
      for (int j = 0; j < 2; ++j)
      {
        const std::ptrdiff_t xi = reflect(2 * (static_cast<std::ptrdiff_t>(m) - 1 + j) + 1, nn);
        taps[j] = y + (ne + static_cast<std::size_t>(xi / 2)) * fs + b;
      }
    }
    liftFrameAnyTaps(s.updateTaps, y + m * fs + b, x + 2 * m * fs + b, taps, u, len);
  });
}

/// The inverse of analyse: from [l | h] in y to the n frames of x.
template <class Real>
void synthesise(const Real* y, Real* x, std::size_t n, std::size_t fs, const SchemeInfo& s)
{
  const std::ptrdiff_t nn = static_cast<std::ptrdiff_t>(n);
  const std::size_t ne = (n + 1) / 2, no = n / 2;
  Real p[6], u[2] = { Real(-s.update[0]), Real(-s.update[1]) };
  for (int j = 0; j < s.predictTaps; ++j)
  {
    p[j] = Real(-s.predict[j]);
  }
  const std::ptrdiff_t first = -(s.predictTaps / 2 - 1);
  // Undo the update: x[2m] = l[m] - U_0 h[m-1] - U_1 h[m].
  forEachFrameChunk(ne, fs, [&](std::size_t m, std::size_t b, std::size_t len) {
    const Real* taps[2];
    if (s.updateTaps == 2)
    {
      for (int j = 0; j < 2; ++j)
      {
        const std::ptrdiff_t xi = reflect(2 * (static_cast<std::ptrdiff_t>(m) - 1 + j) + 1, nn);
        taps[j] = y + (ne + static_cast<std::size_t>(xi / 2)) * fs + b;
      }
    }
    liftFrameAnyTaps(s.updateTaps, x + 2 * m * fs + b, y + m * fs + b, taps, u, len);
  });
  // Undo the prediction: x[2k+1] = h[k] - sum_j P_j x[2(k+first+j)].
  forEachFrameChunk(no, fs, [&](std::size_t k, std::size_t b, std::size_t len) {
    const Real* taps[6];
    for (int j = 0; j < s.predictTaps; ++j)
    {
      const std::ptrdiff_t xi = reflect(2 * (static_cast<std::ptrdiff_t>(k) + first + j), nn);
      taps[j] = x + xi * fs + b;
    }
    liftFrameAnyTaps(s.predictTaps, x + (2 * k + 1) * fs + b, y + (ne + k) * fs + b, taps, p, len);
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
  if (levels == 0)
  {
    return;
  }
  std::vector<Real> scratch(numFrames * frameSize);
  std::size_t n = numFrames;
  for (int j = 1; j <= levels; ++j)
  {
    analyse(frames, scratch.data(), n, frameSize, s);
    std::memcpy(frames, scratch.data(), n * frameSize * sizeof(Real));
    n = (n + 1) / 2;
  }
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
  if (keptBands == 1)
  {
    return;
  }
  std::vector<Real> scratch(layout.framesUpToBand(keptBands - 1) * frameSize);
  for (int b = 1; b < keptBands; ++b)
  {
    const std::size_t n = layout.framesUpToBand(b); // frames of l^(level(b)-1)
    std::memcpy(scratch.data(), frames, n * frameSize * sizeof(Real));
    synthesise(scratch.data(), frames, n, frameSize, s);
  }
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
