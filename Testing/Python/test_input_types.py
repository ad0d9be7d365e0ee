"""Every kind of VTK input through every TWC filter, the reader and the writer,
in pvpython: each gives a correct answer or an error in words, never a crash
or a hang (issue 13).

    pvpython --force-offscreen-rendering test_input_types.py --pvpython pvpython
        --plugin TWCPlugin.so --twc bin/twc --examples build/Data
        --shared ../shared/data --work WORKDIR [--only CASE,...]

The inputs: ParaView's Wavelet (image data), Sphere (polydata, one static
step), a table, an empty unstructured grid, a structured grid, a one-step PVD,
the wave (polydata) and beam (unstructured grid) PVD series, GroupDatasets of
a PVD (multiblock), the Exodus files of ../shared/data through the IOSS and the
Exodus II readers (partitioned dataset collection, multiblock: coded block by
block since issue 9), and after Merge Blocks, glTF files (multiblock, static
and animated), and .twc files
through the TWC reader (polydata, unstructured grid, a reduced frame rate).

The operations on each: Temporal Wavelet Transform forward and inverse, the
quantizer on the raw input, forward -> quantizer -> inverse -> Temporal Error
against the input, Temporal Error with the input on either port, SaveData to
.twc (then opened again), requests at times out of range and NaN, an update
that asks for no time at all, and a transform whose input becomes this one
and then a valid sequence again (its state after an error).

Each input runs in its own pvpython process (this script with --child), which
reports each operation as it finishes; a process that dies or hangs fails the
operation it was in, by name and signal, and the remaining operations run in a
new process. Expected outcomes are numbers (points, time steps, KG error) or
words of the error message, captured from vtkOutputWindow. Inputs from
../shared/data are skipped with a message when it is absent.
"""
import argparse
import json
import math
import os
import signal
import subprocess
import sys
import time

RESULT = "@@RESULT "
START = "@@START "
OPS = ["forward", "quantizer", "inverse", "chain", "error_input", "error_reference", "save",
       "times", "no_time", "switch"]
CHILD_TIMEOUT = 300  # seconds for all the operations of one input; a hang fails its operation


# --------------------------------------------------------------------------
# The inputs. `build(simple, args)` runs in the child and returns a new
# source proxy; `needs` are the files it reads (the input is skipped if one is
# absent).

def build_table(simple, ctx):
    return simple.ProgrammableSource(OutputDataSetType="vtkTable", Script=(
        "from vtkmodules.vtkCommonCore import vtkFloatArray\n"
        "a = vtkFloatArray(); a.SetName('x'); a.SetNumberOfTuples(4); a.Fill(1.0)\n"
        "self.GetOutput().AddColumn(a)\n"))


def build_empty_grid(simple, ctx):
    return simple.ProgrammableSource(OutputDataSetType="vtkUnstructuredGrid", Script="pass")


def build_structured_grid(simple, ctx):
    return simple.ProgrammableSource(OutputDataSetType="vtkStructuredGrid", Script=(
        "from vtkmodules.vtkCommonCore import vtkPoints\n"
        "out = self.GetOutput(); out.SetDimensions(3, 4, 2)\n"
        "points = vtkPoints()\n"
        "for k in range(2):\n"
        "    for j in range(4):\n"
        "        for i in range(3):\n"
        "            points.InsertNextPoint(i, j + 0.1 * i * i, k)\n"
        "out.SetPoints(points)\n"))


def build_gltf(path, animated):
    def build(simple, ctx):
        reader = simple.glTFReader(FileName=path)
        if animated:
            reader.UpdatePipelineInformation()
            names = list(reader.GetProperty("AnimationInfo"))[0::2]
            reader.AnimationStatus = names
            reader.UpdatePipelineInformation()
        return reader
    return build


