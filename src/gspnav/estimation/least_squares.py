"""The batch (information-form) solution of the static estimation problem: the filter's independent check.

The static-parameter Kalman filter (:mod:`gspnav.estimation.kalman`, thesis (1.3.6)–(1.3.9))
reaches, after its M updates and in exact arithmetic, the minimizer of::

    |x − x0|²_{P0⁻¹} + Σ_k |z_k − H_k x|²_{R_k⁻¹}

:func:`batch_least_squares` computes that minimizer and its covariance at once, with an
orthogonal (QR) factorization of the whitened, column-equilibrated stacked design matrix, which
squares neither the condition number nor the column scaling: a solution by another method, to
compare the recursion with (the chapter on Kalman estimation, the tests).  The inputs are
validated as those of :func:`gspnav.estimation.kalman.run_filter`.
"""

from typing import NamedTuple

import numpy as np
from scipy.linalg import solve_triangular as _solve_triangular

from gspnav.estimation.kalman import _sequence_inputs

__all__ = ["LeastSquaresResult", "batch_least_squares"]


class LeastSquaresResult(NamedTuple):
    """Output of :func:`batch_least_squares` (unpacks as ``x, P, cond_info, cond_equil``).

    Attributes
    ----------
    x : ndarray, shape ([B,] n)
        Estimate after all M measurements.
    P : ndarray, shape ([B,] n, n)
        Its covariance ``(P0⁻¹ + Σ HᵀR⁻¹H)⁻¹``.
    cond_information : float or ndarray ([B],)
        2-norm condition number of the information matrix
        ``J = P0⁻¹ + Σ H_kᵀ R_k⁻¹ H_k`` as given (no scaling).
    cond_equilibrated : float or ndarray ([B],)
        Condition number of ``D J D`` with ``D`` the column equilibration used in
        the solution — the one that governs the accuracy of the QR solve is the
        square root of this (the QR works on ``A D`` with ``J = AᵀA``).
    """

    x: np.ndarray
    P: np.ndarray
    cond_information: np.ndarray
    cond_equilibrated: np.ndarray


def batch_least_squares(z_seq, H_seq, R, x0, P0):
    """Independent information-form solution of the static estimation problem.

    ``x̂ = (P0⁻¹ + Σ H_kᵀR_k⁻¹H_k)⁻¹ (P0⁻¹x0 + Σ H_kᵀR_k⁻¹z_k)``,
    ``P = (P0⁻¹ + Σ H_kᵀR_k⁻¹H_k)⁻¹`` — the minimizer of
    ``|x − x0|²_{P0⁻¹} + Σ |z_k − H_k x|²_{R_k⁻¹}``, which the recursive filter
    reaches after M updates in exact arithmetic.

    Method: whiten with the Cholesky factors ``P0 = L0 L0ᵀ``, ``R_k = Lr Lrᵀ``,
    stack ``A = [L0⁻¹; Lr⁻¹H_1; …; Lr⁻¹H_M]`` ((n + M m) × n) and
    ``b = [L0⁻¹x0; Lr⁻¹z_1; …]``, scale the columns of ``A`` to unit norm
    (``D``), and solve by a thin QR, ``A D = Q T``: ``x̂ = D T⁻¹ Qᵀ b``,
    ``P = D T⁻¹ T⁻ᵀ D``.  The information matrix ``J = AᵀA`` is never formed
    for the solve, so the error grows with ``cond(A D) = √cond(D J D)`` rather
    than with ``cond(J)``.

    Parameters
    ----------
    z_seq : array_like, shape (M, m) or (B, M, m)
    H_seq : array_like, shape (M, m, n) or (B, M, m, n)
    R : array_like, shape (m, m) or (M, m, m)
    x0 : array_like, shape (n,) or (B, n)
    P0 : array_like, shape (n, n)

    Returns
    -------
    LeastSquaresResult
    """
    z_seq, H_seq, R_seq, x0, P0, batched = _sequence_inputs(z_seq, H_seq, R, x0, P0)
    M, m, n = H_seq.shape[-3:]

    L0 = np.linalg.cholesky(P0)
    Lr = np.linalg.cholesky(R_seq)                                  # (M, m, m)
    # whitening Lr⁻¹ H, Lr⁻¹ z (stacked LAPACK solves; Lr is triangular, LU is exact on it)
    Hw = np.linalg.solve(Lr if H_seq.ndim == 3 else Lr[None], H_seq)
    zw = np.linalg.solve(Lr if z_seq.ndim == 2 else Lr[None], z_seq[..., None])[..., 0]
    L0inv = _solve_triangular(L0, np.eye(n), lower=True, check_finite=False)
    x0w = x0 @ L0inv.T                                              # (…, n)

    lead = H_seq.shape[:-3]                                         # () or (B,)
    A = np.concatenate([np.broadcast_to(L0inv, lead + (n, n)), Hw.reshape(lead + (M * m, n))], axis=-2)
    zlead = z_seq.shape[:-2]
    b = np.concatenate([np.broadcast_to(x0w, zlead + (n,)), zw.reshape(zlead + (M * m,))], axis=-1)

    d = 1.0 / np.linalg.norm(A, axis=-2)                            # column equilibration D
    Q, T = np.linalg.qr(A * d[..., None, :])                        # thin QR
    if H_seq.ndim == 3:
        qtb = b @ Q                                                 # ([B,] n)
        xs = _solve_triangular(T, qtb.T if batched else qtb, lower=False, check_finite=False)
        xs = xs.T if batched else xs
    else:
        qtb = np.einsum("bkn,bk->bn", Q, b)
        xs = _solve_triangular(T, qtb[..., None], lower=False, check_finite=False)[..., 0]
    x_hat = xs * d
    Tinv = _solve_triangular(T, np.broadcast_to(np.eye(n), T.shape), lower=False, check_finite=False)
    P = (Tinv @ np.swapaxes(Tinv, -1, -2)) * d[..., :, None] * d[..., None, :]
    P = 0.5 * (P + np.swapaxes(P, -1, -2))

    sv = np.linalg.svd(T / d[..., None, :], compute_uv=False)      # A = Q T D⁻¹: same singular values
    cond_info = (sv[..., 0] / sv[..., -1]) ** 2
    sv_e = np.linalg.svd(T, compute_uv=False)
    cond_equil = (sv_e[..., 0] / sv_e[..., -1]) ** 2
    if batched and H_seq.ndim == 3:
        P = np.broadcast_to(P, (z_seq.shape[0], n, n))
        cond_info = np.broadcast_to(cond_info, (z_seq.shape[0],))
        cond_equil = np.broadcast_to(cond_equil, (z_seq.shape[0],))
    return LeastSquaresResult(x=x_hat, P=P, cond_information=cond_info, cond_equilibrated=cond_equil)
