#!/usr/bin/python3
"""Golden force-curve regression of cutcompare (issue 6).

  regress.py --driver PATH [--case NAME ...]      rerun the goldens and compare (what CTest runs)
  regress.py --self-test                           prove that the comparison catches a 3 % change of
                                                   mean Fc and a 5 % shift of the rotational time axis
  regress.py --driver PATH --regenerate [--case]   rewrite the goldens on purpose; prints old vs new
  regress.py --driver PATH --spread [--case]       measure the natural spread (CFL +1 %)

Metrics (all from /force, sampled every 0.5 us by the driver):
  mean_Fc, mean_Ff   mean over the golden's steady window [steady_window_start_s, steady_window_end_s]
  nrms_Fc, nrms_Ff   RMS(smooth(new) - smooth(golden)) / max(RMS(smooth(golden comp)), 0.1 RMS(smooth(golden Fc)))
                     over the golden's sample times; smooth = centred moving average of SMOOTH_W samples
  t_peak, F_peak     (rotational) extremum of smoothed Fx refined by a quadratic least-squares fit
                     through the 7 smoothed samples around the largest |Fx|
Tolerances: see TOL below and tests/regression/README.md (measured spread and why these values).
CI never regenerates: the CTest entries call this script without --regenerate.
"""
import argparse
import datetime
import math
import os
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "validation"))
import cclib  # noqa: E402

cclib.require("numpy", "h5py")

import numpy as np  # noqa: E402

from cclib import curves  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
GOLDEN_DIR = os.path.join(HERE, "golden")
SMOOTH_W = 5  # samples = 2.5 us at the default --sample-us 0.5

# Coarse cases: one golden each. --threads 1 so that two CTest entries can run side by side on a
# 2-core CI machine; the determinism test proves that 1 and 2 threads give bit-identical forces.
ORTHO = ["--scene", "orthogonal", "--resolution", "4", "--t-end-ms", "0.04", "--frames", "1",
         "--threads", "1"]
ROT = ["--scene", "rotational", "--resolution", "4", "--radial-depth-mm", "0.4", "--tool-radius-mm", "1",
       "--tip-speed-m-s", "60",
       "--frames", "1", "--threads", "1"]
CASES = {
    "orthogonal_sph": ORTHO + ["--tool", "sph"],
    "orthogonal_fem_cf0": ORTHO + ["--tool", "fem", "--cf", "0"],
    "orthogonal_fem_cf0.17": ORTHO + ["--tool", "fem", "--cf", "0.17"],
    "rotational_sph": ROT + ["--tool", "sph"],
    "rotational_fem_cf0": ROT + ["--tool", "fem", "--cf", "0"],
    "rotational_fem_cf0.17": ROT + ["--tool", "fem", "--cf", "0.17"],
}

# Tolerances (relative). Chosen from the measured spread (README.md) and below the changes that must
# be caught: 3 % of mean Fc (TOL mean_Fc 1 %) and a 5 % shift of the time axis (TOL t_peak 2 %).
TOL = {
    "mean_Fc": 0.010,   # |new - golden| / |golden|
    "mean_Ff": 0.010,   # |new - golden| / max(|golden Ff|, 0.1 |golden Fc|)
    "nrms_Fc": 0.020,
    "nrms_Ff": 0.020,
    "t_peak": 0.020,    # |new - golden| / golden
    "F_peak": 0.020,    # |new - golden| / |golden|
}

# Hard bounds, independent of the goldens (a golden regenerated from a broken build must still fail):
ENERGY_MAX = 0.05          # energy-budget error (docs/numerics.md §3.5: error level 5 %)
PENETRATION_MAX_DX = 0.5   # max penetration / dx (docs/numerics.md §3.5: contact failure at 0.5 dx)
# Orthogonal mean Fc band [Merchant(mu = 0), 2.5 x Merchant(mu = 0.17)]: Merchant's shear angle
# minimises the force of a single-shear-plane model, so a frictionless Merchant force is a floor;
# at t/dx = 4 docs/numerics.md §3.5 expects a 20-50 % overshoot plus ploughing, so 2.5 x the mu = 0.17
# value leaves room for coarse-resolution overshoot but not for a factor-of-several error.
MERCHANT_BAND = (1.0, 2.5)


