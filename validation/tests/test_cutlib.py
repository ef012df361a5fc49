#!/usr/bin/python3
"""Unit tests of the validation arithmetic on synthetic data with known answers, plus synthetic-HDF5
end-to-end runs of the scripts.  Run:  /usr/bin/python3 -m unittest discover -s validation/tests -v
"""
import math
import os
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))  # validation/
import cclib  # noqa: E402

cclib.require()

import numpy as np  # noqa: E402

import cutlib  # noqa: E402
import h5io  # noqa: E402
import refdata  # noqa: E402
import synth  # noqa: E402

VALIDATION = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

PY = "/usr/bin/python3"
ENV = dict(os.environ, MPLBACKEND="Agg")


def script(name, *args):
    p = subprocess.run([PY, os.path.join(VALIDATION, name)] + list(args), capture_output=True, text=True, env=ENV,
                       timeout=300)
    return p.returncode, p.stdout + p.stderr


class WindowTest(unittest.TestCase):
    def test_window_mean_std_known(self):
        i = np.arange(201)
        t = i * 1e-6
        f = np.where(i < 100, 0.0, 500.0) + np.where(i % 2 == 0, 50.0, -50.0)
        w = cutlib.steady_window(t, (0.1e-3, 0.2e-3))
        self.assertFalse(w.fallback)
        self.assertAlmostEqual(w.t0, 0.1e-3)
        s = cutlib.window_stats(t, f, w)
        self.assertEqual(s["n"], 101)
        self.assertAlmostEqual(s["mean"], 500.0, delta=0.5)  # 51 +50 and 50 -50 samples
        self.assertAlmostEqual(s["std"], 50.0, delta=0.1)

    def test_entry_time_raises_start(self):
        # 3 feeds of 0.4 mm at 13.33 m/s = 0.09 ms < 0.1 ms: unchanged; at 5 m/s = 0.24 ms: raised
        self.assertAlmostEqual(cutlib.entry_time(0.4e-3, 800 / 60.0), 0.09e-3, places=9)
        t = np.linspace(0, 0.4e-3, 401)
        w = cutlib.steady_window(t, (0.1e-3, 0.4e-3), 0.4e-3, 5.0)
        self.assertAlmostEqual(w.t0, 0.24e-3)
        self.assertIn("entry", w.note)

    def test_short_run_falls_back_and_says_so(self):
        t = np.linspace(0, 0.02e-3, 21)
        w = cutlib.steady_window(t)
        self.assertTrue(w.fallback)
        self.assertAlmostEqual(w.t0, 0.01e-3)
        self.assertIn("NOT excluded", w.note)

    def test_bad_window(self):
        with self.assertRaises(ValueError):
            cutlib.steady_window(np.linspace(0, 1, 5), (0.2, 0.1))
        with self.assertRaises(ValueError):
            cutlib.window_stats([0, 1], [1, 2, 3], (0, 1))


