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
import functools
import json
import math
import sys
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from gspnav import earth, navigation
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

#: Short labels for figures (same keys as :data:`EVENT_LABELS`).
EVENT_SHORT_LABELS = {
    "liftoff": "lift-off", "booster_throttle": "81 %", "booster_cutoff": "BECO",
    "booster_separation": "sep I", "fairing_jettison": "fairing", "third_stage_ignition": "ign III",
    "core_cutoff": "core CO", "core_separation": "sep II", "aft_skirt_jettison": "skirt",
    "third_stage_cutoff": "cut-off III",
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
    if not csv_path.is_file():
        _fail(csv_path, "-", "-", "file not found")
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
        _fail(csv_path, k + 2, "t_s", f"time not increasing: {float(t[k])!r} after {float(t[k - 1])!r}")
    bad = np.flatnonzero(np.abs(steps - dt) > TIME_TOL * dt)
    if bad.size:
        k = bad[0] + 1
        _fail(csv_path, k + 2, "t_s", f"non-uniform step {float(steps[k - 1])!r} s, expected dt={dt!r} s "
              f"within {TIME_TOL:g} relative")
    if abs(t[0]) > TIME_TOL * dt:
        _fail(csv_path, 2, "t_s", f"time must start at lift-off t=0, got {float(t[0])!r}")

    s = meta["site"]
    site = earth.Site(s["name"], s["latitude_deg"], s["longitude_deg"], s["height_m"],
                      s["azimuth_deg"])
    return Flight(t=t, wdot=data[:, 1:4], r=data[:, 4:7], v=data[:, 7:10], dt=dt, site=site,
                  events=dict(meta.get("events_s", {})), meta=meta)


@functools.lru_cache(maxsize=1)
def reference():
    """The committed reference flight, loaded once per process (:func:`load_reference`)."""
    return load_reference()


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


# =============================================================================================
# Vehicle, programme and environment of the generator
# =============================================================================================
@dataclass(frozen=True)
class Vehicle:
    """Soyuz-2.1a-class vehicle (RD-0110 Blok I, ISS-type mission), SI units.

    Every number has its source in :data:`VEHICLE_SOURCES` (stored in the JSON).

    * Engine mass flow is ``thrust_vac / (isp_vac g0)`` (the published Isp covering the whole
      flow, H2O2 counted as propellant: the Orbitlab reading of the CSG mass table, which fits
      the CSG acceleration trace); thrust at ambient pressure ``p`` is
      ``throttle * thrust_vac - (thrust_vac - thrust_sl) * p / p0`` (exit-area loss).
    * Each of the boosters and the core burns ``pad_burn_s`` seconds of full flow before
      lift-off; what its gross mass holds beyond that and the in-flight consumption separates
      with it (burn-out mass + reserve).
    * The Blok I burns until the guidance cut-off; it must keep ``third_residual_kg``.
    * Engine starts, throttle steps and shut-downs are linear ramps of ``ramp_s``.
    """

    n_boosters: int = 4
    booster_gross_kg: float = 44413.0
    booster_burnout_kg: float = 3784.0 + 257.0 + 215.0 + 451.0 + 125.0
    rd107a_thrust_sl_n: float = 839.5e3
    rd107a_thrust_vac_n: float = 1019.9e3
    rd107a_isp_vac_s: float = 320.2
    booster_throttle: float = 0.81
    core_gross_kg: float = 99765.0
    core_burnout_kg: float = 6545.0 + 520.0 + 272.0 + 678.0 + 263.0
    rd108a_thrust_sl_n: float = 792.4e3
    rd108a_thrust_vac_n: float = 990.2e3
    rd108a_isp_vac_s: float = 320.6
    third_gross_kg: float = 2410.0 + 22900.0
    third_dry_kg: float = 2410.0
    third_residual_kg: float = 271.0
    aft_skirt_kg: float = 430.0
    rd0110_thrust_vac_n: float = 297.9e3
    rd0110_isp_vac_s: float = 326.0
    payload_kg: float = 7000.0
    adapter_kg: float = 450.0
    fairing_kg: float = 1700.0
    pad_burn_s: float = 3.5
    ramp_s: float = 0.3
    ref_area_stage1_m2: float = math.pi / 4 * (2.95**2 + 4 * 2.68**2)
    ref_area_upper_m2: float = math.pi / 4 * 3.0**2


#: Source of every vehicle number (stored in the JSON).  See ../shared/reference/soyuz-facts.md.
VEHICLE_SOURCES = {
    "n_boosters": "Soyuz-2: four strap-on boosters (Blok B, V, G, D)",
    "booster_gross_kg": "CSG User's Manual Fig 1.5.1a via Orbitlab FLIGHT-PROFILE-METHOD/SIXDOF-VEHICLE-DATA",
    "booster_burnout_kg": "dry 3784 (CSG/StarSem) + N2 257 (CSG) + unusable residuals 215 fuel + "
                          "451 LOX + 125 H2O2 (SpaceBallistics Stage1_Booster.h)",
    "rd107a_thrust_sl_n": "RD-107A 839.5 kN (85.6 tf), Energomash via SpaceBallistics/Orbitlab",
    "rd107a_thrust_vac_n": "RD-107A 1019.9 kN (104.0 tf); published 1019.9-1021 kN",
    "rd107a_isp_vac_s": "RD-107A 320.2 s (Energomash, Wikipedia); conflicts: 320.0 LPRE.DE, 319 StarSem",
    "booster_throttle": "strap-on thrust step to 81 % at 112.0 s (Orbitlab vehicles.ts, cyclograms)",
    "core_gross_kg": "CSG Fig 1.5.1a via Orbitlab (99765 kg)",
    "core_burnout_kg": "dry 6545 (CSG) + N2 520 (CSG) + residuals 272 + 678 + 263 H2O2 (SpaceBallistics Stage2.h)",
    "rd108a_thrust_sl_n": "RD-108A 792.4 kN (80.8 tf)",
    "rd108a_thrust_vac_n": "RD-108A 990.2 kN (101 tf: LPRE.DE, StarSem/CSG 2018); CONFLICT 921.9 kN "
                           "(94 tf: Kravchenko, Energomash, Wikipedia) rejected: inconsistent with "
                           "Isp 320.6 s (implies 985.9 kN) and leaves the core 2.4 % slow (Orbitlab VALIDATION)",
    "rd108a_isp_vac_s": "RD-108A 320.6 s (Energomash); 320.4 LPRE.DE, 319 StarSem",
    "third_gross_kg": "Blok I (RD-0110, Soyuz-2.1a): dry 2410 (StarSem, incl. aft skirt) + "
                      "22900 propellant (Orbitlab parts.ts, uncited)",
    "third_dry_kg": "StarSem 2410 kg incl. aft skirt (via Orbitlab)",
    "third_residual_kg": "unusable residuals 104 + 167 kg of the RD-0124 Blok I (SpaceBallistics "
                         "Stage3.h), used as the RD-0110 stage's minimum remaining propellant",
    "aft_skirt_kg": "430 kg (Orbitlab estimate: StarSem 2410 dry - Braeunig 1976); SpaceBallistics 441",
    "rd0110_thrust_vac_n": "RD-0110 297.9 kN (30.38 tf), KBKhA via Orbitlab SIXDOF-VEHICLE-DATA; "
                           "vacuum only (ignites above 140 km, ambient-pressure loss neglected)",
    "rd0110_isp_vac_s": "RD-0110 326 s (KBKhA via Orbitlab)",
    "payload_kg": "ISS-type payload: 7000 kg, i.e. 200 kg below Soyuz MS ~7200 kg (jarautaspace MS-09; "
                  "Progress MS ~7300 kg).  CHOICE: this 3-DOF model with its simple programme underperforms "
                  "the real vehicle (rated 7430 kg to 200 x 240 km, 51.6 deg, RKTs via russianspaceweb) by "
                  "~0.3 t; with 7200 kg the Blok I would cut off with less than its unusable residual",
    "adapter_kg": "payload adapter / interstage (large) 450 kg (SpaceBallistics Head.h; Arianespace 400)",
    "fairing_kg": "1700 kg, Arianespace/StarSem ST-fairing mass (SpaceBallistics 1550 estimate); the "
                  "mass of the 3.0 m ISS fairing was not found - assumption",
    "pad_burn_s": "ASSUMPTION: propellant burnt before lift-off (ignition at T-15 s, preliminary and "
                  "intermediate thrust levels) as seconds of full flow of each engine; the rest of the gross "
                  "masses beyond the flight consumption separates with the stages as reserve.  2.05 s would "
                  "reproduce CSG Fig 3.2.1a's 3.981 g at 111.99 s, but that figure is for the heavier "
                  "Soyuz-2.1b/Fregat stack from Kourou; 3.5 s gives lift-off mass 306.2 t (Orbitlab 306.8 t) "
                  "and 4.06 g at 111.99 s",
    "ramp_s": "ASSUMPTION: every engine start, throttle step and shut-down is a linear 0.3 s "
              "transient (real transients not public); keeps wdot continuous on the 0.06 s grid",
    "ref_area_stage1_m2": "ASSUMPTION: cross-sections of the core (2.95 m, SpaceBallistics) and four "
                          "boosters (2.68 m, common figure, not in the research notes)",
    "ref_area_upper_m2": "ASSUMPTION: 3.0 m ISS payload fairing (Orbitlab vehicles.ts)",
}

#: Event times, s from lift-off (commanded; the cut-off comes from the guidance).
EVENTS_S = {
    "liftoff": 0.0,
    "booster_throttle": 112.0,
    "booster_cutoff": 117.45,
    "booster_separation": 117.85,
    "fairing_jettison": 183.2,
    "third_stage_ignition": 286.159,
    "core_cutoff": 286.399,
    "core_separation": 287.419,
    "aft_skirt_jettison": 296.779,
}
EVENT_SOURCES = {
    "booster_throttle": "112.0 s, Soyuz-2.1a crewed and cargo (Orbitlab vehicles.ts)",
    "booster_cutoff": "117.45 s, Soyuz-2.1a (Orbitlab vehicles.ts / VALIDATION, MS-25)",
    "booster_separation": "117.8-117.85 s crewed, ~118 s cargo (Orbitlab); NASA 'L+1:58'",
    "fairing_jettison": "183.2 s, Progress MS-15...MS-34 (Orbitlab vehicles.ts); crewed 153.3 s",
    "third_stage_ignition": "286.159 s, Progress MS-19 cyclogram (Orbitlab)",
    "core_cutoff": "286.399 s, Progress MS-19 cyclogram (Orbitlab)",
    "core_separation": "287.419 s, Progress MS-19 (Orbitlab)",
    "aft_skirt_jettison": "296.779 s, Progress MS (Orbitlab vehicles.ts)",
    "third_stage_cutoff": "computed: guidance cut-off when the osculating semi-major axis reaches "
                          "the target; published 525.9 s (MS-25), ~525 s (Progress MS, PMS1)",
}

#: Pitch-programme shape of stages I-II, (t s, pitch deg): Orbitlab's fit for Soyuz-2.1a crewed
#: flights (shape from Starsem manual Fig 2-4; not published data).  Here the pitch is taken in
#: the launch-inertial frame (the angle of the thrust axis above the x axis, in the x-y plane).
PITCH_TABLE = (
    (0.0, 90.0), (5.0, 90.0), (11.0, 88.89), (16.0, 87.12), (21.0, 85.13), (26.0, 82.57),
    (31.0, 79.86), (41.0, 73.22), (51.0, 65.63), (61.0, 58.45), (71.0, 51.6), (81.0, 45.89),
    (91.0, 40.85), (96.0, 38.73), (118.0, 33.73), (128.0, 26.73), (210.0, 17.28),
    (285.0, 11.28), (287.7, 11.28),
)


@dataclass(frozen=True)
class Programme:
    """Guidance of the generator (found once by :func:`tune_parameters`, stored here).

    Stages I-II fly ``pitch(t) = 90 - scale * (90 - PITCH_TABLE(t))`` (deg); after core
    separation ``t_cs`` the third stage flies ``pitch = pitch(t_cs) + rate1 tau + rate2 tau^2``,
    ``tau = (t - t_cs)/100 s``, and is cut off when the osculating semi-major axis reaches
    ``cutoff_a_m``.  Yaw is zero: the thrust stays in the launch x-y plane.
    """

    scale: float = 1.0
    rate1_deg: float = -5.0
    rate2_deg: float = 0.0
    cutoff_a_m: float = 6586000.0


#: The tuned programme of the reference flight: output of :func:`tune_parameters` (residuals
#: 0.4 m in perigee, 0.2 m in apogee, 5e-8 deg in inclination, 3e-6 deg in flight-path angle).
REFERENCE_PROGRAMME = Programme(scale=1.0355395443141477, rate1_deg=27.06211112406325,
                                rate2_deg=-18.98345408636109, cutoff_a_m=6585211.871560625)


# --- atmosphere: ISO 2533 / GOST 4401-81 (identical to ISA below 85 km) -----------------------
_R_AIR = 287.05287          # J/(kg K)
_GAMMA_AIR = 1.4
_R0_GEOPOT = 6356766.0      # m, radius for geopotential height (ISO 2533)
_H_B = np.array([0.0, 11000.0, 20000.0, 32000.0, 47000.0, 51000.0, 71000.0, 84852.0])
_L_B = np.array([-6.5e-3, 0.0, 1.0e-3, 2.8e-3, 0.0, -2.8e-3, -2.0e-3, 0.0])
_T_B = [288.15]
_P_B = [101325.0]
for _i in range(len(_H_B) - 1):
    _dh = _H_B[_i + 1] - _H_B[_i]
    _T1 = _T_B[_i] + _L_B[_i] * _dh
    if _L_B[_i] == 0.0:
        _P_B.append(_P_B[_i] * math.exp(-G0_MPS2 * _dh / (_R_AIR * _T_B[_i])))
    else:
        _P_B.append(_P_B[_i] * (_T1 / _T_B[_i]) ** (-G0_MPS2 / (_R_AIR * _L_B[_i])))
    _T_B.append(_T1)
_T_B, _P_B = np.array(_T_B), np.array(_P_B)
P0_PA = 101325.0


def atmosphere(h_m):
    """Standard atmosphere (ISO 2533:1975 = GOST 4401-81 below 85 km), vectorized.

    Above the 84.852 km geopotential layer base the isothermal 186.87 K layer is continued
    (drag there is negligible for this flight).

    Parameters
    ----------
    h_m : array_like, shape (...)
        Geometric height, m (clipped at 0).

    Returns
    -------
    T_K, p_Pa, rho_kgpm3, a_mps : ndarray, shape (...)
        Temperature, pressure, density, speed of sound.
    """
    h = np.maximum(np.asarray(h_m, float), 0.0)
    hg = _R0_GEOPOT * h / (_R0_GEOPOT + h)
    i = np.clip(np.searchsorted(_H_B, hg, side="right") - 1, 0, len(_H_B) - 1)
    lb, tb, pb, dh = _L_B[i], _T_B[i], _P_B[i], hg - _H_B[i]
    T = tb + lb * dh
    iso = lb == 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        p = np.where(iso, pb * np.exp(-G0_MPS2 * dh / (_R_AIR * tb)),
                     pb * (T / tb) ** (-G0_MPS2 / (_R_AIR * np.where(iso, 1.0, lb))))
    rho = p / (_R_AIR * T)
    return T, p, rho, np.sqrt(_GAMMA_AIR * _R_AIR * T)


def drag_coefficient(mach):
    """Axial drag coefficient c_D0(M), model M0 of SpaceBallistics ``LVAeroDyn.hpp``
    (Bartholomeyev & Kopytov, from Titan II data): 0.29 for M <= 0.8, M - 0.51 up to M = 1.068,
    0.091 + 0.5/M above.  Zero angle of attack (no lift in this 3-DOF model)."""
    m = np.asarray(mach, float)
    return np.where(m <= 0.8, 0.29,
                    np.where(m <= 1.068, m - 0.51, 0.091 + 0.5 / np.maximum(m, 1.068)))


# =============================================================================================
# 3-DOF point-mass generator
# =============================================================================================
def _mdot(thrust_vac_n, isp_vac_s):
    return thrust_vac_n / (isp_vac_s * G0_MPS2)


def _schedules(veh, ev):
    """Piecewise-linear throttle schedules (t nodes, values) of the booster, core and Blok I."""
    r = veh.ramp_s
    booster = ([0.0, ev["booster_throttle"], ev["booster_throttle"] + r, ev["booster_cutoff"],
                ev["booster_cutoff"] + r], [1.0, 1.0, veh.booster_throttle, veh.booster_throttle, 0.0])
    core = ([0.0, ev["core_cutoff"], ev["core_cutoff"] + r], [1.0, 1.0, 0.0])
    third = ([ev["third_stage_ignition"], ev["third_stage_ignition"] + r], [0.0, 1.0])
    return booster, core, third


def _mass_budget(veh, ev):
    """Mass budget (kg): lift-off mass, the pre-lift-off (pad) consumption and the masses of the
    boosters and the core at separation (burn-out mass plus unburnt reserve)."""
    (tb, xb), (tc, xc), _ = _schedules(veh, ev)
    mdot_b = _mdot(veh.rd107a_thrust_vac_n, veh.rd107a_isp_vac_s)
    mdot_c = _mdot(veh.rd108a_thrust_vac_n, veh.rd108a_isp_vac_s)
    used_b, used_c = mdot_b * np.trapezoid(xb, tb), mdot_c * np.trapezoid(xc, tc)
    pad_b, pad_c = mdot_b * veh.pad_burn_s, mdot_c * veh.pad_burn_s
    sep_b = veh.booster_gross_kg - pad_b - used_b
    sep_c = veh.core_gross_kg - pad_c - used_c
    if sep_b < veh.booster_burnout_kg or sep_c < veh.core_burnout_kg:
        raise ValueError(f"vehicle: propellant load too small for the burn (booster at separation "
                         f"{sep_b:.0f} kg < {veh.booster_burnout_kg:.0f} kg or core {sep_c:.0f} kg < "
                         f"{veh.core_burnout_kg:.0f} kg)")
    gross = (veh.n_boosters * veh.booster_gross_kg + veh.core_gross_kg + veh.third_gross_kg
             + veh.payload_kg + veh.adapter_kg + veh.fairing_kg)
    liftoff = gross - veh.n_boosters * pad_b - pad_c
    return {"gross_kg": gross, "liftoff_kg": liftoff, "pad_burn_per_booster_kg": pad_b,
            "pad_burn_core_kg": pad_c, "booster_used_in_flight_kg": used_b,
            "core_used_in_flight_kg": used_c, "booster_at_separation_kg": sep_b,
            "core_at_separation_kg": sep_c}


def _pitch_deg(t, prog, t_cs):
    tt = np.asarray(t, float)
    tab_t = np.array([p[0] for p in PITCH_TABLE])
    tab_p = np.array([p[1] for p in PITCH_TABLE])
    early = 90.0 - prog.scale * (90.0 - np.interp(tt, tab_t, tab_p))
    p_cs = 90.0 - prog.scale * (90.0 - np.interp(t_cs, tab_t, tab_p))
    tau = (tt - t_cs) / 100.0
    late = p_cs + prog.rate1_deg * tau + prog.rate2_deg * tau * tau
    return np.where(tt < t_cs, early, late)


class _Model:
    """Forces of the 3-DOF model (vectorized over samples)."""

    def __init__(self, veh, prog, site, ev):
        self.veh, self.prog, self.site, self.ev = veh, prog, site, ev
        self.e = earth.spin_axis(site)
        self.w = earth.earth_rate_vector(site)
        self.sched = _schedules(veh, ev)
        self.mdot = (_mdot(veh.rd107a_thrust_vac_n, veh.rd107a_isp_vac_s),
                     _mdot(veh.rd108a_thrust_vac_n, veh.rd108a_isp_vac_s),
                     _mdot(veh.rd0110_thrust_vac_n, veh.rd0110_isp_vac_s))

    def forces(self, t, r, v, m):
        """Thrust, drag and derived quantities at times t (N,), states r, v (N, 3), m (N,)."""
        veh, ev = self.veh, self.ev
        t = np.asarray(t, float)
        (tb, xb), (tc, xc), (t3, x3) = self.sched
        boost_on = t < ev["booster_separation"]
        core_on = t < ev["core_separation"]
        thr_b = np.where(boost_on, np.interp(t, tb, xb), 0.0)
        thr_c = np.where(core_on, np.interp(t, tc, xc), 0.0)
        thr_3 = np.interp(t, t3, x3, left=0.0)
        h = earth.geodetic_height(r, self.site)
        T_K, p, rho, a = atmosphere(h)
        loss_b = (veh.rd107a_thrust_vac_n - veh.rd107a_thrust_sl_n) * p / P0_PA
        loss_c = (veh.rd108a_thrust_vac_n - veh.rd108a_thrust_sl_n) * p / P0_PA
        thrust = (veh.n_boosters * np.maximum(thr_b * veh.rd107a_thrust_vac_n - np.where(thr_b > 0, loss_b, 0.0), 0.0)
                  + np.maximum(thr_c * veh.rd108a_thrust_vac_n - np.where(thr_c > 0, loss_c, 0.0), 0.0)
                  + thr_3 * veh.rd0110_thrust_vac_n)
        mdot = veh.n_boosters * thr_b * self.mdot[0] + thr_c * self.mdot[1] + thr_3 * self.mdot[2]
        pitch = np.deg2rad(_pitch_deg(t, self.prog, ev["core_separation"]))
        u = np.stack([np.cos(pitch), np.sin(pitch), np.zeros_like(pitch)], axis=-1)
        v_air = v - np.cross(self.w, r)
        s_air = np.sqrt(np.einsum("...i,...i->...", v_air, v_air))
        mach = s_air / a
        q = 0.5 * rho * s_air**2
        area = np.where(boost_on, veh.ref_area_stage1_m2, veh.ref_area_upper_m2)
        drag = q * area * drag_coefficient(mach)
        with np.errstate(invalid="ignore", divide="ignore"):
            d_vec = -drag[..., None] * np.where(s_air[..., None] > 0, v_air / s_air[..., None], 0.0)
        f = (thrust[..., None] * u + d_vec) / m[..., None]
        n_x = np.einsum("...i,...i->...", f, u) / G0_MPS2
        return dict(wdot=f, thrust_n=thrust, drag_n=drag, mdot_kgps=mdot, q_pa=q, mach=mach,
                    height_m=h, pitch_deg=np.rad2deg(pitch), n_x=n_x)

    def rhs(self, t, y):
        r, v, m = y[None, 0:3], y[None, 3:6], y[None, 6]
        fo = self.forces(np.array([t]), r, v, m)
        acc = fo["wdot"][0] + gravity(y[0:3], spin_axis=self.e)
        return np.concatenate([y[3:6], acc, [-fo["mdot_kgps"][0]]])


@dataclass(frozen=True, eq=False)
class GeneratedFlight:
    """Output of :func:`generate` on the navigation grid (continuous "true" solution).

    Attributes
    ----------
    t : ndarray, shape (N,)
        Grid times, s (``n * dt``, up to the last point before the cut-off).
    wdot : ndarray, shape (N, 3)
        Apparent acceleration, m/s^2 (stored in the CSV).
    r_true, v_true : ndarray, shape (N, 3)
        Continuous-model position (m) and velocity (m/s), geocentric, launch axes.
    m_kg, thrust_n, drag_n, q_pa, mach, height_m, pitch_deg, n_x : ndarray, shape (N,)
        Mass, thrust, drag, dynamic pressure, Mach number, geodetic height, programme pitch,
        longitudinal load factor (wdot along the thrust axis / g0).
    events : dict
        Event times including the computed ``third_stage_cutoff``.
    event_states : dict of str to ndarray, shape (7,)
        ``[r, v, m]`` at each event (just before a mass jump), from the continuous solution.
    cutoff_r, cutoff_v : ndarray, shape (3,)
        State at the cut-off instant (for the orbit).
    cutoff_mass_kg : float
    mass : dict
        Mass budget (:func:`!_mass_budget`).
    """

    t: np.ndarray
    wdot: np.ndarray
    r_true: np.ndarray
    v_true: np.ndarray
    m_kg: np.ndarray
    thrust_n: np.ndarray
    drag_n: np.ndarray
    q_pa: np.ndarray
    mach: np.ndarray
    height_m: np.ndarray
    pitch_deg: np.ndarray
    n_x: np.ndarray
    events: dict
    event_states: dict
    cutoff_r: np.ndarray
    cutoff_v: np.ndarray
    cutoff_mass_kg: float
    mass: dict
    site: earth.Site
    programme: Programme
    vehicle: Vehicle
    dt: float = DT_S


#: Integrator settings of the generator (DOP853, restarted at every discontinuity of the model).
SOLVER = dict(method="DOP853", rtol=1e-11, atol=np.array([1e-5] * 3 + [1e-8] * 3 + [1e-6]))


def generate(site=None, programme=None, vehicle=None, dt=DT_S, events=None, grid=True):
    """Integrate the 3-DOF ascent from lift-off to third-stage cut-off.

    Equations (launch-inertial axes, geocentric r): ``dr/dt = v``,
    ``dv/dt = wdot + g(r)`` with ``wdot = (T u + D)/m`` (thesis (2.3.1), first system),
    ``dm/dt = -sum mdot``; ``g`` = :func:`gspnav.gravity.gravity` (PZ-90, J2), drag
    ``D = -q S c_D(M) v_air/|v_air|`` on the air velocity ``v_air = v - omega x r`` in the
    standard atmosphere, thrust along ``u = (cos pitch, sin pitch, 0)``.

    DOP853 (rtol 1e-11) is restarted at every kink and jump of the model (throttle and
    programme nodes, separations), so the 8th-order method never steps across a
    discontinuity; its dense output gives the state on the 0.06 s grid.  The cut-off is a
    terminal event (osculating semi-major axis = target).  Deterministic.

    Parameters
    ----------
    site : gspnav.earth.Site, optional
        Default :data:`gspnav.earth.REFERENCE_SITE`.
    programme : Programme, optional
        Default :data:`REFERENCE_PROGRAMME`.
    vehicle : Vehicle, optional
        Default ``Vehicle()``.
    dt : float
        Grid step, s.
    events : dict, optional
        Event times (default :data:`EVENTS_S`).
    grid : bool
        If False, skip the sampling on the grid (used while tuning); the grid fields are None.

    Returns
    -------
    GeneratedFlight
    """
    site = earth.REFERENCE_SITE if site is None else site
    prog = REFERENCE_PROGRAMME if programme is None else programme
    veh = Vehicle() if vehicle is None else vehicle
    ev = dict(EVENTS_S if events is None else events)
    model = _Model(veh, prog, site, ev)
    mass = _mass_budget(veh, ev)
    r0, v0 = earth.initial_state(site)

    jumps = {ev["booster_separation"]: veh.n_boosters * mass["booster_at_separation_kg"],
             ev["fairing_jettison"]: veh.fairing_kg,
             ev["core_separation"]: mass["core_at_separation_kg"],
             ev["aft_skirt_jettison"]: veh.aft_skirt_kg}
    (tb, _), (tc, _), (t3, _) = model.sched
    kinks = set(tb) | set(tc) | set(t3) | {p[0] for p in PITCH_TABLE if p[0] < ev["core_separation"]}
    breaks = sorted(x for x in kinks | set(jumps) if x > 0.0)
    e_target = -earth.GM_M3PS2 / (2.0 * prog.cutoff_a_m)
    m_min = veh.payload_kg + veh.adapter_kg + veh.third_dry_kg - veh.aft_skirt_kg + veh.third_residual_kg

    def cutoff(t, y):
        return 0.5 * (y[3] ** 2 + y[4] ** 2 + y[5] ** 2) - earth.GM_M3PS2 / math.sqrt(y[0] ** 2 + y[1] ** 2 + y[2] ** 2) - e_target
    cutoff.terminal, cutoff.direction = True, 1.0

    def depleted(t, y):
        return y[6] - m_min
    depleted.terminal, depleted.direction = True, -1.0

    y = np.concatenate([r0, v0, [mass["liftoff_kg"]]])
    at_event = {name: tv for name, tv in ev.items()}
    event_states = {"liftoff": y.copy()}
    segments = []
    t_start = 0.0
    for t_end in breaks + [1000.0]:
        last = t_end == 1000.0
        sol = solve_ivp(model.rhs, (t_start, t_end), y, dense_output=grid,
                        events=(cutoff, depleted) if last else None, **SOLVER)
        if sol.status < 0:
            raise RuntimeError(f"generator: integration failed at t={sol.t[-1]:.3f} s: {sol.message}")
        if last:
            if sol.t_events[1].size:
                raise ValueError(f"programme {prog}: third stage depleted at {sol.t_events[1][0]:.2f} s "
                                 "before reaching the target orbit")
            if not sol.t_events[0].size:
                raise ValueError(f"programme {prog}: target orbit not reached by {t_end} s")
            t_co = float(sol.t_events[0][0])
            y_co = sol.y_events[0][0]
            segments.append((t_start, t_co, sol.sol))
            break
        segments.append((t_start, t_end, sol.sol))
        y = sol.y[:, -1].copy()
        for name, tv in at_event.items():
            if tv == t_end:
                event_states[name] = y.copy()
        y[6] -= jumps.get(t_end, 0.0)
        t_start = t_end
    ev["third_stage_cutoff"] = t_co
    event_states["third_stage_cutoff"] = y_co.copy()
    if not grid:
        return GeneratedFlight(None, None, None, None, None, None, None, None, None, None, None,
                               None, ev, event_states, y_co[0:3], y_co[3:6], float(y_co[6]), mass,
                               site, prog, veh, dt)

    n = int(math.floor(t_co / dt + 1e-9)) + 1
    t = np.arange(n) * dt
    y_grid = np.empty((n, 7))
    for a, b, s in segments:
        sel = (t >= a) & (t < b) if b != t_co else (t >= a) & (t <= b)
        if np.any(sel):
            y_grid[sel] = s(t[sel]).T
    y_grid[0] = np.concatenate([r0, v0, [mass["liftoff_kg"]]])
    fo = model.forces(t, y_grid[:, 0:3], y_grid[:, 3:6], y_grid[:, 6])
    return GeneratedFlight(t=t, wdot=fo["wdot"], r_true=y_grid[:, 0:3], v_true=y_grid[:, 3:6],
                           m_kg=y_grid[:, 6], thrust_n=fo["thrust_n"], drag_n=fo["drag_n"],
                           q_pa=fo["q_pa"], mach=fo["mach"], height_m=fo["height_m"],
                           pitch_deg=fo["pitch_deg"], n_x=fo["n_x"], events=ev,
                           event_states=event_states,
                           cutoff_r=y_co[0:3], cutoff_v=y_co[3:6], cutoff_mass_kg=float(y_co[6]),
                           mass=mass, site=site, programme=prog, vehicle=veh, dt=dt)


def orbit_elements(r_m, v_mps, site=None):
    """Osculating (two-body) orbit of a geocentric state in launch axes.

    Parameters
    ----------
    r_m, v_mps : array_like, shape (3,)
    site : gspnav.earth.Site, optional
        Defines the spin axis (inclination); default the reference site.

    Returns
    -------
    dict
        ``perigee_m``, ``apogee_m``: geodetic heights above the PZ-90 ellipsoid of the perigee
        and apogee points (the "height above the Earth" of launch reports);
        ``perigee_over_a_m``, ``apogee_over_a_m``: ``r_p - A_M``, ``r_a - A_M`` (orbit-catalogue
        convention, ~12 km lower at these latitudes); ``inclination_deg``, ``a_m``, ``e``,
        ``fpa_deg`` (inertial flight-path angle), ``period_min``.
    """
    r, v = np.asarray(r_m, float), np.asarray(v_mps, float)
    site = earth.REFERENCE_SITE if site is None else site
    mu = earth.GM_M3PS2
    rn, vn = np.linalg.norm(r), np.linalg.norm(v)
    h = np.cross(r, v)
    a = -mu / (2.0 * (0.5 * vn**2 - mu / rn))
    ecc = np.linalg.norm(np.cross(v, h) / mu - r / rn)
    inc = math.degrees(math.acos(float(h @ earth.spin_axis(site)) / np.linalg.norm(h)))
    e_dir = (np.cross(v, h) / mu - r / rn) / ecc
    hp = float(earth.geodetic_height(a * (1 - ecc) * e_dir, site))
    ha = float(earth.geodetic_height(-a * (1 + ecc) * e_dir, site))
    return {"perigee_m": hp, "apogee_m": ha,
            "perigee_over_a_m": a * (1 - ecc) - earth.A_M, "apogee_over_a_m": a * (1 + ecc) - earth.A_M,
            "inclination_deg": inc, "a_m": a, "e": ecc,
            "fpa_deg": math.degrees(math.asin(float(r @ v) / (rn * vn))),
            "period_min": 2 * math.pi * math.sqrt(a**3 / mu) / 60.0}


#: Targets of the shooting in :func:`tune_parameters`.
TUNING_TARGETS = {
    "inclination_deg": 51.6,          # ISS (Roscosmos via Orbitlab VALIDATION; SoyCOM)
    "perigee_m": 200e3,               # 200 x 240 km (SoyCOM; Roscosmos 200 x 242 km)
    "apogee_m": 240e3,
    "core_separation_height_m": 150e3,  # published 143 (Progress) - 157 km (crewed)
    "cutoff_fpa_deg": 0.0,            # insertion at perigee
}


def _shooting_residual(x, site, vehicle):
    az, sc, r1, r2, a_km = x
    s = site.with_azimuth(float(az))
    prog = Programme(scale=float(sc), rate1_deg=float(r1), rate2_deg=float(r2), cutoff_a_m=float(a_km) * 1e3)
    g = generate(site=s, programme=prog, vehicle=vehicle, grid=False)
    o = orbit_elements(g.cutoff_r, g.cutoff_v, s)
    h_cs = float(earth.geodetic_height(g.event_states["core_separation"][:3], s))
    T = TUNING_TARGETS
    return np.array([(o["inclination_deg"] - T["inclination_deg"]) / 0.01,
                     (o["perigee_m"] - T["perigee_m"]) / 1e3, (o["apogee_m"] - T["apogee_m"]) / 1e3,
                     (h_cs - T["core_separation_height_m"]) / 1e3,
                     (o["fpa_deg"] - T["cutoff_fpa_deg"]) / 0.01])


def tune_parameters(x0=(61.118, 1.0355, 27.05, -18.98, 6585.2), iterations=20,
                    verbose=False):
    """Deterministic shooting for the azimuth and the programme (run once; results stored).

    Damped Newton iteration with a forward-difference Jacobian on the five unknowns
    (azimuth deg, ``scale``, ``rate1_deg``, ``rate2_deg``, cut-off semi-major axis km) for the
    five :data:`TUNING_TARGETS`.  The depletion check is relaxed while iterating (intermediate
    programmes may need more propellant); :func:`generate` checks the final one.

    Returns
    -------
    site : gspnav.earth.Site
    programme : Programme
    residual : ndarray, shape (5,)
        Scaled residuals (0.01 deg, km, km, km, 0.01 deg).
    """
    site = earth.REFERENCE_SITE
    veh = replace(Vehicle(), third_residual_kg=-3000.0)
    x = np.array(x0, float)
    steps = np.array([1e-3, 1e-4, 1e-2, 1e-2, 1e-2])
    f = _shooting_residual(x, site, veh)
    for _ in range(iterations):
        if np.max(np.abs(f)) < 1e-4:
            break
        jac = np.empty((5, 5))
        for j in range(5):
            xp = x.copy()
            xp[j] += steps[j]
            jac[:, j] = (_shooting_residual(xp, site, veh) - f) / steps[j]
        dx = np.linalg.solve(jac, -f)
        lam = 1.0
        while True:
            try:
                fn = _shooting_residual(x + lam * dx, site, veh)
            except ValueError:           # programme infeasible (orbit not reached): shorten
                fn = np.full(5, np.inf)
            if np.linalg.norm(fn) < np.linalg.norm(f) or lam < 0.02:
                break
            lam *= 0.5
        x, f = x + lam * dx, fn
        if verbose:
            print(repr(x.tolist()), np.round(f, 4).tolist(), flush=True)
    return (site.with_azimuth(float(x[0])),
            Programme(float(x[1]), float(x[2]), float(x[3]), float(x[4]) * 1e3), f)


# =============================================================================================
# Derived quantities and checkpoints
# =============================================================================================
@dataclass(frozen=True, eq=False)
class Profile:
    """Derived flight quantities on the grid (all shape (N,)).

    ``height_m`` geodetic height; ``speed_mps`` inertial and ``ground_speed_mps``
    Earth-relative speed; ``fpa_deg`` inertial and ``ground_fpa_deg`` Earth-relative
    flight-path angle above the local geocentric horizontal; ``g_load`` = |wdot| / g0.
    """

    t_s: np.ndarray
    height_m: np.ndarray
    speed_mps: np.ndarray
    ground_speed_mps: np.ndarray
    fpa_deg: np.ndarray
    ground_fpa_deg: np.ndarray
    g_load: np.ndarray


def _norm(a):
    return np.sqrt(np.einsum("...i,...i->...", a, a))


def flight_profile(flight):
    """Height, speeds, flight-path angles and g-load of a :class:`Flight` (:class:`Profile`)."""
    r, v = flight.r, flight.v
    vg = earth.earth_relative_velocity(r, v, flight.site)
    rn = _norm(r)
    with np.errstate(invalid="ignore", divide="ignore"):
        fpa_g = np.degrees(np.arcsin(np.clip(np.einsum("ij,ij->i", r, vg) / (rn * _norm(vg)), -1, 1)))
    fpa_g = np.where(_norm(vg) > 1e-3, fpa_g, 90.0)     # on the pad: vertical by convention
    return Profile(t_s=flight.t, height_m=earth.geodetic_height(r, flight.site), speed_mps=_norm(v),
                   ground_speed_mps=_norm(vg),
                   fpa_deg=np.degrees(np.arcsin(np.einsum("ij,ij->i", r, v) / (rn * _norm(v)))),
                   ground_fpa_deg=fpa_g, g_load=_norm(flight.wdot) / G0_MPS2)


def checkpoints(gen):
    """The flight's checkpoints beside the published values.

    Parameters
    ----------
    gen : GeneratedFlight

    Returns
    -------
    list of dict
        ``name``, ``value`` (in ``unit``), ``unit``, ``lo``, ``hi`` (accepted range, None when
        only informative), ``published`` (text) and ``ok`` (None when informative).
    """
    s = gen.site
    st = gen.event_states
    rows = []

    def add(name, value, unit, lo, hi, published):
        value = float(value)
        ok = None if lo is None else bool(lo <= value <= hi)
        rows.append(dict(name=name, value=value, unit=unit, lo=lo, hi=hi, published=published, ok=ok))

    def hv(key):
        y = st[key]
        return (float(earth.geodetic_height(y[:3], s)), float(_norm(y[3:6])),
                float(_norm(earth.earth_relative_velocity(y[:3], y[3:6], s))))

    m0 = gen.mass["liftoff_kg"]
    add("lift-off mass", m0 / 1e3, "t", 303.0, 313.0, "311.7 t (TASS15, 2.1a); 306-313 t modelled (Orbitlab)")
    add("lift-off thrust / weight", gen.thrust_n[0] / (m0 * G0_MPS2), "-", 1.30, 1.45,
        "1.36-1.40 (Orbitlab VALIDATION)")
    k = int(np.argmax(gen.q_pa))
    add("max dynamic pressure", gen.q_pa[k] / 1e3, "kPa", None, None, "35-37 kPa (R-7 limit 36.3 kPa, SoyCOM)")
    add("time of max dynamic pressure", gen.t[k], "s", None, None, "62-72 s (SoyCOM 65 s; SB 72 s)")
    k = int(np.searchsorted(gen.t, 111.99))
    add("longitudinal load at 111.99 s", gen.n_x[k], "g", None, None, "3.981 g (CSG Fig 3.2.1a via Orbitlab)")
    add("peak longitudinal load", gen.n_x.max(), "g", 0.0, 4.3, "<= 4.3 g (Arianespace)")
    h, vi, vg = hv("booster_separation")
    add("booster separation: height", h / 1e3, "km", 43.0, 48.0, "43-48 km (CSG 43.2; crewed ~45; RSW1 48)")
    add("booster separation: ground speed", vg / 1e3, "km/s", 1.6, 1.8, "1.64-1.8 km/s (CSG 1.72 km/s)")
    add("booster separation: inertial speed", vi / 1e3, "km/s", None, None, "frame not stated in sources")
    h, _, _ = hv("fairing_jettison")
    add("fairing jettison: height", h / 1e3, "km", None, None, "91 km (Progress MS, 183 s); 79 km crewed at 153 s")
    h, vi, vg = hv("core_separation")
    add("core separation: height", h / 1e3, "km", 140.0, 160.0, "143 km (Progress) - 157 km (crewed); CSG 144.7")
    add("core separation: ground speed", vg / 1e3, "km/s", None, None, "3.65-3.8 km/s (crewed); ~4 km/s (Progress)")
    add("third-stage cut-off time", gen.events["third_stage_cutoff"], "s", 520.0, 560.0,
        "525.9 s (MS-25); ~525 s (Progress MS); 526-560 s (issue)")
    o = orbit_elements(gen.cutoff_r, gen.cutoff_v, s)
    add("orbit perigee height", o["perigee_m"] / 1e3, "km", 195.0, 205.0, "200 +/- 2 km (Roscosmos); 200 (SoyCOM)")
    add("orbit apogee height", o["apogee_m"] / 1e3, "km", 235.0, 247.0, "242 +/- 5 km (Roscosmos); 240 (SoyCOM)")
    add("orbit inclination", o["inclination_deg"], "deg", 51.55, 51.65, "51.6 deg")
    add("orbital period", o["period_min"], "min", None, None, "88.44 min (SoyCOM)")
    margin = gen.cutoff_mass_kg - (gen.vehicle.payload_kg + gen.vehicle.adapter_kg
                                   + gen.vehicle.third_dry_kg - gen.vehicle.aft_skirt_kg)
    add("Blok I propellant left at cut-off", margin, "kg", gen.vehicle.third_residual_kg, 2000.0,
        "RD-0110 burn 22 900 kg in ~240 s; unusable residual >= 271 kg (SB, RD-0124 stage)")
    return rows


def checkpoint_markdown(rows):
    """Format :func:`checkpoints` as a Markdown table (deterministic text)."""
    out = ["| checkpoint | this flight | accepted range | published |", "|---|---:|---|---|"]
    for r in rows:
        rng = "—" if r["lo"] is None else f"{r['lo']:g} – {r['hi']:g}"
        mark = "" if r["ok"] is None else (" ✓" if r["ok"] else " ✗")
        out.append(f"| {r['name']} | {r['value']:.3f} {r['unit']}{mark} | {rng} | {r['published']} |")
    return "\n".join(out)


# =============================================================================================
# Writing and checking data/
# =============================================================================================
def _csv_text(t, wdot, r, v):
    lines = [",".join(COLUMN_NAMES)]
    data = np.column_stack([t, wdot, r, v])
    for row in data.tolist():
        lines.append(",".join(repr(x) for x in row))
    return "\n".join(lines) + "\n"


def build_files():
    """Generate the reference flight and the text of its two files.

    Returns
    -------
    csv_text, json_text : str
    gen : GeneratedFlight
    """
    import hashlib

    gen = generate()
    site = gen.site
    r0, v0 = earth.initial_state(site)
    r, v = navigation.integrate_arrays(gen.dt, np.asarray(gen.wdot, dtype=float), r0, v0, earth.spin_axis(site))
    csv_text = _csv_text(gen.t, gen.wdot, r, v)
    sha = hashlib.sha256(csv_text.encode("utf-8")).hexdigest()
    dr = _norm(r - gen.r_true)
    dv = _norm(v - gen.v_true)
    o = orbit_elements(gen.cutoff_r, gen.cutoff_v, site)
    meta = {
        "title": "Reference flight: synthetic Soyuz-2.1a-class ascent, Baikonur 31/6 to a 200 x 240 km, 51.6 deg orbit",
        "generator": {"module": "gspnav.trajectory", "version": GENERATOR_VERSION,
                      "command": "python -m gspnav.trajectory --write",
                      "model": "3-DOF point mass, launch-inertial axes, PZ-90 J2 gravity, rotating ISA/GOST 4401-81 "
                               "atmosphere, zero-lift drag, thrust along the programme pitch in the launch x-y plane",
                      "solver": "scipy.integrate.solve_ivp DOP853 rtol=1e-11, atol r 1e-5 m, v 1e-8 m/s, m 1e-6 kg; "
                                "restarted at every model discontinuity; dense output sampled on the grid",
                      "csv_float_format": "Python repr (shortest round-trip, exact)"},
        "site": {**asdict(site), "source": "SpaceBallistics GeoLocations.hpp (45°59′46″ N, 63°33′50″ E, ~104 m); "
                 "azimuth from the shooting (tune_parameters) for i = 51.6 deg with zero yaw"},
        "frame": "launch-inertial Oxyz frozen at lift-off: x horizontal along the launch azimuth, y up along the "
                 "geodetic normal, z = x cross y (listing Cij); positions geocentric in these axes",
        "dt_s": gen.dt,
        "n_samples": int(len(gen.t)),
        "columns": {name: unit for name, unit in COLUMNS},
        "csv_sha256": sha,
        "stored_rv": "the listing's navigation integrator (gspnav.navigation.integrate) applied to the stored wdot "
                     "from the listing's initial state (block Г.3), i.e. the ETM RV of the listing",
        "integrator_truncation": {
            "description": "stored r, v minus the continuous solution of the generator on the grid",
            "max_position_m": float(dr.max()), "max_velocity_mps": float(dv.max()),
            "final_position_m": float(dr[-1]), "final_velocity_mps": float(dv[-1])},
        "earth": {"GM_M3PS2": earth.GM_M3PS2, "A_M": earth.A_M, "FLATTENING": earth.FLATTENING,
                  "J2": earth.J2, "OMEGA_RADPS": earth.OMEGA_RADPS, "sources": earth.CONSTANT_SOURCES},
        "vehicle": {k: {"value": val, "source": VEHICLE_SOURCES[k]} for k, val in asdict(gen.vehicle).items()},
        "mass_budget_kg": {k: float(val) for k, val in gen.mass.items()},
        "events_s": {k: float(val) for k, val in gen.events.items()},
        "event_sources": EVENT_SOURCES,
        "programme": {**asdict(gen.programme), "pitch_table_t_s_deg": [list(p) for p in PITCH_TABLE],
                      "pitch_table_source": "Orbitlab vehicles.ts crewed Soyuz-2.1a fit (shape from Starsem Fig 2-4), "
                                            "here read as pitch in the launch-inertial frame and scaled",
                      "tuning_targets": TUNING_TARGETS,
                      "tuning": "gspnav.trajectory.tune_parameters (damped Newton, run once; values stored in the code)"},
        "orbit_at_cutoff": {k: float(val) for k, val in o.items()},
        "checkpoints": checkpoints(gen),
        "conflicts": [
            "RD-108A vacuum thrust: 990.2 kN chosen over 921.9 kN (see vehicle.rd108a_thrust_vac_n)",
            "booster/core propellant: CSG tables do not close; H2O2 counted as propellant, N2 as dry mass "
            "(Orbitlab reading); residuals from SpaceBallistics; the surplus of the gross masses is burnt on the pad",
            "event times: Progress MS cyclogram (fairing 183.2 s, staging 286.159/286.399/287.419 s) with the "
            "2.1a strap-on times 112.0/117.45/117.85 s; crewed flights jettison the fairing at 153.3 s",
            "orbit heights: geodetic heights of perigee/apogee above the PZ-90 ellipsoid; r - A_M (catalogue "
            "convention) is ~12 km lower, see orbit_at_cutoff",
            f"azimuth: {site.azimuth_deg:.3f} deg instead of the 63.3-63.4 deg inertial heading of the 51.6 deg plane: with zero yaw "
            "the pad's eastward velocity across the launch plane and the geodetic offset of the launch plane from "
            "the Earth's centre tilt the orbit plane by about 2 deg",
        ],
    }
    json_text = json.dumps(meta, indent=1, ensure_ascii=False) + "\n"
    return csv_text, json_text, gen


def main(argv=None):
    """Command line: ``--write`` regenerates ``data/``; ``--check`` compares byte for byte."""
    ap = argparse.ArgumentParser(prog="python -m gspnav.trajectory", description=__doc__.split("\n")[0])
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--write", action="store_true", help="regenerate the reference-flight files")
    g.add_argument("--check", action="store_true", help="regenerate in memory and compare with the files")
    ap.add_argument("--data-dir", default=str(DATA_DIR), help="folder of the files (default: data/)")
    args = ap.parse_args(argv)
    d = Path(args.data_dir)
    csv_text, json_text, _ = build_files()
    files = ((d / CSV_NAME, csv_text), (d / JSON_NAME, json_text))
    if args.write:
        d.mkdir(parents=True, exist_ok=True)
        for path, text in files:
            atomic_write_text(path, text)
            print(f"wrote {path}")
        return 0
    status = 0
    for path, text in files:
        old = path.read_text(encoding="utf-8") if path.exists() else None
        if old == text:
            print(f"ok {path}")
            continue
        status = 1
        if old is None:
            print(f"MISSING {path}", file=sys.stderr)
            continue
        a, b = old.splitlines(), text.splitlines()
        line = next((i for i, (x, y) in enumerate(zip(a, b)) if x != y), min(len(a), len(b)))
        print(f"DIFFERS {path}: first difference at line {line + 1} ({len(a)} lines stored, "
              f"{len(b)} regenerated)", file=sys.stderr)
    return status


if __name__ == "__main__":
    sys.exit(main())
