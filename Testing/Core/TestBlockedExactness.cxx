// SPDX-License-Identifier: BSD-3-Clause
// The blocked lifting and the vectorised quantizer against the frame-at-a-time
// code they replaced, kept here as it was: the outputs must be equal to the
// bit (the files the encoder writes and the decoder's reconstruction must not
// change), for float and double, every scheme, any T and levels, partial
// inverses, frame sizes around the block width, and quantizer edge cases.
#include "twcLifting.h"
#include "twcParallel.h"
#include "twcQuantizer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace
{

using twc::WaveletScheme;

// ---------------------------------------------------------------------------
// The previous implementation (twcLifting.cxx before the blocking), serial.

std::ptrdiff_t oldReflect(std::ptrdiff_t i, std::ptrdiff_t n)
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

template <class Real>
void oldLiftFrame(int taps, Real* out, const Real* a, const Real* const* b, const Real* c, std::size_t n)
{
  for (std::size_t i = 0; i < n; ++i)
  {
    Real s = a[i];
    for (int j = 0; j < taps; ++j)
    {
      s += c[j] * b[j][i];
    }
    out[i] = s;
  }
}

template <class Real>
void oldAnalyse(const Real* x, Real* y, std::size_t n, std::size_t fs, const twc::SchemeInfo& s)
{
  const std::ptrdiff_t nn = static_cast<std::ptrdiff_t>(n);
  const std::size_t ne = (n + 1) / 2, no = n / 2;
  Real p[6], u[2] = { Real(s.update[0]), Real(s.update[1]) };
  for (int j = 0; j < s.predictTaps; ++j)
    p[j] = Real(s.predict[j]);
  const std::ptrdiff_t first = -(s.predictTaps / 2 - 1);
  for (std::size_t k = 0; k < no; ++k)
  {
    const Real* taps[6];
    for (int j = 0; j < s.predictTaps; ++j)
      taps[j] = x + oldReflect(2 * (static_cast<std::ptrdiff_t>(k) + first + j), nn) * fs;
    oldLiftFrame(s.predictTaps, y + (ne + k) * fs, x + (2 * k + 1) * fs, taps, p, fs);
  }
  for (std::size_t m = 0; m < ne; ++m)
  {
    const Real* taps[2];
    for (int j = 0; j < s.updateTaps; ++j)
    {
      const std::ptrdiff_t xi = oldReflect(2 * (static_cast<std::ptrdiff_t>(m) - 1 + j) + 1, nn);
      taps[j] = y + (ne + static_cast<std::size_t>(xi / 2)) * fs;
    }
    oldLiftFrame(s.updateTaps, y + m * fs, x + 2 * m * fs, taps, u, fs);
  }
}

template <class Real>
void oldSynthesise(const Real* y, Real* x, std::size_t n, std::size_t fs, const twc::SchemeInfo& s)
{
  const std::ptrdiff_t nn = static_cast<std::ptrdiff_t>(n);
  const std::size_t ne = (n + 1) / 2, no = n / 2;
  Real p[6], u[2] = { Real(-s.update[0]), Real(-s.update[1]) };
  for (int j = 0; j < s.predictTaps; ++j)
    p[j] = Real(-s.predict[j]);
  const std::ptrdiff_t first = -(s.predictTaps / 2 - 1);
  for (std::size_t m = 0; m < ne; ++m)
  {
    const Real* taps[2];
    for (int j = 0; j < s.updateTaps; ++j)
    {
      const std::ptrdiff_t xi = oldReflect(2 * (static_cast<std::ptrdiff_t>(m) - 1 + j) + 1, nn);
      taps[j] = y + (ne + static_cast<std::size_t>(xi / 2)) * fs;
    }
    oldLiftFrame(s.updateTaps, x + 2 * m * fs, y + m * fs, taps, u, fs);
  }
  for (std::size_t k = 0; k < no; ++k)
  {
    const Real* taps[6];
    for (int j = 0; j < s.predictTaps; ++j)
      taps[j] = x + oldReflect(2 * (static_cast<std::ptrdiff_t>(k) + first + j), nn) * fs;
    oldLiftFrame(s.predictTaps, x + (2 * k + 1) * fs, y + (ne + k) * fs, taps, p, fs);
  }
}

template <class Real>
void oldForward(Real* frames, std::size_t T, std::size_t fs, WaveletScheme scheme, int levels)
{
  const twc::SchemeInfo& s = twc::schemeInfo(scheme);
  std::vector<Real> scratch(T * fs);
  std::size_t n = T;
  for (int j = 1; j <= levels; ++j)
  {
    oldAnalyse(frames, scratch.data(), n, fs, s);
    std::memcpy(frames, scratch.data(), n * fs * sizeof(Real));
    n = (n + 1) / 2;
  }
}

template <class Real>
void oldInverse(Real* frames, std::size_t T, std::size_t fs, WaveletScheme scheme, int levels, int kept)
{
  const twc::SubbandLayout layout(T, levels);
  const twc::SchemeInfo& s = twc::schemeInfo(scheme);
  if (kept < 0)
    kept = layout.numBands();
  if (kept == 1)
    return;
  std::vector<Real> scratch(layout.framesUpToBand(kept - 1) * fs);
  for (int b = 1; b < kept; ++b)
  {
    const std::size_t n = layout.framesUpToBand(b);
    std::memcpy(scratch.data(), frames, n * fs * sizeof(Real));
    oldSynthesise(scratch.data(), frames, n, fs, s);
  }
}

// The previous quantizer (with its one change since: a negative magnitude,
// from a negative step or rounding, fails instead of being cast).
template <class Real>
bool oldQuantize(const Real* values, std::size_t n, const twc::QuantizerParams params[3], std::int32_t* q)
{
  const double inv[3] = { 1.0 / params[0].step, 1.0 / params[1].step, 1.0 / params[2].step };
  const double rnd[3] = { params[0].rounding, params[1].rounding, params[2].rounding };
  const double limit = static_cast<double>(twc::MaxQuantizedMagnitude);
  bool ok = true;
  for (std::size_t i = 0; i < n; i += 3)
  {
    for (int c = 0; c < 3; ++c)
    {
      const double v = static_cast<double>(values[i + c]);
      const double m = std::floor(std::abs(v) * inv[c] + rnd[c]);
      const bool fits = m >= 0 && m <= limit; // (negative: undefined to cast before)
      ok &= fits;
      const std::int32_t qm = static_cast<std::int32_t>(fits ? m : limit);
      q[i + c] = v < 0 ? -qm : qm;
    }
  }
  return ok;
}

template <class Real>
void oldDequantize(const std::int32_t* q, std::size_t n, const twc::QuantizerParams params[3], Real* values)
{
  for (std::size_t i = 0; i < n; i += 3)
  {
    for (int c = 0; c < 3; ++c)
    {
      const std::int32_t s = q[i + c];
      const double m = s == 0 ? 0.0 : (std::abs(static_cast<double>(s)) + params[c].offset);
      values[i + c] = static_cast<Real>((s < 0 ? -m : m) * params[c].step);
    }
  }
}

// ---------------------------------------------------------------------------

const WaveletScheme AllSchemes[] = { WaveletScheme::W20, WaveletScheme::W22, WaveletScheme::W42,
  WaveletScheme::W62 };

/// Values of very different magnitudes and signs, so that rounding differs
/// between any two orders of operations.
template <class Real>
std::vector<Real> randomValues(std::size_t n, unsigned seed)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> mant(-1.0, 1.0);
  std::uniform_int_distribution<int> expo(-12, 12);
  std::vector<Real> v(n);
  for (auto& x : v)
    x = static_cast<Real>(std::ldexp(mant(rng), expo(rng)));
  return v;
}

