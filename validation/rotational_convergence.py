#!/usr/bin/python3
"""Why does the rotational Fc converge slowly? Measurements on rotational runs at several resolutions.

    /usr/bin/python3 validation/rotational_convergence.py --from runs/report14 --json out.json \
        --figure docs/figures/rotational_convergence.png

For each tool model and resolution it measures, from the run files (no driver run):

* the window means of Fc over nested windows of tool angle phi (measured from the middle of the engagement,
  phi_e = half the engaged arc angle): |phi| <= 0.5 phi_e (the driver's steady window, the middle half of the
  engagement), <= 0.25 phi_e and <= 0.1 phi_e, and each sequence's observed order (Richardson, three finest);
* a linear fit Fc(phi) = k h(phi) + b over the driver's window, h(phi) = a - R (1 - cos phi) the nominal
  depth of the tool tip below the original surface at angle phi: k is the cutting force per depth [N/m] and
  d = b / k [m] the depth the force behaves as if the cut were deeper by (d / dx: in particle spacings). If
  d / dx is the same at every resolution, the error is an O(dx) offset, i.e. order 1;
* a first-order fit Fc = F_inf (1 + c dx / a) over all resolutions (c: the O(dx) error in units of dx / a);
* the groove the tool leaves (last frame, after the exit): per dx column over |x| <= 0.5 x_e, the highest
  workpiece particle below the tip path + 4 dx, + dx/2 (the material surface), against the tip circle; the
  median and quartiles of e = groove depth - tip depth (positive: cut deeper than the tip path), in dx.

Exit codes: 0 ok; 2 bad input.
"""
import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import cclib  # noqa: E402

cclib.require("numpy", "h5py")
import numpy as np  # noqa: E402

import h5io  # noqa: E402

sys.path.insert(0, os.path.join(cclib.PROJECT_ROOT, "bench", "study"))
import sweeplib  # noqa: E402

# windows of phi / phi_e: (-0.5, 0.5) = the driver's window (the middle half of the engagement), two narrower
# central ones, and the window's first (entry side) and second half
WINDOWS = ((-0.5, 0.5), (-0.25, 0.25), (-0.1, 0.1), (-0.5, 0.0), (0.0, 0.5))
CAP_DX = 4.0  # the groove surface is searched below the tip path + CAP_DX dx (the chip is further up)


def geometry(run):
    """(R, a, omega, t_mid, phi_e) of a rotational run from its root attributes (SI)."""
    R = float(run.attr("tool_radius_mm")) * 1e-3
    a = float(run.attr("radial_depth_mm")) * 1e-3
    omega = float(run.attr("omega_rad_s"))
    t_in, t_out = float(run.attr("engagement_start_ms")) * 1e-3, float(run.attr("engagement_end_ms")) * 1e-3
    return R, a, omega, 0.5 * (t_in + t_out), math.acos((R - a) / R)


def nominal_depth(phi, R, a):
    """Depth of the tool tip below the original surface at angle phi from the middle of the engagement [m]."""
    return a - R * (1.0 - np.cos(phi))


def tip_depth_at_x(x, R, a):
    """Depth of the tip circle (centre (0, R - a), radius R) below the surface y = 0 at abscissa x [m]."""
    return np.sqrt(np.maximum(R * R - x * x, 0.0)) - (R - a)


def window_means(phi, f, phi_e, windows=WINDOWS):
    """{(lo, hi): mean of f over lo phi_e <= phi <= hi phi_e}."""
    return {w: float(np.mean(f[(phi >= w[0] * phi_e) & (phi <= w[1] * phi_e)])) for w in windows}


def depth_fit(phi, f, R, a, phi_e, w=0.5):
    """Least squares f = k h(phi) + b over |phi| <= w phi_e: (k [N/m], b [N], d = b / k [m])."""
    m = np.abs(phi) <= w * phi_e
    h = nominal_depth(phi[m], R, a)
    k, b = np.polyfit(h, f[m], 1)
    return float(k), float(b), float(b / k)


def surface_tops(xy, dx, x_centres, y_cap):
    """Per x column (width dx, centred at x_centres), the y of the highest particle below y_cap (one value per
    column: material further up, e.g. the chip, is left out); NaN for an empty column. A top-down search, not
    a bottom-up walk: the workpiece under the cut holds small voids (tensile fracture) that a walk would stop
    at."""
    out = np.full(len(x_centres), np.nan)
    for i, (xc, cap) in enumerate(zip(x_centres, np.broadcast_to(y_cap, np.shape(x_centres)))):
        col = xy[(np.abs(xy[:, 0] - xc) < 0.5 * dx) & (xy[:, 1] < cap), 1]
        if col.size:
            out[i] = col.max()
    return out


