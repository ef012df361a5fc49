#!/usr/bin/python3
"""One Markdown validation report (validation/report/REPORT.md + PNGs) over one or more resolutions.

    /usr/bin/python3 validation/report.py --resolutions 6,10                 # runs the driver jobs (a study)
    /usr/bin/python3 validation/report.py --resolutions 6,10 --from runs     # classifies the *.h5 under runs/
    /usr/bin/python3 validation/report.py --setup both ...                   # the default and the paper's set-up

With --from, files are grouped by their scene, resolution and set-up attributes (names do not matter; see
SETUPS: the set-up of a run is read from its root attributes support, sph_tool_state and sph_tool_viscosity).
Where two set-ups select the same files for a scene (the rotational scene: the set-ups differ only in the
orthogonal clamp), that scene is reported once, for both. The report
has every run's resolution, particle count and wall time, every set-up parameter that differs between the
models, the tables and claim checks per resolution, a resolution summary (does each conclusion hold as the
particles get finer?), the figures, and the command that regenerates it.

Exit codes: 0 ok; 1 --strict and a claim is not PASS at some resolution, or a run is not "completed";
2 bad input.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # validation/: cclib and the analysis modules
import cclib  # noqa: E402

cclib.require()

import datetime  # noqa: E402

import figures  # noqa: E402
import cutlib  # noqa: E402
import h5io  # noqa: E402
import pipeline  # noqa: E402
import refdata  # noqa: E402
import validate_orthogonal as vo  # noqa: E402
import validate_rotational as vr  # noqa: E402
from pipeline import BadInput, EXIT_BAD_INPUT, EXIT_CHECK_FAILED, EXIT_OK  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))

DEFAULT_OUT = os.path.join(HERE, "report")

# The set-ups a report can compare. Each names the driver options it passes (per scene, and per tool model:
# "sph" = SPH.NO.F only) and so the root attributes that identify its runs (option name with "_" for "-").
# "default" = the driver's defaults since the fair-comparison issue (written out, so that the report
# regenerates the same runs if a default changes); "paper" = the paper's own set-up: the workpiece clamped at
# its right end only (its free end swings, README "Workpiece support") with SPH.NO.F's rule A1 wall state.
SETUPS = {
    "default": {"title": "default (support right-bottom, SPH.NO.F wall state extrapolated, tool AV off)",
                "orthogonal": {"support": "right-bottom"},
                "sph": {"sph-tool-state": "extrapolated", "sph-tool-viscosity": "off"}},
    "paper": {"title": "paper (support right: right end only, SPH.NO.F wall state evolved, tool AV on)",
              "orthogonal": {"support": "right"},
              "sph": {"sph-tool-state": "evolved", "sph-tool-viscosity": "on"}},
}
# The value a file written before an attribute existed stands for: until --support existed the orthogonal
# workpiece was held at its right end only, and SPH.NO.F had only rule A1 with the tool-pair viscosity on.
LEGACY_ATTRS = {"support": "right", "sph_tool_state": "evolved", "sph_tool_viscosity": "on"}
SHARED = "+"  # joins the names of set-ups that share their runs, e.g. "default+paper"


def setup_options(name, scene, tool):
    """The driver options of set-up ``name`` for one scene and tool model ({option: value})."""
    st = SETUPS[name]
    out = dict(st.get(scene, {}))
    if tool == "sph":
        out.update(st.get("sph", {}))
    return out


def run_in_setup(run, name):
    """True when ``run`` (an h5io.Run) was made with set-up ``name``: each of the set-up's options that
    applies to the run's scene and tool equals the run's root attribute (a file without the attribute:
    LEGACY_ATTRS)."""
    for opt, val in setup_options(name, run.scene, run.key[0]).items():
        attr = opt.replace("-", "_")
        if str(run.attr(attr, LEGACY_ATTRS.get(attr))) != str(val):
            return False
    return True


def parse_setups(text):
    """--setup: 'default', 'paper', 'both' or a comma list of SETUPS names -> [names]."""
    names = list(SETUPS) if text == "both" else [x.strip() for x in text.split(",") if x.strip()]
    bad = [x for x in names if x not in SETUPS]
    if bad or not names:
        raise BadInput("--setup: unknown %s (known: %s, both)" % (", ".join(bad or ["(empty)"]), ", ".join(SETUPS)))
    return names


def group_by_setup(runs, scenes, resolutions, setups):
    """{(scene, set-up tag): {resolution: {model key: Run}}} from ``runs``; the tag is a set-up name, or the
    names joined by SHARED where those set-ups select the same files at every resolution of the scene."""
    found = {}
    for s in scenes:
        per = []
        for name in setups:
            sel = {}
            for r in resolutions[s]:
                x = h5io.select([u for u in runs if u.scene == s and run_in_setup(u, name)], r)
                if x:
                    sel[r] = x
            per.append((name, sel))
        merged = []
        for name, sel in per:
            same = next((m for m in merged if _same_files(m[1], sel)), None)
            if same is None:
                merged.append([[name], sel])
            else:
                same[0].append(name)
        for names, sel in merged:
            found[(s, SHARED.join(names))] = sel
    return found


def _same_files(a, b):
    """True when two {resolution: {key: Run}} hold the same files."""
    return ({r: sorted(x.path for x in sel.values()) for r, sel in a.items()} ==
            {r: sorted(x.path for x in sel.values()) for r, sel in b.items()})


def setup_title(tag):
    """How a set-up tag reads in the report."""
    names = tag.split(SHARED)
    if len(names) == 1:
        return SETUPS[names[0]]["title"]
    return "%s (the same runs: the set-ups do not differ in this scene)" % " = ".join(names)


def collect(a, resolutions, scenes, setups=("default",)):
    """{(scene, set-up tag): {resolution: {key: Run}}} (group_by_setup), running the driver where needed;
    resolutions = {scene: [res, ...]}; and the driver exit statuses {(scene, tag, res): rc}."""
    if a.from_dir:
        runs = h5io.find_runs(a.from_dir, skip_unreadable=True)
        return group_by_setup(runs, scenes, resolutions, setups), {}
    # one study (bench/study) of the three models over every scene, resolution and set-up,
    # <runs dir>/<scene>_r<res>/<tool><cf>_<support>/ (jobs that two set-ups share run once)
    per = {s: (resolutions[s], {"t-end-ms": a.t_end_ms, "length-mm": a.length_mm} if s == "orthogonal" else
               {"t-end-ms": a.rot_t_end_ms, "rho-ratio-min": a.rot_rho_ratio_min}) for s in scenes}
    variants = {s: {tool: [setup_options(n, s, tool) for n in setups] for tool in ("sph", "fem")} for s in scenes}
    st = pipeline.scenes_study("validation-report", per, a.cf, a.frames, a.threads,
                               job_dir="{scene}_r{resolution}/{tool}{cf}_{support}{sph-tool-state}", variants=variants)
    _, done = pipeline.run_study(a.driver, st, a.runs_dir, jobs=a.jobs)
    found = group_by_setup([h5io.Run(d["file"]) for d in done if d["file"]], scenes, resolutions, setups)
    rcs = {}
    for (s, tag), sel in found.items():
        for r in resolutions[s]:
            mine = [d for d in done if d["job"]["options"]["scene"] == s and int(d["job"]["options"]["resolution"]) == r
                    and (d["file"] is None or any(run_in_setup(h5io.Run(d["file"]), n) for n in tag.split(SHARED)))]
            bad = [d["rc"] for d in mine if d["rc"] != 0]
            rcs[(s, tag, r)] = bad[0] if bad else 0
    return found, rcs


def _claim_lines_md(checks):
    out = []
    for c in checks:
        out.append("- **%s** %s: **%s**" % (c.id, c.text, c.verdict) + (" %s" % _nums(c.numbers) if c.numbers else ""))
        if c.detail:
            out.append("  - " + c.detail)
        for p in c.parts:
            out.append("  - %s %s: **%s** %s" % (p.id, p.text, p.verdict, _nums(p.numbers)))
            if p.detail:
                out.append("    - " + p.detail)
    return out


def _nums(d):
    return "(" + ", ".join("%s = %s" % (k, cutlib._fmt(v)) for k, v in d.items()) + ")" if d else ""


def _flatten(checks):
    out = {}
    for c in checks:
        out[c.id] = c
        for p in c.parts:
            out[p.id] = p
    return out


# What differs between the tool models beyond the file attributes (from sph/sph_tool.hpp, fem/fe_tool.hpp,
# docs/architecture.md). Everything else -- scene, material, EOS, kernel, h/dx, CFL, artificial viscosity and
# stress, XSPH, ramp, sampling -- is the same for all three runs of a resolution (the attribute table says so).
MODEL_DIFFERENCES = [
    ("tool body", "rigid particles on the workpiece lattice spacing dx (boundary-conforming layered fill, sharp "
                  "tip), moved rigidly, never integrated", "rigid profile mesh (segments), moved rigidly"),
    ("tool-workpiece interaction", "SPH continuity + momentum sums between tool and workpiece particles (paper "
                                   "Eqs. 10, 14), with the artificial viscosity where sph_tool_viscosity = on; no "
                                   "friction model, no coefficient",
     "penalty contact (stiffness scale penalty_alpha) + Coulomb friction with coefficient CF"),
    ("tool particle state", "sph_tool_state = extrapolated (the default set-up): p from the workpiece neighbours "
                            "(Adami, Hu & Adams 2012), p >= 0, rho from the EOS inverse; evolved (the paper set-up, "
                            "rule A1): density from the volume-form continuity, p = max(0, K(rho/rho0 - 1)); both: "
                            "deviatoric stress 0, mass rho0_wp dx^2 (aluminium properties)", "-"),
    ("contact offset", "none (kernel support 2h)", "r_c = dx/2: contact when the particle centre is closer than "
                                                   "dx/2 to the profile"),
    ("proximity query", "-", "contact_query attribute (FCL mesh distance with the exact 2D routine as fallback)"),
    ("force on the tool", "sum of the tool particles' pair forces (Newton's third law)",
     "sum of the penalty + friction reactions"),
]


def _status_problem(sel):
    """(label, status) of every run of ``sel`` ({key: Run}) that did not complete."""
    return [(r.label, r.status) for r in sel.values() if not r.completed]


def _per_model(res, needed, numbers_of):
    """{model label: numbers_of(m)} over the analysed models ``res["models"]`` that have the key ``needed``."""
    return {m["label"]: numbers_of(m) for m in res["models"].values() if needed in m}


def _ortho_model_numbers(m):
    """The orthogonal quantities of one analysed model (forces [N], lengths in the units named in the keys)."""
    st = m.get("standoff") or {}
    b = m["band"]["merchant"]["Fc_N"]
    lo, hi, _ = m["own_band"]
    d = {
        "Fc window mean [N]": m["Fc"]["mean"], "Fc window mean 95 % CI [N]": vo.ci_cell(m.get("Fc_est")),
        "Fc window std [N]": m["Fc"]["std"],
        "Fc fit F_inf [N]": (m.get("fit") or {}).get("F_inf"),
        "Fc / Merchant (run CF; 0 for SPH.NO.F)": m["Fc"]["mean"] / b,
        "Fc inside own band": "yes" if lo <= m["Fc"]["mean"] <= hi else "NO",
        "Ff window mean [N]": m["Ff"]["mean"],
        "chip thickness [mm]": (m.get("chip") or {}).get("thickness_m", float("nan")) * 1e3,
        "chip length [mm]": (m.get("chip") or {}).get("length_m", float("nan")) * 1e3,
        "contact length, driver [mm]": _f(m["run"].attr("contact_length_m"), 1e3),
        "rake standoff [dx]": st.get("median_dx"),
        "rake standoff [um]": _f(st.get("median_m"), 1e6),
        "workpiece corner dy at end [mm]": _f(m.get("corner_dy"), 1e3),
        "Fc, driver: mean +- 95 % CI [N]": _with_ci(m["run"], "Fc"),
        "Ff, driver: mean +- 95 % CI [N]": _with_ci(m["run"], "Ff"),
        "chip thickness, driver [mm]": _f(m["run"].attr("chip_thickness_m"), 1e3),
        "depth-of-cut error, driver [um]": _f(m["run"].attr("depth_of_cut_error_m"), 1e6),
        "depth-of-cut error, driver [% of feed]": _f(m["run"].attr("depth_of_cut_error_m"),
                                                     100.0 / m["params"]["feed_m"]),
        "rake stand-off, driver [dx]": _f(m["run"].attr("rake_standoff_m"), 1.0 / m["run"].dx),
    }
    vs = ["%.3f" % (x["chip_vc_median"] / m["params"]["speed_m_s"]) if x.get("chip_vc_median") is not None else "-"
          for x in m.get("snapshots") or []]
    if vs:
        d["chip median v_c / Vc at 0.05 / 0.14 / 0.2 ms"] = " / ".join(vs)
    if m.get("tool_p"):
        d["tool particle pressure at end, max / 95th pct [GPa]"] = "%.3g / %.3g" % (
            m["tool_p"][0] * 1e-9, m["tool_p"][1] * 1e-9)
    return d


def _rot_model_numbers(m):
    """The rotational quantities of one analysed model: fitted and raw Fx peaks [N] and their times [ms]."""
    return {"Fx fitted peak [N]": m["peak"]["F_peak"], "Fx fitted peak time [ms]": m["peak"]["t_peak"] * 1e3,
            "Fx raw max [N]": m["raw_peak"]["F_peak"], "Fx raw max time [ms]": m["raw_peak"]["t_peak"] * 1e3,
            "engagement (|Fx| > 2 % max) [ms]": "%.4g-%.4g" % (m["window"].t0 * 1e3, m["window"].t1 * 1e3)}


def _with_ci(run, q):
    """'mean +- half-width' of the driver's steady-window mean of q (Fc or Ff) and its block-averaged 95 %
    interval (root attributes <q>_mean_N, <q>_ci95_N); '-' for the interval where there is none."""
    mean, ci = _f(run.attr(q + "_mean_N")), _f(run.attr(q + "_ci95_N"))
    if mean != mean:
        return None
    return "%.1f +- %.1f" % (mean, ci) if ci == ci else "%.1f (no CI)" % mean


def _f(v, scale=1.0):
    """float(v) * scale, NaN where v is not a number."""
    try:
        return float(v) * scale
    except (TypeError, ValueError):
        return float("nan")


def _cell(v):
    """A table cell: floats to 4 significant digits, None as '-'."""
    if isinstance(v, float):
        return "%.4g" % v
    return "-" if v is None else str(v)


def _ordered_runs(sel):
    """The runs of one scene and resolution ({key: Run}), SPH.NO.F first, then the FE tool by CF."""
    return [sel[k] for k in sorted(sel, key=lambda k: (k[0] != "sph", k[1] or 0))]


# ---------------------------------------------------------------- the report's parts, in file order
def _header_lines(found):
    """Title, commit, the regenerating command and, for synthetic files, the warning."""
    L = ["# cutcompare validation report", ""]
    L.append("Generated %s from project commit %s." % (
        datetime.datetime.now().strftime("%Y-%m-%d %H:%M"),
        cclib.git_head(pipeline.PROJECT_ROOT, dirty=" (with uncommitted changes)") or "unknown"))
    L += ["", "Regenerate with (from the run files; drop `--from` to rerun the driver; the wall time of every run is in *Runs*):",
          "", "```", pipeline.command_line(), "```", ""]
    synthetic = any(r.attr("synthetic") for s in found.values() for sel in s.values() for r in sel.values())
    if synthetic:
        L += ["> **SYNTHETIC INPUT**: these files were written by validation/synth.py with made-up numbers "
              "(pipeline test). Nothing below is a simulation result or an experiment.", ""]
    return L


def _orthogonal_section(sel, r, out_dir, opts, tag=None):
    """Analysis, Markdown lines, numbers and figures of the orthogonal runs ``sel`` at resolution r."""
    res = vo.analyse(sel, opts)
    figs = vo.make_figures(res, out_dir, "von_mises_Pa", _fig_tag(r, tag))
    S = [res["comparison"], "", cclib.md_table(vo.MODEL_HEADER, vo.model_rows(res)), "",
         "rake standoff: median over 2 dx bins along the rake face of the nearest workpiece particle's "
         "distance from the SPH.NO.F tool's outer particle layer at the last frame (1 dx = touching "
         "particle lattices; the FE tool is placed as the SPH.NO.F tool). corner dy: vertical "
         "displacement of the workpiece's bottom-left corner from the first to the last frame.", ""]
    cc = vo.crosscheck_rows(res)
    if cc:
        S += ["Cross-check with the driver's own summary numbers (its window and chip definitions may "
              "differ from these):", "", cclib.md_table(("model", "quantity", "driver", "validation",
                                                         "rel. diff"), cc), ""]
    return res, S, _per_model(res, "Fc", _ortho_model_numbers), figs


def _rotational_section(sel, r, out_dir, tag=None):
    """Analysis, Markdown lines, numbers and figures of the rotational runs ``sel`` at resolution r."""
    res = vr.analyse(sel)
    figs = vr.make_figures(res, out_dir, _fig_tag(r, tag))
    S = [cclib.md_table(vr.MODEL_HEADER, vr.model_rows(res)), "",
         "Fx is the x-component of the force on the tool; it is negative while the tool resists the +x "
         "motion of its tip, so -Fx is plotted and fitted (column 'Fx sign used').", ""]
    return res, S, _per_model(res, "peak", _rot_model_numbers), figs


def _fig_tag(r, tag):
    """The figure-name suffix of resolution r and set-up tag (None: the scene has one group): _r10, _r10_paper."""
    return "_r%s" % r + ("_" + tag if tag else "")


def _group_title(g):
    """'Orthogonal, set-up default' for a group (scene, set-up tag)."""
    return "%s, set-up %s" % (g[0].capitalize(), g[1])


def _analyse_all(found, out_dir, opts, command):
    """Every group (scene, set-up) and resolution analysed: (section lines, summary {(scene, tag, res):
    {check id: check} or None when not analysed}, numbers {(scene, tag, res, label): {quantity: value}},
    problems). ``command``: the report's command, named on every figure."""
    sections, summary, numbers, problems = [], {}, {}, []
    several = {g[0] for g in found if sum(1 for h in found if h[0] == g[0]) > 1}
    for g in found:
        s, tag = g
        ftag = tag if s in several else None
        for r in sorted(found[g]):
            sel = found[g][r]
            title = "## %s cut, resolution %s, set-up %s" % (s.capitalize(), r, tag)
            bad = _status_problem(sel)
            if bad:
                sections += [title, "", "**Not analysed: run(s) did not complete** -- " +
                             "; ".join("%s: %s" % b for b in bad), "",
                             "The claims of this scene are NOT CHECKED at this resolution.", ""]
                summary[(s, tag, r)] = None
                problems += ["%s %s r%s: %s status %s" % (s, tag, r, b[0], b[1]) for b in bad]
                continue
            figures.COMMAND = "%s   [%s, resolution %s, set-up %s]" % (command, s, r, tag)
            try:
                if s == "orthogonal":
                    res, S, nums, figs = _orthogonal_section(sel, r, out_dir, opts, ftag)
                else:
                    res, S, nums, figs = _rotational_section(sel, r, out_dir, ftag)
            finally:
                figures.COMMAND = None
            numbers.update({(s, tag, r, lab): d for lab, d in nums.items()})
            S = [title, "", "Set-up: %s." % setup_title(tag), ""] + S + _claim_lines_md(res["claims"]) + [""]
            if res["problems"]:
                S += ["Problems: " + "; ".join(res["problems"]), ""]
            problems += ["%s %s r%s: %s" % (s, tag, r, p) for p in res["problems"]]
            for f in figs:
                S += ["![%s](%s)" % (os.path.basename(f), os.path.relpath(f, out_dir)), "",
                      "*%s* -- made by the command at the top of this report (also printed at the figure's "
                      "bottom edge)." % os.path.basename(f), ""]
            summary[(s, tag, r)] = _flatten(res["claims"])
            sections += S
    return sections, summary, numbers, problems


