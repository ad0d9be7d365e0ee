// SPDX-License-Identifier: BSD-3-Clause
// Lossy fields (format 3.0, twcFieldCoder): every decoded value within its
// bound, for point and cell arrays of 1, 3 and 6 components, float32 and
// float64, one segment and several; constant components and values that are
// not finite come back exactly; integer arrays stay exact; a damaged field is
// refused in words.
#include "twcArrayCoder.h"
#include "twcCodec.h"
#include "twcContainer.h"
#include "twcDecoder.h"
#include "twcFieldCoder.h"
#include "twcFormat.h"
#include "twcMetrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

namespace
{

/// A static grid of nx*ny points in quads, T frames, no arrays yet.
twc::Sequence makeGrid(std::size_t nx, std::size_t ny, std::size_t T)
{
  twc::Sequence s;
  s.kind = twc::DatasetKind::UnstructuredGrid;
  s.numPoints = nx * ny;
  s.numFrames = T;
  s.allocatePoints();
  for (std::size_t t = 0; t < T; ++t)
  {
    s.times.push_back(0.1 * static_cast<double>(t));
    for (std::size_t j = 0; j < ny; ++j)
      for (std::size_t i = 0; i < nx; ++i)
      {
        float* p = &s.points32[(t * s.numPoints + j * nx + i) * 3];
        p[0] = static_cast<float>(i);
        p[1] = static_cast<float>(j);
        p[2] = 0;
      }
  }
  for (std::size_t j = 0; j + 1 < ny; ++j)
    for (std::size_t i = 0; i + 1 < nx; ++i)
    {
      const std::int64_t a = static_cast<std::int64_t>(j * nx + i);
      s.cells.types.push_back(9);
      for (std::int64_t id : { a, a + 1, a + 1 + static_cast<std::int64_t>(nx), a + static_cast<std::int64_t>(nx) })
        s.cells.connectivity.push_back(id);
      s.cells.offsets.push_back(static_cast<std::int64_t>(s.cells.connectivity.size()));
    }
  return s;
}

/// A time-varying array: a travelling wave with some noise, component c
/// scaled by (c + 1) and offset by 100 c; values of `vtkType` (10, 11).
twc::DataArray makeField(const std::string& name, twc::DataArray::Association as, int vtkType,
  int components, std::size_t tuples, std::size_t T, std::size_t nx, unsigned seed)
{
  twc::DataArray a;
  a.name = name;
  a.association = as;
  a.vtkType = vtkType;
  a.components = components;
  a.timeVarying = true;
  a.values.resize(a.frameBytes(tuples) * T);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.02);
  std::size_t i = 0;
  for (std::size_t t = 0; t < T; ++t)
    for (std::size_t v = 0; v < tuples; ++v)
      for (int c = 0; c < components; ++c, ++i)
      {
        const double x = static_cast<double>(v % nx), y = static_cast<double>(v / nx);
        const double value = 100.0 * c +
          (c + 1) * (std::sin(0.3 * x - 0.2 * static_cast<double>(t)) * std::cos(0.25 * y) + noise(rng));
        if (vtkType == 10)
        {
          const float f = static_cast<float>(value);
          std::memcpy(a.values.data() + 4 * i, &f, 4);
        }
        else
          std::memcpy(a.values.data() + 8 * i, &value, 8);
      }
  return a;
}

double valueAt(const twc::DataArray& a, std::size_t i) { return a.realValue(i); }

/// The largest |decoded - original| of each component over the frames.
std::vector<double> maxErrors(const twc::DataArray& original, const twc::DataArray& decoded)
{
  const std::size_t nc = static_cast<std::size_t>(original.components);
  std::vector<double> e(nc, 0.0);
  EXPECT_EQ(original.values.size(), decoded.values.size());
  const std::size_t n = original.values.size() / twc::DataArray::valueSize(original.vtkType);
  for (std::size_t i = 0; i < n && i * twc::DataArray::valueSize(original.vtkType) < decoded.values.size(); ++i)
  {
    const double x = valueAt(original, i), d = valueAt(decoded, i);
    if (!std::isfinite(x))
    {
      // Stored exactly, bit for bit.
      EXPECT_EQ(0, std::memcmp(original.values.data() + i * twc::DataArray::valueSize(original.vtkType),
                     decoded.values.data() + i * twc::DataArray::valueSize(original.vtkType),
                     twc::DataArray::valueSize(original.vtkType)))
        << "value " << i;
      continue;
    }
    e[i % nc] = std::max(e[i % nc], std::fabs(x - d));
  }
  return e;
}