class FitTest(unittest.TestCase):
    def test_saturating_exp_recovers_parameters(self):
        # F_inf 650 N, tau 0.02 ms, oscillation +-10 % and 8 % noise: F_inf within 1 %, tau within 10 %
        rng = np.random.default_rng(1)
        t = np.arange(0, 0.2e-3, 0.5e-6)
        f = 650 * -np.expm1(-t / 0.02e-3) * (1 + 0.1 * np.sin(2 * math.pi * t / 0.011e-3))
        f += rng.normal(0, 52, t.size)
        fit = cutlib.fit_saturating_exp(t, f, t0=0.0)
        self.assertAlmostEqual(fit["F_inf"], 650, delta=6.5)
        self.assertAlmostEqual(fit["tau"], 0.02e-3, delta=0.002e-3)
        self.assertFalse(fit["at_bound"])

    def test_saturating_exp_exact_and_delayed_contact(self):
        t = np.linspace(0, 0.2e-3, 401)
        f = np.where(t > 0.03e-3, 400 * -np.expm1(-(t - 0.03e-3) / 0.015e-3), 0.0)
        fit = cutlib.fit_saturating_exp(t, f)  # t0 found from the first non-zero sample
        self.assertAlmostEqual(fit["t0"], 0.03e-3, delta=1e-9)
        self.assertAlmostEqual(fit["F_inf"], 400, delta=0.4)
        self.assertAlmostEqual(fit["tau"], 0.015e-3, delta=0.015e-3 * 1e-3)
        self.assertTrue(np.allclose(cutlib.eval_saturating_exp(fit, t), f, atol=0.5))

    def test_polynomial_and_quadratic_peak(self):
        # Fx = 30 - 2e9 (t - 0.12 ms)^2 on [0.02, 0.22] ms with 5 % noise: peak within 2 % of time and value
        rng = np.random.default_rng(2)
        t = np.linspace(0.02e-3, 0.22e-3, 400)
        f = 30 - 2e9 * (t - 0.12e-3) ** 2 + rng.normal(0, 1.5, t.size)
        fit = cutlib.fit_polynomial(t, f, 2)
        a, b, c = fit["coef"]
        self.assertAlmostEqual(a / -2e9, 1.0, delta=0.05)
        pk = cutlib.quadratic_peak(fit)
        self.assertFalse(pk["at_boundary"])
        self.assertAlmostEqual(pk["t_peak"], 0.12e-3, delta=0.0024e-3)
        self.assertAlmostEqual(pk["F_peak"], 30, delta=0.6)
        self.assertTrue(np.allclose(np.polyval(fit["coef"], t), cutlib.eval_polynomial(fit, t), rtol=1e-6, atol=1e-6))

    def test_quadratic_peak_at_boundary(self):
        t = np.linspace(0, 1, 50)
        fit = cutlib.fit_polynomial(t, 2 * t + 1, 2)
        pk = cutlib.quadratic_peak(fit)
        self.assertTrue(pk["at_boundary"])
        self.assertAlmostEqual(pk["t_peak"], 1.0)

    def test_engagement_window(self):
        i = np.arange(101)
        t = i * 0.01
        f = np.where((i >= 20) & (i <= 70), 10.0, 0.0)
        w = cutlib.engagement_window(t, f)
        self.assertAlmostEqual(w.t0, 0.2)
        self.assertAlmostEqual(w.t1, 0.7)
        with self.assertRaises(ValueError):
            cutlib.engagement_window(t, 0 * t)


class ShearPlaneTest(unittest.TestCase):
    """scenes.md table: Merchant CF=0 596/-188, CF=0.17 708-709/-98; Lee-Shaffer 618/-195, 714/-99 (to 1 N)."""

    def sp(self, mu, model):
        return cutlib.shear_plane_forces(440e6, 4e-3, 0.4e-3, 17.5, mu, model)

    def test_merchant(self):
        m0, m1 = self.sp(0, "merchant"), self.sp(0.17, "merchant")
        self.assertAlmostEqual(m0["Fc_N"], 596, delta=1)
        self.assertAlmostEqual(m0["Ff_N"], -188, delta=1)
        self.assertAlmostEqual(m0["phi_deg"], 53.75, places=2)
        self.assertAlmostEqual(m0["chip_thickness_m"], 0.4e-3, delta=1e-9)  # frictionless Merchant: t_c = t
        self.assertTrue(708 - 1 <= m1["Fc_N"] <= 709 + 1)
        self.assertAlmostEqual(m1["Ff_N"], -98, delta=1)
        self.assertAlmostEqual(m1["chip_thickness_m"], 0.453e-3, delta=0.001e-3)
        # closed form for mu = 0: Fc = 2 tau w t cos(a) / (1 + sin(a))
        a = math.radians(17.5)
        self.assertAlmostEqual(m0["Fc_N"], 2 * 440e6 / math.sqrt(3) * 1.6e-6 * math.cos(a) / (1 + math.sin(a)), places=6)

    def test_lee_shaffer(self):
        l0, l1 = self.sp(0, "lee_shaffer"), self.sp(0.17, "lee-shaffer")
        self.assertAlmostEqual(l0["Fc_N"], 618, delta=1)
        self.assertAlmostEqual(l0["Ff_N"], -195, delta=1)
        self.assertAlmostEqual(l1["Fc_N"], 714, delta=1)
        self.assertAlmostEqual(l1["Ff_N"], -99, delta=1)
        self.assertGreaterEqual(l0["Fc_N"], self.sp(0, "merchant")["Fc_N"])  # Merchant minimises Fc

    def test_band_and_errors(self):
        b = cutlib.analytical_band(440e6, 4e-3, 0.4e-3, 17.5, 0.0)
        self.assertAlmostEqual(b["Fc_plausible"][0], 0.9 * 596.0, delta=1)
        self.assertAlmostEqual(b["Fc_plausible"][1], 1.4 * 596.0, delta=1.5)
        with self.assertRaises(ValueError):
            cutlib.shear_plane_forces(440e6, 4e-3, 0.4e-3, 17.5, 0.0, "ernst")
        with self.assertRaises(ValueError):
            cutlib.shear_plane_forces(-1, 4e-3, 0.4e-3, 17.5, 0.0)

    def test_chip_lab_speed(self):
        self.assertAlmostEqual(cutlib.chip_lab_speed_ratio(self.sp(0, "merchant")), 0.699, delta=0.002)


