#!/usr/bin/python3
"""Validate the orthogonal cut: SPH.NO.F vs FE tool CF=0 / CF=0.17 (paper Figs 5-7, claims 1-3).

One command either runs the driver or reads existing files:
    /usr/bin/python3 validation/validate_orthogonal.py --resolution 10            # runs build/drivers/cutcompare
    /usr/bin/python3 validation/validate_orthogonal.py --from runs/orthogonal_r10  # reads *.h5 found there
    /usr/bin/python3 validation/validate_orthogonal.py --resolution 4 --t-end-ms 0.02 --smoke   # coarse smoke run
It prints a table and PASS/FAIL lines with their numbers, compares the forces with the experiment when a value
exists (reference table or --experiment-csv) and otherwise with the Merchant / Lee-Shaffer band -- saying
which -- and writes PNG figures.

Exit codes: 0 ok; 1 a check the user asked to enforce failed (--strict: every claim and the pipeline;
--enforce: the listed claims; --smoke: the pipeline only -- files, status "completed", finite forces,
figures; the claims are printed but not enforced); 2 bad input (no driver, unreadable or non-contract files,
bad experiment CSV, bad options).
"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # validation/: cclib and the analysis modules
import cclib  # noqa: E402

cclib.require()


import numpy as np  # noqa: E402

import cutlib  # noqa: E402
import figures  # noqa: E402
import h5io  # noqa: E402
import pipeline  # noqa: E402
import refdata  # noqa: E402
from pipeline import BadInput, EXIT_BAD_INPUT  # noqa: E402

SCENE = "orthogonal"
MODEL_KEYS = (("sph", None), ("fem", 0.0), ("fem", 0.17))
SNAPSHOT_TIMES_S = (0.05e-3, 0.14e-3, 0.2e-3)
# scene parameter: (attribute name, default, SI factor); defaults = the paper's / scenes.md values
SCENE_PARAMS = {
    "speed_m_s": (("speed_m_min",), 800.0, 1.0 / 60.0),
    "feed_m": (("feed_mm",), 0.4, 1e-3),
    "width_m": (("width_mm",), 4.0, 1e-3),
    "rake_deg": (("rake_deg",), 17.5, 1.0),
    "sigma_y_Pa": (("yield_stress_MPa",), 440.0, 1e6),
}


def scene_params(run):
    """SI scene parameters of a run, from its attributes or the paper's defaults; and the defaulted names."""
    out, defaulted = {}, []
    for name, (attrs, default, factor) in SCENE_PARAMS.items():
        v = next((run.attr(a) for a in attrs if run.attr(a) is not None), None)
        if v is None:
            v = default
            defaulted.append("%s=%g" % (attrs[0], default))
        out[name] = float(v) * factor
    return out, defaulted


def _cut_direction(frame):
    """Unit cutting direction from the SPH tool particles' velocity, else +x."""
    m = frame["body"] == h5io.BODY_TOOL
    if "v_m_s" in frame and np.any(m):
        v = frame["v_m_s"][m].mean(axis=0)
        n = float(np.hypot(*v))
        if n > 0:
            return v / n, "from tool-particle velocity"
    return np.array([1.0, 0.0]), "assumed +x"


def _chip_of(frame, dx, y_surface):
    wp = frame["x_m"][frame["body"] == h5io.BODY_WORKPIECE]
    return cutlib.chip_metrics(wp, dx, y_surface)