def golden_path(name):
    return os.path.join(GOLDEN_DIR, name + ".txt")


def load_golden(name):
    meta, rows, cols = {}, [], None
    with open(golden_path(name)) as f:
        for line in f:
            if line.startswith("#"):
                body = line[1:].strip()
                if body.startswith("columns:"):
                    cols = body.split(":", 1)[1].split()
                elif " = " in body:
                    k, v = body.split(" = ", 1)
                    meta[k.strip()] = v.strip()
            elif line.strip():
                rows.append([float(x) for x in line.split()])
    a = np.array(rows)
    series = {c: a[:, i] for i, c in enumerate(cols)}
    return series, meta


def write_golden(name, args, series, attrs):
    cols = ["t_s", "Fc_N", "Ff_N"] + [c for c in ("Fx_N", "Fy_N", "torque_Nm") if c in series]
    with open(golden_path(name), "w") as f:
        f.write(f"# cutcompare regression golden '{name}' (issue 6). Regenerate ONLY on purpose with\n")
        f.write(f"#   /usr/bin/python3 tests/regression/regress.py --driver build/drivers/cutcompare "
                f"--regenerate --case {name}\n")
        f.write(f"# command = {cclib.command_string(args)} --out OUT.h5 --overwrite --quiet\n")
        f.write(f"# generated = {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M UTC} "
                f"git {cclib.git_head(HERE) or 'unknown'} cutcompare {attrs.get('cutcompare_version', '?')}\n")
        for k in ("steady_window_start_s", "steady_window_end_s", "dx_m", "dt_s", "n_steps",
                  "energy_error", "max_penetration_m", "Fc_mean_N", "Ff_mean_N"):
            f.write(f"# {k} = {attrs[k]!r}\n")
        f.write("# columns: " + " ".join(cols) + "\n")
        for i in range(len(series["t_s"])):
            f.write(" ".join(repr(float(series[c][i])) for c in cols) + "\n")


def metrics(series, t0, t1):
    t = series["t_s"]
    m = {"mean_Fc": curves.window_mean(t, series["Fc_N"], t0, t1),
         "mean_Ff": curves.window_mean(t, series["Ff_N"], t0, t1)}
    if "Fx_N" in series:
        m["t_peak"], m["F_peak"] = curves.peak(t, series["Fx_N"], SMOOTH_W)
    return m


def compare(gold, new, meta):
    """Returns a list of (metric, deviation, tolerance, ok)."""
    t0, t1 = float(meta["steady_window_start_s"]), float(meta["steady_window_end_s"])
    mg, mn = metrics(gold, t0, t1), metrics(new, t0, t1)
    out = []
    fc_scale = abs(mg["mean_Fc"])
    d = abs(mn["mean_Fc"] - mg["mean_Fc"]) / fc_scale
    out.append(("mean_Fc", d, TOL["mean_Fc"]))
    d = abs(mn["mean_Ff"] - mg["mean_Ff"]) / max(abs(mg["mean_Ff"]), 0.1 * fc_scale)
    out.append(("mean_Ff", d, TOL["mean_Ff"]))
    rms_fc = math.sqrt(float(np.mean(curves.smooth(gold["Fc_N"], SMOOTH_W) ** 2)))
    for comp, key in (("Fc_N", "nrms_Fc"), ("Ff_N", "nrms_Ff")):
        r = curves.smooth(gold[comp], SMOOTH_W)
        n = np.interp(gold["t_s"], new["t_s"], curves.smooth(new[comp], SMOOTH_W))
        den = max(math.sqrt(float(np.mean(r * r))), 0.1 * rms_fc)
        out.append((key, math.sqrt(float(np.mean((n - r) ** 2))) / den, TOL[key]))
    if "t_peak" in mg:
        out.append(("t_peak", abs(mn["t_peak"] - mg["t_peak"]) / abs(mg["t_peak"]), TOL["t_peak"]))
        out.append(("F_peak", abs(mn["F_peak"] - mg["F_peak"]) / abs(mg["F_peak"]), TOL["F_peak"]))
    return [(k, d, tol, bool(d <= tol)) for k, d, tol in out], mg, mn


