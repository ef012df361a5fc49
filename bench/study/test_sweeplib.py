#!/usr/bin/python3
"""Unit tests of the sweep arithmetic (bench/study/sweeplib.py) on manufactured sequences.

Run: /usr/bin/python3 -m unittest discover -s bench/study -p 'test_*.py' -v
"""
import math
import os
import random
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import sweeplib as sl  # noqa: E402
import studylib as sl_study  # noqa: E402

FEED_M = 0.4e-3
RES = (5, 7, 10, 14, 20, 28, 40)
H = [FEED_M / n for n in RES]  # the sweep's actual spacings: ratios 1.4, 1.43, 1.4, 1.43, ...


def manufactured(h, f_inf, c, p):
    return [f_inf + c * x ** p for x in h]


class ObservedOrder(unittest.TestCase):
    def test_recovers_order_and_limit(self):
        # f = f_inf + C h^p exactly; the solve is a bisection to 1e-14 in p, so p and f_inf come back to
        # round-off. Tolerance 1e-10 (relative to f_inf, absolute on p): the sequence has no error but
        # floating point, and a wrong formula (e.g. assuming a constant ratio 1.4) is off by > 1e-3.
        for p in (0.7, 1.0, 1.5, 2.0, 3.0):
            for sign in (1.0, -1.0):
                f_inf = 950.0
                c = sign * 0.1 * f_inf / H[0] ** p  # the coarsest run is 10 % off
                for i in range(len(H) - 2):
                    hh = H[i:i + 3]
                    f = manufactured(hh, f_inf, c, p)
                    r = sl.richardson(hh, f)
                    self.assertEqual(r["status"], sl.EXTRAPOLATED, (p, sign, i))
                    self.assertAlmostEqual(r["p"], p, delta=1e-10)
                    self.assertLess(abs(r["f_inf"] - f_inf) / f_inf, 1e-10)
                    self.assertLess(abs(r["C"] - c) / abs(c), 1e-8)

    def test_unequal_ratio_matters(self):
        # 5 -> 7 -> 10: ratios 1.4 and 1.4286. The constant-ratio formula p = ln(r)/ln(1.4) must differ from
        # the exact root by more than the 1e-10 we claim, otherwise the test above would not test the solve.
        hh = H[0:3]
        f = manufactured(hh, 1.0, 1.0 / hh[0], 1.0)
        r = (f[0] - f[1]) / (f[1] - f[2])
        self.assertGreater(abs(math.log(r) / math.log(1.4) - 1.0), 1e-3)
        self.assertAlmostEqual(sl.observed_order(hh, f)[0], 1.0, delta=1e-10)

    def test_ratio_model_monotone(self):
        # the bisection relies on (h1^p - h2^p)/(h2^p - h3^p) increasing in p for h1 > h2 > h3
        rng = random.Random(7)
        for _ in range(200):
            h3 = rng.uniform(0.1, 1.0)
            h2 = h3 * rng.uniform(1.05, 3.0)
            h1 = h2 * rng.uniform(1.05, 3.0)
            vals = [sl._ratio_model(p, h1, h2, h3) for p in [0.0] + [0.05 * k for k in range(1, 200)]]
            for a, b in zip(vals, vals[1:]):
                self.assertGreater(b, a)

    def test_oscillating_flagged(self):
        r = sl.richardson(H[4:7], [1000.0, 950.0, 980.0])
        self.assertEqual(r["status"], sl.OSCILLATING)
        self.assertIsNone(r["f_inf"])
        self.assertIsNone(r["p"])
        self.assertIn("oscillating", r["note"])

    def test_stalled_flagged(self):
        r = sl.richardson(H[4:7], [1000.0, 950.0, 950.0])
        self.assertEqual(r["status"], sl.STALLED)
        self.assertIsNone(r["f_inf"])

    def test_diverging_flagged(self):
        # monotone but the differences grow as h shrinks: no positive order
        r = sl.richardson(H[4:7], [1000.0, 990.0, 960.0])
        self.assertEqual(r["status"], sl.DIVERGING)
        self.assertIsNone(r["f_inf"])

    def test_order_out_of_range_flagged(self):
        for p in (0.2, 8.0):
            hh = H[2:5]
            f = manufactured(hh, 500.0, 50.0 / hh[0] ** p, p)
            r = sl.richardson(hh, f)
            self.assertEqual(r["status"], sl.ORDER_OUT_OF_RANGE)
            self.assertAlmostEqual(r["p"], p, delta=1e-8)
            self.assertIsNone(r["f_inf"])

    def test_bad_input(self):
        with self.assertRaises(ValueError):
            sl.observed_order([1.0, 2.0, 3.0], [1.0, 2.0, 3.0])  # not coarse -> fine
        with self.assertRaises(ValueError):
            sl.observed_order(H[0:3], [1.0, float("nan"), 3.0])


