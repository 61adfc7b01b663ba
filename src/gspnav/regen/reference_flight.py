"""The committed reference flight, ``data/reference_flight.{csv,json}``: written and checked here.

:func:`build_files` generates the flight (:func:`gspnav.model.trajectory.generate`), integrates
its ẇ with the listing's navigation integrator (the stored ``r``, ``v``: see
:mod:`gspnav.model.trajectory`) and writes the CSV and its JSON metadata; :func:`tune_parameters`
is the shooting that found the stored programme and azimuth (run once).  The command line is
``python -m gspnav.regen --write|--check`` (:mod:`gspnav.regen.__main__`).
"""

import hashlib
import json
from dataclasses import asdict, replace
from pathlib import Path

import numpy as np

from gspnav.base import io
from gspnav.base.readonly import freeze as _freeze
from gspnav.base.readonly import thaw
from gspnav.model import earth, navigation
from gspnav.model.ascent import _norm, checkpoints, orbit_elements
from gspnav.model.flight import COLUMN_NAMES, COLUMNS, CSV_NAME, JSON_NAME, reference_files
from gspnav.model.trajectory import GENERATOR_VERSION, generate
from gspnav.model.vehicle import EVENT_SOURCES, PITCH_TABLE, VEHICLE_SOURCES, Programme, Vehicle

#: Targets of the shooting in :func:`tune_parameters`.
TUNING_TARGETS = _freeze({
    "inclination_deg": 51.6,          # ISS (Roscosmos via Orbitlab VALIDATION; SoyCOM)
    "perigee_m": 200e3,               # 200 x 240 km (SoyCOM; Roscosmos 200 x 242 km)
    "apogee_m": 240e3,
    "core_separation_height_m": 150e3,  # published 143 (Progress) - 157 km (crewed)
    "cutoff_fpa_deg": 0.0,            # insertion at perigee
})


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
    programmes may need more propellant); :func:`gspnav.model.trajectory.generate` checks the final one.

    Returns
    -------
    site : gspnav.model.earth.Site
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
        "generator": {"module": "gspnav.model.trajectory", "version": GENERATOR_VERSION,
                      "command": "python -m gspnav.regen --write",
                      "model": "3-DOF point mass, launch-inertial axes, PZ-90 J2 gravity, rotating ISA/GOST 4401-81 "
                               "atmosphere, zero-lift drag, thrust along the programme pitch in the launch x-y plane",
                      "solver": "scipy.integrate.solve_ivp DOP853 rtol=1e-11, atol r 1e-5 m, v 1e-8 m/s, m 1e-6 kg; "
                                "restarted at every model discontinuity (time nodes; Mach 0.8 and 1.068; the "
                                "atmosphere's layer bases, as terminal events with the model's pieces held fixed); "
                                "dense output sampled on the grid",
                      "csv_float_format": "Python repr (shortest round-trip, exact)"},
        "site": {**asdict(site), "source": "SpaceBallistics GeoLocations.hpp (45°59′46″ N, 63°33′50″ E, ~104 m); "
                 "azimuth from the shooting (tune_parameters) for i = 51.6 deg with zero yaw"},
        "frame": "launch-inertial Oxyz frozen at lift-off: x horizontal along the launch azimuth, y up along the "
                 "geodetic normal, z = x cross y (listing Cij); positions geocentric in these axes",
        "dt_s": gen.dt,
        "n_samples": int(len(gen.t)),
        "columns": {name: unit for name, unit in COLUMNS},
        "csv_sha256": sha,
        "stored_rv": "the listing's navigation integrator (gspnav.model.navigation.integrate) applied to the stored "
                     "wdot from the listing's initial state (block Г.3), i.e. the ETM RV of the listing",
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
                      "tuning": "gspnav.regen.reference_flight.tune_parameters (damped Newton, run once; "
                                "values stored in the code)"},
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
            f"azimuth: {site.azimuth_deg:.3f} deg instead of the 63.3-63.4 deg inertial heading of the 51.6 deg plane: "
            "with zero yaw the pad's eastward velocity across the launch plane and the geodetic offset of the launch "
            "plane from the Earth's centre tilt the orbit plane by about 2 deg",
        ],
    }
    json_text = json.dumps(thaw(meta), indent=1, ensure_ascii=False) + "\n"
    return csv_text, json_text, gen


def render():
    """The committed files as :func:`build_files` makes them now: ``{file name: text}``."""
    csv_text, json_text, _ = build_files()
    return {CSV_NAME: csv_text, JSON_NAME: json_text}


#: How far a regenerated reference flight may lie from the committed one (``--check``): the
#: generator, the listing's integrator and the JSON's figures pass through BLAS, libm and an
#: adaptive solver, whose last bits differ between CPUs and BLAS kernels.  Measured across the
#: OpenBLAS kernels SkylakeX / Haswell / Zen / Sandybridge and NumPy without AVX-512: r 4e-8 m,
#: v 1.2e-10 m/s, ẇ 4.5e-12 of |ẇ| — three orders of magnitude inside these bounds, which a
#: change of the model or of the integrator exceeds at once (CONTRIBUTING, "Reproducibility").
CSV_TOLERANCE = io.CsvTolerance(groups=(
    ("t_s", ("t_s",), 0.0, 1e-9),
    ("wdot", tuple(c for c in COLUMN_NAMES if c.startswith("wdot")), 1e-9, 1e-12),
    ("r", tuple(c for c in COLUMN_NAMES if c.startswith("r_")), 0.0, 1e-4),
    ("v", tuple(c for c in COLUMN_NAMES if c.startswith("v_")), 0.0, 1e-7),
))
#: The JSON's numbers (events, orbit, truncation, checkpoints) within 1e-7 of their size.
JSON_TOLERANCE = io.JsonTolerance(rel=1e-7, abs=1e-9, sha_of=CSV_NAME)


#: The committed files of this artefact (:mod:`gspnav.regen`): their folder and their tolerances.
FILES = (CSV_NAME, JSON_NAME)
TOLERANCES = _freeze({CSV_NAME: CSV_TOLERANCE, JSON_NAME: JSON_TOLERANCE})


def folder():
    """Where the committed reference flight lives (the package data)."""
    return Path(str(reference_files())).resolve()
