#!/usr/bin/python3
"""Reference table (validation/data/reference.csv) and user-supplied experimental curves.

reference.csv is versioned (first line ``# reference_table_version: N``) and has the columns
quantity, condition, value, unit, status, source. It carries what is known of the Madaj-Piska experiment
(Madaj & Piska 2013, Procedia CIRP 8:152) -- the experimental Fc/Ff are EMPTY with status "not available offline" -- plus Merchant and
Lee-Shaffer rows computed by cutlib (status "analytical, not experimental").

Regenerate it after changing cutlib's shear-plane code or the inputs below:
    /usr/bin/python3 validation/refdata.py --write
The unit tests fail when the committed file and the regenerated one differ.

An experimental curve or mean is never invented here: it comes from reference.csv (once someone has
digitised it and filled the value with its source) or from ``--experiment-csv FILE``:
  curve: header ``time_ms,Fc_N`` or ``time_ms,Fc_N,Ff_N``, >= 2 rows, time strictly increasing, >= 0;
  mean : header ``Fc_N`` or ``Fc_N,Ff_N``, exactly one row.
Lines starting with ``#`` are comments. Every value must be a finite number.
"""
import csv
import io
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
if HERE not in sys.path:
    sys.path.insert(0, HERE)

TABLE_VERSION = 1
COLUMNS = ["quantity", "condition", "value", "unit", "status", "source"]
DEFAULT_TABLE = os.path.join(HERE, "data", "reference.csv")
NOT_AVAILABLE = "not available offline"
ANALYTICAL = "analytical, not experimental"

# Reference orthogonal condition (paper Table 1, Table 2; scenes.md)
REF = {"sigma_y_Pa": 440e6, "width_m": 4e-3, "feed_m": 0.4e-3, "rake_deg": 17.5, "speed_m_min": 800.0}
REF_CONDITION = "Vc=800 m/min f=0.4 mm b=4 mm rake=17.5 deg"

# What is known of the experiment (facts with their source; the experimental
# forces stay empty until digitised).
MADAJ_PISKA_ROWS = [
    ("experiment_cutting_speed", "Madaj-Piska own verification cuts", "200-800", "m/min", "read",
     "Madaj M, Piska M (2013) On the SPH orthogonal cutting simulation of A2024-T351 alloy. Procedia CIRP 8:152-157 (abstract)"),
    ("experiment_feed", "Madaj-Piska own verification cuts", "0.4", "mm", "read", "Madaj & Piska 2013 (abstract)"),
    ("experiment_depth_of_cut", "Madaj-Piska own verification cuts", "4.0", "mm", "read", "Madaj & Piska 2013 (abstract)"),
    ("experiment_tool", "Madaj-Piska own verification cuts", "uncoated cemented carbide ISO N10-20; dry", "", "read",
     "Madaj & Piska 2013 (abstract)"),
    ("Fc_measured_mean", REF_CONDITION, "", "N", NOT_AVAILABLE,
     "Madaj & Piska 2013 / Mabrouki et al. 2008 Int J Mach Tools Manuf 48:1187-1197 (digitise; or pass --experiment-csv)"),
    ("Ff_measured_mean", REF_CONDITION, "", "N", NOT_AVAILABLE,
     "Madaj & Piska 2013 / Mabrouki et al. 2008 (digitise; or pass --experiment-csv)"),
    ("Fc_measured_curve", REF_CONDITION, "", "N vs ms", NOT_AVAILABLE,
     "seed paper Fig. 6 (experimental curve from Madaj & Piska 2013); supply with --experiment-csv"),
    ("chip_thickness_measured", "Vc=800 m/min f=0.4 mm", "", "mm", NOT_AVAILABLE, "Mabrouki et al. 2008"),
    ("coulomb_friction", "Mabrouki FE model", "0.17", "", "recalled (matches the seed paper's CF = 0.17)",
     "Mabrouki et al. 2008 (recalled)"),
]


