"""pvpython test of the plugin on the shared COW sequence (204 steps, 2904 points).

    pvpython --force-offscreen-rendering test_cow_pipeline.py --plugin TWCPlugin.so
        --twc bin/twc --python3 /usr/bin/python3 --npz2pvd Testing/tools/npz_to_series.py
        --shared ../shared/data --work WORKDIR [--rate 2]

1. converts cow.npz into a PVD series (npz_to_series.py, with /usr/bin/python3);
2. Temporal Wavelet Transform -> Temporal Wavelet Quantizer (2 bpvf) -> Inverse,
   Temporal Error against the PVD: its KG error agrees with `twc compare` of the
   file `twc encode --rate 2 --segment 0` writes (one segment, as the quantizer
   sees the sequence), to 3 significant digits;
3. SaveData as .twc: the same bytes as the CLI's file, streamed in segments of
   the writer's default length (`twc encode --rate 2 --segment L --stream`), and
   with Segment Length 0 the same bytes as `--segment 0`;
4. OpenDataFile of it: the same time values, and the Temporal Error's KG error is
   the CLI's for that file; one decode per segment.
Exit code 77 (skipped) when the shared data is absent.
"""
import argparse
import json
import os
import subprocess
import sys
import time

from paraview.simple import CreateWriter, Delete, LoadPlugin, OpenDataFile, SaveData
from paraview import servermanager

SKIP = 77


def field(proxy, name):
    data = servermanager.Fetch(proxy)
    array = data.GetFieldData().GetArray(name)
    if array is None:
        raise SystemExit("FAILED: no field data %s on %s" % (name, proxy.GetXMLLabel()))
    return array.GetValue(0)


def cli(args, command):
    result = subprocess.run([args.twc] + command, capture_output=True, text=True)
    if result.returncode != 0:
        raise SystemExit("FAILED: twc %s: %s" % (" ".join(command), result.stderr))
    return result.stdout


def same_to_3_digits(a, b):
    return float("%.3g" % a) == float("%.3g" % b)


