#!/usr/bin/python3
"""MPI smoke test: the plugin under `mpirun -np 2 pvbatch` (mpi_script.py).

    /usr/bin/python3 mpi_test.py --mpirun mpirun --pvbatch pvbatch --plugin TWCPlugin.so
        --twc bin/twc --examples Data --work WORKDIR

A file of one piece: rank 0 decodes and holds every point, rank 1 an empty
piece, which the filters pass through without complaint. A file of 4 pieces
(twc encode --pieces 4): each rank decodes its 2. Checks: 2 ranks, all
2562 points of the wave example, the KG error of forward -> inverse of the
decoded file against the original equals `twc compare` (the transform is
lossless), no error messages, no hang (timeout). A file written on 2 ranks
decoded on 1, 3 and 4 ranks, and one of `twc encode --pieces 4` on 2, saved by
ParaView's parallel writer: the file's KG error each time.
"""
import argparse
import json
import os
import subprocess
import sys


def main():
    parser = argparse.ArgumentParser()
    for option in ("--mpirun", "--pvbatch", "--plugin", "--twc", "--examples", "--work"):
        parser.add_argument(option, required=True)
    args = parser.parse_args()
    os.makedirs(args.work, exist_ok=True)
    here = os.path.dirname(os.path.abspath(__file__))
    failures = []

    def check(condition, message):
        print(("ok      " if condition else "FAILED  ") + message)
        if not condition:
            failures.append(message)

    def pvbatch(ranks, script, *script_args):
        """`mpirun -np RANKS pvbatch SCRIPT PLUGIN ARGS`: its RESULT (checked
        to come once, with exit code 0 and no error message), or None."""
        run = subprocess.run([args.mpirun, "--allow-run-as-root", "--oversubscribe", "-np", str(ranks),
                              args.pvbatch, os.path.join(here, script), args.plugin, *script_args],
                             capture_output=True, text=True, timeout=600)
        lines = [l for l in run.stdout.splitlines() if l.startswith("RESULT ")]
        errors = [l for l in (run.stdout + run.stderr).splitlines() if " ERR| " in l]
        check(run.returncode == 0 and len(lines) == 1 and not errors,
              "%s %s on %d ranks (exit code %d, %d result lines%s)" % (script, " ".join(script_args[-1:]), ranks,
              run.returncode, len(lines), "" if not errors else ", " + errors[0]))
        if run.returncode != 0 or len(lines) != 1:
            print(run.stdout, run.stderr)
            return None
        result = json.loads(lines[0][len("RESULT "):])
        print(result)
        return result

    def compare(original, twc_file):
        return json.loads(subprocess.run([args.twc, "compare", original, twc_file, "--json"],
                                         check=True, capture_output=True, text=True).stdout)

    def same_kg(twc_file, rank_counts, kg):
        """The file decoded on each count of ranks and saved (mpi_script.py
        save): twc compare of the saved series gives the file's KG error."""
        for ranks in rank_counts:
            saved = os.path.join(args.work, "%s_on_%d.pvd" % (os.path.basename(twc_file)[:-4], ranks))
            if pvbatch(ranks, "mpi_script.py", twc_file, pvd, "save", saved) is None:
                continue
            got = compare(pvd, saved)["kg_error_percent"]
            check(abs(got / kg - 1) < 1e-5,
                  "%s decoded on %d ranks and saved: KG %.6f %%, the file's %.6f %%"
                  % (os.path.basename(twc_file), ranks, got, kg))

    # A file of one piece: rank 0 decodes it, rank 1 gets an empty piece.
    pvd = os.path.join(args.examples, "wave.pvd")
    twc_file = os.path.join(args.work, "wave_mpi.twc")
    subprocess.run([args.twc, "encode", pvd, "-o", twc_file, "--rate", "2"], check=True,
                   stdout=subprocess.DEVNULL)
    stats = compare(pvd, twc_file)
    result = pvbatch(2, "mpi_script.py", twc_file, pvd)
    if result:
        check(result["ranks"] == 2, "2 ranks")
        check(result["points"] == 2562, "all 2562 points over the ranks")
        check(result["time_steps"] == 120, "120 time steps")
        check(abs(result["kg_error"] / stats["kg_error_percent"] - 1) < 1e-4,
              "KG error %.6f %% = twc compare %.6f %%" % (result["kg_error"], stats["kg_error_percent"]))

    # A file of 4 spatial pieces: each rank decodes its 2, so both hold points,
    # all 5120 cells once, and the points of both shares (those on the cut
    # between the shares twice, the others once).
    pieced = os.path.join(args.work, "wave_pieces.twc")
    encoded = subprocess.run([args.twc, "encode", pvd, "-o", pieced, "--rate", "2", "--pieces", "4"],
                             check=True, capture_output=True, text=True).stdout
    stored = int(encoded.split("pieces    4, each coded on its own: ")[1].split()[0])
    result = pvbatch(2, "mpi_script.py", pieced, pvd, "pieces")
    if result:
        check(result["process_id_range"] == [0, 1], "both ranks hold points")
        check(result["cells"] == 5120, "every cell once over the ranks")
        check(2562 < result["points"] < stored,
              "%d points over the ranks, between the input's 2562 and the 4 pieces' %d"
              % (result["points"], stored))
        check(result["time_steps"] == 120, "120 time steps")
    same_kg(pieced, (2,), compare(pvd, pieced)["kg_error_percent"])

    # The parallel writer: a partitioned series (a .pvtu of 2 pieces a step,
    # with global ids) saved on 2 ranks, each writing its piece.
    pvpython = os.path.join(os.path.dirname(args.pvbatch), "pvpython")
    series = os.path.join(args.work, "wave_parts.pvd")
    subprocess.run([pvpython, os.path.join(here, "make_partitioned_series.py"), pvd, series, "2"],
                   check=True, capture_output=True, timeout=600)
    written = os.path.join(args.work, "wave_written_2ranks.twc")
    result = pvbatch(2, "mpi_write_script.py", series, written, "2")
    if result:
        with open(written, "rb") as f:
            major = f.read(10)[8]
        check(result["pieces"] == 2 and major == 4, "one file of 2 pieces (format %d.0)" % major)
        check(abs(result["rate"] / 2 - 1) < 0.01, "rate %.4f within 1 %% of 2" % result["rate"])
        # The quantizer on the same pieces: one lambda over the ranks too, so
        # its rate and KG error are the dataset's (the writer's file holds a
        # table of pieces besides, which the quantizer's files do not).
        check(abs(result["quantizer_rate"] / 2 - 1) < 0.01,
              "the quantizer's rate over both ranks %.4f within 1 %% of 2" % result["quantizer_rate"])
        check(abs(result["quantizer_kg_error"] / result["quantized_error"] - 1) < 1e-5,
              "the quantizer's KG %.6f %% = Temporal Error's over both ranks %.6f %%"
              % (result["quantizer_kg_error"], result["quantized_error"]))
        kg = compare(pvd, written)["kg_error_percent"]
        check(kg <= 1.5 * stats["kg_error_percent"],
              "twc compare of the 2-rank file against the original: KG %.4f %% (one piece: %.4f %%)"
              % (kg, stats["kg_error_percent"]))
        check(abs(result["kg_error"] / kg - 1) < 0.02,
              "the writer's KG %.4f %% within 2 %% of twc compare's (it counts the cut's points twice)"
              % result["kg_error"])
        # The Temporal Error of the file read on 2 ranks against the series on
        # 2 ranks (each rank compares the piece it holds; the sums are added
        # over the ranks): the writer's KG error, which counts the same points.
        got = pvbatch(2, "mpi_script.py", written, series)
        if got:
            check(got["process_id_range"] == [0, 1] and abs(got["kg_error"] / result["kg_error"] - 1) < 1e-6,
                  "Temporal Error over both ranks: KG %.6f %% = the writer's %.6f %%"
                  % (got["kg_error"], result["kg_error"]))
        # Decoded on 1, 3 and 4 ranks (the pieces merged on one; one piece on
        # each of ranks 0 and 1, the others empty) and saved as ParaView's
        # parallel writer saves it: the same KG error as twc compare of the
        # file, once the saved pieces are merged by their global ids.
        same_kg(written, (1, 3, 4), kg)
        # Read back on 1 rank (the pieces merged into the original's 2562
        # points) and on 3 (one piece each on ranks 0 and 1, rank 2 empty).
        for ranks in (1, 3):
            got = pvbatch(ranks, "mpi_script.py", written, pvd, "pieces")
            if not got:
                continue
            check(got["cells"] == 5120, "every cell once on %d ranks" % ranks)
            if ranks == 1:
                check(got["points"] == 2562, "the 2562 points of the original on 1 rank")
            else:
                check(got["process_id_range"] == [0, 1] and got["points"] > 2562,
                      "ranks 0 and 1 hold a piece each (%d points), rank 2 none" % got["points"])
    if failures:
        print("%d check(s) failed" % len(failures))
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