class ChipMetricsTest(unittest.TestCase):
    def rect(self, length, thick, dx, angle_deg, y0):
        s = np.arange(dx / 2, length, dx)
        q = np.arange(dx / 2, thick, dx)
        S, Q = np.meshgrid(s, q)
        a = math.radians(angle_deg)
        d, n = np.array([math.cos(a), math.sin(a)]), np.array([-math.sin(a), math.cos(a)])
        return np.array([0.0, y0]) + S.ravel()[:, None] * d + Q.ravel()[:, None] * n

    def test_rotated_rectangle_recovered_within_dx(self):
        dx = 0.02e-3
        for ang in (60.0, 72.5, 90.0):
            x = self.rect(1.0e-3, 0.4e-3, dx, ang, 1.0e-3 + 2 * dx)
            m = cutlib.chip_metrics(x, dx, 1.0e-3)
            self.assertAlmostEqual(m["length_m"], 1.0e-3, delta=1.5 * dx, msg=ang)
            self.assertAlmostEqual(m["thickness_m"], 0.4e-3, delta=1.5 * dx, msg=ang)

    def test_surface_height_and_no_chip(self):
        dx = 0.1e-3
        xs, ys = np.meshgrid(np.arange(0, 3e-3, dx), np.arange(0, 1e-3, dx))
        x = np.column_stack([xs.ravel(), ys.ravel()])
        self.assertAlmostEqual(cutlib.surface_height(x, dx), 0.9e-3)
        m = cutlib.chip_metrics(x, dx, 0.9e-3)
        self.assertEqual(m["n"], 0)
        self.assertEqual(m["length_m"], 0.0)


class RakeStandoffTest(unittest.TestCase):
    """rake_standoff on a tool lattice with a chip lattice a known distance off its rake face."""

    def face_lattice(self, rake_deg, dx, length, depth, offset):
        # particles in a strip parallel to the rake face through the origin (sharp tip at the origin);
        # offset < 0: inside the tool (behind the face), offset > 0: in front of it (the chip)
        a = math.radians(rake_deg)
        u, n = np.array([-math.sin(a), math.cos(a)]), np.array([math.cos(a), math.sin(a)])
        s = np.arange(0.0, length, dx)
        q = offset + np.sign(offset or -1.0) * np.arange(0.0, depth, dx)
        S, Q = np.meshgrid(s, q)
        return S.ravel()[:, None] * u + Q.ravel()[:, None] * n

    def test_known_gap_recovered(self):
        dx, rake = 0.04e-3, 17.5
        tool = self.face_lattice(rake, dx, 1.0e-3, 5 * dx, 0.0)
        for gap in (1.0, 2.0, 2.5):
            chip_x = self.face_lattice(rake, dx, 0.8e-3, 6 * dx, gap * dx)
            r = cutlib.rake_standoff(chip_x, tool, dx, rake)
            self.assertAlmostEqual(r["median_dx"], gap, delta=0.02, msg=gap)
            self.assertGreater(r["n_bins"], 5)
            self.assertEqual(r["touching_bins"] > 0, gap <= 1.0 + 1e-9, msg=gap)

    def test_no_chip_in_front(self):
        dx = 0.04e-3
        tool = self.face_lattice(17.5, dx, 1.0e-3, 5 * dx, 0.0)
        far = self.face_lattice(17.5, dx, 0.8e-3, 3 * dx, 20 * dx)
        r = cutlib.rake_standoff(far, tool, dx, 17.5)
        self.assertEqual(r["n_bins"], 0)
        self.assertTrue(math.isnan(r["median_dx"]))


