"""Symbolic checks of the errata: the printed formulas of §2.1 and §2.3 against the derivation.

§2.1 item 1 (the scale-factor algebra), item 2 (misalignment, (2.1.8)-(2.1.12) and the listing's
``Del``), item 3 (the product (α)(β)(γ)), the text's M matrices against the derived Jacobian
(:func:`text_comparisons`, formerly in :mod:`gspnav.model.derivation`), §2.3's kernels and the
dimension of ``r + g``.  The derivation itself is :mod:`gspnav.model.derivation`; here it is called.
"""

import numpy as np
import sympy as sp

from gspnav.base.tables import markdown_table
from gspnav.errata._data import COMPARISON_NOTES, fill
from gspnav.errata.printed import (
    D1,
    D2,
    D3,
    D_RHO,
    D_TAU,
    DD1,
    DD2,
    DD3,
    DT_OP,
    DW_F,
    RHO_F,
    RHO_P,
    TAU_F,
    TAU_P,
    TEXT_DM_2_1_10,
    TEXT_M_2_1_9,
    W_INT,
)
from gspnav.model import derivation
from gspnav.model.derivation import AXES, B2, WDOT, W, p, t
from gspnav.model.errors import PARAMETER_NAMES

__all__ = ["scale_factor_algebra", "dropped_term_ratio", "misalignment_linearization", "del_compensation",
           "attitude_product", "text_comparisons", "comparisons_markdown", "phi_kernels", "dimension_r_plus_g"]


# =============================================================================================
# §2.1 item 1: the scale-factor algebra (2.1.1)-(2.1.7)
# =============================================================================================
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
# The text's M matrices (§2.1, §2.2) against the derived Jacobian
# =============================================================================================
def _cols(names):
    J = derivation.acceleration_jacobian()
    return sp.Matrix.hstack(*[J[:, PARAMETER_NAMES.index(n)] for n in names])


