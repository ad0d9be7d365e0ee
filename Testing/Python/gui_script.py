"""Run inside the ParaView GUI (paraview --script=gui_script.py) by gui_test.py.

The plugin is auto-loaded through PV_PLUGIN_PATH, as a user sets it up. Opens
the .twc file in $TWC_GUI_TWC with the reader factory (as File > Open does), colours
it by the Temporal Error against $TWC_GUI_PVD, renders one time step, saves the
view to $TWC_GUI_OUT.png and what the checker needs to $TWC_GUI_OUT.json, and exits
(os._exit: the GUI would otherwise stay open).
"""
import json
import os
import subprocess
import traceback

out = os.environ["TWC_GUI_OUT"]
result = {"status": "failed"}
try:
    from paraview import simple

    result["plugin_loaded"] = hasattr(simple, "TemporalError")
    reader = simple.OpenDataFile(os.environ["TWC_GUI_TWC"])
    result["reader"] = reader.GetXMLName()
    result["time_steps"] = len(reader.TimestepValues)
    original = simple.OpenDataFile(os.environ["TWC_GUI_PVD"])
    error = simple.TemporalError(Input=reader, Reference=original)
    view = simple.GetActiveViewOrCreate("RenderView")
    view.OrientationAxesVisibility = 0
    view.ViewSize = [800, 600]
    display = simple.Show(error, view)
    simple.ColorBy(display, ("POINTS", "ErrorMagnitude"))
    lut = simple.GetColorTransferFunction("ErrorMagnitude")
    lut.ApplyPreset("Cool to Warm", True)
    # Flat colours, so that every pixel of the mesh is a colour of the map.
    display.Ambient = 1.0
    display.Diffuse = 0.0
    step = int(os.environ.get("TWC_GUI_STEP", len(reader.TimestepValues) // 2))
    simple.GetAnimationScene().AnimationTime = reader.TimestepValues[step]
    display.RescaleTransferFunctionToDataRange(False, True)
    if os.environ.get("TWC_GUI_CAMERA"):
        position, focal, up = json.loads(os.environ["TWC_GUI_CAMERA"])
        view.CameraPosition, view.CameraFocalPoint, view.CameraViewUp = position, focal, up
        view.ResetCamera(False)
    else:
        simple.ResetCamera(view)
    if os.environ.get("TWC_GUI_SCALAR_BAR"):
        display.SetScalarBarVisibility(view, True)
    simple.Render(view)
    simple.SaveScreenshot(out + ".png", view, ImageResolution=[800, 600])
    ctf = lut.GetClientSideObject()
    low, high = ctf.GetRange()
    result["range"] = [low, high]
    ramp = []
    for i in range(64):
        rgb = [0.0, 0.0, 0.0]
        ctf.GetColor(low + (high - low) * i / 63.0, rgb)
        ramp.append([255 * c for c in rgb])
    result["ramp"] = ramp
    result["kg_error"] = simple.servermanager.Fetch(error).GetFieldData().GetArray(
        "KGError").GetValue(0)
    if os.environ.get("TWC_GUI_GRAB"):
        # The whole screen, ParaView's window included (for the documentation).
        simple.Render(view)
        subprocess.run(["xwd", "-root", "-silent", "-out", os.environ["TWC_GUI_GRAB"]],
                       check=True)
    result["status"] = "ok"
except Exception:
    result["traceback"] = traceback.format_exc()
with open(out + ".json", "w") as f:
    json.dump(result, f)
os._exit(0 if result["status"] == "ok" else 1)