def _summary_lines(summary, missing=()):
    """The claims x (scene, set-up, resolution) table; a column whose runs did not complete reads 'not
    analysed', one without runs (``missing``, --allow-missing) 'not run', in the rows of its scene's claims."""
    cols = sorted(summary, key=lambda x: (x[0], x[1], x[2]))
    ids = []
    for d in summary.values():
        for i in (d or {}):
            if i not in ids:
                ids.append(i)
    of_scene = {}
    for c, d in summary.items():
        of_scene.setdefault(c[0], set()).update(d or {})
    hdr = ["check"] + ["%s r%s %s" % (c[0], c[2], c[1]) for c in cols]
    rows = []
    for i in ids:
        row = [i + " " + next(d[i].text for d in summary.values() if d and i in d)]
        for sr in cols:
            d = summary[sr]
            if d is None:
                row.append(("not run" if sr in missing else "not analysed") if i in of_scene.get(sr[0], ()) else "-")
            else:
                row.append(d[i].verdict if i in d else "-")
        rows.append(row)
    count = ["claims " + " / ".join(pipeline.VERDICTS)]
    for sr in cols:
        d = summary[sr]
        if d is None:
            count.append("-")
            continue
        n = pipeline.verdict_counts([c for i, c in d.items() if i.startswith("claim")])["claims"]
        count.append(" / ".join(str(n[v]) for v in pipeline.VERDICTS))
    rows.append(count)
    tags = sorted({c[1] for c in cols})
    return ["## Summary: does each claim reproduce, and does it hold as the particles get finer?", "",
            "Columns: scene, resolution, set-up (%s)." % "; ".join("**%s** = %s" % (t, setup_title(t)) for t in tags),
            "", cclib.md_table(hdr, rows), "",
            "A claim PASSes only if every part PASSes; a part of claim 2 or 4 is NOT RESOLVED where its outcome flips "
            "inside the 95 % intervals (Definitions, *Significance*) and NOT STEADY where it uses a window mean whose "
            "window is not shown steady (docs/numerics.md §5.5); a claim with a FAIL part FAILs, else one with a NOT "
            "STEADY part is NOT STEADY, else one with a NOT RESOLVED part is NOT RESOLVED. Each part's numbers and "
            "intervals are in the per-resolution sections below.",
            ""]