def sources(args):
    ex, sh = args.examples, args.shared
    wave, beam = os.path.join(ex, "wave.pvd"), os.path.join(ex, "beam.pvd")
    mug = os.path.join(sh, "vtk-mug-exodus", "mug.e")
    blow = os.path.join(sh, "vtk-blow-molding", "blow.e")
    fox = os.path.join(sh, "gltf-fox", "Fox.glb")
    cesium = os.path.join(sh, "gltf-cesiumman", "CesiumMan.glb")
    work = args.work
    wave_twc, beam_twc = os.path.join(work, "wave.twc"), os.path.join(work, "beam.twc")
    one_step = os.path.join(work, "one_step.pvd")
    # kind: valid (points P, time steps T, 0 = no time; a composite's type),
    # empty, implicit (a dataset without explicit points), nopoints (not a dataset),
    # badfile (a reader that fails, with these words). ours: the TWC reader,
    # whose own answers to time requests are checked too.
    return {
        "wavelet": dict(build=lambda s, c: s.Wavelet(), kind="implicit", type="vtkImageData"),
        "sphere": dict(build=lambda s, c: s.Sphere(), kind="valid", points=50, steps=0),
        "table": dict(build=build_table, kind="nopoints", type="vtkTable"),
        "empty_grid": dict(build=build_empty_grid, kind="empty"),
        "structured_grid": dict(build=build_structured_grid, kind="valid", points=24, steps=0),
        "one_step_pvd": dict(build=lambda s, c: s.OpenDataFile(one_step), needs=[wave],
                             kind="valid", points=2562, steps=1),
        "wave_pvd": dict(build=lambda s, c: s.OpenDataFile(wave), needs=[wave], kind="valid",
                         points=2562, steps=120),
        "beam_pvd": dict(build=lambda s, c: s.OpenDataFile(beam), needs=[beam], kind="valid",
                         points=2009, steps=80),
        # Composite inputs (issue 9): every block with its own points (nodes
        # that two Exodus blocks share are in both: mug.e's 3774 nodes are
        # 2694 + 1260 block points), the output of the same type as the input.
        "group_pvd": dict(build=lambda s, c: s.GroupDatasets(Input=[s.OpenDataFile(wave)]),
                          needs=[wave], kind="valid", points=2562, steps=120,
                          type="vtkMultiBlockDataSet"),
        "ioss_mug": dict(build=lambda s, c: s.IOSSReader(FileName=mug), needs=[mug],
                         kind="valid", points=3954, steps=21,
                         type="vtkPartitionedDataSetCollection"),
        "exodus_mug": dict(build=lambda s, c: s.ExodusIIReader(FileName=mug), needs=[mug],
                           kind="valid", points=3954, steps=21, type="vtkMultiBlockDataSet"),
        "ioss_blow": dict(build=lambda s, c: s.IOSSReader(FileName=blow), needs=[blow],
                          kind="valid", points=686, steps=10,
                          type="vtkPartitionedDataSetCollection"),
        "exodus_blow": dict(build=lambda s, c: s.ExodusIIReader(FileName=blow), needs=[blow],
                            kind="valid", points=686, steps=10, type="vtkMultiBlockDataSet"),
        # Merge Blocks still works: one unstructured grid of the file's nodes.
        "exodus_mug_merged": dict(
            build=lambda s, c: s.MergeBlocks(Input=s.ExodusIIReader(FileName=mug)),
            needs=[mug], kind="valid", points=3774, steps=21),
        "gltf_fox": dict(build=build_gltf(fox, False), needs=[fox], kind="valid", points=1728,
                         steps=0, type="vtkMultiBlockDataSet"),
        "gltf_fox_animated": dict(build=build_gltf(fox, True), needs=[fox], kind="valid",
                                  points=1728, steps=207, type="vtkMultiBlockDataSet"),
        "gltf_cesiumman_animated": dict(build=build_gltf(cesium, True), needs=[cesium],
                                        kind="valid", points=3273, steps=121,
                                        type="vtkMultiBlockDataSet"),
        "twc_reader_polydata": dict(build=lambda s, c: s.OpenDataFile(wave_twc), needs=[wave],
                                    kind="valid", points=2562, steps=120, ours=True),
        "twc_reader_grid": dict(build=lambda s, c: s.OpenDataFile(beam_twc), needs=[beam],
                                kind="valid", points=2009, steps=80, ours=True),
        # Detail Levels 1 of the 4: an eighth of the frame rate, 120 / 8 = 15 steps.
        "twc_reader_reduced": dict(
            build=lambda s, c: s.TWCReader(FileName=wave_twc, DetailLevels=1), needs=[wave],
            kind="valid", points=2562, steps=15, ours=True),
        # Files the reader cannot read, under every filter and the writer.
        "twc_reader_missing": dict(
            build=lambda s, c: s.TWCReader(FileName=os.path.join(work, "missing.twc")),
            kind="badfile", words=["Cannot open", "missing.twc"]),
        "twc_reader_not_twc": dict(
            build=lambda s, c: s.TWCReader(FileName=os.path.join(work, "not_twc.twc")),
            kind="badfile", words=["Cannot read", "not_twc.twc"]),
    }


