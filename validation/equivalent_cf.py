#!/usr/bin/python3
"""Equivalent friction coefficient of SPH.NO.F (the paper's thesis, tested): at which Coulomb coefficient CF
does the FE tool give the same cutting force Fc, the same feed force Ff and the same chip thickness as each
SPH.NO.F configuration?

    /usr/bin/python3 bench/study/study.py run bench/study/examples/equivalent_cf.toml --out runs/equivalent_cf
    /usr/bin/python3 bench/study/study.py run bench/study/examples/equivalent_cf_r14.toml --out runs/equivalent_cf_r14
    /usr/bin/python3 validation/equivalent_cf.py --from runs/equivalent_cf --from runs/equivalent_cf_r14 \
        --out validation/report/EQUIVALENT_CF.md --figure validation/report/equivalent_cf.png

Input: the orthogonal run files under each --from (recursively), analysed per resolution: FE runs at two or more CFs
(bench/study/examples/equivalent_cf.toml: 0, 0.1, 0.17, 0.3, 0.5) and any SPH.NO.F runs (one per
--sph-tool-state / --sph-tool-viscosity combination). Each quantity of the FE tool is interpolated linearly
in CF between the sampled CFs and solved for the SPH.NO.F value; no extrapolation beyond the sampled range
(reported as "< CF_min" or "> CF_max"). Uncertainty: the CF interval on which the FE value lies within
u = sqrt(c_FE^2 + c_SPH^2) of the SPH.NO.F value, with c the 95 % confidence half-widths of the means
(root attributes Fc_ci95_N, Ff_ci95_N: block averaging, docs/numerics.md §5.3); the chip thickness has no
confidence interval (one value from the final frame), so its CF carries none. Verdict per configuration: if
the three CFs exist and agree within 0.05, SPH.NO.F behaves like Coulomb friction with that CF; otherwise
it is not equivalent to any one CF (the table gives the numbers).
"""
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cclib  # noqa: E402

AGREE_CF = 0.05  # the agreement threshold on the three CFs [-]
QUANTITIES = (  # (root attribute of the mean, attribute of its 95 % CI half-width or None, label, scale, unit)
    ("Fc_mean_N", "Fc_ci95_N", "Fc", 1.0, "N"),
    ("Ff_mean_N", "Ff_ci95_N", "Ff", 1.0, "N"),
    ("chip_thickness_m", None, "chip thickness", 1e3, "mm"),
)


def _interp(x, xs, ys):
    """Piecewise-linear y(x) through the points (xs ascending)."""
    for k in range(len(xs) - 1):
        if xs[k] <= x <= xs[k + 1]:
            w = (x - xs[k]) / (xs[k + 1] - xs[k])
            return ys[k] + w * (ys[k + 1] - ys[k])
    raise ValueError("x outside the sampled range")


def crossings(cfs, values, target):
    """The CFs at which the piecewise-linear FE curve through (cfs, values) equals target, ascending."""
    out = []
    for k in range(len(cfs) - 1):
        a, b = values[k] - target, values[k + 1] - target
        if a == 0.0:
            out.append(cfs[k])
        elif a * b < 0.0:
            out.append(cfs[k] + (cfs[k + 1] - cfs[k]) * a / (a - b))
    if values[-1] == target:
        out.append(cfs[-1])
    return sorted(set(out))


