"""Repeated GNSS aiding: corrections on a schedule, outages, and time-correlated GNSS errors.

The thesis resets the on-board navigation to GNSS once, at ``t_c = 295.5`` s, and compensates
the instrument errors the static filter has estimated up to then (:mod:`gspnav.scenarios`).
Here the navigation is reset at every time of an :class:`Schedule` (a list, or a period from a
start time), the filter keeps estimating across the resets, and at each reset the estimates
are compensated with the ``consistent`` rule (:mod:`gspnav.correction`).  GNSS measurements
come at the filter's rate (every ``update_every`` navigation cycles) except inside outage
intervals, where there is no GNSS at all: no measurement and no correction.

The filter after a reset
------------------------
Let ``p`` be the injected errors (SI), ``x = p/σ`` the filter's state (the ``consistent``
variant's sign), ``x̂_k`` the estimate compensated at the k-th reset (sample ``n_k``), ``d_k``
the navigation error just after that reset (the GNSS error of the fix it was reset to), and
``H(t)`` the influence functions of the whole flight (errors acting from lift-off).  After the
compensation the instruments carry the residual ``e_k = p − σ x̂_k`` (the attitude too: the
consistent rule removes the whole estimated misorientation, initial attitude plus drift angle,
:func:`gspnav.correction.compensation`), so to first order, for ``n_k ≤ n < n_{k+1}``::

    telemetry − reference = T_k(t) e_k + Φ(t, t_k) d_k + C_k(t) (e_{k−1} − e_k),
    T_k(t) = H(t) − Φ(t, t_k) H(t_k),        C_k(t) = Φ(t, t_k) [0; J(t_k) Δt/2],

with ``Φ`` the transition matrix of the error-free linearized navigation (gravity gradient
along the reference) and ``J = ∂ẇ/∂p``.  ``C_k`` is the listing's one-sample lag: the
compensation is made after sample ``n_k`` was measured, so the first trapezoid after the reset
still uses the old acceleration error (a 0.1 % effect; kept so that the model is exactly the
linearization of what is simulated).  ``T_k`` is the influence of the residual errors after a reset and
compensation (:func:`reset_influence`); the finite-difference check against the nonlinear
injection is in ``tests/test_aiding.py`` and in the chapter.  With ``z = GNSS − on-board`` the
filter keeps the *original* state ``x`` (constant) and uses the known compensation as an
input::

    z_n + h T_k σ x̂_k + C_k σ (x̂_k − x̂_{k−1}) = h T_k σ x − Φ(t_n, t_k) d_k + g_n,   h = −1,

so the estimate goes on converging to ``p/σ`` and the next compensation applies only the
increment ``σ (x̂_{k+1} − x̂_k)``.  ``d_k`` is a filter state (6, m and m/s), renewed at every
reset.  Before the first reset the filter is exactly the one of
:func:`gspnav.scenarios.run_scenario` (the same gains, from the :class:`~gspnav.prepared.Prepared`
sequence), so a single correction at 295.5 s reproduces it bit for bit.

Time-correlated GNSS errors
---------------------------
A GNSS navigation solution's errors are correlated over tens of seconds.  :class:`GaussMarkov`
is a first-order Gauss–Markov process per position and velocity axis,
``g(t+Δ) = a g(t) + w``, ``a = exp(−Δ/τ)``, ``var w = σ²(1 − a²)``, stationary with σ; the
simulated GNSS error is that process plus the white noise of the prepared settings.  Three
filters (:func:`filter_model`):

``white``
    ``R = R_white + diag σ²``: the right variance, no correlation (mismatched);
``inflated``
    ``R = R_white + diag σ² (1 + a)/(1 − a)`` with ``a`` over one update interval: the
    variance of a white sequence whose average has the same variance as the averaged
    correlated one (for many samples);
``augmented``
    the six GNSS errors as filter states with the Gauss–Markov model (``R = R_white``): the
    matched filter.  At a reset the navigation error becomes the current GNSS error, so
    ``d ← g`` exactly.

The white filters take the reset error as a fresh draw with their own ``R``.
"""

from dataclasses import dataclass, replace

import numpy as np

from gspnav import checks as _checks
from gspnav import correction as _correction
from gspnav import errors as _errors
from gspnav import influence as _influence
from gspnav import injection as _injection
from gspnav import kalman as _kalman
from gspnav import montecarlo as _montecarlo
from gspnav import scenarios as _scenarios
from gspnav.readonly import freeze as _freeze

#: The filter choices under correlated GNSS errors.
FILTERS = ("white", "inflated", "augmented")
#: The two curves of an aided run (reference − telemetry).
CURVES = ("inertial", "aided")
#: Largest correlation time accepted, s.
TAU_MAX_S = 1e6

_INSTR = slice(3, 27)             # misalignment, drifts, scale factor, bias: compensated additively


# ----------------------------------------------------------------------------- the schedule
@dataclass(frozen=True)
class Schedule:
    """When the navigation is reset to GNSS and when the filter measures.

    Attributes
    ----------
    t_corrections_s : ndarray, shape (K,)
        Correction times used, s (those inside an outage are dropped: no GNSS there).
    n_corrections : ndarray of int, shape (K,)
        Their samples (first sample with ``t ≥`` the time, as
        :func:`gspnav.correction.correction_index`).
    outages_s : tuple of (float, float)
        Outage intervals ``[start, end]``, s, sorted and disjoint.
    idx_updates : ndarray of int, shape (M,)
        Filter update samples: every ``update_every``-th sample, strictly before the last
        correction (later ones could not change the navigation), outside the outages.
    segment : ndarray of int, shape (M,)
        For each update, the number of resets made before it (0 before the first).
    """

    t_corrections_s: np.ndarray
    n_corrections: np.ndarray
    outages_s: tuple
    idx_updates: np.ndarray
    segment: np.ndarray


def _in_outage(t, outages):
    out = np.zeros(np.shape(t), bool)
    for a, b in outages:
        out |= (t >= a) & (t <= b)
    return out


