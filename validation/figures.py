#!/usr/bin/python3
"""Matplotlib (Agg) figures of the validation: Fig. 5-9 analogues of the paper. PNG only."""
import os

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import cutlib  # noqa: E402
from h5io import BODY_FIXED, BODY_TOOL, BODY_WORKPIECE  # noqa: E402

# The command that made the figures (set by the caller, e.g. report.py); when set, every figure carries it
# in small type at its bottom edge, so that a PNG seen on its own names how to regenerate it.
COMMAND = None


def _save(fig, path, dpi):
    """Write ``fig`` to ``path`` (PNG) with the COMMAND footer if one is set; close it; return ``path``."""
    if COMMAND:
        fig.text(0.005, 0.003, COMMAND, fontsize=5, ha="left", va="bottom", color="0.35", wrap=True)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


COLOURS = {("sph", None): "tab:green", ("fem", 0.0): "tab:blue", ("fem", 0.17): "tab:orange"}


def colour(key):
    return COLOURS.get(key, "tab:purple")


def _order(models):
    return sorted(models, key=lambda k: (k[0] != "sph", k[1] or 0.0))


def _scatter_size(ax_width_in, xrange_m, dx):
    pts = ax_width_in * 72.0 / max(xrange_m, 1e-12) * dx
    return max(pts * pts, 0.3)


def _zoom(frames, margin):
    boxes = []
    for fr in frames.values():
        if fr is None:
            continue
        x = fr["x_m"]
        boxes.append((x[:, 0].min(), x[:, 0].max(), x[:, 1].min(), x[:, 1].max()))
    chips = [fr["chip_box"] for fr in frames.values() if fr is not None and fr.get("chip_box")]
    src = chips if chips else boxes
    x0 = min(b[0] for b in src) - margin
    x1 = max(b[1] for b in src) + margin
    y0 = min(b[2] for b in src) - margin
    y1 = max(b[3] for b in src) + margin
    return x0, x1, y0, y1


def chip_morphology(path, frames, labels, dx, field="von_mises_Pa", title=""):
    """Fig. 5: last frame of each model side by side, coloured by von Mises [MPa] or eps_p."""
    keys = _order(frames)
    fig, axes = plt.subplots(1, len(keys), figsize=(5.0 * len(keys), 4.6), squeeze=False)
    vals = [frames[k][field][frames[k]["body"] == BODY_WORKPIECE] for k in keys if frames[k] is not None
            and field in frames[k]]
    vmax = max([float(np.nanmax(v)) for v in vals if v.size] or [1.0])
    scale, unit = (1e-6, "MPa") if field == "von_mises_Pa" else (1.0, "-")
    z = _zoom(frames, 0.4e-3)
    sc = None
    for ax, k in zip(axes[0], keys):
        fr = frames[k]
        if fr is None:
            ax.set_title(labels[k] + ": no frame")
            continue
        x, b = fr["x_m"], fr["body"]
        s = _scatter_size(4.0, z[1] - z[0], dx)
        for bid, c in ((BODY_FIXED, "0.35"), (BODY_TOOL, "0.6")):
            m = b == bid
            if np.any(m):
                ax.scatter(x[m, 0] * 1e3, x[m, 1] * 1e3, s=s, c=c, marker="s", linewidths=0)
        ov = fr.get("tool_overlay")
        if ov is not None and not np.any(b == BODY_TOOL):
            ax.scatter(ov[:, 0] * 1e3, ov[:, 1] * 1e3, s=s, c="0.85", marker="s", linewidths=0)
        m = b == BODY_WORKPIECE
        if field in fr:
            sc = ax.scatter(x[m, 0] * 1e3, x[m, 1] * 1e3, s=s, c=fr[field][m] * scale, cmap="viridis",
                            vmin=0, vmax=vmax * scale, marker="s", linewidths=0)
        else:
            ax.scatter(x[m, 0] * 1e3, x[m, 1] * 1e3, s=s, c="k", marker="s", linewidths=0)
        if fr.get("y_surface") is not None:
            ax.axhline(fr["y_surface"] * 1e3, color="r", lw=0.6, ls=":")
        ch = fr.get("chip")
        sub = ""
        if ch and ch["n"]:
            sub = "\nchip L=%.3f mm, t=%.3f mm" % (ch["length_m"] * 1e3, ch["thickness_m"] * 1e3)
        if k[0] == "fem":
            sub += ("\n(light grey: FE tool placed as the SPH.NO.F tool)" if ov is not None
                    else "\n(FE tool mesh not in the output)")
        ax.set_title("%s, t=%.3f ms%s" % (labels[k], fr["t_s"] * 1e3, sub), fontsize=9)
        ax.set_xlim(z[0] * 1e3, z[1] * 1e3)
        ax.set_ylim(z[2] * 1e3, z[3] * 1e3)
        ax.set_aspect("equal")
        ax.set_xlabel("x [mm]")
    axes[0][0].set_ylabel("y [mm]")
    fig.suptitle(title or "Chip morphology (cf. paper Fig. 5); red dotted: original surface", fontsize=10, y=0.995)
    fig.subplots_adjust(top=0.80, wspace=0.3, right=0.90)
    if sc is not None:
        cax = fig.add_axes([0.92, 0.15, 0.012, 0.62])
        fig.colorbar(sc, cax=cax, label=("von Mises [%s]" % unit) if field == "von_mises_Pa" else "plastic strain eps_p [-]")
    return _save(fig, path, 110)


