// SPDX-License-Identifier: BSD-3-Clause
#include "twcMeshPrediction.h"

namespace twc
{
namespace prediction
{

std::vector<std::uint8_t> choosePredictors(
  const std::int32_t* q, const BandView& band, const CodingOrder& m, bool similar)
{
  const std::size_t V = band.points, fs = 3 * V;
  std::vector<std::uint8_t> modes(3 * band.frames, NoPrediction);
  std::vector<HistoryMatch> history;
  if (similar)
    history.assign(3, HistoryMatch(V));
  for (std::size_t f = 0; f < band.frames; ++f)
  {
    const std::int32_t* cur = q + f * fs;
    const std::int32_t* prev = f > 0 ? cur - fs : nullptr;
    for (int c = 0; c < 3; ++c)
    {
      if (similar)
        history[c].start();
      double cost[5] = { 0, 0, 0, 0, 0 };
      for (std::size_t i = 0; i < V; ++i)
      {
        const std::size_t k = 3 * std::size_t(m.order[i]) + c;
        const NeighbourSums n = neighbourSums(cur, prev, m, i, c);
        cost[NoPrediction] += std::abs(double(cur[k]));
        cost[Spatial] += std::abs(double(cur[k] - predict(Spatial, n, 0)));
        if (prev)
          cost[Motion] += std::abs(double(cur[k] - predict(Motion, n, prev[k])));
        if (prev && similar)
        {
          cost[Similar] += std::abs(double(cur[k] - predictSimilar(cur, prev, f > 1 ? prev - fs : nullptr, m, i, c)));
          cost[Repeated] += std::abs(
            double(cur[k] - predictRepeated(cur, prev, f > 1 ? prev - fs : nullptr, m, i, c, history[c])));
          history[c].remember(k, m.order[i]);
        }
      }
      int best = 0;
      for (int mode = 1; mode < (f > 0 ? (similar ? 5 : 3) : 2); ++mode)
        if (cost[mode] < cost[best])
          best = mode;
      modes[3 * f + c] = static_cast<std::uint8_t>(best);
    }
    for (HistoryMatch& h : history)
      h.append(cur);
  }
  return modes;
}

} // namespace prediction
} // namespace twc