def _analytical_rows():
    import cutlib  # needs numpy only for the module import
    rows = []
    src = ("shear-plane model, tau_s = sigma_y/sqrt(3), sigma_y = 440 MPa; computed by validation/cutlib.py; "
           "cf. docs/scenes.md and docs/numerics.md section 8")
    for mu in (0.0, 0.17):
        cond = "%s CF=%g" % (REF_CONDITION, mu)
        for model, name in (("merchant", "Merchant"), ("lee_shaffer", "Lee-Shaffer")):
            r = cutlib.shear_plane_forces(REF["sigma_y_Pa"], REF["width_m"], REF["feed_m"], REF["rake_deg"], mu, model)
            tag = model
            rows += [
                ("shear_angle_%s" % tag, cond, "%.2f" % r["phi_deg"], "deg", ANALYTICAL, name + " " + src),
                ("Fc_%s" % tag, cond, "%.1f" % r["Fc_N"], "N", ANALYTICAL, name + " " + src),
                ("Ff_%s" % tag, cond, "%.1f" % r["Ff_N"], "N", ANALYTICAL, name + " " + src),
                ("chip_thickness_%s" % tag, cond, "%.3f" % (r["chip_thickness_m"] * 1e3), "mm", ANALYTICAL, name + " " + src),
            ]
        b = cutlib.analytical_band(REF["sigma_y_Pa"], REF["width_m"], REF["feed_m"], REF["rake_deg"], mu)
        bsrc = ("%g-%g x Merchant Fc (docs/numerics.md section 8: SPH shear-zone width, artificial viscosity, edge/flank "
                "ploughing); computed by validation/cutlib.py" % (cutlib.BAND_LOW_FACTOR, cutlib.BAND_HIGH_FACTOR))
        rows += [("Fc_band_low", cond, "%.1f" % b["Fc_plausible"][0], "N", ANALYTICAL + " (plausibility band)", bsrc),
                 ("Fc_band_high", cond, "%.1f" % b["Fc_plausible"][1], "N", ANALYTICAL + " (plausibility band)", bsrc)]
    return rows


def render_table():
    """The text of reference.csv as it should be (deterministic)."""
    buf = io.StringIO()
    buf.write("# reference_table_version: %d\n" % TABLE_VERSION)
    buf.write("# generated by: /usr/bin/python3 validation/refdata.py --write (do not edit by hand; edit refdata.py)\n")
    buf.write("# empty value = not available; never fill an experimental value without its source\n")
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(COLUMNS)
    for row in MADAJ_PISKA_ROWS + _analytical_rows():
        w.writerow(row)
    return buf.getvalue()


class ReferenceError(ValueError):
    """A reference table or experiment file that cannot be used."""


class ReferenceTable:
    def __init__(self, rows, version, path):
        self.rows, self.version, self.path = rows, version, path

    def find(self, quantity, condition_contains=""):
        return [r for r in self.rows if r["quantity"] == quantity and condition_contains in r["condition"]]

    def value(self, quantity, condition_contains=""):
        """(float value, row) or (None, row-or-None) with ``row['status']`` telling why it is missing."""
        rows = self.find(quantity, condition_contains)
        if not rows:
            return None, None
        r = rows[0]
        if r["value"].strip() == "":
            return None, r
        try:
            return float(r["value"]), r
        except ValueError:
            return None, r

    def describe_missing(self, quantity, condition_contains=""):
        v, r = self.value(quantity, condition_contains)
        if v is not None:
            return None
        if r is None:
            return "%s: no row in %s" % (quantity, self.path)
        return "%s [%s]: value MISSING (status: %s; source to digitise: %s)" % (
            quantity, r["condition"], r["status"] or "-", r["source"] or "-")


def load_table(path=DEFAULT_TABLE):
    if not os.path.isfile(path):
        raise ReferenceError("reference table not found: %s" % path)
    version = None
    lines = []
    with open(path, newline="") as fh:
        for line in fh:
            if line.startswith("#"):
                if "reference_table_version:" in line:
                    version = int(line.split(":", 1)[1])
                continue
            lines.append(line)
    rd = csv.DictReader(lines)
    if rd.fieldnames != COLUMNS:
        raise ReferenceError("%s: columns must be %s, found %s" % (path, ",".join(COLUMNS), rd.fieldnames))
    return ReferenceTable([dict(r) for r in rd], version, path)


# ---------------------------------------------------------------- experiment CSV
class Experiment:
    """A digitised experimental curve (t_s array) or a single mean (t_s None)."""

    def __init__(self, path, t_s, Fc_N, Ff_N, source):
        self.path, self.t_s, self.Fc_N, self.Ff_N, self.source = path, t_s, Fc_N, Ff_N, source

    @property
    def is_curve(self):
        return self.t_s is not None

    def mean_Fc(self, t0=None, t1=None):
        """Mean Fc (a curve: over [t0, t1] s when given and covered, else the whole curve) and a note."""
        if not self.is_curve:
            return self.Fc_N[0], "single-row mean"
        if t0 is not None and t1 is not None:
            sel = [f for t, f in zip(self.t_s, self.Fc_N) if t0 <= t <= t1]
            if len(sel) >= 1:
                return sum(sel) / len(sel), "curve mean over %.4g-%.4g ms (%d points)" % (t0 * 1e3, t1 * 1e3, len(sel))
        return sum(self.Fc_N) / len(self.Fc_N), "curve mean over its whole range (window not covered)"


