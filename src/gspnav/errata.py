"""The errata: the thesis's printed numbers as data, and the small checks specific to the errata.

Everything general — the measurement model and its Jacobian (:mod:`gspnav.derivation`), the
gravity gradient (:mod:`gspnav.gravity`), the influence functions (:mod:`gspnav.influence`),
the injection (:mod:`gspnav.injection`), the filter (:mod:`gspnav.kalman`,
:mod:`gspnav.scenarios`) — lives in its own module and is *called* from here.  This module
holds only

* what the thesis prints, as data: the matrices of §2.1 and §2.3 as printed, Table 1.5.1 as
  printed, the numerical A, F and H of §2.4, the listing (Appendix Г) as printed;
* the checks that only the errata need: "linearize (2.1.8) and compare with (2.1.9)", "the
  printed G0 against the exact gradient", "count the filter steps of the listing's loop", ...;
* the verdict register :data:`ITEMS` (one entry per item of §4 of ``thesis-en.md`` and per
  further item found here, numbered 64, 65, …) and the summary built from it.

Hierarchy of evidence (used by every verdict): **derivation > numbers > listing > text**.  A
SymPy identity beats a number, a number computed on the flight beats the listing's code, and
the listing (the program that produced the thesis's figures) beats the prose.

Sign convention (CONTRIBUTING): a parameter is actual minus nominal; H = ∂(on-board)/∂p; the
listing's measurement is ``z = reference − telemetry ≈ −H p`` (``dRV = RV − RVp``).
"""

import re
from types import MappingProxyType

import numpy as np
import sympy as sp

from gspnav import earth, errors, gravity, units

# =============================================================================================
# Verdict categories
# =============================================================================================
TEXT_WRONG = "text wrong"
LISTING_WRONG = "listing wrong"
TABLE_WRONG = "table wrong"
TYPOGRAPHY = "typography"
CONVENTION = "no error (convention/method)"
UNRESOLVABLE = "unresolvable"
#: The verdict categories, in the order of the summary.
CATEGORIES = (TEXT_WRONG, LISTING_WRONG, TABLE_WRONG, TYPOGRAPHY, CONVENTION, UNRESOLVABLE)

