"""Run by mpi_test.py under `mpirun -np 2 pvbatch`: the plugin in a parallel
batch session. Opens a .twc and the original PVD, applies forward -> inverse
-> Temporal Error and Process Ids, and prints one RESULT line (rank 0).

    pvbatch mpi_script.py PLUGIN FILE.twc ORIGINAL.pvd [pieces]

With `pieces` (a file of spatial pieces, twc encode --pieces): the reader
alone, each rank decoding its share, and the points each rank holds.

    pvbatch mpi_script.py PLUGIN FILE.twc ORIGINAL.pvd save OUT.pvd

With `save`: the file as the ranks decode it, saved by ParaView's parallel
XML writer (one .pvtu a time step, each rank's share a piece, with the
reader's global ids) and listed in OUT.pvd, for `twc compare` to merge.
"""
import os
import json
import sys

from paraview import servermanager
from paraview.simple import LoadPlugin, OpenDataFile, ProcessIdScalars

plugin, twc_file, pvd = sys.argv[1:4]
LoadPlugin(plugin, ns=globals())  # defines TemporalWaveletTransform, TemporalError...
pm = servermanager.vtkProcessModule.GetProcessModule()
reader = OpenDataFile(twc_file)
if sys.argv[4:5] == ["save"]:
    from paraview.simple import CreateWriter, Delete
    out = sys.argv[5]
    stem = os.path.splitext(out)[0]
    times = reader.TimestepValues
    reader.UpdatePipeline(times[0])
    polydata = reader.GetDataInformation().GetDataSetTypeAsString() == "vtkPolyData"
    ext = ".pvtp" if polydata else ".pvtu"
    for k, t in enumerate(times):
        writer = CreateWriter("%s_%d%s" % (stem, k, ext), reader)
        writer.UpdatePipeline(t)
        Delete(writer)
    with open(out, "w") as f:
        f.write('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n<Collection>\n')
        for k, t in enumerate(times):
            f.write('<DataSet timestep="%r" part="0" file="%s_%d%s"/>\n' % (t, os.path.basename(stem), k, ext))
        f.write("</Collection>\n</VTKFile>\n")
    print("RESULT " + json.dumps({"ranks": pm.GetNumberOfLocalPartitions(), "time_steps": len(times)}))
elif sys.argv[4:] == ["pieces"]:
    ranks = ProcessIdScalars(Input=reader)
    ranks.UpdatePipeline(reader.TimestepValues[7])
    info = ranks.GetDataInformation()
    reader.UpdatePropertyInformation()
    print("RESULT " + json.dumps({
        "ranks": pm.GetNumberOfLocalPartitions(),
        "points": info.GetNumberOfPoints(),
        "cells": info.GetNumberOfCells(),
        "process_id_range": list(ranks.PointData["ProcessId"].GetRange()),
        "time_steps": len(reader.TimestepValues),
    }))
else:
    original = OpenDataFile(pvd)
    forward = TemporalWaveletTransform(Input=reader)
    inverse = TemporalWaveletTransform(Input=forward, Direction="Inverse")
    error = TemporalError(Input=inverse, Reference=original)
    ranks = ProcessIdScalars(Input=error)
    ranks.UpdatePipeline(reader.TimestepValues[7])
    info = ranks.GetDataInformation()
    kg = servermanager.Fetch(error).GetFieldData().GetArray("KGError").GetValue(0)
    print("RESULT " + json.dumps({
        "ranks": pm.GetNumberOfLocalPartitions(),
        "points": info.GetNumberOfPoints(),
        "process_id_range": list(ranks.PointData["ProcessId"].GetRange()),
        "time_steps": len(reader.TimestepValues),
        "kg_error": kg,
    }))
