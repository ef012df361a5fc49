#!/usr/bin/python3
"""Speed-accuracy resolution sweep of cutcompare (issue 9, items 4-6), on the study runner (issue 19).

The jobs are the study bench/study/examples/resolution.toml (scene x tool model x resolution, one thread
each), narrowed by --scenes/--models/--resolutions; they run through the study runner's job wrapper and
engines (GNU parallel here, or --slurm FILE for a Slurm array over the same job lines). This script adds
the analysis: the table, the converged values (Richardson) and the Pareto figure:

    nice -n 19 /usr/bin/python3 bench/study/sweep.py --driver build/drivers/cutcompare --jobs 2

Every job is one driver invocation with its own directory <out>/<scene>/<model>/rNNN/ (job.json, run.h5,
driver.log, segments.json, result.json: bench/study/study.py). Resumable as every study: a job with a final
outcome (completed, refused with exit 2, or stopped by a health check with exit 3) is skipped unless --force;
an interrupted job (deadline, Ctrl-C, SIGTERM) continues from the driver's restart file (--restart,
bit-identical continuation); anything else is run again from the start.

Peak memory is the driver process's maximum resident set size (the kernel's rusage of the driver, as
`/usr/bin/time -f %M` reports it) [KiB], the largest over the segments of a restarted job.
"""
import argparse
import contextlib
import csv
import datetime as dt
import math
import os
import shlex
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
import study as runner  # noqa: E402  (it puts validation/ on sys.path for cclib)
import cclib  # noqa: E402
import studylib  # noqa: E402
import sweeplib as sl  # noqa: E402

STUDY_FILE = os.path.join(HERE, "examples", "resolution.toml")
DEFAULT_RESOLUTIONS = (5, 7, 10, 14, 20, 28, 40)
SCENES = ("orthogonal", "rotational")
# model id -> (driver arguments, label)
MODELS = {
    "sph": (["--tool", "sph"], "SPH.NO.F"),
    "fem0": (["--tool", "fem", "--cf", "0"], "FE CF=0"),
    "fem0.17": (["--tool", "fem", "--cf", "0.17"], "FE CF=0.17"),
}
DEFAULT_MODELS = ("sph", "fem0", "fem0.17")

# One problem per scene: the same settings at every resolution, so that the sequence converges to one value.
#  orthogonal: the driver's default problem (0.3 ms cut, the tool travels 4.0 mm, on the default 5.3 mm
#    workpiece; steady window 0.15-0.3 ms, issue 32: the default SPH.NO.F force rises until about 0.15 ms, so
#    the earlier 0.2 ms cut on 3.3 mm, window 0.1-0.2 ms, was not steady for it). Below resolution 10 the
#    long piece is not a neutral choice: only the right end is clamped, the piece bends like a cantilever (a
#    trial at 4 mm, resolution 5, SPH.NO.F, left the neighbour grid at 0.184 ms with its free corner 0.72 mm
#    down), so the orthogonal sequence is run from 10 on (`--resolutions 10,14,20`, docs/speed-accuracy.md).
#  rotational: the driver's default covers the engagement plus 3 dx of arc before and after, so its length
#    depends on dx; a fixed 0.214 ms covers the whole engagement (0.2014 ms) plus the lead-in and lead-out at
#    every resolution >= 5 (0.2135 ms at resolution 5). The steady window (middle half of the engagement) is
#    the driver's and is the same arc at every resolution.
#    Density health bound 0.5 instead of the default 0.9 (the validation report's setting): with 0.9 most
#    rotational runs stop at 4-47 us, at an under-resolved sliver at the entering tip whose density ratio
#    dips to 0.82-0.89 and recovers (validation/report/findings.md, finding 7); the bound decides only when
#    a run stops, not its forces.
SCENE_ARGS = {  # as in the study file's [[set]] blocks (checked by the tests)
    "orthogonal": ["--t-end-ms", "0.3"],
    "rotational": ["--t-end-ms", "0.214", "--rho-ratio-min", "0.5"],
}
COMMON_ARGS = ["--threads", "1", "--frames", "1", "--quiet"]  # the study file's [base]
# Rough single-core cost at resolution 5 [s], used only to order jobs and to estimate what was not run
# while the sweep directory holds no result of the scene (cost ~ resolution^3: N ~ dx^-2, steps ~ dx^-1).
# From resolution-10 jobs of FE CF 0.17 on the 2-core machine (2026-12-23, commit 727c91b, one thread):
# orthogonal 38.5 s, rotational 222 s, divided by 2^3. Orthogonal since the problem is 0.3 ms on 5.3 mm: the
# r10 FE CF 0.17 job of the 2026-12-24 sweep (commit b9f1cf5) took 90.7 s of CPU, divided by 2^3. (The 2026-12-15 values, 20 and 150 s, were of
# slower builds: they put the rotational r20 job at 9 600 s against the 1 424 s it took on 2026-12-22.)
CALIBRATION_R5_S = {"orthogonal": 11.3, "rotational": 27.8}
ENV_DEADLINE = runner.ENV_DEADLINE
ENV_FORCE = runner.ENV_FORCE
read_json, write_json = runner.read_json, runner.write_json
TABLE_BEGIN = "<!-- BEGIN sweep table (generated) -->"
TABLE_END = "<!-- END sweep table (generated) -->"


