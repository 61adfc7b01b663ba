"""Influence functions H = ∂(on-board r, v)/∂p of the 30 errors along a flight.

Built from the code that :mod:`gspnav.regen.derive` emitted from :mod:`gspnav.model.derivation`:

1. drift-angle integrals ∫1, ∫Ẇ, ∫ẆxẆy, ∫ẆyẆz (:func:`drift_angle_integrals`), with the
   timing of the injection (``"listing"``: ``Σ_{k≤n} f_k Δt`` as the listing's
   ``Al_t(n) = Al_t(n-1)·Al_tn(n)``; ``"trapezoid"``: cumulative trapezoid, θ(0) = 0);
2. the acceleration Jacobian ∂ẇ/∂p (N, 3, 30)
   (:func:`gspnav.model.generated.influence_integrands.acceleration_jacobian`);
3. its increments by the trapezoid, δΔW_n = (J_{n-1} + J_n) Δt/2 (the on-board apparent
   velocity, listing ``Wp``);
4. the exact linearization of the on-board navigation step (listing Г.3, thesis (2.3.1)):
   (δR_n, δV_n) = M_n (δR_{n-1}, δV_{n-1}) + [Δt/2 E; E] δΔW_n, with
   M_n = [[E + Δt²G/2, ΔtE], [ΔtG, E]] and G = ∂g/∂r (J2) at the reference R_{n-1}
   (:func:`gspnav.model.generated.navigation_step.step_jacobian`,
   :func:`gspnav.model.generated.gravity_gradient.gravity_gradient`); δR_0 = 0, δV_0 = dv0.

The recursion of step 4 is truly sequential in time: M_n comes vectorized from the emitted
code, and the step loop is one small compiled kernel (numba, cached on disk after its first
compilation) that runs over time with the 30 columns innermost.  Tests check it against a
plain Python loop, against the emitted M one step at a time, and against DOP853 on the
continuous variational equations.

Sign convention: H is the derivative of the on-board (telemetry) solution; the listing's
measurement ``dRV = RV − RVp`` (reference − telemetry) is ≈ −H p.

Also here: the listing's running integrals and closed forms (Г.1), and the thesis's
constant-G0, first-order-Φ approximation (§2.3) for comparison.
"""

import numba
import numpy as np

from gspnav.base import checks
from gspnav.base import listing_constants as _listing
from gspnav.model import earth
from gspnav.model.errors import INDEX, N_PARAMETERS
from gspnav.model.flight import Flight
from gspnav.model.generated import gravity_gradient as _gg
from gspnav.model.generated import influence_integrands as _ii
from gspnav.model.generated import navigation_step as _ns
from gspnav.model.platform import TIMINGS  # the drift-angle timing: one definition, the platform model's

#: Row order of the influence functions (axis 1 of ``H``, shape (N, 6, 30)): position, velocity.
ROWS = ("r_x", "r_y", "r_z", "v_x", "v_y", "v_z")
_DV0 = [INDEX["dv0_x"], INDEX["dv0_y"], INDEX["dv0_z"]]


def _check_timing(timing):
    checks.option(timing, "timing", TIMINGS)


def cumtrapz(f, dt, axis=0):
    """Cumulative trapezoid from 0 along ``axis`` (first value 0), the listing's running integral.

    ``F_n = F_{n-1} + (f_{n-1} + f_n) dt/2`` (listing Г.1 ``S(i,:)=S(i-1,:)+0.5*(...)*dt``).
    """
    f = np.moveaxis(np.asarray(f, dtype=float), axis, 0)
    out = np.empty_like(f)
    out[0] = 0.0
    np.cumsum((f[1:] + f[:-1]) * (0.5 * dt), axis=0, out=out[1:])
    return np.moveaxis(out, 0, axis)


def _flight_arrays(flight):
    if not isinstance(flight, Flight):
        raise ValueError(f"flight: must be a gspnav.model.flight.Flight (validated, read-only), "
                         f"got {type(flight).__name__}")
    t = np.asarray(flight.t, dtype=float)
    wdot = np.asarray(flight.wdot, dtype=float)
    dt = float(flight.dt)
    if t.ndim != 1 or wdot.shape != (t.size, 3) or t.size < 2:
        raise ValueError(f"flight: need t (N,) and wdot (N, 3) with N >= 2, got {t.shape}, {wdot.shape}")
    return t, wdot, dt


