"""Run by mpi_test.py under `mpirun -np K pvbatch`: SaveData of a partitioned
series (each rank reads its pieces) to .twc, every rank writing its piece,
and one RESULT line (rank 0) with what the writer reports.

    pvbatch mpi_write_script.py PLUGIN IN.pvd OUT.twc RATE
"""
import json
import sys

from paraview import servermanager
from paraview.simple import CreateWriter, LoadPlugin, OpenDataFile

plugin, pvd, out, rate = sys.argv[1:5]
LoadPlugin(plugin, ns=globals())
pm = servermanager.vtkProcessModule.GetProcessModule()
source = OpenDataFile(pvd)
writer = CreateWriter(out, source, Target="Rate", Rate=float(rate))
writer.UpdatePipeline()
writer.UpdatePropertyInformation()
print("RESULT " + json.dumps({
    "ranks": pm.GetNumberOfLocalPartitions(),
    "bytes": writer.GetPropertyValue("FileBytes"),
    "rate": writer.GetPropertyValue("BitsPerVertexPerFrame"),
    "kg_error": writer.GetPropertyValue("WrittenKGError"),
    "pieces": writer.GetPropertyValue("WrittenPieces"),
}))