def equivalent_cf(cfs, values, target, cis=None, target_ci=None):
    """CF at which the FE quantity `values` (sampled at ascending `cfs`) matches `target`, with its interval.

    Returns a dict: cf (the crossing, None if the curve does not reach target), side ("below"/"above" the
    sampled range when it does not, else None), several (True if the curve crosses target more than once; cf
    is then the lowest crossing), lo/hi (the CF interval where |FE - target| <= u, u = sqrt(ci^2 +
    target_ci^2), clipped to the sampled range; None when a CI is missing)."""
    pts = sorted(zip(cfs, values, cis if cis is not None else [None] * len(cfs)))
    xs = [p[0] for p in pts]
    ys = [p[1] for p in pts]
    cs = [p[2] for p in pts]
    hits = crossings(xs, ys, target)
    res = {"cf": hits[0] if hits else None, "several": len(hits) > 1, "side": None, "lo": None, "hi": None}
    if not hits:
        lower_is_cf0 = abs(ys[0] - target) < abs(ys[-1] - target)
        res["side"] = "below" if lower_is_cf0 else "above"
    if target_ci is None or any(c is None or not math.isfinite(c) for c in cs):
        return res
    # |y(cf) - target| <= u(cf) on a fine grid of the sampled range (both linear in cf between samples)
    grid = [xs[0] + (xs[-1] - xs[0]) * i / 2000.0 for i in range(2001)]
    inside = [c for c in grid
              if abs(_interp(c, xs, ys) - target) <= math.hypot(_interp(c, xs, cs), target_ci)]
    if inside:
        res["lo"], res["hi"] = min(inside), max(inside)
    return res


def verdict(cf_values):
    """'equivalent' if all three CFs exist and max - min <= AGREE_CF, else 'not equivalent'; with the spread."""
    if any(c is None for c in cf_values):
        return "not equivalent", None
    spread = max(cf_values) - min(cf_values)
    return ("equivalent" if spread <= AGREE_CF + 1e-12 else "not equivalent"), spread


def not_steady_runs(labelled):
    """The labels of the runs whose steady window is not shown steady: the driver's root attribute `steady`
    (docs/numerics.md §5.5) is not 'yes' ('no', 'n/a', or absent in a file written before it existed)."""
    return ["%s: steady %s" % (label, a.get("steady", "not measured")) for label, a in labelled
            if str(a.get("steady", "")) != "yes"]


def _num(attrs, key):
    return cclib.finite(attrs.get(key))


def analyse(runs):
    """{'fe': [(cf, attrs)], 'sph': [(label, attrs, {quantity: result}, verdict, spread)]} from Run objects."""
    fe = sorted(((r.cf, r.attrs) for r in runs if r.tool == "fem"), key=lambda t: t[0])
    if len({cf for cf, _ in fe}) < 2:
        raise SystemExit("equivalent_cf: need FE runs at two or more CFs, found %d" % len(fe))
    cfs = [cf for cf, _ in fe]
    out = []
    for r in sorted((r for r in runs if r.tool == "sph"), key=lambda r: r.path):
        label = "state %s, tool AV %s" % (r.attrs.get("sph_tool_state", "?"), r.attrs.get("sph_tool_viscosity", "?"))
        per = {}
        for key, ci_key, name, _scale, _unit in QUANTITIES:
            vals = [_num(a, key) for _, a in fe]
            target = _num(r.attrs, key)
            if target is None or any(v is None for v in vals):
                per[name] = None
                continue
            cis = [_num(a, ci_key) for _, a in fe] if ci_key else None
            per[name] = equivalent_cf(cfs, vals, target, cis, _num(r.attrs, ci_key) if ci_key else None)
            per[name]["target"] = target
            per[name]["target_ci"] = _num(r.attrs, ci_key) if ci_key else None
        v, spread = verdict([per[q[2]]["cf"] if per[q[2]] else None for q in QUANTITIES])
        unsteady = not_steady_runs([(label, r.attrs)] + [("FE CF=%g" % cf, a) for cf, a in fe])
        if unsteady:  # a mean of a window not shown steady depends on the window: no verdict on it
            v = "not steady (%s)" % ", ".join(unsteady)
        out.append((label, r.attrs, per, v, spread))
    return {"fe": fe, "sph": out, "cfs": cfs}


