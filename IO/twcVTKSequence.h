// SPDX-License-Identifier: BSD-3-Clause
// The VTK side of twc::Sequence: reading the temporal datasets users have
// (PVD, .series, numbered files, Exodus II) into a Sequence, and turning a
// Sequence back into VTK datasets or a PVD collection. The codec itself stays
// VTK-free; this is the only place that knows both.
#ifndef twcVTKSequence_h
#define twcVTKSequence_h

#include "twcSequence.h"

#include <vtkSmartPointer.h>

#include <memory>
#include <string>
#include <vector>

class vtkDataObject;
class vtkPointSet;

namespace twc
{

/// Reads a temporal dataset and returns it as a Sequence (not validated: call
/// Sequence::validate() before coding). `input` is one of:
/// - a ParaView collection `.pvd` (times from its `timestep` attributes);
/// - a ParaView file series `NAME.EXT.series` (JSON, times from the file);
/// - a glob pattern with `*` or `?` of .vtu/.vtp/.vtk/.obj/.ply files, sorted in
///   natural order (frame2 before frame10), time = index;
/// - an Exodus II file (any name, e.g. blow.e-s.001): every element block in one
///   unstructured grid numbered like the file's nodes, times from the file,
///   points = coordinates plus the displacement field when there is one, in
///   float when the file's times, coordinates and displacements all are floats
///   (vtkExodusIIReader does not tell the precision the file stores);
/// - a single .vtu/.vtp/.vts/.vtk/.obj/.ply file: a one-frame sequence.
/// Several pieces or blocks in one step are appended (points are not merged, so
/// the point numbering stays that of the pieces). OBJ files are read for their
/// geometry only ("v", "f", "l", "p"), keeping the file's vertex numbering
/// whatever their texture coordinates and normals (vtkOBJReader would split
/// every face corner into its own point as soon as those are indexed apart).
/// Coordinates keep their precision: float gives ScalarKind::Float32, double
/// (or integers) Float64; a series mixing both is read as Float64. Polydata gives
/// DatasetKind::PolyData, any other point set UnstructuredGrid.
/// Throws twc::Error with a sentence on: a missing or unreadable file, a dataset
/// without points or that is not a point set (image data...), points or cells
/// that change between steps (naming the step), polyhedral cells.
Sequence readSequence(const std::string& input);

/// One VTK dataset per frame: vtkPolyData for DatasetKind::PolyData (cells
/// split back into verts, lines, polys and strips, which is how vtkPolyData
/// numbers them, so the cell order must already be that), vtkUnstructuredGrid
/// otherwise. All frames share the same cell objects: the memory is paid once
/// and consumers can see the connectivity is unchanged. Points are a
/// vtkFloatArray or vtkDoubleArray as `seq.scalar` says.
/// Throws twc::Error on sizes that disagree, point ids out of range, cell types
/// VTK does not know or the dataset kind cannot hold, and polyhedral cells.
std::vector<vtkSmartPointer<vtkPointSet>> toVTKDatasets(const Sequence& seq);

/// The inverse, for frames already in memory: frame k at times[k]. Every frame
/// must have the points and cells of frame 0; throws twc::Error naming the first
/// frame that does not, or for the cases readSequence rejects.
Sequence fromVTKDatasets(const std::vector<vtkPointSet*>& frames, const std::vector<double>& times);

// --- Composite datasets (implemented in twcVTKComposite.cxx) ---------------------

/// Any dataset TWC takes as one point set: a vtkPointSet as it is (`blocks`
/// left empty); a composite dataset (vtkMultiBlockDataSet,
/// vtkPartitionedDataSetCollection, vtkPartitionedDataSet, vtkMultiPieceDataSet:
/// Exodus and IOSS element blocks and sets, glTF scenes, Group Datasets) as its
/// leaves' points and cells concatenated in VTK's traversal order (each leaf
/// keeps its own points, even where leaves share nodes), polydata if every
/// leaf is and the cells keep polydata's order (verts, lines, polys, strips),
/// else an unstructured grid; points in double if any leaf's are not float.
/// Point and cell arrays are matched across the leaves by name and
/// association (type and components must then agree), filled with zeros in
/// the leaves that lack them; the global ids VTK designates stay designated.
/// Field data: the root's, then what the leaves add. `blocks` gets one entry
/// per leaf (path, flat index, kind, point and cell ranges, arrays it has).
/// Throws twc::Error with a sentence naming `where` for any other data (image
/// data, tables...), a leaf that is not a point set, or arrays that disagree.
vtkSmartPointer<vtkPointSet> flattenDataObject(
  vtkDataObject* data, std::vector<Block>& blocks, const std::string& where);

/// The inverse of flattenDataObject for frames of the same blocks: each
/// leaf's points, cells (made once for all the frames that share the joined
/// cells, and then shared too) and arrays, the zeros that stood in for an
/// array a leaf lacks dropped; arrays no block lists (a filter's results)
/// go to every leaf.
class BlockSplitter
{
public:
  explicit BlockSplitter(std::vector<Block> blocks);
  ~BlockSplitter();
  const std::vector<Block>& blocks() const;
  std::vector<vtkSmartPointer<vtkPointSet>> split(vtkPointSet* flat);

private:
  struct Internal;
  std::unique_ptr<Internal> I;
};

/// The leaves (one per block) as a composite dataset: into a copy of
/// `structure`'s tree (the input they were flattened from, so that a filter's
/// output has its input's type, names and hierarchy), or without one into a
/// new vtkMultiBlockDataSet built from the blocks' paths (a partition comes
/// back as a piece of a vtkMultiPieceDataSet of its partitioned dataset's name).
vtkSmartPointer<vtkDataObject> assembleBlocks(const std::vector<vtkSmartPointer<vtkPointSet>>& leaves,
  const std::vector<Block>& blocks, vtkDataObject* structure = nullptr);

/// fromVTKDatasets for frames of any kind flattenDataObject takes; the
/// sequence gets the block table (every frame must have frame 0's blocks).
Sequence fromVTKDataObjects(const std::vector<vtkDataObject*>& frames, const std::vector<double>& times);

/// toVTKDatasets, then, when the sequence has blocks, each frame as a
/// vtkMultiBlockDataSet of them (assembleBlocks), cells shared across frames.
std::vector<vtkSmartPointer<vtkDataObject>> toVTKDataObjects(const Sequence& seq);

/// Writes `seq` as a PVD collection: `path` (e.g. out/x.pvd) and one .vtp
/// (PolyData) or .vtu file per frame in a folder named after the stem next to
/// it (out/x/x_000000.vtp ...), raw binary appended, times written so that
/// they read back exactly. Each file is written under a temporary name and
/// renamed into place, so a failed run never leaves a truncated file behind
/// under the final name. Throws twc::Error if a file cannot be written.
void writePVD(const Sequence& seq, const std::string& path);

/// readSequence a few frames at a time, for inputs longer than memory: a
/// .pvd, a .series or a file pattern is read step by step (one file each);
/// the other forms (Exodus, single files) are read whole and served in parts.
/// Every part is checked to have the points and cells of the first.
class FrameReader
{
public:
  explicit FrameReader(const std::string& input);
  ~FrameReader();
  std::size_t numFrames() const;
  const std::vector<double>& times() const;
  /// False where the input was read whole.
  bool streamed() const;
  /// Steps [first, first + count), every data array with its values for each
  /// of them (timeVarying set): whether one changes is for the caller to see.
  Sequence read(std::size_t first, std::size_t count);

private:
  struct Internal;
  std::unique_ptr<Internal> I;
};

/// writePVD a run of frames at a time (a decoder's segments): frames are
/// numbered in the order they are added; nothing replaces an earlier
/// collection at `path` until commit().
class PVDWriter
{
public:
  explicit PVDWriter(const std::string& path);
  ~PVDWriter();
  void add(const Sequence& frames);
  /// The same frames of several pieces: one dataset per piece and step,
  /// listed with its `part` (ParaView reads them as one partitioned dataset).
  void add(const std::vector<Sequence>& pieces);
  void commit();

private:
  struct Internal;
  std::unique_ptr<Internal> I;
};

/// Where vtkPolyData keeps a cell type: 0 verts, 1 lines, 2 polys, 3 strips
/// (the order in which it numbers its cells), -1 for a type it cannot hold.
int polyDataBucket(int type);

} // namespace twc

#endif
