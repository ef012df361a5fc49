#!/usr/bin/python3
"""Unit tests of the equivalent-CF arithmetic (validation/equivalent_cf.py) on known answers: linear FE
curves, whose crossing and confidence interval are known in closed form.
Run:  /usr/bin/python3 -m unittest discover -s validation/tests -p 'test_equivalent_cf.py' -v
"""
import json
import os
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))  # validation/
import equivalent_cf as eq  # noqa: E402
import synth  # noqa: E402

CFS = [0.0, 0.1, 0.17, 0.3, 0.5]


class EquivalentCfTest(unittest.TestCase):
    def test_linear_curve_crossing_and_interval(self):
        # Fc = 700 + 800 CF [N]; target 940 -> CF 0.3; u = hypot(6, 8) = 10 N -> CF 0.3 -+ 10/800
        vals = [700 + 800 * c for c in CFS]
        r = eq.equivalent_cf(CFS, vals, 940.0, cis=[6.0] * 5, target_ci=8.0)
        self.assertAlmostEqual(r["cf"], 0.3, places=12)
        self.assertFalse(r["several"])
        # the interval is found on a grid of 0.5/2000 = 2.5e-4 in CF
        self.assertAlmostEqual(r["lo"], 0.3 - 10 / 800, delta=2.6e-4)
        self.assertAlmostEqual(r["hi"], 0.3 + 10 / 800, delta=2.6e-4)

    def test_decreasing_curve_and_unsorted_input(self):
        # Ff = -200 + 600 CF, given in another order; target 0 -> CF 1/3
        order = [3, 0, 4, 1, 2]
        r = eq.equivalent_cf([CFS[k] for k in order], [-200 + 600 * CFS[k] for k in order], 0.0)
        self.assertAlmostEqual(r["cf"], 1 / 3, places=12)
        self.assertIsNone(r["lo"])  # no CIs given: no interval

    def test_out_of_range_says_which_side(self):
        vals = [700 + 800 * c for c in CFS]
        self.assertEqual(eq.equivalent_cf(CFS, vals, 1200.0)["side"], "above")
        self.assertIsNone(eq.equivalent_cf(CFS, vals, 1200.0)["cf"])
        self.assertEqual(eq.equivalent_cf(CFS, vals, 650.0)["side"], "below")

    def test_non_monotonic_curve_reports_several_crossings(self):
        vals = [0.40, 0.50, 0.55, 0.45, 0.30]  # chip thickness rising then falling [mm]
        r = eq.equivalent_cf(CFS, vals, 0.48)
        self.assertTrue(r["several"])
        self.assertAlmostEqual(r["cf"], 0.08, places=12)  # lowest crossing

    def test_verdict_threshold(self):
        self.assertEqual(eq.verdict([0.30, 0.32, 0.35])[0], "equivalent")       # spread 0.05
        self.assertEqual(eq.verdict([0.30, 0.32, 0.3501])[0], "not equivalent")
        self.assertEqual(eq.verdict([0.30, None, 0.31])[0], "not equivalent")


class EquivalentCfScriptTest(unittest.TestCase):
    def test_synthetic_runs_end_to_end(self):
        # synthetic runs (validation/synth.py, known answers): FE Fc 600 N at CF 0 and 720 N at CF 0.17, SPH.NO.F
        # 620 N -> CF(Fc) = 0.17 * 20 / 120; Ff and chip thickness are not in these files -> not equivalent
        with tempfile.TemporaryDirectory() as d:
            synth.write_orthogonal(d, resolution=6)
            out, js = os.path.join(d, "r.md"), os.path.join(d, "r.json")
            self.assertEqual(eq.main(["--from", d, "--out", out, "--json", js]), 0)
            text = open(out).read()
            self.assertIn("## Resolution 6", text)
            res = json.load(open(js))
            self.assertEqual(len(res), 1)
            sph = res[0]["sph"][0]
            fc = sph["per_quantity"]["Fc"]
            # the synthetic means are window means of a noisy rise: within 1 % of F_inf -> CF within 0.012
            self.assertAlmostEqual(float(fc["cf"]), 0.17 * 20 / 120, delta=0.012)
            self.assertEqual(sph["verdict"], "not equivalent")


if __name__ == "__main__":
    unittest.main()
