"""The filter across resets: the after-reset influence functions, the filter models, the runs."""

from dataclasses import dataclass, replace

import numpy as np

from gspnav.base import checks as _checks
from gspnav.base.readonly import freeze as _freeze
from gspnav.estimation import correction as _correction
from gspnav.estimation import kalman as _kalman
from gspnav.estimation import prepared as _prepared
from gspnav.experiments import consistency as _consistency
from gspnav.experiments import montecarlo as _montecarlo
from gspnav.experiments import scenarios as _scenarios
from gspnav.experiments.aiding._common import COMPENSATED, FILTERS
from gspnav.experiments.aiding.schedules import GaussMarkov, Schedule, draw_gnss, gnss_samples
from gspnav.model import errors as _errors
from gspnav.model import influence as _influence
from gspnav.model import injection as _injection
from gspnav.model import platform as _platform

# ----------------------------------------------------------------------------- the states, by name
# The filter's state is [x, g, d]: the 30 normalized errors x, the Gauss–Markov GNSS errors g (augmented filter
# only), the GNSS error d of the last reset's fix (from the first reset on, the last N_GNSS): 30, 36 or 42 states.
#: States of g and of d: position and velocity errors.
N_GNSS = 6
#: x and g in the filter's state.
X_STATES, G_STATES = slice(0, _errors.N_PARAMETERS), slice(_errors.N_PARAMETERS, _errors.N_PARAMETERS + N_GNSS)
#: Columns of the propagation in :func:`reset_influence`: H(t_k), the navigation error after the reset, the lag.
_COLUMNS_H, _COLUMNS_PHI, _COLUMNS_KICK = X_STATES, G_STATES, slice(G_STATES.stop, G_STATES.stop + _errors.N_PARAMETERS)


def _d_states(n_state):
    """d in a state of ``n_state`` states: its last ``N_GNSS``."""
    return slice(n_state - N_GNSS, n_state)


# ----------------------------------------------------------------------------- linear model after resets
@dataclass(frozen=True)
class ResetInfluence:
    """The linear measurement model along an aided flight.

    Attributes
    ----------
    T : ndarray, shape (N, 6, 30)
        ``∂(telemetry − reference)/∂e`` per SI unit of the residual errors of the current
        segment: ``H(t)`` before the first reset, ``H(t) − Φ(t, t_k) H(t_k)`` after the k-th.
    Phi : ndarray, shape (N, 6, 6)
        ``Φ(t, t_k)``, the effect of the navigation error just after the last reset (zero
        before the first).
    kick : ndarray, shape (N, 6, 30)
        ``Φ(t, t_k) [0; J(t_k) Δt/2]``: the listing's one-sample lag of the compensation (its
        trapezoid still uses the acceleration measured before the reset at ``t_k``), per SI
        unit of the compensation increment ``e_{k−1} − e_k = σ (x̂_k − x̂_{k−1})``; ``J`` is
        :func:`gspnav.model.influence.acceleration_jacobian`.  Zero before the first reset.
    """

    T: np.ndarray
    Phi: np.ndarray
    kick: np.ndarray


def reset_influence(source, sched):
    """The influence of the residual errors and of the reset error after every reset (:class:`ResetInfluence`).

    ``telemetry − reference = T e_k + Φ d_k + kick (e_{k−1} − e_k)`` to first order inside
    segment k (see the module docstring); one linearized propagation per segment, of the 30
    columns ``H(t_k)``, the identity and the lag.

    Parameters
    ----------
    source : gspnav.estimation.prepared.Prepared
    sched : Schedule
    """
    flight, H = source.flight, source.H_si
    N = len(flight.t)
    J = _influence.acceleration_jacobian(flight)
    T = np.array(H, dtype=float)
    Phi = np.zeros((N, 6, 6))
    kick = np.zeros((N, 6, 30))
    bounds = list(sched.n_corrections) + [N]
    for k in range(len(sched.n_corrections)):
        a, b = bounds[k], bounds[k + 1]
        seg = replace(flight, t=flight.t[a:b], wdot=flight.wdot[a:b], r=flight.r[a:b], v=flight.v[a:b])
        x0 = np.concatenate([H[a], np.eye(N_GNSS), np.zeros((N_GNSS, _errors.N_PARAMETERS))], axis=-1)  # (6, 66)
        du = np.zeros((b - a - 1, 3, _COLUMNS_KICK.stop))
        du[0, :, _COLUMNS_KICK] = 0.5 * float(flight.dt) * J[a]            # the lagged first trapezoid
        carried = _influence.propagate(seg, None, x0=x0, du=du)
        T[a:b] = H[a:b] - carried[..., _COLUMNS_H]
        Phi[a:b] = carried[..., _COLUMNS_PHI]
        kick[a:b] = carried[..., _COLUMNS_KICK]
    return ResetInfluence(T=_freeze(T), Phi=_freeze(Phi), kick=_freeze(kick))


