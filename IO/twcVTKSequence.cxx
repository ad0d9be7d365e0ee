// SPDX-License-Identifier: BSD-3-Clause
#include "twcVTKSequence.h"

#include "twcVTKErrorCapture.h"

#include <vtkAOSDataArrayTemplate.h>
#include <vtkCellArray.h>
#include <vtkCellType.h>
#include <vtkCellTypes.h>
#include <vtkCommand.h>
#include <vtkCompositeDataIterator.h>
#include <vtkCompositeDataSet.h>
#include <vtkDataArray.h>
#include <vtkDoubleArray.h>
#include <vtkExecutive.h>
#include <vtkExodusIIReader.h>
#include <vtkFileSeriesReader.h>
#include <vtkGenericDataObjectReader.h>
#include <vtkGlobFileNames.h>
#include <vtkIOSSReader.h>
#include <vtkDataArraySelection.h>
#include <vtkIdList.h>
#include <vtkIdTypeArray.h>
#include <vtkInformation.h>
#include <vtkInformationDoubleVectorKey.h>
#include <vtkNew.h>
#include <vtkObjectFactory.h>
#include <vtkPLYReader.h>
#include <vtkPVDReader.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkCellData.h>
#include <vtkPolyData.h>
#include <vtkSortFileNames.h>
#include <vtkStreamingDemandDrivenPipeline.h>
#include <vtkStringArray.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>
#include <vtkXMLGenericDataObjectReader.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <fstream>
#include <limits>
#include <map>
#include <type_traits>
#include <utility>

namespace fs = std::filesystem;

