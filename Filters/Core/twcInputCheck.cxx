// SPDX-License-Identifier: BSD-3-Clause
#include "twcInputCheck.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

namespace twc
{

void checkTransformRange(const Sequence& seq, WaveletScheme scheme, int levels)
{
  // 1/1024 of the largest finite value: room for the rounding of the
  // quantizer, its reconstruction offsets and the inverse transform.
  const double carried =
    (seq.scalar == ScalarKind::Float32 ? static_cast<double>(std::numeric_limits<float>::max())
                                       : std::numeric_limits<double>::max()) /
    1024 / transformGrowth(scheme, levels);
  visitPoints(seq, [&](const auto& p) {
    for (std::size_t i = 0; i < p.size(); ++i)
    {
      const double v = static_cast<double>(p[i]);
      if (std::abs(v) > carried)
      {
        char buf[256];
        std::snprintf(buf, sizeof buf,
          "Point %zu of time step %zu has a coordinate of %g: the %s wavelet transform of %d "
          "levels (%s) carries coordinates up to %.3g in magnitude. Scale or translate the "
          "coordinates, or store them in float64.",
          (i % seq.valuesPerFrame()) / 3, i / seq.valuesPerFrame(), v,
          seq.scalar == ScalarKind::Float32 ? "float32" : "float64", levels,
          schemeInfo(scheme).name, carried);
        throw Error(buf);
      }
    }
  });
}

namespace
{
/// The q-quantile of `values` (reorders them).
double quantile(std::vector<double>& values, double q)
{
  const std::size_t k = static_cast<std::size_t>(q * static_cast<double>(values.size() - 1));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}
} // namespace

OutlierReport findOutliers(const Sequence& seq, double factor, std::size_t maxReported)
{
  OutlierReport report;
  const std::size_t n = seq.numPoints * seq.numFrames;
  if (n < 8)
  {
    return report; // too few points to tell a bulk from outliers
  }
  // The bulk from an evenly strided sample of at most 2^16 points: the
  // percentiles need no more, and the scan below is then one pass.
  const std::size_t stride = std::max<std::size_t>(1, n / 65536);
  std::array<double, 3> low{}, high{};
  visitPoints(seq, [&](const auto& p) {
    std::vector<double> sample;
    sample.reserve(n / stride + 1);
    for (int c = 0; c < 3; ++c)
    {
      sample.clear();
      for (std::size_t i = 0; i < n; i += stride)
        sample.push_back(static_cast<double>(p[3 * i + c]));
      low[c] = quantile(sample, 0.01);
      high[c] = quantile(sample, 0.99);
    }
  });
  report.extent = std::max({ high[0] - low[0], high[1] - low[1], high[2] - low[2] });
  if (!(report.extent > 0))
  {
    return report; // all points (but at most 1 %) in one place: no scale to judge by
  }
  const double margin = factor * report.extent;
  visitPoints(seq, [&](const auto& p) {
    for (std::size_t i = 0; i < 3 * n; ++i)
    {
      const int c = static_cast<int>(i % 3);
      const double v = static_cast<double>(p[i]);
      const double beyond = std::max(low[c] - v, v - high[c]);
      if (beyond <= margin)
        continue;
      ++report.count;
      Outlier o;
      o.frame = i / seq.valuesPerFrame();
      o.point = (i % seq.valuesPerFrame()) / 3;
      o.coordinate = c;
      o.value = v;
      o.extents = beyond / report.extent;
      auto& list = report.outliers;
      if (list.size() < maxReported || o.extents > list.back().extents)
      {
        if (list.size() == maxReported)
          list.pop_back();
        list.insert(std::upper_bound(list.begin(), list.end(), o,
                      [](const Outlier& a, const Outlier& b) { return a.extents > b.extents; }),
          o);
      }
    }
  });
  return report;
}

std::string OutlierReport::describe() const
{
  if (empty())
  {
    return {};
  }
  const Outlier& o = outliers.front();
  char buf[512];
  std::snprintf(buf, sizeof buf,
    "Point %zu of time step %zu has %c = %g, %.3g times the extent of the other points (%.4g) "
    "away from them: such a point sets the range of the quantization and the scale of the KG "
    "error, so every other point loses precision. %zu coordinate%s lie%s that far out; check the "
    "input or remove %s.",
    o.point, o.frame, "xyz"[o.coordinate], o.value, o.extents, extent, count,
    count == 1 ? "" : "s", count == 1 ? "s" : "", count == 1 ? "it" : "them");
  return buf;
}

} // namespace twc
