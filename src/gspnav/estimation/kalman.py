"""Static-parameter Kalman filter of the thesis, in Joseph form, and its batch check.

The thesis (§1.3, §2.4 c), listing Г.3 "Фильтр Калмана") estimates a *constant*
parameter vector — there is no process model and no process noise::

    z_k = H_k x + eps_k,       eps_k ~ N(0, R_k),      x ~ N(x0, P0)      thesis (1.3.6)

    S_k = H_k P_{k-1} H_kᵀ + R_k                                           (1.3.8)
    K_k = P_{k-1} H_kᵀ S_k⁻¹                                               (1.3.8)
    x_k = x_{k-1} + K_k (z_k − H_k x_{k-1})                                (1.3.7)
    P_k = (I − K_k H_k) P_{k-1} (I − K_k H_k)ᵀ + K_k R_k K_kᵀ       (Joseph form)
    P_k = P_{k-1} − K_k H_k P_{k-1}                    (1.3.9), listing ``P(:,:,j)``

This module is generic: it knows nothing about influence functions, units or
the normalization.  The caller (``gspnav.experiments.scenarios``/``gspnav.estimation.correction``)
builds ``H`` and ``z``.  In the thesis's use the state is the 3σ-normalized
error vector (listing ``DP_3S``), ``P0 = I``, ``R = 1e-4·I`` (listing ``RP``),
and the measurement is ``z = reference − telemetry = −H_SI p`` (listing
``dRV = RV − RVp``), so with ``H`` the influence functions ∂(telemetry)/∂p a
converged estimate is ≈ −(injected error) unless the caller flips the sign of
``H`` (see CONTRIBUTING "Sign convention of errors").

What the listing's filter does (for the "listing" reproduction)
---------------------------------------------------------------
* one update per 16 navigation cycles at the block's last sample ``N = 1 + 16 j``
  (``t = 0.96 j`` s) while ``t ≤ Tkor = 295.5`` s: j = 1 … 307, i.e. 307 updates and 308
  stored columns ``X_oc(:,1:308)`` including the initial one;
* ``K = P Hᵀ (H P Hᵀ + RP)^(-1)`` with an explicit inverse and ``P = P − K H P``
  (:func:`update_listing`, ``form="listing"``), never symmetrized;
* ``RP = 1e-4·I`` for positions (m²) and velocities (m²/s²) alike, although no
  measurement noise is simulated (§2.4 a): R is a tuning constant;
* ``P0 = I`` on the 3σ-normalized state: the prior σ is the 3σ value, three times the
  stated σ (the consistent prior would be ``I/9``);
* ``H`` = +influence functions while ``z = RV − RVp = −H p``: the estimate converges to
  ``−p/3σ`` (the thesis's "steady state ≈ −1"), and the listing's compensation adds it,
  which cancels the sign slip except where it does not (``gspnav.estimation.correction``).

Numerical choices
-----------------
* ``S`` is factorized by Cholesky, ``S = L Lᵀ``; ``K`` is obtained by two
  triangular solves (never an explicit inverse).
* The standardized innovation is ``y_std = L⁻¹ (z − H x)``: under the model it
  is N(0, I_m), and ``NIS = |y_std|²`` is χ²(m).
* The Joseph form ``(I − KH) P (I − KH)ᵀ + K R Kᵀ`` is, as a formula, a sum of two
  positive semi-definite terms for any gain, and is far less sensitive to rounding than
  (1.3.9); it is evaluated as ``AP + (K R − AP Hᵀ) Kᵀ`` with ``AP = (I − KH) P`` — an
  exact rewriting for any K, O(n²m) and more accurate than the literal triple product
  when ‖KH‖ ≫ 1 (see :func:`!_joseph`) — and symmetrized explicitly,
  ``P ← (P + Pᵀ)/2``, so that it is *exactly* symmetric.  For the optimal gain the
  bracket ``K R − AP Hᵀ`` is rounding-sized, so the evaluated form is no longer
  structurally a sum of PSD terms: positive definiteness is a property tested on the
  flight (smallest eigenvalue of every ``P`` > 0), not guaranteed by construction.
* The covariance recursion (``P``, ``K``, ``S``, ``L``) does not depend on the
  measurements.  With ``H`` shared by a batch of runs it is computed once and
  only the state recursion is run for the whole batch at once.

The independent check, the same problem solved in information (least-squares) form by
an orthogonal factorization, is :func:`gspnav.estimation.least_squares.batch_least_squares`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
from scipy.linalg import lapack as _lapack

__all__ = [
    "solve_lower",
    "FilterResult",
    "CovarianceSequence",
    "update",
    "update_listing",
    "predict",
    "covariance_sequence",
    "run_filter",
]

#: Relative tolerance on the asymmetry of an input covariance (R, P0, P).
SYMMETRY_RTOL = 1e-10


# --------------------------------------------------------------------------- validation
def _as_float_array(a, name):
    try:
        arr = np.asarray(a, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a real numeric array; got {type(a).__name__}") from exc
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite; it contains NaN or inf")
    return arr


def _check_spd(M, name):
    """Raise ValueError unless every matrix in the stack ``M (..., k, k)`` is SPD; return ``M``."""
    M = _as_float_array(M, name)
    if M.ndim < 2 or M.shape[-1] != M.shape[-2] or M.shape[-1] == 0:
        raise ValueError(f"{name} must be a symmetric positive definite (k, k) matrix; got shape {M.shape}")
    scale = np.max(np.abs(M)) if M.size else 0.0
    if np.max(np.abs(M - np.swapaxes(M, -1, -2)), initial=0.0) > SYMMETRY_RTOL * max(scale, 1e-300):
        raise ValueError(f"{name} must be symmetric positive definite; it is not symmetric")
    try:
        np.linalg.cholesky(M)
    except np.linalg.LinAlgError as exc:
        raise ValueError(f"{name} must be symmetric positive definite; Cholesky failed") from exc
    return M


def _check_shape(arr, name, shapes):
    """``shapes``: list of allowed shape tuples (``None`` entries are wildcards)."""
    for shp in shapes:
        if arr.ndim == len(shp) and all(s is None or s == a for s, a in zip(shp, arr.shape)):
            return
    allowed = " or ".join(str(tuple("*" if s is None else s for s in shp)) for shp in shapes)
    raise ValueError(f"{name} has shape {arr.shape}; expected {allowed}")


class InnovationCovarianceError(np.linalg.LinAlgError):
    """An update whose ``S = H P Hᵀ + R`` is not finite or not positive definite, or whose posterior
    is not finite; a ``ValueError``.  Message ``"update 12 (0-based, of 307): innovation covariance
    S is not positive definite"``; attributes ``update`` (0-based, ``None`` for a single update)
    and ``run`` (batch index or ``None``) let a caller add the time of the update."""

    def __init__(self, problem, update=None, total=None, run=None):
        self.update, self.run = update, run
        where = "update" if update is None else f"update {update} (0-based, of {total})"
        super().__init__(f"{where if run is None else f'run {run}, {where}'}: {problem}")


_NOT_PD = "innovation covariance S is not positive definite"


def _guard_S(S, update=None, total=None):
    """Raise unless ``S (..., m, m)`` is finite (H P Hᵀ overflows for an H of 1e200)."""
    ok = np.all(np.isfinite(S), axis=(-1, -2))
    if not np.all(ok):
        run = int(np.flatnonzero(~np.ravel(ok))[0]) if np.ndim(ok) else None
        raise InnovationCovarianceError("innovation covariance S = H P Hᵀ + R is not finite "
                                        "(H P Hᵀ overflows: H or P too large)", update, total, run)


def _guard_posterior(x, P, update=None, total=None):
    """Raise if the posterior ``x``/``P`` is not finite (never NaN/inf out of an update)."""
    if not (np.all(np.isfinite(P)) and (x is None or np.all(np.isfinite(x)))):
        raise InnovationCovarianceError("the posterior estimate or covariance is not finite", update, total)


# --------------------------------------------------------------------------- single update
def _joseph(P, HP, H, K, Kt, R):
    """Joseph form ``(I − KH) P (I − KH)ᵀ + K R Kᵀ``, evaluated as ``AP + (K R − AP Hᵀ) Kᵀ``.

    With ``AP = (I − KH) P = P − K (HP)`` the identity
    ``(I − KH) P (I − KH)ᵀ = AP − AP Hᵀ Kᵀ`` is exact for *any* gain, so this is the Joseph
    form (first-order insensitive to gain errors), not the simple form; it needs only
    n²m products instead of n³, and a rounding error E of ``AP`` enters as ``E (I − KH)ᵀ``,
    damped in the measured directions.  On the thesis's problem (H columns spanning six
    orders of magnitude, cond(J) ≈ 4e10) it agrees with the QR batch solution to ~3e-11,
    whereas the literal triple product ``A P Aᵀ`` (with ‖KH‖ ≫ 1) loses two more digits
    (3e-9).  The result is symmetrized exactly.
    """
    AP = P - K @ HP
    P_new = AP + (K @ R - AP @ H.T) @ Kt
    P_new += P_new.T
    P_new *= 0.5
    return P_new


def _single_update_inputs(x, P, z, H, R, spd_P):
    """Validated float arrays of one update's inputs (shapes (n,), (n,n), (m,), (m,n), (m,m))."""
    x, P, z, H, R = (_as_float_array(a, name) for a, name in ((x, "x"), (P, "P"), (z, "z"), (H, "H"), (R, "R")))
    _check_shape(x, "x", [(None,)])
    n = x.shape[0]
    _check_shape(P, "P", [(n, n)])
    _check_shape(z, "z", [(None,)])
    m = z.shape[0]
    _check_shape(H, "H", [(m, n)])
    _check_shape(R, "R", [(m, m)])
    if spd_P:
        _check_spd(P, "P")
    _check_spd(R, "R")
    return x, P, z, H, R


