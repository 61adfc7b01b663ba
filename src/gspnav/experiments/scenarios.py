"""The thesis's four experiments, and any other error set: injection → filter → correction.

A scenario injects instrument errors into the reference flight (the nonlinear model of
:mod:`gspnav.model.injection`), runs the static-parameter Kalman filter of :mod:`gspnav.estimation.kalman` on
the GNSS − on-board differences up to the correction time, resets the on-board solution to
GNSS and compensates the estimated errors (:mod:`gspnav.estimation.correction`).

The filter's set-up (state normalization, update schedule, R, P0) and the per-flight data it
needs live in :mod:`gspnav.estimation.prepared` (:func:`gspnav.estimation.prepared.prepare`,
:func:`gspnav.estimation.prepared.filter_setup`): a caller running many experiments on one flight
prepares it once and passes the :class:`gspnav.estimation.prepared.Prepared` object.  With
``z = GNSS − on-board ≈ −H_SI p`` (listing ``dRV = RV − RVp``) the listing's ``+H`` makes the
estimate converge to −p/3σ (the thesis's "−1"), the consistent variant's ``−H`` to +p/3σ.
"""

from dataclasses import dataclass, replace
from types import MappingProxyType

import numpy as np

from gspnav.base import checks as _checks
from gspnav.base.readonly import freeze as _freeze
from gspnav.estimation import correction as _correction
from gspnav.estimation import kalman as _kalman
from gspnav.estimation.prepared import FILTER_DEFAULTS, filter_setup, prepare
from gspnav.model import errors as _errors
from gspnav.model import injection as _injection
from gspnav.model import navigation as _navigation

#: The thesis's four experiments (§3.1 items 1–4): name → parameter names injected at +3σ.
THESIS_SCENARIOS = MappingProxyType({
    "attitude": _errors.GROUPS["initial_attitude"]["names"],
    "attitude+misalignment": _errors.GROUPS["initial_attitude"]["names"]
    + _errors.GROUPS["accel_misalignment"]["names"],
    "five_groups": _errors.GROUPS["scale_factor"]["names"] + _errors.GROUPS["bias"]["names"]
    + _errors.GROUPS["initial_attitude"]["names"] + _errors.GROUPS["drift_eps"]["names"]
    + _errors.GROUPS["drift_h"]["names"] + _errors.GROUPS["drift_nu"]["names"],
    "all": _errors.PARAMETER_NAMES,
})

#: What the thesis claims for each experiment (§3.1, Conclusion), for the comparison table.
THESIS_CLAIMS = MappingProxyType({
    "attitude": "correction alone: error reduced 5× (Fig. 3.1); with estimates: "
                "'accuracy of the satellite system' (§3.1), 100 % (Conclusion)",
    "attitude+misalignment": "with estimates: 96 % (velocity, Fig. 3.3), 99 % (position, "
                             "Fig. 3.4); 98 % (Conclusion)",
    "five_groups": "with estimates: 90 % (Figs. 3.5-3.6, Conclusion)",
    "all": "with estimates: no better than correction alone (Fig. 3.7, §3.1); 80 % "
           "('10 groups', Conclusion)",
})

#: Largest |sigma_multiplier| accepted (× 3σ): beyond it the injected errors are no longer
#: small angles and the experiment means nothing (inside it every result is finite, tested).
SIGMA_MULTIPLIER_MAX = 100.0


