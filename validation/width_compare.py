#!/usr/bin/python3
"""Width study (issue 33): 3D slabs against 2D plane strain, per unit width.

Reads every run file under the given directories (a study of bench/study/examples/width.toml), pairs each 3D run
with the 2D run of the same scene, tool model, CF and resolution, and compares the forces per unit width,
Fc_mean_N_per_mm and Ff_mean_N_per_mm (the driver's window means divided by the width b; for 2D the plane-strain
force per unit width):
  ratio R = F_3D / F_2D, with the 95 % interval of the ratio from both runs' intervals,
  R (h_3 / F_3 (+) h_2 / F_2) (first order); no interval where either run has none (too few blocks in its
  window: the driver's block averaging needs 4 blocks of 5 correlation times).
Plane strain "holds within 5 %" at a width when the whole interval of the Fc ratio lies in [0.95, 1.05], "does
not hold" when none of it does, else "not resolved"; a run whose window the driver does not find steady
(attribute steady = no) is marked and never counts as holding (its mean depends on the window). A ratio
without an interval is given as a point value and "no interval". Side flow: the largest |z| - b/2 of the
workpiece at the end; "beyond the faces": the share of the workpiece particles of the last frame more than 2 dx
beyond them (|z| > b/2 + 2 dx).
Where a periodic slab (--sides periodic, plane strain of the 3D discretisation) of the same model and resolution
is among the runs, each free slab's Fc is also given against it: that ratio is the side flow alone, without the
difference between the 3D and the 2D discretisations. Where at least 3 free slabs of one model and resolution
have steady windows with intervals, Fc per unit width is fitted as A + B / b (each free face loses the same
force to side flow; A the infinite-width limit of the 3D discretisation), giving the width within 5 % of A.
Writes a markdown table (--table) and a figure (--figure): the Fc ratio against width / feed per model with the
+-5 % band, and Ff per unit width. --history T prints, per pair, Fc per unit width of both runs averaged over
consecutive bins of T microseconds of their force series (`force/t_s`, `force/Fc_N` divided by the width b)
and the bins' ratio: when in the run the two part. Only /usr/bin/python3 has numpy, h5py and matplotlib
(Debian python3-numpy python3-h5py python3-matplotlib).
"""
import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cclib  # noqa: E402

cclib.require("numpy", "h5py")
import h5py  # noqa: E402
import numpy as np  # noqa: E402

TOL = 0.05  # plane strain holds within 5 % (the question)


def model_label(a):
    tool = a.get("tool")
    return "SPH.NO.F" if tool == "sph" else "FE CF=%g" % float(a.get("cf", 0.0))


def read_runs(dirs):
    runs = []
    for d in dirs:
        for root, _, files in os.walk(d):
            for f in files:
                if not f.endswith(".h5"):
                    continue
                path = os.path.join(root, f)
                try:
                    with h5py.File(path, "r") as h:
                        a = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in h.attrs.items()}
                except OSError as e:
                    print("width_compare: skipped %s (%s)" % (path, e), file=sys.stderr)
                    continue
                if a.get("status") != "completed":
                    print("width_compare: skipped %s (status %s)" % (path, a.get("status")), file=sys.stderr)
                    continue
                a["path"] = path
                a["dimension"] = int(a.get("dimension", 2))
                runs.append(a)
    return runs


def num(a, k):
    v = a.get(k)
    return float(v) if v is not None else math.nan


def ratio(a3, a2, what):
    f3, f2 = num(a3, what + "_mean_N_per_mm"), num(a2, what + "_mean_N_per_mm")
    h3, h2 = num(a3, what + "_ci95_N_per_mm"), num(a2, what + "_ci95_N_per_mm")
    r = f3 / f2 if f2 != 0 else math.nan
    h = abs(r) * math.hypot(h3 / f3, h2 / f2) if all(map(math.isfinite, (h3, h2))) and f3 != 0 else math.nan
    return r, h


def verdict(r, h, steady):
    if not math.isfinite(r):
        return "no value"
    if not math.isfinite(h):
        return "no interval"
    if steady is False:
        return "window not steady"
    lo, hi = r - h, r + h
    if lo >= 1 - TOL and hi <= 1 + TOL:
        return "holds"
    if hi < 1 - TOL or lo > 1 + TOL:
        return "does not hold"
    return "not resolved"


