#!/usr/bin/python3
"""Arithmetic of the cutcompare validation: windows, fits, shear-plane models, chip metrics, claim checks.

Everything here works on plain numpy arrays in SI units (s, N, m) unless a name says otherwise, so it is
unit-tested on synthetic data (validation/tests/test_cutlib.py) without the C++ driver.

Definitions used by the claim checks (also printed in every report)
------------------------------------------------------------------
APPROX_EQUAL_REL = 0.10
    "approximately equal", "agree", "same", "close": |a - b| <= 10 % of the reference quantity named in
    each check (the larger magnitude of the two for forces and chip thickness; the CF = 0.17 fitted peak
    force for the rotational start-of-cut comparison, because the forces themselves are ~0 at entry).
SAME_TIME_FRAC = 0.10
    two peaks occur "at the same time" when their times differ by <= 10 % of the engagement duration.
EARLIER_MIN_FRAC = 0.02
    a peak is "earlier" when it precedes the other by more than 2 % of the engagement duration
    (so that a round-off difference does not count as "earlier").
Orderings ("lower", "higher", "grows", "longest", "between") are strict inequalities; the numbers are printed
next to every verdict.

Significance: PASS / FAIL / NOT RESOLVED (claims 2 and 4; docs/numerics.md §5.4)
-------------------------------------------------------------------------------
Every mean force of claims 2 and 4 carries a 95 % half-width h (an Estimate), and each comparison is judged
on the interval, three-way:
    "A > B (+ margin)":    d = A - B, h_d = sqrt(h_A^2 + h_B^2) (independent runs);
                           PASS if d - h_d > margin, FAIL if d + h_d <= margin, else NOT RESOLVED.
    "A ~ B within tol":    |d| lies in [max(|d| - h_d, 0), |d| + h_d]; PASS if that lies <= tol * ref,
                           FAIL if it lies > tol * ref, else NOT RESOLVED (ref = the scale of the check, taken
                           at its value).
    "x inside [lo, hi]":   PASS if [x - h, x + h] is inside, FAIL if wholly outside, else NOT RESOLVED.
No interval (NaN) -> NOT RESOLVED ("no interval" in the detail); a bare number is never taken as exact.
Where the intervals come from:
  * orthogonal window means (claim 2): the driver's block averaging (drivers/block_stats.hpp, ported here:
    block_mean_interval) over the same window samples; where it has fewer than 4 blocks, the FALLBACK
    1.96 s / sqrt(max(n_b, 1)) (fallback_mean_interval), named in the verdict's detail;
  * means of fitted curves over sub-windows and the fitted peak times (claim 4): from each fit's own
    residuals with an autocorrelation-corrected number of independent samples (ls_interval), the peak times
    by the delta method (peak_time_estimate).
Claims 1 and 3 (chip shape, chip speed at one frame) have no interval and stay two-way (PASS / FAIL).
A part that checks several comparisons, and a claim of several parts, is all_of them: any FAIL -> FAIL,
else any NOT RESOLVED -> NOT RESOLVED, else any NOT CHECKED -> NOT CHECKED, else PASS.

Steady window (orthogonal forces)
---------------------------------
The entry transient is discarded: the chip is formed after a cut length of about 2-3 feeds
(docs/numerics.md §5.3), i.e. t_entry = ENTRY_FEEDS * f / Vc = 3 * 0.4 mm / 13.33 m/s = 0.09 ms for the
reference scene. The default window is [0.1, 0.2] ms (its start is raised to t_entry if t_entry is later),
clipped to the simulated time. If the run is too short for the window (a coarse smoke run), the last half of
the signal is used and the window is flagged ``fallback`` -- the transient is then NOT excluded, and the
numbers are only a pipeline check.

Averaged curve of an oscillating Fc(t) (paper Fig. 6)
-----------------------------------------------------
Fitted model: the saturating exponential  F(t) = F_inf * (1 - exp(-(t - t0)/tau))  for t >= t0, 0 before,
least squares over all samples from the start of the cut to the end of the run.
Why this model: the cutting force rises from zero at tool entry while the chip forms and then oscillates
about a plateau; this curve has exactly that shape, its two parameters mean something (F_inf = the steady
averaged force, tau = the chip-formation time) and it cannot turn over or run away at the ends of the
window the way a low-order polynomial does. For fixed tau the model is linear in F_inf, so F_inf has a
closed form and tau is found by a bounded 1-D search (log-spaced grid, then golden-section refinement);
no scipy is needed. t0 is the first sample with a non-zero force (contact) unless given.
``fit_polynomial`` (least squares, numpy.polyfit) is provided as a cross-check and for Figs 8-9.

Rotational horizontal force (paper Figs 8-9)
--------------------------------------------
Second-order polynomial Fx(t) ~ a t^2 + b t + c, least squares over the engagement window (first to last
sample with |F| > ENGAGE_FRAC * max|F|). Peak time = vertex -b/(2a) when a < 0 and the vertex lies inside
the window, else the window end where the fitted curve is larger (flagged ``at_boundary``).
"""
import math

import numpy as np

import cclib

# ---------------------------------------------------------------- thresholds (documented above)
APPROX_EQUAL_REL = 0.10
SAME_TIME_FRAC = 0.10
EARLIER_MIN_FRAC = 0.02
ENTRY_FEEDS = 3.0
# the driver's steady window of its default orthogonal run: the second half of 0.3 ms (drivers/options.hpp
# kOrthogonalTEndMs; the default SPH.NO.F force settles by about 0.15 ms, docs/numerics.md §5.2)
DEFAULT_WINDOW_S = (0.15e-3, 0.3e-3)
ENGAGE_FRAC = 0.02
# Plausibility band around Merchant (docs/numerics.md §8): 0.9 ... 1.4 x Merchant Fc.
BAND_LOW_FACTOR = 0.9
BAND_HIGH_FACTOR = 1.4
# Chip particles: workpiece particles risen more than CHIP_RISE_DX * dx above the original surface.
CHIP_RISE_DX = 1.0
CHIP_BIN_DX = 2.0
# Rake standoff: workpiece particles up to this many dx off the rake face count as facing it.
STANDOFF_REACH_DX = 6.0

PASS, FAIL, NOT_CHECKED = "PASS", "FAIL", "NOT CHECKED"
# A comparison whose outcome flips inside the 95 % intervals of the numbers compared (see "Significance"
# above and docs/numerics.md §5.4).
NOT_RESOLVED = "NOT RESOLVED"
# A comparison that uses a window mean whose window is not shown steady (trend_estimate, window_steadiness;
# docs/numerics.md §5.5): the mean depends on where the window lies, so it is neither PASS nor FAIL.
NOT_STEADY = "NOT STEADY"
# window_steadiness: a component drifts when |slope| x span exceeds this fraction of the force's magnitude
# AND its own 95 % interval (as drivers/block_stats.hpp kSteadyDriftFraction).
STEADY_DRIFT_FRACTION = 0.02
SIGNIFICANCE_RULE = ("Significance (claims 2, 4): each comparison is judged on 95 % intervals (difference of two runs: "
                     "sqrt(h_a^2 + h_b^2)); PASS if the whole interval satisfies it, FAIL if none of it does, else "
                     "NOT RESOLVED; no interval -> NOT RESOLVED (docs/numerics.md 5.4).")
# Block averaging as the driver's (drivers/block_stats.hpp): blocks of ceil(CI_BLOCK_TAUS tau_int) samples,
# an interval only with at least CI_MIN_BLOCKS blocks.
CI_BLOCK_TAUS = 5.0
CI_MIN_BLOCKS = 4
# ls_interval: the residuals' estimated tau_int is multiplied by this (the estimate is biased low by about
# 10 tau^2 / N on a series of N samples; docs/numerics.md §5.4).
FIT_TAU_SAFETY = 2.0