# ------------------------------------------------------------------------------------------------ planning
def model_cf(model):
    args = MODELS[model][0]
    return float(args[args.index("--cf") + 1]) if "--cf" in args else None


def model_of(options):
    return "sph" if options.get("tool") == "sph" else "fem%g" % float(options["cf"])


def sweep_study(scenes, models, resolutions):
    """The study file with its grid narrowed to the given scenes, models and resolutions."""
    st = studylib.load_study(STUDY_FILE)
    grids = []
    for block in st["grids"]:
        block = dict(block, scene=list(scenes), resolution=list(resolutions))
        if block["tool"] == ["sph"]:
            if "sph" not in models:
                continue
        else:
            block["cf"] = [v for v in block["cf"] if "fem%g" % v in models]  # the file's values (0, not 0.0)
            if not block["cf"]:
                continue
        grids.append(block)
    st["grids"] = grids
    return st


def plan(out, driver, scenes, models, resolutions):
    """The study's jobs (bench/study/study.py plan) with the sweep's fields: scene, model, label, cf, resolution."""
    jobs = runner.plan(sweep_study(scenes, models, resolutions), out, driver)
    for j in jobs:
        o = j["options"]
        m = model_of(o)
        j.update(scene=o["scene"], model=m, label=MODELS[m][1], cf=model_cf(m), resolution=int(o["resolution"]))
    order = {(s, m, r): i for i, (s, m, r) in enumerate((s, m, r) for s in scenes for m in models for r in resolutions)}
    return sorted(jobs, key=lambda j: order[(j["scene"], j["model"], j["resolution"])])


def flat(result):
    """A result.json (runner or pre-runner sweep) as one flat dict of the run's attributes and the job's
    bookkeeping, or None."""
    r = runner.normalise(result)
    if r is None:
        return None
    out = dict(r["attrs"])
    for k in ("rc", "final", "segments", "max_rss_kib", "elapsed_s", "cpu_s", "driver_sha256", "args", "options",
              "restart_refused"):
        if k in r:
            out[k] = r[k]
    out["status"] = r.get("status", out.get("status"))
    opts = r.get("options") or studylib.args_options(r.get("args", []))
    try:
        out.update(scene=opts["scene"], model=model_of(opts), resolution=int(opts["resolution"]))
    except (KeyError, ValueError):
        return None
    return out


def results_of(jobs):
    """{job dir: flat result} for the results produced for each job's options."""
    out = {}
    for j in jobs:
        r = read_json(os.path.join(j["dir"], "result.json"))
        out[j["dir"]] = flat(r) if runner.same_job(r, j) else None
    return out


def cost_exponent(results, scene, model):
    """Measured k of wall ~ resolution^k from the completed runs of (scene, model) at >= 3 resolutions >= 10
    (coarser runs are dominated by fixed costs), else None."""
    pts = [(r["resolution"], r["wall_s"]) for r in results
           if r and r.get("rc") == 0 and r.get("wall_s") and r["scene"] == scene and r["model"] == model
           and r["resolution"] >= 10]
    if len(pts) < 3:
        return None
    return sl.fit_power_law([p[0] for p in pts], [p[1] for p in pts])[1]


