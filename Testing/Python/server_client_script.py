"""Run by server_test.py in pvpython: the client of a `pvserver` of 2 MPI
ranks. Connects, loads the plugin on the server, and drives the reader, the
filters and the writer there; prints progress lines, then one RESULT line.

    pvpython server_client_script.py --port P --plugin TWCPlugin.so
        --pieced PIECED.twc --fine FINE.twc --original wave.pvd --saved SAVED.twc

PIECED is `twc encode --pieces 4` of the original at 2 bpvf, FINE the same
with --max-error 1e-6 (the same 4 pieces: the partition depends on frame 0's
mesh only), both read on the server's 2 ranks, 2 pieces each. Paths are
those of the server (the same machine).

The lines "PHASE mismatched-reference" and "PHASE end" enclose the one step
where errors are expected: Temporal Error against the original .pvd, which
the server reads on rank 0 only (see server_test.py).
"""
import argparse
import json
import sys
import time

from paraview import servermanager
from paraview.simple import (Connect, CreateWriter, Disconnect, LoadPlugin, OpenDataFile,
                             ProcessIdScalars)


def say(*words):
    print(*words, flush=True)  # stderr (VTK's messages) goes to the same pipe


def kg_of(error_filter, time_value):
    """KGError after UpdatePipeline: rank 0's copy (Fetch) and the range over
    the ranks (data information); None where the filter gave no output."""
    error_filter.UpdatePipeline(time_value)
    fetched = servermanager.Fetch(error_filter)
    array = fetched.GetFieldData().GetArray("KGError") if fetched else None
    largest = fetched.GetFieldData().GetArray("MaxError") if fetched else None
    info = error_filter.FieldData["KGError"] if "KGError" in error_filter.FieldData.keys() else None
    return {
        "fetched": array.GetValue(0) if array else None,
        "max_error": largest.GetValue(0) if largest else None,
        "range_over_ranks": list(info.GetRange()) if info else None,
        "points_fetched": fetched.GetNumberOfPoints() if fetched else None,
    }


def main():
    parser = argparse.ArgumentParser()
    for option in ("--port", "--plugin", "--pieced", "--fine", "--original", "--saved"):
        parser.add_argument(option, required=True)
    parser.add_argument("--host", default="localhost")
    args = parser.parse_args()
    result = {}
    clock = time.time()

    connection = Connect(args.host, int(args.port))
    result["connected"] = connection is not None and servermanager.ActiveConnection is not None
    result["data_partitions"] = servermanager.ActiveConnection.GetNumberOfDataPartitions()
    # The server side only: the proxies' XML comes to the client's session
    # with it, so no local load is needed.
    LoadPlugin(args.plugin, remote=True, ns=globals())
    result["proxies"] = [name for name in ("TWCReader", "TWCWriter", "TemporalError",
                                           "TemporalWaveletTransform") if name in globals()]
    say("connected, plugin loaded on the server (%.2f s)" % (time.time() - clock))

    reader = OpenDataFile(args.pieced)
    reader.UpdatePropertyInformation()
    times = list(reader.TimestepValues)
    result["reader"] = reader.GetXMLName()
    result["time_steps"] = len(times)
    result["file_pieces"] = reader.GetPropertyValue("NumberOfFilePieces")

    # Three time steps through Process Ids: the points and cells over the
    # ranks, and which ranks hold points.
    ranks = ProcessIdScalars(Input=reader)
    result["steps"] = []
    for k in (0, len(times) // 2, len(times) - 1):
        ranks.UpdatePipeline(times[k])
        info = ranks.GetDataInformation()
        result["steps"].append({
            "index": k,
            "time": times[k],
            "points": info.GetNumberOfPoints(),
            "cells": info.GetNumberOfCells(),
            "process_id_range": list(ranks.PointData["ProcessId"].GetRange()),
            "bounds": list(info.GetBounds()),
        })
    result["t_steps"] = time.time() - clock
    say("3 time steps read (%.2f s)" % result["t_steps"])
    probe = times[7]

    # Pairings whose inputs are distributed alike (the same points on the
    # same rank, in the same order).
    again = OpenDataFile(args.pieced)
    result["kg_same_file_twice"] = kg_of(TemporalError(Input=reader, Reference=again), probe)
    forward = TemporalWaveletTransform(Input=reader)
    inverse = TemporalWaveletTransform(Input=forward, Direction="Inverse")
    result["kg_forward_inverse"] = kg_of(TemporalError(Input=inverse, Reference=reader), probe)
    fine = OpenDataFile(args.fine)
    result["kg_against_fine"] = kg_of(TemporalError(Input=reader, Reference=fine), probe)
    result["t_errors"] = time.time() - clock
    say("Temporal Error of 3 pairings (%.2f s)" % result["t_errors"])

    # The writer on both ranks, one file; read back on the server and
    # compared with what it was written from.
    start = time.time()
    writer = CreateWriter(args.saved, reader, Target="Rate", Rate=2.0)
    writer.UpdatePipeline()
    writer.UpdatePropertyInformation()
    result["write_seconds"] = time.time() - start
    result["writer"] = {name: writer.GetPropertyValue(name) for name in (
        "FileBytes", "BitsPerVertexPerFrame", "WrittenKGError", "WrittenMaxError", "WrittenPieces")}
    saved = OpenDataFile(args.saved)
    saved.UpdatePropertyInformation()
    result["saved_file_pieces"] = saved.GetPropertyValue("NumberOfFilePieces")
    result["saved_time_steps"] = len(saved.TimestepValues)
    saved_ranks = ProcessIdScalars(Input=saved)
    saved_ranks.UpdatePipeline(probe)
    result["saved_points"] = saved_ranks.GetDataInformation().GetNumberOfPoints()
    result["saved_process_id_range"] = list(saved_ranks.PointData["ProcessId"].GetRange())
    result["kg_saved_against_reader"] = kg_of(TemporalError(Input=saved, Reference=reader), probe)
    say("written and read back (%.2f s)" % (time.time() - clock))

    # The original .pvd as the reference: the PVD reader puts every point on
    # rank 0 while the .twc's pieces are on both ranks, so the filter cannot
    # pair the points; it is expected to say so and give no KGError.
    original = OpenDataFile(args.original)
    original_ranks = ProcessIdScalars(Input=original)
    original_ranks.UpdatePipeline(probe)
    result["original_points"] = original_ranks.GetDataInformation().GetNumberOfPoints()
    result["original_process_id_range"] = list(original_ranks.PointData["ProcessId"].GetRange())
    say("PHASE mismatched-reference")
    result["kg_against_original"] = kg_of(TemporalError(Input=reader, Reference=original), probe)
    say("PHASE end")

    # The session still answers after that failure.
    ranks.UpdatePipeline(times[-1])
    result["points_after_failure"] = ranks.GetDataInformation().GetNumberOfPoints()
    result["client_seconds"] = time.time() - clock
    say("RESULT " + json.dumps(result))
    Disconnect()
    return 0


if __name__ == "__main__":
    sys.exit(main())
