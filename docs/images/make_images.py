"""Makes the figures of docs/PARAVIEW.md from the shared COW sequence.

    xvfb-run -a -s "-screen 0 1024x768x24" pvpython docs/images/make_images.py \
        --build BUILD --shared ../shared/data --out docs/images

- cow-error-1bpvf.png, cow-error-2bpvf.png, cow-error-4bpvf.png: a decoded frame of
  COW written by the plugin's writer (SaveData) at 1, 2 and 4 bits per vertex per
  frame, coloured by the Temporal Error against the original, one logarithmic colour
  range (the 1 bpvf frame's largest error and a thousandth of it);
- paraview-gui-error.png: the whole screen of the ParaView GUI (under its own
  Xvfb, plugin from PV_PLUGIN_PATH) showing the 2 bpvf file coloured by error.
Needs xwd (Debian x11-apps) for the GUI screen grab.
"""
import argparse
import json
import os
import struct
import subprocess
import sys
import tempfile

from paraview import simple

FRAME = 108  # the cow standing, seen from the side, after its jumps
CAMERA = [[0.2, 0.9, 6.5], [0.2, 0.9, 0.0], [0, 1, 0]]  # from the side, y up


def xwd_to_png(xwd, png):
    """A 24- or 32-bit ZPixmap XWD screen grab (xwd -root) to PNG with VTK."""
    import numpy as np
    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkCommonDataModel import vtkImageData
    from vtkmodules.vtkIOImage import vtkPNGWriter

    data = open(xwd, "rb").read()
    fields = struct.unpack(">25I", data[:100])
    header_size, width, height = fields[0], fields[4], fields[5]
    byte_order, bits_per_pixel, bytes_per_line = fields[7], fields[11], fields[12]
    masks, ncolors = fields[14:17], fields[19]  # red, green, blue masks
    if bits_per_pixel not in (24, 32):
        raise SystemExit("xwd_to_png: %d bits per pixel is not handled" % bits_per_pixel)
    start = header_size + 12 * ncolors
    size = bits_per_pixel // 8
    raw = np.frombuffer(data, dtype=np.uint8, count=height * bytes_per_line, offset=start)
    raw = raw.reshape(height, bytes_per_line)[:, :width * size].reshape(height, width, size)
    weights = [256 ** i for i in range(size)]  # LSBFirst
    if byte_order != 0:
        weights.reverse()
    pixels = (raw.astype(np.uint32) * np.array(weights, dtype=np.uint32)).sum(axis=2)
    rgb = np.zeros((height, width, 3), dtype=np.uint8)
    for c, mask in enumerate(masks):
        shift = (mask & -mask).bit_length() - 1
        rgb[:, :, c] = (pixels & mask) >> shift
    # The screen is larger than ParaView's window: crop the black around it.
    lit = np.argwhere(rgb.max(axis=2) > 0)
    (top, left), (bottom, right) = lit.min(axis=0), lit.max(axis=0) + 1
    rgb = rgb[top:bottom, left:right]
    height, width = rgb.shape[:2]
    image = vtkImageData()
    image.SetDimensions(width, height, 1)
    flat = np.ascontiguousarray(rgb[::-1].reshape(-1, 3))  # VTK images start at the bottom
    image.GetPointData().SetScalars(numpy_to_vtk(flat, deep=1))
    writer = vtkPNGWriter()
    writer.SetFileName(png)
    writer.SetInputData(image)
    writer.Write()


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--build", required=True)
    parser.add_argument("--shared", required=True)
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    plugin_dir = os.path.join(args.build, "lib", "paraview-5.11", "plugins", "TWCPlugin")
    simple.LoadPlugin(os.path.join(plugin_dir, "TWCPlugin.so"), ns=globals())
    here = os.path.dirname(os.path.abspath(__file__))
    source = os.path.normpath(os.path.join(here, "..", ".."))
    work = tempfile.mkdtemp(prefix="twc-images-")
    pvd = os.path.join(work, "cow.pvd")
    subprocess.run(["/usr/bin/python3", os.path.join(source, "Testing", "tools", "npz_to_series.py"),
                    os.path.join(args.shared, "cow", "cow.npz"), pvd], check=True)
    original = simple.OpenDataFile(pvd)
    time = original.TimestepValues[FRAME]

    view = simple.CreateRenderView()
    view.ViewSize = [900, 520]
    view.OrientationAxesVisibility = 0
    view.Background = [1, 1, 1]
    try:
        view.UseColorPaletteForBackground = 0
    except AttributeError:
        pass
    view.ViewTime = time
    summary = {}
    high = None
    for rate in (1, 2, 4):
        path = os.path.join(work, "cow_%dbpvf.twc" % rate)
        simple.SaveData(path, proxy=original, Rate=rate)
        reader = simple.OpenDataFile(path)
        error = TemporalError(Input=reader, Reference=original)  # noqa: F821 (from the plugin)
        error.UpdatePipeline(time)
        fd = simple.servermanager.Fetch(error).GetFieldData()
        kg = fd.GetArray("KGError").GetValue(0)
        size = os.path.getsize(path)
        display = simple.Show(error, view)
        simple.ColorBy(display, ("POINTS", "ErrorMagnitude"))
        lut = simple.GetColorTransferFunction("ErrorMagnitude")
        lut.ApplyPreset("Inferno (matplotlib)", True)
        if high is None:  # the 1 bpvf frame's largest error: one range for all three
            high = error.PointData["ErrorMagnitude"].GetRange()[1]
        # One logarithmic range for the three rates, so that they compare and
        # the small errors of 4 bpvf still show.
        lut.UseLogScale = 1
        lut.RescaleTransferFunction(high * 1e-3, high)
        bar = simple.GetScalarBar(lut, view)
        bar.Title = "|error|"
        bar.ComponentTitle = ""
        bar.TitleColor = bar.LabelColor = [0, 0, 0]
        bar.WindowLocation = "Any Location"
        bar.Position = [0.88, 0.1]
        bar.ScalarBarLength = 0.8
        display.SetScalarBarVisibility(view, True)
        text = simple.Text(Text="COW, frame %d of 204: %d bpvf (%.2f bpvf, %d bytes), KG error %.2f %%"
                           % (FRAME, rate, 8.0 * size / (2904 * 204), size, kg))
        text_display = simple.Show(text, view)
        text_display.Color = [0, 0, 0]
        text_display.FontSize = 14
        text_display.WindowLocation = "Upper Left Corner"
        simple.Render(view)  # the frame's data first, then the camera fits it
        view.CameraPosition, view.CameraFocalPoint, view.CameraViewUp = CAMERA
        view.ResetCamera(False)
        simple.Render(view)
        simple.SaveScreenshot(os.path.join(args.out, "cow-error-%dbpvf.png" % rate), view,
                              ImageResolution=[900, 520])
        simple.Hide(error, view)
        simple.Hide(text, view)
        summary[rate] = {"bytes": size, "bpvf": 8.0 * size / (2904 * 204), "kg_error": kg}
        print("%d bpvf: %d bytes, KG %.4f %%" % (rate, size, kg))

    # The GUI itself, on the 2 bpvf file.
    grab = os.path.join(work, "gui.xwd")
    env = dict(os.environ, PV_PLUGIN_PATH=plugin_dir,
               TWC_GUI_TWC=os.path.join(work, "cow_2bpvf.twc"), TWC_GUI_PVD=pvd,
               TWC_GUI_OUT=os.path.join(work, "gui"), TWC_GUI_GRAB=grab,
               TWC_GUI_STEP=str(FRAME), TWC_GUI_CAMERA=json.dumps(CAMERA), TWC_GUI_SCALAR_BAR="1")
    subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 1280x800x24", "paraview", "--dr",
                    "--script=" + os.path.join(source, "Testing", "Python", "gui_script.py")],
                   env=env, timeout=600)  # ended by the grabbing process: no exit code to check
    xwd_to_png(grab, os.path.join(args.out, "paraview-gui-error.png"))
    print(json.dumps(summary))


if __name__ == "__main__":
    sys.exit(main())