# ---------------------------------------------------------------- windows and statistics
class Window:
    """A time window [t0, t1] in seconds with a note on how it was chosen."""

    def __init__(self, t0, t1, fallback=False, note=""):
        self.t0, self.t1, self.fallback, self.note = float(t0), float(t1), bool(fallback), note

    def mask(self, t):
        """Samples inside the window; the ends are inclusive to 1e-9 of the span (round-off in sample times)."""
        t = np.asarray(t, dtype=float)
        eps = 1e-9 * max(self.t1 - self.t0, abs(self.t1), 1e-300)
        return (t >= self.t0 - eps) & (t <= self.t1 + eps)

    def __repr__(self):
        return "Window(%.4g ms, %.4g ms%s)" % (self.t0 * 1e3, self.t1 * 1e3, ", fallback" if self.fallback else "")


def entry_time(feed_m, speed_m_s, n_feeds=ENTRY_FEEDS):
    """Time to cut n_feeds x feed at the cutting speed: the chip-formation (entry) transient."""
    if feed_m <= 0 or speed_m_s <= 0:
        raise ValueError("feed and speed must be positive (got %r, %r)" % (feed_m, speed_m_s))
    return n_feeds * feed_m / speed_m_s


def steady_window(t, window=DEFAULT_WINDOW_S, feed_m=None, speed_m_s=None, n_feeds=ENTRY_FEEDS,
                  min_samples=3):
    """Choose the steady-cut window for a force signal sampled at times ``t`` [s].

    ``window`` = (start, end) [s]; start is raised to the entry time n_feeds*f/Vc when feed and speed are
    given; end is clipped to the last sample. Fewer than ``min_samples`` samples inside -> fallback to the
    last half of the signal (flagged).
    """
    t = np.asarray(t, dtype=float)
    if t.size == 0:
        raise ValueError("empty time series")
    t0, t1 = float(window[0]), float(window[1])
    if t1 <= t0:
        raise ValueError("window end %.4g s must be after its start %.4g s" % (t1, t0))
    notes = []
    if feed_m is not None and speed_m_s is not None:
        te = entry_time(feed_m, speed_m_s, n_feeds)
        if te > t0:
            notes.append("start raised to entry time %.4g ms (%g feeds)" % (te * 1e3, n_feeds))
            t0 = te
    if t1 > t[-1] + 1e-9 * max(abs(t1), 1e-30):
        notes.append("end clipped to last sample %.4g ms" % (t[-1] * 1e3))
        t1 = float(t[-1])
    w = Window(t0, t1, note="; ".join(notes))
    if t1 <= t0 or np.count_nonzero(w.mask(t)) < min_samples:
        half = 0.5 * (t[0] + t[-1])
        return Window(half, t[-1], fallback=True,
                      note="run too short for the steady window [%.4g, %.4g] ms: last half used, entry "
                           "transient NOT excluded" % (window[0] * 1e3, window[1] * 1e3))
    return w


def window_stats(t, f, window):
    """Mean, standard deviation (population) and sample count of f over the window."""
    t = np.asarray(t, dtype=float)
    f = np.asarray(f, dtype=float)
    if t.shape != f.shape:
        raise ValueError("t and f differ in shape: %s vs %s" % (t.shape, f.shape))
    m = window.mask(t) if isinstance(window, Window) else (t >= window[0]) & (t <= window[1])
    n = int(np.count_nonzero(m))
    if n == 0:
        return {"mean": float("nan"), "std": float("nan"), "n": 0}
    return {"mean": float(np.mean(f[m])), "std": float(np.std(f[m])), "n": n}


# ---------------------------------------------------------------- 95 % intervals of autocorrelated signals
def integrated_autocorrelation_time(y):
    """tau_int = 1 + 2 sum_{k=1}^{K} rho_k of the series y [samples], with the biased autocovariance
    C(k) = sum_i (y_i - ybar)(y_{i+k} - ybar) / n and Sokal's window: the first K with K >= 5 tau_int(K).
    The driver's estimator (drivers/block_stats.cpp), line for line; >= 1; 1 for a constant series."""
    y = np.asarray(y, dtype=float)
    n = y.size
    if n < 2:
        return 1.0
    d = y - y.mean()
    c0 = float(np.dot(d, d))
    if not c0 > 0:
        return 1.0
    tau = 1.0
    for k in range(1, n):
        tau += 2.0 * float(np.dot(d[:-k], d[k:])) / c0
        if k >= 5.0 * tau:
            break
    return max(tau, 1.0)


_T975 = (float("nan"), 12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
         2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048,
         2.045, 2.042)


def student_t975(dof):
    """97.5 % quantile of Student's t with dof >= 1 degrees of freedom (table to 30, then the Cornish-Fisher
    expansion about the normal quantile; Abramowitz & Stegun 26.7.5), as the driver's."""
    dof = int(dof)
    if dof < 1:
        raise ValueError("student_t975: dof must be >= 1 (got %d)" % dof)
    if dof <= 30:
        return _T975[dof]
    z, v = 1.959963985, float(dof)
    g1 = (z ** 3 + z) / 4.0
    g2 = (5 * z ** 5 + 16 * z ** 3 + 3 * z) / 96.0
    g3 = (3 * z ** 7 + 19 * z ** 5 + 17 * z ** 3 - 15 * z) / 384.0
    return z + g1 / v + g2 / v ** 2 + g3 / v ** 3


def block_mean_interval(y):
    """The driver's block-averaged 95 % interval of the mean of y (drivers/block_stats.hpp): blocks of
    b = ceil(5 tau_int) samples, the trailing N - n_b b samples dropped, half-width = t_{0.975, n_b-1}
    s(block means) / sqrt(n_b); NaN with fewer than CI_MIN_BLOCKS blocks or a non-finite sample.
    Returns dict(mean, half_width, tau_int, block_length, n_blocks, n)."""
    y = np.asarray(y, dtype=float).reshape(-1)
    nan = float("nan")
    out = {"mean": nan, "half_width": nan, "tau_int": nan, "block_length": 0, "n_blocks": 0, "n": int(y.size)}
    if y.size == 0 or not np.all(np.isfinite(y)):
        return out
    out["mean"] = float(np.mean(y))
    tau = integrated_autocorrelation_time(y)
    b = int(math.ceil(CI_BLOCK_TAUS * tau))
    nb = y.size // b
    out.update({"tau_int": tau, "block_length": b, "n_blocks": int(nb)})
    if nb < CI_MIN_BLOCKS:
        return out
    bm = y[:nb * b].reshape(nb, b).mean(axis=1)
    out["half_width"] = float(student_t975(nb - 1) * np.std(bm, ddof=1) / math.sqrt(nb))
    return out


def ls_interval(X, y, g):
    """95 % half-width of the linear functional g . beta of the least-squares fit y ~ X beta whose residuals
    are autocorrelated (equally spaced samples), or NaN when the series is too short for one.

    tau = FIT_TAU_SAFETY x tau_int of the residuals r (integrated_autocorrelation_time; the factor makes up
    for that estimate's low bias, about 10 tau^2 / N); n_c = floor(N / tau) whole correlation times in the
    series (nearly independent pieces); k = columns of X.
      sigma^2 = r.r / (N - k tau)                 (correlated residuals lose about tau samples per parameter)
      var(g.beta) = sigma^2 (N / n_c) g^T (X^T X)^-1 g      (the white-noise variance with N -> n_c)
      half-width = t_{0.975, n_c - k} sqrt(var)
    N / n_c >= tau, so the floor only widens the interval. No interval (NaN) when n_c - k < 1.
    g may be one vector (returns a float) or a list of vectors (returns a list). Valid when g X^T varies
    slowly over a correlation time (true for means and fits over windows much longer than tau). Coverage
    on a quadratic plus AR(1) noise, 400 samples (validation/tests/test_significance.py): >= 0.93 for
    tau_int <= 15 samples.
    """
    X = np.asarray(X, dtype=float)
    y = np.asarray(y, dtype=float)
    gs = [np.asarray(g, dtype=float)] if np.ndim(g) == 1 else [np.asarray(x, dtype=float) for x in g]
    nan = [float("nan")] * len(gs)
    n, k = X.shape
    if y.size != n or n <= k or not np.all(np.isfinite(y)):
        return nan[0] if np.ndim(g) == 1 else nan
    beta, *_ = np.linalg.lstsq(X, y, rcond=None)
    r = y - X @ beta
    tau = FIT_TAU_SAFETY * integrated_autocorrelation_time(r)
    n_c = int(math.floor(n / tau))
    if n_c - k < 1 or n - k * tau <= 0:
        return nan[0] if np.ndim(g) == 1 else nan
    s2 = float(np.dot(r, r)) / (n - k * tau)
    inv = np.linalg.inv(X.T @ X)
    t = student_t975(n_c - k)
    hw = [float(t * math.sqrt(max(s2 * (n / n_c) * float(x @ inv @ x), 0.0))) for x in gs]
    return hw[0] if np.ndim(g) == 1 else hw


