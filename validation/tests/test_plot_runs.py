#!/usr/bin/python3
"""Tests of the comparison figure (validation/plot_runs.py): the moving average and the table mean on known
answers, and the PNG / GIF written from synthetic run files.
Run:  /usr/bin/python3 -m unittest discover -s validation/tests -p 'test_plot_runs.py' -v
"""
import os
import shutil
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))  # validation/
import cclib  # noqa: E402

cclib.require()

import h5py  # noqa: E402
import numpy as np  # noqa: E402

import plot_runs  # noqa: E402
import synth  # noqa: E402
from h5io import Run  # noqa: E402


class MovingAverageTest(unittest.TestCase):
    def test_trailing_window_known_answer(self):
        # samples y_i = i every 1 us; a 3 us trailing window (t - 3 us, t] holds samples i-2 .. i: mean i - 1
        t = np.arange(10) * 1e-6
        y = np.arange(10, dtype=float)
        m = plot_runs.moving_average(t, y, 3e-6 - 1e-12)
        self.assertEqual(m[0], 0.0)
        self.assertEqual(m[1], 0.5)
        np.testing.assert_allclose(m[2:], y[2:] - 1.0, rtol=0, atol=1e-12)

    def test_constant_stays_constant(self):
        t = np.sort(np.random.default_rng(1).uniform(0, 1e-4, 200))
        m = plot_runs.moving_average(t, np.full(200, 7.25), 1e-5)
        np.testing.assert_allclose(m, 7.25, rtol=1e-15)


class FigureTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="cc_plot_runs_")
        self.paths = synth.write_orthogonal(self.dir, frame_times=[0.0, 0.1e-3, 0.2e-3])
        # the driver's attributes the figure uses: steady window and, in one file, the tool outline
        with h5py.File(self.paths[0], "a") as f:
            f.attrs["steady_window_start_s"] = 0.1e-3
            f.attrs["steady_window_end_s"] = 0.2e-3
            for name in f["frames"]:
                t = float(f["frames"][name].attrs["t_s"])
                f["frames"][name]["tool_outline_m"] = np.array(
                    [[0.0, 0.0], [-1e-3, 0.3e-3], [-1e-3, 1.2e-3], [-0.4e-3, 1.2e-3]]) + [13.33 * t, 0.0]

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def test_table_mean_is_the_inclusive_window_mean(self):
        r = Run(self.paths[0])
        mean, t0, t1 = plot_runs.steady_mean(r, "Fc_N")
        t = r.force["t_s"]
        m = (t >= 0.1e-3) & (t <= 0.2e-3)
        self.assertEqual((t0, t1), (0.1e-3, 0.2e-3))
        self.assertAlmostEqual(mean, float(np.mean(r.force["Fc_N"][m])), places=9)
        # without the window attributes: no bar (None), never a made-up window
        self.assertEqual(plot_runs.steady_mean(Run(self.paths[1]), "Fc_N"), (None, None, None))

    def test_png_and_gif_from_a_directory(self):
        self.assertEqual(plot_runs.main([self.dir, "--gif", "--fps", "2"]), 0)
        png = os.path.join(self.dir, "orthogonal_comparison.png")
        gif = os.path.join(self.dir, "orthogonal_comparison.gif")
        self.assertGreater(os.path.getsize(png), 20000)  # a drawn figure, not an empty canvas
        from PIL import Image
        with Image.open(png) as im:
            self.assertEqual(im.size, (int(max(4.2 * 3, 9.0) * 110), int(8.4 * 110)))
        with Image.open(gif) as im:
            self.assertEqual(im.n_frames, 3)  # one picture per frame time

    def test_bad_input_exits_2(self):
        with self.assertRaises(SystemExit) as cm:
            plot_runs.main([os.path.join(self.dir, "missing.h5")])
        self.assertEqual(cm.exception.code, 2)
        with self.assertRaises(SystemExit) as cm:
            plot_runs.main([self.dir, "--ma-us", "0"])
        self.assertEqual(cm.exception.code, 2)