class CornerDropTest(unittest.TestCase):
    def test_rigid_rotation_about_right_end(self):
        dx = 0.1e-3
        xs, ys = np.meshgrid(np.arange(0, 3e-3, dx), np.arange(0, 1e-3, dx))
        x0 = np.column_stack([xs.ravel(), ys.ravel()])
        th = 0.01  # small rotation about (3 mm, 0): the left end drops by ~ 3 mm * th
        c, s = math.cos(th), math.sin(th)
        rel = x0 - np.array([3e-3, 0.0])
        x1 = np.array([3e-3, 0.0]) + rel @ np.array([[c, s], [-s, c]])
        d = cutlib.corner_drop(x0, x1, np.ones(len(x0), bool), dx)
        self.assertLess(d, 0.0)
        self.assertAlmostEqual(d, -3e-3 * th, delta=3 * dx * th + 1e-9)


def chip(L, t):
    return {"length_m": L, "thickness_m": t, "n": 100}


def qfit(f_entry, t_peak, f_peak, t0=0.0, t1=1.0):
    t = np.linspace(t0, t1, 200)
    k = (f_peak - f_entry) / (t_peak - t0) ** 2
    return cutlib.fit_polynomial(t, f_peak - k * (t - t_peak) ** 2, 2)


class ClaimTest(unittest.TestCase):
    def test_claim1_pass_fail(self):
        v, n = cutlib.check_claim1(chip(1.0, 0.45), chip(1.2, 0.44), chip(0.8, 0.46))
        self.assertEqual(v, cutlib.PASS)
        self.assertIn("L_cf0_mm", cutlib.check_claim1(chip(1.0, 0.45), chip(1.2, 0.44), chip(0.8, 0.46)).parts[1].numbers)
        c = cutlib.check_claim1(chip(1.3, 0.45), chip(1.2, 0.44), chip(0.8, 0.46))  # SPH longest
        self.assertEqual(c.verdict, cutlib.FAIL)
        self.assertEqual([p.verdict for p in c.parts], [cutlib.PASS, cutlib.FAIL, cutlib.FAIL])
        c = cutlib.check_claim1(chip(1.0, 0.60), chip(1.2, 0.44), chip(0.8, 0.46))  # thickness 36 % off
        self.assertEqual(c.parts[0].verdict, cutlib.FAIL)
        self.assertEqual(cutlib.check_claim1(None, chip(1, 1), chip(1, 1)).verdict, cutlib.NOT_CHECKED)

    def test_claim1_threshold_edge(self):
        # 9 % apart passes, 11 % fails (approximately equal = within 10 % of the larger)
        self.assertEqual(cutlib.check_claim1(chip(1.0, 0.91), chip(1.2, 1.0), chip(0.8, 1.0)).parts[0].verdict, cutlib.PASS)
        self.assertEqual(cutlib.check_claim1(chip(1.0, 0.89), chip(1.2, 1.0), chip(0.8, 1.0)).parts[0].verdict, cutlib.FAIL)

    def test_claim2_band_and_experiment(self):
        # exact numbers (half-width 0): the three-way rules reduce to the bare comparisons
        def x(v):
            return (v, 0.0, "exact (test)")
        band = {"kind": "band", "cf0": (536, 834), "sph": (536, 992)}
        self.assertEqual(cutlib.check_claim2(x(620), x(600), x(720), band).verdict, cutlib.PASS)
        c = cutlib.check_claim2(x(620), x(600), x(580), band)
        self.assertEqual(c.parts[0].verdict, cutlib.FAIL)
        self.assertIn("ANALYTICAL", c.parts[2].text)
        c = cutlib.check_claim2(x(700), x(600), x(720), band)  # SPH 15 % above CF=0
        self.assertEqual(c.parts[1].verdict, cutlib.FAIL)
        exp = {"kind": "experiment", "value": 1000.0, "source": "test"}
        c = cutlib.check_claim2(x(620), x(600), x(720), exp)
        self.assertEqual(c.parts[2].verdict, cutlib.FAIL)
        self.assertIn("EXPERIMENT", c.parts[2].text)
        self.assertEqual(cutlib.check_claim2(x(990), x(1010), x(1100), exp).verdict, cutlib.PASS)

    def test_claim2_bare_numbers_have_no_interval(self):
        # a bare number is never taken as exact: every comparison is NOT RESOLVED, "no interval" said
        c = cutlib.check_claim2(620, 600, 720, {"kind": "band", "cf0": (536, 834), "sph": (536, 992)})
        self.assertEqual([p.verdict for p in c.parts], [cutlib.NOT_RESOLVED] * 3)
        self.assertIn("no interval", c.parts[0].detail)

    def test_claim2_missing_reference(self):
        c = cutlib.check_claim2((620, 0.0), (600, 0.0), (720, 0.0), None)
        self.assertEqual(c.parts[2].verdict, cutlib.NOT_CHECKED)
        self.assertEqual(c.verdict, cutlib.NOT_CHECKED)

    def test_claim3(self):
        snaps = [{"t_req": 5e-5, "t_s": 5e-5, "chip_vc_median": 9.3}, {"t_req": 1.4e-4, "t_s": 1.4e-4, "chip_vc_median": 9.0}]
        self.assertEqual(cutlib.check_claim3(snaps, 13.33).verdict, cutlib.PASS)
        snaps[1]["chip_vc_median"] = 20.0
        self.assertEqual(cutlib.check_claim3(snaps, 13.33).verdict, cutlib.FAIL)

    def test_claim4_pass(self):
        c = cutlib.check_claim4(qfit(1.5, 0.55, 28.5), qfit(6.0, 0.425, 27.0), qfit(6.0, 0.55, 33.0))
        self.assertEqual(c.verdict, cutlib.PASS, "\n".join(c.lines()))
        self.assertEqual(len(c.parts), 6)

    def test_claim4_each_part_can_fail(self):
        base = (qfit(1.5, 0.55, 28.5), qfit(6.0, 0.425, 27.0), qfit(6.0, 0.55, 33.0))
        cases = {
            "4a": (qfit(9.0, 0.55, 36.0), base[1], base[2]),          # SPH highest in the first half
            "4b": (qfit(0.0, 0.55, 15.0), base[1], base[2]),          # SPH lowest everywhere
            "4c": (qfit(1.5, 0.80, 28.5), base[1], base[2]),          # SPH peaks much later than CF=0.17
            "4d": (base[0], qfit(6.0, 0.70, 27.0), base[2]),          # CF=0 peaks last
            "4e": (base[0], qfit(0.0, 0.425, 27.0), qfit(10.0, 0.55, 33.0)),  # far apart at the start
            "4f": (base[0], base[1], qfit(6.0, 0.425, 25.0)),         # CF=0.17 below CF=0 later
        }
        for part, fits in cases.items():
            c = cutlib.check_claim4(*fits)
            verdicts = {p.id: p.verdict for p in c.parts}
            self.assertEqual(verdicts[part], cutlib.FAIL, "%s\n%s" % (part, "\n".join(c.lines())))
            self.assertEqual(c.verdict, cutlib.FAIL)

    def test_claim4_missing(self):
        self.assertEqual(cutlib.check_claim4(None, qfit(1, .5, 2), qfit(1, .5, 2)).verdict, cutlib.NOT_CHECKED)


