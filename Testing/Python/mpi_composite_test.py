#!/usr/bin/python3
"""A composite dataset in pieces under MPI (issue 10): mug.e (Exodus, 2
element blocks, 21 time steps) through ParaView's IOSS reader and Redistribute
DataSet on 2 ranks, saved to .twc at a KG target (mpi_composite_script.py), and
read back on 1, 2 and 3 ranks.

    /usr/bin/python3 mpi_composite_test.py --mpirun mpirun --pvbatch pvbatch
        --plugin TWCPlugin.so --twc bin/twc --shared ../shared/data --work WORKDIR

Checks: a file of 2 pieces (format 4.0) whose KG error over both ranks is
within 1 % of the target; on each count of ranks a multiblock of the 2 blocks
holding the points the ranks stored (those on the cut between the ranks once
per piece: a composite's leaves are joined piece after piece) and every cell
once, every time step; rank 2 of 3 holds none; Temporal Error of the file on
2 ranks against the same redistributed input gives the writer's KG error;
`twc info` lists the 2 pieces and the blocks. Skipped (77) without the data.
"""
import argparse
import json
import os
import subprocess
import sys


def main():
    parser = argparse.ArgumentParser()
    for option in ("--mpirun", "--pvbatch", "--plugin", "--twc", "--shared", "--work"):
        parser.add_argument(option, required=True)
    args = parser.parse_args()
    mug = os.path.join(args.shared, "vtk-mug-exodus", "mug.e")
    if not os.path.exists(mug):
        print("skipped: %s is absent (the shared data)" % mug)
        return 77
    os.makedirs(args.work, exist_ok=True)
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "mpi_composite_script.py")
    failures = []

    def check(condition, message):
        print(("ok      " if condition else "FAILED  ") + message, flush=True)
        if not condition:
            failures.append(message)

    def pvbatch(ranks, *script_args):
        run = subprocess.run([args.mpirun, "--allow-run-as-root", "--oversubscribe", "-np", str(ranks),
                              args.pvbatch, script, args.plugin, *script_args],
                             capture_output=True, text=True, timeout=600)
        lines = [l for l in run.stdout.splitlines() if l.startswith("RESULT ")]
        errors = [l for l in (run.stdout + run.stderr).splitlines() if " ERR| " in l]
        check(run.returncode == 0 and len(lines) == 1 and not errors,
              "%s on %d ranks (exit code %d, %d result lines%s)" % (script_args[0], ranks, run.returncode,
                                                                    len(lines), "" if not errors else ", " + errors[0]))
        if run.returncode != 0 or len(lines) != 1:
            print(run.stdout[-3000:], run.stderr[-3000:])
            return None
        result = json.loads(lines[0][len("RESULT "):])
        print(result)
        return result

    twc_file = os.path.join(args.work, "mug_2ranks.twc")
    target = 1.0
    w = pvbatch(2, "write", mug, twc_file, str(target))
    if not w:
        return 1
    check(w["input_process_id_range"] == [0, 1], "Redistribute DataSet gave both ranks points")
    with open(twc_file, "rb") as f:
        major = f.read(10)[8]
    check(w["pieces"] == 2 and major == 4, "one file of 2 pieces (format %d.0)" % major)
    check(abs(w["kg_error"] / target - 1) < 0.01,
          "KG error over both ranks %.4f %% within 1 %% of the target %.1f %%" % (w["kg_error"], target))
    info = subprocess.run([args.twc, "info", twc_file], capture_output=True, text=True)
    blocks = [l for l in info.stdout.splitlines() if l.startswith("block ")]
    check(info.returncode == 0 and "\npieces      2, " in info.stdout and len(blocks) == 2
          and sum(int(l.split(", ")[1].split()[0]) for l in blocks) == w["input_points"],
          "twc info: 2 pieces, 2 blocks holding the %d points the ranks stored" % w["input_points"])
    if info.returncode != 0:
        print(info.stdout, info.stderr)

    for ranks in (1, 2, 3):
        r = pvbatch(ranks, "read", twc_file, *([mug] if ranks == 2 else []))
        if not r:
            continue
        check(r["time_steps"] == 21, "%d ranks: 21 time steps" % ranks)
        check(r["class"] == "vtkMultiBlockDataSet" and r["leaves"] >= 2,
              "%d ranks: a multiblock of the blocks (%s, %d leaves over the ranks)" % (ranks, r["class"], r["leaves"]))
        check(r["points"] == w["input_points"] and r["cells"] == w["input_cells"],
              "%d ranks: the %d points and %d cells the ranks stored (%d, %d)"
              % (ranks, w["input_points"], w["input_cells"], r["points"], r["cells"]))
        check(r["process_id_range"] == [0, min(ranks, 2) - 1],
              "%d ranks: points on ranks %s" % (ranks, r["process_id_range"]))
        if "kg_error" in r:
            check(abs(r["kg_error"] / w["kg_error"] - 1) < 1e-5,
                  "Temporal Error on 2 ranks %.6f %% = the writer's %.6f %%" % (r["kg_error"], w["kg_error"]))
    if failures:
        print("%d check(s) failed" % len(failures))
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
