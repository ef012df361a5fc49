#!/usr/bin/python3
"""Shared plumbing of the validation scripts: exit codes, the driver jobs (as studies of bench/study), the options
and the common skeleton (analysis loop, figures, --json, exit status) of validate_orthogonal/validate_rotational."""
import json
import os
import shlex
import sys
import time

import cclib
import h5io

EXIT_OK, EXIT_CHECK_FAILED, EXIT_BAD_INPUT = 0, 1, 2
PROJECT_ROOT = cclib.PROJECT_ROOT
DEFAULT_DRIVER = os.path.join(PROJECT_ROOT, "build", "drivers", "cutcompare")


class BadInput(Exception):
    """Input the validation cannot use (exit 2)."""


def _study_runner():
    """bench/study/study.py and studylib (the study runner runs every driver job of the validation)."""
    d = os.path.join(PROJECT_ROOT, "bench", "study")
    if d not in sys.path:
        sys.path.insert(0, d)
    import study
    import studylib
    return study, studylib


def _number(v):
    """0.0 -> 0 (so that CF 0 is written and named as on the command line), other values unchanged."""
    return int(v) if isinstance(v, float) and v.is_integer() else v


def models_study(name, scene, resolutions, cf="0,0.17", t_end_ms=None, frames=None, threads=None, length_mm=None,
                 base=None, job_dir=None):
    """A study (bench/study) of the three models -- SPH.NO.F and the FE tool at every CF of ``cf`` -- on one
    scene at each resolution: the jobs ``--tool all --cf <cf>`` ran in one driver process, one job each.

    ``t_end_ms`` None = the driver's default (0.2 ms orthogonal; the whole engagement rotational);
    ``length_mm`` (orthogonal only) = workpiece length L, None = the driver's default; ``base``: further
    driver options of every job.
    """
    _, studylib = _study_runner()
    opts = {"scene": scene}
    if t_end_ms is not None:
        opts["t-end-ms"] = _number(float(t_end_ms))
    if length_mm is not None and scene == "orthogonal":
        opts["length-mm"] = _number(float(length_mm))
    if frames:
        opts["frames"] = int(frames)
    if threads:
        opts["threads"] = int(threads)
    opts["quiet"] = True
    opts.update(base or {})
    res = [int(r) for r in resolutions]
    cfs = [_number(c) for c in parse_float_list(cf, "--cf")]
    doc = {"study": {"name": name}, "base": opts,
           "grid": [{"resolution": res, "tool": ["sph"]}, {"resolution": res, "tool": ["fem"], "cf": cfs}]}
    return _validated(studylib, doc, name, job_dir)


def _validated(studylib, doc, name, job_dir):
    """The study document checked by the runner's own rules (job_dir: where its jobs go)."""
    if job_dir:
        doc["study"]["job-dir"] = job_dir
    try:
        return studylib.validate(doc, name)
    except studylib.StudyError as e:
        raise BadInput(str(e))


def scenes_study(name, per_scene, cf="0,0.17", frames=None, threads=None, job_dir=None, variants=None):
    """One study of the three models over several scenes: per_scene = {scene: (resolutions, {option: value})},
    the options (e.g. t-end-ms, length-mm, rho-ratio-min) applying to that scene's jobs only ([[set]]).

    variants: {scene: {"sph"|"fem": [{option: value}, ...]}}: each model's jobs once per option set (grid
    coordinates, e.g. the support of each set-up; sets that are equal run once); None = one plain job each."""
    _, studylib = _study_runner()
    base = {"quiet": True}
    if frames:
        base["frames"] = int(frames)
    if threads:
        base["threads"] = int(threads)
    cfs = [_number(c) for c in parse_float_list(cf, "--cf")]
    grids, sets = [], []
    for scene, (res, opts) in per_scene.items():
        res = [int(r) for r in res]
        for tool, extra in (("sph", {}), ("fem", {"cf": cfs})):
            sets_of = ((variants or {}).get(scene) or {}).get(tool) or [{}]
            uniq = []
            for v in sets_of:
                if v not in uniq:
                    uniq.append(v)
            for v in uniq:
                grids.append(dict({"scene": [scene], "resolution": res, "tool": [tool]}, **extra,
                                  **{k: [_number(x) if isinstance(x, float) else x] for k, x in v.items()}))
        opts = {k: _number(float(v)) for k, v in opts.items() if v is not None}
        if opts:
            sets.append({"when": {"scene": scene}, "options": opts})
    doc = {"study": {"name": name}, "base": base, "grid": grids, "set": sets}
    return _validated(studylib, doc, name, job_dir)


