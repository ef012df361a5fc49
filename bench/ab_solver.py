#!/usr/bin/python3
"""A/B comparison of two bench_solver builds on a host whose speed drifts.

Runs the two executables in turn, ROUNDS times, so that a slow or fast period of the host hits both
alike, and prints for each benchmark the median, min and max over the rounds of particle-steps/s and of
the per-phase costs (ns per particle-step: ns_predictor, ns_pair_loop, ns_corrector, ...).

    /usr/bin/python3 bench/ab_solver.py --a /tmp/old/build/bench/bench_solver --b build/bench/bench_solver \\
        --filter 'side:100/threads:[12]/skin_pct:20' --rounds 5

Build the old side from a worktree, e.g. `git worktree add /tmp/old <commit>` and
`cmake -S /tmp/old -B /tmp/old/build -DCMAKE_BUILD_TYPE=Release && cmake --build /tmp/old/build --target bench_solver`.
Counters that one build does not report are printed for the other only.
"""
import json
import os
import statistics
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "validation"))
import cclib  # noqa: E402


def run_once(binary, filt, min_time):
    out = subprocess.run([binary, "--benchmark_filter=" + filt, "--benchmark_min_time=%g" % min_time,
                          "--benchmark_format=json"], capture_output=True, text=True, check=True).stdout
    return json.loads(out)["benchmarks"]


def main(argv=None):
    ap = cclib.arg_parser(__doc__)
    ap.add_argument("--a", required=True, help="bench_solver executable A (e.g. the old build)")
    ap.add_argument("--b", required=True, help="bench_solver executable B (e.g. the new build)")
    ap.add_argument("--filter", default="side:100/threads:[12]/skin_pct:20", help="--benchmark_filter regex")
    ap.add_argument("--rounds", type=int, default=5, help="alternations (default 5)")
    ap.add_argument("--min-time", type=float, default=0.4, help="--benchmark_min_time per benchmark [s]")
    a = ap.parse_args(argv)
    if a.rounds < 1:
        sys.stderr.write("error: --rounds must be >= 1\n")
        return 2
    samples = {"A": {}, "B": {}}
    for _ in range(a.rounds):
        for side, binary in (("A", a.a), ("B", a.b)):
            for bm in run_once(binary, a.filter, a.min_time):
                for key, value in bm.items():
                    if key.startswith("ns_") or key == "particle_steps/s":
                        samples[side].setdefault((bm["name"], key), []).append(value)
    for side, binary in (("A", a.a), ("B", a.b)):
        print("# %s = %s" % (side, binary))
        for (name, key), vals in sorted(samples[side].items()):
            scale, unit = (1e-6, "M/s") if key == "particle_steps/s" else (1.0, "ns")
            med, lo, hi = (statistics.median(vals) * scale, min(vals) * scale, max(vals) * scale)
            print("%s %s %s: median %.4g min %.4g max %.4g %s" % (side, name, key, med, lo, hi, unit))
    return 0


if __name__ == "__main__":
    sys.exit(main())