def make_3d(path, layers_z_dx=(-1.5, -0.5, 0.5, 1.5), outer_von_mises_pa=1e12):
    """Turns a synthetic 2-D run file into a 3-D one: every frame's particles repeated in layers at
    z = layers_z_dx * dx_m, x_m (N x 3) and v_m_s (N x 3); the layers with |z| >= dx get the von Mises value
    outer_von_mises_pa, so a figure that draws them shows it. Returns {frame: the 2-D x_m}."""
    xy = {}
    with h5py.File(path, "a") as f:
        dx = float(f.attrs["dx_m"])
        f.attrs["dimension"] = 3
        for name in f["frames"]:
            g = f["frames"][name]
            x2 = np.asarray(g["x_m"][()])
            n = x2.shape[0]
            xy[name] = x2
            for ds in [k for k in g if g[k].shape[:1] == (n,) and k != "x_m"]:
                a = np.asarray(g[ds][()])
                del g[ds]
                if ds == "v_xyz_m_s":
                    continue
                if ds == "v_m_s":
                    a = np.column_stack([a, np.zeros(n)])
                a = np.concatenate([a] * len(layers_z_dx))
                if ds == "von_mises_Pa":
                    for j, zj in enumerate(layers_z_dx):
                        if abs(zj) >= 1.0:
                            a[j * n:(j + 1) * n] = outer_von_mises_pa
                g[ds] = a
            del g["x_m"]
            g["x_m"] = np.concatenate([np.column_stack([x2, np.full(n, zj * dx)]) for zj in layers_z_dx])
    return xy


class Figure3dTest(unittest.TestCase):
    """3-D run files (x_m N x 3): the xy figure draws the middle slice |z| < dx and its titles say so."""

    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="cc_plot_runs3d_")
        self.paths = synth.write_orthogonal(self.dir, frame_times=[0.0, 0.1e-3])
        self.xy = make_3d(self.paths[0])

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def test_read_frame_keeps_the_middle_slice_only(self):
        r = Run(self.paths[0])
        fr = plot_runs.read_frame(r, len(r.frames) - 1)
        x2 = self.xy[r.frames[-1][1]]
        self.assertTrue(fr["slice_3d"])
        # the two layers at z = -dx/2 and +dx/2, as x, y
        np.testing.assert_array_equal(fr["x_m"], np.concatenate([x2, x2]))
        self.assertEqual(fr["body"].shape, (2 * x2.shape[0],))
        self.assertLess(float(np.max(fr["von_mises_Pa"])), 1e12)  # no particle of an outer layer
        self.assertFalse(plot_runs.read_frame(Run(self.paths[1]), 0)["slice_3d"])  # a 2-D file is as before
        self.assertEqual(plot_runs.slice_note(fr), " (3D: middle slice |z| < dx)")

    def test_figure_of_a_3d_and_2d_runs_says_slice(self):
        png = os.path.join(self.dir, "mixed.png")
        title = plot_runs.figure([Run(p) for p in self.paths], png, 10.0)
        self.assertIn("3D runs drawn as their middle slice |z| < dx", title)
        self.assertGreater(os.path.getsize(png), 20000)
        # the colour scale comes from the slice: the outer layers' 1e12 Pa would flatten it
        r = Run(self.paths[0])
        self.assertLess(plot_runs.vm_scale([plot_runs.read_frame(r, len(r.frames) - 1)]), 1e6)
        title2d = plot_runs.figure([Run(p) for p in self.paths[1:]], os.path.join(self.dir, "two_d.png"), 10.0)
        self.assertNotIn("3D", title2d)
        # the command line (PNG and GIF) on the directory with the 3-D file
        self.assertEqual(plot_runs.main([self.dir, "--gif", "--fps", "2"]), 0)
        self.assertGreater(os.path.getsize(os.path.join(self.dir, "orthogonal_comparison.png")), 20000)


if __name__ == "__main__":
    unittest.main()