def run_study(driver, st, out_dir, jobs=1, force=True):
    """Run a study with the study runner (force: rerun jobs with a result, as --overwrite did); return
    (rc, done): rc 0 when every job completed, else the first other exit status (None: a job did not run);
    done: per job a dict with job (the runner's job: coords, options, name, dir), rc, outcome, reason and
    file (its run.h5 if it exists, else None; only these files are the study's: other .h5 files under
    out_dir, e.g. of an older layout, are not read)."""
    study, _ = _study_runner()
    if not (os.path.isfile(driver) and os.access(driver, os.X_OK)):
        raise BadInput("driver not found or not executable: %s\n  build it first, e.g. "
                       "cmake -S . -B build && cmake --build build --target cutcompare, or pass --driver PATH,\n"
                       "  or analyse existing files with --from DIR" % driver)
    t0 = time.time()
    try:
        planned, rows = study.run_study(st, out_dir, driver, jobs=jobs, force=force)
    except study.BadInput as e:
        raise BadInput(str(e))
    done = []
    for j, row in zip(planned, rows):
        r = study.read_json(os.path.join(j["dir"], "result.json"))
        h5 = os.path.join(j["dir"], "run.h5")
        done.append({"job": j, "rc": r.get("rc") if r else None, "outcome": row["outcome"], "reason": row["reason"],
                     "file": h5 if os.path.isfile(h5) else None})
        if done[-1]["rc"] != 0:
            log = os.path.join(j["dir"], "driver.log")
            if os.path.isfile(log):
                with open(log, errors="replace") as fh:
                    sys.stderr.write("driver output of %s (tail):\n%s\n" % (j["name"], fh.read()[-2000:]))
    bad = [d["rc"] for d in done if d["rc"] != 0]
    rc = bad[0] if bad else 0
    print("study %s: %d jobs in %.1f s under %s%s" % (st["name"], len(planned), time.time() - t0, out_dir,
                                                      "" if rc == 0 else "; exit status %s" % rc))
    return rc, done


def command_line():
    """The command that was run, as a copy-pasteable shell line to run from the project root (no
    absolute path of this machine, so that a committed report names none)."""
    args = [shlex.quote(a) for a in sys.argv[1:]]
    script = os.path.relpath(os.path.abspath(sys.argv[0]), PROJECT_ROOT)
    return "/usr/bin/python3 %s %s" % (script, " ".join(args))


def parse_float_list(text, what):
    try:
        vals = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise BadInput("%s: %r is not a comma-separated list of numbers" % (what, text))
    if not vals:
        raise BadInput("%s: empty list" % what)
    return vals


def obtain_runs(a, scene):
    """{key: Run} from --from or from a fresh driver run; plus the driver exit status (None for --from)."""
    rc = None
    if a.from_dir:
        directory = a.from_dir
    else:
        res = a.resolution or 10
        directory = a.runs_dir or os.path.join(PROJECT_ROOT, "runs", "%s_r%d" % (scene, res))
        st = models_study("validate-%s-r%d" % (scene, res), scene, [res], a.cf, a.t_end_ms, a.frames, a.threads,
                          getattr(a, "length_mm", None))
        rc, done = run_study(a.driver, st, directory)
    runs = h5io.find_runs(directory, scene) if a.from_dir else [h5io.Run(d["file"]) for d in done if d["file"]]
    runs = [r for r in runs if r.scene == scene]
    if not runs:
        raise BadInput("no %s run files (*.h5 with scene=%s) under %s" % (scene, scene, directory))
    return h5io.select(runs, a.resolution), rc, directory


