// SPDX-License-Identifier: BSD-3-Clause
// The VTK adapter's output side: a twc::Sequence as VTK datasets (one per
// frame, the cells shared) and as a PVD collection on disk, written whole or
// not at all. The input side (every form users have) is twcVTKSequence.cxx.
#include "twcVTKSequence.h"

#include "twcOutput.h"
#include "twcVTKErrorCapture.h"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkErrorCode.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPolyDataWriter.h>
#include <vtkXMLUnstructuredGridWriter.h>
#include <vtkXMLWriter.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>

namespace fs = std::filesystem;

namespace twc
{
namespace
{

// --- Sequences into datasets -----------------------------------------------------

vtkSmartPointer<vtkIdTypeArray> idArray(const std::int64_t* begin, const std::int64_t* end,
  std::int64_t shift)
{
  auto array = vtkSmartPointer<vtkIdTypeArray>::New();
  array->SetNumberOfValues(end - begin);
  std::transform(begin, end, array->GetPointer(0),
    [shift](std::int64_t v) { return static_cast<vtkIdType>(v - shift); });
  return array;
}

/// Cells [first, last) of `cells` as a vtkCellArray (offsets rebased to 0).
vtkSmartPointer<vtkCellArray> cellArrayOf(
  const CellArray& cells, std::size_t first, std::size_t last)
{
  const std::int64_t* offsets = cells.offsets.data();
  const std::int64_t* ids = cells.connectivity.data();
  auto cellArray = vtkSmartPointer<vtkCellArray>::New();
  cellArray->SetData(idArray(offsets + first, offsets + last + 1, offsets[first]),
    idArray(ids + offsets[first], ids + offsets[last], 0));
  return cellArray;
}

/// Builds one VTK dataset per frame around cell objects built once and shared.
class DatasetFactory
{
public:
  explicit DatasetFactory(const Sequence& seq)
    : Seq(seq)
  {
    const std::size_t stored = seq.scalar == ScalarKind::Float32 ? seq.points32.size()
                                                                 : seq.points64.size();
    if (stored != seq.numValues())
    {
      throw Error("The sequence should hold " + std::to_string(seq.numValues()) +
        " coordinates but holds " + std::to_string(stored) + ".");
    }
    seq.cells.validate(seq.numPoints);
    const CellArray& cells = seq.cells;
    for (std::size_t c = 0; c < cells.numCells(); ++c)
    {
      const int type = cells.types[c];
      if (type == VTK_POLYHEDRON)
      {
        throw Error("Cell " + std::to_string(c) +
          " is a polyhedron; polyhedral cells are not supported yet.");
      }
      if (std::strcmp(vtkCellTypes::GetClassNameFromTypeId(type), "UnknownClass") == 0)
      {
        throw Error("Cell " + std::to_string(c) + " has type " + std::to_string(type) +
          ", which is not a VTK cell type.");
      }
    }
    if (seq.kind == DatasetKind::PolyData)
    {
      this->BuildPolyDataCells();
    }
    else
    {
      this->Types = vtkSmartPointer<vtkUnsignedCharArray>::New();
      this->Types->SetNumberOfValues(static_cast<vtkIdType>(cells.numCells()));
      std::copy(cells.types.begin(), cells.types.end(), this->Types->GetPointer(0));
      this->Cells = cellArrayOf(cells, 0, cells.numCells());
    }
    // Arrays that do not change are built once and shared by every frame.
    this->StaticArrays.resize(seq.arrays.size());
    for (std::size_t i = 0; i < seq.arrays.size(); ++i)
    {
      const DataArray& a = seq.arrays[i];
      const std::size_t tuples =
        a.association == DataArray::Association::Point ? seq.numPoints : cells.numCells();
      if (DataArray::valueSize(a.vtkType) == 0 || a.components < 1 ||
        a.values.size() != a.frameBytes(tuples) * (a.timeVarying ? seq.numFrames : 1))
      {
        throw Error("The data array '" + a.name + "' does not match the sequence.");
      }
      if (!a.timeVarying)
      {
        this->StaticArrays[i] = this->MakeArray(a, 0);
      }
    }
  }

