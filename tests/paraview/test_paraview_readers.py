#!/usr/bin/python3
"""ParaView real-client test of the XDMF/HDF5 output (CTest label `paraview`).

Runs the driver for one orthogonal FE, one orthogonal SPH.NO.F and one rotational FE output (resolution 4,
a few microseconds, 2 frames after the t = 0 frame), opens each .xmf in pvpython with XDMFReader,
Xdmf3ReaderS, Xdmf3ReaderT and OpenDataFile's default choice (pv_dump.py, no rendering), and checks
against h5py:
  * the time values equal the frames' t_s attributes (the XDMF writes them with 17 digits: exact);
  * the particle block has cells = points = N, each cell one vertex (VTK_VERTEX or a one-point
    VTK_POLY_VERTEX), at the x_m positions (z = 0);
  * every array is present with its number of components (v_m_s 3 with vz = 0, the scalars 1) and holds
    exactly the HDF5 values (the readers pass the doubles through; uint8 body as integers); a Calculator
    mag(v_m_s) on the reader gives |v| (it fails with a 2-component v_m_s);
  * the tool block is present in every frame: one closed polyline cell over the K tool_outline_m vertices.
Exit code 77 (CTest SKIP_RETURN_CODE) with the reason when pvpython is not installed: the test is then
reported as skipped, never as passed.
"""
import argparse
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "validation"))
import cclib  # noqa: E402

cclib.require("numpy", "h5py")

import h5py  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pvcommon import (READERS, SCALARS, VTK_POLY_LINE, VTK_POLY_VERTEX, VTK_VERTEX,  # noqa: E402
                      Failure, check)

HERE = os.path.dirname(os.path.abspath(__file__))
CASES = [
    ("ortho_fem", ["--scene", "orthogonal", "--tool", "fem", "--cf", "0.17", "--t-end-ms", "0.004"]),
    ("ortho_sph", ["--scene", "orthogonal", "--tool", "sph", "--t-end-ms", "0.004"]),
    ("rot_fem", ["--scene", "rotational", "--tool", "fem", "--cf", "0", "--t-end-ms", "0.004"]),
]


def h5_frames(path):
    with h5py.File(path, "r") as f:
        out = []
        for name in sorted(f["frames"]):
            g = f["frames"][name]
            out.append({"t_s": float(g.attrs["t_s"]),
                        **{k: np.asarray(g[k][()]) for k in g}})
        return out


