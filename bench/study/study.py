#!/usr/bin/python3
"""Study runner of cutcompare (issue 19): any option grid from a TOML study file, on GNU parallel or Slurm.

    /usr/bin/python3 bench/study/study.py list    STUDY.toml          # the jobs and their state, runs nothing
    /usr/bin/python3 bench/study/study.py run     STUDY.toml --jobs 2 # GNU parallel on this machine, then collect
    /usr/bin/python3 bench/study/study.py slurm   STUDY.toml [--submit]  # a Slurm array over the jobs to run
    /usr/bin/python3 bench/study/study.py collect STUDY.toml          # the table and figures from what exists
    /usr/bin/python3 bench/study/study.py compare A/study.csv B/study.csv  # equal results? (exit 1 if not)

The study file format is in studylib.py's docstring and docs/studies.md. Every job is one driver run in its
own directory <out>/<job>/ with job.json (what runs), driver.log, run.h5 (the driver's file),
segments.json (every invocation: exit code, elapsed time, CPU time, peak RSS) and, once it has an outcome,
result.json (command, executable sha256, git commits, exit code, status, the run file's results). Both
engines run the same per-job command (a line of <out>/jobs.txt), so they give the same result.json.

Resumable: a job with a final outcome (exit 0, 2 or 3) for the same options is skipped unless --force; an
interrupted job (SIGTERM/SIGINT from the engine, scancel, a --deadline) continues from the driver's restart
file (--restart, bit-identical force series); a killed job (no restart file) runs again from the start.

Exit codes: 0 ok (also when jobs failed: they are listed with their reason); 1 compare found differences;
2 bad input (study file, options; nothing written); 3 an engine is missing (GNU parallel, sbatch).
"""
import argparse
import contextlib
import csv
import datetime as dt
import fcntl
import hashlib
import json
import math
import os
import shlex
import shutil
import signal
import socket
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
sys.path.insert(1, os.path.join(REPO, "validation"))  # cclib
import cclib  # noqa: E402
import studylib as sl  # noqa: E402

PY = "/usr/bin/python3"
SELF = os.path.join(HERE, "study.py")
DEFAULT_DRIVER = os.path.join(REPO, "build", "drivers", "cutcompare")
ENV_DEADLINE = "CUTCOMPARE_STUDY_DEADLINE"
ENV_FORCE = "CUTCOMPARE_STUDY_FORCE"
EXIT_BAD_INPUT, EXIT_NO_ENGINE = 2, 3
# root attributes copied from the run file into result.json (every *ci95* attribute is copied too)
KEEP_ATTRS = ("status", "cutcompare_version", "git_commit", "build_isa", "scene", "tool", "cf", "resolution",
              "n_particles", "n_steps", "dt_s", "dx_m", "wall_s", "particle_steps_per_s", "Fc_mean_N",
              "Ff_mean_N", "chip_thickness_m", "chip_length_m", "contact_length_m", "energy_error",
              "max_penetration_m", "steady_window_start_s", "steady_window_end_s", "t_end_ms", "length_mm",
              "rho_ratio_min_seen", "command_line", "material", "time_step_total_s", "time_pair_loop_s",
              "time_tool_s", "time_neighbours_s", "Fc_slope_N_per_ms", "Ff_slope_N_per_ms", "steady")


class BadInput(Exception):
    pass


# ------------------------------------------------------------------------------------------------ files
def read_json(path):
    try:
        with open(path) as fh:
            return json.load(fh)
    except (OSError, ValueError):
        return None


def write_json(path, obj):
    """Written to a temporary file and renamed: a reader sees the old or the new file, never a part."""
    tmp = "%s.tmp%d" % (path, os.getpid())
    with open(tmp, "w") as fh:
        json.dump(obj, fh, indent=1, sort_keys=True)
        fh.write("\n")
    os.replace(tmp, path)


def write_text(path, text):
    tmp = "%s.tmp%d" % (path, os.getpid())
    with open(tmp, "w") as fh:
        fh.write(text)
    os.replace(tmp, path)


def sha256_file(path):
    h = hashlib.sha256()
    try:
        with open(path, "rb") as fh:
            for block in iter(lambda: fh.read(1 << 20), b""):
                h.update(block)
    except OSError:
        return None
    return h.hexdigest()


def git_commit(repo=REPO):
    """HEAD of the runner's checkout, '-dirty' when tracked files differ, None outside git."""
    return cclib.git_head(repo, short=False, dirty="-dirty")


# ------------------------------------------------------------------------------------------------ planning
def plan(study, out, driver):
    """The study's jobs with their directory, driver and arguments."""
    jobs = sl.expand(study)
    for j in jobs:
        j["study"] = study["name"]
        j["dir"] = os.path.join(out, j["name"])
        j["driver"] = driver
        j["args"] = sl.option_args(j["options"])
    return jobs