class ReferenceTest(unittest.TestCase):
    def test_committed_table_is_current(self):
        with open(refdata.DEFAULT_TABLE) as fh:
            self.assertEqual(fh.read(), refdata.render_table(), "run validation/refdata.py --write")

    def test_experimental_value_missing_is_said(self):
        t = refdata.load_table()
        self.assertEqual(t.version, refdata.TABLE_VERSION)
        v, row = t.value("Fc_measured_mean", "Vc=800")
        self.assertIsNone(v)
        self.assertEqual(row["status"], "not available offline")
        msg = t.describe_missing("Fc_measured_mean", "Vc=800")
        self.assertIn("MISSING", msg)
        self.assertIn("not available offline", msg)
        exp, val, why = refdata.experiment_reference(t)
        self.assertIsNone(exp)
        self.assertIsNone(val)
        self.assertIn("MISSING", why)
        self.assertIsNone(t.value("no_such_quantity")[0])

    def test_analytical_rows_labelled(self):
        t = refdata.load_table()
        rows = t.find("Fc_merchant")
        self.assertEqual(len(rows), 2)
        for r in rows:
            self.assertEqual(r["status"], "analytical, not experimental")
        self.assertAlmostEqual(t.value("Fc_merchant", "CF=0.17")[0], 708.5, delta=0.1)
        for q in ("Fc_measured_mean", "Ff_measured_mean", "Fc_measured_curve"):
            self.assertEqual(t.find(q)[0]["value"], "", q)


