#!/usr/bin/python3
"""Stability of cutcompare at the extremes (issue 6): a covering set of short runs.

  extremes.py --driver PATH                 fast subset (CTest label `extremes`, CI)
  extremes.py --driver PATH --full          every case (CTest label `extremes;full`)
  extremes.py --driver PATH --full --table docs/stability.md   also (re)write the envelope table

Every run must end in one of three acceptable outcomes:
  stable    exit 0, status 'completed', no NaN/Inf anywhere in the file, energy_error < 5 %,
            max_penetration < 0.5 dx, max |Fc| <= 100 x the Merchant estimate
            (a particle leaving the grid stops the solver, so 'completed' also means none was lost)
  detected  exit 3, status 'unstable: <reason>', the file opens with h5py and /force is finite
  refused   exit 2 (bad input, nothing simulated); the message is recorded
Anything else FAILS: a 'completed' file with garbage, exit 3 without a readable file, a crash, a
timeout, exit 4, or an outcome that contradicts an `expect` in the case list.
"""
import argparse
import concurrent.futures
import datetime
import math
import os
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "validation"))
import cclib  # noqa: E402

cclib.require("numpy", "h5py")

import h5py  # noqa: E402
import numpy as np  # noqa: E402

ENERGY_MAX = 0.05
PENETRATION_MAX_DX = 0.5
FC_GARBAGE_X_MERCHANT = 100.0

# Defaults of the covering set: the orthogonal scene at resolution 4, 0.02 ms (SPH.NO.F touches the
# workpiece from ~1 us, the FE tool from ~10 us), FE tool CF = 0.17
# (SPH.NO.F as the second tool), speed 800 m/min, rake 17.5 deg, CFL 0.3; rotational: radius 10 mm, 0.02 ms (engagement starts at
# 3 dx / V = 7.5 us).
O = ["--scene", "orthogonal", "--resolution", "4", "--t-end-ms", "0.02", "--frames", "1", "--threads", "1"]
R = ["--scene", "rotational", "--resolution", "4", "--t-end-ms", "0.02", "--frames", "1", "--threads", "1"]
SPH = ["--tool", "sph"]
FEM = ["--tool", "fem", "--cf", "0.17"]


def fem(cf):
    return ["--tool", "fem", "--cf", str(cf)]


def opt(**kw):
    out = []
    for k, v in kw.items():
        out += ["--" + k.replace("_", "-"), str(v)]
    return out


def with_t_end(args, t):
    args = list(args)
    args[args.index("--t-end-ms") + 1] = str(t)
    return args


# (name, axis, args, fast, expect) ; expect: None (any acceptable outcome) or a set of outcomes.
CASES = []


FLAGS = ("--gradient-correction",)  # options without a value


def merged(args):
    """Every option once: a later value replaces an earlier one (the driver refuses repeats)."""
    keys, vals = [], {}
    i = 0
    while i < len(args):
        k = args[i]
        v = None if k in FLAGS else args[i + 1]
        i += 1 if v is None else 2
        if k not in vals:
            keys.append(k)
        vals[k] = v
    return [x for k in keys for x in ((k,) if vals[k] is None else (k, vals[k]))]


def case(name, axis, args, fast=False, expect=None):
    args = merged(args)
    if "--speed-m-min" in args and float(args[args.index("--speed-m-min") + 1]) >= 8000 and "--length-mm" not in args:
        # 8000 m/min travels 2.53 mm in 0.02 ms: the default 3 mm workpiece is refused (see the case
        # "speed 8000, default length"), so the 8000 m/min runs use a 4 mm long workpiece.
        args = args + ["--length-mm", "4"]
    for i, (n0, ax0, a0, f0, e0) in enumerate(CASES):
        if a0 == args:  # same run under another axis (a default value): run once, list both names
            CASES[i] = (f"{n0} = {name}", ax0 if ax0 == axis else f"{ax0}, {axis}", a0, f0 or fast, e0 or expect)
            return
    CASES.append((name, axis, args, fast, expect))


