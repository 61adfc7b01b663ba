"""Error injection: the on-board (telemetry, "TMS") navigation solution for given instrument errors.

This is the listing's *nonlinear* truth model (Appendix Г, block Г.3, "Формирование кажущейся
скорости с добавлением ИО и решение НЗ"), not the sum of influence functions::

    dDWp_(n,:) = dDW(n,2:4) .* (1+dro') + dtau';                       % scale factor, bias
    om_x(n) = dOMro(1)*dDWp_(n,1)*dt + dOMeps(1)*dDWp_(n,3)*dt + dOMh(1)*dDWp_(n,2)*dt
              + dOMnu(1)*dDWp_(n,1)*dDWp_(n,2)*dt + dOMtau(1)*dt;
    om_y(n) = dOMro(2)*dDWp_(n,2)*dt + dOMeps(2)*dDWp_(n,3)*dt + dOMh(2)*dDWp_(n,1)*dt
              + dOMnu(2)*dDWp_(n,1)*dDWp_(n,2)*dt + dOMtau(2)*dt;
    om_z(n) = dOMro(3)*dDWp_(n,3)*dt + dOMeps(3)*dDWp_(n,1)*dt + dOMh(3)*dDWp_(n,2)*dt
              + dOMnu(3)*dDWp_(n,2)*dDWp_(n,3)*dt + dOMtau(3)*dt;
    Al_tn(:,:,n) = [1 -om_z om_y; om_z 1 -om_x; -om_y om_x 1];          % I + [om]x
    Al_t(:,:,n)  = Al_t(:,:,n-1) * Al_tn(:,:,n);     Al_t(:,:,1) = Al0 * Al_tn(:,:,1);
    dDWp(n,:)    = Al_t(:,:,n) * Del * dDWp_(n,:)';
    Al0 = [1 -dABG(1) dABG(3); dABG(1) 1 -dABG(2); -dABG(3) dABG(2) 1];  % I + [theta0]x
    Del = [1 0 dD(1); dD(2) 1 dD(3); 0 0 1];
    Vp(1,:) = ... + dV0;                                                  % initial velocity

followed by the trapezoid for the apparent velocity and the navigation recursion of the
reference (:mod:`gspnav.navigation`): either step by step on the absolute position by
:func:`gspnav.navigation.integrate` (``integrator="sequential"``), or — the default — the
same discrete equations written for the deviation from the reference and run by a compiled
kernel (:func:`propagate_deviation`, ``integrator="deviation"``), equal to the sequential
solution to its rounding (≈3e-8 m, 3e-11 m/s on the reference flight) and far faster.

Conventions
-----------
* Parameters in SI, in :data:`gspnav.errors.PARAMETER_NAMES` order; a value is *actual minus
  nominal* (what the on-board algorithm ignores): it is *added* to the instrument output.
* ``Al0 = I + [θ0]×`` with ``θ0 = (β0, γ0, α0)``: α0 is the initial platform angle about the
  launch z axis, β0 about x, γ0 about y (read off the listing's ``Al0``; the drift increments
  ``om`` are about x, y, z in the same way).
* The platform matrix maps the ideal (launch-axes) apparent acceleration to the one the
  platform-mounted accelerometers measure and the computer integrates as if it were in launch
  axes.

The listing's one-sample timing
-------------------------------
``om(n)`` is computed from the sample at ``t_n`` and applied at the same ``n``, and the
product starts with ``Al_tn(1)`` at ``t_1 = 0``.  Hence (0-based index ``i``, ``t_i = i dt``)
the drift angle used at ``t_i`` is ``Σ_{k=0..i} ω(t_k) dt`` — a right-endpoint rectangle rule
plus the extra term ``ω(t_0) dt``: the platform is already drifted by one cycle at lift-off
and the angle leads the true ``∫_0^{t_i} ω dt`` by ``≈ dt (ω(t_0) + ω(t_i))/2``.  For a
constant drift that is a constant angle ``ω dt`` (0.0033″ for ω_τ = 0.055″/s): negligible
against α0, β0, γ0, and a relative error ``dt/t`` of the drift angle itself.  ``timing =
"trapezoid"`` replaces the increments by ``(ω(t_{k-1}) + ω(t_k)) dt / 2`` for ``k ≥ 1`` and
``0`` at ``k = 0``, i.e. the trapezoidal drift angle ``θ(t_0) = 0``.

Remarks on the listing's model (reproduced as printed)
------------------------------------------------------
* ``(1+drow)`` in the loop is undefined; ``(1+dro')`` of the first step is meant (§Г.4.4).
* Order of operations: scale factor and bias act on the *launch-axis* components of the
  true ẇ, before misalignment and platform rotation; physically they act on the
  accelerometer (instrument-axis) outputs, ``(I + diag ρ)·Del·A·ẇ + τ``.  The difference is
  second order (ρ·θ ≈ 3e-5 × 5e-4).
* The g-dependent drifts are driven by the scale/bias-*corrupted* ``dDWp_`` instead of the
  true specific force (again second order: ρ·ω, τ·ω).
* ω_ν couples x and y with the *same* product ``Ẇx·Ẇy`` (so do the text and §2.2) and z
  with ``Ẇy·Ẇz``, where (2.1.24) has ``Ẇx·Ẇz`` (§4 item 38); the listing is reproduced.
* ``Al0`` and ``Al_tn`` are first-order matrices, not rotations: ``Al0`` changes lengths by
  ``≈ |θ0|²/2`` (1.2e-7 for γ0 = 102″, ~1e-3 m/s on 8 km/s) — see ``model="exact"``.
* The listing's loop ``for k=1:16:(max(size(dDW))-16)`` stops at the last full block of 16
  cycles (up to 15 samples before the end of the data are not simulated); here every
  sample is.

Evaluation of the ordered product
---------------------------------
The listing multiplies ~9000 near-identity matrices sequentially, ``Al_t(n) = Al_t(n−1)·Al_tn(n)``.
Writing ``I + D_k`` for the factors and ``S_i = Π_{k≤i}(I + D_k) − I`` for the small part,

    S_i = S_{i−1} + D_i + S_{i−1} D_i,      S_{−1} = 0,

which is the same product, truly sequential in time; it runs in one compiled kernel
(numba) with the small part ``S`` (|S| ≈ 1e-3) accumulated directly, so its rounding is
about ``N·eps·|S|`` ≈ 2e-15 — not the ``N·eps`` ≈ 2e-12 (N ≈ 8800 steps) of multiplying the
whole matrices as the listing does (the test compares both).
``model="listing"`` uses ``D_k = [om_k]×`` and ``Al0 = I + [θ0]×`` exactly as printed (not
orthogonal: ``det(I + [om]×) = 1 + |om|²``, and ``Al0`` stretches vectors by
``sqrt(1 + |θ0|²)`` to first order in the orthogonal part).  ``model="exact"`` uses the proper
rotations ``I + D_k = exp([om_k]×)`` (Rodrigues) and ``Al0 = exp([θ0]×)``; the result is
orthonormal to rounding.  "Exact" refers to the factors only: both models compose them in the
listing's order (each increment multiplied on the right, i.e. taken about the launch-frame
axes rather than the drifted platform axes), a second-order modelling choice of the same size
as the difference between the two models.  ``Del`` (axis non-orthogonality) is not a rotation
in either model.
"""