def schedule(source, t_corrections_s=None, *, period_s=None, start_s=_correction.T_CORRECTION_S, stop_s=None,
             outages_s=()):
    """An aiding schedule on the prepared flight.

    Parameters
    ----------
    source : gspnav.scenarios.Prepared
        The flight and filter settings (its ``update_every`` sets the measurement rate).
    t_corrections_s : sequence of float, shape (K,), optional
        Correction times, s, strictly increasing, inside the flight.
    period_s : float, optional
        Instead of ``t_corrections_s``: corrections every ``period_s`` from ``start_s`` up to
        ``stop_s`` (default the end of the flight).
    start_s, stop_s : float
        First and last time of a periodic schedule, s.
    outages_s : sequence of (float, float)
        GNSS outages ``[start, end]``, s, inside ``[0, t_end]``, sorted and not overlapping.

    Returns
    -------
    Schedule

    Raises
    ------
    ValueError
        Unsorted or repeated correction times, two on one sample, times or outages outside
        the flight, overlapping or unsorted outages, no filter update before the first
        correction, no correction left outside the outages (one error naming the input).
    """
    if not isinstance(source, _scenarios.Prepared):
        raise ValueError(f"source: must be a gspnav.scenarios.Prepared (scenarios.prepare(flight)), "
                         f"got {type(source).__name__}")
    t = source.flight.t
    t0, t1 = float(t[0]), float(t[-1])
    if (t_corrections_s is None) == (period_s is None):
        raise ValueError("t_corrections_s, period_s: give exactly one of them")
    if period_s is not None:
        per = _checks.real(period_s, "period_s", lo=float(source.flight.dt), hi=t1)
        a = _checks.real(start_s, "start_s", lo=t0, hi=t1, lo_open=True, hi_open=True)
        b = t1 if stop_s is None else _checks.real(stop_s, "stop_s", lo=a, hi=t1)
        times = a + per * np.arange(int(np.floor((b - a) / per + 1e-9)) + 1)
        times = times[times < t1]
    else:
        times = _checks.array(t_corrections_s, "t_corrections_s", shape=(None,))
        if times.size == 0:
            raise ValueError("t_corrections_s: at least one correction time is required")
        if np.any(np.diff(times) <= 0):
            raise ValueError(f"t_corrections_s: must be strictly increasing, got {times.tolist()}")
        if times[0] <= t0 or times[-1] >= t1:
            raise ValueError(f"t_corrections_s: every time must lie inside the flight ({t0:g} s, {t1:g} s), "
                             f"got {times.tolist()}")
    outages = []
    for i, iv in enumerate(outages_s):
        iv = _checks.array(iv, f"outages_s[{i}]", shape=(2,))
        if not (t0 <= iv[0] < iv[1] <= t1):
            raise ValueError(f"outages_s[{i}]: must be an interval start < end inside the flight "
                             f"[{t0:g} s, {t1:g} s], got {iv.tolist()}")
        if outages and iv[0] <= outages[-1][1]:
            raise ValueError(f"outages_s: intervals must be sorted and not overlap; {iv.tolist()} starts before "
                             f"the previous one ends ({outages[-1][1]:g} s)")
        outages.append((float(iv[0]), float(iv[1])))
    outages = tuple(outages)
    n = np.array([_correction.correction_index(t, tc) for tc in times], dtype=int)
    if np.any(np.diff(n) <= 0):
        raise ValueError(f"t_corrections_s: two corrections fall on the same navigation sample "
                         f"(dt = {source.flight.dt:g} s), got {times.tolist()}")
    keep = ~_in_outage(t[n], outages)
    times, n = times[keep], n[keep]
    if n.size == 0:
        raise ValueError("outages_s: every correction time falls inside an outage")
    idx = source.idx_all[source.idx_all < n[-1]]
    idx = idx[~_in_outage(t[idx], outages)]
    if idx.size == 0 or idx[0] >= n[0]:
        raise ValueError(f"t_corrections_s: leaves no filter update before the first correction "
                         f"({float(times[0]):g} s)")
    seg = np.searchsorted(n, idx, side="right")
    return Schedule(t_corrections_s=_freeze(times), n_corrections=_freeze(n), outages_s=outages,
                    idx_updates=_freeze(idx), segment=_freeze(seg))


# ----------------------------------------------------------------------------- GNSS errors
@dataclass(frozen=True)
class GaussMarkov:
    """First-order Gauss–Markov GNSS errors, per component (r_x, r_y, r_z, v_x, v_y, v_z).

    Attributes
    ----------
    sigma : ndarray, shape (6,)
        Stationary σ, m and m/s (> 0).
    tau_s : ndarray, shape (6,)
        Correlation times, s (> 0).
    """

    sigma: np.ndarray
    tau_s: np.ndarray

    def decay(self, dt_s):
        """``a = exp(−Δ/τ)`` for time steps ``dt_s`` (…,): shape (…, 6)."""
        return np.exp(-np.asarray(dt_s, float)[..., None] / self.tau_s)


def gauss_markov(sigma_r_m, sigma_v_mps, tau_r_s, tau_v_s):
    """A :class:`GaussMarkov` model from σ and τ of the position and velocity axes.

    Parameters
    ----------
    sigma_r_m, sigma_v_mps : float or array_like, shape (3,)
        σ per position axis (m) and velocity axis (m/s), > 0.
    tau_r_s, tau_v_s : float or array_like, shape (3,)
        Correlation times, s, in (0, 1e6].

    Returns
    -------
    GaussMarkov
    """
    out = {}
    for name, v, hi in (("sigma_r_m", sigma_r_m, _scenarios.GNSS_SIGMA_R_MAX_M),
                        ("sigma_v_mps", sigma_v_mps, _scenarios.GNSS_SIGMA_V_MAX_MPS),
                        ("tau_r_s", tau_r_s, TAU_MAX_S), ("tau_v_s", tau_v_s, TAU_MAX_S)):
        a = _checks.array(v, name)
        if a.shape not in ((), (3,)):
            raise ValueError(f"{name}: must be a number or an array of shape (3,), got shape {a.shape}")
        if np.any(a <= 0) or np.any(a > hi):
            raise ValueError(f"{name}: must lie in (0, {hi:g}], got {a.tolist()}")
        out[name] = np.broadcast_to(a, (3,))
    return GaussMarkov(sigma=_freeze(np.concatenate([out["sigma_r_m"], out["sigma_v_mps"]])),
                       tau_s=_freeze(np.concatenate([out["tau_r_s"], out["tau_v_s"]])))


def _gnss_samples(sched):
    """Every sample with a GNSS fix used (updates and resets), sorted; and the positions of both."""
    s = np.union1d(sched.idx_updates, sched.n_corrections)
    return s, np.searchsorted(s, sched.idx_updates), np.searchsorted(s, sched.n_corrections)