def _numbers_lines(found, numbers):
    """Per group (scene, set-up), the quantities x models x resolutions table."""
    L = []
    for g in found:
        s, tag = g
        labs = []
        for (ss, tt, r, lab) in numbers:
            if (ss, tt) == g and lab not in labs:
                labs.append(lab)
        labs.sort(key=lambda x: (not x.startswith("SPH"), x))
        rs = sorted(found[g])
        qs = []
        for lab in labs:
            for r in rs:
                for q in numbers.get((s, tag, r, lab), {}):
                    if q not in qs:
                        qs.append(q)
        if not qs:
            continue
        trows = []
        for q in qs:
            for lab in labs:
                trows.append([q, lab] + [_cell(numbers.get((s, tag, r, lab), {}).get(q)) for r in rs])
        L += ["### %s: numbers per resolution" % _group_title(g), "",
              cclib.md_table(["quantity", "model"] + ["r%s" % r for r in rs], trows), ""]
    return L


# The quantities of the set-up comparison table (keys of _ortho_model_numbers)
SETUP_QUANTITIES = ("Fc, driver: mean +- 95 % CI [N]", "Ff, driver: mean +- 95 % CI [N]", "chip thickness, driver [mm]",
                    "chip thickness [mm]",
                    "depth-of-cut error, driver [% of feed]", "rake stand-off, driver [dx]")


