// SPDX-License-Identifier: BSD-3-Clause
// Composite datasets (multiblock, partitioned dataset collections) as one
// point set and a block table, and back: the one conversion the command line,
// the filters, the writer and the reader share (declared in twcVTKSequence.h).
#include "twcVTKSequence.h"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkCompositeDataSet.h>
#include <vtkDataArray.h>
#include <vtkDataSet.h>
#include <vtkDataSetAttributes.h>
#include <vtkFieldData.h>
#include <vtkIdList.h>
#include <vtkIdTypeArray.h>
#include <vtkInformation.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkMultiPieceDataSet.h>
#include <vtkNew.h>
#include <vtkPartitionedDataSet.h>
#include <vtkPartitionedDataSetCollection.h>
#include <vtkPointData.h>
#include <vtkPointSet.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>

#include <algorithm>
#include <functional>
#include <map>
#include <tuple>
#include <utility>

namespace twc
{
namespace
{

struct Leaf
{
  vtkDataObject* Data = nullptr;
  Block Info;
};

std::string nameOf(vtkInformation* meta)
{
  if (meta && meta->Has(vtkCompositeDataSet::NAME()))
  {
    const char* name = meta->Get(vtkCompositeDataSet::NAME());
    return name ? name : "";
  }
  return "";
}

/// The leaves of `node` in VTK's traversal order, with their paths and
/// flat indices (preorder over every node, the root 0, empty slots counted).
void collectLeaves(vtkDataObject* node, std::vector<std::string>& path, std::uint32_t& flat,
  std::vector<Leaf>& out)
{
  const auto visit = [&](vtkDataObject* child, const std::string& name, std::uint32_t piece) {
    const std::uint32_t index = ++flat;
    if (!child)
      return;
    if (piece == Block::NoPiece)
      path.push_back(name);
    if (vtkCompositeDataSet::SafeDownCast(child))
    {
      collectLeaves(child, path, flat, out);
    }
    else
    {
      Leaf leaf;
      leaf.Data = child;
      leaf.Info.path = path;
      leaf.Info.piece = piece;
      leaf.Info.flatIndex = index;
      out.push_back(std::move(leaf));
    }
    if (piece == Block::NoPiece)
      path.pop_back();
  };
  if (auto* mb = vtkMultiBlockDataSet::SafeDownCast(node))
  {
    for (unsigned i = 0; i < mb->GetNumberOfBlocks(); ++i)
      visit(mb->GetBlock(i), nameOf(mb->HasMetaData(i) ? mb->GetMetaData(i) : nullptr), Block::NoPiece);
  }
  else if (auto* pdc = vtkPartitionedDataSetCollection::SafeDownCast(node))
  {
    for (unsigned i = 0; i < pdc->GetNumberOfPartitionedDataSets(); ++i)
    {
      // A partitioned dataset is one named node whose partitions are pieces.
      const std::uint32_t index = ++flat;
      (void)index;
      vtkPartitionedDataSet* pd = pdc->GetPartitionedDataSet(i);
      if (!pd)
        continue;
      path.push_back(nameOf(pdc->HasMetaData(i) ? pdc->GetMetaData(i) : nullptr));
      for (unsigned j = 0; j < pd->GetNumberOfPartitions(); ++j)
        visit(pd->GetPartition(j), "", j);
      path.pop_back();
    }
  }
  else if (auto* pd = vtkPartitionedDataSet::SafeDownCast(node)) // and vtkMultiPieceDataSet
  {
    for (unsigned j = 0; j < pd->GetNumberOfPartitions(); ++j)
      visit(pd->GetPartition(j), "", j);
  }
}

/// The cells of a point set: types and, per cell, its point ids.
void cellsOf(vtkPointSet* data, std::vector<std::uint8_t>& types, std::vector<vtkIdType>& offsets,
  std::vector<vtkIdType>& ids)
{
  vtkNew<vtkIdList> cell;
  const vtkIdType n = data->GetNumberOfCells();
  for (vtkIdType c = 0; c < n; ++c)
  {
    types.push_back(static_cast<std::uint8_t>(data->GetCellType(c)));
    data->GetCellPoints(c, cell);
    ids.insert(ids.end(), cell->begin(), cell->end());
    offsets.push_back(static_cast<vtkIdType>(ids.size()));
  }
}

vtkSmartPointer<vtkCellArray> cellArray(const std::vector<vtkIdType>& offsets, const std::vector<vtkIdType>& ids)
{
  vtkNew<vtkIdTypeArray> o, c;
  o->SetNumberOfValues(static_cast<vtkIdType>(offsets.size()));
  std::copy(offsets.begin(), offsets.end(), o->GetPointer(0));
  c->SetNumberOfValues(static_cast<vtkIdType>(ids.size()));
  std::copy(ids.begin(), ids.end(), c->GetPointer(0));
  auto cells = vtkSmartPointer<vtkCellArray>::New();
  cells->SetData(o, c);
  return cells;
}

/// A dataset of `kind` holding these cells (polydata: split into verts,
/// lines, polys and strips, in that order, which they must already follow).
vtkSmartPointer<vtkPointSet> datasetWithCells(DatasetKind kind, const std::vector<std::uint8_t>& types,
  const std::vector<vtkIdType>& offsets, const std::vector<vtkIdType>& ids, const std::string& where)
{
  if (kind == DatasetKind::UnstructuredGrid)
  {
    auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
    vtkNew<vtkUnsignedCharArray> t;
    t->SetNumberOfValues(static_cast<vtkIdType>(types.size()));
    std::copy(types.begin(), types.end(), t->GetPointer(0));
    grid->SetCells(t, cellArray(offsets, ids));
    return grid;
  }
  std::vector<vtkIdType> o[4], c[4];
  for (auto& v : o)
    v.push_back(0);
  int last = 0;
  for (std::size_t k = 0; k < types.size(); ++k)
  {
    const int cat = polyDataBucket(types[k]);
    if (cat < last)
      throw Error(where + ": cell " + std::to_string(k) + " (VTK type " + std::to_string(types[k]) +
        ") cannot be held by polydata in this order.");
    last = cat;
    c[cat].insert(c[cat].end(), ids.begin() + offsets[k], ids.begin() + offsets[k + 1]);
    o[cat].push_back(static_cast<vtkIdType>(c[cat].size()));
  }
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  poly->SetVerts(cellArray(o[0], c[0]));
  poly->SetLines(cellArray(o[1], c[1]));
  poly->SetPolys(cellArray(o[2], c[2]));
  poly->SetStrips(cellArray(o[3], c[3]));
  return poly;
}

bool carried(vtkAbstractArray* a)
{
  auto* d = vtkDataArray::SafeDownCast(a);
  return d && d->GetName() && DataArray::valueSize(d->GetDataType()) != 0;
}

/// What fixes an array across the blocks: name, association, type, components.
struct ArrayKey
{
  std::uint8_t association;
  std::string name;
  bool operator<(const ArrayKey& o) const
  {
    return std::tie(association, name) < std::tie(o.association, o.name);
  }
};

std::string kindText(vtkDataObject* d)
{
  return d ? d->GetClassName() : "empty slot";
}

} // namespace

vtkSmartPointer<vtkPointSet> flattenDataObject(
  vtkDataObject* data, std::vector<Block>& blocks, const std::string& where)
{
  blocks.clear();
  if (!data)
    throw Error(where + " is missing.");
  if (auto* pointSet = vtkPointSet::SafeDownCast(data))
    return pointSet;
  if (!vtkCompositeDataSet::SafeDownCast(data))
  {
    throw Error(where + " is a " + data->GetClassName() +
      ", which TWC cannot code: it takes polydata, unstructured grids (and other point sets) and "
      "multiblock or partitioned collections of them.");
  }
  std::vector<Leaf> leaves;
  std::vector<std::string> path;
  std::uint32_t flat = 0;
  collectLeaves(data, path, flat, leaves);
  if (leaves.empty())
    throw Error(where + " is a " + std::string(data->GetClassName()) + " without any block.");

  // The leaves' cells, and the kind of the joined point set: polydata if
  // every leaf is and their cells in a row keep polydata's order.
  std::vector<std::uint8_t> types;
  std::vector<vtkIdType> offsets{ 0 }, ids;
  bool allPoly = true, doubles = false;
  int category = 0;
  std::size_t points = 0;
  for (Leaf& leaf : leaves)
  {
    auto* ps = vtkPointSet::SafeDownCast(leaf.Data);
    if (!ps)
    {
      const std::string why = vtkDataSet::SafeDownCast(leaf.Data)
        ? ", whose points lie on an implicit grid and cannot move (Clean to Grid turns it into an "
          "unstructured grid)"
        : ", which has no points";
      throw Error(where + ": the block " + leaf.Info.label() + " is a " + kindText(leaf.Data) + why +
        "; TWC takes polydata, unstructured grids (and other point sets) and multiblock or "
        "partitioned collections of them.");
    }
    const bool poly = vtkPolyData::SafeDownCast(ps) != nullptr;
    leaf.Info.kind = poly ? DatasetKind::PolyData : DatasetKind::UnstructuredGrid;
    allPoly = allPoly && poly;
    leaf.Info.firstPoint = points;
    leaf.Info.numPoints = static_cast<std::size_t>(ps->GetNumberOfPoints());
    leaf.Info.firstCell = types.size();
    const std::size_t before = ids.size();
    cellsOf(ps, types, offsets, ids);
    leaf.Info.numCells = types.size() - leaf.Info.firstCell;
    for (std::size_t i = before; i < ids.size(); ++i)
      ids[i] += static_cast<vtkIdType>(points);
    for (std::size_t c = leaf.Info.firstCell; c < types.size(); ++c)
    {
      if (types[c] == VTK_POLYHEDRON)
        throw Error(where + ": cell " + std::to_string(c - leaf.Info.firstCell) + " of the block " +
          leaf.Info.label() + " is a polyhedron; polyhedral cells are not supported yet.");
      const int cat = polyDataBucket(types[c]);
      allPoly = allPoly && cat >= category;
      category = std::max(category, cat);
    }
    points += leaf.Info.numPoints;
    if (ps->GetPoints() && ps->GetPoints()->GetDataType() != VTK_FLOAT)
      doubles = true;
  }
  vtkSmartPointer<vtkPointSet> out = datasetWithCells(
    allPoly ? DatasetKind::PolyData : DatasetKind::UnstructuredGrid, types, offsets, ids, where);

  vtkNew<vtkPoints> coordinates;
  coordinates->SetDataType(doubles ? VTK_DOUBLE : VTK_FLOAT);
  coordinates->SetNumberOfPoints(static_cast<vtkIdType>(points));
  for (const Leaf& leaf : leaves)
  {
    auto* ps = vtkPointSet::SafeDownCast(leaf.Data);
    if (leaf.Info.numPoints > 0)
      coordinates->GetData()->InsertTuples(static_cast<vtkIdType>(leaf.Info.firstPoint),
        static_cast<vtkIdType>(leaf.Info.numPoints), 0, ps->GetPoints()->GetData());
  }
  out->SetPoints(coordinates);

  // The arrays, matched across the blocks; zeros where a block has none.
  for (int assoc = 0; assoc < 2; ++assoc)
  {
    std::map<ArrayKey, vtkSmartPointer<vtkDataArray>> joined;
    std::vector<vtkDataArray*> order;
    std::string globalIds;
    const std::size_t total = assoc == 0 ? points : types.size();
    vtkFieldData* target = assoc == 0 ? static_cast<vtkFieldData*>(out->GetPointData())
                                      : static_cast<vtkFieldData*>(out->GetCellData());
    for (Leaf& leaf : leaves)
    {
      auto* ps = vtkPointSet::SafeDownCast(leaf.Data);
      vtkDataSetAttributes* attributes = assoc == 0
        ? static_cast<vtkDataSetAttributes*>(ps->GetPointData())
        : static_cast<vtkDataSetAttributes*>(ps->GetCellData());
      const std::size_t first = assoc == 0 ? leaf.Info.firstPoint : leaf.Info.firstCell;
      const std::size_t count = assoc == 0 ? leaf.Info.numPoints : leaf.Info.numCells;
      vtkDataArray* ids = attributes->GetGlobalIds();
      for (int i = 0; i < attributes->GetNumberOfArrays(); ++i)
      {
        vtkAbstractArray* a = attributes->GetAbstractArray(i);
        if (!carried(a))
          continue;
        auto* d = vtkDataArray::SafeDownCast(a);
        const ArrayKey key{ static_cast<std::uint8_t>(assoc), d->GetName() };
        auto found = joined.find(key);
        if (found == joined.end())
        {
          vtkSmartPointer<vtkDataArray> j;
          j.TakeReference(vtkDataArray::CreateDataArray(d->GetDataType()));
          j->SetName(d->GetName());
          j->SetNumberOfComponents(d->GetNumberOfComponents());
          j->SetNumberOfTuples(static_cast<vtkIdType>(total));
          j->Fill(0);
          found = joined.emplace(key, j).first;
          order.push_back(j);
        }
        vtkDataArray* j = found->second;
        if (j->GetDataType() != d->GetDataType() || j->GetNumberOfComponents() != d->GetNumberOfComponents())
        {
          throw Error(where + ": the " + (assoc == 0 ? "point" : "cell") + " array '" + d->GetName() +
            "' of the block " + leaf.Info.label() + " has another type or number of components than "
            "in an earlier block; TWC matches the blocks' arrays by name.");
        }
        if (d->GetNumberOfTuples() != static_cast<vtkIdType>(count))
          throw Error(where + ": the " + std::string(assoc == 0 ? "point" : "cell") + " array '" +
            d->GetName() + "' of the block " + leaf.Info.label() + " has the wrong number of tuples.");
        if (count > 0)
          j->InsertTuples(static_cast<vtkIdType>(first), static_cast<vtkIdType>(count), 0, d);
        const bool isIds = d == ids;
        if (isIds && globalIds.empty())
          globalIds = d->GetName();
        leaf.Info.arrays.push_back(Block::Array{ d->GetName(), static_cast<std::uint8_t>(assoc), isIds });
      }
    }
    for (vtkDataArray* j : order)
      target->AddArray(j);
    if (!globalIds.empty())
      (assoc == 0 ? static_cast<vtkDataSetAttributes*>(out->GetPointData())
                  : static_cast<vtkDataSetAttributes*>(out->GetCellData()))
        ->SetActiveGlobalIds(globalIds.c_str());
  }
  // Field data: the root's, then what the first blocks add (the filters'
  // own records travel there).
  out->GetFieldData()->ShallowCopy(data->GetFieldData());
  for (const Leaf& leaf : leaves)
  {
    vtkFieldData* fd = leaf.Data->GetFieldData();
    for (int i = 0; fd && i < fd->GetNumberOfArrays(); ++i)
    {
      vtkAbstractArray* a = fd->GetAbstractArray(i);
      if (a && a->GetName() && !out->GetFieldData()->GetAbstractArray(a->GetName()))
        out->GetFieldData()->AddArray(a);
    }
  }
  for (Leaf& leaf : leaves)
    blocks.push_back(std::move(leaf.Info));
  return out;
}

// --- Back ---------------------------------------------------------------------

struct BlockSplitter::Internal
{
  std::vector<Block> Blocks;
  /// The cells of each block, made once per cell object of the joined frames.
  std::vector<vtkSmartPointer<vtkPointSet>> Cells;
  /// The joined cell objects they were made from, held so that their
  /// addresses are not reused by others while compared.
  std::vector<vtkSmartPointer<vtkObject>> CellsOf;
};

BlockSplitter::BlockSplitter(std::vector<Block> blocks)
  : I(new Internal)
{
  I->Blocks = std::move(blocks);
}

BlockSplitter::~BlockSplitter() = default;

const std::vector<Block>& BlockSplitter::blocks() const
{
  return I->Blocks;
}

std::vector<vtkSmartPointer<vtkPointSet>> BlockSplitter::split(vtkPointSet* flat)
{
  const std::vector<Block>& blocks = I->Blocks;
  std::vector<vtkObject*> cellObjects;
  if (auto* g = vtkUnstructuredGrid::SafeDownCast(flat))
    cellObjects = { g->GetCells() };
  else if (auto* p = vtkPolyData::SafeDownCast(flat))
    cellObjects = { p->GetVerts(), p->GetLines(), p->GetPolys(), p->GetStrips() };
  bool same = !cellObjects.empty() && cellObjects.size() == I->CellsOf.size();
  for (std::size_t i = 0; same && i < cellObjects.size(); ++i)
    same = cellObjects[i] == I->CellsOf[i].Get();
  if (!same)
  {
    // The blocks' cells, shared by every frame whose joined cells are the same objects.
    std::vector<std::uint8_t> types;
    std::vector<vtkIdType> offsets{ 0 }, ids;
    cellsOf(flat, types, offsets, ids);
    const std::size_t points = static_cast<std::size_t>(flat->GetNumberOfPoints());
    if (!blocks.empty() && (blocks.back().firstPoint + blocks.back().numPoints != points ||
                             blocks.back().firstCell + blocks.back().numCells != types.size()))
    {
      throw Error("The data has " + std::to_string(points) + " points and " +
        std::to_string(types.size()) + " cells, which its block table does not describe.");
    }
    I->Cells.clear();
    for (const Block& b : blocks)
    {
      std::vector<std::uint8_t> t(types.begin() + b.firstCell, types.begin() + b.firstCell + b.numCells);
      std::vector<vtkIdType> o{ 0 }, c;
      for (std::size_t k = b.firstCell; k < b.firstCell + b.numCells; ++k)
      {
        for (vtkIdType i = offsets[k]; i < offsets[k + 1]; ++i)
        {
          const vtkIdType id = ids[i] - static_cast<vtkIdType>(b.firstPoint);
          if (id < 0 || id >= static_cast<vtkIdType>(b.numPoints))
            throw Error("A cell of the block " + b.label() + " uses a point of another block.");
          c.push_back(id);
        }
        o.push_back(static_cast<vtkIdType>(c.size()));
      }
      I->Cells.push_back(datasetWithCells(b.kind, t, o, c, "The block " + b.label()));
    }
    I->CellsOf.assign(cellObjects.begin(), cellObjects.end());
  }

  // Arrays that no block lists were added after the split (a filter's
  // results): every block gets them.
  std::map<ArrayKey, bool> listed;
  for (const Block& b : blocks)
    for (const Block::Array& a : b.arrays)
      listed[ArrayKey{ a.association, a.name }] = true;

  std::vector<vtkSmartPointer<vtkPointSet>> out;
  for (std::size_t k = 0; k < blocks.size(); ++k)
  {
    const Block& b = blocks[k];
    vtkSmartPointer<vtkPointSet> leaf;
    leaf.TakeReference(I->Cells[k]->NewInstance());
    leaf->ShallowCopy(I->Cells[k]); // the cells, shared
    vtkNew<vtkPoints> points;
    points->SetDataType(flat->GetPoints() ? flat->GetPoints()->GetDataType() : VTK_FLOAT);
    points->SetNumberOfPoints(static_cast<vtkIdType>(b.numPoints));
    if (b.numPoints > 0)
      points->GetData()->InsertTuples(0, static_cast<vtkIdType>(b.numPoints),
        static_cast<vtkIdType>(b.firstPoint), flat->GetPoints()->GetData());
    leaf->SetPoints(points);
    for (int assoc = 0; assoc < 2; ++assoc)
    {
      vtkDataSetAttributes* src = assoc == 0 ? static_cast<vtkDataSetAttributes*>(flat->GetPointData())
                                             : static_cast<vtkDataSetAttributes*>(flat->GetCellData());
      vtkDataSetAttributes* dst = assoc == 0 ? static_cast<vtkDataSetAttributes*>(leaf->GetPointData())
                                             : static_cast<vtkDataSetAttributes*>(leaf->GetCellData());
      const std::size_t first = assoc == 0 ? b.firstPoint : b.firstCell;
      const std::size_t count = assoc == 0 ? b.numPoints : b.numCells;
      for (int i = 0; i < src->GetNumberOfArrays(); ++i)
      {
        auto* a = vtkDataArray::SafeDownCast(src->GetAbstractArray(i));
        if (!a || !a->GetName())
          continue;
        const auto mine = std::find_if(b.arrays.begin(), b.arrays.end(), [&](const Block::Array& x) {
          return x.association == assoc && x.name == a->GetName();
        });
        if (mine == b.arrays.end() && listed.count(ArrayKey{ static_cast<std::uint8_t>(assoc), a->GetName() }))
          continue; // zeros that stood in for an array this block has not
        vtkSmartPointer<vtkDataArray> part;
        part.TakeReference(a->NewInstance());
        part->SetName(a->GetName());
        part->SetNumberOfComponents(a->GetNumberOfComponents());
        part->SetNumberOfTuples(static_cast<vtkIdType>(count));
        if (count > 0)
          part->InsertTuples(0, static_cast<vtkIdType>(count), static_cast<vtkIdType>(first), a);
        dst->AddArray(part);
        if (mine != b.arrays.end() && mine->globalIds)
          dst->SetGlobalIds(part);
      }
    }
    out.push_back(leaf);
  }
  return out;
}

namespace
{
/// Puts the leaves into a structure copied from the input, by flat index.
void fillLeaves(vtkDataObject* node, std::uint32_t& flat,
  const std::map<std::uint32_t, vtkDataObject*>& byIndex)
{
  const auto take = [&](vtkDataObject* child, const std::function<void(vtkDataObject*)>& set) {
    const std::uint32_t index = ++flat;
    if (vtkCompositeDataSet::SafeDownCast(child))
    {
      fillLeaves(child, flat, byIndex);
      return;
    }
    const auto found = byIndex.find(index);
    if (found != byIndex.end())
      set(found->second);
  };
  if (auto* mb = vtkMultiBlockDataSet::SafeDownCast(node))
  {
    for (unsigned i = 0; i < mb->GetNumberOfBlocks(); ++i)
      take(mb->GetBlock(i), [&](vtkDataObject* d) { mb->SetBlock(i, d); });
  }
  else if (auto* pdc = vtkPartitionedDataSetCollection::SafeDownCast(node))
  {
    for (unsigned i = 0; i < pdc->GetNumberOfPartitionedDataSets(); ++i)
    {
      ++flat;
      vtkPartitionedDataSet* pd = pdc->GetPartitionedDataSet(i);
      for (unsigned j = 0; pd && j < pd->GetNumberOfPartitions(); ++j)
        take(pd->GetPartition(j), [&](vtkDataObject* d) { pd->SetPartition(j, d); });
    }
  }
  else if (auto* pd = vtkPartitionedDataSet::SafeDownCast(node))
  {
    for (unsigned j = 0; j < pd->GetNumberOfPartitions(); ++j)
      take(pd->GetPartition(j), [&](vtkDataObject* d) { pd->SetPartition(j, d); });
  }
}
} // namespace

vtkSmartPointer<vtkDataObject> assembleBlocks(const std::vector<vtkSmartPointer<vtkPointSet>>& leaves,
  const std::vector<Block>& blocks, vtkDataObject* structure)
{
  if (leaves.size() != blocks.size())
    throw Error("There are " + std::to_string(leaves.size()) + " datasets for " +
      std::to_string(blocks.size()) + " blocks.");
  if (auto* composite = vtkCompositeDataSet::SafeDownCast(structure))
  {
    vtkSmartPointer<vtkCompositeDataSet> out;
    out.TakeReference(composite->NewInstance());
    out->CopyStructure(composite);
    std::map<std::uint32_t, vtkDataObject*> byIndex;
    for (std::size_t k = 0; k < blocks.size(); ++k)
      byIndex[blocks[k].flatIndex] = leaves[k];
    std::uint32_t flat = 0;
    fillLeaves(out, flat, byIndex);
    return out;
  }
  // A new multiblock from the paths: a level per name, a partition in a
  // multipiece dataset named as its partitioned dataset was.
  auto root = vtkSmartPointer<vtkMultiBlockDataSet>::New();
  const auto setName = [](vtkMultiBlockDataSet* parent, unsigned i, const std::string& name) {
    if (!name.empty())
      parent->GetMetaData(i)->Set(vtkCompositeDataSet::NAME(), name.c_str());
  };
  for (std::size_t k = 0; k < blocks.size(); ++k)
  {
    const Block& b = blocks[k];
    vtkMultiBlockDataSet* parent = root;
    const std::size_t levels = b.path.empty() ? 0 : b.path.size() - 1;
    for (std::size_t d = 0; d < levels; ++d)
    {
      // The level continues the last child when it has the same name.
      const unsigned n = parent->GetNumberOfBlocks();
      auto* last = n > 0 ? vtkMultiBlockDataSet::SafeDownCast(parent->GetBlock(n - 1)) : nullptr;
      if (!last || nameOf(parent->GetMetaData(n - 1)) != b.path[d])
      {
        vtkNew<vtkMultiBlockDataSet> level;
        parent->SetBlock(n, level);
        setName(parent, n, b.path[d]);
        last = level;
      }
      parent = last;
    }
    const std::string own = b.path.empty() ? "" : b.path.back();
    const unsigned n = parent->GetNumberOfBlocks();
    if (b.piece == Block::NoPiece)
    {
      parent->SetBlock(n, leaves[k]);
      setName(parent, n, own);
      continue;
    }
    auto* pieces = n > 0 ? vtkMultiPieceDataSet::SafeDownCast(parent->GetBlock(n - 1)) : nullptr;
    if (!pieces || nameOf(parent->GetMetaData(n - 1)) != own ||
      (pieces->GetNumberOfPieces() > b.piece && pieces->GetPiece(b.piece)))
    {
      vtkNew<vtkMultiPieceDataSet> group;
      parent->SetBlock(n, group);
      setName(parent, n, own);
      pieces = group;
    }
    pieces->SetPiece(b.piece, leaves[k]);
  }
  return root;
}

Sequence fromVTKDataObjects(const std::vector<vtkDataObject*>& frames, const std::vector<double>& times)
{
  std::vector<vtkSmartPointer<vtkPointSet>> flats;
  std::vector<vtkPointSet*> pointers;
  std::vector<Block> first, blocks;
  for (std::size_t k = 0; k < frames.size(); ++k)
  {
    const std::string where = "Frame " + std::to_string(k);
    flats.push_back(flattenDataObject(frames[k], k == 0 ? first : blocks, where));
    pointers.push_back(flats.back());
    if (k > 0 && blocks != first)
      throw Error(where + " has other blocks (or blocks with other points, cells or arrays) than "
        "frame 0; TWC needs the same points and cells at every time step.");
  }
  Sequence seq = fromVTKDatasets(pointers, times);
  seq.blocks = std::move(first);
  return seq;
}

std::vector<vtkSmartPointer<vtkDataObject>> toVTKDataObjects(const Sequence& seq)
{
  std::vector<vtkSmartPointer<vtkPointSet>> flats = toVTKDatasets(seq);
  std::vector<vtkSmartPointer<vtkDataObject>> out;
  if (seq.blocks.empty())
  {
    out.assign(flats.begin(), flats.end());
    return out;
  }
  validateBlocks(seq.blocks, seq.numPoints, seq.cells);
  BlockSplitter splitter(seq.blocks);
  for (vtkPointSet* flat : flats)
    out.push_back(assembleBlocks(splitter.split(flat), seq.blocks));
  return out;
}

} // namespace twc
