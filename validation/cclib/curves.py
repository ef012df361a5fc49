"""Force-curve helpers on numpy arrays (SI units: s, N) and the driver's HDF5 force output (needs numpy, h5py).

Used by the regression, determinism and extremes scripts (tests/regression/, tests/determinism/).
"""
import h5py
import numpy as np


def read_force(path):
    """/force/* of a driver output file as float arrays, and its root attributes (bytes decoded to str).
    Returns (series dict, attrs dict)."""
    with h5py.File(path, "r") as f:
        series = {k: np.asarray(f["force"][k][...], dtype=float) for k in f["force"].keys()}
        attrs = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}
    return series, attrs


def smooth(y, width):
    """Centred moving average over ``width`` samples (odd); the ends use the samples that exist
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
    """Mean of y over the samples with t0 <= t <= t1 [s]; ValueError if there are none."""
    m = (t >= t0) & (t <= t1)
    if not np.any(m):
        raise ValueError(f"empty steady window [{t0}, {t1}]")
    return float(np.mean(y[m]))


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