def _setups_lines(found, numbers):
    """Orthogonal: per resolution, the models' forces, chip, swing and stand-off side by side per set-up
    (only when more than one orthogonal set-up is in the report)."""
    tags = [g[1] for g in found if g[0] == "orthogonal"]
    if len(tags) < 2:
        return []
    rs = sorted({r for g in found if g[0] == "orthogonal" for r in found[g]})
    L = ["## Set-ups side by side (orthogonal)", "",
         "; ".join("**%s** = %s" % (t, setup_title(t)) for t in tags) + ". Swing = `depth_of_cut_error_m` "
         "(mean vertical displacement of the uncut surface 1.5-2.5 f ahead of the tip over the steady window, "
         "positive = the workpiece rose into the tool), stand-off = `rake_standoff_m` (median chip-rake gap, 1 dx = "
         "touching lattices); both are the driver's root attributes, as are the forces and the driver's chip "
         "thickness (`chip_thickness_m`, the definition of README *Chip metrics* and of EQUIVALENT_CF.md); 'chip "
         "thickness [mm]' is this report's own measurement (Definitions). CI: the driver's block-averaged 95 % "
         "interval (README, *Significance*; '(no CI)' where the window holds fewer than 4 blocks: the claims then use "
         "the fallback of *Definitions*).", ""]
    for r in rs:
        labs = []
        for (ss, tt, rr, lab) in numbers:
            if ss == "orthogonal" and rr == r and lab not in labs:
                labs.append(lab)
        labs.sort(key=lambda x: (not x.startswith("SPH"), x))
        rows = []
        for lab in labs:
            for q in SETUP_QUANTITIES:
                rows.append([lab, q] + [_cell(numbers.get(("orthogonal", t, r, lab), {}).get(q)) for t in tags])
        L += ["**Resolution %s**" % r, "", cclib.md_table(["model", "quantity"] + tags, rows), ""]
    return L


