# SPDX-License-Identifier: BSD-3-Clause
"""TWC for numpy: compress (T, V, 3) positions and their cells to .twc bytes and back.

No VTK objects are involved: this binds the VTK-free codec directly (module
twc._twccore), in the manner of zfpy.compress_numpy and DracoPy.encode. The bytes
are those `twc encode` writes for the same data and options, and `twc decode`,
the ParaView reader and vtkTWCReader read them.

>>> import numpy as np, twc
>>> positions = np.random.default_rng(0).random((16, 50, 3), dtype=np.float32)
>>> data = twc.compress(positions, [[0, 1, 2], [0, 2, 3]], max_error=1e-3)
>>> out = twc.decompress(data)
>>> out.positions.shape, out.positions.dtype, out.cells.tolist()
((16, 50, 3), dtype('float32'), [[0, 1, 2], [0, 2, 3]])
>>> bool(np.abs(out.positions - positions).max() <= 1e-3)
True
>>> twc.info(data)["time_steps"]
16
"""
import json

import numpy as np

from . import _twccore
from ._twccore import Error

#: Frames per time segment, as `twc encode --segment` (docs/BENCHMARKS.md measures it).
DEFAULT_SEGMENT = 128

Error.__module__ = "twc"  # shown as twc.Error, the name users catch

__all__ = ["compress", "decompress", "info", "Decoded", "Error"]

# VTK cell type ids (vtkCellType.h) by the names users write.
CELL_TYPES = {
    "vertex": 1, "poly_vertex": 2, "line": 3, "poly_line": 4, "triangle": 5,
    "triangle_strip": 6, "polygon": 7, "pixel": 8, "quad": 9, "tetra": 10, "voxel": 11,
    "hexahedron": 12, "wedge": 13, "pyramid": 14, "pentagonal_prism": 15,
    "hexagonal_prism": 16, "quadratic_edge": 21, "quadratic_triangle": 22,
    "quadratic_quad": 23, "quadratic_tetra": 24, "quadratic_hexahedron": 25,
    "quadratic_wedge": 26, "quadratic_pyramid": 27,
}

# The cell types vtkPolyData holds, by the part that keeps them (verts, lines,
# polys, strips): vtkPolyData numbers its cells part after part.
_POLYDATA_PART = {1: 0, 2: 0, 3: 1, 4: 1, 5: 2, 7: 2, 9: 2, 6: 3}

# A (F, k) cell array without cell_type: the polydata cell of k points.
_DEFAULT_TYPE = {1: 1, 2: 3, 3: 5, 4: 9}

# numpy dtype -> VTK type id of the data arrays carried exactly.
_VTK_TYPE = {
    np.dtype(np.int8): 15, np.dtype(np.uint8): 3, np.dtype(np.int16): 4,
    np.dtype(np.uint16): 5, np.dtype(np.int32): 6, np.dtype(np.uint32): 7,
    np.dtype(np.int64): 16, np.dtype(np.uint64): 17, np.dtype(np.float32): 10,
    np.dtype(np.float64): 11,
}
_NUMPY_TYPE = {v: k for k, v in _VTK_TYPE.items()}
_NUMPY_TYPE.update({2: np.dtype(np.int8), 8: np.dtype(np.int64), 9: np.dtype(np.uint64),
                    12: np.dtype(np.int64)})


def _polydata_type(vtk_type, size):
    """The type vtkPolyData reports for a cell of `size` points in the part of
    `vtk_type` (it names polygons, lines and vertices by their size)."""
    part = _POLYDATA_PART[vtk_type]
    if part == 0:
        return 1 if size == 1 else 2
    if part == 1:
        return 3 if size == 2 else 4
    if part == 2:
        return {3: 5, 4: 9}.get(size, 7)
    return 6


def _cell_type_id(cell_type):
    if isinstance(cell_type, str):
        key = cell_type.lower().replace(" ", "_")
        if key not in CELL_TYPES:
            raise ValueError("Unknown cell_type '%s': give a VTK cell type id or one of %s."
                             % (cell_type, ", ".join(sorted(CELL_TYPES))))
        return CELL_TYPES[key]
    if isinstance(cell_type, (bool, np.bool_)) or not isinstance(cell_type, (int, np.integer)):
        raise ValueError("cell_type must be a VTK cell type id or name, not %r." % (cell_type,))
    return int(cell_type)


