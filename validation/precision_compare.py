#!/usr/bin/python3
"""Mixed against double precision on a precision study (issue 35; docs/speed-accuracy.md, "Precision").

    /usr/bin/python3 validation/precision_compare.py --study runs/precision [--table docs/speed-accuracy.md]

Reads the jobs of `bench/study/examples/precision.toml` (one directory per scene / model / precision /
resolution, each with result.json and run.h5). For every job of `double` with its `mixed` partner, both
completed, it prints one row:
  * Fc and Ff [N]: the double window mean with its 95 % half-width h_d (the driver's block averaging over
    the driver's steady window, or the fallback 1.96 s/sqrt(n_b), docs/numerics.md §5.4, marked †), and
    mixed - double with the half-width sqrt(h_d^2 + h_m^2) of the difference; a difference inside it is
    "not resolved" (not zero);
  * the chip thickness and contact length of the final frame [µm] (differences, no interval: they move in
    steps of about one dx);
  * the energy-budget errors of both runs, both runs' `steady` verdicts, and the CPU time of both with
    their ratio double / mixed (the speed of mixed relative to double, end to end).
Then per model (orthogonal only) the cheapest (resolution, precision) whose Fc lies within 10 % and 5 % of
the converged value of the double runs (Richardson over the three finest, bench/study/sweeplib.py, as the
resolution sweep), by CPU time (wall time of one-thread jobs on a shared host drifts; CPU time does less).

With --figure PNG, the points (Fc error against CPU time, double and mixed, per orthogonal model, with
each run's interval) are drawn (matplotlib: python3-matplotlib).
With --table DOC, the text between `<!-- BEGIN precision table (generated) -->` and `<!-- END precision
table -->` in DOC is replaced. Needs numpy and h5py (Debian: python3-numpy python3-h5py).
"""
import argparse
import datetime
import json
import math
import os
import sys

try:
    import h5py
    import numpy as np
except ImportError as e:  # pragma: no cover
    sys.exit("precision_compare.py: %s; install python3-numpy python3-h5py (Debian) and run /usr/bin/python3" % e)

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "bench", "study"))
import cutlib  # noqa: E402
import sweeplib  # noqa: E402

BEGIN = "<!-- BEGIN precision table (generated) -->"
END = "<!-- END precision table -->"
MODEL_NAMES = {"sph": "SPH.NO.F", "fem0": "FE CF = 0", "fem0.17": "FE CF = 0.17"}


def load_job(path):
    """result.json of a job directory with the window means of Fc and Ff recomputed from run.h5, or None."""
    rj = os.path.join(path, "result.json")
    if not os.path.exists(rj):
        return None
    with open(rj) as f:
        r = json.load(f)
    if r.get("status") != "completed":
        return {"status": r.get("status"), "result": r}
    a = r["attrs"]
    out = {"status": "completed", "result": r, "attrs": a}
    with h5py.File(os.path.join(path, "run.h5"), "r") as h:
        t = h["force/t_s"][()]
        w = cutlib.Window(a["steady_window_start_s"], a["steady_window_end_s"])
        m = w.mask(t)
        for q in ("Fc", "Ff"):
            y = h["force/%s_N" % q][()][m]
            out[q] = cutlib.mean_estimate(y)
            out[q].steady = a.get("steady", "n/a")  # the driver's verdict on the window (docs/numerics.md §5.5)
            # the recomputed mean must be the driver's (same window, same samples)
            drv = a.get("%s_mean_N" % q)
            if drv is not None and abs(out[q].value - drv) > 1e-9 * max(1.0, abs(drv)):
                raise SystemExit("%s: %s mean %.9g differs from the driver's %.9g" % (path, q, out[q].value, drv))
    return out


def jobs(study):
    """{(scene, model, resolution): {precision: job}} of the study directory."""
    found = {}
    for scene in sorted(os.listdir(study)):
        sd = os.path.join(study, scene)
        if not os.path.isdir(sd):
            continue
        for model in sorted(os.listdir(sd)):
            for prec in ("double", "mixed"):
                pd = os.path.join(sd, model, prec)
                if not os.path.isdir(pd):
                    continue
                for rd in sorted(os.listdir(pd)):
                    if not rd.startswith("r"):
                        continue
                    j = load_job(os.path.join(pd, rd))
                    if j is not None:
                        found.setdefault((scene, model, int(rd[1:])), {})[prec] = j
    return found


def fmt_est(e, digits=1):
    dag = "" if e.source.startswith("block") else "†"
    return "%.*f ± %.*f%s" % (digits, e.value, digits, e.ci95, dag)


