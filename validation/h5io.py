#!/usr/bin/python3
"""Reader of cutcompare run files (HDF5), written against the driver's output contract.

Contract (one file per run):
  root attributes: cutcompare_version, scene ("orthogonal"/"rotational"), tool ("sph"/"fem"), cf (FE only),
    resolution, dx_m, h_m, dt_s, n_particles, n_steps, wall_s, particle_steps_per_s,
    status ("completed" / "interrupted" / "unstable: <reason>"), command_line, and scene parameters with
    units in their names (speed_m_min, feed_mm, rake_deg, width_mm, length_mm, height_mm, tip_speed_m_s,
    radial_depth_mm, tool_radius_mm, ...);
  /force/t_s, /force/Fc_N, /force/Ff_N (full width, N); rotational also /force/Fx_N, /force/Fy_N,
    /force/torque_Nm;
  /frames/NNNN/ with x_m (N x 2; N x 3 in 3D), v_m_s (N x 2; N x 3), rho_kg_m3, p_Pa, von_mises_Pa, eps_p, body
    (0 workpiece, 1 fixed, 2 tool), T_K and damage where the material model has them, and attributes
    t_s and particle_fields (the comma-separated names of the frame's per-particle datasets, written
    from the driver's particle-field table, sph/particle_fields.hpp; each dataset has a `units` attribute).
Files are classified by their attributes, never by their names.
"""
import glob
import os
import sys

import numpy as np
import h5py

REQUIRED_ATTRS = ("scene", "tool", "resolution", "dx_m", "status")
REQUIRED_FORCE = ("t_s", "Fc_N", "Ff_N")
ROTATIONAL_FORCE = ("Fx_N", "Fy_N", "torque_Nm")
# per-particle datasets of a frame in files written before frames listed them (attribute particle_fields)
FRAME_FIELDS = ("x_m", "v_m_s", "rho_kg_m3", "p_Pa", "von_mises_Pa", "eps_p", "body")
BODY_WORKPIECE, BODY_FIXED, BODY_TOOL = 0, 1, 2
# Which root attributes describe a run's set-up: the resolved options the driver writes as
# `config_toml` (its keys with "-" read as "_"), less the options that only steer the run, plus the
# quantities derived from the set-up. Everything else the driver writes (forces, timings, health
# extremes, counts) is an outcome, so a new result attribute never shows up as a set-up difference.
RUN_CONTROL_OPTIONS = {"out", "overwrite", "frames", "threads", "quiet", "checkpoint_every_ms",
                       "max_particles", "config", "restart"}
SETUP_DERIVED_ATTRS = {"cutcompare_version", "build_isa", "git_commit", "dx_m", "h_m", "dt_s",
                       "force_sample_interval_s"}
# For files without `config_toml` (older or synthetic files): attributes known to be outcomes.
OUTCOME_ATTRS = {"n_steps", "wall_s", "particle_steps_per_s", "status", "command_line", "n_particles",
                 "Fc_mean_N", "Ff_mean_N", "chip_thickness_m", "chip_length_m", "contact_length_m",
                 "steady_window_start_s", "steady_window_end_s", "engagement_start_ms", "engagement_end_ms",
                 "energy_error", "max_penetration_m", "momentum_residual", "fcl_fallbacks",
                 "n_workpiece_particles", "n_fixed_particles", "n_tool_particles", "n_tool_segments",
                 "neighbour_list_builds", "config_toml"}
OUTCOME_PREFIXES = ("time_", "rho_ratio_")


def setup_attr_names(attrs):
    """The names of the set-up attributes of one run (see RUN_CONTROL_OPTIONS)."""
    toml_text = attrs.get("config_toml")
    if toml_text is not None:
        import tomllib
        keys = {k.replace("-", "_") for k in tomllib.loads(_plain(toml_text)).keys()}
        return {k for k in attrs if (k in keys and k not in RUN_CONTROL_OPTIONS) or k in SETUP_DERIVED_ATTRS}
    return {k for k in attrs if k not in OUTCOME_ATTRS and not k.startswith(OUTCOME_PREFIXES)}


class ContractError(ValueError):
    """A file that does not follow the output contract."""


def _plain(v):
    if isinstance(v, bytes):
        return v.decode("utf-8", "replace")
    if isinstance(v, np.ndarray):
        if v.shape == ():
            return _plain(v[()])
        if v.size == 1:
            return _plain(v.reshape(-1)[0])
        return v.tolist()
    if isinstance(v, np.generic):
        return v.item()
    return v


def model_key(tool, cf):
    """('sph', None) or ('fem', cf rounded to 6 digits)."""
    if tool == "sph":
        return ("sph", None)
    return ("fem", round(float(cf), 6))


def model_label(key):
    return "SPH.NO.F" if key[0] == "sph" else "FE CF=%g" % key[1]


