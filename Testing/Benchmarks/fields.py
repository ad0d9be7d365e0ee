#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Lossy time-varying fields: TWC beside zfp, SZ3 and a delta+zstd baseline (issue 9).

usage: fields.py [DATA] [--twc PATH] [--only NAME[,NAME]] [--quick] [--json FILE]
                 [--work DIR] [--keep] [--venv DIR]

  DATA     the shared data folder (default ../shared/data from the repository root). Every
           sim-* folder in it (its .npz arrays field_*, its .pvd for TWC) and
           vtk-mug-exodus (mug.npz arrays convected and diffused, mug.e for TWC).
  --twc    the twc tool (default build/bin/twc of the repository). Its column prints "n/a"
           where `twc encode --help` does not offer --field.
  --only   datasets by folder name (or a part of it: plate, mug).
  --quick  rel 1e-3 only (default: 1e-2, 1e-3 and 1e-4).
  --json   write every figure (per component, per layout tried, times) to FILE.

The script makes a virtual environment (${TMPDIR:-/tmp}/twc-fields-venv, or --venv; with the
system site packages, so that Debian's numpy and ParaView's vtk module are seen), installs
pysz (SZ3) and zstandard into it from PyPI if they are missing, and runs itself in it. zfp is
Debian's libzfp.so.1 (libzfp-dev 1.0.0) through ctypes.

Bounds: for every field, component c and rel, E_c = rel * (max - min of component c over all
time steps and points). Every coder gets the same absolute bound E_c per component, and every
coder's maximum error is measured on its decoded values (in the field's own dtype) against the
original values.

