#!/usr/bin/python3
"""Synthetic run files that follow the driver's HDF5 contract (for tests and pipeline demos only).

The numbers are MADE UP on purpose (known answers for the tests); they are no simulation result and no
experiment. Every file says so in its ``synthetic`` attribute and in ``command_line``.

    /usr/bin/python3 validation/synth.py --out /tmp/synth --scene both --resolution 4
    /usr/bin/python3 validation/synth.py --out /tmp/synth_fail --variant fail
"""
import argparse
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
if HERE not in sys.path:
    sys.path.insert(0, HERE)
import cutlib  # noqa: E402

ORTHO = {"speed_m_min": 800.0, "feed_mm": 0.4, "rake_deg": 17.5, "clearance_deg": 7.0, "width_mm": 4.0,
         "length_mm": 3.0, "height_mm": 1.0}
ROT = {"tip_speed_m_s": 19.89, "radial_depth_mm": 0.2, "width_mm": 0.1, "tool_radius_mm": 10.0, "rake_deg": 17.5,
       "length_mm": 5.0, "height_mm": 0.6}

# Known answers: (F_inf [N], tau [s], chip length [m], chip thickness [m]) per model
ORTHO_MODELS = {
    "pass": {("sph", None): (620.0, 0.02e-3, 0.95e-3, 0.45e-3),
             ("fem", 0.0): (600.0, 0.02e-3, 1.15e-3, 0.44e-3),
             ("fem", 0.17): (720.0, 0.02e-3, 0.80e-3, 0.46e-3)},
    # claim 1b/1c and 2a fail: CF=0.17 force below CF=0, SPH.NO.F chip the longest
    "fail": {("sph", None): (620.0, 0.02e-3, 1.30e-3, 0.45e-3),
             ("fem", 0.0): (600.0, 0.02e-3, 1.00e-3, 0.44e-3),
             ("fem", 0.17): (560.0, 0.02e-3, 0.80e-3, 0.46e-3)},
}
# Rotational Fx quadratic per model: (F at entry, peak time after entry [s], peak value [N]); entry 0.02 ms,
# engagement 0.2 ms.
ROT_ENTRY, ROT_DURATION = 0.02e-3, 0.2e-3
ROT_MODELS = {
    "pass": {("sph", None): (1.5, 0.110e-3, 28.5), ("fem", 0.0): (6.0, 0.085e-3, 27.0),
             ("fem", 0.17): (6.0, 0.110e-3, 33.0)},
    # SPH.NO.F highest everywhere, CF=0 peaks last
    "fail": {("sph", None): (9.0, 0.110e-3, 40.0), ("fem", 0.0): (6.0, 0.150e-3, 27.0),
             ("fem", 0.17): (6.0, 0.110e-3, 33.0)},
}


def _lattice(x0, x1, y0, y1, dx):
    import numpy as np
    xs = np.arange(x0 + dx / 2, x1, dx)
    ys = np.arange(y0 + dx / 2, y1, dx)
    X, Y = np.meshgrid(xs, ys)
    return np.column_stack([X.ravel(), Y.ravel()])


def _common_attrs(scene, key, resolution, dx, n, t_end, nsteps, extra):
    a = {"cutcompare_version": "synthetic", "synthetic": "made-up test data, not a simulation",
         "scene": scene, "tool": key[0], "resolution": int(resolution), "dx_m": dx, "h_m": 1.5 * dx,
         "dt_s": t_end / nsteps, "n_particles": int(n), "n_steps": int(nsteps), "wall_s": 0.01 * n,
         "particle_steps_per_s": n * nsteps / (0.01 * n), "status": "completed",
         "command_line": "validation/synth.py (synthetic)"}
    if key[0] == "fem":
        a["cf"] = float(key[1])
        a["contact_penalty_factor"] = 1.0
    else:
        a["tool_particle_layers"] = 3
        a["sph_tool_state"], a["sph_tool_viscosity"] = "extrapolated", "off"  # the driver's defaults
    if scene == "orthogonal":
        a["support"] = "right-bottom"  # the driver's default
    a.update(extra)
    return a


def _more_attrs(a, attrs, key):
    """a updated with ``attrs`` (a dict, or a function of the model key giving one); a value None removes the
    attribute (a file of an older driver)."""
    for k, v in ((attrs(key) if callable(attrs) else attrs) or {}).items():
        if v is None:
            a.pop(k, None)
        else:
            a[k] = v


