"""pvpython test: a long sequence written through SaveData and read back, in bounded memory.

    pvpython --force-offscreen-rendering test_long_sequence.py --plugin TWCPlugin.so
        --work WORKDIR [--points 20000] [--steps 600] [--segment 32]

A Programmable Source makes an animated surface of about 20 000 points over 600
time steps (a float32 grid of triangles under travelling waves), one step per
request, so that nothing holds the whole sequence but what is tested.

1. SaveData(x.twc, Target="Rate") with Segment Length 32: the writer streams the
   steps (a rate plan, the coding, the measure of the errors), and its peak
   resident memory grows by less than LIMIT_SEGMENTS segments of raw coordinates
   (3 V L 4 bytes), which is less than the raw sequence (3 V T 4 bytes): a
   writer that gathers every step holds at least the raw sequence twice (the
   VTK steps and the codec's copy), and the encoder's copies on top, and fails.
2. The file is format 2.x (preamble bytes 8-9, little-endian major version 2)
   with T / L segments (a remainder under L / 2 joins the last; the reader's
   Segments In File).
3. The TWC reader stepped through every time value in order: the right number
   of steps at the source's time values, each with the source's points within
   the writer's own maximum error, whose KG and maximum errors over all steps are
   those of the writer's Output Messages line; one decode per segment; and its
   peak resident memory grows by less than LIMIT_READER_SEGMENTS segments
   (Segment Cache Size 2: one kept while the next is decoded).

Peak memory is VmHWM of /proc/self/status, reset before each phase by writing 5
to /proc/self/clear_refs; the growth is measured from VmRSS just before, once
malloc_trim has handed the heap's free memory back (else the reader would reuse
what the writer freed, unseen).
"""
import argparse
import ctypes
import gc
import math
import os
import re
import sys
import time

import numpy as np

from paraview.simple import LoadPlugin, OpenDataFile, ProgrammableSource, SaveData
from vtkmodules.vtkCommonCore import vtkOutputWindow, vtkStringOutputWindow

# Peak growth bounds, in segments of raw coordinates (3 V L 4 bytes). The writer:
# the StreamEncoder holds up to 1.5 segments of steps before it codes one, and
# while coding a segment the codec holds about five copies of it (input,
# coefficients, quantization indices, reconstruction, the rate control's), plus
# the mesh's coding structures; measured: 7 segments and 23 MB here.
# The reader: the segment kept while the next decodes (of 2, the older dropped
# first), the decoder's work on the new one (coefficients, indices and the
# transform's copy: 3 segments, FileDecoder's own estimate) and its frames, then
# their VTK copies: 5 segments at the peak, 2 of slack; measured: 5.
LIMIT_SEGMENTS = 12
LIMIT_READER_SEGMENTS = 7

# The motion, run by the source and by this test to check what comes back.
MOTION = r'''
import numpy as np
def grid(nx, ny):
    x, y = np.meshgrid(np.linspace(0.0, 4.0, nx), np.linspace(0.0, 2.0, ny))
    return x.ravel(), y.ravel()
def positions(nx, ny, t):
    x, y = grid(nx, ny)
    z = (0.15 * np.sin(2.0 * x - 3.0 * t) * np.cos(1.5 * y + 0.7 * t)
         + 0.05 * np.sin(5.0 * (x + y) - 7.0 * t))
    dx = 0.03 * np.sin(1.3 * y + 2.0 * t)
    dy = 0.02 * np.cos(1.1 * x - 1.5 * t)
    return np.stack([x + dx, y + dy, z], axis=1).astype(np.float32)
def triangles(nx, ny):
    i, j = np.meshgrid(np.arange(nx - 1), np.arange(ny - 1))
    a = (j * nx + i).ravel()
    b, c, d = a + 1, a + nx, a + nx + 1
    return np.stack([np.stack([a, b, d], 1), np.stack([a, d, c], 1)], 1).reshape(-1, 3)
'''

# New points at every step; the cells made once (kept in builtins, as the
# script's namespace is not) and shared by every step, as a reader's would be.
SOURCE = MOTION + r'''
import builtins
from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as sddp
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import vtkCellArray
from vtkmodules.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray
info = self.GetOutputInformation(0)
t = info.Get(sddp.UPDATE_TIME_STEP()) if info.Has(sddp.UPDATE_TIME_STEP()) else 0.0
out = self.GetPolyDataOutput()
points = vtkPoints()
points.SetData(numpy_to_vtk(positions(NX, NY, t), deep=1))
out.SetPoints(points)
if getattr(builtins, "twc_test_polys", None) is None:
    tri = triangles(NX, NY)
    polys = vtkCellArray()
    polys.SetData(numpy_to_vtkIdTypeArray(np.arange(0, 3 * len(tri) + 1, 3, dtype=np.int64), deep=1),
                  numpy_to_vtkIdTypeArray(tri.ravel().astype(np.int64), deep=1))
    builtins.twc_test_polys = polys
out.SetPolys(builtins.twc_test_polys)
'''