Columns of the table (one row per dataset, field and rel):
  field      dataset/array, C its number of components, rel the relative bound
  TWC        bits per value: 8 * the bytes of that array in the .twc file (`twc info --json`,
             arrays[].bytes, every segment) / (T V C); encoded from the .pvd (mug.e) with
             --field NAME=rel:REL (TWC computes the same E_c; checked against arrays[].bound)
             and --kg-error 1 for the geometry, whose bytes are not counted
  zfp        bits per value, fixed-accuracy mode, tolerance E_c, its full header counted;
             best of: 2d (each component a (T, V) array, x = V fastest, y = T), 1d (each
             component's T V values in one row), and the same with "+s": the values scaled by
             2^floor(log2 E_c) / E_c before coding and back after decoding, since zfp rounds
             its tolerance down to a power of two (up to 2x finer than asked otherwise)
  SZ3        bits per value, pysz with ABS bound: best of TV (each component a (T, V) array
             at E_c) and TVC (the whole (T, V, C) array at min_c E_c; fields with C > 1)
  delta+zstd bits per value: q = round(x / (2 E_c)), q[0] kept and q[t] - q[t-1] after it,
             zstd level 19 of those integers laid out (T, V) per component, as int32 (i32;
             int64 where needed) or as the narrowest integer holding them (min: int8/16/32),
             the better; 8 bytes per component for the step 2 E_c added; decoded
             cumsum(q) * 2 E_c cast to the field's dtype. Where that cast puts a value over
             E_c (by up to half an ulp of float32), the component is coded with the step
             narrowed by two ulps of its largest magnitude ("+g"), so that the bound holds;
             the notes give the plain step's error and bits
  err/E      each coder's measured max |error| / E_c, the largest over the components
             (must be <= 1; a '!' marks a row where it is not, and such a coder is not
             counted as best peer)
  best/TWC   the smallest peer bits per value over TWC's: > 1 means TWC is smaller
  layouts    the layout that won for zfp / SZ3 / delta in that row
At the end: the arithmetic mean of best/TWC over the rows, and in how many rows TWC is below
the best peer.
"""
import argparse
import ctypes
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.normpath(os.path.join(HERE, "..", ".."))
RELS = (1e-2, 1e-3, 1e-4)
LIBZFP = "/usr/lib/x86_64-linux-gnu/libzfp.so.1"
VENV_MARK = "TWC_FIELDS_IN_VENV"


# ----------------------------------------------------------------------------------------------
# Virtual environment: pysz and zstandard from PyPI, numpy and vtk from the system.

def _imports(python, modules):
    code = "import " + ", ".join(modules)
    return subprocess.run([python, "-c", code], capture_output=True).returncode == 0


def ensure_venv(venv):
    """Make (once) the virtual environment and re-run this script in it."""
    vpy = os.path.join(venv, "bin", "python")
    if os.environ.get(VENV_MARK) == "1":
        return
    if not os.path.exists(vpy):
        base = None
        for cand in (sys.executable, "/usr/bin/python3"):
            if cand and os.path.exists(cand) and _imports(cand, ["numpy"]):
                base = cand
                break
        if base is None:
            sys.exit("fields.py: no python3 with numpy found (tried %s and /usr/bin/python3)"
                     % sys.executable)
        print(f"making the virtual environment {venv} (from {base})", flush=True)
        subprocess.run([base, "-m", "venv", "--system-site-packages", venv], check=True)
    if not _imports(vpy, ["numpy", "pysz", "zstandard"]):
        print("installing pysz and zstandard into " + venv, flush=True)
        subprocess.run([vpy, "-m", "pip", "install", "-q", "pysz", "zstandard"], check=True)
    env = dict(os.environ)
    env[VENV_MARK] = "1"
    os.execve(vpy, [vpy, os.path.abspath(__file__)] + sys.argv[1:], env)


# ----------------------------------------------------------------------------------------------
# Datasets.

class Field:
    def __init__(self, dataset, name, values):
        self.dataset = dataset
        self.name = name
        self.values = values if values.ndim == 3 else values[:, :, None]  # (T, V, C)
        self.T, self.V, self.C = self.values.shape
        self.dtype = values.dtype
        v = self.values.astype(np.float64)
        self.range = v.max(axis=(0, 1)) - v.min(axis=(0, 1))  # per component

    def component(self, c):
        return np.ascontiguousarray(self.values[:, :, c])


class Dataset:
    def __init__(self, name, folder, twc_input, npz, arrays, points):
        self.name = name
        self.folder = folder
        self.twc_input = twc_input
        self.fields = [Field(self, a, npz[k]) for a, k in arrays]
        self.points0 = points  # (V, 3) positions of the first step, for the point-order check


def find_datasets(data, only):
    found = []
    for entry in sorted(os.listdir(data)):
        folder = os.path.join(data, entry)
        if not os.path.isdir(folder):
            continue
        if entry.startswith("sim-"):
            npzs = [f for f in sorted(os.listdir(folder)) if f.endswith(".npz")]
            pvds = [f for f in sorted(os.listdir(folder)) if f.endswith(".pvd")]
            if not npzs or not pvds:
                print(f"{entry}: no .npz or no .pvd, skipped")
                continue
            found.append((entry, folder, os.path.join(folder, pvds[0]),
                          os.path.join(folder, npzs[0]), None))
        elif entry == "vtk-mug-exodus":
            found.append((entry, folder, os.path.join(folder, "mug.e"),
                          os.path.join(folder, "mug.npz"), ["convected", "diffused"]))
    if only:
        wanted = only.split(",")
        found = [f for f in found if any(w == f[0] or w in f[0] for w in wanted)]
    datasets = []
    for entry, folder, twc_input, npzfile, keys in found:
        npz = np.load(npzfile)
        if keys is None:
            arrays = [(k[len("field_"):], k) for k in npz.files if k.startswith("field_")]
        else:
            arrays = [(k, k) for k in keys if k in npz.files]
        if "positions" in npz.files:
            points = np.asarray(npz["positions"][0], dtype=np.float64)
        else:
            points = np.asarray(npz["points"], dtype=np.float64)
        arrays_loaded = {k: npz[k] for _, k in arrays}
        datasets.append(Dataset(entry, folder, twc_input, arrays_loaded, arrays, points))
    return datasets


# ----------------------------------------------------------------------------------------------
# Reading VTK files (original inputs and TWC's decoded output).

def vtk_module():
    try:
        import vtk  # noqa: F401  (ParaView's VTK, from the system site packages)
        from vtk.util.numpy_support import vtk_to_numpy
        return vtk, vtk_to_numpy
    except ImportError:
        return None, None


def pvd_files(pvd):
    root = ET.parse(pvd).getroot()
    base = os.path.dirname(os.path.abspath(pvd))
    return [os.path.join(base, d.get("file")) for d in root.iter("DataSet")]


def read_xml_dataset(path):
    vtk, _ = vtk_module()
    r = vtk.vtkXMLGenericDataObjectReader()
    r.SetFileName(path)
    r.Update()
    return r.GetOutput()


def get_array(obj, name, association="point"):
    _, v2n = vtk_module()
    data = obj.GetCellData() if association == "cell" else obj.GetPointData()
    a = data.GetArray(name)
    if a is None:
        return None
    return v2n(a)


def read_exodus_step(path, step):
    """mug.e as TWC reads it: nodes unsqueezed, every block, nodal arrays of the first block."""
    vtk, v2n = vtk_module()
    r = vtk.vtkExodusIIReader()
    r.SetFileName(path)
    r.SetSqueezePoints(False)
    r.UpdateInformation()
    for b in range(r.GetNumberOfObjects(vtk.vtkExodusIIReader.ELEM_BLOCK)):
        r.SetObjectStatus(vtk.vtkExodusIIReader.ELEM_BLOCK, b, 1)
    r.SetAllArrayStatus(vtk.vtkExodusIIReader.NODAL, 1)
    r.SetTimeStep(step)
    r.Update()
    it = r.GetOutput().NewIterator()
    it.InitTraversal()
    while not it.IsDoneWithTraversal():
        block = it.GetCurrentDataObject()
        if block is not None and block.GetPoints() is not None:
            return block
        it.GoToNextItem()
    return None


def check_input_order(ds):
    """The .npz arrays are compared with TWC's decoding of the .pvd / mug.e: check on the first
    step that the input, read with VTK, has the same points and the same values as the .npz."""
    vtk, v2n = vtk_module()
    if vtk is None:
        return "vtk not importable: the .npz order is not checked against the input"
    if ds.twc_input.endswith(".pvd"):
        obj = read_xml_dataset(pvd_files(ds.twc_input)[0])
    else:
        obj = read_exodus_step(ds.twc_input, 0)
    pts = v2n(obj.GetPoints().GetData()).astype(np.float64)
    problems = []
    diag = np.linalg.norm(ds.points0.max(axis=0) - ds.points0.min(axis=0))
    # mug.npz holds the coordinates rounded to float32; the reader gives doubles.
    if pts.shape != ds.points0.shape or np.abs(pts - ds.points0).max() > 1e-6 * diag:
        problems.append("points differ")
    for f in ds.fields:
        a = get_array(obj, f.name)
        if a is None:
            problems.append(f"no array {f.name}")
            continue
        a = a.reshape(f.V, -1).astype(np.float64)
        if a.shape != (f.V, f.C) or np.abs(a - f.values[0].astype(np.float64)).max() > 0:
            problems.append(f"{f.name} differs")
    if problems:
        return "first step of %s against the .npz: %s" % (os.path.basename(ds.twc_input),
                                                           ", ".join(problems))
    return None


# ----------------------------------------------------------------------------------------------
# Peers. Each returns dict(bytes=..., err=[max |error| per component], layout=...).

def max_errors(orig, dec):
    """max |dec - orig| per component of (T, V, C) arrays, in float64."""
    d = np.abs(dec.astype(np.float64) - orig.astype(np.float64))
    return d.reshape(-1, orig.shape[-1]).max(axis=0)


class Zfp:
    HEADER_FULL = 0x7

    def __init__(self):
        z = ctypes.CDLL(LIBZFP)
        P, S, D, I, U = ctypes.c_void_p, ctypes.c_size_t, ctypes.c_double, ctypes.c_int, ctypes.c_uint
        for name, res, args in (
                ("zfp_field_1d", P, [P, I, S]),
                ("zfp_field_2d", P, [P, I, S, S]),
                ("zfp_field_free", None, [P]),
                ("zfp_stream_open", P, [P]),
                ("zfp_stream_close", None, [P]),
                ("zfp_stream_set_accuracy", D, [P, D]),
                ("zfp_stream_maximum_size", S, [P, P]),
                ("zfp_stream_set_bit_stream", None, [P, P]),
                ("zfp_stream_rewind", None, [P]),
                ("zfp_write_header", S, [P, P, U]),
                ("zfp_read_header", S, [P, P, U]),
                ("zfp_compress", S, [P, P]),
                ("zfp_decompress", S, [P, P]),
                ("stream_open", P, [P, S]),
                ("stream_close", None, [P])):
            fn = getattr(z, name)
            fn.restype = res
            fn.argtypes = args
        self.z = z

    def _field(self, arr, dims):
        ztype = 3 if arr.dtype == np.float32 else 4
        ptr = arr.ctypes.data_as(ctypes.c_void_p)
        if len(dims) == 1:
            return self.z.zfp_field_1d(ptr, ztype, dims[0])
        return self.z.zfp_field_2d(ptr, ztype, dims[0], dims[1])  # nx (fastest), ny

    def compress(self, arr, tol, dims):
        z = self.z
        arr = np.ascontiguousarray(arr)
        field = self._field(arr, dims)
        zs = z.zfp_stream_open(None)
        z.zfp_stream_set_accuracy(zs, tol)
        cap = z.zfp_stream_maximum_size(zs, field) + 64
        buf = ctypes.create_string_buffer(cap)
        bs = z.stream_open(ctypes.cast(buf, ctypes.c_void_p), cap)
        z.zfp_stream_set_bit_stream(zs, bs)
        z.zfp_stream_rewind(zs)
        if z.zfp_write_header(zs, field, self.HEADER_FULL) == 0:
            raise RuntimeError("zfp_write_header failed")
        n = z.zfp_compress(zs, field)
        z.zfp_field_free(field)
        z.zfp_stream_close(zs)
        z.stream_close(bs)
        if n == 0:
            raise RuntimeError("zfp_compress failed")
        return buf.raw[:n]

    def decompress(self, data, dtype, dims):
        z = self.z
        out = np.empty(int(np.prod(dims)), dtype=dtype)
        field = self._field(out, dims)
        buf = ctypes.create_string_buffer(data, len(data))
        bs = z.stream_open(ctypes.cast(buf, ctypes.c_void_p), len(data))
        zs = z.zfp_stream_open(bs)
        z.zfp_stream_rewind(zs)
        if z.zfp_read_header(zs, field, self.HEADER_FULL) == 0:
            raise RuntimeError("zfp_read_header failed")
        if z.zfp_decompress(zs, field) == 0:
            raise RuntimeError("zfp_decompress failed")
        z.zfp_field_free(field)
        z.zfp_stream_close(zs)
        z.stream_close(bs)
        return out

    def run(self, f, E):
        """Every layout on every component; the best total per layout family."""
        results = {}
        for layout in ("2d", "1d", "2d+s", "1d+s"):
            total, errs = 0, []
            for c in range(f.C):
                x = f.component(c)
                dims = (f.V, f.T) if layout.startswith("2d") else (f.T * f.V,)
                if E[c] == 0:
                    total += constant_bytes(x)
                    errs.append(float(np.abs(x - x.flat[0]).max()))
                    continue
                scale = 1.0
                if layout.endswith("+s"):
                    k = math.floor(math.log2(E[c]))
                    scale = 2.0 ** k / E[c]
                if scale == 1.0:
                    data = self.compress(x, E[c], dims)
                    dec = self.decompress(data, x.dtype, dims).reshape(x.shape)
                else:
                    xs = (x.astype(np.float64) * scale).astype(x.dtype)
                    data = self.compress(xs, E[c] * scale, dims)
                    dec = (self.decompress(data, x.dtype, dims).astype(np.float64) / scale)
                    dec = dec.astype(x.dtype).reshape(x.shape)
                total += len(data)
                errs.append(float(max_errors(x[:, :, None], dec[:, :, None])[0]))
            results[layout] = dict(bytes=total, err=errs, layout=layout)
        return results


def constant_bytes(x):
    return x.dtype.itemsize  # a constant component: its value


class Sz3:
    def __init__(self):
        from pysz import sz, szConfig, szErrorBoundMode
        self.sz, self.szConfig, self.mode = sz, szConfig, szErrorBoundMode

    def code(self, x, E):
        config = self.szConfig()
        config.errorBoundMode = self.mode.ABS
        config.absErrorBound = float(E)
        compressed, _ = self.sz.compress(np.ascontiguousarray(x), config)
        dec, _ = self.sz.decompress(compressed, x.dtype, x.shape)
        return len(compressed), np.asarray(dec).reshape(x.shape)

    def run(self, f, E):
        results = {}
        total, errs = 0, []
        for c in range(f.C):
            x = f.component(c)
            if E[c] == 0:
                total += constant_bytes(x)
                errs.append(float(np.abs(x - x.flat[0]).max()))
                continue
            n, dec = self.code(x, E[c])
            total += n
            errs.append(float(max_errors(x[:, :, None], dec[:, :, None])[0]))
        results["TV"] = dict(bytes=total, err=errs, layout="TV")
        if f.C > 1 and min(E) > 0:
            x = np.ascontiguousarray(f.values)
            n, dec = self.code(x, min(E))
            results["TVC"] = dict(bytes=n, err=[float(e) for e in max_errors(x, dec)],
                                  layout="TVC")
        return results


class Delta:
    def __init__(self):
        import zstandard
        self.cctx = zstandard.ZstdCompressor(level=19)
        self.dctx = zstandard.ZstdDecompressor()

    @staticmethod
    def quantize(x, step):
        """q = round(x / step) and the max error of q * step cast to x's dtype."""
        x64 = x.astype(np.float64)
        q = np.rint(x64 / step).astype(np.int64)  # (T, V)
        return q, float(np.abs((q * step).astype(x.dtype).astype(np.float64) - x64).max())

    def code(self, x, q, step, layout):
        """zstd -19 of the differences along time; bytes and the decoded max error."""
        d = q.copy()
        d[1:] -= q[:-1]
        lo, hi = int(d.min()), int(d.max())
        kinds = (np.int32, np.int64) if layout == "i32" else (np.int8, np.int16, np.int32, np.int64)
        kind = next(k for k in kinds if np.iinfo(k).min <= lo and hi <= np.iinfo(k).max)
        data = self.cctx.compress(np.ascontiguousarray(d.astype(kind)).tobytes())
        back = np.frombuffer(self.dctx.decompress(data), dtype=kind).reshape(x.shape)
        dec = (np.cumsum(back.astype(np.int64), axis=0) * step).astype(x.dtype)
        return len(data) + 8, float(np.abs(dec.astype(np.float64) - x).max())  # + the step

    def run(self, f, E):
        """The step is 2 E_c. Where casting q * 2 E_c to the field's dtype puts values over
        E_c (by up to half an ulp), the component is coded with the step narrowed by two ulps
        of its largest magnitude (layout suffix "+g"). The plain step's bytes and errors are
        kept too (bytes_plain, err_plain)."""
        plan = []  # per component: (x, q, step, q of the plain step, suffix, plain error)
        for c in range(f.C):
            x = f.component(c)
            if E[c] == 0:
                plan.append((x, None, 0.0, None, "", float(np.abs(x - x.flat[0]).max())))
                continue
            step = 2.0 * E[c]
            q, plain = self.quantize(x, step)
            q_plain, suffix = q, ""
            if plain > E[c]:
                ulp = float(np.spacing(np.abs(x).max().astype(x.dtype) + x.dtype.type(E[c])))
                step = 2.0 * (E[c] - ulp)
                q, _ = self.quantize(x, step)
                suffix = "+g"
            plan.append((x, q, step, q_plain, suffix, plain))
        results = {}
        for layout in ("i32", "min"):
            total, errs, total_plain = 0, [], 0
            for c, (x, q, step, q_plain, suffix, plain) in enumerate(plan):
                if q is None:
                    total += constant_bytes(x)
                    total_plain += constant_bytes(x)
                    errs.append(plain)
                    continue
                n, e = self.code(x, q, step, layout)
                total += n
                errs.append(e)
                if suffix:
                    n = self.code(x, q_plain, 2.0 * E[c], layout)[0]
                total_plain += n
            suffix = "+g" if any(p[4] for p in plan) else ""
            results[layout] = dict(bytes=total, err=errs, layout=layout + suffix,
                                   bytes_plain=total_plain, err_plain=[p[5] for p in plan])
        return results


def best_of(results, E):
    """The smallest layout whose every component holds its bound (else the smallest)."""
    good = [r for r in results.values() if ratio_err(r["err"], E) <= 1]
    return min(good or list(results.values()), key=lambda r: r["bytes"])


# ----------------------------------------------------------------------------------------------
# TWC.

def twc_supports_fields(twc):
    if not os.path.exists(twc):
        return False, f"{twc} not found"
    p = subprocess.run([twc, "encode", "--help"], capture_output=True, text=True)
    text = p.stdout + p.stderr
    if re.search(r"--field(?!s)", text):
        return True, None
    return False, "twc encode has no --field yet"


def run_cmd(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: exit {p.returncode}: {p.stderr.strip()[-2000:]}")
    return p.stdout


def significant_digits(text):
    mantissa = re.split("[eE]", str(text))[0].lstrip("+-").replace(".", "")
    return max(1, len(mantissa.lstrip("0")))


def printed_precision(text):
    """Half a unit of the last significant digit of a printed number, relative to it."""
    return 0.5 * 10.0 ** (1 - significant_digits(text)) * 1.0001


ARRAY_LINE = re.compile(r"^array\s+(.+?) \((point|cell), (\d+) x (\w+),[^)]*\), within "
                        r"(\S+?): (\d+) bytes")
BOUND_LINE = re.compile(r"^\s+bound ([-+0-9.eE ]+), max error ([-+0-9.eE ]+)$")


def parse_encode_report(text):
    """The arrays of `twc encode`'s report: 'array NAME (point, C x TYPE, ...), within
    rel:R: N bytes, ...' and below it 'bound B..., max error M...'."""
    arrays = []
    for line in text.splitlines():
        m = ARRAY_LINE.match(line)
        if m:
            arrays.append(dict(name=m.group(1), association=m.group(2),
                               components=int(m.group(3)), bytes=int(m.group(6)),
                               coding="lossless" if m.group(5) == "lossless" else "lossy"))
            continue
        m = BOUND_LINE.match(line)
        if m and arrays:
            arrays[-1]["bound"] = [float(v) for v in m.group(1).split()]
            arrays[-1]["max_error"] = [float(v) for v in m.group(2).split()]
    return arrays


def twc_run(twc, ds, rel, work, E_of):
    """Encode ds.twc_input with every field at rel, read the array bytes and bounds from
    `twc info --json`, decode and measure every array's max error per component.
    Returns {field name: dict(bytes, err, bound, encoder_max_error, warnings)} and a list of
    dataset-level warnings."""
    out = os.path.join(work, f"{ds.name}-{rel:g}.twc")
    cmd = [twc, "encode", ds.twc_input, "-o", out, "--kg-error", "1"]
    for f in ds.fields:
        cmd += ["--field", f"{f.name}=rel:{rel!r}"]
    t0 = time.perf_counter()
    report = run_cmd(cmd)
    t_enc = time.perf_counter() - t0
    text = run_cmd([twc, "info", out, "--json"])
    info = json.loads(text)
    warnings = []
    tol = 1e-9
    if "arrays" in info:
        listed = info["arrays"]
        # A relative difference of 1e-9 is asked, or half a unit of the last digit that
        # `twc info --json` prints where that is coarser (9 significant digits: 5e-9).
        floats = []
        json.loads(text, parse_float=lambda v: floats.append(v) or 0.0)
        tol = max([1e-9] + [printed_precision(max(floats, key=significant_digits))]
                  if floats else [1e-9])
    else:
        # Until `twc info --json` lists the arrays: the encoder's own report, whose bounds
        # have 4 significant digits.
        listed = parse_encode_report(report)
        tol = 1e-3
        warnings.append("twc info --json has no \"arrays\": array bytes and bounds taken from "
                        "the lines 'array ...' of twc encode (bounds checked to 4 digits)")
    arrays = {}
    for a in listed:
        arrays.setdefault(a.get("name"), []).append(a)
    res = {}
    for f in ds.fields:
        cands = arrays.get(f.name, [])
        a = next((x for x in cands if x.get("association", "point") == "point"), None)
        if a is None:
            warnings.append(f"{f.name}: not among the arrays TWC reports")
            continue
        w = []
        if a.get("coding") != "lossy":
            w.append(f"coded {a.get('coding')}")
        if int(a.get("components", f.C)) != f.C:
            w.append(f"{a.get('components')} components, expected {f.C}")
        bound = [float(b) for b in a.get("bound", [])]
        E = E_of(f)
        if len(bound) != f.C:
            w.append(f"bound has {len(bound)} entries, expected {f.C}")
        else:
            for c in range(f.C):
                if abs(bound[c] - E[c]) > tol * max(abs(E[c]), 1e-300):
                    w.append(f"bound[{c}] {bound[c]:.9g} != E_c {E[c]:.9g}")
        res[f.name] = dict(bytes=int(a["bytes"]), bound=bound,
                           encoder_max_error=a.get("max_error"), warnings=w, err=None)
    # Decode and measure.
    ddir = os.path.join(work, f"{ds.name}-{rel:g}-decoded")
    shutil.rmtree(ddir, ignore_errors=True)
    os.makedirs(ddir)
    pvd = os.path.join(ddir, "out.pvd")
    t0 = time.perf_counter()
    run_cmd([twc, "decode", out, "-o", pvd])
    t_dec = time.perf_counter() - t0
    vtk, v2n = vtk_module()
    if vtk is None:
        warnings.append("vtk not importable: TWC's decoded values not checked")
    else:
        files = pvd_files(pvd)
        T = ds.fields[0].T
        if len(files) != T:
            warnings.append(f"decoded {len(files)} steps, expected {T}")
        errs = {f.name: np.zeros(f.C) for f in ds.fields}
        missing = set()
        first = read_xml_dataset(files[0]) if files else None
        if first is not None and first.GetNumberOfPoints() != ds.points0.shape[0]:
            # The CLI reads Exodus files as ParaView does (the IOSS reader: each element
            # block with its own nodes, so that nodes shared by two blocks come twice) and
            # the .npz holds each node once: `twc compare` decodes the file and measures
            # every array against the original read the CLI's way.
            warnings.append(f"decoded {first.GetNumberOfPoints()} points (the IOSS reader's), "
                            f"the .npz {ds.points0.shape[0]} nodes: errors from twc compare")
            compared = json.loads(run_cmd([twc, "compare", ds.twc_input, out, "--json"]))
            by_name = {a["name"]: a for a in compared.get("arrays", [])}
            for f in ds.fields:
                if f.name in res and f.name in by_name:
                    res[f.name]["err"] = [float(e) for e in by_name[f.name]["max_error"]]
                elif f.name in res:
                    res[f.name]["warnings"].append("twc compare does not report it")
            files = []
        for t, path in enumerate(files[:T]):
            obj = read_xml_dataset(path)
            if t == 0:
                pts = v2n(obj.GetPoints().GetData()).astype(np.float64)
                if pts.shape != ds.points0.shape:
                    warnings.append(f"decoded {pts.shape[0]} points, expected {ds.points0.shape[0]}")
                else:
                    diag = np.linalg.norm(ds.points0.max(axis=0) - ds.points0.min(axis=0))
                    dev = np.linalg.norm(pts - ds.points0, axis=1).max()
                    if dev > 0.05 * diag:
                        warnings.append(f"decoded points of step 0 are up to {dev / diag:.3g} "
                                        "diagonals from the original: point order differs?")
            for f in ds.fields:
                a = get_array(obj, f.name)
                if a is None or a.size != f.V * f.C:
                    missing.add(f.name)
                    continue
                e = max_errors(f.values[t][None], a.reshape(1, f.V, f.C))
                errs[f.name] = np.maximum(errs[f.name], e)
        for f in ds.fields:
            if f.name in res and files:
                if f.name in missing:
                    res[f.name]["warnings"].append("array missing in the decoded files")
                else:
                    res[f.name]["err"] = [float(e) for e in errs[f.name]]
    for r in res.values():
        r["encode_s"], r["decode_s"] = t_enc, t_dec
    shutil.rmtree(ddir, ignore_errors=True)
    return res, warnings


# ----------------------------------------------------------------------------------------------

def ratio_err(errs, E):
    """The largest err_c / E_c (0 / 0 counts 0, x / 0 infinity)."""
    worst = 0.0
    for e, b in zip(errs, E):
        if b > 0:
            worst = max(worst, e / b)
        elif e > 0:
            worst = math.inf
    return worst


def fmt_bits(x):
    return "n/a" if x is None else f"{x:.3f}"


def fmt_err(x):
    if x is None:
        return "n/a"
    return f"{x:.3f}" + ("!" if x > 1 else "")


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("data", nargs="?", default=os.path.join(REPO, "..", "shared", "data"))
    p.add_argument("--twc", default=os.path.join(REPO, "build", "bin", "twc"))
    p.add_argument("--only", default="")
    p.add_argument("--quick", action="store_true")
    p.add_argument("--json", default="")
    p.add_argument("--work", default="")
    p.add_argument("--keep", action="store_true", help="keep the .twc files in the work folder")
    p.add_argument("--venv", default=os.path.join(os.environ.get("TMPDIR") or "/tmp",
                                                  "twc-fields-venv"))
    a = p.parse_args()
    ensure_venv(a.venv)

    global np
    import numpy as np
    t_start = time.perf_counter()
    rels = (1e-3,) if a.quick else RELS
    data = os.path.normpath(a.data)
    datasets = find_datasets(data, a.only)
    if not datasets:
        sys.exit(f"fields.py: no dataset found in {data}" + (f" for --only {a.only}" if a.only else ""))
    twc_ok, why = twc_supports_fields(a.twc)
    if not twc_ok:
        print(f"TWC column n/a: {why}")
    work = a.work or tempfile.mkdtemp(prefix="twc-fields-")
    os.makedirs(work, exist_ok=True)

    zfp, sz3, delta = Zfp(), Sz3(), Delta()
    peers = (("zfp", zfp), ("SZ3", sz3), ("delta", delta))
    rows, notes = [], []
    times = {"TWC": 0.0, "zfp": 0.0, "SZ3": 0.0, "delta": 0.0}
    for ds in datasets:
        note = check_input_order(ds)
        if note:
            notes.append(f"{ds.name}: {note}")
            print("WARNING " + notes[-1], flush=True)
        for rel in rels:
            def E_of(f, rel=rel):
                return [float(rel * r) for r in f.range]
            twc_res, twc_warn = {}, []
            if twc_ok:
                try:
                    t0 = time.perf_counter()
                    twc_res, twc_warn = twc_run(a.twc, ds, rel, work, E_of)
                    times["TWC"] += time.perf_counter() - t0
                except (RuntimeError, ValueError, KeyError) as e:
                    twc_warn = [f"TWC failed: {e}"]
                for w in twc_warn:
                    notes.append(f"{ds.name} rel {rel:g}: {w}")
                    print("WARNING " + notes[-1], flush=True)
            for f in ds.fields:
                E = E_of(f)
                n = f.T * f.V * f.C
                row = dict(dataset=ds.name, field=f.name, T=f.T, V=f.V, C=f.C, rel=rel,
                           dtype=str(f.dtype), bound=E, range=[float(r) for r in f.range])
                for label, peer in peers:
                    t0 = time.perf_counter()
                    results = peer.run(f, E)
                    times[label] += time.perf_counter() - t0
                    best = best_of(results, E)
                    row[label] = dict(bits=8.0 * best["bytes"] / n, bytes=best["bytes"],
                                      err_plain=best.get("err_plain"),
                                      bits_plain=(8.0 * best["bytes_plain"] / n
                                                  if "bytes_plain" in best else None),
                                      err=best["err"], err_ratio=ratio_err(best["err"], E),
                                      layout=best["layout"],
                                      tried={k: dict(bits=8.0 * r["bytes"] / n, err=r["err"],
                                                     err_ratio=ratio_err(r["err"], E))
                                             for k, r in results.items()})
                r = twc_res.get(f.name)
                if r is not None:
                    row["TWC"] = dict(bits=8.0 * r["bytes"] / n, bytes=r["bytes"], err=r["err"],
                                      err_ratio=None if r["err"] is None else ratio_err(r["err"], E),
                                      bound=r["bound"], encoder_max_error=r["encoder_max_error"],
                                      encode_s=r["encode_s"], decode_s=r["decode_s"])
                    if row["TWC"]["err_ratio"] is not None and row["TWC"]["err_ratio"] > 1:
                        r["warnings"].append(f"TWC max error {row['TWC']['err_ratio']:.9g} x "
                                             "its bound (on the decoded values)")
                    for w in r["warnings"]:
                        notes.append(f"{ds.name}/{f.name} rel {rel:g}: {w}")
                        print("WARNING " + notes[-1], flush=True)
                else:
                    row["TWC"] = None
                plain = ratio_err(row["delta"]["err_plain"], E)
                if plain > 1:
                    notes.append(f"{ds.name}/{f.name} rel {rel:g}: delta with step 2 E_c: max error "
                                 f"{plain:.9g} x E_c (float rounding of the decoded values) "
                                 f"at {row['delta']['bits_plain']:.3f} bits/value; "
                                 f"{row['delta']['layout']}: {row['delta']['bits']:.3f}")
                ok_peers = [row[k]["bits"] for k, _ in peers if row[k]["err_ratio"] <= 1]
                for k, _ in peers:
                    if row[k]["err_ratio"] > 1:
                        notes.append(f"{ds.name}/{f.name} rel {rel:g}: {k} max error "
                                     f"{row[k]['err_ratio']:.7g} x its bound ({row[k]['layout']}), "
                                     "not counted as best peer")
                row["best_peer_bits"] = min(ok_peers) if ok_peers else None
                row["best_over_twc"] = None
                if row["TWC"] is not None and row["best_peer_bits"] is not None:
                    row["best_over_twc"] = row["best_peer_bits"] / row["TWC"]["bits"]
                rows.append(row)
                print(f"done {ds.name}/{f.name} rel {rel:g} "
                      f"({time.perf_counter() - t_start:.0f} s)", flush=True)

    # The table.
    head = ("| field | C | rel | TWC | zfp | SZ3 | delta+zstd | err/E TWC | zfp | SZ3 | delta "
            "| best/TWC | layouts zfp / SZ3 / delta |")
    print()
    print("bits per value (every coder at the same absolute bound per component)")
    print(head)
    print("|" + "---|" * (head.count("|") - 1))
    for r in rows:
        twc = r["TWC"]
        cells = [f"{r['dataset']}/{r['field']}", str(r["C"]), f"{r['rel']:g}",
                 fmt_bits(twc["bits"] if twc else None), fmt_bits(r["zfp"]["bits"]),
                 fmt_bits(r["SZ3"]["bits"]), fmt_bits(r["delta"]["bits"]),
                 fmt_err(twc["err_ratio"] if twc else None), fmt_err(r["zfp"]["err_ratio"]),
                 fmt_err(r["SZ3"]["err_ratio"]), fmt_err(r["delta"]["err_ratio"]),
                 "n/a" if r["best_over_twc"] is None else f"{r['best_over_twc']:.2f}",
                 f"{r['zfp']['layout']} / {r['SZ3']['layout']} / {r['delta']['layout']}"]
        print("| " + " | ".join(cells) + " |")
    ratios = [r["best_over_twc"] for r in rows if r["best_over_twc"] is not None]
    below = sum(1 for r in rows if r["best_over_twc"] is not None and r["best_over_twc"] > 1)
    print()
    if ratios:
        print(f"mean best-peer / TWC over {len(ratios)} rows: {sum(ratios) / len(ratios):.3f}; "
              f"TWC below the best peer in {below} of {len(ratios)} rows")
    else:
        print("mean best-peer / TWC: n/a (no TWC figures)")
    wins = {}
    for r in rows:
        if r["best_peer_bits"] is not None:
            k = min((k for k in ("zfp", "SZ3", "delta") if r[k]["err_ratio"] <= 1),
                    key=lambda k: r[k]["bits"])
            wins[k] = wins.get(k, 0) + 1
    print("best peer: " + ", ".join(f"{k} in {v} rows" for k, v in sorted(wins.items())))
    elapsed = time.perf_counter() - t_start
    print("time: %.1f s (TWC %.1f, zfp %.1f, SZ3 %.1f, delta+zstd %.1f)"
          % (elapsed, times["TWC"], times["zfp"], times["SZ3"], times["delta"]))
    if notes:
        print("notes:")
        for n_ in notes:
            print("  " + n_)
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(dict(data=data, twc=a.twc if twc_ok else None, twc_note=why,
                           rels=list(rels), rows=rows, notes=notes, seconds=elapsed,
                           seconds_per_coder=times), fh, indent=1,
                      default=lambda o: None if o is None else float(o))
    if not a.keep and not a.work:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