def expected(source, op):
    """What `op` must give on `source`: ("ok", checks) or ("error", words)."""
    kind = source["kind"]
    label = {"forward": "Temporal Wavelet Transform", "inverse": "Temporal Wavelet Transform",
             "switch": "Temporal Wavelet Transform",
             "chain": "Temporal Wavelet Transform", "quantizer": "Temporal Wavelet Quantizer",
             "error_input": "Temporal Error", "error_reference": "Temporal Error",
             "save": "TWC writer", "times": "Temporal Wavelet Transform",
             "no_time": "Temporal Wavelet Transform"}[op]
    port = ["its Reference input is a"] if op == "error_reference" else ["its input is a"]
    if kind == "valid":
        if op in ("quantizer", "inverse"):
            return "error", ["holds no wavelet coefficients"]
        return "ok", {"points": source["points"], "steps": source["steps"],
                      "type": source.get("type")}
    if kind == "empty":
        # An empty piece (what a parallel run gives the ranks without data) goes
        # through the filters silently; there is nothing to compare or write.
        if op == "error_reference":
            return "error", ["has no points"]
        if op == "save":
            return "error", ["has no points"]
        return "ok", {"points": 0, "steps": 0}
    if kind == "badfile":
        return "error", source["words"]
    if op == "save" and kind in ("implicit", "nopoints"):
        # Not in the writer's domain: ParaView finds no writer for it.
        return "error", ["No matching writer found for extension: twc"]
    return "error", [label, source["type"]] + port


# --------------------------------------------------------------------------
# The child: runs the operations on one input, one result line each.

