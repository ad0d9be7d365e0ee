#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""The rate cost of spatial pieces (twc encode --pieces P, a format 4.0 file).

For each sequence the file of one piece is encoded at --rate R and its KG error E
measured (twc compare); then files of one piece and of P pieces are encoded to that
same KG error (--kg-error E, the same rate control for both) and their rates
compared. The quality at equal rate is measured too: the KG error of each P at
--rate R. Every figure is measured on the decoded file merged back into the input's
points (twc compare --json):

    python3 Testing/Benchmarks/pieces.py --twc build/bin/twc \\
        --data ../shared/data --cache /tmp/peers

prints markdown tables: the cost at equal KG error, the KG error at equal rate,
and for each file of P > 1 pieces at equal KG error where its extra bytes go:

  (a) the cut points, stored by each piece whose cells use them: the extra points
      times the mean cost of a stored point (the pieces' CONN and coefficient bytes
      over the points they store);
  (b) what every piece repeats or the 4.0 container adds: each piece's TIME (8 bytes
      a time step), HEAD, INDX, TEND and section framing beyond the one file's, plus
      PMAP, PTAB and the container's own framing;
  (c) the rest: models fitted per piece, one rate control per piece instead of
      one lambda for the file, cut points dearer than the mean point, and (on a
      file whose KG error fell short of E) the better quality reached.

A file of P pieces whose KG error misses E by more than --tolerance percent is
encoded again at --kg-error E^2 / (KG reached), so that the cost is also shown at
KG errors actually equal (and broken down likewise); --no-correct skips that.

Each piece is cut out of the file (PTAB gives its offset and size; a piece is a
valid .twc file) and read with twc info --json. Input sequences are the shared
npz files converted once to .pvd (Testing/tools/npz_to_series.py, run by
--python) in --cache. Only the standard library is needed. Encodes run one at a
time; the script times nothing.
"""
import argparse
import json
import pathlib
import re
import struct
import subprocess
import sys
import tempfile

HERE = pathlib.Path(__file__).resolve().parent
CONVERT = HERE.parent / "tools" / "npz_to_series.py"
NPZ = {"vlasic-crane": "crane"}  # the npz's name where it differs from its folder's


def run(command):
    done = subprocess.run([str(c) for c in command], capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit("pieces.py: %s failed:\n%s" % (" ".join(map(str, command)), done.stderr))
    return done.stdout


def sequence(name, a):
    """The .pvd of a shared sequence, converted into --cache unless already there."""
    pvd = a.cache / (name + ".pvd")
    if not pvd.exists():
        npz = a.data / name / (NPZ.get(name, name) + ".npz")
        if not npz.exists():
            npz = next((a.data / name).glob("*.npz"))
        a.cache.mkdir(parents=True, exist_ok=True)
        run([a.python, CONVERT, npz, pvd])
    return pvd


class Encoded:
    """One encode: the file, its rate and KG error (twc compare), the points stored."""

    def __init__(self, a, pvd, out, target, pieces):
        command = [a.twc, "encode", pvd, "-o", out] + target
        if pieces > 1:
            command += ["--pieces", pieces]
        log = run(command)
        self.path = out
        self.pieces = pieces
        cmp = json.loads(run([a.twc, "compare", pvd, out, "--json"]))
        self.kg = cmp["kg_error_percent"]
        self.bpvf = cmp["bpvf"]
        self.points = cmp["points"]
        self.frames = cmp["frames"]
        self.bytes = out.stat().st_size
        self.stored = self.points
        m = re.search(r"^pieces\s+(\d+), each coded on its own: (\d+) points stored", log, re.M)
        if pieces > 1:
            if not m or int(m.group(1)) != pieces:
                sys.exit("pieces.py: no 'pieces' line in the output of " + " ".join(map(str, command)))
            self.stored = int(m.group(2))


def sections(a, path):
    """{name: bytes} of a file's sections (twc info --json), SEGM/BAND summed as 'coefficients'."""
    info = json.loads(run([a.twc, "info", path, "--json"]))
    out = {}
    for s in info["sections"]:
        name = s["name"].split()[0]
        if name in ("SEGM", "BAND"):
            name = "coefficients"
        elif s["name"] == "container framing":
            name = "framing"
        out[name] = out.get(name, 0) + s["bytes"]
    return out


