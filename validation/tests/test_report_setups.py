#!/usr/bin/python3
"""report.py with two set-ups (--setup both): runs classified by their root attributes, scenes whose set-ups
share their runs reported once, the set-ups side by side, the equivalent-CF tables copied, every figure
stamped with its command. Synthetic files (validation/synth.py), no driver.
Run:  /usr/bin/python3 -m unittest discover -s validation/tests -p 'test_report_setups.py' -v
"""
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
VALIDATION = os.path.join(HERE, "..")
sys.path.insert(0, VALIDATION)
import h5io  # noqa: E402
import pipeline  # noqa: E402
import report  # noqa: E402
import synth  # noqa: E402

FEED_M = synth.ORTHO["feed_mm"] * 1e-3


def _script(*args):
    p = subprocess.run([sys.executable, os.path.join(VALIDATION, "report.py")] + list(args), capture_output=True,
                       text=True, env=dict(os.environ, MPLBACKEND="Agg"))
    return p.returncode, p.stdout + p.stderr


def _sph_attrs(setup="default"):
    """The SPH.NO.F root attributes of a run of ``setup`` (its --sph-tool-state and --sph-tool-viscosity)."""
    o = report.setup_options(setup, "orthogonal", "sph")
    return lambda key: ({"sph_tool_state": o["sph-tool-state"], "sph_tool_viscosity": o["sph-tool-viscosity"]}
                        if key[0] == "sph" else {})


def _sph_rotational(d, setup, **kw):
    """Only the SPH.NO.F file of synth.write_rotational with ``setup``'s SPH.NO.F options, in directory d (the FE
    runs are the same in every set-up: one copy of them is written elsewhere)."""
    tmp = tempfile.mkdtemp(prefix="cc_rot_all_")  # outside every directory a report reads
    paths = synth.write_rotational(tmp, attrs=_sph_attrs(setup), **kw)
    os.makedirs(d, exist_ok=True)
    sph = [p for p in paths if os.path.basename(p).startswith("rotational_sph")]
    shutil.move(sph[0], os.path.join(d, os.path.basename(sph[0])))
    shutil.rmtree(tmp)
    return os.path.join(d, os.path.basename(sph[0]))


