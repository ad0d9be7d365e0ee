#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Builds a long animated sequence from a shared one, as a PVD of .vtp files:
the mesh tiled in space (copies side by side, each its own component) and the
animation repeated in time, forwards then backwards (no jump at the seams).

    /usr/bin/python3 Testing/Benchmarks/make_long_sequence.py \
        ../shared/data/vlasic-crane/crane.npz /tmp/long/long.pvd --tiles 10 --frames 1400

writes /tmp/long/long.pvd and /tmp/long/long/long_NNNNNN.vtp (100k points,
1400 frames: 1.7 GB of float32 coordinates). For docs/BENCHMARKS.md,
"Long sequences".
"""
import argparse
import os
import pathlib

import numpy as np
from vtkmodules.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkPolyData
from vtkmodules.vtkIOXML import vtkXMLPolyDataWriter


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("npz", type=pathlib.Path)
    p.add_argument("pvd", type=pathlib.Path)
    p.add_argument("--tiles", type=int, default=10)
    p.add_argument("--frames", type=int, default=1400)
    a = p.parse_args()
    z = np.load(a.npz)
    pos = z["positions"].astype(np.float32)
    tri = z["triangles"].astype(np.int64)
    T0, V0 = pos.shape[:2]
    width = float(pos[..., 0].max() - pos[..., 0].min()) * 1.1
    # Frame k of the long sequence: forwards, backwards, forwards... over the original.
    period = 2 * (T0 - 1)
    order = [(k % period) if (k % period) < T0 else period - (k % period) for k in range(a.frames)]
    cells = np.concatenate([tri + t * V0 for t in range(a.tiles)])
    conn = np.hstack([np.full((cells.shape[0], 1), 3, np.int64), cells]).ravel()
    ca = vtkCellArray()
    ca.SetCells(cells.shape[0], numpy_to_vtkIdTypeArray(conn, deep=True))
    folder = a.pvd.with_suffix("")
    folder.mkdir(parents=True, exist_ok=True)
    stem = a.pvd.stem
    lines = ['<?xml version="1.0"?>', '<VTKFile type="Collection" version="0.1">', "  <Collection>"]
    writer = vtkXMLPolyDataWriter()
    writer.SetDataModeToAppended()
    writer.EncodeAppendedDataOff()
    writer.SetCompressorTypeToNone()
    for k, src in enumerate(order):
        frame = np.concatenate([pos[src] + np.array([t * width, 0, 0], np.float32) for t in range(a.tiles)])
        pts = vtkPoints()
        pts.SetData(numpy_to_vtk(frame, deep=True))
        pd = vtkPolyData()
        pd.SetPoints(pts)
        pd.SetPolys(ca)
        name = "%s_%06d.vtp" % (stem, k)
        writer.SetFileName(str(folder / name))
        writer.SetInputData(pd)
        if not writer.Write():
            raise SystemExit("cannot write " + name)
        lines.append('    <DataSet timestep="%d" part="0" file="%s/%s"/>' % (k, stem, name))
    lines += ["  </Collection>", "</VTKFile>", ""]
    a.pvd.write_text("\n".join(lines))
    print("%s: %d points, %d frames, %.2f GB of float32 coordinates" % (
        a.pvd, V0 * a.tiles, a.frames, V0 * a.tiles * a.frames * 12 / 1e9))


if __name__ == "__main__":
    main()