from __future__ import annotations

from types import MappingProxyType

import numba
import numpy as np

from gspnav import earth
from gspnav import errors as _errors
from gspnav import gravity as _gravity
from gspnav import navigation

__all__ = [
    "MODELS",
    "TIMINGS",
    "INTEGRATORS",
    "simulate_telemetry",
    "measured_wdot",
    "propagate_deviation",
    "reference_residuals",
    "platform_matrix",
    "platform_attitude",
    "drift_increments",
    "ordered_product",
    "ordered_product_sequential",
    "skew",
    "rotation_exp",
]

#: Platform-rotation models: the listing's small-angle matrices, or proper rotations.
MODELS = ("listing", "exact")
#: Drift-angle timing: the listing's (om from sample n applied at n), or the trapezoid.
TIMINGS = ("listing", "trapezoid")
#: Solvers of the navigation recursion: ``gspnav.navigation.integrate`` step by step, or the
#: compiled recursion of the same discrete equations for the deviation.
INTEGRATORS = ("sequential", "deviation")

_I = _errors.INDEX
#: The groups by their listing letters (:data:`gspnav.errors.SLICES`).
_SL = MappingProxyType({k: _errors.SLICES[g] for k, g in (
    ("omega_eps", "drift_eps"), ("omega_h", "drift_h"), ("omega_nu", "drift_nu"), ("omega_rho", "drift_rho"),
    ("omega_tau", "drift_tau"), ("rho", "scale_factor"), ("tau", "bias"), ("dv0", "initial_velocity"))})