def force_curves(path, series, bands, experiment=None, window=None, title=""):
    """Fig. 6: raw Fc(t), the saturating-exponential averaged curve, analytical bands, experiment if any.

    series: {key: dict(label, t_s, Fc_N, fit)}; bands: {cf: analytical_band dict}.
    """
    fig, ax = plt.subplots(figsize=(8.0, 5.0))
    tmax = 0.0
    for k in _order(series):
        s = series[k]
        c = colour(k)
        ax.plot(s["t_s"] * 1e3, s["Fc_N"], color=c, lw=0.6, alpha=0.35)
        if s.get("fit"):
            tt = np.linspace(s["t_s"][0], s["t_s"][-1], 400)
            ax.plot(tt * 1e3, cutlib.eval_saturating_exp(s["fit"], tt), color=c, lw=2.2,
                    label="%s: averaged curve, F_inf=%.0f N" % (s["label"], s["fit"]["F_inf"]))
        else:
            ax.plot([], [], color=c, label=s["label"] + " (no fit)")
        tmax = max(tmax, float(s["t_s"][-1]))
    for cf, b in sorted(bands.items()):
        c = colour(("fem", round(cf, 6)))
        lo, hi = b["Fc_plausible"]
        ax.axhspan(lo, hi, color=c, alpha=0.08)
        for name, v, ls in (("Merchant", b["merchant"]["Fc_N"], "--"), ("Lee-Shaffer", b["lee_shaffer"]["Fc_N"], ":")):
            ax.axhline(v, color=c, ls=ls, lw=1.0, label="%s CF=%g: %.0f N (analytical, not experimental)" % (name, cf, v))
    if experiment is not None:
        if experiment.is_curve:
            ax.plot(np.asarray(experiment.t_s) * 1e3, experiment.Fc_N, "k-", lw=1.8, label="experiment (%s)"
                    % os.path.basename(experiment.path))
        else:
            ax.axhline(experiment.Fc_N[0], color="k", lw=1.8, label="experiment mean %.0f N" % experiment.Fc_N[0])
    if window is not None:
        ax.axvspan(window.t0 * 1e3, window.t1 * 1e3, color="0.5", alpha=0.12,
                   label="steady window%s" % (" (fallback)" if window.fallback else ""))
    ax.set_xlim(0, tmax * 1e3 if tmax > 0 else 1)
    return _save_time_plot(fig, ax, path, "cutting force Fc [N]",
                           title or "Orthogonal cutting force (cf. paper Fig. 6); shaded bands: 0.9-1.4 x Merchant",
                           legend_fontsize=7, legend_loc="lower right")