def groove_error(run, frac=0.5):
    """Mean and spread over |x| <= frac x_e of (groove depth - tip depth) [m] at the last frame, or None when
    the tool has not left the workpiece by then; groove depth = -(top of the solid column + dx/2)."""
    R, a, omega, t_mid, phi_e = geometry(run)
    fr = run.frame(-1)
    phi_last = omega * (fr["t_s"] - t_mid)
    if phi_last < phi_e:
        return None
    dx = run.dx
    x_e = R * math.sin(phi_e)
    wp = fr["x_m"][fr["body"] == h5io.BODY_WORKPIECE]
    xs = np.arange(-frac * x_e, frac * x_e + 1e-12, dx)
    # column centres on the particle lattice (the block is centred on x = 0 with an integer number of columns)
    x0 = wp[np.argmin(np.abs(wp[:, 0])), 0]
    xs = x0 + np.round((xs - x0) / dx) * dx
    D = tip_depth_at_x(xs, R, a)
    top = surface_tops(wp, dx, xs, -D + CAP_DX * dx)
    e = -(top + 0.5 * dx) - D
    e = e[np.isfinite(e)]
    q1, med, q3 = np.percentile(e, [25, 50, 75])
    return {"median_m": float(med), "q1_m": float(q1), "q3_m": float(q3), "mean_m": float(np.mean(e)), "n": int(e.size)}


def analyse_run(run):
    R, a, omega, t_mid, phi_e = geometry(run)
    t, fc = run.force["t_s"], run.force["Fc_N"]
    phi = omega * (t - t_mid)
    k, b, d = depth_fit(phi, fc, R, a, phi_e)
    out = {"label": run.label, "resolution": int(run.resolution), "dx_m": run.dx, "status": run.status,
           "Fc_mean_N_driver": run.attr("Fc_mean_N"), "windows": window_means(phi, fc, phi_e),
           "k_N_per_m": k, "b_N": b, "depth_offset_m": d, "depth_offset_dx": d / run.dx,
           "groove": groove_error(run)}
    # the force curve against angle, binned (for the figure): 1 % of phi_e bins
    edges = np.linspace(-1.1 * phi_e, 1.1 * phi_e, 221)
    idx = np.digitize(phi, edges)
    curve = [(0.5 * (edges[i - 1] + edges[i]) / phi_e, float(np.mean(fc[idx == i])))
             for i in range(1, len(edges)) if np.any(idx == i)]
    out["curve"] = curve
    return out


def orders(rows, value):
    """Observed order and extrapolated value of value(row) over the rows (one model, several resolutions)."""
    pts = [(r["dx_m"], value(r)) for r in rows if value(r) is not None]
    if len(pts) < 3:
        return {"p": None, "f_inf": None, "note": "fewer than 3 resolutions"}
    c = sweeplib.converged_value([h for h, _ in pts], [f for _, f in pts])
    return {"p": c["p"], "f_inf": c["f_inf"], "note": c["note"], "used_dx_m": c["used_h"]}


def order_one_fit(rows, value, depth_m):
    """Least squares value = F_inf (1 + c dx / a) over every resolution (first order in dx, a = the radial
    depth): {"F_inf", "c", "max_residual", "n"}, or None with fewer than 3 resolutions."""
    pts = [(r["dx_m"], value(r)) for r in rows if value(r) is not None]
    if len(pts) < 3:
        return None
    x = np.array([h / depth_m for h, _ in pts])
    f = np.array([v for _, v in pts])
    (f_inf, C), *_ = np.linalg.lstsq(np.column_stack([np.ones_like(x), x]), f, rcond=None)
    return {"F_inf": float(f_inf), "c": float(C / f_inf), "max_residual": float(np.max(np.abs(f - f_inf - C * x))),
            "n": len(pts)}