def child(args):
    from paraview import simple, servermanager
    from vtkmodules.vtkCommonCore import vtkOutputWindow, VTK_STRING
    from vtkmodules.vtkCommonDataModel import vtkDataObject
    from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as sddp
    from vtkmodules.util.misc import calldata_type

    # Without ns, the plugin's proxies become functions of paraview.simple.
    simple.LoadPlugin(args.plugin)
    errors = []

    @calldata_type(VTK_STRING)
    def on_error(obj, event, text):
        # "ERROR: In file, line N\nvtkClass (0x...): message\n\n": keep the message,
        # and only the first line of the executive's request dumps.
        lines = [l for l in text.split("\n")[1:] if l.strip()]
        message = lines[0] if lines else text
        if "): " in message:
            message = message.split("): ", 1)[1]
        if "returned failure for request" not in message:
            errors.append(message.strip())

    vtkOutputWindow.GetInstance().AddObserver("ErrorEvent", on_error)
    source_def = sources(args)[args.child]
    build = lambda: source_def["build"](simple, args)

    def steps_of(proxy):
        info = proxy.GetClientSideObject().GetOutputInformation(0)
        values = info.Get(sddp.TIME_STEPS())
        return list(values) if values else []

    def time_of(proxy):
        data = proxy.GetClientSideObject().GetOutputDataObject(0)
        if data is None:  # a reader that failed before making its output
            return None
        info = data.GetInformation()
        return info.Get(vtkDataObject.DATA_TIME_STEP()) if info.Has(
            vtkDataObject.DATA_TIME_STEP()) else None

    def update(proxy, t=None):
        if t is None:
            steps = steps_of(proxy)
            t = steps[0] if steps else 0.0
        proxy.UpdatePipeline(t)
        return {"points": proxy.GetDataInformation().GetNumberOfPoints(),
                "steps": len(steps_of(proxy)),
                "type": proxy.GetDataInformation().GetDataSetTypeAsString()}

    def field(proxy, name):
        # The client-side object (builtin session): Fetch cannot move a
        # partitioned dataset collection in ParaView 5.11.
        data = proxy.GetClientSideObject().GetOutputDataObject(0)
        array = data.GetFieldData().GetArray(name)
        return array.GetValue(0) if array is not None and array.GetNumberOfTuples() else None

    def op_forward():
        out = update(simple.TemporalWaveletTransform(Input=build()))
        return out

    def op_quantizer():
        return update(simple.TemporalWaveletQuantizer(Input=build()))

    def op_inverse():
        return update(simple.TemporalWaveletTransform(Input=build(), Direction="Inverse"))

    def op_chain():
        src = build()
        forward = simple.TemporalWaveletTransform(Input=src)
        quantized = simple.TemporalWaveletQuantizer(Input=forward, Target="Quantization step",
                                                    QuantizationStep=1e-3)
        inverse = simple.TemporalWaveletTransform(Input=quantized, Direction="Inverse")
        error = simple.TemporalError(Input=inverse, Reference=src)
        out = update(error)
        if out["points"]:
            out["kg"] = field(error, "KGError")
            out["max_error"] = field(error, "MaxError")
        return out

    def reference():
        # The other port: the input itself when it is a sequence (the error is
        # then 0), else a Sphere, so that only the port under test is wrong.
        return build() if source_def["kind"] == "valid" else simple.Sphere()

    def op_error_input():
        error = simple.TemporalError(Input=build(), Reference=reference())
        out = update(error)
        if out["points"]:
            out["kg"] = field(error, "KGError")
        return out

    def op_error_reference():
        error = simple.TemporalError(Input=reference(), Reference=build())
        out = update(error)
        if out["points"]:
            out["kg"] = field(error, "KGError")
        return out

    def op_save():
        path = os.path.join(args.work, "%s.twc" % args.child)
        if os.path.exists(path):
            os.remove(path)
        src = build()
        try:
            simple.SaveData(path, proxy=src, Target="Quantization step",
                            QuantizationStep=1e-3)
        except AttributeError as e:
            # ParaView 5.11's SaveData when no writer fits the input (it has
            # already said so): not a crash of ours.
            return {"written": False, "exception": str(e)}
        if not os.path.exists(path):
            return {"written": False}
        reader = simple.OpenDataFile(path)
        out = update(reader)
        out["written"] = True
        out["reader_steps"] = len(reader.TimestepValues)
        return out

    def op_times():
        # Requests far outside the time range, and NaN, on the input and on a
        # filter: the nearest step, or an error in words.
        src = build()
        forward = simple.TemporalWaveletTransform(Input=src)
        out = update(forward)
        steps = steps_of(forward)
        got = {}
        for name, t in (("below", -1e30), ("above", 1e30), ("nan", float("nan"))):
            for which, proxy in (("input", src), ("forward", forward)):
                proxy.UpdatePipeline(t)
                got["%s_%s" % (which, name)] = time_of(proxy)
        out["times"] = got
        out["first"] = steps[0] if steps else None
        out["last"] = steps[-1] if steps else None
        return out

    def op_no_time():
        # A VTK-level update of a fresh pipeline: no UPDATE_TIME_STEP anywhere.
        def points_of(algorithm):
            data = algorithm.GetOutputDataObject(0)
            return data.GetNumberOfPoints() if hasattr(data, "GetNumberOfPoints") else 0

        forward = simple.TemporalWaveletTransform(Input=build())
        forward.GetClientSideObject().Update()
        out = {"points": points_of(forward.GetClientSideObject()),
               "steps": len(steps_of(forward))}
        source = build()
        if source_def.get("ours"):
            source.GetClientSideObject().Update()
            out["input_points"] = points_of(source.GetClientSideObject())
            out["input_time"] = time_of(source)
        return out

    def op_switch():
        # The input of a transform that has gathered a sequence becomes this
        # input, then the sequence again: the second answer is the first one,
        # whatever this input did to the filter's state in between.
        pvd = os.path.join(args.examples, "wave.pvd")
        sequence = simple.OpenDataFile(pvd) if os.path.exists(pvd) else simple.Sphere()
        forward = simple.TemporalWaveletTransform(Input=sequence)
        out = {"before": update(forward)}
        out["before"]["errors"] = list(errors)
        del errors[:]
        forward.Input = build()
        out["middle"] = update(forward)
        out["middle"]["errors"] = list(errors)
        del errors[:]
        forward.Input = sequence
        out["after"] = update(forward)
        out["after"]["errors"] = list(errors)
        return out

    functions = {"forward": op_forward, "quantizer": op_quantizer, "inverse": op_inverse,
                 "chain": op_chain, "error_input": op_error_input,
                 "error_reference": op_error_reference, "save": op_save, "times": op_times,
                 "no_time": op_no_time, "switch": op_switch}
    for op in args.ops.split(","):
        print(START + op, flush=True)
        del errors[:]
        result = {"op": op}
        try:
            result.update(functions[op]())
        except Exception as e:  # a Python error of the test or of paraview.simple
            result["exception"] = "%s: %s" % (type(e).__name__, e)
        result["errors"] = list(errors)
        print(RESULT + json.dumps(result), flush=True)
    return 0