def trend_estimate(t, y):
    """Least-squares slope of y(t) over the samples given [unit of y per s] with its 95 % half-width for
    autocorrelated residuals: ls_interval on the design [t - t_mean, 1] (the driver's linear_trend_interval,
    drivers/block_stats.hpp). Returns dict(slope, half_width, mean, span, n); NaN where undefined (fewer than
    3 samples, a non-finite one; half_width also with fewer than 3 correlation times)."""
    t = np.asarray(t, dtype=float).reshape(-1)
    y = np.asarray(y, dtype=float).reshape(-1)
    nan = float("nan")
    out = {"slope": nan, "half_width": nan, "mean": nan, "span": nan, "n": int(y.size)}
    if t.size != y.size or y.size < 3 or not (np.all(np.isfinite(t)) and np.all(np.isfinite(y))):
        return out
    X = np.column_stack([t - t.mean(), np.ones_like(t)])
    out.update({"mean": float(y.mean()), "span": float(t[-1] - t[0])})
    if not np.any(X[:, 0] != 0.0):
        return out
    beta, *_ = np.linalg.lstsq(X, y, rcond=None)
    out["slope"] = float(beta[0])
    out["half_width"] = ls_interval(X, y, np.array([1.0, 0.0]))
    return out


def component_steadiness(tr, scale):
    """'yes' / 'no' / 'n/a' for one component's trend_estimate against the force scale [N]: 'no' when the drift
    |slope| x span is larger than both STEADY_DRIFT_FRACTION x scale and its 95 % interval (a material and
    resolved drift); 'n/a' when it is larger than the fraction but has no interval; else 'yes'."""
    vals = (tr["slope"], tr["span"], scale)
    if not all(math.isfinite(v) for v in vals):
        return "n/a"
    drift = abs(tr["slope"]) * tr["span"]
    if drift <= STEADY_DRIFT_FRACTION * abs(scale):
        return "yes"
    if not math.isfinite(tr["half_width"]):
        return "n/a"
    return "no" if drift > tr["half_width"] * tr["span"] else "yes"


def window_steadiness(tr_c, tr_f):
    """The window's verdict from the Fc and Ff trend_estimate()s (the driver's window_steadiness): 'no' if a
    component drifts, else 'n/a' if one is undecided, else 'yes'. The scale is max(|mean Fc|, |mean Ff|)."""
    if not (math.isfinite(tr_c["mean"]) and math.isfinite(tr_f["mean"])):
        return "n/a"
    scale = max(abs(tr_c["mean"]), abs(tr_f["mean"]))
    v = (component_steadiness(tr_c, scale), component_steadiness(tr_f, scale))
    return "no" if "no" in v else ("n/a" if "n/a" in v else "yes")


def fallback_mean_interval(y):
    """The conservative 95 % half-width of the mean of y where block averaging has fewer than CI_MIN_BLOCKS
    blocks (the driver then writes none): each of the driver's blocks (b = ceil(5 tau_int) samples, long
    enough for its mean to be nearly independent of the next) counts as ONE independent sample, and the
    spread of a sample stands for the spread of a block mean:
        half-width = 1.96 s / sqrt(max(n_b, 1)),   s = sample standard deviation of y, n_b = floor(N / b).
    Conservative twice over: a block mean varies less than a sample (var ~ s^2 tau_int / b = s^2 / 5), and
    n_b counts blocks, not correlation times (N / tau_int >= 5 n_b). On AR(1) series of 200 samples with
    tau_int = 28 (the SPH.NO.F forces at resolution 10) it covers the true mean in >= 95 % of cases
    (validation/tests/test_significance.py). NaN for fewer than 2 samples or a non-finite one."""
    y = np.asarray(y, dtype=float).reshape(-1)
    if y.size < 2 or not np.all(np.isfinite(y)):
        return float("nan")
    bi = block_mean_interval(y)
    return float(1.96 * np.std(y, ddof=1) / math.sqrt(max(bi["n_blocks"], 1)))


class Estimate:
    """A number (a mean force [N], a time [s], ...) with its 95 % half-width (same unit; NaN: none) and where
    the half-width comes from (``source``, printed with the verdicts)."""

    def __init__(self, value, ci95=float("nan"), source="", steady=None):
        self.value, self.ci95, self.source = float(value), float(ci95), source
        # is the window of this mean steady? 'yes' / 'no' / 'n/a' (window_steadiness), None: not assessed
        self.steady = steady

    @property
    def not_steady(self):
        """True when the window was assessed and not shown steady ('no' or 'n/a')."""
        return self.steady is not None and self.steady != "yes"

    @property
    def has_ci(self):
        return math.isfinite(self.ci95)

    def __repr__(self):
        return "Estimate(%.6g +- %.3g, %s)" % (self.value, self.ci95, self.source)


def as_estimate(x):
    """An Estimate from an Estimate, a (value, half-width[, source]) tuple, or a bare number (no interval:
    a bare number is never taken as exact)."""
    if x is None or isinstance(x, Estimate):
        return x
    if isinstance(x, (tuple, list)):
        return Estimate(*x)
    return Estimate(x, float("nan"), "no interval given")


def mean_estimate(y, what="mean"):
    """The window mean of y with its 95 % interval: the driver's block averaging (block_mean_interval) where
    it has >= CI_MIN_BLOCKS blocks, else the fallback (fallback_mean_interval), else none. ``source`` says
    which, with the block length / tau_int [samples]."""
    bi = block_mean_interval(y)
    if not math.isfinite(bi["mean"]):
        return Estimate(float("nan"), float("nan"), "no samples")
    if math.isfinite(bi["half_width"]):
        return Estimate(bi["mean"], bi["half_width"], "block averaging, b = %d samples, %d blocks"
                        % (bi["block_length"], bi["n_blocks"]))
    fb = fallback_mean_interval(y)
    if math.isfinite(fb):
        return Estimate(bi["mean"], fb, "FALLBACK 1.96 s/sqrt(n_b): %d block(s) of b = %d samples (< %d for block "
                        "averaging; tau_int = %.1f samples)" % (bi["n_blocks"], bi["block_length"], CI_MIN_BLOCKS,
                                                                 bi["tau_int"]))
    return Estimate(bi["mean"], float("nan"), "no interval (%d samples)" % bi["n"])


# ---------------------------------------------------------------- fits
def contact_time(t, f, rel=1e-6):
    """Time of the sample before the first sample with |f| > rel * max|f| (start of contact)."""
    t = np.asarray(t, dtype=float)
    a = np.abs(np.asarray(f, dtype=float))
    if a.size == 0 or not np.any(a > 0):
        return float(t[0]) if t.size else 0.0
    i = int(np.argmax(a > rel * a.max()))
    return float(t[max(i - 1, 0)])


def _exp_shape(t, t0, tau):
    s = np.clip((t - t0) / tau, 0.0, None)
    return -np.expm1(-s)


def _exp_amplitude(t, f, t0, tau):
    g = _exp_shape(t, t0, tau)
    gg = float(np.dot(g, g))
    if gg == 0.0:
        return 0.0, float(np.dot(f, f))
    a = float(np.dot(g, f)) / gg
    r = f - a * g
    return a, float(np.dot(r, r))


