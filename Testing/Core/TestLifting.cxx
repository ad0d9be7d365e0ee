// SPDX-License-Identifier: BSD-3-Clause
// Unit tests of the temporal lifting transform (twcLifting): perfect
// reconstruction, agreement with an independent scalar reference written from
// the paper's equations (8)-(11), exact values on polynomials and cosines,
// subband layout, synthesis gains against Table 1, temporal scalability.
#include "twcLifting.h"
#include "twcSequence.h" // twc::Error

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <random>
#include <string>
#include <vector>

namespace
{

using twc::WaveletScheme;

const WaveletScheme AllSchemes[] = { WaveletScheme::W20, WaveletScheme::W22, WaveletScheme::W42,
  WaveletScheme::W62 };
const std::size_t TestLengths[] = { 1, 2, 3, 5, 8, 17, 100 };

std::string describe(WaveletScheme s, std::size_t T, int N)
{
  return std::string(twc::schemeInfo(s).name) + " T=" + std::to_string(T) +
    " N=" + std::to_string(N);
}

// ---------------------------------------------------------------------------
// An independent scalar reference of one trajectory, straight from the paper:
// h[k] = x[2k+1] + sum_j P_j x[2(k - taps/2 + 1 + j)], l[m] = x[2m] + U0 h[m-1] + U1 h[m],
// whole-sample symmetric extension x[-i] = x[i], x[n-1+i] = x[n-1-i]; for the
// details this gives h[-1] = h[0] and, for odd n, h[no] = h[no-1].

struct RefScheme
{
  std::vector<double> p; // predict taps
  double u = 0;          // both update taps (0 for [2,0])
};

RefScheme refScheme(WaveletScheme s)
{
  switch (s)
  {
    case WaveletScheme::W20:
      return { { -0.5, -0.5 }, 0.0 };
    case WaveletScheme::W22:
      return { { -0.5, -0.5 }, 0.25 };
    case WaveletScheme::W42:
      return { { 1.0 / 16, -9.0 / 16, -9.0 / 16, 1.0 / 16 }, 0.25 };
    case WaveletScheme::W62:
    default:
      return { { -3.0 / 256, 25.0 / 256, -75.0 / 128, -75.0 / 128, 25.0 / 256, -3.0 / 256 },
        0.25 };
  }
}

std::size_t mirror(long i, long n)
{
  if (n == 1)
  {
    return 0;
  }
  while (i < 0 || i > n - 1)
  {
    i = i < 0 ? -i : 2 * (n - 1) - i;
  }
  return static_cast<std::size_t>(i);
}

double refPredict(const std::vector<double>& even, std::size_t n, std::size_t k, const RefScheme& r)
{
  // even(i) = x[2i] with x extended symmetrically over n samples.
  const long taps = static_cast<long>(r.p.size());
  double s = 0;
  for (long j = 0; j < taps; ++j)
  {
    const long t = 2 * (static_cast<long>(k) - taps / 2 + 1 + j);
    s += r.p[j] * even[mirror(t, static_cast<long>(n)) / 2];
  }
  return s;
}

/// One level on a[0..n): a becomes [l | h].
void refAnalyse(std::vector<double>& a, std::size_t n, const RefScheme& r)
{
  const std::size_t ne = (n + 1) / 2, no = n / 2;
  std::vector<double> even(ne), h(no), l(ne);
  for (std::size_t m = 0; m < ne; ++m)
  {
    even[m] = a[2 * m];
  }
  for (std::size_t k = 0; k < no; ++k)
  {
    h[k] = a[2 * k + 1] + refPredict(even, n, k, r);
  }
  for (std::size_t m = 0; m < ne; ++m)
  {
    const double hl = no == 0 ? 0.0 : (m == 0 ? h[0] : h[m - 1]);
    const double hr = no == 0 ? 0.0 : (m < no ? h[m] : h[no - 1]);
    l[m] = even[m] + r.u * (hl + hr);
  }
  std::copy(l.begin(), l.end(), a.begin());
  std::copy(h.begin(), h.end(), a.begin() + static_cast<long>(ne));
}

/// Inverse of refAnalyse on a[0..n).
void refSynthesise(std::vector<double>& a, std::size_t n, const RefScheme& r)
{
  const std::size_t ne = (n + 1) / 2, no = n / 2;
  std::vector<double> even(ne), h(a.begin() + static_cast<long>(ne), a.begin() + static_cast<long>(n));
  for (std::size_t m = 0; m < ne; ++m)
  {
    const double hl = no == 0 ? 0.0 : (m == 0 ? h[0] : h[m - 1]);
    const double hr = no == 0 ? 0.0 : (m < no ? h[m] : h[no - 1]);
    even[m] = a[m] - r.u * (hl + hr);
  }
  for (std::size_t k = 0; k < no; ++k)
  {
    a[2 * k + 1] = h[k] - refPredict(even, n, k, r);
  }
  for (std::size_t m = 0; m < ne; ++m)
  {
    a[2 * m] = even[m];
  }
}

std::vector<double> refForward(std::vector<double> x, WaveletScheme s, int levels)
{
  const RefScheme r = refScheme(s);
  std::size_t n = x.size();
  for (int j = 0; j < levels; ++j)
  {
    refAnalyse(x, n, r);
    n = (n + 1) / 2;
  }
  return x;
}

std::vector<double> refInverse(std::vector<double> y, WaveletScheme s, int levels)
{
  const RefScheme r = refScheme(s);
  std::vector<std::size_t> n(levels + 1);
  n[0] = y.size();
  for (int j = 1; j <= levels; ++j)
  {
    n[j] = (n[j - 1] + 1) / 2;
  }
  for (int j = levels; j >= 1; --j)
  {
    refSynthesise(y, n[j - 1], r);
  }
  return y;
}

// ---------------------------------------------------------------------------
// Test data: frame-major, frameSize values per frame.

/// Smooth trajectories (sines, ramps, a large offset on some) mixed with
/// uniformly random ones (every third value), fixed seed.
template <class Real>
std::vector<Real> makeFrames(std::size_t T, std::size_t frameSize, unsigned seed)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::vector<double> amp(frameSize), freq(frameSize), phase(frameSize), slope(frameSize);
  for (std::size_t i = 0; i < frameSize; ++i)
  {
    amp[i] = uni(rng);
    freq[i] = 0.5 + 2.0 * std::abs(uni(rng));
    phase[i] = 3.0 * uni(rng);
    slope[i] = uni(rng);
  }
  std::vector<Real> f(T * frameSize);
  for (std::size_t t = 0; t < T; ++t)
  {
    const double u = T > 1 ? static_cast<double>(t) / static_cast<double>(T - 1) : 0.0;
    for (std::size_t i = 0; i < frameSize; ++i)
    {
      double v;
      if (i % 3 == 2)
      {
        v = uni(rng);
      }
      else
      {
        v = amp[i] * std::sin(6.283185307179586 * freq[i] * u + phase[i]) + slope[i] * u;
      }
      f[t * frameSize + i] = static_cast<Real>(v);
    }
  }
  return f;
}