# ----------------------------------------------------------------------------- the filters
@dataclass(frozen=True)
class FilterModel:
    """One filter choice for the GNSS errors.

    Attributes
    ----------
    kind : {"white", "inflated", "augmented"}
    R : ndarray, shape (6, 6)
        Measurement-noise covariance of the white part the filter assumes.
    R_reset : ndarray, shape (6, 6)
        Covariance of a fresh reset error (``white``, ``inflated``: their ``R``).
    gm : GaussMarkov or None
        The Gauss–Markov model of the augmented states.
    exact_fix : bool
        The fixes are known exact (``white``, error-free GNSS): no reset-error states ``d``.
    """

    kind: str
    R: np.ndarray
    R_reset: np.ndarray
    gm: object = None
    exact_fix: bool = False


def filter_model(source, kind="white", gm=None, *, exact_fix=False):
    """The filter's noise model (:class:`FilterModel`), see the module docstring.

    Parameters
    ----------
    source : gspnav.estimation.prepared.Prepared
        Its ``R`` is the white part.
    kind : {"white", "inflated", "augmented"}
    gm : GaussMarkov, optional
        The correlated GNSS errors (required for ``inflated`` and ``augmented``; for
        ``white`` its variances are added to R).
    exact_fix : bool
        ``white`` without ``gm`` only: no reset-error states (package docstring, "Why repeated aiding …").
    """
    _checks.option(kind, "kind", FILTERS)
    if exact_fix and (kind != "white" or gm is not None):
        raise ValueError(f"exact_fix: only the white filter without gm knows its fixes exact, got kind={kind!r}")
    if gm is not None and not isinstance(gm, GaussMarkov):
        raise ValueError(f"gm: must be a GaussMarkov (aiding.gauss_markov), got {type(gm).__name__}")
    if gm is None and kind != "white":
        raise ValueError(f"gm: the {kind!r} filter needs the Gauss–Markov model")
    R0 = np.array(source.R, float)
    if kind == "augmented":
        return FilterModel(kind, _freeze(R0), _freeze(R0), gm)
    R = R0.copy()
    if gm is not None:
        var = gm.sigma ** 2
        if kind == "inflated":
            dt_u = float(source.flight.dt) * source.update_stride
            a = gm.decay(dt_u)
            var = var * (1.0 + a) / (1.0 - a)
        R = R0 + np.diag(var)
    return FilterModel(kind, _freeze(R), _freeze(np.zeros((6, 6)) if exact_fix else R), None, bool(exact_fix))


def _predict_gm(gm, dt_s, n):
    """Transition and process noise of the Gauss–Markov states (``G_STATES`` of ``n`` states) over ``dt_s``."""
    F, Q = np.eye(n), np.zeros((n, n))
    if dt_s > 0:
        a = gm.decay(dt_s)
        F[G_STATES, G_STATES] = np.diag(a)
        Q[G_STATES, G_STATES] = np.diag(gm.sigma ** 2 * (1.0 - a * a))
    return F, Q


def _embed(n_from, n_to, rows_from):
    """``J`` (n_to, n_from): identity on the first ``n_from`` rows, plus rows copied from ``rows_from``."""
    J = np.eye(n_to, n_from)
    J[n_from + np.arange(len(rows_from)), list(rows_from)] = 1.0
    return J