const twc::DataArray& arrayNamed(const twc::Sequence& s, const std::string& name)
{
  for (const twc::DataArray& a : s.arrays)
    if (a.name == name)
      return a;
  throw std::runtime_error("no array " + name);
}

struct Case
{
  int vtkType;
  int components;
  twc::DataArray::Association association;
  std::size_t segmentFrames;
};

class FieldBounds : public ::testing::TestWithParam<Case>
{
};

TEST_P(FieldBounds, EveryValueWithinItsBound)
{
  const Case c = GetParam();
  const std::size_t nx = 24, ny = 16, T = 40;
  twc::Sequence s = makeGrid(nx, ny, T);
  const std::size_t tuples = c.association == twc::DataArray::Association::Point ? s.numPoints : s.cells.numCells();
  s.arrays.push_back(makeField("f", c.association, c.vtkType, c.components, tuples, T,
    c.association == twc::DataArray::Association::Point ? nx : nx - 1, 7));
  for (const twc::FieldBound bound : { twc::FieldBound{ twc::FieldBound::Kind::Absolute, 0.05 },
         twc::FieldBound{ twc::FieldBound::Kind::Relative, 1e-3 } })
  {
    twc::EncoderOptions opt;
    opt.control = twc::RateControl::KGError;
    opt.kgError = 1;
    opt.segmentFrames = c.segmentFrames;
    opt.fieldBounds = { { "f", bound } };
    const twc::EncodeResult r = twc::encode(s, opt);
    ASSERT_EQ(r.arrays.size(), 1u);
    EXPECT_TRUE(r.arrays[0].lossy);
    EXPECT_EQ(r.bytes[8], twc::format::GroupedMajor) << "a lossy field makes a 3.0 file (5.0 with grouped bands)";
    const std::vector<double> bounds = twc::absoluteBounds(s.arrays[0], tuples, bound);
    const twc::DecodeResult d = twc::decode(r.bytes.data(), r.bytes.size());
    const twc::DataArray& out = arrayNamed(d.sequence, "f");
    EXPECT_TRUE(out.coding.lossy);
    const std::vector<double> e = maxErrors(s.arrays[0], out);
    for (int k = 0; k < c.components; ++k)
    {
      EXPECT_LE(e[k], bounds[k]) << bound.describe() << " component " << k;
      // Not far within it either: the bound is what the rate is spent on.
      EXPECT_GT(e[k], 0.5 * bounds[k]) << bound.describe() << " component " << k;
      EXPECT_NEAR(out.coding.maxError[k], e[k], 1e-12 * bounds[k]) << "the reported error is the real one";
      EXPECT_DOUBLE_EQ(out.coding.bound[k], bounds[k]);
    }
    // Far smaller than the array itself.
    EXPECT_LT(r.arrays[0].bytes * 4, s.arrays[0].values.size()) << bound.describe();
    // The same input gives the same bytes.
    EXPECT_EQ(twc::encode(s, opt).bytes, r.bytes);
  }
}

INSTANTIATE_TEST_SUITE_P(Fields, FieldBounds,
  ::testing::Values(Case{ 10, 1, twc::DataArray::Association::Point, 0 },
    Case{ 10, 3, twc::DataArray::Association::Point, 0 },
    Case{ 11, 6, twc::DataArray::Association::Point, 16 },
    Case{ 10, 2, twc::DataArray::Association::Cell, 0 },
    Case{ 11, 1, twc::DataArray::Association::Cell, 16 }),
  [](const ::testing::TestParamInfo<Case>& info) {
    const Case& c = info.param;
    return std::string(c.association == twc::DataArray::Association::Point ? "Point" : "Cell") +
      std::to_string(c.components) + (c.vtkType == 10 ? "Float32" : "Float64") +
      (c.segmentFrames ? "Segments" : "OneSegment");
  });