def draw_gnss(source, sched, n_runs, seed, gm=None):
    """Seeded GNSS errors at the updates and at the resets of a schedule.

    White noise of the prepared settings first (``standard_normal((B, M + K, 6)) · σ``: for a
    single correction these are the draws of :func:`gspnav.scenarios.run_scenario` with
    ``gnss_seed = seed``), then, if ``gm`` is given, the Gauss–Markov process on the samples
    that have a fix (stationary start), from the same generator.

    Returns
    -------
    at_updates : ndarray, shape (B, M, 6)
    at_resets : ndarray, shape (B, K, 6)
        GNSS − reference, m and m/s.
    """
    B = _checks.integer(n_runs, "n_runs", 1, 10**6)
    rng = np.random.default_rng(_checks.integer(seed, "seed", 0, 2**63 - 1))
    M, K = len(sched.idx_updates), len(sched.n_corrections)
    white = rng.standard_normal((B, M + K, 6)) * source.gnss_sigma
    up, rs = white[:, :M], white[:, M:]
    if gm is not None:
        s, iu, ir = _gnss_samples(sched)
        t = source.flight.t[s]
        a = gm.decay(np.diff(t))                                       # (S-1, 6)
        w = rng.standard_normal((B, len(s), 6))
        g = np.empty_like(w)
        g[:, 0] = gm.sigma * w[:, 0]
        q = gm.sigma * np.sqrt(1.0 - a * a)
        for i in range(1, len(s)):                                    # sequential by nature
            g[:, i] = a[i - 1] * g[:, i - 1] + q[i - 1] * w[:, i]
        up, rs = up + g[:, iu], rs + g[:, ir]
    return up, rs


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
        :func:`gspnav.influence.acceleration_jacobian`.  Zero before the first reset.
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
    source : gspnav.scenarios.Prepared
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
        x0 = np.concatenate([H[a], np.eye(6), np.zeros((6, 30))], axis=-1)   # (6, 66)
        du = np.zeros((b - a - 1, 3, 66))
        du[0, :, 36:] = 0.5 * float(flight.dt) * J[a]                      # the lagged first trapezoid
        carried = _influence.propagate(seg, None, x0=x0, du=du)
        T[a:b] = H[a:b] - carried[..., :30]
        Phi[a:b] = carried[..., 30:36]
        kick[a:b] = carried[..., 36:]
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
    """

    kind: str
    R: np.ndarray
    R_reset: np.ndarray
    gm: object = None


def filter_model(source, kind="white", gm=None):
    """The filter's noise model (:class:`FilterModel`), see the module docstring.

    Parameters
    ----------
    source : gspnav.scenarios.Prepared
        Its ``R`` is the white part.
    kind : {"white", "inflated", "augmented"}
    gm : GaussMarkov, optional
        The correlated GNSS errors (required for ``inflated`` and ``augmented``; for
        ``white`` its variances are added to R).
    """
    _checks.option(kind, "kind", FILTERS)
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
            dt_u = float(source.flight.dt) * source.settings["update_every"]
            a = gm.decay(dt_u)
            var = var * (1.0 + a) / (1.0 - a)
        R = R0 + np.diag(var)
    return FilterModel(kind, _freeze(R), _freeze(R), None)


def _predict_gm(gm, dt_s, n, off):
    """Transition and process noise of the Gauss–Markov states at ``off:off+6`` over ``dt_s``."""
    F, Q = np.eye(n), np.zeros((n, n))
    if dt_s > 0:
        a = gm.decay(dt_s)
        F[off:off + 6, off:off + 6] = np.diag(a)
        Q[off:off + 6, off:off + 6] = np.diag(gm.sigma ** 2 * (1.0 - a * a))
    return F, Q


def _embed(n_from, n_to, rows_from):
    """``J`` (n_to, n_from): identity on the first ``n_from`` rows, plus rows copied from ``rows_from``."""
    J = np.zeros((n_to, n_from))
    J[:n_from, :n_from] = np.eye(n_from)
    for i, j in enumerate(rows_from):
        J[n_from + i, j] = 1.0
    return J


# ----------------------------------------------------------------------------- the runs
@dataclass(frozen=True)
class AidingRun:
    """What :func:`simulate` returns for B runs (read-only).

    Attributes
    ----------
    dr, dv : ndarray, shape (2, B, N, 3)
        Reference − telemetry, m and m/s, for :data:`CURVES` (inertial, aided).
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
        The filter's whole covariance after every update (n = 30, 36 or 42 states: the
        30 errors, the Gauss–Markov states, the reset error; zero-padded where a state does
        not exist yet).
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
    if not isinstance(source, _scenarios.Prepared):
        raise ValueError(f"source: must be a gspnav.scenarios.Prepared, got {type(source).__name__}")
    if source.rules.name != "consistent":
        raise ValueError(f"source: aiding compensates with the 'consistent' rule; prepare the flight with "
                         f"variant='consistent', got {source.rules.name!r}")
    if not isinstance(sched, Schedule):
        raise ValueError(f"sched: must be an aiding.Schedule, got {type(sched).__name__}")
    if not isinstance(model, FilterModel):
        raise ValueError(f"model: must be an aiding.FilterModel, got {type(model).__name__}")
    p = _checks.array(p, "p", shape=(None, _errors.N_PARAMETERS))
    B, M, K = p.shape[0], len(sched.idx_updates), len(sched.n_corrections)
    up = _checks.array(at_updates, "at_updates", shape=(B, M, 6))
    rs = _checks.array(at_resets, "at_resets", shape=(B, K, 6))
    return p, up, rs


def _recompensate(flight, p_after, A_before, applied, n_c):
    """The consistent rule at a later reset: instruments ``+= applied``, attitude minus the estimated one."""
    head = replace(flight, t=flight.t[:n_c + 1], wdot=flight.wdot[:n_c + 1], r=flight.r[:n_c + 1],
                   v=flight.v[:n_c + 1])
    A_hat = _injection.platform_attitude(head, -applied)[..., n_c, :, :]
    out = p_after.copy()
    out[..., _INSTR] += applied[..., _INSTR]
    return out, A_before - (A_hat - np.eye(3))


