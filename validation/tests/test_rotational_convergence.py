#!/usr/bin/python3
"""validation/rotational_convergence.py on known answers: the solid-column top under a detached chip, the
depth fit of an exactly linear force, and the groove of a lattice cut exactly along the tip circle.
Run:  /usr/bin/python3 -m unittest discover -s validation/tests -p 'test_rotational_convergence.py' -v
"""
import math
import os
import sys
import unittest

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))  # validation/
import rotational_convergence as rc  # noqa: E402

R, A = 10e-3, 0.2e-3
PHI_E = math.acos((R - A) / R)


class RotationalConvergenceTest(unittest.TestCase):
    def test_column_top_below_the_cap_ignores_the_chip_and_voids(self):
        dx = 1e-5
        ys = -(np.arange(20) + 0.5) * dx  # a column of 20 particles, top centre at -dx/2
        ys = np.delete(ys, [3, 4, 5])  # a void 3 particles high under the surface
        chip = np.array([4.5, 5.5]) * dx  # the chip, above the cap
        xy = np.column_stack([np.zeros(ys.size + 2), np.concatenate([ys, chip])])
        self.assertAlmostEqual(rc.surface_tops(xy, dx, np.array([0.0]), 3 * dx)[0], -0.5 * dx, delta=1e-18)
        self.assertTrue(np.isnan(rc.surface_tops(xy, dx, np.array([5 * dx]), 3 * dx)[0]))

    def test_depth_fit_of_a_linear_force(self):
        # Fc = k (h + d) with k = 7e4 N/m and d = 3 um: the fit returns k, b = k d and d to round-off
        phi = np.linspace(-PHI_E, PHI_E, 2001)
        f = 7e4 * (rc.nominal_depth(phi, R, A) + 3e-6)
        k, b, d = rc.depth_fit(phi, f, R, A, PHI_E)
        self.assertAlmostEqual(k / 7e4, 1.0, places=9)
        self.assertAlmostEqual(d / 3e-6, 1.0, places=6)
        self.assertAlmostEqual(b, 7e4 * 3e-6, places=9)

    def test_order_one_fit_returns_the_known_line(self):
        rows = [{"dx_m": A / n, "v": 9.2 * (1 + 1.5 / n)} for n in (5, 7, 10, 14)]
        o = rc.order_one_fit(rows, lambda r: r["v"], A)
        self.assertAlmostEqual(o["F_inf"], 9.2, places=10)
        self.assertAlmostEqual(o["c"], 1.5, places=10)
        self.assertLess(o["max_residual"], 1e-12)
        self.assertIsNone(rc.order_one_fit(rows[:2], lambda r: r["v"], A))

    def test_window_means_nest(self):
        phi = np.linspace(-PHI_E, PHI_E, 4001)
        m = rc.window_means(phi, np.abs(phi) / PHI_E, PHI_E)
        # mean of |phi|/phi_e over a window [lo, hi] on one side of 0 is (lo + hi) / 2 in magnitude, over a
        # symmetric one hi / 2 (to the sampling)
        for lo, hi in rc.WINDOWS:
            want = hi / 2 if lo == -hi else abs(lo + hi) / 2
            self.assertAlmostEqual(m[(lo, hi)], want, delta=2e-3)

    def test_groove_of_a_lattice_cut_along_the_tip_circle(self):
        # the particles whose centres lie below the tip circle remain (a cell more than half below it): the mean groove - tip error is the
        # lattice's, |e| < 0.1 dx over the middle half (the fractional parts of the depth are spread over a cell)
        dx = A / 10
        xs = (np.arange(-120, 120) + 0.5) * dx
        ys = -(np.arange(40) + 0.5) * dx
        X, Y = np.meshgrid(xs, ys)
        keep = Y.ravel() < -rc.tip_depth_at_x(X.ravel(), R, A)
        xy = np.column_stack([X.ravel()[keep], Y.ravel()[keep]])
        x_e = R * math.sin(PHI_E)
        cols = xs[np.abs(xs) <= 0.5 * x_e]
        D = rc.tip_depth_at_x(cols, R, A)
        e = -(rc.surface_tops(xy, dx, cols, -D + rc.CAP_DX * dx) + 0.5 * dx) - D
        self.assertLess(abs(float(np.mean(e))), 0.1 * dx)
        self.assertLessEqual(float(np.max(np.abs(e))), 0.5 * dx + 1e-15)


if __name__ == "__main__":
    unittest.main()