def drift_angle_integrals(flight, timing="listing"):
    """The running integrals that make the drift angles: ∫1, ∫Ẇ, ∫ẆxẆy, ∫ẆyẆz.

    Parameters
    ----------
    flight : gspnav.model.flight.Flight
    timing : {"listing", "trapezoid"}
        ``"listing"``: ``Σ_{k=0..n} f(t_k) Δt`` (the listing's product includes the sample's
        own increment and starts at t_0, see :mod:`gspnav.model.platform`); ``"trapezoid"``:
        cumulative trapezoid from 0.

    Returns
    -------
    int_1 : (N,), int_wdot : (N, 3), int_wdot_xy : (N,), int_wdot_yz : (N,)
    """
    _check_timing(timing)
    _, wdot, dt = _flight_arrays(flight)
    f = np.empty((wdot.shape[0], 6))
    f[:, 0] = 1.0
    f[:, 1:4] = wdot
    f[:, 4] = wdot[:, 0] * wdot[:, 1]
    f[:, 5] = wdot[:, 1] * wdot[:, 2]
    if timing == "listing":
        F = np.cumsum(f * dt, axis=0)
    else:
        F = cumtrapz(f, dt)
    return F[:, 0], F[:, 1:4], F[:, 4], F[:, 5]


def acceleration_jacobian(flight, timing="listing"):
    """∂ẇ_TM/∂p along the flight, (N, 3, 30) (thesis §2.1 M matrices, per SI unit)."""
    _, wdot, _ = _flight_arrays(flight)
    return _ii.acceleration_jacobian(wdot, *drift_angle_integrals(flight, timing))


def apparent_velocity_jacobian(flight, timing="listing"):
    """∂W_TM/∂p, (N, 3, 30): the trapezoid of :func:`acceleration_jacobian` (listing ``Wp``).

    The dv0 columns are zero here (dv0 is not an apparent-velocity error).
    """
    _, _, dt = _flight_arrays(flight)
    return cumtrapz(acceleration_jacobian(flight, timing), dt)


def gravity_gradient_along(flight, r_m=None):
    """J2 gravity gradient (N, 3, 3) at the flight's positions (generated code, PZ-90 constants)."""
    r = np.asarray(flight.r if r_m is None else r_m, dtype=float)
    return _gg.gravity_gradient(r, earth.GM_M3PS2, earth.J2, earth.A_M, earth.spin_axis(flight.site))


# Compiled (or loaded from numba's on-disk cache) when the module is imported, not on the
# first call: the explicit signature makes the first call after import as fast as the others.
@numba.njit("void(f8[:, :, ::1], f8[:, :, ::1], f8[:, ::1], f8, b1, f8[:, :, ::1])", cache=True, nogil=True)
def _recursion_kernel(M, f, x0, dt, rate, out):  # pragma: no cover - compiled; tested through callers
    """x_n = M_{n-1} x_{n-1} + [Δt/2·u_n; u_n] for n = 1..N-1, x_0 = x0, written into ``out``.

    M : (N-1, 6, 6), f : (N, 3, K) if ``rate`` (then u_n = (f_{n-1} + f_n) Δt/2, the trapezoid
    of the listing's ``Wp``) else (N-1, 3, K) (u_n = f_{n-1}), x0 : (6, K), out : (N, 6, K).
    Innermost loop over the K columns (contiguous); structural zeros of M are skipped.
    """
    n, K = out.shape[0], out.shape[2]
    hdt = 0.5 * dt
    out[0] = x0
    for s in range(1, n):
        Ms = M[s - 1]
        prev = out[s - 1]
        cur = out[s]
        for i in range(3):
            for k in range(K):
                if rate:
                    u = (f[s - 1, i, k] + f[s, i, k]) * hdt
                else:
                    u = f[s - 1, i, k]
                cur[i, k] = hdt * u
                cur[3 + i, k] = u
        for i in range(6):
            for j in range(6):
                m = Ms[i, j]
                if m != 0.0:
                    for k in range(K):
                        cur[i, k] += m * prev[j, k]


