// SPDX-License-Identifier: BSD-3-Clause
#include "twcConnectivityData.h"

#include "twcVTKSequence.h"

#include <vtkHDFReader.h>
#include <vtkNew.h>
#include <vtkPointSet.h>

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <numeric>
#include <sys/stat.h>

namespace twc
{
namespace testing
{

namespace
{

std::vector<std::uint8_t> readFile(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    throw Error("Cannot open " + path + ".");
  }
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::uint32_t le(const std::uint8_t* p, int n)
{
  std::uint32_t v = 0;
  for (int i = 0; i < n; ++i)
  {
    v |= std::uint32_t(p[i]) << (8 * i);
  }
  return v;
}

/// The bytes of member `name` of a zip file, found through the central
/// directory (which always has the sizes), stored or deflated.
std::vector<std::uint8_t> zipMember(const std::vector<std::uint8_t>& zip, const std::string& name, const std::string& path)
{
  const std::size_t n = zip.size();
  std::size_t end = n >= 22 ? n - 22 : 0;
  while (end > 0 && le(&zip[end], 4) != 0x06054b50u)
  {
    --end;
  }
  if (n < 22 || le(&zip[end], 4) != 0x06054b50u)
  {
    throw Error(path + " is not a zip (npz) file.");
  }
  const std::uint32_t entries = le(&zip[end + 10], 2);
  std::size_t at = le(&zip[end + 16], 4);
  for (std::uint32_t e = 0; e < entries && at + 46 <= n; ++e)
  {
    const std::uint32_t method = le(&zip[at + 10], 2);
    const std::uint32_t packed = le(&zip[at + 20], 4), size = le(&zip[at + 24], 4);
    const std::uint32_t nameLength = le(&zip[at + 28], 2), extra = le(&zip[at + 30], 2), comment = le(&zip[at + 32], 2);
    const std::uint32_t local = le(&zip[at + 42], 4);
    const std::string member(reinterpret_cast<const char*>(&zip[at + 46]), nameLength);
    at += 46 + nameLength + extra + comment;
    if (member != name)
    {
      continue;
    }
    const std::size_t data = local + 30 + le(&zip[local + 26], 2) + le(&zip[local + 28], 2);
    if (data + packed > n)
    {
      break;
    }
    std::vector<std::uint8_t> out(size);
    if (method == 0)
    {
      std::memcpy(out.data(), &zip[data], size);
      return out;
    }
    z_stream s{};
    if (method != 8 || inflateInit2(&s, -MAX_WBITS) != Z_OK)
    {
      break;
    }
    s.next_in = const_cast<Bytef*>(&zip[data]);
    s.avail_in = packed;
    s.next_out = out.data();
    s.avail_out = size;
    const int rc = inflate(&s, Z_FINISH);
    inflateEnd(&s);
    if (rc == Z_STREAM_END && s.total_out == size)
    {
      return out;
    }
    break;
  }
  throw Error(path + " has no readable array " + name + ".");
}

} // namespace

NpyArray readNpz(const std::string& path, const std::string& array)
{
  const std::vector<std::uint8_t> npy = zipMember(readFile(path), array + ".npy", path);
  if (npy.size() < 10 || std::memcmp(npy.data(), "\x93NUMPY", 6) != 0)
  {
    throw Error(array + " in " + path + " is not a .npy array.");
  }
  const bool wide = npy[6] >= 2;
  const std::size_t headerLength = wide ? le(&npy[8], 4) : le(&npy[8], 2);
  const std::size_t start = (wide ? 12 : 10) + headerLength;
  const std::string header(reinterpret_cast<const char*>(&npy[wide ? 12 : 10]), headerLength);
  auto field = [&](const std::string& key) {
    const std::size_t k = header.find("'" + key + "'");
    return k == std::string::npos ? std::string() : header.substr(header.find(':', k) + 1);
  };
  const std::string descr = field("descr");
  const bool fortran = field("fortran_order").find("True") < 2;
  NpyArray a;
  const std::string shape = field("shape");
  for (std::size_t i = shape.find('(') + 1; i < shape.size() && shape[i] != ')';)
  {
    if (std::isdigit(static_cast<unsigned char>(shape[i])))
    {
      std::size_t used = 0;
      a.shape.push_back(std::stoull(shape.substr(i), &used));
      i += used;
    }
    else
    {
      ++i;
    }
  }
  const std::size_t count =
    std::accumulate(a.shape.begin(), a.shape.end(), std::size_t(1), std::multiplies<std::size_t>());
  const std::string type = descr.substr(descr.find('\'') + 1, 3);
  const std::size_t width = type == "<i4" || type == "<f4" ? 4 : type == "<i8" || type == "<f8" ? 8 : 0;
  if (width == 0 || start + count * width > npy.size())
  {
    throw Error(array + " in " + path + " has an unsupported type " + type + " or is truncated.");
  }
  const std::uint8_t* p = npy.data() + start;
  for (std::size_t i = 0; i < count; ++i, p += width)
  {
    if (type == "<i4")
    {
      std::int32_t v;
      std::memcpy(&v, p, 4);
      a.ints.push_back(v);
    }
    else if (type == "<i8")
    {
      std::int64_t v;
      std::memcpy(&v, p, 8);
      a.ints.push_back(v);
    }
    else if (type == "<f4")
    {
      float v;
      std::memcpy(&v, p, 4);
      a.reals.push_back(v);
    }
    else
    {
      double v;
      std::memcpy(&v, p, 8);
      a.reals.push_back(v);
    }
  }
  if (fortran)
  {
    // Column-major on file: element i (first index fastest) goes to its
    // row-major place.
    auto reorder = [&](auto& values) {
      if (values.empty())
      {
        return;
      }
      auto copy = values;
      for (std::size_t i = 0; i < count; ++i)
      {
        std::size_t rest = i, target = 0, stride = 1;
        std::vector<std::size_t> index(a.shape.size());
        for (std::size_t d = 0; d < a.shape.size(); ++d)
        {
          index[d] = rest % a.shape[d];
          rest /= a.shape[d];
        }
        for (std::size_t d = a.shape.size(); d-- > 0;)
        {
          target += index[d] * stride;
          stride *= a.shape[d];
        }
        values[target] = copy[i];
      }
    };
    reorder(a.ints);
    reorder(a.reals);
  }
  return a;
}

namespace
{

struct Builder
{
  TestMesh m;
  std::int64_t point(double x, double y, double z)
  {
    m.points.insert(m.points.end(), { x, y, z });
    return static_cast<std::int64_t>(m.numPoints++);
  }
  void cell(std::uint8_t type, std::initializer_list<std::int64_t> ids)
  {
    m.cells.types.push_back(type);
    m.cells.connectivity.insert(m.cells.connectivity.end(), ids);
    m.cells.offsets.push_back(static_cast<std::int64_t>(m.cells.connectivity.size()));
  }
  void triangle(std::int64_t a, std::int64_t b, std::int64_t c) { cell(5, { a, b, c }); }
  /// A quad a b c d as two triangles.
  void split(std::int64_t a, std::int64_t b, std::int64_t c, std::int64_t d)
  {
    triangle(a, b, c);
    triangle(a, c, d);
  }
};

/// The torus grid: point (i, j) of ring i and side j; quads split in two.
void torusInto(Builder& b, int rings, int sides, double cx, std::int64_t base, std::vector<std::int64_t>* skip)
{
  const double pi = std::acos(-1.0);
  for (int i = 0; i < rings; ++i)
  {
    for (int j = 0; j < sides; ++j)
    {
      const double u = 2 * pi * i / rings, v = 2 * pi * j / sides;
      b.point(cx + (2 + std::cos(v)) * std::cos(u), (2 + std::cos(v)) * std::sin(u), std::sin(v));
    }
  }
  auto id = [&](int i, int j) { return base + ((i + rings) % rings) * sides + (j + sides) % sides; };
  for (int i = 0; i < rings; ++i)
  {
    for (int j = 0; j < sides; ++j)
    {
      if (skip && i == 0 && j == 0)
      {
        // Leave this quad out: its boundary a -> b -> c -> d is returned.
        *skip = { id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1) };
        continue;
      }
      b.split(id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
    }
  }
}

std::uint32_t lcg(std::uint32_t& s)
{
  s = s * 1664525u + 1013904223u;
  return s >> 8;
}

} // namespace

TestMesh icosphere(int subdivisions)
{
  const double t = (1 + std::sqrt(5.0)) / 2;
  std::vector<std::array<double, 3>> p = { { -1, t, 0 }, { 1, t, 0 }, { -1, -t, 0 }, { 1, -t, 0 }, { 0, -1, t },
    { 0, 1, t }, { 0, -1, -t }, { 0, 1, -t }, { t, 0, -1 }, { t, 0, 1 }, { -t, 0, -1 }, { -t, 0, 1 } };
  std::vector<std::array<std::int64_t, 3>> f = { { 0, 11, 5 }, { 0, 5, 1 }, { 0, 1, 7 }, { 0, 7, 10 }, { 0, 10, 11 },
    { 1, 5, 9 }, { 5, 11, 4 }, { 11, 10, 2 }, { 10, 7, 6 }, { 7, 1, 8 }, { 3, 9, 4 }, { 3, 4, 2 }, { 3, 2, 6 },
    { 3, 6, 8 }, { 3, 8, 9 }, { 4, 9, 5 }, { 2, 4, 11 }, { 6, 2, 10 }, { 8, 6, 7 }, { 9, 8, 1 } };
  for (int s = 0; s < subdivisions; ++s)
  {
    std::map<std::pair<std::int64_t, std::int64_t>, std::int64_t> middle;
    auto mid = [&](std::int64_t a, std::int64_t b) {
      const auto key = std::minmax(a, b);
      const auto it = middle.find(key);
      if (it != middle.end())
      {
        return it->second;
      }
      std::array<double, 3> m;
      for (int k = 0; k < 3; ++k)
      {
        m[k] = (p[a][k] + p[b][k]) / 2;
      }
      p.push_back(m);
      return middle[key] = static_cast<std::int64_t>(p.size() - 1);
    };
    std::vector<std::array<std::int64_t, 3>> g;
    for (const auto& t3 : f)
    {
      const std::int64_t a = mid(t3[0], t3[1]), b = mid(t3[1], t3[2]), c = mid(t3[2], t3[0]);
      g.push_back({ t3[0], a, c });
      g.push_back({ t3[1], b, a });
      g.push_back({ t3[2], c, b });
      g.push_back({ a, b, c });
    }
    f = std::move(g);
  }
  Builder b;
  b.m.name = "icosphere" + std::to_string(subdivisions);
  for (const auto& q : p)
  {
    const double r = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
    b.point(q[0] / r, q[1] / r, q[2] / r);
  }
  for (const auto& t3 : f)
  {
    b.triangle(t3[0], t3[1], t3[2]);
  }
  return b.m;
}

TestMesh torus(int rings, int sides)
{
  Builder b;
  b.m.name = "torus";
  torusInto(b, rings, sides, 0, 0, nullptr);
  return b.m;
}

TestMesh doubleTorus(int resolution)
{
  // Two tori, each with one quad removed, joined by a tube between the holes.
  Builder b;
  b.m.name = "double-torus";
  std::vector<std::int64_t> h1, h2;
  torusInto(b, resolution, resolution, 0, 0, &h1);
  torusInto(b, resolution, resolution, 7, static_cast<std::int64_t>(b.m.numPoints), &h2);
  // The holes run h[0] -> h[1] -> h[2] -> h[3] on the boundary; the tube
  // quad on boundary edge u_i -> u_i+1 of the first hole is
  // (u_i+1, u_i, a_i, a_i+1) with a_i = h2[-i]: consistent with both tori.
  for (int i = 0; i < 4; ++i)
  {
    const std::int64_t u0 = h1[i], u1 = h1[(i + 1) % 4];
    const std::int64_t a0 = h2[(4 - i) % 4], a1 = h2[(4 - i - 1 + 4) % 4];
    b.split(u1, u0, a0, a1);
  }
  return b.m;
}

TestMesh sheet(int nx, int ny)
{
  Builder b;
  b.m.name = "sheet";
  for (int j = 0; j <= ny; ++j)
  {
    for (int i = 0; i <= nx; ++i)
    {
      b.point(i, j, 0.1 * std::sin(i + j));
    }
  }
  for (int j = 0; j < ny; ++j)
  {
    for (int i = 0; i < nx; ++i)
    {
      const std::int64_t a = j * (nx + 1) + i;
      b.split(a, a + 1, a + nx + 2, a + nx + 1);
    }
  }
  return b.m;
}

TestMesh quadSheet(int nx, int ny, bool mixed)
{
  Builder b;
  b.m.name = mixed ? "quads-and-triangles" : "quads";
  for (int j = 0; j <= ny; ++j)
  {
    for (int i = 0; i <= nx; ++i)
    {
      b.point(i, j, 0.1 * std::cos(i - j));
    }
  }
  for (int j = 0; j < ny; ++j)
  {
    for (int i = 0; i < nx; ++i)
    {
      const std::int64_t a = j * (nx + 1) + i;
      if (mixed && (i + j) % 3 == 0)
      {
        b.split(a, a + 1, a + nx + 2, a + nx + 1);
      }
      else if (mixed && (i + j) % 7 == 1 && i + 1 < nx)
      {
        // A pentagon over this square and half of the next (the next one is
        // then a triangle), so that polygons are covered too.
        b.cell(7, { a, a + 1, a + 2, a + nx + 2, a + nx + 1 });
        b.triangle(a + 2, a + nx + 3, a + nx + 2);
        ++i;
      }
      else
      {
        b.cell(9, { a, a + 1, a + nx + 2, a + nx + 1 });
      }
    }
  }
  return b.m;
}

TestMesh hexGrid(int nx, int ny, int nz)
{
  Builder b;
  b.m.name = "hexahedra";
  auto id = [&](int i, int j, int k) { return static_cast<std::int64_t>((k * (ny + 1) + j) * (nx + 1) + i); };
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i)
        b.point(i, j, k);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        b.cell(12, { id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k), id(i, j, k + 1),
                     id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1) });
  return b.m;
}