def _cells(cells, cell_type, dataset):
    """(types uint8, offsets int64, connectivity int64, unstructured bool)."""
    if cells is None:
        sizes = np.zeros(0, np.int64)
        connectivity = np.zeros(0, np.int64)
    else:
        array = np.asarray(cells)
        if array.size == 0:
            array = array.astype(np.int64)
        if array.dtype.kind not in "iu":
            raise ValueError("The cells must be integers (point indices), not %s." % array.dtype)
        if array.ndim == 2:
            sizes = np.full(array.shape[0], array.shape[1], np.int64)
            connectivity = array.astype(np.int64).ravel()
        elif array.ndim == 1:
            # VTK's flat list n, i0 .. in-1, n, ...
            flat = array.astype(np.int64)
            sizes, starts, i = [], [], 0
            while i < flat.size:
                n = int(flat[i])
                if n < 1 or i + 1 + n > flat.size:
                    raise ValueError("The flat cell list is cut or malformed at entry %d: a cell "
                                     "of %d points needs %d values after it, %d are left."
                                     % (i, n, max(n, 1), flat.size - i - 1))
                sizes.append(n)
                starts.append(i + 1)
                i += 1 + n
            sizes = np.array(sizes, np.int64)
            connectivity = (np.concatenate([flat[s:s + n] for s, n in zip(starts, sizes)])
                            if len(sizes) else np.zeros(0, np.int64))
        else:
            raise ValueError("The cells must be an (F, k) array or a flat VTK cell list "
                             "[n, i0, ..., n, ...], not an array of shape %s." % (array.shape,))
    offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)

    if cell_type is None:
        types = np.empty(sizes.size, np.uint8)
        for size in np.unique(sizes):
            size = int(size)
            if cells is not None and np.asarray(cells).ndim == 2 and size not in _DEFAULT_TYPE:
                raise ValueError("Cells of %d points need cell_type= (e.g. 'hexahedron' for 8, "
                                 "'wedge' for 6, 'tetra' for 4 points)." % size)
            types[sizes == size] = _DEFAULT_TYPE.get(size, 7)
    elif isinstance(cell_type, (str, int, np.integer)):
        types = np.full(sizes.size, _cell_type_id(cell_type), np.uint8)
    else:
        types = np.array([_cell_type_id(c) for c in cell_type], np.uint8)
        if types.size != sizes.size:
            raise ValueError("cell_type gives %d types for %d cells." % (types.size, sizes.size))

    polydata_ok = all(int(t) in _POLYDATA_PART for t in np.unique(types))
    if dataset is None:
        dataset = "polydata" if polydata_ok else "unstructured"
    if dataset not in ("polydata", "unstructured"):
        raise ValueError("dataset must be 'polydata' or 'unstructured', not %r." % (dataset,))
    if dataset == "polydata":
        if not polydata_ok:
            raise ValueError("vtkPolyData holds vertices, lines, polygons and strips only: "
                             "use dataset='unstructured' for these cells.")
        parts = np.array([_POLYDATA_PART[int(t)] for t in types], np.int64)
        if parts.size and np.any(np.diff(parts) < 0):
            raise ValueError("Polydata numbers its cells vertices first, then lines, polygons "
                             "and strips: sort the cells so, or pass dataset='unstructured'.")
        types = np.array([_polydata_type(int(t), int(n)) for t, n in zip(types, sizes)], np.uint8)
    return types, offsets, connectivity, dataset == "unstructured"


def _data_arrays(data, association, frames, tuples, what):
    """The (name, association, vtk type, components, time-varying, bytes) tuples."""
    out = []
    for name, values in (data or {}).items():
        if not isinstance(name, str) or not name:
            raise ValueError("%s names must be non-empty strings, not %r." % (what, name))
        a = np.asarray(values)
        if a.dtype == np.bool_:
            a = a.astype(np.uint8)
        if a.dtype not in _VTK_TYPE:
            raise ValueError("%s '%s' has dtype %s; TWC carries int8 to int64, uint8 to uint64, "
                             "float32 and float64." % (what, name, a.dtype))
        a = np.ascontiguousarray(a, a.dtype.newbyteorder("="))
        varying = a.ndim == 3 or (a.ndim == 2 and a.shape == (frames, tuples))
        if varying:
            if a.shape[:2] != (frames, tuples):
                raise ValueError("%s '%s' has shape %s: a time-varying array is (T, %d[, k]) "
                                 "with T = %d." % (what, name, a.shape, tuples, frames))
            components = a.shape[2] if a.ndim == 3 else 1
            # As `twc encode` reads a series: an array that never changes is stored once.
            if np.all(a == a[:1]):
                a, varying = np.ascontiguousarray(a[0]), False
        else:
            if a.ndim not in (1, 2) or a.shape[0] != tuples:
                raise ValueError("%s '%s' has shape %s: give (%d[, k]) for a static array or "
                                 "(T, %d[, k]) for a time-varying one."
                                 % (what, name, a.shape, tuples, tuples))
            components = a.shape[1] if a.ndim == 2 else 1
        if components < 1:
            raise ValueError("%s '%s' has no components." % (what, name))
        out.append((name, association, _VTK_TYPE[a.dtype], int(components), bool(varying),
                    a.tobytes()))
    return out