def _cf_cell(res, cfs):
    if res is None:
        return "n/a"
    if res["cf"] is None:
        return "< %g" % cfs[0] if res["side"] == "below" else "> %g" % cfs[-1]
    s = "%.3f" % res["cf"]
    if res["lo"] is not None:
        s += " [%.3f, %.3f]" % (res["lo"], res["hi"])
    if res["several"]:
        s += " (several)"
    return s


def _header(analyses, sources):
    drivers = sorted({str(at.get("git_commit", "?")) for a in analyses for _, at in a["fe"]}
                     | {str(x[1].get("git_commit", "?")) for a in analyses for x in a["sph"]})
    studies = {10: "equivalent_cf.toml", 14: "equivalent_cf_r14.toml"}  # bench/study/examples/
    res = [float(a["fe"][0][1].get("resolution", "nan")) for a in analyses]
    runs = ", ".join("resolution %g: %s" % (r, "`/usr/bin/python3 bench/study/study.py run bench/study/examples/%s`"
                                             % studies[r] if r in studies else "runs given with --from") for r in res)
    t_end = sorted({"%g" % float(at.get("t_end_ms", float("nan"))) for a in analyses for _, at in a["fe"]})
    return ["# Equivalent friction coefficient of SPH.NO.F", "",
            "Generated by `validation/equivalent_cf.py %s` (analysis git %s) from runs of the driver at git %s. "
            "Orthogonal scene, %s ms, defaults otherwise; the runs (%s)."
            % (" ".join("--from " + x for x in sources), cclib.git_head() or "unknown", ", ".join(drivers),
               " / ".join(t_end), runs), ""]


def _verdict_line(a):
    eq = [s for s in a["sph"] if s[3] == "equivalent"]
    if eq:
        return "**Verdict:** " + "; ".join("%s behaves like Coulomb friction with CF = %.2f"
                                           % (s[0], sum(s[2][q[2]]["cf"] for q in QUANTITIES) / 3) for s in eq)
    return ("**Verdict:** no SPH.NO.F configuration behaves like Coulomb friction with one CF in [%g, %g]: the CFs "
            "that match its Fc, its Ff and its chip thickness differ by more than %.2f (or lie outside the "
            "sampled range)." % (a["cfs"][0], a["cfs"][-1], AGREE_CF))


def _value_cell(at, key, ci_key, scale):
    v, c = _num(at, key), _num(at, ci_key) if ci_key else None
    return cclib.num(v, "%.4g", scale) + (" ± %.3g" % (c * scale) if c is not None else "")


def report_section(a):
    """The Markdown section of one resolution's analyse() output."""
    cfs = a["cfs"]
    lines = ["## Resolution %s" % a["fe"][0][1].get("resolution", "?"), "", _verdict_line(a), "",
             "### FE tool against CF", ""]
    rows = [["%g" % cf] + [_value_cell(at, q[0], q[1], q[3]) for q in QUANTITIES] for cf, at in a["fe"]]
    lines += cclib.md_table(["CF"] + ["%s [%s]" % (q[2], q[4]) for q in QUANTITIES], rows).splitlines()
    lines += ["", "### SPH.NO.F and the CF at which the FE tool matches it", "",
              "CF: linear interpolation between the sampled CFs; [lo, hi]: where the FE mean lies within the "
              "combined 95 %% confidence half-width of the two means; no interval for the chip thickness (no CI). "
              "Equivalent = all three CFs exist and agree within %.2f; not steady = the window of the SPH.NO.F run or "
              "of an FE run is not shown steady (root attribute `steady`, docs/numerics.md §5.5), so no verdict."
              % AGREE_CF, ""]
    rows = []
    for label, at, per, v, spread in a["sph"]:
        rows.append([label] + [_value_cell(at, q[0], q[1], q[3]) for q in QUANTITIES]
                    + [_cf_cell(per[q[2]], cfs) for q in QUANTITIES]
                    + ["%s%s" % (v, " (spread %.3f)" % spread if spread is not None else "")])
    lines += cclib.md_table(["SPH.NO.F"] + ["%s [%s]" % (q[2], q[4]) for q in QUANTITIES]
                            + ["CF(%s)" % q[2] for q in QUANTITIES] + ["verdict"], rows).splitlines()
    return lines + [""]