def analyse(runs):
    """{model label: {"rows": [per resolution], "orders": {quantity: {...}}}} over rotational runs."""
    by = {}
    for r in runs:
        by.setdefault(r.label, []).append(r)
    out = {}
    for lab, rs in sorted(by.items(), key=lambda kv: (not kv[0].startswith("SPH"), kv[0])):
        rows = sorted((analyse_run(r) for r in rs), key=lambda x: x["resolution"])
        od = {"Fc over phi/phi_e in [%g, %g]" % w: orders(rows, lambda r, w=w: r["windows"][w]) for w in WINDOWS}
        od["k"] = orders(rows, lambda r: r["k_N_per_m"])
        depth = float(rs[0].attr("radial_depth_mm")) * 1e-3
        fits = {"Fc over phi/phi_e in [%g, %g]" % w: order_one_fit(rows, lambda r, w=w: r["windows"][w], depth)
                for w in WINDOWS}
        out[lab] = {"rows": rows, "orders": od, "order_one": fits}
    return out


def text(res):
    L = []
    for lab, d in res.items():
        L.append("## %s" % lab)
        L.append("| res | dx [um] | Fc driver [N] | " + " | ".join("Fc [%g, %g] [N]" % w for w in WINDOWS) +
                 " | k [N/mm] | b [N] | d = b/k [dx] | groove - tip [dx] median (quartiles) |")
        L.append("|---" * (7 + len(WINDOWS)) + "|")
        for r in d["rows"]:
            g = r["groove"]
            L.append("| %d | %.2f | %s | " % (r["resolution"], r["dx_m"] * 1e6, cclib.num(r["Fc_mean_N_driver"], "%.3f")) +
                     " | ".join("%.3f" % r["windows"][w] for w in WINDOWS) + " | %.2f | %.3f | %.3f | %s |" % (
                r["k_N_per_m"] * 1e-3, r["b_N"], r["depth_offset_dx"],
                "-" if g is None else "%.2f (%.2f, %.2f)" % (g["median_m"] / r["dx_m"], g["q1_m"] / r["dx_m"],
                                                             g["q3_m"] / r["dx_m"])))
        for q, o in d["orders"].items():
            L.append("- %s: p = %s, extrapolated %s (%s)" % (q, cclib.num(o["p"], "%.2f"), cclib.num(o["f_inf"], "%.4g"),
                                                          o["note"]))
        for q, o in d["order_one"].items():
            if o:
                L.append("- %s, first-order fit F_inf (1 + c dx/a) over %d resolutions: F_inf = %.4g N, c = %.3g, "
                         "largest residual %.3g N" % (q, o["n"], o["F_inf"], o["c"], o["max_residual"]))
        L.append("")
    return "\n".join(L)


def figure(res, path, command):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(res), figsize=(5 * len(res), 4), squeeze=False)
    for ax, (lab, d) in zip(axes[0], res.items()):
        for r in d["rows"]:
            c = np.array(r["curve"])
            ax.plot(c[:, 0], c[:, 1], lw=1, label="r%d" % r["resolution"])
        for w in (-0.5, 0.5):
            ax.axvline(w, color="0.6", ls=":", lw=0.8)
        ax.set_title(lab, fontsize=10)
        ax.set_xlabel("tool angle phi / phi_e (0 = middle of the engagement)")
        ax.set_ylabel("Fc [N]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Rotational Fc against tool angle per resolution (dotted: the driver's window)", fontsize=10)
    fig.text(0.005, 0.003, command, fontsize=6, color="0.35")
    fig.tight_layout(rect=(0, 0.03, 1, 0.95))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _jsonable(x):
    """x with tuple keys (the windows) written as "lo,hi"."""
    if isinstance(x, dict):
        return {("%g,%g" % k if isinstance(k, tuple) else k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_jsonable(v) for v in x]
    return x


def main(argv=None):
    ap = cclib.arg_parser(__doc__)
    ap.add_argument("--from", dest="src", action="append", required=True, help="directory of run files (repeatable)")
    ap.add_argument("--json", help="write the numbers here")
    ap.add_argument("--figure", help="write the force-against-angle figure here (PNG)")
    a = ap.parse_args(argv)
    runs = [r for d in a.src for r in h5io.find_runs(d, scene="rotational", skip_unreadable=True)]
    runs = [r for r in runs if r.status == "completed" or r.attr("Fc_mean_N") is not None]
    if not runs:
        sys.stderr.write("error: no rotational runs in %s\n" % ", ".join(a.src))
        return 2
    res = analyse(runs)
    print(text(res))
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(_jsonable(res), fh, indent=1, default=str)
    if a.figure:
        figure(res, a.figure, "/usr/bin/python3 validation/rotational_convergence.py " + " ".join(
            argv if argv is not None else sys.argv[1:]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