@dataclass(frozen=True)
class ScenarioResult:
    """Everything one scenario produces.

    Attributes
    ----------
    scenario : str
        Scenario name (or ``"custom"``).
    variant : str
        ``"listing"`` or ``"consistent"``.
    t_correction : float
        Correction time, s.
    index_correction : int
        Correction sample.
    t : ndarray, shape (N,)
        Time, s.
    p : ndarray, shape (30,)
        Injected errors, SI.
    normalizer : ndarray, shape (30,)
        3σ values (SI) the filter state is normalized by.
    h_sign : float
        The variant's sign of H: ``+1`` for ``listing`` (its state estimates ``−p/3σ``), ``−1`` for
        ``consistent`` (``+p/3σ``).  :attr:`estimate_si` and :meth:`estimates` undo it.
    dr, dv : ndarray, shape (3, N, 3)
        Reference − telemetry position (m) and velocity (m/s) for the curves
        ``CURVES``.
    t_updates : ndarray, shape (M,)
        Filter update times, s.
    estimate : ndarray, shape (30,)
        Normalized estimate used for the compensation (the last update before the
        correction sample; listing ``X_oc(:,j-1)``): in units of :attr:`normalizer` (3σ) and, for
        ``listing``, of the opposite sign; in SI with the sign of ``p``: :attr:`estimate_si`.
    estimate_history : ndarray, shape (M+1, 30)
        Normalized estimates, row 0 the prior.
    sigma_history : ndarray, shape (M+1, 30)
        ``sqrt(diag P)`` of the normalized state.
    P : ndarray, shape (30, 30)
        Covariance of the normalized estimate at the correction.
    gains : ndarray, shape (M, 30, 6)
        Kalman gains.
    nis : ndarray, shape (M,)
        Normalized innovations squared.
    truth : ndarray, shape (30,)
        The normalized value the estimate should converge to (−p/3σ for ``listing``,
        +p/3σ for ``consistent``).
    compensation : gspnav.estimation.correction.Compensation
        What was applied at the correction.
    z : ndarray, shape (M, 6)
        The filter's measurements (GNSS − on-board at the updates), m and m/s.
    H : ndarray, shape (M, 6, 30)
        The filter's measurement matrices (``h_sign`` × normalized influence functions).
    R : ndarray, shape (6, 6)
        The filter's measurement-noise covariance.
    P0 : ndarray, shape (30, 30)
        The prior covariance.

    Every array is read-only (and the table's rows are read-only mappings): a caller cannot
    change what a later run, or another holder of the same result, sees.
    table : tuple of mapping
        One row per curve: ``curve``, ``end_dr_m``, ``end_dv_mps`` (norms at the last
        sample), ``reduction_r_pct``, ``reduction_v_pct`` (against the inertial curve).
    """

    scenario: str
    variant: str
    t_correction: float
    index_correction: int
    t: np.ndarray
    p: np.ndarray
    normalizer: np.ndarray
    h_sign: float
    dr: np.ndarray
    dv: np.ndarray
    t_updates: np.ndarray
    estimate: np.ndarray
    estimate_history: np.ndarray
    sigma_history: np.ndarray
    P: np.ndarray
    gains: np.ndarray
    nis: np.ndarray
    truth: np.ndarray
    compensation: "_correction.Compensation"
    z: np.ndarray
    H: np.ndarray
    R: np.ndarray
    P0: np.ndarray
    table: tuple = ()

    @property
    def estimate_si(self):
        """The estimated errors in SI with the sign of :attr:`p`, shape (30,), read-only.

        ``−h_sign · estimate · normalizer``: whatever the variant's normalization and sign,
        ``estimate_si`` estimates the injected ``p`` (the package's sign convention: a parameter is
        the error the on-board algorithm leaves uncompensated, with the sign of the listing's
        instrument model).  α0 = 10″ alone on the reference flight: ``estimate`` holds −0.9998
        (``listing``) and +0.9998 (``consistent``), ``estimate_si`` 4.847e-5 rad (9.998″) for both.
        """
        return _freeze(-self.h_sign * np.asarray(self.estimate) * np.asarray(self.normalizer))

    @property
    def sigma_si(self):
        """1σ of :attr:`estimate_si` at the correction, SI, shape (30,): ``sqrt(diag P) · normalizer``."""
        return _freeze(np.sqrt(np.maximum(np.diag(self.P), 0.0)) * np.asarray(self.normalizer))

    def estimates(self):
        """The estimates per parameter name: ``{name: (estimate, 1σ, SI unit)}`` in the listing's order.

        Values of :attr:`estimate_si` and :attr:`sigma_si`; units of
        :data:`gspnav.model.errors.SI_UNITS` (``rad``, ``rad/s``, ``rad/s/(m/s^2)``, ``1``, ``m/s^2``, ``m/s``).
        """
        est, sig = self.estimate_si, self.sigma_si
        return {n: (float(est[i]), float(sig[i]), _errors.SI_UNITS[n]) for i, n in enumerate(_errors.PARAMETER_NAMES)}