def simulate(source, sched, p, at_updates, at_resets, model=None, *, estimates=None):
    """Inject, filter, reset and compensate on a schedule, B runs at once (nonlinear truth model).

    Parameters
    ----------
    source : gspnav.scenarios.Prepared
        ``consistent`` variant.
    sched : Schedule
    p : ndarray, shape (B, 30)
        Injected errors, SI.
    at_updates, at_resets : ndarray, shape (B, M, 6), (B, K, 6)
        GNSS − reference at the updates and at the resets (:func:`draw_gnss`).
    model : FilterModel, optional
        Default: ``white`` with the prepared R (the filter of :func:`gspnav.scenarios.run_scenario`).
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
    K, M = len(nc), len(idx)
    wdot_true = np.asarray(flight.wdot, float)
    lin = reset_influence(source, sched)
    aug = model.kind == "augmented"

    # segment 0: the inertial solution (exactly as scenarios.simulate_batch)
    dw1 = _injection.measured_wdot(flight, p) - wdot_true
    dev_r, dev_v = _injection.propagate_deviation(flight, dw1, dv0=p[:, 27:30])
    aid_r, aid_v = dev_r.copy(), dev_v.copy()

    # the filter: state [x (30), g (6) if augmented, d (6) after the first reset]
    n_g = 6 if aug else 0
    n_max = 30 + n_g + 6
    x = np.zeros((B, 30 + n_g))
    P = np.array(source.P0) if not aug else np.diag(np.concatenate([np.diag(source.P0), model.gm.sigma ** 2]))
    X_hist = np.empty((B, M + 1, 30))
    P_hist = np.zeros((M + 1, n_max, n_max))
    nis = np.empty((B, M))
    X_hist[:, 0] = 0.0
    P_hist[0, :P.shape[0], :P.shape[0]] = P
    comp_hist = np.zeros((B, K, 30))
    x_comp = np.zeros((B, 30))
    dx_comp = np.zeros((B, 30))
    t = flight.t
    s_all, _, _ = _gnss_samples(sched)
    t_last = 0.0 if not aug else float(t[s_all[0]])                    # GM prior is stationary at the first fix
    p_after = A_after = A_before = dw_prev_last = None          # carried from one segment to the next
    for k in range(K + 1):
        # --- the filter's updates in segment k (before reset k)
        sel = np.flatnonzero(sched.segment == k)
        if sel.size:
            if k == 0 and not aug:
                # the filter of run_scenario: the prepared gain sequence (a prefix of it when there is
                # no outage before the first correction), the same batched state recursion
                Hx = source.H[np.searchsorted(source.idx_all, idx[sel])]
                z = -np.concatenate([dev_r[:, idx[sel]], dev_v[:, idx[sel]]], axis=-1) + up[:, sel]
                prefix = np.array_equal(idx[sel], source.idx_all[:sel.size]) and np.array_equal(model.R, source.R)
                cov = None
                if prefix:
                    full = source.covariance
                    cov = _kalman.CovarianceSequence(P=full.P[:sel.size + 1], K=full.K[:sel.size],
                                                     S=full.S[:sel.size], L=full.L[:sel.size], form=full.form)
                fr = _kalman.run_filter(z, Hx, model.R, np.zeros(30), source.P0, form="joseph", covariance=cov)
                x, P = fr.x[:, -1], fr.P[0, -1]                         # P is shared by the runs
                X_hist[:, 1:sel.size + 1] = fr.x[:, 1:]
                P_hist[1:sel.size + 1, :30, :30] = fr.P[0, 1:]
                nis[:, sel] = fr.nis
            else:
                cur_r, cur_v = aid_r, aid_v
                for i in sel:
                    n_i = idx[i]
                    n_state = x.shape[1]
                    if aug:
                        F, Q = _predict_gm(model.gm, float(t[n_i]) - t_last, n_state, 30)
                        x, P = _kalman.predict(x, P, F, Q)
                        t_last = float(t[n_i])
                    Hrow = np.zeros((6, n_state))
                    Hrow[:, :30] = h * lin.T[n_i] * sig
                    if aug:
                        Hrow[:, 30:36] = np.eye(6)
                    if k > 0:
                        Hrow[:, n_state - 6:] = -lin.Phi[n_i]
                    z = -np.concatenate([cur_r[:, n_i], cur_v[:, n_i]], axis=-1) + up[:, i]
                    # the known compensation (and the lag of its first trapezoid) as an input
                    z = z + x_comp @ Hrow[:, :30].T + (dx_comp * sig) @ lin.kick[n_i].T
                    cov = _kalman.covariance_sequence(Hrow[None], model.R, P, form="joseph")
                    fr = _kalman.run_filter(z[:, None], Hrow[None], model.R, x, P, form="joseph", covariance=cov)
                    x, P = fr.x[:, -1], fr.P[0, -1]
                    X_hist[:, i + 1] = x[:, :30]
                    P_hist[i + 1, :n_state, :n_state] = P
                    nis[:, i] = fr.nis[:, 0]
        if k == K:
            break
        # --- reset k at sample n_k: compensate the estimates, reset the navigation to GNSS
        n_k = int(nc[k])
        x_new = np.array(x[:, :30]) if estimates is None else estimates[:, k]
        comp_hist[:, k] = x_new
        if k == 0:
            c = _correction.compensation(flight, p, x_new, sig, n_k, source.rules)
            p_after, A_after = c.p_after, c.attitude_after
            dw_first = dw1[:, n_k]
        else:
            applied = h * (x_new - x_comp) * sig
            p_after, A_after = _recompensate(flight, p_after, A_before, applied, n_k)
            dw_first = dw_prev_last
        dx_comp, x_comp = x_new - x_comp, x_new
        stop = int(nc[k + 1]) if k + 1 < K else N - 1
        seg = flight if k + 1 == K else replace(flight, t=flight.t[:stop + 1], wdot=flight.wdot[:stop + 1],
                                                  r=flight.r[:stop + 1], v=flight.v[:stop + 1])
        dw = _injection.measured_wdot(seg, p_after, start=n_k, attitude0=A_after) - wdot_true[n_k:stop + 1]
        if k + 1 < K:
            A_before = _injection.platform_attitude(seg, p_after, start=n_k, attitude0=A_after)[:, -1]
            dw_prev_last = dw[:, -1].copy()
        # the listing compensates after sample n_k was measured: its trapezoid still uses it
        dw[:, 0] = dw_first
        r_k, v_k = _correction.reset_tail(seg, dw, n_k, rs[:, k, :3], rs[:, k, 3:])
        last = stop if k + 1 < K else N
        aid_r[:, n_k:last], aid_v[:, n_k:last] = r_k[:, n_k:last], v_k[:, n_k:last]
        # --- the filter at the reset: d is the GNSS error of the fix
        n_state = x.shape[1]
        if aug:
            F, Q = _predict_gm(model.gm, float(t[n_k]) - t_last, n_state, 30)
            x, P = _kalman.predict(x, P, F, Q)
            t_last = float(t[n_k])
            if k == 0:
                F, Q = _embed(36, 42, range(30, 36)), np.zeros((42, 42))
            else:
                F, Q = np.eye(42), np.zeros((42, 42))
                F[36:, 36:] = 0.0
                F[36:, 30:36] = np.eye(6)
        else:
            F = _embed(30, 36, ()) if k == 0 else np.diag([1.0] * 30 + [0.0] * 6)
            Q = np.zeros((36, 36))
            Q[30:, 30:] = model.R_reset
        x, P = _kalman.predict(x, P, F, Q)
    dr = np.stack([-dev_r, -aid_r])
    dv = np.stack([-dev_v, -aid_v])
    truth = -h * p / sig
    return AidingRun(dr=_freeze(dr), dv=_freeze(dv), x_hat=_freeze(X_hist), P=_freeze(P_hist[:, :30, :30]),
                     t_updates_s=_freeze(t[idx]), nis=_freeze(nis), truth=_freeze(truth),
                     compensated=_freeze(comp_hist), P_full=_freeze(P_hist))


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
        Reference − telemetry for :data:`CURVES`.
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
    source : gspnav.scenarios.Prepared
        ``consistent`` variant.
    scenario
        As :func:`gspnav.scenarios.scenario_errors`.
    sched : Schedule
    model : FilterModel, optional
        Default :func:`filter_model` ``(source, "white", gm)``.
    gm : GaussMarkov, optional
        Correlated GNSS errors added to the white ones.
    sigma_multiplier, random_seed
        As :func:`gspnav.scenarios.scenario_errors`.
    gnss_seed : int
        Seed of the GNSS errors (:func:`draw_gnss`).

    Returns
    -------
    AidingResult
        For a single correction at ``t_c``, white noise and the default model, ``dr[1]``,
        ``dv[1]`` are bit for bit the compensated curves of
        :func:`gspnav.scenarios.run_scenario` with the same seeds.
    """
    model = filter_model(source, "white", gm) if model is None else model
    _, p = _scenarios.scenario_errors(scenario, sigma_multiplier=sigma_multiplier, random_seed=random_seed,
                                      preset=source.settings["preset"])
    up, rs = draw_gnss(source, sched, 1, gnss_seed, gm)
    run = simulate(source, sched, p[None], up, rs, model)
    er = np.linalg.norm(run.dr[:, 0, -1], axis=-1)
    ev = np.linalg.norm(run.dv[:, 0, -1], axis=-1)
    return AidingResult(schedule=sched, model=model, t=_freeze(source.flight.t), p=_freeze(p), dr=run.dr[:, 0], dv=run.dv[:, 0],
                        x_hat=run.x_hat[0], P=run.P, nis=run.nis[0], compensated=run.compensated[0],
                        t_updates_s=run.t_updates_s, end_dr_m=_freeze(er), end_dv_mps=_freeze(ev))


