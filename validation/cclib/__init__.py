"""cclib: the helpers that every cutcompare Python script shares (validation/, tests/, bench/).

A script imports it with one line relative to its own file, e.g. from tests/regression/regress.py:

    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "validation"))
    import cclib  # noqa: E402

This file imports the standard library only, so that ``cclib.require()`` can name the missing Debian
package before numpy, h5py or matplotlib are imported. The numpy/h5py helpers of force curves are in
``cclib.curves``.

Contents
    require(*modules)             import check with the apt-get line (exit 2)
    arg_parser(doc)               an argparse parser whose --help is the script's docstring
    md_table(header, rows)        a Markdown table as text
    text_table(header, rows, out) an aligned plain-text table, written to ``out``
    num(v, spec, scale, missing)  one formatted number, ``missing`` where v is not a number
    git_head(repo, ...)           the checkout's HEAD (and whether tracked files differ), None outside git
    run_driver(driver, args, out) one driver run as a subprocess: (rc, wall_s, output, argv)
    command_string(args)          the reproducible part of a driver command line
    shear_angle(...), merchant_fc(...)   Merchant / Lee-Shaffer shear angle [rad] and cutting force [N]
"""
import argparse
import importlib
import math
import os
import shlex
import subprocess
import sys
import time

# The project's checkout: validation/cclib/ -> the repository root.
PROJECT_ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

# ---------------------------------------------------------------- interpreter check
# module name -> Debian package that provides it for /usr/bin/python3
DEBIAN_PACKAGES = {
    "numpy": "python3-numpy",
    "h5py": "python3-h5py",
    "matplotlib": "python3-matplotlib",
    "PIL": "python3-pil",
}


def require(*modules):
    """Import-check ``modules`` (default: numpy, h5py and matplotlib); exit 2 with the apt-get line if any is
    missing. The scripts use Debian's packages through /usr/bin/python3; another ``python3`` may come first on
    PATH without them, and this says so plainly instead of a traceback."""
    wanted = modules or tuple(DEBIAN_PACKAGES)
    missing = []
    for name in wanted:
        try:
            importlib.import_module(name)
        except ImportError:
            missing.append(name)
    if missing:
        pkgs = " ".join(DEBIAN_PACKAGES.get(m, "python3-" + m) for m in missing)
        sys.stderr.write(
            "error: Python module(s) missing for %s: %s\n"
            "  run the scripts with /usr/bin/python3 (Debian's interpreter), and install with:\n"
            "    apt-get install %s\n" % (sys.executable, ", ".join(missing), pkgs))
        sys.exit(2)


def arg_parser(doc):
    """An argparse.ArgumentParser described by the first line of ``doc`` (the script's docstring) with the
    whole docstring, as written, after the options in --help."""
    return argparse.ArgumentParser(description=doc.split("\n")[0], epilog=doc,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)


# ---------------------------------------------------------------- tables and numbers
def md_table(header, rows):
    """A Markdown table (no trailing newline): a header row, the |---| row, one row per entry of ``rows``.
    Cells are str()-ed; a '|' inside a cell is escaped as '\\|' so that it cannot split the cell."""
    out = ["| " + " | ".join(str(h) for h in header) + " |", "|" + "---|" * len(header)]
    for r in rows:
        out.append("| " + " | ".join(str(c).replace("|", "\\|") for c in r) + " |")
    return "\n".join(out)


def text_table(header, rows, out=None):
    """Write an aligned plain-text table (columns left-aligned, two spaces apart, a dashed rule under the
    header) to ``out`` (default sys.stdout)."""
    out = out or sys.stdout
    cols = list(zip(*([header] + [[str(c) for c in r] for r in rows]))) if rows else [[h] for h in header]
    widths = [max(len(c) for c in col) for col in cols]
    fmt = "  ".join("%%-%ds" % w for w in widths)
    out.write(fmt % tuple(header) + "\n")
    out.write(fmt % tuple("-" * w for w in widths) + "\n")
    for r in rows:
        out.write(fmt % tuple(str(c) for c in r) + "\n")