def add_source_args(ap, scene, t_end_default):
    src = ap.add_argument_group("where the runs come from")
    src.add_argument("--from", dest="from_dir", metavar="DIR", help="read existing .h5 run files under DIR")
    src.add_argument("--driver", default=DEFAULT_DRIVER, help="driver binary (default %(default)s)")
    src.add_argument("--runs-dir", help="where the driver writes (default runs/%s_r<resolution>)" % scene)
    src.add_argument("--resolution", type=int, help="driver resolution (default 10); with --from: which one to pick")
    src.add_argument("--t-end-ms", type=float, default=t_end_default,
                     help="simulated time for the driver (default: %s)"
                          % ("%g ms" % t_end_default if t_end_default else "the driver's, the whole engagement"))
    src.add_argument("--frames", type=int, default=41, help="frames the driver writes (default 41)")
    src.add_argument("--threads", type=int, help="driver threads")
    src.add_argument("--cf", default="0,0.17", help="FE friction coefficients (default 0,0.17)")
    return src


def add_exit_args(ap):
    out = ap.add_argument_group("output and exit status")
    out.add_argument("--figures", help="PNG directory (default validation/out/<scene>_r<res>)")
    out.add_argument("--json", help="write a machine-readable summary here")
    out.add_argument("--strict", action="store_true", help="exit 1 unless every claim PASSes and the pipeline is clean")
    out.add_argument("--enforce", default="", help="comma list of claim ids that must PASS (e.g. claim2)")
    out.add_argument("--smoke", action="store_true", help="pipeline check only: claims printed, not enforced")
    return out


def exit_status(a, claims, problems, figs_ok):
    """Apply --strict / --enforce / --smoke; print why; return the exit code."""
    failed = []
    pipeline_bad = list(problems) + ([] if figs_ok else ["figures missing"])
    if a.smoke or a.strict:
        failed += ["pipeline: " + p for p in pipeline_bad]
    if a.strict and not a.smoke:
        failed += ["%s is %s" % (c.id, c.verdict) for c in claims if c.verdict != "PASS"]
    if a.enforce:
        ids = [s.strip() for s in a.enforce.split(",") if s.strip()]
        known = {c.id for c in claims}
        for i in ids:
            if i not in known:
                raise BadInput("--enforce: unknown claim id %r (known: %s)" % (i, ", ".join(sorted(known))))
        failed += ["%s is %s (enforced)" % (c.id, c.verdict) for c in claims if c.id in ids and c.verdict != "PASS"]
    if failed:
        print("\nEXIT 1: enforced checks failed:\n  " + "\n  ".join(failed))
        return EXIT_CHECK_FAILED
    mode = "smoke (pipeline only)" if a.smoke else ("strict" if a.strict else "report only (use --strict to enforce)")
    print("\nEXIT 0 (%s)" % mode)
    return EXIT_OK


# ---------------------------------------------------------------- the common skeleton of the scene validations
def run_problems(run):
    """The pipeline problems of one run file: a status other than "completed", non-finite force samples."""
    problems = []
    if not run.completed:
        problems.append("status is %r, not 'completed'" % run.status)
    if not run.forces_finite():
        problems.append("non-finite force samples")
    return problems


def analyse_runs(models, model_keys, analyse_model):
    """{"models": {key: analyse_model(run)}, "problems": [...]} over ``models`` ({key: Run}); a key of
    ``model_keys`` without a run and each run's own problems (prefixed with its label) are problems."""
    out = {"models": {}, "problems": []}
    for key in model_keys:
        if key not in models:
            out["problems"].append("missing run: %s" % h5io.model_label(key))
    for key, run in models.items():
        out["models"][key] = analyse_model(run)
        out["problems"] += ["%s: %s" % (run.label, p) for p in out["models"][key]["problems"]]
    return out


