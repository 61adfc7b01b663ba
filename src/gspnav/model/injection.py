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
reference (:mod:`gspnav.model.navigation`): either step by step on the absolute position by
:func:`gspnav.model.navigation.integrate` (``integrator="sequential"``), or — the default — the
same discrete equations written for the deviation from the reference and run by a compiled
kernel (:func:`propagate_deviation`, ``integrator="deviation"``), equal to the sequential
solution to its rounding (≈3e-8 m, 3e-11 m/s on the reference flight) and far faster.
A Monte Carlo run needs the deviation at a few samples only: :func:`deviation_samples` does
the whole chain — drift increments, ordered product, measured ẇ, deviation recursion — in one
compiled pass per error set without the (B, N, 3) arrays, with the same numbers bit for bit
(the array path's products by ``Del`` and ``Al0`` are written out for that, not left to BLAS,
whose summation order and fused multiply-adds depend on the processor's kernel).

Conventions
-----------
* Parameters in SI, in :data:`gspnav.model.errors.PARAMETER_NAMES` order; a value is *actual minus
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
from typing import NamedTuple, Optional

import numba
import numpy as np

from gspnav.model import earth
from gspnav.model import errors as _errors
from gspnav.model import gravity as _gravity
from gspnav.model import navigation

__all__ = [
    "MODELS",
    "TIMINGS",
    "INTEGRATORS",
    "simulate_telemetry",
    "measured_wdot",
    "propagate_deviation",
    "deviation_samples",
    "Deviations",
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
#: Solvers of the navigation recursion: ``gspnav.model.navigation.integrate`` step by step, or the
#: compiled recursion of the same discrete equations for the deviation.
INTEGRATORS = ("sequential", "deviation")

_I = _errors.INDEX
#: The groups by their listing letters (:data:`gspnav.model.errors.SLICES`).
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
        raise ValueError(f"errors: expected shape ({n},) or (B, {n}) in gspnav.model.errors.PARAMETER_NAMES "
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


@numba.njit(cache=True, nogil=True, inline="always")
def _product_step(S, x, y, z, a, b):  # pragma: no cover - compiled; tested through callers
    """One step ``S + D + S D`` of the ordered product, ``D = a [om]× + b [om]×²``.

    ``S`` is the tuple ``(S00, S01, S02, S10, …, S22)`` (row by row) and so is the result: scalars,
    which the compiler keeps in registers.  The one form of the step: :func:`_product_kernel`
    (every sample) and the fused kernels (:func:`_injection_kernel`, :func:`_platform_last_kernel`)
    call it.
    """
    s00, s01, s02, s10, s11, s12, s20, s21, s22 = S
    q = x * x + y * y + z * z
    # [om]× and [om]×² = om omᵀ − |om|² I
    d00 = b * (x * x - q)
    d11 = b * (y * y - q)
    d22 = b * (z * z - q)
    d01 = -a * z + b * x * y
    d10 = a * z + b * x * y
    d02 = a * y + b * x * z
    d20 = -a * y + b * x * z
    d12 = -a * x + b * y * z
    d21 = a * x + b * y * z
    return (s00 + (d00 + (s00 * d00 + s01 * d10 + s02 * d20)),
            s01 + (d01 + (s00 * d01 + s01 * d11 + s02 * d21)),
            s02 + (d02 + (s00 * d02 + s01 * d12 + s02 * d22)),
            s10 + (d10 + (s10 * d00 + s11 * d10 + s12 * d20)),
            s11 + (d11 + (s10 * d01 + s11 * d11 + s12 * d21)),
            s12 + (d12 + (s10 * d02 + s11 * d12 + s12 * d22)),
            s20 + (d20 + (s20 * d00 + s21 * d10 + s22 * d20)),
            s21 + (d21 + (s20 * d01 + s21 * d11 + s22 * d21)),
            s22 + (d22 + (s20 * d02 + s21 * d12 + s22 * d22)))


@numba.njit(cache=True, nogil=True, inline="always")
def _skew_step(S, x, y, z):  # pragma: no cover - compiled; tested equal to _product_step
    """:func:`_product_step` for the listing's ``D = [om]×`` (``a = 1``, ``b = 0``), its zero terms left out.

    Equal to ``_product_step(S, x, y, z, 1.0, 0.0)`` number for number: the terms left out are
    signed zeros (``0·(…)``), and adding a zero to a sum does not change it (at most the sign
    of an exact zero).
    """
    s00, s01, s02, s10, s11, s12, s20, s21, s22 = S
    return (s00 + (s01 * z - s02 * y), s01 + (-z + (s02 * x - s00 * z)), s02 + (y + (s00 * y - s01 * x)),
            s10 + (z + (s11 * z - s12 * y)), s11 + (s12 * x - s10 * z), s12 + (-x + (s10 * y - s11 * x)),
            s20 + (-y + (s21 * z - s22 * y)), s21 + (x + (s22 * x - s20 * z)), s22 + (s20 * y - s21 * x))


@numba.njit(cache=True, nogil=True)
def _product_kernel(om, ca, cb, out):  # pragma: no cover - compiled; tested through callers
    """``S_i = S_{i−1} + D_i + S_{i−1} D_i`` (S_{−1} = 0), i.e. ``Π_{k≤i}(I + D_k) − I``.

    om : (3, K, N) increments, ca, cb : (K, N), ``D = ca [om]× + cb [om]×²``;
    out : (3, 3, K, N) component-first.  The small part S is accumulated directly.
    """
    K, N = om.shape[1], om.shape[2]
    for r in range(K):
        S = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        for n in range(N):
            S = _product_step(S, om[0, r, n], om[1, r, n], om[2, r, n], ca[r, n], cb[r, n])
            for i in range(3):
                for j in range(3):
                    out[i, j, r, n] = S[3 * i + j]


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


def _platform_terms(flight, p, model, timing, start, attitude0, stop=None):
    """(wc, total, A0) on samples start … stop−1: corrupted ẇ, Σ S_j (component-first), left factor."""
    wdot = np.asarray(flight.wdot, dtype=float)[start:stop]
    wc = _corrupted_wdot(wdot, p)                                  # dDWp_
    om = _retime(drift_increments(wc, p, float(flight.dt)), timing)  # om_x, om_y, om_z
    if attitude0 is None:                                          # from lift-off (start = 0)
        A0 = np.array(_al0(p, model))
    else:
        A0 = np.array(_check_attitude0(attitude0, p.shape[:-1]))
        om[..., 0, :] = 0.0                                        # Al_t(start) = attitude0
    total = _product_minus_identity(_to_cf(om), model)             # Π Al_tn − I, (3, 3, …, N')
    return wc, total, A0


def platform_matrix(flight, errors, *, model="listing", timing="listing", start=0, attitude0=None, last_only=False,
                    stop=None):
    """The platform matrix ``Al_t(t)`` of the listing for every sample.

    Parameters
    ----------
    flight : gspnav.model.flight.Flight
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
    stop : int, optional
        One past the last sample used (default N: the whole flight), ``start < stop <= N``.

    Returns
    -------
    ndarray, shape ([B,] stop − start, 3, 3)
        ``Al0 · Π_{k≤i} Al_tn(k)`` (or ``attitude0 · Π_{start<k≤i} Al_tn(k)``).
    """
    _check_option("model", model, MODELS)
    _check_option("timing", timing, TIMINGS)
    p = _as_error_array(errors)
    start = _check_start(flight, start)
    n = len(flight.t)
    if stop is None:
        stop = n
    if not (isinstance(stop, (int, np.integer)) and start < stop <= n):
        raise ValueError(f"stop must be an integer sample index in [{start + 1}, {n}], got {stop!r}")
    if attitude0 is None and start:
        full = platform_matrix(flight, p, model=model, timing=timing, last_only=last_only, stop=stop)
        return full if last_only else full[..., start:, :, :]
    if last_only and model == "listing" and timing == "listing":          # one compiled pass, no arrays
        A0 = np.array(_al0(p, model) if attitude0 is None else _check_attitude0(attitude0, p.shape[:-1]))
        S = np.empty((int(np.prod(p.shape[:-1], dtype=int)), 3, 3))
        _platform_last_kernel(np.ascontiguousarray(np.asarray(flight.wdot, dtype=float)[start:stop]),
                              _coefficients(p), float(flight.dt), attitude0 is not None, S)
        return A0 @ (S.reshape(p.shape[:-1] + (3, 3)) + np.eye(3))
    _, total, A0 = _platform_terms(flight, p, model, timing, start, attitude0, stop)
    if last_only:
        return A0 @ (np.moveaxis(total[..., -1], (0, 1), (-2, -1)) + np.eye(3))
    Pm = np.moveaxis(total, (0, 1), (-2, -1)) + np.eye(3)
    return A0[..., None, :, :] @ Pm


#: Alias used by :mod:`gspnav.estimation.correction`.
platform_attitude = platform_matrix


def measured_wdot(flight, errors, *, model="listing", timing="listing", start=0, attitude0=None):
    """Apparent acceleration as measured and used on board, listing ``dDWp``.

    ``Al_t(t) · Del · (Ẇ ⊙ (1+ρ) + τ)``.

    Parameters
    ----------
    flight : gspnav.model.flight.Flight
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
    uc = _to_cf(_del_apply(wc, p))                                 # Del * dDWp_, (3, …, N')
    v = uc.copy()                                                  # Π Al_tn · u = u + total u
    tmp = np.empty_like(v)
    for j in range(3):
        np.multiply(total[:, j], uc[j], out=tmp)
        v += tmp
    return _matrix_apply(A0[..., None, :, :], np.moveaxis(v, 0, -1))   # Al0 · …, (…, N', 3)


def _del_apply(wc, p):
    """``Del · wc`` for the listing's ``Del = [1 0 δ1; δ2 1 δ3; 0 0 1]``, written out: (…, N, 3).

    The products by the unit and zero entries are left out (they are exact) and the sums run
    left to right, as in the compiled :func:`_measured_point` — not through BLAS, whose
    summation order (and fused multiply-adds) depends on the processor's kernel.
    """
    d1, d2, d3 = (p[..., None, _I[k]] for k in ("delta1", "delta2", "delta3"))
    u = np.empty(np.broadcast_shapes(wc.shape, d1.shape + (3,)))
    u[..., 0] = wc[..., 0] + d1 * wc[..., 2]
    u[..., 1] = d2 * wc[..., 0] + wc[..., 1] + d3 * wc[..., 2]
    u[..., 2] = wc[..., 2]
    return u


def _matrix_apply(A, v):
    """``A · v`` for (…, 3, 3) and (…, 3), sums left to right (as :func:`_measured_point`)."""
    return np.stack([v[..., 0] * A[..., i, 0] + v[..., 1] * A[..., i, 1] + v[..., 2] * A[..., i, 2]
                     for i in range(3)], axis=-1)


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


@numba.njit(cache=True, nogil=True, inline="always")
def _nav_step(rx, ry, rz, vx, vy, vz, px, py, pz, dx, dy, dz, x, y, w, g0x, g0y, g0z, e, j2, gm, a, dt,
              h):  # pragma: no cover - compiled
    """One step of the deviation recursion (:func:`propagate_deviation`), on scalars (compiled).

    (rx … vz) the deviation at n − 1, (px, py, pz) and (dx, dy, dz) the δẇ at n − 1 and n,
    (x, y, w) the reference position and (g0x, g0y, g0z) its gravity at n − 1; returns the
    deviation at n.  ``g(r_ref)`` and ``g(r_ref + Δr)`` come from the same
    :func:`gspnav.model.gravity.gravity_point`, so zero errors give exactly zero deviation.
    """
    g1x, g1y, g1z = _gravity.gravity_point(x + rx, y + ry, w + rz, e, j2, gm, a)
    nvx = vx + (px + dx) * h + (g1x - g0x) * dt
    nvy = vy + (py + dy) * h + (g1y - g0y) * dt
    nvz = vz + (pz + dz) * h + (g1z - g0z) * dt
    return rx + (nvx + vx) * h, ry + (nvy + vy) * h, rz + (nvz + vz) * h, nvx, nvy, nvz


@numba.njit(cache=True, nogil=True)
def _deviation_kernel(r_ref, g_ref, d, dr0, dv0, dt, e, j2, gm, a, dr, dv):  # pragma: no cover - compiled
    """The navigation recursion for the deviation, run by run, step by step (exact gravity difference).

    r_ref, g_ref : (m, 3) reference positions and their gravity; d : (K, m, 3) δẇ; dr0, dv0 : (K, 3);
    outputs dr, dv (K, m, 3).
    """
    K, m = d.shape[0], d.shape[1]
    h = 0.5 * dt
    for k in range(K):
        rx, ry, rz = dr0[k, 0], dr0[k, 1], dr0[k, 2]
        vx, vy, vz = dv0[k, 0], dv0[k, 1], dv0[k, 2]
        dr[k, 0, 0], dr[k, 0, 1], dr[k, 0, 2] = rx, ry, rz
        dv[k, 0, 0], dv[k, 0, 1], dv[k, 0, 2] = vx, vy, vz
        for n in range(1, m):
            rx, ry, rz, vx, vy, vz = _nav_step(
                rx, ry, rz, vx, vy, vz, d[k, n - 1, 0], d[k, n - 1, 1], d[k, n - 1, 2], d[k, n, 0], d[k, n, 1],
                d[k, n, 2], r_ref[n - 1, 0], r_ref[n - 1, 1], r_ref[n - 1, 2], g_ref[n - 1, 0], g_ref[n - 1, 1],
                g_ref[n - 1, 2], e, j2, gm, a, dt, h)
            dr[k, n, 0], dr[k, n, 1], dr[k, n, 2] = rx, ry, rz
            dv[k, n, 0], dv[k, n, 1], dv[k, n, 2] = vx, vy, vz


def propagate_deviation(flight, dwdot, *, dr0=None, dv0=None, start=0):
    """Deviation of the navigation solution from the reference (compiled, all runs of a batch).

    Solves the listing's discrete navigation recursion (:mod:`gspnav.model.navigation`)::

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
    (numba), run by run, with both gravity values from :func:`gspnav.model.gravity.gravity_point`.
    It differs from :func:`gspnav.model.navigation.integrate` only by rounding, and is more
    accurate than it because it accumulates small deviations rather than 6.4e6 m positions.

    Parameters
    ----------
    flight : gspnav.model.flight.Flight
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
    db = np.array(d.reshape((-1, n, 3))[:, start:], order="C")     # writable copies: one compiled signature
    K = db.shape[0]
    dr = np.empty((K, n - start, 3))
    dv = np.empty((K, n - start, 3))
    r_ref = np.ascontiguousarray(np.asarray(flight.r, dtype=float)[start:])
    e = earth.spin_axis(flight.site)
    _deviation_kernel(r_ref, _gravity.gravity(r_ref, spin_axis=e), db, np.array(dr0.reshape(K, 3), order="C"),
                      np.array(dv0.reshape(K, 3), order="C"), float(flight.dt), e, earth.J2, earth.GM_M3PS2,
                      earth.A_M, dr, dv)
    dr = dr.reshape(batch + (n - start, 3))
    dv = dv.reshape(batch + (n - start, 3))
    if start == 0:
        return dr, dv
    out_r = np.zeros(batch + (n, 3))
    out_v = np.zeros(batch + (n, 3))
    out_r[..., start:, :] = dr
    out_v[..., start:, :] = dv
    return out_r, out_v


# --------------------------------------------------------------------------- the fused pass
#: Columns of the packed per-run coefficients of the compiled injection (:func:`_coefficients`):
#: ρ (0–2), τ (3–5), ω_ρ (6–8), ω_ε (9–11), ω_h (12–14), ω_ν (15–17), ω_τ (18–20), δ1 δ2 δ3 (21–23).
_COEF_INDEX = np.concatenate([np.arange(30)[_SL[g]] for g in (
    "rho", "tau", "omega_rho", "omega_eps", "omega_h", "omega_nu", "omega_tau")]
    + [np.array([_I["delta1"], _I["delta2"], _I["delta3"]])])


def _coefficients(p):
    """(K, 24) packed coefficients of :data:`_COEF_INDEX` from (…, 30) parameters."""
    return np.ascontiguousarray(np.asarray(p, dtype=float).reshape(-1, 30)[:, _COEF_INDEX])


@numba.njit(cache=True, nogil=True, inline="always")
def _increments(c, w0, w1, w2, dt):  # pragma: no cover - compiled; tested against the array path
    """One sample of :func:`_corrupted_wdot` and :func:`drift_increments`: ``dDWp_`` and ``om``."""
    wc0 = w0 * (1.0 + c[0]) + c[3]
    wc1 = w1 * (1.0 + c[1]) + c[4]
    wc2 = w2 * (1.0 + c[2]) + c[5]
    wxy = wc0 * wc1
    om0 = (c[6] * wc0 + c[9] * wc2 + c[12] * wc1 + c[15] * wxy + c[18]) * dt
    om1 = (c[7] * wc1 + c[10] * wc2 + c[13] * wc0 + c[16] * wxy + c[19]) * dt
    om2 = (c[8] * wc2 + c[11] * wc0 + c[14] * wc1 + c[17] * (wc1 * wc2) + c[20]) * dt
    return wc0, wc1, wc2, om0, om1, om2


@numba.njit(cache=True, nogil=True, inline="always")
def _measured_point(c, S, A, wc0, wc1, wc2):  # pragma: no cover - compiled; tested against the array path
    """One sample of :func:`measured_wdot`: ``A · (I + S) · Del · dDWp_`` (the array path's order).

    ``S`` is the product's tuple (:func:`_product_step`), ``A`` the (3, 3) left factor.
    """
    s00, s01, s02, s10, s11, s12, s20, s21, s22 = S
    u0 = wc0 + c[21] * wc2
    u1 = c[22] * wc0 + wc1 + c[23] * wc2
    u2 = wc2
    v0 = u0 + s00 * u0 + s01 * u1 + s02 * u2
    v1 = u1 + s10 * u0 + s11 * u1 + s12 * u2
    v2 = u2 + s20 * u0 + s21 * u1 + s22 * u2
    return (v0 * A[0, 0] + v1 * A[0, 1] + v2 * A[0, 2],
            v0 * A[1, 0] + v1 * A[1, 1] + v2 * A[1, 2],
            v0 * A[2, 0] + v1 * A[2, 1] + v2 * A[2, 2])


@numba.njit(cache=True, nogil=True)
def _platform_last_kernel(wdot, coef, dt, zero_first, out):  # pragma: no cover - compiled
    """``S = Π Al_tn − I`` at the last sample only (listing model and timing), run by run: out (K, 3, 3)."""
    for k in range(coef.shape[0]):
        c = coef[k]
        S = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        for n in range(wdot.shape[0]):
            _, _, _, x, y, z = _increments(c, wdot[n, 0], wdot[n, 1], wdot[n, 2], dt)
            if zero_first and n == 0:
                x, y, z = 0.0, 0.0, 0.0
            S = _skew_step(S, x, y, z)
        for i in range(3):
            for j in range(3):
                out[k, i, j] = S[3 * i + j]


@numba.njit(cache=True, nogil=True)
def _injection_kernel(wdot, r_ref, g_ref, dt, e, j2, gm, a, coef, A0, zero_first, d_first, use_d_first,
                      dr0, dv0, samples, n_b, b_r0, b_v0, out, out_b, out_d_b, out_s_b):  # pragma: no cover - compiled
    """Measured ẇ, navigation deviation and an optional reset branch in one pass, run by run.

    The numbers of :func:`measured_wdot` followed by :func:`propagate_deviation` (listing model
    and timing), without their (K, m, 3) arrays.  Arrays start at the pass's first sample:
    wdot, r_ref, g_ref (m, 3) (``g_ref = g(r_ref)``); coef (K, 24) (:func:`_coefficients`);
    A0 (K, 3, 3) the left factor; ``zero_first``: no drift increment at the first sample (a
    given attitude there); ``use_d_first``: δẇ of the first sample is ``d_first`` (K, 3);
    dr0, dv0 (K, 3); samples (M,) ascending; out (K, M, 6) the deviation (Δr, Δv) at them.
    ``n_b ≥ 0``: a second navigation state starts at sample n_b from (b_r0, b_v0) (K, 3) with
    the same δẇ (the correction-only reset); out_b (K, M, 6) is it at the samples from n_b on
    (left as given before n_b), out_d_b (K, 3) the δẇ at n_b, out_s_b (K, 9) the product's small
    part S there (row by row).
    """
    K, m, M = coef.shape[0], wdot.shape[0], samples.shape[0]
    h = 0.5 * dt
    for k in range(K):
        c = coef[k]
        A = A0[k]
        S = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        rx, ry, rz = dr0[k, 0], dr0[k, 1], dr0[k, 2]
        vx, vy, vz = dv0[k, 0], dv0[k, 1], dv0[k, 2]
        bx, by, bz = b_r0[k, 0], b_r0[k, 1], b_r0[k, 2]
        ux, uy, uz = b_v0[k, 0], b_v0[k, 1], b_v0[k, 2]
        px = py = pz = 0.0
        j = 0
        for n in range(m):
            w0, w1, w2 = wdot[n, 0], wdot[n, 1], wdot[n, 2]
            wc0, wc1, wc2, x, y, z = _increments(c, w0, w1, w2, dt)
            if zero_first and n == 0:
                x, y, z = 0.0, 0.0, 0.0
            S = _skew_step(S, x, y, z)
            m0, m1, m2 = _measured_point(c, S, A, wc0, wc1, wc2)
            dx, dy, dz = m0 - w0, m1 - w1, m2 - w2
            if use_d_first and n == 0:
                dx, dy, dz = d_first[k, 0], d_first[k, 1], d_first[k, 2]
            if n > 0:
                gx, gy, gz = r_ref[n - 1, 0], r_ref[n - 1, 1], r_ref[n - 1, 2]
                g0x, g0y, g0z = g_ref[n - 1, 0], g_ref[n - 1, 1], g_ref[n - 1, 2]
                rx, ry, rz, vx, vy, vz = _nav_step(rx, ry, rz, vx, vy, vz, px, py, pz, dx, dy, dz,
                                                   gx, gy, gz, g0x, g0y, g0z, e, j2, gm, a, dt, h)
                if 0 <= n_b < n:
                    bx, by, bz, ux, uy, uz = _nav_step(bx, by, bz, ux, uy, uz, px, py, pz, dx, dy, dz,
                                                       gx, gy, gz, g0x, g0y, g0z, e, j2, gm, a, dt, h)
            if n == n_b:
                out_d_b[k, 0], out_d_b[k, 1], out_d_b[k, 2] = dx, dy, dz
                for i in range(9):
                    out_s_b[k, i] = S[i]
            while j < M and samples[j] == n:
                o = out[k, j]
                o[0], o[1], o[2], o[3], o[4], o[5] = rx, ry, rz, vx, vy, vz
                if 0 <= n_b <= n:
                    o = out_b[k, j]
                    o[0], o[1], o[2], o[3], o[4], o[5] = bx, by, bz, ux, uy, uz
                j += 1
            px, py, pz = dx, dy, dz


class Deviations(NamedTuple):
    """What :func:`deviation_samples` returns (B = the batch of error sets, M = the samples)."""

    #: Telemetry minus reference at the samples, m and m/s, shape ([B,] M, 3).
    dr: np.ndarray
    dv: np.ndarray
    #: The reset branch at the samples, m and m/s, shape ([B,] M, 3); 0 before the reset (``None`` without one).
    reset_dr: Optional[np.ndarray]
    reset_dv: Optional[np.ndarray]
    #: Measured minus true apparent acceleration at the reset sample, m/s², shape ([B,] 3).
    dwdot_reset: Optional[np.ndarray]
    #: The platform matrix at the reset sample (:func:`platform_matrix` there), shape ([B,] 3, 3).
    attitude_reset: Optional[np.ndarray]


def _batch3(a, batch, name):
    a = np.asarray(a, dtype=float)
    try:
        out = np.broadcast_to(a, batch + (3,))
    except ValueError:
        raise ValueError(f"{name}: expected shape (3,) or {batch + (3,)}, got {a.shape}") from None
    if not np.all(np.isfinite(out)):
        raise ValueError(f"{name} must be finite")
    return np.array(out.reshape(-1, 3), order="C")        # a writable copy: one compiled signature


def deviation_samples(flight, errors, samples, *, start=0, attitude0=None, dwdot_start=None, dr0=None, dv0=None,
                      reset=None):
    """:func:`measured_wdot` then :func:`propagate_deviation`, kept only at some samples (one compiled pass).

    The same numbers, bit for bit, as the two array functions (listing model and timing),
    without holding the (B, N, 3) arrays: what a Monte Carlo run needs (the deviation at the
    filter's updates and at the end).  One pass per error set: the drift increments, the ordered
    product, the measured apparent acceleration and the deviation recursion (with the
    reference's gravity ``g(flight.r)`` evaluated once for all runs) advance sample by sample.

    Parameters
    ----------
    flight : gspnav.model.flight.Flight
    errors : mapping or array_like, shape (30,) or (B, 30)
        SI, as in :func:`measured_wdot`.
    samples : array_like of int, shape (M,)
        Ascending sample indices in ``[start, N − 1]``.
    start : int
        First sample of the pass (with ``attitude0``: the platform matrix there, as in
        :func:`measured_wdot`; without it, ``start`` must be 0).
    attitude0 : array_like, shape (3, 3) or (B, 3, 3), optional
    dwdot_start : array_like, shape ([B,] 3), optional
        Replaces the measured − true ẇ of sample ``start`` (the listing's compensation acts after
        that sample was measured).
    dr0, dv0 : array_like, shape ([B,] 3), optional
        Deviation at ``start`` (default 0).
    reset : tuple (n_r, dr_r, dv_r), optional
        A second navigation state restarted at sample ``n_r ≥ start`` from (dr_r, dv_r) (shape
        ([B,] 3)) with the same measured ẇ: the listing's correction without compensation
        (:func:`gspnav.estimation.correction.reset_tail`); returned at the samples (0 before ``n_r``), with the
        measured ẇ and the platform matrix at ``n_r``.

    Returns
    -------
    Deviations
    """
    p = _as_error_array(errors)
    n = len(flight.t)
    start = _check_start(flight, start)
    batch = p.shape[:-1]
    if attitude0 is None:
        if start:
            raise ValueError(f"start: without attitude0 the pass starts at lift-off (0); got {start}")
        A0 = np.array(_al0(p, "listing"))
    else:
        A0 = np.array(_check_attitude0(attitude0, batch))
    idx = np.asarray(samples)
    if idx.ndim != 1 or not np.issubdtype(idx.dtype, np.integer) or idx.size == 0 \
            or np.any(idx < start) or np.any(idx > n - 1) or np.any(np.diff(idx) < 0):
        raise ValueError(f"samples: expected ascending integer sample indices in [{start}, {n - 1}], got {samples!r}")
    K = int(np.prod(batch, dtype=int))
    zeros = np.zeros((K, 3))
    d_first = zeros if dwdot_start is None else _batch3(dwdot_start, batch, "dwdot_start")
    r0 = zeros if dr0 is None else _batch3(dr0, batch, "dr0")
    v0 = zeros if dv0 is None else _batch3(dv0, batch, "dv0")
    if reset is None:
        n_b, b_r0, b_v0 = -1, zeros, zeros
    else:
        n_b, b_r0, b_v0 = reset
        if not (isinstance(n_b, (int, np.integer)) and start <= n_b < n):
            raise ValueError(f"reset: its sample must be an integer in [{start}, {n - 1}], got {n_b!r}")
        b_r0, b_v0 = _batch3(b_r0, batch, "reset dr"), _batch3(b_v0, batch, "reset dv")
    r_ref = np.ascontiguousarray(np.asarray(flight.r, dtype=float)[start:])
    e = earth.spin_axis(flight.site)
    out = np.empty((K, idx.size, 6))
    out_b = np.zeros((K, idx.size, 6))
    out_d = np.zeros((K, 3))
    out_s = np.zeros((K, 9))
    _injection_kernel(np.ascontiguousarray(np.asarray(flight.wdot, dtype=float)[start:]), r_ref,
                      _gravity.gravity(r_ref, spin_axis=e), float(flight.dt), e, earth.J2, earth.GM_M3PS2,
                      earth.A_M, _coefficients(p), np.ascontiguousarray(A0.reshape(K, 3, 3)),
                      attitude0 is not None, d_first, dwdot_start is not None, r0, v0,
                      np.ascontiguousarray(idx - start, dtype=np.int64), int(n_b) - start if reset else -1,
                      b_r0, b_v0, out, out_b, out_d, out_s)
    out = out.reshape(batch + (idx.size, 6))
    if reset is None:
        return Deviations(out[..., :3], out[..., 3:], None, None, None, None)
    out_b = out_b.reshape(batch + (idx.size, 6))
    A_b = A0 @ (out_s.reshape(batch + (3, 3)) + np.eye(3))             # as platform_matrix(last_only=True)
    return Deviations(out[..., :3], out[..., 3:], out_b[..., :3], out_b[..., 3:], out_d.reshape(batch + (3,)), A_b)


def simulate_telemetry(flight, errors, *, model="listing", timing="listing", integrator="deviation"):
    """On-board navigation solution for given instrument errors (listing block Г.3).

    Parameters
    ----------
    flight : gspnav.model.flight.Flight
        Reference flight: ``t`` (N,), ``wdot`` (N, 3), ``r``, ``v`` (N, 3), ``dt``, ``site``.
    errors : mapping or array_like, shape (30,) or (B, 30)
        Instrument errors in SI, actual minus nominal: a mapping name → value (names of
        :data:`gspnav.model.errors.PARAMETER_NAMES`, missing = 0) or arrays in that order; a
        leading axis ``B`` is a batch of error sets, simulated together.
    model : {"listing", "exact"}
        Platform rotation: the listing's products of small-angle matrices, or proper
        rotations (see module docstring).
    timing : {"listing", "trapezoid"}
        Drift-angle timing (see module docstring).
    integrator : {"deviation", "sequential"}
        ``"sequential"``: :func:`gspnav.model.navigation.integrate` (the reference's integrator,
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