def same_job(result, job):
    """The result was produced for the job's options (new records: `options`; the resolution sweep's older
    records: `args`)."""
    if result is None:
        return False
    if "options" in result:
        return sl.same_options(result["options"], job["options"])
    if "args" in result:
        try:
            return sl.same_options(sl.args_options(result["args"]), job["options"])
        except ValueError:
            return False
    return False


def normalise(result):
    """result.json of this runner, or of the resolution sweep before it (its run attributes at top level)."""
    if result is not None and "attrs" not in result:
        result = dict(result)
        result["attrs"] = {k: result[k] for k in KEEP_ATTRS if k in result}
    return result


def job_state(job):
    """'done' (final outcome for these options), 'stale' (final outcome for other options), 'interrupted'
    (a restart file to continue from), 'pending'."""
    res = read_json(os.path.join(job["dir"], "result.json"))
    if res is not None and res.get("final"):
        return "done" if same_job(res, job) else "stale"
    if os.path.exists(os.path.join(job["dir"], "run.restart")):
        return "interrupted"
    return "pending"


def job_line(job):
    return "%s %s --run-job %s" % (PY, shlex.quote(SELF), shlex.quote(job["dir"]))


def spec_of(job):
    return {k: job[k] for k in ("study", "name", "coords", "options", "args", "driver", "dir")}


def write_job_files(jobs, out, force=False):
    """job.json per job (rewritten only when it changes) and <out>/jobs.txt. Refuses a directory that holds
    a final result for other options (unless force)."""
    os.makedirs(out, exist_ok=True)
    for j in jobs:
        os.makedirs(j["dir"], exist_ok=True)
        spec = os.path.join(j["dir"], "job.json")
        res = read_json(os.path.join(j["dir"], "result.json"))
        if res is not None and res.get("final") and not same_job(res, j) and not force:
            raise BadInput("%s holds a result for other options (%s); use another --out or --force"
                           % (j["dir"], " ".join(res.get("args", []))))
        if read_json(spec) != spec_of(j):
            write_json(spec, spec_of(j))
    return write_job_list(jobs, os.path.join(out, "jobs.txt"))


@contextlib.contextmanager
def run_lock(out):
    """Holds <out>/.run.lock (an exclusive flock) while a run or a Slurm script writes <out>/jobs.txt and
    its engine reads it. A second run in the same directory would replace the list under the first: two
    sweep.py runs of different models, started together in one directory, once ran the same job twice (the
    second copy failed on the HDF5 file lock) and the other model's job not at all. Refused with BadInput
    (exit 2) naming the directory and the pid that holds it; collect and list take no lock."""
    os.makedirs(out, exist_ok=True)
    f = open(os.path.join(out, ".run.lock"), "a+")
    try:
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        f.seek(0)
        holder = f.read().strip() or "?"
        f.close()
        raise BadInput("--out %s: another study.py or sweep.py run is using this directory (pid %s); wait "
                       "for it to end, or choose another --out" % (out, holder))
    try:
        f.seek(0)
        f.truncate()
        f.write("%d\n" % os.getpid())
        f.flush()
        yield
    finally:
        f.close()


def write_job_list(jobs, path):
    """One command line per job. Written to a temporary file and renamed over `path`: a reader that has the
    old list open (the GNU parallel of a study still running reads it lazily) keeps reading the old list."""
    text = "".join(job_line(j) + "\n" for j in jobs)
    write_text(path, text)
    return path


# ------------------------------------------------------------------------------------------------ one job
SIG_BITS = (1 << (signal.SIGINT - 1)) | (1 << (signal.SIGTERM - 1))
# after a SIGTERM/SIGINT to the wrapper: how long it waits for the driver to show that it caught one itself
# (Slurm signals every process of the job) before it forwards one [s]
FORWARD_AFTER_S = 2.0


def _caught_mask(pid):
    """The SigCgt mask of a process (the signals it has a handler for), or None."""
    try:
        with open("/proc/%d/status" % pid) as fh:
            for ln in fh:
                if ln.startswith("SigCgt:"):
                    return int(ln.split()[1], 16)
    except (OSError, ValueError):
        return None
    return None


def run_job(directory):
    """Run (or continue) one job; if the driver refuses to continue a restart file (another build), run the
    job again from the start at once."""
    rc = _run_job_once(directory)
    res = read_json(os.path.join(directory, "result.json"))
    if rc == 0 and res is not None and res.get("restart_refused"):
        print("restart refused by the driver: running %s from the start" % directory)
        rc = _run_job_once(directory)
    return rc


def _force_sha256(h5):
    import h5py
    import numpy as np
    h = hashlib.sha256()
    with h5py.File(h5, "r") as fh:
        for k in ("t_s", "Fc_N", "Ff_N"):
            h.update(np.ascontiguousarray(fh["force"][k][()], dtype="<f8").tobytes())
    return h.hexdigest()