def report(analyses, sources):
    """The Markdown report: a header, then one section per resolution."""
    lines = _header(analyses, sources)
    for a in analyses:
        lines += report_section(a)
    return "\n".join(lines)


def figure(a, path, command):
    """Fc, Ff and chip thickness of the FE tool against CF (with 95 % CI bars) and each SPH.NO.F value as a
    horizontal line (with its CI band); the figure names its command."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    cfs = a["cfs"]
    for ax, (key, ci_key, name, scale, unit) in zip(axes, QUANTITIES):
        ys = [(_num(at, key) or float("nan")) * scale for _, at in a["fe"]]
        es = [((_num(at, ci_key) or 0.0) * scale) if ci_key else 0.0 for _, at in a["fe"]]
        ax.errorbar(cfs, ys, yerr=es, fmt="o-", color="k", capsize=3, label="FE tool")
        for k, (label, at, _per, _v, _s) in enumerate(a["sph"]):
            t = _num(at, key)
            if t is None:
                continue
            c = (_num(at, ci_key) or 0.0) if ci_key else 0.0
            col = "C%d" % k
            ax.axhline(t * scale, color=col, ls="--", label="SPH.NO.F " + label)
            if c > 0:
                ax.axhspan((t - c) * scale, (t + c) * scale, color=col, alpha=0.15)
        ax.set_xlabel("Coulomb coefficient CF [-]")
        ax.set_ylabel("%s [%s]" % (name, unit))
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle(command, fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None):
    ap = cclib.arg_parser(__doc__)
    ap.add_argument("--from", dest="src", action="append", required=True,
                    help="directory with the run files (searched recursively); may be given more than once")
    ap.add_argument("--resolution", type=float, default=None, help="use only this resolution (default: each one)")
    ap.add_argument("--out", default=None, help="write the Markdown report here (else stdout only)")
    ap.add_argument("--json", default=None, help="write the numbers as JSON here")
    ap.add_argument("--figure", default=None,
                    help="write the figure (PNG) here; with several resolutions one per resolution, _rN before .png")
    args = ap.parse_args(argv)
    cclib.require("numpy", "h5py")
    import h5io
    runs = [r for d in args.src for r in h5io.find_runs(d, scene="orthogonal") if r.status == "completed"]
    if args.resolution is not None:
        runs = [r for r in runs if float(r.resolution) == args.resolution]
    resolutions = sorted({float(r.resolution) for r in runs})
    if not resolutions:
        raise SystemExit("equivalent_cf: no completed orthogonal runs in %s" % ", ".join(args.src))
    analyses = [analyse([r for r in runs if float(r.resolution) == res]) for res in resolutions]
    text = report(analyses, args.src)
    sys.stdout.write(text)
    if args.out:
        with open(args.out, "w") as fh:
            fh.write(text)
    command = "validation/equivalent_cf.py " + " ".join(argv if argv is not None else sys.argv[1:])
    for res, a in zip(resolutions, analyses):
        if args.figure:
            path = args.figure if len(resolutions) == 1 else "%s_r%g.png" % (os.path.splitext(args.figure)[0], res)
            figure(a, path, command + "  (resolution %g)" % res)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump([{"resolution": res,
                        "fe": [[cf, {q[0]: at.get(q[0]) for q in QUANTITIES}] for cf, at in a["fe"]],
                        "sph": [{"config": label, "verdict": v, "spread": spread, "per_quantity": per}
                                for label, _at, per, v, spread in a["sph"]]}
                       for res, a in zip(resolutions, analyses)], fh, indent=1, default=str)
    return 0


if __name__ == "__main__":
    sys.exit(main())