class ConvergedValue(unittest.TestCase):
    def test_uses_three_finest_in_any_order(self):
        f = manufactured(H, 800.0, 40.0 / H[0], 1.0)
        # spoil the coarsest value: it must not be used
        f[0] = -1.0e6
        order = [3, 0, 6, 1, 5, 2, 4]
        cv = sl.converged_value([H[i] for i in order], [f[i] for i in order])
        self.assertEqual(cv["status"], sl.EXTRAPOLATED)
        self.assertFalse(cv["ref_is_finest"])
        self.assertLess(abs(cv["f_ref"] - 800.0) / 800.0, 1e-10)
        self.assertEqual(cv["used_h"], H[4:7])
        self.assertFalse(cv["monotone_all"])

    def test_failed_runs_skipped(self):
        f = manufactured(H, 800.0, 40.0 / H[0], 1.0)
        f[6] = None  # the finest run failed: 14, 20, 28 are used
        cv = sl.converged_value(H, f)
        self.assertEqual(cv["used_h"], H[3:6])
        self.assertLess(abs(cv["f_inf"] - 800.0) / 800.0, 1e-10)

    def test_not_asymptotic_falls_back_to_finest(self):
        cv = sl.converged_value(H[:5], [900.0, 880.0, 860.0, 870.0, 865.0])
        self.assertEqual(cv["status"], sl.OSCILLATING)
        self.assertTrue(cv["ref_is_finest"])
        self.assertEqual(cv["f_ref"], 865.0)
        self.assertIn("reference = finest run", cv["note"])

    def test_too_few(self):
        cv = sl.converged_value(H[:2], [900.0, 880.0])
        self.assertEqual(cv["status"], sl.TOO_FEW)
        self.assertEqual(cv["f_ref"], 880.0)
        self.assertEqual(sl.converged_value([], [])["status"], sl.NO_RUNS)


class ErrorsAndFronts(unittest.TestCase):
    def test_rel_error(self):
        self.assertAlmostEqual(sl.rel_error(110.0, 100.0), 0.1, delta=1e-15)
        self.assertIsNone(sl.rel_error(None, 100.0))
        self.assertIsNone(sl.rel_error(1.0, 0.0))

    def test_cheapest_within(self):
        pts = [("r5", 1.0, 0.2), ("r7", 3.0, 0.09), ("r10", 9.0, 0.04), ("r14", 27.0, 0.06)]
        self.assertEqual(sl.cheapest_within(pts, 0.10)[0], "r7")
        self.assertEqual(sl.cheapest_within(pts, 0.05)[0], "r10")
        self.assertIsNone(sl.cheapest_within(pts, 0.01))

    def test_pareto_front(self):
        pts = [("a", 1.0, 0.2), ("b", 3.0, 0.09), ("c", 9.0, 0.04), ("d", 27.0, 0.06), ("e", 2.0, 0.3)]
        self.assertEqual([p[0] for p in sl.pareto_front(pts)], ["a", "b", "c"])

    def test_fit_power_law(self):
        # exact power law: a and k back to round-off (1e-12 relative)
        x = [5, 7, 10, 14, 20]
        a, k = sl.fit_power_law(x, [2.5 * v ** 3.2 for v in x])
        self.assertAlmostEqual(k, 3.2, delta=1e-12)
        self.assertLess(abs(a - 2.5) / 2.5, 1e-12)
        with self.assertRaises(ValueError):
            sl.fit_power_law([5], [1.0])

    def test_power_law_cost(self):
        self.assertAlmostEqual(sl.power_law_cost(20, 10, 60.0), 480.0, delta=1e-9)