def _recursion(flight, f, x0, gravity, r_m, rate):
    """Step matrices from the emitted code, then the compiled sequential recursion."""
    t, _, dt = _flight_arrays(flight)
    checks.option(gravity, "gravity", (True, False))
    K = f.shape[-1]
    x0 = np.zeros((6, K)) if x0 is None else np.asarray(x0, dtype=float)
    if x0.shape != (6, K) or not np.all(np.isfinite(x0)):
        raise ValueError(f"x0: must be a finite (6, {K}) array, got shape {x0.shape}")
    if gravity:
        G = gravity_gradient_along(flight, r_m)[:-1]                # at R_{n-1}
    else:
        G = np.zeros((t.size - 1, 3, 3))
    M = _ns.step_jacobian(dt, G)                                    # emitted (thesis (2.3.1))
    out = np.empty((t.size, 6, K))
    # the kernel's signature takes writable C arrays (copies only of read-only or strided inputs)
    _recursion_kernel(M, np.require(f, float, ("C", "W")), np.require(x0, float, ("C", "W")), dt, bool(rate), out)
    return out


def propagate(flight, dW, x0=None, gravity=True, r_m=None, du=None):
    """Propagate apparent-velocity errors through the linearized on-board navigation.

    Parameters
    ----------
    flight : gspnav.model.flight.Flight
    dW : (N, 3, K) apparent-velocity error (∂W/∂p per column), m/s per unit; may be
        ``None`` if ``du`` is given
    x0 : (6, K), optional
        Initial (δR_0, δV_0); default zero.
    gravity : bool
        ``False`` drops the gradient (G = 0): then δV = δV_0 + δW and δR = its trapezoid.
    r_m : (N, 3), optional
        Positions where G is evaluated (default ``flight.r``, the error-free on-board solution).
    du : (N-1, 3, K), optional
        The increments δΔW_n directly (saves a cumulative sum and a difference).

    Returns
    -------
    (N, 6, K) rows (δr_x, δr_y, δr_z, δv_x, δv_y, δv_z)
    """
    t, _, _ = _flight_arrays(flight)
    if du is None:
        du = np.diff(np.asarray(dW, dtype=float), axis=0)           # δΔW_n, n = 1..N-1
    du = checks.array(du, "du" if dW is None else "dW")
    if du.ndim != 3 or du.shape[:2] != (t.size - 1, 3):
        raise ValueError(f"du: must have shape ({t.size - 1}, 3, K), got {du.shape}")
    return _recursion(flight, du, x0, gravity, r_m, rate=False)


def influence_functions(flight, timing="listing", gravity=True):
    """H = ∂[r_x, r_y, r_z, v_x, v_y, v_z]_TM/∂p along the flight, SI per SI unit.

    Parameters
    ----------
    flight : gspnav.model.flight.Flight
        ``t`` (N,), ``wdot`` (N, 3), ``r`` (N, 3) (reference = error-free on-board solution),
        ``dt``, ``site``.
    timing : {"listing", "trapezoid"}
        Drift-angle timing, as in :func:`gspnav.model.injection.simulate_telemetry` (whose
        default, ``"listing"``, it matches).
    gravity : bool
        Include the gravity-gradient feedback δv̇ = δẇ + G δr (default); ``False`` gives the
        listing's gravity-free ``DR_*``/``DW_*`` (+ dv0).

    Returns
    -------
    H : ndarray, shape (N, 6, 30)
        Columns in :data:`gspnav.model.errors.PARAMETER_NAMES` order; rows :data:`ROWS`.
        The listing's measurement is ``z = reference − telemetry ≈ −H p``.
    """
    J = acceleration_jacobian(flight, timing)
    x0 = np.zeros((6, N_PARAMETERS))
    x0[3 + np.arange(3), _DV0] = 1.0                                # δV_0 = dv0
    # δΔW_n = (J_{n-1} + J_n) Δt/2 (trapezoid, listing Wp) is formed inside the recursion
    return _recursion(flight, J, x0, gravity, None, rate=True)