# ----------------------------------------------------------------------------- inputs
def scenario_errors(scenario, *, sigma_multiplier=1.0, random_seed=None, preset="listing"):
    """The injected error vector of a scenario.

    Parameters
    ----------
    scenario : str or mapping or iterable of str
        A :data:`THESIS_SCENARIOS` name, a mapping name → SI value (used as given), or an
        iterable of parameter names (injected from the preset).
    sigma_multiplier : float
        Multiple of the 3σ preset (1 = the thesis's +3σ); for a random draw, the multiple
        of σ.
    random_seed : int, optional
        If given, the included parameters are a seeded normal draw with σ = 3σ/3 (listing's
        ``normrnd(0, x/3)``), times ``sigma_multiplier``.
    preset : {"listing", "table"}

    Returns
    -------
    name : str
    p : ndarray, shape (30,)
    """
    sm = _checks.real(sigma_multiplier, "sigma_multiplier", lo=-SIGMA_MULTIPLIER_MAX, hi=SIGMA_MULTIPLIER_MAX)
    sigma3 = _errors.preset(preset)
    if isinstance(scenario, str):
        if scenario not in THESIS_SCENARIOS:
            raise ValueError(f"scenario: unknown name {scenario!r}; allowed: {list(THESIS_SCENARIOS)}, "
                             "a mapping name -> SI value, or an iterable of parameter names")
        name, included = scenario, THESIS_SCENARIOS[scenario]
    elif hasattr(scenario, "keys"):
        for k, v in scenario.items():
            _checks.real(v, f"scenario[{k!r}]")
        p = _errors.as_vector(scenario, name="scenario")
        big = np.flatnonzero(np.abs(p) > SIGMA_MULTIPLIER_MAX * sigma3)
        if big.size:
            k = _errors.PARAMETER_NAMES[int(big[0])]
            raise ValueError(f"scenario[{k!r}]: |{scenario[k]!r}| {_errors.SI_UNITS[k]} is more than "
                             f"{SIGMA_MULTIPLIER_MAX:g} × its 3σ of the {preset!r} preset "
                             f"({SIGMA_MULTIPLIER_MAX * sigma3[big[0]]:.3g}); the injected errors must stay small "
                             "(the linear filter's assumption; far beyond it the navigation overflows)")
        return "custom", p
    else:
        included = tuple(scenario)
        bad = [n for n in included if n not in _errors.INDEX]
        if bad:
            raise ValueError(f"scenario: unknown parameter names {bad}")
        name = "custom"
    mask = _errors.name_mask(included)
    if random_seed is None:
        p = np.where(mask, sm * sigma3, 0.0)
    else:
        draw = _errors.sample(sigma3, np.random.default_rng(_checks.integer(random_seed, "random_seed", 0, 2**63 - 1)))
        p = np.where(mask, sm * draw, 0.0)
    return name, p


