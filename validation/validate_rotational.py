#!/usr/bin/python3
"""Validate the rotational cut: horizontal force Fx entry to exit, quadratic fits, claim 4 (paper Figs 8-9).

    /usr/bin/python3 validation/validate_rotational.py --resolution 10             # runs build/drivers/cutcompare
    /usr/bin/python3 validation/validate_rotational.py --from runs/rotational_r10   # reads *.h5 found there

The engagement window of each run is taken from its own force (first to last sample with
|Fx| > 2 % of max|Fx|); a second-order polynomial is fitted there (least squares); its vertex is the peak.
If a run's Fx is negative over the engagement (the driver's sign convention is the force on the tool), it is
plotted and compared as -Fx, and the table says so. Claim 4 is checked part by part on the fitted curves
(definitions in cutlib.check_claim4).

Exit codes as validate_orthogonal.py: 0 ok; 1 an enforced check failed (--strict / --enforce / --smoke);
2 bad input.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # validation/: cclib and the analysis modules
import cclib  # noqa: E402

cclib.require()


import numpy as np  # noqa: E402

import cutlib  # noqa: E402
import figures  # noqa: E402
import pipeline  # noqa: E402

SCENE = "rotational"
MODEL_KEYS = (("sph", None), ("fem", 0.0), ("fem", 0.17))


def analyse_model(run, force_name="Fx_N"):
    t = run.force["t_s"]
    f = run.force[force_name]
    res = {"label": run.label, "run": run, "problems": [], "sign": 1.0}
    res["problems"] += pipeline.run_problems(run)
    try:
        w = cutlib.engagement_window(t, f)
    except ValueError as e:
        res["problems"].append(str(e))
        return res
    m = w.mask(t)
    if np.mean(f[m]) < 0:
        res["sign"] = -1.0
    F = res["sign"] * f
    res.update({"t_s": t, "F": F, "window": w})
    try:
        fit = cutlib.fit_polynomial(t, F, 2, w)
        res["fit"], res["peak"] = fit, cutlib.quadratic_peak(fit)
        raw = F[m]
        i = int(np.argmax(raw))
        res["raw_peak"] = {"t_peak": float(t[m][i]), "F_peak": float(raw[i])}
    except ValueError as e:
        res["problems"].append("fit failed: %s" % e)
    return res


def analyse(models, force_name="Fx_N"):
    out = pipeline.analyse_runs(models, MODEL_KEYS, lambda run: analyse_model(run, force_name))
    fits = [out["models"].get(k, {}).get("fit") for k in MODEL_KEYS]
    out["claims"] = [cutlib.check_claim4(*fits)]
    signs = {m["sign"] for m in out["models"].values()}
    if len(signs) > 1:
        out["problems"].append("the runs' Fx have different signs over the engagement: check the force convention")
    return out


MODEL_HEADER = ("model", "res", "particles", "engagement [ms]", "Fx sign used", "fit a,b,c (t in ms) [N]",
                "fit peak [N] at [ms]", "raw max [N] at [ms]", "fit rms [N]", "wall [s]")


def model_rows(result):
    rows = []
    for m in pipeline.analysed(result, MODEL_KEYS, "fit"):
        a, b, c = m["fit"]["coef"]
        pk, rp = m["peak"], m["raw_peak"]
        rows.append((m["label"], m["run"].resolution, m["run"].attr("n_particles", "?"),
                     "%.4g-%.4g" % (m["window"].t0 * 1e3, m["window"].t1 * 1e3),
                     "+Fx" if m["sign"] > 0 else "-Fx",
                     "%.4g, %.4g, %.4g" % (a * 1e-6, b * 1e-3, c),
                     "%.4g at %.4g%s" % (pk["F_peak"], pk["t_peak"] * 1e3, " (boundary)" if pk["at_boundary"] else ""),
                     "%.4g at %.4g" % (rp["F_peak"], rp["t_peak"] * 1e3), "%.3g" % m["fit"]["rms"],
                     cclib.num(m["run"].attr("wall_s"), "%.3g")))
    return rows


def make_figures(result, fig_dir, tag=""):
    os.makedirs(fig_dir, exist_ok=True)
    series = {k: m for k, m in result["models"].items() if "F" in m}
    if not series:
        return []
    return [figures.rotational_raw(os.path.join(fig_dir, "fig8_rotational_force%s.png" % tag), series),
            figures.rotational_fits(os.path.join(fig_dir, "fig9_rotational_fits%s.png" % tag), series)]


def print_report(result, directory):
    print("\nRotational cut validation: runs under %s" % directory)
    cclib.text_table(MODEL_HEADER, model_rows(result))
    print("\nFit: Fx(t) ~ a t^2 + b t + c, least squares over each run's engagement window; peak = vertex.")
    print("Thresholds: close = within %g %% of the CF=0.17 fitted peak; same time = within %g %% of the "
          "engagement; earlier = by > %g %%; orderings strict (means of the fitted curves)."
          % (cutlib.APPROX_EQUAL_REL * 100, cutlib.SAME_TIME_FRAC * 100, cutlib.EARLIER_MIN_FRAC * 100))
    print(cutlib.SIGNIFICANCE_RULE)
    pipeline.print_verdicts(result)


def summary_json(result):
    """The --json summary: problems, per model its file, status, Fx sign, fit coefficients and peak, the claims."""
    models = {m["label"]: {"file": m["run"].path, "status": m["run"].status, "sign": m["sign"],
                           "fit_coef": list(m["fit"]["coef"]) if "fit" in m else None, "peak": m.get("peak")}
              for m in result["models"].values()}
    return {"problems": result["problems"], "models": models, "claims": pipeline.claims_json(result["claims"]),
            "verdict_counts": pipeline.verdict_counts(result["claims"])}


def build_parser():
    ap = cclib.arg_parser(__doc__)
    pipeline.add_source_args(ap, SCENE, None)
    an = ap.add_argument_group("analysis")
    an.add_argument("--force", default="Fx_N", choices=["Fx_N", "Fc_N"],
                    help="which force to fit (default Fx_N, the paper's horizontal force)")
    pipeline.add_exit_args(ap)
    return ap


def main(argv=None):
    a = build_parser().parse_args(argv)
    return pipeline.validate(a, SCENE, lambda models: analyse(models, a.force), print_report, make_figures, 2,
                             summary_json)


if __name__ == "__main__":
    sys.exit(main())
