#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Rate-distortion plots from twc_peers --csv output (docs/BENCHMARKS.md).

    /usr/bin/python3 peers_plot.py RUN.csv [RUN.csv ...] --out DIR
    /usr/bin/python3 peers_plot.py RUN.csv [RUN.csv ...] --table

writes DIR/<sequence>-rd.png for each sequence of the files: KG error
against bpvf, one curve per codec (TWC at each rate of the run, every peer at
the parameter matched to each of TWC's errors: `twc_peers --sweep`). Both
axes are logarithmic: the codecs lie an order of magnitude apart in rate.
--table prints the rows instead, as the Markdown table of docs/BENCHMARKS.md.
"""
import argparse
import csv
import os
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")  # no display: files only
import matplotlib.pyplot as plt

STYLE = {
    "twc": ("tab:red", "o"),
    "zfp": ("tab:blue", "s"),
    "meshopt": ("tab:green", "^"),
    "draco": ("tab:purple", "D"),
}


def table(paths):
    print("| sequence | V | T | codec | parameter | bpvf | KG % | max error | "
          "encode MB/s | decode MB/s | peak MB |")
    print("|---|--:|--:|---|---|--:|--:|--:|--:|--:|--:|")
    for path in paths:
        with open(path, newline="") as f:
            for r in csv.DictReader(f):
                memcpy = r["codec"] == "memcpy"
                print("| {} | {} | {} | {} | {} | {} | {} | {} | {:.1f} | {:.1f} | {} |".format(
                    os.path.splitext(r["sequence"])[0], r["V"], r["T"], r["codec"],
                    r["parameter"], "96 (raw)" if memcpy else "{:.3f}".format(float(r["bpvf"])),
                    "" if memcpy else "{:.4g}".format(float(r["kg_percent"])),
                    "" if memcpy else "{:.3g}".format(float(r["max_error"])),
                    float(r["encode_MBps"]), float(r["decode_MBps"]),
                    "" if memcpy else "{:.1f}".format(float(r["peak_MB"]))))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv", nargs="+")
    ap.add_argument("--out")
    ap.add_argument("--table", action="store_true")
    args = ap.parse_args()
    if args.table:
        table(args.csv)
        return
    if not args.out:
        ap.error("--out DIR or --table")
    os.makedirs(args.out, exist_ok=True)

    # sequence -> codec -> [(bpvf, kg, parameter)]
    points = defaultdict(lambda: defaultdict(list))
    for path in args.csv:
        with open(path, newline="") as f:
            for row in csv.DictReader(f):
                if row["codec"] == "memcpy":
                    continue
                points[row["sequence"]][row["codec"]].append(
                    (float(row["bpvf"]), float(row["kg_percent"]), row["parameter"]))

    for seq, codecs in points.items():
        fig, ax = plt.subplots(figsize=(6.4, 4.4))
        for codec, pts in codecs.items():
            pts.sort()
            color, marker = STYLE.get(codec, ("black", "x"))
            ax.plot([p[0] for p in pts], [p[1] for p in pts], marker=marker, color=color,
                    label=codec)
            if codec in ("twc", "draco"):
                # TWC's rate and Draco's bits say where each point came from.
                for x, y, par in pts:
                    ax.annotate(par.split()[-1], (x, y), textcoords="offset points",
                                xytext=(4, 4), fontsize=7, color=color)
        name = os.path.splitext(seq)[0]
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("bits per vertex per frame (all bytes, connectivity included)")
        ax.set_ylabel("KG error (%)")
        ax.set_title(f"{name}: KG error against rate")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
        fig.tight_layout()
        out = os.path.join(args.out, f"{name}-rd.png")
        fig.savefig(out, dpi=110)
        plt.close(fig)
        print(out)


if __name__ == "__main__":
    main()