# --------------------------------------------------------------------------
# The parent: one child per input, restarted after a crash.

def run_child(args, name, ops):
    """Results of `ops` on input `name`: {op: result}; a crash or a hang is the
    result of the operation it happened in."""
    results = {}
    remaining = list(ops)
    while remaining:
        command = [args.pvpython, "--force-offscreen-rendering", os.path.abspath(__file__),
                   "--child", name, "--ops", ",".join(remaining)] + args.common
        started = None
        try:
            proc = subprocess.run(command, capture_output=True, text=True,
                                  timeout=CHILD_TIMEOUT)
            stdout, returncode, hung = proc.stdout, proc.returncode, False
            stderr = proc.stderr
        except subprocess.TimeoutExpired as e:
            stdout = e.stdout.decode() if isinstance(e.stdout, bytes) else (e.stdout or "")
            stderr = e.stderr.decode() if isinstance(e.stderr, bytes) else (e.stderr or "")
            returncode, hung = None, True
        for line in stdout.splitlines():
            if line.startswith(START):
                started = line[len(START):]
            elif line.startswith(RESULT):
                result = json.loads(line[len(RESULT):])
                results[result["op"]] = result
                started = None
        done = [op for op in remaining if op in results]
        if started is None and len(done) == len(remaining):
            break
        if hung:
            why = "hung (no answer in %d s)" % CHILD_TIMEOUT
        elif returncode is not None and returncode < 0:
            why = "died with %s" % signal.Signals(-returncode).name
        else:
            # pvpython turns a fatal signal into an exit code 128 + signal.
            if returncode is not None and returncode > 128 and returncode - 128 < 65:
                try:
                    why = "died with %s" % signal.Signals(returncode - 128).name
                except ValueError:
                    why = "exited with code %d" % returncode
            else:
                why = "exited with code %s" % returncode
            if "Signal: SIG" in stderr:
                why = "died with " + stderr.split("Signal: ", 1)[1].split()[0].strip("\x1b[0m")
        tail = stderr.strip().splitlines()[-3:]
        if started is None and not done:
            # The process did not get as far as the first operation: the input
            # itself could not be made; every operation fails with that.
            for op in remaining:
                results[op] = {"op": op, "crash": "%s before any operation: %s" %
                               (why, " / ".join(tail)), "errors": []}
            break
        culprit = started if started is not None else next(
            op for op in remaining if op not in results)
        results[culprit] = {"op": culprit, "crash": why, "errors": [], "stderr_tail": tail}
        remaining = remaining[remaining.index(culprit) + 1:]
    return results


