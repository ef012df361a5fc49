#!/usr/bin/python3
"""Tests of the study runner (bench/study/study.py, studylib.py) on a fake driver (no simulation).

The fake driver is a Python script that takes the real driver's --out/--restart/--overwrite and writes a run
file with the contract's root attributes and a force series derived from its options, so the runner's
bookkeeping (grid, outcomes, resume, signals, collect while running, tables, figures) is tested in seconds.
Runs with the real driver (GNU parallel and Slurm engines, scancel and restart) are tests/study_slurm.sh.

Run: /usr/bin/python3 -m unittest discover -s bench/study -p 'test_*.py' -v
"""
import contextlib
import io
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import study  # noqa: E402
import studylib as sl  # noqa: E402

FAKE = r'''#!/usr/bin/python3
# fake cutcompare: --mode ok|unstable|refuse|crash, --cf X, --rake-deg X, --ci on, --sleep S (run time),
# --stop-s S (time from SIGTERM to exit)
import os, signal, sys, time
import h5py, numpy as np
args = sys.argv[1:]
opt = {}
i = 0
while i < len(args):
    if i + 1 < len(args) and not args[i + 1].startswith("--"):
        opt[args[i][2:]] = args[i + 1]; i += 2
    else:
        opt[args[i][2:]] = True; i += 1
mode = opt.get("mode", "ok")
out = final = opt["out"]
if os.path.exists(final) and "overwrite" in opt:  # as the driver: stage beside an earlier result
    out = final[:-3] + ".partial.h5"
log = os.environ.get("FAKE_SIGNAL_LOG")
got = []
def on_term(sig, _):
    got.append(sig)
    signal.signal(sig, signal.SIG_DFL)  # like SA_RESETHAND: a second signal of this kind ends the process
    if log:
        with open(log, "a") as fh:
            fh.write("caught %d\n" % sig)
signal.signal(signal.SIGTERM, on_term)
signal.signal(signal.SIGINT, on_term)
if mode == "refuse":
    sys.stderr.write("cutcompare: error: --mode refuse: allowed ok\n"); sys.exit(2)
if mode == "crash":
    sys.exit(139)
cf = float(opt.get("cf", 0.0)); rake = float(opt.get("rake-deg", 17.5))
t0 = 0.0
if "restart" in opt:
    with open(opt["restart"]) as fh:
        t0 = float(fh.read())
n = 50
t = np.linspace(0.0, 1e-4, n)
fc = 900.0 + 500.0 * cf - 4.0 * rake + 10.0 * np.sin(t * 1e5)
ff = 100.0 + 50.0 * cf + np.cos(t * 1e5)
sleep = float(opt.get("sleep", 0.0))
stem = final[:-3]
start = time.time()
while time.time() - start < sleep - t0:  # a continued run has the rest to go
    if got:
        time.sleep(float(opt.get("stop-s", 0.0)))  # finishing the step and writing the restart file takes time
        with open(stem + ".restart", "w") as fh:
            fh.write("%r" % (t0 + time.time() - start))
        with h5py.File(out, "w") as f:
            f.attrs["status"] = "interrupted"
            f.create_group("force")
            for k, v in (("t_s", t[:1]), ("Fc_N", fc[:1]), ("Ff_N", ff[:1])):
                f["force"][k] = v
        sys.exit(128 + got[0])
    time.sleep(0.05)
with h5py.File(out, "w") as f:
    f.attrs["scene"] = "orthogonal"; f.attrs["tool"] = opt.get("tool", "fem"); f.attrs["resolution"] = 4
    f.attrs["dx_m"] = 1e-4; f.attrs["n_particles"] = 1234; f.attrs["n_steps"] = 567; f.attrs["wall_s"] = 0.25
    f.attrs["git_commit"] = "abc123"; f.attrs["cutcompare_version"] = "fake"
    # an unstable run stopped after its steady window still has window means: they must not be counted
    f.attrs["Fc_mean_N"] = float(fc.mean()); f.attrs["Ff_mean_N"] = float(ff.mean())
    if mode == "unstable":
        f.attrs["status"] = "unstable: health check 'density ratio' failed at step 9 (t = 5e-05 s), particle 1"
    else:
        f.attrs["status"] = "completed"
        f.attrs["chip_thickness_m"] = 0.5e-3 + 1e-4 * cf
        if opt.get("ci") == "on":
            f.attrs["Fc_ci95_N"] = 3.5; f.attrs["Ff_ci95_N"] = 1.25
        if opt.get("ci") in ("on", "blocks-only"):  # the driver's block lengths (a count, not an interval)
            f.attrs["Fc_ci95_block_samples"] = 142; f.attrs["Ff_ci95_block_samples"] = 111
    f.create_group("force")
    f["force"]["t_s"] = t; f["force"]["Fc_N"] = fc; f["force"]["Ff_N"] = ff
if out != final and mode != "unstable":  # only a completed run is renamed onto the final name
    os.replace(out, final)
if "restart" in opt:
    os.remove(opt["restart"])
sys.exit(3 if mode == "unstable" else 0)
'''