def estimate_cost_s(job, results):
    """Single-core wall time estimate [s] from the finest completed run of the same scene (same model
    preferred), scaled by resolution^k (k measured where possible, else 3); else the calibration constant."""
    same = [r for r in results if r and r.get("rc") == 0 and r.get("wall_s") and r["scene"] == job["scene"]]
    pref = [r for r in same if r["model"] == job["model"]] or same
    if pref:
        r = min(pref, key=lambda r: abs(math.log(r["resolution"] / job["resolution"])))
        k = cost_exponent(results, r["scene"], r["model"]) or 3.0
        return sl.power_law_cost(job["resolution"], r["resolution"], r["wall_s"], max(k, 3.0))
    return sl.power_law_cost(job["resolution"], 5, CALIBRATION_R5_S[job["scene"]])


USABLE = ("completed", "stopped after the window (exit 3)")  # outcomes whose window means are used


def stopped_after_window(r):
    """True for a run stopped by a health check (exit 3) after the end of its steady window: the driver's
    status names the time of the failed check ("... failed at step N (t = T s) ...")."""
    t = studylib.stop_time_s(r.get("status", ""))
    end = r.get("steady_window_end_s")
    return t is not None and end is not None and r.get("Fc_mean_N") is not None and t > float(end)


job_state = runner.job_state
run_job = runner.run_job


@contextlib.contextmanager
def lock(out):
    """study.run_lock(out): one run per sweep directory at a time; a refusal ends sweep.py with its message."""
    with contextlib.ExitStack() as stack:
        try:
            stack.enter_context(runner.run_lock(out))
        except runner.BadInput as e:
            raise SystemExit("sweep: %s" % e)
        yield


def write_job_files(jobs, out):
    return runner.write_job_files(jobs, out)


def write_job_list(jobs, path):
    return runner.write_job_list(jobs, path)


def order_jobs(jobs, results_by_dir, how):
    """grid: scene, model, resolution as planned; cost: cheapest first; scene: the scenes in the order given,
    cheapest first within each (so that one scene's sequences are complete before the next scene starts)."""
    if how == "grid":
        return list(jobs)
    known = [r for r in results_by_dir.values() if r]
    scene_rank = {s: i for i, s in enumerate(dict.fromkeys(j["scene"] for j in jobs))}
    if how == "scene":
        return sorted(jobs, key=lambda j: (scene_rank[j["scene"]], estimate_cost_s(j, known), j["model"]))
    return sorted(jobs, key=lambda j: (estimate_cost_s(j, known), j["scene"], j["model"]))


def write_slurm(path, jobs, jobs_file, out):
    known = [r for r in results_of(jobs).values() if r]
    est = max(estimate_cost_s(j, known) for j in jobs)
    # time limit [min]: 3 x the largest single-core estimate on the development machine (one limit for every
    # task of the array; split the job list by resolution to ask for less)
    runner.write_slurm(path, jobs, jobs_file, out, "resolution-sweep", max(10, int(math.ceil(3.0 * est / 60.0))))


# ------------------------------------------------------------------------------------------------ report
def fmt(v, spec="%.4g", none=""):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return none
    return spec % v