namespace twc
{
namespace
{

const char* const SameMeshSentence = "TWC needs the same points and cells at every time step.";

std::string lowerExtension(const std::string& file)
{
  std::string ext = fs::path(file).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
    [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

void updateInformation(vtkAlgorithm* reader, const std::string& file)
{
  ErrorCapture errors(reader);
  if (!reader->GetExecutive()->UpdateInformation() || errors.HasErrors())
  {
    throw Error("Cannot read " + file + errors.Details() + ".");
  }
}

/// Runs `reader` (for `time` if given) and returns its output.
vtkSmartPointer<vtkDataObject> runReader(
  vtkAlgorithm* reader, const std::string& file, const double* time = nullptr)
{
  ErrorCapture errors(reader);
  const bool ok = time ? reader->UpdateTimeStep(*time) : reader->GetExecutive()->Update();
  vtkDataObject* output = reader->GetOutputDataObject(0);
  if (!ok || errors.HasErrors() || !output)
  {
    throw Error("Cannot read " + file + errors.Details() + ".");
  }
  return output;
}

std::vector<double> timeSteps(vtkAlgorithm* reader)
{
  vtkInformation* info = reader->GetOutputInformation(0);
  vtkInformationDoubleVectorKey* key = vtkStreamingDemandDrivenPipeline::TIME_STEPS();
  if (!info->Has(key))
  {
    return {};
  }
  const double* steps = info->Get(key);
  return std::vector<double>(steps, steps + info->Length(key));
}

// --- Cells -----------------------------------------------------------------

/// Appends a vtkCellArray to `out`, its offsets shifted past what `out` holds.
template <class ArrayT>
void appendCells(CellArray& out, ArrayT* offsets, ArrayT* connectivity)
{
  const std::int64_t base = out.offsets.back();
  for (vtkIdType i = 1; i < offsets->GetNumberOfValues(); ++i)
  {
    out.offsets.push_back(base + offsets->GetValue(i));
  }
  const auto* ids = connectivity->GetPointer(0);
  out.connectivity.insert(out.connectivity.end(), ids, ids + connectivity->GetNumberOfValues());
}

void appendCells(CellArray& out, vtkCellArray* cells)
{
  if (cells->IsStorage64Bit())
  {
    appendCells(out, cells->GetOffsetsArray64(), cells->GetConnectivityArray64());
  }
  else
  {
    appendCells(out, cells->GetOffsetsArray32(), cells->GetConnectivityArray32());
  }
}

/// vtkPolyData numbers its cells verts, then lines, polys, strips: collecting the
/// four arrays in that order keeps the cell ids (and so the cell data) aligned.
CellArray polyDataCells(vtkPolyData* polyData)
{
  CellArray out;
  for (vtkCellArray* part :
    { polyData->GetVerts(), polyData->GetLines(), polyData->GetPolys(), polyData->GetStrips() })
  {
    appendCells(out, part);
  }
  out.types.resize(out.offsets.size() - 1);
  for (std::size_t c = 0; c < out.types.size(); ++c)
  {
    out.types[c] = static_cast<std::uint8_t>(polyData->GetCellType(static_cast<vtkIdType>(c)));
  }
  return out;
}

CellArray unstructuredGridCells(vtkUnstructuredGrid* grid)
{
  CellArray out;
  if (grid->GetNumberOfCells() == 0)
  {
    return out; // an empty grid may have no cell types array at all
  }
  const unsigned char* types = grid->GetCellTypesArray()->GetPointer(0);
  out.types.assign(types, types + grid->GetNumberOfCells());
  appendCells(out, grid->GetCells());
  return out;
}

/// Structured grids and other point sets have no cell arrays to copy: ask cell
/// by cell. They come back as unstructured grids of the same cells.
CellArray genericCells(vtkPointSet* pointSet)
{
  CellArray out;
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < pointSet->GetNumberOfCells(); ++c)
  {
    out.types.push_back(static_cast<std::uint8_t>(pointSet->GetCellType(c)));
    pointSet->GetCellPoints(c, ids);
    out.connectivity.insert(out.connectivity.end(), ids->begin(), ids->end());
    out.offsets.push_back(static_cast<std::int64_t>(out.connectivity.size()));
  }
  return out;
}

/// Polyhedra carry a face stream besides their point ids, which CellArray has
/// no place for.
void rejectPolyhedra(const CellArray& cells, const std::string& where)
{
  const auto found = std::find(cells.types.begin(), cells.types.end(), VTK_POLYHEDRON);
  if (found != cells.types.end())
  {
    throw Error(where + ": cell " + std::to_string(found - cells.types.begin()) +
      " is a polyhedron; polyhedral cells are not supported yet.");
  }
}

// --- Datasets into sequences -------------------------------------------------

/// One time step as the builder takes it.
struct Frame
{
  vtkSmartPointer<vtkDataArray> Coordinates;
  CellArray Cells;
  DatasetKind Kind = DatasetKind::PolyData;
  const char* ClassName = "";
  /// The numeric point and cell data arrays (string and other non-numeric
  /// arrays are not carried).
  std::vector<std::pair<DataArray::Association, vtkSmartPointer<vtkDataArray>>> Arrays;
  /// The leaves of a composite step (flattenDataObject), empty for one dataset.
  std::vector<Block> Blocks;
};

/// The numeric, named arrays of `data` that the codec can carry.
void collectArrays(vtkFieldData* data, DataArray::Association association, Frame& frame)
{
  for (int i = 0; i < data->GetNumberOfArrays(); ++i)
  {
    vtkDataArray* a = vtkDataArray::SafeDownCast(data->GetAbstractArray(i));
    if (a && a->GetName() && DataArray::valueSize(a->GetDataType()) != 0)
    {
      frame.Arrays.emplace_back(association, a);
    }
  }
}

/// The raw values of a data array, tuple by tuple.
std::vector<std::uint8_t> arrayBytes(vtkDataArray* a)
{
  const std::size_t n = static_cast<std::size_t>(a->GetNumberOfValues()) *
    DataArray::valueSize(a->GetDataType());
  std::vector<std::uint8_t> bytes(n);
  if (a->HasStandardMemoryLayout())
  {
    std::memcpy(bytes.data(), a->GetVoidPointer(0), n);
    return bytes;
  }
  // Other layouts (structure of arrays, implicit arrays): copy into a plain one.
  vtkSmartPointer<vtkDataArray> plain;
  plain.TakeReference(vtkDataArray::CreateDataArray(a->GetDataType()));
  plain->DeepCopy(a);
  std::memcpy(bytes.data(), plain->GetVoidPointer(0), n);
  return bytes;
}

Frame frameOf(vtkPointSet* pointSet, const std::string& where)
{
  Frame frame;
  frame.ClassName = pointSet->GetClassName();
  if (!pointSet->GetPoints() || pointSet->GetNumberOfPoints() == 0)
  {
    throw Error(where + " has no points.");
  }
  frame.Coordinates = pointSet->GetPoints()->GetData();
  if (auto* polyData = vtkPolyData::SafeDownCast(pointSet))
  {
    frame.Cells = polyDataCells(polyData);
  }
  else if (auto* grid = vtkUnstructuredGrid::SafeDownCast(pointSet))
  {
    frame.Kind = DatasetKind::UnstructuredGrid;
    frame.Cells = unstructuredGridCells(grid);
  }
  else
  {
    frame.Kind = DatasetKind::UnstructuredGrid;
    frame.Cells = genericCells(pointSet);
  }
  rejectPolyhedra(frame.Cells, where);
  collectArrays(pointSet->GetPointData(), DataArray::Association::Point, frame);
  collectArrays(pointSet->GetCellData(), DataArray::Association::Cell, frame);
  return frame;
}

/// A reader's output as one step: a point set as it is, a composite dataset
/// (a PVD with several parts, a .vtm, Exodus, glTF) as its leaves joined
/// with their block table (flattenDataObject, the conversion the plugin
/// uses too). Points are not merged: merging coincident points could join
/// nodes that are distinct and move apart later.
Frame frameOfData(vtkDataObject* data, const std::string& where)
{
  std::vector<Block> blocks;
  vtkSmartPointer<vtkPointSet> flat = flattenDataObject(data, blocks, where);
  Frame frame = frameOf(flat, where);
  frame.Blocks = std::move(blocks);
  return frame;
}

/// Values of a coordinate array appended to `out` in type T. Float and double
/// arrays in the usual layout are copied as a block; others (structure-of-arrays,
/// integer points) go through the generic, slower accessor.
template <class T>
void appendValues(std::vector<T>& out, vtkDataArray* array)
{
  if (auto* aos = vtkAOSDataArrayTemplate<T>::FastDownCast(array))
  {
    const T* values = aos->GetPointer(0);
    out.insert(out.end(), values, values + aos->GetNumberOfValues());
    return;
  }
  for (vtkIdType p = 0; p < array->GetNumberOfTuples(); ++p)
  {
    for (int c = 0; c < 3; ++c)
    {
      out.push_back(static_cast<T>(array->GetComponent(p, c)));
    }
  }
}

/// Accumulates time steps into a Sequence, checking each against step 0.
class SequenceBuilder
{
public:
  /// `source` prefixes error messages (a file name, or empty for frames in memory);
  /// `stepNoun` names a step in them ("time step", "frame").
  SequenceBuilder(std::string source, std::string stepNoun)
    : Source(std::move(source))
    , StepNoun(std::move(stepNoun))
  {
  }

  void Reserve(std::size_t frames)
  {
    this->Seq.times.reserve(frames);
    this->Reserved = frames;
  }

  /// `where` names the step for messages, e.g. "time step 3 (t = 0.3)".
  void Add(Frame&& frame, double time, const std::string& where)
  {
    const std::size_t numPoints = static_cast<std::size_t>(frame.Coordinates->GetNumberOfTuples());
    if (this->Seq.numFrames == 0)
    {
      this->Seq.kind = frame.Kind;
      this->Seq.numPoints = numPoints;
      this->Seq.cells = std::move(frame.Cells);
      this->Seq.scalar = frame.Coordinates->GetDataType() == VTK_FLOAT ? ScalarKind::Float32
                                                                      : ScalarKind::Float64;
      this->FirstClassName = frame.ClassName;
      this->Seq.blocks = std::move(frame.Blocks);
    }
    else
    {
      this->CheckSameMesh(frame, numPoints, where);
    }
    if (this->Seq.scalar == ScalarKind::Float32 && frame.Coordinates->GetDataType() != VTK_FLOAT)
    {
      // A series mixing precisions is kept in double, which holds every float exactly.
      this->Seq.points64.assign(this->Seq.points32.begin(), this->Seq.points32.end());
      this->Seq.points32 = std::vector<float>();
      this->Seq.scalar = ScalarKind::Float64;
    }
    visitPoints(this->Seq, [&](auto& points) {
      // Reserved once: growing by doubling would hold up to twice the frames.
      if (points.empty() && this->Reserved > 1)
        points.reserve(this->Reserved * 3 * numPoints);
      appendValues(points, frame.Coordinates);
    });
    this->AddArrays(frame, where);
    this->Seq.times.push_back(time);
    ++this->Seq.numFrames;
  }

  /// The sequence; an array whose values never change is stored once.
  Sequence Finish()
  {
    for (std::size_t i = 0; i < this->Seq.arrays.size(); ++i)
    {
      DataArray& a = this->Seq.arrays[i];
      if (!this->Changes[i])
      {
        a.values.resize(a.values.size() / std::max<std::size_t>(1, this->Seq.numFrames));
        a.timeVarying = false;
      }
    }
    return std::move(this->Seq);
  }

private:
  /// Appends each array's values of this step; every step must carry the
  /// arrays of step 0, with the same type and components.
  void AddArrays(const Frame& frame, const std::string& where)
  {
    if (this->Seq.numFrames == 0)
    {
      for (const auto& [association, array] : frame.Arrays)
      {
        DataArray a;
        a.name = array->GetName();
        a.association = association;
        a.vtkType = array->GetDataType();
        a.components = array->GetNumberOfComponents();
        a.timeVarying = true; // until Finish finds it constant
        a.values = arrayBytes(array);
        this->Seq.arrays.push_back(std::move(a));
        this->Changes.push_back(false);
      }
      return;
    }
    for (std::size_t i = 0; i < this->Seq.arrays.size(); ++i)
    {
      DataArray& a = this->Seq.arrays[i];
      const char* kind = a.association == DataArray::Association::Point ? "point" : "cell";
      vtkDataArray* found = nullptr;
      for (const auto& [association, array] : frame.Arrays)
      {
        if (association == a.association && a.name == array->GetName())
        {
          found = array;
        }
      }
      if (!found)
      {
        this->Fail(where + " has no " + kind + " array '" + a.name + "' but " + this->StepNoun +
          " 0 has; TWC needs the same data arrays at every time step");
      }
      if (found->GetDataType() != a.vtkType || found->GetNumberOfComponents() != a.components)
      {
        this->Fail(where + " has the " + kind + " array '" + a.name +
          "' with another type or number of components than " + this->StepNoun + " 0");
      }
      const std::vector<std::uint8_t> bytes = arrayBytes(found);
      const std::size_t frameBytes = a.values.size() / this->Seq.numFrames;
      if (bytes.size() != frameBytes)
      {
        this->Fail(where + " has the " + kind + " array '" + a.name + "' of another size");
      }
      this->Changes[i] = this->Changes[i] || !std::equal(bytes.begin(), bytes.end(), a.values.begin());
      a.values.insert(a.values.end(), bytes.begin(), bytes.end());
    }
  }

  void CheckSameMesh(const Frame& frame, std::size_t numPoints, const std::string& where) const
  {
    const std::string first = this->StepNoun + " 0";
    if (frame.Kind != this->Seq.kind)
    {
      this->Fail(where + " is a " + frame.ClassName + " but " + first + " is a " +
        this->FirstClassName);
    }
    if (frame.Blocks != this->Seq.blocks)
    {
      this->Fail(where + " has other blocks (or blocks of other sizes or arrays) than " + first);
    }
    if (numPoints != this->Seq.numPoints)
    {
      this->Fail(where + " has " + std::to_string(numPoints) + " points but " + first + " has " +
        std::to_string(this->Seq.numPoints));
    }
    const CellArray& cells = this->Seq.cells;
    if (frame.Cells.numCells() != cells.numCells())
    {
      this->Fail(where + " has " + std::to_string(frame.Cells.numCells()) + " cells but " + first +
        " has " + std::to_string(cells.numCells()));
    }
    if (!(frame.Cells == cells))
    {
      std::size_t c = 0;
      while (c < cells.numCells() && frame.Cells.types[c] == cells.types[c] &&
        frame.Cells.offsets[c + 1] == cells.offsets[c + 1] &&
        std::equal(cells.connectivity.begin() + cells.offsets[c],
          cells.connectivity.begin() + cells.offsets[c + 1],
          frame.Cells.connectivity.begin() + cells.offsets[c]))
      {
        ++c;
      }
      this->Fail(where + " has different cells from " + first + " (cell " + std::to_string(c) +
        " differs)");
    }
  }

  [[noreturn]] void Fail(const std::string& what) const
  {
    throw Error((this->Source.empty() ? "" : this->Source + ": ") + what + "; " + SameMeshSentence);
  }

  std::string Source;
  std::string StepNoun;
  std::string FirstClassName;
  Sequence Seq;
  std::size_t Reserved = 0; ///< frames Reserve announced
  std::vector<bool> Changes; ///< per array: do its values differ from step 0's anywhere
};

std::string stepName(std::size_t index, double time)
{
  return "time step " + std::to_string(index) + " (t = " + formatExactly(time) + ")";
}

// --- Readers -------------------------------------------------------------------

/// A VTK reader for the single-step file formats other than OBJ, or null.
vtkSmartPointer<vtkAlgorithm> newFileReader(const std::string& file)
{
  const std::string ext = lowerExtension(file);
  if (ext == ".vtp" || ext == ".vtu" || ext == ".vts" || ext == ".vtm" || ext == ".vti" ||
    ext == ".vtr")
  {
    // The generic reader also opens the non-point-set kinds, so that they get a
    // precise error rather than "unknown format".
    auto reader = vtkSmartPointer<vtkXMLGenericDataObjectReader>::New();
    reader->SetFileName(file.c_str());
    return reader;
  }
  if (ext == ".vtk")
  {
    // A legacy file may hold polydata, an unstructured grid or anything else.
    auto reader = vtkSmartPointer<vtkGenericDataObjectReader>::New();
    reader->SetFileName(file.c_str());
    return reader;
  }
  if (ext == ".ply")
  {
    auto reader = vtkSmartPointer<vtkPLYReader>::New();
    reader->SetFileName(file.c_str());
    return reader;
  }
  return nullptr;
}

/// One vertex reference of an OBJ "f", "l" or "p" element ("7", "7/3", "7/3/2",
/// "7//2", "-1"): the 0-based vertex id, or -1 if the text is not one.
std::int64_t objVertexId(const std::string& token, std::int64_t verticesSoFar)
{
  const char* begin = token.data();
  const char* end = begin + std::min(token.find('/'), token.size());
  long long index = 0;
  const auto result = std::from_chars(begin, end, index);
  if (result.ec != std::errc() || result.ptr != end || index == 0)
  {
    return -1;
  }
  return index > 0 ? index - 1 : verticesSoFar + index; // negative: counted back from the last
}

/// The geometry of an OBJ file: the "v" lines in order, in double so that the
/// digits written are kept, and the "p", "l", "f" elements. vtkOBJReader is not used
/// because, as soon as a face's texture-coordinate or normal indices differ
/// from its vertex indices (as in most exported animations), it gives every
/// face corner its own point: the mesh becomes a triangle soup, in float, and
/// loses its "p" and "l" elements. Texture coordinates and normals are not
/// geometry, so they are skipped here and the file's vertex numbering is kept.
vtkSmartPointer<vtkPolyData> readOBJ(const std::string& file)
{
  std::ifstream in(file, std::ios::binary);
  if (!in)
  {
    throw Error("Cannot open " + file + ".");
  }
  vtkNew<vtkDoubleArray> coordinates;
  coordinates->SetNumberOfComponents(3);
  vtkNew<vtkCellArray> verts, lines, polys;
  std::size_t lineNumber = 0;
  const auto readLine = [&](std::string& text) {
    if (!std::getline(in, text))
    {
      return false;
    }
    ++lineNumber;
    if (!text.empty() && text.back() == '\r')
    {
      text.pop_back(); // CRLF files
    }
    return true;
  };
  std::string line, next;
  while (readLine(line))
  {
    const std::size_t first = lineNumber;
    // A trailing backslash continues the element on the next line.
    while (!line.empty() && line.back() == '\\' && readLine(next))
    {
      line.back() = ' ';
      line += next;
    }
    std::istringstream words(line);
    std::string command;
    words >> command;
    const auto fail = [&](const std::string& what) {
      throw Error(file + ", line " + std::to_string(first) + ": " + what + ".");
    };
    if (command == "v")
    {
      double xyz[3];
      for (double& value : xyz)
      {
        std::string word;
        words >> word;
        const auto result = std::from_chars(word.data(), word.data() + word.size(), value);
        if (word.empty() || result.ec != std::errc() || result.ptr != word.data() + word.size())
        {
          fail("a vertex needs three numbers");
        }
      }
      coordinates->InsertNextTuple(xyz);
    }
    else if (command == "f" || command == "l" || command == "p")
    {
      vtkCellArray* cells =
        command == "f" ? polys.Get() : command == "l" ? lines.Get() : verts.Get();
      std::vector<vtkIdType> ids;
      for (std::string word; words >> word;)
      {
        const std::int64_t id = objVertexId(word, coordinates->GetNumberOfTuples());
        if (id < 0)
        {
          fail("\"" + word + "\" is not a vertex reference");
        }
        ids.push_back(static_cast<vtkIdType>(id));
      }
      const std::size_t least = command == "f" ? 3 : command == "l" ? 2 : 1;
      if (ids.size() < least)
      {
        fail("an \"" + command + "\" element needs at least " + std::to_string(least) +
          " vertices");
      }
      cells->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
    }
  }
  const vtkIdType numPoints = coordinates->GetNumberOfTuples();
  for (vtkCellArray* cells : { verts.Get(), lines.Get(), polys.Get() })
  {
    vtkDataArray* ids = cells->GetConnectivityArray();
    const vtkIdType largest =
      ids->GetNumberOfTuples() > 0 ? static_cast<vtkIdType>(ids->GetRange()[1]) : -1;
    if (largest >= numPoints)
    {
      throw Error(file + " refers to vertex " + std::to_string(largest + 1) + " but defines only " +
        std::to_string(numPoints) + ".");
    }
  }
  auto polyData = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkPoints> points;
  points->SetData(coordinates);
  polyData->SetPoints(points);
  polyData->SetVerts(verts);
  polyData->SetLines(lines);
  polyData->SetPolys(polys);
  return polyData;
}

const char* const SingleFileFormats = ".vtu, .vtp, .vts, .vtk, .obj or .ply";

bool isSingleFileFormat(const std::string& file)
{
  return lowerExtension(file) == ".obj" || newFileReader(file);
}

Frame readFrameFile(const std::string& file)
{
  if (!fs::is_regular_file(file))
  {
    throw Error("Cannot open " + file + ": no such file.");
  }
  if (lowerExtension(file) == ".obj")
  {
    return frameOf(readOBJ(file), file);
  }
  vtkSmartPointer<vtkAlgorithm> reader = newFileReader(file);
  if (!reader)
  {
    throw Error("Cannot read " + file + ": a time step must be a " +
      std::string(SingleFileFormats) + " file.");
  }
  vtkSmartPointer<vtkDataObject> data = runReader(reader, file);
  return frameOfData(data, file);
}

/// Files that are one time step each, at `times` (or their index when the
/// list has no times).
Sequence readFileList(
  const std::vector<std::string>& files, std::vector<double> times, const std::string& source)
{
  if (times.size() != files.size())
  {
    times.resize(files.size());
    for (std::size_t k = 0; k < times.size(); ++k)
    {
      times[k] = static_cast<double>(k);
    }
  }
  SequenceBuilder builder(source, "time step");
  builder.Reserve(files.size());
  for (std::size_t k = 0; k < files.size(); ++k)
  {
    builder.Add(readFrameFile(files[k]), times[k],
      stepName(k, times[k]) + ", file " + fs::path(files[k]).filename().string() + ",");
  }
  return builder.Finish();
}

/// The files a pattern matches, in natural order (frame2 before frame10, as
/// people number their files); throws if it is invalid or matches none.
std::vector<std::string> globFiles(const std::string& pattern)
{
  vtkNew<vtkGlobFileNames> glob;
  if (!glob->AddFileNames(pattern.c_str()))
  {
    throw Error("The file pattern " + pattern + " is not valid.");
  }
  vtkNew<vtkSortFileNames> sort;
  sort->NumericSortOn();
  sort->SkipDirectoriesOn();
  sort->SetInputFileNames(glob->GetFileNames());
  sort->Update();
  vtkStringArray* sorted = sort->GetFileNames();
  if (sorted->GetNumberOfValues() == 0)
  {
    throw Error("No file matches " + pattern + ".");
  }
  std::vector<std::string> files;
  for (vtkIdType i = 0; i < sorted->GetNumberOfValues(); ++i)
  {
    files.push_back(sorted->GetValue(i));
  }
  return files;
}

Sequence readGlob(const std::string& pattern)
{
  return readFileList(globFiles(pattern), {}, pattern);
}

/// vtkFileSeriesReader parses ParaView's JSON .series files, but it keeps its
/// parser protected and drives its inner reader through ParaView's client-server
/// layer, which a plain program does not have. This subclass only exposes the
/// parser, so that .series files are read exactly as ParaView reads them
/// (names relative to the .series file, entries without times allowed).
class SeriesFileParser : public vtkFileSeriesReader
{
public:
  static SeriesFileParser* New();
  vtkTypeMacro(SeriesFileParser, vtkFileSeriesReader);

  bool Parse(const std::string& file, std::vector<std::string>& names, std::vector<double>& times)
  {
    this->UseJsonMetaFile = true;
    vtkNew<vtkStringArray> files;
    if (!this->ReadMetaDataFile(file.c_str(), files, times))
    {
      return false;
    }
    for (vtkIdType i = 0; i < files->GetNumberOfValues(); ++i)
    {
      names.push_back(files->GetValue(i));
    }
    return true;
  }

protected:
  SeriesFileParser() = default;
  ~SeriesFileParser() override = default;
};
vtkStandardNewMacro(SeriesFileParser);

Sequence readSeries(const std::string& file)
{
  vtkNew<SeriesFileParser> parser;
  std::vector<std::string> names;
  std::vector<double> times;
  {
    ErrorCapture errors(parser);
    if (!parser->Parse(file, names, times) || errors.HasErrors())
    {
      throw Error("Cannot read the file series " + file + errors.Details() + ".");
    }
  }
  if (names.empty())
  {
    throw Error("The file series " + file + " lists no files.");
  }
  return readFileList(names, times, file);
}

/// vtkPVDReader keeps one dataset per time value and part: a collection that
/// lists two datasets for the same time (and part) would lose one silently.
/// Reads the collection's DataSet entries and refuses such a repeat in words.
void rejectRepeatedTimes(const std::string& file)
{
  vtkNew<vtkXMLDataParser> parser;
  parser->SetFileName(file.c_str());
  if (!parser->Parse() || !parser->GetRootElement())
  {
    return; // vtkPVDReader reports it
  }
  vtkXMLDataElement* collection = parser->GetRootElement()->FindNestedElementWithName("Collection");
  if (!collection)
  {
    return;
  }
  std::map<std::pair<std::string, std::string>, std::string> seen; // (time, part) -> file
  for (int i = 0; i < collection->GetNumberOfNestedElements(); ++i)
  {
    vtkXMLDataElement* e = collection->GetNestedElement(i);
    const char* time = e->GetAttribute("timestep");
    if (std::strcmp(e->GetName(), "DataSet") != 0 || !time)
    {
      continue;
    }
    const char* part = e->GetAttribute("part");
    const char* name = e->GetAttribute("file");
    // Times compare as numbers ("0.5" and "5e-1" are one time).
    const std::string key = formatExactly(std::strtod(time, nullptr));
    const auto inserted =
      seen.emplace(std::make_pair(key, part ? part : ""), name ? name : "(no file)");
    if (!inserted.second)
    {
      throw Error(file + " lists two datasets for time " + key + (part ? std::string(", part ") + part : "") +
        " (" + inserted.first->second + " and " + (name ? name : "(no file)") +
        "): ParaView would read only one of them. Give every time step its own time value.");
    }
  }
}

/// The (time, file) entries of a collection whose time steps are one file
/// each (one part), in time order, the names relative to the collection's
/// folder as vtkPVDReader takes them; empty for any other collection (several
/// parts, entries without times), which vtkPVDReader then reads. Reading
/// the files one at a time keeps no reader per file alive, as
/// vtkXMLCollectionReader does (with each file's data: all of them, by the
/// end of a long series).
std::vector<std::pair<double, std::string>> pvdFileList(const std::string& file)
{
  vtkNew<vtkXMLDataParser> parser;
  parser->SetFileName(file.c_str());
  if (!parser->Parse() || !parser->GetRootElement())
    return {};
  vtkXMLDataElement* collection = parser->GetRootElement()->FindNestedElementWithName("Collection");
  if (!collection)
    return {};
  std::vector<std::pair<double, std::string>> entries;
  const fs::path folder = fs::path(file).parent_path();
  for (int i = 0; i < collection->GetNumberOfNestedElements(); ++i)
  {
    vtkXMLDataElement* e = collection->GetNestedElement(i);
    if (std::strcmp(e->GetName(), "DataSet") != 0)
      continue;
    const char* time = e->GetAttribute("timestep");
    const char* part = e->GetAttribute("part");
    const char* name = e->GetAttribute("file");
    if (!time || !name || (part && std::strcmp(part, "0") != 0))
      return {};
    const fs::path p(name);
    entries.emplace_back(std::strtod(time, nullptr), (p.is_absolute() ? p : folder / p).string());
  }
  std::stable_sort(entries.begin(), entries.end(),
    [](const auto& a, const auto& b) { return a.first < b.first; });
  return entries;
}

Sequence readPVD(const std::string& file)
{
  rejectRepeatedTimes(file);
  vtkNew<vtkPVDReader> reader;
  reader->SetFileName(file.c_str());
  updateInformation(reader, file);
  const std::vector<double> times = timeSteps(reader);
  SequenceBuilder builder(file, "time step");
  if (times.empty())
  {
    // No timestep attributes: the whole collection is one step.
    builder.Add(frameOfData(runReader(reader, file), file), 0.0, "time step 0");
    return builder.Finish();
  }
  builder.Reserve(times.size());
  for (std::size_t k = 0; k < times.size(); ++k)
  {
    const std::string where = file + ", " + stepName(k, times[k]) + ",";
    vtkSmartPointer<vtkDataObject> data = runReader(reader, file, &times[k]);
    builder.Add(frameOfData(data, where), times[k], stepName(k, times[k]));
  }
  return builder.Finish();
}

/// Exodus files are netCDF (classic "CDF" or netCDF-4/HDF5); checking the magic
/// number first keeps the Exodus library from printing its own errors about
/// files that are plainly something else.
bool looksLikeNetCDF(const std::string& file)
{
  char magic[8] = {};
  std::ifstream in(file, std::ios::binary);
  in.read(magic, sizeof(magic));
  return std::memcmp(magic, "CDF", 3) == 0 || std::memcmp(magic, "\x89HDF\r\n\x1a\n", 8) == 0;
}

/// An Exodus II file read as ParaView 5.11 reads it when a user opens it:
/// with the IOSS reader (its default for .e, .exo, .g ... files) and that
/// reader's default settings in ParaView (every element block, no node or
/// side set, every nodal and element field, ids read, unused points removed
/// from each block, displacements applied), so that the command line and
/// the plugin build the same sequence from the same file: each block with
/// its own points (nodes shared by two blocks appear in both), in double as
/// the reader gives them, the blocks in a block table.
Sequence readExodus(const std::string& file)
{
  vtkNew<vtkIOSSReader> reader;
  reader->SetFileName(file.c_str());
  // ParaView's IOSSReader proxy (readers_ioss.xml) differs from the class
  // defaults in these; the rest (ReadIds, RemoveUnusedPoints,
  // ApplyDisplacements, ReadGlobalFields, ReadQAAndInformationRecords,
  // ScanForRelatedFiles on; GroupNumericVectorFieldComponents, GenerateFileId
  // off) are the same.
  reader->SetDisplacementMagnitude(1.0);
  updateInformation(reader, file);
  // Every element block and every field of blocks and nodes, as ParaView selects them.
  for (int type : { vtkIOSSReader::ELEMENTBLOCK, vtkIOSSReader::NODEBLOCK })
  {
    vtkDataArraySelection* fields = reader->GetFieldSelection(type);
    fields->EnableAllArrays();
  }
  reader->GetElementBlockSelection()->EnableAllArrays();
  std::vector<double> times = timeSteps(reader);
  const bool hasTime = !times.empty();
  if (!hasTime)
  {
    times.push_back(0.0); // a mesh without results: one step
  }
  SequenceBuilder builder(file, "time step");
  builder.Reserve(times.size());
  for (std::size_t k = 0; k < times.size(); ++k)
  {
    const std::string where = file + ", " + stepName(k, times[k]) + ",";
    builder.Add(frameOfData(runReader(reader, file, hasTime ? &times[k] : nullptr), where), times[k],
      stepName(k, times[k]));
  }
  return builder.Finish();
}

} // namespace

Sequence readSequence(const std::string& input)
{
  std::error_code ec;
  const bool exists = fs::exists(input, ec);
  if (!exists && input.find_first_of("*?") != std::string::npos)
  {
    return readGlob(input);
  }
  if (!exists)
  {
    throw Error("Cannot open " + input + ": no such file.");
  }
  if (fs::is_directory(input, ec))
  {
    throw Error(input + " is a folder: give a file, or a quoted pattern such as '" + input +
      "/*.vtu'.");
  }
  const std::string ext = lowerExtension(input);
  if (ext == ".pvd")
  {
    return readPVD(input);
  }
  if (ext == ".series")
  {
    return readSeries(input);
  }
  if (isSingleFileFormat(input))
  {
    return readFileList({ input }, { 0.0 }, input);
  }
  if (looksLikeNetCDF(input) && vtkNew<vtkExodusIIReader>()->CanReadFile(input.c_str()))
  {
    return readExodus(input);
  }
  throw Error("Cannot read " + input +
    ": TWC reads .pvd and .series collections, Exodus II files, " + SingleFileFormats +
    " files, and quoted patterns of these such as 'frames/*.obj'.");
}

Sequence fromVTKDatasets(const std::vector<vtkPointSet*>& frames, const std::vector<double>& times)
{
  if (frames.empty())
  {
    throw Error("There are no frames to make a sequence of.");
  }
  if (times.size() != frames.size())
  {
    throw Error("There are " + std::to_string(frames.size()) + " frames but " +
      std::to_string(times.size()) + " time values.");
  }
  SequenceBuilder builder("", "frame");
  builder.Reserve(frames.size());
  for (std::size_t k = 0; k < frames.size(); ++k)
  {
    const std::string where = "Frame " + std::to_string(k);
    if (!frames[k])
    {
      throw Error(where + " is missing.");
    }
    builder.Add(frameOf(frames[k], where), times[k], "frame " + std::to_string(k));
  }
  return builder.Finish();
}

// --- Reading a few frames at a time -----------------------------------------

struct FrameReader::Internal
{
  std::string Input;
  std::vector<double> Times;
  /// Reads step k (PVD through its reader, file lists file by file).
  std::function<Frame(std::size_t, const std::string&)> Step;
  vtkSmartPointer<vtkPVDReader> PVD;
  std::vector<std::string> Files;
  Sequence Whole; ///< the forms read whole (Exodus, single files)
  bool Streamed = false;
  // The mesh of the first part read, which every later part must have.
  bool HaveFirst = false;
  DatasetKind Kind = DatasetKind::PolyData;
  ScalarKind Scalar = ScalarKind::Float32;
  std::size_t Points = 0;
  CellArray Cells;
  std::vector<Block> Blocks;
};

FrameReader::FrameReader(const std::string& input)
  : I(new Internal)
{
  I->Input = input;
  std::error_code ec;
  const bool exists = fs::exists(input, ec);
  const std::string ext = exists ? lowerExtension(input) : "";
  if (ext == ".pvd")
  {
    rejectRepeatedTimes(input);
    for (const auto& [time, name] : pvdFileList(input))
    {
      I->Times.push_back(time);
      I->Files.push_back(name);
    }
  }
  if (ext == ".pvd" && I->Files.empty())
  {
    I->PVD = vtkSmartPointer<vtkPVDReader>::New();
    I->PVD->SetFileName(input.c_str());
    updateInformation(I->PVD, input);
    I->Times = timeSteps(I->PVD);
    if (!I->Times.empty())
    {
      I->Streamed = true;
      I->Step = [this](std::size_t k, const std::string& where) {
        vtkSmartPointer<vtkDataObject> data = runReader(I->PVD, I->Input, &I->Times[k]);
        return frameOfData(data, where);
      };
      return;
    }
  }
  else if (ext == ".series")
  {
    vtkNew<SeriesFileParser> parser;
    {
      ErrorCapture errors(parser);
      if (!parser->Parse(input, I->Files, I->Times) || errors.HasErrors())
      {
        throw Error("Cannot read the file series " + input + errors.Details() + ".");
      }
    }
    if (I->Files.empty())
    {
      throw Error("The file series " + input + " lists no files.");
    }
  }
  else if (!exists && input.find_first_of("*?") != std::string::npos)
  {
    I->Files = globFiles(input);
  }
  if (!I->Files.empty())
  {
    if (I->Times.size() != I->Files.size())
    {
      I->Times.resize(I->Files.size());
      for (std::size_t k = 0; k < I->Times.size(); ++k)
        I->Times[k] = static_cast<double>(k);
    }
    I->Streamed = true;
    I->Step = [this](std::size_t k, const std::string&) { return readFrameFile(I->Files[k]); };
    return;
  }
  // Everything else is read whole, then served in parts.
  I->Whole = readSequence(input);
  I->Times = I->Whole.times;
}

FrameReader::~FrameReader() = default;

std::size_t FrameReader::numFrames() const
{
  return I->Times.size();
}

const std::vector<double>& FrameReader::times() const
{
  return I->Times;
}

bool FrameReader::streamed() const
{
  return I->Streamed;
}

Sequence FrameReader::read(std::size_t first, std::size_t count)
{
  if (first >= I->Times.size() || count == 0 || count > I->Times.size() - first)
  {
    throw Error("The input has " + std::to_string(I->Times.size()) + " time steps; steps " +
      std::to_string(first) + " to " + std::to_string(first + count) + " do not lie within them.");
  }
  Sequence part;
  if (I->Streamed)
  {
    SequenceBuilder builder(I->Input, "time step");
    builder.Reserve(count);
    for (std::size_t k = first; k < first + count; ++k)
    {
      const std::string where = I->Input + ", " + stepName(k, I->Times[k]) + ",";
      std::string name = stepName(k, I->Times[k]);
      if (!I->Files.empty())
        name += ", file " + fs::path(I->Files[k]).filename().string() + ",";
      builder.Add(I->Step(k, where), I->Times[k], name);
    }
    part = builder.Finish();
  }
  else
  {
    const Sequence& w = I->Whole;
    part.kind = w.kind;
    part.scalar = w.scalar;
    part.numPoints = w.numPoints;
    part.numFrames = count;
    part.cells = w.cells;
    part.blocks = w.blocks;
    part.times.assign(w.times.begin() + first, w.times.begin() + first + count);
    const std::size_t fs = 3 * w.numPoints;
    visitPoints(part, [&](auto& p) {
      using Real = typename std::decay_t<decltype(p)>::value_type;
      const std::vector<Real>& src = pointsOf<Real>(w);
      p.assign(src.begin() + first * fs, src.begin() + (first + count) * fs);
    });
    for (const DataArray& a : w.arrays)
    {
      DataArray b = a;
      if (a.timeVarying)
      {
        const std::size_t fb = a.values.size() / w.numFrames;
        b.values.assign(a.values.begin() + first * fb, a.values.begin() + (first + count) * fb);
      }
      part.arrays.push_back(std::move(b));
    }
  }
  // Every array with its values for each frame of the part: whether an array
  // changes over the whole sequence is for the caller to find out.
  for (DataArray& a : part.arrays)
  {
    if (!a.timeVarying)
    {
      const std::vector<std::uint8_t> one = a.values;
      a.values.clear();
      for (std::size_t k = 0; k < count; ++k)
        a.values.insert(a.values.end(), one.begin(), one.end());
      a.timeVarying = true;
    }
  }
  if (!I->HaveFirst)
  {
    I->HaveFirst = true;
    I->Kind = part.kind;
    I->Scalar = part.scalar;
    I->Points = part.numPoints;
    I->Cells = part.cells;
    I->Blocks = part.blocks;
  }
  else if (part.numPoints != I->Points || part.kind != I->Kind || !(part.cells == I->Cells) ||
    part.blocks != I->Blocks)
  {
    throw Error(I->Input + ": the points or cells change between time steps (at the latest by " +
      stepName(first + count - 1, I->Times[first + count - 1]) +
      "); TWC codes a fixed mesh whose points move.");
  }
  else if (part.scalar != I->Scalar)
  {
    throw Error(I->Input + ": the coordinates change precision (float and double) by " +
      stepName(first + count - 1, I->Times[first + count - 1]) +
      "; a file this long is read a part at a time and must keep one precision.");
  }
  return part;
}

} // namespace twc
