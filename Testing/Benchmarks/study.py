#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Reproduce Payan & Antonini 2007, Figs. 10-15, on the shared sequences.

    /usr/bin/python3 Testing/Benchmarks/study.py --twc BUILD/bin/twc \\
        --shared ../shared/data --out /tmp/study \\
        [--sequences cow,horse-gallop,dance,vlasic-crane] [--rates 0.5,1,2,4,8] \\
        [--studies schemes,levels,allocation] [--jobs 2] [--quick] \\
        [--paper-coding] [--csv-dir DIR] [--image-dir DIR] [--no-plots] [--from-csv]

Three studies, each one CSV (study-<name>.csv) and two PNG plots
(study-<name>.png: KG error against the actual rate, log scale; and
study-<name>-ratio.png: KG error relative to a reference at equal rate):

  schemes     KG error against bpvf for the lifting schemes [2,0] [2,2] [4,2]
              [6,2] at 3 levels (the paper's Figs. 10-12)
  levels      KG error against bpvf for [4,2] at 1 .. min(7, floor(log2 T))
              levels and at --levels auto (Figs. 13-15)
  allocation  [4,2], 4 levels: --allocation model, uniform, model with
              --paper-weights, and every other allocation `twc --help` lists
              (e.g. operational)

Every encode is a `twc encode INPUT -o X.twc --rate R ...`; its rate and KG error
come from `twc compare INPUT X.twc --json` (every byte counted), the levels it used
from `twc info X.twc --json`, encode_seconds from the encoder's own "encode ... s"
(reading the input excluded). The binary is copied into OUT first, so a rebuild
during the run cannot mix two versions. Each sequence is converted once from
SHARED/<name>/*.npz into OUT/data/<name>/<name>.pvd with Testing/tools/npz_to_series.py.

  --quick      a tiny subset: horse-gallop only (unless --sequences), rates 1,4
               (unless --rates), schemes [2,0] and [4,2], levels 1, 4 and auto
  --jobs N     parallel encodes (default 2)
  --paper-coding  pass --paper to every encode (the subbands coded as the paper does,
               not from mesh neighbours); the outputs are then named study-<name>-paper.*
  --from-csv   encode nothing: read the CSVs in --csv-dir and redo the summary and plots
  --no-plots   CSVs and summary only (no matplotlib needed)

A summary with the equal-rate tables is printed and written to OUT/summary.md
(OUT/summary-paper.md with --paper-coding).
Needs Debian's /usr/bin/python3 with python3-paraview and python3-numpy (for the
conversion) and python3-matplotlib (for the plots only).
"""
import argparse
import concurrent.futures
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
NPZ_TO_SERIES = os.path.join(HERE, "..", "tools", "npz_to_series.py")

SCHEMES = ["2,0", "2,2", "4,2", "6,2"]
DEFAULT_SEQUENCES = ["cow", "horse-gallop", "dance", "vlasic-crane"]
DEFAULT_RATES = [0.5, 1, 2, 4, 8]
STUDIES = ["schemes", "levels", "allocation"]
COLUMNS = ["sequence", "scheme", "levels", "allocation", "target_bpvf", "actual_bpvf",
           "kg_error_percent", "encode_seconds", "levels_used", "coding", "rmse",
           "max_error_relative_to_diagonal", "status"]
RATE_TOLERANCE = 0.02  # issue 3: the target rate met within 2%
RATIO_CLIP = 1.8  # the top of the y axis of the ratio plots


def fail(message):
    sys.exit("study.py: " + message)


def log(message):
    print(message, flush=True)


def have_matplotlib():
    try:
        import matplotlib  # noqa: F401
        return True
    except ImportError:
        return False


MATPLOTLIB_MISSING = ("matplotlib is missing: install Debian's python3-matplotlib "
                      "(apt-get install python3-matplotlib) and run with /usr/bin/python3, "
                      "or pass --no-plots for the CSVs and summary only")


# ---------------------------------------------------------------- the twc tool

def allocations_of(twc):
    """Allocation names that `twc --help` lists: the usage's model|uniform|... and
    every 'quoted' name in the description of --allocation."""
    try:
        text = subprocess.run([twc, "--help"], capture_output=True, text=True,
                              timeout=60).stdout
    except (OSError, subprocess.SubprocessError) as error:
        fail("cannot run %s --help: %s" % (twc, error))
    names = []
    usage = re.search(r"--allocation\s+([a-z|]+)\]", text)
    if usage:
        names += usage.group(1).split("|")
    lines = text.splitlines()
    for i, line in enumerate(lines):
        if re.match(r"\s*--allocation\s", line):
            block = [line]
            for nxt in lines[i + 1:]:
                if re.match(r"\s*--", nxt) or not nxt.startswith(" ") or not nxt.strip():
                    break
                block.append(nxt)
            for name in re.findall(r"'([a-z][a-z-]*)'", " ".join(block)):
                names.append(name)
    unique = []
    for name in names:
        if name not in unique:
            unique.append(name)
    return unique or ["model", "uniform"]


def describe(twc):
    """Which codec was measured: the binary's checksum and the checkout's commit."""
    import hashlib
    with open(twc, "rb") as f:
        digest = hashlib.sha256(f.read()).hexdigest()[:16]
    text = "twc binary sha256 %s" % digest
    try:
        head = subprocess.run(["git", "-C", HERE, "rev-parse", "--short", "HEAD"],
                              capture_output=True, text=True, timeout=30).stdout.strip()
        dirty = subprocess.run(["git", "-C", HERE, "status", "--porcelain", "--untracked-files=no",
                                "--", os.path.join(HERE, "..", "..")],
                               capture_output=True, text=True, timeout=30).stdout.split("\n")
        dirty = [line[3:] for line in dirty if line.strip()]
        if head:
            text += "; checkout at %s" % head + (
                " with local changes to %s" % ", ".join(dirty) if dirty else "")
    except (OSError, subprocess.SubprocessError):
        pass
    return text


def run(command, timeout):
    return subprocess.run(command, capture_output=True, text=True, timeout=timeout)


def encode_one(twc, pvd, work, job, paper_coding):
    """Encode one configuration and measure it; returns a CSV row (a dict)."""
    seq, scheme, levels, allocation, rate = job
    row = {"sequence": seq, "scheme": "[%s]" % scheme, "levels": str(levels),
           "allocation": allocation, "target_bpvf": fmt(rate),
           "coding": "paper" if paper_coding else "default"}
    name = "%s_%s_%s_%s_%s.twc" % (seq, scheme.replace(",", ""), levels, allocation, fmt(rate))
    out = os.path.join(work, name)
    command = [twc, "encode", pvd, "-o", out, "--rate", fmt(rate), "--wavelet", scheme,
               "--levels", str(levels)]
    base, _, option = allocation.partition("+")
    command += ["--allocation", base]
    if option == "paper-weights":
        command.append("--paper-weights")
    if paper_coding:
        command.append("--paper")
    start = time.monotonic()
    try:
        done = run(command, 1800)
    except subprocess.TimeoutExpired:
        row["status"] = "encode timed out"
        return row
    wall = time.monotonic() - start
    if done.returncode != 0:
        message = (done.stderr.strip() or done.stdout.strip()).splitlines()
        row["status"] = "encode failed: " + (message[-1] if message else "exit %d" % done.returncode)
        return row
    reported = re.search(r"encode ([0-9.]+) s", done.stdout)
    row["encode_seconds"] = "%.3f" % (float(reported.group(1)) if reported else wall)
    try:
        compared = json.loads(run([twc, "compare", pvd, out, "--json"], 1800).stdout)
        info = json.loads(run([twc, "info", out, "--json"], 600).stdout)
    except (ValueError, subprocess.SubprocessError) as error:
        row["status"] = "compare/info failed: %s" % error
        return row
    finally:
        if os.path.exists(out):
            os.remove(out)
    row["actual_bpvf"] = "%.5f" % compared["bpvf"]
    row["kg_error_percent"] = "%.5f" % compared["kg_error_percent"]
    row["rmse"] = "%.6g" % compared["rmse"]
    row["max_error_relative_to_diagonal"] = "%.6g" % compared["max_error_relative_to_diagonal"]
    row["levels_used"] = str(info.get("levels", ""))
    miss = compared["bpvf"] / rate - 1
    row["status"] = "ok" if abs(miss) <= RATE_TOLERANCE else "rate miss %+.1f%%" % (100 * miss)
    return row


def fmt(x):
    return ("%g" % x) if isinstance(x, float) else str(x)


# ---------------------------------------------------------------- sequences

def find_npz(shared, seq):
    folder = os.path.join(shared, seq)
    if not os.path.isdir(folder):
        fail("no folder %s (is --shared right?)" % folder)
    own = os.path.join(folder, seq + ".npz")
    if os.path.exists(own):
        return own
    found = sorted(f for f in os.listdir(folder) if f.endswith(".npz"))
    if len(found) != 1:
        fail("%s: expected one .npz, found %s" % (folder, found or "none"))
    return os.path.join(folder, found[0])


def time_steps(shared, seq, npz):
    stats = os.path.join(shared, seq, "stats.json")
    try:
        with open(stats) as f:
            return int(json.load(f)["T"])
    except (OSError, ValueError, KeyError):
        import numpy as np
        return int(np.load(npz)["positions"].shape[0])


def convert(npz, pvd):
    if os.path.exists(pvd):
        return
    os.makedirs(os.path.dirname(pvd), exist_ok=True)
    log("converting %s -> %s" % (npz, pvd))
    done = subprocess.run([sys.executable, NPZ_TO_SERIES, npz, pvd], capture_output=True, text=True)
    if done.returncode != 0:
        fail("conversion of %s failed:\n%s" % (npz, done.stderr))


# ---------------------------------------------------------------- the studies

def study_configs(study, T, schemes, levels_list, allocations):
    """(scheme, levels, allocation) of one study on a sequence of T time steps."""
    if study == "schemes":
        return [(s, 3, "model") for s in schemes]
    if study == "levels":
        top = min(7, int(math.floor(math.log2(T))))
        ns = [n for n in levels_list if n == "auto" or n <= top] if levels_list else \
            list(range(1, top + 1)) + ["auto"]
        return [("4,2", n, "model") for n in ns]
    if study == "allocation":
        return [("4,2", 4, a) for a in allocations]
    raise ValueError(study)


def measure(args, twc, sequences, rates, studies, schemes, levels_list, allocations):
    work = os.path.join(args.out, "encoded")
    os.makedirs(work, exist_ok=True)
    plan = {}  # study -> list of job keys, in order
    inputs = {}
    for seq in sequences:
        npz = find_npz(args.shared, seq)
        T = time_steps(args.shared, seq, npz)
        pvd = os.path.join(args.out, "data", seq, seq + ".pvd")
        convert(npz, pvd)
        inputs[seq] = pvd
        for study in studies:
            for scheme, levels, allocation in study_configs(study, T, schemes, levels_list, allocations):
                for rate in rates:
                    plan.setdefault(study, []).append((seq, scheme, levels, allocation, rate))
    unique = []
    for keys in plan.values():
        for key in keys:
            if key not in unique:
                unique.append(key)
    # Slow ones first so that the two workers finish together.
    sizes = {seq: sum(os.path.getsize(os.path.join(root, f)) for root, _, files in
                      os.walk(os.path.dirname(pvd)) for f in files) for seq, pvd in inputs.items()}
    unique.sort(key=lambda k: (k[3].startswith("operational"), sizes[k[0]]), reverse=True)
    log("%d encodes (%d rows over %d studies), %d at a time"
        % (len(unique), sum(len(v) for v in plan.values()), len(plan), args.jobs))
    results = {}
    lock = threading.Lock()
    start = time.monotonic()

    def task(key):
        row = encode_one(twc, inputs[key[0]], work, key, args.paper_coding)
        with lock:
            results[key] = row
            log("[%3d/%d %5.0f s] %-13s [%s] levels %-4s %-20s %4s bpvf -> %s"
                % (len(results), len(unique), time.monotonic() - start, key[0], key[1], key[2],
                   key[3], fmt(key[4]),
                   ("%s bpvf, KG %s%%" % (row["actual_bpvf"], row["kg_error_percent"])
                    if row.get("kg_error_percent") else "") +
                   ("" if row["status"] == "ok" else "  (" + row["status"] + ")")))

    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        for future in [pool.submit(task, key) for key in unique]:
            future.result()
    shutil.rmtree(work, ignore_errors=True)
    tables = {study: [dict(results[key]) for key in keys] for study, keys in plan.items()}
    return tables, time.monotonic() - start


def write_csv(path, rows):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS, lineterminator="\n")
        writer.writeheader()
        for row in rows:
            writer.writerow({c: row.get(c, "") for c in COLUMNS})


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


# ---------------------------------------------------------------- analysis

def curve(rows, **match):
    """(actual_bpvf, kg, levels_used, target_bpvf) of the measured rows that match, by rate."""
    points = []
    for r in rows:
        if all(r[k] == v for k, v in match.items()) and r.get("kg_error_percent"):
            points.append((float(r["actual_bpvf"]), float(r["kg_error_percent"]), r.get("levels_used", ""),
                           float(r["target_bpvf"])))
    return sorted(points)


def kg_at(points, rate):
    """KG error at exactly `rate`, interpolated log-log between the measured points
    (extrapolated along the nearest segment up to 5% outside them)."""
    if not points:
        return None
    if len(points) == 1:
        return points[0][1] if abs(points[0][0] / rate - 1) <= RATE_TOLERANCE else None
    if rate < points[0][0] * 0.95 or rate > points[-1][0] * 1.05:
        return None
    for i in range(len(points) - 1):
        if points[i + 1][0] >= rate or i == len(points) - 2:
            (r0, k0), (r1, k1) = points[i][:2], points[i + 1][:2]
            if r1 == r0:
                return k0
            t = (math.log(rate) - math.log(r0)) / (math.log(r1) - math.log(r0))
            return math.exp(math.log(k0) + t * (math.log(k1) - math.log(k0)))
    return None


def non_monotone(points):
    """Pairs of consecutive points where more bits gave no smaller KG error."""
    return [(a, b) for a, b in zip(points, points[1:]) if b[1] >= a[1]]


def num(x, digits=3):
    return "—" if x is None else ("%#.*g" % (digits, x)).rstrip(".")


def series_of(study, rows):
    """(label, match) of each curve of a study, in the order of the CSV."""
    labels = []
    for r in rows:
        if study == "schemes":
            item = (r["scheme"], {"scheme": r["scheme"]})
        elif study == "levels":
            item = ("auto" if r["levels"] == "auto" else "N=" + r["levels"], {"levels": r["levels"]})
        else:
            item = (r["allocation"], {"allocation": r["allocation"]})
        if item[0] not in [l for l, _ in labels]:
            labels.append(item)
    return labels


def reference_of(study):
    return {"schemes": "[4,2]", "levels": "N=4", "allocation": "model"}[study]


def summarize(tables, rates, elapsed=None, version=None):
    lines = []
    out = lines.append
    if version:
        out(version + "\n")
    anomalies = []
    for study, rows in tables.items():
        sequences = []
        for r in rows:
            if r["sequence"] not in sequences:
                sequences.append(r["sequence"])
        series = series_of(study, rows)
        ref = reference_of(study)
        out("## %s: KG error (%%) at the target rate, interpolated at equal rate\n" % study)
        out("Ratio columns: KG / KG of %s at the same rate.\n" % ref)
        has_auto = any(l == "auto" for l, _ in series)
        header = ["sequence", "bpvf"] + [l for l, _ in series] + ["best"] + \
            (["auto / best"] if has_auto else [])
        out("| " + " | ".join(header) + " |")
        out("|" + "---|" * len(header))
        for seq in sequences:
            curves = {l: curve(rows, sequence=seq, **m) for l, m in series}
            for label, pts in curves.items():
                for a, b in non_monotone(pts):
                    anomalies.append("%s %s %s: KG %.4g%% at %.3f bpvf but %.4g%% at %.3f bpvf"
                                     % (study, seq, label, a[1], a[0], b[1], b[0]))
            for rate in rates:
                # Only where that target was met: no interpolation across a failed encode.
                values = {l: kg_at(p, rate) if any(pt[3] == rate for pt in p) else None
                          for l, p in curves.items()}
                fixed = {l: v for l, v in values.items() if v is not None and l != "auto"}
                if not fixed:
                    continue
                best = min(fixed, key=fixed.get)
                cells = []
                for label, _ in series:
                    v = values[label]
                    r0 = values.get(ref)
                    cell = num(v)
                    if v is not None and r0 and label != ref:
                        cell += " (%.2f)" % (v / r0)
                    if label == "auto":
                        used = [p[2] for p in curves[label] if abs(p[0] / rate - 1) <= 0.05]
                        if used:
                            cell += " [N=%s]" % used[0]
                    cells.append(cell)
                if has_auto:
                    auto = values.get("auto")
                    cells.append(best)
                    best = ("%.2f" % (auto / fixed[best])) if auto else "—"
                out("| %s | %s | %s | %s |" % (seq, fmt(rate), " | ".join(cells), best))
        out("")
        for r in rows:
            if r.get("status", "ok") != "ok":
                anomalies.append("%s %s [%s] levels %s %s at %s bpvf: %s"
                                 % (study, r["sequence"], r["scheme"].strip("[]"), r["levels"],
                                    r["allocation"], r["target_bpvf"], r["status"]))
    worst = []
    for rows in tables.values():
        for r in rows:
            if r.get("actual_bpvf"):
                worst.append((abs(float(r["actual_bpvf"]) / float(r["target_bpvf"]) - 1), r))
    if worst:
        miss, r = max(worst, key=lambda x: x[0])
        out("Largest rate miss: %.2f%% (%s [%s] levels %s %s at %s bpvf: %s).\n"
            % (100 * miss, r["sequence"], r["scheme"].strip("[]"), r["levels"], r["allocation"],
               r["target_bpvf"], r["actual_bpvf"]))
    seconds = {}
    for rows in tables.values():
        for r in rows:
            if r.get("encode_seconds"):
                seconds.setdefault(r["allocation"], []).append(float(r["encode_seconds"]))
    if seconds:
        out("Mean encode seconds by allocation: " + ", ".join(
            "%s %.2f" % (a, sum(v) / len(v)) for a, v in seconds.items()) + ".\n")
    if elapsed is not None:
        out("Wall time of the encodes: %.0f s.\n" % elapsed)
    out("## Anomalies\n")
    out("\n".join("- " + a for a in sorted(set(anomalies))) if anomalies else "none")
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------- plots

def plot(tables, image_dir, rates, suffix_name=""):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FixedLocator, NullLocator, FormatStrFormatter

    os.makedirs(image_dir, exist_ok=True)
    titles = {"schemes": "lifting schemes, 3 levels (cf. paper Figs. 10-12)",
              "levels": "[4,2], number of levels N (cf. paper Figs. 13-15)",
              "allocation": "[4,2], 4 levels: bit allocation"}
    if suffix_name:
        titles = {k: v + ", paper's coding" for k, v in titles.items()}
    written = []
    for study, rows in tables.items():
        sequences = []
        for r in rows:
            if r["sequence"] not in sequences:
                sequences.append(r["sequence"])
        series = series_of(study, rows)
        ref = reference_of(study)
        if study == "levels":
            fixed = [l for l, _ in series if l != "auto"]
            cmap = plt.get_cmap("viridis")
            colors = {l: cmap(i / max(1, len(fixed) - 1) * 0.9) for i, l in enumerate(fixed)}
            colors["auto"] = "black"
        else:
            cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
            colors = {l: cycle[i % len(cycle)] for i, (l, _) in enumerate(series)}
        markers = "os^Dv<>ph*"
        for kind in ("kg", "ratio"):
            ncols = 2 if len(sequences) > 1 else 1
            nrows = (len(sequences) + ncols - 1) // ncols
            fig, axes = plt.subplots(nrows, ncols, figsize=(5.2 * ncols, 3.9 * nrows), squeeze=False)
            for ax, seq in zip(axes.flat, sequences):
                curves = {l: curve(rows, sequence=seq, **m) for l, m in series}
                for i, (label, _) in enumerate(series):
                    pts = curves[label]
                    if not pts:
                        continue
                    if kind == "kg":
                        xs, ys = [p[0] for p in pts], [p[1] for p in pts]
                    else:
                        xs, ys = [], []
                        for p in pts:
                            r0 = kg_at(curves.get(ref, []), p[0])
                            if r0:
                                xs.append(p[0])
                                ys.append(p[1] / r0)
                        if not xs:
                            continue
                    style = dict(color=colors[label], marker=markers[i % len(markers)], markersize=4,
                                 linewidth=1.3, label=label)
                    if label == "auto":
                        style.update(linestyle="--", markersize=6, markerfacecolor="none")
                    ax.plot(xs, ys, **style)
                    if label == "auto":
                        for x, y, p in zip(xs, ys, pts):
                            ax.annotate(p[2], (x, y), textcoords="offset points", xytext=(4, 4),
                                        fontsize=7)
                ax.set_xscale("log", base=2)
                ax.xaxis.set_major_locator(FixedLocator(rates))
                ax.xaxis.set_minor_locator(NullLocator())
                ax.xaxis.set_major_formatter(FormatStrFormatter("%g"))
                if kind == "kg":
                    ax.set_yscale("log")
                    ax.set_ylabel("KG error (%)")
                else:
                    ax.axhline(1.0, color="grey", linewidth=0.8)
                    ax.set_ylabel("KG error / KG of %s" % ref)
                    low, high = ax.get_ylim()
                    if high > RATIO_CLIP:  # keep the close curves readable
                        ax.set_ylim(low, RATIO_CLIP)
                        ax.text(0.01, 0.99, "clipped at %g" % RATIO_CLIP, transform=ax.transAxes,
                                fontsize=7, va="top", color="grey")
                ax.set_xlabel("bits per vertex per frame (actual)")
                ax.set_title(seq, fontsize=10)
                ax.grid(True, which="both", alpha=0.3)
                ax.legend(fontsize=7, ncol=2 if len(series) > 4 else 1)
            for ax in list(axes.flat)[len(sequences):]:
                ax.set_visible(False)
            suffix = "" if kind == "kg" else " — relative to %s at equal rate" % ref
            fig.suptitle("KG error vs rate: " + titles[study] + suffix, fontsize=10)
            fig.tight_layout()
            name = os.path.join(image_dir, "study-%s%s%s.png"
                                % (study, suffix_name, "" if kind == "kg" else "-ratio"))
            fig.savefig(name, dpi=80)
            plt.close(fig)
            written.append(name)
    return written


# ---------------------------------------------------------------- main

def parse_list(text, kind):
    try:
        return [kind(x) for x in text.split(",") if x.strip()]
    except ValueError:
        fail("cannot read the list '%s'" % text)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter,
                                     epilog=__doc__.split("\n\n", 1)[1])
    parser.add_argument("--twc", help="the twc binary")
    parser.add_argument("--shared", default=os.path.join(HERE, "..", "..", "..", "shared", "data"),
                        help="the shared data folder (default ../shared/data beside the checkout)")
    parser.add_argument("--out", required=True, help="working folder: converted inputs, summary.md")
    parser.add_argument("--sequences")
    parser.add_argument("--rates")
    parser.add_argument("--studies", default=",".join(STUDIES))
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--csv-dir", help="where the CSVs go (default OUT)")
    parser.add_argument("--image-dir", help="where the PNGs go (default OUT)")
    parser.add_argument("--no-plots", action="store_true")
    parser.add_argument("--from-csv", action="store_true")
    parser.add_argument("--paper-coding", action="store_true")
    args = parser.parse_args()

    args.out = os.path.abspath(args.out)
    csv_dir = os.path.abspath(args.csv_dir or args.out)
    image_dir = os.path.abspath(args.image_dir or args.out)
    studies = parse_list(args.studies, str)
    for s in studies:
        if s not in STUDIES:
            fail("unknown study '%s': choose among %s" % (s, ", ".join(STUDIES)))
    sequences = parse_list(args.sequences, str) if args.sequences else \
        (["horse-gallop"] if args.quick else DEFAULT_SEQUENCES)
    rates = parse_list(args.rates, float) if args.rates else ([1.0, 4.0] if args.quick else DEFAULT_RATES)
    rates = [int(r) if r == int(r) else r for r in rates]
    schemes = ["2,0", "4,2"] if args.quick else SCHEMES
    levels_list = [1, 4, "auto"] if args.quick else None
    plots = not args.no_plots
    if plots and not have_matplotlib():
        log("study.py: warning: " + MATPLOTLIB_MISSING + "; the CSVs will still be written")
    if args.jobs < 1:
        fail("--jobs must be at least 1")
    os.makedirs(args.out, exist_ok=True)

    tag = "-paper" if args.paper_coding else ""
    elapsed = None
    version = None
    if args.from_csv:
        tables = {}
        for study in studies:
            path = os.path.join(csv_dir, "study-%s%s.csv" % (study, tag))
            if os.path.exists(path):
                tables[study] = read_csv(path)
        if not tables:
            fail("no study-*.csv in %s" % csv_dir)
        rates = sorted({float(r["target_bpvf"]) for rows in tables.values() for r in rows})
        rates = [int(r) if r == int(r) else r for r in rates]
    else:
        if not args.twc:
            fail("--twc is required (unless --from-csv)")
        if not os.access(args.twc, os.X_OK):
            fail("%s is not an executable" % args.twc)
        twc = os.path.join(args.out, "twc")
        shutil.copy2(args.twc, twc)  # a snapshot: a concurrent rebuild cannot change it mid-run
        version = describe(twc)
        log(version)
        if args.paper_coding and not re.search(r"--paper(?![-\w])", subprocess.run(
                [twc, "--help"], capture_output=True, text=True).stdout):
            fail("%s --help lists no --paper option: --paper-coding needs it" % args.twc)
        allocations = ["model", "uniform", "model+paper-weights"]
        for name in allocations_of(twc):
            if name not in ("model", "uniform"):
                allocations.append(name)
        log("twc %s; allocations: %s" % (args.twc, ", ".join(allocations)))
        tables, elapsed = measure(args, twc, sequences, rates, studies, schemes, levels_list, allocations)
        for study, rows in tables.items():
            path = os.path.join(csv_dir, "study-%s%s.csv" % (study, tag))
            write_csv(path, rows)
            log("wrote " + path)

    summary = summarize(tables, rates, elapsed, version)
    summary_path = os.path.join(args.out, "summary%s.md" % tag)
    with open(summary_path, "w") as f:
        f.write(summary)
    log("\n" + summary)
    log("wrote " + summary_path)
    if plots:
        if not have_matplotlib():
            fail(MATPLOTLIB_MISSING + " (the CSVs are written in %s)" % csv_dir)
        for name in plot(tables, image_dir, rates, tag):
            log("wrote %s (%d KB)" % (name, os.path.getsize(name) // 1024))


if __name__ == "__main__":
    main()
