"""validation/width_compare.py on synthetic run files: the pairing of 3D runs with their 2D run, the ratio
and its interval, and the 5 % verdicts (issue 33)."""
import math
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
import h5py  # noqa: E402

import width_compare as wc  # noqa: E402


def write_run(path, dimension, fc, hc, width_mm, steady="yes", tool="fem", cf=0.17, ff=-20.0, hf=1.0):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with h5py.File(path, "w") as f:
        a = f.attrs
        a["status"], a["scene"], a["tool"], a["cf"], a["resolution"] = "completed", "orthogonal", tool, cf, 4
        a["dimension"], a["width_mm"], a["feed_mm"], a["steady"] = dimension, width_mm, 0.4, steady
        a["Fc_mean_N_per_mm"], a["Ff_mean_N_per_mm"] = fc, ff
        if math.isfinite(hc):
            a["Fc_ci95_N_per_mm"] = hc
        a["Ff_ci95_N_per_mm"] = hf
        a["n_particles"], a["n_steps"], a["wall_s"] = 1000, 100, 1.0
        if dimension == 3:
            a["side_flow_m"] = 1e-5


class WidthCompare(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="cc_width_")
        write_run(os.path.join(self.dir, "d2", "run.h5"), 2, 100.0, 2.0, 4.0)
        # ratio 1.01 +- 1.01 sqrt(0.005^2/1.01^2... ) ~ 0.022: [0.988, 1.032] inside 5 %: holds
        write_run(os.path.join(self.dir, "w1", "run.h5"), 3, 101.0, 0.5, 0.4)
        # 1.03 +- 0.022: [1.008, 1.052] straddles 1.05: not resolved
        write_run(os.path.join(self.dir, "w2", "run.h5"), 3, 103.0, 1.0, 0.8)
        # 0.80 +- 0.018: outside: does not hold
        write_run(os.path.join(self.dir, "w4", "run.h5"), 3, 80.0, 1.0, 1.6)
        # no interval of the 3D run; and a window not steady
        write_run(os.path.join(self.dir, "w8", "run.h5"), 3, 100.5, math.nan, 3.2)
        write_run(os.path.join(self.dir, "w16", "run.h5"), 3, 100.5, 0.5, 6.4, steady="no")
        # another model without a 2D run: left out
        write_run(os.path.join(self.dir, "sph", "run.h5"), 3, 300.0, 1.0, 0.4, tool="sph")

    def test_pairs_ratios_and_verdicts(self):
        ps = wc.pairs(wc.read_runs([self.dir]))
        got = {round(p["w_over_f"]): p for p in ps}
        self.assertEqual(sorted(got), [1, 2, 4, 8, 16])  # the SPH.NO.F run has no 2D partner
        self.assertAlmostEqual(got[1]["rc"], 1.01, places=12)
        self.assertAlmostEqual(got[1]["hc"], 1.01 * math.hypot(0.5 / 101.0, 2.0 / 100.0), places=12)
        self.assertEqual(got[1]["verdict"], "holds")
        self.assertEqual(got[2]["verdict"], "not resolved")
        self.assertEqual(got[4]["verdict"], "does not hold")
        self.assertEqual(got[8]["verdict"], "no interval")
        self.assertEqual(got[16]["verdict"], "window not steady")

    def test_command_writes_table_and_figure(self):
        table, fig = os.path.join(self.dir, "t.md"), os.path.join(self.dir, "f.png")
        p = subprocess.run([sys.executable, os.path.join(HERE, "..", "width_compare.py"), self.dir, "--table", table,
                            "--figure", fig], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertIn("does not hold", open(table).read())
        self.assertGreater(os.path.getsize(fig), 1000)


class Spread(unittest.TestCase):
    """The share of the workpiece beyond the slab's faces (|z| > b/2 + 2 dx) in the last frame."""

    def test_counts_workpiece_particles_beyond_two_dx(self):
        import numpy as np
        d = tempfile.mkdtemp(prefix="cc_width_spread_")
        path = os.path.join(d, "d3", "run.h5")
        write_run(path, 3, 100.0, 1.0, 0.4)  # b = 0.4 mm: faces at |z| = 0.2 mm
        dx = 0.1e-3
        # workpiece: 2 inside, 1 at 1.5 dx beyond (not counted), 2 at 2.5 dx beyond (one each side); a tool
        # particle far outside is not workpiece
        z = np.array([0.0, 0.19e-3, 0.2e-3 + 1.5 * dx, 0.2e-3 + 2.5 * dx, -0.2e-3 - 2.5 * dx, 1e-3])
        body = np.array([0, 0, 0, 0, 0, 1])
        with h5py.File(path, "a") as h:
            h.attrs["dx_m"] = dx
            g = h.create_group("frames/0000")
            g["x_m"] = np.stack([np.zeros_like(z), np.zeros_like(z), z], axis=1)
            g["body"] = body
        (a,) = [r for r in wc.read_runs([d])]
        self.assertAlmostEqual(wc.spread_share(a), 2.0 / 5.0, places=12)
        # a run without frames: no value
        write_run(os.path.join(d, "bare", "run.h5"), 3, 100.0, 1.0, 0.4)
        bare = [r for r in wc.read_runs([os.path.join(d, "bare")])][0]
        self.assertTrue(math.isnan(wc.spread_share(bare)))


class EdgeFit(unittest.TestCase):
    """Fc(b) = A + B / b over the free slabs: exact data give A, B and b5 = -B / (0.05 A) back."""

    def test_exact_data_and_what_is_left_out(self):
        d = tempfile.mkdtemp(prefix="cc_width_fit_")
        write_run(os.path.join(d, "d2", "run.h5"), 2, 250.0, 2.0, 4.0)
        for b in (0.4, 0.8, 1.6):
            write_run(os.path.join(d, "w%g" % b, "run.h5"), 3, 200.0 - 10.0 / b, 1.0 + b, b)
        # a slab whose window is not steady: left out (its value would pull A off)
        write_run(os.path.join(d, "w3.2", "run.h5"), 3, 150.0, 1.0, 3.2, steady="no")
        (f,) = wc.edge_fit(wc.pairs(wc.read_runs([d])))
        self.assertEqual(f["n"], 3)
        self.assertAlmostEqual(f["A"], 200.0, places=9)
        self.assertAlmostEqual(f["B"], -10.0, places=9)
        self.assertAlmostEqual(f["b5"], 1.0, places=9)  # 10 / (0.05 * 200)
        self.assertAlmostEqual(f["A_over_2d"], 0.8, places=12)
        self.assertLess(f["chi2"], 1e-12)
        self.assertGreater(f["hb5"], 0.0)
        # two free slabs are not enough for a fit with a residual
        os.remove(os.path.join(d, "w1.6", "run.h5"))
        self.assertEqual(wc.edge_fit(wc.pairs(wc.read_runs([d]))), [])


class History(unittest.TestCase):
    """--history: the binned force series per unit width of a pair and their ratio."""

    def test_bins_are_per_unit_width_means_and_ratios(self):
        import numpy as np
        d = tempfile.mkdtemp(prefix="cc_width_hist_")
        t = np.arange(1, 101) * 1e-6  # samples at 1..100 us
        f2 = 100.0 + t * 1e6  # per mm: 2D width 4 mm, so Fc_N = 4 f2
        f3 = np.where(t <= 50e-6, f2, 0.8 * f2)  # the 3D run (0.5 mm) parts from 2D after 50 us
        for sub, dim, w, f in (("d2", 2, 4.0, 4.0 * f2), ("d3", 3, 0.5, 0.5 * f3)):
            path = os.path.join(d, sub, "run.h5")
            write_run(path, dim, 100.0, 1.0, w)
            with h5py.File(path, "a") as h:
                h["force/t_s"], h["force/Fc_N"] = t, f
        (p,) = wc.pairs(wc.read_runs([d]))
        bins = wc.history(p, 25e-6)
        self.assertEqual(len(bins), 4)
        # bin 2 (25, 50] us: samples 26..50, per-mm mean 100 + 38 = 138, identical runs
        t0, t1, v2, v3, r = bins[1]
        self.assertAlmostEqual(t0, 25e-6, places=15)
        self.assertAlmostEqual(v2, 138.0, places=9)
        self.assertAlmostEqual(r, 1.0, places=12)
        # bin 3 (50, 75] us: the 3D run at 0.8 of 2D (a wrong width divisor would give 0.1 or 6.4)
        self.assertAlmostEqual(bins[2][4], 0.8, places=12)
        out = subprocess.run([sys.executable, os.path.join(HERE, "..", "width_compare.py"), d, "--history", "25"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.assertEqual(out.returncode, 0, out.stderr)
        self.assertIn("| 50-75 |", out.stdout)
        bad = subprocess.run([sys.executable, os.path.join(HERE, "..", "width_compare.py"), d, "--history", "0"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.assertNotEqual(bad.returncode, 0)
        self.assertIn("--history", bad.stderr)


if __name__ == "__main__":
    unittest.main()
