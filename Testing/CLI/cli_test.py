#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Command-line tests of `twc`: round trips with numbers, and bad input.

usage: cli_test.py CASE --twc PATH --examples DIR --shared DIR --work DIR
Exit 0 on success, 1 on failure, 77 when the data a case needs is absent.
"""
import glob
import json
import os
import re
import shutil
import subprocess
import sys
import tarfile

import twc_cli
from twc_cli import SKIP, check  # noqa: E402


def round_trip(cli, source, rate, max_kg, extra=(), max_passes=None):
    """encode at `rate`, check the rate within 5 %, decode, compare both ways.
    With `max_passes`, the rate within 0.5 % in at most that many coding passes."""
    twc = cli.path("rt.twc")
    p = cli.run("encode", source, "-o", twc, "--rate", str(rate), *extra)
    info = cli.json("info", twc)
    if max_passes is not None:
        m = re.search(r"(\d+) passes? of the rate control", p.stdout)
        check(m is not None, "encode does not report its passes")
        passes = int(m.group(1))
        print(f"rate {rate}: {passes} passes, {info['bpvf']:.4f} bpvf")
        check(passes <= max_passes, f"{passes} coding passes at rate {rate}, more than {max_passes}")
        check(abs(info["bpvf"] - rate) <= 0.005 * rate, f"rate {info['bpvf']} is not within 0.5 % of {rate}")
    check(abs(info["bpvf"] - rate) <= 0.05 * rate, f"rate {info['bpvf']} is not within 5% of {rate}")
    check(sum(s["bytes"] for s in info["sections"]) == info["bytes"], "info sections do not add up")
    check(info["bytes"] == os.path.getsize(twc), "info reports the wrong file size")
    direct = cli.json("compare", source, twc)
    check(direct["kg_error_percent"] < max_kg,
          f"KG error {direct['kg_error_percent']} % at {rate} bpvf exceeds {max_kg} %")
    check(abs(direct["bpvf"] - info["bpvf"]) < 1e-9, "compare and info disagree on the rate")
    pvd = cli.path("rt.pvd")
    cli.run("decode", twc, "-o", pvd)
    via_files = cli.json("compare", source, pvd)
    # The decoded files hold the decoded coordinates exactly.
    check(abs(via_files["kg_error_percent"] - direct["kg_error_percent"]) <=
          1e-6 * max(1.0, direct["kg_error_percent"]),
          f"decoded files give KG {via_files['kg_error_percent']}, the .twc {direct['kg_error_percent']}")
    check(via_files["frames"] == info["time_steps"], "decoded series has the wrong number of frames")
    return info, direct


def case_wave(cli, a):
    source = os.path.join(a.examples, "wave.pvd")
    if not os.path.exists(source):
        print(f"SKIP: the example {source} was not generated")
        return SKIP
    for rate, max_kg in ((1, 12.0), (2, 5.0), (4, 2.0)):
        info, _ = round_trip(cli, source, rate, max_kg)
        check(info["dataset"] == "polydata" and info["precision"] == "float32", "wrong dataset type")
        check(info["time_steps"] == 120 and abs(info["time_range"][1] - 4.76) < 1e-9,
              "time values were not kept")
    return 0


def case_beam(cli, a):
    source = os.path.join(a.examples, "beam.pvd")
    if not os.path.exists(source):
        print(f"SKIP: the example {source} was not generated")
        return SKIP
    # The time-varying displacement array (float64, kept exactly) would take far more
    # than 3 bpvf: keep the static arrays only.
    info, _ = round_trip(cli, source, 3, 3.0, ("--wavelet", "2,2", "--levels", "3", "--arrays", "static"))
    check(info["dataset"] == "unstructured grid" and info["precision"] == "float64",
          "the beam did not stay a float64 unstructured grid")
    check(info["wavelet"] == "[2,2]" and info["levels"] == 3, "options were not applied")
    names = [s["name"] for s in info["sections"] if s["name"].startswith("ARRY")]
    check(any("distance_from_root" in n for n in names) and any("material" in n for n in names)
          and not any("displacement" in n for n in names), f"wrong arrays kept: {names}")
    # With every array: the decoded series holds them exactly.
    twc = cli.path("all.twc")
    cli.run("encode", source, "-o", twc, "--kg-error", "1")
    pvd = cli.path("all.pvd")
    cli.run("decode", twc, "-o", pvd)
    check_arrays_equal(os.path.join(a.examples, "beam"), cli.path("all"))
    return 0


def check_arrays_equal(original_dir, decoded_dir):
    """Every point and cell array of every frame, compared value by value with VTK."""
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader
    from vtkmodules.util.numpy_support import vtk_to_numpy
    import numpy
    originals = sorted(glob.glob(os.path.join(original_dir, "*.vtu")))
    decoded = sorted(glob.glob(os.path.join(decoded_dir, "*.vtu")))
    check(len(originals) == len(decoded) > 0, "decoded frame count differs")
    for o, d in zip(originals, decoded):
        data = []
        for f in (o, d):
            r = vtkXMLUnstructuredGridReader()
            r.SetFileName(f)
            r.Update()
            data.append(r.GetOutput())
        for attr in ("GetPointData", "GetCellData"):
            a, b = getattr(data[0], attr)(), getattr(data[1], attr)()
            check(a.GetNumberOfArrays() == b.GetNumberOfArrays(), f"{d}: array count differs")
            for i in range(a.GetNumberOfArrays()):
                name = a.GetArrayName(i)
                x, y = a.GetArray(name), b.GetArray(name)
                check(y is not None and x.GetDataType() == y.GetDataType(), f"{d}: {name} lost")
                check(numpy.array_equal(vtk_to_numpy(x), vtk_to_numpy(y)), f"{d}: {name} differs")


def case_step(cli, a):
    """--step Q bounds the coordinate error near Q (uniform-grid equivalent)."""
    source = os.path.join(a.examples, "wave.pvd")
    if not os.path.exists(source):
        print(f"SKIP: the example {source} was not generated")
        return SKIP
    twc = cli.path("step.twc")
    errors = []
    for q in (1e-2, 1e-3):
        cli.run("encode", source, "-o", twc, "--step", str(q))
        c = cli.json("compare", source, twc)
        errors.append(c["rmse"])
        # A uniform grid of step q has RMS error q/sqrt(12) per coordinate,
        # sqrt(3) times that per point; the transform spreads it comparably.
        check(0.2 * q / 2 < c["rmse"] < 2 * q, f"RMSE {c['rmse']} at step {q} is off the expected scale")
    check(errors[1] < errors[0] / 5, "a ten times finer step did not reduce the error")
    return 0


def case_levels(cli, a):
    """decode --level k gives 1/2^(N-k) of the frame rate, compared with matching frames."""
    source = os.path.join(a.examples, "wave.pvd")
    if not os.path.exists(source):
        print(f"SKIP: the example {source} was not generated")
        return SKIP
    twc = cli.path("levels.twc")
    cli.run("encode", source, "-o", twc, "--rate", "4", "--levels", "4")
    kg = {}
    for k in (4, 3, 2):
        pvd = cli.path(f"level{k}.pvd")
        cli.run("decode", twc, "-o", pvd, "--level", str(k))
        frames = len(glob.glob(cli.path(f"level{k}/*.vtp")))
        expected = -(-120 // 2 ** (4 - k))
        check(frames == expected, f"--level {k} gave {frames} frames, expected {expected}")
        c = cli.json("compare", source, pvd)
        check(c["frames"] == expected, "compare did not match the frames by time")
        kg[k] = c["kg_error_percent"]
    check(kg[4] < kg[3] < kg[2] < 25, f"KG errors at reduced frame rates are not ordered: {kg}")
    cli.run("decode", twc, "-o", cli.path("bad.pvd"), "--level", "5", expect=1)
    return 0


def extract_obj_frames(a, name, tarball):
    """The OBJ frames of a shared sequence, extracted once into the work folder."""
    src = os.path.join(a.shared, name, tarball)
    if not os.path.exists(src):
        return None
    dest = os.path.join(a.work, name + "-obj")
    if not glob.glob(os.path.join(dest, "**", "*.obj"), recursive=True):
        shutil.rmtree(dest, ignore_errors=True)
        with tarfile.open(src) as t:
            t.extractall(dest)
    files = glob.glob(os.path.join(dest, "**", "*.obj"), recursive=True)
    return os.path.join(os.path.dirname(files[0]), "*.obj")


def case_cow(cli, a):
    pattern = extract_obj_frames(a, "cow", "pcow_obj_frames.tar.xz")
    if pattern is None:
        print(f"SKIP: {a.shared}/cow is absent")
        return SKIP
    # No worse than the straightforward prototype of the paper measured for us
    # (entropy-estimated, operational allocation, zstd connectivity).
    for rate, max_kg in ((2, 6.4), (4, 2.6), (8, 0.77)):
        info, _ = round_trip(cli, pattern, rate, max_kg, max_passes=4)
        check(info["points"] == 2904 and info["time_steps"] == 204, "cow has the wrong size")
    return 0


def case_horse(cli, a):
    pattern = extract_obj_frames(a, "horse-gallop", "horse-gallop_obj_frames.tar.xz")
    if pattern is None:
        print(f"SKIP: {a.shared}/horse-gallop is absent")
        return SKIP
    for rate, max_kg in ((2, 8.3), (4, 2.7), (8, 0.82)):
        # (48 frames: few and small bands, whose steps jump; 5 passes at 2 bpvf)
        info, _ = round_trip(cli, pattern, rate, max_kg, max_passes=5)
        check(info["points"] == 8431 and info["time_steps"] == 48, "horse has the wrong size")
    return 0


def case_dance(cli, a):
    npz = os.path.join(a.shared, "dance", "dance.npz")
    if not os.path.exists(npz):
        print(f"SKIP: {npz} is absent")
        return SKIP
    pvd = os.path.join(a.work, "dance.pvd")
    if not os.path.exists(pvd):
        subprocess.run(["/usr/bin/python3", os.path.join(os.path.dirname(__file__), "..", "tools",
                        "npz_to_series.py"), npz, pvd], check=True, capture_output=True)
    for rate, max_kg in ((2, 2.8), (4, 1.2), (8, 0.43)):
        info, _ = round_trip(cli, pvd, rate, max_kg, max_passes=4)
        check(info["points"] == 7061 and info["time_steps"] == 201, "dance has the wrong size")
    return 0


def case_errors(cli, a):
    """Bad input: an error in words and exit code 1 (2 for usage), never a crash."""
    def fails(*args, says, code=1):
        p = cli.run(*args, expect=code)
        check(says.lower() in p.stderr.lower(), f"expected '{says}' in: {p.stderr.strip()}")

    fails("encode", cli.path("missing.pvd"), "-o", cli.path("x.twc"), says="missing.pvd")
    fails("frobnicate", says="unknown command", code=2)
    fails("encode", "a", says="usage", code=2)
    junk = cli.path("junk.twc")
    with open(junk, "wb") as f:
        f.write(b"not a twc file at all")
    fails("info", junk, says="not a .twc file")
    fails("decode", junk, "-o", cli.path("j.pvd"), says="not a .twc file")
    source = os.path.join(a.examples, "wave.pvd")
    if os.path.exists(source):
        good = cli.path("good.twc")
        cli.run("encode", source, "-o", good, "--rate", "2")
        data = open(good, "rb").read()
        cut = cli.path("cut.twc")
        with open(cut, "wb") as f:
            f.write(data[: len(data) // 2])
        fails("decode", cut, "-o", cli.path("c.pvd"), says="truncated")
        flipped = bytearray(data)
        flipped[len(data) // 3] ^= 0x10
        with open(cli.path("flip.twc"), "wb") as f:
            f.write(flipped)
        fails("decode", cli.path("flip.twc"), "-o", cli.path("f.pvd"), says="damaged")
        fails("encode", source, "-o", cli.path("r.twc"), "--rate", "0.001", says="cannot be met")
        fails("encode", source, "-o", cli.path("r.twc"), "--wavelet", "3,1", says="unknown wavelet", code=2)
        fails("encode", source, "-o", cli.path("r.twc"), "--levels", "9", says="at most 6")
        fails("encode", source, "-o", cli.path("r.twc"), "--rate", "2", "--step", "1", says="not both", code=2)
        # A failed encode leaves no file and no temporary behind.
        check(not os.path.exists(cli.path("r.twc")), "a failed encode left a file")
        check(not glob.glob(cli.path(".r.twc.*")), "a failed encode left a temporary file")
    return 0


def case_conventions(cli, a):
    """The conventions of a command-line tool: --version, COMMAND --help, exit
    codes 2 for usage and 1 for failures, output names, the figures reached,
    progress, and no stale frames."""
    import re
    p = cli.run("--version")
    check(re.match(r"twc \d+\.\d+\.\d+ \(\.twc format \d+\.\d+\)", p.stdout), f"--version: {p.stdout}")
    for command in ("encode", "decode", "info", "compare", "check"):
        for flag in ("--help", "-h"):
            p = cli.run(command, flag)
            check(p.stdout.startswith(f"usage: twc {command}"), f"{command} {flag}: {p.stdout[:80]}")
    check("--rate" in cli.run("encode", "--help").stdout, "encode --help lists no options")
    cli.run("--help")
    source = os.path.join(a.examples, "wave.pvd")
    if not os.path.exists(source):
        print(f"SKIP: the example {source} was not generated")
        return SKIP
    out = cli.path("w.twc")
    usage = [
        (("encode", source), "usage"),
        (("encode", source, "-o", out, "--bogus"), "unknown option"),
        (("encode", source, "-o", out, "--rate"), "needs a value"),
        (("encode", source, "-o", out, "--rate", "two"), "not a number"),
        (("encode", source, "-o", out, "--rate", "2", "--kg-error", "1"), "not both"),
        (("encode", source, "-o", out, "--wavelet", "5,5"), "unknown wavelet"),
        (("encode", source, "-o", out, "--levels", "2.5"), "not a whole number"),
        (("encode", source, "-o", out, "--arrays", "some"), "choose all, static or none"),
        (("encode", source, "-o", cli.path("w.vtp")), "name it out.twc"),
        (("decode", out), "usage"),
        (("decode", out, "-o", cli.path("w.vtu")), "name it out.pvd"),
        (("decode", out, "-o", cli.path("d.pvd"), "--level", "-1"), "0 or more"),
        (("decode", out, "-o", cli.path("d.pvd"), "--max-memory", "lots"), "not a memory size"),
        (("info",), "usage"),
        (("compare", source), "usage"),
    ]
    for args, says in usage:
        p = cli.run(*args, expect=2)
        check(says in p.stderr.lower(), f"'twc {' '.join(args)}': expected '{says}' in {p.stderr.strip()}")
    check(not os.path.exists(cli.path("w.vtp")), "a refused encode wrote w.vtp")
    # The figures reached, from the file written: equal to twc compare's.
    p = cli.run("encode", source, "-o", out, "--rate", "2")
    m = re.search(r"error\s+KG ([0-9.]+) %, max ([0-9.e+-]+) \(([0-9.e+-]+) of the bounding-box diagonal\), "
                  r"RMSE ([0-9.e+-]+)", p.stdout)
    check(m, f"encode did not print the error: {p.stdout}")
    c = json.loads(cli.run("compare", source, out, "--json").stdout)
    check(abs(float(m.group(1)) - c["kg_error_percent"]) < 1e-4 * max(1, c["kg_error_percent"]),
          f"encode says KG {m.group(1)}, compare {c['kg_error_percent']}")
    check(abs(float(m.group(2)) - c["max_error"]) <= 1e-5 * c["max_error"], "max errors differ")
    ratio = re.search(r"ratio\s+([0-9.]+) : 1", p.stdout)
    raw = 2562 * 120 * 3 * 4
    check(ratio and abs(float(ratio.group(1)) - raw / os.path.getsize(out)) < 0.06,
          f"ratio {ratio and ratio.group(1)} against {raw / os.path.getsize(out):.2f}")
    # Phase lines when standard error is not a terminal, in order, with times.
    phases = re.findall(r"^encoding: (.+) \(([0-9.]+) s\)$", p.stderr, re.M)
    names = [n for n, _ in phases]
    check(names and names[0].startswith("reading") and any(n.startswith("forward transform, 4 levels") for n in names) and
          any(n.startswith("rate control, pass") for n in names) and names[-1].startswith("measuring"),
          f"phase lines: {names}")
    times = [float(t) for _, t in phases]
    check(times == sorted(times), f"phase times go back: {times}")
    # On a terminal: a bar whose percentage never goes back, cleared at the end.
    tty = subprocess.run(["script", "-qec", f"{cli.twc} encode {source} -o {out} --rate 2", "/dev/null"],
                         capture_output=True, text=True, timeout=300)
    percents = [int(x) for x in re.findall(r"\] +(\d+)%", tty.stdout)]
    print(f"terminal progress: {percents}")
    check(len(percents) >= 5 and percents == sorted(percents) and percents[-1] >= 90,
          f"progress on a terminal is not monotonic: {percents}")
    # A failure is exit 1, with what to do.
    p = cli.run("encode", source, "-o", out, "--rate", "0.15", expect=1)
    check("needs 0.2" in p.stderr and "ask for at least" in p.stderr.lower() and "--renumber" in p.stderr,
          f"the unreachable rate does not say what to do: {p.stderr}")
    # A decode at a lower frame rate over a full one leaves only its frames.
    cli.run("encode", source, "-o", out, "--rate", "2")
    pvd = cli.path("frames.pvd")
    cli.run("decode", out, "-o", pvd)
    check(len(glob.glob(os.path.join(cli.path("frames"), "*.vtp"))) == 120, "the full decode has not 120 frames")
    cli.run("decode", out, "-o", pvd, "--level", "1")
    left = glob.glob(os.path.join(cli.path("frames"), "*.vtp"))
    check(len(left) == 15, f"--level 1 over a full decode left {len(left)} frames, not 15")
    return 0


def decoded_points(folder):
    """(T, V, 3) of a decoded PVD's frames."""
    import numpy
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
    from vtkmodules.util.numpy_support import vtk_to_numpy
    frames = []
    for f in sorted(glob.glob(os.path.join(folder, "*.vtp"))):
        r = vtkXMLPolyDataReader()
        r.SetFileName(f)
        r.Update()
        frames.append(vtk_to_numpy(r.GetOutput().GetPoints().GetData()))
    return numpy.array(frames)


