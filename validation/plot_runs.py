#!/usr/bin/python3
"""Side-by-side comparison figure of cutcompare runs (matplotlib, PNG; optional GIF).

    /usr/bin/python3 validation/plot_runs.py runs/                 # every *.h5 under runs/
    /usr/bin/python3 validation/plot_runs.py runs/*.h5 --gif       # also the animation

One figure per scene, written as <out-dir>/<scene>_comparison.png (out-dir: --out-dir, else the directory
of the first input), with
  * top row: the chip of every model at its last frame, side by side on the same axes and the same colour
    scale (von Mises stress of the workpiece particles [MPa]; fixed particles dark grey, SPH tool
    particles light grey) and the tool outline (/frames/NNNN/tool_outline_m) in black;
  * bottom: Fc (solid) and Ff (dashed) of every model on one plot [N]: the raw force samples (thin) and
    a trailing moving average over --ma-us of simulated time (bold); the steady window of the comparison
    table is shaded and the table's mean over it (mean of the samples with t0 <= t <= t1, the
    Fc_mean_N / Ff_mean_N of the run file) is drawn as a short black bar over the window.
--gif also writes <scene>_comparison.gif: the chips forming, one picture per frame time (the frames of
all runs at the nearest time), through matplotlib's Pillow writer (Debian python3-pil).
Files of an unfinished run (status "running") are drawn too; the title says the status when it is not
"completed". 3-D runs (x_m with 3 columns, root attribute dimension = 3) are drawn as their middle slice,
the particles with |z| < dx (dx = the run's dx_m), in the same xy axes; the panel and the figure titles
say so. Exit code 2 with a message for unusable input.
"""
import argparse
import glob
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # validation/: cclib and h5io
import cclib  # noqa: E402

cclib.require()

import matplotlib  # noqa: E402
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import h5py  # noqa: E402

from h5io import BODY_FIXED, BODY_TOOL, BODY_WORKPIECE, ContractError, Run  # noqa: E402

COLOURS = {("sph", None): "tab:green", ("fem", 0.0): "tab:blue", ("fem", 0.17): "tab:orange"}
EXTRA = ["tab:purple", "tab:red", "tab:brown", "tab:pink", "tab:olive", "tab:cyan"]


def collect(paths):
    """Run objects of every .h5 named or found under a named directory (staging files skipped)."""
    files = []
    for p in paths:
        if os.path.isdir(p):
            files += sorted(glob.glob(os.path.join(p, "*.h5")))
        elif os.path.isfile(p):
            files.append(p)
        else:
            raise ContractError("no such file or directory: %s" % p)
    files = [f for f in files if not f.endswith(".partial.h5")]
    if not files:
        raise ContractError("no .h5 run files in %s" % ", ".join(paths))
    return [Run(f) for f in files]


def order(runs):
    return sorted(runs, key=lambda r: (r.key[0] != "sph", r.key[1] or 0.0, float(r.resolution)))


def colour_of(runs):
    out, k = {}, 0
    for r in runs:
        if r.key in COLOURS and COLOURS[r.key] not in out.values():
            out[r.path] = COLOURS[r.key]
        else:
            out[r.path] = EXTRA[k % len(EXTRA)]
            k += 1
    return out


def label_of(r, several_resolutions):
    return r.label + (" (r%s)" % r.resolution if several_resolutions else "")


SLICE_3D = "middle slice |z| < dx"  # what a 3-D run's panel shows (the titles say it)


