"""Composite inputs through the plugin and the command line (issue 9, items 1 and 2).

    pvpython --force-offscreen-rendering test_composite.py --plugin TWCPlugin.so
        --twc bin/twc --python3 /usr/bin/python3 --npz2pvd Testing/tools/npz_to_series.py
        --shared ../shared/data --work WORKDIR

The inputs: mug.e (2 element blocks) through ParaView's IOSS reader (the
default for .e in 5.11: a partitioned dataset collection) and its Exodus II
reader (a multiblock), CesiumMan.glb with its animation (a multiblock of the
glTF scene), and Group Datasets of the COW series (cow.npz as a PVD). Each
goes through Temporal Wavelet Transform, the Quantizer (KG 1 %), the inverse
transform and Temporal Error against the input, and through SaveData (KG
1 %) and the TWC reader; checked: no error, the output of the input's type,
the block structure back from the file (names, count, points and cells per
block, as the input has them), and the KG error of every block below a bound.

mug.e also: `twc encode mug.e` and SaveData of the IOSS reader give the same
bytes (sha256), `twc compare` prints the same figures for both files, and
Temporal Error gives twc compare's KG error; the decoded file saved back to
.e with ParaView's Exodus writer reopens with its 21 time steps (the Exodus
II reader: every point and cell of the blocks; the IOSS reader: what it gives
for the original mug.e saved back the same way, without TWC). And an image
and a table get an error in words from every filter.

Skipped (exit code 77) when ../shared/data is absent.
"""
import argparse
import hashlib
import os
import re
import subprocess
import sys

FAILURES = []


def check(condition, what):
    print(("ok      " if condition else "FAILED  ") + what, flush=True)
    if not condition:
        FAILURES.append(what)


def leaves(data):
    """(path, class, points, cells) of every leaf, in VTK's traversal order:
    the names of the levels down to the leaf (a partition: its partitioned
    dataset's name and its index)."""
    from vtkmodules.vtkCommonDataModel import (vtkCompositeDataSet, vtkMultiBlockDataSet,
                                               vtkPartitionedDataSet,
                                               vtkPartitionedDataSetCollection)
    out = []

    def name(meta):
        return meta.Get(vtkCompositeDataSet.NAME()) if meta and meta.Has(
            vtkCompositeDataSet.NAME()) else ""

    def visit(node, path):
        if isinstance(node, vtkMultiBlockDataSet):
            for i in range(node.GetNumberOfBlocks()):
                child = node.GetBlock(i)
                if child is not None:
                    visit(child, path + [name(node.GetMetaData(i) if node.HasMetaData(i)
                                              else None)])
        elif isinstance(node, vtkPartitionedDataSetCollection):
            for i in range(node.GetNumberOfPartitionedDataSets()):
                pd = node.GetPartitionedDataSet(i)
                meta = node.GetMetaData(i) if node.HasMetaData(i) else None
                for j in range(pd.GetNumberOfPartitions() if pd else 0):
                    if pd.GetPartition(j) is not None:
                        visit(pd.GetPartition(j), path + [name(meta), "[%d]" % j])
        elif isinstance(node, vtkPartitionedDataSet):  # and vtkMultiPieceDataSet
            for j in range(node.GetNumberOfPartitions()):
                if node.GetPartition(j) is not None:
                    visit(node.GetPartition(j), path + ["[%d]" % j])
        else:
            out.append(("/".join(p for p in path if p), node.GetClassName(),
                        node.GetNumberOfPoints(), node.GetNumberOfCells()))
    visit(data, [])
    return out


def output(proxy, t):
    proxy.UpdatePipeline(t)
    return proxy.GetClientSideObject().GetOutputDataObject(0)


def twc(args, *command):
    result = subprocess.run([args.twc] + list(command), capture_output=True, text=True)
    if result.returncode != 0:
        print(result.stdout, result.stderr)
    return result