def case_gltf(cli, a):
    """glTF through ParaView's reader: Fox's Survey and CesiumMan's walk at 30 fps,
    their KG error against the shared baked .npz (mapped from the reader's split
    vertices to the welded ones), the animation chosen by name or index."""
    import numpy
    cases = [("gltf-fox", "Fox.glb", "fox.npz", ("--animation", "Survey"), 104, 1728),
             ("gltf-cesiumman", "CesiumMan.glb", "cesiumman.npz", ("--animation", "0"), 60, 3273)]
    if not all(os.path.exists(os.path.join(a.shared, d, g)) for d, g, *_ in cases):
        print(f"SKIP: the glTF sequences of {a.shared} are absent")
        return SKIP
    for folder, glb, npz, pick, frames, points in cases:
        source = os.path.join(a.shared, folder, glb)
        out = cli.path(glb + ".twc")
        p = cli.run("encode", source, "-o", out, *pick, "--fps", "30", "--arrays", "none", "--rate", "2")
        check(f"{points} points, {frames} time steps" in p.stdout, f"{glb}: {p.stdout.splitlines()[0]}")
        info = cli.json("info", out)
        check(info["dataset"] == "polydata" and abs(info["bpvf"] - 2) < 0.01, f"{glb}: {info['bpvf']} bpvf")
        pvd = cli.path(glb + ".pvd")
        cli.run("decode", out, "-o", pvd)
        decoded = decoded_points(pvd[:-4])
        z = numpy.load(os.path.join(a.shared, folder, npz))
        baked = z["positions"][:, z["split_to_welded"], :]
        check(decoded.shape == baked.shape, f"{glb}: decoded {decoded.shape}, baked {baked.shape}")
        dev = baked - baked.mean(axis=1, keepdims=True)
        kg = 100 * numpy.linalg.norm(decoded - baked) / numpy.linalg.norm(dev)
        print(f"{glb}: {frames} frames, KG {kg:.4f} % against {npz} at {info['bpvf']:.4f} bpvf")
        check(kg < 1.0, f"{glb}: KG {kg} % against the baked sequence")
        # The same through twc compare of the glTF itself.
        c = cli.json("compare", source, out, *pick, "--fps", "30")
        check(c["frames"] == frames and c["kg_error_percent"] < 1.0, f"{glb}: compare {c}")
    # Keyframe times by default; animations by name or index; errors in words.
    p = cli.run("encode", os.path.join(a.shared, "gltf-fox", "Fox.glb"), "-o", cli.path("f.twc"),
                "--animation", "2", "--arrays", "none", "--rate", "4")
    check("290" not in p.stdout.splitlines()[0] and "time steps" in p.stdout, p.stdout)
    p = cli.run("encode", os.path.join(a.shared, "gltf-fox", "Fox.glb"), "-o", cli.path("f.twc"),
                "--animation", "Jump", expect=1)
    check("its animations are 0 'Run', 1 'Survey', 2 'Walk'" in p.stderr, p.stderr)
    wave = os.path.join(a.examples, "wave.pvd")
    if os.path.exists(wave):
        cli.run("encode", wave, "-o", cli.path("w.twc"), "--fps", "30", expect=2)
    cli.run("check", os.path.join(a.shared, "gltf-fox", "Fox.glb"))
    return 0