def _read_run(h5):
    """Root attributes worth keeping and the force series' sha256, or (None, reason)."""
    try:
        import h5py
        import numpy as np
        with h5py.File(h5, "r") as fh:
            attrs = {}
            for k, v in fh.attrs.items():
                if k in KEEP_ATTRS or sl.CI_PATTERN.search(k):
                    if isinstance(v, bytes):
                        v = v.decode("utf-8", "replace")
                    elif isinstance(v, np.ndarray):
                        v = v.reshape(-1)[0].item() if v.size == 1 else v.tolist()
                    elif isinstance(v, np.generic):
                        v = v.item()
                    if isinstance(v, float) and not math.isfinite(v):
                        v = None
                    attrs[k] = v
        return attrs, _force_sha256(h5), ""
    except Exception as e:  # an unreadable file is an outcome to record, whatever h5py raises
        return None, None, "%s: %s" % (type(e).__name__, e)


def _wait_forwarding_signals(proc, deadline):
    """Wait for the driver `proc`; forward one SIGTERM to it when this wrapper got SIGTERM/SIGINT or the
    study's deadline passed (unless the driver caught a signal itself). Returns (wait status, rusage,
    what stopped it: a signal name, "deadline" or None)."""
    st = {"why": None, "at": None, "forwarded": False, "armed": False}

    def on_signal(signum, _frame):
        if st["why"] is None:
            st["why"] = signal.Signals(signum).name
            st["at"] = time.time()

    old = (signal.signal(signal.SIGTERM, on_signal), signal.signal(signal.SIGINT, on_signal))
    status = ru = None
    try:
        while True:
            pid, status, ru = os.wait4(proc.pid, os.WNOHANG)
            if pid == proc.pid:
                break
            mask = _caught_mask(proc.pid)
            if mask is not None and (mask & SIG_BITS) == SIG_BITS:
                st["armed"] = True  # the driver's handlers are installed
            if deadline is not None and time.time() >= deadline and st["why"] is None:
                st["why"], st["at"] = "deadline", time.time() - FORWARD_AFTER_S
            if st["why"] is not None and not st["forwarded"]:
                bits = (mask or 0) & SIG_BITS
                # the driver caught a signal itself: its handler of that signal is reset (SA_RESETHAND), the
                # other one still installed -- or both gone after they were seen installed. None more then.
                if mask is not None and bits != SIG_BITS and (st["armed"] or bits != 0):
                    st["forwarded"] = True
                elif time.time() - st["at"] >= FORWARD_AFTER_S:
                    st["forwarded"] = True
                    try:
                        os.kill(proc.pid, signal.SIGTERM)
                    except ProcessLookupError:
                        pass
            time.sleep(0.1)
    finally:
        signal.signal(signal.SIGTERM, old[0])
        signal.signal(signal.SIGINT, old[1])
    return status, ru, st["why"]


