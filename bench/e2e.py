#!/usr/bin/python3
"""End-to-end benchmark: runs the driver on the orthogonal scene for a list of resolutions, tool
models and thread counts, and prints a markdown table of particles, steps, particle-steps/s (the
driver's time-stepping loop), the share of the step spent in the pair loop and in the tool, the
1 -> 2 thread speedup, and the peak resident memory per particle (GNU time's maximum RSS of the
whole process, divided by the particle count).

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

try:
    import h5py
except ImportError:
    sys.exit("bench/e2e.py needs h5py: apt-get install python3-h5py, and run it with /usr/bin/python3")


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


def run_one(driver, out_dir, res, model, threads, t_end_us):
    tag = f"o{res}_{model}_t{threads}"
    out = os.path.join(out_dir, tag + ".h5")
    tool = ["--tool", "sph"] if model == "sph" else ["--tool", "fem", "--cf", "0.17"]
    cmd = ["/usr/bin/time", "-f", "maxrss_kib %M", driver, "--scene", "orthogonal", *tool,
           "--resolution", str(res), "--t-end-ms", str(t_end_us / 1000.0), "--frames", "0",
           "--threads", str(threads), "--out", out, "--overwrite"]
    if res < 10:
        cmd += ["--length-mm", "3.2"]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({p.returncode}):\n{p.stdout}\n{p.stderr}")
    rss = [int(l.split()[1]) for l in p.stderr.splitlines() if l.startswith("maxrss_kib")][-1]
    with h5py.File(out, "r") as f:
        a = f.attrs
        n = int(a["n_particles"])
        tot = float(a["time_step_total_s"])
        return dict(res=res, model=model, threads=threads, n=n, steps=int(a["n_steps"]),
                    psps=float(a["particle_steps_per_s"]), pair=float(a["time_pair_loop_s"]) / tot,
                    tool=float(a["time_tool_s"]) / tot, rss_kib=rss, cmd=" ".join(cmd[3:]))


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
    os.makedirs(a.out_dir, exist_ok=True)
    rows = []
    with competing_load(a.load):
        for res in [int(r) for r in a.resolutions.split(",")]:
            for model in a.models.split(","):
                for th in [int(t) for t in a.threads.split(",")]:
                    t_end = a.t_end_us if a.t_end_us else 40.0 * 10.0 / res
                    r = run_one(a.driver, a.out_dir, res, model, th, t_end)
                    r["t_end_us"] = t_end
                    rows.append(r)
                    print(f"# {r['cmd']}: {r['psps'] / 1e6:.2f} M particle-steps/s", file=sys.stderr, flush=True)
    if a.load:
        print("(with one competing CPU-bound process: yes > /dev/null)")
    print("| resolution | model | particles | simulated [us] | steps | threads | M particle-steps/s | "
          "1->2 speedup | pair loop share | tool share | peak RSS [KiB/particle] |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        one = [q for q in rows if q["res"] == r["res"] and q["model"] == r["model"] and q["threads"] == 1]
        sp = f"{r['psps'] / one[0]['psps']:.2f}" if one and r["threads"] != 1 else ""
        print(f"| {r['res']} | {r['model']} | {r['n']} | {r['t_end_us']:.1f} | {r['steps']} | {r['threads']} | "
              f"{r['psps'] / 1e6:.2f} | {sp} | {100 * r['pair']:.0f} % | {100 * r['tool']:.1f} % | "
              f"{r['rss_kib'] / r['n']:.2f} |")


if __name__ == "__main__":
    main()