def pairs(runs):
    twod = {}
    for a in runs:
        if a["dimension"] == 2:
            twod[(a["scene"], model_label(a), int(a["resolution"]))] = a
    out = []
    for a in runs:
        if a["dimension"] != 3:
            continue
        ref = twod.get((a["scene"], model_label(a), int(a["resolution"])))
        if ref is None:
            print("width_compare: no 2D run for %s" % a["path"], file=sys.stderr)
            continue
        feed = num(a, "feed_mm") if a["scene"] == "orthogonal" else num(a, "radial_depth_mm")
        steady = None if a.get("steady") is None else (a.get("steady") == "yes" and ref.get("steady") == "yes")
        rc, hc = ratio(a, ref, "Fc")
        rf, hf = ratio(a, ref, "Ff")
        out.append({"scene": a["scene"], "model": model_label(a), "resolution": int(a["resolution"]),
                    "periodic": a.get("sides") == "periodic",
                    "width_mm": num(a, "width_mm"), "w_over_f": num(a, "width_mm") / feed,
                    "Fc3": num(a, "Fc_mean_N_per_mm"), "hc3": num(a, "Fc_ci95_N_per_mm"),
                    "Fc2": num(ref, "Fc_mean_N_per_mm"), "hc2": num(ref, "Fc_ci95_N_per_mm"),
                    "Ff3": num(a, "Ff_mean_N_per_mm"), "Ff2": num(ref, "Ff_mean_N_per_mm"),
                    "rc": rc, "hc": hc, "rf": rf, "hf": hf, "steady3": a.get("steady"), "steady2": ref.get("steady"),
                    "verdict": verdict(rc, hc, steady), "side_flow_mm": num(a, "side_flow_m") * 1e3,
                    "spread": math.nan if a.get("sides") == "periodic" else spread_share(a),
                    "n": int(a["n_particles"]), "steps": int(a["n_steps"]), "wall_s": num(a, "wall_s"),
                    "wall2_s": num(ref, "wall_s"), "n2": int(ref["n_particles"]), "a3": a, "a2": ref})
    out.sort(key=lambda p: (p["scene"], p["model"], p["resolution"], p["periodic"], p["w_over_f"]))
    # against the periodic slab of the same model and resolution (plane strain of the 3D discretisation):
    # separates the side flow from the difference between the 3D and the 2D discretisations
    per = {(p["scene"], p["model"], p["resolution"]): p for p in out if p["periodic"]}
    for p in out:
        q = per.get((p["scene"], p["model"], p["resolution"]))
        if q is None or p["periodic"]:
            p["rp"], p["hp"] = math.nan, math.nan
            continue
        p["rp"] = p["Fc3"] / q["Fc3"]
        p["hp"] = abs(p["rp"]) * math.hypot(p["hc3"] / p["Fc3"], q["hc3"] / q["Fc3"])
    return out


def spread_share(a):
    """The share of the workpiece particles (body 0) of the run's last frame that lie more than 2 dx beyond
    the slab's faces (|z| > b/2 + 2 dx): how much of the material has flowed out sideways, where side_flow_m
    (the largest |z| - b/2) gives only the farthest particle. NaN without a frame."""
    with h5py.File(a["path"], "r") as h:
        frames = sorted(h["frames"].keys()) if "frames" in h else []
        if not frames:
            return math.nan
        g = h["frames"][frames[-1]]
        x, body = np.asarray(g["x_m"]), np.asarray(g["body"])
    z = x[body == 0, 2]
    return float(np.mean(np.abs(z) > 0.5e-3 * num(a, "width_mm") + 2.0 * num(a, "dx_m"))) if len(z) else math.nan


def force_series(a):
    """The run's sampled (t [s], Fc per unit width [N/mm]) from its `force` group."""
    with h5py.File(a["path"], "r") as h:
        t, fc = np.asarray(h["force/t_s"]), np.asarray(h["force/Fc_N"])
    return t, fc / num(a, "width_mm")


def history(p, bin_s):
    """Bins (t0 [s], t1 [s], Fc 2D [N/mm], Fc 3D [N/mm], 3D / 2D) of the pair's force series, bin_s wide, over
    the time both runs cover; each value is the mean of the samples with t0 < t <= t1."""
    t2, f2 = force_series(p["a2"])
    t3, f3 = force_series(p["a3"])
    t_end = min(t2[-1], t3[-1]) if len(t2) and len(t3) else 0.0
    out = []
    for k in range(int(math.floor(t_end / bin_s + 1e-9))):
        t0, t1 = k * bin_s, (k + 1) * bin_s
        m2, m3 = (t2 > t0) & (t2 <= t1), (t3 > t0) & (t3 <= t1)
        if not m2.any() or not m3.any():
            continue
        v2, v3 = float(np.mean(f2[m2])), float(np.mean(f3[m3]))
        out.append((t0, t1, v2, v3, v3 / v2 if v2 != 0 else math.nan))
    return out