def _run_job_once(directory):
    """Run (or continue) one job; write result.json when its outcome is known. Exit code 0 unless the job
    spec is missing (the job's own outcome is in result.json, also when the driver failed)."""
    spec = read_json(os.path.join(directory, "job.json"))
    if spec is None:
        sys.stderr.write("study: no job.json in %s\n" % directory)
        return 2
    force = os.environ.get(ENV_FORCE) == "1"
    state = job_state(spec)
    tag = spec["name"]
    if state == "done" and not force:
        print("skip %s (done)" % tag)
        return 0
    v = os.environ.get(ENV_DEADLINE, "")
    deadline = float(v) if v else None
    if deadline is not None and time.time() >= deadline:
        print("not started %s (deadline passed)" % tag)
        return 0
    h5 = os.path.join(directory, "run.h5")
    restart = os.path.join(directory, "run.restart")
    prev = read_json(os.path.join(directory, "segments.json")) or []
    extra = ["--out", h5]
    if state == "interrupted" and not force:
        extra += ["--restart", restart, "--overwrite"]
    elif os.path.exists(h5):
        extra += ["--overwrite"]
    if force or state != "interrupted":
        prev = []
    argv = [spec["driver"]] + spec["args"] + extra
    command = " ".join(shlex.quote(x) for x in argv)
    driver_sha = sha256_file(spec["driver"])  # of the executable as started
    log = open(os.path.join(directory, "driver.log"), "a")
    log.write("\n# %s UTC on %s: %s\n" % (dt.datetime.now(dt.timezone.utc).strftime("%Y-%m-%d %H:%M:%S"),
                                           socket.gethostname(), command))
    log.flush()
    t0 = time.time()
    # own session: a signal sent to this wrapper's process group (GNU parallel, Ctrl-C) does not reach the
    # driver; the wrapper forwards one SIGTERM (the driver then writes its restart file) unless the driver
    # already caught one itself (Slurm signals every process of a job): a second signal would end the driver
    # at once (SA_RESETHAND), without its restart file.
    try:
        proc = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    except OSError as e:
        log.close()
        result = {"name": spec["name"], "coords": spec["coords"], "options": spec["options"], "args": spec["args"],
                  "command": command, "driver": spec["driver"], "driver_sha256": driver_sha, "rc": None,
                  "final": False, "status": "driver not started: %s" % e, "attrs": {}}
        write_json(os.path.join(directory, "result.json"), result)
        print("failed %s: %s" % (tag, result["status"]))
        return 0
    status, ru, why = _wait_forwarding_signals(proc, deadline)
    proc.returncode = os.waitstatus_to_exitcode(status)
    rc = proc.returncode if proc.returncode >= 0 else 128 - proc.returncode
    elapsed = time.time() - t0
    log.close()
    seg = {"rc": rc, "elapsed_s": elapsed, "max_rss_kib": ru.ru_maxrss, "cpu_s": ru.ru_utime + ru.ru_stime,
           "stopped_by": why, "restart": "--restart" in extra, "host": socket.gethostname(),
           "slurm_job": ("%s_%s" % (os.environ["SLURM_ARRAY_JOB_ID"], os.environ.get("SLURM_ARRAY_TASK_ID", ""))
                         if "SLURM_ARRAY_JOB_ID" in os.environ else os.environ.get("SLURM_JOB_ID"))}
    segments = prev + [seg]
    write_json(os.path.join(directory, "segments.json"), segments)
    result = {"name": spec["name"], "coords": spec["coords"], "options": spec["options"], "args": spec["args"],
              "command": command, "driver": spec["driver"], "driver_sha256": driver_sha,
              "runner_git_commit": git_commit(), "rc": rc, "final": rc in sl.FINAL_RC, "segments": segments,
              "max_rss_kib": max([s["max_rss_kib"] for s in segments if s.get("max_rss_kib")] or [None]),
              "elapsed_s": sum(s["elapsed_s"] for s in segments),
              "cpu_s": (sum(s["cpu_s"] for s in segments) if all(s.get("cpu_s") is not None for s in segments)
                        else None),
              "attrs": {}, "force_sha256": None}
    if rc == 2 and "--restart" in extra:
        # a refused restart (another driver version, damaged file): start again from scratch
        os.replace(restart, restart + ".refused")
        result["final"] = False
        result["restart_refused"] = True
    # With --overwrite (a continued leg, or a rerun beside an earlier result) the driver writes beside the
    # earlier file, under run.partial.h5, and renames it onto run.h5 only when the run completes: a leg that
    # ended otherwise (stopped by a health check, interrupted, crashed) left its own file there. It is this
    # leg's outcome (a continued leg's file holds the whole force series: the restart file carries the
    # earlier samples), not the earlier run.h5. A refused start (exit 2) writes nothing; a staged file older
    # than this leg is an earlier leg's.
    staged = os.path.join(directory, "run.partial.h5")
    if ("--overwrite" in extra and rc not in (0, 2) and os.path.exists(staged)
            and os.path.getmtime(staged) >= t0):
        h5 = staged
        result["run_file"] = "run.partial.h5"
    if os.path.exists(h5):
        attrs, fsha, why = _read_run(h5)
        if attrs is not None:
            result["attrs"], result["force_sha256"] = attrs, fsha
            result["status"] = attrs.get("status")
        else:
            result["status"] = "unreadable run file: " + why
    if rc == 2 and result["final"]:
        with open(os.path.join(directory, "driver.log"), errors="replace") as fh:
            msg = [ln for ln in fh.read().splitlines() if "error" in ln or "cutcompare:" in ln]
        result["status"] = "refused: " + (msg[-1].strip() if msg else "exit 2")
    elif rc not in (0, 3) and not str(result.get("status", "")).startswith("interrupted"):
        result["status"] = "exit %s%s" % (rc, " (%s)" % why if why else "")
    write_json(os.path.join(directory, "result.json"), result)
    print("%s %s: rc %s, %s, %.1f s" % ("finished" if result["final"] else "stopped", tag, rc,
                                        result.get("status"), elapsed), flush=True)
    return 0


# ------------------------------------------------------------------------------------------------ engines
def run_parallel(jobs_file, n_jobs, serial, env):
    if serial:
        with open(jobs_file) as fh:
            lines = [ln.strip() for ln in fh if ln.strip()]
        for ln in lines:
            if env.get(ENV_DEADLINE) and time.time() >= float(env[ENV_DEADLINE]):
                print("deadline passed: the remaining jobs are not started")
                break
            subprocess.call(ln, shell=True, env=env)
        return 0
    par = shutil.which("parallel")
    if par is None:
        sys.stderr.write("study: GNU parallel is not installed. Install it (Debian: apt-get install -y parallel) "
                         "or run the jobs one after the other with --serial.\n")
        return EXIT_NO_ENGINE
    joblog = os.path.join(os.path.dirname(jobs_file), "joblog.txt")
    # one SIGTERM and 60 s to write the restart file if parallel itself is interrupted
    cmd = [par, "--will-cite", "--jobs", str(n_jobs), "--line-buffer", "--joblog", joblog,
           "--termseq", "TERM,60000,KILL,25", "-a", jobs_file]
    print("running: %s" % " ".join(shlex.quote(c) for c in cmd), flush=True)
    return subprocess.call(cmd, env=env)