# --------------------------------------------------------------------------- small helpers
def skew(w):
    """Cross-product matrix ``[w]×`` (so that ``[w]× u = w × u``).

    Parameters
    ----------
    w : array_like, shape (..., 3)

    Returns
    -------
    ndarray, shape (..., 3, 3)
        ``[[0, −w_z, w_y], [w_z, 0, −w_x], [−w_y, w_x, 0]]`` (listing ``Al_tn − I``).
    """
    w = np.asarray(w, dtype=float)
    out = np.zeros(w.shape[:-1] + (3, 3))
    out[..., 0, 1], out[..., 0, 2] = -w[..., 2], w[..., 1]
    out[..., 1, 0], out[..., 1, 2] = w[..., 2], -w[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -w[..., 1], w[..., 0]
    return out


def _exp_coefficients(phi2):
    """``sin φ/φ`` and ``(1 − cos φ)/φ²`` from ``φ²``, accurate for tiny φ."""
    phi = np.sqrt(phi2)
    small = phi2 < 1e-6
    with np.errstate(invalid="ignore", divide="ignore"):
        a = np.where(small, 1.0 - phi2 / 6.0 + phi2 * phi2 / 120.0, np.sin(phi) / np.where(small, 1.0, phi))
        b = np.where(small, 0.5 - phi2 / 24.0 + phi2 * phi2 / 720.0,
                     (1.0 - np.cos(phi)) / np.where(small, 1.0, phi2))
    return a, b


def rotation_exp(w, minus_identity=False):
    """Rotation matrix ``exp([w]×)`` by Rodrigues' formula (orthonormal).

    Parameters
    ----------
    w : array_like, shape (..., 3)
        Rotation vector, rad.
    minus_identity : bool
        Return ``exp([w]×) − I`` (keeps full relative precision for tiny angles).

    Returns
    -------
    ndarray, shape (..., 3, 3)
    """
    w = np.asarray(w, dtype=float)
    K = skew(w)
    a, b = _exp_coefficients(np.einsum("...i,...i->...", w, w))
    D = a[..., None, None] * K + b[..., None, None] * (K @ K)
    return D if minus_identity else D + np.eye(3)


# --------------------------------------------------------------------------- the model
def _as_error_array(errors):
    """(30,) or (B, 30) SI array from a mapping or array; ValueError naming ``errors``."""
    if hasattr(errors, "keys"):
        return _errors.as_vector(errors, name="errors")
    try:
        arr = np.asarray(errors, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"errors: must be a mapping name -> SI value or an array of shape (30,) "
                         f"or (B, 30); got {type(errors).__name__}") from exc
    n = _errors.N_PARAMETERS
    if arr.ndim == 1:
        return _errors.as_vector(arr, name="errors")
    if arr.ndim != 2 or arr.shape[1] != n or arr.shape[0] < 1:
        raise ValueError(f"errors: expected shape ({n},) or (B, {n}) in gspnav.errors.PARAMETER_NAMES "
                         f"order, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[:5].tolist()
        raise ValueError(f"errors: values must be finite; non-finite at [run, parameter] {bad}")
    return arr


def _check_option(name, value, allowed):
    if value not in allowed:
        raise ValueError(f"{name} must be one of {allowed}; got {value!r}")


def _corrupted_wdot(wdot, p):
    """Listing ``dDWp_ = dDW .* (1+dro') + dtau'``: (…, N, 3)."""
    return wdot * (1.0 + p[..., None, _SL["rho"]]) + p[..., None, _SL["tau"]]


def drift_increments(wdot_c, p, dt):
    """Drift-angle increments per cycle, listing ``om_x``, ``om_y``, ``om_z``.

    Parameters
    ----------
    wdot_c : array_like, shape (..., N, 3)
        Scale/bias-corrupted apparent acceleration (listing ``dDWp_``), m/s².
    p : array_like, shape (..., 30)
        Parameters (SI); only the five drift groups are used.
    dt : float
        Navigation cycle, s.

    Returns
    -------
    ndarray, shape (..., N, 3)
        ``om`` (rad): x: ω_ρx Ẇx + ω_εx Ẇz + ω_hx Ẇy + ω_νx Ẇx Ẇy + ω_τx;
        y: ω_ρy Ẇy + ω_εy Ẇz + ω_hy Ẇx + ω_νy Ẇx Ẇy + ω_τy;
        z: ω_ρz Ẇz + ω_εz Ẇx + ω_hz Ẇy + ω_νz Ẇy Ẇz + ω_τz; all times ``dt``.
    """
    w = np.asarray(wdot_c, dtype=float)
    p = np.asarray(p, dtype=float)[..., None, :]                  # (…, 1, 30)
    wx, wy, wz = w[..., 0], w[..., 1], w[..., 2]
    e, h, nu, rho, tau = (p[..., _SL[g]] for g in ("omega_eps", "omega_h", "omega_nu", "omega_rho", "omega_tau"))
    om = np.empty(np.broadcast_shapes(w.shape, p.shape[:-1] + (3,)))
    wxy = wx * wy
    om[..., 0] = rho[..., 0] * wx + e[..., 0] * wz + h[..., 0] * wy + nu[..., 0] * wxy + tau[..., 0]
    om[..., 1] = rho[..., 1] * wy + e[..., 1] * wz + h[..., 1] * wx + nu[..., 1] * wxy + tau[..., 1]
    om[..., 2] = rho[..., 2] * wz + e[..., 2] * wx + h[..., 2] * wy + nu[..., 2] * (wy * wz) + tau[..., 2]
    om *= dt
    return om


def _to_cf(x):
    """(…, N, 3) -> component-first (3, …, N), contiguous."""
    return np.ascontiguousarray(np.moveaxis(x, -1, 0))


@numba.njit(cache=True, nogil=True)
def _product_kernel(om, ca, cb, out):  # pragma: no cover - compiled; tested through callers
    """``S_i = S_{i−1} + D_i + S_{i−1} D_i`` (S_{−1} = 0), i.e. ``Π_{k≤i}(I + D_k) − I``.

    om : (3, K, N) increments, ca, cb : (K, N), ``D = ca [om]× + cb [om]×²``;
    out : (3, 3, K, N) component-first.  The small part S is accumulated directly.
    """
    K, N = om.shape[1], om.shape[2]
    D = np.empty((3, 3))
    S = np.empty((3, 3))
    T = np.empty((3, 3))
    for r in range(K):
        for i in range(3):
            for j in range(3):
                S[i, j] = 0.0
        for n in range(N):
            x, y, z = om[0, r, n], om[1, r, n], om[2, r, n]
            a, b = ca[r, n], cb[r, n]
            q = x * x + y * y + z * z
            # [om]× and [om]×² = om omᵀ − |om|² I
            D[0, 0] = b * (x * x - q)
            D[1, 1] = b * (y * y - q)
            D[2, 2] = b * (z * z - q)
            D[0, 1] = -a * z + b * x * y
            D[1, 0] = a * z + b * x * y
            D[0, 2] = a * y + b * x * z
            D[2, 0] = -a * y + b * x * z
            D[1, 2] = -a * x + b * y * z
            D[2, 1] = a * x + b * y * z
            for i in range(3):
                for j in range(3):
                    T[i, j] = S[i, 0] * D[0, j] + S[i, 1] * D[1, j] + S[i, 2] * D[2, j]
            for i in range(3):
                for j in range(3):
                    S[i, j] += D[i, j] + T[i, j]
                    out[i, j, r, n] = S[i, j]


def _product_minus_identity(om_cf, model):
    """Π_{k≤i}(I + D_k) − I, component-first (3, 3, …, N), from increments om_cf (3, …, N)."""
    batch = om_cf.shape[1:-1]
    n = om_cf.shape[-1]
    om = np.ascontiguousarray(om_cf.reshape(3, -1, n))
    if model == "listing":
        ca, cb = np.ones(om.shape[1:]), np.zeros(om.shape[1:])    # D = [om]×
    else:
        ca, cb = _exp_coefficients(np.einsum("i...,i...->...", om, om))   # D = exp([om]×) − I
        ca, cb = (np.ascontiguousarray(np.broadcast_to(c, om.shape[1:]), dtype=float) for c in (ca, cb))
    out = np.empty((3, 3) + om.shape[1:])
    _product_kernel(om, ca, cb, out)
    return out.reshape((3, 3) + batch + (n,))


def ordered_product(om, *, model="listing", minus_identity=True):
    """Inclusive ordered products ``Π_{k=0..i} (I + D_k)`` (left to right) for every ``i``.

    ``I + D_k = I + [om_k]×`` (listing ``Al_tn``) or ``exp([om_k]×)`` (``model="exact"``).
    The recursion ``S_i = S_{i−1} + D_i + S_{i−1} D_i`` for the product minus ``I`` (module
    docstring) runs in a compiled kernel, sequential over time, one error set after another.

    Parameters
    ----------
    om : array_like, shape (..., N, 3)
        Rotation increments, rad.  Leading axes are a batch.
    model : {"listing", "exact"}
    minus_identity : bool
        Return the product minus ``I`` (default; keeps the small part exact).

    Returns
    -------
    ndarray, shape (..., N, 3, 3)
    """
    _check_option("model", model, MODELS)
    om = np.asarray(om, dtype=float)
    total = _product_minus_identity(_to_cf(om), model)              # (3, 3, …, N)
    out = np.moveaxis(total, (0, 1), (-2, -1))
    if not minus_identity:
        out = out + np.eye(3)
    return out


def ordered_product_sequential(om, *, model="listing"):
    """Reference implementation: the listing's sequential ``Al_t(n) = Al_t(n-1)*Al_tn(n)``.

    Parameters
    ----------
    om : array_like, shape (..., N, 3)
    model : {"listing", "exact"}

    Returns
    -------
    ndarray, shape (..., N, 3, 3)
        ``Π_{k=0..i} (I + D_k)`` (including ``I``), one 3×3 matrix product per step.
    """
    _check_option("model", model, MODELS)
    om = np.asarray(om, dtype=float)
    F = np.eye(3) + (skew(om) if model == "listing" else rotation_exp(om, minus_identity=True))
    out = np.empty_like(F)
    acc = np.broadcast_to(np.eye(3), F.shape[:-3] + (3, 3)).copy()
    for i in range(F.shape[-3]):
        acc = acc @ F[..., i, :, :]
        out[..., i, :, :] = acc
    return out


def _retime(om, timing):
    """Listing timing (unchanged) or trapezoidal increments (zero at t0)."""
    if timing == "trapezoid":
        om_t = np.zeros_like(om)
        om_t[..., 1:, :] = 0.5 * (om[..., 1:, :] + om[..., :-1, :])
        return om_t
    return om


def _al0(p, model):
    theta0 = p[..., [_I["beta0"], _I["gamma0"], _I["alpha0"]]]     # about x, y, z
    if model == "listing":
        return np.eye(3) + skew(theta0)                            # listing Al0
    return rotation_exp(theta0)


def _del(p):
    Del = np.broadcast_to(np.eye(3), p.shape[:-1] + (3, 3)).copy()
    Del[..., 0, 2] = p[..., _I["delta1"]]
    Del[..., 1, 0] = p[..., _I["delta2"]]
    Del[..., 1, 2] = p[..., _I["delta3"]]
    return Del                                                     # listing Del


def _check_start(flight, start):
    n = len(flight.t)
    if not (isinstance(start, (int, np.integer)) and 0 <= start < n):
        raise ValueError(f"start must be an integer sample index in [0, {n - 1}], got {start!r}")
    return int(start)


def _check_attitude0(attitude0, batch):
    A = np.asarray(attitude0, dtype=float)
    if A.shape[-2:] != (3, 3) or A.ndim > 3:
        raise ValueError(f"attitude0 must have shape (3, 3) or (B, 3, 3), got {A.shape}")
    if not np.all(np.isfinite(A)):
        raise ValueError("attitude0 must be finite")
    try:
        return np.broadcast_to(A, batch + (3, 3))
    except ValueError:
        raise ValueError(f"attitude0 of shape {A.shape} does not match the batch {batch}") from None


def _platform_terms(flight, p, model, timing, start, attitude0):
    """(wc, total, A0) on samples start … N−1: corrupted ẇ, Σ S_j (component-first), left factor."""
    wdot = np.asarray(flight.wdot, dtype=float)[start:]
    wc = _corrupted_wdot(wdot, p)                                  # dDWp_
    om = _retime(drift_increments(wc, p, float(flight.dt)), timing)  # om_x, om_y, om_z
    if attitude0 is None:                                          # from lift-off (start = 0)
        A0 = np.array(_al0(p, model))
    else:
        A0 = np.array(_check_attitude0(attitude0, p.shape[:-1]))
        om[..., 0, :] = 0.0                                        # Al_t(start) = attitude0
    total = _product_minus_identity(_to_cf(om), model)             # Π Al_tn − I, (3, 3, …, N')
    return wc, total, A0


def platform_matrix(flight, errors, *, model="listing", timing="listing", start=0, attitude0=None, last_only=False):
    """The platform matrix ``Al_t(t)`` of the listing for every sample.

    Parameters
    ----------
    flight : gspnav.flight.Flight
    errors : mapping or array_like, shape (30,) or (B, 30)
        SI values (mapping: missing names are 0).
    model : {"listing", "exact"}
    timing : {"listing", "trapezoid"}
    start : int, optional
        First sample returned.
    attitude0 : array_like, shape (3, 3) or (B, 3, 3), optional
        Platform matrix *at* ``start`` (e.g. after a compensation at the correction, listing
        ``Al_t(:,:,n) = Al_t(:,:,n) + …``); the product then continues from it with the
        drift increments of samples ``start+1 …``.  Default: the same model from lift-off.
    last_only : bool
        Return only the matrix at the last sample, shape ([B,] 3, 3): the same numbers as
        ``[..., -1, :, :]`` of the full result, without the product at every other sample.

    Returns
    -------
    ndarray, shape ([B,] N − start, 3, 3)
        ``Al0 · Π_{k≤i} Al_tn(k)`` (or ``attitude0 · Π_{start<k≤i} Al_tn(k)``).
    """
    _check_option("model", model, MODELS)
    _check_option("timing", timing, TIMINGS)
    p = _as_error_array(errors)
    start = _check_start(flight, start)
    if attitude0 is None and start:
        full = platform_matrix(flight, p, model=model, timing=timing, last_only=last_only)
        return full if last_only else full[..., start:, :, :]
    _, total, A0 = _platform_terms(flight, p, model, timing, start, attitude0)
    if last_only:
        return A0 @ (np.moveaxis(total[..., -1], (0, 1), (-2, -1)) + np.eye(3))
    Pm = np.moveaxis(total, (0, 1), (-2, -1)) + np.eye(3)
    return A0[..., None, :, :] @ Pm


#: Alias used by :mod:`gspnav.correction`.
platform_attitude = platform_matrix


def measured_wdot(flight, errors, *, model="listing", timing="listing", start=0, attitude0=None):
    """Apparent acceleration as measured and used on board, listing ``dDWp``.

    ``Al_t(t) · Del · (Ẇ ⊙ (1+ρ) + τ)``.

    Parameters
    ----------
    flight : gspnav.flight.Flight
        ``flight.wdot`` (N, 3) is the true apparent acceleration (listing ``dDW``).
    errors : mapping or array_like, shape (30,) or (B, 30)
    model : {"listing", "exact"}
    timing : {"listing", "trapezoid"}
    start : int, optional
        First sample returned.
    attitude0 : array_like, shape (3, 3) or (B, 3, 3), optional
        Platform matrix at ``start`` (see :func:`platform_matrix`); with it the errors apply
        from ``start`` on (the listing's state after its compensation at ``Tkor``).

    Returns
    -------
    ndarray, shape ([B,] N − start, 3)
        m/s², launch axes as assumed by the on-board algorithm.
    """
    _check_option("model", model, MODELS)
    _check_option("timing", timing, TIMINGS)
    p = _as_error_array(errors)
    start = _check_start(flight, start)
    if attitude0 is None and start:
        return measured_wdot(flight, p, model=model, timing=timing)[..., start:, :]
    wc, total, A0 = _platform_terms(flight, p, model, timing, start, attitude0)
    u = wc @ np.swapaxes(_del(p), -1, -2)                          # Del * dDWp_
    uc = _to_cf(u)                                                 # (3, …, N')
    v = uc.copy()                                                  # Π Al_tn · u = u + total u
    tmp = np.empty_like(v)
    for j in range(3):
        np.multiply(total[:, j], uc[j], out=tmp)
        v += tmp
    v = np.moveaxis(v, 0, -1)                                      # (…, N', 3)
    return v @ np.swapaxes(A0, -1, -2)                             # Al0 · …


# --------------------------------------------------------------------------- navigation
def reference_residuals(flight):
    """The reference's residuals in the navigation recursion, evaluated in this rearranged form.

    For the stored reference (the integrator's own output) they are the rounding of the
    subtraction of 6.4e6 m positions (~1e-9 m); a reference that does not solve the recursion
    shows its inconsistency here.

    Returns
    -------
    e_r : ndarray, shape (N−1, 3)
        ``r_n − r_{n−1} − (v_n + v_{n−1}) dt/2``, m.
    e_v : ndarray, shape (N−1, 3)
        ``v_n − v_{n−1} − (ẇ_{n−1} + ẇ_n) dt/2 − g(r_{n−1}) dt``, m/s.
    """
    dt = float(flight.dt)
    e = earth.spin_axis(flight.site)
    g = _gravity.gravity(np.asarray(flight.r, dtype=float), spin_axis=e)
    r, v, w = (np.asarray(a, dtype=float) for a in (flight.r, flight.v, flight.wdot))
    e_v = v[1:] - v[:-1] - 0.5 * (w[1:] + w[:-1]) * dt - g[:-1] * dt
    e_r = r[1:] - r[:-1] - 0.5 * (v[1:] + v[:-1]) * dt
    return e_r, e_v


@numba.njit(cache=True, nogil=True)
def _deviation_kernel(r_ref, d, dr0, dv0, dt, e, j2, gm, a, dr, dv):  # pragma: no cover - compiled
    """The navigation recursion for the deviation, run by run, step by step (exact gravity difference).

    r_ref : (m, 3) reference positions; d : (K, m, 3) δẇ; dr0, dv0 : (K, 3); outputs dr, dv (K, m, 3).
    ``g(r_ref)`` and ``g(r_ref + Δr)`` come from the same :func:`gspnav.gravity.gravity_point`, so
    zero errors give exactly zero deviation.
    """
    K, m = d.shape[0], d.shape[1]
    h = 0.5 * dt
    for k in range(K):
        rx, ry, rz = dr0[k, 0], dr0[k, 1], dr0[k, 2]
        vx, vy, vz = dv0[k, 0], dv0[k, 1], dv0[k, 2]
        dr[k, 0, 0], dr[k, 0, 1], dr[k, 0, 2] = rx, ry, rz
        dv[k, 0, 0], dv[k, 0, 1], dv[k, 0, 2] = vx, vy, vz
        for n in range(1, m):
            x, y, w = r_ref[n - 1, 0], r_ref[n - 1, 1], r_ref[n - 1, 2]
            g0x, g0y, g0z = _gravity.gravity_point(x, y, w, e, j2, gm, a)
            g1x, g1y, g1z = _gravity.gravity_point(x + rx, y + ry, w + rz, e, j2, gm, a)
            nvx = vx + (d[k, n - 1, 0] + d[k, n, 0]) * h + (g1x - g0x) * dt
            nvy = vy + (d[k, n - 1, 1] + d[k, n, 1]) * h + (g1y - g0y) * dt
            nvz = vz + (d[k, n - 1, 2] + d[k, n, 2]) * h + (g1z - g0z) * dt
            rx += (nvx + vx) * h
            ry += (nvy + vy) * h
            rz += (nvz + vz) * h
            vx, vy, vz = nvx, nvy, nvz
            dr[k, n, 0], dr[k, n, 1], dr[k, n, 2] = rx, ry, rz
            dv[k, n, 0], dv[k, n, 1], dv[k, n, 2] = vx, vy, vz


def propagate_deviation(flight, dwdot, *, dr0=None, dv0=None, start=0):
    """Deviation of the navigation solution from the reference (compiled, all runs of a batch).

    Solves the listing's discrete navigation recursion (:mod:`gspnav.navigation`)::

        v_n = v_{n−1} + (ẇ_{n−1} + ẇ_n) dt/2 + g(r_{n−1}) dt
        r_n = r_{n−1} + (v_n + v_{n−1}) dt/2

    for the measured ``ẇ = flight.wdot + dwdot``, written for ``Δr = r − flight.r``,
    ``Δv = v − flight.v``::

        Δv_n = Δv_{n−1} + (δẇ_{n−1} + δẇ_n) dt/2
               + [g(r_ref,n−1 + Δr_{n−1}) − g(r_ref,n−1)] dt
        Δr_n = Δr_{n−1} + (Δv_n + Δv_{n−1}) dt/2

    which is exact when the reference itself solves the recursion (``flight.r``, ``flight.v``
    are ``navigation.integrate(flight, flight.wdot)``: the stored reference is that integrator's
    own output, and integrating it again reproduces it bit for bit; what
    :func:`reference_residuals` shows, ~1e-9 m per step, is the rounding of its rearranged
    subtraction of 6.4e6 m positions), so zero errors give exactly zero deviation.  The recursion is truly sequential (each step
    needs the gravity at the previous deviated position); it runs in one compiled kernel
    (numba), run by run, with both gravity values from :func:`gspnav.gravity.gravity_point`.
    It differs from :func:`gspnav.navigation.integrate` only by rounding, and is more
    accurate than it because it accumulates small deviations rather than 6.4e6 m positions.

    Parameters
    ----------
    flight : gspnav.flight.Flight
    dwdot : array_like, shape ([B,] N, 3)
        Error of the apparent acceleration, measured − true, m/s².
    dr0, dv0 : array_like, shape ([B,] 3), optional
        Deviations at sample ``start`` (default 0).
    start : int
        First sample (e.g. the correction, where the listing resets to the reference).
        Samples before ``start`` are returned as 0.

    Returns
    -------
    dr, dv : ndarray, shape ([B,] N, 3)
        Telemetry minus reference, m and m/s.
    """
    n = len(flight.t)
    d = navigation.check_acceleration(dwdot, n, "dwdot")
    if not (isinstance(start, (int, np.integer)) and 0 <= start < n):
        raise ValueError(f"start must be an integer sample index in [0, {n - 1}], got {start!r}")
    batch = d.shape[:-2]
    dr0 = np.zeros(batch + (3,)) if dr0 is None else np.broadcast_to(np.asarray(dr0, float), batch + (3,))
    dv0 = np.zeros(batch + (3,)) if dv0 is None else np.broadcast_to(np.asarray(dv0, float), batch + (3,))
    for name, a in (("dr0", dr0), ("dv0", dv0)):
        if not np.all(np.isfinite(a)):
            raise ValueError(f"{name} must be finite")
    db = np.ascontiguousarray(d.reshape((-1, n, 3))[:, start:])
    K = db.shape[0]
    dr = np.empty((K, n - start, 3))
    dv = np.empty((K, n - start, 3))
    _deviation_kernel(np.asarray(flight.r, dtype=float)[start:], db, np.ascontiguousarray(dr0.reshape(K, 3)),
                      np.ascontiguousarray(dv0.reshape(K, 3)), float(flight.dt), earth.spin_axis(flight.site),
                      earth.J2, earth.GM_M3PS2, earth.A_M, dr, dv)
    dr = dr.reshape(batch + (n - start, 3))
    dv = dv.reshape(batch + (n - start, 3))
    if start == 0:
        return dr, dv
    out_r = np.zeros(batch + (n, 3))
    out_v = np.zeros(batch + (n, 3))
    out_r[..., start:, :] = dr
    out_v[..., start:, :] = dv
    return out_r, out_v


def simulate_telemetry(flight, errors, *, model="listing", timing="listing", integrator="deviation"):
    """On-board navigation solution for given instrument errors (listing block Г.3).

    Parameters
    ----------
    flight : gspnav.flight.Flight
        Reference flight: ``t`` (N,), ``wdot`` (N, 3), ``r``, ``v`` (N, 3), ``dt``, ``site``.
    errors : mapping or array_like, shape (30,) or (B, 30)
        Instrument errors in SI, actual minus nominal: a mapping name → value (names of
        :data:`gspnav.errors.PARAMETER_NAMES`, missing = 0) or arrays in that order; a
        leading axis ``B`` is a batch of error sets, simulated together.
    model : {"listing", "exact"}
        Platform rotation: the listing's products of small-angle matrices, or proper
        rotations (see module docstring).
    timing : {"listing", "trapezoid"}
        Drift-angle timing (see module docstring).
    integrator : {"deviation", "sequential"}
        ``"sequential"``: :func:`gspnav.navigation.integrate` (the reference's integrator,
        step by step on absolute positions, ≈0.3 s per flight).  ``"deviation"`` (default):
        :func:`propagate_deviation`, the *same* discrete equations for the deviation, compiled
        — equal to the sequential result to its rounding (tests: ≤ 1e-6 m, 1e-9 m/s).

    Returns
    -------
    r : ndarray, shape ([B,] N, 3)
        Geocentric position of the telemetry solution, m (listing ``Rp``).
    v : ndarray, shape ([B,] N, 3)
        Inertial velocity, m/s (listing ``Vp``); ``v[..., 0, :] = flight.v[0] + dv0``.

    Notes
    -----
    The filter's measurement is ``z = reference − telemetry = (flight.r − r, flight.v − v)``
    (listing ``dRV = RV − RVp``), i.e. ``≈ −H p`` with ``H = ∂(r, v)/∂p``.  Zero errors
    reproduce ``flight.r``, ``flight.v`` (same integrator).  The listing's loop stops at the
    last full block of 16 cycles before the end of the data; here every sample is simulated.

    Raises
    ------
    ValueError
        Unknown parameter names, wrong shapes, non-finite values, unknown options.
    """
    _check_option("model", model, MODELS)
    _check_option("timing", timing, TIMINGS)
    _check_option("integrator", integrator, INTEGRATORS)
    p = _as_error_array(errors)
    wdot_m = measured_wdot(flight, p, model=model, timing=timing)
    dv0 = p[..., _SL["dv0"]]
    if integrator == "deviation":
        dr, dv = propagate_deviation(flight, wdot_m - np.asarray(flight.wdot, dtype=float), dv0=dv0)
        return np.asarray(flight.r) + dr, np.asarray(flight.v) + dv
    v0 = np.asarray(flight.v[0], dtype=float) + dv0                # Vp(1,:) = … + dV0
    r0 = np.broadcast_to(np.asarray(flight.r[0], dtype=float), v0.shape)
    return navigation.integrate(flight, wdot_m, r0=r0, v0=v0)