def fit_saturating_exp(t, f, t0=None, tau_bounds=None):
    """Least-squares fit of F(t) = F_inf (1 - exp(-(t - t0)/tau)).

    Returns dict(F_inf, tau, t0, rms, at_bound, model='saturating_exp'). ``at_bound`` is True when tau ended
    on a search bound (then the data show no plateau within the run, or a step with no rise).
    """
    t = np.asarray(t, dtype=float)
    f = np.asarray(f, dtype=float)
    ok = np.isfinite(t) & np.isfinite(f)
    t, f = t[ok], f[ok]
    if t.size < 3:
        raise ValueError("need at least 3 finite samples to fit, got %d" % t.size)
    if t0 is None:
        t0 = contact_time(t, f)
    span = float(t[-1] - t0)
    if span <= 0:
        raise ValueError("no samples after the contact time %.4g s" % t0)
    if tau_bounds is None:
        dt = float(np.min(np.diff(t))) if t.size > 1 else span / 100.0
        tau_bounds = (max(dt * 0.5, span * 1e-4), span * 10.0)
    lo, hi = math.log(tau_bounds[0]), math.log(tau_bounds[1])
    grid = np.linspace(lo, hi, 81)
    sse = np.array([_exp_amplitude(t, f, t0, math.exp(g))[1] for g in grid])
    k = int(np.argmin(sse))
    a, b = grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]
    gr = (math.sqrt(5.0) - 1.0) / 2.0
    c, d = b - gr * (b - a), a + gr * (b - a)
    fc = _exp_amplitude(t, f, t0, math.exp(c))[1]
    fd = _exp_amplitude(t, f, t0, math.exp(d))[1]
    for _ in range(60):
        if fc < fd:
            b, d, fd = d, c, fc
            c = b - gr * (b - a)
            fc = _exp_amplitude(t, f, t0, math.exp(c))[1]
        else:
            a, c, fc = c, d, fd
            d = a + gr * (b - a)
            fd = _exp_amplitude(t, f, t0, math.exp(d))[1]
    ltau = 0.5 * (a + b)
    tau = math.exp(ltau)
    amp, s = _exp_amplitude(t, f, t0, tau)
    at_bound = ltau <= grid[0] + 1.5 * (grid[1] - grid[0]) or ltau >= grid[-1] - 1.5 * (grid[1] - grid[0])
    return {"model": "saturating_exp", "F_inf": amp, "tau": tau, "t0": float(t0),
            "rms": math.sqrt(s / t.size), "at_bound": bool(at_bound)}


def eval_saturating_exp(fit, t):
    return fit["F_inf"] * _exp_shape(np.asarray(t, dtype=float), fit["t0"], fit["tau"])


def fit_polynomial(t, f, degree=2, window=None):
    """Least-squares polynomial of the given degree (numpy.polyfit, highest power first).

    Time is centred and scaled internally for conditioning; the returned ``coef`` are for raw t [s].
    Returns dict(coef, degree, t0, t1, rms, model='polynomial').
    """
    t = np.asarray(t, dtype=float)
    f = np.asarray(f, dtype=float)
    if window is not None:
        m = window.mask(t) if isinstance(window, Window) else (t >= window[0]) & (t <= window[1])
        t, f = t[m], f[m]
    ok = np.isfinite(t) & np.isfinite(f)
    t, f = t[ok], f[ok]
    if t.size < degree + 1:
        raise ValueError("need at least %d samples for a degree-%d fit, got %d" % (degree + 1, degree, t.size))
    tc, ts = float(np.mean(t)), float(np.ptp(t)) or 1.0
    p_scaled = np.polyfit((t - tc) / ts, f, degree)
    # expand p((t - tc)/ts) into powers of t
    poly = np.poly1d([0.0])
    lin = np.poly1d([1.0 / ts, -tc / ts])
    for k, c in enumerate(p_scaled[::-1]):
        poly = poly + c * lin ** k
    coef = np.zeros(degree + 1)
    coef[degree + 1 - poly.coeffs.size:] = poly.coeffs
    r = f - np.polyval(p_scaled, (t - tc) / ts)
    return {"model": "polynomial", "coef": coef, "degree": degree, "t0": float(t[0]), "t1": float(t[-1]),
            "rms": float(np.sqrt(np.mean(r * r))), "_scaled": (p_scaled, tc, ts), "_data": (t, f)}


def eval_polynomial(fit, t):
    p, tc, ts = fit["_scaled"]
    return np.polyval(p, (np.asarray(t, dtype=float) - tc) / ts)


def quadratic_peak(fit):
    """Peak (time, value) of a degree-2 fit on its window [t0, t1]; flags a peak on the window boundary."""
    if fit["degree"] != 2:
        raise ValueError("quadratic_peak needs a degree-2 fit")
    a, b, _ = fit["coef"]
    t0, t1 = fit["t0"], fit["t1"]
    if a < 0:
        tv = -b / (2.0 * a)
        if t0 <= tv <= t1:
            return {"t_peak": float(tv), "F_peak": float(eval_polynomial(fit, tv)), "at_boundary": False}
    f0, f1 = float(eval_polynomial(fit, t0)), float(eval_polynomial(fit, t1))
    return ({"t_peak": t0, "F_peak": f0, "at_boundary": True} if f0 >= f1 else
            {"t_peak": t1, "F_peak": f1, "at_boundary": True})


def _fit_vector(fit, t):
    """Rows [x^d, ..., x, 1] of the scaled design, x = (t - tc)/ts (eval_polynomial(fit, t) = rows . p)."""
    _, tc, ts = fit["_scaled"]
    return np.vander((np.atleast_1d(np.asarray(t, dtype=float)) - tc) / ts, fit["degree"] + 1)


def fit_mean_vector(fit, t0, t1, n=201):
    """g with g . p = the mean of the fitted curve over n equally spaced times in [t0, t1] [s] (as _mean_on)."""
    return _fit_vector(fit, np.linspace(t0, t1, n)).mean(axis=0)


def fit_interval(fit, g):
    """95 % half-width of g . p for a fit_polynomial fit (ls_interval on its own samples and residuals); NaN
    for a fit without its samples or too few correlation times. g: one vector or a list of them."""
    if "_data" not in fit:
        return float("nan") if np.ndim(g) == 1 else [float("nan")] * len(g)
    t, f = fit["_data"]
    return ls_interval(_fit_vector(fit, t), f, g)


def fit_mean_estimate(fit, t0, t1):
    """Mean of the fitted curve over [t0, t1] [s] with its 95 % interval (Estimate, unit of the force)."""
    g = fit_mean_vector(fit, t0, t1)
    return Estimate(float(g @ fit["_scaled"][0]), fit_interval(fit, g), "fit residuals")


def peak_time_estimate(fit):
    """Peak time [s] of a degree-2 fit (quadratic_peak) with a 95 % interval by the delta method: the vertex
    t_v = tc - ts p1 / (2 p0) (scaled coefficients p0 x^2 + p1 x + p2) moves by g . dp with
    g = ts (p1 / (2 p0^2), -1 / (2 p0), 0), and ls_interval gives the half-width of g . p. It counts the
    noise of the samples only, not whether a quadratic is the right shape. A peak on the window boundary
    has no interval (NaN; it is set by the engagement threshold, not by the fit)."""
    pk = quadratic_peak(fit)
    if pk["at_boundary"]:
        return Estimate(pk["t_peak"], float("nan"), "peak on the window boundary: no interval")
    p, _, ts = fit["_scaled"]
    g = ts * np.array([p[1] / (2.0 * p[0] ** 2), -1.0 / (2.0 * p[0]), 0.0])
    return Estimate(pk["t_peak"], fit_interval(fit, g), "delta method on the vertex")


def engagement_window(t, f, rel=ENGAGE_FRAC):
    """First and last sample with |f| > rel * max|f| (tool entry to exit, from the force itself)."""
    t = np.asarray(t, dtype=float)
    a = np.abs(np.asarray(f, dtype=float))
    if a.size == 0 or not np.any(np.isfinite(a)) or np.nanmax(a) <= 0:
        raise ValueError("force is zero everywhere: no engagement found")
    on = np.nonzero(a > rel * np.nanmax(a))[0]
    return Window(t[on[0]], t[on[-1]], note="|F| > %g max|F|" % rel)


