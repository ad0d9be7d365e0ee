# SPDX-License-Identifier: BSD-3-Clause
"""The numpy API of the Python package twc (twc.compress, twc.decompress, twc.info).

    PYTHONPATH=<build>/lib/python3.11/dist-packages /usr/bin/python3 test_numpy_api.py \\
        --twc <build>/bin/twc --shared ../shared/data --work /tmp/twc-numpy

runs pytest on this file (Debian's python3-pytest), the docstrings' examples
included. The cow tests are skipped without ../shared/data/cow/cow.npz; the
whole run exits 77 (a skip for ctest) without pytest. The timing of
twc.compress against `twc encode` on the cow is printed, not asserted.
"""
import argparse
import doctest
import json
import os
import re
import subprocess
import sys
import time

import numpy as np

# pytest imports this file anew (not as __main__): the options reach it
# through the environment that main() sets.
OPTIONS = argparse.Namespace(twc=os.environ.get("TWC_TEST_TWC"),
                             shared=os.environ.get("TWC_TEST_SHARED"),
                             work=os.environ.get("TWC_TEST_WORK", "/tmp/twc-numpy-test"))

try:
    import pytest
except ImportError:  # run as a script without pytest: a skip
    pytest = None

import twc  # noqa: E402
import twc.numpy_api  # noqa: E402


# --- data ---------------------------------------------------------------------

def cow():
    path = os.path.join(OPTIONS.shared or "", "cow", "cow.npz")
    if not os.path.isfile(path):
        pytest.skip("no shared data: %s" % path)
    d = np.load(path)
    return d["positions"], d["triangles"]


def hex_grid(frames=40):
    """A 12 x 10 x 8 grid of points (11 x 9 x 7 hexahedra) bending and breathing
    over `frames` steps, in float64; a time-varying float32 temperature and a
    static int32 material id per cell."""
    nx, ny, nz = 12, 10, 8
    z, y, x = np.meshgrid(np.arange(nz), np.arange(ny), np.arange(nx), indexing="ij")
    rest = np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1).astype(np.float64)
    point = lambda i, j, k: (k * ny + j) * nx + i  # noqa: E731
    hexes = []
    for k in range(nz - 1):
        for j in range(ny - 1):
            for i in range(nx - 1):
                hexes.append([point(i, j, k), point(i + 1, j, k), point(i + 1, j + 1, k),
                              point(i, j + 1, k), point(i, j, k + 1), point(i + 1, j, k + 1),
                              point(i + 1, j + 1, k + 1), point(i, j + 1, k + 1)])
    hexes = np.array(hexes, np.int64)
    times = np.linspace(0.0, 2.0, frames)
    phase = 2 * np.pi * times[:, None]
    positions = np.repeat(rest[None], frames, axis=0)
    positions[:, :, 1] += 0.3 * np.sin(phase + 0.5 * rest[None, :, 0]) * rest[None, :, 2] / nz
    positions[:, :, 0] *= 1 + 0.05 * np.cos(phase)
    temperature = (300 + 10 * np.sin(phase + rest[None, :, 0])).astype(np.float32)
    material = (np.arange(len(hexes)) % 3).astype(np.int32)
    return positions, hexes, times, {"temperature": temperature}, {"material": material}


def kg_error(original, decoded):
    """100 ||A - A'|| / ||A - E(A)||, E(A) each frame's mean (twcMetrics)."""
    a = original.astype(np.float64)
    err = np.sum((a - decoded.astype(np.float64)) ** 2)
    dev = np.sum((a - a.mean(axis=1, keepdims=True)) ** 2)
    return 100 * np.sqrt(err / dev)


def bpvf(data, positions):
    return 8.0 * len(data) / (positions.shape[0] * positions.shape[1])


# --- the same data as files, for `twc encode` ------------------------------------

