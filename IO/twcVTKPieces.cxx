// SPDX-License-Identifier: BSD-3-Clause
#include "twcVTKPieces.h"

#include "twcVTKErrorCapture.h"
#include "twcVTKSequence.h"

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkExecutive.h>
#include <vtkInformation.h>
#include <vtkInformationDoubleVectorKey.h>
#include <vtkNew.h>
#include <vtkPVDReader.h>
#include <vtkPointData.h>
#include <vtkPointSet.h>
#include <vtkSmartPointer.h>
#include <vtkStreamingDemandDrivenPipeline.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>

#include <filesystem>
#include <cstring>

namespace fs = std::filesystem;

namespace twc
{

namespace
{

/// The root element of an XML file, or null.
vtkSmartPointer<vtkXMLDataParser> parse(const std::string& file)
{
  auto parser = vtkSmartPointer<vtkXMLDataParser>::New();
  parser->SetFileName(file.c_str());
  if (!parser->Parse() || !parser->GetRootElement())
    return nullptr;
  return parser;
}

} // namespace

std::vector<std::uint64_t> globalIdsOf(vtkDataArray* a, long long n)
{
  std::vector<std::uint64_t> ids;
  if (!a || a->GetNumberOfComponents() != 1 || a->GetNumberOfTuples() != n)
    return ids;
  ids.reserve(static_cast<std::size_t>(n));
  for (vtkIdType i = 0; i < n; ++i)
  {
    const double v = a->GetTuple1(i);
    if (!(v >= 0))
      return {};
    ids.push_back(static_cast<std::uint64_t>(v));
  }
  return ids;
}

std::size_t partitionedPieces(const std::string& input)
{
  std::string ext = fs::path(input).extension().string();
  for (char& c : ext)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".pvd" || !fs::is_regular_file(input))
    return 1;
  const auto collection = parse(input);
  vtkXMLDataElement* list = collection ? collection->GetRootElement()->FindNestedElementWithName("Collection") : nullptr;
  if (!list)
    return 1;
  // The first time step's file, and the pieces it lists.
  for (int i = 0; i < list->GetNumberOfNestedElements(); ++i)
  {
    vtkXMLDataElement* e = list->GetNestedElement(i);
    const char* name = e->GetAttribute("file");
    if (std::strcmp(e->GetName(), "DataSet") != 0 || !name)
      continue;
    if (e->GetAttribute("part") && std::strcmp(e->GetAttribute("part"), "0") != 0)
      return 1; // several parts a step: read as blocks, as before
    fs::path file(name);
    if (!file.is_absolute())
      file = fs::path(input).parent_path() / file;
    std::string fext = file.extension().string();
    for (char& c : fext)
      c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (fext != ".pvtu" && fext != ".pvtp")
      return 1;
    const auto step = parse(file.string());
    vtkXMLDataElement* grid = step ? step->GetRootElement()->GetNestedElement(0) : nullptr;
    if (!grid)
      return 1;
    std::size_t pieces = 0;
    for (int k = 0; k < grid->GetNumberOfNestedElements(); ++k)
      pieces += std::strcmp(grid->GetNestedElement(k)->GetName(), "Piece") == 0 ? 1 : 0;
    return std::max<std::size_t>(pieces, 1);
  }
  return 1;
}

std::vector<GivenPiece> readPartitioned(const std::string& input, std::size_t pieces)
{
  vtkNew<vtkPVDReader> reader;
  reader->SetFileName(input.c_str());
  {
    ErrorCapture errors(reader);
    if (!reader->GetExecutive()->UpdateInformation() || errors.HasErrors())
      throw Error("Cannot read " + input + errors.Details() + ".");
  }
  vtkInformation* info = reader->GetOutputInformation(0);
  vtkInformationDoubleVectorKey* key = vtkStreamingDemandDrivenPipeline::TIME_STEPS();
  std::vector<double> times;
  if (info->Has(key))
    times.assign(info->Get(key), info->Get(key) + info->Length(key));
  if (times.empty())
    times.push_back(0.0);
  std::vector<GivenPiece> out;
  for (std::size_t p = 0; p < pieces; ++p)
  {
    // What rank p of a run of `pieces` ranks reads: its piece of every step.
    std::vector<vtkSmartPointer<vtkPointSet>> frames;
    for (std::size_t k = 0; k < times.size(); ++k)
    {
      ErrorCapture errors(reader);
      if (!reader->UpdateTimeStep(times[k], static_cast<int>(p), static_cast<int>(pieces), 0) ||
        errors.HasErrors())
      {
        throw Error("Cannot read piece " + std::to_string(p) + " of " + input + " at time " +
          std::to_string(times[k]) + errors.Details() + ".");
      }
      auto* data = vtkPointSet::SafeDownCast(reader->GetOutputDataObject(0));
      if (!data || data->GetNumberOfPoints() == 0)
      {
        throw Error("Piece " + std::to_string(p) + " of " + input + " has no points at time " +
          std::to_string(times[k]) + ": read it with --pieces 1 to append its pieces.");
      }
      vtkSmartPointer<vtkPointSet> copy;
      copy.TakeReference(data->NewInstance());
      copy->DeepCopy(data);
      frames.push_back(copy);
    }
    std::vector<vtkPointSet*> raw;
    for (const auto& f : frames)
      raw.push_back(f);
    GivenPiece piece;
    piece.sequence = fromVTKDatasets(raw, times);
    piece.pointIds = globalIdsOf(raw[0]->GetPointData()->GetGlobalIds(), raw[0]->GetNumberOfPoints());
    piece.cellIds = globalIdsOf(raw[0]->GetCellData()->GetGlobalIds(), raw[0]->GetNumberOfCells());
    out.push_back(std::move(piece));
  }
  return out;
}

} // namespace twc
