#!/usr/bin/python3
"""What a newcomer meets first, checked against the build: the README, the main command, the terminal.

    /usr/bin/python3 tests/front_door/check_front_door.py --driver build/drivers/cutcompare \
        --cli-doc build/drivers/cutcompare-cli-doc --source . [unittest names, e.g. Readme Rerun]

Readme    the README is at most 250 lines and holds no commit hash, issue number or dated work note; its
          test command is the one .ci/run runs.
CliDoc    docs/cli.md is what the option table gives (cutcompare-cli-doc), and it names exactly the
          options --help names.
Terminal  --help fits 100 and 80 columns and lists every exit code; --version names a commit of this
          checkout, the build type and the instruction set.
Rerun     the README's main command (with a small resolution and time, so it takes seconds) run twice in
          an empty directory: both succeed, each keeps its own results, runs/latest follows the newest,
          the comparison table printed to the console is at most 100 columns, the README's h5py example
          reads runs/latest, and an explicit --out that holds a result is still refused without touching it.
"""
import argparse
import hashlib
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

ARGS = None
MAX_README_LINES = 250  # the bound: a README read in five minutes
TABLE_COLUMNS = 100     # the console table and --help at COLUMNS=100 fit an 100-column terminal
SCREENFUL = 60          # lines


def readme():
    with open(os.path.join(ARGS.source, "README.md"), encoding="utf-8") as f:
        return f.read()


def code_block_with(text, needle):
    """The first fenced code block of `text` whose content contains `needle`."""
    for block in re.findall(r"```[a-z]*\n(.*?)```", text, re.S):
        if needle in block:
            return block.strip()
    raise AssertionError("no code block with %r in the README" % needle)


def run(cmd, env=None, cwd=None, shell=False):
    e = dict(os.environ)
    e.update(env or {})
    return subprocess.run(cmd, env=e, cwd=cwd, shell=shell, capture_output=True, text=True, timeout=600,
                          executable="/bin/bash" if shell else None)


class Readme(unittest.TestCase):
    def test_short_and_free_of_history(self):
        lines = readme().split("\n")
        self.assertLessEqual(len(lines), MAX_README_LINES + 1)  # +1: the empty string after the last newline
        hashes = re.compile(r"\b(?=[0-9a-f]*[a-f])(?=[0-9a-f]*[0-9])[0-9a-f]{7,40}\b")
        rules = [(hashes, "a commit hash"), (re.compile(r"\b[Ii]ssues? #?\d+|(?<![\w/])#\d+\b"), "an issue number"),
                 (re.compile(r"\b20\d\d-\d\d-\d\d\b"), "a date"), (re.compile(r"\b[Ss]ession \d+"), "a work session")]
        for n, line in enumerate(lines, 1):
            for rx, what in rules:
                self.assertIsNone(rx.search(line), "README line %d holds %s: %s" % (n, what, line))

    def test_commands_and_results_in_the_first_screenful(self):
        # the "first screenful": both commands (with their times just below) and the results
        # table within the first 60 lines, what a 60-line terminal or one page of the rendered file shows
        lines = readme().split("\n")
        first = "\n".join(lines[:SCREENFUL])
        for needle in ("bash .ci/setup && build/drivers/cutcompare", "bash .ci/setup && ctest ", "## Results in brief",
                       "| SPH.NO.F |"):
            self.assertIn(needle, first, "not in the first %d lines of the README" % SCREENFUL)

    def test_test_command_is_what_ci_runs(self):
        block = code_block_with(readme(), "ctest ")
        command = block.split("&&")[-1].strip()
        with open(os.path.join(ARGS.source, ".ci", "run")) as f:
            ci = [l.strip() for l in f if l.strip().startswith("ctest ")]
        self.assertEqual(ci, [command], "README test command and .ci/run differ")


def help_text(columns):
    env = {"COLUMNS": str(columns)} if columns else {}
    r = run([ARGS.driver, "--help"], env=env)
    assert r.returncode == 0, r.stderr
    return r.stdout


def option_names(text):
    return set(re.findall(r"(?<![\w-])--[a-z][a-z0-9-]*[a-z0-9]", text))


class CliDoc(unittest.TestCase):
    def test_cli_md_is_generated_from_the_table(self):
        generated = run([ARGS.cli_doc]).stdout
        with open(os.path.join(ARGS.source, "docs", "cli.md"), encoding="utf-8") as f:
            committed = f.read()
        self.assertEqual(committed, generated,
                         "docs/cli.md differs from the option table: regenerate it with "
                         "build/drivers/cutcompare-cli-doc > docs/cli.md")

    def test_same_options_as_help(self):
        entries = [l.split()[0] for l in help_text(100).split("\n") if re.match(r"  --[a-z]", l)]
        with open(os.path.join(ARGS.source, "docs", "cli.md"), encoding="utf-8") as f:
            rows = [re.match(r"\| `(--[a-z0-9-]+)", l) for l in f]
        documented = {m.group(1) for m in rows if m}
        self.assertGreater(len(entries), 50)
        self.assertEqual(set(entries), documented)


