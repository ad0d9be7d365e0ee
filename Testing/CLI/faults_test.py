#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Faults and hostile input through `twc` (issue 13): every case fails on the
code before its fix.

usage: faults_test.py CASE --twc PATH --examples DIR --work DIR
Exit 0 on success, 1 on failure, 77 when the case cannot run here (no root
for a tmpfs, the example missing).
"""
import glob
import hashlib
import math
import os
import resource
import shutil
import signal
import struct
import subprocess
import sys
import time
import zlib

import twc_cli
from twc_cli import SKIP, Failure, check  # noqa: E402


# --- Inputs made here -----------------------------------------------------------

def write_series(folder, name, frames, times=None, dtype="float"):
    """A PVD of polydata frames: `frames` is a list of lists of (x, y, z),
    joined by a triangle fan so that the connectivity coders have cells."""
    from vtkmodules.vtkCommonCore import vtkPoints
    from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkPolyData
    from vtkmodules.vtkIOXML import vtkXMLPolyDataWriter
    os.makedirs(os.path.join(folder, name), exist_ok=True)
    times = times if times is not None else list(range(len(frames)))
    entries = []
    for k, pts in enumerate(frames):
        points = vtkPoints()
        points.SetDataTypeToFloat() if dtype == "float" else points.SetDataTypeToDouble()
        for p in pts:
            points.InsertNextPoint(*p)
        polys = vtkCellArray()
        for i in range(1, len(pts) - 1):
            polys.InsertNextCell(3, [0, i, i + 1])
        pd = vtkPolyData()
        pd.SetPoints(points)
        pd.SetPolys(polys)
        f = os.path.join(name, f"{name}_{k:04d}.vtp")
        w = vtkXMLPolyDataWriter()
        w.SetFileName(os.path.join(folder, f))
        w.SetInputData(pd)
        check(w.Write() == 1, f"cannot write {f}")
        entries.append(f'    <DataSet timestep="{times[k]}" part="0" file="{f}"/>')
    pvd = os.path.join(folder, name + ".pvd")
    with open(pvd, "w") as out:
        out.write('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n'
                  "  <Collection>\n" + "\n".join(entries) + "\n  </Collection>\n</VTKFile>\n")
    return pvd


def small_frames(points=40, frames=16, scale=1.0):
    """A small moving ring: `points` points, `frames` frames."""
    out = []
    for t in range(frames):
        out.append([(scale * math.cos(2 * math.pi * i / points), scale * math.sin(2 * math.pi * i / points),
                     0.1 * math.sin(0.3 * t + i)) for i in range(points)])
    return out


def section(tag, payload):
    """A .twc section: tag, size, CRC-32 of tag and size then payload."""
    head = tag + struct.pack("<Q", len(payload))
    return head + struct.pack("<I", zlib.crc32(payload, zlib.crc32(head))) + payload


def claiming_file(points, frames=1):
    """A .twc file of about 200 bytes that claims `points` points at zero:
    no cells (the zstd connectivity coder with an empty frame) and an
    approximation band whose three coordinates are all zero (nothing coded)."""
    magic = b"\x89TWC\r\n\x1a\n" + struct.pack("<HH", 1, 0)
    pre = magic + struct.pack("<I", zlib.crc32(magic))
    head = struct.pack("<BBBBQQ", 0, 0, 2, 0, points, frames) + struct.pack("<dd", 1.0, 0.0) * 3
    times = b"".join(struct.pack("<d", float(t)) for t in range(frames))
    empty_zstd = bytes([0x28, 0xB5, 0x2F, 0xFD, 0x20, 0x00, 0x01, 0x00, 0x00])
    conn = bytes([0, 0, 0, 0]) + empty_zstd  # coder 0, 0 cells, 0 ids, 0 raw bytes
    band = bytes([0, 0, 0, 0, 0]) + bytes(5)  # band 0, coding 0, no coordinate coded, coder flush
    return (pre + section(b"HEAD", head) + section(b"TIME", times) + section(b"CONN", conn) +
            section(b"BAND", band) + section(b"TEND", b""))


def tree_digest(folder):
    """{relative path: sha256} of every file under `folder`, hidden ones included."""
    out = {}
    for root, _, files in os.walk(folder):
        for f in files:
            p = os.path.join(root, f)
            with open(p, "rb") as h:
                out[os.path.relpath(p, folder)] = hashlib.sha256(h.read()).hexdigest()
    return out


def staging_left(folder):
    return [n for n in os.listdir(folder) if ".partial-" in n or n.startswith(".") and ".new-" in n]


# --- Cases ----------------------------------------------------------------------

def case_full_disk(cli, a):
    """Decoding onto a full disk: exit 1 with the reason; an earlier decode
    stays byte-identical, a new name leaves nothing."""
    wave = os.path.join(a.examples, "wave.pvd")
    if not os.path.exists(wave):
        print(f"SKIP: the example {wave} was not generated")
        return SKIP
    small = write_series(cli.path(), "ring", small_frames())
    cli.run("encode", small, "-o", cli.path("ring.twc"), "--step", "0.001")
    cli.run("encode", wave, "-o", cli.path("wave.twc"), "--rate", "2")
    mnt = cli.path("disk")
    os.makedirs(mnt, exist_ok=True)
    # A private mount namespace: the 400 kB tmpfs goes with the process.
    script = f"""
