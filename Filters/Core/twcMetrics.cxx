// SPDX-License-Identifier: BSD-3-Clause
#include "twcMetrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace twc
{

ErrorStats compareSequences(
  const Sequence& original, const Sequence& decoded, const std::vector<std::size_t>& frameMap)
{
  if (original.numPoints != decoded.numPoints)
  {
    throw Error("The sequences have different numbers of points (" +
      std::to_string(original.numPoints) + " and " + std::to_string(decoded.numPoints) + ").");
  }
  if (frameMap.empty() && original.numFrames != decoded.numFrames)
  {
    throw Error("The sequences have different numbers of time steps (" +
      std::to_string(original.numFrames) + " and " + std::to_string(decoded.numFrames) + ").");
  }
  if (!frameMap.empty() && frameMap.size() != decoded.numFrames)
  {
    throw Error("The frame map does not match the decoded sequence.");
  }
  ErrorStats st;
  st.frames = decoded.numFrames;
  st.points = original.numPoints;
  const std::size_t V = original.numPoints;

  double lo[3], hi[3];
  std::fill(lo, lo + 3, std::numeric_limits<double>::infinity());
  std::fill(hi, hi + 3, -std::numeric_limits<double>::infinity());
  for (std::size_t t = 0; t < original.numFrames; ++t)
  {
    for (std::size_t v = 0; v < V; ++v)
    {
      for (int c = 0; c < 3; ++c)
      {
        const double x = original.coordinate(t, v, c);
        lo[c] = std::min(lo[c], x);
        hi[c] = std::max(hi[c], x);
      }
    }
  }
  st.diagonal = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
    (hi[2] - lo[2]) * (hi[2] - lo[2]));

  double errSq = 0, devSq = 0;
  for (std::size_t m = 0; m < decoded.numFrames; ++m)
  {
    const std::size_t t = frameMap.empty() ? m : frameMap[m];
    if (t >= original.numFrames)
    {
      throw Error("The frame map points past the original sequence.");
    }
    double mean[3] = { 0, 0, 0 };
    for (std::size_t v = 0; v < V; ++v)
    {
      for (int c = 0; c < 3; ++c)
      {
        mean[c] += original.coordinate(t, v, c);
      }
    }
    for (double& x : mean)
    {
      x /= static_cast<double>(V);
    }
    for (std::size_t v = 0; v < V; ++v)
    {
      for (int c = 0; c < 3; ++c)
      {
        const double x = original.coordinate(t, v, c);
        const double e = x - decoded.coordinate(m, v, c);
        errSq += e * e;
        devSq += (x - mean[c]) * (x - mean[c]);
        st.maxError = std::max(st.maxError, std::abs(e));
      }
    }
  }
  st.kgError = devSq > 0 ? 100.0 * std::sqrt(errSq / devSq) : (errSq > 0 ? 100.0 : 0.0);
  st.rmse = std::sqrt(errSq / (static_cast<double>(V) * decoded.numFrames));
  return st;
}

std::vector<std::size_t> matchFramesByTime(
  const std::vector<double>& originalTimes, const std::vector<double>& decodedTimes)
{
  std::vector<std::size_t> map(decodedTimes.size(), 0);
  for (std::size_t m = 0; m < decodedTimes.size(); ++m)
  {
    const auto it = std::lower_bound(originalTimes.begin(), originalTimes.end(), decodedTimes[m]);
    std::size_t t = static_cast<std::size_t>(it - originalTimes.begin());
    if (t == originalTimes.size() ||
      (t > 0 && decodedTimes[m] - originalTimes[t - 1] < originalTimes[t] - decodedTimes[m]))
    {
      t = t > 0 ? t - 1 : 0;
    }
    map[m] = t;
  }
  return map;
}

} // namespace twc
