#!/usr/bin/python3
"""Arithmetic of the speed-accuracy resolution sweep (issue 9): pure functions, no I/O, no driver.

Convergence model
-----------------
A quantity computed at particle spacing h behaves, in the asymptotic range, like

    f(h) = f_inf + C h^p

with f_inf the converged value and p the observed order. Three runs at spacings h1 > h2 > h3 (coarse to
fine) fix the three unknowns. Eliminating f_inf and C gives one equation in p,

    (f1 - f2) / (f2 - f3) = (h1^p - h2^p) / (h2^p - h3^p),                                    (*)

which is solved by bisection because the spacings of the sweep (5, 7, 10, 14, 20, 28, 40 particles across
the chip) are only approximately in constant ratio. The right-hand side of (*) grows monotonically with p
for h1 > h2 > h3 > 0, from ln(h1/h2)/ln(h2/h3) at p -> 0 to infinity, so (*) has at most one positive
root. Then

    C = (f2 - f3) / (h2^p - h3^p),    f_inf = f3 - C h3^p.

When the extrapolation is not trusted
-------------------------------------
* the three values are not monotone in h (f1 - f2 and f2 - f3 differ in sign): oscillatory convergence or
  noise; no p exists; status "oscillating";
* two of them are equal (to 1e-12 relative): status "stalled" (no information on p);
* the ratio lies below the p -> 0 limit (the differences grow towards fine h, which no positive order
  explains: the runs are not in the asymptotic range, or not converging): status "diverging";
* the root p lies outside [P_MIN, P_MAX] = [0.5, 5]: the runs are not in the asymptotic range (a tiny p
  means the extrapolated value runs far past the data; a large one means the coarse run is an outlier);
  status "order out of range", p is reported;
* fewer than three successful runs: status "too few runs".
In each of these cases no extrapolated value is used: the reference is the finest successful run and the
table says so ("reference = finest run"), since then every error is measured against a value that is
itself not converged.

Errors, thresholds, Pareto front
--------------------------------
relative error e = |f - f_ref| / |f_ref|. The cheapest run within a tolerance is the one of least wall time
whose e <= tolerance (10 % and 5 %). The Pareto front of (wall time, error) points is the set of points that
no other point beats in both (less or equal time and error, one of them strictly less).
"""
import math

P_MIN = 0.5
P_MAX = 5.0
EQUAL_REL = 1e-12
THRESHOLDS = (0.10, 0.05)

EXTRAPOLATED = "extrapolated"
OSCILLATING = "oscillating"
STALLED = "stalled"
DIVERGING = "diverging"
ORDER_OUT_OF_RANGE = "order out of range"
TOO_FEW = "too few runs"
NO_RUNS = "no runs"


def _ratio_model(p, h1, h2, h3):
    """Right-hand side of (*): (h1^p - h2^p) / (h2^p - h3^p), continued to its limit at p = 0."""
    if p == 0.0:
        return math.log(h1 / h2) / math.log(h2 / h3)
    # scale by h3^p to keep large p finite: (a^p - b^p)/(b^p - 1) with a = h1/h3, b = h2/h3 > 1
    a, b = h1 / h3, h2 / h3
    return math.expm1(p * math.log(a)) / math.expm1(p * math.log(b)) - 1.0


def observed_order(h, f, p_hi=60.0, tol=1e-14, max_iter=400):
    """Solve (*) for p by bisection.

    h: three spacings, strictly decreasing (coarse -> fine); f: the three values.
    Returns (p, status): p is None unless a positive root exists; status is EXTRAPOLATED (a root; the caller
    still checks its range), OSCILLATING, STALLED or DIVERGING.
    """
    if len(h) != 3 or len(f) != 3:
        raise ValueError("observed_order needs exactly three spacings and three values")
    h1, h2, h3 = (float(x) for x in h)
    f1, f2, f3 = (float(x) for x in f)
    if not (h1 > h2 > h3 > 0.0):
        raise ValueError("spacings must be positive and strictly decreasing (coarse to fine), got %r" % (h,))
    if not all(math.isfinite(x) for x in (f1, f2, f3)):
        raise ValueError("values must be finite, got %r" % (f,))
    scale = max(abs(f1), abs(f2), abs(f3), 1e-300)
    d12, d23 = f1 - f2, f2 - f3
    if abs(d12) <= EQUAL_REL * scale or abs(d23) <= EQUAL_REL * scale:
        return None, STALLED
    if (d12 > 0) != (d23 > 0):
        return None, OSCILLATING
    r = d12 / d23
    lo = 0.0
    if r <= _ratio_model(lo, h1, h2, h3):
        return None, DIVERGING
    hi = p_hi
    if r >= _ratio_model(hi, h1, h2, h3):
        return hi, EXTRAPOLATED  # beyond any physical order; the range check flags it
    for _ in range(max_iter):
        mid = 0.5 * (lo + hi)
        if _ratio_model(mid, h1, h2, h3) < r:
            lo = mid
        else:
            hi = mid
        if hi - lo <= tol * max(1.0, hi):
            break
    return 0.5 * (lo + hi), EXTRAPOLATED