def _covariance_update(P, H, R, form, k=None, M=None):
    """The filter's one covariance update (every path calls it): ``P, H, R`` → ``P⁺, K, S, L``.

    ``S = H P Hᵀ + R`` (thesis (1.3.8)) is factorized by Cholesky (LAPACK ``potrf``, lower
    triangle); ``K = P Hᵀ S⁻¹`` by two triangular solves (``potrs``) for the Joseph form, by a
    solve with ``S`` as it is (no symmetry assumed, as the listing's ``^(-1)``) for
    ``form="listing"``; ``P⁺`` is the Joseph form (:func:`_joseph`) or ``P − K H P`` (1.3.9,
    not symmetrized, as in the listing).  ``k``, ``M``: the update's index and count, for the
    error message.

    Returns
    -------
    P_new, K, S, L, HP : ndarray
        Shapes (n, n), (n, m), (m, m), (m, m), (m, n).
    """
    with np.errstate(over="ignore", invalid="ignore"):   # an overflow is reported by _guard_S
        HP = H @ P                                       # (m, n)
        S = HP @ H.T                                     # (1.3.8)  H P Hᵀ + R
        S += R
    _guard_S(S, k, M)
    if form == "joseph":
        L, info = _lapack.dpotrf(S, lower=1, clean=1)    # reads the lower triangle only
        if info != 0:
            raise InnovationCovarianceError(_NOT_PD, k, M)
        Kt, _ = _lapack.dpotrs(L, HP, lower=1)           # Kᵀ = S⁻¹ H P      (1.3.8)
        K = Kt.T
        P_new = _joseph(P, HP, H, K, Kt, R)              # Joseph form, symmetrized
    else:
        L, info = _lapack.dpotrf(0.5 * (S + S.T), lower=1, clean=1)
        if info != 0:                                    # S indefinite (P degraded, or P indefinite)
            raise InnovationCovarianceError(_NOT_PD, k, M)
        K = np.linalg.solve(S.T, H @ P.T).T              # P Hᵀ S⁻¹ (listing: ^(-1))
        P_new = P - K @ HP                               # (1.3.9), listing P(:,:,j)
    _guard_posterior(None, P_new, k, M)
    return P_new, K, S, L, HP