# ------------------------------------------------------------------ the listing's closed forms
def running_integrals(flight):
    """The listing's running integrals (Г.1), cumulative trapezoid from the flight's Ẇ.

    Returns
    -------
    dict of ndarrays: ``W`` (N, 3), ``S``, ``S1`` (N, 3), ``B1`` (N, 3), ``B2`` (N, 2),
    ``B3`` (N, 5), ``L1`` (N, 3), ``L2`` (N, 3), ``L3`` (N, 3), ``L11`` (N, 5)
    (definitions in :data:`gspnav.model.derivation.RUNNING_INTEGRALS`).
    """
    _, wd, dt = _flight_arrays(flight)
    W = cumtrapz(wd, dt)
    S = cumtrapz(W, dt)
    S1 = cumtrapz(S, dt)
    B1 = cumtrapz(np.stack([W[:, 1] * wd[:, 2], W[:, 0] * wd[:, 2], W[:, 0] * wd[:, 1]], axis=1), dt)
    B2 = cumtrapz(np.stack([wd[:, 0] * wd[:, 1], wd[:, 1] * wd[:, 2]], axis=1), dt)
    B3 = cumtrapz(np.stack([wd[:, 0] * B2[:, 0], wd[:, 1] * B2[:, 0], wd[:, 2] * B2[:, 0],
                            wd[:, 0] * B2[:, 1], wd[:, 1] * B2[:, 1]], axis=1), dt)
    L1 = cumtrapz(B1, dt)
    L2 = cumtrapz(np.stack([W[:, 0] * W[:, 2], W[:, 1] * W[:, 2], W[:, 0] * W[:, 1]], axis=1), dt)
    L3 = cumtrapz(W ** 2, dt)
    L11 = cumtrapz(B3, dt)
    return dict(W=W, S=S, S1=S1, B1=B1, B2=B2, B3=B3, L1=L1, L2=L2, L3=L3, L11=L11)


def listing_closed_forms(flight):
    """The listing's gravity-free influence functions: (``DW`` (N, 3, 30), ``DR`` (N, 3, 30)), per SI unit."""
    t, _, _ = _flight_arrays(flight)
    ri = running_integrals(flight)
    dw = _ii.velocity_closed_form(t, ri["W"], ri["S"], ri["B1"], ri["B3"])
    dr = _ii.position_closed_form(t, ri["S"], ri["S1"], ri["L1"], ri["L2"], ri["L3"], ri["L11"])
    return dw, dr


# ------------------------------------------------------------------ thesis §2.3 G0 approximation
def thesis_g0(kind="thesis", flight=None):
    """Constant gradient G0 (3, 3) of thesis §2.3.

    kind : ``"thesis"`` λ·diag(−1, 2, −1), λ = μ/a³ (= 1.536e-6 1/s², the text's 1.54e-6;
    (2.3.3) as derived - the printed third row (2, 2, −1) is a misprint, §4 item 41);
    ``"printed"`` λ·[[−1,0,0],[0,2,0],[2,2,−1]] as printed; ``"launch"``: the full J2 G at
    the flight's launch point (needs ``flight``).
    """
    lam = earth.GM_M3PS2 / earth.A_M ** 3
    if kind == "thesis":
        return lam * np.diag([-1.0, 2.0, -1.0])
    if kind == "printed":
        return lam * np.array(_listing.G0_FACTOR_PRINTED)
    if kind == "launch":
        if flight is None:
            raise ValueError("flight: required for kind='launch'")
        return gravity_gradient_along(flight)[0]
    raise ValueError(f"kind: must be 'thesis', 'printed' or 'launch', got {kind!r}")