def write_pvd(path, positions, cells, times, cell_type=None, point_data=None, cell_data=None):
    """A PVD of .vtp (polydata, cells as polys) or .vtu (cell_type given) files."""
    from vtkmodules.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray
    from vtkmodules.vtkCommonCore import vtkPoints
    from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkPolyData, vtkUnstructuredGrid
    from vtkmodules.vtkIOXML import vtkXMLPolyDataWriter, vtkXMLUnstructuredGridWriter

    stem = os.path.splitext(os.path.basename(path))[0]
    folder = os.path.join(os.path.dirname(path), stem)
    os.makedirs(folder, exist_ok=True)
    cells = np.asarray(cells, np.int64)
    offsets = np.arange(0, cells.size + 1, cells.shape[1], dtype=np.int64)
    cell_array = vtkCellArray()
    cell_array.SetData(numpy_to_vtkIdTypeArray(offsets, deep=1),
                       numpy_to_vtkIdTypeArray(cells.ravel(), deep=1))
    entries = []
    for k in range(positions.shape[0]):
        points = vtkPoints()
        points.SetData(numpy_to_vtk(np.ascontiguousarray(positions[k]), deep=1))
        if cell_type is None:
            data, writer, ext = vtkPolyData(), vtkXMLPolyDataWriter(), "vtp"
            data.SetPoints(points)
            data.SetPolys(cell_array)
        else:
            data, writer, ext = vtkUnstructuredGrid(), vtkXMLUnstructuredGridWriter(), "vtu"
            data.SetPoints(points)
            data.SetCells(cell_type, cell_array)
        for source, target in ((point_data, data.GetPointData()), (cell_data, data.GetCellData())):
            for name, values in (source or {}).items():
                v = values[k] if values.ndim == 3 or (values.ndim == 2 and values.shape[0] ==
                                                      positions.shape[0] and source is point_data
                                                      and values.shape[1] == positions.shape[1]) \
                    else values
                array = numpy_to_vtk(np.ascontiguousarray(v), deep=1)
                array.SetName(name)
                target.AddArray(array)
        name = "%s_%06d.%s" % (stem, k, ext)
        writer.SetFileName(os.path.join(folder, name))
        writer.SetInputData(data)
        writer.SetDataModeToAppended()
        writer.EncodeAppendedDataOff()
        writer.SetCompressorTypeToNone()
        assert writer.Write() == 1
        entries.append('    <DataSet timestep=%s file="%s/%s"/>' % (
            '"%s"' % repr(float(times[k])), stem, name))
    with open(path, "w") as f:
        f.write('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n'
                "  <Collection>\n%s\n  </Collection>\n</VTKFile>\n" % "\n".join(entries))