def _equivalent_cf_lines(path):
    """The equivalent-CF tables of validation/equivalent_cf.py's Markdown report ``path`` (its own command and
    runs are named in its first lines), headings moved one level down."""
    if not path:
        return []
    with open(path) as fh:
        text = fh.read().splitlines()
    head = [x for x in text[:6] if x.startswith("Generated by")]
    first = next((i for i, x in enumerate(text) if x.startswith("## ")), len(text))
    body = [("#" + x) if x.startswith("#") else x for x in text[first:]]
    rel = os.path.relpath(path, pipeline.PROJECT_ROOT)
    return (["## Equivalent friction coefficient of SPH.NO.F (from %s)" % rel, "",
             "Copied from `%s` (not recomputed by this report). %s" % (rel, " ".join(head)), ""] + body + [""])


def _reference_lines(opts):
    """The experiment (or why there is none) and the analytical Merchant / Lee-Shaffer band of the reference."""
    exp, exp_value, why = refdata.experiment_reference(opts["table"], opts.get("experiment"))
    L = ["## Reference data", ""]
    if exp is None and exp_value is None:
        L += ["- Experimental forces (Madaj & Piska 2013, 800 m/min, f 0.4 mm, b 4 mm): **not available** -- %s." % why,
              "- The orthogonal forces are therefore compared with the **analytical Merchant / Lee-Shaffer band** "
              "(0.9-1.4 x Merchant Fc; analytical, NOT experimental). Supply a digitised curve with "
              "`--experiment-csv FILE` to compare with the experiment.", ""]
    else:
        L += ["- Experiment: %s." % why, ""]
    band_rows = []
    for mu in (0.0, 0.17):
        b = cutlib.analytical_band(refdata.REF["sigma_y_Pa"], refdata.REF["width_m"], refdata.REF["feed_m"],
                                   refdata.REF["rake_deg"], mu)
        for name in ("merchant", "lee_shaffer"):
            m = b[name]
            band_rows.append((name.replace("_", "-").title(), "%g" % mu, "%.2f" % m["phi_deg"], "%.0f" % m["Fc_N"],
                              "%.0f" % m["Ff_N"], "%.3f" % (m["chip_thickness_m"] * 1e3),
                              "%.0f-%.0f" % b["Fc_plausible"]))
    L += [cclib.md_table(("model", "CF", "shear angle [deg]", "Fc [N]", "Ff [N]", "chip t [mm]",
                          "plausibility band Fc [N]"), band_rows), "",
          "(analytical, not experimental; sigma_y 440 MPa, b 4 mm, f 0.4 mm, rake 17.5 deg). "
          "SPH.NO.F imposes no friction coefficient, so its band is the CF = 0 ... 0.17 envelope.", ""]
    return L