def _num(cell, what, lineno, path):
    try:
        v = float(cell)
    except (TypeError, ValueError):
        raise ReferenceError("%s line %d: %s %r is not a number" % (path, lineno, what, cell))
    if not math.isfinite(v):
        raise ReferenceError("%s line %d: %s %r is not finite" % (path, lineno, what, cell))
    return v


def load_experiment_csv(path, source=None):
    """Parse and validate an experimental Fc(t) curve or mean (format in the module docstring)."""
    if not os.path.isfile(path):
        raise ReferenceError("experiment CSV not found: %s" % path)
    with open(path, newline="") as fh:
        raw = [(i + 1, line) for i, line in enumerate(fh)]
    data = [(n, l) for n, l in raw if l.strip() and not l.lstrip().startswith("#")]
    if not data:
        raise ReferenceError("%s: empty (need a header line and data)" % path)
    header = [h.strip() for h in next(csv.reader([data[0][1]]))]
    allowed = {"time_ms", "Fc_N", "Ff_N"}
    unknown = [h for h in header if h not in allowed]
    if unknown:
        raise ReferenceError("%s: unknown column(s) %s; allowed: time_ms, Fc_N[, Ff_N] (units in the names)"
                             % (path, ", ".join(repr(u) for u in unknown)))
    if len(set(header)) != len(header):
        raise ReferenceError("%s: duplicate column in header %s" % (path, header))
    if "Fc_N" not in header:
        raise ReferenceError("%s: column Fc_N is required (header: %s)" % (path, ",".join(header)))
    rows = data[1:]
    if not rows:
        raise ReferenceError("%s: header only, no data rows" % path)
    cols = {h: [] for h in header}
    for n, line in rows:
        cells = [c.strip() for c in next(csv.reader([line]))]
        if len(cells) != len(header):
            raise ReferenceError("%s line %d: %d values for %d columns" % (path, n, len(cells), len(header)))
        for h, c in zip(header, cells):
            cols[h].append(_num(c, h, n, path))
    ff = cols.get("Ff_N")
    src = source or ("user file " + os.path.abspath(path))
    if "time_ms" in header:
        t = cols["time_ms"]
        if len(t) < 2:
            raise ReferenceError("%s: a curve (time_ms column) needs >= 2 rows; for a mean drop the time_ms column"
                                 % path)
        if t[0] < 0:
            raise ReferenceError("%s: negative time %g ms" % (path, t[0]))
        for (n, _), a, b in zip(rows[1:], t[:-1], t[1:]):
            if b <= a:
                raise ReferenceError("%s line %d: time_ms must increase strictly (%g after %g)" % (path, n, b, a))
        return Experiment(path, [x * 1e-3 for x in t], cols["Fc_N"], ff, src)
    if len(rows) != 1:
        raise ReferenceError("%s: without a time_ms column the file is a mean and must have exactly one row, "
                             "found %d" % (path, len(rows)))
    return Experiment(path, None, cols["Fc_N"], ff, src)


def experiment_reference(table, experiment=None):
    """The experimental Fc mean to compare with, or None with the reason.

    Returns (Experiment-or-None, float-or-None, text). A user file wins over the table.
    """
    if experiment is not None:
        return experiment, None, "experiment from %s" % experiment.source
    v, row = table.value("Fc_measured_mean", "Vc=800")
    if v is not None:
        return None, v, "experiment from reference table (%s)" % row["source"]
    return None, None, table.describe_missing("Fc_measured_mean", "Vc=800")


def main(argv=None):
    import argparse
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--write", action="store_true", help="regenerate validation/data/reference.csv")
    ap.add_argument("--check", action="store_true", help="exit 1 if reference.csv differs from the generator")
    ap.add_argument("--show", action="store_true", help="print the table and what is missing")
    a = ap.parse_args(argv)
    text = render_table()
    if a.write:
        os.makedirs(os.path.dirname(DEFAULT_TABLE), exist_ok=True)
        with open(DEFAULT_TABLE, "w", newline="") as fh:
            fh.write(text)
        print("wrote", DEFAULT_TABLE)
    if a.check:
        with open(DEFAULT_TABLE) as fh:
            if fh.read() != text:
                print("reference.csv is out of date: run validation/refdata.py --write")
                return 1
        print("reference.csv is up to date")
    if a.show or not (a.write or a.check):
        t = load_table()
        print("reference table version", t.version, "(%s)" % t.path)
        for r in t.rows:
            print("  %-26s %-8s %-10s %s" % (r["quantity"], r["value"] or "(empty)", r["unit"], r["status"]))
        for q in ("Fc_measured_mean", "Ff_measured_mean"):
            m = t.describe_missing(q, "Vc=800")
            if m:
                print(m)
    return 0


if __name__ == "__main__":
    import cclib
    cclib.require("numpy")
    sys.exit(main())