TEST(Fields, RelativeBoundIsTheComponentRangeTimesE)
{
  twc::Sequence s = makeGrid(8, 8, 10);
  s.arrays.push_back(makeField("v", twc::DataArray::Association::Point, 10, 3, s.numPoints, 10, 8, 3));
  const std::vector<double> b =
    twc::absoluteBounds(s.arrays[0], s.numPoints, twc::FieldBound{ twc::FieldBound::Kind::Relative, 1e-2 });
  for (int c = 0; c < 3; ++c)
  {
    double lo = 1e300, hi = -1e300;
    for (std::size_t i = static_cast<std::size_t>(c); i < s.numPoints * 10 * 3; i += 3)
    {
      lo = std::min(lo, valueAt(s.arrays[0], i));
      hi = std::max(hi, valueAt(s.arrays[0], i));
    }
    EXPECT_DOUBLE_EQ(b[c], 1e-2 * (hi - lo));
  }
}

TEST(Fields, ConstantComponentsAndValuesThatAreNotFiniteComeBackExactly)
{
  const std::size_t nx = 10, T = 12;
  twc::Sequence s = makeGrid(nx, 10, T);
  twc::DataArray a = makeField("g", twc::DataArray::Association::Point, 10, 3, s.numPoints, T, nx, 5);
  const float seven = 7.25f, nan = std::numeric_limits<float>::quiet_NaN(),
              inf = std::numeric_limits<float>::infinity();
  for (std::size_t i = 1; i < a.values.size() / 4; i += 3)
    std::memcpy(a.values.data() + 4 * i, &seven, 4); // component 1 is one number
  std::memcpy(a.values.data() + 4 * 30, &nan, 4);
  std::memcpy(a.values.data() + 4 * 33, &inf, 4);
  s.arrays.push_back(a);
  twc::EncoderOptions opt;
  opt.control = twc::RateControl::KGError;
  opt.fieldBounds = { { "g", twc::FieldBound::parse("rel:1e-3") } };
  const twc::EncodeResult r = twc::encode(s, opt);
  const twc::DecodeResult d = twc::decode(r.bytes.data(), r.bytes.size());
  const twc::DataArray& out = arrayNamed(d.sequence, "g");
  const std::vector<double> e = maxErrors(a, out);
  EXPECT_EQ(e[1], 0.0) << "a constant component is exact";
  EXPECT_EQ(out.coding.bound[1], 0.0);
  const std::vector<double> b = twc::absoluteBounds(a, s.numPoints, opt.fieldBounds[0].second);
  EXPECT_LE(e[0], b[0]);
  EXPECT_LE(e[2], b[2]);
  EXPECT_TRUE(std::isnan(valueAt(out, 30)));
  EXPECT_EQ(valueAt(out, 33), std::numeric_limits<double>::infinity());
}

TEST(Fields, IntegerAndStaticArraysStayExactAndOtherArraysFollowFields)
{
  twc::Sequence s = makeGrid(8, 8, 10);
  twc::DataArray ids;
  ids.name = "ids";
  ids.vtkType = 12; // VTK_ID_TYPE
  ids.timeVarying = true;
  ids.values.resize(8 * s.numPoints * 10);
  for (std::size_t i = 0; i < s.numPoints * 10; ++i)
  {
    const std::int64_t v = static_cast<std::int64_t>(i * 3);
    std::memcpy(ids.values.data() + 8 * i, &v, 8);
  }
  twc::DataArray rest = makeField("rest", twc::DataArray::Association::Point, 10, 1, s.numPoints, 10, 8, 1);
  rest.timeVarying = false;
  rest.values.resize(rest.frameBytes(s.numPoints));
  s.arrays = { ids, rest, makeField("w", twc::DataArray::Association::Point, 10, 1, s.numPoints, 10, 8, 2),
    makeField("gone", twc::DataArray::Association::Point, 10, 1, s.numPoints, 10, 8, 4) };
  twc::EncoderOptions opt;
  opt.control = twc::RateControl::KGError;
  opt.otherFields = twc::FieldBound::parse("abs:0.01");
  opt.fieldBounds = { { "gone", twc::FieldBound::parse("drop") } };
  const twc::EncodeResult r = twc::encode(s, opt);
  EXPECT_FALSE(r.arrays[0].lossy);
  EXPECT_FALSE(r.arrays[1].lossy);
  EXPECT_TRUE(r.arrays[2].lossy);
  EXPECT_TRUE(r.arrays[3].dropped);
  const twc::DecodeResult d = twc::decode(r.bytes.data(), r.bytes.size());
  ASSERT_EQ(d.sequence.arrays.size(), 3u) << "the dropped array is not stored";
  EXPECT_EQ(arrayNamed(d.sequence, "ids").values, ids.values);
  EXPECT_EQ(arrayNamed(d.sequence, "rest").values, rest.values);
  EXPECT_LE(maxErrors(s.arrays[2], arrayNamed(d.sequence, "w"))[0], 0.01);
}