def check_reader(tag, reader, d, frames):
    times = d["times"]
    check(len(times) == len(frames), "%s %s: %d time steps, the file has %d frames" %
          (tag, reader, len(times), len(frames)))
    for k, fr in enumerate(frames):
        where = "%s %s step %d (t = %.9g s)" % (tag, reader, k, fr["t_s"])
        check(times[k] == fr["t_s"], "%s: reader time %r != t_s %r" % (where, times[k], fr["t_s"]))
        pre = "%d/particles/" % k
        check(pre + "points" in d, "%s: no particle block (a leaf with the body array)" % where)
        n = fr["x_m"].shape[0]
        pts = d[pre + "points"]
        ncell = int(d[pre + "n_cells"])
        check(pts.shape == (n, 3), "%s: %s points, expected %d" % (where, pts.shape, n))
        check(ncell == n, "%s: %d cells for %d particles (cells must equal points)" % (where, ncell, n))
        check(np.all(np.isin(d[pre + "cell_types"], (VTK_VERTEX, VTK_POLY_VERTEX))) and
              np.all(d[pre + "cell_sizes"] == 1), "%s: particle cells are not all single vertices" % where)
        check(np.array_equal(pts[:, :2], fr["x_m"]) and np.all(pts[:, 2] == 0.0),
              "%s: point coordinates differ from x_m" % where)
        v = d.get(pre + "array/v_m_s")
        check(v is not None, "%s: no v_m_s array" % where)
        check(v.shape == (n, 3), "%s: v_m_s has shape %s, expected (%d, 3)" % (where, v.shape, n))
        check(np.array_equal(v[:, :2], fr["v_m_s"]) and np.all(v[:, 2] == 0.0),
              "%s: v_m_s differs from the HDF5 velocity" % where)
        sp = d.get(pre + "array/speed_m_s")
        check(sp is not None, "%s: Calculator mag(v_m_s) gave no result" % where)
        check(np.allclose(sp[:, 0], np.hypot(fr["v_m_s"][:, 0], fr["v_m_s"][:, 1]), rtol=1e-14, atol=0),
              "%s: Calculator mag(v_m_s) differs from |v|" % where)
        for s in SCALARS:
            a = d.get(pre + "array/" + s)
            check(a is not None, "%s: no %s array" % (where, s))
            check(a.shape == (n, 1), "%s: %s has shape %s, expected (%d, 1)" % (where, s, a.shape, n))
            check(np.array_equal(a[:, 0], fr[s]), "%s: %s differs from h5py's values" % (where, s))
        # the tool: one leaf without point data, a closed polyline over the outline vertices
        tools = [key[len("%d/" % k):-len("/points")] for key in d
                 if key.startswith("%d/tool" % k) and key.endswith("/points")]
        check(len(tools) == 1, "%s: %d tool blocks, expected 1" % (where, len(tools)))
        tp = d["%d/%s/points" % (k, tools[0])]
        outline = fr["tool_outline_m"]
        check(tp.shape == (outline.shape[0], 3) and np.array_equal(tp[:, :2], outline),
              "%s: tool points differ from tool_outline_m" % where)
        check(int(d["%d/%s/n_cells" % (k, tools[0])]) == 1 and
              int(d["%d/%s/cell_types" % (k, tools[0])][0]) == VTK_POLY_LINE and
              int(d["%d/%s/cell_sizes" % (k, tools[0])][0]) == outline.shape[0] + 1,
              "%s: the tool is not one closed polyline cell over its %d vertices" % (where, outline.shape[0]))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--driver", required=True)
    ap.add_argument("--pvpython", default=shutil.which("pvpython"))
    ap.add_argument("--keep", help="directory to keep the outputs in (default: a temporary one)")
    a = ap.parse_args()
    if not a.pvpython or not os.access(a.pvpython, os.X_OK):
        print("SKIP: pvpython not found (Debian: apt-get install paraview python3-paraview; .ci/setup "
              "installs them)")
        return 77
    work = a.keep or tempfile.mkdtemp(prefix="cc_paraview_")
    os.makedirs(work, exist_ok=True)
    try:
        for tag, args in CASES:
            h5 = os.path.join(work, tag + ".h5")
            rc, _, text, argv = cclib.run_driver(a.driver, [*args, "--resolution", "4", "--frames", "2",
                                                            "--threads", "2"], h5)
            check(rc == 0, "%s: the driver failed (exit %s): %s\n%s" % (tag, rc, " ".join(argv), text[-3000:]))
            frames = h5_frames(h5)
            check(len(frames) == 3, "%s: %d frames, expected 3 (t = 0 and --frames 2)" % (tag, len(frames)))
            check(frames[0]["t_s"] == 0.0, "%s: the first frame is at t = %r, not 0" % (tag, frames[0]["t_s"]))
            for reader in READERS:
                npz = os.path.join(work, "%s_%s.npz" % (tag, reader))
                p = subprocess.run([a.pvpython, os.path.join(HERE, "pv_dump.py"), reader,
                                    os.path.join(work, tag + ".xmf"), npz],
                                   stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
                check(p.returncode == 0 and os.path.exists(npz),
                      "%s %s: pvpython failed (exit %d):\n%s" % (tag, reader, p.returncode, p.stdout[-3000:]))
                with np.load(npz) as d:
                    check_reader(tag, reader, {k: d[k] for k in d.files}, frames)
                print("ok: %s %s (%d frames)" % (tag, reader, len(frames)))
    except Failure as e:
        print("FAIL: %s" % e)
        return 1
    finally:
        if not a.keep:
            shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