# ----------------------------------------------------------------------------- the runs
@dataclass(frozen=True)
class AidingRun:
    """What :func:`simulate` returns for B runs (read-only).

    Attributes
    ----------
    dr, dv : ndarray, shape (2, B, N, 3)
        Reference − telemetry, m and m/s, for ``CURVES`` (inertial, aided).
    x_hat : ndarray, shape (B, M + 1, 30)
        Normalized estimates of the 30 errors, row 0 the prior, then after every update.
    P : ndarray, shape (M + 1, 30, 30)
        Their covariance (the 30 × 30 block of the filter's P).
    t_updates_s : ndarray, shape (M,)
    nis : ndarray, shape (B, M)
        Normalized innovations squared (χ²(6) under the filter's model).
    truth : ndarray, shape (B, 30)
        ``p/σ``, what the estimate converges to.
    compensated : ndarray, shape (B, K, 30)
        The estimates compensated at the resets.
    P_full : ndarray, shape (M + 1, n, n)
        The filter's whole covariance after every update (n = 30, 36 or 42: the 30 errors, the
        Gauss–Markov states, the reset error; zero-padded where a state does not exist yet).
    """

    dr: np.ndarray
    dv: np.ndarray
    x_hat: np.ndarray
    P: np.ndarray
    t_updates_s: np.ndarray
    nis: np.ndarray
    truth: np.ndarray
    compensated: np.ndarray
    P_full: np.ndarray


def _check_inputs(source, sched, p, at_updates, at_resets, model):
    if not isinstance(source, _prepared.Prepared):
        raise ValueError(f"source: must be a gspnav.estimation.prepared.Prepared, got {type(source).__name__}")
    if source.rules.name != "consistent":
        raise ValueError(f"source: aiding compensates with the 'consistent' rule; prepare the flight with "
                         f"variant='consistent', got {source.rules.name!r}")
    if not isinstance(sched, Schedule):
        raise ValueError(f"sched: must be an aiding.Schedule, got {type(sched).__name__}")
    if not isinstance(model, FilterModel):
        raise ValueError(f"model: must be an aiding.FilterModel, got {type(model).__name__}")
    p = _checks.array(p, "p", shape=(None, _errors.N_PARAMETERS))
    B, M, K = p.shape[0], len(sched.idx_updates), len(sched.n_corrections)
    return p, _checks.array(at_updates, "at_updates", shape=(B, M, 6)), _checks.array(at_resets, "at_resets",
                                                                                     shape=(B, K, 6))


def _recompensate(flight, p_after, A_before, applied, n_c):
    """The consistent rule at a later reset: instruments ``+= applied``, attitude minus the estimated one."""
    A_hat = _platform.platform_matrix(flight, -applied, stop=n_c + 1, last_only=True)
    out = p_after.copy()
    out[..., COMPENSATED] += applied[..., COMPENSATED]
    return out, A_before - (A_hat - np.eye(3))


@dataclass(frozen=True)
class _Setting:
    """What every step of one :func:`simulate` call reads (local to the call)."""

    source: object                  # gspnav.estimation.prepared.Prepared
    sched: Schedule
    model: FilterModel
    lin: ResetInfluence
    up: np.ndarray                  # (B, M, 6) GNSS − reference at the updates

    @property
    def aug(self):
        return self.model.kind == "augmented"


@dataclass
class _Track:
    """The filter along one :func:`simulate` call: its state, the compensated estimates, its records (mutable)."""

    x: np.ndarray                   # (B, n): x (30), g (6) if augmented, d (6) after the first reset
    P: np.ndarray                   # (n, n), shared by the runs
    t_last: float                   # time of the last Gauss–Markov prediction, s
    X_hist: np.ndarray              # (B, M + 1, 30)
    P_hist: np.ndarray              # (M + 1, n_max, n_max)
    nis: np.ndarray                 # (B, M)
    x_comp: np.ndarray              # (B, 30) the normalized estimates compensated so far
    dx_comp: np.ndarray             # (B, 30) the last compensation's increment of them


def _start_track(st, B):
    """The filter's prior: state [x (30), g (6) if augmented, d (6) after the first reset]."""
    source, aug, M = st.source, st.aug, len(st.sched.idx_updates)
    n_start = G_STATES.stop if aug else X_STATES.stop       # d enters at the first reset
    n_max = n_start + (0 if st.model.exact_fix else N_GNSS)
    P = np.array(source.P0) if not aug else np.diag(np.concatenate([np.diag(source.P0), st.model.gm.sigma ** 2]))
    X_hist, P_hist = np.zeros((B, M + 1, 30)), np.zeros((M + 1, n_max, n_max))    # row 0: the prior
    P_hist[0, :P.shape[0], :P.shape[0]] = P
    t_last = 0.0 if not aug else float(source.flight.t[gnss_samples(st.sched)[0][0]])   # GM stationary at the 1st fix
    return _Track(x=np.zeros((B, n_start)), P=P, t_last=t_last, X_hist=X_hist, P_hist=P_hist, nis=np.empty((B, M)),
                  x_comp=np.zeros((B, 30)), dx_comp=np.zeros((B, 30)))