def _update_2d(x, P, z, H, R, form="joseph"):
    """One update for one run without input checks: the covariance update and ``x + K(z − Hx)``."""
    P_new, K, S, L, _ = _covariance_update(P, H, R, form)
    y = z - H @ x                                # innovation
    x_new = x + K @ y                            # (1.3.7)
    _guard_posterior(x_new, P_new)
    y_std, _ = _lapack.dtrtrs(L, y, lower=1)     # L⁻¹ y
    return x_new, P_new, K, y_std, S, L


def update(x, P, z, H, R):
    """One Joseph-form measurement update of a static state.

    Parameters
    ----------
    x : array_like, shape (n,)
        Prior estimate.
    P : array_like, shape (n, n)
        Prior covariance (symmetric positive definite).
    z : array_like, shape (m,)
        Measurement.
    H : array_like, shape (m, n)
        Measurement matrix, ``z = H x + eps``.
    R : array_like, shape (m, m)
        Measurement-noise covariance (symmetric positive definite).

    Returns
    -------
    x : ndarray, shape (n,)
        Posterior estimate, thesis (1.3.7).
    P : ndarray, shape (n, n)
        Posterior covariance, Joseph form ``(I−KH)P(I−KH)ᵀ + KRKᵀ``, symmetrized.
    K : ndarray, shape (n, m)
        Gain ``P Hᵀ S⁻¹``, thesis (1.3.8), from a Cholesky factorization of ``S``.
    y_std : ndarray, shape (m,)
        Standardized innovation ``L⁻¹(z − H x)`` with ``S = L Lᵀ``.
    S : ndarray, shape (m, m)
        Innovation covariance ``H P Hᵀ + R``.

    Raises
    ------
    ValueError
        Non-finite input, inconsistent shapes, ``P`` or ``R`` not SPD (the
        message names the input).
    InnovationCovarianceError
        (a ``ValueError``) ``S`` not finite (``H P Hᵀ`` overflowing, e.g. H of 1e200) or not
        positive definite, or a non-finite posterior.
    """
    x, P, z, H, R = _single_update_inputs(x, P, z, H, R, spd_P=True)
    x_new, P_new, K, y_std, S, _ = _update_2d(x, P, z, H, R)
    return x_new, P_new, K, y_std, S