# ----------------------------------------------------------------------------- the run
def run_scenario(source, scenario, variant=None, t_correction=_correction.T_CORRECTION_S, *,
                 sigma_multiplier=1.0, random_seed=None, gnss_seed=0, **filter_settings):
    """Inject, filter, correct and compensate: one experiment.

    Parameters
    ----------
    source : gspnav.model.flight.Flight or gspnav.estimation.prepared.Prepared
        The reference flight (its r, v are the GNSS truth), or what :func:`gspnav.estimation.prepared.prepare` made of
        one (what a caller running many experiments on one flight holds).
    scenario : str, mapping or iterable of str
        See :func:`scenario_errors`.
    variant : {"listing", "consistent"} or gspnav.estimation.correction.Variant, optional
        Filter and compensation rules (:mod:`gspnav.estimation.correction`); default ``"consistent"``
        for a flight, the prepared one for a :class:`gspnav.estimation.prepared.Prepared`.
    t_correction : float
        Correction time, s, inside the flight.
    sigma_multiplier, random_seed
        See :func:`scenario_errors`.
    gnss_seed : int
        Seed of the GNSS noise.
    **filter_settings
        ``update_interval_s``, ``preset``, ``R_scale``, ``P0_scale``, ``R``, ``P0``, ``gnss_sigma_r_m``,
        ``gnss_sigma_v_mps``: see :func:`gspnav.estimation.prepared.prepare` (white GNSS noise per axis on position, m,
        and velocity, m/s, is drawn at the filter updates and at the reset).

    Returns
    -------
    ScenarioResult
        Read-only arrays; the same inputs give the same result whatever was run before.
    """
    setup = filter_setup(source, variant, t_correction, **filter_settings)
    prep = setup.prepared
    name, p = scenario_errors(scenario, sigma_multiplier=sigma_multiplier,
                              random_seed=random_seed, preset=prep.settings["preset"])
    rng = np.random.default_rng(_checks.integer(gnss_seed, "gnss_seed", 0, 2**63 - 1))
    noise = rng.standard_normal((len(setup.idx) + 1, 6)) * setup.gnss_sigma
    run = simulate_batch(setup, p[None], noise[None])
    fr = run.filter
    dr, dv = run.dr[:, 0], run.dv[:, 0]
    comp = _correction.Compensation(**{k: _freeze(getattr(run.compensation, k)[0]) for k in
                                       ("p_after", "attitude_after", "attitude_before", "applied")})
    sigma_hist = np.sqrt(np.maximum(np.diagonal(fr.P[0], axis1=-2, axis2=-1), 0.0))
    t = prep.flight.t
    return ScenarioResult(
        scenario=name, variant=setup.rules.name, t_correction=float(setup.t_correction),
        index_correction=setup.n_c, t=_freeze(t), p=_freeze(p), normalizer=setup.normalizer,
        h_sign=float(setup.rules.h_sign), dr=_freeze(dr),
        dv=_freeze(dv), t_updates=_freeze(t[setup.idx]), estimate=_freeze(fr.x[0, -1]),
        estimate_history=_freeze(fr.x[0]), sigma_history=_freeze(sigma_hist), P=_freeze(fr.P[0, -1]),
        gains=_freeze(fr.K[0]), nis=_freeze(fr.nis[0]), truth=_freeze(run.truth[0]), compensation=comp,
        z=_freeze(run.z[0]), H=setup.H, R=setup.R, P0=setup.P0, table=_freeze(end_of_flight_table(dr, dv)))


@dataclass(frozen=True)
class BatchRun:
    """What :func:`simulate_batch` returns for B runs.

    Attributes
    ----------
    dr, dv : ndarray, shape (3, B, N, 3)
        Reference − telemetry, m and m/s, for the curves ``CURVES``.
    z : ndarray, shape (B, M, 6)
        The filter's measurements.
    filter : gspnav.estimation.kalman.FilterResult
        With the batch axis B.
    truth : ndarray, shape (B, 30)
        What the normalized estimate should converge to.
    compensation : gspnav.estimation.correction.Compensation
        With the batch axis B.
    """

    dr: np.ndarray
    dv: np.ndarray
    z: np.ndarray
    filter: "_kalman.FilterResult"
    truth: np.ndarray
    compensation: "_correction.Compensation"


def simulate_batch(setup, p, noise):
    """Inject, filter, correct and compensate B error sets at once (the core of :func:`run_scenario`).

    Parameters
    ----------
    setup : gspnav.estimation.prepared.FilterSetup
        Of the flight (:attr:`gspnav.estimation.prepared.FilterSetup.flight`) the errors are injected into.
    p : ndarray, shape (B, 30)
        Injected errors, SI.
    noise : ndarray, shape (B, M + 1, 6)
        GNSS − reference at the M updates and (last row) at the reset, m and m/s.

    Returns
    -------
    BatchRun
        The three curves at every sample.

    Notes
    -----
    Each inertial pass is one compiled pass per run (:func:`gspnav.model.injection.deviation_samples`,
    the numbers of :func:`gspnav.model.platform.measured_wdot` and
    :func:`gspnav.model.injection.propagate_deviation` bit for bit); the correction-only reset rides
    along the first pass.
    """
    return _simulate(setup, p, noise, curves=True)