def cli_encode(pvd, out, *options):
    """Runs `twc encode`; returns (bytes, encode seconds it reports)."""
    run = subprocess.run([OPTIONS.twc, "encode", pvd, "-o", out] + list(options),
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    seconds = float(re.search(r"encode ([0-9.]+) s", run.stdout).group(1))
    with open(out, "rb") as f:
        return f.read(), seconds


def work(name):
    folder = os.path.join(OPTIONS.work, name)
    os.makedirs(folder, exist_ok=True)
    return folder


# --- round trips ------------------------------------------------------------------

TARGETS = [dict(rate=2.0), dict(kg_error=1.0), dict(max_error=None), dict(step=None)]


def check_targets(positions, cells, max_error, step, **kwargs):
    for target in TARGETS:
        name, value = next(iter(target.items()))
        value = {"max_error": max_error, "step": step}.get(name, value)
        data = twc.compress(positions, cells, **{name: value}, **kwargs)
        out = twc.decompress(data)
        assert out.positions.shape == positions.shape
        assert out.positions.dtype == positions.dtype
        if name == "rate":
            assert abs(bpvf(data, positions) - value) <= 0.005 * value, bpvf(data, positions)
        elif name == "kg_error":
            assert abs(kg_error(positions, out.positions) - value) <= 0.01 * value
        elif name == "max_error":
            assert np.all(np.abs(out.positions.astype(np.float64) - positions) <= value)
        else:
            # A uniform grid of `step` rounds within step/2 a coordinate; the
            # subband steps spread it, so only its order is checked.
            assert 0 < np.abs(out.positions - positions).max() < 10 * step
            coarser = twc.compress(positions, cells, step=4 * step, **kwargs)
            assert len(coarser) < len(data)
        np.testing.assert_array_equal(out.cells, cells)


def test_cow_targets():
    positions, triangles = cow()
    check_targets(positions, triangles, max_error=1e-3, step=1e-3)


def test_hex_grid_targets():
    positions, hexes, times, point_data, cell_data = hex_grid()
    # The arrays are kept exactly (32 bits per point per frame for the
    # temperature): the targets on the geometry alone, then with the arrays.
    check_targets(positions, hexes, max_error=1e-4, step=1e-3, times=times,
                  cell_type="hexahedron")
    out = twc.decompress(twc.compress(positions, hexes, times, cell_type="hexahedron",
                                      point_data=point_data, cell_data=cell_data, rate=40))
    assert out.dataset == "unstructured"
    assert np.all(out.cell_types == 12)
    np.testing.assert_array_equal(out.times, times)
    np.testing.assert_array_equal(out.point_data["temperature"], point_data["temperature"])
    np.testing.assert_array_equal(out.cell_data["material"], cell_data["material"])
    assert out.point_data["temperature"].dtype == np.float32


def test_float32_stays_float32_and_float64_float64():
    positions, hexes, times, _, _ = hex_grid(frames=8)
    for dtype in (np.float32, np.float64):
        data = twc.compress(positions.astype(dtype), hexes, cell_type="hexahedron", step=1e-3)
        assert twc.info(data)["precision"] == np.dtype(dtype).name
        assert twc.decompress(data).positions.dtype == dtype


def test_flat_cell_list_and_mixed_polydata():
    positions = np.random.default_rng(1).random((8, 6, 3)).astype(np.float32)
    flat = [3, 0, 1, 2, 4, 1, 2, 3, 4, 5, 0, 1, 2, 3, 4]  # triangle, quad, pentagon
    out = twc.decompress(twc.compress(positions, flat, max_error=1e-3))
    assert out.dataset == "polydata"
    assert out.cell_types.tolist() == [5, 9, 7]
    assert out.cells.tolist() == flat


# --- the bytes of `twc encode` ------------------------------------------------------

def test_bytes_equal_cli_cow():
    positions, triangles = cow()
    pvd = os.path.join(work("cow"), "cow.pvd")
    write_pvd(pvd, positions, triangles, np.arange(len(positions), dtype=np.float64))
    for options, kwargs in (((), {}), (("--max-error", "0.001"), dict(max_error=1e-3)),
                            (("--kg-error", "0.5", "--levels", "auto"),
                             dict(kg_error=0.5, levels="auto")),
                            (("--rate", "2", "--renumber"), dict(rate=2, renumber=True))):
        cli, cli_seconds = cli_encode(pvd, pvd[:-4] + ".twc", *options)
        start = time.perf_counter()
        data = twc.compress(positions, triangles, **kwargs)
        seconds = time.perf_counter() - start
        assert data == cli, options
        assert twc.decompress(data).renumbered == ("--renumber" in options)
        print("\ncow %s: twc.compress %.3f s, twc encode %.3f s (its encode step), "
              "%d bytes, equal" % (" ".join(options) or "--rate 2 (default)", seconds,
                                   cli_seconds, len(data)))


def test_bytes_equal_cli_hex_grid():
    from vtkmodules.vtkCommonDataModel import VTK_HEXAHEDRON
    positions, hexes, times, point_data, cell_data = hex_grid()
    pvd = os.path.join(work("hex"), "hex.pvd")
    write_pvd(pvd, positions, hexes, times, VTK_HEXAHEDRON, point_data, cell_data)
    for options, kwargs in ((("--rate", "40"), dict(rate=40)),
                            (("--step", "0.01", "--wavelet", "2,2", "--levels", "3"),
                             dict(step=0.01, wavelet="2,2", levels=3)),
                            (("--max-error", "0.001", "--renumber"),
                             dict(max_error=1e-3, renumber=True))):
        cli, _ = cli_encode(pvd, pvd[:-4] + ".twc", *options)
        data = twc.compress(positions, hexes, times, cell_type="hexahedron",
                            point_data=point_data, cell_data=cell_data, **kwargs)
        assert data == cli, options
    # twc.info is `twc info --json` without the file name.
    run = subprocess.run([OPTIONS.twc, "info", pvd[:-4] + ".twc", "--json"],
                         capture_output=True, text=True, check=True)
    expected = json.loads(run.stdout)
    del expected["file"]
    assert twc.info(data) == expected


# --- frames and levels ----------------------------------------------------------------

def test_frames_and_levels():
    positions, hexes, times, point_data, _ = hex_grid(frames=40)
    data = twc.compress(positions, hexes, times, cell_type="hexahedron", max_error=1e-4,
                        levels=3, point_data=point_data)
    full = twc.decompress(data)
    part = twc.decompress(data, frames=slice(5, 12))
    np.testing.assert_array_equal(part.positions, full.positions[5:12])
    np.testing.assert_array_equal(part.times, times[5:12])
    np.testing.assert_array_equal(part.original_frames, np.arange(5, 12))
    np.testing.assert_array_equal(part.point_data["temperature"],
                                  full.point_data["temperature"][5:12])
    pair = twc.decompress(data, frames=(30, 40))
    np.testing.assert_array_equal(pair.positions, full.positions[30:40])
    for level in range(4):
        out = twc.decompress(data, level=level)
        stride = 2 ** (3 - level)
        assert np.all(out.original_frames % stride == 0)
        assert out.positions.shape[0] == len(out.original_frames)
        np.testing.assert_array_equal(out.times, times[out.original_frames])
        np.testing.assert_array_equal(out.point_data["temperature"],
                                      point_data["temperature"][out.original_frames])
    assert twc.decompress(data, level=3).positions.shape == positions.shape


def test_segments():
    """Time segments: a 5.0 file (2.0 layout, grouped bands) whose frames decode alone, as
    `twc encode --segment`."""
    positions, hexes, times, point_data, _ = hex_grid(frames=90)
    data = twc.compress(positions, hexes, times, cell_type="hexahedron", max_error=1e-4,
                        point_data=point_data, segment=32)
    info = twc.info(data)
    assert info["format"] == "5.0" and info["segments"] == 3 and info["segment_frames"] == 32
    full = twc.decompress(data)
    assert np.abs(full.positions - positions).max() <= 1e-4
    part = twc.decompress(data, frames=(40, 47))   # from the second segment only
    np.testing.assert_array_equal(part.positions, full.positions[40:47])
    np.testing.assert_array_equal(part.original_frames, np.arange(40, 47))
    np.testing.assert_array_equal(part.point_data["temperature"], point_data["temperature"][40:47])
    across = twc.decompress(data, frames=slice(30, 34))
    np.testing.assert_array_equal(across.positions, full.positions[30:34])
    empty = twc.decompress(data, frames=(50, 50))
    assert empty.positions.shape == (0,) + positions.shape[1:]
    # The default: 128 frames a segment, as the command line; 90 frames are one.
    assert twc.numpy_api.DEFAULT_SEGMENT == 128
    assert twc.info(twc.compress(positions, hexes, times, cell_type="hexahedron",
                                 max_error=1e-4))["segments"] == 1
    with pytest.raises(ValueError, match="segment"):
        twc.compress(positions, hexes, times, cell_type="hexahedron", segment=-1)


def test_lossy_fields():
    """fields=: the time-varying float arrays within their bounds (a 5.0 file), the
    static int32 material exact, what each got in decompress().coding."""
    positions, hexes, times, point_data, cell_data = hex_grid(frames=40)
    exact = twc.compress(positions, hexes, times, cell_type="hexahedron", kg_error=1,
                         point_data=point_data, cell_data=cell_data)
    data = twc.compress(positions, hexes, times, cell_type="hexahedron", kg_error=1,
                        point_data=point_data, cell_data=cell_data, fields="rel:1e-3")
    assert twc.info(data)["format"] == "5.0" and len(data) < len(exact)
    d = twc.decompress(data)
    for name, original in point_data.items():
        coding = d.coding[("point", name)]
        err = np.abs(d.point_data[name].astype(float) - original)
        if original.dtype.kind == "f" and original.ndim >= 2 and original.shape[0] == 40:
            assert coding["lossy"]
            o = original.reshape(40, original.shape[1], -1).astype(np.float64)
            rng = o.max(axis=(0, 1)) - o.min(axis=(0, 1))
            np.testing.assert_allclose(coding["bound"], 1e-3 * rng, rtol=1e-12)
            assert err.reshape(40, original.shape[1], -1).max(axis=(0, 1)).tolist() <= coding["bound"]
        else:
            assert not coding["lossy"] and err.max() == 0
    for name, original in cell_data.items():
        assert np.array_equal(d.cell_data[name], original) or d.coding[("cell", name)]["lossy"]
    one = twc.compress(positions, hexes, times, cell_type="hexahedron", kg_error=1,
                       point_data=point_data, cell_data=cell_data,
                       fields={"temperature": "abs:0.05", "*": "lossless"})
    t = twc.decompress(one)
    assert t.coding[("point", "temperature")]["bound"] == [0.05]
    assert np.abs(t.point_data["temperature"] - point_data["temperature"]).max() <= 0.05
    with pytest.raises(ValueError, match="fields must be"):
        twc.compress(positions, hexes, times, cell_type="hexahedron", fields=3)
    with pytest.raises(ValueError, match="not a field bound"):
        twc.compress(positions, hexes, times, cell_type="hexahedron", fields="relative")


# --- errors ---------------------------------------------------------------------------

def test_errors_are_exceptions_with_sentences():
    positions, hexes, times, _, _ = hex_grid(frames=8)
    assert issubclass(twc.Error, ValueError)
    with pytest.raises(ValueError, match=r"shape \(T, V, 3\)"):
        twc.compress(positions[:, :, :2], hexes, cell_type="hexahedron")
    with pytest.raises(ValueError, match=r"shape \(T, V, 3\)"):
        twc.compress(positions[0], hexes, cell_type="hexahedron")
    with pytest.raises(ValueError, match="cell_type"):
        twc.compress(positions, hexes)
    bad = positions.copy()
    bad[3, 7, 1] = np.nan
    with pytest.raises(twc.Error, match="Point 7 of time step 3 .*NaN"):
        twc.compress(bad, hexes, cell_type="hexahedron")
    with pytest.raises(twc.Error, match="refers to point 5000 but there are only 960 points"):
        twc.compress(positions, np.where(hexes == 0, 5000, hexes), cell_type="hexahedron")
    with pytest.raises(ValueError, match="one target"):
        twc.compress(positions, hexes, cell_type="hexahedron", rate=2, step=0.1)
    with pytest.raises(ValueError, match="times"):
        twc.compress(positions, hexes, times[:-1], cell_type="hexahedron")
    with pytest.raises(twc.Error, match="increase"):
        twc.compress(positions, hexes, times[::-1].copy(), cell_type="hexahedron")
    with pytest.raises(ValueError, match="integers"):
        twc.compress(positions, hexes.astype(float), cell_type="hexahedron")
    with pytest.raises(ValueError, match="temperature"):
        twc.compress(positions, hexes, cell_type="hexahedron",
                     point_data={"temperature": np.zeros((8, 959), np.float32)})
    with pytest.raises(twc.Error):
        twc.compress(positions, hexes, cell_type="hexahedron", wavelet="3,3")
    data = twc.compress(positions, hexes, cell_type="hexahedron", step=1e-3)
    with pytest.raises(twc.Error):
        twc.decompress(data[: len(data) // 2])
    with pytest.raises(twc.Error):
        twc.info(b"not a twc file")


def test_vtk_reader_reads_compress_output():
    """The package docstring's VTK 9.2 way (setters, no keyword arguments)."""
    if not hasattr(twc, "vtkTWCReader"):
        pytest.skip("no VTK modules in this Python")
    positions, triangles = np.random.default_rng(2).random((16, 50, 3), np.float32), [[0, 1, 2]]
    path = os.path.join(work("reader"), "x.twc")
    with open(path, "wb") as f:
        f.write(twc.compress(positions, triangles, max_error=1e-3))
    reader = twc.vtkTWCReader()
    reader.SetFileName(path)
    reader.Update()
    output = reader.GetOutputDataObject(0)
    assert output.GetNumberOfPoints() == 50 and output.GetNumberOfCells() == 1


# --- the docstrings' examples ------------------------------------------------------------

def test_doctests():
    for module in (twc.numpy_api, twc):
        result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
        assert result.failed == 0, module.__name__


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--twc", required=True, help="the twc command-line tool")
    parser.add_argument("--shared", default="", help="../shared/data")
    parser.add_argument("--work", required=True, help="a scratch folder")
    args, rest = parser.parse_known_args()
    if pytest is None:
        print("test_numpy_api.py: no pytest (apt-get install python3-pytest): skipped")
        return 77
    os.environ.update(TWC_TEST_TWC=args.twc, TWC_TEST_SHARED=args.shared,
                      TWC_TEST_WORK=args.work)
    os.makedirs(args.work, exist_ok=True)
    # -s: the timings are printed; -p no:cacheprovider: nothing written beside the sources.
    return pytest.main([__file__, "-v", "-s", "-p", "no:cacheprovider"] + rest)


if __name__ == "__main__":
    sys.exit(main())