def richardson(h, f, p_min=P_MIN, p_max=P_MAX):
    """Richardson extrapolation from three runs (coarse -> fine spacings h, values f).

    Returns a dict: status (see module doc), p (None if none exists), f_inf (None unless status is
    EXTRAPOLATED), C, and note (a sentence for the table).
    """
    p, status = observed_order(h, f)
    out = {"status": status, "p": p, "f_inf": None, "C": None, "note": ""}
    if status != EXTRAPOLATED:
        out["note"] = {OSCILLATING: "non-monotone in h (oscillating): no extrapolation",
                       STALLED: "two values equal: order undefined, no extrapolation",
                       DIVERGING: "successive differences grow as h shrinks (not in the asymptotic range): "
                                  "no extrapolation"}[status]
        return out
    h2, h3 = float(h[1]), float(h[2])
    c = (float(f[1]) - float(f[2])) / (h2 ** p - h3 ** p)
    out["C"] = c
    if not (p_min <= p <= p_max):
        out["status"] = ORDER_OUT_OF_RANGE
        out["note"] = "observed order p = %.3g outside [%g, %g]: not asymptotic, no extrapolation" % (
            p, p_min, p_max)
        return out
    out["f_inf"] = float(f[2]) - c * h3 ** p
    out["note"] = "Richardson, p = %.3g" % p
    return out


def converged_value(h, f):
    """Reference value of a sequence of successful runs (any order; None values are dropped).

    Uses the three finest runs. Returns dict: status, p, f_inf (None when not extrapolated), f_ref (the value
    errors are measured against: f_inf, or the finest run), ref_is_finest, used_h (the three spacings used),
    note, monotone_all (True when every successive difference over all runs has one sign).
    """
    pts = sorted(((float(a), float(b)) for a, b in zip(h, f) if b is not None and math.isfinite(float(b))),
                 key=lambda t: -t[0])
    # one value per spacing
    uniq = []
    for a, b in pts:
        if uniq and abs(uniq[-1][0] - a) <= 1e-12 * a:
            raise ValueError("two runs at the same spacing %g" % a)
        uniq.append((a, b))
    diffs = [uniq[i][1] - uniq[i + 1][1] for i in range(len(uniq) - 1)]
    monotone_all = all(d > 0 for d in diffs) or all(d < 0 for d in diffs)
    base = {"p": None, "f_inf": None, "monotone_all": monotone_all if len(uniq) >= 3 else None,
            "used_h": [a for a, _ in uniq[-3:]]}
    if not uniq:
        return dict(base, status=NO_RUNS, f_ref=None, ref_is_finest=False, note="no successful run")
    if len(uniq) < 3:
        return dict(base, status=TOO_FEW, f_ref=uniq[-1][1], ref_is_finest=True,
                    note="%d successful run(s): no extrapolation; reference = finest run" % len(uniq))
    hh = [a for a, _ in uniq[-3:]]
    ff = [b for _, b in uniq[-3:]]
    r = richardson(hh, ff)
    out = dict(base, status=r["status"], p=r["p"], f_inf=r["f_inf"], note=r["note"])
    if r["f_inf"] is None:
        out.update(f_ref=ff[-1], ref_is_finest=True, note=r["note"] + "; reference = finest run")
    else:
        out.update(f_ref=r["f_inf"], ref_is_finest=False)
    return out


def rel_error(f, f_ref):
    """|f - f_ref| / |f_ref|; None if either is None or f_ref is 0."""
    if f is None or f_ref is None or f_ref == 0 or not math.isfinite(f) or not math.isfinite(f_ref):
        return None
    return abs(f - f_ref) / abs(f_ref)


def cheapest_within(points, tol):
    """points: iterable of (label, cost, error). The point of least cost with error <= tol, or None."""
    ok = [p for p in points if p[2] is not None and p[1] is not None and p[2] <= tol]
    if not ok:
        return None
    return min(ok, key=lambda p: (p[1], p[2]))


def pareto_front(points):
    """points: iterable of (label, cost, error). Non-dominated points, sorted by cost."""
    pts = [p for p in points if p[1] is not None and p[2] is not None]
    front = []
    for p in pts:
        dominated = any(q is not p and q[1] <= p[1] and q[2] <= p[2] and (q[1] < p[1] or q[2] < p[2])
                        for q in pts)
        if not dominated:
            front.append(p)
    return sorted(front, key=lambda p: (p[1], p[2]))


def fit_power_law(x, y):
    """Least-squares fit of y = a x^k on log-log axes; returns (a, k). Needs >= 2 positive points."""
    pts = [(math.log(float(a)), math.log(float(b))) for a, b in zip(x, y)
           if a is not None and b is not None and a > 0 and b > 0]
    if len(pts) < 2:
        raise ValueError("need at least two positive points, got %d" % len(pts))
    n = len(pts)
    mx = sum(p[0] for p in pts) / n
    my = sum(p[1] for p in pts) / n
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    if sxx == 0:
        raise ValueError("all x equal")
    k = sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx
    return math.exp(my - k * mx), k


def power_law_cost(res, res0, cost0, exponent=3.0):
    """Cost estimate at resolution res from a measured cost0 at res0, cost ~ res^exponent."""
    return cost0 * (float(res) / float(res0)) ** exponent