def predict(x, P, F, Q):
    """Time update of a linear state, ``x ← F x``, ``P ← F P Fᵀ + Q`` (symmetrized).

    The static filter of the thesis has no time update; this one serves states that change
    between measurements (:mod:`gspnav.experiments.aiding`: Gauss–Markov GNSS errors, the navigation
    error renewed at a reset).  ``F`` may be rectangular (a state added or copied).

    Parameters
    ----------
    x : array_like, shape ([B,] n)
        Estimates (a leading batch axis of runs shares ``P``).
    P : array_like, shape (n, n)
        Covariance (symmetric positive semi-definite).
    F : array_like, shape (n2, n)
        Transition.
    Q : array_like, shape (n2, n2)
        Process-noise covariance (symmetric positive semi-definite).

    Returns
    -------
    x : ndarray, shape ([B,] n2)
    P : ndarray, shape (n2, n2)
        Exactly symmetric.

    Raises
    ------
    ValueError
        Non-finite input or inconsistent shapes (the message names the input).
    """
    x, P, F, Q = (_as_float_array(a, name) for a, name in ((x, "x"), (P, "P"), (F, "F"), (Q, "Q")))
    _check_shape(F, "F", [(None, None)])
    n2, n = F.shape
    _check_shape(x, "x", [(n,), (None, n)])
    _check_shape(P, "P", [(n, n)])
    _check_shape(Q, "Q", [(n2, n2)])
    P_new = F @ P @ F.T + Q
    return x @ F.T, 0.5 * (P_new + P_new.T)


