#!/usr/bin/python3
"""EPP vs Johnson-Cook workpiece on the orthogonal scene, all three tool models, with cost (issue 8).

One command runs the driver (or reads existing files) for ``--material epp`` and ``--material jc`` with
SPH.NO.F and the FE tool at ``--cf 0,0.17`` at one resolution and writes validation/report/MATERIALS.md plus a
figure. The six driver jobs are a study of bench/study (bench/study/examples/materials.toml is the default):
    /usr/bin/python3 validation/material_compare.py --resolution 10          # runs the six jobs
    /usr/bin/python3 validation/material_compare.py --from runs/materials_r10  # reads <DIR>/**/*.h5
Run files are grouped by their ``material`` root attribute (absent = epp, files older than issue 8), never
by their names. A run directory that already holds run files is refused (exit 2), never overwritten.

Flow stress for the analytical (Merchant / Lee-Shaffer) band
------------------------------------------------------------
EPP: sigma_y = 440 MPa (the paper's). JC has no single yield stress, so the band is evaluated with an
effective flow stress MEASURED in the runs: the mean von Mises stress of the plastically deformed
(eps_p > 0) workpiece particles in the primary shear zone of the last frame. Shear zone = particles within
ZONE_HALF_WIDTH_DX * dx of the shear plane, the segment from the tool tip to the original free surface at
the shear angle phi, restricted to ZONE_S_RANGE of its length (tip and free-surface ends excluded);
phi from the run's own chip thickness t_c (r = f / t_c, tan phi = r cos a / (1 - r sin a)); tool tip =
lowest SPH.NO.F tool particle in the last frame of the same material's SPH.NO.F run, moved at Vc along +x
to the analysed frame's time when the times differ (the FE tool has the identical profile and prescribed
motion; the motion is uniform after the 2 us ramp). The same measurement is applied to the EPP runs as a check
that it recovers ~440 MPa. The JC band uses the mean of the three JC models' measured values. As a cross
check the JC flow stress sigma_JC(eps_p, T, epsdot) at the zone's mean eps_p and T and a nominal
epsdot = NOMINAL_EPSDOT is printed (the frames hold no strain rate; C = 0.0083 makes the rate factor
1.08-1.10 for 1e4-1e5 1/s).

Exit codes: 0 ok (table written, also when a run is unstable -- it is recorded as such); 2 bad input (no
driver, no run files, unreadable files, a refused output directory).
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # validation/: cclib and the analysis modules
import cclib  # noqa: E402

cclib.require()

import argparse  # noqa: E402
import glob  # noqa: E402
import datetime  # noqa: E402
import math  # noqa: E402

import numpy as np  # noqa: E402
import h5py  # noqa: E402

import cutlib  # noqa: E402
import h5io  # noqa: E402
import pipeline  # noqa: E402
import refdata  # noqa: E402
from pipeline import BadInput, EXIT_BAD_INPUT, EXIT_OK  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))

SCENE = "orthogonal"
MATERIALS = ("epp", "jc")
MODEL_KEYS = (("sph", None), ("fem", 0.0), ("fem", 0.17))
EPP_SIGMA_Y_PA = 440e6
ZONE_HALF_WIDTH_DX = 2.0
ZONE_S_RANGE = (0.2, 0.8)
NOMINAL_EPSDOT = 1e5
SENSITIVITY_HALF_WIDTHS_DX = (1.0, 2.0, 3.0)
DEFAULT_REPORT = os.path.join(HERE, "report", "MATERIALS.md")


# ---------------------------------------------------------------- pure arithmetic (unit-tested)
def shear_angle_from_chip(feed_m, chip_m, rake_deg):
    """Shear angle [rad] from the chip thickness ratio r = f / t_c: tan phi = r cos a / (1 - r sin a)."""
    if feed_m <= 0 or chip_m <= 0:
        raise ValueError("feed and chip thickness must be positive (got %r, %r)" % (feed_m, chip_m))
    r = feed_m / chip_m
    a = math.radians(rake_deg)
    return math.atan2(r * math.cos(a), 1.0 - r * math.sin(a))


def shear_zone_mask(x, tip, phi_rad, feed_m, dx, half_width_dx=ZONE_HALF_WIDTH_DX, s_range=ZONE_S_RANGE):
    """Points within half_width_dx*dx of the shear plane (tool moving +x, surface at tip_y + feed).

    The plane runs from ``tip`` along (cos phi, sin phi) for L = feed / sin phi; only the part with
    s / L in ``s_range`` counts.
    """
    x = np.asarray(x, dtype=float).reshape(-1, 2)
    u = np.array([math.cos(phi_rad), math.sin(phi_rad)])
    nrm = np.array([-u[1], u[0]])
    d = x - np.asarray(tip, dtype=float)
    s = d @ u
    q = d @ nrm
    length = feed_m / math.sin(phi_rad)
    return (s >= s_range[0] * length) & (s <= s_range[1] * length) & (np.abs(q) <= half_width_dx * dx)


def jc_flow_stress(eps_p, epsdot, T_K, A, B, n, C, m, epsdot0, T_melt, T_room):
    """Johnson-Cook flow stress (A + B eps^n)(1 + C ln(epsdot/epsdot0))(1 - T*^m) [Pa].

    The rate term is floored at epsdot0 (no softening below the reference rate) and T* is clipped to [0, 1].
    """
    e = np.maximum(np.asarray(eps_p, dtype=float), 0.0)
    rate = 1.0 + C * np.log(np.maximum(np.asarray(epsdot, dtype=float) / epsdot0, 1.0))
    ts = np.clip((np.asarray(T_K, dtype=float) - T_room) / (T_melt - T_room), 0.0, 1.0)
    therm = 1.0 - ts ** m if m > 0 else np.ones_like(ts)
    return (A + B * e ** n) * rate * therm


def model_differences(values, relative=True):
    """Tool-model differences of one quantity: {pair label: 100 (a - b) / |b|} (relative, [%]) or a - b.

    ``values`` = {model key: number or None}; a pair with a missing (or, relative, zero) reference is None.
    Use relative=False for a quantity that changes sign between the models (the feed force).
    """
    sph, cf0, cf1 = (values.get(k) for k in MODEL_KEYS)

    def pct(a, b):
        if a is None or b is None or not (math.isfinite(a) and math.isfinite(b)):
            return None
        if not relative:
            return a - b
        if b == 0:
            return None
        return 100.0 * (a - b) / abs(b)

    return {"SPH.NO.F vs FE CF=0": pct(sph, cf0), "FE CF=0.17 vs FE CF=0": pct(cf1, cf0),
            "SPH.NO.F vs FE CF=0.17": pct(sph, cf1)}


def own_band(sigma_Pa, width_m, feed_m, rake_deg, key):
    """(low, high, Merchant Fc at the run's CF, note): the plausibility band a model is compared with.

    FE: the band at its CF; SPH.NO.F (friction not imposed): the envelope of CF = 0 and 0.17, Merchant at
    CF = 0 -- the convention of validate_orthogonal.py.
    """
    if key[0] == "sph":
        b0 = cutlib.analytical_band(sigma_Pa, width_m, feed_m, rake_deg, 0.0)
        b1 = cutlib.analytical_band(sigma_Pa, width_m, feed_m, rake_deg, 0.17)
        return (b0["Fc_plausible"][0], b1["Fc_plausible"][1], b0["merchant"]["Fc_N"],
                "CF=0..0.17 envelope (friction not imposed)")
    b = cutlib.analytical_band(sigma_Pa, width_m, feed_m, rake_deg, key[1])
    return b["Fc_plausible"][0], b["Fc_plausible"][1], b["merchant"]["Fc_N"], "CF=%g" % key[1]


# ---------------------------------------------------------------- run files
def material_of(run):
    return str(run.attr("material", "epp"))


def group_runs(runs, resolution):
    """{material: {model key: Run}} at one resolution; BadInput when nothing fits."""
    out = {}
    for mat in sorted({material_of(r) for r in runs}):
        sel = h5io.select([r for r in runs if material_of(r) == mat and float(r.resolution) == float(resolution)])
        if sel:
            out[mat] = sel
    if not out:
        raise BadInput("no %s run files at resolution %s" % (SCENE, resolution))
    return out


def last_frame_full(run):
    """Last frame with every dataset (h5io's reader keeps only the EPP fields; T_K comes with JC)."""
    if not run.frames:
        return None
    t, name = run.frames[-1]
    with h5py.File(run.path, "r") as fh:
        g = fh["frames"][name]
        fr = {k: np.asarray(g[k][()]) for k in g}
    fr["t_s"] = t
    return fr


def tool_tip(frame):
    """Lowest tool particle (largest x among the lowest), or None without tool particles."""
    tl = frame["x_m"][frame["body"] == h5io.BODY_TOOL]
    if tl.shape[0] < 3:
        return None
    low = np.nonzero(tl[:, 1] <= tl[:, 1].min() + 1e-12)[0]
    return tl[low[np.argmax(tl[low, 0])]]


def tip_at(tip, t_s, speed_m_s):
    """Tool tip at time t_s from (t_ref, position): the prescribed motion after the ramp is +x at Vc."""
    t_ref, x = tip
    return np.asarray(x, dtype=float) + np.array([speed_m_s * (t_s - t_ref), 0.0])


def fnum(run, name):
    return cclib.finite(run.attr(name))


def analyse_run(run, tip, note_tip):
    """Numbers of one run for the table."""
    feed = (fnum(run, "feed_mm") or 0.4) * 1e-3
    width = (fnum(run, "width_mm") or 4.0) * 1e-3
    rake = fnum(run, "rake_deg")
    rake = 17.5 if rake is None else rake
    r = {"run": run, "label": run.label, "key": run.key, "status": run.status, "feed_m": feed, "width_m": width,
         "rake_deg": rake, "Fc": fnum(run, "Fc_mean_N"), "Ff": fnum(run, "Ff_mean_N"),
         "chip_m": fnum(run, "chip_thickness_m"), "wall_s": fnum(run, "wall_s"),
         "psps": fnum(run, "particle_steps_per_s"), "n_particles": run.attr("n_particles"),
         "n_steps": run.attr("n_steps"), "notes": []}
    t = run.force["t_s"]
    if t.size:
        r["t_end_s"] = float(t[-1])
    if r["Fc"] is None and t.size:
        w = cutlib.steady_window(t, feed_m=feed, speed_m_s=(fnum(run, "speed_m_min") or 800.0) / 60.0)
        r["Fc"] = cutlib.window_stats(t, run.force["Fc_N"], w)["mean"]
        r["Ff"] = cutlib.window_stats(t, run.force["Ff_N"], w)["mean"]
        r["notes"].append("no driver mean; cutlib window %r%s" % (w, (": " + w.note) if w.note else ""))
    fr = last_frame_full(run)
    r["frame_t_s"] = fr["t_s"] if fr else None
    r["chip_src"] = "driver"
    if r["chip_m"] is None and fr is not None and len(run.frames) > 1:
        # a stopped run has no final-state chip metrics: cutlib's chip definition on its last frame instead
        first = run.frame(0)
        y0 = cutlib.surface_height(first["x_m"][first["body"] == h5io.BODY_WORKPIECE], run.dx)
        ch = cutlib.chip_metrics(fr["x_m"][fr["body"] == h5io.BODY_WORKPIECE], run.dx, y0)
        if ch["thickness_m"] > 0:
            r["chip_m"], r["chip_src"] = ch["thickness_m"], "cutlib"
            r["notes"].append("no driver chip_thickness_m (run stopped); chip thickness %.3f mm from "
                              "cutlib.chip_metrics on the last frame (t = %.4g ms), marked * in the table"
                              % (ch["thickness_m"] * 1e3, fr["t_s"] * 1e3))
    r["T_max_K"] = float(np.max(fr["T_K"][fr["body"] == h5io.BODY_WORKPIECE])) if fr and "T_K" in fr else None
    r["zone"] = None
    if fr is not None and tip is not None:
        tip = tip_at(tip, fr["t_s"], (fnum(run, "speed_m_min") or 800.0) / 60.0)
    if fr is not None and tip is not None and r["chip_m"]:
        phi = shear_angle_from_chip(feed, r["chip_m"], rake)
        wp = fr["body"] == h5io.BODY_WORKPIECE
        m = wp & (fr["eps_p"] > 0) & shear_zone_mask(fr["x_m"], tip, phi, feed, run.dx)
        if np.count_nonzero(m) >= 3:
            z = {"phi_deg": math.degrees(phi), "n": int(np.count_nonzero(m)),
                 "vm_mean_Pa": float(np.mean(fr["von_mises_Pa"][m])),
                 "vm_median_Pa": float(np.median(fr["von_mises_Pa"][m])),
                 "eps_p_mean": float(np.mean(fr["eps_p"][m])), "tip": note_tip}
            if "T_K" in fr:
                z["T_mean_K"] = float(np.mean(fr["T_K"][m]))
            z["vm_by_half_width"] = {}  # sensitivity of the measurement to the zone's half-width
            for hw in SENSITIVITY_HALF_WIDTHS_DX:
                mm = wp & (fr["eps_p"] > 0) & shear_zone_mask(fr["x_m"], tip, phi, feed, run.dx, half_width_dx=hw)
                if np.any(mm):
                    z["vm_by_half_width"][hw] = float(np.mean(fr["von_mises_Pa"][mm]))
            r["zone"] = z
        else:
            r["notes"].append("shear zone: fewer than 3 plastic particles")
    return r


def jc_constants(run):
    names = ("jc_A_Pa", "jc_B_Pa", "jc_n", "jc_C", "jc_m", "jc_epsdot0_per_s", "jc_T_melt_K", "jc_T_room_K")
    vals = [fnum(run, k) for k in names]
    return None if any(v is None for v in vals) else dict(zip(("A", "B", "n", "C", "m", "epsdot0", "T_melt",
                                                               "T_room"), vals))


def analyse(groups):
    res = {}
    for mat, models in groups.items():
        sph = models.get(("sph", None))
        sph_fr = last_frame_full(sph) if sph else None
        sph_tip = tool_tip(sph_fr) if sph_fr else None
        res[mat] = {}
        for key in MODEL_KEYS:
            run = models.get(key)
            if run is None:
                continue
            tip, note = None, ""
            if sph_tip is not None:
                tip, note = (sph_fr["t_s"], sph_tip), "SPH.NO.F tool tip, moved at Vc to the frame time"
            res[mat][key] = analyse_run(run, tip, note)
    # chip thickness with one definition (cutlib.chip_metrics) at one time for all runs: the driver gives none
    # for a stopped run, and its definition differs from cutlib's by up to ~0.1 mm
    times = [r["run"].frames[-1][0] for rows in res.values() for r in rows.values() if r["run"].frames]
    t_common = min(times) if times else None
    for rows in res.values():
        for r in rows.values():
            r["chip_common_m"], r["chip_common_t_s"] = None, None
            run = r["run"]
            if t_common is None or len(run.frames) < 2:
                continue
            i = run.nearest_frame(t_common, tol_s=0.01 * t_common)
            if i is None:
                continue
            first, fr = run.frame(0), run.frame(i)
            y0 = cutlib.surface_height(first["x_m"][first["body"] == h5io.BODY_WORKPIECE], run.dx)
            ch = cutlib.chip_metrics(fr["x_m"][fr["body"] == h5io.BODY_WORKPIECE], run.dx, y0)
            r["chip_common_m"], r["chip_common_t_s"] = (ch["thickness_m"] or None), fr["t_s"]
    # Fc over one window for all runs: from the driver's window start to the end of the shortest force series
    # (a stopped run's driver mean covers less than the others')
    ends = [r["t_end_s"] for rows in res.values() for r in rows.values() if r.get("t_end_s") is not None]
    starts = [fnum(r["run"], "steady_window_start_s") for rows in res.values() for r in rows.values()]
    t0 = max([v for v in starts if v is not None] or [cutlib.DEFAULT_WINDOW_S[0]])
    cw = cutlib.Window(t0, min(ends)) if ends and min(ends) > t0 else None
    for rows in res.values():
        for r in rows.values():
            f = r["run"].force
            r["common_window"] = cw
            r["Fc_cw"] = cutlib.window_stats(f["t_s"], f["Fc_N"], cw)["mean"] if cw and f["t_s"].size else None
            if r["Fc_cw"] is not None and not math.isfinite(r["Fc_cw"]):
                r["Fc_cw"] = None
            r["drift"] = None
            if cw is not None and f["t_s"].size:
                mid = 0.5 * (cw.t0 + cw.t1)
                a1 = cutlib.window_stats(f["t_s"], f["Fc_N"], cutlib.Window(cw.t0, mid))["mean"]
                a2 = cutlib.window_stats(f["t_s"], f["Fc_N"], cutlib.Window(mid, cw.t1))["mean"]
                if math.isfinite(a1) and math.isfinite(a2) and a1 != 0:
                    r["drift"] = 100.0 * (a2 - a1) / abs(a1)
    # effective flow stress per material
    sig = {}
    for mat, rows in res.items():
        if mat == "epp":
            sig[mat] = (EPP_SIGMA_Y_PA, "sigma_y = 440 MPa (the paper's EPP yield stress)")
        else:
            vals = [r["zone"]["vm_mean_Pa"] for r in rows.values() if r["zone"]]
            if vals:
                sig[mat] = (float(np.mean(vals)),
                            "mean over the %d %s models of the mean von Mises stress of the plastic particles in "
                            "the primary shear zone of the last frame" % (len(vals), mat.upper()))
            else:
                sig[mat] = (None, "not measurable (no shear zone found)")
        for r in rows.values():
            s = sig[mat][0]
            if s is None or r["Fc"] is None:
                r["band"] = None
                continue
            lo, hi, merch, what = own_band(s, r["width_m"], r["feed_m"], r["rake_deg"], r["key"])
            r["band"] = {"lo": lo, "hi": hi, "merchant": merch, "what": what, "inside": lo <= r["Fc"] <= hi}
    return res, sig


# ---------------------------------------------------------------- driver
def material_study(a):
    """The study (bench/study; default: bench/study/examples/materials.toml) of this comparison: per material
    SPH.NO.F and the FE tool at every --cf, one job each, in <runs dir>/<material>/<tool><cf>/."""
    st = pipeline.models_study("materials-r%d" % a.resolution, SCENE, [a.resolution], a.cf, a.t_end_ms, a.frames,
                               a.threads, job_dir="{material}/{tool}{cf}")
    st["grids"] = [dict({"material": list(MATERIALS)}, **{k: v for k, v in g.items() if k != "resolution"})
                   for g in st["grids"]]
    st["base"]["resolution"] = a.resolution
    if a.damage != "none":
        st["sets"].append(({"material": ["jc"]}, {"damage": a.damage}))
    return st


def run_all(a, directory):
    """Run the study; results are never overwritten: a directory that holds run files is refused."""
    for mat in MATERIALS:
        out = os.path.join(directory, mat)
        if os.path.isdir(out) and any(f.endswith(".h5") for _, _, fs in os.walk(out) for f in fs):
            raise BadInput("%s already holds run files: results are never overwritten; use --from %s or another "
                           "--runs-dir" % (out, directory))
    _, done = pipeline.run_study(a.driver, material_study(a), directory, jobs=max(1, min(a.jobs, 2)), force=False)
    return {d["job"]["name"]: d["rc"] for d in done}


def driver_messages(directory):
    """{material: the driver's per-run summary and error lines from driver.log} (its message for an unstable run)."""
    out = {}
    for mat in MATERIALS:
        # one driver.log per material (--tool all) or one per job (<material>/<tool><cf>/driver.log)
        logs = sorted(glob.glob(os.path.join(directory, mat, "driver.log"))
                      + glob.glob(os.path.join(directory, mat, "*", "driver.log")))
        lines = []
        for p in logs:
            with open(p, errors="replace") as fh:
                lines += [l.rstrip() for l in fh if l.startswith(SCENE + " ") or "error" in l or "unstable" in l]
        if logs:
            out[mat] = lines[-8:]
    return out


# ---------------------------------------------------------------- output
def _f(v, fmt="%.4g"):
    return "-" if v is None else fmt % v


def _pct(v):
    return "-" if v is None else "%+.1f %%" % v


def run_rows(res):
    rows = []
    for mat in res:
        for key in MODEL_KEYS:
            r = res[mat].get(key)
            if r is None:
                rows.append((mat.upper(), h5io.model_label(key), "not run") + ("-",) * (len(RUN_HEADER) - 3))
                continue
            epp = res.get("epp", {}).get(key)
            ratio = None
            if mat != "epp" and epp and epp["wall_s"] and r["wall_s"]:
                ratio = r["wall_s"] / epp["wall_s"]
            rows.append((mat.upper(), r["label"], short_status(r["status"]), _f(r["Fc"], "%.1f"), _f(r["Fc_cw"], "%.1f"),
                         _pct(r["drift"]),
                         _f(r["Ff"], "%.1f"),
                         _f(r["chip_m"] and r["chip_m"] * 1e3, "%.3f") + ("*" if r["chip_src"] != "driver" else ""),
                         _f(r["chip_common_m"] and r["chip_common_m"] * 1e3, "%.3f"), _f(r["T_max_K"], "%.0f"),
                         _f(r["wall_s"], "%.0f"), _f(r["psps"], "%.3g"), _f(ratio, "%.2f"),
                         _f(r["t_end_s"] * 1e3 if r.get("t_end_s") is not None else None, "%.3f")))
    return rows


def short_status(status):
    """'unstable: <check>' without the details (those go under the table), else the status itself."""
    if status.startswith("unstable"):
        q = status.split("'")
        return "**unstable** (exit 3): %s" % (q[1] if len(q) > 2 else status[:40])
    return status


RUN_HEADER = ("material", "tool model", "status", "Fc [N]", "Fc, common window [N]",
              "Fc drift in the common window", "Ff [N]", "chip t [mm]", "chip t, cutlib at common t [mm]",
              "T max last frame [K]",
              "wall [s]", "particle-steps/s", "wall JC/EPP", "simulated to [ms]")


def band_rows(res, sig):
    rows = []
    for mat in res:
        for key in MODEL_KEYS:
            r = res[mat].get(key)
            if r is None:
                continue
            z, b = r["zone"], r["band"]
            rows.append((mat.upper(), r["label"], _f(sig[mat][0] and sig[mat][0] * 1e-6, "%.0f"),
                         _f(z and z["vm_mean_Pa"] * 1e-6, "%.0f"), _f(z and z["eps_p_mean"], "%.2f"),
                         _f(z and z.get("T_mean_K"), "%.0f"), _f(z and z["phi_deg"], "%.1f"), _f(z and z["n"], "%d"),
                         _f(b and b["merchant"], "%.0f"),
                         "-" if b is None else "[%.0f, %.0f] (%s)" % (b["lo"], b["hi"], b["what"]),
                         _f(b and r["Fc"] / b["merchant"], "%.2f"), _f(b and r["Fc"] / b["hi"], "%.3f"),
                         "-" if b is None else ("yes" if b["inside"] else "NO"), _f(own_zone_ratio(r), "%.2f")))
    return rows


BAND_HEADER = ("material", "tool model", "sigma for band [MPa]", "zone mean von Mises [MPa]", "zone mean eps_p",
               "zone mean T [K]", "phi from chip [deg]", "zone particles", "Merchant Fc [N]", "band [N]",
               "Fc / Merchant", "Fc / band high", "Fc inside band", "Fc / Merchant(own zone stress)")


def own_zone_ratio(r):
    """Fc over Merchant evaluated with this run's own measured shear-zone stress (None without a zone)."""
    z = r["zone"]
    if z is None or r["Fc"] is None:
        return None
    merch = own_band(z["vm_mean_Pa"], r["width_m"], r["feed_m"], r["rake_deg"], r["key"])[2]
    return r["Fc"] / merch


# (result field, name, relative?): Ff changes sign between the tool models, so its differences are in N
DIFF_QUANTITIES = (("Fc", "Fc [%]", True), ("Fc_cw", "Fc over the common window [%]", True),
                   ("Ff", "Ff [N, a - b]", False),
                   ("chip_common_m", "chip thickness, cutlib at common t [%]", True))


def _dfmt(v, relative):
    return _pct(v) if relative else ("-" if v is None else "%+.0f N" % v)


def diff_rows(res):
    rows = []
    for q, name, rel in DIFF_QUANTITIES:
        for mat in res:
            d = model_differences({k: (res[mat][k][q] if k in res[mat] else None) for k in MODEL_KEYS}, rel)
            rows.append((name, mat.upper()) + tuple(_dfmt(v, rel) for v in d.values()))
    return rows


DIFF_HEADER = ("quantity", "material") + tuple(model_differences({}).keys())


def survival(epp_pct, jc_pct):
    """(same sign?, JC / EPP fraction) of one tool-model difference; (None, None) when one is missing."""
    if epp_pct is None or jc_pct is None:
        return None, None
    same = (epp_pct > 0) == (jc_pct > 0)
    return same, (jc_pct / epp_pct if epp_pct != 0 else None)


SURVIVE_HEADER = ("quantity", "difference", "EPP", "JC", "same sign", "JC / EPP")


def survive_rows(res):
    rows = []
    for q, name, rel in DIFF_QUANTITIES:
        de = model_differences({k: (res["epp"][k][q] if k in res["epp"] else None) for k in MODEL_KEYS}, rel)
        dj = model_differences({k: (res["jc"][k][q] if k in res["jc"] else None) for k in MODEL_KEYS}, rel)
        for pair in de:
            same, frac = survival(de[pair], dj[pair])
            rows.append((name, pair, _dfmt(de[pair], rel), _dfmt(dj[pair], rel),
                         "-" if same is None else ("yes" if same else "NO"), _f(frac, "%.2f")))
    return rows


def make_figure(path, res, sig):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import figures  # colours of the three models
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(13, 4.8), gridspec_kw={"width_ratios": [1.5, 1]})
    styles = {"epp": "-", "jc": "--"}
    for mat in res:
        for key, r in res[mat].items():
            t, fc = r["run"].force["t_s"], r["run"].force["Fc_N"]
            if t.size > 40:  # centred 20-sample (10 us) moving mean for readability, no padding at the ends
                k = np.ones(20) / 20.0
                fc = np.convolve(fc, k, mode="valid")
                t = t[10:10 + fc.size]
            ax1.plot(t * 1e3, fc, styles.get(mat, ":"), color=figures.colour(key), lw=1.2,
                     label="%s %s" % (mat.upper(), r["label"]))
    ax1.axvspan(0.1, 0.2, color="0.9", zorder=0, label="steady window")
    ax1.set_xlabel("t [ms]")
    ax1.set_ylabel("Fc [N] (10 us moving mean)")
    ax1.set_title("cutting force, orthogonal scene")
    ax1.legend(fontsize=8)
    ax1.grid(alpha=0.3)
    mats = list(res)
    width = 0.12
    xs = np.arange(len(MODEL_KEYS))
    for i, mat in enumerate(mats):
        for j, (q, hatch) in enumerate((("Fc", ""), ("Ff", "//"))):
            off = (i * 2 + j - (len(mats) * 2 - 1) / 2.0) * width
            vals = [res[mat][k][q] if k in res[mat] and res[mat][k][q] is not None else np.nan for k in MODEL_KEYS]
            ax2.bar(xs + off, vals, width, color=[figures.colour(k) for k in MODEL_KEYS],
                    alpha=1.0 if mat == "epp" else 0.55, hatch=hatch, edgecolor="k", lw=0.5)
        for jj, k in enumerate(MODEL_KEYS):
            b = res[mat].get(k, {}).get("band") if k in res[mat] else None
            if b:
                x0 = xs[jj] + (i * 2 - (len(mats) * 2 - 1) / 2.0) * width - width / 2
                ax2.plot([x0, x0 + 2 * width], [b["lo"]] * 2, "k-", lw=1)
                ax2.plot([x0, x0 + 2 * width], [b["hi"]] * 2, "k-", lw=1)
                ax2.plot([x0 + width / 2] * 2, [b["lo"], b["hi"]], "k:", lw=1)
    ax2.axhline(0, color="k", lw=0.5)
    ax2.set_xticks(xs)
    ax2.set_xticklabels([h5io.model_label(k) for k in MODEL_KEYS])
    ax2.set_ylabel("mean force over the steady window [N]")
    ax2.set_title("Fc (plain) / Ff (hatched); EPP solid, JC light;\nblack bars: analytical band (not experimental)",
                  fontsize=9)
    ax2.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    os.makedirs(os.path.dirname(path), exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def write_report(path, a, directory, res, sig, fig, rcs, exp_text, messages):
    L = []
    L.append("# Workpiece material: elastic - perfectly plastic vs Johnson-Cook (orthogonal scene)\n")
    L.append("Generated %s UTC from project commit %s by:\n" % (
        datetime.datetime.utcnow().strftime("%Y-%m-%d %H:%M"),
        cclib.git_head(pipeline.PROJECT_ROOT, dirty=" (with uncommitted changes)") or "?"))
    L.append("```\n%s\n```\n" % pipeline.command_line())
    L.append("Run files: `%s` (grouped by the `material` attribute). Driver commands (the runs' `command_line`):\n"
             % os.path.relpath(directory, pipeline.PROJECT_ROOT))
    cmds = sorted({str(r["run"].attr("command_line", "?")) for m in res.values() for r in m.values()})
    L.append("```\n%s\n```\n" % "\n".join(cmds))
    if rcs:
        L.append("Driver exit status: %s.\n" % ", ".join("%s %s" % (k, v) for k, v in sorted(rcs.items())))
    L.append("![forces](%s)\n" % os.path.relpath(fig, os.path.dirname(path)))
    L.append("## Runs, forces and cost\n")
    L.append("Fc, Ff: the driver's means over its steady window (`Fc_mean_N`, `Ff_mean_N`; the second half of each run); chip "
             "thickness: `chip_thickness_m` (the driver's definition, README 'Output'); chip t, cutlib at common t: "
             "cutlib.chip_metrics (the definition of REPORT.md) on each run's frame nearest the earliest last-frame "
             "time of all runs, so that all runs share one definition and one time - the tool-model chip "
             "differences below use this column; T max: the largest workpiece temperature `T_K` of the last frame "
             "(JC only: EPP does not track temperature); wall and particle-steps/s: the driver's (`wall_s`, "
             "`particle_steps_per_s`), measured on a shared machine (2 cores, other jobs running). %s, so a model's EPP "
             "and JC runs overlap only partly in time while the load changes: the JC/EPP ratios are indicative, the "
             "absolute numbers are not idle-machine figures (see the cost check below when present).\n" % (
                 "EPP and JC ran as two parallel driver processes (`--tool all`, --threads 1 each, the three models "
                 "in turn)" if any("--tool all" in c for c in cmds) else
                 "The runs were the jobs of a study (bench/study, one job per material and tool model, --threads "
                 "1 each, at most two at a time)"))
    cw = next((r["common_window"] for m in res.values() for r in m.values()), None)
    if cw is not None:
        L.append("Fc, common window: mean of `/force/Fc_N` over %.4g-%.4g ms, the same window for every run "
                 "(cutlib.window_stats; it ends where the shortest force series ends), as a check on the driver's "
                 "means when a run stopped early. Fc drift: mean Fc of its second half over that of its first half, "
                 "minus 1 (0 for a steady cut).\n" % (cw.t0 * 1e3, cw.t1 * 1e3))
    L.append(cclib.md_table(RUN_HEADER, run_rows(res)) + "\n")
    for mat in res:
        for r in res[mat].values():
            for n in r["notes"]:
                L.append("* %s %s: %s" % (mat.upper(), r["label"], n))
            if not r["status"] == "completed":
                L.append("* %s %s: status `%s` after %s steps (force series to %.4g ms; its Fc, Ff are means over "
                         "%.4g-%.4g ms). Recorded as is; nothing was loosened." % (
                             mat.upper(), r["label"], r["status"], r["n_steps"], r.get("t_end_s", 0) * 1e3,
                             (fnum(r["run"], "steady_window_start_s") or 0) * 1e3,
                             min(fnum(r["run"], "steady_window_end_s") or 1, r.get("t_end_s", 1)) * 1e3))
    if messages:
        L.append("\nDriver output (`driver.log` per material):\n")
        L.append("```\n%s\n```" % "\n".join("%s: %s" % (m, l) for m in sorted(messages) for l in messages[m]))
    L.append("")
    if a.cost_pair:
        L.append(cost_pair_section(a.cost_pair, res, a.resolution))
    L.append("## Against the analytical band (no measured force is available)\n")
    L.append("Experiment: %s. The measured Madaj-Piska / Mabrouki forces are not available offline "
             "(`validation/data/reference.csv`), so both materials are compared with the Merchant / Lee-Shaffer "
             "plausibility band (0.9-1.4 x Merchant Fc, cutlib.analytical_band) - analytical, NOT experimental.\n"
             % exp_text)
    L.append("Flow stress used for the band: **EPP** %s. **JC** %s: %s MPa. Shear zone: workpiece particles with "
             "eps_p > 0 within %g dx of the shear plane (tool tip to the original surface at the shear angle phi "
             "obtained from the run's own chip thickness, tan phi = r cos a / (1 - r sin a), r = f / t_c), "
             "%g-%g of its length. The same measurement on the EPP runs (column 'zone mean von Mises') tests "
             "the selection: it should give about 440 MPa. Because the JC flow stress is taken from the runs "
             "themselves, 'inside the band' for JC tests the shear-plane force balance at the simulated shear-zone "
             "stress, not the JC constants; only a measured force can test those.\n"
             % (sig.get("epp", (0, "-"))[1], sig.get("jc", (0, "-"))[1],
                _f(sig.get("jc", (None,))[0] and sig["jc"][0] * 1e-6, "%.0f"),
                ZONE_HALF_WIDTH_DX, ZONE_S_RANGE[0], ZONE_S_RANGE[1]))
    L.append(cclib.md_table(BAND_HEADER, band_rows(res, sig)) + "\n")
    sens = []
    for mat in res:
        per = []
        for hw in SENSITIVITY_HALF_WIDTHS_DX:
            v = [r["zone"]["vm_by_half_width"][hw] for r in res[mat].values()
                 if r["zone"] and hw in r["zone"]["vm_by_half_width"]]
            if v:
                per.append("%.0f MPa at %g dx" % (np.mean(v) * 1e-6, hw))
        if per:
            sens.append("%s %s" % (mat.upper(), ", ".join(per)))
    if sens:
        L.append("Sensitivity of the measured zone stress (mean over the models) to the zone half-width: %s.\n"
                 % "; ".join(sens))
    cross = jc_cross_check(res)
    if cross:
        L.append(cross + "\n")
    L.append("## How much of the tool-model difference survives the realistic material\n")
    L.append("Relative differences between the tool models, per material: 100 (a - b) / |b|.\n")
    L.append(cclib.md_table(DIFF_HEADER, diff_rows(res)) + "\n")
    L.append(reading(res, sig) + "\n")
    with open(path, "w") as fh:
        fh.write("\n".join(L))
    return path


def jc_cross_check(res):
    out = []
    for key, r in res.get("jc", {}).items():
        c = jc_constants(r["run"])
        z = r["zone"]
        if c is None or z is None or "T_mean_K" not in z:
            continue
        s = float(jc_flow_stress(z["eps_p_mean"], NOMINAL_EPSDOT, z["T_mean_K"], **c))
        out.append("%s: sigma_JC(eps_p = %.2f, T = %.0f K, epsdot = %g 1/s) = %.0f MPa vs measured zone mean von "
                   "Mises %.0f MPa" % (r["label"], z["eps_p_mean"], z["T_mean_K"], NOMINAL_EPSDOT, s * 1e-6,
                                       z["vm_mean_Pa"] * 1e-6))
    if not out:
        return ""
    return ("Cross-check (JC flow stress at the zone's mean state; the frames hold no strain rate, a nominal rate "
            "is used; the mean of sigma_JC over particles differs from sigma_JC at the mean state):\n\n* "
            + "\n* ".join(out))


def cost_pair_section(directory, res, resolution):
    """Markdown on re-runs (under ``directory``) of some models with EPP and JC started at the same moment.

    Their wall-time ratio is less exposed to the machine's changing load than the main runs' (the main JC
    and EPP runs of a model need not overlap in time). Also says whether each re-run's force series is
    bit-identical to the main run's (same options; the driver is deterministic).
    """
    runs = h5io.find_runs(directory, SCENE, skip_unreadable=True)
    groups = group_runs(runs, resolution)
    rows = []
    for key in MODEL_KEYS:
        a, b = groups.get("epp", {}).get(key), groups.get("jc", {}).get(key)
        if a is None or b is None:
            continue
        same = []
        for mat, run in (("epp", a), ("jc", b)):
            main = res.get(mat, {}).get(key)
            if main is None:
                same.append("-")
                continue
            f0, f1 = main["run"].force, run.force
            same.append("yes" if all(np.array_equal(f0[k], f1[k]) for k in ("t_s", "Fc_N", "Ff_N")) else "NO")
        we, wj = fnum(a, "wall_s"), fnum(b, "wall_s")
        pe, pj = fnum(a, "particle_steps_per_s"), fnum(b, "particle_steps_per_s")
        rows.append((h5io.model_label(key), a.status, b.status, _f(we, "%.0f"), _f(wj, "%.0f"), _f(pe, "%.3g"),
                     _f(pj, "%.3g"), _f(wj / we if we and wj else None, "%.2f"),
                     _f(pe / pj if pe and pj else None, "%.2f"), " / ".join(same)))
    if not rows:
        return ""
    head = ("tool model", "EPP status", "JC status", "EPP wall [s]", "JC wall [s]", "EPP particle-steps/s",
            "JC particle-steps/s", "wall JC/EPP", "time per particle-step JC/EPP",
            "force series identical to the main run (EPP / JC)")
    return ("### Cost check: EPP and JC started together\n\nRe-runs under `%s` of the models below, the EPP and "
            "JC run started at the same moment (one process each, --threads 1), so that both see the same load "
            "while both run; the one that finishes first leaves the other with one competitor fewer for the rest, "
            "which pulls the ratio towards 1. The particle-step ratio also allows for a stopped run's fewer "
            "steps.\n\n%s\n"
            % (os.path.relpath(directory, pipeline.PROJECT_ROOT), cclib.md_table(head, rows)))


def fc_order(rows):
    """Model labels by decreasing Fc, joined with ' > '."""
    have = [(r["Fc"], r["label"]) for r in rows.values() if r["Fc"] is not None]
    return " > ".join(l for _, l in sorted(have, reverse=True))


def reading(res, sig):
    """The reading, generated from the numbers (so that it cannot drift from the tables)."""
    L = ["### Reading\n"]
    for mat in res:
        d = model_differences({k: (res[mat][k]["Fc"] if k in res[mat] else None) for k in MODEL_KEYS})
        inside = [r["label"] for r in res[mat].values() if r.get("band") and r["band"]["inside"]]
        L.append("* %s: Fc order %s; SPH.NO.F vs FE CF=0 %s, FE CF=0.17 vs CF=0 %s, SPH.NO.F vs CF=0.17 %s; "
                 "inside the analytical band: %s." % (
                     mat.upper(), fc_order(res[mat]), _pct(d["SPH.NO.F vs FE CF=0"]), _pct(d["FE CF=0.17 vs FE CF=0"]),
                     _pct(d["SPH.NO.F vs FE CF=0.17"]), ", ".join(inside) or "none"))
    drift = ["%s %s %s" % (mat.upper(), r["label"], _pct(r["drift"])) for mat in res for r in res[mat].values()
             if r.get("drift") is not None]
    if drift:
        L.append("* Fc is not steady in the window (second half vs first half): %s; the tool-model differences "
                 "therefore depend on the window (compare the 'common window' rows)." % ", ".join(drift))
    if "epp" in res and "jc" in res:
        de = model_differences({k: (res["epp"][k]["Fc"] if k in res["epp"] else None) for k in MODEL_KEYS})
        dj = model_differences({k: (res["jc"][k]["Fc"] if k in res["jc"] else None) for k in MODEL_KEYS})
        parts = []
        for pair in de:
            same, frac = survival(de[pair], dj[pair])
            if same is not None:
                parts.append("%s %s -> %s (%s, %s of it survives)" % (
                    pair, _pct(de[pair]), _pct(dj[pair]), "same sign" if same else "SIGN REVERSED", _f(frac, "%.2f")))
        L.append("* Tool-model Fc differences, EPP -> JC: " + "; ".join(parts) + ".")
        L.append("* Fc order the same for both materials: %s." % (
            "yes" if fc_order(res["epp"]) == fc_order(res["jc"]) else "NO (%s vs %s)" % (fc_order(res["epp"]),
                                                                                       fc_order(res["jc"]))))
        ratios, costs = [], []
        for key in MODEL_KEYS:
            a, b = res["epp"].get(key), res["jc"].get(key)
            if a and b and a["Fc"] and b["Fc"] is not None:
                ratios.append("%s %.2f" % (a["label"], b["Fc"] / a["Fc"]))
            if a and b and a["psps"] and b["psps"]:
                costs.append("%s %.2f" % (a["label"], a["psps"] / b["psps"]))
        L.append("* JC / EPP Fc: %s (JC flow stress %s MPa in the shear zone vs 440 MPa)." % (
            ", ".join(ratios), _f(sig.get("jc", (None,))[0] and sig["jc"][0] * 1e-6, "%.0f")))
        L.append("* Cost, EPP / JC particle-steps/s (= JC / EPP time per particle-step): %s - on a shared, "
                 "loaded machine; see the note above the first table." % ", ".join(costs))
        hot = []
        for r in res["jc"].values():
            c = jc_constants(r["run"])
            if c and r["T_max_K"] is not None:
                hot.append("%s %.0f K (T* = %.2f)" % (r["label"], r["T_max_K"],
                                                      (r["T_max_K"] - c["T_room"]) / (c["T_melt"] - c["T_room"])))
        if hot:
            L.append("* JC peak temperature in the last frame (adiabatic, no conduction; T* = 1 is the JC melting "
                     "point, where the flow stress is zero): %s." % ", ".join(hot))
        bad = [r["label"] for r in res["jc"].values() if r["status"] != "completed"]
        if bad:
            L.append("* JC runs that did not complete: %s (recorded as stopped; their means cover the window up to "
                     "the stop)." % ", ".join(bad))
    return "\n".join(L)


# ---------------------------------------------------------------- main
def build_parser():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--from", dest="from_dir", metavar="DIR", help="read existing .h5 run files under DIR")
    ap.add_argument("--driver", default=pipeline.DEFAULT_DRIVER, help="driver binary (default %(default)s)")
    ap.add_argument("--runs-dir", help="where the driver writes (default runs/materials_r<resolution>; "
                                       "<dir>/epp and <dir>/jc)")
    ap.add_argument("--resolution", type=int, default=10, help="particles across the chip (default 10)")
    ap.add_argument("--t-end-ms", type=float, help="simulated time (default: the driver's, 0.2 ms)")
    ap.add_argument("--frames", type=int, default=41, help="frames the driver writes (default 41)")
    ap.add_argument("--threads", type=int, default=1, help="driver threads per run (default 1)")
    ap.add_argument("--jobs", type=int, default=2, help="driver processes at a time, 1 or 2 (default 2)")
    ap.add_argument("--nice", type=int, default=19, help="niceness of the driver runs (default 19)")
    ap.add_argument("--cf", default="0,0.17", help="FE friction coefficients (default 0,0.17)")
    ap.add_argument("--damage", choices=("none", "jc"), default="none", help="damage model of the JC runs")
    ap.add_argument("--experiment-csv", help="digitised experimental Fc curve or mean (refdata format)")
    ap.add_argument("--cost-pair", metavar="DIR", help="also report re-runs under DIR (EPP and JC of a model started "
                                                       "together) as a cost check")
    ap.add_argument("--report", default=DEFAULT_REPORT, help="Markdown output (default %(default)s)")
    ap.add_argument("--figure", help="PNG (default beside the report: fig_materials_r<resolution>.png)")
    return ap


def main(argv=None):
    a = build_parser().parse_args(argv)
    rcs = {}
    try:
        pipeline.parse_float_list(a.cf, "--cf")
        if a.from_dir:
            directory = a.from_dir
        else:
            directory = a.runs_dir or os.path.join(pipeline.PROJECT_ROOT, "runs", "materials_r%d" % a.resolution)
            if a.nice:
                os.nice(a.nice)
            rcs = run_all(a, directory)
        runs = h5io.find_runs(directory, SCENE, skip_unreadable=True)
        groups = group_runs(runs, a.resolution)
        exp = refdata.load_experiment_csv(a.experiment_csv) if a.experiment_csv else None
        _, exp_value, exp_text = refdata.experiment_reference(refdata.load_table(), exp)
        res, sig = analyse(groups)
    except (BadInput, h5io.ContractError, refdata.ReferenceError, ValueError) as e:
        sys.stderr.write("error: %s\n" % e)
        return EXIT_BAD_INPUT
    if exp is not None or exp_value is not None:
        ev = exp.mean_Fc(0.1e-3, 0.2e-3)[0] if exp is not None else exp_value
        exp_text += "; measured Fc = %.1f N" % ev
        for mat in res:
            for r in res[mat].values():
                if r["Fc"] is not None:
                    r["notes"].append("Fc / experiment = %.2f" % (r["Fc"] / ev))
    fig = a.figure or os.path.join(os.path.dirname(a.report), "fig_materials_r%d.png" % a.resolution)
    make_figure(fig, res, sig)
    write_report(a.report, a, directory, res, sig, fig, rcs, exp_text, driver_messages(directory))
    cclib.text_table(RUN_HEADER, run_rows(res))
    print()
    cclib.text_table(BAND_HEADER, band_rows(res, sig))
    print()
    cclib.text_table(DIFF_HEADER, diff_rows(res))
    print("\nwrote %s\n      %s" % (a.report, fig))
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