template <class Real>
double range(const std::vector<Real>& v)
{
  const auto mm = std::minmax_element(v.begin(), v.end());
  return static_cast<double>(*mm.second) - static_cast<double>(*mm.first);
}

template <class Real>
double maxAbsDiff(const std::vector<Real>& a, const std::vector<Real>& b)
{
  double m = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
  {
    m = std::max(m, std::abs(static_cast<double>(a[i]) - static_cast<double>(b[i])));
  }
  return m;
}

std::vector<double> trajectory(const std::vector<double>& frames, std::size_t T, std::size_t fs,
  std::size_t i)
{
  std::vector<double> x(T);
  for (std::size_t t = 0; t < T; ++t)
  {
    x[t] = frames[t * fs + i];
  }
  return x;
}

// ---------------------------------------------------------------------------
// 1. Perfect reconstruction.

template <class Real>
class LiftingReconstruction : public ::testing::Test
{
};
using RealTypes = ::testing::Types<float, double>;
TYPED_TEST_SUITE(LiftingReconstruction, RealTypes);

TYPED_TEST(LiftingReconstruction, EverySchemeLengthAndLevelCount)
{
  using Real = TypeParam;
  const double relTol = sizeof(Real) == 4 ? 1e-5 : 1e-12;
  const std::size_t fs = 3 * 37;
  int cases = 0;
  for (WaveletScheme s : AllSchemes)
  {
    for (std::size_t T : TestLengths)
    {
      for (int N = 0; N <= twc::maxLevels(T); ++N)
      {
        const std::vector<Real> x = makeFrames<Real>(T, fs, 1234u + static_cast<unsigned>(T));
        std::vector<Real> y = x;
        twc::forwardTransform(y.data(), T, fs, s, N);
        if (N > 0 && T > 1)
        {
          // The transform did something (guards against a no-op passing).
          EXPECT_GT(maxAbsDiff(x, y), 1e-3) << describe(s, T, N);
        }
        twc::inverseTransform(y.data(), T, fs, s, N);
        const double tol = relTol * range(x);
        EXPECT_LE(maxAbsDiff(x, y), tol) << describe(s, T, N);
        ++cases;
      }
    }
  }
  // 4 schemes x (maxLevels(T) + 1) level counts for T = 1, 2, 3, 5, 8, 17, 100.
  EXPECT_EQ(cases, 4 * (1 + 2 + 2 + 3 + 4 + 5 + 7));
}

TYPED_TEST(LiftingReconstruction, FramesLargerThanOneChunk)
{
  using Real = TypeParam;
  const double relTol = sizeof(Real) == 4 ? 1e-5 : 1e-12;
  const std::size_t fs = 3 * 6000; // 18000 > 16384 values: two chunks per frame
  for (WaveletScheme s : AllSchemes)
  {
    for (std::size_t T : { std::size_t(5), std::size_t(17) })
    {
      const int N = twc::maxLevels(T);
      const std::vector<Real> x = makeFrames<Real>(T, fs, 99u);
      std::vector<Real> y = x;
      twc::forwardTransform(y.data(), T, fs, s, N);
      twc::inverseTransform(y.data(), T, fs, s, N);
      EXPECT_LE(maxAbsDiff(x, y), relTol * range(x)) << describe(s, T, N);
    }
  }
}

// The frame-wide, chunked, threaded transform equals the scalar reference on
// every trajectory, including the values beyond the first 16384-value chunk.
TEST(Lifting, ForwardMatchesScalarReference)
{
  for (WaveletScheme s : AllSchemes)
  {
    for (std::size_t T : TestLengths)
    {
      const std::size_t fs = T <= 17 ? 3 * 6000 : 3 * 37;
      const std::vector<double> x = makeFrames<double>(T, fs, 7u);
      for (int N = 0; N <= twc::maxLevels(T); ++N)
      {
        std::vector<double> y = x;
        twc::forwardTransform(y.data(), T, fs, s, N);
        double worst = 0;
        // Trajectories on both sides of the chunk boundary and at the end.
        for (std::size_t i : { std::size_t(0), std::size_t(1), std::size_t(2), std::size_t(40),
               fs / 2, std::size_t(16383 % fs), std::size_t(16384 % fs), fs - 1 })
        {
          const std::vector<double> ref = refForward(trajectory(x, T, fs, i), s, N);
          const std::vector<double> got = trajectory(y, T, fs, i);
          worst = std::max(worst, maxAbsDiff(ref, got));
        }
        EXPECT_LE(worst, 1e-13) << describe(s, T, N);
      }
    }
  }
}