# ----------------------------------------------------------------------------- Monte Carlo
@dataclass(frozen=True)
class AidingMonteCarlo:
    """Monte Carlo of one schedule and filter (read-only).

    Attributes
    ----------
    end_dr_m, end_dv_mps : ndarray, shape (B, 2)
        End-of-flight norms, inertial and aided.
    nees : ndarray, shape (B, M + 1)
        NEES of the 30 normalized errors after every update (:func:`gspnav.montecarlo.nees`).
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
        """The two-sided χ²(30) band of the average NEES (:func:`gspnav.montecarlo.chi2_band`)."""
        return _montecarlo.chi2_band(30, self.n_runs, prob)


def _chunk(setup, p, noise):
    """One chunk of :func:`run_montecarlo` (module level: it runs in the Monte Carlo workers)."""
    source, sched, model = setup
    M = len(sched.idx_updates)
    run = simulate(source, sched, p, noise[:, :M], noise[:, M:], model)
    end_dr = np.linalg.norm(run.dr[:, :, -1], axis=-1).T
    end_dv = np.linalg.norm(run.dv[:, :, -1], axis=-1).T
    truth = np.broadcast_to(run.truth[:, None], run.x_hat.shape)
    return end_dr, end_dv, _montecarlo.nees(run.x_hat, truth, run.P), run.nis


def run_montecarlo(source, scenario, sched, n_runs, seed, *, model=None, gm=None, chunk=_montecarlo.CHUNK,
                   workers=1):
    """``n_runs`` seeded aided experiments, errors drawn from the preset with σ = 3σ/3.

    Parameters
    ----------
    source : gspnav.scenarios.Prepared
        ``consistent``; ``P0_scale = 1/9`` (:data:`gspnav.montecarlo.P0_SCALE_MATCHED`) makes
        the prior match the draws.
    scenario : str
        A :data:`gspnav.scenarios.THESIS_SCENARIOS` name.
    sched : Schedule
    n_runs, seed : int
        Errors are drawn by :func:`gspnav.montecarlo.draw` from ``seed``; the GNSS errors by
        :func:`draw_gnss` from ``seed + 1``.
    model : FilterModel, optional
    gm : GaussMarkov, optional
    chunk, workers : int
        Runs per batch and processes: the Monte Carlo workers of
        :func:`gspnav.montecarlo.map_chunks`.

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


# ----------------------------------------------------------------------------- the finite-difference check
#: Columns whose largest position effect after the first reset, per 3σ, is below this (m) act
#: only through the cross-range acceleration of this planar flight: compared in absolute terms.
FD_EFFECT_FLOOR_M = 1e-3


def _rel(fd, ref, sigma3):
    """Per column: max |fd − ref| / max |ref| over samples and position (velocity) rows, and in m per 3σ."""
    rel = np.zeros(ref.shape[-1])
    for rows in (slice(0, 3), slice(3, 6)):
        scale = np.abs(ref[:, rows]).max(axis=(0, 1))
        err = np.abs(fd[:, rows] - ref[:, rows]).max(axis=(0, 1))
        rel = np.fmax(rel, np.divide(err, scale, out=np.full_like(err, np.inf), where=scale > 0))
    err_m = np.abs(fd[:, :3] - ref[:, :3]).max(axis=(0, 1)) * sigma3
    effect_m = np.abs(ref[:, :3]).max(axis=(0, 1)) * sigma3
    return rel, err_m, effect_m