def judge(source, op, result):
    """A list of failures (empty: as expected) and a one-line description."""
    if "crash" in result:
        return ["%s" % result["crash"]], result["crash"]
    if op == "switch" and "exception" not in result:
        failures = []
        before, after = result["before"], result["after"]
        for name, phase in (("before", before), ("after", after)):
            if phase["errors"]:
                failures.append("%s: unexpected error: %s" % (name, " | ".join(phase["errors"])))
        if (after["points"], after["steps"]) != (before["points"], before["steps"]):
            failures.append("back on the sequence: %s points x %s steps, not %s x %s as before" %
                            (after["points"], after["steps"], before["points"], before["steps"]))
        middle, description = judge(source, "forward", result["middle"])
        failures += ["on this input: " + m for m in middle]
        return failures, "%s x %s steps, then %s, then %s x %s steps" % (
            before["points"], before["steps"], description, after["points"], after["steps"])
    outcome, want = expected(source, op)
    errors = result.get("errors", [])
    failures = []
    if "exception" in result and not (op == "save" and outcome == "error"):
        failures.append("Python exception: " + result["exception"])
    if outcome == "error":
        joined = " | ".join(errors)
        missing = [w for w in want if not any(w in e for e in errors)]
        if not errors:
            failures.append("no error reported (%s)" % json.dumps(
                {k: v for k, v in result.items() if k not in ("op", "errors")}))
        elif missing:
            failures.append("the error does not say %s: %s" % (missing, joined))
        # A reader that fails stops the update above the filter, which then
        # keeps its last output (VTK's rule): only there may points remain.
        if result.get("points") and source["kind"] != "badfile":
            failures.append("an error, but %d points out" % result["points"])
        if op == "save" and result.get("written"):
            failures.append("a file was written")
        return failures, "error: " + (errors[0] if errors else "(none)")
    # outcome == "ok"
    if errors:
        failures.append("unexpected error: " + " | ".join(errors))
    points, steps = want["points"], want["steps"]
    if result.get("points") != points:
        failures.append("%s points, not %d" % (result.get("points"), points))
    # A composite input: the filters give its type back, the reader a multiblock.
    composite = want.get("type")
    if composite and op in ("forward", "chain", "error_input") and result.get("type") != composite:
        failures.append("a %s out of a %s" % (result.get("type"), composite))
    if composite and op == "save" and result.get("type") != "vtkMultiBlockDataSet":
        failures.append("the file reads back as a %s, not a vtkMultiBlockDataSet" % result.get("type"))
    if op == "save":
        if not result.get("written"):
            failures.append("no file written")
        elif result.get("reader_steps") != max(steps, 1):
            failures.append("the file has %s time steps, not %d" %
                            (result.get("reader_steps"), max(steps, 1)))
        description = "wrote %s points x %s steps" % (result.get("points"),
                                                     result.get("reader_steps"))
        return failures, description
    if result.get("steps") != steps:
        failures.append("%s time steps, not %d" % (result.get("steps"), steps))
    description = "%s points, %s time steps" % (result.get("points"), result.get("steps"))
    if op in ("error_input", "error_reference") and points:
        if result.get("kg") != 0:
            failures.append("KG error %s against itself, not 0" % result.get("kg"))
        description += ", KG error %s" % result.get("kg")
    if op == "chain" and points:
        kg = result.get("kg")
        # Step 1e-3 on coordinates of size about 1: far below 1 %, above 0.
        if kg is None or not (0 <= kg < 1.0):
            failures.append("KG error %s of forward/quantize/inverse, not below 1 %%" % kg)
        description += ", KG error %.3g %%" % (kg if kg is not None else float("nan"))
    if op == "no_time" and source.get("ours"):
        if result.get("input_points") != points:
            failures.append("the reader alone, asked for no time, gives %s points, not %d" %
                            (result.get("input_points"), points))
        description += ", the reader alone: %s points at time %s" % (
            result.get("input_points"), result.get("input_time"))
    if op == "times":
        got, first, last = result.get("times", {}), result.get("first"), result.get("last")
        if steps:
            # The input's answer is checked only when it is our reader: other
            # readers have their own ideas (the Exodus reader through Merge
            # Blocks answers 1e30 with its first step).
            for which in ("input", "forward") if source.get("ours") else ("forward",):
                if got.get(which + "_below") != first:
                    failures.append("%s at time -1e30 gives %s, not the first step %s" %
                                    (which, got.get(which + "_below"), first))
                if got.get(which + "_above") != last:
                    failures.append("%s at time 1e30 gives %s, not the last step %s" %
                                    (which, got.get(which + "_above"), last))
                nan = got.get(which + "_nan")
                if nan is None or math.isnan(nan) or not (first <= nan <= last):
                    failures.append("%s at time NaN gives %s, not a step" % (which, nan))
        description += ", times %s" % got
    return failures, description