set -e
mount -t tmpfs -o size=400k tmpfs {mnt}
{cli.twc} decode {cli.path('ring.twc')} -o {mnt}/out.pvd
python3 -c "import sys; sys.path.insert(0, '{os.path.dirname(__file__)}'); import faults_test as f, json; print(json.dumps(f.tree_digest('{mnt}')))" > {cli.path('before.json')}
set +e
{cli.twc} decode {cli.path('wave.twc')} -o {mnt}/out.pvd 2> {cli.path('over.err')}
echo $? > {cli.path('over.rc')}
{cli.twc} decode {cli.path('wave.twc')} -o {mnt}/new.pvd 2> {cli.path('new.err')}
echo $? > {cli.path('new.rc')}
python3 -c "import sys; sys.path.insert(0, '{os.path.dirname(__file__)}'); import faults_test as f, json, os; print(json.dumps(f.tree_digest('{mnt}'))); print(json.dumps(sorted(os.listdir('{mnt}'))))" > {cli.path('after.json')}
"""
    p = subprocess.run(["unshare", "--mount", "--propagation", "private", "sh", "-c", script],
                       capture_output=True, text=True, timeout=300)
    if p.returncode != 0 and "mount" in p.stderr:
        print(f"SKIP: cannot mount a tmpfs here ({p.stderr.strip()})")
        return SKIP
    check(p.returncode == 0, f"the tmpfs script failed: {p.stderr}")
    import json
    before = json.load(open(cli.path("before.json")))
    after_lines = open(cli.path("after.json")).read().splitlines()
    after, listing = json.loads(after_lines[0]), json.loads(after_lines[1])
    over_err = open(cli.path("over.err")).read()
    print("over an earlier decode:", open(cli.path("over.rc")).read().strip(), over_err.strip())
    print("to a new name:", open(cli.path("new.rc")).read().strip(), open(cli.path("new.err")).read().strip())
    check(open(cli.path("over.rc")).read().strip() == "1", "decode onto a full disk did not exit 1")
    check("disk is full" in over_err, f"no reason given: {over_err}")
    check(len(before) == 17, f"the earlier decode has {len(before)} files, expected 17")
    check(after == before, "the earlier decode changed: " +
          str(sorted(set(after.items()) ^ set(before.items())))[:400])
    check(open(cli.path("new.rc")).read().strip() == "1", "decode to a new name did not exit 1")
    check(listing == ["out", "out.pvd"], f"a failed decode left files behind: {listing}")
    return 0


def start_and_catch(cli, args, folder):
    """Starts `twc args` and returns it once its staging folder appears in `folder`."""
    proc = subprocess.Popen([cli.twc, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 60
    while time.time() < deadline and proc.poll() is None:
        staged = [n for n in os.listdir(folder) if ".partial-" in n]
        if staged and glob.glob(os.path.join(folder, staged[0], "*", "*.vtp")):
            return proc
        time.sleep(0.002)
    proc.kill()
    raise Failure("the decode ended before it could be interrupted")


def case_interrupt(cli, a):
    """SIGTERM and SIGINT during a decode: the earlier decode stays whole, nothing
    is left beside it; SIGKILL: nothing partial under the target name, and the
    next decode removes what the killed one left."""
    wave = os.path.join(a.examples, "wave.pvd")
    if not os.path.exists(wave):
        print(f"SKIP: the example {wave} was not generated")
        return SKIP
    twc = cli.path("wave.twc")
    cli.run("encode", wave, "-o", twc, "--rate", "2")
    out = cli.path("out")
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    cli.run("decode", twc, "-o", os.path.join(out, "w.pvd"), "--level", "2")
    before = tree_digest(out)
    check(len(before) == 31, f"expected 30 frames and a .pvd, found {len(before)} files")
    for sig in (signal.SIGTERM, signal.SIGINT):
        proc = start_and_catch(cli, ["decode", twc, "-o", os.path.join(out, "w.pvd")], out)
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=60)
        print(f"{sig.name}: exit {proc.returncode}: {err.strip()}")
        check(proc.returncode == -sig, f"after {sig.name} the decode exited {proc.returncode}")
        check("interrupted" in err.lower(), f"no word of the interruption: {err}")
        check(tree_digest(out) == before, f"after {sig.name} the earlier decode changed")
    proc = start_and_catch(cli, ["decode", twc, "-o", os.path.join(out, "w.pvd")], out)
    proc.kill()
    proc.wait()
    visible = {k: v for k, v in tree_digest(out).items() if not k.startswith(".")}
    check(visible == before, "after SIGKILL the output under the target name changed")
    check(staging_left(out), "SIGKILL left no staging folder (the test did not catch the decode mid-write)")
    cli.run("decode", twc, "-o", os.path.join(out, "w.pvd"))
    check(not staging_left(out), f"the next decode left {staging_left(out)}")
    frames = glob.glob(os.path.join(out, "w", "*.vtp"))
    check(len(frames) == 120, f"the full decode after a --level 2 one left {len(frames)} frames, not 120")
    return 0


def case_folders(cli, a):
    """Folders and devices where a file is expected; missing output folders;
    somebody else's file in the frames folder."""
    folder = cli.path("a-folder.twc")
    os.makedirs(folder, exist_ok=True)
    cli.run("decode", folder, "-o", cli.path("f.pvd"), expect=1, says="is a folder")
    cli.run("info", folder, expect=1, says="is a folder")
    cli.run("info", "/dev/zero", expect=1, says="not a regular file")
    small = write_series(cli.path(), "ring", small_frames())
    twc = cli.path("ring.twc")
    cli.run("encode", small, "-o", twc, "--step", "0.001")
    cli.run("decode", twc, "-o", cli.path("no", "such", "x.pvd"), expect=1, says="does not exist")
    check(not os.path.exists(cli.path("no")), "decode created the missing folders")
    cli.run("encode", small, "-o", cli.path("no", "x.twc"), expect=1, says="does not exist")
    # The report is an output too: a full standard output is an error.
    with open("/dev/full", "w") as full:
        p = subprocess.run([cli.twc, "info", twc, "--json"], stdout=full, stderr=subprocess.PIPE, text=True)
    print(f"twc info > /dev/full: exit {p.returncode}: {p.stderr.strip()}")
    check(p.returncode == 1 and "standard output" in p.stderr, "a report to a full disk exited 0")
    mine = cli.path("kept")
    os.makedirs(mine, exist_ok=True)
    with open(os.path.join(mine, "notes.txt"), "w") as f:
        f.write("mine")
    cli.run("decode", twc, "-o", cli.path("kept.pvd"), expect=1, says="notes.txt")
    check(os.listdir(mine) == ["notes.txt"] and not os.path.exists(cli.path("kept.pvd")),
          "decode touched a folder holding somebody else's file")
    return 0


