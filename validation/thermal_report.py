#!/usr/bin/python3
"""Heat in the orthogonal cut (issue 17): validation/report/THERMAL.md and a figure of the temperature fields.

Reads the run files under one or more --from directories (recursively), Johnson-Cook runs of the three tool
models with ``--thermal adiabatic`` and ``--thermal conduction`` at one resolution, grouped by their root
attributes ``thermal`` and ``tool``/``cf`` (never by file names), and writes per model: the forces, the chip
thickness, the peak temperatures (workpiece, tool-chip interface, tool), the heat flow into the tool, the heat
budget, and the change of Fc from adiabatic to conduction; plus an ANALYTICAL estimate of the shear-plane and
the tool-chip interface temperatures from each conduction run's own forces and chip thickness.

    build/drivers/cutcompare --material jc --thermal adiabatic --tool all --resolution 10 --out runs/thermal/adiabatic
    build/drivers/cutcompare --material jc --thermal conduction --tool all --resolution 10 --out runs/thermal/conduction
    /usr/bin/python3 validation/thermal_report.py --from runs/thermal --findings validation/report/thermal_findings.md

Analytical estimate (labelled so in the report; the formulas are recalled from Boothroyd & Knight,
"Fundamentals of Machining and Machine Tools", after Boothroyd 1963, Proc. Inst. Mech. Eng. 177:789, and were
not checked against the originals):
  shear angle phi from the chip ratio r = f / t_c: tan phi = r cos a / (1 - r sin a);
  shear force F_s = Fc cos phi - Ff sin phi, shear velocity V_s = V cos a / cos(phi - a);
  thermal number R_T = rho c V f / k; share of the shear heat conducted into the workpiece
  Gamma = 0.5 - 0.35 log10(R_T tan phi) for 0.04 <= R_T tan phi <= 10, 0.3 - 0.15 log10(R_T tan phi) above;
  shear-plane rise  dT_s = (1 - Gamma) F_s V_s / (rho c V b f);
  rake-face friction force F = Fc sin a + Ff cos a, chip speed V_c = r V; mean chip rise from friction
  dT_m = F V_c / (rho c V b f); peak interface rise dT_max = 1.13 sqrt(R_T f / l_f) dT_m (l_f = contact length).
  T_interface ~ T0 + dT_s + dT_max.

Exit codes: 0 ok; 2 bad input (no run files, missing groups).
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cclib  # noqa: E402

cclib.require("numpy", "h5py")

import argparse  # noqa: E402
import datetime  # noqa: E402
import math  # noqa: E402

import numpy as np  # noqa: E402

import h5io  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
MODELS = (("sph", None), ("fem", 0.0), ("fem", 0.17))
MODES = ("adiabatic", "conduction")


def boothroyd(fc, ff, tc, feed, width, rake_deg, speed, rho, c, k, contact, T0):
    """(T_shear, T_interface, Gamma, R_T tan phi) of the recalled Boothroyd estimate; see the docstring."""
    a = math.radians(rake_deg)
    r = feed / tc
    phi = math.atan(r * math.cos(a) / (1 - r * math.sin(a)))
    fs = fc * math.cos(phi) - ff * math.sin(phi)
    vs = speed * math.cos(a) / math.cos(phi - a)
    rt = rho * c * speed * feed / k
    x = rt * math.tan(phi)
    gamma = 0.5 - 0.35 * math.log10(x) if x <= 10 else 0.3 - 0.15 * math.log10(x)
    gamma = min(max(gamma, 0.0), 1.0)
    dts = (1 - gamma) * fs * vs / (rho * c * speed * width * feed)
    f_rake = fc * math.sin(a) + ff * math.cos(a)
    dtm = f_rake * r * speed / (rho * c * speed * width * feed)
    dtmax = 1.13 * math.sqrt(rt * feed / contact) * dtm if contact > 0 else float("nan")
    return T0 + dts, T0 + dts + dtmax, gamma, x


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--from", dest="src", action="append", required=True, help="directory of run files (repeatable)")
    ap.add_argument("--out", default=os.path.join(HERE, "report"), help="report directory")
    ap.add_argument("--findings", help="Markdown file with the engineer's reading of the numbers, appended to the "
                    "report (e.g. validation/report/thermal_findings.md)")
    args = ap.parse_args(argv)
    runs = []
    for d in args.src:
        try:
            runs += h5io.find_runs(d, scene="orthogonal")
        except h5io.ContractError as e:
            sys.stderr.write("thermal_report: %s\n" % e)
            return 2
    table = {}
    for r in runs:
        mode = str(r.attr("thermal", "off"))
        key = (r.tool, r.cf)
        if mode in MODES and key in MODELS:
            table[(mode, key)] = r
    if not any(m == "conduction" for m, _ in table):
        sys.stderr.write("thermal_report: no --thermal conduction runs under %s\n" % ", ".join(args.src))
        return 2
    res = sorted({int(r.resolution) for r in table.values()})
    lines = ["# Heat in the orthogonal cut: conduction against adiabatic heating (Johnson-Cook workpiece)", "",
             "Generated %s by `validation/thermal_report.py %s` (analysis git %s) from %d run files at resolution %s."
             % (datetime.datetime.now().strftime("%Y-%m-%d %H:%M"), " ".join(["--from " + s for s in args.src]
                                                                         + (["--findings " + args.findings]
                                                                            if args.findings else [])),
                cclib.git_head() or "unknown", len(table), ", ".join(map(str, res))), "",
             "Runs: `build/drivers/cutcompare --material jc --thermal <mode> --tool all --resolution %s` (defaults "
             "otherwise; 0.2 ms). Temperatures in K; forces for the 4 mm width. Method: docs/numerics.md §2.7, §2.8, "
             "§6.6." % (res[0] if res else "?"), ""]
    head = ["model", "thermal", "status", "Fc [N]", "Ff [N]", "chip [mm]", "T workpiece max", "T interface max",
            "T tool max", "q into tool [W]", "heat plastic [J]", "heat friction [J]", "heat into tool [J]",
            "heat budget error"]
    rows = []
    for key in MODELS:
        for mode in MODES:
            r = table.get((mode, key))
            if r is None:
                rows.append([h5io.model_label(key), mode, "not run"] + ["-"] * (len(head) - 3))
                continue
            a = r.attr
            rows.append([r.label, mode, r.status, cclib.num(a("Fc_mean_N"), "%.1f"), cclib.num(a("Ff_mean_N"), "%.1f"),
                         cclib.num(a("chip_thickness_m"), "%.3f", 1e3), cclib.num(a("T_workpiece_max_K"), "%.0f"),
                         cclib.num(a("T_interface_max_K"), "%.0f"), cclib.num(a("T_tool_max_K"), "%.1f"),
                         cclib.num(a("q_tool_mean_W"), "%.0f"), cclib.num(a("heat_plastic_J"), "%.3g"),
                         cclib.num(a("heat_friction_J"), "%.3g"), cclib.num(a("heat_into_tool_J"), "%.3g"),
                         cclib.num(a("heat_budget_error"), "%.1e")])
    lines += ["## Per model", "", cclib.md_table(head, rows), ""]
    # effect of conduction on Fc
    eff = []
    for key in MODELS:
        ra, rc = table.get(("adiabatic", key)), table.get(("conduction", key))
        if ra and rc and cclib.finite(ra.attr("Fc_mean_N")) and cclib.finite(rc.attr("Fc_mean_N")):
            fa, fcn = float(ra.attr("Fc_mean_N")), float(rc.attr("Fc_mean_N"))
            ci = rc.attr("Fc_ci95_N")
            eff.append([h5io.model_label(key), "%.1f" % fa, "%.1f" % fcn, "%+.1f %%" % (100 * (fcn / fa - 1)),
                        cclib.num(ci, "%.1f")])
    if eff:
        lines += ["## Effect of conduction on the cutting force", "",
                  cclib.md_table(["model", "Fc adiabatic [N]", "Fc conduction [N]", "change", "95 % CI +- [N] (conduction)"],
                                 eff), ""]
    # analytical estimate
    ana = []
    for key in MODELS:
        r = table.get(("conduction", key))
        if r is None or not all(cclib.finite(r.attr(n)) for n in ("Fc_mean_N", "Ff_mean_N", "chip_thickness_m")):
            continue
        a = r.attr
        rho = 2700.0
        c = float(a("c_p_J_per_kg_K", 875.0))
        k = float(a("conductivity_W_mK", 121.0))
        contact = float(a("contact_length_m", float("nan")))
        ts, ti, gamma, x = boothroyd(float(a("Fc_mean_N")), float(a("Ff_mean_N")), float(a("chip_thickness_m")),
                                     float(a("feed_mm", 0.4)) * 1e-3, float(a("width_mm", 4.0)) * 1e-3,
                                     float(a("rake_deg", 17.5)), float(a("speed_m_min", 800.0)) / 60.0, rho, c, k, contact, float(a("T0_K", 298.15)))
        ana.append([r.label, "%.2f" % x, "%.3f" % gamma, "%.0f" % ts, "%.0f" % ti,
                    cclib.num(a("T_interface_max_K"), "%.0f"), cclib.num(a("T_workpiece_max_K"), "%.0f")])
    if ana:
        lines += ["## ANALYTICAL estimate (Boothroyd, recalled) against the runs", "",
                  "From each conduction run's own Fc, Ff, chip thickness and contact length (formulas in the script's "
                  "docstring). This is an estimate from idealised models (thin shear plane, a moving heat source on "
                  "the rake face), not a measurement.", "",
                  cclib.md_table(["model", "R_T tan(phi)", "Gamma", "T shear plane (analytical)",
                                  "T interface max (analytical)", "T interface max (run)", "T workpiece max (run)"], ana),
                  ""]
    fig = write_figure(table, args.out)
    if fig:
        lines += ["## Temperature fields (last frame, --thermal conduction)", "",
                  "![temperature fields](%s)" % os.path.basename(fig), "",
                  "Made by `validation/thermal_report.py %s`." % " ".join("--from " + s for s in args.src), ""]
    if args.findings:
        with open(args.findings) as f:
            lines += ["", f.read().rstrip("\n"), ""]
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "THERMAL.md")
    with open(path, "w") as f:
        f.write("\n".join(lines))
    print("wrote", path)
    return 0


def tool_outline(run):
    """The tool outline polygon (K x 2 [m]) of the run's last frame, or None."""
    import h5py
    with h5py.File(run.path, "r") as fh:
        g = fh["frames"][run.frames[-1][1]]
        return np.asarray(g["tool_outline_m"][()]) if "tool_outline_m" in g else None