class SetupClassificationTest(unittest.TestCase):
    """run_in_setup on files whose attributes are known."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        d = cls.tmp.name
        cls.rb = [h5io.Run(p) for p in synth.write_orthogonal(os.path.join(d, "rb"), resolution=6, attrs=lambda k: dict(
            _sph_attrs("default")(k), support="right-bottom"))]
        cls.r = [h5io.Run(p) for p in synth.write_orthogonal(os.path.join(d, "r"), resolution=6, attrs=lambda k: dict(
            _sph_attrs("paper")(k), support="right"))]
        cls.legacy = [h5io.Run(p) for p in synth.write_orthogonal(os.path.join(d, "legacy"), resolution=6, attrs={
            "support": None, "sph_tool_state": None, "sph_tool_viscosity": None})]
        # rule A1 without the tool-pair viscosity: the wall of neither set-up
        cls.extrap = [h5io.Run(p) for p in synth.write_orthogonal(
            os.path.join(d, "ex"), resolution=6, attrs=lambda k: dict(
                {"sph_tool_state": "evolved", "sph_tool_viscosity": "off"} if k[0] == "sph" else {},
                support="right-bottom"))]
        cls.rot = [h5io.Run(p) for p in synth.write_rotational(os.path.join(d, "rot"), resolution=6,
                                                               attrs=_sph_attrs("default"))]
        cls.rot_paper_sph = h5io.Run(_sph_rotational(os.path.join(d, "rot_paper"), "paper", resolution=6))

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_support_decides_the_orthogonal_setup(self):
        for run in self.rb:
            self.assertTrue(report.run_in_setup(run, "default"), run.label)
            self.assertFalse(report.run_in_setup(run, "paper"), run.label)
        for run in self.r:
            self.assertFalse(report.run_in_setup(run, "default"), run.label)
            self.assertTrue(report.run_in_setup(run, "paper"), run.label)

    def test_files_without_the_attributes_are_the_old_right_only_clamp(self):
        for run in self.legacy:
            self.assertIsNone(run.attr("support"))
            self.assertTrue(report.run_in_setup(run, "paper"), run.label)
            self.assertFalse(report.run_in_setup(run, "default"), run.label)

    def test_another_wall_state_is_in_neither_setup(self):
        sph = [x for x in self.extrap if x.key[0] == "sph"]
        self.assertEqual(len(sph), 1)
        self.assertFalse(report.run_in_setup(sph[0], "default"))
        self.assertFalse(report.run_in_setup(sph[0], "paper"))

    def test_rotational_fe_runs_are_shared_and_sph_runs_follow_their_wall(self):
        # the set-ups differ in the rotational scene only in SPH.NO.F's wall (no support option there)
        for run in self.rot:
            in_default, in_paper = report.run_in_setup(run, "default"), report.run_in_setup(run, "paper")
            self.assertTrue(in_default, run.label)
            self.assertEqual(in_paper, run.key[0] == "fem", run.label)
        self.assertTrue(report.run_in_setup(self.rot_paper_sph, "paper"))
        self.assertFalse(report.run_in_setup(self.rot_paper_sph, "default"))
        found = report.group_by_setup(self.rb + self.r + self.rot + [self.rot_paper_sph], ["orthogonal", "rotational"],
                                      {"orthogonal": [6], "rotational": [6]}, ["default", "paper"])
        self.assertEqual(sorted(found), [("orthogonal", "default"), ("orthogonal", "paper"),
                                         ("rotational", "default"), ("rotational", "paper")])
        self.assertEqual({r.path for r in found[("orthogonal", "paper")][6].values()}, {r.path for r in self.r})
        self.assertEqual({r.path for r in found[("rotational", "paper")][6].values()},
                         {r.path for r in self.rot if r.key[0] == "fem"} | {self.rot_paper_sph.path})

    def test_parse_setups(self):
        self.assertEqual(report.parse_setups("both"), ["default", "paper"])
        self.assertEqual(report.parse_setups("paper"), ["paper"])
        with self.assertRaises(pipeline.BadInput):
            report.parse_setups("fancy")

    def test_study_runs_a_job_two_setups_share_once(self):
        # orthogonal: 3 models x 2 set-ups; rotational: the FE jobs are the same in both set-ups (run once), the
        # SPH.NO.F jobs differ in their wall: 4 jobs, not 6
        variants = {s: {t: [report.setup_options(n, s, t) for n in ("default", "paper")] for t in ("sph", "fem")}
                    for s in ("orthogonal", "rotational")}
        st = pipeline.scenes_study("t", {"orthogonal": ([10], {}), "rotational": ([6], {})}, "0,0.17",
                                   job_dir="{scene}_r{resolution}/{tool}{cf}_{support}{sph-tool-state}", variants=variants)
        _, studylib = pipeline._study_runner()
        jobs = studylib.expand(st)
        ortho = [j for j in jobs if j["options"]["scene"] == "orthogonal"]
        rot = [j for j in jobs if j["options"]["scene"] == "rotational"]
        self.assertEqual(len(ortho), 6)
        self.assertEqual(len(rot), 4)
        self.assertEqual(sorted(j["options"].get("support") for j in ortho), ["right"] * 3 + ["right-bottom"] * 3)
        self.assertTrue(all("support" not in j["options"] for j in rot))
        # the SPH.NO.F options go to SPH.NO.F jobs only (the driver refuses them for the FE tool)
        for j in jobs:
            self.assertEqual("sph-tool-state" in j["options"], j["options"]["tool"] == "sph", j["options"])


class SetupReportTest(unittest.TestCase):
    """The whole report on two orthogonal set-ups and one shared rotational set of runs."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        d = os.path.join(cls.tmp.name, "runs")
        # known swing and stand-off: +4 um (1 % of the feed) with the bottom held, -48 um (-12 %) without
        for sub, setup, support, doc in (("rb", "default", "right-bottom", 4e-6), ("r", "paper", "right", -48e-6)):
            synth.write_orthogonal(os.path.join(d, sub), resolution=10, attrs=lambda k, st=setup, s=support, e=doc: dict(
                _sph_attrs(st)(k), support=s, depth_of_cut_error_m=e, rake_standoff_m=0.04e-3 * 2.25,
                Fc_ci95_N=12.5))
        synth.write_rotational(os.path.join(d, "rot"), resolution=10, attrs=_sph_attrs("default"))
        _sph_rotational(os.path.join(d, "rot_paper"), "paper", resolution=10)
        cls.eq = os.path.join(cls.tmp.name, "EQ.md")
        with open(cls.eq, "w") as fh:
            fh.write("# Equivalent friction coefficient of SPH.NO.F\n\nGenerated by `validation/equivalent_cf.py "
                     "--from x` (test).\n\n## Resolution 10\n\n**Verdict:** test verdict 0.333.\n\n### FE tool "
                     "against CF\n\n| CF | Fc [N] |\n|---|---|\n| 0 | 738.5 |\n")
        cls.out = os.path.join(cls.tmp.name, "rep")
        cls.rc, cls.log = _script("--resolutions", "10", "--from", d, "--setup", "both", "--equivalent-cf", cls.eq,
                                  "--out", cls.out)
        with open(os.path.join(cls.out, "REPORT.md")) as fh:
            cls.md = fh.read()

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_exit_and_columns(self):
        self.assertEqual(self.rc, 0, self.log)
        for col in ("orthogonal r10 default", "orthogonal r10 paper", "rotational r10 default", "rotational r10 paper"):
            self.assertIn(col, self.md)
        self.assertIn("## Orthogonal cut, resolution 10, set-up paper", self.md)
        # the SPH.NO.F walls differ, so the rotational runs are not one shared set
        self.assertIn("## Rotational cut, resolution 10, set-up paper", self.md)
        self.assertNotIn("set-up default+paper", self.md)

    def test_side_by_side_swing_and_standoff(self):
        i = self.md.index("## Set-ups side by side (orthogonal)")
        part = self.md[i:self.md.index("\n## ", i + 5)]
        self.assertIn("| model | quantity | default | paper |", part)
        # depth_of_cut_error_m / feed: 4 um / 0.4 mm = 1 %, -48 um = -12 %; stand-off 2.25 dx; CI 12.5 N
        self.assertIn("| SPH.NO.F | depth-of-cut error, driver [% of feed] | 1 | -12 |", part)
        self.assertIn("| FE CF=0 | rake stand-off, driver [dx] | 2.25 | 2.25 |", part)
        self.assertRegex(part, r"\| FE CF=0.17 \| Fc, driver: mean \+- 95 % CI \[N\] \| 720\.0 \+- 12\.5 \|")

    def test_equivalent_cf_tables_are_copied(self):
        self.assertIn("## Equivalent friction coefficient of SPH.NO.F (from ", self.md)
        self.assertIn("### Resolution 10", self.md)
        self.assertIn("#### FE tool against CF", self.md)
        self.assertIn("test verdict 0.333", self.md)
        self.assertIn("Generated by `validation/equivalent_cf.py --from x` (test).", self.md)

    def test_figures_per_setup_and_named_by_their_command(self):
        for f in ("fig6_cutting_force_r10_default.png", "fig6_cutting_force_r10_paper.png",
                  "fig9_rotational_fits_r10_default.png", "fig9_rotational_fits_r10_paper.png"):
            self.assertTrue(os.path.isfile(os.path.join(self.out, f)), f)
            self.assertIn("](%s)" % f, self.md)
        self.assertIn("made by the command at the top of this report", self.md)
        self.assertIn("--setup both", self.md.split("## Summary")[0])

    def test_figure_footer_is_the_command(self):
        import figures
        import matplotlib.pyplot as plt
        fig = plt.figure()
        old, figures.COMMAND = figures.COMMAND, "report.py --setup both   [orthogonal, resolution 10]"
        try:
            figures._save(fig, os.path.join(self.tmp.name, "stamp.png"), 50)
        finally:
            figures.COMMAND = old
        self.assertEqual([t.get_text() for t in fig.texts], ["report.py --setup both   [orthogonal, resolution 10]"])

    def test_a_setup_whose_runs_stopped_is_not_analysed(self):
        d = os.path.join(self.tmp.name, "stopped")
        synth.write_orthogonal(os.path.join(d, "rb"), resolution=10, attrs={"support": "right-bottom"})
        synth.write_orthogonal(os.path.join(d, "r"), resolution=10,
                               attrs=lambda k: dict(_sph_attrs("paper")(k), support="right"),
                               status="unstable: health check 'particle left the grid' failed")
        synth.write_rotational(os.path.join(d, "rot"), resolution=10)
        _sph_rotational(os.path.join(d, "rot_paper"), "paper", resolution=10)
        rep = os.path.join(self.tmp.name, "rep4")
        rc, out = _script("--resolutions", "10", "--from", d, "--setup", "both", "--out", rep)
        self.assertEqual(rc, 0, out)
        with open(os.path.join(rep, "REPORT.md")) as fh:
            md = fh.read()
        # columns: orthogonal default, orthogonal paper, rotational default, rotational paper
        self.assertIn("| 2a Fc grows from CF=0 to CF=0.17 | PASS | not analysed | - | - |", md)
        self.assertRegex(md, r"\| claim4 [^|]+\| - \| - \| PASS \| PASS \|")
        self.assertIn("**Not analysed: run(s) did not complete**", md)

    def test_missing_setup_is_bad_input(self):
        d = os.path.join(self.tmp.name, "only_default")
        synth.write_orthogonal(d, resolution=10, attrs=lambda k: dict(_sph_attrs("default")(k), support="right-bottom"))
        rc, out = _script("--resolutions", "10", "--scenes", "orthogonal", "--from", d, "--setup", "both",
                          "--out", os.path.join(self.tmp.name, "rep2"))
        self.assertEqual(rc, 2, out)
        self.assertIn("orthogonal r10 (set-up paper)", out)
        # --allow-missing: the report is written, the missing set-up is 'not run' and --strict fails on it
        rep = os.path.join(self.tmp.name, "rep3")
        rc, out = _script("--resolutions", "10", "--scenes", "orthogonal", "--from", d, "--setup", "both",
                          "--allow-missing", "--out", rep)
        self.assertEqual(rc, 0, out)
        with open(os.path.join(rep, "REPORT.md")) as fh:
            md = fh.read()
        self.assertIn("| orthogonal r10 default | orthogonal r10 paper |", md.replace("check | ", ""))
        self.assertIn("| not run |", md)
        self.assertIn("Not run (no run files; `--allow-missing`): orthogonal resolution 10, set-up paper.", md)
        rc, out = _script("--resolutions", "10", "--scenes", "orthogonal", "--from", d, "--setup", "both",
                          "--allow-missing", "--strict", "--out", rep)
        self.assertEqual(rc, 1, out)
        self.assertIn("not run at orthogonal resolution 10, set-up paper", out)


if __name__ == "__main__":
    unittest.main()