# =============================================================================================
# Constants of the listing and of the text (as printed)
# =============================================================================================
#: Listing Г.3 ``dt=0.06`` (navigation cycle), s.
LISTING_DT_S = 0.06
#: Listing: one filter update per 16 navigation cycles (``for k=1:16:…``, ``N=N+16``).
LISTING_FILTER_STRIDE = 16
#: Listing Г.3 ``Tkor=295.5``, s.
LISTING_TKOR_S = 295.5
#: Listing Г.3 ``RP=eye(6).*10^(-4)`` (diagonal value).
LISTING_RP = 1e-4
#: §2.4 c): "the matrices X̂_k and Z̄_k have dimension (6 x 308)".
TEXT_FILTER_COLUMNS = 308
#: §2.2 item 8: ``g = 9.8065`` m/s².
TEXT_G_MPS2 = 9.8065
#: §2.2: ``a = 4.8e-6`` rad ("one arcsecond").
TEXT_A_RAD = 4.8e-6
#: §2.3 / §2.4: ``λ = 1.54·10⁻⁶ 1/s²``.
TEXT_LAMBDA_PER_S2 = 1.54e-6
#: §2.3 assumption: "for x < 631 km: x/r < 0.1".
TEXT_X_LIMIT_M = 631e3
#: (2.3.3) = (2.4.4): G0 / λ as printed.
TEXT_G0_FACTOR = np.array([[-1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [2.0, 2.0, -1.0]])
#: §2.4: the numerical A "at the last step of operation", as printed (transcribed on its own,
#: so that comparing its block with (2.3.3) is a check).
TEXT_A_PRINTED = np.array([[0.0, 0, 0, 1, 0, 0], [0, 0, 0, 0, 1, 0], [0, 0, 0, 0, 0, 1],
                           [-1, 0, 0, 0, 0, 0], [0, 2, 0, 0, 0, 0], [2, 2, -1, 0, 0, 0]])
#: (1.4.1): ``Δk_j = Σ_{i=1}^{35} H_ji x_i`` - the upper limit as printed.
TEXT_SUM_1_4_1 = 35
#: Columns of the 6 x 30 matrices of §2.4 that the extraction prints (first, second, last).
PRINTED_COLUMNS = ("alpha0", "beta0", "dv0_z")
#: §2.4: H "at the moment of the last estimation step", printed columns 1, 2, 30;
#: rows Δx, Δy, Δz, ΔVx, ΔVy, ΔVz (3σ-normalized, listing ``H(:,:,j)``).
TEXT_H_PRINTED = np.array([
    [-26.0574, 0.0002, -0.0000],
    [14.8572, 0.6816, 0.0002],
    [0.0000, 26.0624, 5.7659],
    [-0.1514, 0.0000, -0.0000],
    [0.1466, 0.0068, 0.0000],
    [-0.0000, 0.1516, 0.0187],
])
#: §2.4: F, printed columns 1, 2, 30 (its meaning is not explained anywhere).
TEXT_F_PRINTED = np.array([
    [78.5348, 52.4772, 52.4775],
    [-104.4983, -90.3227, -89.6414],
    [121.2331, 95.1708, 115.4673],
    [0.5434, 0.3919, 0.3919],
    [-0.9947, -0.8549, -0.8481],
    [1.4857, 1.3341, 1.4670],
])
#: Rounding of the printed H and F (4 decimals).
PRINTED_HALF_ULP = 0.5e-4

#: Table 1.5.1 as printed: (rows, symbols, 3σ value, unit as printed, description).
TABLE_1_5_1_PRINTED = (
    ((1, 3), ("rho_x", "rho_y", "rho_z"), 2e-4, "", "PA scale-factor error"),
    ((4, 6), ("tau_x", "tau_y", "tau_z"), 2e-3, "м/с²", "PA zero error (bias)"),
    ((7, 9), ("delta1", "delta2", "delta3"), 20.0, "\"", "PA installation (δx, δy, δz)"),
    ((10, 10), ("alpha0",), 24.0, "\"", "initial attitude, levelling"),
    ((11, 11), ("beta0",), 24.0, "\"", "initial attitude, levelling"),
    ((12, 12), ("gamma0",), 120.0, "\"", "initial attitude, azimuth"),
    ((13, 15), ("omega_tau_x", "omega_tau_y", "omega_tau_z"), 0.15, "°/сек", "g-independent drift"),
    ((16, 18), ("omega_eps_x", "omega_eps_y", "omega_eps_z"), 0.05, "°/сек", "g-dependent drift, precession axes"),
    ((19, 21), ("omega_rho_x", "omega_rho_y", "omega_rho_z"), 0.05, "°/сек", "g-dependent drift, sensitive axes"),
    ((22, 24), ("omega_h_x", "omega_h_y", "omega_h_z"), 0.05, "°/сек", "g-dependent drift, spin axes"),
    ((25, 27), ("omega_nu_x", "omega_nu_y", "omega_nu_z"), 0.01, "\"/сек", "g²-dependent drift"),
)
#: Number of entries of the bibliography; the highest number cited (§1.4 cites [24]).
BIBLIOGRAPHY_ENTRIES = 23
HIGHEST_CITATION = 24
#: §1.1 citations whose numbers do not match the bibliography: subject -> (cited, listed).
MISMATCHED_CITATIONS = MappingProxyType({
    "guided artillery shell patent": (14, 12),
    "cruise-missile satellite navigation": (15, 13),
    "wireless UAV control patent": (18, 17),
    "civil-airspace UAV patent": (19, 18),
    "KEAF 45-020A mathematical model": (20, 20),
})
#: Reported improvements: §3.1 (experiment -> (velocity %, position %)) and the Conclusion.
SECTION_3_1_PERCENT = MappingProxyType({"two groups": (96, 99), "five groups": (90, 90)})
CONCLUSION_PERCENT = MappingProxyType({1: 100, 2: 98, 5: 90, 10: 80})
#: GNSS accuracy per axis recommended by the reference notes (soyuz-facts §5, §7): 1σ ranges.
GNSS_SIGMA_R_M = (2.5, 5.0)
GNSS_SIGMA_V_MPS = (0.1, 0.2)


# =============================================================================================
# §2.1 item 1: the scale-factor algebra (2.1.1)-(2.1.7)
# =============================================================================================
#: Symbols of §2.1 item 1 (LaTeX names): passport/actual scale-factor errors and biases, the
#: polling interval, ΔρП = ρП − ρФ, ΔτП = τП − τФ, ΔW_Ф and the true increment ∫Ẇ.
RHO_P, RHO_F, TAU_P, TAU_F = sp.symbols(r"\rho_{\Pi} \rho_{\Phi} \tau_{\Pi} \tau_{\Phi}", real=True)
DW_F, DT_OP, D_RHO, D_TAU = sp.symbols(r"\Delta{}W_{\Phi} \Delta{}t \Delta\rho \Delta\tau", real=True)
W_INT = sp.Symbol(r"\textstyle\int\dot{W}", real=True)


def scale_factor_algebra():
    """SymPy checks of the accelerometer model (2.1.1)-(2.1.7) and of §1.5's ρ.

    Returns
    -------
    dict of SymPy expressions
        ``ratio_exact`` (1+ρП)/(1+ρФ) − (1 + Δρ/(1+ρФ)) (zero: the text's first step);
        ``ratio_text_step`` the error of the step "= 1 + (1 − ρФ)Δρ" (second order, ρФ²Δρ/(1+ρФ));
        ``eq_2_1_5`` printed RHS of (2.1.5) minus the expansion (zero);
        ``dropped_first_order`` the term τП·Δt·Δρ that (2.1.6) drops;
        ``passport_in_sensor`` output error when (2.1.1) holds ρП (as printed): no ρ left;
        ``actual_in_sensor`` output error, first order, when the sensor has ρФ, τФ
        (= ΔρП·ΔW − ΔτП·Δt: (2.1.7));
        ``section_1_5_rho`` the series of C_H/(C_H + Δ) (≈ 1 − Δ/C_H, not a small error).
    """
    rP, rF, tP, tF, dW, dt, dr, dtau = RHO_P, RHO_F, TAU_P, TAU_F, DW_F, DT_OP, D_RHO, D_TAU
    C, D, eps = sp.symbols(r"C_H \Delta epsilon", real=True)
    ratio = (1 + rP) / (1 + rF)
    ratio_exact = sp.simplify(ratio.subs(rP, rF + dr) - (1 + dr / (1 + rF)))
    text_step = sp.simplify((1 + dr / (1 + rF)) - (1 + (1 - rF) * dr))
    # (2.1.5): (ΔWФ + (τП − Δτ)Δt)(1 + Δρ) − τП Δt versus the printed five-term RHS
    lhs = (dW + (tP - dtau) * dt) * (1 + dr) - tP * dt
    printed = dW + dW * dr + tP * dt * dr - dtau * dt - dtau * dt * dr
    eq_2_1_5 = sp.expand(lhs - printed)
    # sensor models: ΔQ = ∫(Ẇ + τ)/(C_H(1+ρ_sensor)); output (2.1.2) = C_H(1+ρП)ΔQ − τП Δt
    Wint = W_INT                                 # ∫Ẇ over the polling interval (true ΔW)
    out_passport = C * (1 + rP) * (Wint + tF * dt) / (C * (1 + rP)) - tP * dt
    out_actual = C * (1 + rP) * (Wint + tF * dt) / (C * (1 + rF)) - tP * dt
    small = {rP: rF + eps * dr, tP: tF + eps * dtau}
    first = sp.series((out_actual - Wint).subs(small), eps, 0, 2).removeO().subs(eps, 1)
    first = sp.simplify(first.subs(rF, 0))      # at first order around ρФ = 0 (the text's step)
    return dict(
        ratio_exact=ratio_exact, ratio_text_step=text_step, eq_2_1_5=eq_2_1_5,
        dropped_first_order=tP * dt * dr,
        passport_in_sensor=sp.simplify(out_passport - Wint),
        actual_in_sensor_first_order=sp.expand(first),
        actual_in_sensor_expected=sp.expand(Wint * dr + tF * dt * dr - dtau * dt),
        section_1_5_rho=sp.series(C / (C + eps * D), eps, 0, 3).removeO().subs(eps, 1),
    )


def dropped_term_ratio(tau_p_mps2, wdot_mps2):
    """Size of the first-order term τП·Δρ that (2.1.6) drops, relative to the kept Ẇ·Δρ.

    Parameters
    ----------
    tau_p_mps2 : float
        Passport bias, m/s².
    wdot_mps2 : float
        Apparent acceleration along the axis, m/s² (> 0).
    """
    if not wdot_mps2 > 0:
        raise ValueError(f"wdot_mps2: must be > 0, got {wdot_mps2!r}")
    return abs(tau_p_mps2) / wdot_mps2


# =============================================================================================
# §2.1 item 2: misalignment (2.1.8)-(2.1.12)
# =============================================================================================
D1, D2, D3 = sp.symbols("delta1 delta2 delta3", real=True)
DD1, DD2, DD3 = sp.symbols(r"\Delta\delta_{1} \Delta\delta_{2} \Delta\delta_{3}", real=True)
#: (2.1.9) as printed: Ẇ_П = M Ẇ_a.
TEXT_M_2_1_9 = sp.Matrix([[1, 0, 0], [D2, 1, -D3], [-D3, 0, 1]])
#: (2.1.10) ΔM as printed.
TEXT_DM_2_1_10 = sp.Matrix([[1, 0, 0], [DD2, 1, -DD3], [-DD3, 0, 1]])


def misalignment_linearization():
    """Linearize (2.1.8) and compare with (2.1.9), (2.1.10), (2.1.12) and the listing's ``Del``.

    (2.1.8) gives the accelerometer readings Ẇ_a from the platform-axes components Ẇ_П,
    Ẇ_a = C(δ) Ẇ_П.  Then M = C⁻¹ (Ẇ_П = M Ẇ_a) to first order is E − (C₁ − E).

    Returns
    -------
    dict
        ``C_exact`` (2.1.8) as a matrix; ``C_linear`` its first-order part; ``M_derived``
        the first-order inverse; ``M_printed`` (2.1.9); ``M_difference`` derived − printed
        (non-zero only at (3,1): δ3 − δ1); ``dM_derived`` the variation M(δ+Δδ) − M(δ)
        (zero diagonal); ``dM_printed`` (2.1.10); ``M_delta_derived`` ∂(ΔM·Ẇ)/∂Δδ from the
        derived M, which equals (2.1.12); ``M_delta_from_printed`` the same from the printed
        (2.1.9) (differs from (2.1.12) in column 1); ``M_delta_text`` (2.1.12) as printed;
        ``listing_Del`` listing ``Del``.
    """
    Wx, Wy, Wz = sp.symbols("Wdot_x Wdot_y Wdot_z", real=True)
    e = sp.Symbol("epsilon", positive=True)
    C = sp.Matrix([[1, 0, 0],
                   [-sp.sin(D2) * sp.cos(D3), sp.cos(D2) * sp.cos(D3), sp.sin(D3)],
                   [sp.sin(D1), 0, sp.cos(D1)]])
    sub = {D1: e * D1, D2: e * D2, D3: e * D3}
    C1 = C.subs(sub).applyfunc(lambda x: sp.series(x, e, 0, 2).removeO()).subs(e, 1)
    M = (2 * sp.eye(3) - C1).applyfunc(sp.expand)
    # check that M is C^-1 to first order
    resid = (M.subs(sub) * C.subs(sub)).applyfunc(lambda x: sp.series(x, e, 0, 2).removeO())
    assert resid == sp.eye(3)
    var = {D1: D1 + DD1, D2: D2 + DD2, D3: D3 + DD3}
    dM = (M.subs(var) - M).applyfunc(sp.expand)
    Wa = sp.Matrix([Wx, Wy, Wz])
    dd = sp.Matrix([DD1, DD2, DD3])
    M_delta = (dM * Wa).jacobian(dd)
    dM_pr = (TEXT_M_2_1_9.subs(var) - TEXT_M_2_1_9).applyfunc(sp.expand)
    M_delta_pr = (dM_pr * Wa).jacobian(dd)
    M_delta_text = sp.Matrix([[0, 0, 0], [0, Wx, -Wz], [-Wx, 0, 0]])
    return dict(C_exact=C, C_linear=C1, M_derived=M, M_printed=TEXT_M_2_1_9,
                M_difference=(M - TEXT_M_2_1_9).applyfunc(sp.expand), dM_derived=dM,
                dM_printed=TEXT_DM_2_1_10, M_delta_derived=M_delta, M_delta_from_printed=M_delta_pr,
                M_delta_text=M_delta_text,
                listing_Del=sp.Matrix([[1, 0, D1], [D2, 1, D3], [0, 0, 1]]))


def del_compensation(dD, Xp):
    """The listing's compensation ``Del = Del + [0,0,-Xp(4); Xp(5),0,Xp(6); 0,0,0]``.

    Parameters
    ----------
    dD : array_like, shape (3,)
        Injected misalignments δ1, δ2, δ3 (rad), listing ``dD``.
    Xp : array_like, shape (3,)
        The de-normalized estimates ``Xp(4:6)`` (rad).  With the listing's measurement sign a
        converged estimate is ≈ −dD.

    Returns
    -------
    before, after : ndarray, shape (3, 3)
        ``Del`` before and after the correction line.
    """
    d = np.asarray(dD, dtype=float)
    x = np.asarray(Xp, dtype=float)
    if d.shape != (3,) or x.shape != (3,):
        raise ValueError(f"dD, Xp: must have shape (3,), got {d.shape}, {x.shape}")
    before = np.array([[1.0, 0.0, d[0]], [d[1], 1.0, d[2]], [0.0, 0.0, 1.0]])
    after = before + np.array([[0.0, 0.0, -x[0]], [x[1], 0.0, x[2]], [0.0, 0.0, 0.0]])
    return before, after


# =============================================================================================
# §2.1 item 3: the product (α)(β)(γ) of (2.1.13)
# =============================================================================================
def attitude_product():
    """(α)(β)(γ) of (2.1.13): the exact product, its first-order part, and the printed B.

    Returns
    -------
    dict: ``product`` (exact product of the three printed small-angle matrices),
    ``first_order``, ``printed`` (2.1.13), ``second_order`` (product − first order),
    ``skew_part`` (B − E, the ε(θ) of (2.1.16), a cross-product matrix of (β, γ, α)).
    """
    a, b, g, e = sp.symbols("alpha beta gamma epsilon", real=True)
    A = sp.Matrix([[1, -a, 0], [a, 1, 0], [0, 0, 1]])
    B = sp.Matrix([[1, 0, 0], [0, 1, -b], [0, b, 1]])
    G = sp.Matrix([[1, 0, g], [0, 1, 0], [-g, 0, 1]])
    prod = (A * B * G).applyfunc(sp.expand)
    sub = {a: e * a, b: e * b, g: e * g}
    first = prod.subs(sub).applyfunc(lambda x: sp.expand(x).coeff(e, 0) + sp.expand(x).coeff(e, 1)).subs(e, 1)
    printed = sp.Matrix([[1, -a, g], [a, 1, -b], [-g, b, 1]])
    skew = sp.Matrix([[0, -a, g], [a, 0, -b], [-g, b, 0]])
    return dict(product=prod, first_order=first, printed=printed,
                second_order=(prod - first).applyfunc(sp.expand), skew_part=skew)


# =============================================================================================
# §2.1 items 4-8: the drift-angle magnitudes and the ν scaling
# =============================================================================================
def nu_scaling():
    """§2.2 item 8: L = ∫ẆyẆz·a/g² is multiplied by a/g² again.  Returns the factors.

    Returns
    -------
    dict: ``listing_m5`` (a/g², the listing's unit factor), ``text_L_double`` ((a/g²)²),
    ``ratio`` (text/listing = a/g², the factor by which the printed ω_νz functions are off),
    ``text_2_1_24_ratio`` the factor 1/g of (2.1.24) against the correct 1/g² (= g).
    """
    a, g = TEXT_A_RAD, TEXT_G_MPS2
    m5 = units.ARCSEC / units.G_LISTING_MPS2 ** 2
    return dict(listing_m5=m5, text_single=a / g ** 2, text_L_double=(a / g ** 2) ** 2,
                ratio=(a / g ** 2) ** 2 / (a / g ** 2), text_2_1_24_ratio=g)


def g_constants():
    """The three values of g (§2.2, listing, standard) and |g| of the J2 model at the launch point.

    Returns
    -------
    dict: ``text`` 9.8065, ``listing`` 9.81518, ``standard`` 9.80665, relative differences,
    ``launch_point_gravitation`` |∇U| (J2) at the reference launch point, m/s².
    """
    r0, _ = earth.initial_state(earth.REFERENCE_SITE)
    g0 = float(np.linalg.norm(gravity.gravity(r0, spin_axis=earth.spin_axis(earth.REFERENCE_SITE))))
    std = units.G0_MPS2
    return dict(text=TEXT_G_MPS2, listing=units.G_LISTING_MPS2, standard=std,
                text_minus_standard=TEXT_G_MPS2 - std,
                listing_rel_standard=units.G_LISTING_MPS2 / std - 1.0,
                launch_point_gravitation=g0)


# =============================================================================================
# Table 1.5.1 versus the listing
# =============================================================================================
def table_vs_listing():
    """Rows comparing Table 1.5.1 (literal, as decided in :mod:`gspnav.errors`) with ``Xzad``.

    Returns
    -------
    list of dict: ``rows``, ``group`` (first parameter), ``printed`` (value and unit as
    printed), ``table_si`` (the decided reading, :data:`gspnav.errors.TABLE_3SIGMA`),
    ``listing_si`` (:data:`gspnav.errors.LISTING_3SIGMA`), ``unit_si``, ``ratio``
    table/listing, ``literal_si`` (the drift units read literally, deg/s) or None.
    """
    lit = errors.TABLE_LITERAL_DRIFT_RADPS
    out = []
    for rows, names, val, unit, desc in TABLE_1_5_1_PRINTED:
        n = names[0]
        key = "_".join(n.split("_")[:2]) if n.startswith("omega_") else None
        t_si = errors.TABLE_3SIGMA[n]
        l_si = errors.LISTING_3SIGMA[n]
        out.append(dict(rows=rows, names=names, description=desc, printed=f"{val:g} {unit}".strip(),
                        table_si=t_si, listing_si=l_si, unit_si=errors.SI_UNITS[n],
                        ratio=t_si / l_si, literal_si=lit.get(key) if key else None))
    return out


def literal_drift_angles(t_s=LISTING_TKOR_S, gload_integral_s=None):
    """Platform rotation accumulated by Table 1.5.1's drifts, read literally and as decided.

    Parameters
    ----------
    t_s : float
        Duration, s (default the listing's ``Tkor`` = 295.5 s).
    gload_integral_s : float, optional
        ∫(|Ẇ|/g) dt over the same interval, g·s (from a flight); when given, the
        g-dependent drifts (which have no "per g" in the table) are read as "per g" and
        accumulated over it.

    Returns
    -------
    dict: ``tau_literal_deg`` (0.15 °/s · t), ``tau_decided_arcsec`` (0.15 ″/s · t),
    ``tau_listing_arcsec`` (0.055 ″/s · t) and, with ``gload_integral_s``,
    ``g_literal_deg`` (0.05 °/s/g · ∫g), ``g_decided_arcsec``.
    """
    if not (np.isfinite(t_s) and t_s > 0):
        raise ValueError(f"t_s: must be finite and > 0, got {t_s!r}")
    out = dict(
        t_s=float(t_s),
        tau_literal_deg=errors.TABLE_LITERAL_DRIFT_RADPS["omega_tau"] * t_s / units.DEG,
        tau_decided_arcsec=errors.TABLE_3SIGMA["omega_tau_x"] * t_s / units.ARCSEC,
        tau_listing_arcsec=errors.LISTING_3SIGMA["omega_tau_x"] * t_s / units.ARCSEC,
    )
    if gload_integral_s is not None:
        gi = float(gload_integral_s)
        out["gload_integral_s"] = gi
        out["g_literal_deg"] = 0.05 * gi               # 0.05 deg/s per g over ∫g dt
        out["g_decided_arcsec"] = 0.05 * gi            # 0.05 arcsec/s per g
    return out


def table_drift_vectors():
    """Error vectors (30,) with only the drifts of Table 1.5.1: literal (deg/s) and decided.

    The literal reading takes "°/сек" as deg/s and, for the g-dependent rows, as deg/s per g
    (``per g`` being the only way the rows can be a g-dependent drift); row 25-27's "″/сек"
    is read as ″/s per g².  Returns ``(literal, decided)`` in SI.
    """
    lit = np.zeros(errors.N_PARAMETERS)
    dec = np.zeros(errors.N_PARAMETERS)
    for rows, names, val, unit, desc in TABLE_1_5_1_PRINTED:
        for n in names:
            if not n.startswith("omega_"):
                continue
            kind = errors.KIND[n]
            if kind == "drift":
                lit[errors.INDEX[n]] = val * units.DEG_PER_S
            elif kind == "drift_g":
                lit[errors.INDEX[n]] = val * units.DEG_PER_S / units.G_LISTING_MPS2
            else:
                lit[errors.INDEX[n]] = val * units.ARCSEC_PER_S_PER_G2
            dec[errors.INDEX[n]] = errors.TABLE_3SIGMA[n]
    return lit, dec


def tau_normalization():
    """The bias τ: ``dtau`` (injected), ``DP_3S`` (normalizer) and ``DP_3S_zad`` (check array).

    Returns
    -------
    dict (m/s²): ``injected`` 3e-5, ``dp3s`` 0.000304 %g, ``dp3s_zad`` 0.000306 %g,
    ``comment`` "0,003 % of g", and ``normalized_true`` = injected / normalizer.
    """
    pg = units.PERCENT_G_LISTING_MPS2
    i = errors.INDEX["tau_x"]
    inj = errors.LISTING_3SIGMA["tau_x"]
    dp = errors.LISTING_DP_3S[i] * pg
    zad = errors.LISTING_DP_3S_ZAD[i] * pg
    return dict(injected=inj, dp3s=dp, dp3s_zad=zad, comment=0.003 * pg,
                injected_percent_g=inj / pg, normalized_true=inj / dp, normalized_zad=zad / dp,
                table=errors.TABLE_3SIGMA["tau_x"])


def normalized_truth():
    """Listing ``Xzad`` / (``DP_3S``·``p2br``): the normalized injected errors (30,) (≈ 1)."""
    return errors.LISTING_3SIGMA_VECTOR / errors.LISTING_NORMALIZER_SI


# =============================================================================================
# §2.3: gravity gradient, λ, G0, Φ
# =============================================================================================
def lambda_values():
    """λ = GM/R³ for the radii one might mean, 1/s² (the text prints 1.54e-6).

    Returns dict: ``equatorial`` (a = 6378136 m), ``mean`` (6371000 m), ``launch_point``
    (geocentric radius of the reference launch point), ``text``.
    """
    r0, _ = earth.initial_state(earth.REFERENCE_SITE)
    gm = earth.GM_M3PS2
    return dict(equatorial=gm / earth.A_M ** 3, mean=gm / 6371000.0 ** 3,
                launch_point=gm / float(np.linalg.norm(r0)) ** 3, text=TEXT_LAMBDA_PER_S2)


def g0_versus_exact(r_m=None, site=None, lam=None):
    """The text's G0 (2.3.3) against the exact central and J2 gradients at a position.

    Parameters
    ----------
    r_m : array_like, shape (3,), optional
        Geocentric position in launch axes, m; default the reference launch point.
    site : gspnav.earth.Site, optional
        Defines the spin axis; default the reference site.
    lam : float, optional
        The λ the matrices are divided by; default GM/|r|³.

    Returns
    -------
    dict of (3, 3) arrays in units of λ: ``printed`` (2.3.3), ``derived`` λ·diag(−1, 2, −1),
    ``central`` (3 r̂r̂ᵀ − E)·(GM/r³)/λ, ``j2`` (full J2 gradient)/λ; scalars
    ``asymmetry_printed`` = max|G − Gᵀ|, ``asymmetry_j2``, ``third_row_error`` (printed − J2,
    row 3), ``lam``.
    """
    site = earth.REFERENCE_SITE if site is None else site
    if r_m is None:
        r_m, _ = earth.initial_state(site)
    r = np.asarray(r_m, dtype=float)
    if r.shape != (3,):
        raise ValueError(f"r_m: must have shape (3,), got {r.shape}")
    e = earth.spin_axis(site)
    rn = float(np.linalg.norm(r))
    lam = earth.GM_M3PS2 / rn ** 3 if lam is None else float(lam)
    central = gravity.gravity_gradient(r, spin_axis=e, j2=0.0) / lam
    full = gravity.gravity_gradient(r, spin_axis=e) / lam
    printed = TEXT_G0_FACTOR.copy()
    return dict(printed=printed, derived=np.diag([-1.0, 2.0, -1.0]), central=central, j2=full,
                asymmetry_printed=float(np.abs(printed - printed.T).max()),
                asymmetry_j2=float(np.abs(full - full.T).max()),
                third_row_error=printed[2] - full[2], lam=lam, r_m=rn,
                x_over_r=r[0] / rn, y_over_r=r[1] / rn, z_over_r=r[2] / rn)


def g0_assumption_bounds(x_over_r=TEXT_X_LIMIT_M / 6371e3, h_m=157e3):
    """What the §2.3 assumption "x/r < 0.1" leaves of the off-diagonal terms and of (R/r)³.

    Returns dict: ``x_over_r``; ``off_diagonal`` 3·(x/r)·(y/r) with y/r = √(1 − (x/r)²)
    (the term (2.3.3) sets to 0); ``diag_x`` 3(x/r)² − 1; ``R_over_r_cubed`` at height h.
    """
    q = float(x_over_r)
    return dict(x_over_r=q, off_diagonal=3.0 * q * np.sqrt(1 - q * q), diag_x=3 * q * q - 1,
                R_over_r_cubed=(6371e3 / (6371e3 + h_m)) ** 3, h_m=h_m)


def phi_kernels():
    """(2.3.6)/(2.3.7) kernels against the blocks of Φ(t, τ) = exp(A(t−τ)) to first order in G0.

    Uses :func:`gspnav.derivation.g0_approximation` for Φ.  Returns dict of SymPy matrices:
    ``Phi12``, ``Phi22`` (derived, u = t − τ), ``V_W_printed`` = E + ½u³G0 of (2.3.7),
    ``r_kernel_printed`` = E(t−τ) + ⅙(t−t0)³G0 of (2.3.6), their differences, and the scalar
    factors ``V_W_factor``, ``r_kernel_factor`` with difference = factor·G0.
    """
    from gspnav import derivation
    g = derivation.g0_approximation()
    Phi = g["Phi"]
    u = sp.Symbol("u", real=True)
    t, tau, t0 = sp.symbols("t tau t_0", real=True)
    G0 = Phi[3:, :3] / u                     # = eps * g (the symbolic G0 of the derivation)
    G0 = G0.applyfunc(sp.simplify)
    E = sp.eye(3)
    Phi12, Phi22 = Phi[:3, 3:], Phi[3:, 3:]
    V_W = E + u ** 3 / 2 * G0
    r_kernel = E * (t - tau) + (t - t0) ** 3 / 6 * G0
    dV = (V_W - Phi22).applyfunc(sp.factor)
    dR = (r_kernel - Phi12.subs(u, t - tau)).applyfunc(sp.factor)
    # both differences are a scalar times G0: return the scalar
    fV = sp.factor(sp.simplify(dV[0, 0] / G0[0, 0]))
    fR = sp.factor(sp.simplify(dR[0, 0] / G0[0, 0]))
    assert (dV - fV * G0).applyfunc(sp.simplify) == sp.zeros(3)
    assert (dR - fR * G0).applyfunc(sp.simplify) == sp.zeros(3)
    return dict(identity=g["identity"], Phi12=Phi12, Phi22=Phi22, V_W_printed=V_W,
                V_W_difference=dV, V_W_factor=fV, r_kernel_printed=r_kernel,
                r_kernel_difference=dR, r_kernel_factor=fR, G0=G0)


def dimension_r_plus_g():
    """(2.3.2)/(2.4.3) ``r_q = r_см + g``: are length and acceleration the same dimension?"""
    from sympy.physics.units.systems.si import dimsys_SI
    from sympy.physics.units import length, acceleration
    return dict(length=length, acceleration=acceleration,
                equivalent=bool(dimsys_SI.equivalent_dims(length, acceleration)),
                length_deps=dimsys_SI.get_dimensional_dependencies(length),
                acceleration_deps=dimsys_SI.get_dimensional_dependencies(acceleration))


def dv0_closed_form(t_s, lam=TEXT_LAMBDA_PER_S2, dv0_mps=0.02):
    """Cross-range (z) response to an initial-velocity error in a constant gradient −λ.

    δz(t) = dv0·sin(√λ t)/√λ, δv_z = dv0·cos(√λ t) (central field, z ⟂ r).  Returns (dz, dvz).
    """
    w = np.sqrt(lam)
    t = np.asarray(t_s, dtype=float)
    return dv0_mps * np.sin(w * t) / w, dv0_mps * np.cos(w * t)


def fit_time_to_printed_dv0(lam=TEXT_LAMBDA_PER_S2, dv0_mps=0.02):
    """The time at which the closed form of :func:`dv0_closed_form` gives the printed Δz = 5.7659 m.

    Returns dict: ``t_from_dz`` (s, with the ± range from the 4-decimal rounding),
    ``t_from_dvz_range`` (interval of t compatible with the printed ΔVz = 0.0187).
    """
    w = np.sqrt(lam)
    dz = TEXT_H_PRINTED[2, 2]
    dvz = TEXT_H_PRINTED[5, 2]
    tz = np.arcsin(np.array([dz - PRINTED_HALF_ULP, dz, dz + PRINTED_HALF_ULP]) * w / dv0_mps) / w
    tv = np.arccos(np.array([dvz + PRINTED_HALF_ULP, dvz - PRINTED_HALF_ULP]) / dv0_mps) / w
    return dict(t_from_dz=float(tz[1]), t_from_dz_range=(float(tz[0]), float(tz[2])),
                t_from_dvz_range=(float(tv[0]), float(tv[1])))


def printed_h_internal():
    """Internal consistency of the printed H with (2.1.19): α0 and β0 both act through W_y.

    α0: ΔWx = −∫Ẇy, β0: ΔWz = +∫Ẇy, so (gravity feedback aside) H[x, α0] ≈ −H[z, β0] and
    H[vx, α0] ≈ −H[vz, β0]; α0 has no z component.  Returns the pairs and their relative
    differences.
    """
    H = TEXT_H_PRINTED
    pos = (H[0, 0], H[2, 1])
    vel = (H[3, 0], H[5, 1])
    return dict(position_pair=pos, velocity_pair=vel,
                position_rel=abs(pos[0] + pos[1]) / abs(pos[1]),
                velocity_rel=abs(vel[0] + vel[1]) / abs(vel[1]),
                alpha0_z=(H[2, 0], H[5, 0]))


def printed_h_versus(H_norm):
    """Printed H columns (α0, β0, V_z0) against a normalized H (6, 30) at the same time.

    Parameters
    ----------
    H_norm : array_like, shape (6, 30)
        3σ-normalized influence functions (listing ``H(:,:,j)``: rows x, y, z, vx, vy, vz).

    Returns
    -------
    list of dict (one per printed column): ``name``, ``printed`` (6,), ``ours`` (6,).
    """
    H = np.asarray(H_norm, dtype=float)
    if H.shape != (6, errors.N_PARAMETERS):
        raise ValueError(f"H_norm: must have shape (6, 30), got {H.shape}")
    return [dict(name=n, printed=TEXT_H_PRINTED[:, k], ours=H[:, errors.INDEX[n]])
            for k, n in enumerate(PRINTED_COLUMNS)]


# =============================================================================================
# §2.4 c): the listing's filter loop
# =============================================================================================
def listing_filter_schedule(n_samples, dt=LISTING_DT_S, stride=LISTING_FILTER_STRIDE,
                            tkor=LISTING_TKOR_S):
    """Replay the loop logic of listing Г.3 and count its filter steps.

    .. code-block:: matlab

        for k=1:16:(max(size(dDW))-16)
            for n=(k+1):(k+16)  ...  if Wp(n,1)>=Tkor && PrKOR==0  (correction)  ...  end
            if Wp(n,1)<=Tkor
                N=N+16;  H(:,:,j)=…(N,:);  K(:,:,j)=…;  X_oc(:,j)=…Z(:,N)…;  j=j+1;
            end
        end

    ``Wp(n,1)`` is the time of sample n (1-based), ``(n-1)·dt``.

    Parameters
    ----------
    n_samples : int
        Number of samples of ``dDW`` (must reach beyond ``tkor``).

    Returns
    -------
    dict: ``updates`` (number of filter updates), ``columns`` (= updates + 1, the initial
    ``X_oc(:,1)``), ``t_updates`` (s), ``sample_updates`` (1-based N), ``same_sample``
    (the update's N equals the loop's n every time), ``corrections`` (how many times the
    correction branch runs), ``t_correction``, ``x_oc2_filled`` (whether the ``else``
    branch storing ``X_oc2`` is ever reached).
    """
    n_samples = int(n_samples)
    if n_samples * dt <= tkor + stride * dt:
        raise ValueError(f"n_samples: {n_samples} samples of {dt} s do not reach beyond Tkor = {tkor} s")
    t = np.arange(n_samples) * dt
    N, prkor = 1, 0
    t_up, s_up, same, t_corr, oc2 = [], [], True, [], False
    for k in range(1, n_samples - stride + 1, stride):   # k = 1:16:(L-16)
        n = k
        for n in range(k + 1, k + stride + 1):
            if t[n - 1] >= tkor and prkor == 0:
                t_corr.append(float(t[n - 1]))
                prkor += 1
        if t[n - 1] <= tkor:
            N += stride
            same = same and (N == n)
            t_up.append(float(t[N - 1]))
            s_up.append(N)
            if not (t[n - 1] <= tkor and prkor == 0):
                oc2 = True
    return dict(updates=len(t_up), columns=len(t_up) + 1, t_updates=np.array(t_up),
                sample_updates=np.array(s_up), same_sample=same, corrections=len(t_corr),
                t_correction=t_corr[0] if t_corr else None, x_oc2_filled=oc2,
                last_update_t=t_up[-1] if t_up else None, ratio=tkor / (stride * dt))


# =============================================================================================
# The listing as printed (Appendix Г, from thesis-en.md; lines rejoined by the translator)
# =============================================================================================
def listing_text(block=None):
    """The printed listing: one block (``"Г.1"``, ``"Г.2"``, ``"Г.3"``) or all of them."""
    if block is None:
        return "\n".join(LISTING_BLOCKS.values())
    if block not in LISTING_BLOCKS:
        raise ValueError(f"block: must be one of {list(LISTING_BLOCKS)}, got {block!r}")
    return LISTING_BLOCKS[block]


def _code_lines(text):
    """Lines with the MATLAB comment (from the first %) removed."""
    return [ln.split("%", 1)[0] for ln in text.split("\n")]


def listing_lost_colons():
    """Statements with an empty subscript after a comma, ``(i,)`` — a MATLAB syntax error."""
    out = []
    for ln in _code_lines(listing_text()):
        if re.search(r"\([^()]*,\s*\)", ln):
            out.append(ln.strip())
    return out


def listing_block_balance(block="Г.2"):
    """Openers (for/if/while/switch) versus ``end`` statements in a block of the listing."""
    openers = ends = 0
    for ln in _code_lines(listing_text(block)):
        for tok in re.findall(r"\b(for|if|while|switch|end)\b", ln):
            if tok == "end":
                ends += 1
            else:
                openers += 1
        # 'end' used as an index (W(2:end,1)) is not a statement
        ends -= len(re.findall(r"[(:,]\s*end\b|\bend\s*[,)-]", ln))
    return dict(openers=openers, ends=ends, unmatched=ends - openers)


def listing_assignments(name):
    """Statements assigning ``name`` (``name=`` or ``name(...)=``) and all its uses."""
    code = _code_lines(listing_text())
    pat_assign = re.compile(rf"(^|[\s;,])\b{re.escape(name)}\s*(\([^=]*\))?\s*=(?!=)")
    pat_use = re.compile(rf"\b{re.escape(name)}\b")
    assigns = [ln.strip() for ln in code if pat_assign.search(ln)]
    uses = [ln.strip() for ln in code if pat_use.search(ln)]
    return dict(assignments=assigns, uses=uses)


def listing_lines(pattern, block=None):
    """Lines of the printed listing (with comments) matching a regular expression."""
    rx = re.compile(pattern)
    return [ln.strip() for ln in listing_text(block).split("\n") if rx.search(ln)]


def listing_clear_unknown():
    """Names in the final ``clear`` list that the listing never assigns (nor receives as output)."""
    text = listing_text("Г.3")
    m = re.search(r"\nclear h i k m n N Th(.*?)(?:\n\s*\n|$)", text, flags=re.S)
    names = ("h i k m n N Th" + m.group(1)).replace("...", " ").split()
    code = "\n".join(_code_lines(listing_text()))
    unknown = []
    for nm in names:
        if not re.search(rf"(^|[\s;,\[])\b{re.escape(nm)}\s*(\([^=]*\))?\s*=(?!=)", code, flags=re.M) \
                and not re.search(rf"\bfor\s+{re.escape(nm)}\s*=", code) \
                and not re.search(rf"\[[^\]]*\b{re.escape(nm)}\b[^\]]*\]\s*=", code):
            unknown.append(nm)
    return dict(names=names, unknown=unknown)


def listing_blank_line_in_brackets(block="Г.1"):
    """Variables whose ``[...]`` continuation contains a blank line (a row separator in MATLAB)."""
    out = []
    lines = listing_text(block).split("\n")
    open_name, depth = None, 0
    for ln in lines:
        code = ln.split("%", 1)[0]
        if depth == 0:
            m = re.match(r"\s*(\w+)\s*=\s*\[", code)
            if m and code.count("[") > code.count("]"):
                open_name, depth = m.group(1), code.count("[") - code.count("]")
            continue
        if not code.strip():
            out.append(open_name)
        depth += code.count("[") - code.count("]")
        if depth <= 0:
            open_name, depth = None, 0
    return sorted(set(out))


# =============================================================================================
# Results and references: arithmetic on the printed numbers
# =============================================================================================
def percent_check():
    """The Conclusion's 98 % for two groups against §3.1's 96 % (velocity) and 99 % (position)."""
    v, r = SECTION_3_1_PERCENT["two groups"]
    return dict(velocity=v, position=r, mean=(v + r) / 2.0, conclusion=CONCLUSION_PERCENT[2])


def measurement_noise_check():
    """σ implied by the listing's ``RP = 1e-4·E`` against GNSS accuracy (soyuz-facts §5, §7).

    Returns dict: ``sigma_listing`` (0.01 m and 0.01 m/s), the GNSS ranges and the factors
    by which the listing's σ is smaller.
    """
    s = float(np.sqrt(LISTING_RP))
    return dict(sigma_listing=s, gnss_r=GNSS_SIGMA_R_M, gnss_v=GNSS_SIGMA_V_MPS,
                factor_r=(GNSS_SIGMA_R_M[0] / s, GNSS_SIGMA_R_M[1] / s),
                factor_v=(GNSS_SIGMA_V_MPS[0] / s, GNSS_SIGMA_V_MPS[1] / s))


def citation_check():
    """Citations beyond the bibliography and mismatched numbers (§1.1, §1.4)."""
    return dict(entries=BIBLIOGRAPHY_ENTRIES, highest_cited=HIGHEST_CITATION,
                beyond=HIGHEST_CITATION - BIBLIOGRAPHY_ENTRIES,
                mismatched=[k for k, (c, l) in MISMATCHED_CITATIONS.items() if c != l])


def parameter_counts():
    """Counts of §4 item 1: Table rows, the (1.4.1) sum, the listing's vector, the groups."""
    instrument = [n for n in errors.PARAMETER_NAMES if errors.GROUP_OF[n] != "initial_velocity"]
    rows = sum(len(r[1]) for r in TABLE_1_5_1_PRINTED)
    return dict(table_rows=rows, sum_1_4_1=TEXT_SUM_1_4_1, listing=len(errors.PARAMETER_NAMES),
                listing_dp3s=len(errors.LISTING_DP_3S), listing_p2br=len(errors.LISTING_P2BR),
                instrument=len(instrument), initial_velocity=len(errors.PARAMETER_NAMES) - len(instrument),
                listing_blocks=len(errors.GROUPS),
                table_sets=len({errors.GROUP_OF[r[1][0]] for r in TABLE_1_5_1_PRINTED}))


# =============================================================================================
# Checks on the reference flight (they call influence, injection, kalman, scenarios)
# =============================================================================================
def _index(flight, t_s):
    from gspnav import correction
    return correction.correction_index(np.asarray(flight.t), t_s)


def _listing_update_indices(flight, tkor=LISTING_TKOR_S):
    """0-based samples of the listing's filter updates (16, 32, …, t ≤ Tkor)."""
    from gspnav import scenarios
    return scenarios.update_indices(len(flight.t), _index(flight, tkor))


def gload_integral(flight, t_s=LISTING_TKOR_S):
    """∫0^t |Ẇ|/g dt (g·s, listing g) along the flight (trapezoid)."""
    n = _index(flight, t_s)
    a = np.linalg.norm(np.asarray(flight.wdot)[: n + 1], axis=1) / units.G_LISTING_MPS2
    return float(np.sum(0.5 * (a[1:] + a[:-1])) * float(flight.dt))


def gradient_along_flight(flight, t_s=(0.0, 100.0, 200.0, LISTING_TKOR_S)):
    """The exact J2 gradient along the flight against G0 = λ·diag(−1, 2, −1), λ = 1.54e-6.

    Returns list of dict per time: ``t``, ``x_over_r``, ``off_xy`` (G[x,y]/λ), ``scale``
    ((GM/r³)/λ, the (R/r)³ of the text), ``max_dev`` (max |G/λ − diag(−1, 2, −1)|),
    ``max_dev_printed`` (against the printed (2.3.3)).
    """
    out = []
    for ts in t_s:
        n = 0 if ts <= flight.t[0] else _index(flight, ts)
        g = g0_versus_exact(np.asarray(flight.r[n]), site=flight.site, lam=TEXT_LAMBDA_PER_S2)
        out.append(dict(t=float(flight.t[n]), x_over_r=g["x_over_r"], off_xy=float(g["j2"][0, 1]),
                        scale=float(earth.GM_M3PS2 / g["r_m"] ** 3 / TEXT_LAMBDA_PER_S2),
                        max_dev=float(np.abs(g["j2"] - g["derived"]).max()),
                        max_dev_printed=float(np.abs(g["j2"] - g["printed"]).max())))
    return out


def gradient_series(flight, t_s):
    """:func:`gradient_along_flight` as arrays: dict of ``t``, ``x_over_r``, ``off_xy``, ``scale``,
    ``max_dev``, ``max_dev_printed``, each shape (M,)."""
    rows = gradient_along_flight(flight, t_s)
    return {k: np.array([r[k] for r in rows]) for k in rows[0]}

def normalized_h(flight, t_s):
    """Listing-normalized H (6, 30) at the listing's update sample nearest below ``t_s``.

    ``influence_functions(flight) · DP_3S·p2br`` (listing ``dRX_Th_3S`` …).  Returns (t, H).
    """
    from gspnav import influence
    H = influence.influence_functions(flight)
    idx = _listing_update_indices(flight)
    k = idx[np.searchsorted(np.asarray(flight.t)[idx], t_s + 1e-9) - 1]
    return float(flight.t[k]), H[k] * errors.LISTING_NORMALIZER_SI


def literal_drift_errors(flight, t_s=LISTING_TKOR_S):
    """Navigation error at ``t_s`` from Table 1.5.1's drifts read literally (deg/s) and as decided.

    Nonlinear injection with proper rotations (:func:`gspnav.injection.simulate_telemetry`,
    ``model="exact"``) and the linear H·p.  Returns dict per reading ``literal``/``decided``:
    ``dr_m``, ``dv_mps`` (norms, nonlinear), ``dr_lin_m``, ``dv_lin_mps`` (linear), and the
    platform angle ``angle_deg`` (rotation angle of the misorientation matrix at t_s).
    """
    from gspnav import influence, injection
    n = _index(flight, t_s)
    H = influence.influence_functions(flight)[n]
    lit, dec = table_drift_vectors()
    out = dict(t=float(flight.t[n]))
    for name, p in (("literal", lit), ("decided", dec)):
        r, v = injection.simulate_telemetry(flight, p, model="exact")
        A = injection.platform_matrix(flight, p, model="exact")[n]
        ang = float(np.degrees(np.arccos(np.clip((np.trace(A) - 1) / 2, -1, 1))))
        lin = H @ p
        out[name] = dict(dr_m=float(np.linalg.norm(r[n] - flight.r[n])),
                         dv_mps=float(np.linalg.norm(v[n] - flight.v[n])),
                         dr_lin_m=float(np.linalg.norm(lin[:3])), dv_lin_mps=float(np.linalg.norm(lin[3:])),
                         angle_deg=ang)
    return out


def _listing_filter(flight, names, normalizer, sign=1.0):
    """The listing's filter on z = sign·(ETM − TMS) for errors ``names`` injected at +3σ.

    Returns (p (30,), FilterResult) — :func:`gspnav.injection.simulate_telemetry`,
    :func:`gspnav.influence.influence_functions`, :func:`gspnav.kalman.run_filter` with
    H = influence functions × normalizer, P0 = E, R = 1e-4·E, the listing's ``P − KHP``.
    """
    from gspnav import influence, injection, kalman
    idx = _listing_update_indices(flight)
    p = np.zeros(errors.N_PARAMETERS)
    for nm in names:
        p[errors.INDEX[nm]] = errors.LISTING_3SIGMA[nm]
    r, v = injection.simulate_telemetry(flight, p)
    z = np.concatenate([flight.r - r, flight.v - v], axis=-1)[idx]       # ETM − TMS
    H = influence.influence_functions(flight)[idx]
    fr = kalman.run_filter(sign * z, H * normalizer, LISTING_RP * np.eye(6),
                           np.zeros(errors.N_PARAMETERS), np.eye(errors.N_PARAMETERS), form="listing")
    return p, fr


def normalization_experiment(flight, names=errors.GROUPS["initial_attitude"]["names"]):
    """The listing's filter on the listing's measurement, with four normalization/sign choices.

    Injects ``LISTING_3SIGMA`` for ``names`` (nonlinear injection), forms
    z = ETM − TMS (listing) at the listing's update samples, and runs the filter
    (:func:`!_listing_filter`) in four variants: normalizer 3σ (listing ``DP_3S``) or 1σ
    (text (1.3.10)), and z = ETM − TMS (listing) or TMS − ETM (text (1.3.3)).

    Returns dict: ``estimates`` {(norm, sign): final normalized estimates of ``names``},
    ``histories`` {(norm, sign): (M+1, k) estimates}, ``t_updates`` (M,), ``updates`` (M),
    ``x_shape``, ``K_shape`` of the filter output.
    """
    cols = [errors.INDEX[nm] for nm in names]
    est, hist, shapes = {}, {}, {}
    for norm_name, norm in (("3σ", errors.LISTING_NORMALIZER_SI), ("1σ", errors.LISTING_NORMALIZER_SI / 3.0)):
        for sign_name, s in (("ETM − TMS", 1.0), ("TMS − ETM", -1.0)):
            _, fr = _listing_filter(flight, names, norm, s)
            est[(norm_name, sign_name)] = fr.x[-1][cols]
            hist[(norm_name, sign_name)] = fr.x[:, cols]
            shapes = dict(x_shape=fr.x.shape, K_shape=fr.K.shape[-2:], updates=fr.x.shape[0] - 1)
    t_up = np.asarray(flight.t)[_listing_update_indices(flight)]
    return dict(estimates=est, histories=hist, t_updates=t_up, names=tuple(names), **shapes)


def del_experiment(flight):
    """Item 30 on the flight: the listing's filter and compensation for α0β0γ0 + δ.

    Runs the listing's filter (:func:`!_listing_filter`) with α0, β0, γ0, δ1..3 at +3σ and
    applies the listing's ``Del`` line (:func:`del_compensation`) to its de-normalized
    estimate ``Xp``.  Returns dict: ``estimate`` (normalized δ1..3), ``Xp`` (rad),
    ``injected`` (rad), ``Del_before``, ``Del_after``, ``p_after`` (the misalignments δ1, δ2,
    δ3 left in ``Del``, rad).
    """
    names = errors.GROUPS["initial_attitude"]["names"] + errors.GROUPS["accel_misalignment"]["names"]
    p, fr = _listing_filter(flight, names, errors.LISTING_NORMALIZER_SI)
    Xp = fr.x[-1] * errors.LISTING_NORMALIZER_SI
    before, after = del_compensation(p[3:6], Xp[3:6])
    left = np.array([after[0, 2], after[1, 0], after[1, 2]])          # Del(1,3), Del(2,1), Del(2,3)
    return dict(estimate=fr.x[-1][3:6], Xp=Xp[3:6], injected=p[3:6], Del_before=before,
                Del_after=after, p_after=left)


def residual_drift_angle(flight, t_s=LISTING_TKOR_S):
    """Platform misorientation accumulated by the listing's 3σ drifts at ``t_s`` (arcsec).

    The listing's correction removes only ``dABG`` from ``Al_t``; this is what stays.
    Returns dict: ``tau_only`` (ω_τ alone, (β, γ, α)-ordered rotation about x, y, z, arcsec),
    ``all_drifts`` (all five drift kinds), ``alpha0_listing`` (10″ for comparison).
    """
    from gspnav import injection
    n = _index(flight, t_s)
    out = dict(t=float(flight.t[n]), alpha0_listing=errors.LISTING_3SIGMA["alpha0"] / units.ARCSEC)
    drift_groups = ("drift_eps", "drift_h", "drift_nu", "drift_rho", "drift_tau")
    for name, groups in (("tau_only", ("drift_tau",)), ("all_drifts", drift_groups)):
        p = errors.LISTING_3SIGMA_VECTOR * errors.group_mask(*groups)
        A = injection.platform_matrix(flight, p)[n]
        th = np.array([A[2, 1] - A[1, 2], A[0, 2] - A[2, 0], A[1, 0] - A[0, 1]]) / 2.0
        out[name] = th / units.ARCSEC
    return out


def injection_vs_linear(flight, t_s=LISTING_TKOR_S):
    """Item 46: nonlinear injection against the influence-function sum H·p (Xzad) at ``t_s``.

    Returns dict: ``dr_m``, ``dv_mps`` (reference − telemetry, nonlinear), ``Hp_r``, ``Hp_v``
    (−H·p), and the relative differences of the norms.
    """
    from gspnav import influence, injection
    n = _index(flight, t_s)
    p = errors.LISTING_3SIGMA_VECTOR
    r, v = injection.simulate_telemetry(flight, p)
    H = influence.influence_functions(flight)[n]
    lin = -(H @ p)
    dr, dv = flight.r[n] - r[n], flight.v[n] - v[n]
    return dict(t=float(flight.t[n]), dr_m=dr, dv_mps=dv, Hp_r=lin[:3], Hp_v=lin[3:],
                rel_r=float(np.linalg.norm(dr - lin[:3]) / np.linalg.norm(dr)),
                rel_v=float(np.linalg.norm(dv - lin[3:]) / np.linalg.norm(dv)))


def g0_method_difference(flight, t_s=LISTING_TKOR_S):
    """Item 45: the thesis's constant-G0 influence functions against the full-gradient ones.

    Calls :func:`gspnav.influence.influence_functions_g0` (derived G0 and printed G0) and
    :func:`gspnav.influence.relative_difference` up to ``t_s``.  Returns dict of the maximum
    over the 30 columns of the position and velocity relative differences, and the worst
    column's name.
    """
    from gspnav import influence
    H = influence.influence_functions(flight)
    out = {}
    for kind in ("thesis", "printed"):
        d = influence.relative_difference(influence.influence_functions_g0(flight, kind), H,
                                          t_s=flight.t, t_max_s=t_s)
        k = int(np.argmax(d["position"]))
        out[kind] = dict(position=float(d["position"].max()), velocity=float(d["velocity"].max()),
                         worst=errors.PARAMETER_NAMES[k])
    return out


def misalignment_observability(flight, t_s=LISTING_TKOR_S):
    """Why only δ2 is estimated (§3.2): size of the normalized δ columns of H up to ``t_s``.

    δ1 → ΔWx = W_z and δ3 → ΔWy = W_z (listing ``DW_delta1``, ``DW_delta3``; derived
    Jacobian) scale with the cross-range apparent velocity W_z, which is ≈ 0 for an ascent
    in the launch plane; δ2 → ΔWy = W_x scales with the down-range one.

    Returns dict: name -> (max |H| position rows (m), max |H| velocity rows (m/s)) for the
    3σ-normalized columns δ1, δ2, δ3, ``W_max`` (max |W| per axis, m/s) from
    :func:`gspnav.influence.running_integrals`, and ``posterior_sigma`` (σ of the normalized
    δ after the listing's updates, prior 1; :func:`gspnav.kalman.covariance_sequence`).
    """
    from gspnav import influence
    n = _index(flight, t_s)
    Hn = influence.influence_functions(flight)[: n + 1] * errors.LISTING_NORMALIZER_SI
    out = {}
    for nm in ("delta1", "delta2", "delta3"):
        j = errors.INDEX[nm]
        out[nm] = (float(np.abs(Hn[:, :3, j]).max()), float(np.abs(Hn[:, 3:, j]).max()))
    out["W_max"] = np.abs(influence.running_integrals(flight)["W"][: n + 1]).max(axis=0)
    # posterior σ of the normalized state after the listing's 307 updates (all 30 estimated)
    from gspnav import kalman
    idx = _listing_update_indices(flight, t_s)
    cov = kalman.covariance_sequence(Hn[idx], LISTING_RP * np.eye(6), np.eye(errors.N_PARAMETERS),
                                     form="listing")
    sig = np.sqrt(np.clip(np.diagonal(cov.P[-1]), 0.0, None))
    out["posterior_sigma"] = {nm: float(sig[errors.INDEX[nm]]) for nm in ("delta1", "delta2", "delta3")}
    return out


# =============================================================================================
# The verdict register
# =============================================================================================
#: The groups of §4 (key, heading as in thesis-en.md §4), plus the items found here.
ITEM_GROUPS = (
    ("counts", "Counts and grouping"),
    ("table", "Table 1.5.1 versus the listing (3σ values and units)"),
    ("filter", "Kalman-filter formulation (§1.3, §2.4) versus the listing and the results"),
    ("accel", "Accelerometer errors (§1.5, §2.1 item 1, §2.2 item 1) versus the listing"),
    ("delta", "PA misalignment δ (§2.1 item 2, §2.2 item 2) versus the listing"),
    ("drift", "Platform orientation and drifts (§2.1 items 3–8, §2.2 items 3–8) versus the listing"),
    ("gravity", "Gravity and integration (§2.3, §2.4) versus the listing"),
    ("model", "Model description (§2.4 a–c) versus the listing"),
    ("results", "Results and Conclusion"),
    ("listing", "Listing: comments versus code, and extraction defects (see Г.4.4)"),
    ("names", "Naming and references"),
    ("found", "Found while writing the errata (items 64 ff.)"),
)

SYMPY = "SymPy identity"
NUMBERS = "numbers"
FLIGHT = "influence functions on the reference flight"
FILTER = "filter run on the reference flight"
LOGIC = "listing loop logic"
LTEXT = "listing text"
COUNTS = "counts"
NODATA = "none possible (data not published)"


def _it(n, group, title, text, listing, evidence, verdict, category, kind):
    return MappingProxyType(dict(n=n, group=group, title=title, text=text, listing=listing,
                                 evidence=evidence, verdict=verdict, category=category, kind=kind))


#: One verdict per item: ``n`` (§4 number; 64 ff. found here), ``group`` (key of
#: :data:`ITEM_GROUPS`), ``title``, what the ``text`` says, what the ``listing`` says, what the
#: derivation and the numbers say (``evidence``), the ``verdict``, its ``category`` (one of
#: :data:`CATEGORIES`) and the evidence ``kind``.
ITEMS = (
    # ------------------------------------------------------------------ counts
    _it(1, "counts", "number of errors",
        "Table 1.5.1: 27; (1.4.1): sum to 35; ch. 2 conclusions: 'thirty instrument errors'",
        "30 components (Xzad, DP_3S, p2br) = 27 instrument errors + 3 dV0",
        "27 instrument parameters in 9 sets of 3, plus 3 initial-velocity errors = 30",
        "30 is the size of the estimated vector, 27 of them instrument errors; the 35 of (1.4.1) "
        "matches nothing, and dV0 is not an instrument error", TEXT_WRONG, COUNTS),
    _it(2, "counts", "'three groups' listed as four; no ETM errors",
        "§1.5: 'three groups' then four bullets; launch-point and velocity IC errors; title "
        "promises ETM errors", "only dV0 (no initial position error); ETM noise not simulated",
        "four items are listed; no ETM error model anywhere in §1.5",
        "the count is wrong and §1.5 describes no ETM errors; the workbook models dV0 only, as the listing",
        TEXT_WRONG, COUNTS),
    _it(3, "counts", "group counts 1/2/5/10 vs 1/2/5/'all'",
        "Conclusion: 1, 2, 5, 10 groups; §3.1: 1, 2, 5 and 'all' (8 groups enumerated)",
        "Xzad has 10 three-component blocks (ρ and τ separate, plus dV0)",
        "10 blocks in the listing, 9 sets in Table 1.5.1, 8 headings in §3.1 item 4",
        "'10 groups' counts the listing's blocks, '8' the thesis's headings: the same experiment; "
        "the 'five groups' are six listing blocks", TEXT_WRONG, COUNTS),
    # ------------------------------------------------------------------ table
    _it(4, "table", "ρ (scale factor)", "2·10⁻⁴", "dro = 3e-5 (0.003 %)",
        "the listing value is what was simulated; Table/listing = 6.7",
        "Table 1.5.1 does not describe the simulated errors; both kept as presets (TABLE_3SIGMA, LISTING_3SIGMA)",
        TABLE_WRONG, NUMBERS),
    _it(5, "table", "τ (bias)", "2·10⁻³ m/s²",
        "dtau = 3e-5 m/s² commented '0,003 % of g'; DP_3S 0.000304 %g, DP_3S_zad 0.000306 %g",
        "0.003 % g = 2.94e-4 m/s² (10× the code); 3e-5 m/s² = 0.000306 %g (= DP_3S_zad); DP_3S "
        "gives a normalized injected τ of 1.0054, not 1",
        "the listing's comment is wrong by 10× and its normalizer DP_3S is 0.54 % off the injected "
        "value; the table value is not the simulated one", LISTING_WRONG, NUMBERS),
    _it(6, "table", "δ (misalignment)", "20″", "dD = 10″", "Table/listing = 2",
        "the table does not describe the simulation", TABLE_WRONG, NUMBERS),
    _it(7, "table", "α0, β0, γ0", "24″, 24″, 120″", "dABG = 10″, 10″, 102″ (1.7′)",
        "Table/listing = 2.4, 2.4, 1.18", "the table does not describe the simulation",
        TABLE_WRONG, NUMBERS),
    _it(8, "table", "ω_τ unit °/s", "0.15 °/сек", "dOMtau = 0.055 ″/s",
        "read literally ω_τ alone turns the platform by 44° in 295.5 s (all the table's drifts: more "
        "than 100°) and the position error at Tkor is hundreds of km; read as ″/s (= deg/h) it is "
        "44″, a realistic 0.15 °/h, and the error is ~100 m",
        "the degree sign is a misprint for ″ (the decision of gspnav.errors); the value still differs "
        "from the listing (2.7×)", TABLE_WRONG, FLIGHT),
    _it(9, "table", "ω_ε", "0.05 °/сек", "0.03 ″/s per g",
        "unit misprint as item 8, 'per g' missing; 1.67× the listing",
        "table wrong (unit and per g); value differs from the simulated one", TABLE_WRONG, NUMBERS),
    _it(10, "table", "ω_ρ, ω_h", "0.05 °/сек", "0.05 ″/s per g",
        "same number as the listing: only the unit (° for ″, per g missing) differs",
        "table wrong in the unit only — this is the strongest evidence for reading ° as ″",
        TABLE_WRONG, NUMBERS),
    _it(11, "table", "ω_ν", "0.01 ″/сек (″ here, ° in rows 13-24)", "0.03 ″/s per g² (OMnu)",
        "per g² missing; the table's own rows mix ° and ″; 1/3 of the listing",
        "table wrong (unit); ν/v naming is typography", TABLE_WRONG, NUMBERS),
    _it(12, "table", "order of the parameters; δ naming",
        "ρ, τ, δ, α0β0γ0, ω_τ, ω_ε, ω_ρ, ω_h, ω_v; δx δy δz; §3.2 'along X/Y/Z'",
        "α0β0γ0, δ, ω_ε, ω_h, ω_ν, ω_ρ, ω_τ, ρ, τ, V0; δ1 δ2 δ3",
        "no computation depends on the order; the workbook uses the listing's (PARAMETER_NAMES)",
        "a presentation difference, no error", CONVENTION, COUNTS),
    _it(13, "table", "value of g", "§2.2 item 8: g = 9.8065", "g = 9.81518 (Г.1, Г.3)",
        "standard gravity is 9.80665: 9.8065 is it with a digit lost; 9.81518 is 0.087 % above it and "
        "is not the J2 gravitation at the launch point either (9.8232)",
        "9.8065 is a typo; 9.81518 is the listing's unit constant for 'per g' (its origin cannot be "
        "recovered; the workbook keeps it only for the listing's units)", TYPOGRAPHY, NUMBERS),
    # ------------------------------------------------------------------ filter
    _it(14, "filter", "1σ versus 3σ normalization",
        "(1.3.10) and §2.4 c): divide by σ, 'unit RMS vector'",
        "dRX_Th_3S = dR_X.*DP_3S ('Нормирование … на 3 СКО')",
        "with the listing's 3σ normalization the estimates of α0, β0, γ0 settle at −1 (§3.2); by "
        "(1.3.10) they would settle at −3. With 3σ normalization P0 = E is a prior σ equal to the 3σ "
        "value (3× too wide)", "the text is wrong: the figures come from 3σ normalization",
        TEXT_WRONG, FILTER),
    _it(15, "filter", "sign of the measurement",
        "(1.3.3), §2.4 c): Z = TMS − ETM (yet called 'ETM − TMS')",
        "dRV = RV − RVp (ETM − TMS)",
        "z = reference − telemetry ≈ −H p: with the listing's +H the estimate converges to −1; with "
        "Z = TMS − ETM it converges to +1",
        "the text's formulas are wrong for what was simulated; the listing's sign explains the '−1' "
        "of Figs. 3.13, 3.16, 3.19", TEXT_WRONG, FILTER),
    _it(16, "filter", "measurement noise ε and R",
        "(1.3.5) ε with minus signs, §2.4 a) without; 'vector of ETM measurements'; R0 = "
        "diag(σ²_Δr, σ²_ΔV); ε not simulated", "RP = 1e-4·E (a commented variant 1e-3)",
        "R = 1e-4·E is σ = 1 cm and 1 cm/s on noise-free data: a tuning constant, not M(εεᵀ)",
        "the text is inconsistent with itself and with the listing; R is a tuning parameter (see item 65)",
        TEXT_WRONG, NUMBERS),
    _it(17, "filter", "(1.3.4) summation index", "Σ_j of a summand indexed by i", "—",
        "typographic", "typo: Σ_i", TYPOGRAPHY, COUNTS),
    _it(18, "filter", "k = 0 … N with X̂_{k−1}, P_{k−1}", "(1.3.6)-(1.3.9): k = 0, 1, …, N",
        "j = 2 … with X_oc(:,1), P(:,:,1) as the prior", "the recursion starts at k = 1 "
        "(first update j = 2, at 0.96 s)", "text wrong (index range)", TEXT_WRONG, LOGIC),
    _it(19, "filter", "dimensions in §2.4 c)", "X̂ and Z 6 × 308; K 6 × 30",
        "X_oc(:,j) 30 × 308; K(:,:,j) = P H'(…)⁻¹ is 30 × 6",
        "the loop makes 307 updates + the initial column = 308 columns; K from the filter is 30 × 6",
        "text wrong (X̂ is 30 × 308, K 30 × 6); 308 itself is right", TEXT_WRONG, LOGIC),
    _it(20, "filter", "what H is",
        "§2.4 c): 'ETM data multiplied by a unit error'; §1.3: influence functions 'obtained in "
        "previous sections'", "H(:,:,j) = 3σ-normalized influence functions at sample N",
        "the printed H of §2.4 is reproduced in structure by our normalized influence functions "
        "(α0 has no z component; V_z0 column = 0.02·sin(√λt)/√λ at t ≈ 294.8 s)",
        "text wrong: H is the normalized influence-function matrix (derived in §2.1-2.3, after §1.3)",
        TEXT_WRONG, FLIGHT),
    _it(21, "filter", "dynamic model (2.4.1), (2.4.5); F",
        "x_{k+1} = A x_k + F ω_k, z_{k+1} = H x_k; F a 6×1 vector, a 'matrix', printed 6 × 30",
        "no A, no F (F only in the final clear); static-parameter filter",
        "the filter estimates a constant vector (no transition); the printed F has z components of "
        "121 m and 1.5 m/s in column α0, whose integrand has no z component (SymPy; the printed H "
        "has 0.0000 there), so F is not an influence-function matrix; its meaning cannot be recovered", "text wrong (model not used); the printed F is unresolvable",
        TEXT_WRONG, SYMPY),
    _it(22, "filter", "numerical A without λ", "A's lower-left block [[−1,0,0],[0,2,0],[2,2,−1]]",
        "not used", "the printed block equals G0/λ exactly; with λ = 1.54e-6 it would print as zeros "
        "at the 4 decimals of F and H", "text wrong (λ dropped; and the third row of item 41)",
        TEXT_WRONG, NUMBERS),
    # ------------------------------------------------------------------ accel
    _it(23, "accel", "ρ defined as a ratio; integration limits",
        "§1.5: ρ = C_H/(C_H + Δ) ≈ 1; (1.5.1) ∫_t^{t+Δt}, (2.1.1) ∫_{t−T}^t",
        "dro is a small relative error, Ẇ(1+dro)",
        "C_H/(C_H+Δ) = 1 − Δ/C_H + …: the small error is ρ − 1, not ρ; the limits are two names of "
        "one polling interval", "text wrong in §1.5 (ρ is the relative error); limits are notation",
        TEXT_WRONG, SYMPY),
    _it(24, "accel", "ρП in the sensor model (2.1.1)", "(2.1.1) divides by C_H(1+ρП)",
        "Ẇ.*(1+dro): the actual error acts", "with ρП in (2.1.1) the compensation (2.1.2) cancels the "
        "scale factor exactly (output error τ terms only); with ρФ, τФ the first-order error is "
        "ΔρП·ΔW − ΔτП·Δt, i.e. (2.1.7)", "text wrong: (2.1.1) must contain ρФ, τФ", TEXT_WRONG, SYMPY),
    _it(25, "accel", "W_ВЫХ vs ΔW_ВЫХ; (2.1.6) left side", "(2.1.2) W_ВЫХ, (2.1.4) ΔW_ВЫХ; (2.1.6) ΔẆ_вых",
        "—", "(2.1.5) is an exact expansion (SymPy); the right side of (2.1.6) is the full rate, so "
        "its left side is Ẇ_вых", "typos", TYPOGRAPHY, SYMPY),
    _it(26, "accel", "sign of the bias influence", "M_τ = −E with Δτ = τП − τФ; §2.2 '−∫Δτ'",
        "DW_tauX = +t·0.01g; +dtau injected", "the text's −E follows from its own definition "
        "(passport − actual); the listing's parameter is the additive bias (actual − passport) = −ΔτП",
        "both right for their definitions; the sign flips the estimates (the workbook uses the "
        "listing's)", CONVENTION, SYMPY),
    # ------------------------------------------------------------------ delta
    _it(27, "delta", "(2.1.9) element (3,1)", "M(3,1) = −δ3", "Del has no (3,1) term",
        "the first-order inverse of (2.1.8) has −δ1 at (3,1); (2.1.12) follows from −δ1, not from "
        "the printed −δ3", "text wrong: M(3,1) = −δ1", TEXT_WRONG, SYMPY),
    _it(28, "delta", "(2.1.10) ΔM; '(1.3.11)'", "ΔM with 1 on the diagonal and −Δδ3 at (3,1); cites (1.3.11)",
        "—", "M(δ+Δδ) − M(δ) has a zero diagonal and −Δδ1 at (3,1); no (1.3.11) exists",
        "text wrong (ΔM; the reference is (2.1.9))", TEXT_WRONG, SYMPY),
    _it(29, "delta", "δ influence functions three ways",
        "(2.1.12): δ1→ΔẆz = −Ẇx, δ2→ΔẆy = Ẇx, δ3→ΔẆy = −Ẇz; §2.2: δ1→ΔWx = ∫Ẇx, δ3 = δ2",
        "Del = [1 0 δ1; δ2 1 δ3; 0 0 1]: δ1→ΔWx = Wz, δ2→ΔWy = Wx, δ3→ΔWy = Wz",
        "the derived Jacobian of the listing's model equals the listing's DW_delta* (SymPy); (2.1.12) "
        "is right for the text's geometry (2.1.8); §2.2 item 2 matches neither",
        "§2.2 item 2 is wrong; (2.1.12) and the listing describe two different axis geometries — "
        "Fig. 2.1.1 is not available to decide which is the instrument's; the simulation used Del",
        TEXT_WRONG, SYMPY),
    _it(30, "delta", "sign slip in the δ compensation",
        "—", "Del = Del + [0, 0, −Xp(4); Xp(5), 0, Xp(6); 0, 0, 0]",
        "every other estimate is added; with Xp ≈ −dD, Del(1,3) becomes 2·dD(1) instead of 0 (on the "
        "planar reference flight δ1 is not estimated at all, item 74, so there the slip is harmless)",
        "listing wrong: +Xp(4)", LISTING_WRONG, NUMBERS),
    # ------------------------------------------------------------------ drift
    _it(31, "drift", "(2.1.16): Δ missing; ε(·) undefined", "BΔẆП = [E + ε(θ)]ẆП ≈ ẆП",
        "Al_t = Al0·ΠAl_tn", "(α)(β)(γ) = (2.1.13) to first order (SymPy); B − E is the skew matrix "
        "of (β, γ, α), so ε(θ) = [θ]× and BΔẆП = ΔẆП + O(2)", "typos; (2.1.13) itself is right",
        TYPOGRAPHY, SYMPY),
    _it(32, "drift", "(2.1.17) ΔB0 and ΔB_ω; (2.1.18) skipped",
        "ΔB0 written with Δα (not Δα0); ΔB_ω integrates α̇ (not Δα̇)", "Al0 with dABG; Al_tn with the drift errors",
        "skew(θ0 + ∫Δω) = skew(θ0) + skew(∫Δω) (linear), which is what is meant",
        "notation errors; the numbering skips (2.1.18)", TYPOGRAPHY, SYMPY),
    _it(33, "drift", "ω_τ: factor (t − t0)", "(2.1.20) has it; §2.2 item 4 omits it",
        "DW_OMtau = ±(W·t − S)", "(2.1.20) = derived Jacobian (SymPy); §2.2 item 4 ≠; the listing's "
        "closed form is an antiderivative of (t − t0)·[Ẇ]× (SymPy)", "text wrong in §2.2 item 4",
        TEXT_WRONG, SYMPY),
    _it(34, "drift", "ω_ε, (2.1.21) first formula", "subscripts τ; (2.3)-entry ω_y; ω_εy with Ẇy",
        "om_x…+dOMeps(1)·a_z, om_y…+dOMeps(2)·a_z, om_z…+dOMeps(3)·a_x",
        "first formula ≠ derived Jacobian; second formula, §2.2 item 5 and listing = derived",
        "text wrong in the first formula of (2.1.21)", TEXT_WRONG, SYMPY),
    _it(35, "drift", "ω_ρ, (2.1.22)", "(1,2) −∫ω_ρz Ẇx vs (2,1) ∫ω_ρz Ẇz; second formula labelled ΔB_ωε",
        "om_z = dOMro(3)·a_z …", "first formula ≠ derived; second formula = derived",
        "text wrong (first formula; label)", TEXT_WRONG, SYMPY),
    _it(36, "drift", "ω_h, (2.1.23)", "(1,2) −∫ω_hz Ẇy vs (2,1) ∫ω_hz Ẇz",
        "om_z …+dOMh(3)·a_y", "first formula ≠ derived; second formula = derived",
        "text wrong (first formula)", TEXT_WRONG, SYMPY),
    _it(37, "drift", "ω_ν scaling", "(2.1.24) 1/g; §2.2 item 8: L contains a/g² and is multiplied by a/g² again",
        "m5 = m1/g², dOMnu … d2r/g²", "a g²-drift needs 1/g²; the double factor would make the ω_νz "
        "functions 5·10⁻⁸ times too small", "text wrong (both places)", TEXT_WRONG, NUMBERS),
    _it(38, "drift", "ω_ν z-coupling", "(2.1.24): ω_vz with ẆxẆz; §2.2 item 8: ẆyẆz",
        "om_z …+dOMnu(3)·a_y·a_z; DW_OMnuZ from B2(:,2) = ∫ẆyẆz",
        "(2.1.24) ≠ derived Jacobian of the simulated model; §2.2 item 8 = derived",
        "text wrong in (2.1.24)", TEXT_WRONG, SYMPY),
    _it(39, "drift", "'not dependent on g-load' in items 5-8", "copied from item 4", "—",
        "—", "copy-paste slip", TYPOGRAPHY, COUNTS),
    # ------------------------------------------------------------------ gravity
    _it(40, "gravity", "r_q = r_см + g", "(2.3.2), (2.4.3): radius vector plus gravity vector", "—",
        "length and acceleration are different dimensions (SymPy units)",
        "typo for r_ст + r; «см»/«cm» for «ст»", TYPOGRAPHY, SYMPY),
    _it(41, "gravity", "G0 third row (2, 2, −1)", "(2.3.3), (2.4.4): λ·[[−1,0,0],[0,2,0],[2,2,−1]]",
        "not used (full grav311 gradient numerically)",
        "the stated assumptions give λ·diag(−1, 2, −1) (SymPy); the exact central and J2 gradients at "
        "the launch point are symmetric with third row ≈ (0, 0, −1)·λ; the printed matrix is not symmetric",
        "text wrong: G0 = λ·diag(−1, 2, −1)", TEXT_WRONG, SYMPY),
    _it(42, "gravity", "(2.3.6) kernels", "integrals from 0; (t − t0) inside; unclosed bracket",
        "—", "the printed kernels differ from Φ12(t−τ), Φ22(t−τ) unless τ = t0 (SymPy)",
        "text wrong (the kernels must use t − τ and t0)", TEXT_WRONG, SYMPY),
    _it(43, "gravity", "(2.3.7) exponent; 'r_V0, r_V0'", "V_Ẇ = E + 0.5(t − τ)³G0",
        "—", "Φ22 = E + ½u²G0 (first order in G0, SymPy); E + ½u³G0 − Φ22 ≠ 0",
        "typos (exponent 2; r_r0)", TYPOGRAPHY, SYMPY),
    _it(44, "gravity", "(2.4.2) dots missing", "Δr = ΔV, ΔV = ΔW + G Δr", "—",
        "(2.3.1) with the dots is the Jacobian [[0, E], [G, 0]] (SymPy, gspnav.derivation)",
        "typo", TYPOGRAPHY, SYMPY),
    _it(45, "gravity", "which integrals are used", "(2.3.11), (2.3.12): ∫M + G0∭M, ∬M + G0·(4-fold)M",
        "DW/DR closed forms + numerical ∫(grav311(RV+dr) − grav311(RV)) once and twice",
        "both are first-order solutions of (2.3.1); the listing's uses the full gradient along the "
        "flight, the text's a constant G0; on the reference flight up to Tkor they differ by < 1 % "
        "with the corrected G0 and by up to 13 % with the printed one (whole flight, velocity: 8 % "
        "and 43 %)",
        "no error — two valid methods, the listing's the more accurate", CONVENTION, FLIGHT),
    # ------------------------------------------------------------------ model
    _it(46, "model", "how the TMS data are formed", "§2.4 a): influence functions added to the ETM data",
        "navigation re-integrated with the corrupted Ẇ (dDWp = Al_t·Del·dDWp_); influence sum only a check",
        "the nonlinear injection and H·p agree to first order on the flight (cell); the filter's z is "
        "the nonlinear difference", "text wrong: it describes the check, not the simulation",
        TEXT_WRONG, FLIGHT),
    _it(47, "model", "input data: telemetry or 'КД'", "§2.4 a): telemetry of a Soyuz-2 launch",
        "PrW = 0 selects dDWf ('КД'), not Wf ('СТИ')",
        "neither input is published; which one produced the figures cannot be checked",
        "unresolvable: the listing as printed uses the 'КД' branch", UNRESOLVABLE, NODATA),
    _it(48, "model", "'the first correction'", "§3.1: 'the first correction at ≈295 s'",
        "one correction (PrKOR flag)", "replaying the loop: exactly one correction, at t = 295.5 s",
        "wording: there is only one correction", TEXT_WRONG, LOGIC),
    _it(49, "model", "refinement of 'passport parameters'",
        "§2.4 c): passport parameters (Table 1.5.1) refined",
        "Xp added to the simulated error parameters; Xp(28:30) unused",
        "the compensated values are the listing's Xzad, not Table 1.5.1; dV0 has no meaning after "
        "the reset, so not using Xp(28:30) is right", "text wrong (description)", TEXT_WRONG, LTEXT),
    # ------------------------------------------------------------------ results
    _it(50, "results", "two groups: 96/99 % vs 98 %", "§3.1: 96 % (velocity), 99 % (position); Conclusion 98 %",
        "—", "(96 + 99)/2 = 97.5 ≈ 98: the Conclusion's number is probably the mean",
        "unresolvable without the figures' data (not published)", UNRESOLVABLE, NUMBERS),
    _it(51, "results", "largest case: 'no better' vs 80 %",
        "§3.1 item 4: estimation no better (Fig. 3.7) than correction alone; Conclusion: 80 % and "
        "'considerably lower'", "—", "the two statements contradict each other; the thesis's numbers "
        "cannot be recomputed (its data are not published) — the workbook's own experiment is in the "
        "Kalman chapter", "text wrong (the Conclusion contradicts §3.1)", TEXT_WRONG, NODATA),
    _it(52, "results", "reference of the percentages; the Conclusion's '100 %'",
        "no curve, time or norm stated; Conclusion: 'increase the accuracy by 100 %' for one group",
        "—", "§3.1 supports '100 %' only qualitatively (brought to satellite accuracy); here the "
        "attitude experiment removes 99.99 % of the end-of-flight position error (both variants)",
        "unresolvable as printed; '100 %' read as 'practically all of the error'", UNRESOLVABLE, FLIGHT),
    # ------------------------------------------------------------------ listing
    _it(53, "listing", "L11(i,4), L11(i,5) comments", "—", "commented B2(dDWx*dDWz), code uses B3(:,4), B3(:,5) from B2(:,2)",
        "B2(:,2) = ∫ẆyẆz (listing text; derivation B3_4, B3_5)", "listing comment wrong (code right)",
        LISTING_WRONG, LTEXT),
    _it(54, "listing", "DW_VX0 block comments", "—", "headed 'OMnu', lines commented DWxyz_OMnuX…",
        "the code is DW = 1, DR = t (initial velocity)", "listing comment wrong (copy-paste)",
        LISTING_WRONG, LTEXT),
    _it(55, "listing", "phi = Tst(1) % attitude", "—", "'attitude'", "φ enters Sm = a/√(1 − e² sin²φ): latitude",
        "listing comment wrong", LISTING_WRONG, LTEXT),
    _it(56, "listing", "Z '% state vector'", "—", "Z = dRV(:,2:end)'", "Z is the measurement; the state is X_oc",
        "listing comment wrong", LISTING_WRONG, LTEXT),
    _it(57, "listing", "(1+drow)", "—", "loop: (1+drow); first step (1+dro')",
        "drow is used once and assigned nowhere (listing text)", "extraction damage (dro' meant)",
        TYPOGRAPHY, LTEXT),
    _it(58, "listing", "lost colons g_(i,)", "—", "three statements with (i,)",
        "found by pattern in the printed listing", "extraction damage (syntax errors as printed)",
        TYPOGRAPHY, LTEXT),
    _it(59, "listing", "unmatched end in Г.2", "—", "end end before the dR lines",
        "Г.2 has 2 openers and 4 end statements", "extraction damage", TYPOGRAPHY, LTEXT),
    _it(60, "listing", "clear lists", "—", "g_i, R_dr, dr_dt; A10 A1_t A1_tn; names never created",
        "the final clear names variables the listing never assigns (listing text)",
        "extraction damage and an excerpt of a larger script", TYPOGRAPHY, LTEXT),
    _it(61, "listing", "uncommented H(:,:,1); blank line in DRX_FV", "—", "as printed",
        "a blank line inside DRX_FV's brackets (listing text); the stray line overwrites H(:,:,1), which is not used after the initialisation",
        "extraction damage", TYPOGRAPHY, LTEXT),
    # ------------------------------------------------------------------ names
    _it(62, "names", "KEAF 45-018 vs 45-020A", "Introduction 45-018; §1.1 and [20] 45-020A", "—",
        "ref. [20] is the mathematical model of 45-020A", "unresolvable (two designations of one "
        "device or two devices)", UNRESOLVABLE, NODATA),
    _it(63, "names", "citation numbers", "§1.4 cites [24]; four §1.1 numbers shifted", "—",
        "23 entries; four citations point 1-2 entries too far", "text wrong (citations)",
        TEXT_WRONG, COUNTS),
    # ------------------------------------------------------------------ found here
    _it(64, "found", "compensation leaves the accumulated drift angle",
        "§2.4 c): errors refined, accuracy restored", "Al_t(:,:,n) + skew(dABG): only the initial "
        "attitude is removed; drift rates are compensated from Tkor on",
        "the drift angle accumulated by Tkor stays in Al_t: ω_τ alone 16″ per axis, all listing drifts "
        "40-65″ on the reference flight — more than the α0 = 10″ that is removed",
        "listing wrong (incomplete compensation)", LISTING_WRONG, FLIGHT),
    _it(65, "found", "R = 1e-4·E is not a GNSS noise", "§2.4 c): R_k = E·10⁻⁴ 'correlation matrix of the noise'",
        "RP = eye(6)·1e-4", "σ = 1 cm, 1 cm/s: 250-500× (position) and 10-20× (velocity) below the GNSS "
        "accuracy of soyuz-facts §5/§7", "listing/text: a tuning value that only works on noise-free "
        "data; with real GNSS the filter is over-confident", LISTING_WRONG, NUMBERS),
    _it(66, "found", "the §2.3 assumptions do not give a constant G0",
        "x/r < 0.1, y/r ≈ 1 ⇒ G_r = G0", "—",
        "x/r < 0.1 leaves 3xy/r² up to 0.30 (not 0), and (R/r)³ = 0.93 at 157 km; on the flight the "
        "exact gradient departs from G0 by tens of per cent by 295 s",
        "text wrong: the approximation is not justified by the stated bounds", TEXT_WRONG, FLIGHT),
    _it(67, "found", "(2.1.6) drops a first-order term", "'keeping the first-order terms'",
        "—", "τП·Δt·Δρ is first order in Δρ and is dropped; relative to Ẇ·Δρ it is τП/Ẇ, 2·10⁻⁴ for "
        "the table's 2·10⁻³ m/s² bias at 1 g",
        "imprecise wording, numerically negligible", TEXT_WRONG, SYMPY),
    _it(68, "found", "dead code: X_oc2, T1, DW", "—",
        "X_oc2 filled only if a filter time equals Tkor; T1, DW computed, never used",
        "no update time (multiples of 0.96 s) equals 295.5 s: X_oc2 is never filled",
        "listing wrong (harmless dead code)", LISTING_WRONG, LOGIC),
    _it(69, "found", "(2.1.14) ω_zH lacks (t); subscript H unexplained", "as printed", "—", "—",
        "typography", TYPOGRAPHY, COUNTS),
    _it(70, "found", "§2.2 item 1: no dτ, no unit scaling", "∫Ẇx·Δρx − ∫Δτx", "DW_roX ·0.01, DW_tauX ·0.01g",
        "—", "typography", TYPOGRAPHY, COUNTS),
    _it(71, "found", "§2.2 item 4 subscripts ω_τx → ω_τ_y", "as printed", "—", "—", "typography",
        TYPOGRAPHY, COUNTS),
    _it(72, "found", "СВНУ undefined; sentence repeated in §1.4", "as printed", "—", "—", "typography",
        TYPOGRAPHY, COUNTS),
    _it(73, "found", "ЗСКО / 'на г' in the listing's comments", "—", "Cyrillic З for 3, г for g",
        "—", "extraction/typography", TYPOGRAPHY, LTEXT),
    _it(74, "found", "why δ1, δ3 are 'not fully estimated' (§3.2)",
        "§3.2: 'may be related to the mathematical model of the error or to the filter'",
        "DW_delta1 = [Wz, 0, 0], DW_delta3 = [0, Wz, 0]",
        "both columns scale with the cross-range apparent velocity W_z, ≈ 0 in an in-plane ascent "
        "(on the reference flight they are ~10⁴ times smaller than δ2's, and after the 307 updates "
        "their normalized σ is still ≈ 1, δ2's 0.008); δ1's x-column also equals γ0's", "text's explanation incomplete: δ1, δ3 are unobservable on a planar "
        "trajectory by construction (this also makes the sign slip of item 30 harmless there)",
        TEXT_WRONG, FLIGHT),
)
_BY_N = {it["n"]: it for it in ITEMS}


def item(n):
    """The verdict of item ``n``."""
    if n not in _BY_N:
        raise ValueError(f"n: no item {n!r}; items are {min(_BY_N)}..{max(_BY_N)}")
    return _BY_N[n]


def items(group=None):
    """Items of one group (a key of :data:`ITEM_GROUPS`), or all."""
    keys = [k for k, _ in ITEM_GROUPS]
    if group is not None and group not in keys:
        raise ValueError(f"group: must be one of {keys}, got {group!r}")
    return [it for it in ITEMS if group is None or it["group"] == group]


def category_counts():
    """``{category: number of items}`` over :data:`ITEMS`, in the order of :data:`CATEGORIES`."""
    return {c: sum(1 for it in ITEMS if it["category"] == c) for c in CATEGORIES}


def _md_cell(s):
    return str(s).replace("|", "\\|").replace("\n", " ")


def markdown_table(headers, rows):
    """A Markdown table (str) from headers and rows of cells."""
    out = ["| " + " | ".join(_md_cell(h) for h in headers) + " |",
           "|" + "|".join("---" for _ in headers) + "|"]
    out += ["| " + " | ".join(_md_cell(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def html_table(headers, rows):
    """An HTML table (str) from headers and rows of cells (cells are escaped)."""
    import html
    esc = lambda c: html.escape(str(c)).replace("\n", " ")  # noqa: E731
    head = "".join(f"<th>{esc(h)}</th>" for h in headers)
    body = "".join("<tr>" + "".join(f"<td>{esc(c)}</td>" for c in r) + "</tr>" for r in rows)
    return f'<table class="errata-table"><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>'


class Table:
    """A table that shows as HTML (the book), Markdown (Jupyter) and plain text (nbval compares it).

    Parameters
    ----------
    headers : sequence of str
    rows : sequence of sequences (one cell per header)
    """

    def __init__(self, headers, rows):
        self.headers = tuple(str(h) for h in headers)
        self.rows = [tuple(str(c) for c in r) for r in rows]
        bad = [i for i, r in enumerate(self.rows) if len(r) != len(self.headers)]
        if bad:
            raise ValueError(f"rows: rows {bad} do not have {len(self.headers)} cells")

    def _repr_html_(self):
        return html_table(self.headers, self.rows)

    def _repr_markdown_(self):
        return markdown_table(self.headers, self.rows)

    def __repr__(self):
        return "\n".join(" | ".join(r) for r in [self.headers] + self.rows)


def verdict_table(group):
    """The verdict table of one group as a :class:`Table`."""
    rows = [(it["n"], it["title"], it["text"], it["listing"], it["evidence"], it["verdict"], it["category"])
            for it in items(group)]
    return Table(("#", "item", "text says", "listing says", "derivation / numbers say", "verdict",
                  "category"), rows)


def summary_table():
    """The summary as a :class:`Table`: item, group, verdict category, evidence kind."""
    heads = dict(ITEM_GROUPS)
    return Table(("#", "item", "group", "category", "evidence"),
                 [(it["n"], it["title"], heads[it["group"]].split(" (")[0], it["category"], it["kind"])
                  for it in ITEMS])


def verdict_markdown(group):
    """The verdict table of one group: item, text, listing, derivation/numbers, verdict, category."""
    rows = [(it["n"], it["title"], it["text"], it["listing"], it["evidence"], it["verdict"], it["category"])
            for it in items(group)]
    return markdown_table(("#", "item", "text says", "listing says", "derivation / numbers say",
                           "verdict", "category"), rows)


def summary_markdown():
    """The summary table: item, group, verdict category, evidence kind."""
    heads = dict(ITEM_GROUPS)
    rows = [(it["n"], it["title"], heads[it["group"]].split(" (")[0], it["category"], it["kind"])
            for it in ITEMS]
    return markdown_table(("#", "item", "group", "category", "evidence"), rows)


#: Appendix Г as printed (code blocks of thesis-en.md; the translator rejoined broken lines and
#: appended English translations in parentheses to the Russian comments; the code is verbatim,
#: including the extraction damage listed in §Г.4.4).
LISTING_BLOCKS = MappingProxyType({
    "Г.1": r"""%% Формирование функций влияния W (Formation of the influence functions W)
% Константы (Constants)
dt=0.06;
g=9.81518;
T0=(0:16*0.06:15.36)';
T1=0:0.06:15.36;
m1=1/3600*pi/180;
%m1=1;
m2=m1/g;
%m2=1;
m3=0.01;
%m3=1;
m4=m3*g;
%m4=1;
m5=m1/g^2;
%m5=1;
PrW=0; % Признак начальной входной информации (0 - КД, 1 - СТИ) (Flag of the initial input information (0 - KD, 1 - TMS))
% Дифференцирование и расчет разностей (Differentiation and computation of differences)
if PrW==1
    k=find(Wf(1:100,1)>=15.36, 1, 'first');
    Wf(1:k,1)=T0;
    Wf1=VRneeded(Wf(1:k,:),0:0.06:15.36);
    W=[Wf1;Wf(k+1:end,:)];
    DW=[W(2:end,1),(W(2:end,2:end)-W(1:(end-1),2:end))];
    dDW=[W(1:(end-1),1),(W(2:end,2:end)-W(1:(end-1),2:end))./dt];
else T=0:0.06:dDWf(end,1);
    dDW=VRneeded(dDWf,T);
    % Интеграл dDW (Integral of dDW)
    W(1,:)=[0,0,0,0];
    for i=2:max(size(dDW))
        W(i,:)=[dDW(i,1),W(i-1,2:end)+0.5*(dDW(i-1,2:end)+dDW(i,2:end))*dt];
    end
end
%% Интегралы (Integrals)
% Интегралы W (Integrals of W)
S(1,:)=[W(1,1),0,0,0];
S1(1,:)=[W(1,1),0,0,0];
for i=2:max(size(W))
    if i>max(size(dDW))
        break
    end
    S(i,:)=[W(i,1),S(i-1,2:end)+0.5*(W(i-1,2:end)+W(i,2:end))*dt];
    S1(i,:)=[W(i,1),S1(i-1,2:end)+0.5*(S(i-1,2:end)+S(i,2:end))*dt];
end
% Произведение W на dDW (Product of W and dDW)
B1(1,:)=[0,0,0,0];
B2(1,:)=[0,0];
B3(1,:)=[0,0,0,0,0];
%B4(1,:)=[0,0];
L1(1,:)=[0,0,0];
L2(1,:)=[0,0,0];
L3(1,:)=[0,0,0];
L11(1,:)=[0,0,0,0,0];
for i=2:max(size(W))
    if i>max(size(dDW))
        break
    end

B1(i,1)=B1(i-1,1)+0.5*(W(i-1,3)*dDW(i-1,4)+W(i,3)*dDW(i,4))*dt; %инт. Wy*dDWz (integral of Wy*dDWz)
B1(i,2)=B1(i-1,2)+0.5*(W(i-1,2)*dDW(i-1,4)+W(i,2)*dDW(i,4))*dt; %инт. Wx*dDWz (integral of Wx*dDWz)
B1(i,3)=B1(i-1,3)+0.5*(W(i-1,2)*dDW(i-1,3)+W(i,2)*dDW(i,3))*dt; %инт. Wx*dDWy (integral of Wx*dDWy)

%B4(i,1)=B4(i-1,1)+0.5*(dDW(i-1,4)*W(i-1,1)+dDW(i,4)*W(i,1))*dt; %инт. dDWz*dt (integral of dDWz*dt)

B2(i,1)=B2(i-1,1)+0.5*(dDW(i-1,2)*dDW(i-1,3)+dDW(i,2)*dDW(i,3))*dt; %инт. dDWx*dDWy (integral of dDWx*dDWy)
B2(i,2)=B2(i-1,2)+0.5*(dDW(i-1,3)*dDW(i-1,4)+dDW(i,3)*dDW(i,4))*dt; %инт. dDWy*dDWz (integral of dDWy*dDWz)

B3(i,1)=B3(i-1,1)+0.5*(dDW(i-1,2)*B2(i-1,1)+dDW(i,2)*B2(i,1))*dt; %инт. dDWx*B2(dDWx*dDWy) (integral of dDWx*B2(dDWx*dDWy))
B3(i,2)=B3(i-1,2)+0.5*(dDW(i-1,3)*B2(i-1,1)+dDW(i,3)*B2(i,1))*dt; %инт. dDWy*B2(dDWx*dDWy) (integral of dDWy*B2(dDWx*dDWy))
B3(i,3)=B3(i-1,3)+0.5*(dDW(i-1,4)*B2(i-1,1)+dDW(i,4)*B2(i,1))*dt; %инт. dDWz*B2(dDWx*dDWy) (integral of dDWz*B2(dDWx*dDWy))
B3(i,4)=B3(i-1,4)+0.5*(dDW(i-1,2)*B2(i-1,2)+dDW(i,2)*B2(i,2))*dt; %инт. dDWx*B2(dDWy*dDWz) (integral of dDWx*B2(dDWy*dDWz))
B3(i,5)=B3(i-1,5)+0.5*(dDW(i-1,3)*B2(i-1,2)+dDW(i,3)*B2(i,2))*dt; %инт. dDWy*B2(dDWy*dDWz) (integral of dDWy*B2(dDWy*dDWz))

L1(i,1)=L1(i-1,1)+0.5*(B1(i-1,1)+B1(i,1))*dt; %инт. B1(Wy*dDWz) (integral of B1(Wy*dDWz))
L1(i,2)=L1(i-1,2)+0.5*(B1(i-1,2)+B1(i,2))*dt; %инт. B1(Wx*dDWz) (integral of B1(Wx*dDWz))
L1(i,3)=L1(i-1,3)+0.5*(B1(i-1,3)+B1(i,3))*dt; %инт. B1(Wx*dDWy) (integral of B1(Wx*dDWy))

L11(i,1)=L11(i-1,1)+0.5*(B3(i-1,1)+B3(i,1))*dt; %инт. B3(dDWx*B2(dDWx*dDWy)) (integral of B3(dDWx*B2(dDWx*dDWy)))
L11(i,2)=L11(i-1,2)+0.5*(B3(i-1,2)+B3(i,2))*dt; %инт. B3(dDWy*B2(dDWx*dDWy)) (integral of B3(dDWy*B2(dDWx*dDWy)))
L11(i,3)=L11(i-1,3)+0.5*(B3(i-1,3)+B3(i,3))*dt; %инт. B3(dDWz*B2(dDWx*dDWy)) (integral of B3(dDWz*B2(dDWx*dDWy)))
L11(i,4)=L11(i-1,4)+0.5*(B3(i-1,4)+B3(i,4))*dt; %инт. B3(dDWx*B2(dDWx*dDWz)) (integral of B3(dDWx*B2(dDWx*dDWz)))
L11(i,5)=L11(i-1,5)+0.5*(B3(i-1,5)+B3(i,5))*dt; %инт. B3(dDWy*B2(dDWx*dDWz)) (integral of B3(dDWy*B2(dDWx*dDWz)))

L2(i,1)=L2(i-1,1)+0.5*(W(i-1,2)*W(i-1,4)+W(i,2)*W(i,4))*dt; %инт. Wx*Wz (integral of Wx*Wz)
L2(i,2)=L2(i-1,2)+0.5*(W(i-1,3)*W(i-1,4)+W(i,3)*W(i,4))*dt; %инт. Wy*Wz (integral of Wy*Wz)
L2(i,3)=L2(i-1,3)+0.5*(W(i-1,2)*W(i-1,3)+W(i,2)*W(i,3))*dt; %инт. Wx*Wy (integral of Wx*Wy)

L3(i,1)=L3(i-1,1)+0.5*(W(i-1,2).^2+W(i,2).^2)*dt; %инт. Wx*Wx (integral of Wx*Wx)
L3(i,2)=L3(i-1,2)+0.5*(W(i-1,3).^2+W(i,3).^2)*dt; %инт. Wy*Wy (integral of Wy*Wy)
L3(i,3)=L3(i-1,3)+0.5*(W(i-1,4).^2+W(i,4).^2)*dt; %инт. Wz*Wz (integral of Wz*Wz)

end
%B4(:,1)=-B4(:,1)*m1;
if max(size(W))>max(size(S))
    W=W(1:end-1,:);
end
    % S=S(1:end-1,:);
%% Расчет функций влияния единичной погрешности (Computation of the influence functions of a unit error)
% Негоризонт (alpha0, beta0), азимут(gamma0) (Levelling error (alpha0, beta0), azimuth (gamma0))
DW_alpha0=[-W(:,3)*m1, W(:,2)*m1, W(:,1)*0]; % DWxyz_alpha0
DW_beta0=[W(:,1)*0, -W(:,4)*m1, W(:,3)*m1]; % DWxyz_beta0
DW_gamma0=[W(:,4)*m1, W(:,1)*0, -W(:,2)*m1]; % DWxyz_gamma0
DR_alpha0=[-S(:,3)*m1, S(:,2)*m1, W(:,1)*0]; % DRxyz_alpha0
DR_beta0=[W(:,1)*0, -S(:,4)*m1, S(:,3)*m1]; % DRxyz_beta0

DR_gamma0=[S(:,4)*m1, W(:,1)*0, -S(:,2)*m1]; % DRxyz_gamma0
% Масштабный коэффициент МА (Scale factor of the PA)
DW_roX=[W(:,2)*m3, W(:,1)*0, W(:,1)*0]; % DWxyz_roX
DW_roY=[W(:,1)*0, W(:,3)*m3, W(:,1)*0]; % DWxyz_roY
DW_roZ=[W(:,1)*0, W(:,1)*0, W(:,4)*m3]; % DWxyz_roZ
DR_roX=[S(:,2)*m3, W(:,1)*0, W(:,1)*0]; % DRxyz_roX
DR_roY=[W(:,1)*0, S(:,3)*m3, W(:,1)*0]; % DRxyz_roY
DR_roZ=[W(:,1)*0, W(:,1)*0, S(:,4)*m3]; % DRxyz_roZ

% Смещение нуля МА (Zero offset of the PA)
DW_tauX=[W(:,1)*m4, W(:,1)*0, W(:,1)*0]; % DWxyz_tauX
DW_tauY=[W(:,1)*0, W(:,1)*m4, W(:,1)*0]; % DWxyz_tauY
DW_tauZ=[W(:,1)*0, W(:,1)*0, W(:,1)*m4]; % DWxyz_tauZ
DR_tauX=[(W(:,1).^2)*0.5*m4, W(:,1)*0, W(:,1)*0]; % DRxyz_tauX
DR_tauY=[W(:,1)*0, (W(:,1).^2)*0.5*m4, W(:,1)*0]; % DRxyz_tauY
DR_tauZ=[W(:,1)*0, W(:,1)*0, (W(:,1).^2)*0.5*m4]; % DRxyz_tauZ

% Выставка осей чувствительности МА (Alignment of the PA sensitive axes)
DW_delta1=[W(:,4)*m1, W(:,1)*0, W(:,1)*0]; % DWxyz_delta1
DW_delta2=[W(:,1)*0, W(:,2)*m1, W(:,1)*0]; % DWxyz_delta2
DW_delta3=[W(:,1)*0, W(:,4)*m1, W(:,1)*0]; % DWxyz_delta3
DR_delta1=[S(:,4)*m1, W(:,1)*0, W(:,1)*0]; % DRxyz_delta1
DR_delta2=[W(:,1)*0, S(:,2)*m1, W(:,1)*0]; % DRxyz_delta2
DR_delta3=[W(:,1)*0, S(:,4)*m1, W(:,1)*0]; % DRxyz_delta3

% Уход ГСП не зависящий от перегрузки (GSP drift independent of g-load)
DW_OMtauX=[W(:,1)*0, -(W(:,4).*W(:,1)-S(:,4))*m1, (W(:,3).*W(:,1)-S(:,3))*m1]; % DWxyz_OMtauX
DW_OMtauY=[(W(:,4).*W(:,1)-S(:,4))*m1, W(:,1)*0, -(W(:,2).*W(:,1)-S(:,2))*m1]; % DWxyz_OMtauY
DW_OMtauZ=[-(W(:,3).*W(:,1)-S(:,3))*m1, (W(:,2).*W(:,1)-S(:,2))*m1, W(:,1)*0]; % DWxyz_OMtauZ
DR_OMtauX=[W(:,1)*0,-(S(:,4).*W(:,1)-2*S1(:,4))*m1, (S(:,3).*W(:,1)-2*S1(:,3))*m1]; % DRxyz_OMtauX
DR_OMtauY=[(S(:,4).*W(:,1)-2*S1(:,4))*m1, W(:,1)*0, -(S(:,2).*W(:,1)-2*S1(:,2))*m1]; % DRxyz_OMtauY
DR_OMtauZ=[-(S(:,3).*W(:,1)-2*S1(:,3))*m1, (S(:,2).*W(:,1)-2*S1(:,2))*m1, W(:,1)*0]; % DRxyz_OMtauZ

% Уход ГСП зависящий от перегрузки OMro (GSP drift dependent on g-load, OMro)
DW_OMroX=[W(:,1)*0,-B1(:,2)*m2, B1(:,3)*m2]; % DWxyz_OMroX
DW_OMroY=[B1(:,1)*m2, W(:,1)*0, -(W(:,2).*W(:,3)-B1(:,3))*m2]; % DWxyz_OMroY
DW_OMroZ=[-(W(:,3).*W(:,4)-B1(:,1))*m2, (W(:,2).*W(:,4)-B1(:,2))*m2, W(:,1)*0]; % DWxyz_OMroZ
DR_OMroX=[W(:,1)*0,-L1(:,2)*m2, L1(:,3)*m2]; % DRxyz_OMroX
DR_OMroY=[L1(:,1)*m2, W(:,1)*0, -(L2(:,3)-L1(:,3))*m2]; % DRxyz_OMroY
DR_OMroZ=[-(L2(:,2)-L1(:,1))*m2, (L2(:,1)-L1(:,2))*m2, W(:,1)*0]; % DRxyz_OMroZ

% Уход ГСП зависящий от перегрузки OMeps (GSP drift dependent on g-load, OMeps)
DW_OMepsX=[W(:,1)*0,-0.5*W(:,4).^2*m2, (W(:,3).*W(:,4)-B1(:,1))*m2]; % DWxyz_OMepsX
DW_OMepsY=[0.5*W(:,4).^2*m2, W(:,1)*0, -(W(:,2).*W(:,4)-B1(:,2))*m2]; % DWxyz_OMepsY
DW_OMepsZ=[-B1(:,3)*m2, 0.5*W(:,2).^2*m2, W(:,1)*0]; % DWxyz_OMepsZ
DR_OMepsX=[W(:,1)*0,-0.5*L3(:,3)*m2, (L2(:,2)-L1(:,1))*m2]; % DRxyz_OMepsX
DR_OMepsY=[0.5*L3(:,3)*m2, W(:,1)*0, -(L2(:,1)-L1(:,2))*m2]; % DRxyz_OMepsY
DR_OMepsZ=[-L1(:,3)*m2, 0.5*L3(:,1)*m2, W(:,1)*0]; % DRxyz_OMepsZ

% Уход ГСП зависящий от перегрузки OMh (GSP drift dependent on g-load, OMh)
DW_OMhX=[W(:,1)*0,-B1(:,1)*m2, 0.5*W(:,3).^2*m2]; % DWxyz_OMhX
DW_OMhY=[B1(:,2)*m2, W(:,1)*0, -0.5*W(:,2).^2*m2]; % DWxyz_OMhY
DW_OMhZ=[-0.5*W(:,3).^2*m2, (W(:,2).*W(:,3)-B1(:,3))*m2, W(:,1)*0]; % DWxyz_OMhZ
DR_OMhX=[W(:,1)*0,-L1(:,1)*m2, 0.5*L3(:,2)*m2]; % DRxyz_OMhX
DR_OMhY=[L1(:,2)*m2, W(:,1)*0, -0.5*L3(:,1)*m2]; % DRxyz_OMhY
DR_OMhZ=[-0.5*L3(:,2)*m2, (L2(:,3)-L1(:,3))*m2, W(:,1)*0]; % DRxyz_OMhZ

% Уход ГСП зависящий от квадрата перегрузки OMnu (GSP drift dependent on the square of g-load, OMnu)
DW_OMnuX=[W(:,1)*0,-B3(:,3)*m5, B3(:,2)*m5]; % DWxyz_OMnuX
DW_OMnuY=[B3(:,3)*m5, W(:,1)*0, -B3(:,1)*m5]; % DWxyz_OMnuY
DW_OMnuZ=[-B3(:,5)*m5, B3(:,4)*m5, W(:,1)*0]; % DWxyz_OMnuZ
DR_OMnuX=[W(:,1)*0,-L11(:,3)*m5, L11(:,2)*m5]; % DRxyz_OMnuX
DR_OMnuY=[L11(:,3)*m5, W(:,1)*0, -L11(:,1)*m5]; % DRxyz_OMnuY
DR_OMnuZ=[-L11(:,5)*m5, L11(:,4)*m5, W(:,1)*0]; % DRxyz_OMnuZ

% Уход ГСП зависящий от квадрата перегрузки OMnu (GSP drift dependent on the square of g-load, OMnu)
DW_VX0=[ones(max(size(W)),1), W(:,1)*0, W(:,1)*0]; % DWxyz_OMnuX
DW_VY0=[W(:,1)*0, ones(max(size(W)),1), W(:,1)*0]; % DWxyz_OMnuY
DW_VZ0=[W(:,1)*0, W(:,1)*0, ones(max(size(W)),1)]; % DWxyz_OMnuZ
DR_VX0=[W(:,1).*ones(max(size(W)),1), W(:,1)*0, W(:,1)*0]; % DRxyz_OMnuX
DR_VY0=[W(:,1)*0, W(:,1).*ones(max(size(W)),1), W(:,1)*0]; % DRxyz_OMnuY
DR_VZ0=[W(:,1)*0, W(:,1)*0, W(:,1).*ones(max(size(W)),1)]; % DRxyz_OMnuZ
% DW_FV
DWX_FV=[W(:,1),DW_alpha0(:,1), DW_beta0(:,1), DW_gamma0(:,1), DW_delta1(:,1), DW_delta2(:,1), DW_delta3(:,1),...
        DW_OMepsX(:,1), DW_OMepsY(:,1), DW_OMepsZ(:,1), DW_OMhX(:,1), DW_OMhY(:,1), DW_OMhZ(:,1),...
        DW_OMnuX(:,1), DW_OMnuY(:,1), DW_OMnuZ(:,1), DW_OMroX(:,1), DW_OMroY(:,1), DW_OMroZ(:,1),...
        DW_OMtauX(:,1), DW_OMtauY(:,1), DW_OMtauZ(:,1), DW_roX(:,1), DW_roY(:,1), DW_roZ(:,1),...
        DW_tauX(:,1), DW_tauY(:,1), DW_tauZ(:,1), DW_VX0(:,1), DW_VY0(:,1), DW_VZ0(:,1)];
DWY_FV=[W(:,1),DW_alpha0(:,2), DW_beta0(:,2), DW_gamma0(:,2), DW_delta1(:,2), DW_delta2(:,2), DW_delta3(:,2),...
        DW_OMepsX(:,2), DW_OMepsY(:,2), DW_OMepsZ(:,2), DW_OMhX(:,2), DW_OMhY(:,2), DW_OMhZ(:,2),...
        DW_OMnuX(:,2), DW_OMnuY(:,2), DW_OMnuZ(:,2), DW_OMroX(:,2), DW_OMroY(:,2), DW_OMroZ(:,2),...
        DW_OMtauX(:,2), DW_OMtauY(:,2), DW_OMtauZ(:,2), DW_roX(:,2), DW_roY(:,2), DW_roZ(:,2),...
        DW_tauX(:,2), DW_tauY(:,2), DW_tauZ(:,2), DW_VX0(:,2), DW_VY0(:,2), DW_VZ0(:,2)];
DWZ_FV=[W(:,1),DW_alpha0(:,3), DW_beta0(:,3), DW_gamma0(:,3), DW_delta1(:,3), DW_delta2(:,3), DW_delta3(:,3),...
        DW_OMepsX(:,3), DW_OMepsY(:,3), DW_OMepsZ(:,3), DW_OMhX(:,3), DW_OMhY(:,3), DW_OMhZ(:,3),...
        DW_OMnuX(:,3), DW_OMnuY(:,3), DW_OMnuZ(:,3), DW_OMroX(:,3), DW_OMroY(:,3), DW_OMroZ(:,3),...
        DW_OMtauX(:,3), DW_OMtauY(:,3), DW_OMtauZ(:,3), DW_roX(:,3), DW_roY(:,3), DW_roZ(:,3),...
        DW_tauX(:,3), DW_tauY(:,3), DW_tauZ(:,3), DW_VX0(:,3), DW_VY0(:,3), DW_VZ0(:,3)];
% DR_FV
DRX_FV=[W(:,1), DR_alpha0(:,1), DR_beta0(:,1), DR_gamma0(:,1), DR_delta1(:,1), DR_delta2(:,1), DR_delta3(:,1),...
        DR_OMepsX(:,1), DR_OMepsY(:,1), DR_OMepsZ(:,1), DR_OMhX(:,1), DR_OMhY(:,1), DR_OMhZ(:,1),...

DR_OMnuX(:,1), DR_OMnuY(:,1), DR_OMnuZ(:,1), DR_OMroX(:,1), DR_OMroY(:,1), DR_OMroZ(:,1),...
        DR_OMtauX(:,1), DR_OMtauY(:,1), DR_OMtauZ(:,1), DR_roX(:,1), DR_roY(:,1), DR_roZ(:,1),...
        DR_tauX(:,1), DR_tauY(:,1), DR_tauZ(:,1), DR_VX0(:,1), DR_VY0(:,1), DR_VZ0(:,1)];
DRY_FV=[W(:,1), DR_alpha0(:,2), DR_beta0(:,2), DR_gamma0(:,2), DR_delta1(:,2), DR_delta2(:,2), DR_delta3(:,2),...
        DR_OMepsX(:,2), DR_OMepsY(:,2), DR_OMepsZ(:,2), DR_OMhX(:,2), DR_OMhY(:,2), DR_OMhZ(:,2),...
        DR_OMnuX(:,2), DR_OMnuY(:,2), DR_OMnuZ(:,2), DR_OMroX(:,2), DR_OMroY(:,2), DR_OMroZ(:,2),...
DR_OMtauX(:,2), DR_OMtauY(:,2), DR_OMtauZ(:,2), DR_roX(:,2), DR_roY(:,2), DR_roZ(:,2), ...
DR_tauX(:,2), DR_tauY(:,2), DR_tauZ(:,2), DR_VX0(:,2), DR_VY0(:,2), DR_VZ0(:,2)];
DRZ_FV=[W(:,1), DR_alpha0(:,3), DR_beta0(:,3), DR_gamma0(:,3), DR_delta1(:,3), DR_delta2(:,3), DR_delta3(:,3), ...
DR_OMepsX(:,3), DR_OMepsY(:,3), DR_OMepsZ(:,3), DR_OMhX(:,3), DR_OMhY(:,3), DR_OMhZ(:,3), ...
DR_OMnuX(:,3), DR_OMnuY(:,3), DR_OMnuZ(:,3), DR_OMroX(:,3), DR_OMroY(:,3), DR_OMroZ(:,3), ...
DR_OMtauX(:,3), DR_OMtauY(:,3), DR_OMtauZ(:,3), DR_roX(:,3), DR_roY(:,3), DR_roZ(:,3), ...
DR_tauX(:,3), DR_tauY(:,3), DR_tauZ(:,3), DR_VX0(:,3), DR_VY0(:,3), DR_VZ0(:,3)];""",
    "Г.2": r"""%% Расчет координат и скоростей без ИО (Computation of coordinates and velocities without IE)
[RV, C2]=Func_VL_Int_NZ(W,Tst,[0,0,0]);
% Начальные условия (Initial conditions)
dV_X(:,1)=W(:,1);
dV_Y(:,1)=W(:,1);
dV_Z(:,1)=W(:,1);
dR_X(:,1)=W(:,1);
dR_Y(:,1)=W(:,1);
dR_Z(:,1)=W(:,1);
% Интегрирование навигационной задачи (Integration of the navigation problem)
for j=2:(size(DWX_FV,2))
    dr(1,:)=[0,0,0];
    dr_(1,:)=[0,0,0];
    dV(1,:)=[0,0,0];
    dg(1,:)=[0,0,0];
    S1g(1,:)=[0,0,0];
    S2g(1,:)=[0,0,0];
    g(1,:)=grav311(RV(1,2:4), C2);

    for i=2:max(size(W))
        dr_(i,:)=dr(i-1,:)+dV(i-1,:)*dt;
        R_(i,:)=RV(i,2:4)+dr_(i,:);
        g(i,:)=grav311(RV(i,2:4), C2);
        g_(i,:)=grav311(R_(i,:), C2);
        dg(i,:)=g_(i,)-g(i,:);
        S1g(i,:)=S1g(i-1,)+0.5*(dg(i,)+dg(i-1,))*dt;
        S2g(i,:)=S2g(i-1,)+0.5*(S1g(i,)+S1g(i-1,))*dt;

        dV_X(i,j)=DWX_FV(i,j)+S1g(i,1);
        dV_Y(i,j)=DWY_FV(i,j)+S1g(i,2);
        dV_Z(i,j)=DWZ_FV(i,j)+S1g(i,3);
        dV(i,:)=[dV_X(i,j),dV_Y(i,j),dV_Z(i,j)];
    end
end
dR_X(i,j)=DRX_FV(i,j)+S2g(i,1);
dR_Y(i,j)=DRY_FV(i,j)+S2g(i,2);
dR_Z(i,j)=DRZ_FV(i,j)+S2g(i,3);
dr(i,:)=[dR_X(i,j),dR_Y(i,j),dR_Z(i,j)];
end
clear S1g S2g dg
end
clear dV g g_i j R_dr dr_dt""",
    "Г.3": r"""%% Константы блока (Block constants)
g=9.81518; % Ускорение свободного падения (Free-fall acceleration)
d2r=1/3600*pi/180; % Переход от угл.сек к радианам (Conversion from arcseconds to radians)
dt=0.06; % Цикл решения навигационной задачи (T0) (Cycle of the navigation-problem solution (T0))
Tkor=295.5; % Момент ввода поправки в параметры движения (Instant at which the correction is introduced into the motion parameters)
PrKOR=0; % Признак ввода поправки (Flag: correction introduced)
PrF=0;
%% Задание массива погрешностей (Specification of the error array)
% % Случайные значения нормального распределения с "0-м" матожиданием и (Random values of a normal distribution with "0" mean and)
% заданной сигмой(СКО) (a given sigma (RMS))
% dABG=[normrnd(0,10/3); normrnd(0,10/3); normrnd(0,102/3)].*d2r; % 3СКО альфа=10угл.сек, бета=10угл.сек, гамма=1,7 угл.мин (3 sigma: alpha = 10 arcsec, beta = 10 arcsec, gamma = 1.7 arcmin)
% dD=[normrnd(0,10/3); normrnd(0,10/3); normrnd(0,10/3)].*d2r; % 3СКО дельта1=10угл.сек, дельта2=10угл.сек, дельта3=10угл.сек (3 sigma: delta1 = 10 arcsec, delta2 = 10 arcsec, delta3 = 10 arcsec)
% dro=[normrnd(0,3e-5/3); normrnd(0,3e-5/3); normrnd(0,3e-5/3)]; % 3СКО 0,003% (3 sigma 0.003%)
% dtau=[normrnd(0,3e-5/3); normrnd(0,3e-5/3); normrnd(0,3e-5/3)]; % 3СКО 0,003% от gt (3 sigma 0.003% of gt)
% dOMeps=[normrnd(0,0.03/3); normrnd(0,0.03/3); normrnd(0,0.03/3)].*d2r/g; % 3СКО 0.03 угл.сек/с на g (3 sigma 0.03 arcsec/s per g)
% dOMtau=[normrnd(0,0.055/3); normrnd(0,0.055/3); normrnd(0,0.055/3)].*d2r; % 3СКО 0.055 угл.сек/с (3 sigma 0.055 arcsec/s)
% dOMro=[normrnd(0,0.05/3); normrnd(0,0.05/3); normrnd(0,0.05/3)].*d2r/g; % 3СКО 0.05 угл.сек/с на g (3 sigma 0.05 arcsec/s per g)
% dOMnu=[normrnd(0,0.03/3); normrnd(0,0.03/3); normrnd(0,0.03/3)].*d2r/g^2; % 3СКО 0.03 угл.сек/с на g^2 (3 sigma 0.03 arcsec/s per g^2)
% dOMh=[normrnd(0,0.05/3); normrnd(0,0.05/3); normrnd(0,0.05/3)].*d2r/g; % 3СКО 0.05 угл.сек/с на g (3 sigma 0.05 arcsec/s per g)
% dV0=[normrnd(0,0.02/3),normrnd(0,0.02/3),normrnd(0,0.02/3)]; % 3СКО 0,02 м/с (3 sigma 0.02 m/s)
% Предельные 3сигма (3СКО) (Limiting 3-sigma values (3 RMS))
% dABG=[10; 10; 102].*d2r; % 3СКО альфа=10угл.сек, бета=10угл.сек, гамма=1,7 угл.мин (3 sigma: alpha = 10 arcsec, beta = 10 arcsec, gamma = 1.7 arcmin)
% dD=[10; 10; 10].*d2r; % 3СКО дельта1=10угл.сек, дельта2=10угл.сек, дельта3=10угл.сек (3 sigma: delta1 = 10 arcsec, delta2 = 10 arcsec, delta3 = 10 arcsec)
% dro=[3e-5; 3e-5; 3e-5]; % 3СКО 0,003% (3 sigma 0.003%)
% dtau=[3e-5; 3e-5; 3e-5]; % 3СКО 0,003% от gt (3 sigma 0.003% of gt)
% dOMeps=[0.03; 0.03; 0.03].*d2r/g; % 3СКО 0.03 угл.сек/с на g (3 sigma 0.03 arcsec/s per g)
% dOMtau=[0.055; 0.055; 0.055].*d2r; % 3СКО 0.055 угл.сек/с (3 sigma 0.055 arcsec/s)
% dOMro=[0.05; 0.05; 0.05].*d2r/g; % 3СКО 0.05 угл.сек/с на g (3 sigma 0.05 arcsec/s per g)
% dOMnu=[0.03; 0.03; 0.03].*d2r/g^2; % 3СКО 0.03 угл.сек/с на g^2 (3 sigma 0.03 arcsec/s per g^2)
% dOMh=[0.05; 0.05; 0.05].*d2r/g; % ЗСКО 0.05  угл.сек/с на г (3 sigma 0.05 arcsec/s per g)
% dV0=[0.02,0.02,0.02]; % ЗСКО 0,02 м/с (3 sigma 0.02 m/s)
% Xzad=[dABG; dD; dOMeps; dOMh; dOMnu; dOMro; dOMtau; dro; dtau; dV0'];

dABG=[10; 10; 102].*d2r; % ЗСКО альфа=10угл.сек, бета=10угл.сек, гамма=1,7 угл.мин (3 sigma: alpha = 10 arcsec, beta = 10 arcsec, gamma = 1.7 arcmin)
dD=[10; 10; 10].*d2r; % ЗСКО дельта1=10угл.сек, дельта2=10угл.сек, дельта3=10угл.сек (3 sigma: delta1 = 10 arcsec, delta2 = 10 arcsec, delta3 = 10 arcsec)
dro=[3e-5; 3e-5; 3e-5]; % ЗСКО 0,003% (3 sigma 0.003%)
dtau=[3e-5; 3e-5; 3e-5]; % ЗСКО 0,003% от gt (3 sigma 0.003% of gt)
dOMeps=[0.03; 0.03; 0.03].*d2r/g; % ЗСКО 0.03 угл.сек/с на г (3 sigma 0.03 arcsec/s per g)
dOMtau=[0.055; 0.055; 0.055].*d2r; % ЗСКО 0.055 угл.сек/с (3 sigma 0.055 arcsec/s)
dOMro=[0.05; 0.05; 0.05].*d2r/g; % ЗСКО 0.05  угл.сек/с на г (3 sigma 0.05 arcsec/s per g)
dOMnu=[0.03; 0.03; 0.03].*d2r/g^2; % ЗСКО 0.03  угл.сек/с на г2 (3 sigma 0.03 arcsec/s per g^2)
dOMh=[0.05; 0.05; 0.05].*d2r/g; % ЗСКО 0.05  угл.сек/с на г (3 sigma 0.05 arcsec/s per g)
dV0=[0.02,0.02,0.02]; % ЗСКО 0,02 м/с (3 sigma 0.02 m/s)
Xzad=[dABG; dD; dOMeps; dOMh; dOMnu; dOMro; dOMtau; dro; dtau; dV0'];
% ЗСКО для нормализации функций влияния из-за действия каждой единичной погрешности (3 sigma values for normalizing the influence functions due to the action of each unit error)
% Состав вектора погрешностей относительно единичной погрешности (нормирующие коэффициенты) (Composition of the error vector relative to the unit error (normalizing coefficients))
% DP_3S=[dABG dD dOMeps dOMh dOMnu dOMro dOMtau dro dtau dV0]
DP_3S=[10, 10, 102, 10, 10, 10,...
        0.03, 0.03, 0.03, 0.05, 0.05, 0.05,...
        0.03, 0.03, 0.03, 0.05, 0.05, 0.05, 0.055, 0.055, 0.055,...
        0.003, 0.003, 0.003, 0.000304, 0.000304, 0.000304, 0.02, 0.02, 0.02];
% Преобразование размерностей (Conversion of units)
p2br=[d2r; d2r; d2r; d2r; d2r; d2r; d2r/g; d2r/g; d2r/g;...
       d2r/g; d2r/g; d2r/g; d2r/g^2; d2r/g^2; d2r/g^2; ...
       d2r/g; d2r/g; d2r/g; d2r; d2r; d2r; 0.01; 0.01; 0.01;...
       0.01*g; 0.01*g; 0.01*g; 1; 1; 1];

%DP_9S2=diag(DP_3S.^2);
% Проверочный массив (задаются необходимые проверочные погрешности) (Check array (the required check errors are specified))
DP_3S_zad=[10, 10, 102, 10, 10, 10,...
           0.03, 0.03, 0.03, 0.05, 0.05, 0.05,...
           0.03, 0.03, 0.03, 0.05, 0.05, 0.05, 0.055, 0.055, 0.055,...
           0.003, 0.003, 0.003, 0.000306, 0.000306, 0.000306, 0.02, 0.02, 0.02];

% DP_3S_zad=[10, 10, 102, 10, 10, 10,...
%           0.03, 0.03, 0.03, 0.05, 0.05, 0.05,...
%           0.03, 0.03, 0.03, 0.05, 0.05, 0.05, 0.055, 0.055, 0.055,...
%           0.003, 0.003, 0.003, 0.000306, 0.000306, 0.000306, 0.02, 0.02, 0.02];
%% НУ решения НЗ (Initial conditions of the navigation-problem solution)
Om_z=7.292115e-05;
az=6378136;
alpha=1/298.257839303;
e2=2*alpha-alpha^2;
% Вход блока (Block input)
phi=Tst(1); % attitude
Pb=Tst(3); % azimuth
H0=Tst(4);
% Определение НУ (Determination of the initial conditions)
Cij=[-sin(phi)*cos(Pb) cos(phi)*cos(Pb) -sin(Pb);...
      cos(phi)          sin(phi)          0;...
      sin(phi)*sin(Pb) -cos(phi)*sin(Pb) -cos(Pb)];
C2=Cij(:,2);
C3=Cij(:,3);
Sm=az/sqrt(1-e2*Cij(2,2)^2);
Nm=Sm+H0;
xi0m=Nm*Cij(2,1);
eta0m=(Nm-Sm*e2)*Cij(2,2);
dzeta0m=0;

Rp(1,:)=(Cij*[xi0m;eta0m;dzeta0m])';
Vp(1,:)=-C3'.*(Om_z*xi0m)+dV0;
gp(1,:)=grav311(Rp(1,:), C2);

clear Cij C3 Sm xi0m phi H0 Nm eta0m dzeta0m Om_z az alpha e2
%% Нормирование функций влияния на 3 СКО (с единичной погрешности) (Normalization of the influence functions to 3 sigma (from a unit error))
for m=1:max(size(dR_X))
    dRX_Th_3S(m,:)=dR_X(m,2:end).*DP_3S;
    dRY_Th_3S(m,:)=dR_Y(m,2:end).*DP_3S;
    dRZ_Th_3S(m,:)=dR_Z(m,2:end).*DP_3S;
    dVX_Th_3S(m,:)=dV_X(m,2:end).*DP_3S;
    dVY_Th_3S(m,:)=dV_Y(m,2:end).*DP_3S;
    dVZ_Th_3S(m,:)=dV_Z(m,2:end).*DP_3S;
    % Вектор реализации по функциям влияния (нужен для проверки правильности матмодели) (Realization vector from the influence functions (needed to check the correctness of the mathematical model))
    dVX_3S(m,:)= [dV_X(m,1), dV_X(m,2:end)*DP_3S_zad'];
    dVY_3S(m,:)= [dV_Y(m,1), dV_Y(m,2:end)*DP_3S_zad'];
    dVZ_3S(m,:)= [dV_Z(m,1), dV_Z(m,2:end)*DP_3S_zad'];

    dRX_3S(m,:)= [dR_X(m,1), dR_X(m,2:end)*DP_3S_zad'];
    dRY_3S(m,:)= [dR_Y(m,1), dR_Y(m,2:end)*DP_3S_zad'];
    dRZ_3S(m,:)= [dR_Z(m,1), dR_Z(m,2:end)*DP_3S_zad'];
end
% НУ фильтра (Filter initial conditions)
N=1; % Момент начала фильтрации (Filtering start instant)
% h=613; % Количество шагов фильтрации (Number of filtering steps)
s_fv=size(dVZ_Th_3S,2); % Размер вектора ошибок (Size of the error vector)
H(:,:,1)=[dRX_Th_3S(N,:);dRY_Th_3S(N,:);dRZ_Th_3S(N,:);dVX_Th_3S(N,:);dVY_Th_3S(N,:);dVZ_Th_3S(N,:)];
X_oc(:,1)=zeros(s_fv,1);
Xp=zeros(s_fv,1);
P(:,:,1)=eye(s_fv);
RP=eye(6).*10^(-4);
j=2;
%% Формирование кажущейся скорости с добавлением ИО и решение НЗ (Forming the apparent velocity with IE added, and solving the navigation problem)
Wp(1,:)=[0,0,0,0]; % НУ (Initial conditions)
dDWp_(1,:)=dDW(1,2:4).*(1+dro')+dtau';
om_x(1)=dOMro(1)*dDWp_(1,1)*dt+dOMeps(1)*dDWp_(1,3)*dt+dOMh(1)*dDWp_(1,2)*dt+dOMnu(1)*dDWp_(1,1)*dDWp_(1,2)*dt+dOMtau(1)*dt; % *dt %*dDW(1,1)
om_y(1)=dOMro(2)*dDWp_(1,2)*dt+dOMeps(2)*dDWp_(1,3)*dt+dOMh(2)*dDWp_(1,1)*dt+dOMnu(2)*dDWp_(1,1)*dDWp_(1,2)*dt+dOMtau(2)*dt;
om_z(1)=dOMro(3)*dDWp_(1,3)*dt+dOMeps(3)*dDWp_(1,1)*dt+dOMh(3)*dDWp_(1,2)*dt+dOMnu(3)*dDWp_(1,2)*dDWp_(1,3)*dt+dOMtau(3)*dt;

Al_tn=[1, -om_z(1), om_y(1);...
        om_z(1), 1, -om_x(1);...
        -om_y(1), om_x(1), 1];

Del=[1 0 dD(1);
      dD(2) 1 dD(3);
      0 0 1];

Al0=[1, -dABG(1), dABG(3);...
      dABG(1), 1, -dABG(2);...
      -dABG(3), dABG(2), 1];

Al_t(:, :, 1)=Al0*Al_tn;

dDWp(1, :)=Al_t(:, :, 1)*Del*dDWp_(1, :)' ;

for k=1:16:(max(size(dDW))-16)

    for n=(k+1):(k+16)
        dDWp_(n, :)=dDW(n, 2:4) .* (1+drow)+dtau';

om_x(n)=dOMro(1)*dDWp_(n,1)*dt+dOMeps(1)*dDWp_(n,3)*dt+dOMh(1)*dDWp_(n,2)*dt+dOMnu(1)*dDWp_(n,1)*dDWp_(n,2)*dt+dOMtau(1)*dt;

om_y(n)=dOMro(2)*dDWp_(n,2)*dt+dOMeps(2)*dDWp_(n,3)*dt+dOMh(2)*dDWp_(n,1)*dt+dOMnu(2)*dDWp_(n,1)*dDWp_(n,2)*dt+dOMtau(2)*dt;

om_z(n)=dOMro(3)*dDWp_(n,3)*dt+dOMeps(3)*dDWp_(n,1)*dt+dOMh(3)*dDWp_(n,2)*dt+dOMnu(3)*dDWp_(n,2)*dDWp_(n,3)*dt+dOMtau(3)*dt;

        Al_tn(:, :, n)=[1, -om_z(n), om_y(n);...
                        om_z(n), 1, -om_x(n);...
                        -om_y(n), om_x(n), 1];

        Al_t(:, :, n)=Al_t(:, :, n-1)*Al_tn(:, :, n);

        dDWp(n, :)=Al_t(:, :, n)*Del*dDWp_(n, :)' ;

    % Интегрирование dDWp (Integration of dDWp)
    Wp(n, :)= [dDW(n, 1), Wp(n-1, 2:end)+0.5*(dDWp(n-1, 1:end)+dDWp(n, 1:end))*dt];
    % Решение навигационной задачи (Solution of the navigation problem)
if Wp(n,1)>=Tkor && PrKOR==0
    % Коррекция НЗ и уточнение инструментальных ошибок (Correction of the navigation solution and refinement of the instrument errors)
    Vp(n,:)=RV(n,5:7);
    Rp(n,:)=RV(n,2:4);
    gp(n,:)=grav311(Rp(n,:), C2);
%     Vp(n,:)=Vp(n-1,:)+(Wp(n,2:4)-Wp(n-1,2:4))+gp(n-1,:)*(Wp(n,1)-Wp(n-1,1));
%     Rp(n,:)=Rp(n-1,:)+0.5*(Vp(n,:)+Vp(n-1,:))*(Wp(n,1)-Wp(n-1,1));
%     gp(n,:)=grav311(Rp(n,:), C2);
    PrKOR=PrKOR+1;
    %PrF=PrF+1;
    Xp=Xp+X_oc(:,j-1).*DP_3S'.*p2br; % Приведение оценок к 3 СКО (Bringing the estimates to 3 sigma, i.e. de-normalization)
    DX=(Xzad+Xp)./p2br; % Разность оценки и заданной величины (Difference between the estimate and the specified value)
%     %Коррекция ИО (Correction of IE)
    dABG=Xp(1:3,:);
    Al_t(:, :, n)=Al_t(:, :, n)+[0, -dABG(1), dABG(3); dABG(1), 0, -dABG(2); -dABG(3), dABG(2), 0];
    Del=Del+[0, 0, -Xp(4); Xp(5), 0, Xp(6); 0, 0, 0];
    dOMeps=dOMeps+Xp(7:9,:);
    dOMh=dOMh+Xp(10:12,:);
    dOMnu=dOMnu+Xp(13:15,:);
    dOMro=dOMro+Xp(16:18,:);
    dOMtau=dOMtau+Xp(19:21,:);
    dro=dro+Xp(22:24,:);
    dtau=dtau+Xp(25:27,:);
else
    Vp(n,:)=Vp(n-1,:)+(Wp(n,2:4)-Wp(n-1,2:4))+gp(n-1,:)*(Wp(n,1)-Wp(n-1,1));
    Rp(n,:)=Rp(n-1,:)+0.5*(Vp(n,:)+Vp(n-1,:))*(Wp(n,1)-Wp(n-1,1));
    gp(n,:)=grav311(Rp(n,:), C2);
end
RVp(n,:)= [Wp(n,1), Rp(n,:), Vp(n,:)];
dRV(n,:)= [RV(n,1), RV(n,2:end)-RVp(n,2:end)]; % нахождение разностей ВТИ-СТИ (ВТИ=RV, СТИ=RVp) (finding the ETM-TMS differences (ETM=RV, TMS=RVp))
end
%% Фильтр Калмана (Kalman filter)
Z=dRV(:,2:end)'; % Вектор состояния (State vector)
% if Wp(n,1)>=Tkor && PrF==0
%     clear H K X_oc P
%     N=k; % Момент начала фильтрации (Filtering start instant)
%     s_fv=size(dVZ_Th_3S,2); % Размер вектора ошибок (Size of the error vector)
%
H(:, :, 1)=[dRX_Th_3S(N,:);dRY_Th_3S(N,:);dRZ_Th_3S(N,:);dVX_Th_3S(N,:);dVY_Th_3S(N,:);dVZ_Th_3S(N,:)];
%     X_oc(:,1)=zeros(s_fv,1);
%     Xp=zeros(s_fv,1);
%     P(:, :, 1)=eye(s_fv);
%     RP=eye(6).*10^(-3);
%     PrF=PrF+1;
%     j=2;
%     Tkor=Wp(end,1);
%     end
% Фильтрация (Filtering)
if Wp(n,1)<=Tkor
    N=N+16;

H(:, :, j)=[dRX_Th_3S(N, :); dRY_Th_3S(N, :); dRZ_Th_3S(N, :); dVX_Th_3S(N, :); dVY_Th_3S(N, :); dVZ_Th_3S(N, :)];

    K(:, :, j)=P(:, :, j-1)*H(:, :, j)'*(H(:, :, j)*P(:, :, j-1)*H(:, :, j)'+RP)^(-1);

    X_oc(:, j)=X_oc(:, j-1)+K(:, :, j)*(Z(:, N)-H(:, :, j)*X_oc(:, j-1));

    P(:, :, j)=P(:, :, j-1)-K(:, :, j)*H(:, :, j)*P(:, :, j-1);

    if Wp(n,1)<=Tkor && PrKOR==0
        X_oc1(:, j)=X_oc(:, j);
    else
        X_oc2(:, j)=X_oc(:, j);
    end

    j=j+1;
end
end
% % СКО ошибок оценивания (RMS of the estimation errors)
% for i=1:h
%     S_oc(:, i)=sqrt(diag(P(:, :, i)));
% end
clear h i k m n N Th g dWp_ dRX_Th_3S dRY_Th_3S dRZ_Th_3S A10 A1_t A1_tn...
d2r DP_3S_zad DP_9S2 dRV_Th dRX_Th dRY_Th dRZ_Th dt dVX_Th dVX_Th_3S...
dVY_Th dVY_Th_3S dVZ_Th dVZ_Th_3S F KOB_dRV om_x om_y om_z dW DP_3S...
gp j Pb PrKOR Rp s_fv Tkor Vp""",
})
