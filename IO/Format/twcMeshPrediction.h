// SPDX-License-Identifier: BSD-3-Clause
// The predictors of the mesh coding of a band (format 1.0 onwards): each
// index of a point, per frame and coordinate, predicted from the mesh
// neighbours coded before it in the coding order, or from the previous frame
// moved as they moved, and the encoder's choice among them. Both band coders
// that code in mesh order (the binary context coder, twcBandCoder.cxx, and the
// grouped coder, twcGroupCoder.cxx) share them, so that they predict alike.
#ifndef twcMeshPrediction_h
#define twcMeshPrediction_h

#include "twcBandCoder.h" // BandView
#include "twcCodingOrder.h"
#include "twcQuantizer.h" // MaxQuantizedMagnitude

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

namespace twc
{
namespace prediction
{

/// Predictors of the mesh coding, chosen per frame and coordinate.
enum Predictor
{
  NoPrediction = 0, ///< the index itself (most detail frames)
  Spatial = 1,      ///< the mean of the neighbours coded before
  Motion = 2,       ///< the same point in the previous frame, moved as its neighbours moved
  Similar = 3,      ///< the same point in the previous frame, moved as the neighbour
                    ///< closest to it there moved (field bands only)
  Repeated = 4,     ///< the index of a point coded before with the same history,
                    ///< else Similar (field bands only)
};

/// The Similar prediction of point order[i], coordinate c: of the neighbours
/// coded before it (or the point coded just before, when it has none), the
/// one whose index in the previous frame was closest to this point's (the
/// first of equals) carries its change. Fields that repeat along the mesh
/// (the twin points of a one-cell-thick 2-D case, the rings of a revolved
/// body) are then predicted exactly where a mean would blur them.
inline std::int64_t predictSimilar(const std::int32_t* cur, const std::int32_t* prev,
  const std::int32_t* prev2, const CodingOrder& m, std::size_t i, int c, std::int64_t* distance = nullptr)
{
  const std::size_t k = 3 * std::size_t(m.order[i]) + c;
  std::int64_t bestDistance = -1, pred = prev[k];
  auto consider = [&](std::uint32_t point) {
    const std::size_t j = 3 * std::size_t(point) + c;
    const std::int64_t d = 2 * std::abs(std::int64_t(prev[j]) - prev[k]) +
      (prev2 ? std::abs(std::int64_t(prev2[j]) - prev2[k]) : 0);
    if (bestDistance < 0 || d < bestDistance)
    {
      bestDistance = d;
      pred = std::int64_t(prev[k]) + cur[j] - prev[j];
    }
  };
  for (std::uint32_t j = m.priorBegin[i]; j < m.priorBegin[i + 1]; ++j)
    consider(m.prior[j]);
  if (i > 0)
    consider(m.order[i - 1]);
  if (distance)
    *distance = bestDistance;
  return std::clamp<std::int64_t>(pred, -MaxQuantizedMagnitude, MaxQuantizedMagnitude);
}

/// 1/n for the small counts of neighbours (roundedMean).
struct Reciprocals
{
  double of[65];
  constexpr Reciprocals()
    : of()
  {
    for (int n = 1; n <= 64; ++n)
      of[n] = 1.0 / n;
  }
};
inline constexpr Reciprocals MeanReciprocals{};

/// round(sum / n) in integers, the same on every machine: the sign of sum
/// times floor((|sum| + floor(n/2)) / n). For n <= 64 and a dividend below
/// 2^40 (every mean of quantized indices) a multiplication by 1/n in double
/// gives the same integer as the division, several times faster: the
/// product is within 2^-12 of the quotient, whose fraction is 0 or at least
/// 1/64, so adding 2^-10 before truncating lands on the quotient's floor.
inline std::int64_t roundedMean(std::int64_t sum, std::int64_t n)
{
  const std::int64_t a = (sum >= 0 ? sum : -sum) + n / 2;
  const std::int64_t m = n <= 64 && a < (std::int64_t(1) << 40)
    ? static_cast<std::int64_t>(static_cast<double>(a) * MeanReciprocals.of[n] + 0x1p-10)
    : a / n;
  return sum >= 0 ? m : -m;
}

/// What the predictors of point `order[i]`, coordinate c, start from: the
/// sums over its neighbours coded before it (or, when it has none, over the
/// point coded just before it) of their indices in frame `cur` and of their
/// change since frame `prev` (null for the band's first frame).
struct NeighbourSums
{
  std::int64_t value = 0, change = 0, count = 0;
};

inline NeighbourSums neighbourSums(const std::int32_t* cur, const std::int32_t* prev,
  const CodingOrder& m, std::size_t i, int c)
{
  NeighbourSums n;
  auto add = [&](std::uint32_t point) {
    const std::size_t k = 3 * std::size_t(point) + c;
    n.value += cur[k];
    n.change += prev ? std::int64_t(cur[k]) - prev[k] : 0;
    ++n.count;
  };
  for (std::uint32_t k = m.priorBegin[i]; k < m.priorBegin[i + 1]; ++k)
  {
    add(m.prior[k]);
  }
  if (n.count == 0 && i > 0)
  {
    add(m.order[i - 1]);
  }
  return n;
}

/// The prediction of one index by `mode`; `previous` is the same point's
/// index in the previous frame (motion only).
inline std::int64_t predict(int mode, const NeighbourSums& n, std::int64_t previous)
{
  std::int64_t p = 0;
  if (mode == Spatial && n.count > 0)
  {
    p = roundedMean(n.value, n.count);
  }
  else if (mode == Motion)
  {
    p = previous + (n.count > 0 ? roundedMean(n.change, n.count) : 0);
  }
  return std::clamp<std::int64_t>(p, -MaxQuantizedMagnitude, MaxQuantizedMagnitude);
}

/// The Repeated predictor's memory: a hash of each point's indices in the
/// band's frames so far, and, within the frame being coded, the last point
/// coded with each history. A point whose history equals that of a point
/// coded before it in this frame is predicted by that point's index: values
/// that were equal so far stay equal (twin points, symmetric meshes,
/// regions a front has not reached yet), wherever the two points lie. Encoder
/// and decoder keep the same memory, so a hash collision only costs a worse
/// prediction.
class HistoryMatch
{
public:
  explicit HistoryMatch(std::size_t points)
    : Hash(3 * points, 0x243F6A8885A308D3ull)
  {
    std::size_t size = 16;
    while (size < 2 * points)
      size <<= 1;
    Keys.resize(size);
    Points.resize(size);
    Stamp.assign(size, 0);
  }
  /// Starts coordinate c of a frame: forgets the points of the one before.
  void start() { ++Generation; }
  /// The point with point k's history coded before in this frame, or -1.
  std::int64_t find(std::size_t k) const
  {
    for (std::size_t s = slot(Hash[k]);; s = (s + 1) & (Keys.size() - 1))
    {
      if (Stamp[s] != Generation)
        return -1;
      if (Keys[s] == Hash[k])
        return Points[s];
    }
  }
  void remember(std::size_t k, std::uint32_t point)
  {
    std::size_t s = slot(Hash[k]);
    while (Stamp[s] == Generation && Keys[s] != Hash[k])
      s = (s + 1) & (Keys.size() - 1);
    Stamp[s] = Generation;
    Keys[s] = Hash[k];
    Points[s] = point;
  }
  /// Adds the frame just coded to every history.
  void append(const std::int32_t* frame)
  {
    for (std::size_t k = 0; k < Hash.size(); ++k)
    {
      std::uint64_t h = (Hash[k] ^ static_cast<std::uint32_t>(frame[k])) * 0x9E3779B97F4A7C15ull;
      Hash[k] = h ^ (h >> 29);
    }
  }

private:
  std::size_t slot(std::uint64_t h) const { return static_cast<std::size_t>(h >> 17) & (Keys.size() - 1); }
  std::vector<std::uint64_t> Hash, Keys;
  std::vector<std::uint32_t> Points, Stamp;
  std::uint32_t Generation = 0;
};

/// The Repeated prediction (frames after the first).
inline std::int64_t predictRepeated(const std::int32_t* cur, const std::int32_t* prev,
  const std::int32_t* prev2, const CodingOrder& m, std::size_t i, int c, const HistoryMatch& h)
{
  const std::int64_t same = h.find(3 * std::size_t(m.order[i]) + c);
  if (same >= 0)
    return cur[3 * std::size_t(same) + c];
  return predictSimilar(cur, prev, prev2, m, i, c);
}

/// The encoder's choice of predictor for each frame and coordinate (3 f + c):
/// the one with the smallest sum of absolute residuals (a proxy for their
/// cost); with `similar` (field bands) Similar and Repeated compete too.
std::vector<std::uint8_t> choosePredictors(
  const std::int32_t* q, const BandView& band, const CodingOrder& m, bool similar = false);

} // namespace prediction
} // namespace twc

#endif
