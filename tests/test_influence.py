"""Tests of gspnav.influence: closed forms, independent methods, finite differences of the injection."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from gspnav import earth, errors, gravity, influence, injection, trajectory


@pytest.fixture(scope="module")
def flight():
    return trajectory.load_reference()


@pytest.fixture(scope="module")
def H(flight):
    return influence.influence_functions(flight)


def _short(flight, n=1500):
    return trajectory.Flight(t=flight.t[:n], wdot=flight.wdot[:n], r=flight.r[:n], v=flight.v[:n],
                             dt=flight.dt, site=flight.site)


def test_shape_and_finite(H, flight):
    assert H.shape == (flight.n, 6, 30)
    assert np.all(np.isfinite(H))
    np.testing.assert_array_equal(H[0, :3], 0.0)
    np.testing.assert_array_equal(H[0, 3:, 27:], np.eye(3))


def test_bias_closed_form_gravity_off(flight):
    Hn = influence.influence_functions(flight, gravity=False)
    t = flight.t
    for k, j in enumerate(range(24, 27)):
        np.testing.assert_allclose(Hn[:, 3 + k, j], t, rtol=1e-12, atol=1e-12)         # v = τ t
        np.testing.assert_allclose(Hn[:, k, j], 0.5 * t ** 2, rtol=1e-12, atol=1e-9)    # r = ½ τ t²
        others = [i for i in range(6) if i not in (k, 3 + k)]
        np.testing.assert_array_equal(Hn[:, others, j], 0.0)


def test_scale_factor_and_dv0_gravity_off(flight):
    Hn = influence.influence_functions(flight, gravity=False)
    I = influence.running_integrals(flight)
    for k in range(3):
        np.testing.assert_allclose(Hn[:, 3 + k, 21 + k], I["W"][:, k], rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(Hn[:, k, 21 + k], I["S"][:, k], rtol=1e-12, atol=1e-7)
        np.testing.assert_allclose(Hn[:, 3 + k, 27 + k], 1.0, rtol=0, atol=1e-15)
        np.testing.assert_allclose(Hn[:, k, 27 + k], flight.t, rtol=1e-12, atol=1e-12)


def test_trapezoid_timing_matches_listing_closed_forms(flight):
    """Gravity-free H with the trapezoidal drift angle vs the listing's DW_*/DR_* (independent route)."""
    Hn = influence.influence_functions(flight, timing="trapezoid", gravity=False)
    dw, dr = influence.listing_closed_forms(flight)
    for rows, ref in ((slice(3, 6), dw), (slice(0, 3), dr)):
        scale = np.abs(ref).max(axis=(0, 1))
        err = np.abs(Hn[:, rows] - ref).max(axis=(0, 1)) / scale
        assert err.max() < 1e-4, err


def test_scan_equals_sequential_loop(flight):
    f = _short(flight, 2000)
    Hs = influence.influence_functions(f)
    dW = influence.apparent_velocity_jacobian(f)
    G = influence.gravity_gradient_along(f)
    x = np.zeros((6, 30))
    x[3 + np.arange(3), [27, 28, 29]] = 1.0
    out = [x]
    for n in range(1, f.n):
        V = x[3:] + (dW[n] - dW[n - 1]) + f.dt * G[n - 1] @ x[:3]
        R = x[:3] + 0.5 * f.dt * (V + x[3:])
        x = np.vstack([R, V])
        out.append(x)
    out = np.array(out)
    np.testing.assert_allclose(Hs, out, rtol=1e-12, atol=1e-12 * np.abs(out).max())


def test_block_scan_block_size_invariant(flight):
    f = _short(flight, 1234)
    J = influence.acceleration_jacobian(f)
    du = (J[1:] + J[:-1]) * (0.5 * f.dt)
    G = influence.gravity_gradient_along(f)[:-1]
    x0 = np.random.default_rng(0).standard_normal((6, 30))
    ref = influence._block_scan(G, du, x0, f.dt, block=1)
    for L in (7, 35, 1233, 5000):
        np.testing.assert_allclose(influence._block_scan(G, du, x0, f.dt, block=L), ref,
                                   rtol=1e-12, atol=1e-12 * np.abs(ref).max())