class ExperimentCsvTest(unittest.TestCase):
    def write(self, text):
        fd, p = tempfile.mkstemp(suffix=".csv")
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        self.addCleanup(os.remove, p)
        return p

    def test_curve_and_mean(self):
        e = refdata.load_experiment_csv(self.write("# digitised by X from Fig. Y\ntime_ms,Fc_N,Ff_N\n0,0,0\n0.1,500,80\n0.2,520,82\n"))
        self.assertTrue(e.is_curve)
        self.assertAlmostEqual(e.t_s[1], 0.1e-3)
        self.assertAlmostEqual(e.mean_Fc(0.1e-3, 0.2e-3)[0], 510.0)
        m = refdata.load_experiment_csv(self.write("Fc_N\n 640 \n"), "paper")
        self.assertFalse(m.is_curve)
        self.assertEqual(m.mean_Fc()[0], 640.0)
        self.assertEqual(m.source, "paper")

    def test_errors(self):
        bad = {
            "": "empty",
            "time_ms,Fc_N\n": "no data rows",
            "time_ms,Force\n0,1\n": "unknown column",
            "time_ms,Ff_N\n0,1\n1,2\n": "Fc_N is required",
            "time_ms,Fc_N\n0,1\n0.1,abc\n": "not a number",
            "time_ms,Fc_N\n0,1\n0.1,nan\n": "not finite",
            "time_ms,Fc_N\n0,1\n0,2\n": "increase strictly",
            "time_ms,Fc_N\n-1,1\n0,2\n": "negative time",
            "time_ms,Fc_N\n0,1\n": ">= 2 rows",
            "Fc_N\n1\n2\n": "exactly one row",
            "time_ms,Fc_N\n0,1,3\n1,2\n": "3 values for 2 columns",
            "Fc_N,Fc_N\n1,2\n": "duplicate",
        }
        for text, needle in bad.items():
            with self.assertRaises(refdata.ReferenceError) as cm:
                refdata.load_experiment_csv(self.write(text))
            self.assertIn(needle, str(cm.exception), text)
        with self.assertRaises(refdata.ReferenceError):
            refdata.load_experiment_csv("/nonexistent/file.csv")

    def test_user_experiment_wins(self):
        m = refdata.load_experiment_csv(self.write("Fc_N\n640\n"))
        exp, val, why = refdata.experiment_reference(refdata.load_table(), m)
        self.assertIs(exp, m)


