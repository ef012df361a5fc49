#!/usr/bin/python3
"""The study file and the result table of the study runner (issue 19): pure functions, no driver, no engine.

Study file (TOML)
-----------------
    [study]                       # optional
    name = "cf-rake"              # used in titles and the Slurm job name (default: the file's stem)
    description = "..."
    job-dir = "{scene}/r{resolution:03d}"   # optional template of a job's directory (default: see job_name)

    [base]                        # driver options of every job: the long names without "--"
    scene = "orthogonal"          # value: string, integer, float or boolean (true = the flag, false = absent)
    threads = 1

    [grid]                        # the swept options: each a non-empty list; the jobs are the product
    cf = [0, 0.1, 0.17, 0.3]
    rake-deg = [5, 17.5, 30]

    [[grid]]                      # or several blocks: the jobs are the union of their products, in order
    ...                           # (e.g. FE at every CF, and SPH.NO.F, which takes no --cf, once)

    [[set]]                       # options added to the jobs that match `when` (not grid coordinates)
    when = { scene = "rotational" }
    options = { t-end-ms = 0.214 }

    [[exclude]]                   # drop the jobs that match every key (a value or a list of values)
    rake-deg = 30
    resolution = [4, 5]

A job's options are base, then its grid point, then every matching [[set]] in order (a later value replaces
an earlier one). Matching (when, exclude) compares the job's base + grid options. Two grid points that give
the same options are one job. The grid coordinates of a job are the grid keys; a parameter is "swept" when
it takes more than one value over the jobs (each swept parameter gets a figure).

Results
-------
RESULT_COLUMNS are the deterministic outputs of a run (the driver's force series are bit-identical for
given inputs and executable): two engines running the same study with the same executable must give equal
values in these columns. COST_COLUMNS (wall time, CPU, memory) and provenance differ between runs and are
never compared. Only a job whose driver exited 0 with status "completed" has result values; every other
outcome is listed with its reason and its values stay empty.
"""
import math
import os
import re
import tomllib

STUDY_KEYS = {"name", "description", "job-dir"}
TOP_KEYS = {"study", "base", "grid", "set", "exclude"}
# options the runner sets itself, per job
RESERVED_OPTIONS = {"out", "overwrite", "restart", "config", "help", "version"}
OPTION_NAME = re.compile(r"^[a-z][a-z0-9-]*$")

COMPLETED = "completed"
UNSTABLE = "unstable (exit 3)"
REFUSED = "refused (exit 2)"
INTERRUPTED = "interrupted"
FAILED = "failed"
NOT_RUN = "not run"
FINAL_RC = (0, 2, 3)  # outcomes that a rerun would reproduce: completed, refused, stopped by a health check

# (column, root attribute of the run file, unit/meaning) of the deterministic results
RESULT_ATTRS = (("Fc_N", "Fc_mean_N", "mean cutting force over the steady window [N]"),
                ("Ff_N", "Ff_mean_N", "mean feed (thrust) force over the steady window [N]"),
                ("chip_thickness_mm", "chip_thickness_m", "chip thickness, final state [mm]"),
                ("chip_length_mm", "chip_length_m", "chip length, final state [mm]"),
                ("contact_length_mm", "contact_length_m", "tool-chip contact length, final state [mm]"),
                ("rake_standoff_mm", "rake_standoff_m", "median gap chip - rake face, final state [mm]"),
                ("Fc_slope_N_per_ms", "Fc_slope_N_per_ms", "least-squares drift of Fc over the steady window [N/ms]"),
                ("Ff_slope_N_per_ms", "Ff_slope_N_per_ms", "least-squares drift of Ff over the steady window [N/ms]"),
                ("steady", "steady", "is the window mean a steady value: yes / no / n/a (docs/numerics.md §5.5)"),
                ("n_particles", "n_particles", "particles [count]"),
                ("n_steps", "n_steps", "time steps [count]"),
                ("force_sha256", None, "sha256 of the force series t_s, Fc_N, Ff_N (bit identity)"))
MM_COLUMNS = {"chip_thickness_mm", "chip_length_mm", "contact_length_mm", "rake_standoff_mm"}
COST_COLUMNS = ("wall_s", "cpu_s", "max_rss_mib")
CI_PATTERN = re.compile(r"ci95", re.IGNORECASE)