TestMesh tetGrid(int nx, int ny, int nz)
{
  TestMesh hex = hexGrid(nx, ny, nz);
  Builder b;
  b.m.name = "tetrahedra";
  b.m.points = hex.points;
  b.m.numPoints = hex.numPoints;
  for (std::size_t c = 0; c < hex.cells.numCells(); ++c)
  {
    const std::int64_t* v = hex.cells.connectivity.data() + hex.cells.offsets[c];
    // The six tetrahedra around the diagonal v0 - v6.
    static const int t[6][4] = { { 0, 1, 2, 6 }, { 0, 2, 3, 6 }, { 0, 3, 7, 6 }, { 0, 7, 4, 6 }, { 0, 4, 5, 6 },
      { 0, 5, 1, 6 } };
    for (const auto& q : t)
    {
      b.cell(10, { v[q[0]], v[q[1]], v[q[2]], v[q[3]] });
    }
  }
  return b.m;
}

TestMesh bowTie()
{
  Builder b;
  b.m.name = "bow-tie";
  b.point(0, 0, 0);
  b.point(1, 1, 0);
  b.point(1, -1, 0);
  b.point(-1, 1, 0);
  b.point(-1, -1, 0);
  b.point(0.5, 2, 0);
  b.point(-0.5, 2, 0);
  b.triangle(0, 2, 1);
  b.triangle(0, 1, 5);
  b.triangle(0, 3, 4);
  b.triangle(0, 6, 3);
  return b.m;
}