# ---------------------------------------------------------------- shear-plane models
def shear_plane_forces(sigma_y_Pa, width_m, feed_m, rake_deg, mu, model="merchant"):
    """Merchant or Lee-Shaffer orthogonal-cut forces for a rigid perfectly plastic von Mises material.

    tau_s = sigma_y / sqrt(3); beta = atan(mu); phi = 45 + alpha/2 - beta/2 (Merchant) or 45 + alpha - beta
    (Lee-Shaffer); Fc = tau_s w f cos(beta - alpha)/(sin phi cos(phi + beta - alpha)); Ff the same with
    sin(beta - alpha) (thrust, > 0 pushes the tool away); chip thickness t_c = f cos(phi - alpha)/sin phi;
    chip speed along the rake face Vch/Vc = sin phi / cos(phi - alpha).
    Returns dict with phi_deg, Fc_N, Ff_N, chip_thickness_m, shear_strain, chip_speed_ratio.
    """
    if sigma_y_Pa <= 0 or width_m <= 0 or feed_m <= 0:
        raise ValueError("sigma_y, width and feed must be positive")
    if mu < 0:
        raise ValueError("friction coefficient must be >= 0")
    alpha = math.radians(rake_deg)
    beta = math.atan(mu)
    key = model.lower().replace("-", "_").replace(" ", "_")
    key = "lee_shaffer" if key == "leeshaffer" else key
    try:
        phi = cclib.shear_angle(rake_deg, mu, key)
    except ValueError:
        raise ValueError("unknown shear-plane model %r (merchant or lee_shaffer)" % model)
    tau = sigma_y_Pa / math.sqrt(3.0)
    fs = tau * width_m * feed_m
    den = math.sin(phi) * math.cos(phi + beta - alpha)
    return {
        "model": key,
        "mu": mu, "rake_deg": rake_deg, "phi_deg": math.degrees(phi), "tau_s_Pa": tau,
        "Fc_N": cclib.merchant_fc(tau, width_m, feed_m, rake_deg, mu, key),
        "Ff_N": fs * math.sin(beta - alpha) / den,
        "chip_thickness_m": feed_m * math.cos(phi - alpha) / math.sin(phi),
        "shear_strain": math.cos(alpha) / (math.sin(phi) * math.cos(phi - alpha)),
        "chip_speed_ratio": math.sin(phi) / math.cos(phi - alpha),
    }


def chip_lab_speed_ratio(sp):
    """Cutting-direction chip speed in the lab frame / Vc for a shear-plane solution ``sp``.

    The chip slides up the rake face at Vch relative to the tool, i.e. backwards by Vch sin(alpha) in the
    cutting direction: v_x / Vc = 1 - (Vch/Vc) sin(alpha).
    """
    return 1.0 - sp["chip_speed_ratio"] * math.sin(math.radians(sp["rake_deg"]))


def analytical_band(sigma_y_Pa, width_m, feed_m, rake_deg, mu):
    """Merchant / Lee-Shaffer values and the plausibility band (0.9-1.4 x Merchant Fc) for one CF."""
    m = shear_plane_forces(sigma_y_Pa, width_m, feed_m, rake_deg, mu, "merchant")
    ls = shear_plane_forces(sigma_y_Pa, width_m, feed_m, rake_deg, mu, "lee_shaffer")
    return {"mu": mu, "merchant": m, "lee_shaffer": ls,
            "Fc_models": (min(m["Fc_N"], ls["Fc_N"]), max(m["Fc_N"], ls["Fc_N"])),
            "Fc_plausible": (BAND_LOW_FACTOR * m["Fc_N"], BAND_HIGH_FACTOR * m["Fc_N"])}


# ---------------------------------------------------------------- chip metrics
def surface_height(x, dx, bin_dx=CHIP_BIN_DX):
    """Original free-surface height: the median over x-columns (width bin_dx*dx) of the column's top y.

    Apply to the earliest frame, where most of the surface is still uncut.
    """
    x = np.asarray(x, dtype=float)
    if x.ndim != 2 or x.shape[1] != 2 or x.shape[0] == 0:
        raise ValueError("positions must be an N x 2 array with N > 0")
    cols = np.floor((x[:, 0] - x[:, 0].min()) / (bin_dx * dx)).astype(int)
    tops = np.full(cols.max() + 1, -np.inf)
    np.maximum.at(tops, cols, x[:, 1])
    return float(np.median(tops[np.isfinite(tops)]))


def chip_metrics(x, dx, y_surface, rise_dx=CHIP_RISE_DX, bin_dx=CHIP_BIN_DX):
    """Chip length, thickness and area from the workpiece particles above the original surface.

    Chip = particles with y > y_surface + rise_dx*dx. Length = extent along the chip's principal axis
    (largest-variance direction) + dx. Thickness = median, over bins of width bin_dx*dx along that axis
    holding >= 3 particles, of the extent across the axis + dx. Area = n * dx^2.
    Comparative measures for a straight or mildly curled chip; a strongly curled chip makes the length an
    under- and the thickness an over-estimate, equally for all models.
    """
    x = np.asarray(x, dtype=float)
    c = x[x[:, 1] > y_surface + rise_dx * dx]
    out = {"n": int(c.shape[0]), "area_m2": c.shape[0] * dx * dx, "length_m": 0.0, "thickness_m": 0.0,
           "axis": (1.0, 0.0)}
    if c.shape[0] < 3:
        return out
    mc = c - c.mean(axis=0)
    w, v = np.linalg.eigh(mc.T @ mc)
    ax = v[:, np.argmax(w)]
    u = mc @ ax
    n = mc @ np.array([-ax[1], ax[0]])
    out["axis"] = (float(ax[0]), float(ax[1]))
    out["length_m"] = float(np.ptp(u) + dx)
    bins = np.floor((u - u.min()) / (bin_dx * dx)).astype(int)
    th = []
    for b in np.unique(bins):
        sel = n[bins == b]
        if sel.size >= 3:
            th.append(np.ptp(sel) + dx)
    out["thickness_m"] = float(np.median(th)) if th else float(np.ptp(n) + dx)
    return out


def rake_standoff(wp_x, tool_x, dx, rake_deg, bin_dx=CHIP_BIN_DX, reach_dx=STANDOFF_REACH_DX):
    """How far the chip stays from the rake face, from particle positions (orthogonal cut, tool moving +x).

    ``tool_x``: positions of the tool's particles (the SPH.NO.F tool; for an FE run, the SPH.NO.F tool at
    the same time -- identical profile and prescribed motion). Tip = the lowest tool particle (sharp tool,
    flank rising behind it); rake face direction u = (-sin a, cos a) from the tip, outward normal
    n = (cos a, sin a), a = rake angle. Face offset s_f = max over tool particles of (x - tip).n (the
    outer particle layer). Workpiece particles with along-face coordinate (x - tip).u in [0, face length]
    and (x - tip).n in (s_f - dx, s_f + reach_dx dx) are binned along the face (bins of bin_dx dx); each
    bin's standoff is min (x - tip).n - s_f. Returns dict(median_m, min_m, n_bins, touching_bins,
    median_dx): median / min over bins, bins with standoff <= 1 dx (particles one spacing off the face:
    touching lattices), and the median in units of dx. n_bins = 0 when no chip faces the rake.
    """
    wp = np.asarray(wp_x, dtype=float)
    tl = np.asarray(tool_x, dtype=float)
    out = {"median_m": float("nan"), "min_m": float("nan"), "n_bins": 0, "touching_bins": 0,
           "median_dx": float("nan")}
    if wp.ndim != 2 or tl.ndim != 2 or tl.shape[0] < 3 or wp.shape[0] == 0:
        return out
    al = math.radians(rake_deg)
    u = np.array([-math.sin(al), math.cos(al)])
    n = np.array([math.cos(al), math.sin(al)])
    lowest = np.nonzero(tl[:, 1] <= tl[:, 1].min() + 1e-9 * max(dx, 1e-300))[0]
    tip = tl[lowest[np.argmax(tl[lowest, 0])]]
    s_f = float(np.max((tl - tip) @ n))
    face_len = float(np.max((tl - tip) @ u))
    a = (wp - tip) @ u
    s = (wp - tip) @ n - s_f
    m = (a >= 0.0) & (a <= face_len) & (s > -dx) & (s < reach_dx * dx)
    if not np.any(m):
        return out
    bins = np.floor(a[m] / (bin_dx * dx)).astype(int)
    per = np.array([s[m][bins == b].min() for b in np.unique(bins)])
    out.update({"median_m": float(np.median(per)), "min_m": float(per.min()), "n_bins": int(per.size),
                "touching_bins": int(np.count_nonzero(per <= dx)), "median_dx": float(np.median(per) / dx)})
    return out


