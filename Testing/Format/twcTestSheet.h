// SPDX-License-Identifier: BSD-3-Clause
// A small animated mesh with data arrays for the format tests.
#ifndef twcTestSheet_h
#define twcTestSheet_h

#include "twcSequence.h"

#include <array>
#include <cmath>
#include <cstdint>

namespace twc
{
namespace test
{

/// A deforming sheet of nx*ny points in triangles, T frames, with a static
/// and a time-varying point array.
inline twc::Sequence makeSheet(std::size_t nx, std::size_t ny, std::size_t T)
{
  twc::Sequence s;
  s.numPoints = nx * ny;
  s.numFrames = T;
  s.allocatePoints();
  for (std::size_t t = 0; t < T; ++t)
  {
    s.times.push_back(0.25 * t);
    for (std::size_t j = 0; j < ny; ++j)
      for (std::size_t i = 0; i < nx; ++i)
      {
        const double x = double(i) / nx, y = double(j) / ny, ph = 0.11 * t;
        const double p[3] = { x + 0.05 * std::sin(3 * y + ph), y,
          0.2 * std::sin(6 * x + ph) * std::cos(4 * y - 0.5 * ph) };
        for (int c = 0; c < 3; ++c)
          s.points32[(t * s.numPoints + j * nx + i) * 3 + c] = static_cast<float>(p[c]);
      }
  }
  for (std::size_t j = 0; j + 1 < ny; ++j)
    for (std::size_t i = 0; i + 1 < nx; ++i)
    {
      const std::int64_t a = j * nx + i, b = a + 1, c = a + nx, d = c + 1;
      for (const auto& tri : { std::array<std::int64_t, 3>{ a, b, d }, std::array<std::int64_t, 3>{ a, d, c } })
      {
        s.cells.types.push_back(5);
        s.cells.connectivity.insert(s.cells.connectivity.end(), tri.begin(), tri.end());
        s.cells.offsets.push_back(static_cast<std::int64_t>(s.cells.connectivity.size()));
      }
    }
  twc::DataArray id;
  id.name = "id";
  id.vtkType = 6; // VTK_INT
  for (std::size_t v = 0; v < s.numPoints; ++v)
  {
    const std::int32_t x = static_cast<std::int32_t>(v * 7);
    const auto* b = reinterpret_cast<const std::uint8_t*>(&x);
    id.values.insert(id.values.end(), b, b + 4);
  }
  s.arrays.push_back(id);
  twc::DataArray heat;
  heat.name = "heat";
  heat.timeVarying = true;
  for (std::size_t t = 0; t < T; ++t)
    for (std::size_t v = 0; v < s.numPoints; ++v)
    {
      const float x = static_cast<float>(std::sin(0.01 * v + 0.2 * t));
      const auto* b = reinterpret_cast<const std::uint8_t*>(&x);
      heat.values.insert(heat.values.end(), b, b + 4);
    }
  s.arrays.push_back(heat);
  return s;
}

} // namespace test
} // namespace twc

#endif