# --- one value at a time, the others at their defaults ---------------------------------------------
DEF = "defaults (CF 0.17, 800 m/min, res. 4, CFL 0.3, rake 17.5)"
case("defaults fem", DEF, O + FEM, fast=True)
case("defaults sph", DEF, O + SPH)
case("speed 8000, default length 3 mm", "speed m/min", O + SPH + ["--speed-m-min", "8000", "--length-mm", "3"],
     expect={"refused"})
for cf in (0, 0.17, 1.0):
    case(f"cf {cf}", "CF", O + fem(cf), fast=(cf == 1.0))
for v in (8, 8000):  # 800 m/min is the default: the "defaults" rows
    case(f"speed {v} sph", "speed m/min", O + SPH + opt(speed_m_min=v), fast=(v == 8000))
    case(f"speed {v} fem", "speed m/min", O + FEM + opt(speed_m_min=v))
# finer grids cost ~res^3: shorter windows (at resolution 20 the FE tool is not yet in contact)
for n, t in ((3, 0.02), (4, 0.02), (10, 0.012), (20, 0.005)):
    exp = {"refused"} if n == 3 else None
    case(f"resolution {n} sph", "resolution", with_t_end(O, t) + SPH + opt(resolution=n), expect=exp,
         fast=(n == 3))
    if n != 3:
        case(f"resolution {n} fem", "resolution", with_t_end(O, t) + FEM + opt(resolution=n))
for c in (0.05, 0.6, 1.0, 1.5, 2.0):  # 0.3 is the default
    tc = 0.013 if c == 0.05 else 0.02
    case(f"cfl {c} sph", "CFL", with_t_end(O, tc) + SPH + opt(cfl=c), fast=(c == 1.5))
    case(f"cfl {c} fem", "CFL", with_t_end(O, tc) + FEM + opt(cfl=c), fast=(c == 2.0))
case("cfl 2.5 (past the option range)", "CFL", O + FEM + opt(cfl=2.5), expect={"refused"}, fast=True)
for r in (-10, 40):  # 17.5 is the default
    case(f"rake {r} sph", "rake deg", O + SPH + opt(rake_deg=r))
    case(f"rake {r} fem", "rake deg", O + FEM + opt(rake_deg=r), fast=(r == -10))
for rad in (1, 10, 50):
    case(f"rotational radius {rad} mm sph", "tool radius mm", R + SPH + opt(tool_radius_mm=rad),
         fast=(rad == 1))
    case(f"rotational radius {rad} mm fem", "tool radius mm", R + FEM + opt(tool_radius_mm=rad))
case("rotational radius 0.3 mm (< 2 x depth)", "tool radius mm", R + SPH + opt(tool_radius_mm=0.3),
     expect={"refused"}, fast=True)
case("rotational cf 1.0", "CF", R + fem(1.0))
case("rotational cfl 1.5 sph", "CFL", R + SPH + opt(cfl=1.5))
# --- corners ---------------------------------------------------------------------------------------
case("corner cf 1.0, 8000 m/min, rake -10", "corner", O + fem(1.0) + opt(speed_m_min=8000, rake_deg=-10),
     fast=True)
case("corner cf 1.0, 8 m/min, rake 40", "corner", O + fem(1.0) + opt(speed_m_min=8, rake_deg=40))
case("corner cf 0, 8000 m/min, rake 40", "corner", O + fem(0) + opt(speed_m_min=8000, rake_deg=40))
case("corner sph 8000 m/min, rake -10, cfl 1.0", "corner", O + SPH + opt(speed_m_min=8000, rake_deg=-10, cfl=1.0))
case("corner sph 8 m/min, rake 40, cfl 0.05", "corner",
     with_t_end(O, 0.013) + SPH + opt(speed_m_min=8, rake_deg=40, cfl=0.05))
