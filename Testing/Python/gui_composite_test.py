#!/usr/bin/python3
"""Composite inputs in the real ParaView GUI under Xvfb (issue 9): runs
gui_composite_script.py in `paraview` with the plugin from PV_PLUGIN_PATH and
checks what it found: mug.e through the default reader (IOSS) and the Exodus
II reader, and CesiumMan.glb, each through Transform, Quantizer, inverse and
Temporal Error, rendered, saved as .twc and opened again, without a crash;
the output of the input's type, the decoded file a multiblock of the input's
blocks (points and cells per block), the KG error of every block, and a
screenshot of the error showing the mesh.

    /usr/bin/python3 gui_composite_test.py --paraview paraview --xvfb-run xvfb-run
        --plugin-dir DIR --shared ../shared/data --work WORKDIR

Skipped (exit code 77) when ../shared/data is absent.
"""
import argparse
import json
import os
import subprocess
import sys

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOImage import vtkPNGReader


def main():
    parser = argparse.ArgumentParser()
    for option in ("--paraview", "--xvfb-run", "--plugin-dir", "--shared", "--work"):
        parser.add_argument(option, required=True)
    args = parser.parse_args()
    mug = os.path.join(args.shared, "vtk-mug-exodus", "mug.e")
    cesium = os.path.join(args.shared, "gltf-cesiumman", "CesiumMan.glb")
    for path in (mug, cesium):
        if not os.path.exists(path):
            print("skipped: %s is absent" % path)
            return 77
    os.makedirs(args.work, exist_ok=True)
    out = os.path.join(args.work, "composite.json")
    if os.path.exists(out):
        os.remove(out)
    env = dict(os.environ, PV_PLUGIN_PATH=args.plugin_dir, TWC_GUI_MUG=mug,
               TWC_GUI_CESIUM=cesium, TWC_GUI_WORK=args.work)
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "gui_composite_script.py")
    run = subprocess.run([args.xvfb_run, "-a", "-s", "-screen 0 1024x768x24", args.paraview,
                          "--dr", "--script=" + script], env=env, capture_output=True, text=True,
                         timeout=900)
    if not os.path.exists(out):
        print(run.stdout[-3000:], run.stderr[-3000:])
        print("FAILED: the GUI script wrote no result (exit code %d: a crash?)" % run.returncode)
        return 1
    with open(out) as f:
        result = json.load(f)
    failures = []

    def check(condition, message):
        print(("ok      " if condition else "FAILED  ") + message, flush=True)
        if not condition:
            failures.append(message)

    check(result["status"] == "ok", "the script ran in the GUI, exit code %d" % run.returncode +
          ("" if result["status"] == "ok" else ":\n" + result.get("traceback", "")))
    expected = {"mug_default": ("IOSSReader", "vtkPartitionedDataSetCollection", 21),
                "mug_exodus": ("ExodusIIReader", "vtkMultiBlockDataSet", 21),
                "cesiumman": ("glTF 2.0 Reader", "vtkMultiBlockDataSet", 121)}
    for name, (reader, kind, steps) in expected.items():
        entry = result["inputs"].get(name)
        check(entry is not None, "%s went through" % name)
        if entry is None:
            continue
        blocks = entry["input_blocks"]
        check(entry["reader"] == reader and entry["input_type"] == kind,
              "%s: %s gives a %s of %d blocks %s" % (name, entry["reader"], entry["input_type"],
                                                     len(blocks), blocks))
        check(entry["error_type"] == kind, "%s: the filter chain gives a %s" % (name,
                                                                             entry["error_type"]))
        kgs = entry["chain_block_kg"] or []
        check(len(kgs) == len(blocks) and all(0 < kg < 3 for kg in kgs),
              "%s: KG error per block after the quantizer at KG 1 %%: %s" % (
                  name, ", ".join("%.4g %%" % kg for kg in kgs)))
        check(entry["file_reader"] == "TWCReader" and entry["file_steps"] == steps and
              entry["file_type"] == "vtkMultiBlockDataSet" and entry["file_blocks"] == blocks,
              "%s: the .twc file opens (%s) with %d time steps as a %s of the same blocks %s" % (
                  name, entry["file_reader"], entry["file_steps"], entry["file_type"],
                  entry["file_blocks"]))
        kgs = entry["file_block_kg"] or []
        check(len(kgs) == len(blocks) and abs(entry["file_kg"] - 1) < 0.1 and
              all(0 < kg < 3 for kg in kgs),
              "%s: the file's KG error %.4g %%, per block %s" % (
                  name, entry["file_kg"], ", ".join("%.4g %%" % kg for kg in kgs)))
        png = vtkPNGReader()
        png.SetFileName(entry["screenshot"])
        png.Update()
        pixels = vtk_to_numpy(png.GetOutput().GetPointData().GetScalars())[:, :3].astype(float)
        coverage = (np.abs(pixels - pixels[0]).sum(axis=1) > 30).mean()
        check(0.01 < coverage < 0.9, "%s: the rendered error covers %.1f %% of the screenshot" %
              (name, 100 * coverage))
    print("%d failure(s)" % len(failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