def simulate_ends(setup, p, noise):
    """:func:`simulate_batch` kept at the end of the flight: the same numbers, without the curves.

    What a Monte Carlo run needs (:mod:`gspnav.experiments.montecarlo`): the filter on the measurements at
    the updates and the three curves' values at the last sample; the passes keep the deviation
    only there (no (B, N, 3) arrays).

    Parameters
    ----------
    setup, p, noise
        As in :func:`simulate_batch`.

    Returns
    -------
    BatchRun
        ``dr``, ``dv`` of shape (3, B, 1, 3): the curves at the last sample only.
    """
    return _simulate(setup, p, noise, curves=False)


def _simulate(setup, p, noise, curves):
    flight = setup.flight
    p = np.asarray(p, dtype=float)
    noise = np.asarray(noise, dtype=float)
    rules, n_c, idx = setup.rules, setup.n_c, setup.idx
    if p.ndim != 2 or p.shape[1] != _errors.N_PARAMETERS or noise.shape != (p.shape[0], len(idx) + 1, 6):
        raise ValueError(f"p, noise: expected shapes (B, 30), (B, {len(idx) + 1}, 6); got {p.shape}, {noise.shape}")
    for nm, a in (("p", p), ("noise", noise)):
        if not np.all(np.isfinite(a)):
            raise ValueError(f"{nm}: must be finite")
    B, N = p.shape[0], len(flight.t)
    gnss_c = noise[:, -1]                                              # GNSS − reference at n_c
    # 1. inertial (telemetry − reference), and 3. the correction-only reset at n_c, in one pass
    samples = np.arange(N) if curves else np.append(idx, N - 1)
    first = _injection.deviation_samples(flight, p, samples, dv0=p[:, _errors.SLICES["initial_velocity"]],
                                         reset=(n_c, gnss_c[:, :3], gnss_c[:, 3:]))
    at = idx if curves else slice(0, len(idx))
    z = -np.concatenate([first.dr[:, at], first.dv[:, at]], axis=-1) + noise[:, :-1]   # GNSS − on-board
    # 2. the filter on GNSS − on-board up to the correction
    fr = _kalman.run_filter(z, setup.H, setup.R, np.zeros(30), setup.P0, form=rules.covariance_form,
                            covariance=setup.covariance)
    truth = -rules.h_sign * p / setup.normalizer
    # 4. correction + compensation of the estimates; the listing compensates after sample n_c was
    # measured: its trapezoid still uses that sample's measured ẇ
    comp = _correction.compensation(flight, p, fr.x[:, -1], setup.normalizer, n_c, rules,
                                    attitude_before=first.attitude_reset)
    tail = _injection.deviation_samples(flight, comp.p_after, np.arange(n_c, N) if curves else [N - 1], start=n_c,
                                        attitude0=comp.attitude_after, dwdot_start=first.dwdot_reset,
                                        dr0=gnss_c[:, :3], dv0=gnss_c[:, 3:])
    if not curves:
        dr = -np.stack([first.dr[:, -1], first.reset_dr[:, -1], tail.dr[:, -1]])[:, :, None]   # reference − telemetry
        dv = -np.stack([first.dv[:, -1], first.reset_dv[:, -1], tail.dv[:, -1]])[:, :, None]
        return BatchRun(dr=dr, dv=dv, z=z, filter=fr, truth=truth, compensation=comp)
    dr, dv = np.empty((3, B, N, 3)), np.empty((3, B, N, 3))           # reference − telemetry
    for out, inertial, reset, compensated in ((dr, first.dr, first.reset_dr, tail.dr),
                                              (dv, first.dv, first.reset_dv, tail.dv)):
        np.negative(inertial, out=out[0])
        out[1:, :, :n_c] = out[0, :, :n_c]
        np.negative(reset[:, n_c:], out=out[1, :, n_c:])
        np.negative(compensated, out=out[2, :, n_c:])
    return BatchRun(dr=dr, dv=dv, z=z, filter=fr, truth=truth, compensation=comp)


