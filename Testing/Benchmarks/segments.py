#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""The rate cost of time segments (docs/BENCHMARKS.md, "Time segments").

For each sequence and rate, the file of one segment is encoded at that rate
and its KG error measured; then files of one segment and of segments of L
frames are encoded to that same KG error (the same rate control for both),
and their rates compared:

    PYTHONPATH=build/lib/python3.11/dist-packages \
        /usr/bin/python3 Testing/Benchmarks/segments.py ../shared/data

prints one row per (sequence, rate) with the cost in percent for each L.
"""
import argparse
import pathlib
import sys

import numpy as np

import twc


def kg(original, decoded):
    e = original.astype(np.float64) - decoded.astype(np.float64)
    mean = original.mean(axis=1, keepdims=True)
    return 100 * np.sqrt((e ** 2).sum() / ((original - mean) ** 2).sum())


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("data", type=pathlib.Path)
    p.add_argument("--sequences", default="cow,dance,horse-gallop,vlasic-crane")
    p.add_argument("--rates", default="1,2,4")
    p.add_argument("--lengths", default="32,64,128")
    a = p.parse_args()
    lengths = [int(x) for x in a.lengths.split(",")]
    print("%-14s %5s %4s %9s %9s  %s" % ("sequence", "T", "bpvf", "KG %", "rate 1seg",
                                         "  ".join("L=%-4d cost" % L for L in lengths)))
    worst = {L: 0.0 for L in lengths}
    for name in a.sequences.split(","):
        npz = next((a.data / name).glob("*.npz"))
        z = np.load(npz)
        pos = z["positions"].astype(np.float32)
        tri = z["triangles"]
        T, V = pos.shape[0], pos.shape[1]
        for rate in [float(r) for r in a.rates.split(",")]:
            one = twc.compress(pos, tri, rate=rate, segment=0)
            target = kg(pos, twc.decompress(one).positions)
            base = twc.compress(pos, tri, kg_error=target, segment=0)
            r1 = 8 * len(base) / (V * T)
            cells = []
            for L in lengths:
                data = twc.compress(pos, tri, kg_error=target, segment=L)
                got = kg(pos, twc.decompress(data).positions)
                r = 8 * len(data) / (V * T)
                cost = 100 * (r / r1 - 1)
                worst[L] = max(worst[L], cost)
                cells.append("%+6.2f %% (KG %.4f)" % (cost, got))
            print("%-14s %5d %4g %9.4f %9.4f  %s" % (name, T, rate, target, r1, "  ".join(cells)))
            sys.stdout.flush()
    print("worst cost: " + ", ".join("L=%d %+.2f %%" % (L, worst[L]) for L in lengths))


if __name__ == "__main__":
    main()
