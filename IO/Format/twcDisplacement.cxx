// SPDX-License-Identifier: BSD-3-Clause
#include "twcDisplacement.h"

#include "twcArrayCoder.h"
#include "twcByteIO.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace twc
{

namespace
{
double valueOf(const DataArray& a, std::size_t i)
{
  if (a.vtkType == 10)
  {
    float f;
    std::memcpy(&f, a.values.data() + 4 * i, 4);
    return f;
  }
  double d;
  std::memcpy(&d, a.values.data() + 8 * i, 8);
  return d;
}
} // namespace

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
      scale = std::max({ scale, std::fabs(p), std::fabs(valueOf(d, i)) });
    }
    const bool single = seq.scalar == ScalarKind::Float32 || d.vtkType == 10;
    const double tolerance =
      8 * scale * (single ? std::numeric_limits<float>::epsilon() : std::numeric_limits<double>::epsilon());
    bool moves = false, same = std::isfinite(scale);
    for (std::size_t i = 0; i < n && same; ++i)
    {
      const double p = seq.scalar == ScalarKind::Float32 ? double(seq.points32[i]) : seq.points64[i];
      const double p0 = seq.scalar == ScalarKind::Float32 ? double(seq.points32[i % fs]) : seq.points64[i % fs];
      const double x = p - valueOf(d, i), x0 = p0 - valueOf(d, i % fs);
      same = std::fabs(x - x0) <= tolerance;
      moves = moves || p != p0;
    }
    if (same && moves)
      return k;
  }
  return std::nullopt;
}

DataArray referenceOf(const Sequence& seq, const DataArray& displacement)
{
  DataArray r;
  r.name = "reference";
  r.association = DataArray::Association::Point;
  r.components = 3;
  r.timeVarying = false;
  r.vtkType = seq.scalar == ScalarKind::Float32 ? 10 : 11;
  r.values.resize(seq.valuesPerFrame() * DataArray::valueSize(r.vtkType));
  for (std::size_t i = 0; i < seq.valuesPerFrame(); ++i)
  {
    const double p = seq.scalar == ScalarKind::Float32 ? double(seq.points32[i]) : seq.points64[i];
    const double x = p - valueOf(displacement, i);
    if (r.vtkType == 10)
    {
      const float f = static_cast<float>(x);
      std::memcpy(r.values.data() + 4 * i, &f, 4);
    }
    else
      std::memcpy(r.values.data() + 8 * i, &x, 8);
  }
  return r;
}

void addDisplacement(Sequence& seq, const DataArray& reference, const DataArray& displacement)
{
  const std::size_t fs = seq.valuesPerFrame(), n = seq.numFrames * fs;
  visitPoints(seq, [&](auto& points) {
    using Real = typename std::decay_t<decltype(points)>::value_type;
    for (std::size_t i = 0; i < n; ++i)
      points[i] = static_cast<Real>(double(points[i]) + valueOf(reference, i % fs) + valueOf(displacement, i));
  });
}

void writeDisplacement(std::size_t arrayIndex, const DataArray& reference, std::size_t numPoints,
  std::vector<std::uint8_t>& out)
{
  ByteWriter o(out);
  o.varint(arrayIndex);
  encodeArray(reference, numPoints, 1, out);
}

DisplacementSection readDisplacement(const std::uint8_t* data, std::size_t size, std::size_t numPoints,
  std::size_t numCells, ScalarKind scalar, std::uint64_t memoryLimit)
{
  ByteReader r(data, size, "displacement section");
  DisplacementSection d;
  d.arrayIndex = static_cast<std::size_t>(r.varint());
  d.reference = decodeArray(data + r.position(), r.remaining(), numPoints, numCells, 1, memoryLimit);
  if (d.reference.association != DataArray::Association::Point || d.reference.components != 3 ||
    d.reference.timeVarying || d.reference.vtkType != (scalar == ScalarKind::Float32 ? 10 : 11))
  {
    throw Error("The displacement section's reference coordinates are damaged: the file is corrupt.");
  }
  return d;
}

} // namespace twc