def test_scan_form_is_the_emitted_step_in_other_coordinates(flight):
    G = influence.gravity_gradient_along(flight)[::500]
    M = influence._ns.step_jacobian(np.full(len(G), flight.dt), G)
    T, Ms = influence.scan_form(flight.dt, G)
    np.testing.assert_allclose(T @ M @ np.linalg.inv(T), Ms, rtol=0, atol=1e-15)
    c = np.concatenate([0.5 * flight.dt * np.eye(3), np.eye(3)])     # forcing [Δt/2 E; E]
    np.testing.assert_allclose(T @ c, np.concatenate([np.zeros((3, 3)), np.eye(3)]), atol=1e-15)


def test_continuous_variational_equations(flight, H):
    """Independent: δr' = δW + e, e' = G δr (δv = δW + e) by DOP853 on splines of δW and G."""
    Ht = influence.influence_functions(flight, timing="trapezoid")
    dW = influence.apparent_velocity_jacobian(flight, timing="trapezoid")
    dW[:, :, 27:] = np.eye(3)                       # dv0 as an initial velocity
    G = gravity.gravity_gradient(flight.r, spin_axis=earth.spin_axis(flight.site))
    sW = CubicSpline(flight.t, dW.reshape(flight.n, -1))
    sG = CubicSpline(flight.t, G.reshape(flight.n, 9))

    def rhs(t, y):
        r = y[:90].reshape(3, 30)
        return np.concatenate([sW(t) + y[90:], (sG(t).reshape(3, 3) @ r).ravel()])

    sol = solve_ivp(rhs, (flight.t[0], flight.t[-1]), np.zeros(180), method="DOP853",
                    rtol=1e-10, atol=1e-12, t_eval=flight.t[::50])
    r = sol.y[:90].T.reshape(-1, 3, 30)
    v = dW[::50] + sol.y[90:].T.reshape(-1, 3, 30)
    ref = np.concatenate([r, v], axis=1)
    approx = Ht[::50]
    rel = np.abs(approx - ref).max(axis=(0, 1)) / np.abs(ref).max(axis=(0, 1))
    assert rel.max() < 1e-3, rel


def test_gravity_gradient_generated_equals_gspnav_gravity(flight):
    G = influence.gravity_gradient_along(flight)
    np.testing.assert_allclose(G, gravity.gravity_gradient(flight.r, spin_axis=earth.spin_axis(flight.site)),
                               rtol=1e-11, atol=1e-20)


@pytest.mark.parametrize("timing, tol", [("listing", 1e-4), ("trapezoid", 1e-3)])
def test_finite_differences_of_the_injection(flight, timing, tol):
    """Every column agrees with central differences of the nonlinear injection + navigation."""
    Hh = influence.influence_functions(flight, timing=timing)
    p3 = errors.LISTING_3SIGMA_VECTOR
    P = np.concatenate([np.diag(p3), -np.diag(p3)])
    r, v = injection.simulate_telemetry(flight, P)
    fd = np.concatenate([r[:30] - r[30:], v[:30] - v[30:]], axis=2) / (2 * p3[:, None, None])
    fd = np.moveaxis(fd, 0, -1)
    ref = influence.influence_functions(flight)          # listing timing = the injection's default
    rel = np.abs(fd - Hh).max(axis=(0, 1)) / np.abs(ref).max(axis=(0, 1))
    assert rel.max() < tol, rel


def test_linearity_at_3sigma(flight, H):
    """All 30 errors at +3σ together: z = reference − telemetry ≈ −H p to second order."""
    p = errors.LISTING_3SIGMA_VECTOR
    r, v = injection.simulate_telemetry(flight, p)
    z = np.concatenate([flight.r - r, flight.v - v], axis=1)
    Hp = H @ p
    assert np.abs(z + Hp).max(axis=0).max() / np.abs(Hp).max() < 1e-3


def test_g0_approximation_properties(flight, H):
    Hg = influence.influence_functions_g0(flight, g0=np.zeros((3, 3)))
    Hn = influence.influence_functions(flight, gravity=False)
    rel = influence.relative_difference(Hg, Hn)
    assert rel["position"].max() < 1e-4 and rel["velocity"].max() < 1e-4
    G0 = influence.thesis_g0()
    np.testing.assert_allclose(np.diag(G0) / G0[1, 1], [-0.5, 1, -0.5])
    assert G0[1, 1] == pytest.approx(2 * 1.536e-6, rel=1e-3)
    d = influence.relative_difference(influence.influence_functions_g0(flight), H)
    assert d["position"].shape == (30,) and np.all(np.isfinite(d["position"]))


def test_bad_timing_raises(flight):
    with pytest.raises(ValueError, match="timing"):
        influence.influence_functions(flight, timing="euler")
    with pytest.raises(ValueError, match="kind"):
        influence.thesis_g0("bogus")
