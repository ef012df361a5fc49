#!/usr/bin/python3
"""Determinism (issue 6): the same inputs must give bit-identical /force series (every dataset,
compared as raw bytes) and the same n_steps with --threads 1 and --threads 2, for both tools and
both scenes, and with --thermal conduction for both tools (orthogonal). Two 2-thread runs: one with
--thread-policy fixed (every step on 2 threads, whatever the load of the machine) and one with the default
adaptive policy (the count may change between steps: its trial windows run on 1 thread). Coarse, short runs; the rotational window covers the start of the engagement so that
the forces are not trivially zero.

  determinism.py --driver PATH
"""
import argparse
import os
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "regression"))
import regress  # noqa: E402  (its coarse cases; it puts validation/ on sys.path for cclib)

import numpy as np  # noqa: E402

import cclib  # noqa: E402
from cclib import curves  # noqa: E402

# The golden cases of tests/regression at 0.01 ms; the thread count is set per run.
CASES = {name: regress.with_opt(regress.CASES[name], "--t-end-ms", "0.01")
         for name in ("orthogonal_sph", "orthogonal_fem_cf0.17", "rotational_sph", "rotational_fem_cf0.17")}
# heat (issue 17): conduction adds the pair loop's heat flow, the SPH tool's internal pairs and the FE tool's
# interface exchange; their series (q_tool_W, T_interface_K, T_tool_K) must be thread-independent too
for _name in ("orthogonal_sph", "orthogonal_fem_cf0.17"):
    CASES[_name + "_conduction"] = regress.with_opt(CASES[_name], "--thermal", "conduction")
# Johnson-Cook with its default --thermal adiabatic: the heat series exist without any heat exchange (an FE run
# once stopped here on a NaN tool temperature)
CASES["orthogonal_fem_cf0.17_jc"] = regress.with_opt(CASES["orthogonal_fem_cf0.17"], "--material", "jc")
# --precision mixed (issue 35): the float pair terms with their double sums, each particle gathered by one
# thread, must give the same bits for any thread count too; the default cluster list and the half list
# (its fixed blocks and slot-ordered merge)
for _name in ("orthogonal_sph", "orthogonal_fem_cf0.17", "rotational_fem_cf0.17"):
    CASES[_name + "_mixed"] = regress.with_opt(CASES[_name], "--precision", "mixed")
CASES["orthogonal_fem_cf0.17_mixed_half"] = regress.with_opt(CASES["orthogonal_fem_cf0.17_mixed"], "--pair-list", "half")


# --threads 1 is the reference; the others must give its bits
RUNS = [("threads 1", ["--threads", "1"]),
        ("threads 2 fixed", ["--threads", "2", "--thread-policy", "fixed"]),
        ("threads 2 adaptive", ["--threads", "2", "--thread-policy", "adaptive"])]


def compare(name, label, ref, run):
    """Prints and returns whether run's /force series and n_steps equal ref's bit for bit."""
    (s1, a1), (s2, a2) = ref, run
    diffs = []
    if sorted(s1) != sorted(s2):
        diffs.append(f"datasets differ: {sorted(s1)} vs {sorted(s2)}")
    for k in sorted(set(s1) & set(s2)):
        x, y = s1[k], s2[k]
        if x.shape != y.shape or x.tobytes() != y.tobytes():
            n = int(np.sum(x != y)) if x.shape == y.shape else -1
            md = float(np.max(np.abs(x - y))) if x.shape == y.shape else float("nan")
            diffs.append(f"/force/{k}: {n} of {x.size} samples differ, max |diff| {md:.3e}")
    if a1["n_steps"] != a2["n_steps"]:
        diffs.append(f"n_steps {a1['n_steps']} vs {a2['n_steps']}")
    nz = float(np.max(np.abs(s1["Fc_N"]))) if "Fc_N" in s1 else 0.0
    if not nz > 0:
        diffs.append("forces are all zero: the comparison would be trivial")
    ok = not diffs
    mean = f", threads_mean {float(a2['threads_mean']):.3f}" if "threads_mean" in a2 else ""
    print(f"{name}: threads 1 vs {label}{mean}, {a1['n_steps']} steps, {len(s1['t_s'])} samples, "
          f"max |Fc| {nz:.4g} N: {'bit-identical' if ok else 'DIFFERENT'}")
    for d in diffs:
        print("    " + d)
    return ok


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--driver", required=True)
    ap.add_argument("--case", action="append", choices=sorted(CASES))
    a = ap.parse_args()
    driver = os.path.abspath(a.driver)
    ok_all = True
    with tempfile.TemporaryDirectory(prefix="cc_determinism_") as tmp:
        for name in a.case or CASES:
            res = {}
            for label, extra in RUNS:
                out = os.path.join(tmp, f"{name}_{label.replace(' ', '_')}.h5")
                args = CASES[name]
                for k in range(0, len(extra), 2):
                    args = regress.with_opt(args, extra[k], extra[k + 1])
                rc, wall, text, _ = cclib.run_driver(driver, args, out)
                if rc != 0:
                    print(f"{name} {label}: exit {rc}\n{text}")
                    ok_all = False
                    break
                res[label] = curves.read_force(out)
            if len(res) != len(RUNS):
                continue
            for label, _ in RUNS[1:]:
                ok_all &= compare(name, label, res[RUNS[0][0]], res[label])
    return 0 if ok_all else 1


if __name__ == "__main__":
    sys.exit(main())
