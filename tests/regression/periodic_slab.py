#!/usr/bin/python3
"""A periodic slab reproduces plane strain (issue 33, docs/numerics.md §11; CTest `periodic_slab`, labels
`3d;full`: about 20 CPU minutes).

The orthogonal cut at resolution 4 (dx = 0.1 mm; --resolution N for another, e.g. 6: about 40 CPU minutes), the driver's default problem (0.3 ms, window 0.15-0.3 ms), once
in 2D and once as a 3D slab with periodic sides (`--dimension 3 --sides periodic`: 10 layers, the narrowest
period the cell grid takes), for SPH.NO.F and the FE tool at CF = 0.17. Periodic z is plane strain by
construction, so the forces per unit width (Fc_mean_N_per_mm, Ff_mean_N_per_mm) must agree. The criterion is
the issue's: within 2 % of the 2D value, judged on the 95 % intervals, |F3 - F2| + sqrt(h3^2 + h2^2) <= 0.02
|F2| for Fc; Ff is printed beside it (for the FE tool at CF 0.17 Ff is a small difference of large terms, so
2 % of it is below the noise). A run without an interval (too few blocks in its window) fails the check:
the agreement is then not shown. The 3D and 2D SPH discretisations differ (the 3D kernel's support holds
about four times the neighbours), so agreement is a numerical result, not an identity.
Exit 0 when both models agree, 1 otherwise; --keep DIR keeps the runs, --from DIR judges runs made before.
"""
import argparse
import math
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "validation"))
import cclib  # noqa: E402

cclib.require("h5py")
import h5py  # noqa: E402

TOL = 0.02
MODELS = [("sph", ["--tool", "sph"]), ("fem_cf0.17", ["--tool", "fem", "--cf", "0.17"])]


def attrs(path):
    with h5py.File(path, "r") as f:
        return {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--driver", required=True)
    ap.add_argument("--keep", help="directory for the runs (default: a temporary one, removed)")
    ap.add_argument("--jobs", type=int, default=2, help="runs at a time (each on one thread)")
    ap.add_argument("--resolution", type=int, default=4, help="particles across the feed (the CTest: 4)")
    ap.add_argument("--from", dest="from_dir", help="judge the runs already in this directory (<model>_2d.h5, "
                    "<model>_3d.h5 made by the commands this script runs) instead of running them")
    a = ap.parse_args()
    work = a.from_dir or a.keep or tempfile.mkdtemp(prefix="cc_periodic_")
    os.makedirs(work, exist_ok=True)
    runs = []
    for name, args in MODELS:
        r = ["--resolution", str(a.resolution)]
        for dim, extra in (("2d", r), ("3d", ["--dimension", "3", "--sides", "periodic"] + r)):
            out = os.path.join(work, "%s_%s.h5" % (name, dim))
            runs.append((name, dim, out, [a.driver] + args + extra + ["--frames", "1", "--threads", "1", "--quiet",
                                                                        "--overwrite", "--out", out]))
    ok = True
    try:
        pending = [] if a.from_dir else list(runs)
        active = []
        while pending or active:
            while pending and len(active) < a.jobs:
                r = pending.pop(0)
                active.append((r, subprocess.Popen(r[3], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)))
            r, p = active.pop(0)
            text = p.communicate()[0]
            if p.returncode != 0:
                print("FAIL: %s %s exited %d:\n%s" % (r[0], r[1], p.returncode, text[-2000:]))
                return 1
        for name, _ in MODELS:
            a2, a3 = attrs(os.path.join(work, name + "_2d.h5")), attrs(os.path.join(work, name + "_3d.h5"))
            line = []
            for q in ("Fc", "Ff"):
                f2, f3 = float(a2[q + "_mean_N_per_mm"]), float(a3[q + "_mean_N_per_mm"])
                h2 = float(a2.get(q + "_ci95_N_per_mm", math.nan))
                h3 = float(a3.get(q + "_ci95_N_per_mm", math.nan))
                d, h = f3 - f2, math.hypot(h2, h3)
                line.append("%s 2D %.2f +- %.2f, periodic 3D %.2f +- %.2f N/mm: difference %+.2f %% +- %.2f %%" %
                            (q, f2, h2, f3, h3, 100 * d / f2, 100 * h / abs(f2)))
                if q == "Fc":
                    good = math.isfinite(h) and abs(d) + h <= TOL * abs(f2)
                    ok &= good
                    line[-1] += " -> %s" % ("within 2 %" if good else "NOT within 2 %" if math.isfinite(h) else
                                            "no interval: not shown")
            print("%s (steady 2D %s, 3D %s; 3D %s layers, width %.2f mm): %s" % (
                name, a2.get("steady"), a3.get("steady"), a3.get("n_z_layers"), float(a3["width_mm"]), "; ".join(line)))
    finally:
        if not a.keep and not a.from_dir:
            shutil.rmtree(work, ignore_errors=True)
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