def analyse(jobs):
    """Per job rows and per (scene, model) summaries."""
    rows = []
    results = []
    by_dir = results_of(jobs)
    for j in jobs:
        results.append(by_dir[j["dir"]])
    known = [r for r in results if r]
    for j, r in zip(jobs, results):
        row = {"scene": j["scene"], "model": j["model"], "label": j["label"], "resolution": j["resolution"],
               "dx_um": None, "outcome": "not run", "reason": "", "n_particles": None, "n_steps": None,
               "wall_s": None, "cpu_s": None, "Mpsps": None, "max_rss_mib": None, "Fc_N": None, "Ff_N": None,
               "chip_mm": None, "steady": None, "est_wall_s": None, "err_Fc": None, "dir": j["dir"]}
        if r is None:
            row["est_wall_s"] = estimate_cost_s(j, known)
            if os.path.exists(os.path.join(j["dir"], "run.restart")):
                row["outcome"], row["reason"] = "interrupted", "resumable from its restart file"
        else:
            row["n_particles"] = r.get("n_particles")
            row["n_steps"] = r.get("n_steps")
            row["dx_um"] = r["dx_m"] * 1e6 if r.get("dx_m") else None
            row["max_rss_mib"] = r["max_rss_kib"] / 1024.0 if r.get("max_rss_kib") else None
            row["driver_sha256"] = r.get("driver_sha256")
            row["version"] = r.get("cutcompare_version")
            status = str(r.get("status", ""))
            completed = r["rc"] == 0 and status == "completed"
            # a run stopped after its steady window: every health check up to the window's end passed, so
            # the window's means are those of a healthy run; they are used, and the row says where it stopped
            after_window = r["rc"] == 3 and stopped_after_window(r)
            if completed or after_window:
                row["outcome"] = "completed" if completed else "stopped after the window (exit 3)"
                row["reason"] = "" if completed else status
                row["wall_s"] = r.get("wall_s")
                row["cpu_s"] = r.get("cpu_s")
                psps = r.get("particle_steps_per_s")
                row["Mpsps"] = psps / 1e6 if psps else None
                row["Fc_N"], row["Ff_N"] = r.get("Fc_mean_N"), r.get("Ff_mean_N")
                row["steady"] = r.get("steady")  # is the window mean a steady value (docs/numerics.md §5.5)
                if completed:  # chip metrics come from the final state
                    row["chip_mm"] = r["chip_thickness_m"] * 1e3 if r.get("chip_thickness_m") else None
            elif r["rc"] == 3:
                row["outcome"], row["reason"] = "failed (exit 3)", status
                row["wall_s"] = r.get("wall_s")
            elif r["rc"] == 2:
                row["outcome"], row["reason"] = "refused (exit 2)", status
            elif not r.get("final"):
                row["outcome"] = "interrupted"
                row["reason"] = "%s; %s" % (status, "resumable" if os.path.exists(
                    os.path.join(j["dir"], "run.restart")) else "rerun from the start")
                row["est_wall_s"] = estimate_cost_s(j, known)
            else:
                row["outcome"], row["reason"] = "failed (exit %s)" % r["rc"], status
        rows.append(row)
    summaries = []
    for scene in dict.fromkeys(j["scene"] for j in jobs):
        for model in dict.fromkeys(j["model"] for j in jobs if j["scene"] == scene):
            mine = [x for x in rows if x["scene"] == scene and x["model"] == model]
            ok = [x for x in mine if x["outcome"] in USABLE and x["Fc_N"] is not None]
            s = {"scene": scene, "model": model, "label": MODELS[model][1],
                 "completed": [x["resolution"] for x in ok],
                 "failed": [x["resolution"] for x in mine if x["outcome"].startswith(("failed", "refused"))],
                 "not_run": [x["resolution"] for x in mine if x["outcome"] in ("not run", "interrupted")]}
            for q, key in (("Fc", "Fc_N"), ("Ff", "Ff_N"), ("chip", "chip_mm")):
                pts = [x for x in ok if x[key] is not None]
                cv = sl.converged_value([x["dx_um"] for x in pts], [x[key] for x in pts])
                s[q] = cv
            # which runs the Fc reference rests on, and any failed run between them
            used = [x["resolution"] for x in ok if any(abs(x["dx_um"] - h) <= 1e-9 * h for h in s["Fc"]["used_h"])]
            s["Fc_used"] = sorted(used)
            s["Fc_gap"] = sorted(r for r in s["failed"] if used and min(used) < r < max(used))
            fref = s["Fc"]["f_ref"]
            for x in mine:
                if x["outcome"] in USABLE:
                    x["err_Fc"] = sl.rel_error(x["Fc_N"], fref)
            pts = [("r%d" % x["resolution"], x["wall_s"], x["err_Fc"]) for x in ok]
            for tol in sl.THRESHOLDS:
                c = sl.cheapest_within(pts, tol)
                s["cheapest_%g" % tol] = c[0] if c else None
            s["pareto"] = [p[0] for p in sl.pareto_front(pts)]
            s["cost_exponent"] = cost_exponent([r for r in results if r], scene, model)
            summaries.append(s)
    return rows, summaries


def _conv_cell(cv, spec="%.4g"):
    if cv["status"] == sl.EXTRAPOLATED:
        return spec % cv["f_inf"]
    if cv["f_ref"] is None:
        return "—"
    return (spec % cv["f_ref"]) + " (finest)"


def _p_cell(cv):
    if cv["p"] is None:
        return cv["status"]
    if cv["status"] == sl.EXTRAPOLATED:
        return "%.2f" % cv["p"]
    return "%.2f (%s)" % (cv["p"], cv["status"])