def _definition_lines():
    """How windows, fits, chips and thresholds are defined (the numbers come from cutlib)."""
    return ["## Definitions", "",
            "- Steady window: default [%g, %g] ms (the driver's window of its default run), start raised to the entry "
            "time %g f / Vc (chip formed), clipped to the run; a run too short for it uses its last half (flagged "
            "*fallback*: transient not excluded). Its stationarity: the slope of Fc and Ff over it with a 95 %% "
            "interval, `steady` yes / no / n/a (docs/numerics.md §5.5)."
            % (cutlib.DEFAULT_WINDOW_S[0] * 1e3, cutlib.DEFAULT_WINDOW_S[1] * 1e3, cutlib.ENTRY_FEEDS),
            "- Claim 2 compares the steady-window mean of the raw Fc; the averaged curve of Fig. 6 is the "
            "least-squares saturating exponential F(t) = F_inf (1 - exp(-(t - t0)/tau)) (rise from entry to a plateau; F_inf = "
            "steady averaged force, tau = chip-formation time), printed next to it.",
            "- Rotational: quadratic least-squares fit of Fx over each run's engagement (|Fx| > %g %% of its max); "
            "peak = vertex. Claim 4 parts compare the fitted curves over the common engagement window (halves, first quarter)."
            % (cutlib.ENGAGE_FRAC * 100),
            "- Chip (Fig. 5): workpiece particles more than %g dx above the original surface (median column top of the "
            "first frame); length = extent along the principal axis + dx; thickness = median cross-axis extent in "
            "%g dx bins + dx." % (cutlib.CHIP_RISE_DX, cutlib.CHIP_BIN_DX),
            "- Thresholds: approximately equal / agree / close = within %g %%; same time = within %g %% of the "
            "engagement; earlier = by more than %g %% of the engagement; orderings strict; claim 3 = median chip speed "
            "along the cutting direction in (0, Vc] (plausibility, the paper gives no numbers)."
            % (cutlib.APPROX_EQUAL_REL * 100, cutlib.SAME_TIME_FRAC * 100, cutlib.EARLIER_MIN_FRAC * 100),
            "- *Significance* (claims 2 and 4; docs/numerics.md §5.4): every mean carries a 95 %% interval and each "
            "comparison is three-way. 'A > B (+ margin)': d = A - B with half-width h = sqrt(h_A^2 + h_B^2) "
            "(independent runs); PASS if d - h > margin, FAIL if d + h <= margin, else NOT RESOLVED. 'A ~ B within "
            "tol': PASS if |d| + h <= tol x ref, FAIL if max(|d| - h, 0) > tol x ref, else NOT RESOLVED (ref at its "
            "value). 'Inside the band': PASS if the whole interval is inside, FAIL if wholly outside, else NOT "
            "RESOLVED. No interval: NOT RESOLVED. Orthogonal means: the driver's block averaging (blocks of "
            "ceil(5 tau_int) samples, recomputed over this report's window; the cross-check tables show it equals "
            "the driver's `Fc_ci95_N`), and where that has fewer than %d blocks the **fallback** 1.96 s / "
            "sqrt(max(n_b, 1)) (s the samples' standard deviation, n_b whole blocks: each block counts as one "
            "independent sample), named FALLBACK in the verdict's detail. Rotational: the means of a fitted curve "
            "over the halves / first quarter and the fitted peak times get intervals from the fit's own "
            "residuals, with the correlation counted (tau_int of the residuals x %g, whole correlation times as "
            "independent samples; peak times by the delta method, which counts the noise of the samples, not "
            "the choice of a quadratic). Claims 1 and 3 (one frame's chip shape and speed) have no interval and "
            "stay PASS / FAIL." % (cutlib.CI_MIN_BLOCKS, cutlib.FIT_TAU_SAFETY), ""]