class StudyError(ValueError):
    """A study file the runner cannot use (exit 2); the message names the field."""


# ------------------------------------------------------------------------------------------------ values
def check_value(where, v):
    if isinstance(v, bool) or isinstance(v, int) or isinstance(v, str):
        return v
    if isinstance(v, float):
        if not math.isfinite(v):
            raise StudyError("%s: %r is not a finite number" % (where, v))
        return v
    raise StudyError("%s: %r is not a string, number or boolean" % (where, v))


def value_text(v):
    """The command-line text of an option value: integers as written, floats shortest round-trip (repr)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def same_value(a, b):
    """Option values compare by their command-line text after numeric normalisation (0 == 0.0)."""
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b or (isinstance(a, bool) and isinstance(b, bool) and a == b)
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return float(a) == float(b)
    return value_text(a) == value_text(b)


def option_args(options):
    """Driver arguments of an option dict (in its order): --name value; true = the flag alone; false = absent."""
    args = []
    for k, v in options.items():
        if v is True:
            args.append("--" + k)
        elif v is False:
            continue
        else:
            args += ["--" + k, value_text(v)]
    return args


def args_options(args):
    """Inverse of option_args for a list of '--name [value]' (a value never starts with '--')."""
    out = {}
    i = 0
    while i < len(args):
        a = args[i]
        if not a.startswith("--"):
            raise ValueError("argument %r is not an option" % a)
        if i + 1 < len(args) and not args[i + 1].startswith("--"):
            out[a[2:]] = args[i + 1]
            i += 2
        else:
            out[a[2:]] = True
            i += 1
    return out


def same_options(a, b):
    """Two option dicts give the same driver run (values compared by same_value; false flags = absent)."""
    a = {k: v for k, v in a.items() if v is not False}
    b = {k: v for k, v in b.items() if v is not False}
    if set(a) != set(b):
        return False
    return all(same_value(_num(a[k]), _num(b[k])) for k in a)


def _num(v):
    """'0.17' -> 0.17 (so that options read back from a command line compare with the study's numbers)."""
    if isinstance(v, str):
        try:
            return int(v)
        except ValueError:
            try:
                return float(v)
            except ValueError:
                return v
    return v


# ------------------------------------------------------------------------------------------------ loading
def _options_table(where, table):
    if not isinstance(table, dict):
        raise StudyError("%s: must be a table of driver options" % where)
    out = {}
    for k, v in table.items():
        if not OPTION_NAME.match(k):
            raise StudyError("%s.%s: not a driver option name (lower case, digits, '-', no leading '--')"
                             % (where, k))
        if k in RESERVED_OPTIONS:
            raise StudyError("%s.%s: set by the runner per job; allowed: any other driver option" % (where, k))
        out[k] = check_value("%s.%s" % (where, k), v)
    return out


def _rule(where, table):
    """A match rule: option -> list of allowed values."""
    if not isinstance(table, dict) or not table:
        raise StudyError("%s: must be a non-empty table of option = value or [values]" % where)
    out = {}
    for k, v in table.items():
        vals = v if isinstance(v, list) else [v]
        if not vals:
            raise StudyError("%s.%s: empty list matches nothing" % (where, k))
        out[k] = [check_value("%s.%s" % (where, k), x) for x in vals]
    return out


def parse_study(text, name="study"):
    """Parse and validate a study file's text; returns a dict with name, description, job_dir, base,
    grids (list of {option: [values]}), sets (list of (when, options)), excludes (list of rules)."""
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise StudyError("not valid TOML: %s" % e)
    return validate(doc, name)


def validate(doc, name="study"):
    """Validate a study given as the dict a study file parses to (the same keys); returns parse_study's dict."""
    unknown = sorted(set(doc) - TOP_KEYS)
    if unknown:
        raise StudyError("unknown top-level key(s) %s; allowed: %s" % (", ".join(unknown), ", ".join(sorted(TOP_KEYS))))
    st = doc.get("study", {})
    if not isinstance(st, dict):
        raise StudyError("[study]: must be a table")
    bad = sorted(set(st) - STUDY_KEYS)
    if bad:
        raise StudyError("[study]: unknown key(s) %s; allowed: %s" % (", ".join(bad), ", ".join(sorted(STUDY_KEYS))))
    out = {"name": str(st.get("name", name)), "description": str(st.get("description", "")),
           "job_dir": st.get("job-dir")}
    if out["job_dir"] is not None and not isinstance(out["job_dir"], str):
        raise StudyError("[study] job-dir: must be a string template such as \"{scene}/r{resolution:03d}\"")
    if not re.match(r"^[A-Za-z0-9._-]+$", out["name"]):
        raise StudyError("[study] name: %r: use letters, digits, '.', '_', '-'" % out["name"])
    out["base"] = _options_table("[base]", doc.get("base", {}))
    grids = doc.get("grid")
    if grids is None:
        raise StudyError("[grid]: missing; give at least one swept option, e.g. resolution = [6, 10]")
    if isinstance(grids, dict):
        grids = [grids]
    out["grids"] = []
    for i, g in enumerate(grids):
        where = "[[grid]] #%d" % (i + 1) if len(grids) > 1 else "[grid]"
        if not isinstance(g, dict) or not g:
            raise StudyError("%s: must be a non-empty table of option = [values]" % where)
        block = {}
        for k, vals in g.items():
            if not OPTION_NAME.match(k) or k in RESERVED_OPTIONS:
                raise StudyError("%s.%s: not a driver option the runner can sweep" % (where, k))
            if not isinstance(vals, list) or not vals:
                raise StudyError("%s.%s: must be a non-empty list of values, e.g. %s = [6, 10]" % (where, k, k))
            vals = [check_value("%s.%s" % (where, k), v) for v in vals]
            if any(isinstance(v, bool) for v in vals) and not all(isinstance(v, bool) for v in vals):
                raise StudyError("%s.%s: mixes booleans with other values" % (where, k))
            block[k] = vals
        out["grids"].append(block)
    out["sets"] = []
    for i, s in enumerate(doc.get("set", [])):
        where = "[[set]] #%d" % (i + 1)
        if not isinstance(s, dict) or set(s) - {"when", "options"} or "options" not in s:
            raise StudyError("%s: needs `options = {...}` and optionally `when = {...}`, nothing else" % where)
        when = _rule(where + " when", s["when"]) if "when" in s else {}
        out["sets"].append((when, _options_table(where + " options", s["options"])))
    out["excludes"] = [_rule("[[exclude]] #%d" % (i + 1), e) for i, e in enumerate(doc.get("exclude", []))]
    if not isinstance(doc.get("exclude", []), list) or not isinstance(doc.get("set", []), list):
        raise StudyError("exclude and set are arrays of tables: write [[exclude]] / [[set]]")
    return out


def _toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return value_text(v)
    if isinstance(v, str):
        return '"%s"' % v.replace("\\", "\\\\").replace('"', '\\"')
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join("%s = %s" % (k, _toml_value(x)) for k, x in v.items()) + " }"
    raise TypeError(v)


def to_toml(study):
    """A study file's text for a validated study (parse_study(to_toml(s)) == s)."""
    L = ["[study]", "name = %s" % _toml_value(study["name"])]
    if study["description"]:
        L.append("description = %s" % _toml_value(study["description"]))
    if study["job_dir"]:
        L.append("job-dir = %s" % _toml_value(study["job_dir"]))
    L += ["", "[base]"] + ["%s = %s" % (k, _toml_value(v)) for k, v in study["base"].items()]
    for g in study["grids"]:
        L += ["", "[[grid]]"] + ["%s = %s" % (k, _toml_value(v)) for k, v in g.items()]
    for when, opts in study["sets"]:
        L += ["", "[[set]]"] + (["when = %s" % _toml_value({k: v for k, v in when.items()})] if when else [])
        L.append("options = %s" % _toml_value(opts))
    for rule in study["excludes"]:
        L += ["", "[[exclude]]"] + ["%s = %s" % (k, _toml_value(v)) for k, v in rule.items()]
    return "\n".join(L) + "\n"


def load_study(path):
    try:
        with open(path, "rb") as fh:
            text = fh.read().decode("utf-8")
    except OSError as e:
        raise StudyError("cannot read %s: %s" % (path, e))
    except UnicodeDecodeError:
        raise StudyError("%s is not UTF-8 text" % path)
    try:
        return parse_study(text, os.path.splitext(os.path.basename(path))[0])
    except StudyError as e:
        raise StudyError("%s: %s" % (path, e))


# ------------------------------------------------------------------------------------------------ jobs
def matches(rule, options):
    """True when options hold, for every key of the rule, one of its values."""
    for k, vals in rule.items():
        if k not in options:
            return False
        if not any(same_value(options[k], v) for v in vals):
            return False
    return True


def _product(block):
    keys = list(block)
    points = [{}]
    for k in keys:
        points = [dict(p, **{k: v}) for p in points for v in block[k]]
    return points


def grid_keys(study):
    return list(dict.fromkeys(k for g in study["grids"] for k in g))


def _slug(v):
    s = value_text(v)
    return re.sub(r"[^A-Za-z0-9.+-]", "_", s)


def job_name(coords):
    """Directory name of a job: its grid coordinates, e.g. 'cf-0.17_rake-deg-5' (deterministic, readable)."""
    return "_".join("%s-%s" % (k, _slug(v)) for k, v in coords.items()) or "job"


def expand(study):
    """The jobs of a study, in grid order: list of dicts with coords (grid point), options (all driver
    options), name (its directory, relative to the study's output)."""
    keys = grid_keys(study)
    jobs = []
    for block in study["grids"]:
        for point in _product(block):
            match_on = dict(study["base"], **point)
            if any(matches(rule, match_on) for rule in study["excludes"]):
                continue
            options = dict(match_on)
            for when, extra in study["sets"]:
                if matches(when, match_on):
                    options.update(extra)
            if any(same_options(options, j["options"]) for j in jobs):
                continue
            coords = {k: point[k] for k in keys if k in point}
            jobs.append({"coords": coords, "options": options})
    if not jobs:
        raise StudyError("the grid and the exclude rules leave no job")
    names = {}
    for j in jobs:
        if study["job_dir"]:
            fields = _Blank({k: _num(v) if isinstance(v, str) else v for k, v in j["options"].items()})
            fields.update({k.replace("-", "_"): v for k, v in list(fields.items())})
            try:
                name = study["job_dir"].format_map(fields)
            except (ValueError, TypeError, KeyError, IndexError) as e:
                raise StudyError("[study] job-dir %r: %s" % (study["job_dir"], e))
            if name.startswith("/") or ".." in name.split("/"):
                raise StudyError("[study] job-dir %r gives %r: must stay inside the study directory"
                                 % (study["job_dir"], name))
        else:
            name = job_name(j["coords"])
        if name in names:
            raise StudyError("two jobs get the directory %r (%s and %s): make [study] job-dir name every swept "
                             "option" % (name, names[name], j["coords"]))
        names[name] = j["coords"]
        j["name"] = name
    return jobs


class _Blank(dict):
    """format_map fields: an option a job lacks formats as the empty string."""

    def __missing__(self, key):
        return ""


def swept(jobs):
    """Grid keys that take more than one value over the jobs, in grid order."""
    out = []
    for k in dict.fromkeys(k for j in jobs for k in j["coords"]):
        vals = []
        for j in jobs:
            v = j["coords"].get(k)
            if v is not None and not any(same_value(v, w) for w in vals):
                vals.append(v)
        if len(vals) > 1 or any(k not in j["coords"] for j in jobs):
            out.append(k)
    return out


# ------------------------------------------------------------------------------------------------ outcome
_STOP_T = re.compile(r"\(t = ([-+0-9.eE]+) s\)")


def outcome(result):
    """(outcome, reason) of a job's result.json (None: not run)."""
    if result is None:
        return NOT_RUN, ""
    rc = result.get("rc")
    status = str(result.get("status", ""))
    if rc == 0 and status == "completed":
        return COMPLETED, ""
    if rc == 3:
        return UNSTABLE, status or "a health check stopped the run"
    if rc == 2:
        return REFUSED, (status[len("refused: "):] if status.startswith("refused: ") else status) or "refused"
    if not result.get("final"):
        return INTERRUPTED, status or "exit %s" % rc
    return "%s (exit %s)" % (FAILED, rc), status


def stop_time_s(status):
    """The time of the failed health check named in an 'unstable: ... (t = T s) ...' status, or None."""
    m = _STOP_T.search(str(status))
    return float(m.group(1)) if m else None


# The driver's block length of a confidence interval (Fc_ci95_block_samples: samples per batch mean, a
# count): carried into result.json with the interval, but not an interval. Where the steady window holds
# fewer than 4 blocks the driver writes only this and no Fc_ci95_N (the interval is undefined).
CI_COUNT_SUFFIX = "_block_samples"


def ci_attrs(result):
    """Root attributes carrying a 95 % confidence interval half-width (names containing 'ci95', e.g.
    Fc_ci95_N; not the block lengths *_ci95_block_samples), sorted."""
    return sorted(k for k in (result or {}).get("attrs", {})
                  if CI_PATTERN.search(k) and not k.endswith(CI_COUNT_SUFFIX))


def table_rows(jobs, results):
    """One row per job: grid coordinates, outcome, reason, results (completed jobs only), cost, provenance.
    results: {job name: result.json dict or None}. Returns (rows, ci_columns)."""
    ci_cols = sorted({c for r in results.values() if r for c in ci_attrs(r)})
    rows = []
    for j in jobs:
        r = results.get(j["name"])
        out, reason = outcome(r)
        row = {"job": j["name"]}
        row.update({k: j["coords"].get(k) for k in dict.fromkeys(k for x in jobs for k in x["coords"])})
        row.update({"outcome": out, "reason": reason})
        ok = out == COMPLETED
        attrs = (r or {}).get("attrs", {})
        for col, attr, _ in RESULT_ATTRS:
            v = (r or {}).get("force_sha256") if attr is None else attrs.get(attr)
            if isinstance(v, float) and not math.isfinite(v):
                v = None
            if v is not None and col in MM_COLUMNS:
                v = v * 1e3
            row[col] = v if ok else None
        for c in ci_cols:
            v = attrs.get(c)
            row[c] = v * 1e3 if ok and v is not None and c.endswith("_m") else (v if ok else None)
        row["wall_s"] = attrs.get("wall_s") if r else None
        row["cpu_s"] = (r or {}).get("cpu_s")
        rss = (r or {}).get("max_rss_kib")
        row["max_rss_mib"] = rss / 1024.0 if rss else None
        row["driver_sha256"] = (r or {}).get("driver_sha256")
        row["git_commit"] = attrs.get("git_commit") if r else None
        row["command"] = (r or {}).get("command")
        rows.append(row)
    return rows, ci_cols


def comparable(rows, columns):
    """The rows restricted to the deterministic columns (grid coordinates, outcome, results, CI)."""
    return [{c: r.get(c) for c in columns} for r in rows]


def result_columns(rows, ci_cols):
    coords = [k for k in (rows[0] if rows else {}) if k not in _NON_COORD]
    return ["job"] + coords + ["outcome"] + [c for c, _, _ in RESULT_ATTRS] + list(ci_cols)


_NON_COORD = ({"job", "outcome", "reason", "wall_s", "cpu_s", "max_rss_mib", "driver_sha256", "git_commit",
               "command"} | {c for c, _, _ in RESULT_ATTRS})


def csv_text(v):
    """CSV cell: floats at full precision (repr), so equal cells mean equal numbers."""
    if v is None:
        return ""
    if isinstance(v, float):
        return repr(v)
    return str(v)


def compare_tables(a, b, columns):
    """Differences between two lists of row dicts (as read from CSV) in the given columns, keyed by job."""
    ia = {r["job"]: r for r in a}
    ib = {r["job"]: r for r in b}
    diffs = []
    for job in sorted(set(ia) | set(ib)):
        if job not in ia or job not in ib:
            diffs.append("%s: only in %s" % (job, "the first" if job in ia else "the second"))
            continue
        for c in columns:
            x, y = ia[job].get(c, ""), ib[job].get(c, "")
            if x != y:
                diffs.append("%s: %s %r != %r" % (job, c, x, y))
    return diffs


def fmt(v, spec="%.4g"):
    if v is None or v == "":
        return ""
    if isinstance(v, float) and not math.isfinite(v):
        return ""
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return spec % v
    return str(v)


# columns of study.csv that differ between two runs of the same job: never compared
NONDETERMINISTIC = ("wall_s", "cpu_s", "max_rss_mib", "driver_sha256", "git_commit", "command")