INFORMATION = r'''
from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as sddp
times = [k * DT for k in range(STEPS)]
info = self.GetOutputInformation(0)
info.Set(sddp.TIME_STEPS(), times, len(times))
info.Set(sddp.TIME_RANGE(), [times[0], times[-1]], 2)
'''


def status(field):
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(field + ":"):
                return int(line.split()[1]) * 1024
    raise SystemExit("FAILED: no %s in /proc/self/status" % field)


def reset_peak():
    """Returns the memory the heap holds free to the system (so that what a
    phase reuses of an earlier one's counts as its own), then sets VmHWM to
    the current VmRSS (Linux 4.0 and later), and returns that."""
    try:
        ctypes.CDLL("libc.so.6").malloc_trim(0)
    except (OSError, AttributeError):
        pass  # not glibc: the growth measured is then a lower bound
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
    except OSError as e:
        raise SystemExit("FAILED: cannot reset the peak memory (/proc/self/clear_refs): %s" % e)
    return status("VmRSS")


def mb(n):
    return "%.1f MB" % (n / 1e6)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--plugin", required=True)
    parser.add_argument("--work", required=True)
    parser.add_argument("--points", type=int, default=20000)
    parser.add_argument("--steps", type=int, default=600)
    parser.add_argument("--segment", type=int, default=32)
    args = parser.parse_args()
    os.makedirs(args.work, exist_ok=True)
    LoadPlugin(args.plugin, ns={})  # the reader and writer come from the file extensions

    failures = []

    def check(condition, message):
        print(("ok      " if condition else "FAILED  ") + message)
        sys.stdout.flush()
        if not condition:
            failures.append(message)

    # Under AddressSanitizer (dev.sh sanitize) freed blocks wait in its
    # quarantine and every allocation has shadow memory: the peaks say nothing
    # of the codec's, and are printed but not asserted there.
    with open("/proc/self/maps") as maps:
        sanitized = "ASAN_OPTIONS" in os.environ or "libasan" in maps.read()

    def check_memory(condition, message):
        if sanitized and not condition:
            print("note    %s (not asserted under AddressSanitizer)" % message)
            return
        check(condition, message)

    ny = int(round(math.sqrt(args.points / 2.0)))
    nx = int(round(args.points / float(ny)))
    V, T, L, dt = nx * ny, args.steps, args.segment, 0.01
    constants = "NX, NY, STEPS, DT = %d, %d, %d, %r\n" % (nx, ny, T, dt)
    source = ProgrammableSource(OutputDataSetType="vtkPolyData",
                                Script=constants + SOURCE,
                                ScriptRequestInformation=constants + INFORMATION)
    source.UpdatePipelineInformation()
    times = [k * dt for k in range(T)]
    check(list(source.TimestepValues) == times, "the source has %d time steps" % T)
    source.UpdatePipeline(times[0])  # numpy, the source's script and VTK loaded
    # The Programmable Source runs gc.collect() after every execution, which
    # walks every object pvpython holds (15 ms here, most of the run time over
    # 1800 executions): those made so far are frozen out of its way.
    gc.freeze()
    segment_raw = 3 * V * L * 4
    sequence_raw = 3 * V * T * 4
    print("sequence: %d points (%d x %d), %d triangles, %d steps; raw coordinates %s, "
          "a segment of %d steps %s" % (V, nx, ny, 2 * (nx - 1) * (ny - 1), T, mb(sequence_raw),
                                        L, mb(segment_raw)))
    check(LIMIT_SEGMENTS * segment_raw < sequence_raw,
          "the writer's bound, %d segments (%s), is below the raw sequence (%s)" %
          (LIMIT_SEGMENTS, mb(LIMIT_SEGMENTS * segment_raw), mb(sequence_raw)))

    # 1. SaveData, the Output Messages line captured.
    path = os.path.join(args.work, "long.twc")
    if os.path.exists(path):
        os.remove(path)
    messages = vtkStringOutputWindow()
    previous = vtkOutputWindow.GetInstance()
    vtkOutputWindow.SetInstance(messages)
    before = reset_peak()
    start = time.time()
    SaveData(path, proxy=source, Target="Rate", Rate=2.0, SegmentLength=L, Streaming="Always")
    write_seconds = time.time() - start
    write_growth = status("VmHWM") - before
    vtkOutputWindow.SetInstance(previous)
    text = messages.GetOutput()
    print(text.strip())
    print("SaveData: %d bytes in %.1f s; peak resident memory %s above the %s before" %
          (os.path.getsize(path) if os.path.exists(path) else 0, write_seconds, mb(write_growth),
           mb(before)))
    check(os.path.exists(path), "SaveData wrote %s" % path)
    if not os.path.exists(path):
        return 1
    check_memory(write_growth < LIMIT_SEGMENTS * segment_raw,
          "writing grew the peak memory by %s, less than %d segments of raw coordinates (%s); "
          "the raw sequence is %s" % (mb(write_growth), LIMIT_SEGMENTS,
                                      mb(LIMIT_SEGMENTS * segment_raw), mb(sequence_raw)))
    found = re.search(r"TWC writer: .*: (\d+) bytes, ([0-9.e+-]+) bits per vertex per frame "
                      r"\(.*?, (\d+) segments of (\d+) time steps, streamed in (\d+) passes\), "
                      r"KG error ([0-9.e+-]+) %, maximum error ([0-9.e+-]*[0-9])", text)
    check(found is not None, "the Output Messages give the streamed write's figures")
    if not found:
        return 1
    size, rate = int(found.group(1)), float(found.group(2))
    passes, kg, max_error = int(found.group(5)), float(found.group(6)), float(found.group(7))
    check(size == os.path.getsize(path), "the message's size %d bytes is the file's" % size)
    check(abs(rate / 2.0 - 1) < 0.02, "the rate %.4f bpvf is within 2 %% of the target" % rate)
    check(passes == 3, "the input was read 3 times (rate plan, coding, errors): %d" % passes)

    # 2. The file's format and segments.
    with open(path, "rb") as f:
        preamble = f.read(16)
    major = preamble[8] | (preamble[9] << 8)
    check(major == 5, "the file is format %d.x (5 expected: segments, grouped bands)" % major)
    reader = OpenDataFile(path)
    reader.UpdatePipelineInformation()
    segments = reader.GetPropertyValue("SegmentsInFile")
    # Segments of L steps; a remainder shorter than L/2 joins the last one.
    expected = T // L + (1 if 2 * (T % L) >= L else 0)
    check(segments == expected and segments >= 4,
          "it holds %d segments of %d steps (%d expected)" % (segments, L, expected))
    check(reader.GetXMLName() == "TWCReader" and reader.SegmentCacheSize == 2,
          "OpenDataFile gives the TWC reader, Segment Cache Size 2")

    # 3. Stepping through the times in order.
    decoded_times = list(reader.TimestepValues)
    check(decoded_times == times, "the reader gives the %d time values exactly" % len(decoded_times))
    grid_motion = {}
    exec(MOTION, grid_motion)
    before = reset_peak()
    start = time.time()
    worst, err2, dev2, shown = 0.0, 0.0, 0.0, 0
    vtk_reader = reader.GetClientSideObject()
    for k, t in enumerate(decoded_times):
        reader.UpdatePipeline(t)
        data = vtk_reader.GetOutputDataObject(0)
        got = np.frombuffer(data.GetPoints().GetData(), dtype=np.float32).reshape(-1, 3)
        want = grid_motion["positions"](nx, ny, t)
        if got.shape != want.shape:
            check(False, "step %d has %d points, not %d" % (k, len(got), len(want)))
            break
        diff = got.astype(np.float64) - want.astype(np.float64)
        worst = np.maximum(worst, float(np.abs(diff).max()))  # (pvpython shadows max)
        err2 += float((diff * diff).sum())
        centred = want.astype(np.float64) - want.astype(np.float64).mean(axis=0)
        dev2 += float((centred * centred).sum())
        shown += 1
    read_seconds = time.time() - start
    read_growth = status("VmHWM") - before
    reader.UpdatePropertyInformation()
    decodes = reader.GetPropertyValue("NumberOfDecodes")
    stepped_kg = 100.0 * math.sqrt(err2 / dev2) if dev2 > 0 else float("nan")
    print("reader: %d steps in %.1f s, %d decodes; KG %.6g %%, max error %.6g; peak resident "
          "memory %s above the %s before" % (shown, read_seconds, decodes, stepped_kg, worst,
                                              mb(read_growth), mb(before)))
    check(shown == T, "stepping in order gave all %d steps" % T)
    check(decodes == segments, "one decode per segment (%d for %d)" % (decodes, segments))
    check(worst <= max_error * (1 + 1e-5),
          "every coordinate within the writer's maximum error %.6g (%.6g)" % (max_error, worst))
    check(abs(worst - max_error) <= 1e-5 * max_error and abs(stepped_kg / kg - 1) < 1e-5,
          "the errors of the steps read are the writer's: KG %.6g %% = %.6g %%, max %.6g = %.6g" %
          (stepped_kg, kg, worst, max_error))
    check_memory(read_growth < LIMIT_READER_SEGMENTS * segment_raw,
          "stepping grew the peak memory by %s, less than %d segments of raw coordinates (%s)" %
          (mb(read_growth), LIMIT_READER_SEGMENTS, mb(LIMIT_READER_SEGMENTS * segment_raw)))

    if failures:
        print("%d check(s) failed" % len(failures))
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