TEST(Lifting, FloatForwardMatchesReference)
{
  const std::size_t T = 100, fs = 3 * 37;
  const std::vector<double> xd = makeFrames<double>(T, fs, 5u);
  std::vector<float> xf(xd.begin(), xd.end());
  for (WaveletScheme s : AllSchemes)
  {
    std::vector<float> y = xf;
    twc::forwardTransform(y.data(), T, fs, s, 6);
    std::vector<double> xfd(xf.begin(), xf.end());
    double worst = 0;
    for (std::size_t i = 0; i < fs; ++i)
    {
      const std::vector<double> ref = refForward(trajectory(xfd, T, fs, i), s, 6);
      for (std::size_t t = 0; t < T; ++t)
      {
        worst = std::max(worst, std::abs(ref[t] - static_cast<double>(y[t * fs + i])));
      }
    }
    EXPECT_LE(worst, 1e-5) << twc::schemeInfo(s).name;
  }
}

TEST(Lifting, RejectsInvalidLevelsAndBands)
{
  std::vector<double> x(5 * 3, 1.0);
  EXPECT_THROW(twc::forwardTransform(x.data(), 5, 3, WaveletScheme::W42, 3), twc::Error);
  EXPECT_THROW(twc::forwardTransform(x.data(), 5, 3, WaveletScheme::W42, -1), twc::Error);
  EXPECT_THROW(twc::inverseTransform(x.data(), 5, 3, WaveletScheme::W42, 3), twc::Error);
  EXPECT_THROW(twc::inverseTransform(x.data(), 5, 3, WaveletScheme::W42, 2, 0), twc::Error);
  EXPECT_THROW(twc::inverseTransform(x.data(), 5, 3, WaveletScheme::W42, 2, 4), twc::Error);
  EXPECT_THROW(twc::SubbandLayout(1, 1), twc::Error);
  EXPECT_THROW(twc::synthesisGains(8, WaveletScheme::W22, 4), twc::Error);
  EXPECT_THROW(twc::schemeInfo(static_cast<WaveletScheme>(4)), twc::Error);
}

// ---------------------------------------------------------------------------
// 2. Polynomials: the predict of order p is exact on polynomials of degree < p.
// Interior details (all predict taps inside [0, n)) are exactly zero; the ones
// whose taps reflect at a boundary are not (the extension of a non-symmetric
// polynomial is not that polynomial). Integer samples and dyadic taps make the
// arithmetic exact in double.

struct PolyCase
{
  WaveletScheme scheme;
  std::vector<double> coef; // c0 + c1 t + c2 t^2 + ...
};

double poly(const std::vector<double>& c, double t)
{
  double v = 0;
  for (std::size_t j = c.size(); j-- > 0;)
  {
    v = v * t + c[j];
  }
  return v;
}

TEST(Lifting, PolynomialDetailsVanishInTheInterior)
{
  const PolyCase cases[] = {
    { WaveletScheme::W20, { 0, 1 } },            // the ramp 0, 1, 2, ...
    { WaveletScheme::W22, { 3, -2 } },           // a line
    { WaveletScheme::W42, { 5, -3, 2, 1 } },     // a cubic
    { WaveletScheme::W62, { 1, 2, -1, 3, -2, 1 } }, // a quintic
  };
  for (const PolyCase& pc : cases)
  {
    const int taps = twc::schemeInfo(pc.scheme).predictTaps;
    for (std::size_t T : { std::size_t(16), std::size_t(17), std::size_t(24), std::size_t(25) })
    {
      const std::size_t fs = 3, ne = (T + 1) / 2, no = T / 2;
      std::vector<double> x(T * fs);
      for (std::size_t t = 0; t < T; ++t)
      {
        for (std::size_t c = 0; c < fs; ++c)
        {
          // Three copies of the polynomial, shifted in time by c.
          x[t * fs + c] = poly(pc.coef, static_cast<double>(t) + static_cast<double>(c));
        }
      }
      std::vector<double> y = x;
      twc::forwardTransform(y.data(), T, fs, pc.scheme, 1);
      int zeros = 0;
      for (std::size_t k = 0; k < no; ++k)
      {
        // Taps of detail k: evens 2(k - taps/2 + 1) .. 2(k + taps/2).
        const long lo = 2 * (static_cast<long>(k) - taps / 2 + 1);
        const long hi = 2 * (static_cast<long>(k) + taps / 2);
        const bool interior = lo >= 0 && hi <= static_cast<long>(T) - 1;
        for (std::size_t c = 0; c < fs; ++c)
        {
          const double h = y[(ne + k) * fs + c];
          if (interior)
          {
            EXPECT_EQ(h, 0.0) << twc::schemeInfo(pc.scheme).name << " T=" << T << " k=" << k;
            ++zeros;
          }
          else
          {
            EXPECT_GT(std::abs(h), 0.1) << twc::schemeInfo(pc.scheme).name << " T=" << T
                                        << " boundary k=" << k;
          }
        }
      }
      // The number of interior details: no - (taps/2 - 1) on the left, and on
      // the right those with 2k + taps <= T - 1.
      const long right = (static_cast<long>(T) - 1 - taps) / 2; // last interior k
      const long expected = std::max(0L, right - (taps / 2 - 1) + 1);
      EXPECT_EQ(zeros, 3 * expected) << twc::schemeInfo(pc.scheme).name << " T=" << T;
      // [2,0] has no update: the approximation is exactly the even samples.
      if (pc.scheme == WaveletScheme::W20)
      {
        for (std::size_t m = 0; m < ne; ++m)
        {
          EXPECT_EQ(y[m * fs], x[2 * m * fs]);
        }
      }
    }
  }
}