def case_segments(cli, a):
    """Time segments (issue 8): the default keeps a short sequence one 1.0 file,
    --segment 32 makes a 2.0 file whose frames decode alone, --stream reads the
    input a segment at a time and meets the rate over the whole file, threads
    change no byte."""
    source = os.path.join(a.examples, "wave.pvd")
    if not os.path.exists(source):
        print(f"SKIP: the example {source} was not generated")
        return SKIP
    default, one = cli.path("default.twc"), cli.path("one.twc")
    cli.run("encode", source, "-o", default)
    cli.run("encode", source, "-o", one, "--segment", "0")
    check(open(default, "rb").read() == open(one, "rb").read(),
          "120 frames with the default segment length should be the one-segment file")
    check(cli.json("info", one)["format"] == "5.0", "a one-segment file should be format 5.0 (grouped bands)")
    binary = cli.path("binary.twc")
    cli.run("encode", source, "-o", binary, "--segment", "0", "--band-coder", "binary")
    check(cli.json("info", binary)["format"] == "1.0",
          "a one-segment file with --band-coder binary should be format 1.0")
    check(abs(cli.json("compare", source, binary)["bpvf"] - 2) <= 0.02, "the binary coder's rate is not 2")

    seg = cli.path("seg.twc")
    cli.run("encode", source, "-o", seg, "--segment", "32")
    info = cli.json("info", seg)
    check(info["format"] == "5.0" and info["segments"] == 4 and info["segment_frames"] == 32,
          f"--segment 32 of 120 frames: format {info['format']}, {info['segments']} segments")
    check(abs(info["bpvf"] - 2) <= 0.02, f"the rate {info['bpvf']} is not 2 within 1 %")
    check(sum(1 for s in info["sections"] if s["name"].startswith("SEGM")) == 4, "SEGM rows")
    text = cli.run("info", seg).stdout
    check("segments    4 of 32 time steps (the last 24)" in text and "SEGM 3 (time steps 96 to 119" in text,
          "twc info should list the segments")
    full_pvd, part_pvd = cli.path("full", "full.pvd"), cli.path("part", "part.pvd")
    os.makedirs(os.path.dirname(full_pvd), exist_ok=True)
    os.makedirs(os.path.dirname(part_pvd), exist_ok=True)
    cli.run("decode", seg, "-o", full_pvd)
    cli.run("decode", seg, "-o", part_pvd, "--frames", "62:67")
    part = sorted(glob.glob(cli.path("part", "part", "*.vtp")))
    check(len(part) == 5, f"--frames 62:67 wrote {len(part)} frames, not 5")
    for k, f in enumerate(part):
        whole = cli.path("full", "full", "full_%06d.vtp" % (62 + k))
        check(open(f, "rb").read() == open(whole, "rb").read(),
              f"frame {62 + k} decoded alone differs from the whole decode's")
    text = open(part_pvd).read()
    check('timestep="2.48"' in text and 'timestep="2.64"' in text, "the frames keep their times")
    cli.run("decode", seg, "-o", part_pvd, "--frames", "5", expect=2, says="A:B")
    cli.run("decode", seg, "-o", part_pvd, "--frames", "200:", expect=1, says="starts after")
    # Streamed: the whole file's rate from a first pass over the input.
    streamed = cli.path("streamed.twc")
    p = cli.run("encode", source, "-o", streamed, "--segment", "32", "--stream")
    check("reading the input twice" in p.stdout, "--stream should say it read the input twice")
    sinfo = cli.json("info", streamed)
    check(sinfo["segments"] == 4 and abs(sinfo["bpvf"] - 2) <= 0.04,
          f"streamed: {sinfo['segments']} segments at {sinfo['bpvf']} bpvf")
    kg = cli.json("compare", source, streamed)["kg_error_percent"]
    kg_whole = cli.json("compare", source, seg)["kg_error_percent"]
    check(kg <= 1.1 * kg_whole, f"streamed KG {kg} % against {kg_whole} % held whole")
    # Threads: the same bytes.
    t1, t2 = cli.path("t1.twc"), cli.path("t2.twc")
    cli.run("encode", source, "-o", t1, "--segment", "32", "--threads", "1")
    cli.run("encode", source, "-o", t2, "--segment", "32", "--threads", "2")
    check(open(t1, "rb").read() == open(t2, "rb").read() == open(seg, "rb").read(),
          "the number of threads changed the file")
    cli.run("encode", source, "-o", t1, "--threads", "0", expect=2, says="1 or more")
    return 0