def text_comparisons():
    """The thesis text's influence-function matrices versus the derived Jacobian.

    Returns a list of dicts: ``label`` (equation), ``section4`` (item numbers of §4 of
    thesis-en.md), ``names`` (parameter columns), ``text`` (the text's matrix, rewritten per
    SI unit: the text's 1/g, 1/g² and a = 1″ are unit factors), ``model`` (the Jacobian
    columns), ``agrees`` (bool), ``note``.  The §2.2 items are integrated forms; they are
    compared after differentiation (d/dt of ∫ f dτ = f).
    """
    Wx, Wy, Wz = W
    dx, dy, dz = WDOT
    K, L = B2  # ∫ẆxẆy, ∫ẆyẆz
    Kxz = sp.Function("B2_xz", real=True)(t)  # ∫ẆxẆz, only in the text's (2.1.24)
    M = sp.Matrix
    skewW = M([[0, dz, -dy], [-dz, 0, dx], [dy, -dx, 0]])  # columns: rotations about x, y, z
    out = []

    def add(label, sec4, names, text):
        model = _cols(names)
        d = sp.simplify(M(text) - model)
        out.append(dict(label=label, section4=sec4, names=tuple(names), text=M(text), model=model,
                        agrees=all(e == 0 for e in d), note=fill(COMPARISON_NOTES[label], {})))

    add("(2.1.7) M_rho", [], [f"rho_{a}" for a in AXES], sp.diag(dx, dy, dz))
    add("(2.1.7) M_tau", [26], [f"tau_{a}" for a in AXES], -sp.eye(3))
    add("(2.1.12) M_delta", [27, 28, 29], ["delta1", "delta2", "delta3"],
        M([[0, 0, 0], [0, dx, -dz], [-dx, 0, 0]]))
    add("§2.2 item 2 (δ)", [29], ["delta1", "delta2", "delta3"],
        M([[dx, 0, 0], [0, dx, dx], [0, 0, 0]]))
    add("(2.1.19) M_theta", [], ["beta0", "gamma0", "alpha0"], skewW)
    add("§2.2 item 3 (α0 β0 γ0)", [], ["alpha0", "beta0", "gamma0"],
        M([[-dy, 0, dz], [dx, -dz, 0], [0, dy, -dx]]))
    add("(2.1.20) M_omega_tau", [], [f"omega_tau_{a}" for a in AXES], t * skewW)
    add("§2.2 item 4 (ω_τ)", [33], [f"omega_tau_{a}" for a in AXES], skewW)
    # (2.1.21) first formula: ΔB with its printed entries (subscripts τ read as ε); the
    # implied ΔB·Ẇ is compared column by column after writing each entry's integral as the
    # running integral of the printed integrand.
    eps = [p[f"omega_eps_{a}"] for a in AXES]
    dB = M([[0, -eps[2] * Wx, eps[1] * Wy], [eps[2] * Wx, 0, -eps[1] * Wz], [-eps[1] * Wy, eps[0] * Wz, 0]])
    add("(2.1.21) ΔB_ω_ε (first formula)", [34], [f"omega_eps_{a}" for a in AXES],
        (dB * WDOT).jacobian(eps))
    add("(2.1.21) M_ω_ε (second formula)", [34], [f"omega_eps_{a}" for a in AXES],
        M([[0, dz * Wz, -dy * Wx], [-dz * Wz, 0, dx * Wx], [dy * Wz, -dx * Wz, 0]]))
    rho = [p[f"omega_rho_{a}"] for a in AXES]
    dB = M([[0, -rho[2] * Wx, rho[1] * Wy], [rho[2] * Wz, 0, -rho[0] * Wx], [-rho[1] * Wy, rho[0] * Wx, 0]])
    add("(2.1.22) ΔB_ω_ρ (first formula)", [35], [f"omega_rho_{a}" for a in AXES],
        (dB * WDOT).jacobian(rho))
    add("(2.1.22) M_ω_ρ (second formula)", [35], [f"omega_rho_{a}" for a in AXES],
        M([[0, dz * Wy, -dy * Wz], [-dz * Wx, 0, dx * Wz], [dy * Wx, -dx * Wy, 0]]))
    hh = [p[f"omega_h_{a}"] for a in AXES]
    dB = M([[0, -hh[2] * Wy, hh[1] * Wx], [hh[2] * Wz, 0, -hh[0] * Wy], [-hh[1] * Wx, hh[0] * Wy, 0]])
    add("(2.1.23) ΔB_ω_h (first formula)", [36], [f"omega_h_{a}" for a in AXES],
        (dB * WDOT).jacobian(hh))
    add("(2.1.23) M_ω_h (second formula)", [36], [f"omega_h_{a}" for a in AXES],
        M([[0, dz * Wx, -dy * Wy], [-dz * Wy, 0, dx * Wy], [dy * Wy, -dx * Wx, 0]]))
    add("(2.1.24) M_ω_ν (second formula, per g² units)", [37, 38], [f"omega_nu_{a}" for a in AXES],
        M([[0, dz * K, -dy * Kxz], [-dz * K, 0, dx * Kxz], [dy * K, -dx * K, 0]]))
    add("§2.2 item 8 (ω_ν)", [37, 38], [f"omega_nu_{a}" for a in AXES],
        M([[0, dz * K, -dy * L], [-dz * K, 0, dx * L], [dy * K, -dx * K, 0]]))
    for key, lab, mat in (
            ("eps", "§2.2 item 5 (ω_ε)", M([[0, Wz * dz, -Wx * dy], [-Wz * dz, 0, Wx * dx], [Wz * dy, -Wz * dx, 0]])),
            ("rho", "§2.2 item 6 (ω_ρ)", M([[0, Wy * dz, -Wz * dy], [-Wx * dz, 0, Wz * dx], [Wx * dy, -Wy * dx, 0]])),
            ("h", "§2.2 item 7 (ω_h)", M([[0, Wx * dz, -Wy * dy], [-Wy * dz, 0, Wy * dx], [Wy * dy, -Wx * dx, 0]]))):
        add(lab, [], [f"omega_{key}_{a}" for a in AXES], mat)
    return out


def comparisons_markdown(comparisons=None):
    """Markdown table of :func:`text_comparisons`: formula, columns, §4 items, verdict, note."""
    comps = text_comparisons() if comparisons is None else comparisons
    rows = [(c["label"], ", ".join(c["names"]), ", ".join(str(i) for i in c["section4"]) or "—",
             "yes" if c["agrees"] else "**no**", c["note"]) for c in comps]
    return markdown_table(("text formula", "parameters", "§4 items", "agrees with the model", "note"), rows)


# =============================================================================================
# §2.3: Φ kernels and the dimension of r + g
# =============================================================================================
def phi_kernels():
    """(2.3.6)/(2.3.7) kernels against the blocks of Φ(t, τ) = exp(A(t−τ)) to first order in G0.

    Uses :func:`gspnav.model.derivation.g0_approximation` for Φ.  Returns dict of SymPy matrices:
    ``Phi12``, ``Phi22`` (derived, u = t − τ), ``V_W_printed`` = E + ½u³G0 of (2.3.7),
    ``r_kernel_printed`` = E(t−τ) + ⅙(t−t0)³G0 of (2.3.6), their differences, and the scalar
    factors ``V_W_factor``, ``r_kernel_factor`` with difference = factor·G0.
    """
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
    from sympy.physics.units import acceleration, length
    from sympy.physics.units.systems.si import dimsys_SI
    return dict(length=length, acceleration=acceleration,
                equivalent=bool(dimsys_SI.equivalent_dims(length, acceleration)),
                length_deps=dimsys_SI.get_dimensional_dependencies(length),
                acceleration_deps=dimsys_SI.get_dimensional_dependencies(acceleration))