def markdown(rows, summaries, command):
    L = []
    now = dt.datetime.utcnow().strftime("%Y-%m-%d %H:%M UTC")
    n = {k: sum(1 for r in rows if r["outcome"].startswith(k)) for k in ("completed", "stopped after",
                                                                          "failed", "refused",
                                                                          "interrupted", "not run")}
    L.append("Generated %s by `%s`; %d jobs: %d completed, %d stopped by a health check after the steady "
             "window (its means used), %d failed, %d refused, %d interrupted, %d not run."
             % (now, command, len(rows), n["completed"], n["stopped after"], n["failed"], n["refused"],
                n["interrupted"], n["not run"]))
    shas = sorted({r["driver_sha256"] for r in rows if r.get("driver_sha256")})
    vers = sorted({str(r["version"]) for r in rows if r.get("version")})
    if shas:
        L.append("")
        L.append("Driver: cutcompare %s, executable sha256 %s%s." % (
            ", ".join(vers), ", ".join(x[:12] for x in shas),
            " — WARNING: the runs come from %d different executables, so their wall times are not comparable"
            % len(shas) if len(shas) > 1 else ""))
    L.append("")
    L.append("### Converged values and cheapest resolutions (Fc)")
    L.append("")
    cells = []
    for s in summaries:
        note = s["Fc"]["note"]
        if s["Fc"]["status"] == sl.EXTRAPOLATED:
            note += " from r%s" % ", r".join(str(r) for r in s["Fc_used"])
            if s["Fc_gap"]:
                note += " (r%s between them failed)" % ", r".join(str(r) for r in s["Fc_gap"])
        if s["Fc"]["status"] == sl.EXTRAPOLATED and s["Fc"]["monotone_all"] is False:
            note += "; the full sequence is not monotone"
        if s["failed"]:
            note += "; failed/refused at r%s" % ", r".join(str(r) for r in s["failed"])
        if s["not_run"]:
            note += "; not run: r%s" % ", r".join(str(r) for r in s["not_run"])
        caveat = " (vs finest run)" if s["Fc"]["ref_is_finest"] else ""
        cells.append((
            s["scene"], s["label"], ", ".join(str(r) for r in s["completed"]) or "—",
            _conv_cell(s["Fc"], "%.1f"), _p_cell(s["Fc"]), _conv_cell(s["Ff"], "%.1f"), _p_cell(s["Ff"]),
            _conv_cell(s["chip"], "%.3f") if s["scene"] == "orthogonal" else "—",
            _p_cell(s["chip"]) if s["scene"] == "orthogonal" else "—",
            (s["cheapest_0.1"] or "none") + (caveat if s["cheapest_0.1"] else ""),
            (s["cheapest_0.05"] or "none") + (caveat if s["cheapest_0.05"] else ""),
            ", ".join(s["pareto"]) or "—", fmt(s["cost_exponent"], "%.2f", "—"), note))
    L.append(cclib.md_table(("scene", "model", "completed resolutions", "Fc ref [N]", "p (Fc)", "Ff ref [N]", "p (Ff)",
                             "chip ref [mm]", "p (chip)", "within 10 %", "within 5 %", "Pareto front", "cost ~ res^k",
                             "note"), cells))
    L.append("")
    L.append("### Runs")
    L.append("")
    cells = []
    for r in rows:
        reason = r["reason"]
        if r["est_wall_s"] is not None:
            reason = (reason + "; " if reason else "") + "est. %.0f s on one core" % r["est_wall_s"]
        dx = r["dx_um"] if r["dx_um"] is not None else (
            (0.4e3 if r["scene"] == "orthogonal" else 0.2e3) / r["resolution"])
        cells.append((
            r["scene"], r["label"], "%d" % r["resolution"], "%.2f" % dx, r["outcome"], fmt(r["n_particles"], "%d"),
            fmt(r["n_steps"], "%d"), fmt(r["wall_s"], "%.1f"), fmt(r["cpu_s"], "%.1f"), fmt(r["Mpsps"], "%.3f"),
            fmt(r["max_rss_mib"], "%.1f"), fmt(r["Fc_N"], "%.1f"), fmt(r["Ff_N"], "%.1f"),
            fmt(r["chip_mm"], "%.3f"), r.get("steady") or "—",
            fmt(r["err_Fc"] * 100 if r["err_Fc"] is not None else None, "%.1f %%"),
            reason.replace("|", "/")))
    L.append(cclib.md_table(("scene", "model", "res.", "dx [µm]", "outcome", "particles", "steps", "wall [s]",
                             "CPU [s]", "M particle-steps/s", "peak RSS [MiB]", "Fc [N]", "Ff [N]", "chip [mm]", "steady",
                             "Fc error", "reason / estimate"), cells))
    L.append("")
    L.append("Fc ref: the Richardson extrapolation from the three finest completed resolutions when they are "
             "monotone with an observed order p in [%g, %g]; otherwise the finest completed run, marked "
             "\"(finest)\", and then every error and \"within\" verdict is relative to a value that is itself "
             "not converged. steady: the driver's verdict on the window mean (`yes`, `no`: Fc or Ff drifts over the "
             "window, docs/numerics.md §5.5). Fc error = |Fc − Fc ref| / |Fc ref|. Wall time is the driver's `wall_s` (one "
             "thread); CPU is the driver's user + system time from `/usr/bin/time` (blank where a job predates "
             "its recording; less sensitive than wall time to other work on the machine); peak RSS is `/usr/bin/time -f %%M` "
             "of the driver. cost ~ res^k: least-squares k of wall "
             "time over the completed runs at resolution >= 10 (at least three). Estimates of jobs not run "
             "scale the nearest completed run of the same scene by res^max(k, 3). \"Completed\" includes "
             "the runs stopped by a health check (exit 3) after the end of their steady window: every check "
             "up to the window's end passed, so the window means are those of a healthy run (the row gives "
             "the stop)." % (sl.P_MIN, sl.P_MAX))
    return "\n".join(L) + "\n"


