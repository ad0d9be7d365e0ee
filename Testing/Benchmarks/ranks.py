#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""The parallel writer and reader on K ranks against the serial `twc encode`.

    /usr/bin/python3 Testing/Benchmarks/ranks.py --twc build/bin/twc \\
        --plugin build/lib/paraview-5.11/plugins/TWCPlugin/TWCPlugin.so \\
        --mpirun mpirun --pvbatch pvbatch --work /tmp/ranks-work \\
        --sequences /tmp/peers/cow.pvd /tmp/peers/vlasic-crane.pvd /tmp/long4/long.pvd

The long sequence (the last of --sequences unless --timing names another) comes
from make_long_sequence.py, e.g. --tiles 4 --frames 700 (40k points, 700 frames).

1. Targets across ranks. For each sequence, at --rate R and at a KG target (the KG
   error the serial `twc encode --rate R` reached, measured by twc compare): the
   serial `twc encode` (one piece) and `mpirun -np K pvbatch` writes (SaveData to
   .twc, every rank writing its piece) on K = --ranks (default 1, 2, 4) ranks, each
   from a partitioned series of K pieces (make_partitioned_series.py; K = 1 from the
   original .pvd). Each file's bpvf and KG error from `twc compare` against the
   original (one-piece) sequence, the writer's own KG error (WrittenKGError), and
   the relative difference of rate and KG error against the serial file at the
   same target. Single runs, default threads.
2. Wall time on the long sequence: writes at --rate R on K = 1 and 2 ranks with
   NumberofThreads=1 per rank and with the default (0: every core), both ranks counts
   reading the same 2-piece series (1 rank reads it whole), and 1 rank from the
   original .pvd beside them; reads of the 2-piece file (the K = 2 write) on K = 1
   and 2 ranks stepping through every time step, NumberofThreads=1 and default. Median of --repeat (default 2) runs each
   (the first default-thread write of part 1 counts as one of them); the ratio of
   2 ranks over 1 rank. pvbatch's start-up is a trivial script (LoadPlugin, no
   data) on 1 and 2 ranks, timed the same way.

Every wall time is time.perf_counter around the subprocess (mpirun included); the
scripts run by pvbatch also time their own UpdatePipeline calls (rank 0, "in").
Peak memory is GNU time's maximum resident set of the largest process (one rank)
when /usr/bin/time exists. mpirun runs with --bind-to none (--bind-to): Open MPI
4 otherwise binds each of up to 2 ranks to one core, which would leave the
default threads of a single rank on one core.

