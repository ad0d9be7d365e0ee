#!/usr/bin/python3
"""The Python package: `import twc` from Debian's /usr/bin/python3 (vtkmodules),
with PYTHONPATH=<build>/lib/python3.11/dist-packages, and a write/read round trip.

    /usr/bin/python3 test_python_package.py --twc bin/twc --examples Data --work WORKDIR
"""
import argparse
import os
import subprocess
import sys

import twc
from paraview.modules.vtkPVVTKExtensionsIOCore import vtkPVDReader
from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as SDDP


def main():
    parser = argparse.ArgumentParser()
    for option in ("--twc", "--examples", "--work"):
        parser.add_argument(option, required=True)
    args = parser.parse_args()
    os.makedirs(args.work, exist_ok=True)
    failures = []

    def check(condition, message):
        print(("ok      " if condition else "FAILED  ") + message)
        if not condition:
            failures.append(message)

    for name in ("vtkTWCReader", "vtkTWCWriter", "vtkTemporalWaveletFilter",
                 "vtkTemporalWaveletQuantizer", "vtkTemporalErrorFilter"):
        check(hasattr(twc, name), "twc.%s is there" % name)

    pvd = os.path.join(args.examples, "beam.pvd")  # float64 hexahedra with arrays
    original = vtkPVDReader()
    original.SetFileName(pvd)
    writer = twc.vtkTWCWriter()
    writer.SetInputConnection(original.GetOutputPort())
    mine = os.path.join(args.work, "beam_python.twc")
    writer.SetFileName(mine)
    # The arrays are stored losslessly, so a rate target would be mostly theirs.
    writer.SetTargetMode(twc.vtkTWCWriter.TARGET_KG_ERROR)
    writer.SetKGError(0.5)
    check(writer.Write() == 1, "vtkTWCWriter wrote %s (%.4f bpvf)" % (mine, writer.GetWrittenRate()))
    cli = os.path.join(args.work, "beam_cli.twc")
    subprocess.run([args.twc, "encode", pvd, "-o", cli, "--kg-error", "0.5"], check=True,
                   stdout=subprocess.DEVNULL)
    with open(mine, "rb") as a, open(cli, "rb") as b:
        check(a.read() == b.read(), "the same bytes as twc encode --kg-error 0.5")

    reader = twc.vtkTWCReader()
    check(twc.vtkTWCReader.CanReadFile(mine) == 1, "CanReadFile knows a .twc")
    check(twc.vtkTWCReader.CanReadFile(pvd) == 0, "CanReadFile refuses a .pvd")
    reader.SetFileName(mine)
    reader.UpdateInformation()
    original.UpdateInformation()
    times = reader.GetOutputInformation(0).Get(SDDP.TIME_STEPS())
    check(times == original.GetOutputInformation(0).Get(SDDP.TIME_STEPS()),
          "the original's %d time values" % len(times))
    reader.UpdateTimeStep(times[40])
    original.UpdateTimeStep(times[40])
    out, ref = reader.GetOutputDataObject(0), original.GetOutputDataObject(0)
    check(out.GetClassName() == "vtkUnstructuredGrid", "an unstructured grid")
    check(out.GetNumberOfCells() == ref.GetNumberOfCells(), "%d cells" % out.GetNumberOfCells())
    for data, label in ((out.GetPointData(), "point"), (out.GetCellData(), "cell")):
        source = ref.GetPointData() if label == "point" else ref.GetCellData()
        for i in range(source.GetNumberOfArrays()):
            name = source.GetArrayName(i)
            a, b = data.GetArray(name), source.GetArray(name)
            same = a is not None and a.GetNumberOfTuples() == b.GetNumberOfTuples() and all(
                a.GetTuple(t) == b.GetTuple(t) for t in range(b.GetNumberOfTuples()))
            check(same, "%s array %s kept exactly at step 40" % (label, name))
    # A file written with renumbered points: flagged, and not compared point by point.
    renumbered = os.path.join(args.work, "wave_renumbered.twc")
    wave = os.path.join(args.examples, "wave.pvd")
    subprocess.run([args.twc, "encode", wave, "-o", renumbered, "--rate", "2", "--renumber"],
                   check=True, stdout=subprocess.DEVNULL)
    from vtkmodules.vtkCommonCore import vtkCommand
    messages = []
    reader = twc.vtkTWCReader()
    reader.SetFileName(renumbered)
    reader.AddObserver(vtkCommand.WarningEvent, lambda o, e: messages.append("warning"))
    reader.Update()
    flag = reader.GetOutputDataObject(0).GetFieldData().GetArray("TWCRenumbered")
    check(flag is not None and flag.GetValue(0) == 1 and messages == ["warning"],
          "a renumbered file is flagged (TWCRenumbered) and the reader warns")
    wave_reader = vtkPVDReader()
    wave_reader.SetFileName(wave)
    error = twc.vtkTemporalErrorFilter()
    error.SetInputConnection(reader.GetOutputPort())
    error.SetReferenceConnection(wave_reader.GetOutputPort())
    errors = []
    error.AddObserver(vtkCommand.ErrorEvent, lambda o, e: errors.append(e))
    error.GetExecutive().AddObserver(vtkCommand.ErrorEvent, lambda o, e: None)
    error.Update()
    check(len(errors) == 1, "the error filter refuses to compare it point by point")

    if failures:
        print("%d check(s) failed" % len(failures))
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