def update_listing(x, P, z, H, R):
    """The listing's update, simple covariance form ``P − K H P`` (thesis (1.3.9)).

    Listing Г.3::

        K(:,:,j)=P(:,:,j-1)*H(:,:,j)'*(H(:,:,j)*P(:,:,j-1)*H(:,:,j)'+RP)^(-1);
        X_oc(:,j)=X_oc(:,j-1)+K(:,:,j)*(Z(:,N)-H(:,:,j)*X_oc(:,j-1));
        P(:,:,j)=P(:,:,j-1)-K(:,:,j)*H(:,:,j)*P(:,:,j-1);

    ``S`` is solved (not inverted explicitly; the difference from MATLAB's
    ``^(-1)`` is rounding only) and ``P`` is *not* symmetrized, as in the
    listing.  In exact arithmetic this equals :func:`update`; in floating point
    the difference of two nearly equal matrices may lose symmetry and positive
    definiteness when a measurement is much more informative than the prior.

    Parameters, returns and errors are those of :func:`update` (an indefinite ``S``, which the
    degraded ``P`` of this form can produce, is an :class:`InnovationCovarianceError`).
    """
    x, P, z, H, R = _single_update_inputs(x, P, z, H, R, spd_P=False)
    x_new, P_new, K, y_std, S, _ = _update_2d(x, P, z, H, R, form="listing")
    return x_new, P_new, K, y_std, S


# --------------------------------------------------------------------------- sequences
@dataclass(frozen=True)
class CovarianceSequence:
    """The measurement-independent part of the filter (gains and covariances).

    Attributes
    ----------
    P : ndarray, shape (..., M+1, n, n)
        ``P[..., 0] = P0``, ``P[..., k]`` after the k-th update.
    K : ndarray, shape (..., M, n, m)
        Gains.
    S : ndarray, shape (..., M, m, m)
        Innovation covariances.
    L : ndarray, shape (..., M, m, m)
        Lower Cholesky factors of ``S`` (an ``S`` that is not finite or not positive
        definite is an :class:`InnovationCovarianceError`, in either form).
    form : str
        ``"joseph"`` or ``"listing"``.
    """

    P: np.ndarray
    K: np.ndarray
    S: np.ndarray
    L: np.ndarray
    form: str


@dataclass(frozen=True)
class FilterResult:
    """Output of :func:`run_filter`. A leading batch axis ``B`` is present iff the input had one.

    Attributes
    ----------
    x : ndarray, shape ([B,] M+1, n)
        Estimates; ``x[..., 0, :] = x0`` (listing ``X_oc(:,1)``), ``x[..., k, :]``
        after the k-th update.
    P : ndarray, shape ([B,] M+1, n, n)
        Covariances (a read-only broadcast view when ``H`` is shared by the batch).
    K : ndarray, shape ([B,] M, n, m)
        Gains.
    y_std : ndarray, shape ([B,] M, m)
        Standardized innovations ``L_k⁻¹(z_k − H_k x_{k−1})``.
    nis : ndarray, shape ([B,] M)
        Normalized innovation squared ``|y_std|²`` (χ²(m) under the model).
    S : ndarray, shape ([B,] M, m, m)
        Innovation covariances.
    form : str
        ``"joseph"`` or ``"listing"``.
    """

    x: np.ndarray
    P: np.ndarray
    K: np.ndarray
    y_std: np.ndarray
    nis: np.ndarray
    S: np.ndarray
    form: str


def _covariance_2d(H_seq, R_seq, P0, form):
    """One covariance sequence, H_seq (M, m, n), R_seq (M, m, m).  Lean loop: LAPACK calls."""
    M, m, n = H_seq.shape
    P = np.empty((M + 1, n, n))
    K = np.empty((M, n, m))
    S = np.empty((M, m, m))
    L = np.empty((M, m, m))
    P[0] = P0
    Pk = P0.copy()
    for k in range(M):
        Pk, K[k], S[k], L[k], _ = _covariance_update(Pk, H_seq[k], R_seq[k], form, k, M)
        P[k + 1] = Pk
    return P, K, S, L


def _covariance_stacked(H_seq, R_seq, P0, form):
    """One sequence per run: H_seq (B, M, m, n), R_seq (M, m, m); :func:`_covariance_2d` run by run."""
    B, M, m, n = H_seq.shape
    P, K, S, L = (np.empty((B, M + 1, n, n)), np.empty((B, M, n, m)), np.empty((B, M, m, m)),
                  np.empty((B, M, m, m)))
    for b in range(B):
        try:
            P[b], K[b], S[b], L[b] = _covariance_2d(H_seq[b], R_seq, P0, form)
        except InnovationCovarianceError as exc:
            raise InnovationCovarianceError(str(exc).split(": ", 1)[1], exc.update, M, b) from None
    return P, K, S, L


