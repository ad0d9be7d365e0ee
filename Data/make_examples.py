#!/usr/bin/python3
"""Write TWC's two small animated examples into OUTDIR.

    /usr/bin/python3 make_examples.py OUTDIR

  OUTDIR/wave.pvd + wave/wave_NNNNNN.vtp  closed triangle surface, 120 frames
  OUTDIR/beam.pvd + beam/beam_NNNNNN.vtu  hexahedral cantilever beam, 80 frames

The output is deterministic: no random numbers, no timestamps, and every
frame shares one connectivity (only the points move), which is what a
temporal wavelet coder for animated meshes expects. Needs numpy and VTK's
Python modules (Debian: /usr/bin/python3 with python3-paraview).
"""
import os
import sys

import numpy as np
from vtkmodules.util.numpy_support import (numpy_to_vtk,
                                           numpy_to_vtkIdTypeArray)
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import (VTK_HEXAHEDRON, vtkCellArray,
                                           vtkPolyData, vtkUnstructuredGrid)
from vtkmodules.vtkIOXML import (vtkXMLPolyDataWriter,
                                 vtkXMLUnstructuredGridWriter)


# ---------------------------------------------------------------- helpers

def cell_array(cells):
    """(n, k) int array of point ids -> vtkCellArray of n k-point cells."""
    n, k = cells.shape
    legacy = np.hstack([np.full((n, 1), k), cells]).astype(np.int64).ravel()
    ca = vtkCellArray()
    ca.SetCells(n, numpy_to_vtkIdTypeArray(legacy, deep=1))
    return ca


def set_points(data, xyz):
    """Replace the points of data with the (n, 3) array xyz (dtype kept)."""
    pts = vtkPoints()
    pts.SetData(numpy_to_vtk(np.ascontiguousarray(xyz), deep=1))
    data.SetPoints(pts)


def write_frame(writer, data, path):
    # Raw binary appended data, zlib-compressed (VTK's default compressor):
    # small on disk and readable by every VTK/ParaView XML reader.
    writer.SetInputData(data)
    writer.SetFileName(path)
    writer.SetDataModeToAppended()
    writer.EncodeAppendedDataOff()
    if writer.Write() != 1:
        sys.exit("make_examples.py: cannot write " + path)


def write_pvd(path, times, files):
    # A PVD file is only a list of (time, file); written by hand so that its
    # bytes are fixed. '%.10g' prints 3*0.04 as 0.12, not 0.12000000000000001.
    lines = ['<?xml version="1.0"?>',
             '<VTKFile type="Collection" version="0.1">',
             '  <Collection>']
    lines += ['    <DataSet timestep="%.10g" part="0" file="%s"/>' % (t, f)
              for t, f in zip(times, files)]
    lines += ['  </Collection>', '</VTKFile>', '']
    with open(path, 'w', newline='\n') as out:
        out.write('\n'.join(lines))


def write_sequence(outdir, name, ext, writer, data, times, frame_points):
    os.makedirs(os.path.join(outdir, name), exist_ok=True)
    files = []
    for i, t in enumerate(times):
        rel = '%s/%s_%06d.%s' % (name, name, i, ext)
        frame_points(data, t)
        write_frame(writer, data, os.path.join(outdir, rel))
        files.append(rel)
    # The .pvd is written last: it is the build's output, so a run that
    # fails part-way leaves no up-to-date-looking .pvd behind.
    write_pvd(os.path.join(outdir, name + '.pvd'), times, files)


# ------------------------------------------------------------------ wave