class Terminal(unittest.TestCase):
    def test_help_fits_and_lists_every_exit_code(self):
        for columns in (100, 80, None):  # None: no COLUMNS and no terminal -> 100
            text = help_text(columns)
            widest = max(len(l) for l in text.split("\n"))
            self.assertLessEqual(widest, columns or 100, "COLUMNS=%s" % columns)
        codes = text[text.index("\nExit codes:"):]
        for code in ("0", "2", "3", "4", "130", "143"):
            self.assertRegex(codes, r"\n  %s " % code)

    def test_version_names_the_commit_build_and_isa(self):
        out = run([ARGS.driver, "--version"]).stdout
        m = re.search(r"^commit (\S+)$", out, re.M)
        self.assertIsNotNone(m, out)
        commit = m.group(1)
        self.assertRegex(out, r"(?m)^build \S+, ", "build type")
        self.assertRegex(out, r"(?m)^instruction set ")
        if shutil.which("git") and run(["git", "-C", ARGS.source, "rev-parse", "--git-dir"]).returncode == 0:
            sha = commit.replace("-dirty", "")
            self.assertRegex(sha, r"^[0-9a-f]{40}$")
            self.assertEqual(run(["git", "-C", ARGS.source, "cat-file", "-e", sha + "^{commit}"]).returncode, 0,
                             "%s is no commit of this checkout" % sha)
        else:
            self.assertEqual(commit, "unknown")


def tree_digest(directory):
    out = {}
    for root, _, files in os.walk(directory):
        for name in files:
            p = os.path.join(root, name)
            with open(p, "rb") as f:
                out[os.path.relpath(p, directory)] = hashlib.sha256(f.read()).hexdigest()
    return out


def console_table(stdout):
    """The comparison table the driver prints: from its header line to the line before 'comparison ... written'."""
    lines = stdout.split("\n")
    start = next(i for i, l in enumerate(lines) if l.startswith("model "))
    end = next(i for i, l in enumerate(lines) if l.startswith("comparison (every column) written"))
    return lines[start:end]


class Rerun(unittest.TestCase):
    SMALL = " --resolution 4 --t-end-ms 0.02 --threads 1"  # seconds instead of a minute; same code path

    def main_command(self):
        block = code_block_with(readme(), "build/drivers/cutcompare")
        steps = [s.strip() for s in block.split("&&") if s.strip() != "bash .ci/setup"]
        self.assertEqual(len(steps), 2, block)
        driver, plot = steps
        self.assertTrue(driver.startswith("build/drivers/cutcompare "), driver)
        driver = driver.replace("build/drivers/cutcompare", ARGS.driver, 1) + self.SMALL
        plot = plot.replace("validation/", os.path.join(ARGS.source, "validation") + "/", 1)
        return driver, plot

    def test_twice_keeps_both(self):
        driver, plot = self.main_command()
        with tempfile.TemporaryDirectory(prefix="cc_front_door_") as cwd:
            first = run(driver + " && " + plot, cwd=cwd, shell=True, env={"MPLBACKEND": "Agg"})
            self.assertEqual(first.returncode, 0, first.stdout + first.stderr)
            dirs = sorted(d for d in os.listdir(os.path.join(cwd, "runs")) if d != "latest")
            self.assertEqual(len(dirs), 1, dirs)
            before = tree_digest(os.path.join(cwd, "runs", dirs[0]))
            self.assertTrue({"orthogonal_sph.h5", "orthogonal_fem_cf0.h5", "orthogonal_fem_cf0.17.h5",
                             "orthogonal_comparison.csv", "orthogonal_comparison.png"} <= set(before), before)
            table = console_table(first.stdout)
            self.assertLessEqual(max(len(l) for l in table), TABLE_COLUMNS, "\n".join(table))

            second = run(driver + " && " + plot, cwd=cwd, shell=True, env={"MPLBACKEND": "Agg"})
            self.assertEqual(second.returncode, 0, second.stdout + second.stderr)
            dirs2 = sorted(d for d in os.listdir(os.path.join(cwd, "runs")) if d != "latest")
            self.assertEqual(len(dirs2), 2, dirs2)
            self.assertEqual(tree_digest(os.path.join(cwd, "runs", dirs[0])), before, "the first run was changed")
            newest = [d for d in dirs2 if d != dirs[0]][0]
            self.assertEqual(os.readlink(os.path.join(cwd, "runs", "latest")), newest)
            self.assertIn("orthogonal_comparison.png", os.listdir(os.path.join(cwd, "runs", newest)))

            # the README's h5py example reads the newest run (runs/latest) as it stands
            example = re.search(r"```python\n(.*?)```", readme(), re.S).group(1)
            ex = subprocess.run(["/usr/bin/python3", "-c", example], cwd=cwd, capture_output=True, text=True,
                                timeout=120)
            self.assertEqual(ex.returncode, 0, ex.stderr)
            self.assertTrue(ex.stdout.startswith("completed "), ex.stdout)

            # an explicit --out keeps its contract: a result there is refused (exit 2) and stays as it was
            explicit = run(driver + " --out runs/" + dirs[0], cwd=cwd, shell=True)
            self.assertEqual(explicit.returncode, 2, explicit.stdout + explicit.stderr)
            self.assertIn("--overwrite", explicit.stderr)
            self.assertEqual(tree_digest(os.path.join(cwd, "runs", dirs[0])), before)


def main():
    global ARGS
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--driver", required=True)
    ap.add_argument("--cli-doc", required=True)
    ap.add_argument("--source", required=True)
    ARGS, rest = ap.parse_known_args()
    ARGS.driver, ARGS.cli_doc, ARGS.source = (os.path.abspath(p) for p in (ARGS.driver, ARGS.cli_doc, ARGS.source))
    unittest.main(argv=[sys.argv[0], "-v"] + rest)


if __name__ == "__main__":
    main()
