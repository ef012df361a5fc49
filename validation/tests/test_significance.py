#!/usr/bin/python3
"""The three-way significance rules of the claim checks (PASS / FAIL / NOT RESOLVED on 95 % intervals), the
intervals behind them (block averaging, its fallback, fit residuals) and the roll-up of parts into claims.
Run:  /usr/bin/python3 -m unittest discover -s validation/tests -v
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
import pipeline  # noqa: E402

P, F, NR, NC = cutlib.PASS, cutlib.FAIL, cutlib.NOT_RESOLVED, cutlib.NOT_CHECKED


def ar1(phi, n, rng, burn=500):
    """AR(1) y_k = phi y_{k-1} + e_k, e ~ N(0, 1), stationary (burn-in dropped); true mean 0,
    tau_int = (1 + phi) / (1 - phi) samples."""
    e = rng.standard_normal(n + burn)
    y = np.empty(n + burn)
    y[0] = e[0] / math.sqrt(1.0 - phi * phi)
    for i in range(1, n + burn):
        y[i] = phi * y[i - 1] + e[i]
    return y[burn:]


def phi_of(tau):
    return (tau - 1.0) / (tau + 1.0)


class GreaterRuleTest(unittest.TestCase):
    """'d > margin' with d +- h."""

    def test_pass_fail_not_resolved(self):
        # 10 +- 3: the interval [7, 13] lies above 0 -> PASS
        self.assertEqual(cutlib.verdict_greater(10.0, 3.0), P)
        # -10 +- 3: [-13, -7] lies below 0 -> FAIL
        self.assertEqual(cutlib.verdict_greater(-10.0, 3.0), F)
        # 2 +- 3: [-1, 5] straddles 0 -> NOT RESOLVED
        self.assertEqual(cutlib.verdict_greater(2.0, 3.0), NR)
        # -2 +- 3: [-5, 1] straddles 0 -> NOT RESOLVED (a bare comparison would say FAIL)
        self.assertEqual(cutlib.verdict_greater(-2.0, 3.0), NR)

    def test_margin(self):
        # 5 +- 1 against a margin of 3: [4, 6] > 3 -> PASS; against 5.5: straddles; against 7: [4, 6] <= 7 -> FAIL
        self.assertEqual(cutlib.verdict_greater(5.0, 1.0, 3.0), P)
        self.assertEqual(cutlib.verdict_greater(5.0, 1.0, 5.5), NR)
        self.assertEqual(cutlib.verdict_greater(5.0, 1.0, 7.0), F)

    def test_difference_of_two_runs(self):
        # A = 100 +- 3, B = 96 +- 4: d = 4, h = sqrt(9 + 16) = 5 -> [-1, 9] straddles 0. The separate intervals
        # [97, 103] and [92, 100] overlap too; with A = 100 +- 3, B = 93 +- 4 the difference 7 +- 5 is resolved
        self.assertEqual(cutlib.diff_ci(3.0, 4.0), 5.0)
        self.assertEqual(cutlib.verdict_greater(100 - 96, cutlib.diff_ci(3.0, 4.0)), NR)
        self.assertEqual(cutlib.verdict_greater(100 - 93, cutlib.diff_ci(3.0, 4.0)), P)

    def test_no_interval_is_not_resolved(self):
        # however large d is, without an interval the comparison is not resolved (NaN never counts as 0)
        self.assertEqual(cutlib.verdict_greater(1e6, float("nan")), NR)
        self.assertEqual(cutlib.verdict_greater(1e6, cutlib.diff_ci(1.0, float("nan"))), NR)

    def test_zero_difference_is_not_resolved(self):
        # d = 0 with any positive h: the interval straddles 0 ("larger" neither shown nor ruled out)
        self.assertEqual(cutlib.verdict_greater(0.0, 1e-13), NR)
        # exact numbers (h = 0): the strict comparison, 0 > 0 is false
        self.assertEqual(cutlib.verdict_greater(0.0, 0.0), F)


class WithinRuleTest(unittest.TestCase):
    """'|d| <= limit' with d +- h."""

    def test_pass_fail_not_resolved(self):
        # limit 10. d = 3 +- 2: |d| in [1, 5] <= 10 -> PASS
        self.assertEqual(cutlib.verdict_within(3.0, 2.0, 10.0), P)
        # d = -20 +- 5: |d| in [15, 25] > 10 -> FAIL
        self.assertEqual(cutlib.verdict_within(-20.0, 5.0, 10.0), F)
        # d = 9 +- 2: |d| in [7, 11] straddles 10 -> NOT RESOLVED (bare: PASS)
        self.assertEqual(cutlib.verdict_within(9.0, 2.0, 10.0), NR)
        # d = 11 +- 2: |d| in [9, 13] straddles 10 -> NOT RESOLVED (bare: FAIL)
        self.assertEqual(cutlib.verdict_within(11.0, 2.0, 10.0), NR)
        # d = 1 +- 5: |d| in [0, 6] (not [-4, 6]) <= 10 -> PASS
        self.assertEqual(cutlib.verdict_within(1.0, 5.0, 10.0), P)

    def test_claim2b_by_hand(self):
        # SPH 1000 +- 30, CF=0 880 +- 40: d = 120 +- 50, |d| / 1000 in [0.07, 0.17] straddles 0.10 -> NOT RESOLVED
        c = cutlib.check_claim2((1000.0, 30.0), (880.0, 40.0), (990.0, 10.0), None)
        self.assertEqual(c.parts[1].verdict, NR)
        # SPH 1000 +- 3, CF=0 880 +- 4: d = 120 +- 5, [0.115, 0.125] > 0.10 -> FAIL
        self.assertEqual(cutlib.check_claim2((1000.0, 3.0), (880.0, 4.0), (990.0, 1.0), None).parts[1].verdict, F)
        # SPH 1000 +- 3, CF=0 950 +- 4: d = 50 +- 5, [0.045, 0.055] <= 0.10 -> PASS
        self.assertEqual(cutlib.check_claim2((1000.0, 3.0), (950.0, 4.0), (990.0, 1.0), None).parts[1].verdict, P)
        # 2a in the first case: 990 +- 10 vs 880 +- 40, d = 110 +- 41.2 > 0 -> PASS
        self.assertEqual(c.parts[0].verdict, P)


class InsideRuleTest(unittest.TestCase):
    """'lo <= x <= hi' with x +- h, and claim 2c against the analytical band."""

    def test_pass_fail_not_resolved(self):
        self.assertEqual(cutlib.verdict_inside(700.0, 50.0, 536.0, 834.0), P)    # [650, 750] inside
        self.assertEqual(cutlib.verdict_inside(1100.0, 50.0, 536.0, 992.0), F)   # [1050, 1150] above
        self.assertEqual(cutlib.verdict_inside(400.0, 50.0, 536.0, 834.0), F)    # [350, 450] below
        self.assertEqual(cutlib.verdict_inside(960.0, 50.0, 536.0, 992.0), NR)   # [910, 1010] straddles 992
        self.assertEqual(cutlib.verdict_inside(1010.0, 50.0, 536.0, 992.0), NR)  # [960, 1060] straddles 992

    def test_claim2c_band(self):
        band = {"kind": "band", "cf0": (536.0, 834.0), "sph": (536.0, 992.0)}
        # CF=0 700 +- 10 inside; SPH.NO.F 960 +- 50 straddles 992 -> NOT RESOLVED, and the detail names both intervals
        c = cutlib.check_claim2((960.0, 50.0, "src-s"), (700.0, 10.0, "src-0"), (800.0, 10.0), band)
        self.assertEqual(c.parts[2].verdict, NR)
        self.assertIn("src-s", c.parts[2].detail)
        # SPH.NO.F 1100 +- 50 wholly above -> FAIL even though CF=0 is inside
        self.assertEqual(cutlib.check_claim2((1100.0, 50.0), (700.0, 10.0), (800.0, 10.0), band).parts[2].verdict, F)
        self.assertEqual(cutlib.check_claim2((900.0, 50.0), (700.0, 10.0), (800.0, 10.0), band).parts[2].verdict, P)

    def test_claim2c_experiment(self):
        exp = {"kind": "experiment", "value": 1000.0, "source": "test"}
        # both within 10 % of 1000 with their intervals: |d| + h <= 100 -> PASS
        self.assertEqual(cutlib.check_claim2((1050.0, 20.0), (960.0, 20.0), (1100.0, 5.0), exp).parts[2].verdict, P)
        # SPH.NO.F 1090 +- 20: |d| in [70, 110] straddles 100 -> NOT RESOLVED
        self.assertEqual(cutlib.check_claim2((1090.0, 20.0), (960.0, 20.0), (1100.0, 5.0), exp).parts[2].verdict, NR)
        # CF=0 700 +- 20: |d| in [280, 320] > 100 -> FAIL (whatever SPH.NO.F does)
        self.assertEqual(cutlib.check_claim2((1090.0, 20.0), (700.0, 20.0), (1100.0, 5.0), exp).parts[2].verdict, F)


class CombineTest(unittest.TestCase):
    """Roll-up of parts into a claim: FAIL > NOT RESOLVED > NOT CHECKED > PASS."""

    def combine(self, verdicts):
        return cutlib._combine("c", "t", [cutlib.Check(str(i), "p", v) for i, v in enumerate(verdicts)]).verdict

    def test_precedence(self):
        self.assertEqual(self.combine([P, P]), P)
        self.assertEqual(self.combine([P, F]), F)
        self.assertEqual(self.combine([P, NR]), NR)
        self.assertEqual(self.combine([NR, F]), F)           # a FAIL decides even beside an unresolved part
        self.assertEqual(self.combine([NR, NC, P]), NR)      # unresolved beats not checked
        self.assertEqual(self.combine([NC, P]), NC)          # as before: a missing part leaves it not checked
        self.assertEqual(self.combine([NC, NC]), NC)
        self.assertEqual(self.combine([NC, F]), F)
        self.assertEqual(cutlib.all_of([]), P)

    def test_counts(self):
        claims = [cutlib._combine("a", "t", [cutlib.Check("1", "p", NR), cutlib.Check("2", "p", P)]),
                  cutlib._combine("b", "t", [cutlib.Check("3", "p", F)])]
        n = pipeline.verdict_counts(claims)
        self.assertEqual(n["claims"][NR], 1)
        self.assertEqual(n["claims"][F], 1)
        self.assertEqual(n["parts"], {P: 1, F: 1, cutlib.NOT_STEADY: 0, NR: 1, NC: 0})
        self.assertIn("1 NOT RESOLVED", pipeline.counts_line(claims))


class BlockAveragingTest(unittest.TestCase):
    def test_port_matches_driver_rules(self):
        # white noise: tau_int ~ 1, b = 5 (ceil(5 tau) with tau slightly above 1 can give 6), 200 samples -> >= 33 blocks
        y = np.random.default_rng(3).standard_normal(200)
        bi = cutlib.block_mean_interval(y)
        self.assertIn(bi["block_length"], (5, 6, 7))
        self.assertGreaterEqual(bi["n_blocks"], 28)
        self.assertTrue(math.isfinite(bi["half_width"]))
        # a constant series: tau 1, zero half-width (as the driver)
        self.assertEqual(cutlib.block_mean_interval(np.full(50, 3.0))["half_width"], 0.0)
        # Student's t as the driver's table and expansion
        self.assertAlmostEqual(cutlib.student_t975(1), 12.706)
        self.assertAlmostEqual(cutlib.student_t975(200), 1.972, places=3)

    def test_fewer_than_4_blocks_uses_the_fallback_and_says_so(self):
        # tau_int = 28 samples (the SPH.NO.F Fc at resolution 10) in 200 samples: b ~ 5 x 28 > 200 / 4
        y = ar1(phi_of(28.0), 200, np.random.default_rng(5)) + 1000.0
        self.assertTrue(math.isnan(cutlib.block_mean_interval(y)["half_width"]))
        e = cutlib.mean_estimate(y)
        self.assertTrue(e.has_ci)
        self.assertTrue(e.source.startswith("FALLBACK"), e.source)
        # too short for anything: no interval, and the claim says "no interval"
        e1 = cutlib.mean_estimate(np.array([5.0]))
        self.assertFalse(e1.has_ci)
        c = cutlib.check_claim2(e1, (100.0, 1.0), (200.0, 1.0), None)
        self.assertEqual(c.parts[1].verdict, NR)
        self.assertIn("no interval", c.parts[1].detail)

    def test_fallback_covers_ar1_mean(self):
        # 400 AR(1) series of 200 samples with tau_int = 28 and 50 samples (true mean 0): the fallback
        # 1.96 s / sqrt(max(n_b, 1)) must cover the true mean in >= 92 % of them (nominal 95 %; binomial sd over
        # 400 trials 1.1 %; measured 96.0 % and 93.5 %), and it is wider than the exact 95 % half-width by less
        # than 2.5 x in the median (measured 1.29 x and 1.11 x). 1.96 s / sqrt(N), which ignores the
        # correlation, covers 26 % and 19 %.
        rng = np.random.default_rng(11)
        for tau in (28.0, 50.0):
            phi = phi_of(tau)
            exact = 1.96 * math.sqrt(tau / 200.0 / (1.0 - phi * phi))  # 1.96 sd of the mean of 200 samples
            hits, widths = 0, []
            for _ in range(400):
                y = ar1(phi, 200, rng)
                h = cutlib.fallback_mean_interval(y)
                hits += abs(float(np.mean(y))) <= h
                widths.append(h)
            self.assertGreaterEqual(hits / 400.0, 0.92, "tau %g: coverage %.3f" % (tau, hits / 400.0))
            self.assertLess(np.median(widths) / exact, 2.5)


class FitIntervalTest(unittest.TestCase):
    def test_fit_intervals_cover_quadratic_plus_ar1(self):
        # a known quadratic (peak 15 N at 0.11 ms) plus AR(1) noise of sd 0.6 N and tau_int = 15 samples, 400
        # samples over 0.2 ms (as the rotational runs: residual tau_int 4-17 samples, rms 0.5-1 N): the 95 %
        # intervals of the fitted curve's mean over the first half and of the vertex time must cover the
        # truth in >= 90 % of 300 series (measured 93.0 % and 91.7 %); without the FIT_TAU_SAFETY factor 2
        # they cover 78.7 % and 81.3 %.
        rng = np.random.default_rng(7)
        t = np.linspace(0.0, 2e-4, 400)
        truth = 15.0 - 1e9 * (t - 1.1e-4) ** 2
        true_mean = float(np.mean(15.0 - 1e9 * (np.linspace(0.0, 1e-4, 201) - 1.1e-4) ** 2))
        phi = phi_of(15.0)
        hit_m = hit_t = 0
        for _ in range(300):
            f = truth + 0.6 * math.sqrt(1.0 - phi * phi) * ar1(phi, t.size, rng)
            fit = cutlib.fit_polynomial(t, f, 2)
            m = cutlib.fit_mean_estimate(fit, 0.0, 1e-4)
            pk = cutlib.peak_time_estimate(fit)
            hit_m += abs(m.value - true_mean) <= m.ci95
            hit_t += abs(pk.value - 1.1e-4) <= pk.ci95
        self.assertGreaterEqual(hit_m / 300.0, 0.90, "mean coverage %.3f" % (hit_m / 300.0))
        self.assertGreaterEqual(hit_t / 300.0, 0.90, "peak-time coverage %.3f" % (hit_t / 300.0))

    def test_noise_free_fit_has_zero_width_and_boundary_peak_none(self):
        t = np.linspace(0.0, 1.0, 200)
        fit = cutlib.fit_polynomial(t, 10.0 - (t - 0.5) ** 2, 2)
        self.assertLess(cutlib.fit_mean_estimate(fit, 0.0, 0.5).ci95, 1e-9)
        mono = cutlib.fit_polynomial(t, 1.0 + t + 0.1 * t * t, 2)  # no vertex inside: peak at the window end
        self.assertFalse(cutlib.peak_time_estimate(mono).has_ci)

    def test_claim4_not_resolved_when_noise_hides_an_ordering(self):
        # SPH.NO.F and CF=0 the same curve in the first half plus independent noise (sd 2 N): 4a's
        # "SPH.NO.F lower than CF=0" has d ~ 0 +- a few tenths of a N -> NOT RESOLVED unless the noise happens
        # to separate them by more than the interval; FAIL is then impossible for 'lower than CF=0.17'
        # (CF=0.17 is 6 N above, far outside the interval)
        rng = np.random.default_rng(2)
        t = np.linspace(0.0, 2e-4, 400)
        base = 15.0 - 1e9 * (t - 1.1e-4) ** 2
        fs = cutlib.fit_polynomial(t, base + 2.0 * ar1(0.5, 400, rng) * math.sqrt(0.75), 2)
        f0 = cutlib.fit_polynomial(t, base + 2.0 * ar1(0.5, 400, rng) * math.sqrt(0.75), 2)
        f1 = cutlib.fit_polynomial(t, base + 6.0, 2)
        c = cutlib.check_claim4(fs, f0, f1)
        part = {p.id: p for p in c.parts}["4a"]
        d, h = [float(x) for x in part.numbers["cf0_minus_sph_N"].split("+-")]
        self.assertEqual(part.verdict, cutlib.verdict_greater(d, h))
        self.assertGreater(h, abs(d), "the constructed noise should hide the ordering: %s" % part.numbers)
        self.assertEqual(part.verdict, NR)


if __name__ == "__main__":
    unittest.main()