// [2,0] on the ramp 0, 1, 2, ...: for even T the last detail reflects
// x[T] -> x[T-2], so h = (T-1) - (T-2) = 1; for odd T all details are 0.
TEST(Lifting, RampBoundaryDetailOf20)
{
  for (std::size_t T : { std::size_t(8), std::size_t(9) })
  {
    std::vector<double> x(T);
    for (std::size_t t = 0; t < T; ++t)
    {
      x[t] = static_cast<double>(t);
    }
    twc::forwardTransform(x.data(), T, 1, WaveletScheme::W20, 1);
    const std::size_t ne = (T + 1) / 2;
    for (std::size_t k = 0; k < T / 2; ++k)
    {
      const double expected = (T % 2 == 0 && k == T / 2 - 1) ? 1.0 : 0.0;
      EXPECT_EQ(x[ne + k], expected) << "T=" << T << " k=" << k;
    }
  }
}

// ---------------------------------------------------------------------------
// 3. A hand-computed [2,2] level: h[k] = x[2k+1] - (x[2k] + x[2k+2])/2,
// l[m] = x[2m] + (h[m-1] + h[m])/4, h[-1] = h[0], h[no] = h[no-1] for odd n.

TEST(Lifting, HandComputed22EvenLength)
{
  // T = 6; three coordinates per frame.
  //  c0: 3 7 1 4 9 2   h = 7-(3+1)/2 = 5, 4-(1+9)/2 = -1, 2-(9+x6=x4=9)/2 = -7
  //                    l = 3+(5+5)/4 = 5.5, 1+(5-1)/4 = 2, 9+(-1-7)/4 = 7
  //  c1: 0 2 4 6 8 10  h = 0, 0, 10-(8+8)/2 = 2;  l = 0, 4, 8+(0+2)/4 = 8.5
  //  c2: -1 1 -1 1 -1 1  h = 2, 2, 2;  l = -1+1 = 0, 0, 0
  const double x0[6] = { 3, 7, 1, 4, 9, 2 }, x1[6] = { 0, 2, 4, 6, 8, 10 },
               x2[6] = { -1, 1, -1, 1, -1, 1 };
  std::vector<double> f(18);
  for (int t = 0; t < 6; ++t)
  {
    f[3 * t] = x0[t];
    f[3 * t + 1] = x1[t];
    f[3 * t + 2] = x2[t];
  }
  const std::vector<double> orig = f;
  twc::forwardTransform(f.data(), 6, 3, WaveletScheme::W22, 1);
  const std::vector<double> expected = {
    5.5, 0, 0,  //
    2, 4, 0,    //
    7, 8.5, 0,  // l
    5, 0, 2,    //
    -1, 0, 2,   //
    -7, 2, 2,   // h
  };
  EXPECT_EQ(f, expected);
  twc::inverseTransform(f.data(), 6, 3, WaveletScheme::W22, 1);
  EXPECT_EQ(f, orig);
}

TEST(Lifting, HandComputed22OddLength)
{
  // T = 5.
  //  c0: 3 7 1 4 9   h = 5, -1;  l = 5.5, 2, 9 + (h1 + h2=h1)/4 = 9 - 0.5 = 8.5
  //  c1: 0 2 4 6 8   h = 0, 0;   l = 0, 4, 8
  //  c2: -1 1 -1 1 -1  h = 2, 2;  l = 0, 0, -1 + (2+2)/4 = 0
  const std::vector<double> f0 = { 3, 0, -1, 7, 2, 1, 1, 4, -1, 4, 6, 1, 9, 8, -1 };
  std::vector<double> f = f0;
  twc::forwardTransform(f.data(), 5, 3, WaveletScheme::W22, 1);
  const std::vector<double> expected = {
    5.5, 0, 0,  //
    2, 4, 0,    //
    8.5, 8, 0,  // l
    5, 0, 2,    //
    -1, 0, 2,   // h
  };
  EXPECT_EQ(f, expected);
  twc::inverseTransform(f.data(), 5, 3, WaveletScheme::W22, 1);
  EXPECT_EQ(f, f0);
}

TEST(Lifting, HandComputed22TwoLevels)
{
  // T = 5, one value per frame: 3 7 1 4 9. Level 1 gives l = 5.5 2 8.5, h = 5 -1.
  // Level 2 on 5.5 2 8.5: h = 2 - (5.5+8.5)/2 = -5; l = 5.5 + (-5-5)/4 = 3,
  // 8.5 + (-5-5)/4 = 6. Layout: [l2 | h2 | h1] = 3 6 | -5 | 5 -1.
  std::vector<double> f = { 3, 7, 1, 4, 9 };
  twc::forwardTransform(f.data(), 5, 1, WaveletScheme::W22, 2);
  EXPECT_EQ(f, (std::vector<double>{ 3, 6, -5, 5, -1 }));
}

// ---------------------------------------------------------------------------
// 4. Subband layout.