def compress(positions, cells=None, times=None, *, rate=None, kg_error=None, max_error=None,
             step=None, wavelet="4,2", levels=None, point_data=None, cell_data=None,
             cell_type=None, dataset=None, renumber=False, segment=DEFAULT_SEGMENT,
             fields=None):
    """Compress an animated mesh to the bytes of a .twc file.

    positions  (T, V, 3) array: V points in each of T frames. float32 stays float32
               in the file and float64 float64 (integers are taken as float64).
    cells      None (points only), an (F, k) integer array of point indices, or a
               VTK-style flat list [n, i0, ..., i(n-1), n, ...]. Without cell_type, an
               (F, k) array is a polydata surface of k = 3 triangles, k = 4 quads
               (VTK_QUAD), k = 2 lines or k = 1 vertices; in a flat list cells of 3 or
               more points are triangles, quads or polygons by their size.
    cell_type  a VTK cell type id or name ('tetra', 'hexahedron', 'wedge', ...; see
               twc.numpy_api.CELL_TYPES) for every cell, or one per cell. Needed for
               any other k, e.g. cells (F, 8) with cell_type='hexahedron'.
    dataset    'polydata' or 'unstructured' (vtkUnstructuredGrid); by default
               polydata when every cell is one polydata holds (vertices, lines,
               polygons, strips, in that order), else an unstructured grid. The
               decoder returns this kind, and ParaView opens it as such.
    times      T increasing values (default 0, 1, ..., T-1).
    rate / kg_error / max_error / step
               at most one target: bits per vertex per frame, every byte counted
               (default rate=2, as `twc encode`); KG error in percent (met within
               1 %); an absolute bound on every decoded coordinate (guaranteed);
               or a quantization step in coordinate units.
    wavelet    lifting scheme "2,0", "2,2", "4,2" (default) or "6,2".
    levels     temporal decomposition levels: an int, "auto" (the rate-distortion
               models choose) or None (4, 7 from 1024 frames).
    point_data, cell_data
               dicts name -> array kept exactly: (T, V[, k]) time-varying or (V[, k])
               static (F instead of V for cell data). A 2-D array of shape (T, V)
               is time-varying scalars. A time-varying array whose frames are all
               equal is stored once, as `twc encode` stores it.
    fields     how the time-varying float arrays of point_data and cell_data are
               kept, as `twc encode --field`: a bound for every one ("rel:1e-3":
               every decoded value within 1e-3 of its component's range over all
               frames; "abs:0.01": within 0.01; "lossless", the default; "drop"), or
               a dict name -> bound, the key "*" for those not named. Integer and
               static arrays stay exact. decompress(...).coding says what each got.
    renumber   drop the point ids (as `twc encode --renumber`): the decoded points
               come in the connectivity coder's traversal order.
    segment    code the frames in time segments of this many frames (default 128,
               as `twc encode --segment`), each decodable on its own, so that
               decompress(frames=...) decodes only the segments it needs; 0 keeps
               one segment. The target holds for the whole.

    Raises ValueError for bad arguments and shapes, and twc.Error (a ValueError)
    with the codec's own sentence for data it cannot code: NaN or infinite
    coordinates, times that do not increase, cells naming missing points.

    >>> import numpy as np, twc
    >>> positions = np.random.default_rng(0).random((8, 100, 3))   # float64
    >>> len(twc.compress(positions, rate=8)) <= 8 * 100 * 8 / 8 * 1.005
    True
    >>> twc.compress(positions[:, :, :2])
    Traceback (most recent call last):
    ...
    ValueError: The positions must have shape (T, V, 3), not (8, 100, 2).
    """
    p = np.asarray(positions)
    if p.ndim != 3 or p.shape[2] != 3:
        raise ValueError("The positions must have shape (T, V, 3), not %s." % (p.shape,))
    if p.shape[0] < 1 or p.shape[1] < 1:
        raise ValueError("The positions must have at least one frame and one point, not "
                         "shape %s." % (p.shape,))
    if p.dtype.kind in "iub":
        p = p.astype(np.float64)
    elif p.dtype not in (np.float32, np.float64):
        raise ValueError("The positions must be float32 or float64, not %s." % p.dtype)
    p = np.ascontiguousarray(p, p.dtype.newbyteorder("="))
    frames, points = p.shape[0], p.shape[1]

    if times is None:
        t = np.arange(frames, dtype=np.float64)
    else:
        t = np.asarray(times, dtype=np.float64)
        if t.shape != (frames,):
            raise ValueError("times must have one value per frame: shape (%d,), not %s."
                             % (frames, t.shape))

    targets = {k: v for k, v in (("rate", rate), ("kg_error", kg_error),
                                 ("max_error", max_error), ("step", step)) if v is not None}
    if len(targets) > 1:
        raise ValueError("Give one target: rate, kg_error, max_error or step, not %s."
                         % " and ".join(targets))
    control, target = next(iter(targets.items())) if targets else ("rate", 2.0)
    try:
        target = float(target)
    except (TypeError, ValueError):
        raise ValueError("%s must be a number, not %r." % (control, target)) from None

    auto_levels, n_levels = False, -1
    if isinstance(levels, str):
        if levels != "auto":
            raise ValueError("levels must be an int, 'auto' or None, not %r." % levels)
        auto_levels = True
    elif levels is not None:
        if isinstance(levels, (bool, np.bool_)) or not isinstance(levels, (int, np.integer)):
            raise ValueError("levels must be an int, 'auto' or None, not %r." % (levels,))
        if levels < 0:
            raise ValueError("levels must be 0 or more, not %d." % levels)
        n_levels = int(levels)
    if not isinstance(wavelet, str):
        raise ValueError("wavelet must be a string such as '4,2', not %r." % (wavelet,))

    types, offsets, connectivity, unstructured = _cells(cells, cell_type, dataset)
    arrays = (_data_arrays(point_data, 0, frames, points, "point_data")
              + _data_arrays(cell_data, 1, frames, types.size, "cell_data"))
    return _twccore.encode(p, t, types, offsets, connectivity, unstructured, arrays, control,
                           target, wavelet, n_levels, auto_levels, bool(renumber),
                           _segment_length(segment), _field_bounds(fields))