def influence_functions_g0(flight, g0="thesis", timing="listing"):
    """H by the thesis's first-order-Φ formulas with constant G0, (N, 6, 30).

    Thesis (2.3.8)-(2.3.12): δV = ∫M + G0 ∭M, δR = ∬M + G0 ∫∫∫∫M (repeated cumulative
    trapezoids of the acceleration Jacobian M), and for the initial velocity (2.3.7)
    V_V0 = E + ½t²G0, r_V0 = Et + ⅙t³G0.

    Parameters
    ----------
    g0 : str or (3, 3) array
        See :func:`thesis_g0`, or an explicit matrix.
    """
    t, _, dt = _flight_arrays(flight)
    G0 = thesis_g0(g0, flight) if isinstance(g0, str) else np.asarray(g0, dtype=float)
    M = acceleration_jacobian(flight, timing)
    I1 = cumtrapz(M, dt)
    I2 = cumtrapz(I1, dt)
    I3 = cumtrapz(I2, dt)
    I4 = cumtrapz(I3, dt)
    for k, j in enumerate(_DV0):                                     # impulse at t = 0
        I1[:, k, j] += 1.0
        I2[:, k, j] += t
        I3[:, k, j] += t ** 2 / 2
        I4[:, k, j] += t ** 3 / 6
    H = np.empty((t.size, 6, N_PARAMETERS))
    H[:, :3] = I2 + np.einsum("ij,njk->nik", G0, I4)
    H[:, 3:] = I1 + np.einsum("ij,njk->nik", G0, I3)
    return H


def relative_difference(H_approx, H_ref, t_s=None, t_max_s=None):
    """Per-column error of an approximation, relative to the column's maximum magnitude.

    Parameters
    ----------
    H_approx, H_ref : (N, 6, 30)
    t_s : (N,), optional, with ``t_max_s``: only samples with t ≤ t_max_s.

    Returns
    -------
    dict: ``position`` (30,) = max_t |ΔH_r| / max_t |H_r| (max over the 3 position rows),
    ``velocity`` (30,) likewise, ``position_abs`` (30,) m per unit, ``velocity_abs`` (30,).
    """
    A, R = checks.array(H_approx, "H_approx"), checks.array(H_ref, "H_ref")
    if A.shape != R.shape or A.ndim != 3 or A.shape[1] != 6:
        raise ValueError(f"H_approx: expected the shape (N, 6, K) of H_ref {R.shape}, got {A.shape}")
    if t_s is not None and t_max_s is not None:
        t_max_s = checks.real(t_max_s, "t_max_s")
        t_s = checks.array(t_s, "t_s", shape=(A.shape[0],))
        keep = t_s <= t_max_s
        A, R = A[keep], R[keep]
    out = {}
    for name, sl in (("position", slice(0, 3)), ("velocity", slice(3, 6))):
        d = np.abs(A[:, sl] - R[:, sl]).max(axis=(0, 1))
        ref = np.abs(R[:, sl]).max(axis=(0, 1))
        out[name] = np.divide(d, ref, out=np.zeros_like(d), where=ref > 0)
        out[name + "_abs"] = d
    return out


def g0_error_summary(flight, g0="thesis", t_marks_s=(295.5,), timing="listing"):
    """How far the thesis's constant-G0 approximation is from the full H, per column.

    Returns
    -------
    dict with ``H`` (full), ``H_g0`` (approximation), ``H_nograv`` (G = 0) and, for each
    horizon (``"flight"`` and ``"t<=<mark>"``), the :func:`relative_difference` of the
    approximation and of dropping gravity altogether.
    """
    marks = [checks.real(m, f"t_marks_s[{i}]") for i, m in enumerate(t_marks_s)]
    H = influence_functions(flight, timing=timing)
    Hg = influence_functions_g0(flight, g0=g0, timing=timing)
    Hn = influence_functions(flight, timing=timing, gravity=False)
    t = np.asarray(flight.t)
    out = dict(H=H, H_g0=Hg, H_nograv=Hn, horizons={})
    for label, tmax in [("flight", None)] + [(f"t<={m:g} s", m) for m in marks]:
        out["horizons"][label] = dict(g0=relative_difference(Hg, H, t, tmax),
                                      no_gravity=relative_difference(Hn, H, t, tmax))
    return out


