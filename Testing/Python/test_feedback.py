"""pvpython test of what the plugin tells its user (issue 12): the writer's
figures, the reader's information properties, the writer's Target by name,
the Levels choices and progress, on the project's wave example (no shared data).

    pvpython --force-offscreen-rendering test_feedback.py --plugin TWCPlugin.so
        --twc bin/twc --examples Data --work WORKDIR

1. CreateWriter + UpdatePipeline (what SaveData does, keeping the writer): the
   writer's FileBytes is the file's size, BitsPerVertexPerFrame = 8 bytes / (V T),
   WrittenKGError and WrittenMaxError are `twc compare`'s for that file within
   1e-6 relative; the same figures are printed as a text message;
2. SaveData(..., Target="Rate") and every other Target text the docs give, and
   Levels "Default", "Auto", 3: files written, the Target's figure met;
3. the reader: LevelsInFile, FileRate, FramesInFile as attributes and by
   GetPropertyValue, under label and XML names; DetailLevels "Default" and 1;
4. progress (ProgressEvent on the VTK objects) never steps back and ends at 1,
   for the writer, the reader and the three filters;
5. every pvpython name docs/PARAVIEW.md gives exists on its proxy.
"""
import argparse
import json
import os
import subprocess
import sys

from paraview import servermanager
from paraview.simple import (CreateWriter, LoadPlugin, OpenDataFile, SaveData)

# The Python names docs/PARAVIEW.md gives, proxy by proxy (checked in 5).
DOCUMENTED = {
    "TWCReader": ["FileName", "DetailLevels", "LevelsInFile", "FileRate", "FramesInFile",
                  "TimestepValues"],
    "TWCWriter": ["Target", "Rate", "KGError", "MaximumError", "QuantizationStep", "DataArrays",
                  "Wavelet", "Levels"],
    "TemporalWaveletTransform": ["Input", "Direction", "Wavelet", "Levels"],
    "TemporalWaveletQuantizer": ["Input", "Target", "Rate", "KGError", "MaximumError",
                                 "QuantizationStep", "DataArrays"],
    "TemporalError": ["Input", "Reference"],
}
WRITER_INFORMATION = ["FileBytes", "BitsPerVertexPerFrame", "WrittenKGError", "WrittenMaxError"]