def _field_bounds(fields):
    """compress(fields=...) as (name, bound) pairs, "*" for the arrays not named."""
    if fields is None:
        return []
    if isinstance(fields, str):
        return [("*", fields)]
    if not isinstance(fields, dict) or not all(
            isinstance(k, str) and isinstance(v, str) for k, v in fields.items()):
        raise ValueError("fields must be a bound such as 'rel:1e-3', or a dict of array name "
                         "-> bound, not %r." % (fields,))
    return list(fields.items())


class Decoded:
    """A decoded sequence (twc.decompress).

    positions        (T', V, 3) float32 or float64, as compressed
    times            (T',) float64
    original_frames  (T',) the original frame each decoded frame stands for
    cells            (F, k) int64 when every cell has k points, else the flat
                     VTK list [n, i0, ..., n, ...]
    cell_types       (F,) uint8 VTK cell types
    dataset          'polydata' or 'unstructured'
    point_data, cell_data
                     dicts name -> (T', V[, k]) time-varying or (V[, k]) static
    renumbered       the points come in traversal order (compressed with renumber)
    coding           dict (association, name) -> how the file kept each array:
                     {"lossy": bool, "bound": [per component], "max_error": [...]}
                     (association 'point' or 'cell'; bound and max_error empty if exact)
    """

    __slots__ = ("positions", "times", "original_frames", "cells", "cell_types", "dataset",
                 "point_data", "cell_data", "renumbered", "coding")

    def __repr__(self):
        return ("<twc.Decoded %s: %d frames of %d points, %d cells, point_data %s, "
                "cell_data %s>" % (self.dataset, self.positions.shape[0], self.positions.shape[1],
                                   self.cell_types.size, sorted(self.point_data),
                                   sorted(self.cell_data)))


def _segment_length(segment):
    if isinstance(segment, (bool, np.bool_)) or not isinstance(segment, (int, np.integer)) \
            or segment < 0:
        raise ValueError("segment must be a whole number of frames, 0 for one segment, not %r."
                         % (segment,))
    return int(segment)