The partitioned series are written into --work/series unless already there
(their .pvd is written last), up to --jobs at a time, before anything is timed.
Raw numbers: --work/ranks.json, rewritten after every run. Only the standard
library is needed here; the pvbatch scripts are written into --work.
"""
import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

HERE = pathlib.Path(__file__).resolve().parent
PARTITION = HERE.parent / "Python" / "make_partitioned_series.py"

WRITE_SCRIPT = r'''
import json, sys, time
from paraview import servermanager
from paraview.simple import CreateWriter, LoadPlugin, OpenDataFile
plugin, pvd, out, target, value, threads = sys.argv[1:7]
LoadPlugin(plugin, ns=globals())
pm = servermanager.vtkProcessModule.GetProcessModule()
source = OpenDataFile(pvd)
if target == "rate":
    writer = CreateWriter(out, source, Target="Rate", Rate=float(value), NumberofThreads=int(threads))
else:
    writer = CreateWriter(out, source, Target="KG error", KGError=float(value), NumberofThreads=int(threads))
t0 = time.perf_counter()
writer.UpdatePipeline()
seconds = time.perf_counter() - t0
writer.UpdatePropertyInformation()
print("RESULT " + json.dumps({
    "ranks": pm.GetNumberOfLocalPartitions(),
    "seconds_in": seconds,
    "bytes": writer.GetPropertyValue("FileBytes"),
    "rate": writer.GetPropertyValue("BitsPerVertexPerFrame"),
    "kg_error": writer.GetPropertyValue("WrittenKGError"),
    "pieces": writer.GetPropertyValue("WrittenPieces"),
}))
'''

READ_SCRIPT = r'''
import json, sys, time
from paraview import servermanager
from paraview.simple import LoadPlugin, OpenDataFile
plugin, path, threads = sys.argv[1:4]
LoadPlugin(plugin, ns=globals())
pm = servermanager.vtkProcessModule.GetProcessModule()
reader = OpenDataFile(path)
reader.NumberofThreads = int(threads)
times = list(reader.TimestepValues)
t0 = time.perf_counter()
for t in times:
    reader.UpdatePipeline(t)
seconds = time.perf_counter() - t0
reader.UpdatePropertyInformation()
info = reader.GetDataInformation()
print("RESULT " + json.dumps({
    "ranks": pm.GetNumberOfLocalPartitions(),
    "seconds_in": seconds,
    "time_steps": len(times),
    "points": info.GetNumberOfPoints(),
    "cells": info.GetNumberOfCells(),
    "file_pieces": reader.GetPropertyValue("NumberOfFilePieces"),
    "decodes": reader.GetPropertyValue("NumberOfDecodes"),
}))
'''

TRIVIAL_SCRIPT = r'''
import json, sys
from paraview import servermanager
from paraview.simple import LoadPlugin
LoadPlugin(sys.argv[1], ns=globals())
pm = servermanager.vtkProcessModule.GetProcessModule()
print("RESULT " + json.dumps({"ranks": pm.GetNumberOfLocalPartitions()}))
'''


class Bench:
    def __init__(self, a):
        self.a = a
        self.work = pathlib.Path(a.work).resolve()
        (self.work / "out").mkdir(parents=True, exist_ok=True)
        (self.work / "series").mkdir(parents=True, exist_ok=True)
        self.scripts = {}
        for name, text in (("write", WRITE_SCRIPT), ("read", READ_SCRIPT), ("trivial", TRIVIAL_SCRIPT)):
            path = self.work / ("ranks_%s_script.py" % name)
            path.write_text(text.lstrip())
            self.scripts[name] = path
        self.timer = "/usr/bin/time" if os.path.exists("/usr/bin/time") else None
        self.raw = {"command": sys.argv, "runs": [], "serial_kg": {}, "problems": []}
        self.cache = {}  # run key -> [records]
        self.t_start = time.perf_counter()

    def save(self):
        self.raw["total_seconds"] = time.perf_counter() - self.t_start
        (self.work / "ranks.json").write_text(json.dumps(self.raw, indent=1))

    def problem(self, text):
        print("PROBLEM: " + text, file=sys.stderr)
        self.raw["problems"].append(text)

    def execute(self, command, label):
        """Runs command (timed with perf_counter); returns a record with seconds,
        peak_mb, returncode, stdout, stderr, result (the RESULT line's json)."""
        command = [str(c) for c in command]
        full = ([self.timer, "-f", "TWCPEAK %M"] if self.timer else []) + command
        t0 = time.perf_counter()
        try:
            done = subprocess.run(full, capture_output=True, text=True, timeout=self.a.timeout)
            code, out, err = done.returncode, done.stdout, done.stderr
        except subprocess.TimeoutExpired as e:
            code, out, err = "timeout", e.stdout or "", e.stderr or ""
            out = out if isinstance(out, str) else out.decode(errors="replace")
            err = err if isinstance(err, str) else err.decode(errors="replace")
        seconds = time.perf_counter() - t0
        peaks = [int(l.split()[1]) for l in err.splitlines() if l.startswith("TWCPEAK ")]
        rec = {"label": label, "command": command, "seconds": seconds, "returncode": code,
               "peak_mb": peaks[-1] / 1024.0 if peaks else None}
        results = [l for l in out.splitlines() if l.startswith("RESULT ")]
        errors = [l for l in (out + err).splitlines() if " ERR| " in l or "Traceback" in l]
        if results:
            rec["result"] = json.loads(results[-1][len("RESULT "):])
        if code != 0 or errors:
            rec["stderr_tail"] = err[-3000:]
            rec["stdout_tail"] = out[-2000:]
            self.problem("%s: exit %s%s" % (label, code, ("; " + errors[0]) if errors else ""))
        self.raw["runs"].append(rec)
        self.save()
        return rec

    # -- inputs -----------------------------------------------------------------
    def series(self, pvd, k):
        """The .pvd of k pieces: the original for k = 1, else a partitioned series."""
        if k == 1:
            return pathlib.Path(pvd)
        return self.work / "series" / ("%s_p%d.pvd" % (pathlib.Path(pvd).stem, k))

    def partition_all(self, jobs):
        todo = [(pvd, k) for pvd, k in jobs if not self.series(pvd, k).exists()]

        def one(job):
            pvd, k = job
            return self.execute([self.a.python, PARTITION, pvd, self.series(pvd, k), k],
                                "partition %s into %d" % (pathlib.Path(pvd).stem, k))

        with ThreadPoolExecutor(max(1, self.a.jobs)) as pool:
            for rec in pool.map(one, todo):
                print("%s: %.1f s" % (rec["label"], rec["seconds"]), flush=True)

    # -- runs -------------------------------------------------------------------
    def mpirun(self, k):
        return [self.a.mpirun, "--allow-run-as-root", "--oversubscribe", "--bind-to", self.a.bind_to,
                "-np", k, self.a.pvbatch]

    def compare(self, pvd, twc):
        done = subprocess.run([self.a.twc, "compare", pvd, twc, "--json"], capture_output=True, text=True)
        if done.returncode != 0:
            self.problem("twc compare %s %s: %s" % (pvd, twc, done.stderr.strip()[-500:]))
            return None
        return json.loads(done.stdout)

    def serial(self, pvd, target, value):
        name = pathlib.Path(pvd).stem
        key = ("serial", name, target, value)
        if key not in self.cache:
            out = self.work / "out" / ("%s_%s_serial.twc" % (name, target))
            option = "--rate" if target == "rate" else "--kg-error"
            rec = self.execute([self.a.twc, "encode", pvd, "-o", out, option, "%.9g" % value],
                               "serial %s %s %.6g" % (name, target, value))
            rec.update(kind="serial", sequence=name, target=target, value=value, ranks=0, threads=0)
            if rec["returncode"] == 0:
                rec["compare"] = self.compare(pvd, out)
            self.save()
            self.cache[key] = [rec]
        return self.cache[key][0]

    def write(self, pvd, target, value, k, threads, runs=1, pieces=None):
        """At least `runs` pvbatch writes of this configuration, on k ranks from the
        series of `pieces` pieces (default k); returns them all."""
        name = pathlib.Path(pvd).stem
        pieces = k if pieces is None else pieces
        key = ("write", name, target, value, k, threads, pieces)
        done = self.cache.setdefault(key, [])
        while len(done) < runs:
            out = self.work / "out" / ("%s_%s_k%d_t%d_p%d_r%d.twc" % (name, target, k, threads, pieces,
                                                                    len(done)))
            if out.exists():
                out.unlink()
            rec = self.execute(self.mpirun(k) + [self.scripts["write"], self.a.plugin, self.series(pvd, pieces),
                                                 out, target, "%.9g" % value, threads],
                               "write %s %s %.6g K=%d threads=%d from %d pieces run %d" % (
                                   name, target, value, k, threads, pieces, len(done) + 1))
            rec.update(kind="write", sequence=name, target=target, value=value, ranks=k, threads=threads,
                       pieces=pieces, file=str(out))
            # Only the first run of a configuration is compared (the file is the same).
            if rec["returncode"] == 0 and out.exists() and not done:
                rec["compare"] = self.compare(pvd, out)
            self.save()
            done.append(rec)
        return done

    def read(self, twc, k, threads, runs):
        key = ("read", str(twc), k, threads)
        done = self.cache.setdefault(key, [])
        while len(done) < runs:
            rec = self.execute(self.mpirun(k) + [self.scripts["read"], self.a.plugin, twc, threads],
                               "read %s K=%d threads=%d run %d" % (pathlib.Path(twc).name, k, threads,
                                                                  len(done) + 1))
            rec.update(kind="read", file=str(twc), ranks=k, threads=threads)
            self.save()
            done.append(rec)
        return done

    def trivial(self, k, runs):
        done = []
        for r in range(runs):
            rec = self.execute(self.mpirun(k) + [self.scripts["trivial"], self.a.plugin],
                               "pvbatch start-up K=%d run %d" % (k, r + 1))
            rec.update(kind="startup", ranks=k)
            done.append(rec)
        return done


def rel(x, ref):
    if x is None or ref in (None, 0):
        return None
    return 100.0 * (x - ref) / ref


def fmt(x, spec="%.4f"):
    return "—" if x is None else spec % x


def fmt_rel(x):
    return "—" if x is None else "%+.2f %%" % x


def median(recs, field="seconds"):
    values = [r.get(field) if field == "seconds" else (r.get("result") or {}).get(field) for r in recs
              if r["returncode"] == 0]
    values = [v for v in values if v is not None]
    return statistics.median(values) if values else None


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--twc", required=True)
    p.add_argument("--plugin", required=True)
    p.add_argument("--mpirun", default="mpirun")
    p.add_argument("--pvbatch", default="pvbatch")
    p.add_argument("--work", required=True)
    p.add_argument("--sequences", nargs="+", required=True, help=".pvd files (the long one last)")
    p.add_argument("--timing", help="the sequence of part 2 (default: the last of --sequences)")
    p.add_argument("--python", default="/usr/bin/python3", help="runs make_partitioned_series.py")
    p.add_argument("--rate", type=float, default=2.0)
    p.add_argument("--ranks", type=int, nargs="+", default=[1, 2, 4])
    p.add_argument("--repeat", type=int, default=2, help="runs per timed configuration of part 2")
    p.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="partitions written at once")
    p.add_argument("--bind-to", default="none", help="mpirun --bind-to")
    p.add_argument("--timeout", type=float, default=1800)
    p.add_argument("--skip-targets", action="store_true")
    p.add_argument("--skip-timing", action="store_true")
    a = p.parse_args()
    a.twc = str(pathlib.Path(a.twc).resolve())
    a.plugin = str(pathlib.Path(a.plugin).resolve())
    a.sequences = [str(pathlib.Path(s).resolve()) for s in a.sequences]
    a.timing = str(pathlib.Path(a.timing).resolve()) if a.timing else a.sequences[-1]
    b = Bench(a)
    R = a.rate

    # Every partitioned series first, before anything is timed.
    jobs = [(s, k) for s in a.sequences for k in a.ranks if k > 1]
    if not a.skip_timing:
        jobs.append((a.timing, 2))
    b.partition_all(sorted(set(jobs), key=lambda j: (j[0], j[1])))

    out = []
    if not a.skip_targets:
        out.append("## 1. Targets across ranks (--rate %g and the serial KG error at that rate)\n" % R)
        out.append("Single runs; pvbatch writes with the default threads (0). bpvf and KG from `twc compare` "
                   "against the original one-piece sequence; Δ against the serial `twc encode` at the same "
                   "target. K = 1 reads the original .pvd, K > 1 a series of K pieces.\n")
        out.append("| sequence | target | run | pieces | bpvf | KG % (compare) | KG % (writer) | Δ rate | Δ KG | wall s |")
        out.append("|---|---|---|---|---|---|---|---|---|---|")
        for pvd in a.sequences:
            name = pathlib.Path(pvd).stem
            s_rate = b.serial(pvd, "rate", R)
            kg = (s_rate.get("compare") or {}).get("kg_error_percent")
            b.raw["serial_kg"][name] = kg
            targets = [("rate", R)] + ([("kg", kg)] if kg else [])
            for target, value in targets:
                s = b.serial(pvd, target, value)
                sc = s.get("compare") or {}
                tlabel = "rate %g" % value if target == "rate" else "KG %.4f %%" % value
                out.append("| %s | %s | serial encode | 1 | %s | %s | — | — | — | %.1f |" % (
                    name, tlabel, fmt(sc.get("bpvf")), fmt(sc.get("kg_error_percent")), s["seconds"]))
                for k in a.ranks:
                    w = b.write(pvd, target, value, k, 0)[0]
                    c = w.get("compare") or {}
                    res = w.get("result") or {}
                    bad = "" if w["returncode"] == 0 else " (exit %s)" % w["returncode"]
                    out.append("| %s | %s | pvbatch K=%d%s | %s | %s | %s | %s | %s | %s | %.1f |" % (
                        name, tlabel, k, bad, res.get("pieces", "—"), fmt(c.get("bpvf")),
                        fmt(c.get("kg_error_percent")), fmt(res.get("kg_error")),
                        fmt_rel(rel(c.get("bpvf"), sc.get("bpvf"))),
                        fmt_rel(rel(c.get("kg_error_percent"), sc.get("kg_error_percent"))), w["seconds"]))
                    # The target missed by more than 1 %?
                    reached = c.get("bpvf") if target == "rate" else c.get("kg_error_percent")
                    if reached is not None and abs(reached / value - 1) > 0.01:
                        b.problem("%s %s K=%d: reached %.4f against the target %.4f (%+.2f %%)" % (
                            name, tlabel, k, reached, value, 100 * (reached / value - 1)))
                sreached = sc.get("bpvf") if target == "rate" else sc.get("kg_error_percent")
                if sreached is not None and abs(sreached / value - 1) > 0.01:
                    b.problem("%s %s serial: reached %.4f against the target %.4f" % (name, tlabel, sreached, value))
                print("\n".join(out[-(len(a.ranks) + 1):]), flush=True)
        out.append("")

    if not a.skip_timing:
        pvd, name = a.timing, pathlib.Path(a.timing).stem
        n = a.repeat
        out.append("## 2. Wall time on %s (rate %g)\n" % (name, R))
        out.append("Median of %d runs (perf_counter around mpirun; \"in\": the script's own UpdatePipeline "
                   "time on rank 0); peak MB: the largest process. 2 cores; --bind-to %s.\n" % (n, a.bind_to))
        start = {k: b.trivial(k, n) for k in (1, 2)}
        out.append("pvbatch start-up (LoadPlugin, no data): K=1 %.2f s, K=2 %.2f s\n" % (
            median(start[1]), median(start[2])))
        out.append("Both ranks counts of a row read the same input: the 2-piece series (the pieces of "
                   "a parallel solver, which 1 rank reads whole), or the original one-piece .pvd on 1 "
                   "rank against the series on 2. Ratios: of the wall times, of the scripts' own time "
                   "(\"in\"), and of the wall times less the start-up (\"work\").\n")
        out.append("| what | threads per rank | K=1 s (in) | K=2 s (in) | 2 ranks / 1 rank: wall, in, work "
                   "| peak MB K=1, K=2 |")
        out.append("|---|---|---|---|---|---|")
        writes = {}
        for threads in (1, 0):
            writes["write, both from the 2-piece series", threads] = (
                b.write(pvd, "rate", R, 1, threads, runs=n, pieces=2), b.write(pvd, "rate", R, 2, threads, runs=n))
            writes["write, K=1 from the original", threads] = (
                b.write(pvd, "rate", R, 1, threads, runs=n), writes["write, both from the 2-piece series", threads][1])
        two_piece = writes["write, both from the 2-piece series", 0][1][0]["file"]
        reads = {}
        for threads in (1, 0):
            reads["read the 2-piece file, every step", threads] = (
                b.read(two_piece, 1, threads, n), b.read(two_piece, 2, threads, n))
        s1, s2 = median(start[1]), median(start[2])
        for table in (writes, reads):
            for (what, threads), (one, two) in table.items():
                m1, m2 = median(one), median(two)
                i1, i2 = median(one, "seconds_in"), median(two, "seconds_in")
                p1 = max([r["peak_mb"] or 0 for r in one]) or None
                p2 = max([r["peak_mb"] or 0 for r in two]) or None
                ratio = "%.2f, %.2f, %.2f" % (m2 / m1, i2 / i1, (m2 - s2) / (m1 - s1)) \
                    if m1 and m2 and i1 and i2 and s1 and s2 else "—"
                out.append("| %s | %s | %s (%s) | %s (%s) | %s | %s, %s |" % (
                    what, "1" if threads == 1 else "0 (all cores)", fmt(m1, "%.1f"), fmt(i1, "%.1f"),
                    fmt(m2, "%.1f"), fmt(i2, "%.1f"), ratio, fmt(p1, "%.0f"), fmt(p2, "%.0f")))
        for (what, threads), pair in reads.items():
            for k, recs in zip((1, 2), pair):
                res = recs[0].get("result") or {}
                out.append("\nread K=%d threads=%d: %s time steps, %s points, %s decodes (rank 0), %s file "
                           "pieces" % (k, threads, res.get("time_steps"), res.get("points"), res.get("decodes"),
                                       res.get("file_pieces")))
        out.append("\nAll runs (s): " + "; ".join(
            "%s %s" % (r["label"], "%.1f" % r["seconds"]) for r in b.raw["runs"]
            if r.get("kind") in ("write", "read", "startup") and "K=" in r["label"] and
            (r.get("kind") != "write" or r.get("sequence") == name and r.get("target") == "rate")))
    b.raw["tables"] = "\n".join(out)
    b.save()
    print("\n" + "\n".join(out))
    if b.raw["problems"]:
        print("\nProblems:\n" + "\n".join("- " + x for x in b.raw["problems"]))
    print("\ntotal %.0f s; raw numbers in %s" % (time.perf_counter() - b.t_start, b.work / "ranks.json"))


if __name__ == "__main__":
    main()