class Run:
    """One run file: attributes, force arrays, frame index (frames are read on demand)."""

    def __init__(self, path):
        self.path = os.path.abspath(path)
        try:
            fh = h5py.File(self.path, "r")
        except OSError as e:
            raise ContractError("%s: not a readable HDF5 file (%s)" % (path, e))
        with fh:
            self.attrs = {k: _plain(v) for k, v in fh.attrs.items()}
            missing = [a for a in REQUIRED_ATTRS if a not in self.attrs]
            if missing:
                raise ContractError("%s: missing root attribute(s) %s" % (path, ", ".join(missing)))
            self.scene = str(self.attrs["scene"])
            self.tool = str(self.attrs["tool"])
            if self.scene not in ("orthogonal", "rotational"):
                raise ContractError("%s: scene %r is neither orthogonal nor rotational" % (path, self.scene))
            if self.tool not in ("sph", "fem"):
                raise ContractError("%s: tool %r is neither sph nor fem" % (path, self.tool))
            if self.tool == "fem" and "cf" not in self.attrs:
                raise ContractError("%s: FE run without a cf attribute" % path)
            self.cf = float(self.attrs["cf"]) if self.tool == "fem" else None
            if "force" not in fh:
                raise ContractError("%s: no /force group" % path)
            need = REQUIRED_FORCE + (ROTATIONAL_FORCE if self.scene == "rotational" else ())
            miss = [d for d in need if d not in fh["force"]]
            if miss:
                raise ContractError("%s: missing /force/%s" % (path, ", /force/".join(miss)))
            self.force = {k: np.asarray(fh["force"][k][()], dtype=float).reshape(-1) for k in fh["force"]}
            n = self.force["t_s"].size
            bad = [k for k, v in self.force.items() if v.size != n]
            if bad:
                raise ContractError("%s: /force/%s length differs from /force/t_s (%d)" % (path, bad[0], n))
            self.frames = []  # (t_s, group name), sorted by time
            if "frames" in fh:
                for name, g in fh["frames"].items():
                    if "t_s" not in g.attrs:
                        raise ContractError("%s: frame %s has no t_s attribute" % (path, name))
                    self.frames.append((float(_plain(g.attrs["t_s"])), name))
            self.frames.sort()
        self.key = model_key(self.tool, self.cf)
        self.label = model_label(self.key)
        self.resolution = self.attrs["resolution"]
        self.dx = float(self.attrs["dx_m"])

    # ------------------------------------------------------------ convenience
    @property
    def status(self):
        return str(self.attrs.get("status", ""))

    @property
    def completed(self):
        return self.status == "completed"

    def attr(self, name, default=None):
        return self.attrs.get(name, default)

    def forces_finite(self):
        return all(np.all(np.isfinite(v)) for v in self.force.values())

    def frame(self, index):
        """Arrays of frame ``index`` (position in the time-sorted list) plus 't_s'."""
        t, name = self.frames[index]
        with h5py.File(self.path, "r") as fh:
            g = fh["frames"][name]
            miss = [f for f in ("x_m", "body") if f not in g]
            if miss:
                raise ContractError("%s: frame %s lacks %s" % (self.path, name, ", ".join(miss)))
            listed = g.attrs.get("particle_fields")
            if isinstance(listed, bytes):
                listed = listed.decode()
            names = listed.split(",") if listed else FRAME_FIELDS
            out = {k: np.asarray(g[k][()]) for k in g if k in names}
        out["t_s"] = t
        x = out["x_m"]
        dim = int(self.attrs.get("dimension", 2))  # 3D runs (--dimension 3): x_m and v_m_s are N x 3
        if x.ndim != 2 or x.shape[1] != dim:
            raise ContractError("%s: frame %s x_m must be N x %d (dimension %d), is %s" % (self.path, name, dim, dim, x.shape))
        return out

    def nearest_frame(self, t_s, tol_s=None):
        """Index of the frame nearest t_s, or None when there is none within tol_s."""
        if not self.frames:
            return None
        i = int(np.argmin([abs(t - t_s) for t, _ in self.frames]))
        if tol_s is not None and abs(self.frames[i][0] - t_s) > tol_s:
            return None
        return i


def find_runs(directory, scene=None, skip_unreadable=False):
    """All contract files under ``directory`` (recursively), optionally of one scene.

    skip_unreadable: a file that cannot be opened (e.g. still being written by a running driver, which holds
    the HDF5 lock) is skipped with a warning on stderr instead of raising ContractError.
    """
    if not os.path.isdir(directory):
        raise ContractError("run directory not found: %s" % directory)
    paths = sorted(glob.glob(os.path.join(directory, "**", "*.h5"), recursive=True))
    paths += sorted(glob.glob(os.path.join(directory, "**", "*.hdf5"), recursive=True))
    runs = []
    for p in paths:
        try:
            runs.append(Run(p))
        except ContractError as e:
            if not (skip_unreadable and "not a readable HDF5 file" in str(e)):
                raise
            sys.stderr.write("warning: skipped %s\n" % e)
    if scene:
        runs = [r for r in runs if r.scene == scene]
    return runs


def select(runs, resolution=None):
    """{model key: Run} for one resolution; ContractError when ambiguous or duplicated."""
    if not runs:
        return {}
    res = sorted({r.resolution for r in runs}, key=float)
    if resolution is None:
        if len(res) > 1:
            raise ContractError("runs at several resolutions (%s): choose one with --resolution"
                                % ", ".join(str(r) for r in res))
        resolution = res[0]
    chosen = [r for r in runs if float(r.resolution) == float(resolution)]
    out = {}
    for r in chosen:
        if r.key in out:
            raise ContractError("two files for %s at resolution %s: %s and %s"
                                % (r.label, resolution, out[r.key].path, r.path))
        out[r.key] = r
    return out


def differing_attrs(runs):
    """{attribute: [value per run]} for the set-up attributes whose values differ between the runs."""
    keys = sorted(set().union(*[setup_attr_names(r.attrs) for r in runs])) if runs else []
    out = {}
    for k in keys:
        vals = [r.attrs.get(k, "(absent)") for r in runs]
        if len({repr(v) for v in vals}) > 1:
            out[k] = vals
    return out