case("corner fem cf 1.0, 8000 m/min, cfl 1.5", "corner", O + fem(1.0) + opt(speed_m_min=8000, cfl=1.5))
case("corner fem cf 0.17, resolution 10, 8000 m/min, rake 40", "corner",
     with_t_end(O, 0.015) + FEM + opt(resolution=10, speed_m_min=8000, rake_deg=40))
case("corner rotational radius 50 mm, cf 1.0, rake -10", "corner", R + fem(1.0) + opt(tool_radius_mm=50, rake_deg=-10))
case("corner rotational radius 1 mm, sph, rake 40, cfl 1.0", "corner", R + SPH + opt(tool_radius_mm=1, rake_deg=40, cfl=1.0))
# --- numerics options (issue 32): each non-default solver option x both tools x both scenes ---------
NUMERICS = (("gradient correction", ["--gradient-correction"]), ("wendland", opt(kernel="wendland")),
            ("continuity mass", opt(continuity="mass")), ("pair list half", opt(pair_list="half")),
            ("pair list full", opt(pair_list="full")), ("xsph 0", opt(xsph=0)), ("art stress 0", opt(art_stress=0)))
for label, extra in NUMERICS:
    for scene, base in (("orthogonal", O), ("rotational", R)):
        for tool, targs in (("sph", SPH), ("fem", FEM)):
            case(f"numerics {label}, {scene} {tool}", "numerics", base + targs + extra,
                 fast=(label == "gradient correction" and scene == "orthogonal" and tool == "fem"))


def arg(args, key, default):
    return float(args[args.index(key) + 1]) if key in args else default


def merchant_estimate(args, attrs):
    """Merchant force for the case (orthogonal: feed x width; rotational: radial depth as the uncut
    chip thickness, an upper bound of the true one). mu = CF for the FE tool, 0 for SPH.NO.F."""
    mu = arg(args, "--cf", 0.17) if "fem" in args else 0.0
    b = attrs.get("width_mm", 4.0) * 1e-3
    t = (attrs.get("feed_mm", 0.4) if attrs.get("scene") == "orthogonal" else attrs.get("radial_depth_mm", 0.2)) * 1e-3
    return cclib.merchant_fc(cclib.TAU_S, b, t, attrs.get("rake_deg", 17.5), mu)


def all_finite(f):
    bad = []

    def visit(name, obj):
        if isinstance(obj, h5py.Dataset) and obj.dtype.kind == "f":
            if not np.all(np.isfinite(obj[...])):
                bad.append(name)
    f.visititems(visit)
    return bad