TEST(SubbandLayout, CountsAndBegins)
{
  {
    // T = 17, N = 4: l lengths 17 9 5 3 2; h^(1..4) = 8 4 2 1.
    const twc::SubbandLayout L(17, 4);
    EXPECT_EQ(L.numBands(), 5);
    EXPECT_EQ(L.count, (std::vector<std::size_t>{ 2, 1, 2, 4, 8 }));
    EXPECT_EQ(L.begin, (std::vector<std::size_t>{ 0, 2, 3, 5, 9 }));
  }
  {
    // T = 100, N = 4: l lengths 100 50 25 13 7; h^(1..4) = 50 25 12 6.
    const twc::SubbandLayout L(100, 4);
    EXPECT_EQ(L.count, (std::vector<std::size_t>{ 7, 6, 12, 25, 50 }));
    EXPECT_EQ(L.begin, (std::vector<std::size_t>{ 0, 7, 13, 25, 50 }));
  }
  {
    const twc::SubbandLayout L(1, 0);
    EXPECT_EQ(L.count, (std::vector<std::size_t>{ 1 }));
    EXPECT_EQ(L.begin, (std::vector<std::size_t>{ 0 }));
  }
}

TEST(SubbandLayout, InvariantsForManyLengths)
{
  for (std::size_t T = 1; T <= 300; ++T)
  {
    for (int N = 0; N <= twc::maxLevels(T); ++N)
    {
      const twc::SubbandLayout L(T, N);
      ASSERT_EQ(L.begin.size(), static_cast<std::size_t>(N + 1));
      ASSERT_EQ(L.count.size(), static_cast<std::size_t>(N + 1));
      std::size_t sum = 0;
      for (int b = 0; b <= N; ++b)
      {
        EXPECT_EQ(L.begin[b], sum) << "T=" << T << " N=" << N << " b=" << b;
        EXPECT_GE(L.count[b], 1u) << "T=" << T << " N=" << N << " b=" << b;
        sum += L.count[b];
        const std::size_t p = std::size_t(1) << (N - b);
        EXPECT_EQ(L.framesUpToBand(b), (T + p - 1) / p) << "T=" << T << " N=" << N << " b=" << b;
        EXPECT_EQ(L.levelOfBand(b), b == 0 ? N : N - b + 1);
      }
      EXPECT_EQ(sum, T) << "T=" << T << " N=" << N;
      if (N > 0)
      {
        // The finest detail band is h^(1): floor(T/2) frames, at the end.
        EXPECT_EQ(L.count[N], T / 2);
        EXPECT_EQ(L.begin[N], (T + 1) / 2);
      }
    }
  }
}

// ---------------------------------------------------------------------------
// 5. Synthesis gains and Table 1.

/// Exact gains by brute force with the reference: the mean over all the
/// band's coefficients of the energy of its reconstructed impulse.
std::vector<double> referenceGains(std::size_t T, WaveletScheme s, int N)
{
  const twc::SubbandLayout L(T, N);
  std::vector<double> g(N + 1, 0.0);
  for (int b = 0; b <= N; ++b)
  {
    for (std::size_t k = L.begin[b]; k < L.begin[b] + L.count[b]; ++k)
    {
      std::vector<double> y(T, 0.0);
      y[k] = 1.0;
      const std::vector<double> x = refInverse(y, s, N);
      for (double v : x)
      {
        g[b] += v * v;
      }
    }
    g[b] /= static_cast<double>(L.count[b]);
  }
  return g;
}

// The one-level weights are the band's share (1/2) times the squared norm of
// its synthesis function; in the interior, computed by hand:
//  [2,0] low:  1 + 2 (1/2)^2 = 3/2;                        high: 1.
//  [2,2] low:  3/2;   high: impulse -> evens -1/4 -1/4, odds 3/4, -1/8, -1/8: 23/32.
//  [4,2] low:  1 + 2 (9/16)^2 + 2 (1/16)^2 = 105/64;
//        high: evens -1/4 -1/4, odds 23/32, -1/8, -1/8, 1/64, 1/64: 1379/2048.
//  [6,2] low:  1 + 2 (75/128)^2 + 2 (25/256)^2 + 2 (3/256)^2 = 111804/65536 (/2 = 0.852996826);
//        high: 171871/262144.
struct ExactOneLevel
{
  WaveletScheme scheme;
  double wlf, whf;
};
const ExactOneLevel ExactWeights[] = {
  { WaveletScheme::W20, 0.75, 0.5 },
  { WaveletScheme::W22, 0.75, 23.0 / 64 },
  { WaveletScheme::W42, 105.0 / 128, 1379.0 / 4096 },
  { WaveletScheme::W62, 0.852996826171875, 171871.0 / 524288 },
};

TEST(SynthesisGains, OneLevelMatchesTable1)
{
  const std::size_t T = 1024;
  for (const ExactOneLevel& e : ExactWeights)
  {
    const twc::SchemeInfo& info = twc::schemeInfo(e.scheme);
    const twc::SubbandLayout L(T, 1);
    const std::vector<double> g = twc::synthesisGains(T, e.scheme, 1);
    ASSERT_EQ(g.size(), 2u);
    const double wl = static_cast<double>(L.count[0]) / T * g[0];
    const double wh = static_cast<double>(L.count[1]) / T * g[1];
    // The low-pass weights are Table 1's for all four schemes.
    EXPECT_NEAR(wl / info.wlf, 1.0, 0.01) << info.name;
    EXPECT_NEAR(e.wlf / info.wlf, 1.0, 1e-8) << info.name;
    // The high-pass weights are the exact norms of these filters (interior).
    EXPECT_NEAR(wh / e.whf, 1.0, 1e-3) << info.name;
    if (e.scheme == WaveletScheme::W20 || e.scheme == WaveletScheme::W22)
    {
      EXPECT_NEAR(wh / info.whf, 1.0, 0.01) << info.name;
    }
    else
    {
      // Finding: Table 1's whf of [4,2] (0.3410644531 = 1397/4096) and [6,2]
      // (0.3359718323) are not the squared norms of the synthesis functions
      // of these filters (1379/4096 = 0.33667 and 0.32782): 1.3% and 2.4% off.
      EXPECT_NEAR(wh / info.whf, 1.0, 0.03) << info.name;
      EXPECT_GT(std::abs(wh / info.whf - 1.0), 0.01) << info.name;
    }
  }
}