def write_slurm(path, jobs, jobs_file, out, name, time_min=None, extra=()):
    """A Slurm array script: task i runs line i+1 of jobs_file (a frozen copy of the job lines)."""
    known = [read_json(os.path.join(j["dir"], "result.json")) for j in jobs]
    rss = [r["max_rss_kib"] for r in known if r and r.get("max_rss_kib")]
    threads = max([int(j["options"].get("threads", 1)) for j in jobs] or [1])
    L = ["#!/bin/bash",
         "# Slurm array of the cutcompare study %s: task i runs line i+1 of" % name,
         "# %s (the lines GNU parallel runs, frozen for this script)." % jobs_file,
         "# Generated by bench/study/study.py slurm; the paths are absolute, so generate it on the cluster's",
         "# checkout. Collect with: bench/study/study.py collect <study file> (safe while tasks run).",
         "#SBATCH --job-name=cutcompare-%s" % name,
         "#SBATCH --array=0-%d" % (len(jobs) - 1),
         "#SBATCH --ntasks=1",
         "#SBATCH --cpus-per-task=%d" % threads,
         "#SBATCH --output=%s/slurm-%%A_%%a.out" % os.path.dirname(path)]
    if time_min:
        L.append("#SBATCH --time=%d" % time_min)
    if rss:
        L.append("# memory [MiB]: 4 x the largest peak RSS of the jobs already run")
        L.append("#SBATCH --mem=%dM" % max(256, int(math.ceil(4 * max(rss) / 1024.0))))
    L += ["#SBATCH %s" % e for e in extra]
    L += ["set -euo pipefail",
          "line=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" %s)" % shlex.quote(jobs_file),
          "[ -n \"$line\" ] || { echo \"no job line for task $SLURM_ARRAY_TASK_ID\" >&2; exit 1; }",
          "exec bash -c \"$line\""]
    write_text(path, "\n".join(L) + "\n")
    os.chmod(path, 0o755)


# ------------------------------------------------------------------------------------------------ collect
def collect(jobs, study, out, fig_dir, command):
    """Read every job's result.json (never a run file or a job file: safe while jobs run) and write
    study.csv, study.md, study.json and one figure per swept parameter. Returns (rows, ci columns, figures)."""
    results = {j["name"]: normalise(read_json(os.path.join(j["dir"], "result.json"))) for j in jobs}
    results = {k: (r if same_job(r, j) else None) for j, (k, r) in zip(jobs, results.items())}
    rows, ci_cols = sl.table_rows(jobs, results)
    for j, row in zip(jobs, rows):
        if row["outcome"] == sl.NOT_RUN and os.path.exists(os.path.join(j["dir"], "run.restart")):
            row["outcome"], row["reason"] = sl.INTERRUPTED, "resumable from its restart file"
    keys = list(rows[0].keys()) if rows else []
    buf = [",".join(keys)]
    for r in rows:
        buf.append(",".join(_csv_cell(sl.csv_text(r[k])) for k in keys))
    write_text(os.path.join(out, "study.csv"), "\n".join(buf) + "\n")
    figs = figures(rows, jobs, ci_cols, fig_dir)
    md = markdown(study, rows, jobs, ci_cols, figs, out, command)
    write_text(os.path.join(out, "study.md"), md)
    write_json(os.path.join(out, "study.json"), {"study": study["name"], "command": command, "rows": rows,
                                                 "ci_columns": ci_cols, "swept": sl.swept(jobs)})
    return rows, ci_cols, figs


def _csv_cell(s):
    if any(c in s for c in ',"\n'):
        return '"' + s.replace('"', '""') + '"'
    return s