def _prepare_H_R_P0(H_seq, R, P0):
    H_seq = _as_float_array(H_seq, "H_seq")
    _check_shape(H_seq, "H_seq", [(None, None, None), (None, None, None, None)])
    M, m, n = H_seq.shape[-3:]
    if M < 1 or m < 1 or n < 1:
        raise ValueError(f"H_seq has shape {H_seq.shape}; every dimension must be ≥ 1")
    R = _as_float_array(R, "R")
    _check_shape(R, "R", [(m, m), (M, m, m)])
    _check_spd(R, "R")
    R_seq = np.broadcast_to(R, (M, m, m))
    P0 = _as_float_array(P0, "P0")
    _check_shape(P0, "P0", [(n, n)])
    _check_spd(P0, "P0")
    return H_seq, R_seq, P0


def _check_form(form):
    if form not in ("joseph", "listing"):
        raise ValueError(f"form must be 'joseph' or 'listing'; got {form!r}")


def _sequence_inputs(z_seq, H_seq, R, x0, P0):
    """Validated inputs of a whole measurement sequence (:func:`run_filter`, the batch least squares).

    Returns ``z_seq ([B,]M,m), H_seq ([B,]M,m,n), R_seq (M,m,m), x0 (n,)|(B,n), P0 (n,n), batched``.
    """
    z_seq = _as_float_array(z_seq, "z_seq")
    _check_shape(z_seq, "z_seq", [(None, None), (None, None, None)])
    batched = z_seq.ndim == 3
    H_seq, R_seq, P0 = _prepare_H_R_P0(H_seq, R, P0)
    M, m, n = H_seq.shape[-3:]
    if z_seq.shape[-2:] != (M, m):
        raise ValueError(f"z_seq has shape {z_seq.shape}; expected ([B,] {M}, {m}) to match H_seq {H_seq.shape}")
    if H_seq.ndim == 4 and (not batched or H_seq.shape[0] != z_seq.shape[0]):
        raise ValueError(f"H_seq has shape {H_seq.shape}; a per-run H needs z_seq of shape "
                         f"({H_seq.shape[0]}, {M}, {m}), got {z_seq.shape}")
    x0 = _as_float_array(x0, "x0")
    _check_shape(x0, "x0", [(n,), (z_seq.shape[0], n)] if batched else [(n,)])
    return z_seq, H_seq, R_seq, x0, P0, batched


def covariance_sequence(H_seq, R, P0, *, form="joseph"):
    """Gains and covariances of the static filter (independent of the measurements).

    Parameters
    ----------
    H_seq : array_like, shape (M, m, n) or (B, M, m, n)
        Measurement matrices, shared or one sequence per run.
    R : array_like, shape (m, m) or (M, m, m)
        Measurement-noise covariance, constant or per update (shared by runs).
    P0 : array_like, shape (n, n)
        Prior covariance.
    form : {"joseph", "listing"}
        Covariance update: Joseph form (default) or the listing's ``P − KHP``.

    Returns
    -------
    CovarianceSequence
        With a leading ``B`` axis iff ``H_seq`` has one.  Cache it when the same
        ``H`` and ``R`` are used for many measurement sets.

    Raises
    ------
    ValueError
        Bad inputs (named).  :class:`InnovationCovarianceError` (a ``ValueError``) naming the
        update (and the run of a batch) whose ``S`` is not finite or not positive definite, or
        whose posterior covariance is not finite.
    """
    _check_form(form)
    H_seq, R_seq, P0 = _prepare_H_R_P0(H_seq, R, P0)
    if H_seq.ndim == 3:
        P, K, S, L = _covariance_2d(H_seq, R_seq, P0, form)
    else:
        P, K, S, L = _covariance_stacked(H_seq, R_seq, P0, form)
    return CovarianceSequence(P=P, K=K, S=S, L=L, form=form)


def _kernel_input(a):
    """``a`` as a read-only C-ordered float array (a copy only if it is not C-ordered float): the
    compiled kernels then see one array type for their inputs, so each compiles once."""
    out = np.ascontiguousarray(a, dtype=float)
    if out.flags.writeable:
        out = out.view()
        out.flags.writeable = False
    return out