def analyse_model(run, opts):
    """Everything for one run: forces, window, fit, band, chip, snapshots."""
    par, defaulted = scene_params(run)
    t, fc, ff = run.force["t_s"], run.force["Fc_N"], run.force["Ff_N"]
    res = {"label": run.label, "run": run, "params": par, "defaulted": defaulted, "problems": []}
    res["problems"] += pipeline.run_problems(run)
    if t.size < 3:
        res["problems"].append("fewer than 3 force samples")
        return res
    w = cutlib.steady_window(t, opts["window_s"], par["feed_m"], par["speed_m_s"], opts["entry_feeds"])
    res["window"] = w
    res["Fc"] = cutlib.window_stats(t, fc, w)
    res["Ff"] = cutlib.window_stats(t, ff, w)
    # 95 % intervals of the window means, on the samples the means use (cutlib.mean_estimate: the driver's
    # block averaging, else the stated fallback); the block averaging alone, for the cross-check
    inside = w.mask(t)
    res["Fc_est"], res["Ff_est"] = cutlib.mean_estimate(fc[inside]), cutlib.mean_estimate(ff[inside])
    # is the window steady? slopes of Fc and Ff over it (docs/numerics.md §5.5); a claim that uses a mean of a
    # window not shown steady is NOT STEADY, never PASS or FAIL
    res["Fc_trend"], res["Ff_trend"] = cutlib.trend_estimate(t[inside], fc[inside]), cutlib.trend_estimate(t[inside], ff[inside])
    res["steady"] = cutlib.window_steadiness(res["Fc_trend"], res["Ff_trend"])
    res["Fc_est"].steady = res["Ff_est"].steady = res["steady"]
    res["Fc_block"], res["Ff_block"] = cutlib.block_mean_interval(fc[inside]), cutlib.block_mean_interval(ff[inside])
    try:
        res["fit"] = cutlib.fit_saturating_exp(t, fc)
    except ValueError as e:
        res["fit"] = None
        res["problems"].append("fit failed: %s" % e)
    mu = run.cf if run.cf is not None else 0.0
    res["band"] = cutlib.analytical_band(par["sigma_y_Pa"], par["width_m"], par["feed_m"], par["rake_deg"], mu)
    res["band_cf"] = {cf: cutlib.analytical_band(par["sigma_y_Pa"], par["width_m"], par["feed_m"], par["rake_deg"], cf)
                      for cf in (0.0, 0.17)}
    if run.key[0] == "sph":
        # the particle tool's friction is not imposed: its band spans CF = 0 ... 0.17
        lo = res["band_cf"][0.0]["Fc_plausible"][0]
        hi = res["band_cf"][0.17]["Fc_plausible"][1]
        res["own_band"] = (lo, hi, "CF=0..0.17 envelope (SPH.NO.F friction not imposed)")
    else:
        lo, hi = res["band"]["Fc_plausible"]
        res["own_band"] = (lo, hi, "CF=%g" % mu)
    # frames: chip at the last frame, velocity snapshots
    res["chip"], res["last_frame"], res["snapshots"] = None, None, []
    if run.frames:
        first = run.frame(0)
        sel = first["body"] != h5io.BODY_TOOL
        y_s = cutlib.surface_height(first["x_m"][sel], run.dx)
        last = run.frame(len(run.frames) - 1)
        chip = _chip_of(last, run.dx, y_s)
        last["y_surface"], last["chip"] = y_s, chip
        if chip["n"] >= 3:
            cx = last["x_m"][(last["body"] == h5io.BODY_WORKPIECE) & (last["x_m"][:, 1] > y_s + run.dx)]
            last["chip_box"] = (cx[:, 0].min(), cx[:, 0].max(), y_s - par["feed_m"], cx[:, 1].max())
        res["chip"], res["last_frame"] = (chip if chip["n"] >= 3 else None), last
        tp = last["p_Pa"][last["body"] == h5io.BODY_TOOL] if "p_Pa" in last else np.zeros(0)
        res["tool_p"] = (float(tp.max()), float(np.percentile(tp, 95))) if tp.size else None
        res["corner_dy"] = cutlib.corner_drop(first["x_m"], last["x_m"], first["body"] == h5io.BODY_WORKPIECE, run.dx)
        times = [f[0] for f in run.frames]
        tol = 0.6 * float(np.median(np.diff(times))) if len(times) > 1 else 0.0
        for tr in opts["snapshot_times_s"]:
            i = run.nearest_frame(tr)
            fr = run.frame(i)
            e_c, how = _cut_direction(fr)
            fr["e_c"] = e_c
            within = abs(fr["t_s"] - tr) <= tol + 1e-12
            fr["note"] = "" if within else "(nearest to %.3g ms)" % (tr * 1e3)
            mchip = (fr["body"] == h5io.BODY_WORKPIECE) & (fr["x_m"][:, 1] > y_s + run.dx)
            v = float(np.median(fr["v_m_s"][mchip] @ e_c)) if ("v_m_s" in fr and np.count_nonzero(mchip) >= 3) else None
            res["snapshots"].append({"t_req": tr, "t_s": fr["t_s"] if within else None, "frame": fr,
                                     "chip_vc_median": v, "e_c_note": how})
    else:
        res["problems"].append("no frames")
    res["driver"] = {k: run.attr(k) for k in DRIVER_NUMBERS if run.attr(k) is not None}
    return res