def main():
    parser = argparse.ArgumentParser()
    for option in ("--plugin", "--twc", "--python3", "--npz2pvd", "--shared", "--work"):
        parser.add_argument(option, required=True)
    parser.add_argument("--rate", type=float, default=2.0)
    args = parser.parse_args()

    npz = os.path.join(args.shared, "cow", "cow.npz")
    if not os.path.exists(npz):
        print("skipped: %s is absent (set TWC_SHARED_DATA_DIR to the shared data folder)" % npz)
        return SKIP
    os.makedirs(args.work, exist_ok=True)
    pvd = os.path.join(args.work, "cow.pvd")
    subprocess.run([args.python3, args.npz2pvd, npz, pvd], check=True)

    LoadPlugin(args.plugin, ns=globals())  # defines TemporalWaveletTransform, TemporalError...
    failures = []

    def check(condition, message):
        print(("ok      " if condition else "FAILED  ") + message)
        if not condition:
            failures.append(message)

    # The CLI's file and figures in one segment, the reference of the filters.
    cli_file = os.path.join(args.work, "cow_cli.twc")
    cli(args, ["encode", pvd, "-o", cli_file, "--rate", str(args.rate), "--segment", "0"])
    cli_stats = json.loads(cli(args, ["compare", pvd, cli_file, "--json"]))

    # forward -> quantize -> inverse, compared with the original.
    original = OpenDataFile(pvd)
    start = time.time()
    forward = TemporalWaveletTransform(Input=original)
    quantized = TemporalWaveletQuantizer(Input=forward, Rate=args.rate)
    inverse = TemporalWaveletTransform(Input=quantized, Direction="Inverse")
    error = TemporalError(Input=inverse, Reference=original)
    error.UpdatePipeline(original.TimestepValues[0])
    chain_seconds = time.time() - start
    check("DataArrays" in quantized.ListProperties() and "Target" in quantized.ListProperties(),
          "the quantizer shows its Target and Data Arrays properties")
    chain_kg = field(error, "KGError")
    print("chain: forward -> quantize (%.3g bpvf) -> inverse -> error in %.2f s" %
          (args.rate, chain_seconds))
    print("       quantizer: file rate %.4f bpvf, predicted KG %.5f %%, exact KG %.5f %%" %
          (field(quantized, "TWCRate"), field(quantized, "TWCPredictedKGError"),
           field(quantized, "TWCKGError")))
    check(same_to_3_digits(chain_kg, cli_stats["kg_error_percent"]),
          "KG error of forward/quantize/inverse %.5f %% = twc compare %.5f %% to 3 digits" %
          (chain_kg, cli_stats["kg_error_percent"]))
    # Stronger: the quantizer took its steps on the original points (the forward
    # transform passes them on), so the lossy sequence is the file's, exactly.
    check(abs(chain_kg / cli_stats["kg_error_percent"] - 1) < 1e-6,
          "... and to 1e-6: forward/quantize/inverse is what the file decodes to")
    frm = servermanager.Fetch(quantized).GetFieldData().GetAbstractArray("TWCQuantizedFrom")
    check(frm is not None and frm.GetValue(0) == "input points",
          "the quantizer chose its steps on the input points")
    check(abs(field(quantized, "TWCKGError") - chain_kg) <= 1e-3 * chain_kg,
          "the quantizer's KG %.5f %% is the error filter's" % field(quantized, "TWCKGError"))
    check(abs(field(quantized, "TWCRate") / args.rate - 1) < 0.02,
          "the quantizer's file rate %.4f bpvf is within 2 %% of the target" %
          field(quantized, "TWCRate"))

    # SaveData as .twc: the writer is the codec, so the file is the CLI's. What
    # fits in memory is gathered (twc encode); streamed on request, the file is
    # twc encode --stream's.
    writer = CreateWriter(os.path.join(args.work, "unused.twc"), original)
    segment = writer.SegmentLength
    Delete(writer)
    stream_file = os.path.join(args.work, "cow_cli_stream.twc")
    cli(args, ["encode", pvd, "-o", stream_file, "--rate", str(args.rate),
               "--segment", str(segment), "--stream"])
    saved = os.path.join(args.work, "cow_paraview.twc")
    if os.path.exists(saved):
        os.remove(saved)
    start = time.time()
    SaveData(saved, proxy=original, Rate=args.rate)
    print("SaveData: %d bytes in %.2f s (segments of %d steps)" %
          (os.path.getsize(saved), time.time() - start, segment))
    default_file = os.path.join(args.work, "cow_cli_default.twc")
    cli(args, ["encode", pvd, "-o", default_file, "--rate", str(args.rate)])
    with open(saved, "rb") as a, open(default_file, "rb") as b:
        check(a.read() == b.read(), "SaveData wrote the same bytes as twc encode --rate %g" % args.rate)
    streamed = os.path.join(args.work, "cow_paraview_streamed.twc")
    SaveData(streamed, proxy=original, Rate=args.rate, Streaming="Always")
    with open(streamed, "rb") as a, open(stream_file, "rb") as b:
        check(a.read() == b.read(), "SaveData (Streaming Always) wrote the same bytes as twc encode "
              "--rate %g --segment %d --stream" % (args.rate, segment))
    saved_stats = json.loads(cli(args, ["compare", pvd, saved, "--json"]))
    whole = os.path.join(args.work, "cow_paraview_whole.twc")
    SaveData(whole, proxy=original, Rate=args.rate, SegmentLength=0)
    with open(whole, "rb") as a, open(cli_file, "rb") as b:
        check(a.read() == b.read(), "with Segment Length 0, the same bytes as twc encode "
              "--rate %g --segment 0" % args.rate)

    # OpenDataFile it back.
    reader = OpenDataFile(saved)
    check(reader is not None and reader.GetXMLName() == "TWCReader",
          "OpenDataFile picks the TWC reader for .twc")
    check(list(reader.TimestepValues) == list(original.TimestepValues),
          "the .twc has the original's %d time values, exactly" % len(original.TimestepValues))
    reader.UpdatePipeline(original.TimestepValues[100])
    info = reader.GetDataInformation()
    check(info.GetNumberOfPoints() == 2904 and info.GetNumberOfCells() == 5804,
          "step 100 has 2904 points and 5804 triangles")
    file_error = TemporalError(Input=reader, Reference=original)
    start = time.time()
    file_error.UpdatePipeline(original.TimestepValues[0])
    file_kg = field(file_error, "KGError")
    print("error of the decoded file in %.2f s" % (time.time() - start))
    # The same computation (twc::compareSequences) on the same numbers; the CLI
    # prints 9 significant digits.
    check(abs(file_kg - saved_stats["kg_error_percent"]) <= 1e-8 * saved_stats["kg_error_percent"],
          "KG error of the opened file %.9g %% = twc compare %.9g %%" %
          (file_kg, saved_stats["kg_error_percent"]))
    check(abs(field(file_error, "MaxError") - saved_stats["max_error"]) <= 1e-9,
          "max error %.6g = twc compare %.6g" % (field(file_error, "MaxError"),
                                                 saved_stats["max_error"]))

    # Moving through time afterwards costs no decode and no re-gathering.
    start = time.time()
    for t in original.TimestepValues:
        file_error.UpdatePipeline(t)
    print("all %d steps of the error filter shown again in %.3f s" %
          (len(original.TimestepValues), time.time() - start))
    reader.UpdatePropertyInformation()
    segments = reader.GetPropertyValue("SegmentsInFile")
    check(reader.GetPropertyValue("NumberOfDecodes") == segments,
          "the reader decoded each of the file's %d segments once" % segments)

    if failures:
        print("%d check(s) failed" % len(failures))
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