def _prepared_updates(st, tr, sel, dev_r, dev_v):
    """The updates ``sel`` of segment 0 by the filter of run_scenario (white or inflated filter).

    The prepared gain sequence (a prefix of it when there is no outage before the first
    correction), the same batched state recursion.
    """
    source, model, idx = st.source, st.model, st.sched.idx_updates
    Hx = source.H[np.searchsorted(source.idx_all, idx[sel])]
    z = -np.concatenate([dev_r[:, idx[sel]], dev_v[:, idx[sel]]], axis=-1) + st.up[:, sel]
    prefix = np.array_equal(idx[sel], source.idx_all[:sel.size]) and np.array_equal(model.R, source.R)
    cov = None
    if prefix:
        full = source.covariance
        cov = _kalman.CovarianceSequence(P=full.P[:sel.size + 1], K=full.K[:sel.size],
                                         S=full.S[:sel.size], L=full.L[:sel.size], form=full.form)
    fr = _kalman.run_filter(z, Hx, model.R, np.zeros(30), source.P0, form="joseph", covariance=cov)
    tr.x, tr.P = fr.x[:, -1], fr.P[0, -1]                                # P is shared by the runs
    tr.X_hist[:, 1:sel.size + 1] = fr.x[:, 1:]
    tr.P_hist[1:sel.size + 1, X_STATES, X_STATES] = fr.P[0, 1:]
    tr.nis[:, sel] = fr.nis


def _predict_to(st, tr, t_s):
    """The augmented filter's Gauss–Markov states predicted from the last prediction to ``t_s``."""
    F, Q = _predict_gm(st.model.gm, t_s - tr.t_last, tr.x.shape[1])
    tr.x, tr.P = _kalman.predict(tr.x, tr.P, F, Q)
    tr.t_last = t_s


def _sequential_updates(st, tr, sel, k, cur_r, cur_v):
    """The updates ``sel`` of segment ``k`` one after the other, the known compensation as an input."""
    source, lin, model, idx, t = st.source, st.lin, st.model, st.sched.idx_updates, st.source.flight.t
    h, sig = source.rules.h_sign, source.normalizer
    for i in sel:
        n_i = idx[i]
        n_state = tr.x.shape[1]
        if st.aug:
            _predict_to(st, tr, float(t[n_i]))
        Hrow = np.zeros((6, n_state))
        Hrow[:, X_STATES] = h * lin.T[n_i] * sig
        if st.aug:
            Hrow[:, G_STATES] = np.eye(N_GNSS)
        if k > 0 and not model.exact_fix:
            Hrow[:, _d_states(n_state)] = -lin.Phi[n_i]
        z = -np.concatenate([cur_r[:, n_i], cur_v[:, n_i]], axis=-1) + st.up[:, i]
        # the known compensation (and the lag of its first trapezoid) as an input
        z = z + tr.x_comp @ Hrow[:, X_STATES].T + (tr.dx_comp * sig) @ lin.kick[n_i].T
        cov = _kalman.covariance_sequence(Hrow[None], model.R, tr.P, form="joseph")
        fr = _kalman.run_filter(z[:, None], Hrow[None], model.R, tr.x, tr.P, form="joseph", covariance=cov)
        tr.x, tr.P = fr.x[:, -1], fr.P[0, -1]
        tr.X_hist[:, i + 1] = tr.x[:, X_STATES]
        tr.P_hist[i + 1, :n_state, :n_state] = tr.P
        tr.nis[:, i] = fr.nis[:, 0]


def _filter_at_reset(st, tr, k, t_s):
    """The filter at reset ``k`` (time ``t_s``): d, the GNSS error of the fix, enters the state or replaces the last."""
    if st.aug:
        _predict_to(st, tr, t_s)
    if st.model.exact_fix:                              # d = 0, known: no state
        return
    n = tr.x.shape[1] + (N_GNSS if k == 0 else 0)      # d enters the state at the first reset
    d = _d_states(n)
    if k == 0:                                          # d: a copy of g, or a fresh error
        F = _embed(n - N_GNSS, n, range(G_STATES.start, G_STATES.stop) if st.aug else ())
    else:                                               # d replaces the last one: g again, or a fresh error
        F = np.eye(n)
        F[d, d] = 0.0
        if st.aug:
            F[d, G_STATES] = np.eye(N_GNSS)
    Q = np.zeros((n, n))
    if not st.aug:
        Q[d, d] = st.model.R_reset
    tr.x, tr.P = _kalman.predict(tr.x, tr.P, F, Q)


