"""Run inside the ParaView GUI (paraview --script=gui_script.py) by gui_test.py.

The plugin is auto-loaded through PV_PLUGIN_PATH, as a user sets it up. Opens
the .twc file in $TWC_GUI_TWC with the reader factory (as File > Open does), colours
it by the Temporal Error against $TWC_GUI_PVD, renders one time step, saves the
view to $TWC_GUI_OUT.png and what the checker needs to $TWC_GUI_OUT.json, and exits
(os._exit: the GUI would otherwise stay open). With $TWC_GUI_SAVE it then saves
the PVD there as .twc through the writer (SaveData) and keeps the text the GUI's
output window (behind View > Output Messages) received meanwhile. With
$TWC_GUI_DIALOG (a folder, Xvfb's -fbdir) it opens File > Save Data's writer
dialog with its Levels list and copies the screen to dialog.xwd there. With $TWC_GUI_GRAB it first lets the
GUI paint and grabs the whole screen into that XWD file (xwd, for the docs).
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
    simple.Render(view)  # the step's data first, then the camera fits it
    if os.environ.get("TWC_GUI_CAMERA"):
        position, focal, up = json.loads(os.environ["TWC_GUI_CAMERA"])
        view.CameraPosition, view.CameraFocalPoint, view.CameraViewUp = position, focal, up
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
    simple.Render(view)

    # Save a .twc through the writer, as File > Save Data does, and catch
    # what it says: the GUI's own output window (the one behind Output
    # Messages) is observed for its messages (MessageEvent), so the text
    # read back is the text that window received.
    if os.environ.get("TWC_GUI_SAVE"):
        from vtkmodules.util.misc import calldata_type
        from vtkmodules.util.vtkConstants import VTK_STRING
        from vtkmodules.vtkCommonCore import vtkCommand, vtkOutputWindow
        window = vtkOutputWindow.GetInstance()
        result["output_window"] = window.GetClassName()
        messages = []

        @calldata_type(VTK_STRING)
        def on_message(obj, event, text):
            messages.append(text)

        tags = [window.AddObserver(vtkCommand.MessageEvent, on_message)]
        simple.SaveData(os.environ["TWC_GUI_SAVE"], proxy=original, Target="Rate", Rate=2.0)
        for tag in tags:
            window.RemoveObserver(tag)
        result["messages"] = messages
    result["status"] = "ok"
except Exception:
    result["traceback"] = traceback.format_exc()


with open(out + ".json", "w") as f:
    json.dump(result, f)
if os.environ.get("TWC_GUI_DIALOG") and result["status"] == "ok":
    # File > Save Data as a user does it, for the documentation: xdotool
    # clicks File, Save Data..., types a .twc name, then opens the writer
    # dialog's Levels list; the screen is read from Xvfb's frame buffer
    # ($TWC_GUI_DIALOG/Xvfb_screen0, xvfb-run -s "-fbdir ..."), which holds
    # menus and dialogs that xwd -root misses. Then this ParaView is ended.
    folder = os.environ["TWC_GUI_DIALOG"]
    script = r"""
sleep 6
xdotool mousemove 20 10 click 1; sleep 1.5
xdotool mousemove 73 188 click 1; sleep 3
xdotool type --delay 30 "$1"; sleep 1; xdotool key Return; sleep 4
xdotool mousemove 605 290 click 1; sleep 2
cp "$2/Xvfb_screen0" "$2/dialog.xwd"
kill $3
"""
    subprocess.Popen(["sh", "-c", script, "sh", os.path.join(folder, "dialog.twc"), folder,
                      str(os.getpid())], start_new_session=True)
elif os.environ.get("TWC_GUI_GRAB") and result["status"] == "ok":
    # The whole screen, ParaView's window included (for the documentation),
    # once the GUI's event loop has painted the view: the GUI keeps Python's
    # lock while it runs, so a separate process waits, grabs, and then ends
    # this ParaView (by its process id).
    subprocess.Popen(["sh", "-c", 'sleep 5; xwd -root -silent -out "$0"; kill %d' % os.getpid(),
                      os.environ["TWC_GUI_GRAB"]], start_new_session=True)
else:
    os._exit(0 if result["status"] == "ok" else 1)