template <class Real>
bool sameBits(const std::vector<Real>& a, const std::vector<Real>& b)
{
  // (memcmp must not see the null data() of empty vectors, even for 0 bytes.)
  return a.size() == b.size() &&
    (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(Real)) == 0);
}

/// All levels, or (long sequences, for time) 1, the default and the most.
template <class Real>
void checkTransforms(std::size_t T, std::size_t fs, unsigned seed, bool allLevels = true)
{
  for (WaveletScheme scheme : AllSchemes)
  {
    for (int levels = 0; levels <= twc::maxLevels(T); ++levels)
    {
      if (!allLevels && levels != 1 && levels != twc::defaultLevels(T) && levels != twc::maxLevels(T))
        continue;
      const std::string what = std::string(twc::schemeInfo(scheme).name) + " T=" + std::to_string(T) +
        " fs=" + std::to_string(fs) + " N=" + std::to_string(levels) + (sizeof(Real) == 4 ? " float" : " double");
      const std::vector<Real> x = randomValues<Real>(T * fs, seed + levels);
      std::vector<Real> expected = x, got = x;
      oldForward(expected.data(), T, fs, scheme, levels);
      twc::forwardTransform(got.data(), T, fs, scheme, levels);
      ASSERT_TRUE(sameBits(expected, got)) << "forward " << what;
      for (int kept = 1; kept <= levels + 1; ++kept)
      {
        std::vector<Real> e = expected, g = expected;
        oldInverse(e.data(), T, fs, scheme, levels, kept);
        twc::inverseTransform(g.data(), T, fs, scheme, levels, kept);
        ASSERT_TRUE(sameBits(e, g)) << "inverse " << what << " kept=" << kept;
      }
      // And on coefficients that are not a transform's (as after quantization).
      std::vector<Real> e = x, g = x;
      oldInverse(e.data(), T, fs, scheme, levels, -1);
      twc::inverseTransform(g.data(), T, fs, scheme, levels);
      ASSERT_TRUE(sameBits(e, g)) << "inverse of random " << what;
    }
  }
}

