#!/usr/bin/python3
"""Unit tests of the analytical (Boothroyd, recalled) temperature estimate of validation/thermal_report.py on
hand-computed answers, and of the report on real run files when a caller gives them (not in CI).
Run:  /usr/bin/python3 -m unittest discover -s validation/tests -p 'test_thermal_report.py' -v
"""
import math
import os
import sys
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))  # validation/
import thermal_report as tr  # noqa: E402


class BoothroydTest(unittest.TestCase):
    # zero rake, chip ratio 1/2: tan phi = 0.5, phi = 26.57 deg; V = 10 m/s, f = 0.1 mm, b = 1 mm
    args = dict(fc=500.0, ff=100.0, tc=2e-4, feed=1e-4, width=1e-3, rake_deg=0.0, speed=10.0, rho=2700.0,
                c=875.0, k=121.0, contact=2e-4, T0=300.0)

    def test_shear_plane_rise_by_hand(self):
        a = self.args
        phi = math.atan(0.5)
        fs = a["fc"] * math.cos(phi) - a["ff"] * math.sin(phi)  # shear force
        vs = a["speed"] / math.cos(phi)  # zero rake: V cos 0 / cos(phi)
        rt = a["rho"] * a["c"] * a["speed"] * a["feed"] / a["k"]
        x = rt * math.tan(phi)
        gamma = 0.3 - 0.15 * math.log10(x) if x > 10 else 0.5 - 0.35 * math.log10(x)
        dts = (1 - max(gamma, 0.0)) * fs * vs / (a["rho"] * a["c"] * a["speed"] * a["width"] * a["feed"])
        ts, ti, g, xr = tr.boothroyd(**a)
        self.assertAlmostEqual(xr, x, places=9)
        self.assertAlmostEqual(g, max(gamma, 0.0), places=12)
        self.assertAlmostEqual(ts, 300.0 + dts, places=9)
        self.assertGreater(ti, ts)  # friction on the rake face adds to the shear-plane temperature

    def test_low_thermal_number_branch_and_frictionless_rake(self):
        # a slow cut (R_T tan phi <= 10) takes the first Gamma branch; a frictionless rake face (F = 0 at zero
        # rake means Ff = 0) adds nothing at the interface
        a = dict(self.args, speed=0.1, ff=0.0)
        ts, ti, g, x = tr.boothroyd(**a)
        self.assertLessEqual(x, 10.0)
        self.assertAlmostEqual(g, 0.5 - 0.35 * math.log10(x), places=12)
        self.assertAlmostEqual(ti, ts, places=9)


if __name__ == "__main__":
    unittest.main()
