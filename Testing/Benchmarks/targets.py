#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Do the encoder's targets hold on real data? Prints tables (and writes CSV):

  rate      --rate 1, 2, 4, 8: the actual bpvf (every byte counted) and the KG error
  kg        --kg-error 0.5, 1, 2: the KG error reached and its rate
  maxerror  --max-error 1e-2, 1e-3, 1e-4 of the bounding-box diagonal: the error reached
            (must never exceed the bound) and the rate it costs
  alloc     at 2 and 4 bpvf: the KG error of the model-based, uniform and operational
            allocations at equal actual rate

usage: targets.py --twc PATH --shared DIR --work DIR [--only rate,kg,...] [--sequences a,b]
"""
import argparse
import csv
import glob
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
NPZ_TO_SERIES = os.path.join(HERE, "..", "tools", "npz_to_series.py")

# Sequences of ../shared/data with moving geometry, and the input form used.
SEQUENCES = {
    "cow": "cow/cow.npz",
    "horse-gallop": "horse-gallop/horse-gallop.npz",
    "dance": "dance/dance.npz",
    "vlasic-crane": "vlasic-crane/crane.npz",
    "gltf-cesiumman": "gltf-cesiumman/cesiumman.npz",
    "gltf-fox": "gltf-fox/fox.npz",
    "vtk-warping-spheres": "vtk-warping-spheres/warping_spheres.npz",
    "vtk-blow-molding": "vtk-blow-molding/blow.e",
    "vtk-wavy-series": "vtk-wavy-series/wavy.npz",
}


def run(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: {p.stderr.strip()}")
    return p.stdout


def prepare(shared, work, name):
    """The sequence as a file `twc` reads: npz converted to PVD once, else the original."""
    src = os.path.join(shared, SEQUENCES[name])
    matches = glob.glob(src)
    if not matches:
        return None
    src = matches[0]
    if not src.endswith(".npz"):
        return src
    pvd = os.path.join(work, name, name + ".pvd")
    if not os.path.exists(pvd):
        os.makedirs(os.path.dirname(pvd), exist_ok=True)
        run(["/usr/bin/python3", NPZ_TO_SERIES, src, pvd])
    return pvd


def encode(twc, source, out, *args):
    """Geometry and connectivity only: data arrays (kept exactly when asked) are not the
    codec's rate-distortion business."""
    t0 = time.perf_counter()
    run([twc, "encode", source, "-o", out, "--arrays", "none", *args])
    seconds = time.perf_counter() - t0
    c = json.loads(run([twc, "compare", source, out, "--json"]))
    c["seconds"] = seconds
    return c


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--twc", required=True)
    p.add_argument("--shared", required=True)
    p.add_argument("--work", required=True)
    p.add_argument("--only", default="rate,kg,maxerror,alloc")
    p.add_argument("--sequences", default=",".join(SEQUENCES))
    a = p.parse_args()
    os.makedirs(a.work, exist_ok=True)
    studies = a.only.split(",")
    rows = []
    out = os.path.join(a.work, "t.twc")
    for name in a.sequences.split(","):
        source = prepare(a.shared, a.work, name)
        if source is None:
            print(f"{name}: absent, skipped")
            continue
        if "rate" in studies:
            for r in (1, 2, 4, 8):
                try:
                    c = encode(a.twc, source, out, "--rate", str(r))
                except RuntimeError as e:  # e.g. a target below what the connectivity takes
                    print(f"rate     {name:22s} target {r:4g} not met: {str(e).split(': ', 2)[-1]}")
                    continue
                miss = 100 * (c["bpvf"] / r - 1)
                rows.append(dict(study="rate", sequence=name, target=r, bpvf=c["bpvf"],
                                 kg=c["kg_error_percent"], max_rel=c["max_error_relative_to_diagonal"],
                                 seconds=c["seconds"]))
                print(f"rate     {name:22s} target {r:4g} actual {c['bpvf']:8.4f} ({miss:+5.2f} %)"
                      f"  KG {c['kg_error_percent']:8.4f} %  {c['seconds']:.2f} s", flush=True)
        if "kg" in studies:
            for kg in (0.5, 1, 2):
                c = encode(a.twc, source, out, "--kg-error", str(kg))
                miss = 100 * (c["kg_error_percent"] / kg - 1)
                rows.append(dict(study="kg", sequence=name, target=kg, bpvf=c["bpvf"],
                                 kg=c["kg_error_percent"], max_rel=c["max_error_relative_to_diagonal"],
                                 seconds=c["seconds"]))
                print(f"kg       {name:22s} target {kg:4g} % actual {c['kg_error_percent']:8.4f} % "
                      f"({miss:+5.2f} %)  at {c['bpvf']:8.4f} bpvf", flush=True)
        if "maxerror" in studies:
            diag = None
            for rel in (1e-2, 1e-3, 1e-4):
                if diag is None:
                    diag = json.loads(run([a.twc, "compare", source, source, "--json"]))["diagonal"]
                bound = rel * diag
                c = encode(a.twc, source, out, "--max-error", repr(bound))
                held = c["max_error"] <= bound
                rows.append(dict(study="maxerror", sequence=name, target=rel, bpvf=c["bpvf"],
                                 kg=c["kg_error_percent"], max_rel=c["max_error_relative_to_diagonal"],
                                 seconds=c["seconds"]))
                print(f"maxerror {name:22s} bound {rel:g} diag = {bound:.4g}: reached "
                      f"{c['max_error']:.4g} ({'holds' if held else 'VIOLATED'}) at {c['bpvf']:8.4f} bpvf",
                      flush=True)
                if not held:
                    print("FAIL: a max-error bound did not hold", file=sys.stderr)
                    return 1
        if "alloc" in studies:
            for r in (2, 4):
                line = f"alloc    {name:22s} {r:g} bpvf:"
                for al in ("model", "uniform", "operational"):
                    try:
                        c = encode(a.twc, source, out, "--rate", str(r), "--allocation", al)
                    except RuntimeError as e:
                        line += f"  {al}: {str(e).split(': ', 2)[-1]}"
                        continue
                    rows.append(dict(study="alloc-" + al, sequence=name, target=r, bpvf=c["bpvf"],
                                     kg=c["kg_error_percent"],
                                     max_rel=c["max_error_relative_to_diagonal"], seconds=c["seconds"]))
                    line += f"  {al} KG {c['kg_error_percent']:.4f} % at {c['bpvf']:.4f} ({c['seconds']:.1f} s)"
                print(line, flush=True)
    with open(os.path.join(a.work, "targets.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["study", "sequence", "target", "bpvf", "kg", "max_rel", "seconds"])
        w.writeheader()
        w.writerows(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
