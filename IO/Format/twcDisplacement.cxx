// SPDX-License-Identifier: BSD-3-Clause
#include "twcDisplacement.h"

#include "twcByteIO.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace twc
{

std::optional<std::size_t> findDisplacement(const Sequence& seq)
{
  if (seq.numFrames < 2 || seq.numPoints == 0)
    return std::nullopt;
  const std::size_t n = seq.numValues(), fs = seq.valuesPerFrame();
  for (std::size_t k = 0; k < seq.arrays.size(); ++k)
  {
    const DataArray& d = seq.arrays[k];
    if (d.association != DataArray::Association::Point || d.components != 3 || !d.timeVarying ||
      !(d.vtkType == 10 || d.vtkType == 11) || d.values.size() != n * DataArray::valueSize(d.vtkType))
      continue;
    // The rounding of X + D in the coarser of the two precisions, on the
    // largest magnitudes: a few units in the last place.
    double scale = 0;
    for (std::size_t i = 0; i < n; ++i)
    {
      const double p = seq.scalar == ScalarKind::Float32 ? double(seq.points32[i]) : seq.points64[i];
      scale = std::max({ scale, std::fabs(p), std::fabs(d.realValue(i)) });
    }
    const bool single = seq.scalar == ScalarKind::Float32 || d.vtkType == 10;
    const double tolerance =
      8 * scale * (single ? std::numeric_limits<float>::epsilon() : std::numeric_limits<double>::epsilon());
    bool moves = false, same = std::isfinite(scale);
    for (std::size_t i = 0; i < n && same; ++i)
    {
      const double p = seq.scalar == ScalarKind::Float32 ? double(seq.points32[i]) : seq.points64[i];
      const double p0 = seq.scalar == ScalarKind::Float32 ? double(seq.points32[i % fs]) : seq.points64[i % fs];
      const double x = p - d.realValue(i), x0 = p0 - d.realValue(i % fs);
      same = std::fabs(x - x0) <= tolerance;
      moves = moves || p != p0;
    }
    if (same && moves)
      return k;
  }
  return std::nullopt;
}

Sequence referenceSequence(const Sequence& seq, const DataArray& displacement)
{
  Sequence r;
  r.kind = seq.kind;
  r.scalar = seq.scalar;
  r.numPoints = seq.numPoints;
  r.numFrames = seq.numFrames;
  r.times = seq.times;
  r.allocatePoints();
  const std::size_t fs = seq.valuesPerFrame();
  visitPoints(r, [&](auto& points) {
    using Real = typename std::decay_t<decltype(points)>::value_type;
    const std::vector<Real>& p = pointsOf<Real>(seq);
    for (std::size_t i = 0; i < fs; ++i)
    {
      const Real x = static_cast<Real>(double(p[i]) - displacement.realValue(i));
      for (std::size_t t = 0; t < seq.numFrames; ++t)
        points[t * fs + i] = x;
    }
  });
  return r;
}

void addDisplacement(Sequence& seq, const DataArray& displacement)
{
  const std::size_t n = seq.numFrames * seq.valuesPerFrame();
  visitPoints(seq, [&](auto& points) {
    using Real = typename std::decay_t<decltype(points)>::value_type;
    for (std::size_t i = 0; i < n; ++i)
      points[i] = static_cast<Real>(double(points[i]) + displacement.realValue(i));
  });
}

double spread(const Sequence& seq)
{
  double sum = 0;
  for (std::size_t t = 0; t < seq.numFrames; ++t)
    for (int c = 0; c < 3; ++c)
    {
      double mean = 0;
      for (std::size_t v = 0; v < seq.numPoints; ++v)
        mean += seq.coordinate(t, v, c);
      mean /= static_cast<double>(seq.numPoints);
      for (std::size_t v = 0; v < seq.numPoints; ++v)
      {
        const double d = seq.coordinate(t, v, c) - mean;
        sum += d * d;
      }
    }
  return std::sqrt(sum);
}

void writeDisplacement(std::size_t arrayIndex, std::vector<std::uint8_t>& out)
{
  ByteWriter o(out);
  o.varint(arrayIndex);
}

std::size_t readDisplacement(const std::uint8_t* data, std::size_t size)
{
  ByteReader r(data, size, "displacement section");
  const std::uint64_t k = r.varint();
  if (r.remaining() != 0 || k > (std::uint64_t(1) << 32))
    throw Error("The displacement section is damaged: the file is corrupt.");
  return static_cast<std::size_t>(k);
}

} // namespace twc
