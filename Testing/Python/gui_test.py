#!/usr/bin/python3
"""The ParaView GUI test: the real `paraview` client under Xvfb loads the
plugin (PV_PLUGIN_PATH), opens a .twc, renders a time step coloured by the
Temporal Error, and the screenshot is checked for the expected colours.

    /usr/bin/python3 gui_test.py --paraview paraview --xvfb-run xvfb-run
        --plugin-dir DIR --twc bin/twc --examples Data --work WORKDIR

The .twc is the project's wave example encoded at 2 bpvf by the CLI, so the
test never needs the shared data. Checks: the script ran, the TWC reader was
picked for .twc, the image shows the mesh over the background, every mesh
pixel is a colour of the error colour map (lighting is flat), and the colours
span much of the map. Then the script saves the wave as .twc through the
writer (SaveData, what File > Save Data runs) and the text the GUI's output
window (Output Messages) received names the file's size, rate, KG error and
maximum error, those of `twc compare` for the file.

With --dialog-screenshot PNG (needs xdotool), a second run opens File > Save
Data as a user does (clicks and typing), with the writer dialog's Levels list
open, and saves that part of the screen to PNG (docs/images/
paraview-save-data-levels.png comes from it); checks that the dialog is there.
"""
import argparse
import json
import os
import re
import subprocess
import sys

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOImage import vtkPNGReader


def main():
    parser = argparse.ArgumentParser()
    for option in ("--paraview", "--xvfb-run", "--plugin-dir", "--twc", "--examples", "--work"):
        parser.add_argument(option, required=True)
    parser.add_argument("--dialog-screenshot")
    args = parser.parse_args()
    os.makedirs(args.work, exist_ok=True)
    pvd = os.path.join(args.examples, "wave.pvd")
    twc_file = os.path.join(args.work, "wave.twc")
    subprocess.run([args.twc, "encode", pvd, "-o", twc_file, "--rate", "2"], check=True,
                   stdout=subprocess.DEVNULL)
    out = os.path.join(args.work, "gui")
    saved = os.path.join(args.work, "gui_saved.twc")
    for path in (out + ".png", out + ".json", saved):
        if os.path.exists(path):
            os.remove(path)

    env = dict(os.environ, PV_PLUGIN_PATH=args.plugin_dir, TWC_GUI_TWC=twc_file,
               TWC_GUI_PVD=pvd, TWC_GUI_OUT=out, TWC_GUI_SAVE=saved)
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "gui_script.py")
    command = [args.xvfb_run, "-a", "-s", "-screen 0 1024x768x24", args.paraview, "--dr",
               "--script=" + script]
    run = subprocess.run(command, env=env, capture_output=True, text=True, timeout=600)
    if not os.path.exists(out + ".json"):
        print(run.stdout, run.stderr)
        print("FAILED: the GUI script wrote no result (exit code %d)" % run.returncode)
        return 1
    with open(out + ".json") as f:
        result = json.load(f)
    failures = []

    def check(condition, message):
        print(("ok      " if condition else "FAILED  ") + message)
        if not condition:
            failures.append(message)

    check(result["status"] == "ok", "the script ran in the GUI" +
          ("" if result["status"] == "ok" else ":\n" + result.get("traceback", "")))
    if result["status"] != "ok":
        return 1
    check(result["plugin_loaded"], "PV_PLUGIN_PATH loaded the plugin")
    check(result["reader"] == "TWCReader", "the reader factory chose the TWC reader for .twc")
    check(result["time_steps"] == 120, "120 time steps")
    print("KG error of the file %.4f %%, error range %.3g .. %.3g" %
          (result["kg_error"], result["range"][0], result["range"][1]))

    reader = vtkPNGReader()
    reader.SetFileName(out + ".png")
    reader.Update()
    image = reader.GetOutput()
    width, height, _ = image.GetDimensions()
    pixels = vtk_to_numpy(image.GetPointData().GetScalars())[:, :3].astype(float)
    background = pixels[0]
    mesh = pixels[np.abs(pixels - background).sum(axis=1) > 30]
    coverage = len(mesh) / len(pixels)
    check(0.03 < coverage < 0.8, "the mesh covers %.1f %% of the %dx%d image" %
          (100 * coverage, width, height))
    ramp = np.array(result["ramp"])
    distance = np.sqrt(((mesh[:, None, :] - ramp[None, :, :]) ** 2).sum(axis=2))
    nearest = distance.argmin(axis=1)
    on_map = (distance.min(axis=1) < 12).mean()
    check(on_map > 0.95, "%.1f %% of the mesh pixels are colours of the error map" % (100 * on_map))
    # The range is the step's; the largest errors may face away from the camera,
    # so ask for the lower half and a good part of the upper half of the map.
    low = (nearest < 32).mean()
    high = (nearest >= 32).mean()
    span = nearest.max() - nearest.min()
    check(low > 0.1 and high > 0.001 and span >= 32,
          "the colours span %d of the map's 64 (low errors on %.1f %% of the mesh, "
          "upper half on %.2f %%)" % (span, 100 * low, 100 * high))

    # The writer's message in the Output Messages' window.
    text = "".join(result.get("messages", []))
    print("output window %s received: %s" % (result.get("output_window"), text.strip()))
    check(os.path.exists(saved), "SaveData in the GUI wrote %s" % saved)
    found = re.search(r"TWC writer: .*: (\d+) bytes, ([0-9.e+-]+) bits per vertex per frame "
                      r"\(.*\), KG error ([0-9.e+-]+) %, maximum error ([0-9.e+-]*[0-9])", text)
    check(found is not None, "the Output Messages have the writer's size, rate, KG and maximum error")
    if found and os.path.exists(saved):
        stats = json.loads(subprocess.run([args.twc, "compare", pvd, saved, "--json"],
                                          capture_output=True, text=True, check=True).stdout)
        size, rate, kg, max_error = (float(g) for g in found.groups())

        def same(a, b):  # the message gives 6 significant digits
            return abs(a - b) <= 1e-5 * abs(b)

        check(size == os.path.getsize(saved), "the message's size %d bytes is the file's" % size)
        check(same(rate, stats["bpvf"]), "its rate %g bpvf is twc compare's %g" %
              (rate, stats["bpvf"]))
        check(same(kg, stats["kg_error_percent"]), "its KG error %g %% is twc compare's %g %%" %
              (kg, stats["kg_error_percent"]))
        check(same(max_error, stats["max_error"]), "its maximum error %g is twc compare's %g" %
              (max_error, stats["max_error"]))
    if args.dialog_screenshot:
        dialog_screenshot(args, env, script, check)
    if failures:
        print("%d check(s) failed" % len(failures))
        return 1
    print("all checks passed")
    return 0