// For all bands small enough to be computed without sampling (<= 64
// coefficients) synthesisGains is exact, boundaries included.
TEST(SynthesisGains, ExactForShortSequences)
{
  for (WaveletScheme s : AllSchemes)
  {
    for (std::size_t T : { std::size_t(2), std::size_t(5), std::size_t(17), std::size_t(100),
           std::size_t(128) })
    {
      for (int N = 0; N <= twc::maxLevels(T); ++N)
      {
        const std::vector<double> got = twc::synthesisGains(T, s, N);
        const std::vector<double> ref = referenceGains(T, s, N);
        ASSERT_EQ(got.size(), ref.size());
        for (std::size_t b = 0; b < ref.size(); ++b)
        {
          EXPECT_NEAR(got[b], ref[b], 1e-12 * ref[b]) << describe(s, T, N) << " band " << b;
        }
      }
    }
  }
}

// Long sequences: a sample of 64 coefficients per band, within 1% of the
// exact mean (0.6% off for band 2 of N = 4, see the known defect below).
TEST(SynthesisGains, SampledWithinOnePercentForLongSequences)
{
  const std::size_t T = 1024;
  for (WaveletScheme s : AllSchemes)
  {
    for (int N : { 1, 4 })
    {
      const std::vector<double> got = twc::synthesisGains(T, s, N);
      const std::vector<double> ref = referenceGains(T, s, N);
      for (std::size_t b = 0; b < ref.size(); ++b)
      {
        EXPECT_NEAR(got[b] / ref[b], 1.0, 1e-2) << describe(s, T, N) << " band " << b;
      }
    }
  }
}

// The gains are exact for long bands too (interior coefficients share one
// gain; the boundary ones are computed each). For [2,0], T = 1024, N = 1,
// band 0: (510 * 3/2 + 5/4 + 9/4) / 512.
TEST(SynthesisGains, ExactForLongSequences)
{
  const std::vector<double> got = twc::synthesisGains(1024, WaveletScheme::W20, 1);
  EXPECT_NEAR(got[0], (510 * 1.5 + 1.25 + 2.25) / 512, 1e-12);
  for (WaveletScheme s : AllSchemes)
  {
    const std::vector<double> g = twc::synthesisGains(1024, s, 4);
    const std::vector<double> ref = referenceGains(1024, s, 4);
    for (std::size_t b = 0; b < ref.size(); ++b)
    {
      EXPECT_NEAR(g[b], ref[b], 1e-12 * ref[b]) << describe(s, 1024, 4) << " band " << b;
    }
  }
}

// Which band gets which power of w_lf: a detail of level j is rebuilt through
// j-1 low-pass synthesis stages, so its weight is w_hf * w_lf^(j-1), i.e. the
// paper's w_i = w_hf * w_lf^(N-i) holds with i the band index of
// SubbandLayout (i = 1 the coarsest detail h^(N), i = N the finest h^(1)),
// not with i the decomposition level. The product is exact only for the two
// finest bands of [2,0] (the synthesis of a single low-pass impulse); for
// coarser bands the energy of a cascade is not the product of the energies.
TEST(SynthesisGains, BandConventionOfTheWeights)
{
  const std::size_t T = 4096;
  const int N = 4;
  const twc::SubbandLayout L(T, N);
  for (WaveletScheme s : AllSchemes)
  {
    const twc::SchemeInfo& info = twc::schemeInfo(s);
    const std::vector<double> g = twc::synthesisGains(T, s, N);
    std::vector<double> w(N + 1);
    for (int b = 0; b <= N; ++b)
    {
      w[b] = static_cast<double>(L.count[b]) / T * g[b];
    }
    // Finest band (b = N, h^(1)): w_hf, whatever N (the level convention
    // would give w_hf * w_lf^(N-1), 2.4 times smaller for [2,0]).
    const double exactWhf = [&] {
      for (const ExactOneLevel& e : ExactWeights)
        if (e.scheme == s)
          return e.whf;
      return 0.0;
    }();
    EXPECT_NEAR(w[N] / exactWhf, 1.0, 2e-3) << info.name;
    EXPECT_GT(w[N] / (info.whf * std::pow(info.wlf, N - 1)), 1.5) << info.name;
  }
  // [2,0]: the synthesis functions are hats. A detail of level j is a hat of
  // half-width 2^(j-1), the approximation of level N one of half-width 2^N;
  // a hat of half-width h has energy (2h^2 + 1) / (3h), times the band's share.
  const std::vector<double> g = twc::synthesisGains(T, WaveletScheme::W20, N);
  auto hat = [](double h) { return (2 * h * h + 1) / (3 * h); };
  EXPECT_NEAR(static_cast<double>(L.count[N]) / T * g[N], 0.5, 1e-12);
  EXPECT_NEAR(static_cast<double>(L.count[N - 1]) / T * g[N - 1] / (0.5 * 0.75), 1.0, 1e-3);
  for (int b = 1; b <= N; ++b)
  {
    const int j = L.levelOfBand(b);
    const double expected = hat(std::ldexp(1.0, j - 1)) * std::ldexp(1.0, -j);
    EXPECT_NEAR(static_cast<double>(L.count[b]) / T * g[b] / expected, 1.0, 0.01) << "band " << b;
  }
  const double w0 = static_cast<double>(L.count[0]) / T * g[0];
  EXPECT_NEAR(w0 / (hat(16) / 16), 1.0, 0.01);
  // ... which is far from the paper's product w_lf^N = 0.316.
  EXPECT_GT(w0 / std::pow(0.75, N), 2.0);
}

