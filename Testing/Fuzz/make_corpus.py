#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Make the seed corpus of the fuzz targets (Testing/Fuzz/README.md).

    /usr/bin/python3 Testing/Fuzz/make_corpus.py [--twc build/bin/twc] [--data ../shared/data]
                                                 [--out Testing/Fuzz/corpus] [--seeds DIR]

Encodes small sequences with the Release `twc` command-line tool: synthetic
meshes written here as legacy VTK files (triangle and quad grids, tori,
polygons, mixed 3D cells, lines and vertices, meshes that need the valence
coder's repairs, data arrays of several types), the examples of the build
(build/Data) and short pieces of the shared sequences, each with a few
option sets (wavelets, levels, the paper's coding, --renumber, targets).
Then cuts the files into the inputs of each target, one folder per target:

  fuzz_decode, fuzz_inspect, fuzz_decode_crcfix   whole .twc files (1.0 to 5.0)
  fuzz_header         HEAD and TIME payloads
  fuzz_connectivity   numPoints u32 | CONN payload
  fuzz_valence        numPoints u32 | CONN payload after coder byte 1
  fuzz_cells          numPoints u32 | CONN payload after coder byte 2
  fuzz_band           frames-1 u8 | width-1 u8 | height-1 u8 | flags u8 | BAND payload after
                      its band and coding bytes (the grids are the ones fuzz_band builds, so
                      their bands decode in full; other files' bands decode in part)
  fuzz_array          numPoints u32 | numCells u32 | numFrames u32 | ARRY payload
  fuzz_roundtrip      a few fixed random byte strings (its input is not a file)

--out (default Testing/Fuzz/corpus, not in git) gets everything; --seeds DIR
also writes a small subset (the smallest inputs of each kind, within
--seed-budget bytes per target) such as the checked-in Testing/Fuzz/seeds
that the CTest runs start from. Needs the shared data's npz files to be
readable with numpy and VTK's Python modules (/usr/bin/python3 with
python3-paraview) for the shared sequences; without them those are skipped.
"""
import argparse
import json
import math
import os
import random
import shutil
import struct
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.normpath(os.path.join(HERE, "..", ".."))

TARGETS = ["fuzz_decode", "fuzz_inspect", "fuzz_decode_crcfix", "fuzz_header", "fuzz_band",
           "fuzz_connectivity", "fuzz_valence", "fuzz_cells", "fuzz_array", "fuzz_roundtrip"]
# Files over this size are not kept (the targets' -max_len follows the corpus).
MAX_FILE = 100 * 1024


# ---------------------------------------------------------------------------
# Synthetic sequences, as legacy VTK files (one per frame)
# ---------------------------------------------------------------------------

def grid_triangles(w, h):
    """The triangles of fuzz_band.cxx's gridCells, in the same order."""
    cells = []
    for y in range(h - 1):
        for x in range(w - 1):
            v = y * w + x
            cells.append((v, v + 1, v + w + 1))
            cells.append((v, v + w + 1, v + w))
    return cells


def write_vtk(path, points, dataset, cells, point_arrays=(), cell_arrays=()):
    """points: [(x, y, z)]; dataset POLYDATA with cells {"POLYGONS": [...], "LINES": ...} or
    UNSTRUCTURED_GRID with cells [(vtk type, ids)]; arrays: (name, vtk legacy type, values)."""
    out = ["# vtk DataFile Version 3.0", "twc fuzz seed", "ASCII", "DATASET " + dataset,
           "POINTS %d double" % len(points)]
    out += ["%.17g %.17g %.17g" % p for p in points]
    if dataset == "POLYDATA":
        for section in ("VERTICES", "LINES", "POLYGONS", "TRIANGLE_STRIPS"):
            group = cells.get(section, [])
            if group:
                out.append("%s %d %d" % (section, len(group), sum(len(c) + 1 for c in group)))
                out += ["%d %s" % (len(c), " ".join(map(str, c))) for c in group]
        num_cells = sum(len(g) for g in cells.values())
    else:
        out.append("CELLS %d %d" % (len(cells), sum(len(ids) + 1 for _, ids in cells)))
        out += ["%d %s" % (len(ids), " ".join(map(str, ids))) for _, ids in cells]
        out.append("CELL_TYPES %d" % len(cells))
        out += [str(t) for t, _ in cells]
        num_cells = len(cells)
    for header, count, arrays in (("POINT_DATA", len(points), point_arrays),
                                  ("CELL_DATA", num_cells, cell_arrays)):
        if arrays:
            out.append("%s %d" % (header, count))
            for name, kind, values in arrays:
                out += ["SCALARS %s %s 1" % (name, kind), "LOOKUP_TABLE default"]
                out += [repr(v) for v in values]
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


def write_series(folder, frames, dataset, cells, point_arrays=None, cell_arrays=None):
    """frames: list of point lists; *_arrays(t): the arrays of frame t. Returns the glob."""
    os.makedirs(folder, exist_ok=True)
    for t, points in enumerate(frames):
        write_vtk(os.path.join(folder, "f_%04d.vtk" % t), points, dataset, cells,
                  point_arrays(t) if point_arrays else (), cell_arrays(t) if cell_arrays else ())
    return os.path.join(folder, "f_*.vtk")


def write_vtp(path, points, triangles):
    """One ASCII XML polydata file of triangles."""
    with open(path, "w") as f:
        f.write('<?xml version="1.0"?>\n<VTKFile type="PolyData" version="0.1">\n<PolyData>\n'
                '<Piece NumberOfPoints="%d" NumberOfPolys="%d">\n' % (len(points), len(triangles)))
        f.write('<Points><DataArray type="Float32" NumberOfComponents="3" format="ascii">%s'
                '</DataArray></Points>\n' % " ".join("%r %r %r" % p for p in points))
        f.write('<Polys><DataArray type="Int64" Name="connectivity" format="ascii">%s</DataArray>'
                '<DataArray type="Int64" Name="offsets" format="ascii">%s</DataArray></Polys>\n' % (
                    " ".join("%d" % i for t in triangles for i in t),
                    " ".join("%d" % (3 * (k + 1)) for k in range(len(triangles)))))
        f.write("</Piece>\n</PolyData>\n</VTKFile>\n")


def write_blocks(folder, frames, triangles):
    """A PVD of two parts per time step (a multiblock: a 3.0 file with a block
    table, issue 9); frames: per step, the two parts' point lists."""
    os.makedirs(folder, exist_ok=True)
    entries = []
    for t, parts in enumerate(frames):
        for b, points in enumerate(parts):
            name = "b%d_%04d.vtp" % (b, t)
            write_vtp(os.path.join(folder, name), points, triangles)
            entries.append('<DataSet timestep="%d" part="%d" file="%s"/>' % (t, b, name))
    pvd = os.path.join(folder, "blocks.pvd")
    with open(pvd, "w") as f:
        f.write('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n<Collection>\n%s\n'
                '</Collection>\n</VTKFile>\n' % "\n".join(entries))
    return pvd


def wave(x, y, t, n):
    return 0.3 * math.sin(0.7 * x + 0.4 * t) * math.cos(0.5 * y - 0.3 * t) + 0.01 * n


def synthetic(work):
    """(name, input glob, metadata) of the synthetic sequences."""
    rng = random.Random(13)
    seqs = []

    # Triangle grids as fuzz_band builds them; width, height, frames.
    for w, h, frames in ((4, 4, 8), (8, 6, 16), (16, 16, 32), (3, 5, 5), (2, 2, 3), (16, 1, 4),
                         (5, 5, 1)):
        pts = [[(x * 1.0, y * 1.0, wave(x, y, t, rng.random())) for y in range(h) for x in range(w)]
               for t in range(frames)]
        name = "grid%dx%dx%d" % (w, h, frames)
        tris = grid_triangles(w, h)
        glob = write_series(os.path.join(work, name), pts, "POLYDATA",
                            {"POLYGONS": tris} if tris else {"VERTICES": [(v,) for v in range(w * h)]}
                            if (w, h) == (16, 1) else {})
        seqs.append((name, glob, {"grid": (w, h), "points_only": not tris}))

    # A torus (genus 1: the valence coder's merges) of quads, and one of triangles.
    for quads in (True, False):
        w, h, frames = 6, 5, 6
        cells = []
        for y in range(h):
            for x in range(w):
                a, b = y * w + x, y * w + (x + 1) % w
                c, d = ((y + 1) % h) * w + (x + 1) % w, ((y + 1) % h) * w + x
                cells += [(a, b, c, d)] if quads else [(a, b, c), (a, c, d)]
        pts = []
        for t in range(frames):
            frame = []
            for y in range(h):
                for x in range(w):
                    u, v = 2 * math.pi * x / w, 2 * math.pi * y / h
                    r = 1 + 0.1 * math.sin(t + u)
                    frame.append(((2 + r * math.cos(v)) * math.cos(u), (2 + r * math.cos(v)) * math.sin(u),
                                  r * math.sin(v)))
            pts.append(frame)
        name = "torus-" + ("quads" if quads else "tris")
        seqs.append((name, write_series(os.path.join(work, name), pts, "POLYDATA", {"POLYGONS": cells}), {}))

    # Hexagons and pentagons around a centre (polygon fans), with a point array.
    ring = 6
    pts0 = [(0.0, 0.0, 0.0)] + [(math.cos(2 * math.pi * i / ring), math.sin(2 * math.pi * i / ring), 0.0)
                                for i in range(ring)]
    pts0 += [(2 * math.cos(2 * math.pi * (i + 0.5) / ring), 2 * math.sin(2 * math.pi * (i + 0.5) / ring), 0.0)
             for i in range(ring)]
    polys = [tuple(range(1, ring + 1))]
    for i in range(ring):
        polys.append((1 + i, 1 + ring + i, 1 + (i + 1) % ring))
    frames = [[(x, y, 0.1 * t * x * y) for x, y, _ in pts0] for t in range(7)]
    seqs.append(("polygons", write_series(os.path.join(work, "polygons"), frames, "POLYDATA",
                                          {"POLYGONS": polys},
                                          point_arrays=lambda t: [("temperature", "float",
                                                                   [float(i * t) for i in range(len(pts0))])]),
                 {}))

    # Meshes the valence coder repairs: a flipped triangle, three triangles on
    # one edge (non-manifold), two fans sharing a point (copies).
    pts0 = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (1, 1, 0), (0.5, 0.5, 1), (0.5, 0.5, -1), (2, 0, 0), (2, 1, 0),
            (-1, 0, 0), (-1, -1, 0)]
    tris = [(0, 1, 2), (2, 1, 3), (1, 0, 4), (0, 1, 5), (1, 6, 3), (6, 7, 3), (3, 1, 4),  # non-manifold at 0-1
            (0, 8, 9), (2, 3, 0)]                                                              # a bow tie at 0
    frames = [[(x + 0.05 * t, y, z * (1 + 0.1 * t)) for x, y, z in pts0] for t in range(5)]
    seqs.append(("repairs", write_series(os.path.join(work, "repairs"), frames, "POLYDATA",
                                         {"POLYGONS": tris}), {}))

    # Polydata of every kind: vertices, lines, polygons, strips.
    pts0 = [(float(i % 4), float(i // 4), 0.0) for i in range(16)]
    cells = {"VERTICES": [(0,), (5,)], "LINES": [(1, 2, 3), (4, 8)],
             "POLYGONS": [(5, 6, 10, 9), (6, 7, 11)], "TRIANGLE_STRIPS": [(8, 12, 9, 13, 10, 14)]}
    frames = [[(x, y, 0.2 * math.sin(t + x)) for x, y, _ in pts0] for t in range(9)]
    seqs.append(("polydata-kinds", write_series(os.path.join(work, "polydata-kinds"), frames, "POLYDATA", cells), {}))

    # 3D cells (the general cell coder) with point and cell arrays of several types.
    pts0 = [(float(x), float(y), float(z)) for z in range(3) for y in range(2) for x in range(3)]

    def p(x, y, z):
        return z * 6 + y * 3 + x
    cells = [(12, (p(0, 0, 0), p(1, 0, 0), p(1, 1, 0), p(0, 1, 0), p(0, 0, 1), p(1, 0, 1), p(1, 1, 1), p(0, 1, 1))),
             (10, (p(1, 0, 0), p(2, 0, 0), p(2, 1, 0), p(1, 0, 1))),
             (13, (p(1, 0, 1), p(2, 0, 1), p(2, 1, 1), p(1, 0, 2), p(2, 0, 2), p(2, 1, 2))),
             (14, (p(0, 0, 1), p(1, 0, 1), p(1, 1, 1), p(0, 1, 1), p(0, 0, 2))),
             (3, (p(0, 1, 2), p(1, 1, 2))), (1, (p(2, 1, 0),)), (5, (p(0, 0, 2), p(1, 0, 2), p(1, 1, 2))),
             (9, (p(1, 0, 2), p(2, 0, 2), p(2, 1, 2), p(1, 1, 2))), (10, (p(1, 1, 0), p(2, 1, 0), p(2, 1, 1), p(1, 1, 1)))]
    frames = [[(x + 0.1 * t * z, y, z + 0.05 * t * x) for x, y, z in pts0] for t in range(12)]

    def point_arrays(t):
        return [("id", "int", list(range(len(pts0)))),
                ("heat", "double", [0.5 * i + t for i in range(len(pts0))]),
                ("flag", "unsigned_char", [(i + t) % 3 for i in range(len(pts0))])]

    def cell_arrays(t):
        return [("material", "short", [i % 2 for i in range(len(cells))]),
                ("stress", "float", [float(i * t) for i in range(len(cells))])]
    seqs.append(("cells3d", write_series(os.path.join(work, "cells3d"), frames, "UNSTRUCTURED_GRID", cells,
                                         point_arrays, cell_arrays), {}))

    # A random cloud of tetrahedra on shared points (the cell coder's ids).
    n = 40
    pts0 = [(rng.random(), rng.random(), rng.random()) for _ in range(n)]
    tets = [(10, tuple(rng.sample(range(n), 4))) for _ in range(30)]
    frames = [[(x, y, z + 0.01 * t) for x, y, z in pts0] for t in range(4)]
    seqs.append(("tets", write_series(os.path.join(work, "tets"), frames, "UNSTRUCTURED_GRID", tets), {}))
    return seqs


# ---------------------------------------------------------------------------
# The shared sequences and the build's examples, in short pieces
# ---------------------------------------------------------------------------

def shared(work, data, twc):
    seqs = []
    converter = os.path.join(REPO, "Testing", "tools", "npz_to_series.py")
    for name, npz, frames in (("fox", "gltf-fox/fox.npz", 16), ("cow", "cow/cow.npz", 8),
                              ("spheres", "vtk-warping-spheres/warping_spheres.npz", 6),
                              ("horse", "horse-gallop/horse-gallop.npz", 3),
                              ("wavy", "vtk-wavy-series/wavy.npz", 3)):
        path = os.path.join(data, npz)
        if not os.path.exists(path):
            print("make_corpus.py: skipping %s (no %s)" % (name, path))
            continue
        pvd = os.path.join(work, name + ".pvd")
        result = subprocess.run(["/usr/bin/python3", converter, path, pvd, "--frames", str(frames)],
                                capture_output=True, text=True)
        if result.returncode != 0:
            print("make_corpus.py: skipping %s: %s" % (name, result.stderr.strip()))
            continue
        seqs.append((name, pvd, {}))
    for name, path in (("blow", "vtk-blow-molding/blow.e"), ("mug", "vtk-mug-exodus/mug.e")):
        if os.path.exists(os.path.join(data, path)):
            seqs.append((name, os.path.join(data, path), {}))
    plate = os.path.join(data, "sim-calculix-plate-dynamic", "vtu")
    if os.path.isdir(plate):
        pvd = os.path.join(work, "plate.pvd")
        with open(pvd, "w") as f:
            f.write('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n  <Collection>\n')
            for t in range(3):
                f.write('    <DataSet timestep="%g" part="0" file="%s"/>\n'
                        % (0.0003 * (t + 1), os.path.join(plate, "plate_%04d.vtu" % t)))
            f.write("  </Collection>\n</VTKFile>\n")
        seqs.append(("plate", pvd, {}))
    examples = os.path.join(os.path.dirname(os.path.dirname(twc)), "Data")
    for name, ext in (("beam", "vtu"), ("wave", "vtp")):
        if os.path.isdir(os.path.join(examples, name)):
            seqs.append((name, os.path.join(examples, name, name + "_00000?." + ext), {}))
    return seqs


# Option sets: (suffix, arguments). Every sequence gets the first few; the
# grids and small synthetic meshes get them all. RATE and RATE2 are rates
# the sequence can meet (the framing and cells weigh more in small meshes).
OPTIONS = [
    ("kg5", ["--kg-error", "5"]),
    ("paper-kg5", ["--paper", "--kg-error", "5"]),
    ("rate-w20", ["--rate", "RATE", "--wavelet", "2,0"]),
    ("renumber-kg3", ["--renumber", "--kg-error", "3"]),
    ("max-w62-l1", ["--max-error", "0.05", "--wavelet", "6,2", "--levels", "1"]),
    ("paper-w22-l0", ["--paper", "--kg-error", "2", "--wavelet", "2,2", "--levels", "0"]),
    ("op-rate", ["--allocation", "operational", "--rate", "RATE2"]),
    ("auto-kg1", ["--levels", "auto", "--kg-error", "1"]),
]


def encode(twc, source, out, args):
    result = subprocess.run([twc, "encode", source, "-o", out] + args, capture_output=True, text=True)
    if result.returncode != 0:
        return None
    return out


# ---------------------------------------------------------------------------
# Cutting the files
# ---------------------------------------------------------------------------

def sections(data):
    """[(tag, payload)] of a .twc file (docs/FORMAT.md), TEND excluded."""
    out = []
    pos = 16
    while pos + 16 <= len(data):
        tag = data[pos:pos + 4].decode("latin-1")
        size, = struct.unpack_from("<Q", data, pos + 4)
        payload = data[pos + 16:pos + 16 + size]
        if tag == "TEND":
            break
        out.append((tag, payload))
        pos += 16 + size
    return out


def band_counts(frames, levels):
    """Frames of each band, coarse to fine (twcLifting.h, SubbandLayout)."""
    n = [frames]
    for _ in range(levels):
        n.append((n[-1] + 1) // 2)
    return [n[levels]] + [n[levels - b] // 2 for b in range(1, levels + 1)]


def cut(twc, path, name, meta, put):
    data = open(path, "rb").read()
    if len(data) > MAX_FILE:
        return False
    for target in ("fuzz_decode", "fuzz_inspect", "fuzz_decode_crcfix"):
        put(target, name, data)
    info = json.loads(subprocess.run([twc, "info", path, "--json"], capture_output=True, text=True,
                                     check=True).stdout)
    points, frames, cells, levels = info["points"], info["time_steps"], info["cells"], info["levels"]
    counts = band_counts(frames, levels)
    conn_coder = None
    band = 0
    for tag, payload in sections(data):
        if tag in ("HEAD", "TIME"):
            put("fuzz_header", name + "-" + tag.lower(), payload)
        elif tag == "CONN":
            prefixed = struct.pack("<I", points) + payload
            put("fuzz_connectivity", name + "-conn", prefixed)
            conn_coder = payload[0]
            if conn_coder == 1:
                put("fuzz_valence", name + "-valence", struct.pack("<I", points) + payload[1:])
            elif conn_coder == 2:
                put("fuzz_cells", name + "-cells", struct.pack("<I", points) + payload[1:])
        elif tag == "BAND":
            mesh = payload[1] == 1
            flags = (1 if mesh else 0) | (2 if band == 0 else 0) | (4 if conn_coder == 1 else 0)
            w, h = meta.get("grid", (16, 16))
            exact = "grid" in meta and not info.get("renumbered") and counts[band] <= 32
            prefix = bytes([(counts[band] - 1) % 32, w - 1, h - 1, flags])
            put("fuzz_band", "%s-band%d%s" % (name, band, "" if exact else "-partial"), prefix + payload[2:])
            band += 1
        elif tag == "ARRY":
            prefix = struct.pack("<III", points, cells, frames)
            put("fuzz_array", "%s-array%d" % (name, len(payload)), prefix + payload)
    return True


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--twc", default=os.path.join(REPO, "build", "bin", "twc"),
                        help="the Release twc command-line tool (default: build/bin/twc)")
    parser.add_argument("--data", default=os.path.join(REPO, "..", "shared", "data"),
                        help="the shared sequences (default: ../shared/data)")
    parser.add_argument("--out", default=os.path.join(HERE, "corpus"),
                        help="the corpus, one folder per target (default: Testing/Fuzz/corpus)")
    parser.add_argument("--seeds", help="also write a small subset here (e.g. Testing/Fuzz/seeds)")
    parser.add_argument("--seed-budget", type=int, default=16 * 1024,
                        help="bytes of seeds per target (default 16384)")
    args = parser.parse_args()
    if not os.access(args.twc, os.X_OK):
        sys.exit("make_corpus.py: no twc tool at %s (build the Release tree, or give --twc)" % args.twc)

    corpus = {t: {} for t in TARGETS}

    def put(target, name, data):
        if len(data) <= MAX_FILE and data not in corpus[target].values():
            corpus[target][name] = bytes(data)

    work = tempfile.mkdtemp(prefix="twc-corpus-")
    try:
        seqs = synthetic(work) + shared(work, os.path.abspath(args.data), args.twc)
        for name, source, meta in seqs:
            small = name.startswith(("grid", "torus", "polygons", "repairs", "polydata", "cells3d", "tets"))
            options = OPTIONS if small else OPTIONS[:4]
            if name in ("beam", "wave", "plate", "blow", "mug"):
                # Their time-varying arrays are large: the static ones, and
                # the blow molding's (small) time-varying arrays once.
                options = [(s, a + ["--arrays", "static"]) for s, a in options[:3]]
                if name == "blow":
                    options.append(("arrays", ["--kg-error", "5", "--arrays", "all"]))
            rates = {"RATE": "60", "RATE2": "90"} if small else {"RATE": "2", "RATE2": "4"}
            options = [(s, [rates.get(x, x) for x in a]) for s, a in options]
            kept = 0
            for suffix, extra in options:
                out = os.path.join(work, "%s-%s.twc" % (name, suffix))
                # The binary band coder's 1.0 files, whose sections are cut apart.
                if encode(args.twc, source, out, extra + ["--band-coder", "binary"]) and \
                        cut(args.twc, out, "%s-%s" % (name, suffix), meta, put):
                    kept += 1
            print("make_corpus.py: %-16s %d of %d encodings kept" % (name, kept, len(options)))
            if small:
                # Format 2.0: the small sources in segments of 8 frames, whole
                # files for the decoders (their sections are not cut apart:
                # SEGM holds the bands).
                out = os.path.join(work, "%s-seg8.twc" % name)
                if encode(args.twc, source, out, ["--kg-error", "5", "--segment", "8", "--band-coder", "binary"]):
                    with open(out, "rb") as f:
                        data = f.read()
                    if data[8] == 2:
                        for target in ("fuzz_decode", "fuzz_inspect", "fuzz_decode_crcfix"):
                            put(target, "%s-seg8" % name, data)
            if small:
                # Format 5.0 (grouped bands): one segment and segments of 8.
                for suffix, extra in (("grouped", []), ("grouped-seg8", ["--segment", "8"])):
                    out = os.path.join(work, "%s-%s.twc" % (name, suffix))
                    if encode(args.twc, source, out, ["--kg-error", "5"] + extra):
                        with open(out, "rb") as f:
                            data = f.read()
                        if data[8] == 5:
                            for target in ("fuzz_decode", "fuzz_inspect", "fuzz_decode_crcfix"):
                                put(target, "%s-%s" % (name, suffix), data)
            if small:
                # Format 4.0: the small sources in 2 spatial pieces (whole
                # files; each PIEC holds a file the other seeds cover).
                out = os.path.join(work, "%s-pieces2.twc" % name)
                if encode(args.twc, source, out, ["--kg-error", "5", "--pieces", "2", "--segment", "8"]):
                    with open(out, "rb") as f:
                        data = f.read()
                    if data[8] == 4:
                        for target in ("fuzz_decode", "fuzz_inspect", "fuzz_decode_crcfix"):
                            put(target, "%s-pieces2" % name, data)
            if small or name == "blow":
                # Format 3.0: lossy arrays (and, for the blow molding, the
                # points rebuilt from its displacement), whole files.
                out = os.path.join(work, "%s-fields.twc" % name)
                if encode(args.twc, source, out, ["--kg-error", "5", "--fields", "rel:1e-2", "--segment", "8",
                                                  "--band-coder", "binary"]):
                    with open(out, "rb") as f:
                        data = f.read()
                    if data[8] == 3:
                        for target in ("fuzz_decode", "fuzz_inspect", "fuzz_decode_crcfix"):
                            put(target, "%s-fields" % name, data)
        # Format 3.0 with a block table: two small grids as the parts of a PVD.
        rng = random.Random(29)
        tris = grid_triangles(4, 3)
        frames = [[[(x + 5.0 * b, y * 1.0, wave(x, y, t, rng.random())) for y in range(3) for x in range(4)]
                   for b in range(2)] for t in range(8)]
        out = os.path.join(work, "blocks-kg5.twc")
        if encode(args.twc, write_blocks(os.path.join(work, "blocks"), frames, tris), out,
                  ["--kg-error", "5", "--band-coder", "binary"]):
            with open(out, "rb") as f:
                data = f.read()
            if data[8] == 3:
                for target in ("fuzz_decode", "fuzz_inspect", "fuzz_decode_crcfix"):
                    put(target, "blocks-kg5", data)
    finally:
        shutil.rmtree(work, ignore_errors=True)

    # The round trip's input drives a FuzzedDataProvider: fixed random bytes.
    rng = random.Random(7)
    for i, length in enumerate((16, 48, 96, 160, 256, 400, 640, 1024)):
        put("fuzz_roundtrip", "random%d" % i, bytes(rng.randrange(256) for _ in range(length)))

    def write(folder, chosen):
        for target in TARGETS:
            d = os.path.join(folder, target)
            shutil.rmtree(d, ignore_errors=True)
            os.makedirs(d)
            for name in chosen[target]:
                with open(os.path.join(d, name), "wb") as f:
                    f.write(corpus[target][name])

    write(args.out, {t: sorted(corpus[t]) for t in TARGETS})
    total = sum(len(v) for t in TARGETS for v in corpus[t].values())
    print("make_corpus.py: %d inputs, %d bytes in %s" % (sum(len(corpus[t]) for t in TARGETS), total, args.out))
    for t in TARGETS:
        print("  %-20s %4d inputs %9d bytes" % (t, len(corpus[t]), sum(len(v) for v in corpus[t].values())))

    if args.seeds:
        # The smallest input of each source first, round robin, within the budget.
        chosen = {}
        for t in TARGETS:
            groups = {}
            for name in sorted(corpus[t], key=lambda n: (len(corpus[t][n]), n)):
                groups.setdefault(name.split("-")[0], []).append(name)
            picked, used = [], 0
            while any(groups.values()):
                for g in sorted(groups):
                    if groups[g]:
                        name = groups[g].pop(0)
                        if used + len(corpus[t][name]) <= args.seed_budget:
                            picked.append(name)
                            used += len(corpus[t][name])
            chosen[t] = picked
        write(args.seeds, chosen)
        print("make_corpus.py: seeds: %d inputs, %d bytes in %s"
              % (sum(len(c) for c in chosen.values()),
                 sum(len(corpus[t][n]) for t in TARGETS for n in chosen[t]), args.seeds))


if __name__ == "__main__":
    main()