def classify(args, rc, text, out):
    """Returns (outcome, detail, fc_max, energy_error, pen_over_dx)."""
    lines = [ln for ln in text.strip().splitlines() if ln.strip()]
    if rc == 2:
        msg = next((ln for ln in lines if "error" in ln.lower() or "--" in ln), lines[0] if lines else "")
        return "refused", msg.strip(), None, None, None
    if rc not in (0, 3):
        return "FAIL", f"exit {rc}: " + (lines[-1] if lines else ""), None, None, None
    try:
        with h5py.File(out, "r") as f:
            attrs = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}
            nonfinite = all_finite(f)
            force = {k: f["force"][k][...] for k in f["force"].keys()}
    except Exception as e:  # noqa: BLE001 - any failure to read is the failure we test for
        return "FAIL", f"exit {rc} and the file is not readable: {e}", None, None, None
    st = str(attrs.get("status", ""))
    fc = force.get("Fc_N", np.array([]))
    fc_max = float(np.max(np.abs(fc))) if fc.size and np.all(np.isfinite(fc)) else float("nan")
    ee = attrs.get("energy_error", float("nan"))
    pen = attrs.get("max_penetration_m", float("nan")) / attrs.get("dx_m", float("nan"))
    if rc == 3:
        force_bad = [k for k, v in force.items() if not np.all(np.isfinite(v))]
        if not st.startswith("unstable: "):
            return "FAIL", f"exit 3 but status '{st}'", fc_max, ee, pen
        if force_bad:
            return "FAIL", f"exit 3, non-finite /force/{force_bad}", fc_max, ee, pen
        return "detected", st[len("unstable: "):], fc_max, ee, pen
    problems = []
    if st != "completed":
        problems.append(f"status '{st}'")
    if nonfinite:
        problems.append(f"non-finite {nonfinite}")
    # Root attributes must be finite too. The one exemption: the driver writes Fc_mean_N/Ff_mean_N =
    # NaN when its steady window starts after --t-end-ms (short rotational runs); that is "no mean",
    # not garbage, and is recorded in the detail (reported upstream: better omit or refuse).
    t_end = attrs.get("t_end_ms", float("inf")) * 1e-3
    no_window = attrs.get("steady_window_start_s", 0.0) >= t_end
    bad_attrs = []
    for k, v in attrs.items():
        if isinstance(v, (float, np.floating)) and not math.isfinite(v):
            if no_window and k in ("Fc_mean_N", "Ff_mean_N"):
                continue
            bad_attrs.append(k)
    if bad_attrs:
        problems.append(f"non-finite attributes {bad_attrs}")
    if not ee < ENERGY_MAX:
        problems.append(f"energy_error {ee:.3g} >= {ENERGY_MAX}")
    if not pen < PENETRATION_MAX_DX:
        problems.append(f"max_penetration {pen:.3g} dx >= {PENETRATION_MAX_DX} dx")
    fm = merchant_estimate(args, attrs)
    if not fc_max <= FC_GARBAGE_X_MERCHANT * fm:
        problems.append(f"max |Fc| {fc_max:.4g} N > {FC_GARBAGE_X_MERCHANT:g} x Merchant {fm:.3g} N")
    if problems:
        return "FAIL", "completed with garbage: " + "; ".join(problems), fc_max, ee, pen
    if no_window:
        return "stable", (f"no steady window in the run (starts at {attrs['steady_window_start_s'] * 1e6:.1f} us"
                          f" > t_end): Fc_mean NaN by design"), fc_max, ee, pen
    return "stable", f"Fc_mean {attrs.get('Fc_mean_N', float('nan')):.4g} N", fc_max, ee, pen


def run_one(driver, tmp, idx, c, timeout):
    name, axis, args, fast, expect = c
    out = os.path.join(tmp, f"case{idx:03d}.h5")
    rc, wall, text, _ = cclib.run_driver(driver, args, out, timeout=timeout)
    outcome, detail, fc_max, ee, pen = classify(args, rc, text, out)
    if expect is not None and outcome not in expect and outcome != "FAIL":
        detail = f"expected {sorted(expect)}, got {outcome}: {detail}"
        outcome = "FAIL"
    return dict(name=name, axis=axis, args=args, rc=rc, wall=wall, outcome=outcome, detail=detail,
                fc_max=fc_max, ee=ee, pen=pen, text=text)


def fmt(x, f):
    return "" if x is None or (isinstance(x, float) and math.isnan(x)) else format(x, f)


TABLE_HEADER = ("case", "axis", "arguments (plus `--out F --overwrite --quiet`)", "exit", "outcome",
                "reason / message / result", "max abs Fc [N]", "energy_error", "max pen. / dx")