def icosphere(levels):
    """Unit icosphere: 10*4^levels+2 points, closed, outward-oriented."""
    g = (1 + 5 ** 0.5) / 2
    v = np.array([(-1, g, 0), (1, g, 0), (-1, -g, 0), (1, -g, 0),
                  (0, -1, g), (0, 1, g), (0, -1, -g), (0, 1, -g),
                  (g, 0, -1), (g, 0, 1), (-g, 0, -1), (-g, 0, 1)], float)
    f = np.array([(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11),
                  (1, 5, 9), (5, 11, 4), (11, 10, 2), (10, 7, 6), (7, 1, 8),
                  (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9),
                  (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)])
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    for _ in range(levels):
        # Split every edge once: np.unique gives each edge (a<b) one new
        # midpoint, in a fixed order, so neighbours share it (no cracks).
        edges = np.sort(f[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
        uniq, inv = np.unique(edges, axis=0, return_inverse=True)
        mid = v[uniq[:, 0]] + v[uniq[:, 1]]
        mid /= np.linalg.norm(mid, axis=1, keepdims=True)
        mab, mbc, mca = (inv.reshape(-1, 3) + len(v)).T
        a, b, c = f.T
        f = np.concatenate([np.stack(s, axis=1) for s in
                            ((a, mab, mca), (b, mbc, mab), (c, mca, mbc),
                             (mab, mbc, mca))])
        v = np.vstack([v, mid])
    # Renumber the points ring by ring (latitude band, then longitude) and
    # sort the triangles, as a mesher would: coherent ids make the stored
    # connectivity compress to half the size of the subdivision order.
    band = np.round(np.arccos(np.clip(v[:, 2], -1, 1)) * 20)
    order = np.lexsort((np.arctan2(v[:, 1], v[:, 0]), band))
    new_id = np.empty(len(v), int)
    new_id[order] = np.arange(len(v))
    f = new_id[f]
    # Rotate each triangle to start at its smallest id (orientation kept).
    f = np.take_along_axis(f, (f.argmin(axis=1)[:, None] + [0, 1, 2]) % 3, 1)
    f = f[np.lexsort(f.T[::-1])]
    return v[order], f


def wave_points(u, t):
    """Rest unit sphere u (n, 3) -> deformed body at time t (seconds).

    A smooth, character-like motion with components that a temporal coder
    sees differently: local travelling bumps (high spatial frequency), a
    slow bend and twist (large, low frequency) and a global drift.
    """
    # Two bumps gliding over the surface on different great circles, plus
    # a ripple running from foot to head: local, non-rigid motion.
    w1, w2 = 2 * np.pi / 2.4, 2 * np.pi / 3.2
    c1 = np.array([np.cos(w1 * t), np.sin(w1 * t), 0.0])
    c2 = np.array([np.cos(w2 * t), 0.0, np.sin(w2 * t)])
    r = (1.0
         + 0.30 * np.exp(-(1 - u @ c1) / 0.08)
         + 0.20 * np.exp(-(1 - u @ c2) / 0.05)
         + 0.04 * np.sin(8 * u[:, 2] - 5 * t))
    # An upright, body-like ellipsoid, z in [-1.2, 1.2].
    p = u * r[:, None] * np.array([0.55, 0.45, 1.2])
    x, y, z = p.T
    # Twist about the long axis, growing with height, slowly swinging.
    a = 0.5 * np.sin(2 * np.pi * t / 2.0) * (z + 1.2) / 2.4
    x, y = x * np.cos(a) - y * np.sin(a), x * np.sin(a) + y * np.cos(a)
    # Sideways bend (the top sways more than the bottom).
    x = x + 0.35 * np.sin(2 * np.pi * t / 1.6) * ((z + 1.2) / 2.4) ** 2
    # Global drift along x with a little bob in z: rigid motion.
    x = x + 0.8 * t / 4.8
    z = z + 0.08 * np.sin(2 * np.pi * t / 0.8)
    return np.stack([x, y, z], axis=1).astype(np.float32)


def make_wave(outdir):
    u, tris = icosphere(4)                    # 2562 points, 5120 triangles
    poly = vtkPolyData()
    poly.SetPolys(cell_array(tris))
    times = [0.04 * i for i in range(120)]

    def frame(data, t):
        set_points(data, wave_points(u, t))
    write_sequence(outdir, 'wave', 'vtp', vtkXMLPolyDataWriter(), poly,
                   times, frame)


# ------------------------------------------------------------------ beam

NX, NY, NZ = 40, 6, 6                         # cells along x, y, z
L, H = 4.0, 0.6                               # length, square section side


def beam_rest():
    """Rest nodes (x fastest) and hexahedra of the clamped-at-x=0 beam."""
    x = np.linspace(0, L, NX + 1)
    y = np.linspace(-H / 2, H / 2, NY + 1)
    z = np.linspace(-H / 2, H / 2, NZ + 1)
    zz, yy, xx = np.meshgrid(z, y, x, indexing='ij')
    pts = np.stack([xx.ravel(), yy.ravel(), zz.ravel()], axis=1)

    def node(i, j, k):
        return i + (NX + 1) * (j + (NY + 1) * k)
    k, j, i = np.meshgrid(np.arange(NZ), np.arange(NY), np.arange(NX),
                          indexing='ij')
    i, j, k = i.ravel(), j.ravel(), k.ravel()
    # VTK_HEXAHEDRON order: bottom quad counter-clockwise, then the top.
    hexes = np.stack([node(i, j, k), node(i + 1, j, k),
                      node(i + 1, j + 1, k), node(i, j + 1, k),
                      node(i, j, k + 1), node(i + 1, j, k + 1),
                      node(i + 1, j + 1, k + 1), node(i, j + 1, k + 1)],
                     axis=1)
    return pts, hexes


def free_vibration(t, period, zeta):
    """Damped oscillator released from 1 at rest at t=0 (exact solution)."""
    w = 2 * np.pi / period
    wd = w * np.sqrt(1 - zeta ** 2)
    return np.exp(-zeta * w * t) * (np.cos(wd * t)
                                    + zeta / np.sqrt(1 - zeta ** 2)
                                    * np.sin(wd * t))


def beam_points(p0, t):
    """A tip load, eccentric so it also twists, released at t=0."""
    x, y, z = p0.T
    s = x / L
    # Vertical bending in the static tip-load shape w(s) = (3s^2 - s^3)/2,
    # with a small sideways component at another frequency. Sections stay
    # plane and normal to the centreline (Euler-Bernoulli), so the beam
    # bends instead of shearing.
    wz = -0.8 * free_vibration(t, 0.25, 0.05)     # pushed down at t=0
    wy = 0.15 * free_vibration(t, 0.33, 0.05)
    shape = (3 * s ** 2 - s ** 3) / 2
    slope = 3 * (2 * s - s ** 2) / (2 * L)
    # Torsion grows linearly from the clamp; faster, more damped.
    th = 0.25 * free_vibration(t, 0.15, 0.08) * s
    y, z = y * np.cos(th) - z * np.sin(th), y * np.sin(th) + z * np.cos(th)
    x = x - z * wz * slope - y * wy * slope
    y = y + wy * shape
    z = z + wz * shape
    return np.stack([x, y, z], axis=1)        # float64, like solver output


def make_beam(outdir):
    p0, hexes = beam_rest()                   # 2009 points, 1440 hexahedra
    grid = vtkUnstructuredGrid()
    grid.SetCells(VTK_HEXAHEDRON, cell_array(hexes))
    # Arrays for later tests of attribute handling: a static point array,
    # a time-varying point vector and an int cell array.
    root = numpy_to_vtk(p0[:, 0].copy(), deep=1)
    root.SetName('distance_from_root')
    grid.GetPointData().AddArray(root)
    cx = p0[hexes, 0].mean(axis=1)            # steel root half, alu tip half
    mat = numpy_to_vtk(np.where(cx < L / 2, 1, 2).astype(np.int32), deep=1)
    mat.SetName('material')
    grid.GetCellData().AddArray(mat)
    times = [0.0125 * i for i in range(80)]   # 1 s at 80 Hz

    def frame(data, t):
        p = beam_points(p0, t)
        set_points(data, p)
        disp = numpy_to_vtk(p - p0, deep=1)
        disp.SetName('displacement')
        data.GetPointData().AddArray(disp)    # replaces last frame's
    write_sequence(outdir, 'beam', 'vtu', vtkXMLUnstructuredGridWriter(),
                   grid, times, frame)


if __name__ == '__main__':
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    os.makedirs(sys.argv[1], exist_ok=True)
    make_wave(sys.argv[1])
    make_beam(sys.argv[1])