# the driver's own summary numbers (optional attributes), cross-checked against this independent analysis
DRIVER_NUMBERS = ("Fc_mean_N", "Ff_mean_N", "Fc_ci95_N", "Ff_ci95_N", "Fc_ci95_block_samples",
                  "Ff_ci95_block_samples", "chip_thickness_m", "chip_length_m", "steady_window_start_s",
                  "steady_window_end_s", "Fc_slope_N_per_ms", "Fc_slope_ci95_N_per_ms", "Ff_slope_N_per_ms",
                  "Ff_slope_ci95_N_per_ms")


def crosscheck_rows(result):
    """(model, quantity, driver, validation, rel. diff) where the driver wrote its own number."""
    rows = []
    for m in pipeline.analysed(result, MODEL_KEYS, "driver"):
        d = m["driver"]
        mine = {"Fc_mean_N": (m.get("Fc") or {}).get("mean"), "Ff_mean_N": (m.get("Ff") or {}).get("mean"),
                "Fc_ci95_N": (m.get("Fc_block") or {}).get("half_width"),
                "Ff_ci95_N": (m.get("Ff_block") or {}).get("half_width"),
                "Fc_ci95_block_samples": (m.get("Fc_block") or {}).get("block_length"),
                "Ff_ci95_block_samples": (m.get("Ff_block") or {}).get("block_length"),
                "chip_thickness_m": (m.get("chip") or {}).get("thickness_m"),
                "chip_length_m": (m.get("chip") or {}).get("length_m"),
                "steady_window_start_s": m["window"].t0 if m.get("window") else None,
                "steady_window_end_s": m["window"].t1 if m.get("window") else None}
        for q in ("Fc", "Ff"):  # N/s -> N/ms
            tr = m.get(q + "_trend") or {}
            mine[q + "_slope_N_per_ms"] = tr.get("slope", float("nan")) * 1e-3 if tr else None
            mine[q + "_slope_ci95_N_per_ms"] = tr.get("half_width", float("nan")) * 1e-3 if tr else None
        for k in DRIVER_NUMBERS:
            if k in d:
                v = mine.get(k)
                try:
                    dv = float(d[k])
                except (TypeError, ValueError):
                    continue
                rel = cutlib.rel_diff(dv, v) if v is not None else float("nan")
                rows.append((m["label"], k, "%.4g" % dv, "%.4g" % v if v is not None else "-", "%.3g" % rel))
    return rows


def add_standoff(M):
    """Rake standoff of every model's last frame, measured against the SPH.NO.F tool particles at that time.

    The FE tool mesh is not in the output, but its profile and prescribed motion are the SPH.NO.F tool's,
    so the SPH.NO.F run's tool particles stand for it (same frame time required, else not measured).
    """
    sph = M.get(("sph", None))
    ref = sph.get("last_frame") if sph else None
    for m in M.values():
        m["standoff"] = None
        fr = m.get("last_frame")
        if ref is None or fr is None or abs(fr["t_s"] - ref["t_s"]) > 1e-3 * max(ref["t_s"], 1e-12):
            continue
        tool = ref["x_m"][ref["body"] == h5io.BODY_TOOL]
        wp = fr["x_m"][fr["body"] == h5io.BODY_WORKPIECE]
        m["standoff"] = cutlib.rake_standoff(wp, tool, m["run"].dx, m["params"]["rake_deg"])


