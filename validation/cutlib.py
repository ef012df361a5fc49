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
Orderings ("lower", "higher", "grows", "longest", "between") are strict inequalities of the stated means;
no margin is added, the numbers are printed next to every verdict.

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
DEFAULT_WINDOW_S = (0.1e-3, 0.2e-3)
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
            "rms": float(np.sqrt(np.mean(r * r))), "_scaled": (p_scaled, tc, ts)}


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


def _combine(cid, text, parts, numbers=None):
    verdicts = [p.verdict for p in parts]
    if any(v == NOT_CHECKED for v in verdicts):
        v = NOT_CHECKED if all(x == NOT_CHECKED for x in verdicts) or FAIL not in verdicts else FAIL
    else:
        v = PASS if all(x == PASS for x in verdicts) else FAIL
    return Check(cid, text, v, numbers, parts)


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

    fc_* are averaged cutting forces [N] (or None). ``reference`` = dict(kind='experiment', value=N) for a
    measured mean, or dict(kind='band', cf0=(low, high), sph=(low, high), what=...) for the analytical band
    (a band per model: the SPH.NO.F tool's friction is not imposed, so its band may be wider), or None.
    With an experiment, "agree" = within tol of the measured mean; with the band, "agree" = inside it.
    """
    text = "orthogonal averaged cutting force (Fig. 6)"
    parts = []
    if fc_cf0 is None or fc_cf017 is None:
        parts.append(_missing("2a", "Fc grows from CF=0 to CF=0.17", "CF=0 or CF=0.17 force"))
    else:
        parts.append(Check("2a", "Fc grows from CF=0 to CF=0.17", PASS if fc_cf017 > fc_cf0 else FAIL,
                           {"Fc_cf0_N": fc_cf0, "Fc_cf017_N": fc_cf017, "ratio": fc_cf017 / fc_cf0 if fc_cf0 else float("nan")}))
    if fc_cf0 is None or fc_sph is None:
        parts.append(_missing("2b", "CF=0 and SPH.NO.F agree", "CF=0 or SPH.NO.F force"))
    else:
        r = rel_diff(fc_sph, fc_cf0)
        parts.append(Check("2b", "CF=0 and SPH.NO.F agree (within %g %%)" % (tol * 100), PASS if r <= tol else FAIL,
                           {"Fc_sph_N": fc_sph, "Fc_cf0_N": fc_cf0, "rel_diff": r}))
    if reference is None:
        parts.append(_missing("2c", "CF=0 and SPH.NO.F agree with the experiment", "experimental value and band"))
    elif fc_cf0 is None or fc_sph is None:
        parts.append(_missing("2c", "CF=0 and SPH.NO.F agree with the reference", "CF=0 or SPH.NO.F force"))
    elif reference["kind"] == "experiment":
        e = reference["value"]
        r0, rs = rel_diff(fc_cf0, e, e), rel_diff(fc_sph, e, e)
        parts.append(Check("2c", "CF=0 and SPH.NO.F agree with the EXPERIMENT (within %g %% of %.4g N)"
                           % (tol * 100, e), PASS if (r0 <= tol and rs <= tol) else FAIL,
                           {"Fc_exp_N": e, "rel_diff_cf0": r0, "rel_diff_sph": rs},
                           detail="source: " + reference.get("source", "experiment")))
    else:
        (l0, h0), (ls, hs) = reference["cf0"], reference["sph"]
        ins0, inss = l0 <= fc_cf0 <= h0, ls <= fc_sph <= hs
        parts.append(Check("2c", "no experimental value: CF=0 in [%.4g, %.4g] N and SPH.NO.F in [%.4g, %.4g] N, "
                           "the ANALYTICAL band (not experimental)" % (l0, h0, ls, hs),
                           PASS if (ins0 and inss) else FAIL,
                           {"Fc_cf0_N": fc_cf0, "Fc_sph_N": fc_sph},
                           detail=reference.get("what", "")))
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
    """
    text = "rotational horizontal force, quadratic fits (Figs 8-9)"
    if fit_sph is None or fit_cf0 is None or fit_cf017 is None:
        return _missing("claim4", text, "a fit of SPH.NO.F, CF=0 or CF=0.17")
    a = max(fit_sph["t0"], fit_cf0["t0"], fit_cf017["t0"])
    b = min(fit_sph["t1"], fit_cf0["t1"], fit_cf017["t1"])
    if b <= a:
        return Check("claim4", text, NOT_CHECKED, detail="the engagement windows do not overlap")
    dur, mid, q1 = b - a, 0.5 * (a + b), a + 0.25 * (b - a)
    s1, z1, y1 = _mean_on(fit_sph, a, mid), _mean_on(fit_cf0, a, mid), _mean_on(fit_cf017, a, mid)
    s2, z2 = _mean_on(fit_sph, mid, b), _mean_on(fit_cf0, mid, b)
    ps, p0, p1 = quadratic_peak(fit_sph), quadratic_peak(fit_cf0), quadratic_peak(fit_cf017)
    ms = 1e3
    parts = [
        Check("4a", "first half: SPH.NO.F lower than CF=0 and CF=0.17", PASS if (s1 < z1 and s1 < y1) else FAIL,
              {"mean_sph_N": s1, "mean_cf0_N": z1, "mean_cf017_N": y1}),
        Check("4b", "second half: SPH.NO.F higher than CF=0", PASS if s2 > z2 else FAIL,
              {"mean_sph_N": s2, "mean_cf0_N": z2}),
    ]
    dts = abs(ps["t_peak"] - p1["t_peak"])
    parts.append(Check("4c", "SPH.NO.F and CF=0.17 peak at the same time (within %g %% of the engagement)"
                       % (same_time * 100), PASS if dts <= same_time * dur else FAIL,
                       {"t_peak_sph_ms": ps["t_peak"] * ms, "t_peak_cf017_ms": p1["t_peak"] * ms,
                        "dt_over_duration": dts / dur}))
    e_s, e_1 = ps["t_peak"] - p0["t_peak"], p1["t_peak"] - p0["t_peak"]
    parts.append(Check("4d", "CF=0 peaks earlier than SPH.NO.F and CF=0.17 (by > %g %% of the engagement)"
                       % (earlier_min * 100), PASS if (e_s > earlier_min * dur and e_1 > earlier_min * dur) else FAIL,
                       {"t_peak_cf0_ms": p0["t_peak"] * ms, "lead_vs_sph_ms": e_s * ms, "lead_vs_cf017_ms": e_1 * ms,
                        "peak_at_boundary": any(p["at_boundary"] for p in (ps, p0, p1))}))
    d_early = _mean_on(fit_cf017, a, q1) - _mean_on(fit_cf0, a, q1)
    d_late = _mean_on(fit_cf017, mid, b) - _mean_on(fit_cf0, mid, b)
    ref = abs(p1["F_peak"])
    parts.append(Check("4e", "start (first quarter): CF=0 and CF=0.17 close (within %g %% of the CF=0.17 peak)"
                       % (tol * 100), PASS if (ref > 0 and abs(d_early) <= tol * ref) else FAIL,
                       {"mean_diff_N": d_early, "F_peak_cf017_N": p1["F_peak"],
                        "rel": abs(d_early) / ref if ref else float("nan")}))
    parts.append(Check("4f", "later (second half): CF=0.17 larger than CF=0, and the gap grows",
                       PASS if (d_late > 0 and d_late > d_early) else FAIL,
                       {"mean_diff_late_N": d_late, "mean_diff_start_N": d_early}))
    return _combine("claim4", text, parts, {"window_ms": "%.4g-%.4g" % (a * ms, b * ms)})