def fmt_diff(d, dm, digits=1, pct_of=None):
    h = cutlib.diff_ci(d.ci95, dm.ci95)
    diff = dm.value - d.value
    dag = "" if (d.source.startswith("block") and dm.source.startswith("block")) else "†"
    pct = " (%+.2f %%)" % (100.0 * diff / pct_of) if pct_of else ""
    verdict = "not resolved" if abs(diff) <= h else "**resolved**"
    if d.steady != "yes" or dm.steady != "yes":  # a difference of means is a result only on steady windows
        verdict += " (a window not steady)"
    return "%+.*f%s ± %.*f%s: %s" % (digits, diff, pct, digits, h, dag, verdict), abs(diff) <= h


def table(found):
    lines = ["| scene, res. | model | Fc double [N] | Fc mixed − double [N] | Ff double [N] | Ff mixed − double [N] | "
             "chip thickness mixed − double [µm] | contact length mixed − double [µm] | energy error double / mixed | "
             "steady double / mixed | CPU double / mixed [s] (ratio) |",
             "|---|---|---:|---:|---:|---:|---:|---:|---|---|---|"]
    n_pairs = n_resolved = 0
    worst = 0.0
    for key in sorted(found, key=lambda k: (k[0], k[2], k[1])):
        scene, model, res = key
        pair = found[key]
        d, m = pair.get("double"), pair.get("mixed")
        if not d or not m:
            continue
        if d["status"] != "completed" or m["status"] != "completed":
            lines.append("| %s r%d | %s | %s | %s | | | | | | | |" % (scene, res, MODEL_NAMES.get(model, model),
                                                                   d["status"], "mixed: " + str(m["status"])))
            continue
        n_pairs += 1
        da, ma = d["attrs"], m["attrs"]
        fc, fc_ok = fmt_diff(d["Fc"], m["Fc"], pct_of=d["Fc"].value)
        ff, ff_ok = fmt_diff(d["Ff"], m["Ff"])
        n_resolved += (not fc_ok) + (not ff_ok)
        worst = max(worst, abs(m["Fc"].value - d["Fc"].value) / abs(d["Fc"].value))

        def um(k):
            a, b = da.get(k), ma.get(k)
            if a is None or b is None or not (math.isfinite(a) and math.isfinite(b)):
                return "n/a"
            return "%+.1f (of %.0f)" % (1e6 * (b - a), 1e6 * a)
        cd, cm = d["result"].get("cpu_s"), m["result"].get("cpu_s")
        cpu = "%.0f / %.0f (%.2f)" % (cd, cm, cd / cm) if cd and cm else "n/a"
        lines.append("| %s r%d | %s | %s | %s | %s | %s | %s | %s | %.2g / %.2g | %s / %s | %s |" % (
            scene, res, MODEL_NAMES.get(model, model), fmt_est(d["Fc"]), fc, fmt_est(d["Ff"]), ff,
            um("chip_thickness_m"), um("contact_length_m"), da["energy_error"], ma["energy_error"],
            da.get("steady", "?"), ma.get("steady", "?"), cpu))
    return lines, n_pairs, n_resolved, worst


def within(points, tol):
    """points: (label, cost, error, error half-width, steady). The cheapest point with a steady window whose
    whole error interval [e - h, e + h] is <= tol; the steady points cheaper than it whose interval straddles
    tol (not resolved); and the points cheaper than it whose window is not steady (no result)."""
    steady = [p for p in points if p[4]]
    sure = sweeplib.cheapest_within([(p[0], p[1], p[2] + p[3]) for p in steady], tol)
    limit = sure[1] if sure else float("inf")
    unsure = [p for p in steady if p[1] < limit and p[2] - p[3] <= tol < p[2] + p[3]]
    unsteady = [p for p in points if not p[4] and p[1] < limit and p[2] - p[3] <= tol]
    return sure, sorted(unsure, key=lambda p: p[1]), sorted(unsteady, key=lambda p: p[1])


def points(found, model):
    """(resolution, precision, CPU s, Fc error, its half-width, window steady) of the orthogonal model's
    completed runs against the converged Fc of its double runs, and that reference (sweeplib.converged_value,
    with conv["unsteady"]: the resolutions of the double runs it used whose window is not steady)."""
    keys = sorted(k for k in found if k[0] == "orthogonal" and k[1] == model)
    dbl = [(k[2], found[k]["double"]) for k in keys if found[k].get("double", {}).get("status") == "completed"]
    if not dbl:
        return [], None
    conv = sweeplib.converged_value([1.0 / r for r, _ in dbl], [j["Fc"].value for _, j in dbl])
    conv["unsteady"] = [r for r, j in dbl if j["Fc"].steady != "yes" and any(abs(1.0 / r - h) <= 1e-12 * h
                                                                               for h in conv["used_h"])]
    ref = conv["f_ref"]
    out = []
    for k in keys:
        for prec in ("double", "mixed"):
            j = found[k].get(prec)
            if j and j["status"] == "completed":
                hw = j["Fc"].ci95 / abs(ref) if math.isfinite(j["Fc"].ci95) else float("inf")
                out.append((k[2], prec, j["result"].get("cpu_s"), sweeplib.rel_error(j["Fc"].value, ref), hw,
                            j["Fc"].steady == "yes"))
    return out, conv