  vtkSmartPointer<vtkPointSet> Frame(std::size_t t) const
  {
    vtkNew<vtkPoints> points;
    visitPoints(this->Seq, [&](const auto& values) {
      using T = typename std::decay_t<decltype(values)>::value_type;
      auto array = vtkSmartPointer<vtkAOSDataArrayTemplate<T>>::New();
      array->SetNumberOfComponents(3);
      array->SetNumberOfTuples(static_cast<vtkIdType>(this->Seq.numPoints));
      const auto first = values.begin() + t * this->Seq.valuesPerFrame();
      std::copy(first, first + this->Seq.valuesPerFrame(), array->GetPointer(0));
      points->SetData(array);
    });
    vtkSmartPointer<vtkPointSet> out;
    if (this->Seq.kind == DatasetKind::PolyData)
    {
      auto polyData = vtkSmartPointer<vtkPolyData>::New();
      polyData->SetPoints(points);
      polyData->SetVerts(this->Buckets[0]);
      polyData->SetLines(this->Buckets[1]);
      polyData->SetPolys(this->Buckets[2]);
      polyData->SetStrips(this->Buckets[3]);
      out = polyData;
    }
    else
    {
      auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
      grid->SetPoints(points);
      grid->SetCells(this->Types, this->Cells);
      out = grid;
    }
    for (std::size_t i = 0; i < this->Seq.arrays.size(); ++i)
    {
      const DataArray& a = this->Seq.arrays[i];
      vtkFieldData* target = a.association == DataArray::Association::Point
        ? static_cast<vtkFieldData*>(out->GetPointData())
        : static_cast<vtkFieldData*>(out->GetCellData());
      target->AddArray(a.timeVarying ? this->MakeArray(a, t) : this->StaticArrays[i]);
    }
    return out;
  }

private:
  /// The VTK array of `a` at frame t.
  vtkSmartPointer<vtkDataArray> MakeArray(const DataArray& a, std::size_t t) const
  {
    vtkSmartPointer<vtkDataArray> array;
    array.TakeReference(vtkDataArray::CreateDataArray(a.vtkType));
    array->SetName(a.name.c_str());
    array->SetNumberOfComponents(a.components);
    const std::size_t tuples = a.association == DataArray::Association::Point
      ? this->Seq.numPoints
      : this->Seq.cells.numCells();
    array->SetNumberOfTuples(static_cast<vtkIdType>(tuples));
    const std::size_t n = a.frameBytes(tuples);
    std::memcpy(array->GetVoidPointer(0), a.values.data() + (a.timeVarying ? t * n : 0), n);
    return array;
  }

  void BuildPolyDataCells()
  {
    const CellArray& cells = this->Seq.cells;
    std::array<std::size_t, 5> start{}; // first cell of each bucket, then the end
    int current = 0;
    for (std::size_t c = 0; c < cells.numCells(); ++c)
    {
      const int bucket = polyDataBucket(cells.types[c]);
      if (bucket < 0)
      {
        throw Error("Cell " + std::to_string(c) + " is a " +
          vtkCellTypes::GetClassNameFromTypeId(cells.types[c]) +
          ", which vtkPolyData cannot hold; this sequence must be an unstructured grid.");
      }
      if (bucket < current)
      {
        throw Error("Cell " + std::to_string(c) +
          " comes after cells of a later kind, but vtkPolyData numbers its vertices, then "
          "lines, polygons and strips: a PolyData sequence must list its cells in that order.");
      }
      for (; current < bucket; ++current)
      {
        start[current + 1] = c;
      }
    }
    for (; current < 4; ++current)
    {
      start[current + 1] = cells.numCells();
    }
    for (int b = 0; b < 4; ++b)
    {
      this->Buckets[b] = cellArrayOf(cells, start[b], start[b + 1]);
    }
  }

