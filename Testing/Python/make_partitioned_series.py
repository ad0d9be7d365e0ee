"""Writes a partitioned series from a PVD, as a parallel solver leaves its
output: a .pvtu per time step whose P pieces (.vtu) split the cells in P runs
of their order, the same at every step, each point and cell carrying its
index in the original as VTK's GlobalIds. A .pvd lists the .pvtu files.

    pvpython make_partitioned_series.py IN.pvd OUT.pvd P
"""
import os, sys
from vtkmodules.vtkCommonCore import vtkIdList, vtkIdTypeArray
from vtkmodules.vtkFiltersCore import vtkExtractCells
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridWriter
from paraview.simple import OpenDataFile
from paraview import servermanager

src, out_pvd, parts = sys.argv[1], sys.argv[2], int(sys.argv[3])
reader = OpenDataFile(src)
folder = os.path.splitext(out_pvd)[0]
os.makedirs(folder, exist_ok=True)
entries = []
for k, t in enumerate(reader.TimestepValues):
    reader.UpdatePipeline(t)
    data = servermanager.Fetch(reader)
    for assoc, n in ((data.GetPointData(), data.GetNumberOfPoints()), (data.GetCellData(), data.GetNumberOfCells())):
        ids = vtkIdTypeArray()
        ids.SetName("GlobalIds")
        ids.SetNumberOfTuples(n)
        for i in range(n):
            ids.SetValue(i, i)
        assoc.SetGlobalIds(ids)
    C = data.GetNumberOfCells()
    pieces = []
    for p in range(parts):
        cells = vtkIdList()
        for c in range(p * C // parts, (p + 1) * C // parts):
            cells.InsertNextId(c)
        ex = vtkExtractCells()
        ex.SetInputData(data)
        ex.SetCellList(cells)
        ex.Update()
        ex.GetOutput().GetCellData().RemoveArray("vtkOriginalCellIds")
        name = "%s/s%04d_p%d.vtu" % (os.path.basename(folder), k, p)
        w = vtkXMLUnstructuredGridWriter()
        w.SetInputData(ex.GetOutput())
        w.SetFileName(os.path.join(os.path.dirname(out_pvd), name))
        w.Write()
        pieces.append(os.path.basename(name))
    # The step's pieces in a .pvtu, as a parallel solver or ParaView writes them.
    pvtu = "%s/s%04d.pvtu" % (os.path.basename(folder), k)
    scalar = "Float64" if data.GetPoints().GetDataType() == 11 else "Float32"
    with open(os.path.join(os.path.dirname(out_pvd), pvtu), "w") as f:
        f.write('<?xml version="1.0"?>\n<VTKFile type="PUnstructuredGrid" version="1.0" '
                'byte_order="LittleEndian" header_type="UInt64">\n<PUnstructuredGrid GhostLevel="0">\n'
                '<PPointData GlobalIds="GlobalIds"><PDataArray type="Int64" IdType="1" Name="GlobalIds"/></PPointData>\n'
                '<PCellData GlobalIds="GlobalIds"><PDataArray type="Int64" IdType="1" Name="GlobalIds"/></PCellData>\n'
                '<PPoints><PDataArray type="%s" Name="Points" NumberOfComponents="3"/></PPoints>\n%s\n'
                '</PUnstructuredGrid>\n</VTKFile>\n' % (scalar, "\n".join('<Piece Source="%s"/>' % q for q in pieces)))
    entries.append('<DataSet timestep="%r" file="%s"/>' % (t, pvtu))
with open(out_pvd, "w") as f:
    f.write('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n<Collection>\n%s\n</Collection>\n</VTKFile>\n'
            % "\n".join(entries))
