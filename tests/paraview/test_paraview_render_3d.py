#!/usr/bin/python3
"""ParaView draws a 3-D run (CTest `paraview_render_3d`, label `paraview`; issue 33: "writes HDF5/XDMF/CSV that
ParaView draws").

The driver writes two short 3D orthogonal runs (FE CF 0.17 and SPH.NO.F, --dimension 3, resolution 4, 10 us,
one frame). pvpython, under a virtual display (xvfb-run), opens each .xmf with ParaView's default reader and
renders the last frame obliquely with one camera, white on black, 400 x 300 pixels (pv_render.py): once
everything, once the particles alone. A pixel is lit when its grey level exceeds 40 of 255. Asserted:
  * the particles draw: more than 1 % of the pixels lit (measured 4.1 % FE, 10.7 % SPH.NO.F, whose tool
    particles are particles too);
  * the tool's triangle surface draws: more than 2 % of the pixels lit in the whole picture and dark in the
    particles' picture (measured 11.9 % FE, 5.4 % SPH.NO.F: the prism's lit faces);
  * the control: the same file with the tool grid cut out of the .xmf gives less than 0.5 % such pixels (so the
    2 % come from the tool surface and not from a change of camera or of the particles' drawing).
xvfb-run can fail on its first start: each render is tried up to five times.
Exit code 77 (CTest SKIP_RETURN_CODE) with the reason when pvpython or xvfb-run is not installed.
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "validation"))
import cclib  # noqa: E402

cclib.require("numpy", "PIL")  # PIL: python3-pil

import numpy as np  # noqa: E402
from PIL import Image  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
LIT = 40                 # grey level above which a pixel is lit [0-255]
MIN_PARTICLES = 0.01     # fraction of the picture the particles must light
MIN_TOOL = 0.02          # fraction the tool surface must add
MAX_TOOL_CONTROL = 0.005  # what the picture without the tool grid may add


def render(xmf, out):
    """pv_render.py under xvfb-run, up to five tries 2 s apart; returns the lit masks of all.png and particles.png."""
    os.makedirs(out, exist_ok=True)
    cmd = ["xvfb-run", "-a", "pvpython", os.path.join(HERE, "pv_render.py"), xmf, out]
    for attempt in range(5):
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if p.returncode == 0 and all(os.path.exists(os.path.join(out, n + ".png")) for n in ("all", "particles")):
            break
        time.sleep(2.0)
    else:
        raise SystemExit("FAIL: pvpython could not render %s in five tries:\n%s" % (xmf, p.stdout[-3000:]))
    return [np.asarray(Image.open(os.path.join(out, n + ".png")).convert("L")) > LIT for n in ("all", "particles")]


def without_tool(xmf, path):
    """A copy of the .xmf with every <Grid Name="tool" ...>...</Grid> removed (the HDF5 paths stay valid:
    the copy is written beside the original)."""
    text = open(xmf).read()
    cut, n = re.subn(r'\s*<Grid Name="tool".*?</Grid>', "", text, flags=re.S)
    if n == 0:
        raise SystemExit("FAIL: %s has no tool grid" % xmf)
    with open(path, "w") as f:
        f.write(cut)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--driver", required=True)
    a = ap.parse_args()
    for exe in ("pvpython", "xvfb-run"):
        if shutil.which(exe) is None:
            print("SKIP: %s not found (apt-get install paraview python3-paraview xvfb xauth)" % exe)
            return 77
    work = tempfile.mkdtemp(prefix="cc_pvrender_")
    failures = []
    try:
        for tool in (["--tool", "fem", "--cf", "0.17"], ["--tool", "sph"]):
            name = tool[1]
            h5 = os.path.join(work, name + ".h5")
            subprocess.run([a.driver, "--dimension", "3", "--resolution", "4", "--t-end-ms", "0.01", "--frames", "1",
                            "--threads", "2", "--quiet", "--out", h5] + tool, check=True)
            xmf = h5[:-3] + ".xmf"
            all_, parts = render(xmf, os.path.join(work, name))
            lit_p, tool_px = parts.mean(), (all_ & ~parts).mean()
            ctl = os.path.join(work, name + "_notool.xmf")
            without_tool(xmf, ctl)
            all_c, parts_c = render(ctl, os.path.join(work, name + "_notool"))
            tool_c = (all_c & ~parts_c).mean()
            print("%s: particles light %.1f %% of the picture, the tool surface adds %.1f %% (without the tool "
                  "grid: %.2f %%)" % (name, 100 * lit_p, 100 * tool_px, 100 * tool_c))
            if not lit_p > MIN_PARTICLES:
                failures.append("%s: the particles light %.2f %% <= %.0f %%" % (name, 100 * lit_p, 100 * MIN_PARTICLES))
            if not tool_px > MIN_TOOL:
                failures.append("%s: the tool surface adds %.2f %% <= %.0f %%" % (name, 100 * tool_px, 100 * MIN_TOOL))
            if not tool_c < MAX_TOOL_CONTROL:
                failures.append("%s: without the tool grid %.2f %% >= %.1f %% are still added" %
                                (name, 100 * tool_c, 100 * MAX_TOOL_CONTROL))
    finally:
        shutil.rmtree(work, ignore_errors=True)
    for f in failures:
        print("FAIL:", f)
    print("paraview_render_3d:", "FAIL" if failures else "PASS")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
