"""Textbook closed forms of five worked examples, against the influence functions H.

The derivation chapter checks its understanding of H on cases that have a formula:

* a constant accelerometer bias τ: δr = ½τt² without gravity; with a constant gradient,
  δr = τ(1 − cos √λ t)/λ across the horizontal and τ(cosh √(2λ) t − 1)/(2λ) along the vertical;
* a constant tilt θ about z (α0): δv_x = −θ·W_y (the apparent-velocity form, exact without
  gravity) and δv_x = −g·θ·t (the pad form, valid only while Ẇ = g·e_y);
* a scale factor ρ_x: δv_x = ρ·W_x (exact without gravity);
* an initial velocity error across the plane (dv0_z): the Schuler oscillation
  δr_z = sin(√λ t)/√λ, δv_z = cos √λ t, period 2π/√λ;
* an initial vertical velocity error (dv0_y): the vertical channel's instability
  δr_y = sinh(√(2λ) t)/√(2λ), δv_y = cosh √(2λ) t.

λ = μ/r0³ with r0 the geocentric radius of the launch point (the central-field gradient there
is λ·diag(−1, 2, −1) in launch axes, thesis (2.3.3) as derived).  All values per SI unit of the
parameter, as the columns of H.
"""


import numpy as np

from gspnav.base.readonly import freeze as _freeze
from gspnav.base.units import G0_MPS2
from gspnav.model import earth
from gspnav.model.errors import INDEX

#: Relative difference under which a closed form counts as exact (the rest is round-off).
EXACT_REL = 1e-9

ROW_INDEX = _freeze({"r_x": 0, "r_y": 1, "r_z": 2, "v_x": 3, "v_y": 4, "v_z": 5})


def launch_lambda(flight):
    """λ = μ/r0³ (1/s²) at the flight's first position (geocentric radius r0)."""
    r0 = float(np.linalg.norm(np.asarray(flight.r, dtype=float)[0]))
    return earth.GM_M3PS2 / r0 ** 3


def schuler_period_s(lam_per_s2):
    """Schuler period 2π/√λ, s (λ > 0)."""
    if not lam_per_s2 > 0:
        raise ValueError(f"lam_per_s2: must be > 0, got {lam_per_s2!r}")
    return 2.0 * np.pi / np.sqrt(lam_per_s2)