def figure(found, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.5))
    colours = {"sph": "tab:red", "fem0": "tab:blue", "fem0.17": "tab:green"}
    for model in sorted({k[1] for k in found if k[0] == "orthogonal"}):
        pts, _ = points(found, model)
        for prec, mk in (("double", "o"), ("mixed", "x")):
            q = [p for p in pts if p[1] == prec]
            if not q:
                continue
            ax.errorbar([p[2] for p in q], [100 * p[3] for p in q], yerr=[100 * p[4] for p in q], fmt=mk,
                        color=colours.get(model, "k"), capsize=3, label="%s, %s" % (MODEL_NAMES.get(model, model), prec))
            for p in q:
                ax.annotate("r%d%s" % (p[0], "" if p[5] else "‡"), (p[2], 100 * p[3]), textcoords="offset points",
                            xytext=(4, 4), fontsize=7)
    ax.set_xscale("log")
    ax.set_xlabel("CPU time of the run, one thread [s]")
    ax.set_ylabel("|Fc - Fc ref| / Fc ref [%] (ref: double runs)")
    ax.set_title("Orthogonal, 0.3 ms: double (o) and mixed (x) precision; ‡ window not steady")
    ax.axhline(10, color="0.6", lw=0.8, ls="--")
    ax.axhline(5, color="0.6", lw=0.8, ls=":")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def pareto(found):
    """Per orthogonal model: the converged Fc of the double runs and the cheapest (res, precision) within
    10 % and 5 % by CPU time, judged on each run's interval (the reference's own error is not counted)."""
    lines = ["| model | Fc ref [N] (double) | points (res, precision: CPU s, Fc error ± its 95 % half-width; ‡ window "
             "not steady) | cheapest within 10 % | cheapest within 5 % |", "|---|---|---|---|---|"]
    models = sorted({k[1] for k in found if k[0] == "orthogonal"})
    for model in models:
        raw, conv = points(found, model)
        if conv is None:
            continue
        ref = conv["f_ref"]
        pts = [("r%d %s" % (p[0], p[1]), p[2], p[3], p[4], p[5]) for p in raw]
        cell = "; ".join("%s%s: %.0f s, %.1f ± %.1f %%" % (p[0], "" if p[4] else "‡", p[1], 100 * p[2], 100 * p[3])
                         for p in sorted(pts, key=lambda p: p[1]))

        def name(tol):
            sure, unsure, unsteady = within(pts, tol)
            out = "%s (%.0f s)" % (sure[0], sure[1]) if sure else "none"
            if unsure:
                out += "; not resolved: " + ", ".join("%s (%.0f s)" % (p[0], p[1]) for p in unsure)
            if unsteady:
                out += "; not steady: " + ", ".join("%s (%.0f s)" % (p[0], p[1]) for p in unsteady)
            return out
        refs = "%.1f%s" % (ref, " (finest)" if conv["ref_is_finest"] else " (p = %.2f)" % conv["p"])
        if conv["unsteady"]:
            refs += "; uses the not steady r%s" % ", r".join(str(r) for r in conv["unsteady"])
        lines.append("| %s | %s | %s | %s | %s |" % (MODEL_NAMES.get(model, model), refs, cell, name(0.10), name(0.05)))
    return lines


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--study", default="runs/precision", help="study directory (default runs/precision)")
    ap.add_argument("--table", help="also replace the generated table between the markers in this file")
    ap.add_argument("--figure", help="also draw the points (error against CPU time) into this PNG")
    args = ap.parse_args(argv)
    found = jobs(args.study)
    rows, n_pairs, n_resolved, worst = table(found)
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    text = ["Generated %s by `/usr/bin/python3 validation/precision_compare.py --study %s%s`: %d pairs, "
            "%d of %d force differences resolved, largest |ΔFc| %.2f %% of the double mean." % (
                stamp, args.study, (" --table " + args.table if args.table else "")
                + (" --figure " + args.figure if args.figure else ""), n_pairs, n_resolved,
                2 * n_pairs, 100 * worst), ""] + rows + ["", "Cheapest (resolution, precision) per orthogonal model "
                                                           "by CPU time:", ""] + pareto(found)
    out = "\n".join(text)
    print(out)
    if args.figure:
        figure(found, args.figure)
    if args.table:
        with open(args.table) as f:
            doc = f.read()
        if BEGIN not in doc or END not in doc:
            sys.exit("precision_compare.py: %s has no markers %s ... %s" % (args.table, BEGIN, END))
        i, j = doc.index(BEGIN) + len(BEGIN), doc.index(END)
        with open(args.table + ".tmp", "w") as f:
            f.write(doc[:i] + "\n" + out + "\n" + doc[j:])
        os.replace(args.table + ".tmp", args.table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