TestMesh book()
{
  Builder b;
  b.m.name = "book";
  b.point(0, 0, 0);
  b.point(0, 0, 1);
  b.point(1, 0, 0);
  b.point(-1, 0.2, 0);
  b.point(0, 1, 0);
  b.point(0, -1, 0.5);
  b.triangle(0, 1, 2);
  b.triangle(1, 0, 3);
  b.triangle(0, 1, 4);
  b.triangle(0, 2, 5);
  return b.m;
}

TestMesh mobius(int segments)
{
  Builder b;
  b.m.name = "mobius";
  const double pi = std::acos(-1.0);
  for (int i = 0; i < segments; ++i)
  {
    const double u = 2 * pi * i / segments;
    for (int s = -1; s <= 1; s += 2)
    {
      const double r = 2 + 0.5 * s * std::cos(u / 2);
      b.point(r * std::cos(u), r * std::sin(u), 0.5 * s * std::sin(u / 2));
    }
  }
  for (int i = 0; i < segments; ++i)
  {
    const std::int64_t t0 = 2 * i, b0 = 2 * i + 1;
    // The last segment joins with top and bottom swapped: the half twist.
    const bool last = i + 1 == segments;
    const std::int64_t t1 = last ? 1 : 2 * (i + 1), b1 = last ? 0 : 2 * (i + 1) + 1;
    b.split(t0, b0, b1, t1);
  }
  return b.m;
}

