// SPDX-License-Identifier: BSD-3-Clause
// Unit tests of twc::Sequence / twc::CellArray validation and storage helpers.
#include "twcSequence.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace
{

using twc::Sequence;

/// 4 points, 3 frames, two triangles; float32 or float64 storage.
Sequence valid(twc::ScalarKind kind = twc::ScalarKind::Float32)
{
  Sequence s;
  s.scalar = kind;
  s.numPoints = 4;
  s.numFrames = 3;
  s.times = { 0.0, 0.1, 0.25 };
  s.allocatePoints();
  twc::visitPoints(s, [](auto& p) {
    for (std::size_t i = 0; i < p.size(); ++i)
    {
      p[i] = static_cast<typename std::decay_t<decltype(p)>::value_type>(0.5 * i);
    }
  });
  s.cells.types = { 5, 5 }; // VTK_TRIANGLE
  s.cells.offsets = { 0, 3, 6 };
  s.cells.connectivity = { 0, 1, 2, 2, 1, 3 };
  return s;
}

/// The message of the twc::Error that validate() throws ("" if none).
std::string validationError(const Sequence& s)
{
  try
  {
    s.validate();
  }
  catch (const twc::Error& e)
  {
    return e.what();
  }
  return "";
}

bool contains(const std::string& text, const std::string& part)
{
  return text.find(part) != std::string::npos;
}

TEST(Sequence, ValidSequencePasses)
{
  EXPECT_NO_THROW(valid(twc::ScalarKind::Float32).validate());
  EXPECT_NO_THROW(valid(twc::ScalarKind::Float64).validate());
  Sequence one = valid();
  one.numFrames = 1;
  one.times = { 5.0 };
  one.allocatePoints();
  EXPECT_NO_THROW(one.validate());
}

TEST(Sequence, StorageHelpers)
{
  Sequence s = valid(twc::ScalarKind::Float64);
  EXPECT_EQ(s.valuesPerFrame(), 12u);
  EXPECT_EQ(s.numValues(), 36u);
  EXPECT_EQ(s.points64.size(), 36u);
  EXPECT_TRUE(s.points32.empty());
  // coordinate(t, v, c) reads frame-major, xyz interleaved.
  EXPECT_EQ(s.coordinate(2, 1, 2), 0.5 * ((2 * 4 + 1) * 3 + 2));
  // allocatePoints switches storage with the scalar kind and zeroes it.
  s.scalar = twc::ScalarKind::Float32;
  s.allocatePoints();
  EXPECT_TRUE(s.points64.empty());
  ASSERT_EQ(s.points32.size(), 36u);
  EXPECT_EQ(s.coordinate(2, 3, 1), 0.0);
}

TEST(Sequence, RejectsNaNAndInfinityNamingPointAndTimeStep)
{
  for (auto kind : { twc::ScalarKind::Float32, twc::ScalarKind::Float64 })
  {
    for (double bad : { std::numeric_limits<double>::quiet_NaN(),
           std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity() })
    {
      Sequence s = valid(kind);
      // Point 3 of time step 2, y coordinate.
      const std::size_t i = (2 * 4 + 3) * 3 + 1;
      if (kind == twc::ScalarKind::Float32)
      {
        s.points32[i] = static_cast<float>(bad);
      }
      else
      {
        s.points64[i] = bad;
      }
      const std::string msg = validationError(s);
      EXPECT_TRUE(contains(msg, "Point 3 ")) << msg;
      EXPECT_TRUE(contains(msg, "time step 2 ")) << msg;
      EXPECT_TRUE(contains(msg, "finite")) << msg;
    }
  }
  // Another place: point 0 of time step 1, z.
  Sequence s = valid();
  s.points32[(1 * 4 + 0) * 3 + 2] = std::numeric_limits<float>::quiet_NaN();
  const std::string msg = validationError(s);
  EXPECT_TRUE(contains(msg, "Point 0 ")) << msg;
  EXPECT_TRUE(contains(msg, "time step 1 ")) << msg;
}

TEST(Sequence, RejectsTimesThatDoNotIncrease)
{
  {
    Sequence s = valid();
    s.times = { 0.0, 0.1, 0.1 }; // repeated
    const std::string msg = validationError(s);
    EXPECT_TRUE(contains(msg, "increase")) << msg;
    EXPECT_TRUE(contains(msg, "step 2")) << msg;
  }
  {
    Sequence s = valid();
    s.times = { 0.0, -1.0, 3.0 }; // decreasing
    const std::string msg = validationError(s);
    EXPECT_TRUE(contains(msg, "step 1")) << msg;
  }
  {
    Sequence s = valid();
    s.times = { 0.0, std::numeric_limits<double>::quiet_NaN(), 3.0 };
    EXPECT_THROW(s.validate(), twc::Error);
  }
  {
    Sequence s = valid();
    s.times = { 0.0, 1.0 }; // one missing
    const std::string msg = validationError(s);
    EXPECT_TRUE(contains(msg, "3 frames but 2 time values")) << msg;
  }
}

TEST(Sequence, RejectsEmptySequences)
{
  {
    Sequence s = valid();
    s.numFrames = 0;
    s.times.clear();
    s.allocatePoints();
    const std::string msg = validationError(s);
    EXPECT_TRUE(contains(msg, "no time steps")) << msg;
  }
  {
    Sequence s = valid();
    s.numPoints = 0;
    s.allocatePoints();
    s.cells = twc::CellArray();
    const std::string msg = validationError(s);
    EXPECT_TRUE(contains(msg, "no points")) << msg;
  }
  EXPECT_THROW(Sequence().validate(), twc::Error);
}

TEST(Sequence, RejectsWrongCoordinateCount)
{
  Sequence s = valid();
  s.points32.pop_back();
  const std::string msg = validationError(s);
  EXPECT_TRUE(contains(msg, "36")) << msg;
  EXPECT_TRUE(contains(msg, "35")) << msg;
  // Data in the other storage does not count.
  Sequence t = valid(twc::ScalarKind::Float32);
  t.points64.assign(36, 0.0);
  t.points32.clear();
  EXPECT_THROW(t.validate(), twc::Error);
}

TEST(Sequence, RejectsOutOfRangeCellIds)
{
  {
    Sequence s = valid();
    s.cells.connectivity[4] = 4; // == numPoints
    const std::string msg = validationError(s);
    EXPECT_TRUE(contains(msg, "point 4")) << msg;
    EXPECT_TRUE(contains(msg, "4 points")) << msg;
  }
  {
    Sequence s = valid();
    s.cells.connectivity[0] = -1;
    EXPECT_THROW(s.validate(), twc::Error);
  }
  {
    Sequence s = valid();
    s.cells.connectivity[5] = 3; // the largest valid id
    EXPECT_NO_THROW(s.validate());
  }
}

TEST(CellArray, RejectsInconsistentOffsets)
{
  twc::CellArray c;
  c.types = { 5, 5 };
  c.offsets = { 0, 3, 6 };
  c.connectivity = { 0, 1, 2, 2, 1, 3 };
  EXPECT_NO_THROW(c.validate(4));
  EXPECT_THROW(c.validate(3), twc::Error); // id 3 out of range
  {
    twc::CellArray d = c;
    d.offsets = { 0, 3 }; // one cell too few
    EXPECT_THROW(d.validate(4), twc::Error);
  }
  {
    twc::CellArray d = c;
    d.offsets = { 1, 3, 6 }; // does not start at 0
    EXPECT_THROW(d.validate(4), twc::Error);
  }
  {
    twc::CellArray d = c;
    d.offsets = { 0, 4, 3 }; // cell 1 has -1 points
    d.connectivity = { 0, 1, 2 };
    EXPECT_THROW(d.validate(4), twc::Error);
  }
  {
    twc::CellArray d = c;
    d.connectivity.push_back(0); // more ids than the offsets say
    EXPECT_THROW(d.validate(4), twc::Error);
  }
  {
    twc::CellArray empty; // no cells (a point cloud) is fine
    EXPECT_NO_THROW(empty.validate(10));
  }
  EXPECT_TRUE(c == c);
  twc::CellArray e = c;
  e.types[1] = 9;
  EXPECT_FALSE(c == e);
}

} // namespace