def _frame_range(frames, count):
    if frames is None:
        return slice(None)
    if isinstance(frames, slice):
        return frames
    try:
        start, stop = frames
    except (TypeError, ValueError):
        raise ValueError("frames must be a slice or (start, stop), not %r." % (frames,)) from None
    return slice(start, stop)


def decompress(data, level=None, frames=None):
    """Decode .twc bytes (bytes, bytearray, memoryview or a uint8 array).

    level   decode the approximation and this many detail levels only (coarse
            first): the sequence at 1/2^(N-level) of its frame rate; None for all.
    frames  a slice or (start, stop) of the decoded frames to return. At the full
            frame rate only the time segments that hold them are decoded (a
            slice with a step, negative bounds or a level decodes everything
            and slices it).

    Returns a Decoded (positions, times, cells, cell_types, dataset, point_data,
    cell_data, original_frames, renumbered). Raises twc.Error on a damaged or
    truncated file.

    >>> import numpy as np, twc
    >>> positions = np.random.default_rng(0).random((16, 50, 3), dtype=np.float32)
    >>> data = twc.compress(positions, max_error=0.01, levels=2)
    >>> half = twc.decompress(data, level=1)
    >>> half.positions.shape, half.original_frames.tolist()[:4]
    ((8, 50, 3), [0, 2, 4, 6])
    >>> twc.decompress(data, frames=(3, 5)).times.tolist()
    [3.0, 4.0]
    """
    if level is not None:
        if isinstance(level, (bool, np.bool_)) or not isinstance(level, (int, np.integer)) \
                or level < 0:
            raise ValueError("level must be a whole number 0 or more, or None, not %r." % (level,))
    keep = _frame_range(frames, None)
    if level is None and keep.step in (None, 1) and all(
            x is None or (isinstance(x, (int, np.integer)) and x >= 0)
            for x in (keep.start, keep.stop)):
        # Only the segments that hold the frames are decoded.
        d = _twccore.decode(data, -1, -1 if keep.start is None else int(keep.start),
                            -1 if keep.stop is None else int(keep.stop))
        keep = slice(None)
    else:
        d = _twccore.decode(data, -1 if level is None else int(level))
    out = Decoded()
    out.positions = d["positions"][keep]
    out.times = d["times"][keep]
    out.original_frames = d["original_frames"][keep]
    out.cell_types = d["types"]
    out.dataset = "unstructured" if d["unstructured"] else "polydata"
    out.renumbered = d["renumbered"]
    offsets, connectivity = d["offsets"], d["connectivity"]
    sizes = np.diff(offsets)
    if sizes.size and np.all(sizes == sizes[0]):
        out.cells = connectivity.reshape(-1, int(sizes[0]))
    elif sizes.size == 0:
        out.cells = np.zeros((0, 0), np.int64)
    else:
        flat = np.empty(sizes.size + connectivity.size, np.int64)
        starts = offsets[:-1] + np.arange(sizes.size)
        flat[starts] = sizes
        mask = np.ones(flat.size, bool)
        mask[starts] = False
        flat[mask] = connectivity
        out.cells = flat
    out.point_data, out.cell_data = {}, {}
    decoded_frames = d["positions"].shape[0]
    tuples = {0: out.positions.shape[1], 1: sizes.size}
    for name, association, vtk_type, components, varying, raw in d["arrays"]:
        a = np.frombuffer(raw, dtype=_NUMPY_TYPE.get(vtk_type, np.uint8)).copy()
        shape = (tuples[association],) + ((components,) if components > 1 else ())
        if varying:
            a = a.reshape((decoded_frames,) + shape)[keep]
        else:
            a = a.reshape(shape)
        (out.cell_data if association else out.point_data)[name] = a
    out.coding = {("cell" if association else "point", name):
                  {"lossy": lossy, "bound": list(bound), "max_error": list(reached)}
                  for name, association, lossy, bound, reached in d["coding"]}
    return out


def info(data):
    """What `twc info --json` prints about .twc bytes, as a dict (without "file").

    >>> import numpy as np, twc
    >>> positions = np.random.default_rng(0).random((4, 30, 3), dtype=np.float32)
    >>> i = twc.info(twc.compress(positions, [[0, 1, 2]], step=0.01))
    >>> i["points"], i["time_steps"], i["cells"], i["precision"], i["wavelet"]
    (30, 4, 1, 'float32', '[4,2]')
    """
    return json.loads(_twccore.info_json(data))