def write_csv(path, rows):
    keys = ["scene", "model", "label", "resolution", "dx_um", "outcome", "reason", "n_particles", "n_steps",
            "wall_s", "cpu_s", "Mpsps", "max_rss_mib", "Fc_N", "Ff_N", "chip_mm", "steady", "err_Fc", "est_wall_s", "dir"]
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow(r)


def figures(rows, summaries, fig_dir):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    os.makedirs(fig_dir, exist_ok=True)
    paths = []
    colours = {"sph": "tab:red", "fem0": "tab:blue", "fem0.17": "tab:green"}
    scenes = list(dict.fromkeys(s["scene"] for s in summaries))
    # 1. relative error in Fc vs wall time (log-log) with the Pareto front per model
    fig, axes = plt.subplots(1, len(scenes), figsize=(6.2 * len(scenes), 4.8), squeeze=False)
    for ax, scene in zip(axes[0], scenes):
        any_pt = False
        for s in [s for s in summaries if s["scene"] == scene]:
            pts = [r for r in rows if r["scene"] == scene and r["model"] == s["model"]
                   and r["err_Fc"] is not None and r["wall_s"]]
            shown = [r for r in pts if r["err_Fc"] > 0]
            if not shown:
                continue
            any_pt = True
            c = colours.get(s["model"], None)
            lab = s["label"] + ("" if not s["Fc"]["ref_is_finest"] else " (vs finest run)")
            ax.loglog([r["wall_s"] for r in shown], [100 * r["err_Fc"] for r in shown], "o", color=c, label=lab)
            for r in shown:
                ax.annotate("r%d" % r["resolution"], (r["wall_s"], 100 * r["err_Fc"]), fontsize=7,
                            xytext=(3, 3), textcoords="offset points")
            front = [r for r in shown if "r%d" % r["resolution"] in s["pareto"]]
            front.sort(key=lambda r: r["wall_s"])
            if len(front) > 1:
                ax.loglog([r["wall_s"] for r in front], [100 * r["err_Fc"] for r in front], "-", color=c,
                          alpha=0.6)
        for tol in sl.THRESHOLDS:
            ax.axhline(100 * tol, color="0.5", ls=":", lw=1)
        ax.set_xlabel("wall time, one core [s]")
        ax.set_ylabel("|Fc − Fc ref| / Fc ref [%]")
        ax.set_title("%s: error vs cost (lines: Pareto front)" % scene)
        if any_pt:
            ax.legend(fontsize=8)
        else:
            ax.text(0.5, 0.5, "no completed runs with an error estimate", ha="center", va="center",
                    transform=ax.transAxes)
        ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    p = os.path.join(fig_dir, "speed_accuracy_pareto.png")
    fig.savefig(p, dpi=120)
    plt.close(fig)
    paths.append(p)
    # 2. Fc vs dx with the converged value
    fig, axes = plt.subplots(1, len(scenes), figsize=(6.2 * len(scenes), 4.8), squeeze=False)
    for ax, scene in zip(axes[0], scenes):
        for s in [s for s in summaries if s["scene"] == scene]:
            pts = [r for r in rows if r["scene"] == scene and r["model"] == s["model"] and r["Fc_N"] is not None]
            if not pts:
                continue
            c = colours.get(s["model"], None)
            ax.plot([r["dx_um"] for r in pts], [r["Fc_N"] for r in pts], "o-", color=c, label=s["label"])
            cv = s["Fc"]
            if cv["status"] == sl.EXTRAPOLATED:
                ax.plot([0.0], [cv["f_inf"]], "*", color=c, ms=12)
                # the fitted f_inf + C dx^p through the three runs used, down to dx = 0
                r3 = sl.richardson(cv["used_h"], [next(r["Fc_N"] for r in pts if r["dx_um"] == h)
                                                  for h in cv["used_h"]])
                xs = [k * max(cv["used_h"]) / 50.0 for k in range(51)]
                ax.plot(xs, [r3["f_inf"] + r3["C"] * x ** r3["p"] for x in xs], "--", color=c, lw=1)
        ax.set_xlim(left=-0.03 * max([r["dx_um"] for r in rows if r["scene"] == scene and r["dx_um"]] or [1.0]))
        ax.set_xlabel("particle spacing dx [µm]")
        ax.set_ylabel("mean Fc over the steady window [N]")
        ax.set_title("%s: Fc vs dx (star, dashes: Richardson fit)" % scene)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
        else:
            ax.text(0.5, 0.5, "no completed runs", ha="center", va="center", transform=ax.transAxes)
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    p = os.path.join(fig_dir, "speed_accuracy_convergence.png")
    fig.savefig(p, dpi=120)
    plt.close(fig)
    paths.append(p)
    return paths