def write_table(path, results, command, cases=None, section=None):
    rows = []
    if cases is not None:  # cases not finished (yet) are listed as such
        results = [r if r is not None else dict(name=c[0], axis=c[1], args=c[2], rc="", outcome="not run",
                                                 detail="sweep not finished", fc_max=None, ee=None, pen=None)
                   for r, c in zip(results, cases)]
    for r in results:
        rows.append((r["name"], r["axis"], f"`{' '.join(r['args'])}`", r["rc"], f"**{r['outcome']}**",
                     r["detail"].replace("|", "/"), fmt(r["fc_max"], ".4g"), fmt(r["ee"], ".2e"), fmt(r["pen"], ".3f")))
    n = {k: sum(r["outcome"] == k for r in results) for k in ("stable", "detected", "refused", "FAIL")}
    sec = f" {section}" if section else ""
    begin, end = f"<!-- BEGIN extremes table{sec} (generated) -->", f"<!-- END extremes table{sec} (generated) -->"
    table = "\n".join([
        begin,
        f"Generated {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M UTC} by `{command}`; "
        f"{len(results)} runs: {n['stable']} stable, {n['detected']} detected mid-run, "
        f"{n['refused']} refused up front, {n['FAIL']} FAIL"
        + (f", {len(results) - sum(n.values())} not run." if len(results) > sum(n.values()) else "."),
        "",
        cclib.md_table(TABLE_HEADER, rows),
        end,
    ])
    if os.path.exists(path):
        doc = open(path).read()
        if begin in doc and end in doc:
            doc = doc[:doc.index(begin)] + table + doc[doc.index(end) + len(end):]
        else:
            doc = doc.rstrip() + "\n\n" + table + "\n"
    else:
        doc = "# Stable envelope\n\n" + table + "\n"
    with open(path, "w") as f:
        f.write(doc)


def table_command(a):
    return ("/usr/bin/python3 tests/regression/extremes.py --driver build/drivers/cutcompare"
            + (" --full" if a.full else "") + (f" --only '{a.only}'" if a.only else "")
            + f" --jobs {a.jobs} --table {a.table}" + (f" --section {a.section}" if a.section else "")
            + (f" --extra='{a.extra}'" if a.extra else ""))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--driver", required=True)
    ap.add_argument("--full", action="store_true", help="every case, not only the fast CI subset")
    ap.add_argument("--jobs", type=int, default=2, help="runs side by side (each uses --threads 1)")
    ap.add_argument("--table", help="write the envelope table into this markdown file")
    ap.add_argument("--only", help="only cases whose name contains this text")
    ap.add_argument("--section", help="write the table between the markers of this named section (a subset's "
                                      "own table, e.g. --only numerics --section numerics), not the main one")
    ap.add_argument("--timeout", type=float, default=900, help="seconds per run before it counts as FAIL")
    ap.add_argument("--extra", default="", help="driver options appended to every case, split at spaces (e.g. "
                                                "--extra='--precision mixed': the envelope in another setting)")
    a = ap.parse_args()
    driver = os.path.abspath(a.driver)
    extra = a.extra.split()
    cases = [(c[0], c[1], c[2] + extra, c[3], c[4]) for c in CASES if (a.full or c[3]) and (not a.only or a.only in c[0])]
    results = [None] * len(cases)
    with tempfile.TemporaryDirectory(prefix="cc_extremes_") as tmp:
        with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, a.jobs)) as ex:
            futs = {ex.submit(run_one, driver, tmp, i, c, a.timeout): i for i, c in enumerate(cases)}
            for fut in concurrent.futures.as_completed(futs):
                r = fut.result()
                results[futs[fut]] = r
                if a.table:  # rewritten after every run, so an interrupted sweep still leaves a table
                    write_table(a.table, results, table_command(a), cases, a.section)
                print(f"{r['outcome']:8s} exit {r['rc']}  {r['wall']:6.1f} s  {r['name']}: {r['detail']}", flush=True)
                if r["outcome"] == "FAIL":
                    print("    command: " + cclib.command_string(r["args"]) + "\n    output:\n" + r["text"])
    if a.table:
        write_table(a.table, results, table_command(a), section=a.section)
    nfail = sum(r["outcome"] == "FAIL" for r in results)
    print(f"{len(results)} runs, {nfail} FAIL")
    return 1 if nfail else 0


if __name__ == "__main__":
    sys.exit(main())