def read(path):
    with open(path) as fh:
        return fh.read()


def quiet(fn, *a):
    with contextlib.redirect_stdout(io.StringIO()) as out, contextlib.redirect_stderr(io.StringIO()) as err:
        rc = fn(*a)
    return rc, out.getvalue(), err.getvalue()


class StudyFile(unittest.TestCase):
    def test_product_union_exclude_set_and_dedupe(self):
        st = sl.parse_study('''
[base]
scene = "orthogonal"
threads = 1
quiet = true
[[grid]]
tool = ["fem"]
cf = [0, 0.17, 0.3]
rake-deg = [5, 17.5]
[[grid]]
tool = ["sph"]
rake-deg = [5, 17.5, 5]
[[exclude]]
cf = 0.3
rake-deg = [5]
[[set]]
when = { rake-deg = 17.5 }
options = { length-mm = 3.2 }
''')
        jobs = sl.expand(st)
        # 3 x 2 FE points minus (0.3, 5), plus 2 SPH (the repeated rake 5 is one job)
        self.assertEqual(len(jobs), 3 * 2 - 1 + 2)
        self.assertNotIn({"tool": "fem", "cf": 0.3, "rake-deg": 5}, [j["coords"] for j in jobs])
        for j in jobs:
            self.assertEqual(j["options"]["scene"], "orthogonal")
            self.assertEqual("length-mm" in j["options"], j["coords"]["rake-deg"] == 17.5)
            self.assertEqual("cf" in j["coords"], j["coords"]["tool"] == "fem")
        self.assertEqual(jobs[0]["name"], "tool-fem_cf-0_rake-deg-5")
        self.assertEqual(sl.option_args(jobs[0]["options"]),
                         ["--scene", "orthogonal", "--threads", "1", "--quiet", "--tool", "fem", "--cf", "0",
                          "--rake-deg", "5"])
        self.assertEqual(sl.swept(jobs), ["tool", "cf", "rake-deg"])

    def test_job_dir_template(self):
        st = sl.parse_study('[study]\njob-dir = "{scene}/{tool}{cf}/r{resolution:03d}"\n'
                            '[[grid]]\nscene = ["rotational"]\ntool = ["sph"]\nresolution = [5]\n'
                            '[[grid]]\nscene = ["rotational"]\ntool = ["fem"]\ncf = [0, 0.17]\nresolution = [40]\n')
        self.assertEqual([j["name"] for j in sl.expand(st)],
                         ["rotational/sph/r005", "rotational/fem0/r040", "rotational/fem0.17/r040"])
        st = sl.parse_study('[study]\njob-dir = "{tool}"\n[grid]\ntool = ["fem"]\ncf = [0, 0.1]\n')
        with self.assertRaisesRegex(sl.StudyError, "two jobs get the directory 'fem'"):
            sl.expand(st)
        st = sl.parse_study('[study]\njob-dir = "../{tool}"\n[grid]\ntool = ["fem"]\n')
        with self.assertRaisesRegex(sl.StudyError, "inside the study directory"):
            sl.expand(st)

    def test_bad_files_name_the_field(self):
        cases = [('[grid]\ncf = []\n', r"\[grid\].cf: must be a non-empty list"),
                 ('[grid]\ncf = 0.1\n', r"\[grid\].cf: must be a non-empty list"),
                 ('[base]\nout = "x"\n[grid]\ncf = [0]\n', r"\[base\].out: set by the runner"),
                 ('[base]\n"--cf" = 1\n[grid]\ncf = [0]\n', r"not a driver option name"),
                 ('[bases]\n[grid]\ncf = [0]\n', r"unknown top-level key\(s\) bases"),
                 ('[base]\nscene = "orthogonal"\n', r"\[grid\]: missing"),
                 ('[grid]\ncf = [0]\n[[exclude]]\ncf = 0\n', r"leave no job"),
                 ('[grid]\ncf = [0]\n[[set]]\nwhen = {cf = 0}\n', r"\[\[set\]\] #1: needs `options"),
                 ('[grid\n', r"not valid TOML"),
                 ('[study]\nname = "a b"\n[grid]\ncf = [0]\n', r"\[study\] name")]
        for text, msg in cases:
            with self.assertRaisesRegex(sl.StudyError, msg, msg=text):
                sl.expand(sl.parse_study(text))

    def test_values_and_legacy_args(self):
        self.assertTrue(sl.same_options({"cf": 0, "t-end-ms": 0.2, "quiet": True},
                                        sl.args_options(["--cf", "0", "--t-end-ms", "0.2", "--quiet"])))
        self.assertFalse(sl.same_options({"cf": 0.17}, sl.args_options(["--cf", "0.1"])))
        self.assertTrue(sl.same_options({"cf": 0.0, "xsph": False}, {"cf": 0}))
        self.assertEqual(sl.value_text(0.1 + 0.2), "0.30000000000000004")  # shortest round trip, not %g

    def test_example_studies_parse(self):
        # the examples: their job counts are part of what docs/studies.md says about them
        counts = {"resolution.toml": 42, "cf_rake.toml": 15, "equivalent_cf.toml": 9, "materials.toml": 6,
                  "wall_state.toml": 11, "sph_density_bound.toml": 2, "precision.toml": 36}
        for f, n in counts.items():
            self.assertEqual(len(sl.expand(sl.load_study(os.path.join(HERE, "examples", f)))), n, f)