def case_memory(cli, a):
    """A 200-byte file claiming 7e8 points is refused in words before any
    allocation; so is one of 1e8 points above --max-memory."""
    huge = cli.path("huge.twc")
    with open(huge, "wb") as f:
        f.write(claiming_file(700_000_000))
    print(f"{huge}: {os.path.getsize(huge)} bytes")
    for args in (("decode", huge, "-o", cli.path("h.pvd")), ("info", huge)):
        p = cli.run(*args, expect=1, says="700000000 points")
        check("gib" in p.stderr.lower() and "half of the memory available" in p.stderr,
              f"the message does not say how much: {p.stderr}")
    big = cli.path("big.twc")
    with open(big, "wb") as f:
        f.write(claiming_file(100_000_000))
    cli.run("decode", big, "-o", cli.path("b.pvd"), "--max-memory", "1G", expect=1, says="the 1 GiB")
    env = dict(os.environ, TWC_MAX_MEMORY="512M")
    p = subprocess.run([cli.twc, "decode", big, "-o", cli.path("b.pvd")], capture_output=True,
                       text=True, env=env)
    check(p.returncode == 1 and "the 512 MiB" in p.stderr, f"TWC_MAX_MEMORY not applied: {p.stderr}")
    cli.run("decode", big, "-o", cli.path("b.pvd"), "--max-memory", "lots", expect=2, says="not a memory size")
    peak_mib = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    print(f"largest resident size of a refusing twc: {peak_mib:.1f} MiB")
    check(peak_mib < 200, f"a refusing decode grew to {peak_mib:.0f} MiB")
    # A small claim decodes: the check does not refuse honest files.
    ok = cli.path("ok.twc")
    with open(ok, "wb") as f:
        f.write(claiming_file(1000, 4))
    cli.run("decode", ok, "-o", cli.path("ok.pvd"))
    return 0