class H5ContractTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.addCleanup(self.tmp.cleanup)

    def test_reader_classifies_and_rejects(self):
        import h5py
        synth.write_orthogonal(self.tmp.name, resolution=4)
        sel = h5io.select(h5io.find_runs(self.tmp.name, "orthogonal"))
        self.assertEqual(set(sel), {("sph", None), ("fem", 0.0), ("fem", 0.17)})
        r = sel[("fem", 0.17)]
        self.assertEqual(r.label, "FE CF=0.17")
        self.assertTrue(r.completed)
        self.assertEqual(r.frame(len(r.frames) - 1)["x_m"].shape[1], 2)
        self.assertIn("cf", h5io.differing_attrs(list(sel.values())))
        bad = os.path.join(self.tmp.name, "bad", "x.h5")
        os.makedirs(os.path.dirname(bad))
        with h5py.File(bad, "w") as fh:
            fh.attrs["scene"] = "orthogonal"
        with self.assertRaises(h5io.ContractError):
            h5io.Run(bad)


    def test_setup_differences_come_from_the_resolved_options(self):
        # Two runs that differ in one option (cf) and in every kind of outcome the driver writes
        # (timings, health extremes, counts, a result attribute added later): only the option, and the
        # derived set-up, may be reported as a set-up difference. The old deny-list reported the
        # outcomes the list had not been updated for (time_*_s, neighbour_list_builds, rho_ratio_*).
        toml = 'tool = "fem"\ncf = [%s]\nresolution = 10\nout = "%s"\nthreads = %d\n'

        class R:
            def __init__(self, attrs):
                self.attrs = attrs
        a = R({"tool": "fem", "cf": 0.0, "resolution": 10, "dx_m": 4e-5, "git_commit": "abc",
               "config_toml": toml % ("0.0", "a.h5", 1), "time_pair_loop_s": 1.0,
               "neighbour_list_builds": 7, "rho_ratio_min_seen": 0.95, "some_future_result_m": 1.0})
        b = R({"tool": "fem", "cf": 0.17, "resolution": 10, "dx_m": 4e-5, "git_commit": "def",
               "config_toml": toml % ("0.17", "b.h5", 2), "time_pair_loop_s": 2.0,
               "neighbour_list_builds": 9, "rho_ratio_min_seen": 0.93, "some_future_result_m": 2.0})
        self.assertEqual(set(h5io.differing_attrs([a, b])), {"cf", "git_commit"})
        # without config_toml (older files), the known outcomes and their families are still left out
        for r in (a, b):
            del r.attrs["config_toml"]
            del r.attrs["some_future_result_m"]
        self.assertEqual(set(h5io.differing_attrs([a, b])), {"cf", "git_commit"})