def read_series_arrays(folder):
    """{name: array (T, tuples, components)} of the point and cell arrays of a decoded series."""
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader
    from vtkmodules.util.numpy_support import vtk_to_numpy
    import numpy
    frames = {}
    for f in sorted(glob.glob(os.path.join(folder, "*.vtu"))):
        r = vtkXMLUnstructuredGridReader()
        r.SetFileName(f)
        r.Update()
        for attr in ("GetPointData", "GetCellData"):
            data = getattr(r.GetOutput(), attr)()
            for i in range(data.GetNumberOfArrays()):
                x = vtk_to_numpy(data.GetArray(i))
                frames.setdefault(data.GetArrayName(i), []).append(x.reshape(len(x), -1))
    return {k: numpy.array(v) for k, v in frames.items()}


def case_fields(cli, a):
    """Lossy fields of real solver output (CalculiX plate: U, S): every decoded value within
    its bound, rel and abs, in memory and streamed; the bytes far below the exact arrays';
    twc info reports the bounds and errors; bad --field values are refused in words."""
    import numpy
    folder = os.path.join(a.shared, "sim-calculix-plate-dynamic")
    source = os.path.join(folder, "plate.pvd")
    if not os.path.exists(source):
        print(f"SKIP: {source} is absent (../shared/data)")
        return SKIP
    original = read_series_arrays(os.path.join(folder, "vtu"))
    exact = cli.path("exact.twc")
    cli.run("encode", source, "-o", exact, "--kg-error", "0.5")
    exact_bytes = {x["name"]: x["bytes"] for x in cli.json("info", exact)["arrays"]}
    check(exact_bytes["U"] > 3_000_000 and exact_bytes["S"] > 7_000_000, f"exact arrays: {exact_bytes}")
    for label, extra in (("memory", ()), ("stream", ("--stream", "--segment", "32"))):
        twc = cli.path(f"fields-{label}.twc")
        cli.run("encode", source, "-o", twc, "--kg-error", "0.5", "--field", "U=rel:1e-3",
                "--fields", "abs:0.5", *extra)
        info = cli.json("info", twc)
        check(info["format"] == "5.0", f"a file with lossy fields is format {info['format']} (5.0 expected)")
        arrays = {x["name"]: x for x in info["arrays"]}
        u, s = arrays["U"], arrays["S"]
        check(u["coding"] == "lossy" and s["coding"] == "lossy", "the arrays are not lossy")
        rng = original["U"].max(axis=(0, 1)).astype(float) - original["U"].min(axis=(0, 1))
        check(numpy.allclose(u["bound"], 1e-3 * rng, rtol=1e-9), f"U bounds {u['bound']} vs {1e-3 * rng}")
        check(s["bound"] == [0.5] * 6, f"S bounds {s['bound']}")
        # SZ3 needs 4.5 and 2.5 bits per value for U and S at rel 1e-3 (issue 9).
        check(u["bits_per_value"] < 2.0, f"U takes {u['bits_per_value']} bits per value")
        check(s["bytes"] * 10 < exact_bytes["S"], f"S takes {s['bytes']} bytes")
        if label == "memory":
            # points = X + U: the bands code X, U adds the motion; the KG target holds, and
            # the file is smaller than with the motion coded twice (--no-displacement).
            check(info["points_from"] == "U", f"points_from is {info['points_from']}")
            moved = cli.json("compare", source, twc)
            check(moved["kg_error_percent"] <= 0.5 * 1.01, f"KG {moved['kg_error_percent']} %")
            twice = cli.path("twice.twc")
            cli.run("encode", source, "-o", twice, "--kg-error", "0.5", "--field", "U=rel:1e-3",
                    "--fields", "abs:0.5", "--no-displacement")
            check(cli.json("info", twice)["points_from"] is None, "--no-displacement rebuilt the points")
            check(info["bytes"] < os.path.getsize(twice),
                  f"{info['bytes']} bytes, with the motion twice {os.path.getsize(twice)}")
        # twc compare measures each array against the original: info's errors.
        compared = {x["name"]: x for x in cli.json("compare", source, twc)["arrays"]}
        for name, x in (("U", u), ("S", s)):
            check(numpy.allclose(compared[name]["max_error"], x["max_error"], rtol=1e-6),
                  f"compare {name} {compared[name]['max_error']} != info {x['max_error']}")
            check(all(0 < r < m for r, m in zip(compared[name]["rms_error"], compared[name]["max_error"])),
                  f"compare {name} RMS {compared[name]['rms_error']}")
        pvd = cli.path(f"fields-{label}.pvd")
        cli.run("decode", twc, "-o", pvd)
        decoded = read_series_arrays(cli.path(f"fields-{label}"))
        for name, x in (("U", u), ("S", s)):
            err = numpy.abs(decoded[name].astype(float) - original[name]).max(axis=(0, 1))
            check(numpy.all(err <= numpy.array(x["bound"])), f"{label} {name}: error {err} over {x['bound']}")
            check(numpy.all(err > 0.5 * numpy.array(x["bound"])), f"{label} {name}: error {err} far below the bound")
            check(numpy.allclose(err, x["max_error"], rtol=1e-6), f"{name}: info says {x['max_error']}, decoded {err}")
        print(f"{label}: U {u['bytes']} bytes ({u['bits_per_value']:.3f} bits/value), "
              f"S {s['bytes']} bytes ({s['bits_per_value']:.3f}), exact {exact_bytes}")
    cli.run("encode", source, "-o", cli.path("bad.twc"), "--field", "pressure=rel:1e-3", expect=1,
            says="'pressure', which the input does not have (it has 'U', 'S')")
    cli.run("encode", source, "-o", cli.path("bad.twc"), "--field", "U=rel:0", expect=2,
            says="must be a positive number")
    cli.run("encode", source, "-o", cli.path("bad.twc"), "--field", "U", expect=2,
            says="--field takes NAME=BOUND")
    check(not os.path.exists(cli.path("bad.twc")), "a refused encode left a file")
    # Dropped: not in the file at all.
    twc = cli.path("dropped.twc")
    cli.run("encode", source, "-o", twc, "--kg-error", "0.5", "--field", "S=drop", "--field", "U=abs:0.01")
    check([x["name"] for x in cli.json("info", twc)["arrays"]] == ["U"], "S was not dropped")
    return 0


