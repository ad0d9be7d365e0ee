"""pvpython test of lossy fields through ParaView (issue 9) on real solver output
(CalculiX plate: points = X + U, U and S time-varying):

    pvpython --force-offscreen-rendering test_fields.py --plugin TWCPlugin.so
        --twc bin/twc --shared ../shared/data --work WORKDIR

1. SaveData(.twc) with "Field Bounds per Array" (U within rel 1e-3) and "Field
   Bound" (the others, S, within abs 0.5), gathered and streamed: `twc info`
   reports both arrays lossy with those bounds (U's equal to 1e-3 of each
   component's range), the file far below the exact one, and U carrying the
   points (points_from);
2. OpenDataFile of it: the arrays with their names, types and components, every
   value of every step within its bound of the original .vtu's; Temporal Error
   against the original gives each array's largest error per component (the
   file's, as `twc info` reports it) and RMS error;
3. a bound that is not one gives an error in words and no file.
Exit code 77 (skipped) when the shared data is absent.
"""
import argparse
import json
import os
import subprocess
import sys

from paraview.simple import Delete, LoadPlugin, OpenDataFile, SaveData, UpdatePipeline
from paraview import servermanager
from vtkmodules.util.numpy_support import vtk_to_numpy
import numpy as np

SKIP = 77
FAILURES = []


def check(ok, what):
    print(("ok      " if ok else "FAILED  ") + what)
    if not ok:
        FAILURES.append(what)


def arrays_over_time(proxy, times, names):
    """{name: (T, tuples, components) float64} of the point data at each time."""
    out = {n: [] for n in names}
    types = {}
    for t in times:
        proxy.UpdatePipeline(t)
        data = servermanager.Fetch(proxy)
        for n in names:
            a = data.GetPointData().GetArray(n)
            types[n] = (a.GetDataType(), a.GetNumberOfComponents()) if a is not None else None
            if a is None:
                out[n].append(None)
                continue
            x = vtk_to_numpy(a).astype(np.float64)
            out[n].append(x.reshape(len(x), -1))
    return out, types


def main():
    parser = argparse.ArgumentParser()
    for option in ("--plugin", "--twc", "--shared", "--work"):
        parser.add_argument(option, required=True)
    args = parser.parse_args()
    source = os.path.join(args.shared, "sim-calculix-plate-dynamic", "plate.pvd")
    if not os.path.exists(source):
        print("SKIP: %s is absent (../shared/data)" % source)
        return SKIP
    os.makedirs(args.work, exist_ok=True)
    LoadPlugin(args.plugin, ns=globals())
    original = OpenDataFile(source)
    original.UpdatePipelineInformation()
    times = list(original.TimestepValues)
    reference, reference_types = arrays_over_time(original, times, ["U", "S"])
    ranges = {n: np.max([x.max(axis=0) for x in reference[n]], axis=0) -
              np.min([x.min(axis=0) for x in reference[n]], axis=0) for n in reference}

    exact = os.path.join(args.work, "exact.twc")
    subprocess.run([args.twc, "encode", source, "-o", exact, "--kg-error", "0.5"], check=True,
                   capture_output=True)
    exact_bytes = os.path.getsize(exact)
    for streaming in ("Never", "Always"):
        out = os.path.join(args.work, "plate_%s.twc" % streaming)
        if os.path.exists(out):
            os.remove(out)
        SaveData(out, proxy=original, Target="KG error", KGError=0.5, SegmentLength=32,
                 Streaming=streaming, FieldBoundsperArray=["U", "rel:1e-3"], FieldBound="abs:0.5")
        info = json.loads(subprocess.run([args.twc, "info", out, "--json"], check=True,
                                         capture_output=True, text=True).stdout)
        coding = {a["name"]: a for a in info["arrays"]}
        check(coding["U"]["coding"] == "lossy" and coding["S"]["coding"] == "lossy",
              "%s: U and S lossy (%s, %s)" % (streaming, coding["U"]["coding"], coding["S"]["coding"]))
        if streaming == "Never":
            # The whole range: U's bounds are 1e-3 of it, and U carries the points.
            check(np.allclose(coding["U"]["bound"], 1e-3 * ranges["U"], rtol=1e-6),
                  "%s: U bounds %s = 1e-3 x its range %s" % (streaming, coding["U"]["bound"], ranges["U"]))
            check(info["points_from"] == "U", "%s: the points are rebuilt from U (%s)"
                  % (streaming, info["points_from"]))
        else:
            # Each segment's range: within the whole one, so the bound holds.
            check(np.all(np.array(coding["U"]["bound"]) <= 1e-3 * ranges["U"] * (1 + 1e-6)),
                  "%s: U bounds %s within 1e-3 x its range" % (streaming, coding["U"]["bound"]))
        check(coding["S"]["bound"] == [0.5] * 6, "%s: S bounds %s" % (streaming, coding["S"]["bound"]))
        size = os.path.getsize(out)
        check(size * 10 < exact_bytes, "%s: %d bytes, a tenth of the exact file's %d at most"
              % (streaming, size, exact_bytes))

        decoded = OpenDataFile(out)
        decoded.UpdatePipelineInformation()
        check(list(decoded.TimestepValues) == times, "%s: the reader gives the %d time values"
              % (streaming, len(times)))
        values, types = arrays_over_time(decoded, times, ["U", "S"])
        check(types == reference_types, "%s: names, types and components %s (the original's %s)"
              % (streaming, types, reference_types))
        for name in ("U", "S"):
            err = np.max([np.abs(d - r).max(axis=0) for d, r in zip(values[name], reference[name])], axis=0)
            bound = np.array(coding[name]["bound"])
            check(np.all(err <= bound), "%s: %s max error %s within %s" % (streaming, name, err, bound))
        # Temporal Error: each array's largest error per component, the file's.
        error = TemporalError(Input=decoded, Reference=original)
        error.UpdatePipeline(times[0])
        fd = servermanager.Fetch(error).GetFieldData()
        for name in ("U", "S"):
            a, r = fd.GetArray(name + " MaxError"), fd.GetArray(name + " RMSError")
            got = [a.GetComponent(0, c) for c in range(a.GetNumberOfComponents())] if a else None
            check(got is not None and np.allclose(got, coding[name]["max_error"], rtol=1e-6),
                  "%s: Temporal Error's %s MaxError %s = twc info's %s"
                  % (streaming, name, got, coding[name]["max_error"]))
            rms = [r.GetComponent(0, c) for c in range(r.GetNumberOfComponents())] if r else []
            check(len(rms) == len(got or []) and all(0 < x < y for x, y in zip(rms, got)),
                  "%s: %s RMSError %s below the largest" % (streaming, name, rms))
        Delete(error)
        Delete(decoded)

    bad = os.path.join(args.work, "bad.twc")
    if os.path.exists(bad):
        os.remove(bad)
    try:
        SaveData(bad, proxy=original, Target="KG error", FieldBound="relative 1e-3")
    except Exception as e:  # pvpython may raise or only print the error
        print("SaveData raised: %s" % e)
    check(not os.path.exists(bad), "a bound that is not one writes no file")

    if FAILURES:
        print("%d check(s) failed" % len(FAILURES))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
