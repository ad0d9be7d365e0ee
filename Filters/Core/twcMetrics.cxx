// SPDX-License-Identifier: BSD-3-Clause
#include "twcMetrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace twc
{

ErrorAccumulator::ErrorAccumulator()
{
  std::fill(Lo, Lo + 3, std::numeric_limits<double>::infinity());
  std::fill(Hi, Hi + 3, -std::numeric_limits<double>::infinity());
}

void ErrorAccumulator::add(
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
  if (Points != 0 && Points != original.numPoints)
  {
    throw Error("The parts compared have different numbers of points.");
  }
  Points = original.numPoints;
  Frames += decoded.numFrames;
  const std::size_t V = original.numPoints;
  for (std::size_t t = 0; t < original.numFrames; ++t)
  {
    for (std::size_t v = 0; v < V; ++v)
    {
      for (int c = 0; c < 3; ++c)
      {
        const double x = original.coordinate(t, v, c);
        Lo[c] = std::min(Lo[c], x);
        Hi[c] = std::max(Hi[c], x);
      }
    }
  }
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
        ErrSq += e * e;
        DevSq += (x - mean[c]) * (x - mean[c]);
        Max = std::max(Max, std::abs(e));
      }
    }
  }
}

ErrorStats ErrorAccumulator::result() const
{
  ErrorStats st;
  st.frames = Frames;
  st.points = Points;
  st.maxError = Max;
  if (Frames > 0)
  {
    st.diagonal = std::sqrt((Hi[0] - Lo[0]) * (Hi[0] - Lo[0]) + (Hi[1] - Lo[1]) * (Hi[1] - Lo[1]) +
      (Hi[2] - Lo[2]) * (Hi[2] - Lo[2]));
    st.rmse = std::sqrt(ErrSq / (static_cast<double>(Points) * static_cast<double>(Frames)));
  }
  st.kgError = DevSq > 0 ? 100.0 * std::sqrt(ErrSq / DevSq) : (ErrSq > 0 ? 100.0 : 0.0);
  return st;
}

ErrorSums::ErrorSums(std::size_t frames)
  : added(2 + 7 * frames, 0.0)
  , largest(7 + frames, 0.0)
{
  for (int c = 1; c < 7; ++c)
    largest[c] = -std::numeric_limits<double>::infinity();
}

void ErrorSums::add(const Sequence& original, const Sequence& decoded)
{
  if (original.numPoints != decoded.numPoints || original.numFrames != frames() ||
    decoded.numFrames != frames())
  {
    throw Error("The sequences compared have different numbers of points or time steps (" +
      std::to_string(original.numPoints) + " and " + std::to_string(decoded.numPoints) + " points, " +
      std::to_string(original.numFrames) + " and " + std::to_string(decoded.numFrames) + " steps).");
  }
  added[0] += static_cast<double>(original.numPoints);
  for (std::size_t t = 0; t < frames(); ++t)
  {
    double* f = added.data() + 2 + 7 * t;
    for (std::size_t v = 0; v < original.numPoints; ++v)
    {
      double m = 0;
      for (int c = 0; c < 3; ++c)
      {
        const double x = original.coordinate(t, v, c), e = decoded.coordinate(t, v, c) - x;
        f[c] += x;
        f[3 + c] += x * x;
        f[6] += e * e;
        m += e * e;
        largest[0] = std::max(largest[0], std::abs(e));
        largest[1 + c] = std::max(largest[1 + c], x);
        largest[4 + c] = std::max(largest[4 + c], -x);
      }
      largest[7 + t] = std::max(largest[7 + t], std::sqrt(m));
    }
    added[1] += f[6];
  }
}

ErrorStats ErrorSums::stats() const
{
  ErrorStats st;
  const double n = added[0];
  st.points = static_cast<std::size_t>(n);
  st.frames = frames();
  st.maxError = largest[0];
  double dev = 0;
  for (std::size_t t = 0; t < frames() && n > 0; ++t)
    for (int c = 0; c < 3; ++c)
    {
      const double s = added[2 + 7 * t + c], s2 = added[2 + 7 * t + 3 + c];
      dev += std::max(0.0, s2 - s * s / n);
    }
  if (n > 0 && frames() > 0)
  {
    double d2 = 0;
    for (int c = 0; c < 3; ++c)
      d2 += (largest[1 + c] + largest[4 + c]) * (largest[1 + c] + largest[4 + c]);
    st.diagonal = std::sqrt(d2);
    st.rmse = std::sqrt(added[1] / (n * static_cast<double>(frames())));
  }
  st.kgError = dev > 0 ? 100.0 * std::sqrt(added[1] / dev) : (added[1] > 0 ? 100.0 : 0.0);
  return st;
}

double ErrorSums::frameRMSE(std::size_t t) const
{
  return added[0] > 0 ? std::sqrt(added[2 + 7 * t + 6] / added[0]) : 0.0;
}

ErrorStats compareSequences(
  const Sequence& original, const Sequence& decoded, const std::vector<std::size_t>& frameMap)
{
  ErrorAccumulator a;
  a.add(original, decoded, frameMap);
  return a.result();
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