def case_pieces(cli, a):
    """--pieces P: spatial pieces, one target for the file, merged back on
    decoding; --keep-pieces; refusals in words."""
    source = os.path.join(a.examples, "wave.pvd")
    if not os.path.exists(source):
        print(f"SKIP: the example {source} was not generated")
        return SKIP
    one = cli.path("one.twc")
    cli.run("encode", source, "-o", one, "--rate", "2")
    kg_one = cli.json("compare", source, one)["kg_error_percent"]
    for pieces in (2, 3, 4):
        twc = cli.path(f"p{pieces}.twc")
        out = cli.run("encode", source, "-o", twc, "--rate", "2", "--pieces", str(pieces)).stdout
        info = cli.json("info", twc)
        check(info["format"] == "4.0" and len(info["pieces"]) == pieces and info["piece_map"],
              f"{pieces} pieces: format {info['format']}, {len(info['pieces'])} pieces")
        check(info["points"] == 2562 and info["cells"] == 5120, "the merged dataset is not the input's")
        check(abs(info["bpvf"] - 2) <= 0.01 * 2, f"{pieces} pieces: rate {info['bpvf']} not within 1 % of 2")
        stored = sum(p["points"] for p in info["pieces"])
        check(f"{stored} points stored" in out, "encode and info disagree on the points stored")
        direct = cli.json("compare", source, twc)
        print(f"{pieces} pieces at 2 bpvf: KG {direct['kg_error_percent']:.4f} % (one piece {kg_one:.4f} %)")
        # (The grouped band coder's one-piece file is 21 % better than the
        # binary coder's here, its pieces 4-6 %: the ratio grew from 1.1-1.5.)
        check(direct["kg_error_percent"] < 1.8 * kg_one, "pieces cost more than 80 % of KG error at equal rate")
        # Decoded, the pieces merge into the input's points: the same errors.
        pvd = cli.path(f"p{pieces}.pvd")
        cli.run("decode", twc, "-o", pvd)
        via = cli.json("compare", source, pvd)
        check(abs(via["kg_error_percent"] - direct["kg_error_percent"]) <= 1e-6,
              "the decoded files do not hold the merged dataset")
    # --keep-pieces: one file per piece and step, the points the pieces store.
    kept = cli.path("kept.pvd")
    cli.run("decode", cli.path("p4.twc"), "-o", kept, "--keep-pieces")
    files = glob.glob(cli.path("kept", "*.vtp"))
    check(len(files) == 4 * 120, f"--keep-pieces wrote {len(files)} files, not 4 x 120")
    with open(kept) as f:
        check(f.read().count('part="3"') == 120, "the PVD does not list the 4 parts of every step")
    # A target the pieces cannot share, and options that do not go together.
    cli.run("encode", source, "-o", cli.path("x.twc"), "--pieces", "0", expect=2, says="1 or more")
    cli.run("encode", source, "-o", cli.path("x.twc"), "--pieces", "2", "--renumber", expect=1,
            says="leave out --renumber")
    cli.run("encode", source, "-o", cli.path("x.twc"), "--pieces", "6000", expect=1, says="every piece needs")
    check(not os.path.exists(cli.path("x.twc")), "a refused encode left a file")
    # A partitioned series (a .pvtu of 2 pieces a step, with global ids)
    # keeps its pieces, merged back by their ids on decoding; --pieces 1
    # appends them as VTK does (the cut's points twice).
    series = cli.path("parts.pvd")
    maker = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "Python", "make_partitioned_series.py")
    subprocess.run([sys.executable, maker, source, series, "2"], check=True, capture_output=True)
    kept_pieces = cli.path("series.twc")
    cli.run("encode", series, "-o", kept_pieces, "--rate", "2")
    info = cli.json("info", kept_pieces)
    check(len(info["pieces"]) == 2 and info["piece_map"] and info["points"] == 2562,
          f"the series' 2 pieces were not kept and merged: {info['pieces']}, {info['points']} points")
    check(abs(info["bpvf"] - 2) <= 0.01 * 2, f"series: rate {info['bpvf']} not within 1 % of 2")
    by_series = cli.json("compare", series, kept_pieces)["kg_error_percent"]
    by_original = cli.json("compare", source, kept_pieces)["kg_error_percent"]
    check(abs(by_series - by_original) <= 1e-9, "the series merged by its ids is not the original")
    appended = cli.path("appended.twc")
    cli.run("encode", series, "-o", appended, "--rate", "2", "--pieces", "1")
    info = cli.json("info", appended)
    check(len(info["pieces"]) == 1 and info["points"] == 2562 + 2 * 48,
          f"--pieces 1 should append the series' pieces: {info['points']} points")
    # A damaged file of pieces is refused in words.
    with open(cli.path("p4.twc"), "rb") as f:
        data = f.read()
    with open(cli.path("cut.twc"), "wb") as f:
        f.write(data[: len(data) // 2])
    cli.run("decode", cli.path("cut.twc"), "-o", cli.path("cut.pvd"), expect=1, says="truncated")
    return 0


CASES = {name[5:]: f for name, f in globals().items() if name.startswith("case_")}


if __name__ == "__main__":
    sys.exit(twc_cli.main(CASES))
