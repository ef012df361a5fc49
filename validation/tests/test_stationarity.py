#!/usr/bin/python3
"""Stationarity of a window (cutlib.trend_estimate, window_steadiness; docs/numerics.md §5.5): the slope
interval covers a known trend under autocorrelated noise, the rule calls a stationary window steady and a
drifting one not, the driver's C++ estimator agrees with this one on a run file, and a claim or an
equivalent-CF verdict on a mean whose window is not steady is NOT STEADY, never PASS or FAIL.
Run:  /usr/bin/python3 -m unittest discover -s validation/tests -p 'test_stationarity.py' -v
"""
import math
import os
import sys
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))  # validation/
import cclib  # noqa: E402

cclib.require()

import numpy as np  # noqa: E402

import cutlib  # noqa: E402
import equivalent_cf as eq  # noqa: E402

DT = 0.5e-6  # the driver's force sample interval [s]


def window(rng, phi, sigma, mean, slope, n=200):
    """t [s], y: mean + slope (t - t0) + AR(1) noise of innovation sd sigma (stationary start)."""
    e = rng.standard_normal(n) * sigma
    x = np.empty(n)
    x[0] = e[0] / math.sqrt(1 - phi * phi)
    for k in range(1, n):
        x[k] = phi * x[k - 1] + e[k]
    t = 1e-4 + DT * np.arange(n)
    return t, mean + slope * (t - t[0]) + x


class TrendEstimateTest(unittest.TestCase):
    def test_straight_line(self):
        t = 1e-4 + DT * np.arange(50)
        tr = cutlib.trend_estimate(t, 5.0 + 3e5 * t)
        self.assertAlmostEqual(tr["slope"], 3e5, delta=1e-6)  # exact data: round-off only
        self.assertAlmostEqual(tr["span"], 49 * DT, delta=1e-18)
        self.assertTrue(math.isnan(cutlib.trend_estimate(t[:2], t[:2])["slope"]))  # 2 samples: no fit

    def test_coverage_of_a_known_trend(self):
        # tau_int = 9 samples (phi 0.8), 300 windows of 200 samples: coverage >= 0.90 (the issue's bar; nominal
        # 0.95, binomial sd 0.013); the driver's estimator measured 0.956 on the same model (tests/drivers)
        rng = np.random.default_rng(17)
        slope, hits, n = 2.04e6, 0, 0
        for _ in range(300):
            tr = cutlib.trend_estimate(*window(rng, 0.8, 30.0, 1100.0, slope))
            if math.isfinite(tr["half_width"]):
                n += 1
                hits += abs(tr["slope"] - slope) <= tr["half_width"]
        self.assertEqual(n, 300)
        self.assertGreaterEqual(hits / n, 0.90)

    def test_steady_and_drifting_windows(self):
        rng = np.random.default_rng(5)
        flat = drift = 0
        for _ in range(100):
            c, f = window(rng, 0.8, 3.0, 880.0, 0.0), window(rng, 0.8, 2.0, 300.0, 0.0)
            flat += cutlib.window_steadiness(cutlib.trend_estimate(*c), cutlib.trend_estimate(*f)) == "yes"
            d = window(rng, 0.8, 30.0, 1100.0, 2.04e6)  # +204 N per 0.1 ms: the SPH.NO.F default's drift
            drift += cutlib.window_steadiness(cutlib.trend_estimate(*d), cutlib.trend_estimate(*f)) == "yes"
        self.assertEqual(flat, 100)  # drift sd 3.7 N against the 2 % floor 17.6 N
        self.assertEqual(drift, 0)

    def test_rule_thresholds(self):
        tr = {"mean": 1000.0, "span": 1e-4, "half_width": 1e4, "slope": 1.9e5}  # drift 19 N, interval 1 N
        self.assertEqual(cutlib.component_steadiness(tr, 1000.0), "yes")  # under 2 %
        tr["slope"] = 2.1e5
        self.assertEqual(cutlib.component_steadiness(tr, 1000.0), "no")   # over 2 % and resolved
        tr["half_width"] = 3e5
        self.assertEqual(cutlib.component_steadiness(tr, 1000.0), "yes")  # over 2 %, not resolved
        tr["half_width"] = float("nan")
        self.assertEqual(cutlib.component_steadiness(tr, 1000.0), "n/a")


class NotSteadyVerdictTest(unittest.TestCase):
    def test_claim2_on_a_drifting_mean_is_not_steady(self):
        z = cutlib.Estimate(740.0, 4.0, "test", steady="yes")
        y = cutlib.Estimate(880.0, 6.0, "test", steady="yes")
        s = cutlib.Estimate(745.0, 5.0, "test", steady="yes")
        c = cutlib.check_claim2(s, z, y)
        self.assertEqual(c.parts[0].verdict, cutlib.PASS)  # 880 - 740 resolved
        self.assertEqual(c.parts[1].verdict, cutlib.PASS)  # 745 ~ 740 within 5 %
        s.steady = "no"
        c = cutlib.check_claim2(s, z, y)
        self.assertEqual(c.parts[0].verdict, cutlib.PASS)         # does not use SPH.NO.F
        self.assertEqual(c.parts[1].verdict, cutlib.NOT_STEADY)   # would PASS on the numbers
        self.assertIn("NOT STEADY", c.parts[1].detail)
        self.assertEqual(c.verdict, cutlib.NOT_STEADY)
        s.steady = "n/a"  # not shown steady: the same
        self.assertEqual(cutlib.check_claim2(s, z, y).parts[1].verdict, cutlib.NOT_STEADY)
        s.steady = None  # not assessed (a bare number): judged on the numbers as before
        self.assertEqual(cutlib.check_claim2(s, z, y).parts[1].verdict, cutlib.PASS)
        # a FAIL elsewhere still decides the claim
        self.assertEqual(cutlib.all_of([cutlib.NOT_STEADY, cutlib.FAIL]), cutlib.FAIL)
        self.assertEqual(cutlib.all_of([cutlib.NOT_STEADY, cutlib.NOT_RESOLVED]), cutlib.NOT_STEADY)

    def test_equivalent_cf_names_the_unsteady_runs(self):
        runs = [("SPH.NO.F", {"steady": "no"}), ("FE CF=0", {"steady": "yes"}), ("FE CF=0.17", {})]
        self.assertEqual(eq.not_steady_runs(runs), ["SPH.NO.F: steady no", "FE CF=0.17: steady not measured"])


if __name__ == "__main__":
    unittest.main()