def analysed(result, model_keys, needed):
    """The analysed models of ``result`` in the order of ``model_keys``, those that have an entry ``needed``."""
    return [m for m in (result["models"].get(k) for k in model_keys) if m is not None and needed in m]


VERDICTS = ("PASS", "FAIL", "NOT STEADY", "NOT RESOLVED", "NOT CHECKED")  # cutlib.PASS, FAIL, NOT_STEADY, ...


def verdict_counts(claims):
    """{"claims": {verdict: n}, "parts": {verdict: n}} over the claim checks (cutlib.Check) and their parts."""
    out = {"claims": {v: 0 for v in VERDICTS}, "parts": {v: 0 for v in VERDICTS}}
    for c in claims:
        out["claims"][c.verdict] = out["claims"].get(c.verdict, 0) + 1
        for p in c.parts:
            out["parts"][p.verdict] = out["parts"].get(p.verdict, 0) + 1
    return out


def counts_line(claims):
    """'claims: 1 PASS, 2 FAIL, 1 NOT RESOLVED, 0 NOT CHECKED; parts: ...'"""
    n = verdict_counts(claims)
    return "; ".join("%s: %s" % (k, ", ".join("%d %s" % (n[k][v], v) for v in n[k])) for k in ("claims", "parts"))


def print_verdicts(result):
    """Print every claim check of ``result`` with its parts and numbers, the verdict counts, then the
    pipeline problems if any."""
    for c in result["claims"]:
        print("\n".join(c.lines()))
    print("Verdicts: " + counts_line(result["claims"]))
    if result["problems"]:
        print("\nPipeline problems:\n  " + "\n  ".join(result["problems"]))


def claims_json(claims):
    """The claim checks (cutlib.Check) as JSON-ready dicts: id, verdict, numbers, detail and the parts."""
    return [{"id": c.id, "verdict": c.verdict, "numbers": c.numbers, "detail": c.detail,
             "parts": [{"id": p.id, "text": p.text, "verdict": p.verdict, "numbers": p.numbers, "detail": p.detail}
                       for p in c.parts]}
            for c in claims]


def validate(a, scene, analyse, report, make_figures, n_figures, summary_json, errors=()):
    """The main of a scene validation after its options ``a`` are parsed: obtain the runs (``obtain_runs``),
    ``analyse(models)`` -> result, ``report(result, directory)``, ``make_figures(result, fig_dir)`` -> paths
    (fig_dir: --figures or validation/out/<scene>_r<res>), --json ``summary_json(result)``; return the exit
    status (``exit_status``; the figures are complete when all ``n_figures`` exist). Bad input -- also one of
    ``errors`` -- exits EXIT_BAD_INPUT with its message."""
    try:
        models, rc, directory = obtain_runs(a, scene)
        if not models:
            raise BadInput("no %s run files%s in %s" % (scene, "" if getattr(a, "resolution", None) is None
                                                        else " at resolution %s" % a.resolution, directory))
        result = analyse(models)
    except (BadInput, h5io.ContractError, ValueError) + tuple(errors) as e:
        sys.stderr.write("error: %s\n" % e)
        return EXIT_BAD_INPUT
    if rc not in (None, 0):
        result["problems"].append("driver exit status %d" % rc)
    report(result, directory)
    res = next(iter(models.values())).resolution
    paths = make_figures(result, a.figures or os.path.join(PROJECT_ROOT, "validation", "out", "%s_r%s" % (scene, res)))
    figs_ok = len(paths) == n_figures and all(os.path.isfile(p) for p in paths)
    print("\nFigures:\n  " + "\n  ".join(paths))
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(summary_json(result), fh, indent=1, default=str)
    try:
        return exit_status(a, result["claims"], result["problems"], figs_ok)
    except BadInput as e:
        sys.stderr.write("error: %s\n" % e)
        return EXIT_BAD_INPUT