def case_times(cli, a):
    """A repeated time value in a PVD is refused, not dropped; so is a
    decreasing one in a .series."""
    frames = small_frames(frames=8)
    pvd = write_series(cli.path(), "rep", frames, times=[0, 1, 2, 3, 3, 4, 5, 6])
    cli.run("encode", pvd, "-o", cli.path("rep.twc"), "--step", "0.01", expect=1,
            says="two datasets for time 3")
    check(not os.path.exists(cli.path("rep.twc")), "a refused encode left a file")
    pvd = write_series(cli.path(), "ok", frames, times=[0, 1, 2, 3, 3.5, 4, 5, 6])
    cli.run("encode", pvd, "-o", cli.path("ok.twc"), "--step", "0.01")
    p = cli.run("info", cli.path("ok.twc"))
    check("8 time steps" in p.stdout, "the 8 distinct times did not give 8 steps")
    import json
    files = sorted(glob.glob(cli.path("ok", "*.vtp")))
    series = cli.path("dec.vtp.series")
    with open(series, "w") as f:
        json.dump({"file-series-version": "1.0",
                   "files": [{"name": os.path.relpath(n, cli.work), "time": t}
                             for n, t in zip(files, [0, 1, 2, 3, 2.5, 4, 5, 6])]}, f)
    cli.run("encode", series, "-o", cli.path("dec.twc"), expect=1, says="must increase")
    return 0


def case_coordinates(cli, a):
    """Coordinates the float transform cannot carry are refused in words; an
    outlier among normal points is warned about with its point and frame."""
    frames = small_frames(points=400, frames=32)
    frames[3][5] = (3.0e38, 0.0, 0.0)
    pvd = write_series(cli.path(), "big", frames)
    for target in (("--rate", "4"), ("--step", "0.01"), ("--max-error", "0.001")):
        cli.run("encode", pvd, "-o", cli.path("big.twc"), *target, expect=1,
                says="point 5 of time step 3 has a coordinate of 3e+38")
    # The same magnitude in float64 is carried.
    pvd64 = write_series(cli.path(), "big64", frames, dtype="double")
    cli.run("encode", pvd64, "-o", cli.path("big64.twc"), "--step", "1e30")
    frames = small_frames()
    frames[7][11] = (0.1, 1.0e30, 0.2)
    pvd = write_series(cli.path(), "outlier", frames, dtype="double")
    p = cli.run("encode", pvd, "-o", cli.path("outlier.twc"), "--rate", "16",
                says="point 11 of time step 7 has y = 1e+30")
    check("1 coordinate lies that far out" in p.stderr, f"the count is missing: {p.stderr}")
    # No warning on ordinary data.
    p = cli.run("encode", write_series(cli.path(), "plain", small_frames()), "-o",
                cli.path("plain.twc"), "--step", "0.001")
    check("warning" not in p.stderr, f"a warning on ordinary data: {p.stderr}")
    return 0


CASES = {name[5:]: f for name, f in globals().items() if name.startswith("case_")}


if __name__ == "__main__":
    sys.exit(twc_cli.main(CASES, shared=False, fresh=True))
