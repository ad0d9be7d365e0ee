#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""The geometry rate saved by coding the subbands with the mesh (predictions and
contexts from mesh neighbours) against the paper's own coding, at equal KG error.

For each sequence and rate r: encode with --paper at --rate r (KG error e), then with the
mesh coding at --kg-error e; the geometry rate is the bands' bits (file minus header, time
values, connectivity and framing), per vertex per frame.

usage: mesh_gain.py --twc PATH --shared DIR --work DIR [--sequences a,b] [--rates 1,2,4]
"""
import argparse
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from targets import prepare, run  # noqa: E402


def geometry_bpvf(twc, path):
    info = json.loads(run([twc, "info", path, "--json"]))
    bits = sum(8 * s["bytes"] for s in info["sections"] if s["name"].startswith("BAND"))
    return bits / (info["points"] * info["time_steps"]), info["bpvf"]


def kg(twc, source, path):
    return json.loads(run([twc, "compare", source, path, "--json"]))["kg_error_percent"]


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--twc", required=True)
    p.add_argument("--shared", required=True)
    p.add_argument("--work", required=True)
    p.add_argument("--sequences", default="cow,dance,horse-gallop,gltf-cesiumman")
    p.add_argument("--rates", default="1,2,4")
    a = p.parse_args()
    os.makedirs(a.work, exist_ok=True)
    paper, mesh = os.path.join(a.work, "paper.twc"), os.path.join(a.work, "mesh.twc")
    worst = 1.0
    for name in a.sequences.split(","):
        source = prepare(a.shared, a.work, name)
        if source is None:
            print(f"{name}: absent, skipped")
            continue
        for r in a.rates.split(","):
            try:
                run([a.twc, "encode", source, "-o", paper, "--rate", r, "--paper"])
            except RuntimeError as e:
                print(f"{name:16s} {r:>3s} bpvf: {str(e).split(': ', 2)[-1]}")
                continue
            e = kg(a.twc, source, paper)
            run([a.twc, "encode", source, "-o", mesh, "--kg-error", repr(e)])
            gp, tp = geometry_bpvf(a.twc, paper)
            gm, tm = geometry_bpvf(a.twc, mesh)
            saved = 1 - gm / gp
            worst = min(worst, saved)
            print(f"{name:16s} {r:>3s} bpvf: KG {e:.4f} % | paper geometry {gp:.4f} bpvf (file {tp:.4f})"
                  f" | mesh geometry {gm:.4f} bpvf (file {tm:.4f}, KG {kg(a.twc, source, mesh):.4f} %)"
                  f" | saved {100 * saved:.1f} %", flush=True)
    print(f"smallest saving: {100 * worst:.1f} %")
    return 0


if __name__ == "__main__":
    sys.exit(main())
