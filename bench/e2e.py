#!/usr/bin/python3
"""End-to-end benchmark: runs the driver on the orthogonal scene for a list of resolutions, tool
models and thread counts, and prints a markdown table of particles, steps, particle-steps/s (the
driver's time-stepping loop), the share of the step spent in the pair loop and in the tool, the
1 -> 2 thread speedup, and the peak resident memory per particle (the maximum RSS of the driver process
from the kernel's rusage, as GNU time reports it, divided by the particle count). The runs are the jobs of
a study (bench/study), run one after the other.

    /usr/bin/python3 bench/e2e.py --driver build/drivers/cutcompare [--resolutions 10,20,40]
        [--models fem,sph] [--threads 1,2] [--out-dir /tmp/cc_e2e] [--load]

Run it on an otherwise idle machine: the rates are wall-clock rates. Each run simulates
--t-end-us microseconds (default: 40 us x 10 / resolution, so that every run costs about the same).
--load starts one competing CPU-bound process (`yes > /dev/null`) from this process before the first
run and stops it after the last one, whatever happens (error, Ctrl-C, SIGTERM): the rates then show
how the driver behaves on a machine that is not idle (issue 18).
"""
import argparse
import contextlib
import os
import signal
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "study"))
import study  # noqa: E402  (bench/study: the runs are the jobs of a study, run one after the other; it puts
import studylib  # noqa: E402  validation/ on sys.path for cclib)
import cclib  # noqa: E402


@contextlib.contextmanager
def competing_load(active=True):
    """One CPU-bound competitor (`yes` writing to /dev/null) for the duration of the block; stopped in
    every case. SIGTERM is turned into SystemExit while it runs so that the block's exit still stops it."""
    if not active:
        yield None
        return
    old = signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    p = subprocess.Popen(["yes"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        yield p
    finally:
        p.kill()
        p.wait()
        signal.signal(signal.SIGTERM, old)


def e2e_study(resolutions, models, threads, t_end_us):
    """The benchmark's runs as a study: resolution x model x threads, orthogonal, no frames; FE at CF 0.17;
    per resolution its simulated time (t_end_us(res) [us]) and, below 10, a 3.2 mm workpiece."""
    grids, sets = [], []
    for res in resolutions:
        for model in models:
            g = {"resolution": [res], "tool": [model], "threads": list(threads)}
            if model == "fem":
                g["cf"] = [0.17]
            grids.append(g)
        opts = {"t-end-ms": t_end_us(res) / 1000.0}
        if res < 10:
            opts["length-mm"] = 3.2
        sets.append({"when": {"resolution": res}, "options": opts})
    return studylib.validate({"study": {"name": "e2e", "job-dir": "o{resolution}_{tool}_t{threads}"},
                              "base": {"scene": "orthogonal", "frames": 0, "quiet": True},
                              "grid": grids, "set": sets}, "e2e")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--driver", default="build/drivers/cutcompare")
    ap.add_argument("--resolutions", default="10,20,40")
    ap.add_argument("--models", default="fem,sph")
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--t-end-us", type=float, default=None, help="simulated time per run [us]")
    ap.add_argument("--out-dir", default="/tmp/cc_e2e")
    ap.add_argument("--load", action="store_true",
                    help="run with one competing CPU-bound process (yes > /dev/null), started and stopped here")
    a = ap.parse_args()
    st = e2e_study([int(r) for r in a.resolutions.split(",")], a.models.split(","),
                   [int(t) for t in a.threads.split(",")],
                   lambda res: a.t_end_us if a.t_end_us else 40.0 * 10.0 / res)
    # one job at a time (the rates are wall-clock rates); every run is fresh (--force), as --overwrite was
    with competing_load(a.load):
        jobs, _ = study.run_study(st, a.out_dir, a.driver, jobs=1, force=True)
    rows = []
    for j in jobs:
        r = study.read_json(os.path.join(j["dir"], "result.json"))
        if not r or r.get("rc") != 0:
            raise SystemExit("%s failed (%s): %s" % (r and r.get("command"), r and r.get("rc"),
                                                     os.path.join(j["dir"], "driver.log")))
        at = r["attrs"]
        n, tot = int(at["n_particles"]), float(at["time_step_total_s"])
        o = j["options"]
        rows.append(dict(res=int(o["resolution"]), model=o["tool"], threads=int(o["threads"]), n=n,
                         steps=int(at["n_steps"]), psps=float(at["particle_steps_per_s"]),
                         pair=float(at["time_pair_loop_s"]) / tot, tool=float(at["time_tool_s"]) / tot,
                         rss_kib=r["max_rss_kib"], t_end_us=float(o["t-end-ms"]) * 1000.0))
        print(f"# {r['command']}: {rows[-1]['psps'] / 1e6:.2f} M particle-steps/s", file=sys.stderr, flush=True)
    if a.load:
        print("(with one competing CPU-bound process: yes > /dev/null)")
    cells = []
    for r in rows:
        one = [q for q in rows if q["res"] == r["res"] and q["model"] == r["model"] and q["threads"] == 1]
        sp = f"{r['psps'] / one[0]['psps']:.2f}" if one and r["threads"] != 1 else ""
        cells.append((r["res"], r["model"], r["n"], f"{r['t_end_us']:.1f}", r["steps"], r["threads"],
                      f"{r['psps'] / 1e6:.2f}", sp, f"{100 * r['pair']:.0f} %", f"{100 * r['tool']:.1f} %",
                      f"{r['rss_kib'] / r['n']:.2f}"))
    print(cclib.md_table(("resolution", "model", "particles", "simulated [us]", "steps", "threads",
                          "M particle-steps/s", "1->2 speedup", "pair loop share", "tool share",
                          "peak RSS [KiB/particle]"), cells))


if __name__ == "__main__":
    main()