def history_table(p, bin_s):
    L = ["%s %s, %s b = %.2f mm against 2D:" % (p["scene"], p["model"], "periodic" if p["periodic"] else "free",
                                                 p["width_mm"]),
         "| t [us] | Fc 2D [N/mm] | Fc 3D [N/mm] | 3D / 2D |", "|---|---:|---:|---:|"]
    for t0, t1, v2, v3, r in history(p, bin_s):
        L.append("| %.0f-%.0f | %.1f | %.1f | %.3f |" % (t0 * 1e6, t1 * 1e6, v2, v3, r))
    return "\n".join(L) + "\n"


def edge_fit(ps):
    """Per scene, model and resolution with at least 3 free slabs that carry intervals: the weighted least-
    squares fit Fc(b) = A + B / b of Fc per unit width against the width b [mm] (two free faces that each lose
    a fixed force, -B / 2 [N], to side flow; A the infinite-width limit of the 3D discretisation), with 95 %
    intervals from the fit's covariance (weights 1 / (h / 1.96)^2); chi2 of the residuals; the width at which
    the slab is within 5 % of A, b5 = -B / (0.05 A) [mm], and A over the 2D Fc per unit width. Free slabs whose
    window is not steady are left out (their mean depends on the window)."""
    groups = {}
    for p in ps:
        if p["periodic"] or p["steady3"] != "yes" or not math.isfinite(p["hc3"]):
            continue
        groups.setdefault((p["scene"], p["model"], p["resolution"]), []).append(p)
    out = []
    for (scene, model, res), q in sorted(groups.items()):
        if len(q) < 3:
            continue
        b = np.array([p["width_mm"] for p in q])
        f = np.array([p["Fc3"] for p in q])
        w = 1.0 / (np.array([p["hc3"] for p in q]) / 1.96) ** 2
        X = np.stack([np.ones_like(b), 1.0 / b], axis=1)
        cov = np.linalg.inv(X.T @ (w[:, None] * X))
        A, B = cov @ X.T @ (w * f)
        chi2 = float(np.sum(w * (f - X @ np.array([A, B])) ** 2))
        hA, hB = 1.96 * math.sqrt(cov[0, 0]), 1.96 * math.sqrt(cov[1, 1])
        b5 = -B / (0.05 * A)
        # b5's interval: first order in A and B with their covariance
        gA, gB = B / (0.05 * A * A), -1.0 / (0.05 * A)
        hb5 = 1.96 * math.sqrt(gA * gA * cov[0, 0] + 2 * gA * gB * cov[0, 1] + gB * gB * cov[1, 1])
        out.append({"scene": scene, "model": model, "resolution": res, "n": len(q), "A": float(A), "hA": hA,
                    "B": float(B), "hB": hB, "chi2": chi2, "b5": float(b5), "hb5": hb5,
                    "A_over_2d": float(A) / q[0]["Fc2"], "widths": sorted(float(x) for x in b)})
    return out


def edge_fit_table(fits):
    L = ["| scene | model | resolution | widths [mm] | A = Fc at infinite width [N/mm] | B [N] | chi2 (dof) | "
         "A / 2D | width within 5 % of A [mm] |", "|---|---|---:|---|---:|---:|---:|---:|---:|"]
    for f in fits:
        L.append("| %s | %s | %d | %s | %s | %s | %.2f (%d) | %.3f | %s |" % (
            f["scene"], f["model"], f["resolution"], ", ".join("%g" % x for x in f["widths"]), fmt(f["A"], f["hA"]),
            fmt(f["B"], f["hB"], 2), f["chi2"], f["n"] - 2, f["A_over_2d"], fmt(f["b5"], f["hb5"], 2)))
    return "\n".join(L) + "\n"


def fmt(v, h=math.nan, d=1):
    if not math.isfinite(v):
        return "n/a"
    return ("%.*f" % (d, v)) + ((" ± %.*f" % (d, h)) if math.isfinite(h) else "")


