"""Run by mpi_composite_test.py under `mpirun -np K pvbatch`: a composite
dataset (Exodus through ParaView's IOSS reader) spread over the ranks by
Redistribute DataSet, as a parallel user has it, saved to .twc (each rank
codes its own piece of every block), and the file read back. One RESULT line.

    pvbatch mpi_composite_script.py PLUGIN write IN.e OUT.twc KG
    pvbatch mpi_composite_script.py PLUGIN read FILE.twc [IN.e]

`write`: the writer's report (pieces, rate, KG error over the ranks).
`read`: every time step read; the points, cells and blocks over the ranks, the
ranks that hold points; with IN.e (on as many ranks as wrote the file) also
Temporal Error of the file against the same redistributed input, each rank
comparing the piece it wrote.
"""
import json
import sys

from paraview import servermanager
from paraview.simple import CreateWriter, LoadPlugin, OpenDataFile, ProcessIdScalars, RedistributeDataSet

plugin, mode = sys.argv[1:3]
LoadPlugin(plugin, ns=globals())
pm = servermanager.vtkProcessModule.GetProcessModule()


def distributed(path):
    reader = OpenDataFile(path)
    return reader, RedistributeDataSet(Input=reader)


if mode == "write":
    (reader, source), out, kg = distributed(sys.argv[3]), sys.argv[4], float(sys.argv[5])
    ranks = ProcessIdScalars(Input=source)
    ranks.UpdatePipeline(reader.TimestepValues[0])
    writer = CreateWriter(out, source, Target="KG error", KGError=kg)
    writer.UpdatePipeline()
    writer.UpdatePropertyInformation()
    info = source.GetDataInformation()
    print("RESULT " + json.dumps({
        "ranks": pm.GetNumberOfLocalPartitions(),
        "input_points": info.GetNumberOfPoints(),
        "input_cells": info.GetNumberOfCells(),
        "input_process_id_range": list(ranks.PointData["ProcessId"].GetRange()),
        "pieces": writer.GetPropertyValue("WrittenPieces"),
        "rate": writer.GetPropertyValue("BitsPerVertexPerFrame"),
        "kg_error": writer.GetPropertyValue("WrittenKGError"),
    }))
else:
    reader = OpenDataFile(sys.argv[3])
    times = list(reader.TimestepValues)
    ranks = ProcessIdScalars(Input=reader)
    for t in times:
        ranks.UpdatePipeline(t)
    info = ranks.GetDataInformation()
    result = {
        "ranks": pm.GetNumberOfLocalPartitions(),
        "time_steps": len(times),
        "points": info.GetNumberOfPoints(),
        "cells": info.GetNumberOfCells(),
        "class": info.DataInformation.GetCompositeDataClassName(),
        "leaves": info.DataInformation.GetNumberOfDataSets(),
        "process_id_range": list(ranks.PointData["ProcessId"].GetRange()),
    }
    if len(sys.argv) > 4:
        error = TemporalError(Input=reader, Reference=distributed(sys.argv[4])[1])
        error.UpdatePipeline(times[0])
        result["kg_error"] = servermanager.Fetch(error).GetFieldData().GetArray("KGError").GetValue(0)
    print("RESULT " + json.dumps(result))
