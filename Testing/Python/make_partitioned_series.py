"""Writes a partitioned series from a PVD, as a parallel solver leaves its
output: a .pvtu per time step (its pieces zlib-compressed when the source is) whose P pieces (.vtu) split the cells in P runs
of their order, the same at every step, each point and cell carrying its
index in the original as VTK's GlobalIds. A .pvd lists the .pvtu files.

    python3 make_partitioned_series.py IN.pvd OUT.pvd P

Plain VTK (python3-paraview's vtkmodules): runs under /usr/bin/python3 and pvpython.
"""
import os
import sys
import xml.etree.ElementTree as ET

import numpy
from vtkmodules.util.numpy_support import ID_TYPE_CODE as ID_TYPE, numpy_to_vtkIdTypeArray
from vtkmodules.vtkCommonCore import vtkIdList
from vtkmodules.vtkFiltersCore import vtkExtractCells
from vtkmodules.vtkIOXML import vtkXMLGenericDataObjectReader, vtkXMLUnstructuredGridWriter


def main():
    src, out_pvd, parts = sys.argv[1], sys.argv[2], int(sys.argv[3])
    folder = os.path.splitext(out_pvd)[0]
    os.makedirs(folder, exist_ok=True)
    entries = []
    steps = [(float(e.get("timestep")), e.get("file")) for e in ET.parse(src).getroot().iter("DataSet")]
    for k, (t, name) in enumerate(sorted(steps)):
        path = os.path.join(os.path.dirname(src), name)
        # The pieces are stored as the source is: zlib-compressed only when it is,
        # so that reading them costs what reading the original does.
        with open(path, "rb") as f:
            compressed = b"compressor=" in f.read(512)
        reader = vtkXMLGenericDataObjectReader()
        reader.SetFileName(path)
        reader.Update()
        data = reader.GetOutput()
        for attributes, n in ((data.GetPointData(), data.GetNumberOfPoints()),
                              (data.GetCellData(), data.GetNumberOfCells())):
            ids = numpy_to_vtkIdTypeArray(numpy.arange(n, dtype=ID_TYPE), deep=1)
            ids.SetName("GlobalIds")
            attributes.SetGlobalIds(ids)
        C = data.GetNumberOfCells()
        pieces = []
        for p in range(parts):
            cells = vtkIdList()
            for c in range(p * C // parts, (p + 1) * C // parts):
                cells.InsertNextId(c)
            extract = vtkExtractCells()
            extract.SetInputData(data)
            extract.SetCellList(cells)
            extract.Update()
            piece = extract.GetOutput()
            piece.GetCellData().RemoveArray("vtkOriginalCellIds")
            name = "s%04d_p%d.vtu" % (k, p)
            writer = vtkXMLUnstructuredGridWriter()
            writer.EncodeAppendedDataOff()  # raw bytes, as ParaView's writers leave them
            if not compressed:
                writer.SetCompressorTypeToNone()
            writer.SetInputData(piece)
            writer.SetFileName(os.path.join(folder, name))
            writer.Write()
            pieces.append(name)
        # The step's pieces in a .pvtu, as a parallel solver or ParaView writes them.
        pvtu = "%s/s%04d.pvtu" % (os.path.basename(folder), k)
        scalar = "Float64" if data.GetPoints().GetDataType() == 11 else "Float32"
        with open(os.path.join(os.path.dirname(out_pvd), pvtu), "w") as f:
            f.write('<?xml version="1.0"?>\n<VTKFile type="PUnstructuredGrid" version="1.0" '
                    'byte_order="LittleEndian" header_type="UInt64">\n<PUnstructuredGrid GhostLevel="0">\n'
                    '<PPointData GlobalIds="GlobalIds"><PDataArray type="Int64" IdType="1" Name="GlobalIds"/>'
                    '</PPointData>\n'
                    '<PCellData GlobalIds="GlobalIds"><PDataArray type="Int64" IdType="1" Name="GlobalIds"/>'
                    '</PCellData>\n'
                    '<PPoints><PDataArray type="%s" Name="Points" NumberOfComponents="3"/></PPoints>\n%s\n'
                    '</PUnstructuredGrid>\n</VTKFile>\n'
                    % (scalar, "\n".join('<Piece Source="%s"/>' % q for q in pieces)))
        entries.append('<DataSet timestep="%r" file="%s"/>' % (t, pvtu))
    with open(out_pvd, "w") as f:
        f.write('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n<Collection>\n%s\n'
                '</Collection>\n</VTKFile>\n' % "\n".join(entries))


if __name__ == "__main__":
    main()