def _navigation_after_reset(flight, p_after, A_after, n_k, stop, last_segment, dw_first, reset_error):
    """The aided solution from reset sample ``n_k`` to ``stop``: compensated instruments, reset to GNSS at ``n_k``.

    Returns ``(r, v, A_before, dw_last)``: the reset tail (:func:`gspnav.estimation.correction.reset_tail`)
    and, unless ``last_segment`` (the segment ends the flight), the platform matrix and the δẇ at ``stop``.
    """
    seg = flight if last_segment else replace(flight, t=flight.t[:stop + 1], wdot=flight.wdot[:stop + 1],
                                              r=flight.r[:stop + 1], v=flight.v[:stop + 1])
    wdot_true = np.asarray(flight.wdot, float)
    dw = _platform.measured_wdot(seg, p_after, start=n_k, attitude0=A_after) - wdot_true[n_k:stop + 1]
    A_before = dw_last = None
    if not last_segment:
        A_before = _platform.platform_matrix(flight, p_after, start=n_k, attitude0=A_after, stop=stop + 1,
                                             last_only=True)
        dw_last = dw[:, -1].copy()
    # the listing compensates after sample n_k was measured: its trapezoid still uses it
    dw[:, 0] = dw_first
    r_k, v_k = _correction.reset_tail(seg, dw, n_k, reset_error[:, :3], reset_error[:, 3:])
    return r_k, v_k, A_before, dw_last


def simulate(source, sched, p, at_updates, at_resets, model=None, *, estimates=None):
    """Inject, filter, reset and compensate on a schedule, B runs at once (nonlinear truth model).

    Parameters
    ----------
    source : gspnav.estimation.prepared.Prepared
        ``consistent`` variant.
    sched : Schedule
    p : ndarray, shape (B, 30)
        Injected errors, SI.
    at_updates, at_resets : ndarray, shape (B, M, 6), (B, K, 6)
        GNSS − reference at the updates and at the resets (:func:`~gspnav.experiments.aiding.schedules.draw_gnss`).
    model : FilterModel, optional
        Default: ``white`` with the prepared R (the filter of :func:`gspnav.experiments.scenarios.run_scenario`).
    estimates : ndarray, shape (B, K, 30), optional
        Compensate these normalized estimates at the resets instead of the filter's (the
        finite-difference check of :func:`reset_influence` holds them fixed).

    Returns
    -------
    AidingRun
    """
    model = filter_model(source) if model is None else model
    p, up, rs = _check_inputs(source, sched, p, at_updates, at_resets, model)
    if estimates is not None:
        estimates = _checks.array(estimates, "estimates", shape=(p.shape[0], len(sched.n_corrections), 30))
    flight, sig, h = source.flight, source.normalizer, source.rules.h_sign
    B, N = p.shape[0], len(flight.t)
    nc, idx = sched.n_corrections, sched.idx_updates
    K = len(nc)
    st = _Setting(source=source, sched=sched, model=model, lin=reset_influence(source, sched), up=up)

    # segment 0: the inertial solution (exactly as scenarios.simulate_batch)
    dw1 = _platform.measured_wdot(flight, p) - np.asarray(flight.wdot, float)
    dev_r, dev_v = _injection.propagate_deviation(flight, dw1, dv0=p[:, _errors.SLICES["initial_velocity"]])
    aid_r, aid_v = dev_r.copy(), dev_v.copy()

    tr = _start_track(st, B)
    comp_hist = np.zeros((B, K, 30))
    p_after = A_after = A_before = dw_prev_last = None          # carried from one segment to the next
    for k in range(K + 1):
        sel = np.flatnonzero(sched.segment == k)                # the filter's updates in segment k (before reset k)
        if sel.size and k == 0 and not st.aug:
            _prepared_updates(st, tr, sel, dev_r, dev_v)
        elif sel.size:
            _sequential_updates(st, tr, sel, k, aid_r, aid_v)
        if k == K:
            break
        # --- reset k at sample n_k: compensate the estimates, reset the navigation to GNSS
        n_k = int(nc[k])
        x_new = np.array(tr.x[:, X_STATES]) if estimates is None else estimates[:, k]
        comp_hist[:, k] = x_new
        if k == 0:
            c = _correction.compensation(flight, p, x_new, sig, n_k, source.rules)
            p_after, A_after = c.p_after, c.attitude_after
            dw_first = dw1[:, n_k]
        else:
            applied = h * (x_new - tr.x_comp) * sig
            p_after, A_after = _recompensate(flight, p_after, A_before, applied, n_k)
            dw_first = dw_prev_last
        tr.dx_comp, tr.x_comp = x_new - tr.x_comp, x_new
        stop = int(nc[k + 1]) if k + 1 < K else N - 1
        r_k, v_k, A_before, dw_prev_last = _navigation_after_reset(flight, p_after, A_after, n_k, stop, k + 1 == K,
                                                                   dw_first, rs[:, k])
        last = stop if k + 1 < K else N
        aid_r[:, n_k:last], aid_v[:, n_k:last] = r_k[:, n_k:last], v_k[:, n_k:last]
        _filter_at_reset(st, tr, k, float(flight.t[n_k]))
    dr = np.stack([-dev_r, -aid_r])
    dv = np.stack([-dev_v, -aid_v])
    truth = -h * p / sig
    return AidingRun(dr=_freeze(dr), dv=_freeze(dv), x_hat=_freeze(tr.X_hist), truth=_freeze(truth),
                     P=_freeze(tr.P_hist[:, X_STATES, X_STATES]), t_updates_s=_freeze(flight.t[idx]),
                     nis=_freeze(tr.nis), compensated=_freeze(comp_hist), P_full=_freeze(tr.P_hist))