def finite_difference_check(source, sched, step=1e-2):
    """:func:`reset_influence` and the compensation rule against central differences of the nonlinear injection.

    Around the linearization point (no errors, nothing compensated), through :func:`simulate`
    (the listing's nonlinear platform and accelerometer model, navigation with full J2
    gravity) with the compensated estimates held as inputs:

    * ``∂(telemetry − reference)/∂p_j = T_k[:, :, j]`` after the k-th reset (errors acting
      from lift-off, the navigation reset at every correction), steps ``± step · 3σ_j``;
    * ``∂/∂x̂_{k,j} = −σ_j (T_k − C_k)[:, :, j]`` inside segment k, ``−σ_j C_{k+1}`` in the
      next and **zero after it** (the next compensation applies only the increment), steps
      ``± step`` (normalized);
    * ``∂/∂d_k = Φ(t, t_k)`` inside segment k, steps ``± step ·`` (10 m, 0.1 m/s).

    Parameters
    ----------
    source : gspnav.scenarios.Prepared
    sched : Schedule
    step : float
        Relative step, in (0, 1].

    Returns
    -------
    dict
        ``T_rel`` (30,): max |difference − T| over the samples after the first reset and the
        position (velocity) rows, divided by the largest |T| of that column in the same rows;
        ``T_err_m`` (30,): the position difference in m for a 3σ error; ``effect_m`` (30,):
        the largest |T| · 3σ after the first reset (m); ``comp_rel`` (K, 30), ``comp_err_m``
        (K, 30) the same for the compensated estimates of each reset (per SI unit), ``comp_leak``
        (K,): the largest position change two resets later (m per unit normalized estimate,
        i.e. per 3σ; zero to first order, so it shrinks with ``step``); ``Phi_rel``
        (K, 6).
    """
    h = _checks.real(step, "step", lo=0.0, hi=1.0, lo_open=True)
    K, M = len(sched.n_corrections), len(sched.idx_updates)
    N = len(source.flight.t)
    lin = reset_influence(source, sched)
    T, Phi = np.asarray(lin.T), np.asarray(lin.Phi)
    sig = np.asarray(source.normalizer, float)
    s3 = np.asarray(_errors.LISTING_3SIGMA_VECTOR, float)
    bounds = list(sched.n_corrections) + [N]
    n1 = bounds[0]
    hp = h * s3
    hd = h * np.array([10.0] * 3 + [0.1] * 3)
    # one batch: 60 parameter steps, 60 K estimate steps, 12 K reset-error steps
    B = 60 + 72 * K
    p = np.zeros((B, 30))
    p[:30], p[30:60] = np.diag(hp), -np.diag(hp)
    est = np.zeros((B, K, 30))
    d = np.zeros((B, K, 6))
    for k in range(K):
        o = 60 + 60 * k
        est[o:o + 30, k], est[o + 30:o + 60, k] = h * np.eye(30), -h * np.eye(30)
        o = 60 + 60 * K + 12 * k
        d[o:o + 6, k], d[o + 6:o + 12, k] = np.diag(hd), -np.diag(hd)
    run = simulate(source, sched, p, np.zeros((B, M, 6)), d, estimates=est)
    dev = -np.concatenate([run.dr[1], run.dv[1]], axis=-1)               # (B, N, 6) telemetry − reference
    central = lambda blk, hh: np.moveaxis((blk[:len(hh)] - blk[len(hh):]) / (2 * hh[:, None, None]), 0, -1)  # noqa: E731
    T_rel, T_err_m, effect_m = _rel(central(dev[:60, n1:], hp), T[n1:], s3)
    kick = np.asarray(lin.kick)
    comp_rel, comp_err_m, comp_leak, Phi_rel = np.empty((K, 30)), np.empty((K, 30)), np.empty(K), np.empty((K, 6))
    for k in range(K):
        a, b = bounds[k], bounds[k + 1]
        c = bounds[k + 2] if k + 2 <= K else N
        o = 60 + 60 * k
        fd = central(dev[o:o + 60], np.full(30, h)) / sig                 # per SI unit of compensation
        ref = np.zeros((N, 6, 30))
        ref[a:b] = -(T[a:b] - kick[a:b])               # e_k = p − σ x̂_k, and the lag at t_k
        ref[b:c] = -kick[b:c]                          # the next reset takes the increment back (lag only)
        comp_rel[k], comp_err_m[k], _ = _rel(fd[a:c], ref[a:c], s3)
        comp_leak[k] = float(np.abs(fd[c:, :3] * sig).max()) if c < N else 0.0
        o = 60 + 60 * K + 12 * k
        Phi_rel[k] = _rel(central(dev[o:o + 12, a:b], hd), Phi[a:b], np.ones(6))[0]
    return dict(T_rel=_freeze(T_rel), T_err_m=_freeze(T_err_m), effect_m=_freeze(effect_m),
                comp_rel=_freeze(comp_rel), comp_err_m=_freeze(comp_err_m), comp_leak=_freeze(comp_leak),
                Phi_rel=_freeze(Phi_rel))


# ----------------------------------------------------------------------------- the chapter's experiments
#: Aiding periods of the chapter, s (``None``: the thesis's single correction; 0.96 s: every update).
PERIODS_S = (None, 60.0, 30.0, 10.0, 0.96)
#: Outage lengths before the end of the flight, s.
OUTAGES_S = (0.0, 20.0, 40.0, 60.0)


def period_label(period_s):
    """``"single (295.5 s)"``, ``"60 s"``, …, ``"continuous (0.96 s)"``."""
    if period_s is None:
        return f"single ({_correction.T_CORRECTION_S:g} s)"
    return "continuous (0.96 s)" if period_s < 1.0 else f"every {period_s:g} s"


def schedule_for(source, period_s=None, outage_s=0.0, start_s=_correction.T_CORRECTION_S):
    """The chapter's schedules: one correction or a period from ``start_s``, and an outage before the end.

    Parameters
    ----------
    source : gspnav.scenarios.Prepared
    period_s : float or None
        ``None``: the single correction at ``start_s``.
    outage_s : float
        Length of a GNSS outage that ends with the flight, s (0: none).
    start_s : float
        First correction, s.

    Returns
    -------
    Schedule
    """
    t_end = float(source.flight.t[-1])
    L = _checks.real(outage_s, "outage_s", lo=0.0, hi=t_end - start_s, hi_open=True)
    out = [(t_end - L, t_end)] if L > 0 else []
    if period_s is None:
        return schedule(source, [start_s], outages_s=out)
    return schedule(source, period_s=period_s, start_s=start_s, outages_s=out)