def analyse(models, opts):
    """Per-model analysis plus the claim checks. models: {key: Run}."""
    out = pipeline.analyse_runs(models, MODEL_KEYS, lambda run: analyse_model(run, opts))
    M = out["models"]
    add_standoff(M)

    def get(key, *path):
        v = M.get(key)
        for p in path:
            if v is None:
                return None
            v = v.get(p) if isinstance(v, dict) else None
        return v

    sph, z, s17 = ("sph", None), ("fem", 0.0), ("fem", 0.17)
    claims = [cutlib.check_claim1(get(sph, "chip"), get(z, "chip"), get(s17, "chip"))]
    # reference for claim 2: experiment if any, else the analytical band (said so)
    exp, exp_value, why = refdata.experiment_reference(opts["table"], opts.get("experiment"))
    ref = None
    if exp is not None or exp_value is not None:
        if exp is not None:
            w = get(z, "window") or get(sph, "window")
            exp_value, note = exp.mean_Fc(w.t0 if w else None, w.t1 if w else None)
            why = "%s; %s" % (why, note)
        ref = {"kind": "experiment", "value": exp_value, "source": why}
        out["comparison"] = "EXPERIMENT: %s -> Fc = %.4g N" % (why, exp_value)
    elif z in M or sph in M:
        anyres = M.get(z) or M.get(sph)
        b0 = anyres["band_cf"][0.0]["Fc_plausible"]
        bs = M[sph]["own_band"][:2] if sph in M else b0
        ref = {"kind": "band", "cf0": b0, "sph": bs,
               "what": "Merchant/Lee-Shaffer plausibility band 0.9-1.4 x Merchant; analytical, NOT experimental"}
        out["comparison"] = ("NO EXPERIMENTAL VALUE (%s) -> compared with the ANALYTICAL Merchant/Lee-Shaffer band "
                             "instead (not experimental)" % why)
    else:
        out["comparison"] = "nothing to compare (no CF=0 or SPH.NO.F run); " + why
    out["experiment"] = exp
    claims.append(cutlib.check_claim2(get(sph, "Fc_est"), get(z, "Fc_est"), get(s17, "Fc_est"), ref))
    snaps = [{"t_req": s["t_req"], "t_s": s["t_s"], "chip_vc_median": s["chip_vc_median"]}
             for s in (get(sph, "snapshots") or [])]
    vc = M[sph]["params"]["speed_m_s"] if sph in M else SCENE_PARAMS["speed_m_s"][1] / 60.0
    claims.append(cutlib.check_claim3(snaps, vc))
    out["claims"] = claims
    return out


def model_rows(result):
    rows = []
    for m in pipeline.analysed(result, MODEL_KEYS, "Fc"):
        fit = m.get("fit") or {}
        lo, hi, what = m["own_band"]
        fc = m["Fc"]["mean"]
        b = m["band"]
        rows.append((m["label"], m["run"].resolution, m["run"].attr("n_particles", "?"),
                     "%.4g-%.4g" % (m["window"].t0 * 1e3, m["window"].t1 * 1e3) + (" (fallback)" if m["window"].fallback else ""),
                     "%.1f +- %.1f" % (fc, m["Fc"]["std"]), ci_cell(m["Fc_est"]), "%.1f" % fit.get("F_inf", float("nan")),
                     "%.4g" % (fit.get("tau", float("nan")) * 1e3) + (" (at bound)" if fit.get("at_bound") else ""),
                     "%.1f +- %.1f" % (m["Ff"]["mean"], m["Ff"]["std"]),
                     "%.0f / %.0f" % (b["merchant"]["Fc_N"], b["lee_shaffer"]["Fc_N"]),
                     "%.0f-%.0f %s" % (lo, hi, "inside" if lo <= fc <= hi else "OUTSIDE"),
                     "%.3f / %.3f" % ((m["chip"] or {}).get("thickness_m", float("nan")) * 1e3,
                                      (m["chip"] or {}).get("length_m", float("nan")) * 1e3),
                     cclib.num(m["run"].attr("contact_length_m"), "%.3f", 1e3, "-"),
                     "%.2f" % (m.get("standoff") or {}).get("median_dx", float("nan")),
                     cclib.num(m.get("corner_dy"), "%.3f", 1e3, "-"),
                     cclib.num(m["run"].attr("wall_s"), "%.3g"),
                     slope_cell(m.get("Fc_trend")), m.get("steady", "n/a")))
    return rows


def slope_cell(tr):
    """'slope +- half-width' of a trend_estimate in N/ms ('-' where undefined)."""
    if not tr or not math.isfinite(tr["slope"]):
        return "-"
    hw = tr["half_width"]
    return "%+.0f" % (tr["slope"] * 1e-3) + (" +- %.0f" % (hw * 1e-3) if math.isfinite(hw) else " (no CI)")