def dialog_screenshot(args, env, script, check):
    """File > Save Data in the GUI, the writer dialog's Levels list open, to a PNG."""
    import shutil
    import tempfile

    if not shutil.which("xdotool"):
        check(False, "--dialog-screenshot needs xdotool")
        return
    folder = tempfile.mkdtemp(dir=args.work)
    env = dict(env, TWC_GUI_DIALOG=folder, TWC_GUI_SAVE="")
    command = [args.xvfb_run, "-a", "-s", "-screen 0 1280x900x24 -fbdir " + folder,
               args.paraview, "--dr", "--script=" + script]
    subprocess.run(command, env=env, capture_output=True, text=True, timeout=600)
    grab = os.path.join(folder, "dialog.xwd")
    check(os.path.exists(grab), "the GUI's screen grabbed with the Save Data dialog open")
    if not os.path.exists(grab):
        return
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                    "docs", "images"))
    from make_images import xwd_to_png
    full = os.path.join(folder, "dialog.png")
    xwd_to_png(grab, full)
    reader = vtkPNGReader()
    reader.SetFileName(full)
    reader.Update()
    width, height, _ = reader.GetOutput().GetDimensions()
    pixels = vtk_to_numpy(reader.GetOutput().GetPointData().GetScalars())[:, :3]
    pixels = pixels.reshape(height, width, 3)[::-1]  # rows from the top
    # The dialog's form (Target .. Levels, the list open below Levels): light
    # grey, where the view behind it is dark.
    left, right, top, bottom = 282, 852, 155, 525
    crop = pixels[top:bottom, left:right]
    check(crop.mean() > 200, "the writer dialog is where it is expected (mean grey %.0f)" %
          crop.mean())
    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkCommonDataModel import vtkImageData
    from vtkmodules.vtkIOImage import vtkPNGWriter
    image = vtkImageData()
    image.SetDimensions(crop.shape[1], crop.shape[0], 1)
    array = numpy_to_vtk(np.ascontiguousarray(crop[::-1]).reshape(-1, 3), deep=True)
    image.GetPointData().SetScalars(array)
    writer = vtkPNGWriter()
    writer.SetInputData(image)
    writer.SetFileName(args.dialog_screenshot)
    writer.Write()
    print("wrote %s" % args.dialog_screenshot)


if __name__ == "__main__":
    sys.exit(main())