def end_of_flight_table(dr, dv):
    """Rows (one per curve) of end-of-flight error norms and % reduction against the inertial curve.

    Parameters
    ----------
    dr, dv : ndarray, shape (3, N, 3)

    Returns
    -------
    list of dict
    """
    er = np.linalg.norm(dr[:, -1], axis=-1)
    ev = np.linalg.norm(dv[:, -1], axis=-1)
    return [dict(curve=c, end_dr_m=float(er[i]), end_dv_mps=float(ev[i]),
                 reduction_r_pct=float(100 * (1 - er[i] / er[0])) if er[0] > 0 else 0.0,
                 reduction_v_pct=float(100 * (1 - ev[i] / ev[0])) if ev[0] > 0 else 0.0)
            for i, c in enumerate(_correction.CURVES)]


def format_table(result):
    """Plain-text table of :attr:`ScenarioResult.table`, its heads in the book's symbols (δr, δv)."""
    lines = [f"{'curve':<12} {'|δr| end, m':>13} {'|δv| end, m/s':>14} {'δr reduction':>13} {'δv reduction':>13}"]
    for row in result.table:
        lines.append(f"{row['curve']:<12} {row['end_dr_m']:13.3f} {row['end_dv_mps']:14.4f} "
                     f"{row['reduction_r_pct']:12.2f}% {row['reduction_v_pct']:12.2f}%")
    return "\n".join(lines)


def reduction_table(source, scenarios=tuple(THESIS_SCENARIOS), variants=_correction.VARIANTS, **options):
    """The end-of-flight table for every scenario × variant × curve.

    Parameters
    ----------
    source : gspnav.model.flight.Flight or gspnav.estimation.prepared.Prepared
    scenarios : iterable
        Scenarios (:func:`scenario_errors`).
    variants : iterable
        Variants (names or :class:`gspnav.estimation.correction.Variant`).
    **options
        Of :func:`run_scenario` (filter settings and error options).

    Returns
    -------
    list of dict
        Rows with ``scenario``, ``variant`` and the keys of :func:`end_of_flight_table`.
    """
    for arg, value in (("scenarios", scenarios), ("variants", variants)):
        if isinstance(value, str) or hasattr(value, "keys"):
            raise ValueError(f"{arg}: must be a sequence (one {arg[:-1]}: [{value!r}]), got {value!r:.60}")
    settings = {k: options.pop(k) for k in list(options) if k in FILTER_DEFAULTS and k != "variant"}
    base = prepare(source, **settings)
    scenarios, variants = list(scenarios), list(variants)
    results = {}
    for j, v in enumerate(variants):
        prep = prepare(base, v)                       # one filter per variant, H shared
        for i, s in enumerate(scenarios):
            results[i, j] = run_scenario(prep, s, **options)
    return [dict(scenario=s, variant=results[i, j].variant, **row)
            for i, s in enumerate(scenarios) for j in range(len(variants)) for row in results[i, j].table]


def yawed_flight(flight, yaw_deg):
    """The reference flight with its apparent acceleration turned about the launch vertical.

    ``ẇ' = R_y(ψ) ẇ`` (x towards −z for ψ > 0) and the trajectory re-integrated with the
    navigation integrator from the same initial state: an ascent whose ground track leaves the
    launch plane, so that the out-of-plane component ``W_z`` — and with it the influence of
    δ₁, δ₃, ω_εx, ω_εy, ρ_z … — is no longer ≈ 0.  Used to show what the planar reference flight
    cannot: the listing's δ₁ compensation slip.

    Parameters
    ----------
    flight : gspnav.model.flight.Flight
    yaw_deg : float
        Rotation angle, deg, in [-90, 90].

    Returns
    -------
    gspnav.model.flight.Flight
        Same grid, site and events; ``meta`` records the yaw.
    """
    psi = float(yaw_deg)
    if not np.isfinite(psi) or abs(psi) > 90:
        raise ValueError(f"yaw_deg: must be a finite angle in [-90, 90] deg, got {yaw_deg!r}")
    c, s = np.cos(np.radians(psi)), np.sin(np.radians(psi))
    Ry = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    w = np.asarray(flight.wdot) @ Ry.T
    r, v = _navigation.integrate(flight, w)
    return replace(flight, wdot=w, r=r, v=v, meta={"derived_from": "reference flight", "yaw_deg": psi})