def ci_cell(e):
    """'+- half-width' of an Estimate's 95 % interval, '(fallback)' when it is the fallback, 'none' without one."""
    if e is None or not e.has_ci:
        return "none"
    return "+- %.3g%s" % (e.ci95, " (fallback)" if e.source.startswith("FALLBACK") else "")


MODEL_HEADER = ("model", "res", "particles", "window [ms]", "Fc mean+-std [N]", "Fc mean 95 % CI [N]", "fit F_inf [N]",
                "fit tau [ms]",
                "Ff mean+-std [N]", "Merchant/L-S Fc [N]", "band (analytical) [N]", "chip t / L [mm]", "contact (driver) [mm]", "rake standoff [dx]",
                "corner dy [mm]", "wall [s]", "Fc slope [N/ms]", "steady")


def make_figures(result, fig_dir, colour_field="von_mises_Pa", tag=""):
    os.makedirs(fig_dir, exist_ok=True)
    M = result["models"]
    paths = []
    labels = {k: m["label"] for k, m in M.items()}
    dx = min([m["run"].dx for m in M.values()] or [1e-4])
    frames = {k: m.get("last_frame") for k, m in M.items() if m.get("last_frame") is not None}
    ref = frames.get(("sph", None))
    for k, fr in frames.items():
        if k[0] == "fem" and ref is not None and abs(fr["t_s"] - ref["t_s"]) <= 1e-3 * max(ref["t_s"], 1e-12):
            fr["tool_overlay"] = ref["x_m"][ref["body"] == h5io.BODY_TOOL]
    if frames:
        paths.append(figures.chip_morphology(os.path.join(fig_dir, "fig5_chip_morphology%s.png" % tag), frames, labels,
                                             dx, colour_field))
    series = {k: {"label": m["label"], "t_s": m["run"].force["t_s"], "Fc_N": m["run"].force["Fc_N"],
                  "fit": m.get("fit")} for k, m in M.items()}
    bands = {}
    anyres = next((m for m in M.values() if "band_cf" in m), None)
    if anyres:
        bands = anyres["band_cf"]
    win = next((m["window"] for k, m in M.items() if "window" in m), None)
    if series:
        paths.append(figures.force_curves(os.path.join(fig_dir, "fig6_cutting_force%s.png" % tag), series, bands,
                                          result.get("experiment"), win))
    rows = {k: [s["frame"] for s in m["snapshots"]] for k, m in M.items() if m.get("snapshots")}
    if rows:
        vc = next(iter(M.values()))["params"]["speed_m_s"]
        paths.append(figures.velocity_snapshots(os.path.join(fig_dir, "fig7_velocity%s.png" % tag), rows, labels, dx, vc))
    return paths


def _model_json(m):
    """One analysed model in the --json summary (SI units: N, m)."""
    return {"file": m["run"].path, "resolution": m["run"].resolution, "status": m["run"].status,
            "Fc_mean_N": (m.get("Fc") or {}).get("mean"), "Fc_std_N": (m.get("Fc") or {}).get("std"),
            "Ff_mean_N": (m.get("Ff") or {}).get("mean"),
            "Fc_ci95_N": m["Fc_est"].ci95 if m.get("Fc_est") else None,
            "Fc_ci95_source": m["Fc_est"].source if m.get("Fc_est") else None,
            "Ff_ci95_N": m["Ff_est"].ci95 if m.get("Ff_est") else None,
            "Ff_ci95_source": m["Ff_est"].source if m.get("Ff_est") else None,
            "fit": {kk: vv for kk, vv in (m.get("fit") or {}).items()},
            "chip": m.get("chip") and {kk: m["chip"][kk] for kk in ("length_m", "thickness_m", "area_m2", "n")},
            "contact_length_m": m["run"].attr("contact_length_m"), "rake_standoff": m.get("standoff"),
            "corner_dy_m": m.get("corner_dy")}


def summary_json(result):
    """The --json summary: the comparison basis, problems, per model its numbers, the claims."""
    return {"comparison": result.get("comparison"), "problems": result["problems"],
            "models": {m["label"]: _model_json(m) for m in result["models"].values()},
            "claims": pipeline.claims_json(result["claims"]), "verdict_counts": pipeline.verdict_counts(result["claims"])}


