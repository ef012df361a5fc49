#!/usr/bin/python3
"""The layer of workpiece particles at an SPH.NO.F tool, frame by frame, and the force in blocks: what
docs/numerics.md §5.2 uses to tell a wall that holds a steady chip from one under which a stagnant layer
grows (the drift of rule A1, `--sph-tool-state evolved`).

    /usr/bin/python3 validation/tool_layer.py RUN.h5 [RUN.h5 ...] [--block-us 50] [--out FILE.md]

Per frame (orthogonal SPH.NO.F runs; FE runs have no tool particles and get only the force blocks):
  * tool particles: median, 95th percentile and largest pressure [GPa], how many above 1 GPa;
  * face particles (tool particles with a workpiece particle within FACE_DX x dx): count, mean density
    ratio rho/rho0, share at p = 0 (a face particle at p = 0 pushes nothing back: the chip is then held
    off by its own stress only);
  * the layer (workpiece particles within LAYER_DX x dx of a tool particle): count, median speed relative
    to the tool [m/s] (the tool moves at the cutting speed along +x), median plastic strain [-].
Force blocks: Fc and Ff means [N] over consecutive blocks of --block-us microseconds.
"""
import argparse
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import cclib  # noqa: E402

cclib.require()

import numpy as np  # noqa: E402

import h5io  # noqa: E402

FACE_DX = 1.6   # a tool particle with a workpiece neighbour this close [dx] lies on the contact face
LAYER_DX = 3.0  # a workpiece particle this close to a tool particle [dx] belongs to the layer (2 h = 3 dx)
RHO0 = 2700.0   # A2024-T351 [kg/m^3] (docs/numerics.md §0)


def nearest_distance(a, b, chunk=512):
    """For each point of a (N x 2), the distance to the nearest point of b (M x 2) [m] (brute force in chunks)."""
    out = np.empty(len(a))
    for k in range(0, len(a), chunk):
        d = a[k:k + chunk, None, :] - b[None, :, :]
        out[k:k + chunk] = np.sqrt(np.min(np.einsum("ijk,ijk->ij", d, d), axis=1))
    return out


def frame_row(fr, dx, tool_velocity):
    """The numbers of one frame (a dict), or None without tool particles."""
    body = fr["body"]
    tool, wp = body == h5io.BODY_TOOL, body == h5io.BODY_WORKPIECE
    if not np.any(tool) or not np.any(wp):
        return None
    xt, xw = fr["x_m"][tool], fr["x_m"][wp]
    pt, rt = fr["p_Pa"][tool], fr["rho_kg_m3"][tool] / RHO0
    face = nearest_distance(xt, xw) < FACE_DX * dx
    layer = nearest_distance(xw, xt) < LAYER_DX * dx
    vrel = fr["v_m_s"][wp][layer] - tool_velocity
    return {"t_ms": fr["t_s"] * 1e3, "p_med_GPa": np.median(pt) / 1e9, "p95_GPa": np.percentile(pt, 95) / 1e9,
            "p_max_GPa": pt.max() / 1e9, "n_over_1GPa": int(np.count_nonzero(pt > 1e9)),
            "n_face": int(np.count_nonzero(face)), "face_rho_ratio": float(rt[face].mean()) if face.any() else np.nan,
            "face_p0_share": float(np.mean(pt[face] <= 0.0)) if face.any() else np.nan,
            "n_layer": int(np.count_nonzero(layer)),
            "layer_vrel_m_s": float(np.median(np.hypot(vrel[:, 0], vrel[:, 1]))) if layer.any() else np.nan,
            "layer_eps_p": float(np.median(fr["eps_p"][wp][layer])) if layer.any() else np.nan}


FRAME_COLUMNS = (("t_ms", "t [ms]", "%.3f"), ("p_med_GPa", "tool p median [GPa]", "%.2f"),
                 ("p95_GPa", "tool p 95 % [GPa]", "%.2f"), ("p_max_GPa", "tool p max [GPa]", "%.2f"),
                 ("n_over_1GPa", "tool p > 1 GPa", "%d"), ("n_face", "face particles", "%d"),
                 ("face_rho_ratio", "face rho/rho0", "%.4f"), ("face_p0_share", "face at p = 0", "%.2f"),
                 ("n_layer", "layer particles", "%d"), ("layer_vrel_m_s", "layer speed rel. tool [m/s]", "%.2f"),
                 ("layer_eps_p", "layer plastic strain", "%.2f"))


def force_blocks(run, block_s):
    """[(t0_ms, t1_ms, Fc mean, Ff mean)] over consecutive blocks of block_s seconds."""
    t, fc, ff = run.force["t_s"], run.force["Fc_N"], run.force["Ff_N"]
    out = []
    for a in np.arange(0.0, t[-1] + 1e-12, block_s):
        m = (t >= a) & (t < a + block_s)
        if np.count_nonzero(m):
            out.append((a * 1e3, (a + block_s) * 1e3, float(fc[m].mean()), float(ff[m].mean())))
    return out


def report(paths, block_us):
    lines = []
    for path in paths:
        run = h5io.Run(path)
        a = run.attrs
        lines += ["## %s (%s, resolution %s, %s)" % (os.path.basename(path), run.label, run.resolution,
                                                      a.get("sph_tool_state", "FE tool")), "",
                  "status: %s; command: `%s`" % (run.status, a.get("command_line", "?")), ""]
        rows = [("%.3f-%.3f" % (b[0], b[1]), "%.0f" % b[2], "%.0f" % b[3]) for b in force_blocks(run, block_us * 1e-6)]
        lines += cclib.md_table(("block [ms]", "Fc [N]", "Ff [N]"), rows).splitlines() + [""]
        if run.tool != "sph" or run.scene != "orthogonal":
            continue
        v_tool = np.array([float(a["speed_m_min"]) / 60.0, 0.0])
        frows = []
        for i in range(len(run.frames)):
            fr = run.frame(i)
            if fr["t_s"] <= 0.0:
                continue
            r = frame_row(fr, run.dx, v_tool)
            if r is not None:
                frows.append([fmt % r[k] for k, _, fmt in FRAME_COLUMNS])
        lines += cclib.md_table([h for _, h, _ in FRAME_COLUMNS], frows).splitlines() + [""]
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+", help="run files (.h5)")
    ap.add_argument("--block-us", type=float, default=50.0, help="force block length [us] (default 50)")
    ap.add_argument("--out", help="write the Markdown here instead of stdout")
    a = ap.parse_args(argv)
    if not a.block_us > 0:
        ap.error("--block-us must be > 0 [us], got %g" % a.block_us)
    text = report(a.runs, a.block_us)
    if a.out:
        with open(a.out, "w") as fh:
            fh.write(text + "\n")
    else:
        print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