  const Sequence& Seq;
  std::array<vtkSmartPointer<vtkCellArray>, 4> Buckets; // verts, lines, polys, strips
  vtkSmartPointer<vtkUnsignedCharArray> Types;
  vtkSmartPointer<vtkCellArray> Cells;
  std::vector<vtkSmartPointer<vtkDataArray>> StaticArrays; ///< null for time-varying ones
};

// --- Writing -----------------------------------------------------------------

/// Writes `text` to `file` (a new file in a staging folder), checked: a full
/// disk is an error, not a short file.
void writeTextFile(const fs::path& file, const std::string& text)
{
  std::FILE* out = std::fopen(file.c_str(), "wb");
  if (!out)
  {
    throw Error("Cannot write " + file.filename().string() + ": " + std::strerror(errno) + ".");
  }
  const bool written = std::fwrite(text.data(), 1, text.size(), out) == text.size();
  const int error = errno;
  if (std::fclose(out) != 0 || !written)
  {
    throw Error("Cannot write " + file.filename().string() + ": " +
      std::strerror(written ? errno : error) + ".");
  }
}

/// Writes one frame to `file` (in a staging folder) with VTK's XML writer,
/// checking its error code as well as its error events: on a full disk the
/// writer reports vtkErrorCode::OutOfDiskSpaceError and returns as if done.
void writeDataset(vtkPointSet* dataset, const fs::path& file, const std::string& shownName)
{
  vtkSmartPointer<vtkXMLWriter> writer;
  if (vtkPolyData::SafeDownCast(dataset))
  {
    writer = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
  }
  else
  {
    writer = vtkSmartPointer<vtkXMLUnstructuredGridWriter>::New();
  }
  writer->SetInputDataObject(dataset);
  writer->SetFileName(file.string().c_str());
  // Raw appended binary: exact, the fastest to write and read back, and the
  // coordinates are about to be compressed far better than zlib would.
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  writer->SetCompressorTypeToNone();
  writer->SetHeaderTypeToUInt64();
  ErrorCapture errors(writer);
  const int ok = writer->Write();
  const int error = errno;
  const unsigned long code = writer->GetErrorCode();
  if (!ok || code != vtkErrorCode::NoError || errors.HasErrors())
  {
    // The XML writers store errno (vtkErrorCode::GetLastSystemError) where
    // the system failed, and their own codes above FirstVTKErrorCode.
    const std::string reason =
      code == vtkErrorCode::OutOfDiskSpaceError || code == ENOSPC ? ": the disk is full"
      : code > 0 && code < vtkErrorCode::FirstVTKErrorCode
      ? std::string(": ") + std::strerror(static_cast<int>(code))
      : code == vtkErrorCode::CannotOpenFileError
      ? std::string(": cannot create the file (") + std::strerror(error) + ")"
      : code != vtkErrorCode::NoError ? ": VTK's writer failed with error code " + std::to_string(code)
                                      : errors.Details();
    throw Error("Cannot write " + shownName + reason + ".");
  }
}

/// The names writePVD gives the frames of collection `stem`: stem_NNNNNN.vtp
/// or .vtu (six digits or more), and the .tmp files earlier versions wrote
/// beside them; anything else in the frames folder is somebody else's.
bool isFrameFileName(const std::string& name, const std::string& stem)
{
  if (name.compare(0, stem.size() + 1, stem + "_") != 0)
    return false;
  std::size_t i = stem.size() + 1, digits = 0;
  for (; i < name.size() && std::isdigit(static_cast<unsigned char>(name[i])); ++i)
    ++digits;
  std::string rest = name.substr(i);
  if (rest.compare(0, 2, "_p") == 0)
  {
    // A piece of a partitioned collection: STEM_NNNNNN_pK.vtp
    std::size_t j = 2;
    while (j < rest.size() && std::isdigit(static_cast<unsigned char>(rest[j])))
      ++j;
    if (j == 2)
      return false;
    rest = rest.substr(j);
  }
  return digits >= 6 &&
    (rest == ".vtp" || rest == ".vtu" || rest == ".vtp.tmp" || rest == ".vtu.tmp");
}

std::string xmlEscape(const std::string& text)
{
  std::string out;
  for (char c : text)
  {
    switch (c)
    {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

} // namespace

int polyDataBucket(int type)
{
  switch (type)
  {
    case VTK_VERTEX:
    case VTK_POLY_VERTEX:
      return 0;
    case VTK_LINE:
    case VTK_POLY_LINE:
      return 1;
    case VTK_TRIANGLE:
    case VTK_POLYGON:
    case VTK_QUAD:
      return 2;
    case VTK_TRIANGLE_STRIP:
      return 3;
    default:
      return -1;
  }
}


std::vector<vtkSmartPointer<vtkPointSet>> toVTKDatasets(const Sequence& seq)
{
  const DatasetFactory factory(seq);
  std::vector<vtkSmartPointer<vtkPointSet>> datasets;
  datasets.reserve(seq.numFrames);
  for (std::size_t t = 0; t < seq.numFrames; ++t)
  {
    datasets.push_back(factory.Frame(t));
  }
  return datasets;
}

struct PVDWriter::Internal
{
  fs::path Collection;
  std::string Stem;
  std::unique_ptr<StagingFolder> Staging;
  std::ostringstream Xml;
  std::size_t Next = 0;
  double LastTime = 0;
};

PVDWriter::PVDWriter(const std::string& path)
  : I(new Internal)
{
  I->Collection = fs::path(path);
  I->Stem = I->Collection.stem().string();
  if (I->Stem.empty())
  {
    throw Error("Cannot write a PVD collection to " + path + ": the file name is empty.");
  }
  std::error_code ec;
  if (fs::is_directory(I->Collection, ec))
  {
    throw Error("Cannot write " + path + ": it is a folder.");
  }
  // Everything is written beside the target and swapped in at the end, so
  // that an earlier decode stays whole through any failure or interruption
  // and no frame of an earlier, longer decode is left beside the new ones.
  const std::string stem = I->Stem;
  I->Staging = std::make_unique<StagingFolder>(I->Collection.parent_path() / stem,
    [stem](const std::string& name) { return isFrameFileName(name, stem); });
  I->Xml << "<?xml version=\"1.0\"?>\n"
         << "<VTKFile type=\"Collection\" version=\"0.1\">\n"
         << "  <Collection>\n";
}

PVDWriter::~PVDWriter() = default;

void PVDWriter::add(const Sequence& seq)
{
  if (seq.times.size() != seq.numFrames)
  {
    throw Error("The sequence has " + std::to_string(seq.numFrames) + " frames but " +
      std::to_string(seq.times.size()) + " time values.");
  }
  const DatasetFactory factory(seq);
  const char* ext = seq.kind == DatasetKind::PolyData ? ".vtp" : ".vtu";
  for (std::size_t t = 0; t < seq.numFrames; ++t, ++I->Next)
  {
    throwIfInterrupted();
    char number[32];
    std::snprintf(number, sizeof(number), "_%06zu", I->Next);
    const std::string name = I->Stem + number + ext;
    writeDataset(factory.Frame(t), I->Staging->folder() / name, (fs::path(I->Stem) / name).string());
    I->Xml << "    <DataSet timestep=\"" << formatExactly(seq.times[t]) << "\" part=\"0\" file=\""
           << xmlEscape((fs::path(I->Stem) / name).generic_string()) << "\"/>\n";
  }
}

void PVDWriter::add(const std::vector<Sequence>& parts)
{
  if (parts.size() == 1)
  {
    add(parts[0]);
    return;
  }
  std::vector<DatasetFactory> factories;
  for (const Sequence& p : parts)
  {
    if (p.numFrames != parts[0].numFrames || p.times != parts[0].times)
      throw Error("The pieces of a partitioned collection must have the same time steps.");
    factories.emplace_back(p);
  }
  for (std::size_t t = 0; t < parts[0].numFrames; ++t, ++I->Next)
  {
    for (std::size_t k = 0; k < parts.size(); ++k)
    {
      throwIfInterrupted();
      char number[48];
      std::snprintf(number, sizeof(number), "_%06zu_p%zu", I->Next, k);
      const std::string name = I->Stem + number + (parts[k].kind == DatasetKind::PolyData ? ".vtp" : ".vtu");
      writeDataset(factories[k].Frame(t), I->Staging->folder() / name, (fs::path(I->Stem) / name).string());
      I->Xml << "    <DataSet timestep=\"" << formatExactly(parts[k].times[t]) << "\" part=\"" << k
             << "\" file=\"" << xmlEscape((fs::path(I->Stem) / name).generic_string()) << "\"/>\n";
    }
  }
}

void PVDWriter::commit()
{
  I->Xml << "  </Collection>\n"
         << "</VTKFile>\n";
  writeTextFile(I->Staging->stageFile(I->Collection), I->Xml.str());
  I->Staging->commit();
}

void writePVD(const Sequence& seq, const std::string& path)
{
  PVDWriter writer(path);
  writer.add(seq);
  writer.commit();
}

} // namespace twc