def _write(path, attrs, force, frames):
    import h5py
    import numpy as np
    with h5py.File(path, "w") as fh:
        for k, v in attrs.items():
            fh.attrs[k] = v
        g = fh.create_group("force")
        for k, v in force.items():
            g.create_dataset(k, data=np.asarray(v, dtype=float))
        fr = fh.create_group("frames")
        for i, f in enumerate(frames):
            h = fr.create_group("%04d" % i)
            h.attrs["t_s"] = f.pop("t_s")
            for k, v in f.items():
                h.create_dataset(k, data=v)


def orthogonal_frame(t, key, dx, final_len, thick, vc, seed):
    import numpy as np
    rng = np.random.default_rng(seed)
    L, H, f = ORTHO["length_mm"] * 1e-3, ORTHO["height_mm"] * 1e-3, ORTHO["feed_mm"] * 1e-3
    alpha = math.radians(ORTHO["rake_deg"])
    xt = 0.1e-3 + vc * t  # tool tip x (tool starts 0.1 mm into the block at t = 0)
    wp = _lattice(0.0, L, 0.0, H, dx)
    removed = (wp[:, 0] < xt) & (wp[:, 1] > H - f)
    wp = wp[~removed]
    body = np.zeros(len(wp), dtype=np.int32)
    body[(wp[:, 0] > L - 3 * dx) | (wp[:, 1] < 3 * dx)] = 1
    d = np.array([-math.sin(alpha), math.cos(alpha)])
    nrm = np.array([math.cos(alpha), math.sin(alpha)])
    base = np.array([xt, H - f])
    parts = [wp]
    bodies = [body]
    vel = [np.zeros_like(wp)]
    vm = [np.where(body == 0, 50e6, 20e6)]
    ep = [np.zeros(len(wp))]
    clen = final_len * min(1.0, t / 0.2e-3) + (H - base[1]) / math.cos(alpha)
    if t > 0:
        s = np.arange(dx / 2, clen, dx)
        q = np.arange(dx / 2, thick, dx)
        S, Q = np.meshgrid(s, q)
        chip = base + S.ravel()[:, None] * d + Q.ravel()[:, None] * nrm
        parts.append(chip)
        bodies.append(np.zeros(len(chip), dtype=np.int32))
        v = np.tile([0.70 * vc, 0.40 * vc], (len(chip), 1)) + rng.normal(0, 0.02 * vc, (len(chip), 2))
        vel.append(v)
        vm.append(np.full(len(chip), 440e6))
        ep.append(np.full(len(chip), 1.5))
    if key[0] == "sph":
        s = np.arange(dx / 2, 0.8e-3, dx)
        q = np.arange(dx / 2, 3 * dx, dx)
        S, Q = np.meshgrid(s, q)
        tool = base + S.ravel()[:, None] * d - Q.ravel()[:, None] * nrm
        parts.append(tool)
        bodies.append(np.full(len(tool), 2, dtype=np.int32))
        vel.append(np.tile([vc, 0.0], (len(tool), 1)))
        vm.append(np.zeros(len(tool)))
        ep.append(np.zeros(len(tool)))
    x = np.vstack(parts)
    n = len(x)
    return {"t_s": t, "x_m": x, "v_m_s": np.vstack(vel), "rho_kg_m3": np.full(n, 2700.0),
            "p_Pa": np.zeros(n), "von_mises_Pa": np.concatenate(vm), "eps_p": np.concatenate(ep),
            "body": np.concatenate(bodies)}