def piece_table(path):
    """[(offset, size)] of the PIEC payloads of a 4.0 file (FORMAT.md, Pieces)."""
    data = path.read_bytes()
    tag, size = struct.unpack_from("<4sQ", data, len(data) - 24)
    if tag != b"TEND" or size != 8:
        sys.exit("pieces.py: %s does not end in a 4.0 TEND" % path)
    ptab = struct.unpack_from("<Q", data, len(data) - 8)[0]
    assert data[ptab:ptab + 4] == b"PTAB"
    at = ptab + 16
    count, shift = 0, 0
    while True:
        byte = data[at]
        at += 1
        count |= (byte & 0x7F) << shift
        shift += 7
        if byte < 0x80:
            break
    table = []
    for p in range(count):
        offset, size = struct.unpack_from("<QQ", data, at + 16 * p)
        table.append((offset + 16, size))
    return data, table


def breakdown(a, one, many, work):
    """Where the extra bytes of `many` (P pieces) over `one` go, in bytes."""
    whole = sections(a, one.path)
    outer = sections(a, many.path)
    data, table = piece_table(many.path)
    inner = {}
    for p, (offset, size) in enumerate(table):
        piece = work / ("piece%d.twc" % p)
        piece.write_bytes(data[offset:offset + size])
        for k, v in sections(a, piece).items():
            inner[k] = inner.get(k, 0) + v
    repeated = ("TIME", "HEAD", "INDX", "TEND", "framing")
    geometry = ("CONN", "coefficients")
    extra = many.bytes - one.bytes
    time = inner.get("TIME", 0) - whole.get("TIME", 0)
    headers = sum(inner.get(k, 0) - whole.get(k, 0) for k in repeated if k != "TIME")
    container = sum(v for k, v in outer.items() if k != "PIEC")  # PMAP, PTAB, TEND, framing
    pmap = outer.get("PMAP", 0)
    stored_geometry = sum(inner.get(k, 0) for k in geometry)
    cut = stored_geometry * (many.stored - many.points) / many.stored
    rest = extra - cut - time - headers - container
    others = set(inner) - set(repeated) - set(geometry)
    return {"extra": extra, "cut": cut, "time": time, "headers": headers,
            "pmap": pmap, "container": container - pmap, "rest": rest,
            "geometry_one": sum(whole.get(k, 0) for k in geometry),
            "geometry_pieces": stored_geometry, "others": sorted(others)}


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--twc", type=pathlib.Path, default=HERE.parents[1] / "build" / "bin" / "twc")
    p.add_argument("--data", type=pathlib.Path, default=HERE.parents[2] / "shared" / "data",
                   help="the shared data folder (NAME/NAME.npz)")
    p.add_argument("--cache", type=pathlib.Path, default=pathlib.Path("/tmp/peers"),
                   help="the .pvd of each sequence, written there when missing")
    p.add_argument("--python", default="/usr/bin/python3",
                   help="a Python with numpy and VTK, for npz_to_series.py")
    p.add_argument("--sequences", default="vlasic-crane,dance,cow,horse-gallop")
    p.add_argument("--rate", type=float, default=2.0)
    p.add_argument("--pieces", default="2,4,8")
    p.add_argument("--tolerance", type=float, default=1.0,
                   help="flag a KG error reached more than this many percent off its target")
    p.add_argument("--no-correct", dest="correct", action="store_false",
                   help="do not re-encode a file of P pieces whose KG error missed E by more than"
                        " --tolerance at the target E^2 / (KG reached), to compare at KG errors"
                        " actually equal")
    a = p.parse_args()
    counts = [int(x) for x in a.pieces.split(",")]
    equal_kg, corrected, equal_rate, parts, odd = [], [], [], [], []
    with tempfile.TemporaryDirectory(prefix="twc-pieces-") as tmp:
        work = pathlib.Path(tmp)
        for name in a.sequences.split(","):
            pvd = sequence(name, a)
            at_rate = {1: Encoded(a, pvd, work / "r1.twc", ["--rate", a.rate], 1)}
            E = at_rate[1].kg
            base = Encoded(a, pvd, work / "k1.twc", ["--kg-error", "%.6f" % E], 1)
            V, T = base.points, base.frames

            def check(what, got, target):
                miss = 100 * (got / target - 1)
                if abs(miss) > a.tolerance:
                    odd.append("%s %s: KG %.4f reached for a target of %.4f (%+.2f %%)"
                               % (name, what, got, target, miss))
                return abs(miss) > a.tolerance

            check("P=1 --kg-error E", base.kg, E)
            kg_cells, fixed_cells, rate_cells = [], [], []
            for P in counts:
                r = Encoded(a, pvd, work / ("r%d.twc" % P), ["--rate", a.rate], P)
                at_rate[P] = r
                rate_cells.append("%.4f (%.4f bpvf)" % (r.kg, r.bpvf))
                k = Encoded(a, pvd, work / ("k%d.twc" % P), ["--kg-error", "%.6f" % E], P)
                kg_cells.append("%.4f, %+.2f %% (KG %.4f)" % (k.bpvf, 100 * (k.bpvf / base.bpvf - 1), k.kg))
                parts.append((name, "%d" % P, k, breakdown(a, base, k, work)))
                if check("P=%d --kg-error E" % P, k.kg, E):
                    # were the cut points' errors counted once per copy when the target was
                    # shared out, the file would reach E sqrt(1 - extra points / points stored)
                    odd[-1] += "; E sqrt(1 - %d/%d) = %.4f" % (
                        k.stored - k.points, k.stored, E * (1 - (k.stored - k.points) / k.stored) ** 0.5)
                if abs(k.kg / E - 1) > a.tolerance / 100 and a.correct:
                    # the target that reaches E, from the error reached (one step)
                    E2 = E * E / k.kg
                    c = Encoded(a, pvd, work / ("c%d.twc" % P), ["--kg-error", "%.6f" % E2], P)
                    check("P=%d --kg-error %.4f (corrected)" % (P, E2), c.kg, E)
                    fixed_cells.append("%.4f: %.4f, %+.2f %% (KG %.4f)" % (
                        E2, c.bpvf, 100 * (c.bpvf / base.bpvf - 1), c.kg))
                    parts.append((name, "%d at %.4f" % (P, E2), c, breakdown(a, base, c, work)))
                else:
                    fixed_cells.append("(not needed)" if a.correct else "-")
            equal_kg.append("| %s | %d | %d | %.4f | %.4f | %.4f (KG %.4f) | %s |" % (
                name, V, T, at_rate[1].bpvf, E, base.bpvf, base.kg, " | ".join(kg_cells)))
            corrected.append("| %s | %.4f | %.4f | %s |" % (name, E, base.bpvf, " | ".join(fixed_cells)))
            equal_rate.append("| %s | %.4f (%.4f bpvf) | %s |" % (
                name, at_rate[1].kg, at_rate[1].bpvf, " | ".join(rate_cells)))
            print("done: %s" % name, file=sys.stderr)

    heads = " | ".join("P = %d" % P for P in counts)
    rule = "|---" * (len(counts)) + "|"
    print("## The rate at equal KG error (the KG error of one piece at --rate %g)\n" % a.rate)
    print("Rates in bits per vertex per frame; the cost against one piece at --kg-error E; the KG error reached.\n")
    print("| sequence | V | T | one piece at --rate %g | KG %% (E) | one piece at --kg-error E | %s |"
          % (a.rate, heads))
    print("|---|---|---|---|---|---" + rule)
    print("\n".join(equal_kg))
    if a.correct:
        print("\n## The same at KG errors actually equal (P pieces at --kg-error E^2 / KG reached)\n")
        print("| sequence | E | one piece at --kg-error E | %s |" % heads)
        print("|---|---|---" + rule)
        print("\n".join(corrected))
    print("\n## The KG error (%%) at equal rate (--rate %g)\n" % a.rate)
    print("| sequence | P = 1 | %s |" % heads)
    print("|---|---" + rule)
    print("\n".join(equal_rate))
    print("\n## Where the extra bytes go (against one piece at --kg-error E; 'P at X': the corrected target X)\n")
    print("| sequence | P | points stored (extra) | extra bytes | (a) cut points | (b) TIME | (b) HEAD, INDX, TEND, framing | (b) PMAP | (b) PTAB, container | (b) all | (c) the rest |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for name, P, k, b in parts:
        e = b["extra"]
        pct = lambda x: "%d (%.0f %%)" % (round(x), 100 * x / e) if e else "%d" % round(x)
        print("| %s | %s | %d (+%d, %.1f %%) | %d (%+.2f %%) | %s | %s | %s | %s | %s | %s | %s |" % (
            name, P, k.stored, k.stored - k.points, 100 * (k.stored / k.points - 1), e,
            100 * e / (k.bytes - e), pct(b["cut"]), pct(b["time"]), pct(b["headers"]),
            pct(b["pmap"]), pct(b["container"]),
            pct(b["time"] + b["headers"] + b["pmap"] + b["container"]), pct(b["rest"])))
        if b["others"]:
            odd.append("%s P=%s: pieces hold sections not broken down: %s" % (name, P, ", ".join(b["others"])))
    print("\n(a) = the pieces' CONN and coefficient bytes times the extra points over the points stored;"
          " (c) = extra bytes - (a) - (b).")
    if odd:
        print("\nodd:\n" + "\n".join("- " + o for o in odd))


if __name__ == "__main__":
    main()