def replace_table(doc, text):
    with open(doc) as fh:
        s = fh.read()
    a, b = s.find(TABLE_BEGIN), s.find(TABLE_END)
    if a < 0 or b < a:
        raise SystemExit("sweep: %s has no %s ... %s markers" % (doc, TABLE_BEGIN, TABLE_END))
    s = s[:a + len(TABLE_BEGIN)] + "\n" + text + s[b:]
    with open(doc, "w") as fh:
        fh.write(s)


def report(jobs, out, fig_dir, table_doc, command):
    rows, summaries = analyse(jobs)
    md = markdown(rows, summaries, command)
    with open(os.path.join(out, "sweep.md"), "w") as fh:
        fh.write(md)
    write_csv(os.path.join(out, "sweep.csv"), rows)
    write_json(os.path.join(out, "sweep.json"), {"command": command, "rows": rows, "summaries": summaries,
                                                  "scene_args": SCENE_ARGS, "common_args": COMMON_ARGS})
    figs = figures(rows, summaries, fig_dir)
    if table_doc:
        replace_table(table_doc, md)
    print(md)
    print("wrote %s/sweep.{md,csv,json}, %s" % (out, ", ".join(figs)))
    return rows, summaries


# ------------------------------------------------------------------------------------------------ main
def parse_list(s, conv=str):
    return [conv(x) for x in s.split(",") if x.strip()]