def read_frame(run, index):
    """Frame arrays (x_m as N x 2, body, von_mises_Pa, t_s), the tool outline (K x 2 or None) and
    "slice_3d" (bool). A 3-D frame (x_m N x 3) is cut to its middle slice: only the particles with
    |z| < dx are returned, with their x, y."""
    t, name = run.frames[index]
    with h5py.File(run.path, "r") as fh:
        g = fh["frames"][name]
        three_d = "x_m" in g and g["x_m"].ndim == 2 and g["x_m"].shape[1] == 3
        if three_d:
            miss = [f for f in ("body", "von_mises_Pa") if f not in g]
            if miss:
                raise ContractError("%s: frame %s lacks %s" % (run.path, name, ", ".join(miss)))
            x = np.asarray(g["x_m"][()])
            mid = np.abs(x[:, 2]) < run.dx
            fr = {"x_m": x[mid, :2], "body": np.asarray(g["body"][()])[mid],
                  "von_mises_Pa": np.asarray(g["von_mises_Pa"][()])[mid], "t_s": t}
        tool = np.asarray(g["tool_outline_m"][()]) if "tool_outline_m" in g else None
    if not three_d:
        fr = run.frame(index)
    fr["tool_outline_m"] = tool
    fr["slice_3d"] = three_d
    return fr


def slice_note(fr):
    """The title addition of a 3-D frame ("" for a 2-D one)."""
    return " (3D: %s)" % SLICE_3D if fr is not None and fr.get("slice_3d") else ""


def moving_average(t, y, width_s):
    """Trailing mean of y over the samples with t_i - width < t_j <= t_i (width in seconds)."""
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    if y.size == 0:
        return y
    c = np.concatenate([[0.0], np.cumsum(y)])
    lo = np.searchsorted(t, t - width_s, side="right")
    hi = np.arange(1, y.size + 1)
    return (c[hi] - c[lo]) / (hi - lo)


def steady_mean(run, name):
    """The table's mean: samples with t0 <= t <= t1 of the run's steady window (None when empty)."""
    t0, t1 = run.attr("steady_window_start_s"), run.attr("steady_window_end_s")
    if t0 is None or t1 is None:
        return None, None, None
    t = run.force["t_s"]
    m = (t >= t0) & (t <= t1)
    if not np.any(m):
        return None, t0, t1
    return float(np.mean(run.force[name][m])), t0, t1


def view_box(frames):
    """Axes limits around the tool tips and the chips: the tools' bounding box, grown by half its size."""
    boxes = []
    for fr in frames:
        if fr is None:
            continue
        o = fr["tool_outline_m"]
        if o is None:  # no outline stored (file of an older version): the tool particles, else all
            x = fr["x_m"][fr["body"] == BODY_TOOL]
            o = x if x.size else fr["x_m"]
        boxes.append((o[:, 0].min(), o[:, 0].max(), o[:, 1].min(), o[:, 1].max()))
    x0, x1 = min(b[0] for b in boxes), max(b[1] for b in boxes)
    y0, y1 = min(b[2] for b in boxes), max(b[3] for b in boxes)
    s = 0.5 * max(x1 - x0, y1 - y0)
    return x0 - s, x1 + s, y0 - s, y1 + 0.25 * s


def marker_size(ax, fig, xrange_m, dx):
    """Scatter marker area [pt^2] of a disc of diameter dx."""
    w_in = ax.get_position().width * fig.get_figwidth()
    pts = w_in * 72.0 / max(xrange_m, 1e-12) * dx
    return max(pts * pts, 0.2)


def draw_chip(ax, fig, fr, box, dx, vmax_mpa, title):
    ax.set_xlim(box[0] * 1e3, box[1] * 1e3)
    ax.set_ylim(box[2] * 1e3, box[3] * 1e3)
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=10)
    ax.set_xlabel("x [mm]")
    if fr is None:
        ax.text(0.5, 0.5, "no frame", transform=ax.transAxes, ha="center")
        return None
    s = marker_size(ax, fig, (box[1] - box[0]) * 1e3, dx * 1e3)
    x, b = fr["x_m"] * 1e3, fr["body"]
    for code, grey in ((BODY_FIXED, "0.35"), (BODY_TOOL, "0.8")):
        m = b == code
        if np.any(m):
            ax.scatter(x[m, 0], x[m, 1], s=s, c=grey, linewidths=0, rasterized=True)
    m = b == BODY_WORKPIECE
    sc = ax.scatter(x[m, 0], x[m, 1], s=s, c=fr["von_mises_Pa"][m] * 1e-6, cmap="viridis", vmin=0.0,
                    vmax=vmax_mpa, linewidths=0, rasterized=True)
    o = fr["tool_outline_m"]
    if o is not None:
        oc = np.vstack([o, o[:1]]) * 1e3
        ax.plot(oc[:, 0], oc[:, 1], "k-", lw=1.2)
    return sc