TestMesh withIsolatedPoints(TestMesh m, std::size_t extra)
{
  // Interleave the new points among the old ones: point ids are renumbered so
  // that every (n / extra)-th id is one no cell uses.
  const std::size_t total = m.numPoints + extra;
  std::vector<std::int64_t> newId(m.numPoints);
  std::vector<double> points(3 * total, 0.0);
  std::size_t next = 0;
  for (std::size_t v = 0; v < m.numPoints; ++v)
  {
    if (extra && v % (m.numPoints / extra + 1) == 0 && next - v < extra)
    {
      points[3 * next] = -1.0 - double(next);
      ++next; // an isolated point
    }
    newId[v] = static_cast<std::int64_t>(next);
    std::copy_n(m.points.begin() + 3 * v, 3, points.begin() + 3 * next);
    ++next;
  }
  for (; next < total; ++next)
  {
    points[3 * next] = -1.0 - double(next);
  }
  for (auto& id : m.cells.connectivity)
  {
    id = newId[id];
  }
  m.points = std::move(points);
  m.numPoints = total;
  m.name += "+isolated";
  return m;
}

TestMesh merged(const TestMesh& a, const TestMesh& b)
{
  TestMesh m = a;
  m.name = a.name + "+" + b.name;
  const std::int64_t base = static_cast<std::int64_t>(a.numPoints);
  for (std::size_t c = 0; c < b.cells.numCells(); ++c)
  {
    m.cells.types.push_back(b.cells.types[c]);
    for (std::int64_t i = b.cells.offsets[c]; i < b.cells.offsets[c + 1]; ++i)
    {
      m.cells.connectivity.push_back(b.cells.connectivity[i] + base);
    }
    m.cells.offsets.push_back(static_cast<std::int64_t>(m.cells.connectivity.size()));
  }
  m.numPoints += b.numPoints;
  m.points.insert(m.points.end(), b.points.begin(), b.points.end());
  for (std::size_t i = a.points.size(); i < m.points.size(); i += 3)
  {
    m.points[i] += 10.0; // apart from the first
  }
  return m;
}

