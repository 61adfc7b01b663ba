"""The reference flight: the :class:`Flight` record, loading/validating ``data/``, and the generator.

The thesis used real Soyuz-2 telemetry, which is not public.  The workbook instead uses a
synthetic, documented Soyuz-2.1a-class ascent from Baikonur Site 31/6 into a 200 x 240 km,
51.6 deg orbit, generated here by a 3-DOF point-mass model over the oblate (J2) rotating
Earth, and stored in ``data/reference_flight.csv`` with its metadata in
``data/reference_flight.json``.

Stored columns (launch-inertial axes of :mod:`gspnav.earth`, geocentric positions)::

    t_s, wdot_x_mps2, wdot_y_mps2, wdot_z_mps2, r_x_m, r_y_m, r_z_m, v_x_mps, v_y_mps, v_z_mps

``wdot`` is the apparent acceleration (specific force: thrust plus aerodynamic force over mass)
sampled on the navigation grid ``t_n = n dt``, ``dt = 0.06 s`` (listing ``dt=0.06``).
``r``, ``v`` are the listing's reference trajectory ("ETM", ``RV = Func_VL_Int_NZ(W, Tst,
[0,0,0])``, §Г.4.1): the navigation integrator applied to the error-free ``wdot`` from the
listing's initial state (block Г.3).  Storing that — rather than the continuous solution —
makes ``gspnav.navigation.integrate(flight, flight.wdot)`` reproduce ``flight.r``,
``flight.v`` exactly, so that an error-free injection gives ETM − TMS = 0; the integrator's
own truncation error against the continuous solution is reported separately
(:func:`generate` and the JSON ``integrator_truncation``).

Command line::

    python -m gspnav.trajectory --write     # regenerate data/reference_flight.{csv,json}
    python -m gspnav.trajectory --check     # regenerate in memory, compare byte for byte
"""

import argparse
import csv
import json
import math
import sys
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from gspnav import earth
from gspnav.gravity import gravity
from gspnav.io import atomic_write_text, sha256_file
from gspnav.units import G0_MPS2

#: Folder of the committed reference data.
DATA_DIR = Path(__file__).resolve().parents[2] / "data"
CSV_NAME = "reference_flight.csv"
JSON_NAME = "reference_flight.json"

#: CSV columns and their units, in file order.
COLUMNS = (
    ("t_s", "s"),
    ("wdot_x_mps2", "m/s^2"), ("wdot_y_mps2", "m/s^2"), ("wdot_z_mps2", "m/s^2"),
    ("r_x_m", "m"), ("r_y_m", "m"), ("r_z_m", "m"),
    ("v_x_mps", "m/s"), ("v_y_mps", "m/s"), ("v_z_mps", "m/s"),
)
COLUMN_NAMES = tuple(c for c, _ in COLUMNS)

#: Version of the generator; bump when the model changes (stored in the JSON).
GENERATOR_VERSION = "1.0"
#: Navigation time step, s (listing ``dt=0.06``).
DT_S = 0.06
#: Relative tolerance of the time grid check: |t_n - t_{n-1} - dt| <= TIME_TOL * dt.
TIME_TOL = 1e-9


# =============================================================================================
# The Flight record and its loader
# =============================================================================================
@dataclass(frozen=True, eq=False)
class Flight:
    """A flight on the navigation grid (read-only arrays).

    Attributes
    ----------
    t : ndarray, shape (N,)
        Time from lift-off, s; uniform, ``t[n] = n dt``.
    wdot : ndarray, shape (N, 3)
        Apparent acceleration (specific force) in launch-inertial axes, m/s^2.
    r : ndarray, shape (N, 3)
        Geocentric position in launch-inertial axes, m.
    v : ndarray, shape (N, 3)
        Inertial velocity in launch-inertial axes, m/s.
    dt : float
        Time step, s.
    site : gspnav.earth.Site
        Launch site and azimuth (defines the axes).
    events : dict of str to float
        Flight events, name -> time from lift-off, s (see :data:`EVENT_LABELS`).
    meta : dict
        The JSON metadata (empty for flights not loaded from file).
    """

    t: np.ndarray
    wdot: np.ndarray
    r: np.ndarray
    v: np.ndarray
    dt: float
    site: earth.Site
    events: dict = field(default_factory=dict)
    meta: dict = field(default_factory=dict, repr=False)

    def __post_init__(self):
        n = len(self.t)
        for name, shape in (("t", (n,)), ("wdot", (n, 3)), ("r", (n, 3)), ("v", (n, 3))):
            a = np.array(getattr(self, name), dtype=float)
            if a.shape != shape:
                raise ValueError(f"Flight.{name} must have shape {shape}, got {a.shape}")
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    @property
    def n(self):
        """Number of samples N."""
        return len(self.t)