def period_outage_grid(source, scenario="all", periods_s=PERIODS_S, outages_s=OUTAGES_S, **options):
    """One :func:`run_aiding` per aiding period × outage length.

    Parameters
    ----------
    source : gspnav.scenarios.Prepared
    scenario
        As :func:`run_aiding` (default: every error at +3σ).
    periods_s, outages_s : sequence
        See :data:`PERIODS_S`, :data:`OUTAGES_S`.
    **options
        Of :func:`run_aiding`.

    Returns
    -------
    mapping
        ``(period_s, outage_s)`` → :class:`AidingResult` (read-only).
    """
    return _freeze({(per, L): run_aiding(source, scenario, schedule_for(source, per, L), **options)
                    for per in periods_s for L in outages_s})


def grid_markdown(grid, what="end_dr_m"):
    """Markdown table of a :func:`period_outage_grid`: end-of-flight |δr| (m) or |δv| (m/s) of the aided curve."""
    _checks.option(what, "what", ("end_dr_m", "end_dv_mps"))
    periods = list(dict.fromkeys(k[0] for k in grid))
    outages = list(dict.fromkeys(k[1] for k in grid))
    fmt = "{:.3g}" if what == "end_dr_m" else "{:.3g}"
    first = grid[(periods[0], outages[0])]
    head = ["aiding"] + [("no outage" if L == 0 else f"last {L:g} s without GNSS") for L in outages]
    rows = [[period_label(per)] + [fmt.format(float(getattr(grid[(per, L)], what)[1])) for L in outages]
            for per in periods]
    rows.append(["no aiding (inertial)"] + [fmt.format(float(getattr(first, what)[0]))] * len(outages))
    return _errors.markdown_table(head, rows)


def noise_montecarlo(source, scenario="all", periods_s=PERIODS_S, outage_s=0.0, n_runs=20, seed=1, workers=1):
    """Monte Carlo of the aiding periods with the prepared (white) GNSS noise.

    Returns
    -------
    mapping
        ``period_s`` → :class:`AidingMonteCarlo`.
    """
    return _freeze({per: run_montecarlo(source, scenario, schedule_for(source, per, outage_s), n_runs, seed,
                                        workers=workers) for per in periods_s})


def median_interval(values, prob=0.95):
    """Distribution-free interval of the median from order statistics: (lo, hi, coverage).

    For ``n`` values the interval ``[x_(j), x_(n−j+1)]`` covers the median with probability
    ``1 − 2·P(Bin(n, ½) < j)``; ``j`` is the largest rank that keeps the coverage ≥ ``prob``.
    """
    from scipy import stats
    x = np.sort(np.asarray(values, float))
    n = x.size
    j = 1
    while j + 1 <= n // 2 and 1 - 2 * stats.binom.cdf(j, n, 0.5) >= prob:
        j += 1
    cover = 1 - 2 * stats.binom.cdf(j - 1, n, 0.5)
    return float(x[j - 1]), float(x[n - j]), float(cover)


def noise_markdown(runs):
    """Markdown table: median end-of-flight |δr| per aiding period, with its order-statistics interval."""
    rows = []
    any_mc = next(iter(runs.values()))
    cover = None
    for per, mc in list(runs.items()) + [("inertial", any_mc)]:
        e = np.asarray(mc.end_dr_m)[:, 0 if per == "inertial" else 1]
        lo, hi, cover = median_interval(e)
        rows.append(["no aiding (inertial)" if per == "inertial" else period_label(per), f"{np.median(e):.3g}",
                     f"{lo:.3g} … {hi:.3g}"])
    return _errors.markdown_table(["aiding", f"median end \\|δr\\|, m ({any_mc.n_runs} runs)",
                                   f"{cover:.1%} interval of the median, m"], rows)


def consistency_runs(source, gm, sched, n_runs=100, seed=1, workers=1, kinds=FILTERS):
    """The three filter choices under Gauss–Markov GNSS errors, the same draws for each.

    Returns
    -------
    mapping
        kind → :class:`AidingMonteCarlo`.
    """
    return _freeze({k: run_montecarlo(source, "all", sched, n_runs, seed, model=filter_model(source, k, gm), gm=gm,
                                      workers=workers) for k in kinds})


def consistency_summary(runs, prob=0.95):
    """Per filter: average NEES (30 states) at the last update and over the updates, its band, NIS, end errors.

    Returns
    -------
    list of dict
        ``kind``, ``anees_end``, ``anees_mean``, ``band`` (lo, hi), ``inside`` (fraction of the
        updates whose average NEES lies in the band), ``anis`` (mean NIS, 6 under the model),
        ``median_end_dr_m`` (aided), ``reduction_pct`` (median per-run reduction against inertial).
    """
    out = []
    for kind, mc in runs.items():
        a = mc.anees()
        lo, hi = mc.band(prob)
        e = np.asarray(mc.end_dr_m)
        out.append(dict(kind=kind, anees_end=float(a[-1]), anees_mean=float(a[1:].mean()), band=(lo, hi),
                        inside=float(np.mean((a[1:] >= lo) & (a[1:] <= hi))), anis=float(np.mean(mc.nis)),
                        median_end_dr_m=float(np.median(e[:, 1])),
                        reduction_pct=float(np.median(100 * (1 - e[:, 1] / e[:, 0])))))
    return out


_KIND_TEXT = {"white": "white R (σ² of the GNSS error)", "inflated": "R inflated by (1 + a)/(1 − a)",
              "augmented": "Gauss–Markov states (augmented)"}


def consistency_markdown(rows):
    """Markdown table of :func:`consistency_summary`."""
    return _errors.markdown_table(
        ["filter", "average NEES, last update", "average NEES, mean over updates", "95 % band",
         "updates inside", "mean NIS (6 expected)", "median end \\|δr\\|, m", "median reduction"],
        [[_KIND_TEXT[r["kind"]], f"{r['anees_end']:.1f}", f"{r['anees_mean']:.1f}",
          f"{r['band'][0]:.2f} … {r['band'][1]:.2f}", f"{r['inside']:.0%}", f"{r['anis']:.2f}",
          f"{r['median_end_dr_m']:.1f}", f"{r['reduction_pct']:.1f} %"] for r in rows])