TestMesh withFlippedCells(TestMesh m, std::size_t every)
{
  for (std::size_t c = 0; c < m.cells.numCells(); c += every)
  {
    std::reverse(m.cells.connectivity.begin() + m.cells.offsets[c], m.cells.connectivity.begin() + m.cells.offsets[c + 1]);
  }
  m.name += "+flipped";
  return m;
}

TestMesh shuffled(TestMesh m, std::uint32_t seed)
{
  std::uint32_t s = seed;
  std::vector<std::int64_t> relabel(m.numPoints);
  std::iota(relabel.begin(), relabel.end(), std::int64_t(0));
  for (std::size_t i = relabel.size(); i > 1; --i)
  {
    std::swap(relabel[i - 1], relabel[lcg(s) % i]);
  }
  std::vector<std::size_t> order(m.cells.numCells());
  std::iota(order.begin(), order.end(), std::size_t(0));
  for (std::size_t i = order.size(); i > 1; --i)
  {
    std::swap(order[i - 1], order[lcg(s) % i]);
  }
  CellArray c;
  for (std::size_t k : order)
  {
    const std::int64_t* ids = m.cells.connectivity.data() + m.cells.offsets[k];
    const std::size_t n = static_cast<std::size_t>(m.cells.offsets[k + 1] - m.cells.offsets[k]);
    // Rotations keep a polygon what it is; volume cells keep their corners.
    const std::size_t r = m.cells.types[k] == 5 || m.cells.types[k] == 9 || m.cells.types[k] == 7 ? lcg(s) % n : 0;
    c.types.push_back(m.cells.types[k]);
    for (std::size_t i = 0; i < n; ++i)
    {
      c.connectivity.push_back(relabel[ids[(i + r) % n]]);
    }
    c.offsets.push_back(static_cast<std::int64_t>(c.connectivity.size()));
  }
  std::vector<double> points(m.points.size());
  for (std::size_t v = 0; v < m.numPoints; ++v)
  {
    std::copy_n(m.points.begin() + 3 * v, 3, points.begin() + 3 * relabel[v]);
  }
  m.cells = std::move(c);
  m.points = std::move(points);
  m.name += "+shuffled";
  return m;
}

