#!/usr/bin/python3
"""validation/tool_layer.py on a hand-built frame whose answers are known: which tool particles lie on the
contact face, which workpiece particles form the layer, their speed relative to the tool.
Run:  /usr/bin/python3 -m unittest discover -s validation/tests -p 'test_tool_layer.py' -v
"""
import os
import sys
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))  # validation/
import cclib  # noqa: E402

cclib.require()

import numpy as np  # noqa: E402

import h5io  # noqa: E402
import tool_layer  # noqa: E402


class ToolLayerTest(unittest.TestCase):
    def test_face_and_layer_of_a_flat_wall(self):
        dx = 1e-5
        # a wall of 10 tool particles on y = 0 (x = 0..9 dx); workpiece rows at y = 1 dx over x = 0..4 dx (in
        # contact: face and layer) and at y = 5 dx (neither: beyond 3 dx)
        xt = np.column_stack([np.arange(10) * dx, np.zeros(10)])
        near = np.column_stack([np.arange(5) * dx, np.full(5, dx)])
        far = np.column_stack([np.arange(5) * dx, np.full(5, 5 * dx)])
        x = np.vstack([xt, near, far])
        body = np.array([h5io.BODY_TOOL] * 10 + [h5io.BODY_WORKPIECE] * 10)
        v = np.zeros((20, 2))
        v[10:15] = [10.0, 3.0]  # the layer moves with the tool along x and slides at 3 m/s along y
        p = np.zeros(20)
        p[:3] = 2e9  # three tool particles above 1 GPa
        rho = np.full(20, tool_layer.RHO0)
        fr = {"t_s": 1e-4, "x_m": x, "body": body, "v_m_s": v, "p_Pa": p, "rho_kg_m3": rho,
              "eps_p": np.r_[np.zeros(10), np.full(5, 2.0), np.zeros(5)]}
        r = tool_layer.frame_row(fr, dx, np.array([10.0, 0.0]))
        # face: tool particles with a workpiece particle within 1.6 dx: x = 0..5 dx (x = 5 dx sees (4, 1) at
        # sqrt(2) dx); x = 6 dx is sqrt(5) dx away
        self.assertEqual(r["n_face"], 6)
        self.assertAlmostEqual(r["face_p0_share"], 3 / 6)
        self.assertEqual(r["n_over_1GPa"], 3)
        self.assertEqual(r["n_layer"], 5)  # the y = 5 dx row is 5 dx from the wall
        self.assertAlmostEqual(r["layer_vrel_m_s"], 3.0)
        self.assertAlmostEqual(r["layer_eps_p"], 2.0)
        self.assertAlmostEqual(r["face_rho_ratio"], 1.0)

    def test_nearest_distance_matches_brute_force(self):
        rng = np.random.default_rng(3)
        a, b = rng.random((700, 2)), rng.random((50, 2))  # more points than one chunk
        d = np.sqrt(((a[:, None, :] - b[None, :, :]) ** 2).sum(axis=2)).min(axis=1)
        np.testing.assert_allclose(tool_layer.nearest_distance(a, b), d, rtol=1e-12)


if __name__ == "__main__":
    unittest.main()