# ----------------------------------------------------------------------------- one experiment
@dataclass(frozen=True)
class AidingResult:
    """One aided experiment (read-only).

    Attributes
    ----------
    schedule : Schedule
    model : FilterModel
    t : ndarray, shape (N,)
    p : ndarray, shape (30,)
    dr, dv : ndarray, shape (2, N, 3)
        Reference − telemetry for ``CURVES``.
    x_hat, P, nis, compensated
        As :class:`AidingRun`, without the batch axis.
    t_updates_s : ndarray, shape (M,)
    end_dr_m, end_dv_mps : ndarray, shape (2,)
        End-of-flight norms of the two curves.
    """

    schedule: Schedule
    model: FilterModel
    t: np.ndarray
    p: np.ndarray
    dr: np.ndarray
    dv: np.ndarray
    x_hat: np.ndarray
    P: np.ndarray
    nis: np.ndarray
    compensated: np.ndarray
    t_updates_s: np.ndarray
    end_dr_m: np.ndarray
    end_dv_mps: np.ndarray


def run_aiding(source, scenario, sched, *, model=None, gm=None, sigma_multiplier=1.0, random_seed=None,
               gnss_seed=0):
    """One aided experiment: :func:`simulate` for one error set.

    Parameters
    ----------
    source : gspnav.estimation.prepared.Prepared
        ``consistent`` variant.
    scenario
        As :func:`gspnav.experiments.scenarios.scenario_errors`.
    sched : Schedule
    model : FilterModel, optional
        Default :func:`filter_model` ``(source, "white", gm)``.
    gm : GaussMarkov, optional
        Correlated GNSS errors added to the white ones.
    sigma_multiplier, random_seed
        As :func:`gspnav.experiments.scenarios.scenario_errors`.
    gnss_seed : int
        Seed of the GNSS errors (:func:`~gspnav.experiments.aiding.schedules.draw_gnss`).

    Returns
    -------
    AidingResult
        For a single correction at ``t_c``, white noise and the default model, ``dr[1]``,
        ``dv[1]`` are bit for bit the compensated curves of
        :func:`gspnav.experiments.scenarios.run_scenario` with the same seeds.
    """
    model = filter_model(source, "white", gm) if model is None else model
    _, p = _scenarios.scenario_errors(scenario, sigma_multiplier=sigma_multiplier, random_seed=random_seed,
                                      preset=source.settings["preset"])
    up, rs = draw_gnss(source, sched, 1, gnss_seed, gm)
    run = simulate(source, sched, p[None], up, rs, model)
    return AidingResult(schedule=sched, model=model, t=_freeze(source.flight.t), p=_freeze(p), dr=run.dr[:, 0],
                        dv=run.dv[:, 0], x_hat=run.x_hat[0], P=run.P, nis=run.nis[0], compensated=run.compensated[0],
                        t_updates_s=run.t_updates_s, end_dr_m=_freeze(np.linalg.norm(run.dr[:, 0, -1], axis=-1)),
                        end_dv_mps=_freeze(np.linalg.norm(run.dv[:, 0, -1], axis=-1)))