def velocity_snapshots(path, rows, labels, dx, speed_m_s, title=""):
    """Fig. 7: velocity along the cutting direction; rows: {key: [frame-or-None, ...]} (one per time)."""
    keys = _order(rows)
    ncol = max(len(v) for v in rows.values())
    fig, axes = plt.subplots(len(keys), ncol, figsize=(4.3 * ncol, 3.6 * len(keys)), squeeze=False)
    allf = {(k, j): f for k in keys for j, f in enumerate(rows[k]) if f is not None}
    z = _zoom(allf, 0.4e-3) if allf else (0, 1e-3, 0, 1e-3)
    sc = None
    for i, k in enumerate(keys):
        for j in range(ncol):
            ax = axes[i][j]
            fr = rows[k][j] if j < len(rows[k]) else None
            if fr is None:
                ax.set_title("%s: no frame" % labels[k], fontsize=9)
                ax.axis("off")
                continue
            x, b = fr["x_m"], fr["body"]
            s = _scatter_size(3.5, z[1] - z[0], dx)
            m = b == BODY_TOOL
            if np.any(m):
                ax.scatter(x[m, 0] * 1e3, x[m, 1] * 1e3, s=s, c="0.6", marker="s", linewidths=0)
            m = b != BODY_TOOL
            vc = fr["v_m_s"][m] @ np.asarray(fr.get("e_c", (1.0, 0.0)))
            sc = ax.scatter(x[m, 0] * 1e3, x[m, 1] * 1e3, s=s, c=vc, cmap="jet", vmin=0, vmax=1.1 * speed_m_s,
                            marker="s", linewidths=0)
            note = fr.get("note", "")
            ax.set_title("%s, t=%.3f ms %s" % (labels[k], fr["t_s"] * 1e3, note), fontsize=9)
            ax.set_xlim(z[0] * 1e3, z[1] * 1e3)
            ax.set_ylim(z[2] * 1e3, z[3] * 1e3)
            ax.set_aspect("equal")
    fig.suptitle(title or "Velocity along the cutting direction (cf. paper Fig. 7)", fontsize=10, y=0.995)
    fig.subplots_adjust(top=0.90, hspace=0.35, right=0.90)
    if sc is not None:
        cax = fig.add_axes([0.92, 0.15, 0.012, 0.65])
        fig.colorbar(sc, cax=cax, label="velocity along cutting direction [m/s]")
    return _save(fig, path, 100)


def _fx_label(series):
    signs = {s.get("sign", 1.0) for s in series.values()}
    if signs == {-1.0}:
        return "horizontal force -Fx [N] (Fx = force on the tool)"
    return "horizontal force Fx [N]" if signs == {1.0} else "horizontal force +-Fx [N] (see table)"


def _save_time_plot(fig, ax, path, ylabel, title, legend_fontsize=8, legend_loc="best"):
    """Label a plot over time (x axis t [ms]), add the title, legend and grid, write it to ``path`` (PNG, 110 dpi),
    close it; return ``path``."""
    ax.set_xlabel("t [ms]")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=legend_fontsize, loc=legend_loc)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return _save(fig, path, 110)


def rotational_raw(path, series, title=""):
    """Fig. 8: horizontal force from entry to exit, raw, with the engagement window marked."""
    fig, ax = plt.subplots(figsize=(8.0, 4.8))
    for k in _order(series):
        s = series[k]
        ax.plot(s["t_s"] * 1e3, s["F"], color=colour(k), lw=0.8, label=s["label"])
        if s.get("window") is not None:
            ax.axvline(s["window"].t0 * 1e3, color=colour(k), ls=":", lw=0.7)
            ax.axvline(s["window"].t1 * 1e3, color=colour(k), ls=":", lw=0.7)
    return _save_time_plot(fig, ax, path, _fx_label(series),
                           title or "Rotational cut, horizontal force entry to exit (cf. paper Fig. 8)")


def rotational_fits(path, series, title=""):
    """Fig. 9: second-order polynomial fits with their peaks."""
    fig, ax = plt.subplots(figsize=(8.0, 4.8))
    for k in _order(series):
        s = series[k]
        f = s.get("fit")
        if not f:
            continue
        tt = np.linspace(f["t0"], f["t1"], 300)
        ax.plot(s["t_s"] * 1e3, s["F"], color=colour(k), lw=0.5, alpha=0.25)
        ax.plot(tt * 1e3, cutlib.eval_polynomial(f, tt), color=colour(k), lw=2.2,
                label="%s: peak %.3g N at %.4f ms" % (s["label"], s["peak"]["F_peak"], s["peak"]["t_peak"] * 1e3))
        ax.plot([s["peak"]["t_peak"] * 1e3], [s["peak"]["F_peak"]], "o", color=colour(k))
    return _save_time_plot(fig, ax, path, _fx_label(series) + ", quadratic fit",
                           title or "Rotational cut, second-order polynomial fits (cf. paper Fig. 9)")