def parse_deadline(s):
    """The study runner's --deadline (HH:MM UTC today, or an ISO date-time) -> epoch seconds."""
    try:
        return runner.parse_deadline(s)
    except runner.BadInput as e:
        raise SystemExit("sweep: %s" % e)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--driver", default=os.path.join(REPO, "build", "drivers", "cutcompare"),
                    help="cutcompare executable (default build/drivers/cutcompare)")
    ap.add_argument("--out", default=os.path.join(REPO, "runs", "sweep"), help="sweep directory (default runs/sweep)")
    ap.add_argument("--scenes", default=",".join(SCENES), help="comma list (default orthogonal,rotational)")
    ap.add_argument("--models", default=",".join(DEFAULT_MODELS),
                    help="comma list of %s (default all)" % ", ".join(MODELS))
    ap.add_argument("--resolutions", default=",".join(str(r) for r in DEFAULT_RESOLUTIONS),
                    help="particles across the chip (default 5,7,10,14,20,28,40)")
    ap.add_argument("--jobs", type=int, default=2, help="jobs run at once by GNU parallel (default 2)")
    ap.add_argument("--serial", action="store_true", help="run the jobs one after the other, without GNU parallel")
    ap.add_argument("--order", choices=("cost", "scene", "grid"), default="cost",
                    help="job order: cheapest first (default); scene by scene, cheapest first within each; "
                         "or scene/model/resolution as planned")
    ap.add_argument("--deadline", help="HH:MM UTC or ISO time: no job starts after it, running jobs get SIGTERM "
                                       "(they write a restart file and continue on the next invocation)")
    ap.add_argument("--force", action="store_true", help="rerun jobs that already have a result")
    ap.add_argument("--dry-run", action="store_true", help="print the job list and exit")
    ap.add_argument("--slurm", metavar="FILE", help="write a Slurm array script over the job list and exit")
    ap.add_argument("--report-only", action="store_true", help="collect the existing results, run nothing")
    ap.add_argument("--figures", help="directory of the figures (default: the sweep directory)")
    ap.add_argument("--table", metavar="DOC", help="also replace the generated table between the markers in DOC")
    ap.add_argument("--run-job", metavar="DIR", help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.run_job:
        return run_job(os.path.abspath(a.run_job))

    scenes = parse_list(a.scenes)
    models = parse_list(a.models)
    try:
        resolutions = sorted(set(parse_list(a.resolutions, int)))
    except ValueError:
        raise SystemExit("sweep: --resolutions must be a comma list of integers, got %r" % a.resolutions)
    bad = [s for s in scenes if s not in SCENES] + [m for m in models if m not in MODELS]
    if bad or not scenes or not models or not resolutions:
        raise SystemExit("sweep: unknown or empty scene/model %s (scenes: %s; models: %s)"
                         % (bad, ", ".join(SCENES), ", ".join(MODELS)))
    if a.jobs < 1:
        raise SystemExit("sweep: --jobs must be >= 1")
    out = os.path.abspath(a.out)
    driver = os.path.abspath(a.driver)
    jobs = plan(out, driver, scenes, models, resolutions)
    command = "/usr/bin/python3 bench/study/sweep.py " + " ".join(
        shlex.quote(x) for x in (argv if argv is not None else sys.argv[1:]))

    if a.dry_run:
        results = results_of(jobs)
        ordered = order_jobs(jobs, results, a.order)
        known = [r for r in results.values() if r]
        total = 0.0
        print("# %d jobs (%s order); driver %s; output %s" % (len(jobs), a.order, driver, out))
        print("# state  est.[s]  scene  model  resolution  command")
        for j in ordered:
            st = job_state(j)
            est = estimate_cost_s(j, known)
            if st not in ("done", "stale"):
                total += est
            print("%-11s %8.0f  %-10s %-8s r%-3d %s %s --out %s" % (
                st, est, j["scene"], j["model"], j["resolution"], driver, " ".join(j["args"]),
                os.path.join(j["dir"], "run.h5")))
        print("# estimated single-core time of the jobs still to run: %.1f h (%.1f h on %d cores)"
              % (total / 3600.0, total / 3600.0 / a.jobs, a.jobs))
        return 0

    if not (os.path.isfile(driver) and os.access(driver, os.X_OK)):
        raise SystemExit("sweep: driver %s not found or not executable (build it: cmake --build build "
                         "--target cutcompare, or pass --driver)" % driver)
    fig_dir = os.path.abspath(a.figures) if a.figures else out
    if a.report_only:  # reads results only: the job files of a sweep that may still be running stay as they are
        report(jobs, out, fig_dir, a.table, command)
        return 0
    results = results_of(jobs)
    ordered = order_jobs(jobs, results, a.order)
    if a.slurm:
        with lock(out):
            write_job_files(ordered, out)
        # the array reads line i of its own frozen copy: a later sweep.py run reorders jobs.txt
        slurm = os.path.abspath(a.slurm)
        frozen = write_job_list(ordered, slurm + ".jobs.txt")
        write_slurm(slurm, ordered, frozen, out)
        print("wrote %s (%d array tasks over %s)" % (a.slurm, len(ordered), frozen))
        return 0
    env = dict(os.environ)
    env.pop(ENV_DEADLINE, None)
    dl = parse_deadline(a.deadline)
    if dl is not None:
        env[ENV_DEADLINE] = repr(dl)
    env[ENV_FORCE] = "1" if a.force else "0"
    # one run per directory at a time: its engine reads jobs.txt while it runs (study.run_lock)
    with lock(out):
        jobs_file = write_job_files(ordered, out)
        rc = runner.run_parallel(jobs_file, a.jobs, a.serial, env)
    if rc == 3:
        return 3
    report(jobs, out, fig_dir, a.table, command)
    return 0


if __name__ == "__main__":
    sys.exit(main())