def _runs_lines(found, rcs):
    """Every run: resolution, spacing, steps, wall time, density bound seen, status, command; driver exit codes."""
    rows = []
    for g in found:
        s, tag = g
        for r in sorted(found[g]):
            for run in _ordered_runs(found[g][r]):
                rows.append((s, tag, run.label, run.resolution, "%.4g" % (run.dx * 1e3),
                             cclib.num(run.attr("h_m"), scale=1e3), cclib.num(run.attr("dt_s"), scale=1e9), run.attr("n_particles", "?"),
                             run.attr("n_steps", "?"), cclib.num(run.attr("wall_s")),
                             cclib.num(run.attr("particle_steps_per_s")), cclib.num(run.attr("rho_ratio_min_seen")),
                             run.status, "`%s`" % run.attr("command_line", "?")))
    L = ["## Runs", "",
         cclib.md_table(("scene", "set-up", "model", "res", "dx [mm]", "h [mm]", "dt [ns]", "particles", "steps", "wall [s]",
                         "particle-steps/s", "min rho/rho0", "status", "command"), rows), "",
         "min rho/rho0: the smallest workpiece density ratio the driver's health checks saw (every 10 steps; "
         "'?' for files written before the attribute existed). The driver stops a run below --rho-ratio-min "
         "(default 0.9); a run whose command sets another bound says so in its command.", "",
         "Wall times depend on the machine's load while the runs ran (see the findings): compare them between "
         "models only loosely; particle-steps/s of an idle machine are several times higher.", ""]
    for (s, tag, r), rc in sorted(rcs.items()):
        if rc:
            L.append("- driver exit status %d for %s (set-up %s) at resolution %d" % (rc, s, tag, r))
    return L


def _differences_lines(found):
    """How the tool models differ, and per scene and resolution the file attributes that differ."""
    L = ["## Parameters that differ between the models", "",
         "How the tool models differ (the point of the comparison; the same at every resolution):", "",
         cclib.md_table(("aspect", "SPH.NO.F", "FE tool (CF = 0, 0.17)"), MODEL_DIFFERENCES), "",
         "Set-up attributes of the run files whose values differ between the models (all others are equal):", ""]
    for g in found:
        for r in sorted(found[g]):
            runs = _ordered_runs(found[g][r])
            diff = h5io.differing_attrs(runs)
            L.append("**%s, resolution %s**" % (_group_title(g), r))
            L.append("")
            if diff:
                L.append(cclib.md_table(["attribute"] + [x.label for x in runs],
                                        [[k] + [str(v) for v in vals] for k, vals in sorted(diff.items())]))
            else:
                L.append("none besides the tool")
            L.append("")
    return L


NOT_COVERED = ["## Not covered", "",
               "- Experimental Fc/Ff: not available offline; no number is invented. The comparison basis is stated "
               "above.",
               "- The FE tool mesh is not in the output contract; Fig. 5 draws the SPH.NO.F tool's particles at the "
               "same time in light grey in the FE panels (same profile and prescribed motion).",
               "- Fig. 7 has no numbers in the paper: claim 3 is a plausibility check of the figure.",
               "- Claims 1 and 3 (chip shape and chip speed at one frame) carry no interval: their verdicts are "
               "bare comparisons. The intervals of claims 2 and 4 count the sampling noise of each run, not the "
               "discretisation error (the resolution columns show that).", ""]


def build_report(a, found, rcs, out_dir, opts):
    """Analyse every run of ``found`` ({(scene, set-up tag): {resolution: {key: Run}}}) and write out_dir/REPORT.md with its
    figures; return (path, failed [((scene, set-up tag, res), claim id or "not run")], problems)."""
    sections, summary, numbers, all_problems = _analyse_all(found, out_dir, opts, pipeline.command_line())
    missing = getattr(a, "missing", [])
    for k in missing:
        summary[k] = None  # 'not run' in the summary table
    L = _header_lines(found) + _summary_lines(summary, missing) + _setups_lines(found, numbers)
    L += _equivalent_cf_lines(a.equivalent_cf) + _numbers_lines(found, numbers)
    L += _reference_lines(opts) + _definition_lines() + _runs_lines(found, rcs) + _differences_lines(found)
    L += sections
    if a.findings and os.path.isfile(a.findings):
        with open(a.findings) as fh:
            L += [fh.read().rstrip(), ""]
    L += NOT_COVERED
    if missing:
        L += ["- Not run (no run files; `--allow-missing`): " +
              ", ".join("%s resolution %s, set-up %s" % (sc, r, tag) for sc, tag, r in sorted(missing)) + ".", ""]
    path = os.path.join(out_dir, "REPORT.md")
    with open(path, "w") as fh:
        fh.write("\n".join(L))
    failed = [(sr, i) for sr, d in summary.items() for i, c in (d or {}).items()
              if i.startswith("claim") and c.verdict != cutlib.PASS]
    failed += [(sr, "not run" if sr in missing else "not analysed (a run did not complete)")
               for sr, d in summary.items() if d is None]
    return path, failed, all_problems