def table(ps):
    L = ["| scene | model | resolution | b [mm] | b / feed | Fc 3D [N/mm] | Fc 2D [N/mm] | Fc 3D / 2D | within 5 %? | "
         "Fc 3D / periodic | Ff 3D [N/mm] | Ff 2D [N/mm] | steady 3D / 2D | side flow [mm] | beyond the faces [%] | "
         "particles | steps | "
         "wall [s] (1 thread) |",
         "|---|---|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|---|---:|---:|---:|---:|---:|"]
    for p in ps:
        L.append("| %s | %s | %d | %.2f | %s | %s | %s | %s | %s | %s | %s | %s | %s / %s | %s | %s | %d | %d | %.0f |" % (
            p["scene"], p["model"], p["resolution"], p["width_mm"], "periodic" if p["periodic"] else "%.2g" % p["w_over_f"],
            fmt(p["Fc3"], p["hc3"]), fmt(p["Fc2"], p["hc2"]), fmt(p["rc"], p["hc"], 3), p["verdict"],
            fmt(p.get("rp", math.nan), p.get("hp", math.nan), 3), fmt(p["Ff3"]), fmt(p["Ff2"]), p["steady3"],
            p["steady2"], fmt(p["side_flow_mm"], d=3), fmt(100 * p["spread"]), p["n"], p["steps"], p["wall_s"]))
    return "\n".join(L) + "\n"


def figure(ps, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    ortho = [p for p in ps if p["scene"] == "orthogonal"]
    free = [p for p in ortho if not p["periodic"]]
    x_per = 2 * max([p["w_over_f"] for p in free] or [1.0])  # where the periodic slab (infinite width) is drawn
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    ax = axes[0]
    ax.axhspan(1 - TOL, 1 + TOL, color="0.9", label="2D ± 5 %")
    ax.axhline(1.0, color="0.5", lw=0.8)
    colours = {}
    for m in sorted({p["model"] for p in ortho}):
        q = [p for p in free if p["model"] == m]
        line = ax.errorbar([p["w_over_f"] for p in q], [p["rc"] for p in q],
                           yerr=[p["hc"] if math.isfinite(p["hc"]) else 0.0 for p in q], marker="o", capsize=3, label=m)
        colours[m] = line[0].get_color()
        for p in (p for p in ortho if p["model"] == m and p["periodic"]):
            ax.errorbar([x_per], [p["rc"]], yerr=[p["hc"] if math.isfinite(p["hc"]) else 0.0], marker="s",
                        capsize=3, color=colours[m], ls="none")
    ax.set_xscale("log", base=2)
    ax.set_xlabel("slab width / feed (free sides; squares: periodic slab)")
    ax.set_ylabel("Fc per unit width, 3D / 2D")
    ax.set_title("orthogonal, resolution %s" % ",".join(sorted({str(p["resolution"]) for p in ortho})))
    ax.legend(fontsize=8)
    ax = axes[1]  # Ff: the values (a ratio means nothing where the 2D Ff is near 0)
    for m in sorted({p["model"] for p in ortho}):
        q = [p for p in free if p["model"] == m]
        ax.plot([p["w_over_f"] for p in q], [p["Ff3"] for p in q], marker="o", color=colours.get(m), label=m + " 3D")
        if q:
            ax.axhline(q[0]["Ff2"], color=colours.get(m), ls="--", lw=1, label=m + " 2D")
        for p in (p for p in ortho if p["model"] == m and p["periodic"]):
            ax.plot([x_per], [p["Ff3"]], marker="s", color=colours.get(m), ls="none")
    ax.set_xscale("log", base=2)
    ax.set_xlabel("slab width / feed (free sides; squares: periodic slab)")
    ax.set_ylabel("Ff per unit width [N/mm]")
    ax.set_title("feed force: 3D points, 2D dashed")
    ax.legend(fontsize=7, ncol=2)
    fig.suptitle("Width study: 3D slab against 2D plane strain (error bars: 95 % where the runs give one)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dirs", nargs="+", help="directories holding the runs (searched recursively)")
    ap.add_argument("--table", help="write the markdown table to this file")
    ap.add_argument("--figure", help="write the figure (PNG) to this file")
    ap.add_argument("--history", type=float, metavar="T_US",
                    help="also print each pair's Fc per unit width in bins of T_US microseconds (> 0) and their ratio")
    a = ap.parse_args()
    if a.history is not None and not (a.history > 0):
        ap.error("--history: the bin width in microseconds must be > 0 (got %g)" % a.history)
    ps = pairs(read_runs(a.dirs))
    if not ps:
        print("width_compare: no 3D run with a 2D partner found", file=sys.stderr)
        return 1
    t = table(ps)
    fits = edge_fit(ps)
    if fits:
        t += "\nFit Fc(b) = A + B / b over the free slabs with steady windows (two faces, each losing -B / 2):\n\n"
        t += edge_fit_table(fits)
    print(t)
    if a.history is not None:
        for p in ps:
            print(history_table(p, a.history * 1e-6))
    if a.table:
        with open(a.table, "w") as f:
            f.write(t)
    if a.figure:
        figure(ps, a.figure)
    return 0


if __name__ == "__main__":
    sys.exit(main())
