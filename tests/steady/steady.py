#!/usr/bin/python3
"""The default SPH.NO.F configuration stays steady over a cut long enough to show the drift of rule A1.

    /usr/bin/python3 tests/steady/steady.py --driver build/drivers/cutcompare [--args "..."] [--out DIR]

Runs the orthogonal scene with the default tool model settings at resolution 6 for 0.4 ms (a cut of 5.3 feeds;
the run's steady window is its second half, 0.2-0.4 ms) and checks two physical facts about the force:
  1. the means of Fc over 0.2-0.3 ms and 0.3-0.4 ms differ by at most MAX_HALF_CHANGE (5 %): a force that
     still rises changes between two consecutive 0.1 ms windows (rule A1 at this resolution: +7.3 %; at
     resolution 10: +8.8 % between 0.1-0.15 and 0.15-0.2 ms);
  2. the driver's stationarity verdict (root attribute `steady`, docs/numerics.md §5.5) is 'yes'.
--args replaces the tool settings (e.g. "--sph-tool-state evolved" shows the check failing). Exit 0 if both
hold, 1 if not, 2 if the run did not complete.
"""
import argparse
import os
import shlex
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "validation"))
import cclib  # noqa: E402

cclib.require()

import numpy as np  # noqa: E402

from cclib import curves  # noqa: E402

MAX_HALF_CHANGE = 0.05  # the bound on the change between the two halves of the window [-]
ARGS = ["--scene", "orthogonal", "--tool", "sph", "--resolution", "6", "--t-end-ms", "0.4", "--frames", "0"]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--driver", required=True, help="the cutcompare binary")
    ap.add_argument("--args", default="", help="further driver arguments (the tool settings under test)")
    ap.add_argument("--out", help="keep the run file in this directory (default: a temporary one)")
    a = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(a.out or tmp, "steady_sph.h5")
        if a.out:
            os.makedirs(a.out, exist_ok=True)
        args = ARGS + shlex.split(a.args)
        rc, wall, text, argv_run = cclib.run_driver(a.driver, args, out, timeout=1800)
        print("%s (%.0f s, exit %s)" % (cclib.command_string(args), wall, rc))
        if rc != 0:
            print(text[-2000:])
            return 2
        f, attrs = curves.read_force(out)
    t, fc = f["t_s"], f["Fc_N"]
    first, second = curves.window_mean(t, fc, 0.2e-3, 0.3e-3), curves.window_mean(t, fc, 0.3e-3, 0.4e-3)
    change = second / first - 1.0
    steady = str(attrs.get("steady", "absent"))
    ok_halves, ok_steady = abs(change) <= MAX_HALF_CHANGE, steady == "yes"
    print("Fc 0.2-0.3 ms %.1f N, 0.3-0.4 ms %.1f N: change %+.2f %% (bound %.0f %%) %s"
          % (first, second, 100 * change, 100 * MAX_HALF_CHANGE, "ok" if ok_halves else "FAIL"))
    print("driver: steady %s (Fc slope %s +- %s N/ms, Ff slope %s +- %s N/ms) %s"
          % (steady, cclib.num(attrs.get("Fc_slope_N_per_ms"), "%.0f"), cclib.num(attrs.get("Fc_slope_ci95_N_per_ms"), "%.0f"),
             cclib.num(attrs.get("Ff_slope_N_per_ms"), "%.0f"), cclib.num(attrs.get("Ff_slope_ci95_N_per_ms"), "%.0f"),
             "ok" if ok_steady else "FAIL"))
    return 0 if ok_halves and ok_steady else 1


if __name__ == "__main__":
    sys.exit(main())