// ---------------------------------------------------------------------------
// 6. Temporal scalability: the partial inverse.

// With keptBands = k, the first framesUpToBand(k-1) frames are l^(N-k+1):
// exactly what a forward transform of N-k+1 levels gives.
TEST(PartialInverse, EqualsApproximationOfFewerLevels)
{
  const std::size_t fs = 3 * 37;
  for (WaveletScheme s : AllSchemes)
  {
    for (std::size_t T : { std::size_t(17), std::size_t(100) })
    {
      const std::vector<double> x = makeFrames<double>(T, fs, 11u);
      const int N = twc::maxLevels(T);
      const twc::SubbandLayout L(T, N);
      std::vector<double> coded = x;
      twc::forwardTransform(coded.data(), T, fs, s, N);
      for (int k = 1; k <= N + 1; ++k)
      {
        std::vector<double> y = coded;
        twc::inverseTransform(y.data(), T, fs, s, N, k);
        const int j = N - k + 1; // levels still applied
        const std::size_t frames = L.framesUpToBand(k - 1);
        std::vector<double> expected = x;
        twc::forwardTransform(expected.data(), T, fs, s, j);
        double worst = 0;
        for (std::size_t i = 0; i < frames * fs; ++i)
        {
          worst = std::max(worst, std::abs(y[i] - expected[i]));
        }
        EXPECT_LE(worst, 1e-12) << describe(s, T, N) << " keptBands=" << k;
        if (k == N + 1)
        {
          std::vector<double> full = coded;
          twc::inverseTransform(full.data(), T, fs, s, N);
          EXPECT_EQ(y, full) << describe(s, T, N);
          EXPECT_LE(maxAbsDiff(y, x), 1e-12 * range(x));
        }
        if (s == WaveletScheme::W20)
        {
          // No update: l^(j) is the sub-sampled sequence (to rounding: its
          // odd frames were rebuilt from details), and l^(N) exactly.
          const std::size_t step = std::size_t(1) << j;
          for (std::size_t m = 0; m < frames; ++m)
          {
            for (std::size_t i = 0; i < fs; ++i)
            {
              ASSERT_NEAR(y[m * fs + i], x[m * step * fs + i], 1e-12) << "k=" << k << " m=" << m;
              if (k == 1)
              {
                ASSERT_EQ(y[m * fs + i], x[m * step * fs + i]) << "m=" << m;
              }
            }
          }
        }
      }
    }
  }
}

/// The gain of one analysis low-pass on cos(w t) (the filters are symmetric,
/// so a cosine centred on an even sample stays one): with
/// G(w) = 1 + sum_j P_j cos(w d_j) (d_j the odd offsets of the predict taps),
/// h[k] = G(w) cos(w (2k+1)) and l[m] = (1 + 2 U G(w) cos w) cos(2 m w).
double lowPassGain(WaveletScheme s, double w)
{
  const RefScheme r = refScheme(s);
  const int taps = static_cast<int>(r.p.size());
  double g = 1;
  for (int j = 0; j < taps; ++j)
  {
    g += r.p[j] * std::cos(w * (2 * (j - taps / 2 + 1) - 1));
  }
  return 1 + 2 * r.u * g * std::cos(w);
}

double highPassGain(WaveletScheme s, double w)
{
  const RefScheme r = refScheme(s);
  const int taps = static_cast<int>(r.p.size());
  double g = 1;
  for (int j = 0; j < taps; ++j)
  {
    g += r.p[j] * std::cos(w * (2 * (j - taps / 2 + 1) - 1));
  }
  return g;
}

// x(t) = A cos(pi p t / (T-1)) with T - 1 = 64 is its own whole-sample
// symmetric extension at both ends, and stays so at every level (T - 1 is
// divisible by 2^6), so every coefficient is known in closed form:
// l^(j)[m] = prod_{i<j} H(2^i w) x(m 2^j),
// h^(j)[k] = prod_{i<j-1} H(2^i w) G(2^(j-1) w) x((2k+1) 2^(j-1)).
// The partial inverse frame m then differs from original frame m 2^j by
// |1 - prod H| |x|, small for a low frequency (H(w) = 1 + O(w^2)).
TEST(PartialInverse, LowFrequencyCosineIsApproximatedByTheFilterGain)
{
  const std::size_t T = 65;
  const double pi = 3.14159265358979323846;
  const std::size_t fs = 3;
  const double A[3] = { 1.0, 0.5, 2.0 };
  const int p[3] = { 1, 2, 1 };
  std::vector<double> x(T * fs);
  for (std::size_t t = 0; t < T; ++t)
  {
    for (std::size_t c = 0; c < fs; ++c)
    {
      x[t * fs + c] = A[c] * std::cos(pi * p[c] * static_cast<double>(t) / (T - 1));
    }
  }
  for (WaveletScheme s : AllSchemes)
  {
    const int N = 4;
    const twc::SubbandLayout L(T, N);
    std::vector<double> coded = x;
    twc::forwardTransform(coded.data(), T, fs, s, N);
    // Every coefficient of the forward transform.
    for (int b = 0; b <= N; ++b)
    {
      const int j = L.levelOfBand(b);
      for (std::size_t q = 0; q < L.count[b]; ++q)
      {
        for (std::size_t c = 0; c < fs; ++c)
        {
          const double w = pi * p[c] / (T - 1);
          double gain = 1;
          for (int i = 0; i < (b == 0 ? j : j - 1); ++i)
          {
            gain *= lowPassGain(s, std::ldexp(w, i));
          }
          std::size_t t;
          if (b == 0)
          {
            t = q << j;
          }
          else
          {
            gain *= highPassGain(s, std::ldexp(w, j - 1));
            t = (2 * q + 1) << (j - 1);
          }
          EXPECT_NEAR(coded[(L.begin[b] + q) * fs + c], gain * x[t * fs + c], 1e-12)
            << twc::schemeInfo(s).name << " band " << b << " q=" << q << " c=" << c;
        }
      }
    }
    // The partial inverses.
    for (int k = 1; k <= N; ++k)
    {
      std::vector<double> y = coded;
      twc::inverseTransform(y.data(), T, fs, s, N, k);
      const int j = N - k + 1;
      for (std::size_t c = 0; c < fs; ++c)
      {
        const double w = pi * p[c] / (T - 1);
        double gain = 1;
        for (int i = 0; i < j; ++i)
        {
          gain *= lowPassGain(s, std::ldexp(w, i));
        }
        const double bound = std::abs(1 - gain) * A[c] + 1e-12;
        // A meaningful bound: under 20% of the amplitude even at 1/16 of the
        // frame rate with p = 2, i.e. 4 frames per period (for [2,2]:
        // H(w) - 1 = (1 - cos w) cos w / 2, 15.6% there, 4.8% for p = 1).
        EXPECT_LT(bound, 0.2 * A[c]) << twc::schemeInfo(s).name << " k=" << k << " c=" << c;
        for (std::size_t m = 0; m < L.framesUpToBand(k - 1); ++m)
        {
          const double orig = x[(m << j) * fs + c];
          const double got = y[m * fs + c];
          EXPECT_NEAR(got, gain * orig, 1e-12) << twc::schemeInfo(s).name << " k=" << k;
          EXPECT_LE(std::abs(got - orig), bound) << twc::schemeInfo(s).name << " k=" << k;
        }
      }
    }
  }
}

