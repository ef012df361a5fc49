#!/usr/bin/python3
"""ParaView real-client test of the 3-D output (CTest `paraview_readers_3d`, label `paraview`).

The 3-D file is the synthetic one of the GoogleTest Output3d.FrameLayoutValuesUnitsAndToolSurface
(tests/drivers/test_output.cpp: a 3 x 4 x 5 lattice of spacing 1e-5 m, z in [-2e-5, 2e-5] m, a stress with six
distinct components, the rounded tool profile extruded over z in [-3e-5, 3e-5] m; 2 frames), written by that
test into a directory named by CC_OUTPUT3D_DIR. Each .xmf reader (XDMFReader, Xdmf3ReaderS, Xdmf3ReaderT and
OpenDataFile's default choice; pv_dump.py, no rendering) must give, in every frame and checked against h5py:
  * the time values of the frames;
  * the particle block: N = 60 points at the x_m positions (3 columns, so the z bounds are the lattice's,
    -2e-5 ... 2e-5 m), N single-vertex cells;
  * v_m_s as a 3-component vector equal to the HDF5 v_m_s (a Calculator mag(v_m_s) gives |v|), the scalars
    equal to h5py's;
  * stress_dev_Pa with 6 components equal to the stored columns, which ParaView names XX, YY, ZZ, XY, YZ, XZ:
    the order of the dataset's "components" attribute;
  * the tool block: the 2K tool_surface_m vertices and 4K - 4 triangles (VTK_TRIANGLE, 3 points each) whose
    point ids are tool_triangles.
With --driver, the same readers also open a real 3D run of the driver (orthogonal SPH.NO.F and FE CF 0.17,
--dimension 3, resolution 4, a few microseconds, 2 frames): points = x_m (N x 3, z spread over the slab),
stress_dev_Pa with 6 components equal to the stored columns, and the tool as 4K - 4 triangles over the 2K
tool_surface_m vertices.
Exit code 77 (CTest SKIP_RETURN_CODE) with the reason when pvpython is not installed.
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
from pvcommon import (READERS, SCALARS, VTK_POLY_VERTEX, VTK_TRIANGLE, VTK_VERTEX,  # noqa: E402
                      Failure, check)

HERE = os.path.dirname(os.path.abspath(__file__))
GTEST = "Output3d.FrameLayoutValuesUnitsAndToolSurface"
N_LATTICE = 3 * 4 * 5              # particles of the lattice
Z_HALF_M = 2e-5                    # the lattice's z in [-Z_HALF_M, Z_HALF_M] [m]
PARAVIEW_6 = ["XX", "YY", "ZZ", "XY", "YZ", "XZ"]  # ParaView's names of 6 components


def h5_frames(path):
    with h5py.File(path, "r") as f:
        check(int(f.attrs["dimension"]) == 3, "%s: root attribute dimension is %r, not 3" % (path, f.attrs["dimension"]))
        out = []
        for name in sorted(f["frames"]):
            g = f["frames"][name]
            fr = {"t_s": float(g.attrs["t_s"]), **{k: np.asarray(g[k][()]) for k in g}}
            comp = g["stress_dev_Pa"].attrs["components"]
            fr["components"] = comp.decode() if isinstance(comp, bytes) else str(comp)
            out.append(fr)
        return out


def check_reader(reader, d, frames):
    times = d["times"]
    check(len(times) == len(frames), "%s: %d time steps, the file has %d frames" % (reader, len(times), len(frames)))
    names = [str(s) for s in d.get("component_names/stress_dev_Pa", [])]
    check(names == PARAVIEW_6, "%s: stress_dev_Pa component names %s, expected %s" % (reader, names, PARAVIEW_6))
    check([s.upper() for s in frames[0]["components"].split(",")] == PARAVIEW_6,
          "%s: the stored order %r is not the order ParaView names" % (reader, frames[0]["components"]))
    for k, fr in enumerate(frames):
        where = "%s step %d (t = %.9g s)" % (reader, k, fr["t_s"])
        check(times[k] == fr["t_s"], "%s: reader time %r != t_s %r" % (where, times[k], fr["t_s"]))
        pre = "%d/particles/" % k
        check(pre + "points" in d, "%s: no particle block (a leaf with the body array)" % where)
        x = fr["x_m"]
        n = x.shape[0]
        check(x.shape == (N_LATTICE, 3), "%s: x_m has shape %s, expected (%d, 3)" % (where, x.shape, N_LATTICE))
        pts = d[pre + "points"]
        check(pts.shape == (n, 3) and np.array_equal(pts, x), "%s: points differ from x_m" % where)
        check(pts[:, 2].min() == -Z_HALF_M and pts[:, 2].max() == Z_HALF_M,
              "%s: z bounds [%r, %r], the lattice's are [%r, %r]" % (where, pts[:, 2].min(), pts[:, 2].max(),
                                                                   -Z_HALF_M, Z_HALF_M))
        check(int(d[pre + "n_cells"]) == n and np.all(np.isin(d[pre + "cell_types"], (VTK_VERTEX, VTK_POLY_VERTEX)))
              and np.all(d[pre + "cell_sizes"] == 1), "%s: the particles are not %d single-vertex cells" % (where, n))
        v = d.get(pre + "array/v_m_s")
        check(v is not None and v.shape == (n, 3) and np.array_equal(v, fr["v_m_s"]),
              "%s: v_m_s is not the 3-component HDF5 v_m_s" % where)
        sp = d.get(pre + "array/speed_m_s")
        check(sp is not None and np.allclose(sp[:, 0], np.linalg.norm(fr["v_m_s"], axis=1), rtol=1e-14, atol=0),
              "%s: Calculator mag(v_m_s) differs from |v|" % where)
        s = d.get(pre + "array/stress_dev_Pa")
        check(s is not None, "%s: no stress_dev_Pa array" % where)
        check(s.shape == (n, 6), "%s: stress_dev_Pa has shape %s, expected (%d, 6)" % (where, s.shape, n))
        check(np.array_equal(s, fr["stress_dev_Pa"]), "%s: stress_dev_Pa differs from h5py's columns" % where)
        for name in SCALARS:
            a = d.get(pre + "array/" + name)
            check(a is not None and a.shape == (n, 1) and np.array_equal(a[:, 0], fr[name]),
                  "%s: %s missing or differs from h5py's" % (where, name))
        tools = [key[len("%d/" % k):-len("/points")] for key in d
                 if key.startswith("%d/tool" % k) and key.endswith("/points")]
        check(len(tools) == 1, "%s: %d tool blocks, expected 1" % (where, len(tools)))
        tp = d["%d/%s/points" % (k, tools[0])]
        surf, tri = fr["tool_surface_m"], fr["tool_triangles"]
        kk = fr["tool_outline_m"].shape[0]
        check(surf.shape == (2 * kk, 3) and tri.shape == (4 * kk - 4, 3),
              "%s: tool_surface_m %s / tool_triangles %s for K = %d" % (where, surf.shape, tri.shape, kk))
        check(tp.shape == (2 * kk, 3) and np.array_equal(tp, surf),
              "%s: the tool's %s points differ from the %d tool_surface_m vertices" % (where, tp.shape, 2 * kk))
        nt = int(d["%d/%s/n_cells" % (k, tools[0])])
        check(nt == 4 * kk - 4 and np.all(d["%d/%s/cell_types" % (k, tools[0])] == VTK_TRIANGLE) and
              np.all(d["%d/%s/cell_sizes" % (k, tools[0])] == 3),
              "%s: the tool has %d cells, expected %d triangles" % (where, nt, 4 * kk - 4))
        check(np.array_equal(d["%d/%s/cell_points" % (k, tools[0])], tri.reshape(-1)),
              "%s: the tool triangles' point ids differ from tool_triangles" % where)


DRIVER_CASES = [
    ("ortho3d_sph", ["--dimension", "3", "--tool", "sph", "--resolution", "4", "--t-end-ms", "0.004"]),
    ("ortho3d_fem", ["--dimension", "3", "--tool", "fem", "--cf", "0.17", "--resolution", "4", "--t-end-ms", "0.004"]),
]


def check_driver_reader(tag, reader, d, frames):
    times = d["times"]
    check(len(times) == len(frames), "%s %s: %d time steps, the file has %d frames" % (tag, reader, len(times), len(frames)))
    for k, fr in enumerate(frames):
        where = "%s %s step %d" % (tag, reader, k)
        x = fr["x_m"]
        n = x.shape[0]
        pts = d["%d/particles/points" % k]
        check(x.shape[1] == 3 and pts.shape == (n, 3) and np.array_equal(pts, x), "%s: points differ from x_m" % where)
        check(np.ptp(pts[:, 2]) > 0, "%s: the particles do not spread in z" % where)
        st = d.get("%d/particles/array/stress_dev_Pa" % k)
        check(st is not None and st.shape == (n, 6) and np.array_equal(st, fr["stress_dev_Pa"]),
              "%s: stress_dev_Pa missing or differs from h5py's" % where)
        tools = [key[len("%d/" % k):-len("/points")] for key in d
                 if key.startswith("%d/tool" % k) and key.endswith("/points")]
        check(len(tools) == 1, "%s: %d tool blocks, expected 1" % (where, len(tools)))
        kk = fr["tool_outline_m"].shape[0]
        check(np.array_equal(d["%d/%s/points" % (k, tools[0])], fr["tool_surface_m"]) and
              int(d["%d/%s/n_cells" % (k, tools[0])]) == 4 * kk - 4 and
              np.all(d["%d/%s/cell_types" % (k, tools[0])] == VTK_TRIANGLE),
              "%s: the tool is not the %d triangles over tool_surface_m" % (where, 4 * kk - 4))


def run_driver_cases(driver, pvpython, work):
    for tag, args in DRIVER_CASES:
        h5 = os.path.join(work, tag + ".h5")
        p = subprocess.run([driver] + args + ["--frames", "2", "--threads", "2", "--quiet", "--out", h5],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        check(p.returncode == 0, "%s: the driver failed (exit %d):\n%s" % (tag, p.returncode, p.stdout[-3000:]))
        with h5py.File(h5, "r") as f:
            check(int(f.attrs["dimension"]) == 3, "%s: root attribute dimension is not 3" % tag)
            frames = [{"t_s": float(f["frames"][g].attrs["t_s"]), **{k: np.asarray(f["frames"][g][k][()]) for k in f["frames"][g]}}
                      for g in sorted(f["frames"])]
        for reader in READERS:
            npz = os.path.join(work, "%s_%s.npz" % (tag, reader))
            p = subprocess.run([pvpython, os.path.join(HERE, "pv_dump.py"), reader, h5[:-3] + ".xmf", npz],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            check(p.returncode == 0 and os.path.exists(npz),
                  "%s %s: pvpython failed (exit %d):\n%s" % (tag, reader, p.returncode, p.stdout[-3000:]))
            with np.load(npz) as d:
                check_driver_reader(tag, reader, {k: d[k] for k in d.files}, frames)
            print("ok: %s %s (%d frames, %d particles)" % (tag, reader, len(frames), frames[0]["x_m"].shape[0]))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--writer", required=True, help="the GoogleTest binary with %s" % GTEST)
    ap.add_argument("--driver", help="the cutcompare driver: also read its 3D runs")
    ap.add_argument("--pvpython", default=shutil.which("pvpython"))
    ap.add_argument("--keep", help="directory to keep the outputs in (default: a temporary one)")
    a = ap.parse_args()
    if not a.pvpython or not os.access(a.pvpython, os.X_OK):
        print("SKIP: pvpython not found (Debian: apt-get install paraview python3-paraview; .ci/setup "
              "installs them)")
        return 77
    work = a.keep or tempfile.mkdtemp(prefix="cc_paraview3d_")
    os.makedirs(work, exist_ok=True)
    try:
        p = subprocess.run([a.writer, "--gtest_filter=" + GTEST], env={**os.environ, "CC_OUTPUT3D_DIR": work},
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        check(p.returncode == 0 and "[  PASSED  ] 1 test" in p.stdout,
              "the writer test %s failed (exit %d):\n%s" % (GTEST, p.returncode, p.stdout[-3000:]))
        h5 = os.path.join(work, "lattice3d.h5")
        frames = h5_frames(h5)
        check(len(frames) == 2, "%d frames, expected 2" % len(frames))
        for reader in READERS:
            npz = os.path.join(work, "lattice3d_%s.npz" % reader)
            p = subprocess.run([a.pvpython, os.path.join(HERE, "pv_dump.py"), reader,
                                os.path.join(work, "lattice3d.xmf"), npz],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            check(p.returncode == 0 and os.path.exists(npz),
                  "%s: pvpython failed (exit %d):\n%s" % (reader, p.returncode, p.stdout[-3000:]))
            with np.load(npz) as d:
                check_reader(reader, {k: d[k] for k in d.files}, frames)
            print("ok: lattice3d %s (%d frames, %d particles, stress 6 components, tool %d points / %d triangles)" %
                  (reader, len(frames), frames[0]["x_m"].shape[0], frames[0]["tool_surface_m"].shape[0],
                   frames[0]["tool_triangles"].shape[0]))
        if a.driver:
            run_driver_cases(a.driver, a.pvpython, work)
    except Failure as e:
        print("FAIL: %s" % e)
        return 1
    finally:
        if not a.keep:
            shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