def vm_scale(frames):
    """Common von Mises colour scale [MPa]: 0 to the largest workpiece value of all frames shown."""
    v = [fr["von_mises_Pa"][fr["body"] == BODY_WORKPIECE] for fr in frames if fr is not None]
    v = [a for a in v if a.size]
    return max(float(np.max(a)) for a in v) * 1e-6 if v else 1.0


def figure(runs, out_png, ma_us):
    """Writes the comparison figure of `runs` (one scene) to out_png; returns the figure's title."""
    runs = order(runs)
    several = len({float(r.resolution) for r in runs}) > 1
    colours = colour_of(runs)
    last = [read_frame(r, len(r.frames) - 1) if r.frames else None for r in runs]
    box = view_box([f for f in last if f is not None]) if any(f is not None for f in last) else None
    vmax = vm_scale(last)
    n = len(runs)
    fig = plt.figure(figsize=(max(4.2 * n, 9.0), 8.4))
    gs = fig.add_gridspec(2, n, height_ratios=[1.0, 0.9], hspace=0.32, wspace=0.25)
    sc = None
    for i, (r, fr) in enumerate(zip(runs, last)):
        ax = fig.add_subplot(gs[0, i])
        st = "" if r.completed else " [%s]" % r.status
        t = " at t = %.3f ms" % (fr["t_s"] * 1e3) if fr is not None else ""
        if box is None:
            ax.text(0.5, 0.5, "no frame", transform=ax.transAxes, ha="center")
            ax.set_title(label_of(r, several) + st, fontsize=10)
            continue
        tint = r.attr("T_interface_max_K")  # thermal runs: the peak tool-chip interface temperature
        heat = "\npeak interface T = %.0f K" % float(tint) if tint is not None and np.isfinite(float(tint)) else ""
        s = draw_chip(ax, fig, fr, box, r.dx, vmax, label_of(r, several) + t + st + slice_note(fr) + heat)
        sc = s if s is not None else sc
        if i == 0:
            ax.set_ylabel("y [mm]")
    if sc is not None:
        cb = fig.colorbar(sc, ax=fig.axes[:n], fraction=0.025, pad=0.01)
        cb.set_label("von Mises stress [MPa]")
    axf = fig.add_subplot(gs[1, :])
    shaded = False
    for r in runs:
        t = r.force["t_s"]
        c = colours[r.path]
        lab = label_of(r, several)
        for name, ls in (("Fc_N", "-"), ("Ff_N", "--")):
            y = r.force[name]
            axf.plot(t * 1e3, y, ls, color=c, lw=0.5, alpha=0.35)
            axf.plot(t * 1e3, moving_average(t, y, ma_us * 1e-6), ls, color=c, lw=1.8,
                     label="%s %s" % (lab, name[:2]))
            mean, t0, t1 = steady_mean(r, name)
            if t0 is not None and not shaded:
                axf.axvspan(t0 * 1e3, t1 * 1e3, color="0.9", zorder=0, label="steady window (table)")
                shaded = True
            if mean is not None:
                axf.plot([t0 * 1e3, t1 * 1e3], [mean, mean], "-", color="k", lw=0.8)
    axf.axhline(0.0, color="0.5", lw=0.5)
    axf.set_xlabel("t [ms]")
    axf.set_ylabel("force on the tool [N]")
    axf.set_title("Fc (solid) and Ff (dashed): raw samples (thin), moving average over %g us (bold), "
                  "table mean over the steady window (black bar)" % ma_us, fontsize=9)
    axf.legend(fontsize=8, ncol=min(4, 2 * n + 1), loc="best")
    scene = runs[0].scene
    title = "cutcompare %s: %s" % (scene, ", ".join(label_of(r, several) for r in runs))
    if any(fr is not None and fr["slice_3d"] for fr in last):
        title += "\n3D runs drawn as their %s" % SLICE_3D
    fig.suptitle(title, fontsize=12)
    fig.savefig(out_png, dpi=110)
    plt.close(fig)
    return title