class EndToEndTest(unittest.TestCase):
    """validate_orthogonal.py / validate_rotational.py / report.py on synthetic files."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.ok = os.path.join(cls.tmp.name, "ok")
        cls.fail = os.path.join(cls.tmp.name, "fail")
        synth.write_orthogonal(cls.ok, resolution=10)
        synth.write_rotational(cls.ok, resolution=10)
        synth.write_orthogonal(cls.fail, resolution=10, variant="fail")

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_orthogonal_from_dir(self):
        figs = os.path.join(self.tmp.name, "figs_ok")
        rc, out = script("validate_orthogonal.py", "--from", self.ok, "--figures", figs, "--strict",
                         "--json", os.path.join(self.tmp.name, "s.json"))
        self.assertEqual(rc, 0, out)
        for f in ("fig5_chip_morphology.png", "fig6_cutting_force.png", "fig7_velocity.png"):
            p = os.path.join(figs, f)
            self.assertTrue(os.path.isfile(p) and os.path.getsize(p) > 1000, f)
        self.assertIn("NO EXPERIMENTAL VALUE", out)
        self.assertIn("ANALYTICAL", out)
        self.assertIn("PASS        claim2", out)

    def test_no_run_at_the_resolution_is_bad_input(self):
        # runs exist, but none at --resolution 99: exit 2 with a message (was a StopIteration traceback)
        for name in ("validate_orthogonal.py", "validate_rotational.py"):
            rc, out = script(name, "--from", self.ok, "--resolution", "99")
            self.assertEqual(rc, 2, out)
            self.assertIn("at resolution 99", out)
            self.assertNotIn("Traceback", out)

    def test_orthogonal_strict_fail_and_smoke(self):
        figs = os.path.join(self.tmp.name, "figs_fail")
        rc, out = script("validate_orthogonal.py", "--from", self.fail, "--figures", figs, "--strict")
        self.assertEqual(rc, 1, out)
        self.assertIn("FAIL        claim1", out)
        rc, out = script("validate_orthogonal.py", "--from", self.fail, "--figures", figs)
        self.assertEqual(rc, 0, out)
        rc, out = script("validate_orthogonal.py", "--from", self.fail, "--figures", figs, "--smoke")
        self.assertEqual(rc, 0, out)
        self.assertIn("FAIL", out)
        rc, out = script("validate_orthogonal.py", "--from", self.fail, "--figures", figs, "--enforce", "claim3")
        self.assertEqual(rc, 0, out)
        rc, out = script("validate_orthogonal.py", "--from", self.fail, "--figures", figs, "--enforce", "claim2")
        self.assertEqual(rc, 1, out)

    def test_orthogonal_with_experiment(self):
        p = os.path.join(self.tmp.name, "exp.csv")
        with open(p, "w") as fh:
            fh.write("time_ms,Fc_N\n0,0\n0.1,600\n0.15,610\n0.2,605\n")
        rc, out = script("validate_orthogonal.py", "--from", self.ok, "--figures", os.path.join(self.tmp.name, "fe"),
                         "--experiment-csv", p, "--experiment-source", "test curve", "--strict")
        self.assertEqual(rc, 0, out)
        self.assertIn("EXPERIMENT: experiment from test curve", out)

    def test_bad_input_exit_2(self):
        rc, out = script("validate_orthogonal.py", "--from", os.path.join(self.tmp.name, "nope"))
        self.assertEqual(rc, 2, out)
        p = os.path.join(self.tmp.name, "bad.csv")
        with open(p, "w") as fh:
            fh.write("time_ms,Fc_N\n0,abc\n1,2\n")
        rc, out = script("validate_orthogonal.py", "--from", self.ok, "--experiment-csv", p)
        self.assertEqual(rc, 2, out)
        self.assertIn("not a number", out)
        rc, out = script("validate_orthogonal.py", "--driver", "/nonexistent/cutcompare", "--runs-dir",
                         os.path.join(self.tmp.name, "r"))
        self.assertEqual(rc, 2, out)
        self.assertIn("driver not found", out)

    def test_smoke_short_run_pipeline(self):
        d = os.path.join(self.tmp.name, "smoke")
        synth.write_orthogonal(d, resolution=4, t_end=0.02e-3, frame_times=[0.0, 0.01e-3, 0.02e-3])
        rc, out = script("validate_orthogonal.py", "--from", d, "--figures", os.path.join(d, "f"), "--smoke")
        self.assertEqual(rc, 0, out)
        self.assertIn("fallback", out)
        d2 = os.path.join(self.tmp.name, "smoke_unstable")
        synth.write_orthogonal(d2, resolution=4, t_end=0.02e-3, frame_times=[0.0, 0.02e-3], status="unstable: NaN")
        rc, out = script("validate_orthogonal.py", "--from", d2, "--figures", os.path.join(d2, "f"), "--smoke")
        self.assertEqual(rc, 1, out)

    def test_rotational_and_report(self):
        rc, out = script("validate_rotational.py", "--from", self.ok, "--figures", os.path.join(self.tmp.name, "rf"),
                         "--strict")
        self.assertEqual(rc, 0, out)
        self.assertIn("PASS        claim4", out)
        for f in ("fig8_rotational_force.png", "fig9_rotational_fits.png"):
            self.assertTrue(os.path.isfile(os.path.join(self.tmp.name, "rf", f)))
        rep = os.path.join(self.tmp.name, "report")
        r6 = os.path.join(self.tmp.name, "multi")
        synth.write_orthogonal(os.path.join(r6, "a"), resolution=6)
        synth.write_rotational(os.path.join(r6, "a"), resolution=6)
        synth.write_orthogonal(os.path.join(r6, "b"), resolution=10)
        synth.write_rotational(os.path.join(r6, "b"), resolution=10)
        rc, out = script("report.py", "--resolutions", "6,10", "--from", r6, "--out", rep, "--strict")
        self.assertEqual(rc, 0, out)
        with open(os.path.join(rep, "REPORT.md")) as fh:
            md = fh.read()
        for needle in ("SYNTHETIC INPUT", "orthogonal r6", "rotational r10", "Parameters that differ", "wall [s]",
                       "report.py --resolutions 6,10", "analytical, NOT experimental", "fig9_rotational_fits_r10.png"):
            self.assertIn(needle, md)


if __name__ == "__main__":
    unittest.main()