TEST(BlockedLifting, BitIdenticalShortSequences)
{
  // Every T to 40 (odd, even, powers of 2 and not), a few frame sizes.
  for (std::size_t T = 1; T <= 40; ++T)
  {
    for (std::size_t fs : { std::size_t(3), std::size_t(33), std::size_t(96) })
    {
      checkTransforms<float>(T, fs, static_cast<unsigned>(T * 131 + fs));
      checkTransforms<double>(T, fs, static_cast<unsigned>(T * 137 + fs));
    }
  }
}

TEST(BlockedLifting, BitIdenticalAcrossBlocks)
{
  // Frames wider than a block, with a ragged last block, and lengths whose
  // blocks are narrow (many frames).
  checkTransforms<float>(100, 3 * 2904, 1, false);
  checkTransforms<double>(100, 3 * 2904, 2, false);
  checkTransforms<float>(204, 3 * 1001, 3, false);
  checkTransforms<float>(1025, 3 * 200, 4, false);
  checkTransforms<double>(2049, 3 * 100, 5, false);
}

TEST(BlockedLifting, BitIdenticalOnTwoThreads)
{
  // Blocks run in parallel, each thread with its own scratch.
  twc::setThreads(2);
  checkTransforms<float>(204, 3 * 2904, 6, false);
  checkTransforms<double>(37, 3 * 1001, 7, false);
  twc::setThreads(1);
}

TEST(BlockedQuantizer, BitIdentical)
{
  const twc::QuantizerParams params[][3] = {
    { { 0.01, 0.5, 0.0 }, { 0.013, 0.5, 0.0 }, { 0.0071, 0.5, 0.0 } },
    { { 0.1, 0.3, -0.2 }, { 1e-4, 0.45, -0.5 }, { 3.0, 0.5, -0.1 } },
    { { 1e-9, 0.5, 0.0 }, { 1e-6, 0.5, 0.0 }, { 1e-3, 0.5, 0.0 } }, // overflows
    { { -0.5, 0.5, 0.0 }, { 0.25, -0.7, 0.0 }, { 0.1, 0.5, 0.0 } },  // negative step, rounding
  };
  for (std::size_t n : { std::size_t(0), std::size_t(3), std::size_t(6), std::size_t(9), std::size_t(3 * 1001) })
  {
    for (const auto& p : params)
    {
      auto check = [&](auto tag) {
        using Real = decltype(tag);
        std::vector<Real> v = randomValues<Real>(n, static_cast<unsigned>(n));
        if (n >= 9)
        {
          v[0] = Real(0);
          v[1] = -Real(0);
          v[2] = std::numeric_limits<Real>::quiet_NaN();
          v[3] = std::numeric_limits<Real>::infinity();
          v[4] = -std::numeric_limits<Real>::infinity();
          v[5] = Real(2.5) * Real(p[2].step); // a tie
          v[6] = -Real(1e30);
        }
        std::vector<std::int32_t> qe(n, 7), qg(n, 7);
        const bool oke = oldQuantize(v.data(), n, p, qe.data());
        const bool okg = twc::quantize(v.data(), n, p, qg.data());
        ASSERT_EQ(oke, okg) << n;
        if (oke)
        {
          ASSERT_EQ(qe, qg) << n; // q is unspecified when the quantization fails
        }
        std::vector<std::int32_t> q = qe;
        if (n >= 9)
        {
          q[0] = twc::MaxQuantizedMagnitude;
          q[1] = -twc::MaxQuantizedMagnitude;
          q[2] = 0;
        }
        std::vector<Real> de(n), dg(n);
        oldDequantize(q.data(), n, p, de.data());
        twc::dequantize(q.data(), n, p, dg.data());
        ASSERT_TRUE(sameBits(de, dg)) << n;
      };
      check(float());
      check(double());
    }
  }
}

} // namespace
