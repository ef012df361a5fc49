"""Run under pvpython (with a display, e.g. xvfb-run): draw one .xmf as ParaView does and save the pictures.

    pvpython pv_render.py FILE.xmf OUT_DIR
Writes, at the last time step, seen obliquely from (+x, +y, +z) by one camera (fitted to everything), 400 x 300
pixels, white on black:
  all.png        everything the reader made (the particles and the tool surface);
  particles.png  the particles alone (Threshold on the point array "body": the tool surface has no point
                 data, so the filter drops it);
and prints the reader's class. The pictures are judged by test_paraview_render_3d.py.
"""
import os
import sys

from paraview import simple


def main():
    path, out = sys.argv[1:3]
    r = simple.OpenDataFile(path)
    times = list(r.TimestepValues) if r.TimestepValues else [0.0]
    view = simple.CreateView("RenderView")
    view.ViewSize = [400, 300]
    view.ViewTime = times[-1]
    view.OrientationAxesVisibility = 0
    view.Background = [0.0, 0.0, 0.0]
    try:  # ParaView >= 5.10 picks the background from a palette unless told to use its own
        view.UseColorPaletteForBackground = 0
    except AttributeError:
        pass
    parts = simple.Threshold(Input=r, Scalars=["POINTS", "body"])
    try:  # ParaView >= 5.10: a range [lower, upper]; earlier: ThresholdRange
        parts.LowerThreshold, parts.UpperThreshold = -1.0, 255.0
    except AttributeError:
        parts.ThresholdRange = [-1.0, 255.0]
    for k, (name, src) in enumerate((("all", r), ("particles", parts))):
        d = simple.Show(src, view)
        d.ColorArrayName = ["POINTS", ""]  # solid colour
        d.AmbientColor = d.DiffuseColor = [1.0, 1.0, 1.0]
        d.PointSize = 3.0
        if k == 0:  # one camera for both pictures, so that they compare pixel by pixel
            view.CameraPosition = [1.0, 1.0, 1.0]
            view.CameraFocalPoint = [0.0, 0.0, 0.0]
            view.CameraViewUp = [0.0, 1.0, 0.0]
            view.ResetCamera()
        simple.Render(view)
        simple.SaveScreenshot(os.path.join(out, name + ".png"), view, ImageResolution=[400, 300])
        simple.Hide(src, view)
    print("reader", r.GetXMLName())


if __name__ == "__main__":
    main()