def fd_markdown(fd):
    """Markdown table of :func:`finite_difference_check`."""
    big = np.asarray(fd["effect_m"]) >= FD_EFFECT_FLOOR_M
    names = np.array(_errors.PARAMETER_NAMES)
    T_rel = np.asarray(fd["T_rel"])
    j = int(np.flatnonzero(big)[np.argmax(T_rel[big])])
    comp = np.asarray(fd["comp_rel"])[:, big]
    return _errors.markdown_table(
        ["quantity", "compared with", "largest difference"],
        [["∂(telemetry − reference)/∂p after the resets", f"T_k, {int(big.sum())} columns with ≥ 1 mm of effect",
          f"{T_rel[j]:.1e} relative (worst: {names[j]})".replace("_", r"\_")],
         ["the same, the other columns", "T_k (position, for a 3σ error)",
          f"{float(np.max(np.asarray(fd['T_err_m'])[~big])):.1e} m"],
         ["∂/∂(compensated estimate), every reset", "−σ (T_k − C_k), then −σ C_{k+1}", f"{comp.max():.1e} relative"],
         ["the same, two resets later", "0 (first order)", f"{float(np.max(fd['comp_leak'])):.1e} m per 3σ"],
         ["∂/∂(reset error)", "Φ(t, t_k)", f"{float(np.max(fd['Phi_rel'])):.1e} relative"]])


# ----------------------------------------------------------------------------- figures
def _log_ticks(ax):
    """Decades only on a log y axis (minor ticks over many decades make drawing slow and the axis busy)."""
    from matplotlib import ticker
    ax.yaxis.set_major_locator(ticker.LogLocator(numticks=8))
    ax.yaxis.set_minor_locator(ticker.NullLocator())


def _axes_time(ax, sched=None):
    ax.set_xlabel("time from lift-off, s")
    ax.grid(alpha=0.3)
    if sched is not None:
        for a, b in sched.outages_s:
            ax.axvspan(a, b, color="0.85", zorder=0)


def end_error_figure(grid):
    """End-of-flight |δr| of the aided curve against the aiding period, one line per outage length.

    Parameters
    ----------
    grid : mapping
        :func:`period_outage_grid`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt
    periods = list(dict.fromkeys(k[0] for k in grid))
    outages = list(dict.fromkeys(k[1] for k in grid))
    fig, ax = plt.subplots(figsize=(8.0, 4.0), layout="constrained")
    x = np.arange(len(periods))
    for L in outages:
        ax.plot(x, [float(grid[(p, L)].end_dr_m[1]) for p in periods], "o-",
                label="no outage" if L == 0 else f"last {L:g} s without GNSS")
    ax.set_xticks(x, [period_label(p).replace(" (", "\n(") for p in periods])
    ax.set_yscale("log")
    _log_ticks(ax)
    ax.set_ylabel("end-of-flight |δr|, m")
    ax.set_xlabel("aiding")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=9)
    plt.close(fig)                 # returned, not shown twice by the inline backend
    return fig


def curves_figure(results, labels=None, stride=4, velocity=True):
    """|δr|(t) and |δv|(t) of aided runs (and the inertial curve of the first).

    Parameters
    ----------
    results : sequence of AidingResult
    labels : sequence of str, optional
    stride : int
        Plot every ``stride``-th sample (4: every 0.24 s, finer than the filter's 0.96 s).
    velocity : bool
        Add the velocity panel (below the position panel).

    Returns
    -------
    matplotlib.figure.Figure
        Two panels stacked (position, velocity), log scale, outages shaded, corrections marked.
    """
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2 if velocity else 1, 1, figsize=(8.0, 6.0 if velocity else 3.4), sharex=True,
                             layout="constrained", squeeze=False)
    axes = axes[:, 0]
    labels = labels or [f"run {i}" for i in range(len(results))]
    st = slice(None, None, _checks.integer(stride, "stride", 1, 1000))
    r0 = results[0]
    for ax, (arr, unit, sym) in zip(axes, (("dr", "m", "δr"), ("dv", "m/s", "δv"))):
        ax.semilogy(r0.t[st], np.linalg.norm(getattr(r0, arr)[0][st], axis=-1), color="0.4", lw=1.2,
                    label="inertial")
        for res, lab in zip(results, labels):
            line, = ax.semilogy(res.t[st], np.maximum(np.linalg.norm(getattr(res, arr)[1][st], axis=-1), 1e-6),
                                lw=1.0, label=lab)
            for a, b in res.schedule.outages_s:
                ax.axvspan(a, b, color=line.get_color(), alpha=0.12, zorder=0)
        ax.set_ylabel(f"|{sym}|, {unit}")
        _axes_time(ax)
        _log_ticks(ax)
    axes[0].set_ylim(1e-2, None)
    if velocity:
        axes[1].set_ylim(1e-4, None)
    axes[0].legend(fontsize=9, ncol=2)
    plt.close(fig)                 # returned, not shown twice by the inline backend
    return fig


def nees_figure(runs, prob=0.95):
    """Average NEES over the runs against time for each filter choice, with the χ² band.

    Parameters
    ----------
    runs : mapping
        :func:`consistency_runs`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8.0, 4.0), layout="constrained")
    for kind, mc in runs.items():
        ax.semilogy(mc.t_updates_s, mc.anees()[1:], lw=1.2, label=_KIND_TEXT[kind])
    lo, hi = next(iter(runs.values())).band(prob)
    ax.axhspan(lo, hi, color="0.7", alpha=0.5, label=f"{prob:.0%} band of the average (χ²(30))")
    ax.set_ylabel("average NEES (30 errors)")
    _axes_time(ax)
    _log_ticks(ax)
    ax.legend(fontsize=9)
    plt.close(fig)                 # returned, not shown twice by the inline backend
    return fig


def frame(source, period_s, outage_s, grid=None, scenario="all", stride=8):
    """One figure and table of the period/outage sliders (from ``grid`` when it holds the setting).

    Returns
    -------
    fig : matplotlib.figure.Figure
        |δr|(t), inertial and aided (:func:`curves_figure`, position only).
    table : str
        End-of-flight |δr|, |δv| of the inertial and aided curves.
    """
    key = (period_s, float(outage_s))
    res = grid[key] if grid is not None and key in grid else run_aiding(source, scenario,
                                                                        schedule_for(source, period_s, outage_s))
    lab = period_label(period_s) + ("" if outage_s == 0 else f", last {outage_s:g} s without GNSS")
    fig = curves_figure([res], [lab], stride=stride, velocity=False)
    table = (f"end of flight      |δr|, m     |δv|, m/s\n"
             f"inertial      {float(res.end_dr_m[0]):11.3f} {float(res.end_dv_mps[0]):12.4f}\n"
             f"aided         {float(res.end_dr_m[1]):11.3f} {float(res.end_dv_mps[1]):12.4f}\n"
             f"corrections: {len(res.schedule.n_corrections)}, filter updates: {len(res.schedule.idx_updates)}")
    return fig, table