def hard_bounds(name, series, attrs, rc):
    """Checks that do not depend on a golden. Returns a list of failure strings."""
    bad = []
    if rc != 0:
        bad.append(f"exit code {rc} (expected 0)")
    if attrs.get("status") != "completed":
        bad.append(f"status '{attrs.get('status')}'")
    for k, v in series.items():
        if not np.all(np.isfinite(v)):
            bad.append(f"non-finite values in /force/{k}")
    if not attrs.get("energy_error", 1.0) < ENERGY_MAX:
        bad.append(f"energy_error {attrs.get('energy_error')} >= {ENERGY_MAX}")
    pen, dx = attrs.get("max_penetration_m", float("inf")), attrs.get("dx_m", 0.0)
    if not pen < PENETRATION_MAX_DX * dx:
        bad.append(f"max_penetration {pen} m >= {PENETRATION_MAX_DX} dx = {PENETRATION_MAX_DX * dx} m")
    if attrs.get("scene") == "orthogonal":
        b, t = attrs["width_mm"] * 1e-3, attrs["feed_mm"] * 1e-3
        lo = MERCHANT_BAND[0] * cclib.merchant_fc(cclib.TAU_S, b, t, attrs["rake_deg"], 0.0)
        hi = MERCHANT_BAND[1] * cclib.merchant_fc(cclib.TAU_S, b, t, attrs["rake_deg"], 0.17)
        fc = attrs.get("Fc_mean_N", float("nan"))
        if not lo <= fc <= hi:
            bad.append(f"mean Fc {fc:.1f} N outside the Merchant band [{lo:.1f}, {hi:.1f}] N")
    return bad


def run_case(driver, name, args, tmp):
    out = os.path.join(tmp, name + ".h5")
    rc, wall, text, _ = cclib.run_driver(driver, args, out)
    if not os.path.exists(out):
        raise RuntimeError(f"{name}: no output file (exit {rc}):\n{text}")
    series, attrs = curves.read_force(out)
    return rc, wall, text, series, attrs


def fmt_metrics(m):
    return "  ".join(f"{k}={v:.6g}" for k, v in m.items())


def with_opt(args, key, value):
    """args with option `key` set to `value` (replaced if present, appended otherwise)."""
    args = list(args)
    if key in args:
        args[args.index(key) + 1] = value
    else:
        args += [key, value]
    return args


def cmd_check(driver, names, extra=None, label="check"):
    ok_all = True
    with tempfile.TemporaryDirectory(prefix="cc_regress_") as tmp:
        for name in names:
            gold, meta = load_golden(name)
            args = CASES[name]
            for k, v in (extra or []):
                args = with_opt(args, k, v)
            rc, wall, text, series, attrs = run_case(driver, name, args, tmp)
            bad = hard_bounds(name, series, attrs, rc)
            rows, mg, mn = compare(gold, series, meta)
            print(f"[{label}] {name}  ({wall:.1f} s)  {cclib.command_string(args)}")
            print(f"    golden: {fmt_metrics(mg)}")
            print(f"    new   : {fmt_metrics(mn)}")
            for k, d, tol, ok in rows:
                print(f"    {k:8s} deviation {d:.3e}  tolerance {tol:.3e}  {'ok' if ok else 'FAIL'}")
            for b in bad:
                print(f"    HARD BOUND FAIL: {b}")
            if label == "check" and (bad or not all(r[3] for r in rows)):
                ok_all = False
                if text.strip():
                    print("    driver output:\n" + text)
    return ok_all


def cmd_regenerate(driver, names):
    ok_all = True
    with tempfile.TemporaryDirectory(prefix="cc_regen_") as tmp:
        for name in names:
            rc, wall, text, series, attrs = run_case(driver, name, CASES[name], tmp)
            bad = hard_bounds(name, series, attrs, rc)
            if bad:
                print(f"[regenerate] {name}: NOT written, hard bounds fail: {bad}\n{text}")
                ok_all = False
                continue
            t0, t1 = attrs["steady_window_start_s"], attrs["steady_window_end_s"]
            new_m = metrics(series, t0, t1)
            if os.path.exists(golden_path(name)):
                g, meta = load_golden(name)
                old_m = metrics(g, float(meta["steady_window_start_s"]), float(meta["steady_window_end_s"]))
                print(f"[regenerate] {name}  ({wall:.1f} s)")
                for k in new_m:
                    o, n = old_m.get(k, float("nan")), new_m[k]
                    rel = (n - o) / abs(o) if o else float("nan")
                    print(f"    {k:8s} old {o:.6g}  new {n:.6g}  change {100 * rel:+.3f} %")
            else:
                print(f"[regenerate] {name}  ({wall:.1f} s)  new golden: {fmt_metrics(new_m)}")
            write_golden(name, CASES[name], series, attrs)
    return ok_all