@numba.njit(cache=True, nogil=True, inline="always")
def _row_times_runs(A, k, M, i, V, per_run, acc):  # pragma: no cover - compiled
    """``acc[b] = Σ_j A[q, i, j] V[j, b]`` over j in order, q = k (shared) or b·M + k (per run)."""
    acc[:] = 0.0
    for j in range(V.shape[0]):
        vj = V[j]
        if per_run:
            for b in range(acc.shape[0]):
                acc[b] += A[b * M + k, i, j] * vj[b]
        else:
            aij = A[k, i, j]
            for b in range(acc.shape[0]):
                acc[b] += aij * vj[b]


@numba.njit(cache=True, nogil=True)
def _state_kernel(z, H, K, X, Y):  # pragma: no cover - compiled; tested against the textbook update
    """The state recursion with given gains, run by run: ``y = z − H x``, ``x ← x + K y`` (1.3.7).

    z (B, M, m); H (M|B·M, m, n), K (M|B·M, n, m) shared or one sequence per run; X (B, M + 1, n)
    with the prior in ``X[:, 0]``; Y (B, M, m) the innovations.  Every sum runs over its index in
    order, so a run's numbers do not depend on the processor's BLAS kernel nor on the other runs.
    The innermost loops run over the runs (independent sums, vectorized), on scratch copies of
    the current x and y laid out run-contiguous.
    """
    B, M, m = z.shape
    n = X.shape[2]
    per_run = H.shape[0] != M
    xs = np.empty((n, B))
    ys = np.empty((m, B))
    acc = np.empty(B)
    for i in range(n):
        for b in range(B):
            xs[i, b] = X[b, 0, i]
    for k in range(M):
        for i in range(m):
            _row_times_runs(H, k, M, i, xs, per_run, acc)
            for b in range(B):
                ys[i, b] = z[b, k, i] - acc[b]
                Y[b, k, i] = ys[i, b]
        for i in range(n):
            _row_times_runs(K, k, M, i, ys, per_run, acc)
            for b in range(B):
                xs[i, b] = xs[i, b] + acc[b]
                X[b, k + 1, i] = xs[i, b]


def run_filter(z_seq, H_seq, R, x0, P0, *, form="joseph", covariance=None):
    """Run the static-parameter filter over a measurement sequence (thesis (1.3.7)–(1.3.9)).

    The recursion over the M updates is sequential; everything is vectorized
    over the optional leading batch axis ``B`` of runs.

    Parameters
    ----------
    z_seq : array_like, shape (M, m) or (B, M, m)
        Measurements (one run, or B runs).
    H_seq : array_like, shape (M, m, n) or (B, M, m, n)
        Measurement matrices; shared by all runs or one sequence per run.
    R : array_like, shape (m, m) or (M, m, m)
        Measurement-noise covariance (SPD), constant or per update.
    x0 : array_like, shape (n,) or (B, n)
        Prior estimate (listing ``X_oc(:,1)=0``).
    P0 : array_like, shape (n, n)
        Prior covariance (listing ``P(:,:,1)=eye(30)``).
    form : {"joseph", "listing"}
        Joseph form (default) or the listing's simple form ``P − KHP``.
    covariance : CovarianceSequence, optional
        A precomputed :func:`covariance_sequence` for the same ``H_seq``, ``R``,
        ``P0`` and ``form`` (not re-validated against them).

    Returns
    -------
    FilterResult
    """
    _check_form(form)
    z_seq, H_seq, R_seq, x0, P0, batched = _sequence_inputs(z_seq, H_seq, R, x0, P0)
    M, m, n = H_seq.shape[-3:]

    if covariance is None:
        covariance = covariance_sequence(H_seq, R_seq if R_seq.ndim == 3 else R, P0, form=form)
    elif (covariance.form != form or covariance.K.shape[-3:] != (M, n, m)
          or covariance.K.shape[:-3] != H_seq.shape[:-3]):
        raise ValueError(f"covariance (form {covariance.form!r}, K {covariance.K.shape}) does not match "
                         f"H_seq {H_seq.shape} / form {form!r}")
    K, L, S, P = covariance.K, covariance.L, covariance.S, covariance.P

    zb = np.ascontiguousarray(z_seq if batched else z_seq[None])  # (B', M, m)
    Bn = zb.shape[0]
    X = np.empty((Bn, M + 1, n))
    Y = np.empty((Bn, M, m))
    X[:, 0] = np.broadcast_to(x0, (Bn, n))
    per_run = H_seq.ndim == 4
    _state_kernel(_kernel_input(zb), _kernel_input(H_seq.reshape(-1, m, n)), _kernel_input(K.reshape(-1, n, m)), X, Y)
    Y = _standardize(L if per_run else L[None], Y)                        # L⁻¹ y
    nis = np.einsum("...i,...i->...", Y, Y)

    if per_run:
        Pout, Kout, Sout = P, K, S
    elif batched:
        Pout = np.broadcast_to(P, (Bn,) + P.shape)
        Kout = np.broadcast_to(K, (Bn,) + K.shape)
        Sout = np.broadcast_to(S, (Bn,) + S.shape)
    else:
        Pout, Kout, Sout = P, K, S
    if not batched:
        X, Y, nis = X[0], Y[0], nis[0]
    return FilterResult(x=X, P=Pout, K=Kout, y_std=Y, nis=nis, S=Sout, form=form)