namespace
{

bool exists(const std::string& path)
{
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

TestMesh fromNpz(const std::string& name, const std::string& path, const std::string& cells, std::uint8_t type,
  const std::string& points)
{
  TestMesh m;
  m.name = name;
  const NpyArray c = readNpz(path, cells);
  const NpyArray p = readNpz(path, points);
  const std::size_t k = c.shape.at(1);
  for (std::size_t i = 0; i < c.shape.at(0); ++i)
  {
    m.cells.types.push_back(type);
    m.cells.connectivity.insert(m.cells.connectivity.end(), c.ints.begin() + i * k, c.ints.begin() + (i + 1) * k);
    m.cells.offsets.push_back(static_cast<std::int64_t>(m.cells.connectivity.size()));
  }
  // positions (T, V, 3): the first frame; points (V, 3) as is.
  m.numPoints = p.shape.size() == 3 ? p.shape[1] : p.shape[0];
  m.points.assign(p.reals.begin(), p.reals.begin() + 3 * m.numPoints);
  return m;
}

TestMesh fromSequence(const std::string& name, const Sequence& s)
{
  TestMesh m;
  m.name = name;
  m.cells = s.cells;
  m.numPoints = s.numPoints;
  m.points.resize(3 * s.numPoints);
  for (std::size_t v = 0; v < s.numPoints; ++v)
  {
    for (int c = 0; c < 3; ++c)
    {
      m.points[3 * v + c] = s.coordinate(0, v, c);
    }
  }
  return m;
}

} // namespace

std::vector<TestMesh> sharedMeshes(const std::string& dir)
{
  std::vector<TestMesh> out;
  if (!exists(dir))
  {
    return out;
  }
  const std::pair<const char*, const char*> triangles[] = { { "cow", "cow.npz" }, { "dance", "dance.npz" },
    { "gltf-cesiumman", "cesiumman.npz" }, { "gltf-fox", "fox.npz" }, { "horse-gallop", "horse-gallop.npz" },
    { "vlasic-crane", "crane.npz" }, { "vtk-warping-spheres", "warping_spheres.npz" },
    { "vtk-wavy-series", "wavy.npz" } };
  for (const auto& t : triangles)
  {
    const std::string path = dir + "/" + t.first + "/" + t.second;
    if (exists(path))
    {
      out.push_back(fromNpz(t.first, path, "triangles", 5, "positions"));
    }
  }
  const std::string wavy = dir + "/vtk-wavy-series/wavy.npz";
  if (exists(wavy))
  {
    out.push_back(fromNpz("vtk-wavy-series/quads", wavy, "quads", 9, "positions"));
  }
  // The originals as the codec reads them (twc::readSequence): the blow
  // molding's triangles and quads, the mug's hexahedra.
  const std::string blow = dir + "/vtk-blow-molding/blow.vtk";
  if (exists(blow))
  {
    out.push_back(fromSequence("vtk-blow-molding", readSequence(blow)));
  }
  const std::string mug = dir + "/vtk-mug-exodus/mug.e";
  if (exists(mug))
  {
    out.push_back(fromSequence("vtk-mug-exodus", readSequence(mug)));
  }
  const std::string can = dir + "/vtk-can-single-step/can-vtu.hdf";
  if (exists(can))
  {
    vtkNew<vtkHDFReader> reader;
    reader->SetFileName(can.c_str());
    reader->Update();
    vtkPointSet* grid = vtkPointSet::SafeDownCast(reader->GetOutputDataObject(0));
    if (!grid)
    {
      throw Error("Cannot read " + can + " as an unstructured grid.");
    }
    out.push_back(fromSequence("vtk-can-single-step", fromVTKDatasets({ grid }, { 0.0 })));
  }
  return out;
}

} // namespace testing
} // namespace twc