def perturbed(series, fc_scale=1.0, t_scale=1.0):
    s = {k: v.copy() for k, v in series.items()}
    s["Fc_N"] *= fc_scale
    s["t_s"] *= t_scale
    return s


def cmd_self_test():
    """The comparison must pass golden-vs-golden and fail a 3 % Fc scale and a 5 % time shift."""
    ok_all = True

    def expect(name, what, series, meta, must_fail, key):
        nonlocal ok_all
        rows, _, _ = compare(load_golden(name)[0], series, meta)
        failed = [k for k, d, tol, ok in rows if not ok]
        detail = ", ".join(f"{k}={d:.3e}/{tol:.0e}" for k, d, tol, ok in rows)
        good = (key in failed) if must_fail else not failed
        ok_all &= good
        print(f"[self-test] {name:22s} {what:26s} -> failed metrics {failed or 'none'}  "
              f"{'ok' if good else 'SELF-TEST FAIL'}  ({detail})")

    for name in CASES:
        if not os.path.exists(golden_path(name)):
            print(f"[self-test] missing golden {golden_path(name)}")
            ok_all = False
            continue
        g, meta = load_golden(name)
        expect(name, "identical", g, meta, False, None)
        expect(name, "Fc x 1.03", perturbed(g, fc_scale=1.03), meta, True, "mean_Fc")
        expect(name, "Fc x 0.97", perturbed(g, fc_scale=0.97), meta, True, "mean_Fc")
        if "Fx_N" in g:
            expect(name, "time axis x 1.05", perturbed(g, t_scale=1.05), meta, True, "t_peak")
            expect(name, "time axis x 0.95", perturbed(g, t_scale=0.95), meta, True, "t_peak")
    # The hard Merchant band must reject a factor-of-3 force even if the golden moved with it.
    g, meta = load_golden("orthogonal_sph")
    attrs = {"status": "completed", "energy_error": 0.0, "max_penetration_m": 0.0, "dx_m": 1e-4,
             "scene": "orthogonal", "width_mm": 4.0, "feed_mm": 0.4, "rake_deg": 17.5,
             "Fc_mean_N": 3.0 * float(meta["Fc_mean_N"])}
    bad = hard_bounds("orthogonal_sph", g, attrs, 0)
    good = any("Merchant" in b for b in bad)
    ok_all &= good
    print(f"[self-test] hard Merchant band rejects 3 x Fc: {'ok' if good else 'SELF-TEST FAIL'} {bad}")
    return ok_all


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--driver", help="path of the cutcompare executable")
    ap.add_argument("--case", action="append", choices=sorted(CASES), help="only these cases (repeatable)")
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--regenerate", action="store_true", help="rewrite the goldens (never in CI)")
    g.add_argument("--self-test", action="store_true", help="perturbed-golden test of the comparison")
    g.add_argument("--spread", action="store_true",
                   help="report the deviations of a --cfl 0.303 (+1 %%) run from the goldens")
    a = ap.parse_args()
    names = a.case or list(CASES)
    if a.self_test:
        return 0 if cmd_self_test() else 1
    if not a.driver:
        ap.error("--driver is required")
    driver = os.path.abspath(a.driver)
    if a.regenerate:
        return 0 if cmd_regenerate(driver, names) else 1
    if a.spread:
        # --threads 2 vs 1 is bit-identical (tests/determinism); the natural spread comes from a
        # time step 1 % larger, which changes every step of the run.
        cmd_check(driver, names, [("--cfl", "0.303")], label="spread cfl+1%")
        return 0
    return 0 if cmd_check(driver, names) else 1


if __name__ == "__main__":
    sys.exit(main())
