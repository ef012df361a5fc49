"""validation/precision_compare.py on a synthetic study (issue 35): the pairing of double and mixed jobs,
the difference and its half-width, the verdict, and the check against the driver's window mean."""
import json
import os
import sys
import tempfile
import unittest

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
import precision_compare  # noqa: E402


def write_job(root, model, prec, res, fc, ff, noise, seed, cpu, driver_fc=None, steady="yes"):
    """A completed job whose force is fc + AR(1) noise over 400 samples of a 0.3 ms run (window 0.15-0.3 ms)."""
    d = os.path.join(root, "orthogonal", model, prec, "r%03d" % res)
    os.makedirs(d)
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 3e-4, 401)
    e = np.zeros(t.size)
    for k in range(1, t.size):  # AR(1), a correlation of 0.8 per sample
        e[k] = 0.8 * e[k - 1] + noise * rng.standard_normal()
    fcs, ffs = fc + e, ff + 0.5 * e
    m = (t >= 1.5e-4 - 1e-15) & (t <= 3e-4 + 1e-15)
    with h5py.File(os.path.join(d, "run.h5"), "w") as h:
        h["force/t_s"] = t
        h["force/Fc_N"] = fcs
        h["force/Ff_N"] = ffs
    attrs = {"steady_window_start_s": 1.5e-4, "steady_window_end_s": 3e-4,
             "Fc_mean_N": float(np.mean(fcs[m])) if driver_fc is None else driver_fc, "Ff_mean_N": float(np.mean(ffs[m])),
             "chip_thickness_m": 6e-4, "contact_length_m": 1e-3, "energy_error": 1e-5, "steady": steady}
    with open(os.path.join(d, "result.json"), "w") as f:
        json.dump({"status": "completed", "attrs": attrs, "cpu_s": cpu}, f)


class PrecisionCompare(unittest.TestCase):
    def test_pairs_differences_and_verdicts(self):
        with tempfile.TemporaryDirectory() as root:
            # FE CF = 0.17: mixed 0.1 N above double with noise 2 N (not resolved); FE CF = 0: 50 N above (resolved)
            write_job(root, "fem0.17", "double", 10, 880.0, -80.0, 2.0, 1, 90.0)
            write_job(root, "fem0.17", "mixed", 10, 880.1, -80.0, 2.0, 2, 150.0)
            write_job(root, "fem0", "double", 10, 740.0, -200.0, 2.0, 3, 90.0)
            write_job(root, "fem0", "mixed", 10, 790.0, -200.0, 2.0, 4, 150.0)
            write_job(root, "sph", "double", 10, 1280.0, -200.0, 2.0, 5, 80.0)  # no partner: no row
            found = precision_compare.jobs(root)
            rows, n_pairs, n_resolved, worst = precision_compare.table(found)
            self.assertEqual(n_pairs, 2)
            body = "\n".join(rows)
            fem017 = [r for r in rows if "FE CF = 0.17" in r][0]
            fem0 = [r for r in rows if "FE CF = 0 |" in r][0]
            self.assertIn("not resolved", fem017)
            self.assertIn("**resolved**", fem0)
            self.assertEqual(n_resolved, 1)  # Fc of FE CF = 0; its Ff differs by noise only
            self.assertNotIn("SPH.NO.F", body)
            self.assertIn("(0.60)", fem0)  # CPU ratio double / mixed
            # worst |dFc| / Fc: about 50 / 740 (the noise moves the means by well under 1 N)
            self.assertAlmostEqual(worst, 50.0 / 740.0, delta=0.005)
            # the difference's half-width is the root sum of squares of the two runs' half-widths
            d, m = found[("orthogonal", "fem0", 10)]["double"], found[("orthogonal", "fem0", 10)]["mixed"]
            h = (d["Fc"].ci95 ** 2 + m["Fc"].ci95 ** 2) ** 0.5
            self.assertIn("± %.1f" % h, fem0)

    def test_windows_not_steady(self):
        # a difference of means on a window the driver found not steady is flagged; such a run is never the
        # cheapest within a tolerance, however close and cheap it is (here mixed r10 is on the reference exactly)
        with tempfile.TemporaryDirectory() as root:
            for res, fc in ((10, 760.0), (14, 730.0), (20, 700.0)):
                write_job(root, "fem0", "double", res, fc, -200.0, 0.5, res, 10.0 * res)
            write_job(root, "fem0", "mixed", 10, 700.0, -200.0, 0.5, 99, 50.0, steady="no")
            found = precision_compare.jobs(root)
            rows, _, _, _ = precision_compare.table(found)
            r10 = [r for r in rows if "orthogonal r10" in r][0]
            self.assertIn("(a window not steady)", r10)
            pareto = "\n".join(precision_compare.pareto(found))
            self.assertIn("r10 mixed‡", pareto)
            self.assertIn("not steady: r10 mixed", pareto)
            # within 5 % of the finest (700 N): r14 double (4.4 %), not the cheaper r10 mixed on its unsteady window
            self.assertIn("| r14 double (140 s); not steady: r10 mixed (50 s) |", pareto)

    def test_refuses_a_window_mean_unlike_the_drivers(self):
        with tempfile.TemporaryDirectory() as root:
            write_job(root, "fem0", "double", 10, 740.0, -200.0, 2.0, 3, 90.0, driver_fc=741.0)
            with self.assertRaises(SystemExit):
                precision_compare.jobs(root)


if __name__ == "__main__":
    unittest.main()