def corner_drop(x_first, x_last, body_is_wp, dx, corner_dx=3.0):
    """Mean vertical displacement [m] of the workpiece's bottom-left corner between two frames.

    Corner = workpiece particles within corner_dx * dx of the smallest x and of the smallest y in the
    first frame (same particle order in both frames). A workpiece held only at its right boundary (the
    paper's orthogonal boundary condition) swings as a cantilever; this measures by how much.
    """
    x0 = np.asarray(x_first, dtype=float)
    x1 = np.asarray(x_last, dtype=float)
    w = np.asarray(body_is_wp, dtype=bool)
    if x0.shape != x1.shape or not np.any(w):
        return float("nan")
    m = w & (x0[:, 0] <= x0[w, 0].min() + corner_dx * dx) & (x0[:, 1] <= x0[w, 1].min() + corner_dx * dx)
    return float(np.mean(x1[m, 1] - x0[m, 1])) if np.any(m) else float("nan")


# ---------------------------------------------------------------- claim checks
class Check:
    """Outcome of one claim check: verdict (PASS / FAIL / NOT CHECKED), the numbers behind it, sub-checks.

    Unpacks as ``verdict, numbers = check``.
    """

    def __init__(self, cid, text, verdict, numbers=None, parts=None, detail=""):
        self.id, self.text, self.verdict = cid, text, verdict
        self.numbers = dict(numbers or {})
        self.parts = list(parts or [])
        self.detail = detail

    def __iter__(self):
        return iter((self.verdict, self.numbers))

    @property
    def passed(self):
        return self.verdict == PASS

    def lines(self, indent=""):
        nums = ", ".join("%s=%s" % (k, _fmt(v)) for k, v in self.numbers.items())
        out = ["%s%-11s %s %s%s" % (indent, self.verdict, self.id, self.text, (" [" + nums + "]") if nums else "")]
        if self.detail:
            out.append(indent + "            " + self.detail)
        for p in self.parts:
            out.extend(p.lines(indent + "  "))
        return out


def _fmt(v):
    if isinstance(v, float):
        return "%.4g" % v
    return str(v)


def all_of(verdicts):
    """The verdict of 'all of these hold': any FAIL -> FAIL; else any NOT STEADY -> NOT STEADY; else any NOT
    RESOLVED -> NOT RESOLVED; else any NOT CHECKED -> NOT CHECKED; else PASS (also for no verdicts)."""
    verdicts = list(verdicts)
    for v in (FAIL, NOT_STEADY, NOT_RESOLVED, NOT_CHECKED):
        if v in verdicts:
            return v
    return PASS


def _combine(cid, text, parts, numbers=None):
    """A claim from its parts; its verdict is all_of(the parts' verdicts)."""
    return Check(cid, text, all_of(p.verdict for p in parts), numbers, parts)


def diff_ci(*half_widths):
    """95 % half-width of a sum or difference of independent estimates: sqrt(sum h^2) (NaN if any is NaN)."""
    return float(math.sqrt(sum(h * h for h in half_widths)))


def verdict_greater(d, hw, margin=0.0):
    """Three-way verdict of 'd > margin' for d known to +- hw (95 %): PASS if d - hw > margin (the whole
    interval above), FAIL if d + hw <= margin (none of it above), else NOT RESOLVED; NOT RESOLVED without an
    interval (hw NaN). hw = 0 gives the bare comparison."""
    if not math.isfinite(hw):
        return NOT_RESOLVED
    if d - hw > margin:
        return PASS
    if d + hw <= margin:
        return FAIL
    return NOT_RESOLVED


def verdict_within(d, hw, limit):
    """Three-way verdict of '|d| <= limit' for d known to +- hw (95 %): |d| then lies in
    [max(|d| - hw, 0), |d| + hw]; PASS if all of it is <= limit, FAIL if all of it is > limit, else NOT
    RESOLVED; NOT RESOLVED without an interval."""
    if not math.isfinite(hw):
        return NOT_RESOLVED
    if abs(d) + hw <= limit:
        return PASS
    if max(abs(d) - hw, 0.0) > limit:
        return FAIL
    return NOT_RESOLVED


def verdict_inside(x, hw, lo, hi):
    """Three-way verdict of 'lo <= x <= hi' for x known to +- hw (95 %): PASS if [x - hw, x + hw] lies inside
    [lo, hi], FAIL if it lies wholly outside (x + hw < lo or x - hw > hi), else NOT RESOLVED (the interval
    straddles a bound); NOT RESOLVED without an interval."""
    if not math.isfinite(hw):
        return NOT_RESOLVED
    if lo <= x - hw and x + hw <= hi:
        return PASS
    if x + hw < lo or x - hw > hi:
        return FAIL
    return NOT_RESOLVED


def if_steady(verdict, *estimates):
    """``verdict``, or NOT_STEADY when any of the estimates it judges is a mean over a window not shown steady
    (Estimate.not_steady): such a mean depends on where the window lies (docs/numerics.md §5.5)."""
    return NOT_STEADY if any(e is not None and e.not_steady for e in estimates) else verdict


def _steady_detail(named):
    """'; not steady: label (steady no)' for the estimates whose window is not shown steady, else ''."""
    bad = ["%s (steady %s)" % (label, e.steady) for label, e in named if e is not None and e.not_steady]
    return ("; window NOT STEADY for " + ", ".join(bad)) if bad else ""


def _ci_detail(named):
    """'95 % intervals: label +- hw N (source); ...' for [(label, Estimate, unit scale, unit)]."""
    out = []
    for label, e, scale, unit in named:
        if e.has_ci:
            out.append("%s +- %.3g %s (%s)" % (label, e.ci95 * scale, unit, e.source))
        else:
            out.append("%s: no interval (%s)" % (label, e.source))
    return "95 % intervals: " + "; ".join(out)


def _lo_hi(d, hw, scale=1.0):
    """The interval [max(|d| - hw, 0), |d| + hw] / scale of |d| (NaN without an interval)."""
    if not math.isfinite(hw):
        return float("nan"), float("nan")
    return max(abs(d) - hw, 0.0) / scale, (abs(d) + hw) / scale


def rel_diff(a, b, ref=None):
    """|a - b| / ref, ref defaulting to max(|a|, |b|); 0 when both are 0."""
    ref = max(abs(a), abs(b)) if ref is None else abs(ref)
    return 0.0 if ref == 0 else abs(a - b) / ref


def approx_equal(a, b, tol=APPROX_EQUAL_REL, ref=None):
    return rel_diff(a, b, ref) <= tol


def _missing(cid, text, what):
    return Check(cid, text, NOT_CHECKED, detail="missing: " + what)


def check_claim1(chip_sph, chip_cf0, chip_cf017, tol=APPROX_EQUAL_REL):
    """Claim 1 (Fig. 5): thickness SPH ~ both FE; SPH length between the FE lengths; CF=0 longest.

    Each argument is a chip_metrics() dict or None.
    """
    text = "chip morphology at the last frame (Fig. 5)"
    if chip_sph is None or chip_cf0 is None or chip_cf017 is None:
        return _missing("claim1", text, "a chip of SPH.NO.F, CF=0 or CF=0.17")
    ts, t0, t1 = chip_sph["thickness_m"], chip_cf0["thickness_m"], chip_cf017["thickness_m"]
    ls, l0, l1 = chip_sph["length_m"], chip_cf0["length_m"], chip_cf017["length_m"]
    r0, r1 = rel_diff(ts, t0), rel_diff(ts, t1)
    pa = Check("1a", "chip thickness SPH.NO.F ~ CF=0 and ~ CF=0.17 (within %g %%)" % (tol * 100),
               PASS if (r0 <= tol and r1 <= tol) else FAIL,
               {"t_sph_mm": ts * 1e3, "t_cf0_mm": t0 * 1e3, "t_cf017_mm": t1 * 1e3,
                "rel_diff_cf0": r0, "rel_diff_cf017": r1})
    pb = Check("1b", "chip length SPH.NO.F strictly between CF=0 and CF=0.17",
               PASS if min(l0, l1) < ls < max(l0, l1) else FAIL,
               {"L_sph_mm": ls * 1e3, "L_cf0_mm": l0 * 1e3, "L_cf017_mm": l1 * 1e3})
    pc = Check("1c", "CF=0 gives the longest chip", PASS if (l0 > ls and l0 > l1) else FAIL,
               {"L_sph_mm": ls * 1e3, "L_cf0_mm": l0 * 1e3, "L_cf017_mm": l1 * 1e3})
    return _combine("claim1", text, [pa, pb, pc])


