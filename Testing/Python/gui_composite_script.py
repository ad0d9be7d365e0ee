"""Run inside the ParaView GUI (paraview --script=gui_composite_script.py) by
gui_composite_test.py: composite inputs (issue 9) in the GUI, where they
crashed it before. The plugin is auto-loaded through PV_PLUGIN_PATH.

For each input ($TWC_GUI_MUG through File > Open's default reader, IOSS, and
through the Exodus II reader; $TWC_GUI_CESIUM, the glTF reader with its
animation): Temporal Wavelet Transform -> Quantizer (KG 1 %) -> Transform
(Inverse) -> Temporal Error against the input, shown coloured by the error
magnitude and rendered at the middle time step; SaveData to .twc in
$TWC_GUI_WORK, the file opened (reader factory) and shown. Writes what the
checker needs to $TWC_GUI_WORK/composite.json (per input: types, blocks of
the input and of the decoded file, the KG error per block, the non-background
pixels of a screenshot) and exits.
"""
import json
import os
import traceback

work = os.environ["TWC_GUI_WORK"]
result = {"status": "failed", "inputs": {}}


def leaves(data):
    from vtkmodules.vtkCommonDataModel import vtkDataObjectTreeIterator
    it = data.NewIterator()
    it.SetSkipEmptyNodes(True)
    it.InitTraversal()
    out = []
    while not it.IsDoneWithTraversal():
        leaf = it.GetCurrentDataObject()
        out.append([leaf.GetNumberOfPoints(), leaf.GetNumberOfCells()])
        it.GoToNextItem()
    return out


try:
    from paraview import simple

    def gltf():
        reader = simple.glTFReader(FileName=os.environ["TWC_GUI_CESIUM"])
        reader.UpdatePipelineInformation()
        reader.AnimationStatus = list(reader.GetProperty("AnimationInfo"))[0::2]
        return reader

    inputs = [("mug_default", lambda: simple.OpenDataFile(os.environ["TWC_GUI_MUG"])),
              ("mug_exodus", lambda: simple.ExodusIIReader(FileName=os.environ["TWC_GUI_MUG"])),
              ("cesiumman", gltf)]
    view = simple.GetActiveViewOrCreate("RenderView")
    view.OrientationAxesVisibility = 0
    for name, build in inputs:
        entry = {}
        src = build()
        entry["reader"] = src.GetXMLName()
        scene = simple.GetAnimationScene()
        scene.UpdateAnimationUsingDataTimeSteps()
        steps = list(simple.GetTimeKeeper().TimestepValues)
        t = steps[len(steps) // 2] if steps else 0.0
        scene.AnimationTime = t
        src.UpdatePipeline(t)
        entry["input_type"] = src.GetDataInformation().GetDataSetTypeAsString()
        entry["input_blocks"] = leaves(src.GetClientSideObject().GetOutputDataObject(0))
        forward = simple.TemporalWaveletTransform(Input=src)
        quantized = simple.TemporalWaveletQuantizer(Input=forward, Target="KG error", KGError=1.0,
                                                    DataArrays="None")
        inverse = simple.TemporalWaveletTransform(Input=quantized, Direction="Inverse")
        error = simple.TemporalError(Input=inverse, Reference=src)
        display = simple.Show(error, view)
        simple.ColorBy(display, ("POINTS", "ErrorMagnitude"))
        display.RescaleTransferFunctionToDataRange(False, True)
        simple.ResetCamera(view)
        simple.Render(view)
        entry["error_type"] = error.GetDataInformation().GetDataSetTypeAsString()
        data = error.GetClientSideObject().GetOutputDataObject(0)
        kgs = data.GetFieldData().GetArray("BlockKGError")
        entry["chain_block_kg"] = [kgs.GetValue(i) for i in range(kgs.GetNumberOfTuples())] if kgs else None
        shot = os.path.join(work, name + ".png")
        simple.SaveScreenshot(shot, view, ImageResolution=[400, 300])
        entry["screenshot"] = shot
        simple.Hide(error, view)

        path = os.path.join(work, name + ".twc")
        simple.SaveData(path, proxy=src, Target="KG error", KGError=1.0)
        decoded = simple.OpenDataFile(path)
        entry["file_reader"] = decoded.GetXMLName()
        entry["file_steps"] = len(decoded.TimestepValues or [0])
        decoded.UpdatePipeline(t)
        simple.Show(decoded, view)
        simple.Render(view)
        entry["file_type"] = decoded.GetDataInformation().GetDataSetTypeAsString()
        entry["file_blocks"] = leaves(decoded.GetClientSideObject().GetOutputDataObject(0))
        check = simple.TemporalError(Input=decoded, Reference=src)
        check.UpdatePipeline(t)
        fd = check.GetClientSideObject().GetOutputDataObject(0).GetFieldData()
        kgs = fd.GetArray("BlockKGError")
        entry["file_block_kg"] = [kgs.GetValue(i) for i in range(kgs.GetNumberOfTuples())] if kgs else None
        entry["file_kg"] = fd.GetArray("KGError").GetValue(0)
        simple.Hide(decoded, view)
        result["inputs"][name] = entry
    result["status"] = "ok"
except Exception:
    result["traceback"] = traceback.format_exc()

with open(os.path.join(work, "composite.json"), "w") as f:
    json.dump(result, f)
os._exit(0 if result["status"] == "ok" else 1)