def main(argv=None):
    ap = cclib.arg_parser(__doc__)
    ap.add_argument("--resolutions", default="10", help="comma list, e.g. 6,10 (default 10)")
    ap.add_argument("--rot-resolutions", help="rotational resolutions if not --resolutions, e.g. 4,5")
    ap.add_argument("--scenes", default="orthogonal,rotational")
    ap.add_argument("--setup", default="default", help="which set-ups (SETUPS): default, paper, both, or a comma "
                    "list (default: default). Each set-up's runs are classified by their root attributes")
    ap.add_argument("--allow-missing", action="store_true", help="report a (scene, set-up, resolution) without runs "
                    "as 'not run' (and exit 1 with --strict) instead of refusing (exit 2)")
    ap.add_argument("--equivalent-cf", metavar="MD", help="validation/equivalent_cf.py's Markdown report whose "
                    "tables the report copies (e.g. validation/report/EQUIVALENT_CF.md); not recomputed")
    ap.add_argument("--findings", help="Markdown file with the engineer's reading of the numbers, appended to the "
                    "report before 'Not covered' (e.g. validation/report/findings.md)")
    ap.add_argument("--from", dest="from_dir", metavar="DIR", help="classify existing *.h5 under DIR")
    ap.add_argument("--driver", default=pipeline.DEFAULT_DRIVER)
    ap.add_argument("--runs-dir", default=os.path.join(pipeline.PROJECT_ROOT, "runs"))
    ap.add_argument("--t-end-ms", type=float, default=0.3, help="orthogonal simulated time (default 0.3, the driver's)")
    ap.add_argument("--rot-t-end-ms", type=float, help="rotational simulated time (default: the driver's, the whole "
                    "engagement)")
    ap.add_argument("--length-mm", type=float, help="orthogonal workpiece length L for the driver (default: the "
                    "driver's; 0.2 ms needs L >= tool travel + 5 h, e.g. 3.2 mm at resolution >= 6)")
    ap.add_argument("--rot-rho-ratio-min", type=float, help="rotational runs only: the driver's --rho-ratio-min "
                    "(health-check lower density bound; default: the driver's 0.9). Same for all three models.")
    ap.add_argument("--frames", type=int, default=41)
    ap.add_argument("--threads", type=int)
    ap.add_argument("--jobs", type=int, default=1, help="driver jobs at a time (GNU parallel when > 1; default 1)")
    ap.add_argument("--cf", default="0,0.17")
    ap.add_argument("--experiment-csv")
    ap.add_argument("--experiment-source")
    ap.add_argument("--reference-table", default=refdata.DEFAULT_TABLE)
    ap.add_argument("--out", default=DEFAULT_OUT, help="report directory (default validation/report)")
    ap.add_argument("--strict", action="store_true")
    a = ap.parse_args(argv)
    try:
        res = [int(float(x)) for x in pipeline.parse_float_list(a.resolutions, "--resolutions")]
        rot_res = ([int(float(x)) for x in pipeline.parse_float_list(a.rot_resolutions, "--rot-resolutions")]
                   if a.rot_resolutions else res)
        scenes = [s.strip() for s in a.scenes.split(",") if s.strip()]
        bad = [s for s in scenes if s not in ("orthogonal", "rotational")]
        if bad or not scenes:
            raise BadInput("--scenes: unknown %s" % ", ".join(bad or ["(empty)"]))
        opts = {"window_s": cutlib.DEFAULT_WINDOW_S, "entry_feeds": cutlib.ENTRY_FEEDS,
                "snapshot_times_s": vo.SNAPSHOT_TIMES_S, "table": refdata.load_table(a.reference_table)}
        if a.experiment_csv:
            opts["experiment"] = refdata.load_experiment_csv(a.experiment_csv, a.experiment_source)
        setups = parse_setups(a.setup)
        if a.equivalent_cf and not os.path.isfile(a.equivalent_cf):
            raise BadInput("--equivalent-cf: no such file: %s" % a.equivalent_cf)
        per_scene = {"orthogonal": res, "rotational": rot_res}
        found, rcs = collect(a, per_scene, scenes, setups)
        missing = ["%s r%d (set-up %s)" % (g[0], r, g[1]) for g in found for r in per_scene[g[0]] if r not in found[g]]
        if missing and a.allow_missing:
            a.missing = [(g[0], g[1], r) for g in found for r in per_scene[g[0]] if r not in found[g]]
        elif missing:
            raise BadInput("no runs for: %s" % ", ".join(missing))
        os.makedirs(a.out, exist_ok=True)
        path, failed, problems = build_report(a, found, rcs, a.out, opts)
    except (BadInput, h5io.ContractError, refdata.ReferenceError, ValueError) as e:
        sys.stderr.write("error: %s\n" % e)
        return EXIT_BAD_INPUT
    print("wrote", path)
    for (s, tag, r), i in failed:
        print("  %s at %s resolution %s, set-up %s: not PASS" % (i, s, r, tag))
    if a.strict and (failed or problems):
        return EXIT_CHECK_FAILED
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