def write_figure(table, out):
    runs = [table.get(("conduction", k)) for k in MODELS]
    runs = [r for r in runs if r is not None and r.frames]
    if not runs:
        return None
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        sys.stderr.write("thermal_report: matplotlib missing (apt-get install python3-matplotlib): no figure\n")
        return None
    fig, axes = plt.subplots(1, len(runs), figsize=(4.6 * len(runs), 4.6), squeeze=False)
    frames = [r.frame(len(r.frames) - 1) for r in runs]
    tmax = max(float(np.max(f["T_K"])) for f in frames if "T_K" in f)
    # one window for every panel: around the workpiece particles above 350 K, and the tool
    hot = np.vstack([f["x_m"][(f["body"] == 0) & (f["T_K"] > 350.0)] for f in frames if "T_K" in f]) * 1e3
    if hot.size == 0:
        hot = frames[0]["x_m"] * 1e3
    lo, hi = hot.min(axis=0) - 0.3, hot.max(axis=0) + 0.3
    sc = None
    for ax, r, f in zip(axes[0], runs, frames):
        if "T_K" not in f:
            continue
        x, T = f["x_m"] * 1e3, f["T_K"]
        sc = ax.scatter(x[:, 0], x[:, 1], c=T, s=1.2, cmap="inferno", vmin=298.0, vmax=tmax)
        o = tool_outline(r)
        if o is not None:  # the tool surface (FE: the contact surface; SPH.NO.F: what its particles fill)
            o = np.vstack([o, o[:1]]) * 1e3
            ax.plot(o[:, 0], o[:, 1], color="tab:cyan", lw=0.8)
        ax.set_title("%s, t = %.3f ms" % (r.label, f["t_s"] * 1e3))
        ax.set_aspect("equal")
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_xlabel("x [mm]")
        ax.set_ylabel("y [mm]")
    fig.colorbar(sc, ax=axes[0].tolist(), label="T [K]")
    path = os.path.join(out, "thermal_fields.png")
    os.makedirs(out, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


if __name__ == "__main__":
    sys.exit(main())
