"""Run by mpi_test.py under `mpirun -np K pvbatch`: SaveData of a partitioned
series (each rank reads its pieces) to .twc, every rank writing its piece,
and one RESULT line (rank 0) with what the writer reports.

    pvbatch mpi_write_script.py PLUGIN IN.pvd OUT.twc RATE

It also runs Temporal Wavelet Transform -> Temporal Wavelet Quantizer at the
same rate on the ranks' pieces and reports the quantizer's rate and KG error
(TWCRate, TWCKGError: the whole dataset's, one lambda for all ranks).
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
forward = TemporalWaveletTransform(Input=source)
quantized = TemporalWaveletQuantizer(Input=forward, Rate=float(rate))
quantized.UpdatePipeline(source.TimestepValues[0])
fields = servermanager.Fetch(quantized).GetFieldData()
inverse = TemporalWaveletTransform(Input=quantized, Direction="Inverse")
error = TemporalError(Input=inverse, Reference=source)
error.UpdatePipeline(source.TimestepValues[0])
print("RESULT " + json.dumps({
    "quantizer_rate": fields.GetArray("TWCRate").GetValue(0),
    "quantizer_kg_error": fields.GetArray("TWCKGError").GetValue(0),
    "quantized_error": servermanager.Fetch(error).GetFieldData().GetArray("KGError").GetValue(0),
    "ranks": pm.GetNumberOfLocalPartitions(),
    "bytes": writer.GetPropertyValue("FileBytes"),
    "rate": writer.GetPropertyValue("BitsPerVertexPerFrame"),
    "kg_error": writer.GetPropertyValue("WrittenKGError"),
    "pieces": writer.GetPropertyValue("WrittenPieces"),
}))
