"""Shared helpers for the regression, determinism and extremes scripts (issue 6).

Only /usr/bin/python3 (Debian numpy + h5py) is assumed. Nothing here edits the solver; it runs the
driver as a subprocess and reads its HDF5 file.
"""
import math
import os
import shlex
import subprocess
import time

import h5py
import numpy as np

# Material of the reference (docs/numerics.md §0): tau_s = sigma_y / sqrt(3).
SIGMA_Y = 440e6
TAU_S = SIGMA_Y / math.sqrt(3.0)

EXIT_OK, EXIT_BAD_INPUT, EXIT_UNSTABLE, EXIT_OUTPUT = 0, 2, 3, 4


def run_driver(driver, args, out, timeout=None):
    """Runs `driver args --out out --overwrite --quiet`; returns (rc, wall_s, stdout+stderr, argv)."""
    argv = [driver] + list(args) + ["--out", out, "--overwrite", "--quiet"]
    t0 = time.monotonic()
    try:
        cp = subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            timeout=timeout)
        rc, text = cp.returncode, cp.stdout
    except OSError as e:  # e.g. the executable is being relinked: a failed run, not a crashed sweep
        rc, text = "oserror", f"could not start {driver}: {e}"
    except subprocess.TimeoutExpired as e:
        rc, text = "timeout", (e.stdout or b"").decode(errors="replace") if isinstance(e.stdout, bytes) else (e.stdout or "")
    return rc, time.monotonic() - t0, text, argv


def command_string(args):
    """The reproducible part of a command line (driver name stands for the binary)."""
    return "cutcompare " + " ".join(shlex.quote(a) for a in args)


def read_force(path):
    """Reads /force/* and the root attributes. Returns (series dict, attrs dict)."""
    with h5py.File(path, "r") as f:
        series = {k: np.asarray(f["force"][k][...], dtype=float) for k in f["force"].keys()}
        attrs = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}
    return series, attrs


def smooth(y, width):
    """Centred moving average over `width` samples (odd); the ends use the samples that exist
    (shrinking window), so the smoothed curve has the same length and no phase shift."""
    y = np.asarray(y, dtype=float)
    if width <= 1 or len(y) < 2:
        return y.copy()
    half = width // 2
    c = np.concatenate([[0.0], np.cumsum(y)])
    i = np.arange(len(y))
    lo = np.maximum(i - half, 0)
    hi = np.minimum(i + half + 1, len(y))
    return (c[hi] - c[lo]) / (hi - lo)


def window_mean(t, y, t0, t1):
    m = (t >= t0) & (t <= t1)
    if not np.any(m):
        raise ValueError(f"empty steady window [{t0}, {t1}]")
    return float(np.mean(y[m]))


def nrms(t_ref, y_ref, t_new, y_new, width):
    """RMS of (smooth(new) - smooth(ref)) over the reference time grid, divided by the RMS of
    smooth(ref). The new curve is linearly interpolated onto the reference sample times; samples
    of the reference beyond the new run's last time are compared with the new curve's last value
    (a shorter new run therefore shows up as a difference, not as a silently shorter comparison)."""
    r = smooth(y_ref, width)
    n = np.interp(t_ref, t_new, smooth(y_new, width))
    den = math.sqrt(float(np.mean(r * r)))
    return math.sqrt(float(np.mean((n - r) ** 2))) / den if den > 0 else float("inf")


def peak(t, y, width, fit_half=3):
    """Time and value of the extremum of the smoothed curve (largest |y|), refined by a least-squares
    quadratic through the 2*fit_half+1 smoothed samples around it. Returns (t_peak, y_peak)."""
    s = smooth(y, width)
    k = int(np.argmax(np.abs(s)))
    lo, hi = max(k - fit_half, 0), min(k + fit_half + 1, len(s))
    if hi - lo >= 3:
        tt = t[lo:hi]
        tc = tt.mean()
        a, b, c = np.polyfit(tt - tc, s[lo:hi], 2)
        if a != 0 and np.sign(a) == -np.sign(s[k]):
            tp = -b / (2 * a)
            if tt[0] - tc <= tp <= tt[-1] - tc:
                return float(tp + tc), float(c - b * b / (4 * a))
    return float(t[k]), float(s[k])


def merchant_fc(tau_s, width_m, depth_m, rake_deg, mu):
    """Merchant's cutting force for a sharp tool: phi = 45 + alpha/2 - beta/2, beta = atan(mu),
    Fc = tau_s b t cos(beta - alpha) / (sin(phi) cos(phi + beta - alpha))."""
    a = math.radians(rake_deg)
    b = math.atan(mu)
    phi = math.pi / 4 + a / 2 - b / 2
    return tau_s * width_m * depth_m * math.cos(b - a) / (math.sin(phi) * math.cos(phi + b - a))
