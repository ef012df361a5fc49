#!/usr/bin/python3
"""A/B of two driver builds on the orthogonal scene, alternated, with the 1 -> 2 thread speed-up per round.

    /usr/bin/python3 bench/ab_e2e.py --a OLD/cutcompare --b build/drivers/cutcompare --rounds 6 \\
        --cases 10:fem:0.02,20:fem:0.01

Each case is RESOLUTION:MODEL:T_END_MS (MODEL fem = FE tool with CF 0.17, sph = SPH.NO.F). Per round and
case it runs A and B with 1 and 2 threads (the order of builds and of thread counts alternates between
rounds), and prints for each build the medians of the particle-steps/s (the driver's
`particle_steps_per_s`), of the 1 -> 2 speed-up taken within each round (a round's two runs are seconds
apart, so the host's slow drift cancels in the ratio) with its range, and of the pair-loop, tool and total
cost per particle-step [ns] from the driver's `time_*_s` attributes. On a shared or drifting host, compare
only the two builds of one invocation.

A and B may be the same executable with different driver options (--a-args, --b-args: e.g. --b-args
"--pair-list half") or environments (--a-env, --b-env: VAR=VALUE,...; e.g.
--a-args="--thread-policy fixed" gives a fixed thread count with sleeping waits, and with --a-env
GOMP_SPINCOUNT=300000 added a fixed count with libgomp's spinning waits; see drivers/wait_policy.hpp and
drivers/thread_governor.hpp). --load runs everything with one competing CPU-bound process (bench/e2e.py).
"""
import argparse
import os
import statistics as st
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "validation"))
import cclib  # noqa: E402

cclib.require("h5py")

import h5py  # noqa: E402

from e2e import competing_load  # noqa: E402


def run(binary, res, model, t_end_ms, threads, out, env=None, extra=()):
    """One orthogonal run; returns its particle-steps/s [M/s] and the pair-loop, tool and total cost per
    particle-step [ns] from the driver's attributes. Exits with the command and its output if it fails."""
    tool = ["--tool", "fem", "--cf", "0.17"] if model == "fem" else ["--tool", "sph"]
    args = ["--scene", "orthogonal", *tool, "--resolution", str(res), "--t-end-ms", str(t_end_ms),
            "--frames", "0", "--threads", str(threads)] + (["--length-mm", "3.2"] if res < 10 else []) + list(extra)
    rc, _, text, argv = cclib.run_driver(binary, args, out, env=env)
    if rc != 0:
        sys.exit(f"{' '.join(argv)} failed ({rc}):\n{text}")
    with h5py.File(out, "r") as f:
        a = f.attrs
        per = 1e9 / float(a["n_steps"]) / float(a["n_particles"])
        return dict(psps=float(a["particle_steps_per_s"]) / 1e6, pair=float(a["time_pair_loop_s"]) * per,
                    tool=float(a["time_tool_s"]) * per, total=float(a["time_step_total_s"]) * per)


def parse_cases(text):
    cases = []
    for c in text.split(","):
        parts = c.split(":")
        if len(parts) != 3 or parts[1] not in ("fem", "sph"):
            raise argparse.ArgumentTypeError(f"case '{c}': expected RESOLUTION:fem|sph:T_END_MS")
        cases.append((int(parts[0]), parts[1], float(parts[2])))
    return cases


def main(argv=None):
    ap = cclib.arg_parser(__doc__)
    ap.add_argument("--a", required=True, help="driver executable A (e.g. the old build)")
    ap.add_argument("--b", required=True, help="driver executable B (e.g. the new build)")
    ap.add_argument("--rounds", type=int, default=6, help="alternations (default 6)")
    ap.add_argument("--cases", type=parse_cases, default=parse_cases("10:fem:0.02,20:fem:0.01"),
                    help="RESOLUTION:fem|sph:T_END_MS,... (default 10:fem:0.02,20:fem:0.01)")
    ap.add_argument("--a-env", default="", help="VAR=VALUE,... added to A's environment")
    ap.add_argument("--b-env", default="", help="VAR=VALUE,... added to B's environment")
    ap.add_argument("--a-args", default="", help="driver options added to A's command line (split at spaces)")
    ap.add_argument("--b-args", default="", help="driver options added to B's command line (split at spaces)")
    ap.add_argument("--load", action="store_true", help="one competing CPU-bound process throughout")
    a = ap.parse_args(argv)
    if a.rounds < 1:
        sys.stderr.write("error: --rounds must be >= 1\n")
        return 2
    envs = {}
    for name, text in (("A", a.a_env), ("B", a.b_env)):
        env = dict(os.environ)
        for item in filter(None, text.split(",")):
            if "=" not in item:
                sys.stderr.write(f"error: --{name.lower()}-env '{item}': expected VAR=VALUE\n")
                return 2
            k, v = item.split("=", 1)
            env[k] = v
        envs[name] = env
    bins = [("A", a.a), ("B", a.b)]
    extras = {"A": a.a_args.split(), "B": a.b_args.split()}
    samples = {}
    with tempfile.TemporaryDirectory() as tmp, competing_load(a.load):
        out = os.path.join(tmp, "run.h5")
        for r in range(a.rounds):
            for (res, model, t_end) in a.cases:
                for name, binary in (bins if r % 2 == 0 else bins[::-1]):
                    for th in ((1, 2) if r % 2 == 0 else (2, 1)):
                        samples.setdefault((res, model, name, th), []).append(
                            run(binary, res, model, t_end, th, out, envs[name], extras[name]))
            print(f"# round {r + 1} of {a.rounds} done", file=sys.stderr, flush=True)
    for name, binary in bins:
        print(f"# {name} = {binary} {' '.join(extras[name])} {getattr(a, name.lower() + '_env')}")
    if a.load:
        print("# with one competing CPU-bound process (yes > /dev/null)")
    rows = []
    for (res, model, t_end) in a.cases:
        for name, _ in bins:
            one, two = samples[(res, model, name, 1)], samples[(res, model, name, 2)]
            sp = [y["psps"] / x["psps"] for x, y in zip(one, two)]
            med = lambda runs, k: st.median(x[k] for x in runs)
            rows.append((f"res {res} {model} {t_end} ms", name, f"{med(one, 'psps'):.2f}", f"{med(two, 'psps'):.2f}",
                         f"{st.median(sp):.2f} ({min(sp):.2f}-{max(sp):.2f})",
                         f"{med(one, 'pair'):.0f} / {med(two, 'pair'):.0f}",
                         f"{med(one, 'tool'):.1f} / {med(two, 'tool'):.1f}",
                         f"{med(one, 'total'):.0f} / {med(two, 'total'):.0f}"))
    print(cclib.md_table(("case", "build", "1 thread [M/s]", "2 threads [M/s]", "1->2 per round: median (min-max)",
                          "pair loop [ns] 1/2 thr", "tool [ns] 1/2 thr", "total [ns] 1/2 thr"), rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