// ---------------------------------------------------------------------------
// 10. Names and level counts.

TEST(WaveletNames, Parse)
{
  EXPECT_EQ(twc::parseWaveletScheme("4,2"), WaveletScheme::W42);
  EXPECT_EQ(twc::parseWaveletScheme("[4,2]"), WaveletScheme::W42);
  EXPECT_EQ(twc::parseWaveletScheme("42"), WaveletScheme::W42);
  EXPECT_EQ(twc::parseWaveletScheme("[2, 0]"), WaveletScheme::W20);
  EXPECT_EQ(twc::parseWaveletScheme("2,2"), WaveletScheme::W22);
  EXPECT_EQ(twc::parseWaveletScheme("62"), WaveletScheme::W62);
  for (const char* bad : { "3,1", "", "4;2", "4,2,0", "a42", "24", "4,2x" })
  {
    EXPECT_THROW(twc::parseWaveletScheme(bad), twc::Error) << "'" << bad << "'";
  }
  try
  {
    twc::parseWaveletScheme("3,1");
    FAIL() << "no exception";
  }
  catch (const twc::Error& e)
  {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("3,1"), std::string::npos) << msg;
    EXPECT_NE(msg.find("4,2"), std::string::npos) << msg;
  }
  // The names round-trip.
  for (WaveletScheme s : AllSchemes)
  {
    EXPECT_EQ(twc::parseWaveletScheme(twc::schemeInfo(s).name), s);
  }
}

TEST(WaveletNames, SchemeConstantsAreThePapers)
{
  const twc::SchemeInfo& w42 = twc::schemeInfo(WaveletScheme::W42);
  EXPECT_STREQ(w42.name, "[4,2]");
  EXPECT_EQ(w42.predictTaps, 4);
  EXPECT_EQ(w42.predict[0], 1.0 / 16);
  EXPECT_EQ(w42.predict[1], -9.0 / 16);
  EXPECT_EQ(w42.updateTaps, 2);
  EXPECT_EQ(w42.update[0], 0.25);
  EXPECT_EQ(twc::schemeInfo(WaveletScheme::W20).updateTaps, 0);
  for (WaveletScheme s : AllSchemes)
  {
    // Predict taps sum to -1 (exact on constants), symmetric.
    const twc::SchemeInfo& in = twc::schemeInfo(s);
    double sum = 0;
    for (int j = 0; j < in.predictTaps; ++j)
    {
      sum += in.predict[j];
      EXPECT_EQ(in.predict[j], in.predict[in.predictTaps - 1 - j]);
    }
    EXPECT_DOUBLE_EQ(sum, -1.0) << in.name;
  }
}

TEST(WaveletLevels, MaxAndDefault)
{
  EXPECT_EQ(twc::maxLevels(0), 0);
  EXPECT_EQ(twc::maxLevels(1), 0);
  EXPECT_EQ(twc::maxLevels(2), 1);
  EXPECT_EQ(twc::maxLevels(3), 1);
  EXPECT_EQ(twc::maxLevels(4), 2);
  EXPECT_EQ(twc::maxLevels(17), 4);
  EXPECT_EQ(twc::maxLevels(100), 6);
  EXPECT_EQ(twc::maxLevels(1024), 10);
  for (std::size_t T = 1; T < 5000; ++T)
  {
    const int N = twc::maxLevels(T);
    EXPECT_LE(std::size_t(1) << N, T);
    EXPECT_GT(std::size_t(2) << N, T);
  }
  EXPECT_EQ(twc::defaultLevels(1), 0);
  EXPECT_EQ(twc::defaultLevels(2), 1);
  EXPECT_EQ(twc::defaultLevels(8), 3);
  EXPECT_EQ(twc::defaultLevels(16), 4);
  EXPECT_EQ(twc::defaultLevels(204), 4);
  EXPECT_EQ(twc::defaultLevels(1023), 4);
  EXPECT_EQ(twc::defaultLevels(1024), 7);
  EXPECT_EQ(twc::defaultLevels(100000), 7);
}

} // namespace
