#!/usr/bin/python3
"""Convert one of the shared datasets (../shared/data/<name>/<name>.npz) into a
PVD collection of VTP files that TWC, ParaView and VTK read.

    /usr/bin/python3 npz_to_series.py IN.npz OUT.pvd [--frames N] [--positions NAME]

writes OUT.pvd and OUT/OUT_000000.vtp ... beside it: one triangle mesh per
frame, all with the npz's `triangles`, points exactly the npz's float32
`positions`. Times are the npz's `times` when it has them (glTF bakes, VTKHDF
and .series sources), else 0, 1, 2 ...

  --frames N        only the first N frames
  --positions NAME  another animation of the same mesh, e.g. positions_run
                    in fox.npz (its times are then times_run)

Needs numpy and VTK's Python modules: Debian's /usr/bin/python3 with
python3-paraview (a python3 found first on PATH may lack them).
"""
import argparse
import os
import sys

import numpy as np
from xml.sax.saxutils import quoteattr
from vtkmodules.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkPolyData
from vtkmodules.vtkIOXML import vtkXMLPolyDataWriter


def fail(message):
    sys.exit("npz_to_series.py: " + message)


def load(path, positions_name, frames):
    """The (T, V, 3) float32 positions, (F, 3) triangles and T times to write."""
    try:
        data = np.load(path)
    except (OSError, ValueError) as error:
        fail("cannot read %s: %s" % (path, error))
    if positions_name not in data:
        hint = " (it holds a static mesh: read the original file instead)" if "points" in data else ""
        fail("%s has no array '%s'%s; it has: %s"
             % (path, positions_name, hint, ", ".join(sorted(data.files))))
    if "triangles" not in data:
        fail("%s has no array 'triangles'" % path)
    positions = data[positions_name]
    triangles = data["triangles"]
    if positions.ndim != 3 or positions.shape[2] != 3 or positions.dtype != np.float32:
        fail("'%s' must be float32 of shape (T, V, 3), not %s %s"
             % (positions_name, positions.dtype, positions.shape))
    if triangles.ndim != 2 or triangles.shape[1] != 3:
        fail("'triangles' must have shape (F, 3), not %s" % (triangles.shape,))
    if triangles.size and (triangles.min() < 0 or triangles.max() >= positions.shape[1]):
        fail("'triangles' refers to points outside 0..%d" % (positions.shape[1] - 1))

    # positions -> times, positions_run -> times_run: the npz's own pairing.
    times_name = "times" + positions_name[len("positions"):]
    if times_name in data and len(data[times_name]) == len(positions):
        # float32 times widen to double exactly; repr() later writes them exactly.
        times = [float(t) for t in data[times_name]]
    else:
        times = [float(t) for t in range(len(positions))]

    if frames is not None:
        if not 1 <= frames <= len(positions):
            fail("--frames must be between 1 and %d" % len(positions))
        positions, times = positions[:frames], times[:frames]
    return positions, triangles, times


def triangle_mesh(triangles):
    """A vtkPolyData holding the triangles, to be given each frame's points."""
    n = len(triangles)
    cells = vtkCellArray()
    cells.SetData(numpy_to_vtkIdTypeArray(np.arange(0, 3 * n + 1, 3, dtype=np.int64), deep=1),
                  numpy_to_vtkIdTypeArray(triangles.astype(np.int64).ravel(), deep=1))
    mesh = vtkPolyData()
    mesh.SetPolys(cells)
    return mesh


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("npz", help="IN.npz, e.g. ../shared/data/cow/cow.npz")
    parser.add_argument("pvd", help="OUT.pvd; the frames go in OUT/ beside it")
    parser.add_argument("--frames", type=int, help="only the first N frames")
    parser.add_argument("--positions", default="positions",
                        help="the positions array to write (default: positions)")
    args = parser.parse_args()
    if not args.pvd.endswith(".pvd"):
        fail("the output must be a .pvd file, not " + args.pvd)

    positions, triangles, times = load(args.npz, args.positions, args.frames)
    stem = os.path.splitext(os.path.basename(args.pvd))[0]
    folder = os.path.join(os.path.dirname(args.pvd), stem)
    os.makedirs(folder, exist_ok=True)

    mesh = triangle_mesh(triangles)
    writer = vtkXMLPolyDataWriter()
    writer.SetInputData(mesh)
    # Raw binary appended data without compression: exact and quick to read.
    writer.SetDataModeToAppended()
    writer.EncodeAppendedDataOff()
    writer.SetCompressorTypeToNone()
    entries = []
    for k, frame in enumerate(positions):
        points = vtkPoints()
        points.SetData(numpy_to_vtk(np.ascontiguousarray(frame), deep=1))  # stays float32
        mesh.SetPoints(points)
        name = "%s_%06d.vtp" % (stem, k)
        writer.SetFileName(os.path.join(folder, name))
        if writer.Write() != 1:
            fail("cannot write " + os.path.join(folder, name))
        entries.append('    <DataSet timestep="%r" part="0" file=%s/>'
                       % (times[k], quoteattr(stem + "/" + name)))

    # The collection last: once it exists, every frame it lists does.
    with open(args.pvd, "w") as out:
        out.write('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n'
                  "  <Collection>\n" + "\n".join(entries) + "\n  </Collection>\n</VTKFile>\n")
    print("%s: %d frames, %d points, %d triangles"
          % (args.pvd, len(positions), positions.shape[1], len(triangles)))


if __name__ == "__main__":
    main()
