"""The consider (Schmidt–Kalman) filter: estimate only some states, carry the others' uncertainty.

Under realistic GNSS errors most of the 30 parameters are not observable by ``t_c`` (their σ ratio
stays above 0.5, :mod:`gspnav.experiments.real_gnss`).  A full filter still updates them, with
gains that only reflect its model; a *consider* filter (Schmidt 1966; Bierman 1977, ch. 8)
estimates only a chosen subset ``s`` and treats the rest, ``c``, as *consider parameters*: their
estimates stay at the prior (zero), but their covariance and their cross-covariance with ``s`` are
propagated, so that the gain of ``s`` accounts for them.  With the optimal gain
``K = P⁻Hᵀ S⁻¹`` and ``E`` the selection of the estimated rows::

    K_c = E K,   P⁺ = (I − K_c H) P⁻ (I − K_c H)ᵀ + K_c R K_cᵀ   (Joseph form, any gain)

The time update is the model's (``P⁻ = F P Fᵀ + Q``).  The covariance is then the true error
covariance of this suboptimal filter under the model: its NEES is χ² when the model is the truth,
and the consider states' variance never falls below what the estimated ones cannot explain.

It runs on any :class:`gspnav.estimation.error_dynamics.ErrorStateModel` (e.g. the augmented model
of :mod:`gspnav.estimation.gnss_augmented`) and returns an
:class:`gspnav.estimation.error_state.ErrorStateCovariance`, so that the state recursion is
:func:`gspnav.estimation.error_state.run_filter` with ``covariance=``.
"""

import numpy as np

from gspnav.base.readonly import freeze as _freeze
from gspnav.estimation.error_dynamics import ErrorStateModel
from gspnav.estimation.error_state import ErrorStateCovariance
from gspnav.estimation.kalman import _covariance_update

__all__ = ["consider_covariance"]


def consider_covariance(model, estimated):
    """The consider filter's covariance recursion (module docstring).

    Parameters
    ----------
    model : gspnav.estimation.error_dynamics.ErrorStateModel
    estimated : array_like of bool, shape (n,)
        The states the filter estimates; the others are consider states (gain zero).

    Returns
    -------
    gspnav.estimation.error_state.ErrorStateCovariance
        ``K`` with zero rows for the consider states; ``S``, ``L`` the innovation covariance and its
        Cholesky factor (the NIS of :func:`gspnav.estimation.error_state.run_filter` uses them).

    Raises
    ------
    ValueError
        ``estimated`` not a boolean vector of the state's size.
    """
    if not isinstance(model, ErrorStateModel):
        raise ValueError(f"model: must be an ErrorStateModel, got {type(model).__name__}")
    E = np.asarray(estimated)
    n = model.layout.n
    if E.dtype != bool or E.shape != (n,):
        raise ValueError(f"estimated: must be a boolean vector of {n} states, got {E.dtype} {E.shape}")
    F, Q, H, R = (np.asarray(a, float) for a in (model.F, model.Q, model.H, model.R))
    M, m = F.shape[0], H.shape[0]
    P, P_pred = np.empty((M + 1, n, n)), np.empty((M, n, n))
    K, S, L = np.empty((M, n, m)), np.empty((M, m, m)), np.empty((M, m, m))
    P[0] = Pk = np.asarray(model.P0, float)
    eye = np.eye(n)
    for k in range(M):
        Pp = F[k] @ Pk @ F[k].T + Q[k]
        Pp = 0.5 * (Pp + Pp.T)
        Rk = R if R.ndim == 2 else R[k]
        _, K_opt, S[k], L[k], _ = _covariance_update(Pp, H, Rk, "joseph", k, M)
        Kc = np.where(E[:, None], K_opt, 0.0)
        A = eye - Kc @ H
        Pk = A @ Pp @ A.T + Kc @ Rk @ Kc.T
        Pk = 0.5 * (Pk + Pk.T)
        P_pred[k], K[k], P[k + 1] = Pp, Kc, Pk
    return ErrorStateCovariance(P=_freeze(P), P_pred=_freeze(P_pred), K=_freeze(K), S=_freeze(S), L=_freeze(L))
