"""Tests of gspnav.model.derivation: every claimed identity holds (the text comparisons:
tests/errata/test_errata.py)."""

from dataclasses import replace

import numpy as np
import pytest
import sympy as sp

from gspnav.model import derivation as D
from gspnav.model.errors import PARAMETER_NAMES


@pytest.fixture(scope="module")
def identities():
    """Every identity the derivation claims, derived once for the module (not at collection: the
    symbolic derivation takes seconds, and every pytest-xdist worker collects every module)."""
    return D.all_identities()


def test_identity_holds(identities):
    assert len(identities) >= 4 * 30 + 5
    assert len({i.name for i in identities}) == len(identities), "two identities with one name"
    assert [i.name for i in identities if not i.holds()] == []


def test_a_false_identity_is_seen_not_to_hold(identities):
    """The check above can fail: an identity whose right-hand side is changed does not hold."""
    planted = sp.Symbol("planted")
    for i in (identities[0], identities[-1]):
        shift = planted * sp.ones(*i.rhs.shape) if isinstance(i.rhs, sp.MatrixBase) else planted
        assert not replace(i, rhs=i.rhs + shift).holds(), i.name


def test_every_parameter_has_four_closed_form_identities():
    ids = D.closed_form_identities()
    assert len(ids) == 4 * 30
    assert {i.meta["parameter"] for i in ids} == set(PARAMETER_NAMES)


def test_jacobian_against_numeric_model():
    """The symbolic Jacobian equals a central difference of the model with W(t) = polynomials."""
    model, _, _ = D.measurement_model()
    J = D.acceleration_jacobian()
    rng = np.random.default_rng(3)
    coef = rng.integers(-3, 4, size=(3, 3))
    u = sp.Symbol("u")
    lam = {D.W[i].func: sp.Lambda(u, sum(int(coef[i, k]) * u ** (k + 1) for k in range(3))) for i in range(3)}
    wd = [sp.diff(lam[D.W[i].func](D.s), D.s) for i in range(3)]
    lam[D.B2[0].func] = sp.Lambda(u, sp.integrate(wd[0] * wd[1], (D.s, 0, u)))
    lam[D.B2[1].func] = sp.Lambda(u, sp.integrate(wd[1] * wd[2], (D.s, 0, u)))
    tval = sp.Rational(7, 10)

    def evaluate(expr):
        for f, g in lam.items():
            expr = expr.replace(f, g)
        return float(expr.doit().subs(D.t, tval).evalf())

    h = 1e-6
    for j in rng.choice(30, 6, replace=False):
        jnum = np.array([evaluate(J[i, j]) for i in range(3)])
        plus = model.subs({D.P[k]: (h if k == j else 0) for k in range(30)})
        minus = model.subs({D.P[k]: (-h if k == j else 0) for k in range(30)})
        fd = np.array([evaluate(plus[i] - minus[i]) for i in range(3)]) / (2 * h)
        np.testing.assert_allclose(fd, jnum, rtol=1e-6, atol=1e-9)


def test_drift_couplings_read_off_listing():
    th = D.drift_angle_jacobian()
    idx = PARAMETER_NAMES.index
    Wx, Wy, Wz = D.W
    assert th[0, idx("omega_rho_x")] == Wx and th[0, idx("omega_eps_x")] == Wz and th[0, idx("omega_h_x")] == Wy
    assert th[1, idx("omega_rho_y")] == Wy and th[1, idx("omega_eps_y")] == Wz and th[1, idx("omega_h_y")] == Wx
    assert th[2, idx("omega_rho_z")] == Wz and th[2, idx("omega_eps_z")] == Wx and th[2, idx("omega_h_z")] == Wy
    assert th[0, idx("omega_nu_x")] == D.B2[0] and th[2, idx("omega_nu_z")] == D.B2[1]
    assert th[0, idx("beta0")] == 1 and th[1, idx("gamma0")] == 1 and th[2, idx("alpha0")] == 1
    assert th[0, idx("omega_tau_x")] == D.t


def test_thesis_g0_printed_is_not_derivable():
    g = D.thesis_g0()
    assert g["derived"] != g["printed"]
    assert g["derived"] == g["derived"].T and g["printed"] != g["printed"].T


def test_display_helpers():
    J = D.acceleration_jacobian()
    tex = D.columns_latex(J[:, 18:21], ["a", "b", "c"])
    assert tex.startswith(r"\begin{array}{c|ccc} & a & b & c") and "frac{d}" not in tex and r"\dot{W}_z" in tex
    assert D.to_latex(D.P[0]) == r"\alpha_{0}" and D.to_latex(D.P[20]) == r"\omega_{\tau z}"
    with pytest.raises(ValueError, match="matrix"):
        D.columns_latex(J[:, :2], ["a"])