class Pipeline(unittest.TestCase):
    """The wrapper and the report on fake drivers and synthetic results (no simulation)."""

    def setUp(self):
        import tempfile
        self.tmp = tempfile.mkdtemp(prefix="sweep_test_")
        import sweep
        self.sweep = sweep

    def tearDown(self):
        import shutil
        shutil.rmtree(self.tmp, ignore_errors=True)

    def fake_driver(self, body):
        path = os.path.join(self.tmp, "fake_driver")
        with open(path, "w") as fh:
            fh.write("#!/bin/sh\n" + body + "\n")
        os.chmod(path, 0o755)
        return path

    def run_one(self, driver, scene="orthogonal", model="sph", res=5):
        out = os.path.join(self.tmp, "out")
        jobs = self.sweep.plan(out, driver, [scene], [model], [res])
        self.sweep.write_job_files(jobs, out)
        os.environ.pop(self.sweep.ENV_FORCE, None)
        os.environ.pop(self.sweep.ENV_DEADLINE, None)
        self.assertEqual(self.sweep.run_job(jobs[0]["dir"]), 0)
        return jobs, self.sweep.read_json(os.path.join(jobs[0]["dir"], "result.json"))

    def test_refused_run_is_final_and_quoted(self):
        drv = self.fake_driver("echo 'cutcompare: error: --length-mm 3 is too short' >&2; exit 2")
        jobs, r = self.run_one(drv)
        self.assertEqual(r["rc"], 2)
        self.assertTrue(r["final"])
        self.assertIn("too short", r["status"])
        self.assertEqual(self.sweep.job_state(jobs[0]), "done")
        rows, summaries = self.sweep.analyse(jobs)
        self.assertEqual(rows[0]["outcome"], "refused (exit 2)")
        self.assertIsNone(rows[0]["Fc_N"])  # no value is made up for a failed run
        self.assertEqual(summaries[0]["Fc"]["status"], sl.NO_RUNS)

    def test_study_file_is_the_sweeps_problem_and_old_records_count(self):
        # the study file holds the sweep's per-scene settings, and a result.json written by the sweep before
        # the study runner (flat, with the old argument order) still counts as the job's result
        jobs = self.sweep.plan(os.path.join(self.tmp, "out"), "/nonexistent", ["orthogonal", "rotational"],
                               ["sph", "fem0", "fem0.17"], [5, 40])
        self.assertEqual(len(jobs), 12)
        for j in jobs:
            old = (["--scene", j["scene"]] + self.sweep.MODELS[j["model"]][0] + ["--resolution", str(j["resolution"])]
                   + self.sweep.SCENE_ARGS[j["scene"]] + self.sweep.COMMON_ARGS)
            self.assertTrue(sl_study.same_options(sl_study.args_options(old), j["options"]), j["name"])
            self.assertEqual(j["dir"], os.path.join(self.tmp, "out", j["scene"], j["model"], "r%03d" % j["resolution"]))
        j = jobs[0]
        self.sweep.write_job_files(jobs, os.path.join(self.tmp, "out"))
        self.sweep.write_json(os.path.join(j["dir"], "result.json"), {
            "args": ["--scene", "orthogonal", "--tool", "sph", "--resolution", "5", "--t-end-ms", "0.3",
                     "--threads", "1", "--frames", "1", "--quiet"],
            "rc": 0, "final": True, "status": "completed", "Fc_mean_N": 1000.0, "dx_m": 8e-5, "wall_s": 3.0,
            "scene": "orthogonal", "model": "sph", "resolution": 5})
        self.assertEqual(self.sweep.job_state(j), "done")
        rows, _ = self.sweep.analyse(jobs)
        self.assertEqual((rows[0]["outcome"], rows[0]["Fc_N"]), ("completed", 1000.0))

    def test_killed_run_is_not_final(self):
        drv = self.fake_driver("exit 137")
        jobs, r = self.run_one(drv)
        self.assertFalse(r["final"])
        self.assertEqual(self.sweep.job_state(jobs[0]), "pending")

    def test_report_on_synthetic_results(self):
        out = os.path.join(self.tmp, "out")
        res = [5, 7, 10, 14]
        jobs = self.sweep.plan(out, "/nonexistent", ["orthogonal"], ["sph"], res)
        self.sweep.write_job_files(jobs, out)
        for j in jobs:
            n = j["resolution"]
            h = FEED_M / n
            fc = 900.0 + 0.2 * 900.0 * (h / (FEED_M / 5)) ** 1.0
            self.sweep.write_json(os.path.join(j["dir"], "result.json"), {
                "scene": j["scene"], "model": j["model"], "label": j["label"], "cf": None, "resolution": n,
                "args": j["args"], "rc": 0, "final": True, "status": "completed", "dx_m": h,
                "wall_s": 10.0 * (n / 5.0) ** 3, "particle_steps_per_s": 1e6, "max_rss_kib": 20000,
                "Fc_mean_N": fc, "Ff_mean_N": 0.5 * fc, "chip_thickness_m": 0.5e-3, "n_particles": 100 * n,
                "n_steps": 1000 * n})
        rows, summaries = self.sweep.analyse(jobs)
        s = summaries[0]
        self.assertEqual(s["Fc"]["status"], sl.EXTRAPOLATED)
        self.assertLess(abs(s["Fc"]["f_inf"] - 900.0), 1e-7)  # Fc = 900 + 180 (h/h5)^1 exactly
        # errors 20 %, 14.3 %, 10 %, 7.1 %: the cheapest within 10 % is r10, within 5 % none
        self.assertEqual(s["cheapest_0.1"], "r10")
        self.assertIsNone(s["cheapest_0.05"])
        md = self.sweep.markdown(rows, summaries, "test")
        self.assertIn("| orthogonal | SPH.NO.F | 5, 7, 10, 14 | 900.0 | 1.00 |", md)
        self.assertEqual(s["chip"]["status"], sl.STALLED)  # constant chip: no order, finest as reference
        os.environ["MPLBACKEND"] = "Agg"
        paths = self.sweep.figures(rows, summaries, os.path.join(self.tmp, "fig"))
        for p in paths:
            self.assertGreater(os.path.getsize(p), 1000)

    def test_run_stopped_after_its_window_is_used_and_one_stopped_inside_is_not(self):
        # exit 3 with the failed check at t = 0.2 ms, after the window (ends 0.15 ms): means used;
        # the same run stopped at t = 0.1 ms (inside the window) is a failure
        out = os.path.join(self.tmp, "out")
        jobs = self.sweep.plan(out, "/nonexistent", ["rotational"], ["sph"], [5, 7, 10])
        self.sweep.write_job_files(jobs, out)
        for j, t_stop in zip(jobs, (None, 2.0e-4, 1.0e-4)):
            n = j["resolution"]
            status = "completed" if t_stop is None else (
                "unstable: health check 'density ratio' failed at step 9 (t = %g s), particle 1" % t_stop)
            self.sweep.write_json(os.path.join(j["dir"], "result.json"), {
                "scene": j["scene"], "model": j["model"], "label": j["label"], "cf": None, "resolution": n,
                "args": j["args"], "rc": 0 if t_stop is None else 3, "final": True, "status": status,
                "dx_m": 2e-4 / n, "wall_s": 10.0 * n, "particle_steps_per_s": 1e6, "max_rss_kib": 20000,
                "Fc_mean_N": 10.0 + n, "Ff_mean_N": 1.0, "n_particles": 100 * n, "n_steps": 1000 * n,
                "steady_window_start_s": 5e-5, "steady_window_end_s": 1.5e-4})
        rows, summaries = self.sweep.analyse(jobs)
        self.assertEqual([r["outcome"] for r in rows],
                         ["completed", "stopped after the window (exit 3)", "failed (exit 3)"])
        self.assertEqual(rows[1]["Fc_N"], 17.0)
        self.assertIsNone(rows[2]["Fc_N"])
        self.assertEqual(summaries[0]["completed"], [5, 7])
        self.assertEqual(summaries[0]["failed"], [10])
        self.assertIn("1 stopped by a health check after the steady window", self.sweep.markdown(rows, summaries, "t"))

    def test_dry_run_and_slurm(self):
        out = os.path.join(self.tmp, "out")
        import contextlib
        import io
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            rc = self.sweep.main(["--dry-run", "--out", out, "--driver", "/nonexistent"])
        self.assertEqual(rc, 0)
        lines = [ln for ln in buf.getvalue().splitlines() if not ln.startswith("#")]
        self.assertEqual(len(lines), 2 * 3 * 7)
        self.assertTrue(all("--threads 1" in ln for ln in lines))
        drv = self.fake_driver("exit 0")
        slurm = os.path.join(self.tmp, "sweep.sbatch")
        with contextlib.redirect_stdout(io.StringIO()):
            self.assertEqual(self.sweep.main(["--slurm", slurm, "--out", out, "--driver", drv]), 0)
        with open(slurm) as fh:
            text = fh.read()
        self.assertIn("#SBATCH --array=0-41", text)
        with open(os.path.join(out, "jobs.txt")) as fh:
            self.assertEqual(len(fh.read().splitlines()), 42)
        # the array reads its own frozen copy of the list, which a later sweep.py run does not reorder
        self.assertIn(slurm + ".jobs.txt", text)
        with open(slurm + ".jobs.txt") as fh:
            self.assertEqual(len(fh.read().splitlines()), 42)

    def test_report_only_and_rewrites_leave_a_running_sweeps_list_alone(self):
        # A sweep's GNU parallel reads jobs.txt lazily while it runs. A --report-only call (e.g. to look at
        # partial results) must not touch it, and a new list must replace the file, not overwrite it in
        # place: an overwrite with another order once made parallel read a line from the middle
        # ("usr/bin/python3 ...", exit 127) and skip a job.
        out = os.path.join(self.tmp, "out")
        drv = self.fake_driver("exit 0")
        import contextlib
        import io
        with contextlib.redirect_stdout(io.StringIO()):
            self.assertEqual(self.sweep.main(["--slurm", os.path.join(self.tmp, "s.sbatch"), "--out", out,
                                              "--driver", drv]), 0)
        path = os.path.join(out, "jobs.txt")
        with open(path) as fh:
            before = fh.read()
        ino = os.stat(path).st_ino
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            self.assertEqual(self.sweep.main(["--report-only", "--order", "grid", "--out", out, "--driver", drv]), 0)
        self.assertEqual(os.stat(path).st_ino, ino)
        with open(path) as fh:
            self.assertEqual(fh.read(), before)
        # a reader that opened the old list keeps reading the old list after a rewrite in another order
        jobs = self.sweep.plan(out, drv, ["orthogonal", "rotational"], list(self.sweep.DEFAULT_MODELS),
                               [5, 7, 10, 14, 20, 28, 40])
        with open(path) as reader:
            first = reader.readline()
            self.sweep.write_job_files(list(reversed(jobs)), out)
            rest = reader.read()
        self.assertEqual(first + rest, before)
        with open(path) as fh:
            self.assertNotEqual(fh.read(), before)


if __name__ == "__main__":
    unittest.main()
