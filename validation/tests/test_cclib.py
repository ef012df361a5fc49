#!/usr/bin/python3
"""Unit tests of the shared helper package validation/cclib on known answers.
Run:  /usr/bin/python3 -m unittest discover -s validation/tests -p 'test_cclib.py' -v
"""
import io
import math
import os
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))  # validation/
import cclib  # noqa: E402


class TableTest(unittest.TestCase):
    def test_md_table_known_text(self):
        self.assertEqual(cclib.md_table(("a", 1), [("x", 2.5), ("y|z", None)]),
                         "| a | 1 |\n|---|---|\n| x | 2.5 |\n| y\\|z | None |")

    def test_md_table_without_rows(self):
        self.assertEqual(cclib.md_table(("a", "b"), []), "| a | b |\n|---|---|")

    def test_text_table_aligns_columns(self):
        out = io.StringIO()
        cclib.text_table(("model", "Fc"), [("SPH.NO.F", 1.5), ("FE", 20)], out)
        self.assertEqual(out.getvalue(), "model     Fc \n--------  ---\nSPH.NO.F  1.5\nFE        20 \n")

    def test_num(self):
        self.assertEqual(cclib.num(1234.5678), "1235")
        self.assertEqual(cclib.num("2.5e-4", "%.3f", 1e3), "0.250")
        self.assertEqual(cclib.num(None), "?")
        self.assertEqual(cclib.num("n/a", missing="-"), "-")


class GitHeadTest(unittest.TestCase):
    def test_outside_a_checkout_is_none(self):
        with tempfile.TemporaryDirectory() as d:
            self.assertIsNone(cclib.git_head(d, dirty=" (dirty)"))

    def test_inside_the_project(self):
        head = cclib.git_head(cclib.PROJECT_ROOT, short=False)
        if head is None:
            self.skipTest("the project is not a git checkout here")
        self.assertRegex(head, r"^[0-9a-f]{40}$")


class MerchantTest(unittest.TestCase):
    def test_reference_scene(self):
        # docs/numerics.md §8: Merchant Fc = 596 N at CF 0 and 709 N at CF 0.17 (b 4 mm, f 0.4 mm, rake 17.5 deg)
        self.assertAlmostEqual(cclib.merchant_fc(cclib.TAU_S, 4e-3, 0.4e-3, 17.5, 0.0), 596.0, delta=1.0)
        self.assertAlmostEqual(cclib.merchant_fc(cclib.TAU_S, 4e-3, 0.4e-3, 17.5, 0.17), 708.5, delta=1.0)

    def test_shear_angles(self):
        self.assertAlmostEqual(math.degrees(cclib.shear_angle(17.5, 0.0)), 53.75, places=12)
        self.assertAlmostEqual(math.degrees(cclib.shear_angle(17.5, 0.0, "lee_shaffer")), 62.5, places=12)
        with self.assertRaises(ValueError):
            cclib.shear_angle(17.5, 0.0, "oxley")


class RequireTest(unittest.TestCase):
    def test_missing_module_exits_2_with_the_apt_get_line(self):
        code = "import sys; sys.path.insert(0, %r); import cclib; cclib.require('numpy', 'cc_no_such_module')" % (
            os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
        p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
        self.assertEqual(p.returncode, 2)
        self.assertIn("cc_no_such_module", p.stderr)
        self.assertIn("apt-get install python3-cc_no_such_module", p.stderr)
        self.assertIn("/usr/bin/python3", p.stderr)

    def test_present_modules_pass(self):
        cclib.require("os", "json")


class RunDriverTest(unittest.TestCase):
    def test_missing_executable_is_a_failed_run(self):
        rc, wall, text, argv = cclib.run_driver("/nonexistent/cutcompare", ["--resolution", "4"], "x.h5")
        self.assertEqual(rc, "oserror")
        self.assertEqual(argv[-4:], ["--out", "x.h5", "--overwrite", "--quiet"])
        self.assertGreaterEqual(wall, 0.0)

    def test_timeout_and_exit_status(self):
        with tempfile.TemporaryDirectory() as d:
            drv = os.path.join(d, "fake_driver")
            with open(drv, "w") as fh:
                fh.write("#!/bin/sh\necho \"args: $*\"\n[ \"$1\" = slow ] && sleep 5\nexit 3\n")
            os.chmod(drv, 0o755)
            rc, _, text, _ = cclib.run_driver(drv, ["fast"], "o.h5")
            self.assertEqual((rc, text), (3, "args: fast --out o.h5 --overwrite --quiet\n"))
            rc, wall, text, _ = cclib.run_driver(drv, ["slow"], "o.h5", timeout=0.5)
            self.assertEqual(rc, "timeout")
            self.assertIn("args: slow", text)
            self.assertLess(wall, 4.0)

    def test_command_string_quotes(self):
        self.assertEqual(cclib.command_string(["--scene", "a b"]), "cutcompare --scene 'a b'")


if __name__ == "__main__":
    unittest.main()