def main():
    parser = argparse.ArgumentParser()
    for option in ("--plugin", "--twc", "--examples", "--work"):
        parser.add_argument(option, required=True)
    args = parser.parse_args()
    os.makedirs(args.work, exist_ok=True)
    pvd = os.path.join(args.examples, "wave.pvd")
    LoadPlugin(args.plugin, ns=globals())
    failures = []

    def check(condition, message):
        print(("ok      " if condition else "FAILED  ") + message)
        if not condition:
            failures.append(message)

    def compare(path):
        out = subprocess.run([args.twc, "compare", pvd, path, "--json"], capture_output=True,
                             text=True, check=True).stdout
        return json.loads(out)

    def close(a, b, rel=1e-6):
        return abs(a - b) <= rel * max(abs(a), abs(b))

    def progress_log(proxy):
        """Records the ProgressEvents of the proxy's VTK object, execution by execution."""
        obj = proxy.GetClientSideObject()
        runs = []
        obj.AddObserver("StartEvent", lambda o, e: runs.append([]))
        obj.AddObserver("ProgressEvent", lambda o, e: (runs or runs.append([]) or runs)[-1]
                        .append(o.GetProgress()))
        return runs

    def progress_good(name, runs, steps):
        bad = [r for r in runs if not r or r[-1] != 1.0 or any(b < a for a, b in zip(r, r[1:]))]
        distinct = len(set(runs[0])) if runs else 0
        check(runs and not bad and distinct >= steps,
              "%s: progress in %d execution(s), never back, each ending at 1; the first in "
              "%d values" % (name, len(runs), distinct))

    original = OpenDataFile(pvd)
    original.UpdatePipelineInformation()
    T = len(original.TimestepValues)

    # 1. The writer's figures, against the file and twc compare.
    path = os.path.join(args.work, "wave_rate.twc")
    if os.path.exists(path):
        os.remove(path)
    writer = CreateWriter(path, original, Target="Rate", Rate=2.0)
    runs = progress_log(writer)
    writer.UpdatePipeline()
    writer.UpdatePropertyInformation()
    figures = {n: writer.GetPropertyValue(n) for n in WRITER_INFORMATION}
    print("writer: %s" % figures)
    stats = compare(path)
    size = os.path.getsize(path)
    V = stats["points"]
    check(figures["FileBytes"] == size, "FileBytes %d = the file's size %d" %
          (figures["FileBytes"], size))
    check(close(figures["BitsPerVertexPerFrame"], 8.0 * size / (V * T), 1e-12),
          "BitsPerVertexPerFrame %.6f = 8 bytes / (V T) = %.6f" %
          (figures["BitsPerVertexPerFrame"], 8.0 * size / (V * T)))
    check(close(figures["BitsPerVertexPerFrame"], stats["bpvf"]),
          "... = twc compare's %.6f" % stats["bpvf"])
    check(close(figures["WrittenKGError"], stats["kg_error_percent"]),
          "WrittenKGError %.9g %% = twc compare %.9g %%" %
          (figures["WrittenKGError"], stats["kg_error_percent"]))
    check(close(figures["WrittenMaxError"], stats["max_error"]),
          "WrittenMaxError %.9g = twc compare %.9g" % (figures["WrittenMaxError"],
                                                       stats["max_error"]))
    check(abs(figures["BitsPerVertexPerFrame"] / 2.0 - 1) < 0.02, "Target=\"Rate\": within 2 % of 2 bpvf")
    progress_good("writer", runs, T // 2)
    del writer

    # 2. Target by the names the docs give, Levels by its choices.
    cases = [
        ("Rate", dict(Target="Rate", Rate=3.0), lambda s: abs(s["bpvf"] / 3.0 - 1) < 0.02),
        ("KG error", dict(Target="KG error", KGError=0.5),
         lambda s: s["kg_error_percent"] <= 0.5 * 1.02),
        ("Maximum error", dict(Target="Maximum error", MaximumError=0.002),
         lambda s: s["max_error"] <= 0.002 * (1 + 1e-4)),
        ("Quantization step", dict(Target="Quantization step", QuantizationStep=0.001), lambda s: True),
        ("Levels Auto", dict(Rate=2.0, Levels="Auto"), lambda s: abs(s["bpvf"] / 2 - 1) < 0.02),
        ("Levels Default", dict(Rate=2.0, Levels="Default"), lambda s: True),
        ("Levels 3", dict(Rate=2.0, Levels=3), lambda s: True),
    ]
    for name, settings, met in cases:
        out = os.path.join(args.work, "wave_%s.twc" % name.replace(" ", "_"))
        if os.path.exists(out):
            os.remove(out)
        try:
            SaveData(out, proxy=original, **settings)
            s = compare(out)
            check(met(s), "SaveData(%s): %.4f bpvf, KG %.4f %%, max error %.4g" %
                  (", ".join("%s=%r" % kv for kv in settings.items()), s["bpvf"],
                   s["kg_error_percent"], s["max_error"]))
        except Exception as e:
            check(False, "SaveData(%s): %s" % (settings, e))

    # 3. The reader's information.
    reader = OpenDataFile(os.path.join(args.work, "wave_Levels_3.twc"))
    reader.UpdatePipelineInformation()
    check(reader.LevelsInFile == 3, "reader.LevelsInFile = %r (3)" % reader.LevelsInFile)
    check(reader.GetPropertyValue("LevelsInFile") == 3 and
          reader.GetPropertyValue("NumberOfLevels") == 3,
          "GetPropertyValue(\"LevelsInFile\") and (\"NumberOfLevels\")")
    rate = compare(os.path.join(args.work, "wave_Levels_3.twc"))["bpvf"]
    check(close(reader.FileRate, rate), "reader.FileRate %.6f = twc compare's %.6f" %
          (reader.FileRate, rate))
    check(reader.FramesInFile == T, "reader.FramesInFile = %r (%d)" % (reader.FramesInFile, T))
    check(reader.DetailLevels == "Default", "DetailLevels is \"Default\" (all levels)")
    check(len(reader.TimestepValues) == T, "Default: all %d time steps" % T)
    reader.DetailLevels = 1
    reader.UpdatePipelineInformation()
    check(len(reader.TimestepValues) == (T + 3) // 4,
          "DetailLevels 1 of 3: %d time steps, a quarter" % len(reader.TimestepValues))
    reader.DetailLevels = "Default"
    reader.UpdatePipelineInformation()
    check(len(reader.TimestepValues) == T, "DetailLevels \"Default\" again: all steps")

    # 4. Progress of the reader and the filters.
    reader_runs = progress_log(reader)
    reader.UpdatePipeline(original.TimestepValues[0])
    progress_good("reader", reader_runs, 3)
    forward = TemporalWaveletTransform(Input=original)
    quantizer = TemporalWaveletQuantizer(Input=forward, Target="Rate", Rate=2.0)
    inverse = TemporalWaveletTransform(Input=quantizer, Direction="Inverse")
    error = TemporalError(Input=inverse, Reference=original)
    logs = [(p, progress_log(p)) for p in (forward, quantizer, inverse, error)]
    error.UpdatePipeline(original.TimestepValues[0])
    for proxy, runs in logs:
        progress_good(proxy.GetXMLLabel(), runs, 10)

    # 5. The documented names.
    proxies = {"TWCReader": reader, "TemporalWaveletTransform": forward,
               "TemporalWaveletQuantizer": quantizer, "TemporalError": error,
               "TWCWriter": CreateWriter(os.path.join(args.work, "unused.twc"), original)}
    for xml_name, names in DOCUMENTED.items():
        proxy = proxies[xml_name]
        # The Python names (from the labels), as keyword arguments take them.
        missing = [n for n in names if n not in proxy.ListProperties()]
        check(not missing, "%s has %s%s" % (xml_name, ", ".join(names),
                                            "; missing: %s" % missing if missing else ""))
    missing = [n for n in WRITER_INFORMATION if proxies["TWCWriter"].GetProperty(n) is None]
    check(not missing, "TWCWriter reports %s" % ", ".join(WRITER_INFORMATION))
    check(set(proxies["TWCWriter"].GetProperty("Target").Available) ==
          {"Rate", "KG error", "Maximum error", "Quantization step"},
          "the writer's Target values: %s" % proxies["TWCWriter"].GetProperty("Target").Available)

    # 6. Number of Threads: the same file, byte for byte, and the same frames
    # on 1 and 2 threads and by default (every core, STDThread where
    # ParaView's backend is Sequential); ParaView's own SMP setting is left
    # as it was.
    from vtkmodules.vtkCommonCore import vtkSMPTools
    backend = vtkSMPTools.GetBackend()
    files = {}
    for threads in (1, 2, 0):
        out = os.path.join(args.work, "wave_threads_%d.twc" % threads)
        if os.path.exists(out):
            os.remove(out)
        SaveData(out, proxy=original, Target="KG error", KGError=1.0, NumberofThreads=threads)
        with open(out, "rb") as f:
            files[threads] = f.read()
    check(files[1] == files[2] == files[0] and len(files[1]) > 0,
          "Number of Threads 1, 2 and 0 write the same %d bytes" % len(files[1]))
    check(vtkSMPTools.GetBackend() == backend,
          "ParaView's SMP backend is still %s after the writes (%s)" % (backend, vtkSMPTools.GetBackend()))
    frames = []
    for threads in (1, 2):
        r = OpenDataFile(os.path.join(args.work, "wave_threads_1.twc"))
        r.NumberofThreads = threads
        r.UpdatePipeline(original.TimestepValues[T // 2])
        pts = r.GetClientSideObject().GetOutputDataObject(0).GetPoints().GetData()
        frames.append([pts.GetTuple3(i) for i in range(pts.GetNumberOfTuples())])
    check(frames[0] == frames[1] and len(frames[0]) > 0,
          "the reader on 1 and 2 threads: the same %d coordinates" % len(frames[0]))

    if failures:
        print("%d check(s) failed" % len(failures))
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