class Runner(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="study_test_")
        self.drv = os.path.join(self.tmp, "fake_driver")
        with open(self.drv, "w") as fh:
            fh.write(FAKE)
        os.chmod(self.drv, 0o755)
        self.out = os.path.join(self.tmp, "out")
        for k in (study.ENV_FORCE, study.ENV_DEADLINE, "FAKE_SIGNAL_LOG"):
            os.environ.pop(k, None)
        os.environ["MPLBACKEND"] = "Agg"

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def write_study(self, text, name="s.toml"):
        p = os.path.join(self.tmp, name)
        with open(p, "w") as fh:
            fh.write(text)
        return p

    def main(self, *args):
        return quiet(study.main, list(args) + ["--driver", self.drv, "--out", self.out])

    def table(self):
        return study.read_csv(os.path.join(self.out, "study.csv"))

    def test_outcomes_are_listed_and_only_completed_jobs_counted(self):
        s = self.write_study('[base]\ntool = "fem"\n[grid]\nmode = ["ok", "unstable", "refuse", "crash"]\n'
                             'cf = [0, 0.3]\n')
        rc, out, err = self.main("run", s, "--serial")
        self.assertEqual(rc, 0, err)
        rows = {r["job"]: r for r in self.table()}
        self.assertEqual(len(rows), 8)
        ok = rows["mode-ok_cf-0.3"]
        self.assertEqual(ok["outcome"], sl.COMPLETED)
        # the fake's Fc = 900 + 500 cf - 4 rake + 10 sin(...): the table carries the file's value exactly
        import h5py
        with h5py.File(os.path.join(self.out, "mode-ok_cf-0.3", "run.h5"), "r") as f:
            self.assertEqual(float(ok["Fc_N"]), float(f.attrs["Fc_mean_N"]))
        self.assertAlmostEqual(float(ok["chip_thickness_mm"]), 0.53, delta=1e-12)
        for cf in ("0", "0.3"):
            u, r, c = rows["mode-unstable_cf-" + cf], rows["mode-refuse_cf-" + cf], rows["mode-crash_cf-" + cf]
            self.assertEqual(u["outcome"], sl.UNSTABLE)
            self.assertIn("density ratio", u["reason"])
            self.assertEqual(r["outcome"], sl.REFUSED)
            self.assertIn("--mode refuse: allowed ok", r["reason"])
            self.assertEqual(c["outcome"], sl.INTERRUPTED)  # exit 139: not final, rerun next time
            self.assertIn("exit 139", c["reason"])
            for x in (u, r, c):  # no value is taken from a job that did not complete
                self.assertEqual((x["Fc_N"], x["Ff_N"], x["chip_thickness_mm"]), ("", "", ""))
        md = read(os.path.join(self.out, "study.md"))
        self.assertIn("Not counted", md)
        self.assertIn("`mode-unstable_cf-0` unstable (exit 3)", md)
        self.assertIn("none of the run files carries a `*ci95*` root attribute", md)
        self.assertNotIn("Fc_ci95_N", self.table()[0])
        # one figure per swept parameter
        for p in ("mode", "cf"):
            self.assertGreater(os.path.getsize(os.path.join(self.out, "fig_%s.png" % p)), 1000)
        # per job: command, executable sha256, git commit of the driver and of the runner
        r = study.read_json(os.path.join(self.out, "mode-ok_cf-0", "result.json"))
        self.assertEqual(r["driver_sha256"], study.sha256_file(self.drv))
        self.assertIn("--mode ok", r["command"])
        self.assertEqual(r["attrs"]["git_commit"], "abc123")
        self.assertIn("runner_git_commit", r)

    def test_confidence_intervals_carried_when_the_file_has_them(self):
        s = self.write_study('[base]\nci = "on"\n[grid]\ncf = [0, 0.1]\n')
        self.assertEqual(self.main("run", s, "--serial")[0], 0)
        rows = self.table()
        self.assertEqual([r["Fc_ci95_N"] for r in rows], ["3.5", "3.5"])
        self.assertEqual([r["Ff_ci95_N"] for r in rows], ["1.25", "1.25"])
        md = read(os.path.join(self.out, "study.md"))
        self.assertIn("± 3.5", md)
        self.assertIn("`Fc_ci95_N`", md)

    def test_block_lengths_are_not_shown_as_intervals(self):
        # fewer than 4 blocks in the steady window: the driver writes the block length but no interval;
        # the report must show no interval (it once showed "939.5 ± 142.0", 142 being the block length)
        s = self.write_study('[base]\nci = "blocks-only"\n[grid]\ncf = [0, 0.1]\n')
        self.assertEqual(self.main("run", s, "--serial")[0], 0)
        self.assertNotIn("Fc_ci95_block_samples", self.table()[0])
        md = read(os.path.join(self.out, "study.md"))
        self.assertNotIn("± 142", md)
        self.assertNotIn("±", md.split("| cf |")[-1].split("\n\n")[0])
        self.assertIn("none of the run files carries a `*ci95*` root attribute", md)

    def test_resume_skips_done_jobs_and_reruns_failed_ones(self):
        s = self.write_study('[grid]\nmode = ["ok", "crash"]\n')
        self.main("run", s, "--serial")
        self.main("run", s, "--serial")
        logs = {m: read(os.path.join(self.out, "mode-" + m, "driver.log")).count("# ") for m in ("ok", "crash")}
        self.assertEqual(logs, {"ok": 1, "crash": 2})
        self.main("run", s, "--serial", "--force")
        self.assertEqual(read(os.path.join(self.out, "mode-ok", "driver.log")).count("# "), 2)
        # the same directory with other options is refused, nothing written
        s2 = self.write_study('[base]\ncf = 0.5\n[grid]\nmode = ["ok"]\n', "s2.toml")
        rc, out, err = self.main("run", s2, "--serial")
        self.assertEqual(rc, 2)
        self.assertIn("holds a result for other options", err)

    def test_sigterm_writes_restart_and_the_next_run_continues(self):
        s = self.write_study('[grid]\nsleep = [30]\n')
        p = subprocess.Popen([study.PY, study.SELF, "run", s, "--serial", "--driver", self.drv, "--out",
                              self.out], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, start_new_session=True)
        d = os.path.join(self.out, "sleep-30")
        self.wait_for(lambda: os.path.exists(os.path.join(d, "driver.log")))
        time.sleep(1.0)
        os.killpg(p.pid, signal.SIGTERM)  # the engine's process group: the wrapper forwards one SIGTERM
        p.communicate(timeout=60)
        r = study.read_json(os.path.join(d, "result.json"))
        self.assertEqual(r["rc"], 143)
        self.assertFalse(r["final"])
        self.assertTrue(os.path.exists(os.path.join(d, "run.restart")))
        job = study.read_json(os.path.join(d, "job.json"))
        self.assertEqual(study.job_state(job), "interrupted")
        rows = {x["job"]: x for x in quiet(study.collect, study.plan(sl.load_study(s), self.out, self.drv),
                                           sl.load_study(s), self.out, self.out, "t")[0][0]}
        self.assertEqual(rows["sleep-30"]["outcome"], sl.INTERRUPTED)

    def wait_for(self, cond, timeout=30.0):
        t0 = time.time()
        while not cond():
            if time.time() - t0 > timeout:
                self.fail("timed out")
            time.sleep(0.05)

    def start_wrapper(self, sleep=30, mode="ok"):
        # the fake takes 4 s from the signal to its exit, as a large run writing its restart file: a second
        # SIGTERM (a wrapper that forwards one regardless would do so after FORWARD_AFTER_S = 2 s) would end
        # it without one
        s = self.write_study('[base]\nstop-s = 4\nmode = "%s"\n[grid]\nsleep = [%d]\n' % (mode, sleep))
        jobs = study.plan(sl.load_study(s), self.out, self.drv)
        study.write_job_files(jobs, self.out)
        log = os.path.join(self.tmp, "signals.log")
        env = dict(os.environ, FAKE_SIGNAL_LOG=log)
        w = subprocess.Popen([study.PY, study.SELF, "--run-job", jobs[0]["dir"]], env=env,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        self.wait_for(lambda: self._driver_pid(w.pid) is not None)
        drv = self._driver_pid(w.pid)
        self.wait_for(lambda: (study._caught_mask(drv) or 0) & study.SIG_BITS == study.SIG_BITS)
        return w, drv, jobs[0]["dir"], log

    @staticmethod
    def _driver_pid(pid):
        try:
            with open("/proc/%d/task/%d/children" % (pid, pid)) as fh:
                kids = [int(x) for x in fh.read().split()]
            return kids[0] if kids else None
        except OSError:
            return None

    def test_wrapper_forwards_one_sigterm(self):
        w, drv, d, log = self.start_wrapper()
        os.kill(w.pid, signal.SIGTERM)
        w.wait(timeout=30)
        self.assertEqual(read(log), "caught 15\n")
        self.assertEqual(study.read_json(os.path.join(d, "result.json"))["rc"], 143)
        self.assertTrue(os.path.exists(os.path.join(d, "run.restart")))

    def test_job_signalled_as_a_whole_driver_gets_one_sigterm(self):
        # Slurm's scancel signals every process of the job: the driver must not get a second SIGTERM from the
        # wrapper (it would end at once, without its restart file)
        w, drv, d, log = self.start_wrapper()
        os.kill(drv, signal.SIGTERM)
        os.kill(w.pid, signal.SIGTERM)
        w.wait(timeout=30)
        self.assertEqual(read(log), "caught 15\n")
        r = study.read_json(os.path.join(d, "result.json"))
        self.assertEqual((r["rc"], r["segments"][-1]["stopped_by"]), (143, "SIGTERM"))
        self.assertTrue(os.path.exists(os.path.join(d, "run.restart")))

    def test_restart_continues_the_interrupted_job(self):
        w, drv, d, log = self.start_wrapper(sleep=6)
        os.kill(w.pid, signal.SIGTERM)
        w.wait(timeout=30)
        self.assertEqual(quiet(study.run_job, d)[0], 0)
        r = study.read_json(os.path.join(d, "result.json"))
        self.assertEqual((r["rc"], r["status"]), (0, "completed"))
        self.assertEqual([s["restart"] for s in r["segments"]], [False, True])
        self.assertIn("--restart", r["command"])
        self.assertFalse(os.path.exists(os.path.join(d, "run.restart")))

    def test_a_continued_run_stopped_by_a_health_check_is_its_result(self):
        # the driver stages a continued run beside the interrupted leg's file and renames it only when it
        # completes; a continued leg stopped by a health check (exit 3) left the interrupted file as the
        # job's result (status "interrupted", no window means): the rotational SPH.NO.F r20 sweep job was
        # reported "failed (exit 3)" although it had stopped after its steady window
        w, drv, d, log = self.start_wrapper(sleep=6, mode="unstable")
        os.kill(w.pid, signal.SIGTERM)
        w.wait(timeout=30)
        import h5py
        with h5py.File(os.path.join(d, "run.h5"), "r") as f:
            self.assertEqual(f.attrs["status"], "interrupted")
        self.assertEqual(quiet(study.run_job, d)[0], 0)
        r = study.read_json(os.path.join(d, "result.json"))
        self.assertEqual(r["rc"], 3)
        self.assertTrue(r["final"])
        self.assertEqual(r["run_file"], "run.partial.h5")
        self.assertTrue(r["status"].startswith("unstable: health check"), r["status"])
        self.assertIn("Fc_mean_N", r["attrs"])
        self.assertEqual([s["restart"] for s in r["segments"]], [False, True])

    def test_a_forced_rerun_stopped_by_a_health_check_is_its_result(self):
        # the same staging when a job is run again beside its earlier result (--force, new options): the
        # rerun stopped by a health check must not be reported with the earlier run's file and status
        s = self.write_study('[base]\nmode = "ok"\n[grid]\ncf = [0]\n')
        self.assertEqual(self.main("run", s, "--serial")[0], 0)
        s2 = self.write_study('[base]\nmode = "unstable"\n[grid]\ncf = [0]\n', "s2.toml")
        self.assertEqual(self.main("run", s2, "--serial", "--force")[0], 0)
        r = study.read_json(os.path.join(self.out, "cf-0", "result.json"))
        self.assertEqual((r["rc"], r["run_file"]), (3, "run.partial.h5"))
        self.assertTrue(r["status"].startswith("unstable: health check"), r["status"])
        self.assertIn("--mode unstable", r["command"])

    @unittest.skipUnless(shutil.which("parallel"), "GNU parallel not installed (apt-get install parallel)")
    def test_collect_while_jobs_run_corrupts_nothing(self):
        # A study's GNU parallel reads jobs.txt lazily while it runs, and each wrapper reads its job.json. A
        # collect (to look at partial results) must touch neither; its own outputs are replaced by rename.
        s = self.write_study('[grid]\ncf = [0, 0.1, 0.2, 0.3, 0.4, 0.5]\nsleep = [1]\n')
        p = subprocess.Popen([study.PY, study.SELF, "run", s, "--jobs", "2", "--driver", self.drv, "--out",
                              self.out], stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
        path = os.path.join(self.out, "jobs.txt")
        self.wait_for(lambda: os.path.exists(path))
        ino, text = os.stat(path).st_ino, read(path)
        specs = {d: os.stat(os.path.join(self.out, d, "job.json")).st_mtime_ns for d in os.listdir(self.out)
                 if os.path.isdir(os.path.join(self.out, d))}
        partial = []
        while p.poll() is None:
            rc, out, err = self.main("collect", s)
            self.assertEqual(rc, 0, err)
            partial.append(sum(r["outcome"] == sl.COMPLETED for r in self.table()))
        self.assertEqual(p.returncode, 0, p.stdout.read())
        self.assertEqual((os.stat(path).st_ino, read(path)), (ino, text))
        self.assertEqual({d: os.stat(os.path.join(self.out, d, "job.json")).st_mtime_ns for d in specs}, specs)
        self.assertTrue(any(n < 6 for n in partial))  # the collector did run while jobs ran
        rows = self.table()
        self.assertEqual([r["outcome"] for r in rows], [sl.COMPLETED] * 6)
        joblog = read(os.path.join(self.out, "joblog.txt")).splitlines()[1:]
        self.assertEqual(len(joblog), 6)
        self.assertTrue(all(ln.split("\t")[6] == "0" for ln in joblog))  # every job exit value 0

    def test_a_second_run_in_the_same_directory_is_refused(self):
        # two runs sharing one directory replace each other's jobs.txt while their engines read it (two
        # sweep.py runs of different models once ran one job twice and the other not at all): while one run
        # holds the directory's lock, another run is refused (exit 2, the directory named), writes no job
        # list and runs nothing; once the lock is free the same command runs
        s = self.write_study('[grid]\ncf = [0, 0.1]\n')
        with study.run_lock(self.out):
            rc, out, err = self.main("run", s, "--serial")
            self.assertEqual(rc, study.EXIT_BAD_INPUT)
            self.assertIn("another study.py or sweep.py run is using this directory (pid %d)" % os.getpid(), err)
            self.assertFalse(os.path.exists(os.path.join(self.out, "jobs.txt")))
            self.assertEqual(self.main("slurm", s)[0], study.EXIT_BAD_INPUT)
            self.assertEqual(self.main("collect", s)[0], 0)  # reading results takes no lock
        self.assertEqual(self.main("run", s, "--serial")[0], 0)
        self.assertEqual([r["outcome"] for r in self.table()], [sl.COMPLETED] * 2)

    def test_rewritten_job_list_leaves_a_reader_of_the_old_one_alone(self):
        # an overwrite in place of jobs.txt with another order once made a running GNU parallel read a line
        # from the middle ("usr/bin/python3 ...", exit 127) and skip a job: the list is replaced by rename
        s = self.write_study('[grid]\ncf = [0, 0.1, 0.2, 0.3]\n')
        jobs = study.plan(sl.load_study(s), self.out, self.drv)
        path = study.write_job_files(jobs, self.out)
        before = read(path)
        with open(path) as reader:
            first = reader.readline()
            study.write_job_files(list(reversed(jobs)), self.out)
            rest = reader.read()
        self.assertEqual(first + rest, before)
        self.assertNotEqual(read(path), before)

    def test_slurm_script_and_compare(self):
        s = self.write_study('[study]\nname = "tiny"\n[base]\nthreads = 2\n[grid]\ncf = [0, 0.1, 0.2]\n')
        self.assertEqual(self.main("run", s, "--serial")[0], 0)
        full = os.path.join(self.tmp, "full.csv")
        shutil.copy(os.path.join(self.out, "study.csv"), full)
        shutil.rmtree(os.path.join(self.out, "cf-0.1"))
        rc, out, err = self.main("slurm", s, "--sbatch=--partition=debug", "--time-min", "5")
        self.assertEqual(rc, 0, err)
        script = [ln.split()[1] for ln in out.splitlines() if ln.startswith("wrote")][0]
        text = read(script)
        self.assertIn("#SBATCH --array=0-0", text)  # only the job still to run
        self.assertIn("#SBATCH --cpus-per-task=2", text)
        self.assertIn("#SBATCH --partition=debug", text)
        self.assertIn("#SBATCH --time=5", text)
        frozen = script.replace(".sbatch", ".jobs.txt")
        self.assertEqual(read(frozen).split()[-1], os.path.join(self.out, "cf-0.1"))
        self.assertEqual(self.main("collect", s)[0], 0)
        a = os.path.join(self.tmp, "a.csv")
        b = os.path.join(self.out, "study.csv")
        shutil.copy(b, a)
        # the array task's command, run here as Slurm would: then the table equals the serial engine's
        env = dict(os.environ, SLURM_ARRAY_TASK_ID="0", SLURM_ARRAY_JOB_ID="77")
        subprocess.run(["bash", script], env=env, check=True, stdout=subprocess.DEVNULL)
        self.assertEqual(self.main("collect", s)[0], 0)
        rc, out, _ = quiet(study.main, ["compare", a, b])
        self.assertEqual(rc, 1)  # a lacks cf-0.1's results
        self.assertIn("cf-0.1: outcome 'not run' != 'completed'", out)
        self.assertEqual(quiet(study.main, ["compare", full, b])[0], 0)
        self.assertEqual(study.read_json(os.path.join(self.out, "cf-0.1", "result.json"))["segments"][0]["slurm_job"],
                         "77_0")
        a = full
        # a changed result is found
        rows = read(a).replace(self.table()[0]["Fc_N"], "1.0", 1)
        with open(a, "w") as fh:
            fh.write(rows)
        rc, out, _ = quiet(study.main, ["compare", a, b])
        self.assertEqual(rc, 1)
        self.assertIn("Fc_N", out)

    def test_bad_input_exit_2_and_nothing_written(self):
        s = self.write_study('[grid]\ncf = []\n')
        rc, out, err = self.main("run", s, "--serial")
        self.assertEqual(rc, 2)
        self.assertIn("[grid].cf: must be a non-empty list", err)
        self.assertFalse(os.path.exists(self.out))
        s = self.write_study('[grid]\ncf = [0]\n')
        rc, out, err = quiet(study.main, ["run", s, "--driver", "/nonexistent", "--out", self.out])
        self.assertEqual(rc, 2)
        self.assertIn("--driver /nonexistent: not found", err)
        self.assertFalse(os.path.exists(self.out))
        rc, out, err = self.main("run", s, "--jobs", "0")
        self.assertEqual(rc, 2)
        self.assertIn("--jobs 0: allowed 1..1024", err)


if __name__ == "__main__":
    unittest.main()