def animation(runs, out_gif, fps):
    from matplotlib.animation import FuncAnimation, PillowWriter
    runs = [r for r in order(runs) if r.frames]
    if not runs:
        raise ContractError("no frames to animate")
    several = len({float(r.resolution) for r in runs}) > 1
    times = [t for t, _ in max((r.frames for r in runs), key=len)]
    lasts = [read_frame(r, len(r.frames) - 1) for r in runs]
    box = view_box(lasts + [read_frame(r, 0) for r in runs])
    vmax = vm_scale(lasts)
    n = len(runs)
    fig, axes = plt.subplots(1, n, figsize=(max(4.2 * n, 6.0), 4.4), squeeze=False)
    fig.subplots_adjust(left=0.05, right=0.9, bottom=0.12, top=0.85, wspace=0.25)

    def draw(k):
        for ax, r in zip(axes[0], runs):
            ax.clear()
            i = r.nearest_frame(times[k])
            fr = read_frame(r, i)
            draw_chip(ax, fig, fr, box, r.dx, vmax,
                      "%s at t = %.3f ms%s" % (label_of(r, several), fr["t_s"] * 1e3, slice_note(fr)))
        return []

    draw(len(times) - 1)
    cax = fig.add_axes([0.92, 0.15, 0.015, 0.65])
    sm = plt.cm.ScalarMappable(cmap="viridis", norm=plt.Normalize(0.0, vmax))
    fig.colorbar(sm, cax=cax).set_label("von Mises [MPa]")
    anim = FuncAnimation(fig, draw, frames=len(times), blit=False)
    anim.save(out_gif, writer=PillowWriter(fps=fps), dpi=80)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("inputs", nargs="+", help="run files (.h5) or directories holding them")
    ap.add_argument("--out-dir", help="where <scene>_comparison.png goes (default: the first input's directory)")
    ap.add_argument("--ma-us", type=float, default=10.0,
                    help="width of the trailing moving average of the forces [us of simulated time] (default 10)")
    ap.add_argument("--gif", action="store_true", help="also write <scene>_comparison.gif (Pillow)")
    ap.add_argument("--fps", type=float, default=4.0, help="GIF frames per second (default 4)")
    a = ap.parse_args(argv)
    if not (a.ma_us > 0 and np.isfinite(a.ma_us)):
        ap.exit(2, "plot_runs: --ma-us must be a finite number > 0 [us], got %r\n" % a.ma_us)
    if not (a.fps > 0 and np.isfinite(a.fps)):
        ap.exit(2, "plot_runs: --fps must be a finite number > 0, got %r\n" % a.fps)
    try:
        runs = collect(a.inputs)
    except ContractError as e:
        ap.exit(2, "plot_runs: %s\n" % e)
    first = a.inputs[0]
    out_dir = a.out_dir or (first if os.path.isdir(first) else os.path.dirname(os.path.abspath(first)))
    if not os.path.isdir(out_dir):
        ap.exit(2, "plot_runs: --out-dir %s is not a directory\n" % out_dir)
    for scene in sorted({r.scene for r in runs}):
        sr = [r for r in runs if r.scene == scene]
        png = os.path.join(out_dir, "%s_comparison.png" % scene)
        figure(sr, png, a.ma_us)
        print("plot_runs: %s (%d runs)" % (png, len(sr)))
        if a.gif:
            gif = os.path.join(out_dir, "%s_comparison.gif" % scene)
            try:
                animation(sr, gif, a.fps)
            except ContractError as e:
                ap.exit(2, "plot_runs: %s\n" % e)
            print("plot_runs: %s" % gif)
    return 0


if __name__ == "__main__":
    sys.exit(main())
