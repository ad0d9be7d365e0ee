// SPDX-License-Identifier: BSD-3-Clause
#include "twcVTKPartition.h"

#include "twcVTKErrorCapture.h"

#include <vtkAOSDataArrayTemplate.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkCellTypes.h>
#include <vtkIdTypeArray.h>
#include <vtkNew.h>
#include <vtkPartitionedDataSet.h>
#include <vtkPoints.h>
#include <vtkRedistributeDataSetFilter.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>

#include <algorithm>
#include <cstring>
#include <exception>
#include <numeric>
#include <string>
#include <type_traits>

namespace twc
{

namespace
{
/// The cell array that survives the filter's reshuffling and says where
/// each output cell came from (its own vtkOriginalCellIds is an
/// implementation detail of the extraction it happens to use).
const char* const CellIdName = "twcCellId";

/// Frame 0 as an unstructured grid carrying each cell's index in `seq`.
vtkSmartPointer<vtkUnstructuredGrid> frameZero(const Sequence& seq)
{
  const CellArray& cells = seq.cells;
  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();

  vtkNew<vtkPoints> points;
  visitPoints(seq, [&](const auto& values) {
    using Real = typename std::decay_t<decltype(values)>::value_type;
    vtkNew<vtkAOSDataArrayTemplate<Real>> array;
    array->SetNumberOfComponents(3);
    array->SetNumberOfTuples(static_cast<vtkIdType>(seq.numPoints));
    std::copy(values.begin(), values.begin() + seq.valuesPerFrame(), array->GetPointer(0));
    points->SetData(array);
  });
  grid->SetPoints(points);

  vtkNew<vtkUnsignedCharArray> types;
  types->SetNumberOfValues(static_cast<vtkIdType>(cells.numCells()));
  std::copy(cells.types.begin(), cells.types.end(), types->GetPointer(0));
  vtkNew<vtkIdTypeArray> offsets, connectivity;
  offsets->SetNumberOfValues(static_cast<vtkIdType>(cells.offsets.size()));
  std::copy(cells.offsets.begin(), cells.offsets.end(), offsets->GetPointer(0));
  connectivity->SetNumberOfValues(static_cast<vtkIdType>(cells.connectivity.size()));
  std::copy(cells.connectivity.begin(), cells.connectivity.end(), connectivity->GetPointer(0));
  vtkNew<vtkCellArray> cellArray;
  cellArray->SetData(offsets, connectivity);
  grid->SetCells(types, cellArray);

  vtkNew<vtkIdTypeArray> ids;
  ids->SetName(CellIdName);
  ids->SetNumberOfValues(static_cast<vtkIdType>(cells.numCells()));
  std::iota(ids->GetPointer(0), ids->GetPointer(0) + cells.numCells(), vtkIdType(0));
  grid->GetCellData()->AddArray(ids);
  return grid;
}
} // namespace

std::vector<std::uint32_t> partitionCells(const Sequence& seq, std::size_t pieces)
{
  const std::size_t numCells = seq.cells.numCells();
  const std::string asked = std::to_string(pieces) + " pieces";
  if (pieces == 0)
  {
    throw Error("Cannot split a dataset into 0 pieces: ask for 1 or more.");
  }
  if (seq.numFrames == 0)
  {
    throw Error("The sequence has no frames, so there is no geometry to split into pieces.");
  }
  if (pieces > numCells)
  {
    throw Error("Cannot split " + std::to_string(numCells) + " cells into " + asked +
      ": every piece needs at least one cell.");
  }
  if (pieces == 1)
  {
    return std::vector<std::uint32_t>(numCells, 0);
  }
  // The filter takes the number as an int; 2^30 leaves are more than any
  // mesh this codec holds needs.
  if (pieces > (std::size_t(1) << 27))
  {
    throw Error("Cannot split a dataset into " + asked + ": at most 2^27 pieces.");
  }
  if ((pieces & (pieces - 1)) != 0)
  {
    // VTK 9.2's kd-tree splits into a power of two only. Any other number:
    // eight times as many leaves as pieces (a power of two), grouped in the
    // tree's order (neighbouring leaves are neighbours in space) into runs
    // of about equal cell counts, so that the largest piece is at most about
    // 1/8 of a piece above the mean.
    std::size_t leaves = 1;
    while (leaves < 8 * pieces && 2 * leaves <= numCells)
      leaves *= 2;
    if (leaves < pieces)
    {
      throw Error("Cannot split " + std::to_string(numCells) + " cells into " + asked +
        ": too few cells for a number of pieces that is not a power of two.");
    }
    // Fewer leaves where the cell centres are too few distinct places for
    // that many (a small mesh), down to the first power of two above pieces.
    std::vector<std::uint32_t> leaf;
    for (;;)
    {
      try
      {
        leaf = partitionCells(seq, leaves);
        break;
      }
      catch (const Error&)
      {
        if (leaves / 2 < pieces)
        {
          throw Error("Cannot split the " + std::to_string(numCells) + " cells of frame 0 into " + asked +
            ": their centres are at too few distinct places; ask for fewer pieces.");
        }
        leaves /= 2;
      }
    }
    std::vector<std::size_t> count(leaves, 0);
    for (std::uint32_t l : leaf)
      ++count[l];
    std::vector<std::uint32_t> group(leaves);
    std::size_t done = 0, g = 0;
    for (std::size_t l = 0; l < leaves; ++l)
    {
      group[l] = static_cast<std::uint32_t>(g);
      done += count[l];
      // Group g is closed once it holds its share, or when each group still
      // to come needs one of the leaves left.
      if (g + 1 < pieces && (done >= (g + 1) * numCells / pieces || leaves - l - 1 == pieces - g - 1))
        ++g;
    }
    std::vector<std::uint32_t> piece(numCells);
    for (std::size_t c = 0; c < numCells; ++c)
      piece[c] = group[leaf[c]];
    return piece;
  }
  const std::size_t stored =
    seq.scalar == ScalarKind::Float32 ? seq.points32.size() : seq.points64.size();
  if (stored < seq.valuesPerFrame())
  {
    throw Error("The sequence's first frame should hold " + std::to_string(seq.valuesPerFrame()) +
      " coordinates but it holds " + std::to_string(stored) + ".");
  }
  seq.cells.validate(seq.numPoints);
  // VTK would crash computing the centre of a cell it cannot build.
  for (std::size_t c = 0; c < numCells; ++c)
  {
    const int type = seq.cells.types[c];
    if (type == VTK_POLYHEDRON ||
      std::strcmp(vtkCellTypes::GetClassNameFromTypeId(type), "UnknownClass") == 0)
    {
      throw Error("Cell " + std::to_string(c) + " has type " + std::to_string(type) +
        ", which cannot be split into pieces (polyhedra and types VTK does not know).");
    }
  }

  vtkNew<vtkRedistributeDataSetFilter> redistribute;
  // No controller: DIY then works on MPI_COMM_SELF, so that a partition asked
  // for on one rank of pvbatch or mpirun never waits for the others.
  redistribute->SetController(nullptr);
  redistribute->SetNumberOfPartitions(static_cast<int>(pieces));
  redistribute->SetPreservePartitionsInOutput(true); // one output partition per piece
  redistribute->SetBoundaryModeToAssignToOneRegion(); // a cell on a cut is not duplicated
  redistribute->SetGenerateGlobalCellIds(false);      // CellIdName says where cells came from
  redistribute->SetInputData(frameZero(seq));
  ErrorCapture capture(redistribute);
  try
  {
    redistribute->Update();
  }
  catch (const std::exception& e) // DIY reports some failures by throwing
  {
    throw Error(std::string("vtkRedistributeDataSetFilter failed: ") + e.what() + ".");
  }
  auto* output = vtkPartitionedDataSet::SafeDownCast(redistribute->GetOutputDataObject(0));
  if (!output || capture.HasErrors())
  {
    throw Error("vtkRedistributeDataSetFilter could not split the cells into " + asked + "." +
      capture.Details());
  }
  // The filter drops the partitions it left empty, so fewer than asked means
  // empty pieces (cell centres too few distinct places to cut between).
  const unsigned int made = output->GetNumberOfPartitions();
  if (made != pieces)
  {
    throw Error("vtkRedistributeDataSetFilter split the " + std::to_string(numCells) +
      " cells of frame 0 into " + std::to_string(made) + " non-empty pieces instead of " +
      std::to_string(pieces) +
      " (their centres are at too few distinct places); ask for fewer pieces.");
  }

  constexpr std::uint32_t Unassigned = 0xFFFFFFFFu;
  std::vector<std::uint32_t> piece(numCells, Unassigned);
  for (unsigned int p = 0; p < made; ++p)
  {
    vtkDataSet* part = output->GetPartition(p);
    auto* ids = part ? vtkIdTypeArray::SafeDownCast(part->GetCellData()->GetArray(CellIdName))
                     : nullptr;
    if (!ids || ids->GetNumberOfValues() == 0)
    {
      throw Error("vtkRedistributeDataSetFilter returned piece " + std::to_string(p) +
        " without cells or without their original indices.");
    }
    for (vtkIdType i = 0; i < ids->GetNumberOfValues(); ++i)
    {
      const vtkIdType c = ids->GetValue(i);
      if (c < 0 || static_cast<std::size_t>(c) >= numCells || piece[c] != Unassigned)
      {
        throw Error("vtkRedistributeDataSetFilter put cell " + std::to_string(c) +
          (c < 0 || static_cast<std::size_t>(c) >= numCells ? ", which does not exist,"
                                                            : " in two pieces,") +
          " into piece " + std::to_string(p) + ".");
      }
      piece[c] = p;
    }
  }
  const auto lost = std::find(piece.begin(), piece.end(), Unassigned);
  if (lost != piece.end())
  {
    throw Error("vtkRedistributeDataSetFilter left cell " +
      std::to_string(lost - piece.begin()) + " out of every piece.");
  }
  return piece;
}

} // namespace twc