def check_claim2(fc_sph, fc_cf0, fc_cf017, reference=None, tol=APPROX_EQUAL_REL):
    """Claim 2 (Fig. 6): Fc grows from CF=0 to CF=0.17; CF=0 ~ SPH.NO.F; both ~ the reference.

    fc_* are averaged cutting forces [N] with their 95 % intervals: Estimate, (mean, half-width[, source]) or
    None; a bare number has no interval (never taken as exact). ``reference`` = dict(kind='experiment',
    value=N) for a measured mean (taken as exact: the reference table has no uncertainty for it), or
    dict(kind='band', cf0=(low, high), sph=(low, high), what=...) for the analytical band (a band per model:
    the SPH.NO.F tool's friction is not imposed, so its band may be wider), or None.
    With an experiment, "agree" = within tol of the measured mean; with the band, "agree" = inside it.
    Every comparison is three-way (verdict_greater / verdict_within / verdict_inside) on the runs' independent
    intervals: the difference of two means has the half-width sqrt(h_a^2 + h_b^2) (diff_ci).
    """
    text = "orthogonal averaged cutting force (Fig. 6)"
    s, z, y = as_estimate(fc_sph), as_estimate(fc_cf0), as_estimate(fc_cf017)
    parts = []
    if z is None or y is None:
        parts.append(_missing("2a", "Fc grows from CF=0 to CF=0.17", "CF=0 or CF=0.17 force"))
    else:
        d, h = y.value - z.value, diff_ci(y.ci95, z.ci95)
        parts.append(Check("2a", "Fc grows from CF=0 to CF=0.17", if_steady(verdict_greater(d, h), z, y),
                           {"Fc_cf0_N": z.value, "Fc_cf017_N": y.value,
                            "ratio": y.value / z.value if z.value else float("nan"), "diff_N": d, "diff_ci95_N": h},
                           detail=_ci_detail([("CF=0", z, 1, "N"), ("CF=0.17", y, 1, "N")])
                           + _steady_detail([("CF=0", z), ("CF=0.17", y)])))
    if z is None or s is None:
        parts.append(_missing("2b", "CF=0 and SPH.NO.F agree", "CF=0 or SPH.NO.F force"))
    else:
        d, h = s.value - z.value, diff_ci(s.ci95, z.ci95)
        ref = max(abs(s.value), abs(z.value))
        lo, hi = _lo_hi(d, h, ref) if ref else (float("nan"), float("nan"))
        parts.append(Check("2b", "CF=0 and SPH.NO.F agree (within %g %%)" % (tol * 100),
                           if_steady(verdict_within(d, h, tol * ref), s, z),
                           {"Fc_sph_N": s.value, "Fc_cf0_N": z.value, "rel_diff": rel_diff(s.value, z.value),
                            "rel_diff_ci95": "%.3g-%.3g" % (lo, hi)},
                           detail=_ci_detail([("SPH.NO.F", s, 1, "N"), ("CF=0", z, 1, "N")])
                           + _steady_detail([("SPH.NO.F", s), ("CF=0", z)])))
    if reference is None:
        parts.append(_missing("2c", "CF=0 and SPH.NO.F agree with the experiment", "experimental value and band"))
    elif z is None or s is None:
        parts.append(_missing("2c", "CF=0 and SPH.NO.F agree with the reference", "CF=0 or SPH.NO.F force"))
    elif reference["kind"] == "experiment":
        e = reference["value"]
        r0, rs = rel_diff(z.value, e, e), rel_diff(s.value, e, e)
        v = if_steady(all_of([verdict_within(z.value - e, z.ci95, tol * abs(e)),
                              verdict_within(s.value - e, s.ci95, tol * abs(e))]), z, s)
        parts.append(Check("2c", "CF=0 and SPH.NO.F agree with the EXPERIMENT (within %g %% of %.4g N)"
                           % (tol * 100, e), v, {"Fc_exp_N": e, "rel_diff_cf0": r0, "rel_diff_sph": rs},
                           detail="source: " + reference.get("source", "experiment") + "; experiment taken as "
                           "exact; " + _ci_detail([("CF=0", z, 1, "N"), ("SPH.NO.F", s, 1, "N")])
                           + _steady_detail([("CF=0", z), ("SPH.NO.F", s)])))
    else:
        (l0, h0), (ls, hs) = reference["cf0"], reference["sph"]
        v = if_steady(all_of([verdict_inside(z.value, z.ci95, l0, h0), verdict_inside(s.value, s.ci95, ls, hs)]), z, s)
        what = reference.get("what", "")
        parts.append(Check("2c", "no experimental value: CF=0 in [%.4g, %.4g] N and SPH.NO.F in [%.4g, %.4g] N, "
                           "the ANALYTICAL band (not experimental)" % (l0, h0, ls, hs), v,
                           {"Fc_cf0_N": z.value, "ci95_cf0_N": z.ci95, "Fc_sph_N": s.value, "ci95_sph_N": s.ci95},
                           detail=(what + "; " if what else "") + _ci_detail([("CF=0", z, 1, "N"), ("SPH.NO.F", s, 1, "N")])
                           + _steady_detail([("CF=0", z), ("SPH.NO.F", s)])))
    return _combine("claim2", text, parts)


def check_claim3(snapshots, speed_m_s):
    """Claim 3 (Fig. 7) sanity: the requested snapshot times exist, and in each the chip's median speed
    along the cutting direction lies in (0, Vc] (a chip sliding up a positive-rake face moves slower than
    the tool in the cutting direction). ``snapshots`` = list of dict(t_req, t_s, chip_vc_median or None).
    The paper gives no numbers for Fig. 7, so this is a plausibility check of the figure, not a comparison.
    """
    text = "velocity along the cutting direction at 0.05, 0.14, 0.2 ms (Fig. 7, qualitative)"
    if not snapshots:
        return _missing("claim3", text, "frames")
    parts = []
    for s in snapshots:
        cid = "3@%.3gms" % (s["t_req"] * 1e3)
        if s.get("t_s") is None:
            parts.append(_missing(cid, "snapshot", "no frame near %.3g ms" % (s["t_req"] * 1e3)))
            continue
        v = s.get("chip_vc_median")
        if v is None:
            parts.append(Check(cid, "frame at %.4g ms: no chip yet" % (s["t_s"] * 1e3), NOT_CHECKED,
                               {"t_frame_ms": s["t_s"] * 1e3}))
            continue
        ratio = v / speed_m_s
        parts.append(Check(cid, "frame at %.4g ms: median chip speed / Vc in (0, 1]" % (s["t_s"] * 1e3),
                           PASS if 0.0 < ratio <= 1.0 else FAIL, {"t_frame_ms": s["t_s"] * 1e3, "v_over_Vc": ratio}))
    return _combine("claim3", text, parts)


def _mean_on(fit, t0, t1, n=201):
    tt = np.linspace(t0, t1, n)
    return float(np.mean(eval_polynomial(fit, tt)))


