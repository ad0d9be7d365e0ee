// SPDX-License-Identifier: BSD-3-Clause
// The description of a time-varying point set with fixed connectivity: what the
// codec compresses. Kept apart from the codec settings (twcEncoderOptions.h),
// as zfp keeps zfp_field apart from zfp_stream.
#ifndef twcSequence_h
#define twcSequence_h

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace twc
{

/// Every error the codec reports: a sentence a user can act on.
class Error : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

/// A number as a person writes it in a message (4, 0.25, 1.5e-06).
std::string formatNumber(double value);
/// The shortest text that reads back as exactly `value` (times written to a
/// file must survive the round trip bit for bit).
std::string formatExactly(double value);

/// The VTK dataset type the sequence came from and is returned as.
enum class DatasetKind : std::uint8_t
{
  PolyData = 0,
  UnstructuredGrid = 1,
};

/// The precision of the point coordinates; the codec computes in the same one.
enum class ScalarKind : std::uint8_t
{
  Float32 = 0,
  Float64 = 1,
};

/// Cells as VTK stores them: one VTK cell type per cell, offsets (size
/// numCells+1, offsets[0] == 0) into a flat array of point ids.
struct CellArray
{
  std::vector<std::uint8_t> types;
  std::vector<std::int64_t> offsets{ 0 };
  std::vector<std::int64_t> connectivity;

  std::size_t numCells() const { return types.size(); }
  bool operator==(const CellArray& o) const
  {
    return types == o.types && offsets == o.offsets && connectivity == o.connectivity;
  }
  /// Throws twc::Error unless offsets and ids are consistent with numPoints.
  void validate(std::size_t numPoints) const;
};

/// A point or cell data array carried along with the sequence: the codec
/// stores its values exactly unless a bound is asked for (twcFieldCoder.h). Values are raw machine values of one
/// VTK data type (VTK_FLOAT, VTK_INT, ...), tuple by tuple; a time-varying
/// array holds one such block per frame, frames in order.
struct DataArray
{
  enum class Association : std::uint8_t
  {
    Point = 0,
    Cell = 1,
  };
  std::string name;
  Association association = Association::Point;
  int vtkType = 10; ///< the VTK type id (10: VTK_FLOAT)
  int components = 1;
  bool timeVarying = false;
  std::vector<std::uint8_t> values;
  /// How a .twc file holds the array (set when one is read): exactly, or
  /// lossily within `bound` per component, the encoder having measured
  /// `maxError` on the decoded values; `bytes` it takes in the file.
  struct Coding
  {
    bool lossy = false;
    std::vector<double> bound, maxError;
    std::uint64_t bytes = 0;
  };
  Coding coding;

  /// Bytes of one value of `vtkType`, 0 for a type the codec does not carry.
  static std::size_t valueSize(int vtkType);
  /// Value i (frames, tuples and components flattened) of a float32 or
  /// float64 array (vtkType 10 or 11), as a double.
  double realValue(std::size_t i) const
  {
    if (vtkType == 10)
    {
      float f;
      std::memcpy(&f, values.data() + 4 * i, 4);
      return f;
    }
    double d;
    std::memcpy(&d, values.data() + 8 * i, 8);
    return d;
  }
  /// The array's name, association, type, components and whether it varies,
  /// without its values (nor how a file holds it).
  DataArray described() const
  {
    DataArray d;
    d.name = name;
    d.association = association;
    d.vtkType = vtkType;
    d.components = components;
    d.timeVarying = timeVarying;
    return d;
  }
  /// Bytes of one frame's block for `tuples` tuples.
  std::size_t frameBytes(std::size_t tuples) const
  {
    return tuples * static_cast<std::size_t>(components) * valueSize(vtkType);
  }
};

/// One leaf of a composite dataset (a multiblock or partitioned collection:
/// Exodus element blocks, glTF meshes, Group Datasets) within a Sequence that
/// holds every leaf's points and cells concatenated in hierarchy order (each
/// leaf keeps its own points, even where leaves share nodes). A Sequence
/// without blocks is one plain dataset.
struct Block
{
  /// Piece value of a leaf that is a dataset of its own (not a partition).
  static constexpr std::uint32_t NoPiece = 0xFFFFFFFFu;
  /// The names from the root's child down to the leaf's own (empty where a
  /// level has no name); for a partition of a partitioned dataset the last
  /// name is that of the partitioned dataset, and `piece` its index there.
  std::vector<std::string> path;
  std::uint32_t piece = NoPiece;
  std::uint32_t flatIndex = 0; ///< VTK's composite flat index of the leaf in the input
  DatasetKind kind = DatasetKind::UnstructuredGrid;
  std::size_t firstPoint = 0, numPoints = 0; ///< its points within the Sequence's
  std::size_t firstCell = 0, numCells = 0;   ///< its cells within the Sequence's
  /// The arrays the leaf has (matched by name and association with the
  /// Sequence's arrays; the others are zeros over its points or cells, to be
  /// dropped again when the leaf is rebuilt), and which of them VTK designates
  /// as its global ids.
  struct Array
  {
    std::string name;
    std::uint8_t association = 0; ///< DataArray::Association
    bool globalIds = false;
    bool operator==(const Array& o) const
    {
      return name == o.name && association == o.association && globalIds == o.globalIds;
    }
  };
  std::vector<Array> arrays;

  bool operator==(const Block& o) const
  {
    return path == o.path && piece == o.piece && flatIndex == o.flatIndex && kind == o.kind &&
      firstPoint == o.firstPoint && numPoints == o.numPoints && firstCell == o.firstCell &&
      numCells == o.numCells && arrays == o.arrays;
  }
  /// The path as a person reads it ("Element Blocks/block_1", "[3]" for a partition).
  std::string label() const;
};

/// Throws twc::Error unless the blocks' points and cells follow each other
/// from 0 and cover exactly `numPoints` and `numCells`, and every cell of a
/// block uses only the block's points.
void validateBlocks(const std::vector<Block>& blocks, std::size_t numPoints, const CellArray& cells);

/// Which data arrays travel with the geometry (`twc encode --arrays`, the
/// writer's Data Arrays property).
enum class ArraySelection
{
  None = 0,   ///< none
  Static = 1, ///< those that do not change over time
  All = 2,    ///< every one
};

/// T frames of V points in 3D sharing one set of cells. Coordinates are stored
/// frame-major with xyz interleaved (as vtkPoints does), so that one frame is
/// a contiguous run of 3V values: the lifting steps are axpys over frames.
/// Exactly one of points32 / points64 holds data, as `scalar` says.
struct Sequence
{
  DatasetKind kind = DatasetKind::PolyData;
  ScalarKind scalar = ScalarKind::Float32;
  std::size_t numPoints = 0;
  std::size_t numFrames = 0;
  std::vector<double> times; ///< one per frame, increasing
  std::vector<float> points32;
  std::vector<double> points64;
  CellArray cells;
  std::vector<DataArray> arrays; ///< point and cell data, kept exactly
  /// The leaves of a composite input, in order (empty: one plain dataset).
  std::vector<Block> blocks;

  std::size_t valuesPerFrame() const { return 3 * numPoints; }
  std::size_t numValues() const { return 3 * numPoints * numFrames; }

  /// Drops the data arrays `which` does not select.
  void keepArrays(ArraySelection which);
  /// Allocates the coordinate storage of the current scalar kind (zeros).
  void allocatePoints();
  /// Coordinate (frame t, point v, axis c) as double, whatever the storage.
  double coordinate(std::size_t t, std::size_t v, int c) const
  {
    const std::size_t i = (t * numPoints + v) * 3 + c;
    return scalar == ScalarKind::Float32 ? points32[i] : points64[i];
  }
  /// Throws twc::Error with a sentence if the sequence cannot be coded:
  /// sizes that disagree, NaN or infinite coordinates, times that do not
  /// increase, data arrays of the wrong size or of a type not carried.
  void validate() const;
};

/// The points of one block of `seq` as a sequence of their own (its times,
/// no cells or arrays): what compareSequences needs for a block's errors.
Sequence blockPoints(const Sequence& seq, const Block& block);

/// The coordinate vector of type Real (float: points32, double: points64).
template <class Real>
std::vector<Real>& pointsOf(Sequence& s)
{
  if constexpr (std::is_same<Real, float>::value)
    return s.points32;
  else
    return s.points64;
}
template <class Real>
const std::vector<Real>& pointsOf(const Sequence& s)
{
  if constexpr (std::is_same<Real, float>::value)
    return s.points32;
  else
    return s.points64;
}

/// Calls f(points) with the typed coordinate vector (float or double).
template <class F>
decltype(auto) visitPoints(Sequence& s, F&& f)
{
  return s.scalar == ScalarKind::Float32 ? f(s.points32) : f(s.points64);
}
template <class F>
decltype(auto) visitPoints(const Sequence& s, F&& f)
{
  return s.scalar == ScalarKind::Float32 ? f(s.points32) : f(s.points64);
}

} // namespace twc

#endif