#: Human-readable labels of the flight events (keys of ``Flight.events``).
EVENT_LABELS = {
    "liftoff": "lift-off",
    "booster_throttle": "strap-on throttle step (81 %)",
    "booster_cutoff": "strap-on cut-off",
    "booster_separation": "strap-on separation",
    "fairing_jettison": "fairing jettison",
    "third_stage_ignition": "Blok I ignition (hot staging)",
    "core_cutoff": "core cut-off",
    "core_separation": "core separation",
    "aft_skirt_jettison": "Blok I aft-skirt jettison",
    "third_stage_cutoff": "third-stage cut-off",
}


def _fail(path, row, column, message):
    raise ValueError(f"{path}: row {row}, column {column!r}: {message}")


def read_flight(csv_path, json_path):
    """Load and validate a flight from a CSV file and its JSON metadata.

    Parameters
    ----------
    csv_path, json_path : str or Path
        The data file and its metadata (format of ``data/reference_flight.*``).

    Returns
    -------
    Flight

    Raises
    ------
    ValueError
        One error naming the file, the row (1 = header line, data from 2; ``-`` when the whole
        file is concerned) and the column, for: a missing or unexpected column, a
        non-numeric/NaN/infinite value, a non-monotonic or non-uniform time column, a CSV whose
        sha256 differs from the JSON's ``csv_sha256``, a column whose units in the JSON differ
        from :data:`COLUMNS`, or a step ``dt`` that differs from the JSON's.
    """
    csv_path, json_path = Path(csv_path), Path(json_path)
    try:
        meta = json.loads(json_path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        raise ValueError(f"{json_path}: row -, column -: cannot read metadata: {exc}") from None
    units = meta.get("columns", {})
    for name, unit in COLUMNS:
        if name not in units:
            _fail(json_path, "-", name, "column missing from the metadata 'columns'")
        if units[name] != unit:
            _fail(json_path, "-", name, f"units {units[name]!r} do not match the expected {unit!r}")
    sha = sha256_file(csv_path)
    if meta.get("csv_sha256") != sha:
        _fail(csv_path, "-", "-", f"sha256 {sha} does not match csv_sha256="
              f"{meta.get('csv_sha256')!r} in {json_path.name}")

    with open(csv_path, newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    if not rows:
        _fail(csv_path, 1, "-", "empty file (no header)")
    header = rows[0]
    for name in COLUMN_NAMES:
        if name not in header:
            _fail(csv_path, 1, name, f"required column missing (header: {header})")
    for name in header:
        if name not in COLUMN_NAMES:
            _fail(csv_path, 1, name, f"unexpected column (allowed: {list(COLUMN_NAMES)})")
    idx = [header.index(name) for name in COLUMN_NAMES]
    data = np.empty((len(rows) - 1, len(COLUMN_NAMES)))
    for i, row in enumerate(rows[1:]):
        if len(row) != len(header):
            _fail(csv_path, i + 2, "-", f"{len(row)} fields, expected {len(header)}")
        for j, k in enumerate(idx):
            try:
                x = float(row[k])
            except ValueError:
                _fail(csv_path, i + 2, COLUMN_NAMES[j], f"not a number: {row[k]!r}")
            if not math.isfinite(x):
                _fail(csv_path, i + 2, COLUMN_NAMES[j], f"value {row[k]!r} is not finite")
            data[i, j] = x
    if len(data) < 2:
        _fail(csv_path, len(rows), "t_s", "at least two samples are required")

    dt = float(meta.get("dt_s", DT_S))
    t = data[:, 0]
    steps = np.diff(t)
    bad = np.flatnonzero(steps <= 0.0)
    if bad.size:
        k = bad[0] + 1
        _fail(csv_path, k + 2, "t_s", f"time not increasing: {t[k]!r} after {t[k - 1]!r}")
    bad = np.flatnonzero(np.abs(steps - dt) > TIME_TOL * dt)
    if bad.size:
        k = bad[0] + 1
        _fail(csv_path, k + 2, "t_s", f"non-uniform step {steps[k - 1]!r} s, expected dt={dt!r} s "
              f"within {TIME_TOL:g} relative")
    if abs(t[0]) > TIME_TOL * dt:
        _fail(csv_path, 2, "t_s", f"time must start at lift-off t=0, got {t[0]!r}")

    s = meta["site"]
    site = earth.Site(s["name"], s["latitude_deg"], s["longitude_deg"], s["height_m"],
                      s["azimuth_deg"])
    return Flight(t=t, wdot=data[:, 1:4], r=data[:, 4:7], v=data[:, 7:10], dt=dt, site=site,
                  events=dict(meta.get("events_s", {})), meta=meta)


def load_reference(data_dir=None):
    """Load the committed reference flight ``data/reference_flight.{csv,json}``.

    Parameters
    ----------
    data_dir : str or Path, optional
        Folder holding the two files; default :data:`DATA_DIR`.

    Returns
    -------
    Flight
        ``t`` (N,), ``wdot`` (N, 3), ``r`` (N, 3), ``v`` (N, 3), ``dt`` = 0.06 s, ``site``
        (Baikonur 31/6), ``events``.  Raises ``ValueError`` on bad data (:func:`read_flight`).
    """
    d = DATA_DIR if data_dir is None else Path(data_dir)
    return read_flight(d / CSV_NAME, d / JSON_NAME)