def check_claim4(fit_sph, fit_cf0, fit_cf017, tol=APPROX_EQUAL_REL, same_time=SAME_TIME_FRAC,
                 earlier_min=EARLIER_MIN_FRAC):
    """Claim 4 (Figs 8-9), part by part, on the quadratic fits of the rotational horizontal force.

    The comparison window is the intersection of the three fits' engagement windows, split at its middle
    into first and second half; "start" is its first quarter. Parts:
      4a SPH.NO.F lower than CF=0 and CF=0.17 in the first half (mean of the fitted curves);
      4b SPH.NO.F higher than CF=0 in the second half;
      4c SPH.NO.F and CF=0.17 peak at the same time (|dt| <= same_time * duration);
      4d CF=0 peaks earlier than both (by > earlier_min * duration);
      4e CF=0 and CF=0.17 close at the start (|mean diff over first quarter| <= tol * CF=0.17 peak);
      4f CF=0.17 larger than CF=0 later: mean(F017 - F0) over the second half > 0 and > that over the
         first quarter.
    Each comparison is three-way (PASS / FAIL / NOT RESOLVED) on 95 % intervals: the sub-window means of a
    fitted curve and the difference of two of them (4f) from the fit's autocorrelated residuals
    (fit_interval), the peak times by the delta method (peak_time_estimate); runs independent (diff_ci).
    The duration and the reference peak of 4e are taken as exact scales. A fit without its samples (or with
    too few correlation times) has no interval: NOT RESOLVED.
    """
    text = "rotational horizontal force, quadratic fits (Figs 8-9)"
    if fit_sph is None or fit_cf0 is None or fit_cf017 is None:
        return _missing("claim4", text, "a fit of SPH.NO.F, CF=0 or CF=0.17")
    a = max(fit_sph["t0"], fit_cf0["t0"], fit_cf017["t0"])
    b = min(fit_sph["t1"], fit_cf0["t1"], fit_cf017["t1"])
    if b <= a:
        return Check("claim4", text, NOT_CHECKED, detail="the engagement windows do not overlap")
    dur, mid, q1 = b - a, 0.5 * (a + b), a + 0.25 * (b - a)
    s1, z1, y1 = fit_mean_estimate(fit_sph, a, mid), fit_mean_estimate(fit_cf0, a, mid), fit_mean_estimate(fit_cf017, a, mid)
    s2, z2 = fit_mean_estimate(fit_sph, mid, b), fit_mean_estimate(fit_cf0, mid, b)
    ps, p0, p1 = quadratic_peak(fit_sph), quadratic_peak(fit_cf0), quadratic_peak(fit_cf017)
    ts, t0, t1 = peak_time_estimate(fit_sph), peak_time_estimate(fit_cf0), peak_time_estimate(fit_cf017)
    ms = 1e3
    fits_note = "(intervals from each fit's residuals, tau_int x %g; docs/numerics.md §5.4)" % FIT_TAU_SAFETY
    d_sz, h_sz = z1.value - s1.value, diff_ci(z1.ci95, s1.ci95)
    d_sy, h_sy = y1.value - s1.value, diff_ci(y1.ci95, s1.ci95)
    parts = [
        Check("4a", "first half: SPH.NO.F lower than CF=0 and CF=0.17",
              all_of([verdict_greater(d_sz, h_sz), verdict_greater(d_sy, h_sy)]),
              {"mean_sph_N": s1.value, "mean_cf0_N": z1.value, "mean_cf017_N": y1.value,
               "cf0_minus_sph_N": "%.3g +- %.3g" % (d_sz, h_sz), "cf017_minus_sph_N": "%.3g +- %.3g" % (d_sy, h_sy)},
              detail=_ci_detail([("SPH.NO.F", s1, 1, "N"), ("CF=0", z1, 1, "N"), ("CF=0.17", y1, 1, "N")]) + " " + fits_note),
    ]
    d, h = s2.value - z2.value, diff_ci(s2.ci95, z2.ci95)
    parts.append(Check("4b", "second half: SPH.NO.F higher than CF=0", verdict_greater(d, h),
                       {"mean_sph_N": s2.value, "mean_cf0_N": z2.value, "sph_minus_cf0_N": "%.3g +- %.3g" % (d, h)},
                       detail=_ci_detail([("SPH.NO.F", s2, 1, "N"), ("CF=0", z2, 1, "N")]) + " " + fits_note))
    peak_note = ("; peak times by the delta method on each fit's vertex: the noise of the samples only, not "
                 "the choice of a quadratic")
    dts, hts = ps["t_peak"] - p1["t_peak"], diff_ci(ts.ci95, t1.ci95)
    parts.append(Check("4c", "SPH.NO.F and CF=0.17 peak at the same time (within %g %% of the engagement)"
                       % (same_time * 100), verdict_within(dts, hts, same_time * dur),
                       {"t_peak_sph_ms": ps["t_peak"] * ms, "t_peak_cf017_ms": p1["t_peak"] * ms,
                        "dt_over_duration": abs(dts) / dur, "dt_ms": "%.3g +- %.3g" % (dts * ms, hts * ms)},
                       detail=_ci_detail([("t_peak SPH.NO.F", ts, ms, "ms"), ("t_peak CF=0.17", t1, ms, "ms")]) + peak_note))
    e_s, e_1 = ps["t_peak"] - p0["t_peak"], p1["t_peak"] - p0["t_peak"]
    h_s, h_1 = diff_ci(ts.ci95, t0.ci95), diff_ci(t1.ci95, t0.ci95)
    parts.append(Check("4d", "CF=0 peaks earlier than SPH.NO.F and CF=0.17 (by > %g %% of the engagement)"
                       % (earlier_min * 100),
                       all_of([verdict_greater(e_s, h_s, earlier_min * dur), verdict_greater(e_1, h_1, earlier_min * dur)]),
                       {"t_peak_cf0_ms": p0["t_peak"] * ms, "lead_vs_sph_ms": e_s * ms, "lead_vs_cf017_ms": e_1 * ms,
                        "lead_ci95_ms": "%.3g / %.3g" % (h_s * ms, h_1 * ms), "margin_ms": earlier_min * dur * ms,
                        "peak_at_boundary": any(p["at_boundary"] for p in (ps, p0, p1))},
                       detail=_ci_detail([("t_peak CF=0", t0, ms, "ms"), ("t_peak SPH.NO.F", ts, ms, "ms"),
                                          ("t_peak CF=0.17", t1, ms, "ms")]) + peak_note))
    y_q, z_q = fit_mean_estimate(fit_cf017, a, q1), fit_mean_estimate(fit_cf0, a, q1)
    d_early, h_early = y_q.value - z_q.value, diff_ci(y_q.ci95, z_q.ci95)
    y2 = fit_mean_estimate(fit_cf017, mid, b)
    d_late, h_late = y2.value - z2.value, diff_ci(y2.ci95, z2.ci95)
    ref = abs(p1["F_peak"])
    lo, hi = _lo_hi(d_early, h_early, ref) if ref else (float("nan"), float("nan"))
    parts.append(Check("4e", "start (first quarter): CF=0 and CF=0.17 close (within %g %% of the CF=0.17 peak)"
                       % (tol * 100), verdict_within(d_early, h_early, tol * ref) if ref > 0 else FAIL,
                       {"mean_diff_N": d_early, "F_peak_cf017_N": p1["F_peak"],
                        "rel": abs(d_early) / ref if ref else float("nan"), "rel_ci95": "%.3g-%.3g" % (lo, hi)},
                       detail=_ci_detail([("CF=0.17", y_q, 1, "N"), ("CF=0", z_q, 1, "N")]) + " " + fits_note))
    # the growth of the gap, (late - early) of CF=0.17 minus that of CF=0: one functional per fit, so the
    # correlation of a fit's early and late means is kept
    g017 = fit_mean_vector(fit_cf017, mid, b) - fit_mean_vector(fit_cf017, a, q1)
    g0 = fit_mean_vector(fit_cf0, mid, b) - fit_mean_vector(fit_cf0, a, q1)
    h_grow = diff_ci(fit_interval(fit_cf017, g017), fit_interval(fit_cf0, g0))
    parts.append(Check("4f", "later (second half): CF=0.17 larger than CF=0, and the gap grows",
                       all_of([verdict_greater(d_late, h_late), verdict_greater(d_late - d_early, h_grow)]),
                       {"mean_diff_late_N": d_late, "mean_diff_start_N": d_early,
                        "late_ci95_N": h_late, "growth_N": "%.3g +- %.3g" % (d_late - d_early, h_grow)},
                       detail="95 % intervals from each fit's residuals (tau_int x " + "%g" % FIT_TAU_SAFETY
                              + "); the growth's from one functional (late mean - early mean) per fit"))
    return _combine("claim4", text, parts, {"window_ms": "%.4g-%.4g" % (a * ms, b * ms)})