TEST(Fields, WithoutBoundsTheFileIsUnchanged)
{
  // No bound asked: the 1.0 file of before (its bytes do not depend on the
  // field coder at all).
  twc::Sequence s = makeGrid(8, 8, 10);
  s.arrays.push_back(makeField("w", twc::DataArray::Association::Point, 10, 1, s.numPoints, 10, 8, 2));
  twc::EncoderOptions opt;
  opt.control = twc::RateControl::KGError;
  opt.bandCoder = twc::BandCoder::Binary;
  const twc::EncodeResult r = twc::encode(s, opt);
  EXPECT_EQ(r.bytes[8], 1);
  const twc::DecodeResult d = twc::decode(r.bytes.data(), r.bytes.size());
  EXPECT_EQ(d.sequence.arrays[0].values, s.arrays[0].values);
  EXPECT_FALSE(d.sequence.arrays[0].coding.lossy);
}

TEST(Fields, UnknownNamesAndBadBoundsAreRefusedInWords)
{
  twc::Sequence s = makeGrid(8, 8, 10);
  s.arrays.push_back(makeField("w", twc::DataArray::Association::Point, 10, 1, s.numPoints, 10, 8, 2));
  twc::EncoderOptions opt;
  opt.fieldBounds = { { "pressure", twc::FieldBound::parse("rel:1e-3") } };
  try
  {
    twc::encode(s, opt);
    FAIL() << "an unknown array name was accepted";
  }
  catch (const twc::Error& e)
  {
    EXPECT_NE(std::string(e.what()).find("'pressure', which the input does not have (it has 'w')"),
      std::string::npos)
      << e.what();
  }
  for (const char* bad : { "abs:0", "rel:-1", "abs:x", "relative:1", "abs:inf", "" })
    EXPECT_THROW(twc::FieldBound::parse(bad), twc::Error) << bad;
  EXPECT_EQ(twc::FieldBound::parse("rel:1e-3").describe(), "rel:0.001");
}

TEST(Fields, DamagedFieldsAreRefusedNotCrashed)
{
  twc::Sequence s = makeGrid(12, 12, 16);
  s.arrays.push_back(makeField("w", twc::DataArray::Association::Point, 10, 3, s.numPoints, 16, 12, 2));
  twc::EncoderOptions opt;
  opt.control = twc::RateControl::KGError;
  opt.otherFields = twc::FieldBound::parse("rel:1e-3");
  const twc::EncodeResult r = twc::encode(s, opt);
  // Every truncation is refused (the CRCs catch most; this is what a
  // decoder that skipped them would meet, so the field decoder is hit
  // directly as well, below).
  for (std::size_t n = 0; n < r.bytes.size(); n += 97)
    EXPECT_THROW(twc::decode(r.bytes.data(), n), twc::Error) << n;
  // Garbage after a valid field description.
  std::vector<std::uint8_t> field;
  std::vector<double> reached;
  const twc::FieldOrderSet set = twc::makeFieldOrders(s.cells, s.numPoints, false);
  twc::encodeLossyArray(s.arrays[0], s.numPoints, 16, { 0.01, 0.01, 0.01 }, set.pointers(), field, reached);
  const twc::TupleOrders orders = [&](twc::DataArray::Association) { return set.pointers(); };
  const twc::DataArray back = twc::decodeArray(field.data(), field.size(), s.numPoints, s.cells.numCells(), 16, 0, orders);
  EXPECT_LE(maxErrors(s.arrays[0], back)[0], 0.01);
  std::mt19937 rng(1);
  int refused = 0;
  for (int k = 0; k < 300; ++k)
  {
    std::vector<std::uint8_t> bad = field;
    const std::size_t at = 20 + rng() % (bad.size() - 20);
    bad[at] ^= static_cast<std::uint8_t>(1 + rng() % 255);
    const std::size_t cut = k % 3 == 0 ? rng() % bad.size() : bad.size();
    try
    {
      twc::decodeArray(bad.data(), cut, s.numPoints, s.cells.numCells(), 16, 0, orders);
    }
    catch (const twc::Error&)
    {
      ++refused;
    }
  }
  EXPECT_GT(refused, 100); // the others decode to other values: no CRC here
}

} // namespace