def prepare(args):
    """The .twc files and the one-step PVD the inputs read."""
    os.makedirs(args.work, exist_ok=True)
    with open(os.path.join(args.work, "not_twc.twc"), "w") as f:
        f.write("# vtk DataFile Version 3.0\nnot a .twc file\n")
    if os.path.exists(os.path.join(args.work, "missing.twc")):
        os.remove(os.path.join(args.work, "missing.twc"))
    wave = os.path.join(args.examples, "wave.pvd")
    if os.path.exists(wave):
        with open(wave) as f:
            lines = f.read().splitlines()
        first = next(l for l in lines if "<DataSet" in l)
        folder = os.path.abspath(args.examples)
        entry = first.replace('file="', 'file="%s/' % folder)
        with open(os.path.join(args.work, "one_step.pvd"), "w") as f:
            f.write("\n".join([l for l in lines if "<DataSet" not in l][:3] + [entry] +
                              ["  </Collection>", "</VTKFile>", ""]))
    for name in ("wave", "beam"):
        pvd = os.path.join(args.examples, name + ".pvd")
        if os.path.exists(pvd):
            subprocess.run([args.twc, "encode", pvd, "-o", os.path.join(args.work, name + ".twc"),
                            "--kg-error", "1"], check=True, capture_output=True)


def main():
    parser = argparse.ArgumentParser()
    for option in ("--plugin", "--examples", "--shared", "--work"):
        parser.add_argument(option, required=True)
    parser.add_argument("--pvpython")
    parser.add_argument("--twc")
    parser.add_argument("--only", help="comma-separated inputs to run (default: all)")
    parser.add_argument("--child")
    parser.add_argument("--ops", default=",".join(OPS))
    args = parser.parse_args()
    args.common = ["--plugin", args.plugin, "--examples", args.examples, "--shared", args.shared,
                   "--work", args.work]
    if args.child:
        return child(args)
    if not args.pvpython or not args.twc:
        parser.error("--pvpython and --twc are required")

    prepare(args)
    table = sources(args)
    names = args.only.split(",") if args.only else list(table)
    failures, skipped = [], []
    start = time.time()
    for name in names:
        source = table[name]
        absent = [p for p in source.get("needs", []) if not os.path.exists(p)]
        if absent:
            print("skipped %-24s %s is absent" % (name, absent[0]))
            skipped.append(name)
            continue
        t0 = time.time()
        results = run_child(args, name, OPS)
        for op in OPS:
            problems, description = judge(source, op, results[op])
            status = "FAILED " if problems else "ok     "
            print("%s %-24s %-16s %s" % (status, name, op, description[:300]))
            for p in problems:
                print("          " + p[:500])
                failures.append("%s / %s: %s" % (name, op, p))
        print("        (%s: %.1f s)" % (name, time.time() - t0), flush=True)
    print("%d inputs x %d operations in %.0f s, %d skipped, %d failure(s)" %
          (len(names) - len(skipped), len(OPS), time.time() - start, len(skipped), len(failures)))
    if failures:
        for f in failures:
            print("FAILED  " + f[:300])
        return 1
    if len(skipped) == len(names):
        return 77
    return 0


if __name__ == "__main__":
    sys.exit(main())