def examples(flight, lam_per_s2=None):
    """The worked examples: closed form along the flight, and what it is compared with.

    Parameters
    ----------
    flight : gspnav.model.flight.Flight
        ``t`` (N,), ``wdot`` (N, 3), ``r`` (N, 3), ``dt``.
    lam_per_s2 : float, optional
        λ of the constant-gradient forms (default :func:`launch_lambda`).

    Returns
    -------
    list of dict
        ``key``, ``parameter`` (a column of H), ``row`` (a key of ``ROW_INDEX``),
        ``formula`` (LaTeX), ``against`` (``"H"`` or ``"H without gravity"``: the influence
        function for which the closed form is exact, or the full H for approximations),
        ``exact`` (bool: exact for its assumptions, against ``against``), ``assumptions``,
        ``values`` (N,) the closed form per unit parameter.
    """
    t = np.asarray(flight.t, dtype=float)
    wdot = np.asarray(flight.wdot, dtype=float)
    dt = float(flight.dt)
    lam = launch_lambda(flight) if lam_per_s2 is None else float(lam_per_s2)
    if not lam > 0:
        raise ValueError(f"lam_per_s2: must be > 0, got {lam_per_s2!r}")
    W = np.concatenate([np.zeros((1, 3)), np.cumsum((wdot[1:] + wdot[:-1]) * (0.5 * dt), axis=0)])
    k, kv = np.sqrt(lam), np.sqrt(2.0 * lam)
    free = "H without gravity"
    return [
        dict(key="bias, no gravity", parameter="tau_x", row="r_x", formula=r"\tfrac12 t^2",
             against=free, exact=True, assumptions="no gravity feedback (G = 0)", values=0.5 * t ** 2),
        dict(key="bias, horizontal", parameter="tau_x", row="r_x", formula=r"(1-\cos\sqrt{\lambda}t)/\lambda",
             against="H", exact=False,
             assumptions="constant G = λ diag(−1, 2, −1) of the launch point, no cross-coupling",
             values=(1.0 - np.cos(k * t)) / lam),
        dict(key="bias, vertical", parameter="tau_y", row="r_y", formula=r"(\cosh\sqrt{2\lambda}t-1)/(2\lambda)",
             against="H", exact=False,
             assumptions="constant G = λ diag(−1, 2, −1) of the launch point, no cross-coupling",
             values=(np.cosh(kv * t) - 1.0) / (2.0 * lam)),
        dict(key="tilt, apparent velocity", parameter="alpha0", row="v_x", formula=r"-W_y(t)",
             against=free, exact=True, assumptions="small angle, no gravity feedback", values=-W[:, 1]),
        dict(key="tilt, pad form", parameter="alpha0", row="v_x", formula=r"-g\,t",
             against=free, exact=False, assumptions="Ẇ = g e_y (a platform at rest on the pad)",
             values=-G0_MPS2 * t),
        dict(key="scale factor", parameter="rho_x", row="v_x", formula=r"W_x(t)",
             against=free, exact=True, assumptions="no gravity feedback", values=W[:, 0]),
        dict(key="Schuler, position", parameter="dv0_z", row="r_z", formula=r"\sin(\sqrt{\lambda}t)/\sqrt{\lambda}",
             against="H", exact=False, assumptions="G_zz = −λ constant (radius and J2 neglected)",
             values=np.sin(k * t) / k),
        dict(key="Schuler, velocity", parameter="dv0_z", row="v_z", formula=r"\cos\sqrt{\lambda}t",
             against="H", exact=False, assumptions="G_zz = −λ constant (radius and J2 neglected)",
             values=np.cos(k * t)),
        dict(key="vertical channel, velocity", parameter="dv0_y", row="v_y", formula=r"\cosh\sqrt{2\lambda}t",
             against="H", exact=False, assumptions="G_yy = 2λ constant, no cross-coupling",
             values=np.cosh(kv * t)),
        dict(key="vertical channel, position", parameter="dv0_y", row="r_y",
             formula=r"\sinh(\sqrt{2\lambda}t)/\sqrt{2\lambda}",
             against="H", exact=False, assumptions="G_yy = 2λ constant, no cross-coupling",
             values=np.sinh(kv * t) / kv),
    ]


def compare(flight, H, H_nograv, t_marks_s, lam_per_s2=None):
    """Each example's closed form next to its influence function at the given times.

    Parameters
    ----------
    flight : gspnav.model.flight.Flight
    H, H_nograv : (N, 6, 30)
        :func:`gspnav.model.influence.influence_functions` with and without gravity.
    t_marks_s : sequence of float
        Times (s) within the flight; the nearest sample is used.

    Returns
    -------
    list of dict: the keys of :func:`examples` without ``values``, plus ``t_s`` (the sample
    times), ``closed`` and ``influence`` (values there), ``rel_diff`` = |closed − H|/|H| and,
    for the exact-for-no-gravity forms, ``rel_diff_full`` (against the full H: what gravity adds).
    """
    t = np.asarray(flight.t, dtype=float)
    marks = np.asarray(t_marks_s, dtype=float)
    if marks.ndim != 1 or marks.size == 0 or np.any(marks < t[0]) or np.any(marks > t[-1]):
        raise ValueError(f"t_marks_s: must be times within [{t[0]}, {t[-1]}] s, got {t_marks_s!r}")
    idx = np.abs(t[None, :] - marks[:, None]).argmin(axis=1)
    out = []
    for ex in examples(flight, lam_per_s2):
        j, i = INDEX[ex["parameter"]], ROW_INDEX[ex["row"]]
        ref = (H_nograv if ex["against"] != "H" else H)[idx, i, j]
        closed = ex["values"][idx]
        row = {k: v for k, v in ex.items() if k != "values"}
        row.update(t_s=t[idx], closed=closed, influence=ref, rel_diff=np.abs(closed - ref) / np.abs(ref))
        if ex["against"] != "H":
            full = H[idx, i, j]
            row["rel_diff_full"] = np.abs(closed - full) / np.abs(full)
        out.append(row)
    return out