def build_parser():
    ap = cclib.arg_parser(__doc__)
    src = pipeline.add_source_args(ap, SCENE, 0.2)
    src.add_argument("--length-mm", type=float,
                     help="workpiece length L passed to the driver (an assumption of the scene; default: the "
                          "driver's). L must exceed the tool travel + 5 h, e.g. 3.2 mm for 0.2 ms at resolution >= 6")
    an = ap.add_argument_group("analysis")
    an.add_argument("--window-ms", default="%g,%g" % tuple(x * 1e3 for x in cutlib.DEFAULT_WINDOW_S),
                    help="steady window start,end in ms (default %g,%g: the driver's window of its default run)"
                    % tuple(x * 1e3 for x in cutlib.DEFAULT_WINDOW_S))
    an.add_argument("--entry-feeds", type=float, default=cutlib.ENTRY_FEEDS,
                    help="entry transient in feeds of cut length (default %(default)s)")
    an.add_argument("--colour", choices=["von_mises", "eps_p"], default="von_mises", help="Fig. 5 colouring")
    an.add_argument("--experiment-csv", help="digitised experimental Fc curve (time_ms,Fc_N[,Ff_N]) or mean (Fc_N[,Ff_N])")
    an.add_argument("--experiment-source", help="citation of the experiment file (printed with every comparison)")
    an.add_argument("--reference-table", default=refdata.DEFAULT_TABLE)
    pipeline.add_exit_args(ap)
    return ap


def load_options(a):
    try:
        w = pipeline.parse_float_list(a.window_ms, "--window-ms")
    except BadInput:
        raise
    if len(w) != 2 or w[1] <= w[0] or w[0] < 0:
        raise BadInput("--window-ms needs start,end with 0 <= start < end (got %r)" % a.window_ms)
    opts = {"window_s": (w[0] * 1e-3, w[1] * 1e-3), "entry_feeds": a.entry_feeds,
            "snapshot_times_s": SNAPSHOT_TIMES_S, "table": refdata.load_table(a.reference_table)}
    if a.experiment_csv:
        opts["experiment"] = refdata.load_experiment_csv(a.experiment_csv, a.experiment_source)
    return opts


def print_report(result, directory):
    print("\nOrthogonal cut validation: runs under %s" % directory)
    for m in result["models"].values():
        if m["defaulted"]:
            print("  %s: not in the file, paper defaults used: %s" % (m["label"], ", ".join(m["defaulted"])))
        if m.get("window") is not None and m["window"].note:
            print("  %s: window %r: %s" % (m["label"], m["window"], m["window"].note))
    print()
    cclib.text_table(MODEL_HEADER, model_rows(result))
    cc = crosscheck_rows(result)
    if cc:
        print("\nCross-check with the driver's own numbers (different window/chip definitions may differ):")
        cclib.text_table(("model", "quantity", "driver", "validation", "rel. diff"), cc)
    print("\nForce comparison: " + result["comparison"])
    print("Thresholds: approximately equal = within %g %%; orderings strict; bands 0.9-1.4 x Merchant "
          "(analytical, not experimental)" % (cutlib.APPROX_EQUAL_REL * 100))
    print("Averaged curve: F(t) = F_inf (1 - exp(-(t - t0)/tau)), least squares; claim 2 uses the steady-window mean.")
    print(cutlib.SIGNIFICANCE_RULE)
    print()
    pipeline.print_verdicts(result)


def main(argv=None):
    a = build_parser().parse_args(argv)
    try:
        opts = load_options(a)
    except (BadInput, refdata.ReferenceError, ValueError) as e:
        sys.stderr.write("error: %s\n" % e)
        return EXIT_BAD_INPUT
    colour = "von_mises_Pa" if a.colour == "von_mises" else "eps_p"
    return pipeline.validate(a, SCENE, lambda models: analyse(models, opts), print_report,
                             lambda result, fig_dir: make_figures(result, fig_dir, colour), 3, summary_json,
                             errors=(refdata.ReferenceError,))


if __name__ == "__main__":
    sys.exit(main())