@numba.njit(cache=True, nogil=True)
def _forward_kernel(L, Y, out):  # pragma: no cover - compiled; tested against a triangular solve
    """Forward substitution ``out[b, t] = L[t]⁻¹ Y[b, t]``: L (T|B·T, m, m) lower, Y and out (B, T, m).

    Row by row, the sum over ``j < i`` left to right: the same numbers for a run whatever the
    other runs of the batch (no blocking that depends on the number of right-hand sides).  The
    innermost loops run over the runs (independent sums, vectorized), on a scratch copy of the
    rows of one ``t`` laid out run-contiguous.
    """
    B, T, m = Y.shape
    per_run = L.shape[0] != T
    w = np.empty((m, B))
    for t in range(T):
        for i in range(m):
            wi = w[i]
            for b in range(B):
                wi[b] = Y[b, t, i]
            for j in range(i):
                wj = w[j]
                if per_run:
                    for b in range(B):
                        wi[b] -= L[b * T + t, i, j] * wj[b]
                else:
                    lij = L[t, i, j]
                    for b in range(B):
                        wi[b] -= lij * wj[b]
            for b in range(B):
                wi[b] = wi[b] / L[b * T + t if per_run else t, i, i]
                out[b, t, i] = wi[b]


def solve_lower(L, Y):
    """``L⁻¹ y`` for stacks of lower-triangular factors (e.g. Cholesky factors of S or P).

    Parameters
    ----------
    L : array_like, shape (T, m, m) or (B, T, m, m)
        Lower triangular (the upper triangle is not read), shared by all B or one per run.
    Y : array_like, shape (B, T, m)

    Returns
    -------
    ndarray, shape (B, T, m)
        NaN at every ``t`` whose factor is not finite.  A run's numbers do not depend on the other
        runs of the batch (compiled forward substitution, not a blocked BLAS solve).
    """
    Y = np.asarray(Y, dtype=float)
    L = np.asarray(L, dtype=float)
    B, T, m = Y.shape
    if L.shape[-3:] != (T, m, m) or L.ndim not in (3, 4) or (L.ndim == 4 and L.shape[0] != B):
        raise ValueError(f"L: expected shape ({T}, {m}, {m}) or ({B}, {T}, {m}, {m}) for Y {Y.shape}, got {L.shape}")
    out = np.empty((B, T, m))
    _forward_kernel(_kernel_input(L.reshape(-1, m, m)), _kernel_input(Y), out)
    bad = ~np.all(np.isfinite(L), axis=(-1, -2))                     # (T,) or (B, T)
    if np.any(bad):
        out[np.broadcast_to(bad, (B, T))] = np.nan
    return out


def _standardize(L, Y):
    """``L⁻¹ y`` for stacks: L (B|1, M, m, m) lower, Y (B, M, m); NaN where L is NaN."""
    return solve_lower(L[0] if L.shape[0] == 1 else L, Y)