def write_orthogonal(out_dir, resolution=4, variant="pass", t_end=0.2e-3, frame_times=None, noise=0.08,
                     overrides=None, status=None, attrs=None):
    """Write three orthogonal runs; return their paths. overrides: {key: (F_inf, tau, L, t)}; attrs: further
    root attributes of every file (e.g. support), or a function of the model key returning them."""
    import numpy as np
    os.makedirs(out_dir, exist_ok=True)
    vc = ORTHO["speed_m_min"] / 60.0
    dx = ORTHO["feed_mm"] * 1e-3 / resolution
    models = dict(ORTHO_MODELS[variant])
    models.update(overrides or {})
    frame_times = frame_times or [0.0, 0.05e-3, 0.1e-3, 0.14e-3, t_end]
    paths = []
    for i, (key, (finf, tau, clen, thick)) in enumerate(sorted(models.items(), key=lambda kv: str(kv[0]))):
        rng = np.random.default_rng(100 + i)
        t = np.arange(0.0, t_end + 0.5e-6, 1e-6)
        fc = finf * -np.expm1(-t / tau) * (1 + 0.1 * np.sin(2 * math.pi * t / 0.013e-3))
        fc += rng.normal(0, noise * finf, t.size) * (t > 0)
        ff = -0.25 * fc + rng.normal(0, 5, t.size)
        frames = [orthogonal_frame(tf, key, dx, clen, thick, vc, 7 + i) for tf in frame_times if tf <= t_end + 1e-12]
        n = len(frames[0]["x_m"])
        a = _common_attrs("orthogonal", key, resolution, dx, n, t_end, 4000, ORTHO)
        if status:
            a["status"] = status
        a["Fc_mean_N"] = float(finf)
        a["chip_length_m"] = float(clen)
        # the driver's stationarity verdict over its window (the second half of the run)
        w = (t >= t_end / 2) & (t <= t_end)
        a["steady"] = cutlib.window_steadiness(cutlib.trend_estimate(t[w], fc[w]), cutlib.trend_estimate(t[w], ff[w]))
        _more_attrs(a, attrs, key)
        name = "orthogonal_%s.h5" % ("sph" if key[0] == "sph" else "fem_cf%g" % key[1])
        p = os.path.join(out_dir, name)
        _write(p, a, {"t_s": t, "Fc_N": fc, "Ff_N": ff}, frames)
        paths.append(p)
    return paths


def rot_quadratic(t, f_entry, t_peak, f_peak):
    import numpy as np
    k = (f_peak - f_entry) / t_peak ** 2
    s = t - ROT_ENTRY
    f = f_peak - k * (s - t_peak) ** 2
    return np.where((s >= 0) & (s <= ROT_DURATION), f, 0.0)


def write_rotational(out_dir, resolution=4, variant="pass", noise=0.06, overrides=None, attrs=None):
    """Write three rotational runs; return their paths. attrs: as write_orthogonal's."""
    import numpy as np
    os.makedirs(out_dir, exist_ok=True)
    dx = ROT["radial_depth_mm"] * 1e-3 / resolution
    t_end = ROT_ENTRY + ROT_DURATION + 0.02e-3
    models = dict(ROT_MODELS[variant])
    models.update(overrides or {})
    paths = []
    for i, (key, par) in enumerate(sorted(models.items(), key=lambda kv: str(kv[0]))):
        rng = np.random.default_rng(200 + i)
        t = np.arange(0.0, t_end + 0.25e-6, 0.5e-6)
        fx = rot_quadratic(t, *par)
        on = fx != 0
        fx = fx + on * rng.normal(0, noise * par[2], t.size)
        fy = 0.3 * fx
        tq = fx * ROT["tool_radius_mm"] * 1e-3
        wp = _lattice(0.0, ROT["length_mm"] * 1e-3, 0.0, ROT["height_mm"] * 1e-3, dx)
        n = len(wp)
        body = np.zeros(n, dtype=np.int32)
        body[wp[:, 1] < 3 * dx] = 1
        frame = {"t_s": t_end, "x_m": wp, "v_m_s": np.zeros_like(wp), "rho_kg_m3": np.full(n, 2700.0),
                 "p_Pa": np.zeros(n), "von_mises_Pa": np.zeros(n), "eps_p": np.zeros(n), "body": body}
        a = _common_attrs("rotational", key, resolution, dx, n, t_end, 4000, ROT)
        _more_attrs(a, attrs, key)
        name = "rotational_%s.h5" % ("sph" if key[0] == "sph" else "fem_cf%g" % key[1])
        p = os.path.join(out_dir, name)
        _write(p, a, {"t_s": t, "Fc_N": fx, "Ff_N": fy, "Fx_N": fx, "Fy_N": fy, "torque_Nm": tq}, [frame])
        paths.append(p)
    return paths


def main(argv=None):
    ap = argparse.ArgumentParser(description="Write synthetic (made-up) run files that follow the HDF5 contract.")
    ap.add_argument("--out", required=True)
    ap.add_argument("--scene", choices=["orthogonal", "rotational", "both"], default="both")
    ap.add_argument("--resolution", type=int, default=4)
    ap.add_argument("--variant", choices=["pass", "fail"], default="pass")
    a = ap.parse_args(argv)
    paths = []
    if a.scene in ("orthogonal", "both"):
        paths += write_orthogonal(a.out, a.resolution, a.variant)
    if a.scene in ("rotational", "both"):
        paths += write_rotational(a.out, a.resolution, a.variant)
    for p in paths:
        print(p)
    return 0


if __name__ == "__main__":
    import cclib
    cclib.require("numpy", "h5py")
    sys.exit(main())