def read_csv(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def markdown(study, rows, jobs, ci_cols, figs, out, command):
    now = dt.datetime.now(dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    coords = list(dict.fromkeys(k for j in jobs for k in j["coords"]))
    counts = {}
    for r in rows:
        key = r["outcome"].split(" (")[0]
        counts[key] = counts.get(key, 0) + 1
    L = ["# Study %s" % study["name"], ""]
    if study["description"]:
        L += [study["description"], ""]
    L.append("Generated %s by `%s`; %d jobs: %s." % (now, command, len(rows), ", ".join(
        "%d %s" % (n, k) for k, n in sorted(counts.items()))))
    shas = sorted({r["driver_sha256"] for r in rows if r.get("driver_sha256")})
    commits = sorted({str(r["git_commit"]) for r in rows if r.get("git_commit")})
    if shas:
        L += ["", "Driver executable sha256 %s; built from git commit %s%s." % (
            ", ".join(s[:12] for s in shas), ", ".join(commits) or "unknown",
            " — WARNING: the jobs ran %d different executables, so their results and wall times are not "
            "comparable" % len(shas) if len(shas) > 1 else "")]
    if ci_cols:
        L += ["", "Confidence intervals: the run files carry %s (95 %%), shown as ± in the table and as error "
              "bars." % ", ".join("`%s`" % c for c in ci_cols)]
    else:
        L += ["", "Confidence intervals: none of the run files carries a `*ci95*` root attribute (the driver "
              "that wrote them computes no confidence interval, or, where only `*_ci95_block_samples` is "
              "there, the steady window held fewer than 4 blocks), so the table has no CI columns."]
    L += [""]
    head = coords + ["outcome", "Fc [N]", "Ff [N]", "chip t [mm]", "chip l [mm]", "contact [mm]", "wall [s]",
                     "reason"]
    cells = []
    for r in rows:
        def pm(col):
            v = sl.fmt(r[col], "%.1f")
            ci = next((c for c in ci_cols if c.startswith(col.split("_")[0] + "_")), None)
            if v and ci and r.get(ci) is not None:
                v += " ± %.1f" % r[ci]
            return v
        cells.append([sl.fmt(r[k], "%g") for k in coords] + [
            r["outcome"], pm("Fc_N"), pm("Ff_N"), sl.fmt(r["chip_thickness_mm"], "%.3f"),
            sl.fmt(r["chip_length_mm"], "%.3f"), sl.fmt(r["contact_length_mm"], "%.3f"),
            sl.fmt(r["wall_s"], "%.1f"), r["reason"].replace("|", "/")])
    L.append(cclib.md_table(head, cells))
    bad = [r for r in rows if r["outcome"] != sl.COMPLETED]
    L += ["", "Not counted (no result values are taken from these jobs): %s." % (
        "none" if not bad else "; ".join("`%s` %s%s" % (r["job"], r["outcome"], (": " + r["reason"]) if r["reason"]
                                                       else "") for r in bad))]
    L += ["", "Fc, Ff: the driver's means over its steady window (`Fc_mean_N`, `Ff_mean_N`); chip metrics: "
          "the driver's, from the final state (README \"Output\"); wall: the driver's `wall_s`. Results come "
          "only from jobs whose driver exited 0 with status `completed`. Per job: command, executable sha256, "
          "git commits and segments in `<job>/result.json`; the full-precision table is `study.csv`."]
    for f in figs:
        L += ["", "![%s](%s)" % (os.path.basename(f), os.path.relpath(f, out))]
    return "\n".join(L) + "\n"


def _is_num(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def figures(rows, jobs, ci_cols, fig_dir):
    """One figure per swept parameter: Fc and Ff of the completed jobs against it, one line per combination
    of the other swept parameters (numeric axis when every value is a number, else categories)."""
    params = sl.swept(jobs)
    if not params:
        return []
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    os.makedirs(fig_dir, exist_ok=True)
    paths = []
    for p in params:
        others = [q for q in params if q != p]
        vals = list(dict.fromkeys(r[p] for r in rows if r[p] is not None))
        numeric = all(_is_num(v) for v in vals)
        pos = (lambda v: float(v)) if numeric else (lambda v: vals.index(v))
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
        groups = {}
        for r in rows:
            if r["outcome"] == sl.COMPLETED and r[p] is not None:
                groups.setdefault(tuple(r[q] for q in others), []).append(r)
        for ax, col, lab in ((axes[0], "Fc_N", "Fc [N]"), (axes[1], "Ff_N", "Ff [N]")):
            ci = next((c for c in ci_cols if c.startswith(col.split("_")[0] + "_")), None)
            for key, pts in groups.items():
                pts = sorted([x for x in pts if x[col] is not None], key=lambda x: pos(x[p]))
                if not pts:
                    continue
                name = ", ".join("%s=%s" % (q, sl.fmt(v, "%g")) for q, v in zip(others, key) if v is not None)
                yerr = [x.get(ci) or 0.0 for x in pts] if ci else None
                ax.errorbar([pos(x[p]) for x in pts], [x[col] for x in pts], yerr=yerr, marker="o", capsize=3,
                            label=name or None)
            if not numeric:
                ax.set_xticks(range(len(vals)))
                ax.set_xticklabels([str(v) for v in vals])
            ax.set_xlabel(p)
            ax.set_ylabel(lab)
            ax.grid(True, alpha=0.3)
            if ax.get_legend_handles_labels()[0] and others:
                ax.legend(fontsize=7)
            if not groups:
                ax.text(0.5, 0.5, "no completed job", ha="center", va="center", transform=ax.transAxes)
        n_bad = sum(1 for r in rows if r["outcome"] != sl.COMPLETED)
        fig.suptitle("%s: Fc and Ff vs %s (%d completed jobs%s)" % (
            jobs[0]["study"], p, sum(len(v) for v in groups.values()),
            "; %d not counted" % n_bad if n_bad else ""))
        fig.tight_layout()
        path = os.path.join(fig_dir, "fig_%s.png" % sl._slug(p))
        # a private temporary name: two collectors (a running study's and a user's) may draw at once
        tmp = "%s.tmp%d.png" % (path, os.getpid())
        fig.savefig(tmp, dpi=110)
        os.replace(tmp, path)
        plt.close(fig)
        paths.append(path)
    return paths


# ------------------------------------------------------------------------------------------------ from Python
def run_study(study, out, driver, jobs=1, force=False, figures_too=False):
    """Plan, run and collect a validated study (studylib.validate) from another script: GNU parallel when
    jobs > 1 and it is installed, else one job after the other. Writes <out>/study.toml, the study as a file,
    so that `study.py list|collect <out>/study.toml --out <out>` works on it. Returns (jobs, rows) with
    rows as collect's (one per job: outcome, reason, results of the completed jobs)."""
    if not (os.path.isfile(driver) and os.access(driver, os.X_OK)):
        raise BadInput("driver not found or not executable: %s (build it: cmake --build build --target "
                       "cutcompare, or pass --driver)" % driver)
    out = os.path.abspath(out)
    driver = os.path.abspath(driver)
    planned = plan(study, out, driver)
    jobs_file = write_job_files(planned, out, force)
    write_text(os.path.join(out, "study.toml"), sl.to_toml(study))
    env = dict(os.environ)
    env.pop(ENV_DEADLINE, None)
    env[ENV_FORCE] = "1" if force else "0"
    serial = jobs <= 1 or shutil.which("parallel") is None
    run_parallel(jobs_file, jobs, serial, env)
    command = "/usr/bin/python3 bench/study/study.py collect %s --out %s" % (
        shlex.quote(os.path.join(out, "study.toml")), shlex.quote(out))
    if figures_too:
        rows = collect(planned, study, out, out, command)[0]
    else:
        results = {j["name"]: normalise(read_json(os.path.join(j["dir"], "result.json"))) for j in planned}
        rows = sl.table_rows(planned, {j["name"]: (results[j["name"]] if same_job(results[j["name"]], j) else None)
                                       for j in planned})[0]
    return planned, rows


# ------------------------------------------------------------------------------------------------ main
def parse_deadline(s):
    """'HH:MM' (UTC, today) or an ISO date-time (UTC when no zone) -> epoch seconds."""
    if s is None:
        return None
    now = dt.datetime.now(dt.timezone.utc)
    try:
        if len(s) <= 5 and ":" in s:
            hh, mm = (int(x) for x in s.split(":"))
            d = now.replace(hour=hh, minute=mm, second=0, microsecond=0)
        else:
            d = dt.datetime.fromisoformat(s)
            if d.tzinfo is None:
                d = d.replace(tzinfo=dt.timezone.utc)
    except ValueError:
        raise BadInput("--deadline %r: use HH:MM (UTC) or an ISO date-time" % s)
    return d.timestamp()


def build_parser():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--run-job", metavar="DIR", help=argparse.SUPPRESS)
    sub = ap.add_subparsers(dest="cmd")

    def common(p):
        p.add_argument("study", help="study file (TOML)")
        p.add_argument("--driver", default=DEFAULT_DRIVER, help="cutcompare executable (default build/drivers/cutcompare)")
        p.add_argument("--out", help="study directory (default runs/study/<study name>)")
        p.add_argument("--figures", help="directory of the figures (default: the study directory)")
    p = sub.add_parser("list", help="print the jobs with their state; runs nothing")
    common(p)
    p = sub.add_parser("run", help="run the jobs on this machine through GNU parallel, then collect")
    common(p)
    p.add_argument("--jobs", type=int, default=2, help="jobs at once (default 2), 1..1024")
    p.add_argument("--serial", action="store_true", help="one job after the other, without GNU parallel")
    p.add_argument("--deadline", help="HH:MM UTC or ISO time: no job starts after it; running jobs get SIGTERM "
                                      "(they write a restart file and continue on the next run)")
    p.add_argument("--force", action="store_true", help="rerun jobs that already have a result")
    p = sub.add_parser("slurm", help="write a Slurm array script over the jobs still to run (and submit it)")
    common(p)
    p.add_argument("--submit", action="store_true", help="submit it with sbatch and print the job id")
    p.add_argument("--time-min", type=int, help="#SBATCH --time per task [min] (default: the partition's)")
    p.add_argument("--sbatch", action="append", default=[], metavar="ARG",
                   help="extra #SBATCH line, e.g. --sbatch=--partition=short (repeatable)")
    p = sub.add_parser("collect", help="write the table and figures from the results so far (safe while jobs run)")
    common(p)
    p = sub.add_parser("compare", help="compare the deterministic columns of two study.csv tables")
    p.add_argument("a")
    p.add_argument("b")
    return ap


def main(argv=None):
    ap = build_parser()
    a = ap.parse_args(argv)
    if a.run_job:
        return run_job(os.path.abspath(a.run_job))
    if a.cmd is None:
        ap.print_help()
        return EXIT_BAD_INPUT
    try:
        return _main(a, argv)
    except (BadInput, sl.StudyError) as e:
        sys.stderr.write("study: error: %s\n" % e)
        return EXIT_BAD_INPUT


def _main(a, argv):
    if a.cmd == "compare":
        ta, tb = read_csv(a.a), read_csv(a.b)
        if not ta or not tb:
            raise BadInput("compare: %s has no rows" % (a.a if not ta else a.b))
        cols = [c for c in ta[0] if c not in sl.NONDETERMINISTIC]
        other = [c for c in tb[0] if c not in sl.NONDETERMINISTIC]
        if cols != other:
            print("the tables have different columns: %s vs %s" % (cols, other))
            return 1
        diffs = sl.compare_tables(ta, tb, cols)
        if diffs:
            print("%d difference(s):\n  %s" % (len(diffs), "\n  ".join(diffs)))
            return 1
        print("equal: %d jobs, columns %s" % (len(ta), ", ".join(cols)))
        return 0
    study = sl.load_study(a.study)
    out = os.path.abspath(a.out or os.path.join(REPO, "runs", "study", study["name"]))
    driver = os.path.abspath(a.driver)
    jobs = plan(study, out, driver)
    command = "/usr/bin/python3 bench/study/study.py " + " ".join(
        shlex.quote(x) for x in (argv if argv is not None else sys.argv[1:]))
    fig_dir = os.path.abspath(a.figures) if a.figures else out
    if a.cmd == "list":
        print("# %d jobs of study %s; driver %s; output %s" % (len(jobs), study["name"], driver, out))
        print("# swept: %s" % (", ".join(sl.swept(jobs)) or "nothing"))
        for j in jobs:
            print("%-11s %s %s --out %s" % (job_state(j), driver, " ".join(j["args"]),
                                            os.path.join(j["dir"], "run.h5")))
        return 0
    if a.cmd == "collect":  # reads results only: the job files of a study that may be running stay as they are
        rows, ci, figs = collect(jobs, study, out, fig_dir, command)
        _print_summary(rows, out, figs)
        return 0
    if not (os.path.isfile(driver) and os.access(driver, os.X_OK)):
        raise BadInput("--driver %s: not found or not executable (build it: cmake --build build --target "
                       "cutcompare, or pass --driver)" % driver)
    if a.cmd == "run":
        if not 1 <= a.jobs <= 1024:
            raise BadInput("--jobs %d: allowed 1..1024" % a.jobs)
        dl = parse_deadline(a.deadline)
        env = dict(os.environ)
        env.pop(ENV_DEADLINE, None)
        if dl is not None:
            env[ENV_DEADLINE] = repr(dl)
        env[ENV_FORCE] = "1" if a.force else "0"
        with run_lock(out):
            jobs_file = write_job_files(jobs, out, a.force)
            rc = run_parallel(jobs_file, a.jobs, a.serial, env)
        if rc == EXIT_NO_ENGINE:
            return rc
        rows, ci, figs = collect(jobs, study, out, fig_dir, command)
        _print_summary(rows, out, figs)
        return 0
    if a.cmd == "slurm":
        if a.time_min is not None and a.time_min < 1:
            raise BadInput("--time-min %d: allowed >= 1" % a.time_min)
        with run_lock(out):
            write_job_files(jobs, out)
        todo = [j for j in jobs if job_state(j) != "done"]
        if not todo:
            print("nothing to run: every job of %s has a final result (to rerun one, remove its result.json)"
                  % study["name"])
            return 0
        sdir = os.path.join(out, "slurm")
        os.makedirs(sdir, exist_ok=True)
        stamp = dt.datetime.now(dt.timezone.utc).strftime("%Y%m%dT%H%M%S") + "-%d" % os.getpid()
        frozen = write_job_list(todo, os.path.join(sdir, "array-%s.jobs.txt" % stamp))
        script = os.path.join(sdir, "array-%s.sbatch" % stamp)
        write_slurm(script, todo, frozen, out, study["name"], a.time_min, a.sbatch)
        print("wrote %s (%d array tasks over %s)" % (script, len(todo), frozen))
        if a.submit:
            sb = shutil.which("sbatch")
            if sb is None:
                sys.stderr.write("study: sbatch not found: submit %s on the cluster\n" % script)
                return EXIT_NO_ENGINE
            p = subprocess.run([sb, "--parsable", script], capture_output=True, text=True)
            if p.returncode != 0:
                sys.stderr.write("study: sbatch failed (exit %d): %s\n" % (p.returncode, p.stderr.strip()))
                return EXIT_NO_ENGINE
            print("submitted job %s" % p.stdout.strip().split(";")[0])
        return 0
    raise BadInput("unknown command %s" % a.cmd)


def _print_summary(rows, out, figs):
    n = {}
    for r in rows:
        n[r["outcome"]] = n.get(r["outcome"], 0) + 1
    print("%d jobs: %s" % (len(rows), ", ".join("%d %s" % (v, k) for k, v in sorted(n.items()))))
    for r in rows:
        if r["outcome"] != sl.COMPLETED:
            print("  not counted: %s: %s%s" % (r["job"], r["outcome"], (": " + r["reason"]) if r["reason"] else ""))
    print("wrote %s/study.{csv,md,json}%s" % (out, "".join(", " + f for f in figs)))


if __name__ == "__main__":
    sys.exit(main())
