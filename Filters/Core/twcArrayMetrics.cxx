// SPDX-License-Identifier: BSD-3-Clause
#include "twcArrayMetrics.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace twc
{

namespace
{
template <class T>
double load(const DataArray& a, std::size_t i)
{
  T v;
  std::memcpy(&v, a.values.data() + sizeof(T) * i, sizeof(T));
  return static_cast<double>(v);
}

double difference(double x, double y)
{
  if (std::isfinite(x) && std::isfinite(y))
    return std::fabs(x - y);
  const bool same = (std::isnan(x) && std::isnan(y)) || x == y;
  return same ? 0.0 : std::numeric_limits<double>::infinity();
}
} // namespace

double numericValue(const DataArray& a, std::size_t i)
{
  switch (a.vtkType)
  {
    case 2:
    case 15:
      return load<std::int8_t>(a, i);
    case 3:
      return load<std::uint8_t>(a, i);
    case 4:
      return load<std::int16_t>(a, i);
    case 5:
      return load<std::uint16_t>(a, i);
    case 6:
      return load<std::int32_t>(a, i);
    case 7:
      return load<std::uint32_t>(a, i);
    case 8:
    case 12:
    case 16:
      return load<std::int64_t>(a, i);
    case 9:
    case 17:
      return load<std::uint64_t>(a, i);
    case 10:
      return load<float>(a, i);
    default:
      return load<double>(a, i);
  }
}

std::vector<ArrayError> compareArrays(
  const Sequence& original, const Sequence& decoded, const std::vector<std::size_t>& originalFrame)
{
  std::vector<ArrayError> out;
  for (const DataArray& d : decoded.arrays)
  {
    const auto o = std::find_if(original.arrays.begin(), original.arrays.end(), [&](const DataArray& x) {
      return x.name == d.name && x.association == d.association && x.components == d.components;
    });
    if (o == original.arrays.end() || DataArray::valueSize(o->vtkType) == 0 ||
      DataArray::valueSize(d.vtkType) == 0)
      continue;
    const std::size_t nc = static_cast<std::size_t>(d.components);
    const std::size_t perFrameD = d.timeVarying ? d.values.size() / DataArray::valueSize(d.vtkType) /
        std::max<std::size_t>(1, decoded.numFrames)
                                                : d.values.size() / DataArray::valueSize(d.vtkType);
    const std::size_t perFrameO = o->timeVarying ? o->values.size() / DataArray::valueSize(o->vtkType) /
        std::max<std::size_t>(1, original.numFrames)
                                                 : o->values.size() / DataArray::valueSize(o->vtkType);
    if (perFrameD != perFrameO || perFrameD % nc != 0)
      continue;
    ArrayError e;
    e.name = d.name;
    e.association = d.association;
    e.components = d.components;
    e.maxError.assign(nc, 0.0);
    std::vector<double> sum(nc, 0.0);
    const std::size_t frames = d.timeVarying ? decoded.numFrames : 1;
    for (std::size_t m = 0; m < frames; ++m)
    {
      const std::size_t t = !o->timeVarying ? 0 : originalFrame.empty() ? m : originalFrame[m];
      if (o->timeVarying && t >= original.numFrames)
        continue;
      for (std::size_t k = 0; k < perFrameD; ++k)
      {
        const double err = difference(numericValue(*o, t * perFrameO + k), numericValue(d, m * perFrameD + k));
        e.maxError[k % nc] = std::max(e.maxError[k % nc], err);
        sum[k % nc] += err * err;
      }
      e.values += perFrameD;
    }
    for (std::size_t c = 0; c < nc; ++c)
      e.rmsError.push_back(e.values ? std::sqrt(sum[c] * static_cast<double>(nc) / static_cast<double>(e.values)) : 0.0);
    out.push_back(std::move(e));
  }
  return out;
}

} // namespace twc