namespace
{
/// A grid whose points are X + D(t), with D (float32, "disp") a wave.
twc::Sequence makeDisplaced(std::size_t nx, std::size_t ny, std::size_t T)
{
  twc::Sequence s = makeGrid(nx, ny, T);
  twc::DataArray d = makeField("disp", twc::DataArray::Association::Point, 10, 3, s.numPoints, T, nx, 9);
  for (std::size_t i = 0; i < s.numValues(); ++i)
  {
    float u;
    std::memcpy(&u, d.values.data() + 4 * i, 4);
    u -= 100.0f * static_cast<float>(i % 3); // makeField offsets the components
    std::memcpy(d.values.data() + 4 * i, &u, 4);
    s.points32[i] = s.points32[i] + u;
  }
  s.arrays.push_back(d);
  return s;
}

double maxPointError(const twc::Sequence& a, const twc::Sequence& b)
{
  double e = 0;
  for (std::size_t i = 0; i < a.numValues(); ++i)
    e = std::max(e, std::fabs(double(a.points32[i]) - b.points32[i]));
  return e;
}
} // namespace

TEST(Displacement, PointsAreRebuiltFromTheArrayThatIsTheirMotion)
{
  const twc::Sequence s = makeDisplaced(20, 12, 24);
  twc::EncoderOptions opt;
  opt.control = twc::RateControl::KGError;
  opt.kgError = 0.5;
  // The bands code the reference, the array adds the motion: the target
  // holds for the points, and the file is smaller than with the motion coded
  // twice (as geometry and as the array).
  for (const char* bound : { "lossless", "abs:0.01" })
  {
    twc::EncoderOptions once = opt;
    once.fieldBounds = { { "disp", twc::FieldBound::parse(bound) } };
    twc::EncoderOptions twice = once;
    twice.rebuildFromDisplacement = false;
    const twc::EncodeResult a = twc::encode(s, twice), b = twc::encode(s, once);
    EXPECT_TRUE(a.pointsFrom.empty());
    EXPECT_EQ(b.pointsFrom, "disp") << bound;
    EXPECT_EQ(b.bytes[8], twc::format::GroupedMajor); // DISP: 3.0, with grouped bands 5.0
    EXPECT_LT(b.bytes.size(), a.bytes.size()) << bound;
    const twc::DecodeResult d = twc::decode(b.bytes.data(), b.bytes.size());
    EXPECT_LE(twc::compareSequences(s, d.sequence).kgError, opt.kgError * 1.01) << bound;
    const std::vector<double> e = maxErrors(s.arrays[0], arrayNamed(d.sequence, "disp"));
    EXPECT_LE(e[0], std::string(bound) == "lossless" ? 0.0 : 0.01) << bound;
    EXPECT_EQ(twc::inspect(b.bytes.data(), b.bytes.size()).pointsFrom, "disp");
  }
  // A maximum error holds for the points: the reference takes what the
  // displacement leaves of it.
  {
    twc::EncoderOptions max = opt;
    max.control = twc::RateControl::MaxError;
    max.maxError = 0.02;
    max.fieldBounds = { { "disp", twc::FieldBound::parse("abs:0.01") } };
    const twc::EncodeResult r = twc::encode(s, max);
    EXPECT_EQ(r.pointsFrom, "disp");
    const twc::DecodeResult d = twc::decode(r.bytes.data(), r.bytes.size());
    EXPECT_LE(maxPointError(s, d.sequence), 0.02);
  }
  // A rate target asks for a size: the geometry is coded as always.
  {
    twc::EncoderOptions rate;
    rate.rate = 400;
    EXPECT_TRUE(twc::encode(s, rate).pointsFrom.empty());
  }
  // A displacement too coarse for the geometry's target is not used.
  {
    twc::EncoderOptions strict = opt;
    strict.control = twc::RateControl::MaxError;
    strict.maxError = 0.001;
    strict.fieldBounds = { { "disp", twc::FieldBound::parse("abs:0.05") } };
    const twc::EncodeResult r = twc::encode(s, strict);
    EXPECT_TRUE(r.pointsFrom.empty());
    const twc::DecodeResult d = twc::decode(r.bytes.data(), r.bytes.size());
    EXPECT_LE(maxPointError(s, d.sequence), 0.001);
  }
  // An array that is not the motion (the points moved otherwise) is left alone.
  {
    twc::Sequence other = s;
    other.points32[5] += 0.25f;
    EXPECT_TRUE(twc::encode(other, opt).pointsFrom.empty());
  }
}
