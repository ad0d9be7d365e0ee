#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Long sequences: peak memory flat in T, random access, threads
(docs/BENCHMARKS.md, "Long sequences"). Inputs from make_long_sequence.py:

    /usr/bin/python3 Testing/Benchmarks/make_long_sequence.py \
        ../shared/data/vlasic-crane/crane.npz /tmp/long/long.pvd --frames 1400
    /usr/bin/python3 Testing/Benchmarks/make_long_sequence.py \
        ../shared/data/vlasic-crane/crane.npz /tmp/long350/long.pvd --frames 350
    /usr/bin/python3 Testing/Benchmarks/long_bench.py build/bin/twc /tmp/long350/long.pvd /tmp/long/long.pvd

For each input (T and 4T frames): the peak resident memory of `twc encode
--stream` and of `twc decode`, against the raw coordinates and against the
encoder that holds the whole sequence (--segment 0, as before segments);
the time to decode one frame in the middle (--frames) against all of them;
encode and decode with 1 and 2 threads. Every figure is measured here, in
child processes (getrusage), and printed.
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time


def peak(cmd):
    """Runs cmd under /usr/bin/time; returns (seconds, peak RSS MB, stdout)."""
    t0 = time.monotonic()
    p = subprocess.run(["/usr/bin/time", "-f", "PEAK %M"] + cmd, capture_output=True, text=True)
    seconds = time.monotonic() - t0
    if p.returncode != 0:
        sys.exit("failed: %s\n%s" % (" ".join(cmd), p.stderr[-2000:]))
    kb = int(re.findall(r"PEAK (\d+)", p.stderr)[-1])
    return seconds, kb / 1024.0, p.stdout


def frames_of(pvd):
    return len(re.findall(r"<DataSet ", open(pvd).read()))


def main():
    twc, inputs = sys.argv[1], sys.argv[2:]
    work = tempfile.mkdtemp(prefix="twc-long-")
    print("input                      T    raw MB | encode --stream MB  s | whole (--segment 0) MB  s | decode MB  s")
    rows = []
    for pvd in inputs:
        T = frames_of(pvd)
        out = os.path.join(work, "s%d.twc" % T)
        te, me, report = peak([twc, "encode", pvd, "-o", out, "--stream"])
        raw = 100020 * T * 12 / 2**20
        tw, mw, _ = peak([twc, "encode", pvd, "-o", os.path.join(work, "w%d.twc" % T), "--segment", "0"])
        os.makedirs(os.path.join(work, "d%d" % T), exist_ok=True)
        td, md, _ = peak([twc, "decode", out, "-o", os.path.join(work, "d%d" % T, "d.pvd")])
        # A decoded series takes seven times the raw coordinates on disk (the
        # cells in every frame): not kept.
        shutil.rmtree(os.path.join(work, "d%d" % T))
        rate = re.search(r"output .*: (\d+) bytes, ([0-9.]+) bits", report)
        kg = re.search(r"KG ([0-9.]+) %", report)
        rows.append((pvd, T, raw, me, md, out))
        print("%-24s %5d %8.0f | %10.0f %7.1f | %12.0f %7.1f | %6.0f %6.1f   (%s bpvf, KG %s %%)" % (
            os.path.basename(os.path.dirname(pvd)), T, raw, me, te, mw, tw, md, td,
            rate.group(2), kg.group(1)))
        sys.stdout.flush()
    if len(rows) >= 2:
        a, b = rows[0], rows[-1]
        print("peak memory at %d frames over %d frames: encode %.2f, decode %.2f" % (
            b[1], a[1], b[3] / a[3], b[4] / a[4]))
    # Random access and threads on the longest file.
    pvd, T, raw, _, _, out = rows[-1]
    mid = T // 2
    os.makedirs(os.path.join(work, "one"), exist_ok=True)
    os.makedirs(os.path.join(work, "all"), exist_ok=True)
    t_one, _, o1 = peak([twc, "decode", out, "-o", os.path.join(work, "one", "o.pvd"),
                         "--frames", "%d:%d" % (mid, mid + 1)])
    t_all, _, o2 = peak([twc, "decode", out, "-o", os.path.join(work, "all", "a.pvd")])
    shutil.rmtree(os.path.join(work, "all"))
    os.makedirs(os.path.join(work, "all"))
    dec = lambda s: float(re.search(r"time steps in ([0-9.]+) s", s).group(1))
    print("decode frame %d alone: %.2f s (decoding %.3f s); all %d frames: %.2f s (decoding %.3f s): ratio %.1f" % (
        mid, t_one, dec(o1), T, t_all, dec(o2), dec(o2) / dec(o1)))
    for what in ("encode", "decode"):
        times = {}
        for n in (1, 2):
            if what == "encode":
                cmd = [twc, "encode", pvd, "-o", os.path.join(work, "t%d.twc" % n), "--stream", "--threads", str(n)]
            else:
                cmd = [twc, "decode", out, "-o", os.path.join(work, "all", "t%d.pvd" % n), "--threads", str(n)]
            t, _, o = peak(cmd)
            times[n] = t if what == "encode" else dec(o)
            if what == "decode":
                shutil.rmtree(os.path.join(work, "all"))
                os.makedirs(os.path.join(work, "all"))
        same = ""
        if what == "encode":
            same = ", files identical" if open(os.path.join(work, "t1.twc"), "rb").read() == \
                open(os.path.join(work, "t2.twc"), "rb").read() else ", FILES DIFFER"
        print("%s with 1 thread %.2f s, 2 threads %.2f s: speed-up %.2f%s" % (
            what, times[1], times[2], times[1] / times[2], same))
    print("(work files in %s)" % work)


if __name__ == "__main__":
    main()