# ----------------------------------------------------------------------------- Monte Carlo
@dataclass(frozen=True)
class AidingMonteCarlo:
    """Monte Carlo of one schedule and filter (read-only).

    Attributes
    ----------
    end_dr_m, end_dv_mps : ndarray, shape (B, 2)
        End-of-flight norms, inertial and aided.
    nees : ndarray, shape (B, M + 1)
        NEES of the 30 normalized errors after every update (:func:`gspnav.experiments.consistency.nees`).
    nis : ndarray, shape (B, M)
    t_updates_s : ndarray, shape (M,)
    n_runs : int
    """

    end_dr_m: np.ndarray
    end_dv_mps: np.ndarray
    nees: np.ndarray
    nis: np.ndarray
    t_updates_s: np.ndarray
    n_runs: int

    def anees(self):
        """Average NEES over the runs, shape (M + 1,)."""
        return self.nees.mean(axis=0)

    def band(self, prob=0.95):
        """The two-sided χ²(30) band of the average NEES (:func:`gspnav.experiments.consistency.chi2_band`)."""
        return _consistency.chi2_band(30, self.n_runs, prob)


def _chunk(setup, p, noise):
    """One chunk of :func:`run_montecarlo` (module level: it runs in the Monte Carlo workers)."""
    source, sched, model = setup
    M = len(sched.idx_updates)
    run = simulate(source, sched, p, noise[:, :M], noise[:, M:], model)
    end_dr = np.linalg.norm(run.dr[:, :, -1], axis=-1).T
    end_dv = np.linalg.norm(run.dv[:, :, -1], axis=-1).T
    truth = np.broadcast_to(run.truth[:, None], run.x_hat.shape)
    return end_dr, end_dv, _consistency.nees(run.x_hat, truth, run.P), run.nis


#: Runs simulated together in one batch (the whole curves of every run are held: ≈ 6 MB per run).
CHUNK = 20


def run_montecarlo(source, scenario, sched, n_runs, seed, *, model=None, gm=None, chunk=CHUNK,
                   workers=1):
    """``n_runs`` seeded aided experiments, errors drawn from the preset with σ = 3σ/3.

    Parameters
    ----------
    source : gspnav.estimation.prepared.Prepared
        ``consistent``; ``P0_scale = 1/9`` (:data:`gspnav.experiments.montecarlo.P0_SCALE_MATCHED`) makes
        the prior match the draws.
    scenario : str
        A :data:`gspnav.experiments.scenarios.THESIS_SCENARIOS` name.
    sched : Schedule
    n_runs, seed : int
        Errors are drawn by :func:`gspnav.experiments.montecarlo.draw` from ``seed``; the GNSS errors by
        :func:`~gspnav.experiments.aiding.schedules.draw_gnss` from ``seed + 1``.
    model : FilterModel, optional
    gm : GaussMarkov, optional
    chunk, workers : int
        Runs per batch and processes: the Monte Carlo workers of
        :func:`gspnav.experiments.montecarlo.map_chunks`.

    Returns
    -------
    AidingMonteCarlo
    """
    model = filter_model(source, "white", gm) if model is None else model
    n = _checks.integer(n_runs, "n_runs", 1, 10**6)
    p, _ = _montecarlo.draw(scenario, n, seed, preset=source.settings["preset"])
    up, rs = draw_gnss(source, sched, n, _checks.integer(seed, "seed", 0, 2**63 - 2) + 1, gm)
    noise = np.concatenate([up, rs], axis=1)
    res = _montecarlo.map_chunks(_chunk, (source, sched, model), p, noise, chunk=chunk, workers=workers)
    cat = lambda i: np.concatenate([r[i] for r in res])  # noqa: E731
    return AidingMonteCarlo(end_dr_m=_freeze(cat(0)), end_dv_mps=_freeze(cat(1)), nees=_freeze(cat(2)),
                            nis=_freeze(cat(3)), t_updates_s=_freeze(source.flight.t[sched.idx_updates]),
                            n_runs=n)