def finite(v):
    """float(v) if v is a finite number (also a numeric string or numpy scalar), else None: for attributes an
    older file lacks or that hold NaN where a quantity was not measured."""
    try:
        v = float(v)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def num(v, spec="%.4g", scale=1.0, missing="?"):
    """``spec % (float(v) * scale)``, or ``missing`` where v is None or not a number (e.g. an attribute that
    an older file lacks). ``scale`` converts units, e.g. 1e3 for m -> mm."""
    try:
        return spec % (float(v) * scale)
    except (TypeError, ValueError):
        return missing


# ---------------------------------------------------------------- git
def git_head(repo=PROJECT_ROOT, short=True, dirty=None):
    """The commit checked out at ``repo`` (abbreviated if ``short``), with ``dirty`` appended when tracked files
    differ from it (dirty None: not asked); None where git is missing, fails or ``repo`` is no checkout."""
    try:
        p = subprocess.run(["git", "-C", repo, "rev-parse"] + (["--short"] if short else []) + ["HEAD"],
                           capture_output=True, text=True, timeout=10)
        if p.returncode != 0 or not p.stdout.strip():
            return None
        head = p.stdout.strip()
        if dirty is not None:
            d = subprocess.run(["git", "-C", repo, "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=10)
            head += dirty if d.stdout.strip() else ""
        return head
    except (OSError, subprocess.SubprocessError):
        return None


# ---------------------------------------------------------------- the driver
def run_driver(driver, args, out, timeout=None, env=None):
    """Run ``driver args --out out --overwrite --quiet`` (in environment ``env``, default this process's);
    return (rc, wall_s, stdout+stderr, argv).

    rc is the exit status, "oserror" when the executable cannot start (e.g. it is being relinked: a failed
    run, not a crashed sweep) or "timeout" after ``timeout`` seconds; wall_s is the elapsed time [s]."""
    argv = [driver] + list(args) + ["--out", out, "--overwrite", "--quiet"]
    t0 = time.monotonic()
    try:
        cp = subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=timeout,
                            env=env)
        rc, text = cp.returncode, cp.stdout
    except OSError as e:
        rc, text = "oserror", f"could not start {driver}: {e}"
    except subprocess.TimeoutExpired as e:  # e.stdout: what it wrote so far (bytes, whatever text=True says)
        out = e.stdout or b""
        rc, text = "timeout", out.decode(errors="replace") if isinstance(out, bytes) else out
    return rc, time.monotonic() - t0, text, argv


def command_string(args):
    """The reproducible part of a command line: "cutcompare" stands for the binary, the arguments shell-quoted."""
    return "cutcompare " + " ".join(shlex.quote(a) for a in args)


# ---------------------------------------------------------------- shear-plane (Merchant) forces
# The reference material (docs/numerics.md §0): yield stress sigma_y [Pa]; shear flow stress tau_s = sigma_y/sqrt(3)
# (von Mises). The shear-plane formulas below are those of docs/numerics.md §8.
SIGMA_Y = 440e6
TAU_S = SIGMA_Y / math.sqrt(3.0)


def shear_angle(rake_deg, mu, model="merchant"):
    """Shear angle phi [rad] of a sharp tool: Merchant phi = 45 deg + alpha/2 - beta/2, Lee-Shaffer
    phi = 45 deg + alpha - beta, with alpha the rake angle and beta = atan(mu) the friction angle
    (Merchant 1945, J. Appl. Phys. 16; Lee and Shaffer 1951, J. Appl. Mech. 18; docs/numerics.md §8)."""
    alpha, beta = math.radians(rake_deg), math.atan(mu)
    if model == "merchant":
        return math.pi / 4 + alpha / 2 - beta / 2
    if model == "lee_shaffer":
        return math.pi / 4 + alpha - beta
    raise ValueError("unknown shear-plane model %r (merchant or lee_shaffer)" % model)


def merchant_fc(tau_s, width_m, depth_m, rake_deg, mu, model="merchant"):
    """Cutting force Fc [N] of the shear-plane model: Fc = tau_s b t cos(beta - alpha) / (sin phi cos(phi + beta
    - alpha)) with tau_s the shear flow stress [Pa], b the width [m], t the uncut depth [m], beta = atan(mu) and
    phi from ``shear_angle``."""
    alpha, beta = math.radians(rake_deg), math.atan(mu)
    phi = shear_angle(rake_deg, mu, model)
    return tau_s * width_m * depth_m * math.cos(beta - alpha) / (math.sin(phi) * math.cos(phi + beta - alpha))
