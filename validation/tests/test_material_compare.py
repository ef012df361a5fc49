#!/usr/bin/python3
"""Unit tests of the EPP-vs-JC comparison arithmetic (validation/material_compare.py) on known answers.
Run:  /usr/bin/python3 -m unittest discover -s validation/tests -p 'test_material_compare.py' -v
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
import material_compare as mc  # noqa: E402


class ShearAngleTest(unittest.TestCase):
    def test_inverts_the_shear_plane_chip_thickness(self):
        # cutlib's Merchant / Lee-Shaffer chip thickness t_c(phi) must give phi back
        for mu in (0.0, 0.17, 0.5):
            for model in ("merchant", "lee_shaffer"):
                sp = cutlib.shear_plane_forces(440e6, 4e-3, 0.4e-3, 17.5, mu, model)
                phi = mc.shear_angle_from_chip(0.4e-3, sp["chip_thickness_m"], 17.5)
                self.assertAlmostEqual(math.degrees(phi), sp["phi_deg"], places=9)

    def test_zero_rake_and_errors(self):
        # rake 0: tan phi = f / t_c
        self.assertAlmostEqual(mc.shear_angle_from_chip(1.0, 2.0, 0.0), math.atan(0.5), places=12)
        with self.assertRaises(ValueError):
            mc.shear_angle_from_chip(0.4e-3, 0.0, 17.5)


class ShearZoneTest(unittest.TestCase):
    def test_points_on_and_off_the_plane(self):
        phi = math.radians(30.0)
        f, dx = 1.0, 0.01
        tip = np.array([2.0, -1.0])
        u = np.array([math.cos(phi), math.sin(phi)])
        n = np.array([-u[1], u[0]])
        L = f / math.sin(phi)  # = 2
        pts = np.array([tip + 0.5 * L * u,                 # middle of the plane: in
                        tip + 0.5 * L * u + 1.9 * dx * n,  # within 2 dx: in
                        tip + 0.5 * L * u - 2.1 * dx * n,  # beyond 2 dx: out
                        tip + 0.1 * L * u,                 # near the tip (s < 0.2 L): out
                        tip + 0.9 * L * u,                 # near the free surface (s > 0.8 L): out
                        tip - 0.5 * L * u])                # behind the tip: out
        m = mc.shear_zone_mask(pts, tip, phi, f, dx)
        self.assertEqual(m.tolist(), [True, True, False, False, False, False])
        # the plane ends at the original surface y_tip + f
        self.assertAlmostEqual((tip + L * u)[1], tip[1] + f, places=12)


class JohnsonCookTest(unittest.TestCase):
    C = dict(A=352e6, B=440e6, n=0.42, C=0.0083, m=1.0, epsdot0=1.0, T_melt=793.15, T_room=298.15)

    def test_known_values(self):
        # eps 0, reference rate, room temperature: A
        self.assertAlmostEqual(float(mc.jc_flow_stress(0.0, 1.0, 298.15, **self.C)), 352e6, places=3)
        # eps 1, rate e^10, T* = 0.5 (m = 1): (A + B)(1 + 10 C) 0.5
        T = 298.15 + 0.5 * (793.15 - 298.15)
        s = float(mc.jc_flow_stress(1.0, math.exp(10.0), T, **self.C))
        self.assertAlmostEqual(s, (352e6 + 440e6) * (1 + 0.083) * 0.5, delta=1.0)

    def test_floors_and_clips(self):
        # below the reference rate: no rate softening; above the melt: zero; B = C = m = 0: EPP (A)
        self.assertAlmostEqual(float(mc.jc_flow_stress(0.0, 1e-3, 298.15, **self.C)), 352e6, places=3)
        self.assertEqual(float(mc.jc_flow_stress(0.5, 1e4, 900.0, **self.C)), 0.0)
        epp = dict(self.C, B=0.0, C=0.0, m=0.0)
        v = mc.jc_flow_stress(np.array([0.0, 0.3, 2.0]), 1e5, np.array([300.0, 500.0, 700.0]), **epp)
        np.testing.assert_allclose(v, 352e6, rtol=0, atol=1e-6)


class DifferencesTest(unittest.TestCase):
    def test_percentages(self):
        d = mc.model_differences({("sph", None): 1100.0, ("fem", 0.0): 1000.0, ("fem", 0.17): 1250.0})
        self.assertAlmostEqual(d["SPH.NO.F vs FE CF=0"], 10.0)
        self.assertAlmostEqual(d["FE CF=0.17 vs FE CF=0"], 25.0)
        self.assertAlmostEqual(d["SPH.NO.F vs FE CF=0.17"], -12.0)

    def test_missing_and_negative_reference(self):
        d = mc.model_differences({("sph", None): 50.0, ("fem", 0.0): -100.0})
        self.assertAlmostEqual(d["SPH.NO.F vs FE CF=0"], 150.0)  # relative to |b|
        self.assertIsNone(d["FE CF=0.17 vs FE CF=0"])
        self.assertIsNone(mc.model_differences({("sph", None): 1.0, ("fem", 0.0): 0.0})["SPH.NO.F vs FE CF=0"])

    def test_absolute_for_a_sign_changing_quantity(self):
        d = mc.model_differences({("sph", None): 220.0, ("fem", 0.0): -180.0, ("fem", 0.17): -40.0}, relative=False)
        self.assertEqual(list(d.values()), [400.0, 140.0, 260.0])
        self.assertEqual(mc.model_differences({("sph", None): 1.0, ("fem", 0.0): 0.0}, False)["SPH.NO.F vs FE CF=0"], 1.0)


class SurvivalTest(unittest.TestCase):
    def test_fraction_and_sign(self):
        self.assertEqual(mc.survival(20.0, 5.0), (True, 0.25))
        self.assertEqual(mc.survival(20.0, -10.0), (False, -0.5))
        self.assertEqual(mc.survival(None, 3.0), (None, None))
        self.assertEqual(mc.survival(0.0, 3.0), (False, None))


class BandTest(unittest.TestCase):
    def test_fe_band_and_sph_envelope(self):
        b0 = cutlib.analytical_band(440e6, 4e-3, 0.4e-3, 17.5, 0.0)
        b1 = cutlib.analytical_band(440e6, 4e-3, 0.4e-3, 17.5, 0.17)
        lo, hi, merch, _ = mc.own_band(440e6, 4e-3, 0.4e-3, 17.5, ("fem", 0.17))
        self.assertEqual((lo, hi, merch), (b1["Fc_plausible"][0], b1["Fc_plausible"][1], b1["merchant"]["Fc_N"]))
        lo, hi, merch, _ = mc.own_band(440e6, 4e-3, 0.4e-3, 17.5, ("sph", None))
        self.assertEqual((lo, hi, merch), (b0["Fc_plausible"][0], b1["Fc_plausible"][1], b0["merchant"]["Fc_N"]))
        # the band scales linearly with the flow stress
        lo2 = mc.own_band(880e6, 4e-3, 0.4e-3, 17.5, ("fem", 0.0))[0]
        self.assertAlmostEqual(lo2, 2 * b0["Fc_plausible"][0], places=6)


class Study(unittest.TestCase):
    def test_default_study_is_the_example_file(self):
        # the six jobs material_compare runs by default are bench/study/examples/materials.toml's
        _, studylib = mc.pipeline._study_runner()
        mine = studylib.expand(mc.material_study(mc.build_parser().parse_args([])))
        ref = studylib.expand(studylib.load_study(os.path.join(mc.pipeline.PROJECT_ROOT, "bench", "study",
                                                                "examples", "materials.toml")))
        self.assertEqual([j["name"] for j in mine], [j["name"] for j in ref])
        for a, b in zip(mine, ref):
            self.assertTrue(studylib.same_options(a["options"], b["options"]), (a["options"], b["options"]))
        jc = mc.material_study(mc.build_parser().parse_args(["--damage", "jc", "--cf", "0.3"]))
        jobs = studylib.expand(jc)
        self.assertEqual([j["name"] for j in jobs], ["epp/sph", "jc/sph", "epp/fem0.3", "jc/fem0.3"])
        self.assertEqual([j["options"].get("damage") for j in jobs], [None, "jc", None, "jc"])


if __name__ == "__main__":
    unittest.main()