def run_input(simple, args, name, build, kg_bound):
    print("--- %s" % name, flush=True)
    errors = args.errors
    del errors[:]
    src = build()
    src.UpdatePipelineInformation()
    from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as sddp
    steps = src.GetClientSideObject().GetOutputInformation(0).Get(sddp.TIME_STEPS())
    times = list(steps) if steps else [0.0]
    t = times[len(times) // 2]
    original = output(src, t)
    kind = original.GetClassName()
    blocks = leaves(original)
    points = sum(b[2] for b in blocks)
    print("        %s: %d blocks, %d points, %d time steps" % (kind, len(blocks), points,
                                                             len(times)))
    forward = simple.TemporalWaveletTransform(Input=src)
    quantized = simple.TemporalWaveletQuantizer(Input=forward, Target="KG error", KGError=1.0,
                                                DataArrays="None")
    inverse = simple.TemporalWaveletTransform(Input=quantized, Direction="Inverse")
    error = simple.TemporalError(Input=inverse, Reference=src)
    for label, proxy in (("Transform", forward), ("Quantizer", quantized),
                         ("Transform (Inverse)", inverse), ("Temporal Error", error)):
        data = output(proxy, t)
        got = leaves(data)
        check(data.GetClassName() == kind and [b[1:] for b in got] == [b[1:] for b in blocks],
              "%s: %s %s gives a %s of the same %d blocks (%s)" % (
                  name, label, kind, data.GetClassName(), len(got),
                  ", ".join("%s %d/%d" % (b[0], b[2], b[3]) for b in got)))
    fd = output(error, t).GetFieldData()
    kgs = fd.GetArray("BlockKGError")
    names = fd.GetAbstractArray("BlockNames")
    check(kgs is not None and kgs.GetNumberOfTuples() == len(blocks),
          "%s: Temporal Error gives a KG error for each of the %d blocks" % (name, len(blocks)))
    if kgs is not None:
        per = [(names.GetValue(i), kgs.GetValue(i)) for i in range(kgs.GetNumberOfTuples())]
        print("        chain KG per block: %s, whole %.4g %%" % (
            ", ".join("%s %.4g %%" % p for p in per), fd.GetArray("KGError").GetValue(0)))
        # The quantizer aims at 1 % over the whole: no block far above it.
        check(all(kg < 3.0 for n, kg in per if n), "%s: every block's KG error of the chain "
              "at KG 1 %% is below 3 %%" % name)

    path = os.path.join(args.work, name + ".twc")
    if os.path.exists(path):
        os.remove(path)
    simple.SaveData(path, proxy=src, Target="KG error", KGError=1.0)
    check(os.path.exists(path), "%s: SaveData wrote %s (%d bytes)" % (
        name, os.path.basename(path), os.path.getsize(path) if os.path.exists(path) else 0))
    reader = simple.OpenDataFile(path)
    reader.UpdatePipelineInformation()
    check(len(reader.TimestepValues or [0]) == len(times),
          "%s: the file has the %d time steps" % (name, len(times)))
    decoded = output(reader, t)
    got = leaves(decoded)
    check(decoded.GetClassName() == "vtkMultiBlockDataSet",
          "%s: the reader gives a vtkMultiBlockDataSet" % name)
    check(got == [(b[0], "vtkPolyData" if b[1] == "vtkPolyData" else "vtkUnstructuredGrid",
                   b[2], b[3]) for b in blocks],
          "%s: the file's blocks are the input's: %s" % (
              name, ", ".join("%s (%s, %d points, %d cells)" % b for b in got)))
    compare = simple.TemporalError(Input=reader, Reference=src)
    fd = output(compare, t).GetFieldData()
    kgs, names = fd.GetArray("BlockKGError"), fd.GetAbstractArray("BlockNames")
    per = [(names.GetValue(i), kgs.GetValue(i)) for i in range(kgs.GetNumberOfTuples())] if kgs else []
    whole = fd.GetArray("KGError").GetValue(0)
    print("        file KG per block: %s, whole %.4g %%" % (
        ", ".join("%s %.4g %%" % p for p in per), whole))
    check(len(per) == len(blocks) and abs(whole - 1.0) < 0.1 and
          all(kg < kg_bound for n, kg in per),
          "%s: the file's KG error is 1 %% within 0.1 (%.4g) and each block's below %g %%" % (
              name, whole, kg_bound))
    check(not errors, "%s: no error reported%s" % (name, (": " + " | ".join(errors)) if errors
                                                   else ""))
    return path


def main():
    parser = argparse.ArgumentParser()
    for option in ("--plugin", "--twc", "--python3", "--npz2pvd", "--shared", "--work"):
        parser.add_argument(option, required=True)
    args = parser.parse_args()
    mug = os.path.join(args.shared, "vtk-mug-exodus", "mug.e")
    cesium = os.path.join(args.shared, "gltf-cesiumman", "CesiumMan.glb")
    cow_npz = os.path.join(args.shared, "cow", "cow.npz")
    absent = [p for p in (mug, cesium, cow_npz) if not os.path.exists(p)]
    if absent:
        print("skipped: %s is absent" % absent[0])
        return 77
    os.makedirs(args.work, exist_ok=True)
    cow = os.path.join(args.work, "cow.pvd")
    if not os.path.exists(cow):
        subprocess.run([args.python3, args.npz2pvd, cow_npz, cow], check=True)

    from paraview import simple
    from vtkmodules.vtkCommonCore import vtkOutputWindow, VTK_STRING
    from vtkmodules.util.misc import calldata_type
    simple.LoadPlugin(args.plugin)
    args.errors = []

    @calldata_type(VTK_STRING)
    def on_error(obj, event, text):
        lines = [l for l in text.split("\n")[1:] if l.strip()]
        message = lines[0] if lines else text
        if "): " in message:
            message = message.split("): ", 1)[1]
        if "returned failure for request" not in message:
            args.errors.append(message.strip())
    vtkOutputWindow.GetInstance().AddObserver("ErrorEvent", on_error)

    def gltf():
        reader = simple.glTFReader(FileName=cesium)
        reader.UpdatePipelineInformation()
        reader.AnimationStatus = list(reader.GetProperty("AnimationInfo"))[0::2]
        return reader

    ioss = run_input(simple, args, "mug_ioss", lambda: simple.OpenDataFile(mug), 2.0)
    run_input(simple, args, "mug_exodus", lambda: simple.ExodusIIReader(FileName=mug), 2.0)
    run_input(simple, args, "cesiumman", gltf, 3.0)
    run_input(simple, args, "group_cow",
              lambda: simple.GroupDatasets(Input=[simple.OpenDataFile(cow)]), 2.0)

    # --- One reading of mug.e: the CLI and SaveData give the same bytes.
    print("--- mug.e through the CLI and through ParaView", flush=True)
    check(simple.OpenDataFile(mug).GetXMLName() == "IOSSReader",
          "ParaView 5.11 opens mug.e with the IOSS reader")
    cli, gui = os.path.join(args.work, "mug_cli.twc"), os.path.join(args.work, "mug_pv.twc")
    r = twc(args, "encode", mug, "-o", cli, "--kg-error", "0.5")
    check(r.returncode == 0, "twc encode mug.e --kg-error 0.5")
    simple.SaveData(gui, proxy=simple.OpenDataFile(mug), Target="KG error", KGError=0.5)
    a, b = open(cli, "rb").read(), open(gui, "rb").read()
    ha, hb = hashlib.sha256(a).hexdigest(), hashlib.sha256(b).hexdigest()
    print("        CLI %d bytes sha256 %s; ParaView %d bytes sha256 %s" % (len(a), ha[:16],
                                                                         len(b), hb[:16]))
    check(a == b, "the CLI's and ParaView's files of mug.e are the same bytes (%d)" % len(a))
    check(a[8:10] == b"\x05\x00", "a file with blocks is format 5.0 (3.0 with the binary band coder)")
    figures = []
    for path in (cli, gui):
        r = twc(args, "compare", mug, path)
        check(r.returncode == 0 and "warning" not in (r.stdout + r.stderr).lower(),
              "twc compare mug.e %s: no warning" % os.path.basename(path))
        figures.append([l for l in r.stdout.splitlines() if not l.startswith("compared")])
    print("        " + "\n        ".join(figures[0]))
    check(figures[0] == figures[1], "twc compare prints the same figures for both files")
    kg = float(re.search(r"KG error\s+([0-9.eE+-]+)", "\n".join(figures[0])).group(1))
    check(abs(kg - 0.5) < 0.05, "twc compare: KG %.4g %% (the 0.5 %% asked)" % kg)
    error = simple.TemporalError(Input=simple.OpenDataFile(gui), Reference=simple.OpenDataFile(mug))
    measured = output(error, 0.0).GetFieldData().GetArray("KGError").GetValue(0)
    check(abs(measured - kg) < 1e-3 * kg,
          "Temporal Error gives twc compare's KG error (%.6g %% and %.4g %%)" % (measured, kg))

    # --- The decoded mug.e saved back to .e reopens.
    print("--- a decoded mug.e saved back to .e", flush=True)
    back, original_back = os.path.join(args.work, "mug_back.e"), os.path.join(args.work,
                                                                             "mug_orig_back.e")
    for path in (back, original_back):
        if os.path.exists(path):
            os.remove(path)
    del args.errors[:]
    simple.SaveData(back, proxy=simple.OpenDataFile(gui), WriteAllTimeSteps=1)
    simple.SaveData(original_back, proxy=simple.OpenDataFile(mug), WriteAllTimeSteps=1)
    check(not args.errors, "ParaView's Exodus writer writes the decoded mug.e%s" % (
        (": " + " | ".join(args.errors)) if args.errors else ""))
    del args.errors[:]
    exo = simple.ExodusIIReader(FileName=back)
    exo.UpdatePipelineInformation()
    exo.UpdatePipeline(1.0)
    info = exo.GetDataInformation()
    check(len(exo.TimestepValues) == 21 and info.GetNumberOfPoints() == 3954 and
          info.GetNumberOfCells() == 2476 and not args.errors,
          "it reopens (Exodus II reader) with 21 time steps, 3954 points, 2476 cells: %d, %d, %d%s" %
          (len(exo.TimestepValues), info.GetNumberOfPoints(), info.GetNumberOfCells(),
           (" / " + " | ".join(args.errors)) if args.errors else ""))
    counts = []
    for path in (back, original_back):
        del args.errors[:]
        reopened = simple.OpenDataFile(path)
        reopened.UpdatePipelineInformation()
        reopened.UpdatePipeline(1.0)
        counts.append((len(reopened.TimestepValues), reopened.GetDataInformation().GetNumberOfPoints(),
                       reopened.GetDataInformation().GetNumberOfCells(),
                       any("Duplicate incompatible fields" in e for e in args.errors)))
    print("        IOSS reader: decoded %s, original saved back %s (steps, points, cells, "
          "'Duplicate incompatible fields')" % (counts[0], counts[1]))
    check(counts[0][0] == 21 and counts[0] == counts[1],
          "it reopens (ParaView's default IOSS reader) with 21 time steps, as the original "
          "mug.e saved back without TWC does, and no 'Duplicate incompatible fields'")

    # --- Inputs TWC cannot code: errors in words.
    print("--- an image and a table", flush=True)
    table = simple.ProgrammableSource(OutputDataSetType="vtkTable", Script=(
        "from vtkmodules.vtkCommonCore import vtkFloatArray\n"
        "a = vtkFloatArray(); a.SetName('x'); a.SetNumberOfTuples(4); a.Fill(1.0)\n"
        "self.GetOutput().AddColumn(a)\n"))
    for label, source, kind in (("an image", simple.Wavelet(), "vtkImageData"),
                                ("a table", table, "vtkTable")):
        for filter_label, make in (
                ("Temporal Wavelet Transform", lambda s: simple.TemporalWaveletTransform(Input=s)),
                ("Temporal Wavelet Quantizer", lambda s: simple.TemporalWaveletQuantizer(Input=s)),
                ("Temporal Error", lambda s: simple.TemporalError(Input=s, Reference=s))):
            del args.errors[:]
            make(source).UpdatePipeline(0.0)
            said = " | ".join(args.errors)
            check(filter_label + " takes polydata, unstructured grids" in said and kind in said,
                  "%s into %s: %s" % (label, filter_label, said[:200]))

    print("%d failure(s)" % len(FAILURES))
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
