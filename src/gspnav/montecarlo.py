"""Monte Carlo: many error sets drawn from a 3σ preset, run through a whole experiment.

Each run draws the scenario's parameters from the preset, σ = 3σ-value/3 (the listing's
``normrnd(0, x/3)``, :func:`gspnav.errors.sample`), the other parameters are zero, and GNSS
noise if asked; then it does what :func:`gspnav.scenarios.run_scenario` does — inject, filter,
reset, compensate — for a batch of runs at once (:func:`gspnav.scenarios.simulate_batch`).
Every random number is drawn up front from one seeded generator, so a result depends on
``seed`` and ``n_runs`` only, not on the chunk size or the number of worker processes.

Two injections:

``"nonlinear"``
    The listing's truth model (:mod:`gspnav.injection`), with the end-of-flight errors of the
    three curves (inertial, correction only, compensated).
``"linear"``
    ``z = −H p + noise`` exactly the filter's own measurement model (influence functions
    :func:`gspnav.influence.influence_functions`): the reference case in which a correctly
    tuned filter must be consistent.  Only the filter statistics are produced (the
    compensation and the curves need the nonlinear model).

Filter consistency (Bar-Shalom, Li & Kirubarajan 2001, §5.4): with the estimation error
``e_k = x̂_k − x`` and the filter's ``P_k``, NEES ``ε_k = e_kᵀ P_k⁻¹ e_k`` is χ²(30) and NIS
``ν_kᵀ S_k⁻¹ ν_k`` is χ²(6) if the filter's model is right; averaged over ``n`` runs,
``n·ε̄_k`` is χ²(30 n), which gives the two-sided 95 % band of :func:`chi2_band`.  A filter
is consistent only if its prior and noise model match the truth: the listing's ``P0 = I`` on
3σ-normalized states is nine times the variance of its own ``normrnd(0, x/3)`` draws, and
``R = 1e-4·I`` without GNSS noise describes no noise that is there — hence the keyword
``P0_scale`` (1/9 makes the prior match the draws) and the GNSS-noise keywords.
"""

from dataclasses import dataclass
from concurrent.futures import ProcessPoolExecutor
import multiprocessing
import os

import numpy as np
from scipy import stats

from gspnav import checks as _checks
from gspnav import correction as _correction
from gspnav import errors as _errors
from gspnav import kalman as _kalman
from gspnav import scenarios as _scenarios
from gspnav.readonly import freeze as _freeze
from gspnav.readonly import thaw as _thaw

#: The two injections.
INJECTIONS = ("nonlinear", "linear")
#: Percentiles reported in the summaries.
PERCENTILES = (5, 50, 95, 99)
#: Runs simulated together in one batch (memory ≈ 6 MB per run).
CHUNK = 20
#: The prior that matches the draws: σ = 3σ/3 on 3σ-normalized states.
P0_SCALE_MATCHED = 1.0 / 9.0


@dataclass(frozen=True)
class MonteCarloResult:
    """Everything a Monte Carlo run keeps (per run: end values and filter statistics, no curves).

    Attributes
    ----------
    settings : mapping
        The arguments of :func:`run_montecarlo` as validated (read-only; :func:`summary` gives
        a JSON-serializable copy).
    p : ndarray, shape (n, 30)
        Drawn errors, SI.
    end_dr_m, end_dv_mps : ndarray, shape (n, 3) or None
        ``|reference − telemetry|`` at the last sample for the curves
        ``CURVES`` (``None`` for the linear injection).
    x_hat : ndarray, shape (n, 30)
        Final normalized estimates (the ones the compensation uses).
    truth : ndarray, shape (n, 30)
        What the normalized estimate should converge to.
    nees : ndarray, shape (n, M + 1)
        NEES at the prior and after every update.
    nis : ndarray, shape (n, M)
        NIS at every update.
    t_updates_s : ndarray, shape (M,)
        Update times, s.
    sigma : ndarray, shape (M + 1, 30)
        The filter's σ of the normalized state (same for every run).
    """

    settings: object
    p: np.ndarray
    end_dr_m: np.ndarray
    end_dv_mps: np.ndarray
    x_hat: np.ndarray
    truth: np.ndarray
    nees: np.ndarray
    nis: np.ndarray
    t_updates_s: np.ndarray
    sigma: np.ndarray

    @property
    def n_runs(self):
        return self.p.shape[0]

    def reduction_pct(self, quantity="r"):
        """Per-run % reduction of the end-of-flight error against the inertial curve, (n, 3)."""
        end = self._end(quantity)
        return 100.0 * (1.0 - end / end[:, :1])

    def _end(self, quantity):
        if quantity not in ("r", "v"):
            raise ValueError(f"quantity: must be 'r' or 'v', got {quantity!r}")
        end = self.end_dr_m if quantity == "r" else self.end_dv_mps
        if end is None:
            raise ValueError("end-of-flight errors: not computed for the linear injection")
        return end


# ----------------------------------------------------------------------------- draws
def _included(scenario):
    if scenario not in _scenarios.THESIS_SCENARIOS:
        raise ValueError(f"scenario: unknown name {scenario!r}; allowed: {list(_scenarios.THESIS_SCENARIOS)}")
    return _errors.name_mask(_scenarios.THESIS_SCENARIOS[scenario])


def draw(scenario, n_runs, seed, *, preset="listing", n_updates=0, gnss_sigma=None):
    """The random inputs of ``n_runs`` runs: errors (n, 30) and GNSS noise (n, M + 1, 6).

    Errors first, then noise, from ``numpy.random.default_rng(seed)``; parameters outside the
    scenario are zero.
    """
    n = _checks.integer(n_runs, "n_runs", 1, 10**6)
    rng = np.random.default_rng(_checks.integer(seed, "seed", 0, 2**63 - 1))
    p = _errors.sample(_errors.preset(preset), rng, size=n) * _included(scenario)
    sig = np.zeros(6) if gnss_sigma is None else np.asarray(gnss_sigma, float)
    noise = rng.standard_normal((n, n_updates + 1, 6)) * sig
    return p, noise


# ----------------------------------------------------------------------------- statistics
def chi2_band(dof, n_runs, prob=0.95):
    """Two-sided ``prob`` band of the average of ``n_runs`` χ²(``dof``) variables.

    Returns
    -------
    lo, hi : float
        ``χ²⁻¹((1 ∓ prob)/2; dof·n_runs) / n_runs``.
    """
    a = (1.0 - prob) / 2.0
    k = dof * n_runs
    return float(stats.chi2.ppf(a, k) / n_runs), float(stats.chi2.ppf(1.0 - a, k) / n_runs)


def wilson_interval(k, n, confidence=0.95):
    """Wilson score interval of a proportion: ``k`` successes in ``n`` runs.

    Parameters
    ----------
    k : int
        Successes, ``0 <= k <= n``.
    n : int
        Runs, ``n >= 1``.
    confidence : float
        Confidence level, ``0 < confidence < 1``.

    Returns
    -------
    lo, hi : float
        The interval of ``scipy.stats.binomtest(k, n).proportion_ci(confidence, "wilson")``,
        as fractions (not per cent).

    Raises
    ------
    ValueError
        ``n`` not an integer >= 1, ``k`` not an integer in [0, n], or ``confidence`` not in (0, 1).
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n: must be an integer >= 1, got {n!r}")
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not 0 <= k <= n:
        raise ValueError(f"k: must be an integer in [0, n] = [0, {n}], got {k!r}")
    if not (isinstance(confidence, (int, float)) and 0.0 < confidence < 1.0):
        raise ValueError(f"confidence: must be in (0, 1), got {confidence!r}")
    ci = stats.binomtest(int(k), int(n)).proportion_ci(confidence_level=float(confidence), method="wilson")
    return float(ci.low), float(ci.high)


def proportion_text(k, n, confidence=0.95):
    """``"12.7 % [10.8, 14.9]"``: a proportion in per cent with its Wilson interval (:func:`wilson_interval`)."""
    lo, hi = wilson_interval(k, n, confidence)
    return f"{100 * k / n:.1f} % [{100 * lo:.1f}, {100 * hi:.1f}]"


def worse_than_correction(result):
    """Runs whose compensated end-of-flight ‖δr‖ is larger than with the correction alone.

    Parameters
    ----------
    result : MonteCarloResult
        With end-of-flight errors (nonlinear or linear injection).

    Returns
    -------
    k, n : int
        Those runs and all runs.
    """
    red = result.reduction_pct("r")
    return int(np.sum(red[:, 2] < red[:, 1])), int(red.shape[0])


def nees(x_hat, truth, P):
    """NEES ``(x̂ − x)ᵀ P⁻¹ (x̂ − x)``.

    Parameters
    ----------
    x_hat, truth : ndarray, shape (n, K, d)
    P : ndarray, shape (K, d, d)
        Positive definite; its symmetric part is used (a Cholesky factorization, no inverse),
        so a slightly asymmetric ``P − KHP`` is not read from one triangle only.

    Returns
    -------
    ndarray, shape (n, K)
    """
    P = np.asarray(P, float)
    L = np.linalg.cholesky(0.5 * (P + np.swapaxes(P, -1, -2)))       # both triangles count
    e = np.moveaxis(x_hat - truth, 0, -1)                              # (K, d, n)
    w = np.linalg.solve(L, e)                                          # L⁻¹ e
    return np.einsum("kdn,kdn->nk", w, w)


def consistency(result, prob=0.95):
    """Average NEES and NIS over the runs against their χ² bands.

    Returns
    -------
    dict
        ``anees`` (M+1,), ``anis`` (M,), their bands, the fraction of updates whose average
        lies inside its band, and the time-averaged NIS per run with its band.
    """
    n, M = result.nis.shape
    anees, anis = result.nees.mean(axis=0), result.nis.mean(axis=0)
    d = result.truth.shape[1]
    nees_band, nis_band = chi2_band(d, n, prob), chi2_band(6, n, prob)
    inside = lambda a, b: float(np.mean((a >= b[0]) & (a <= b[1])))  # noqa: E731
    nis_run = result.nis.mean(axis=1)
    run_band = chi2_band(6, M, prob)
    return dict(anees=anees, anis=anis, nees_band=nees_band, nis_band=nis_band,
                nees_inside=inside(anees[1:], nees_band), nis_inside=inside(anis, nis_band),
                nis_per_run=nis_run, nis_per_run_band=run_band,
                nis_per_run_inside=inside(nis_run, run_band), prob=prob)


def model_match(result):
    """Does the filter's model match the simulation, so that NEES ~ χ²(30) and NIS ~ χ²(6)?

    The χ² bands of :func:`consistency` are the test of a filter whose prior and noise model
    are those of the simulation.  This lists what differs in a run's settings: errors drawn
    for only some of the 30 states (the others are exactly zero while ``P0`` gives them
    variance), a prior that is not the draws' covariance (``P0_scale`` ≠
    :data:`P0_SCALE_MATCHED`), an ``R`` that is not the simulated GNSS noise.  The nonlinear
    injection is reported as a note: there the filter's linear model is an approximation.

    Returns
    -------
    dict
        ``matched`` (bool), ``mismatches`` (list of str), ``notes`` (list of str).
    """
    s = result.settings
    mismatches, notes = [], []
    k = int(np.sum(_included(s["scenario"])))
    if k < len(_errors.PARAMETER_NAMES):
        mismatches.append(f"errors drawn for {k} of {len(_errors.PARAMETER_NAMES)} states, the others are 0")
    if not np.isclose(s["P0_scale"], P0_SCALE_MATCHED, rtol=1e-9):
        mismatches.append(f"P0 is {s['P0_scale'] / P0_SCALE_MATCHED:.3g}× the covariance of the draws")
    if s["gnss_sigma_r_m"] == 0.0 and s["gnss_sigma_v_mps"] == 0.0:
        mismatches.append("R describes GNSS noise that is not simulated")
    elif not np.isclose(s["R_scale"], 1.0, rtol=1e-9):
        mismatches.append(f"R is {s['R_scale']:.3g}× the simulated noise covariance")
    if s["injection"] == "nonlinear":
        notes.append("nonlinear injection: the filter's model is its linearization")
    return dict(matched=not mismatches, mismatches=mismatches, notes=notes)


def summary(result, prob=0.95):
    """JSON-ready summary: percentiles of the end errors and reductions, consistency figures.

    The consistency figures are a test of the filter only where ``consistency.model_matched``
    is true (:func:`model_match`); otherwise ``consistency.mismatches`` says why not.
    """
    out = dict(settings=_thaw(result.settings), n_runs=result.n_runs)
    q = list(PERCENTILES)
    if result.end_dr_m is not None:
        for key, arr in (("end_dr_m", result.end_dr_m), ("end_dv_mps", result.end_dv_mps),
                         ("reduction_r_pct", result.reduction_pct("r")),
                         ("reduction_v_pct", result.reduction_pct("v"))):
            pct = np.percentile(arr, q, axis=0)
            out[key] = {curve: {f"p{k}": float(pct[i, c]) for i, k in enumerate(q)}
                        | {"mean": float(arr[:, c].mean())}
                        for c, curve in enumerate(_correction.CURVES)}
    c = consistency(result, prob)
    m = model_match(result)
    out["consistency"] = dict(
        model_matched=m["matched"], mismatches=m["mismatches"], notes=m["notes"],
        prob=prob, anees_final=float(c["anees"][-1]), anees_mean=float(c["anees"][1:].mean()),
        nees_band=c["nees_band"], nees_inside_fraction=c["nees_inside"],
        anis_mean=float(c["anis"].mean()), nis_band=c["nis_band"], nis_inside_fraction=c["nis_inside"],
        nis_per_run_band=c["nis_per_run_band"], nis_per_run_inside_fraction=c["nis_per_run_inside"])
    return out


def linearization_residual(source, p, n_max=None):
    """How far the nonlinear injection is from ``H p``: max |Δ| of position (m) and velocity (m/s).

    Parameters
    ----------
    source : gspnav.flight.Flight or gspnav.scenarios.Prepared
    p : ndarray, shape ([B,] 30)
    n_max : int, optional
        Only samples before this one (e.g. the correction); default all.

    Returns
    -------
    dr_m, dv_mps : ndarray, shape ([B])
    """
    from gspnav import injection
    p = np.asarray(p, float)
    flight = _scenarios.flight_of(source)
    H = _scenarios.influence_of(source)[:n_max]
    r, v = injection.simulate_telemetry(flight, p)
    lin = np.einsum("nij,...j->...ni", H, p)
    dr = np.abs(r[..., :H.shape[0], :] - flight.r[:H.shape[0]] - lin[..., :3]).max(axis=(-1, -2))
    dv = np.abs(v[..., :H.shape[0], :] - flight.v[:H.shape[0]] - lin[..., 3:]).max(axis=(-1, -2))
    return dr, dv


# ----------------------------------------------------------------------------- the runs
def _chunk_nonlinear(setup, p, noise):
    run = _scenarios.simulate_batch(setup, p, noise)
    fr = run.filter
    end_dr = np.linalg.norm(run.dr[:, :, -1], axis=-1).T                # (b, 3)
    end_dv = np.linalg.norm(run.dv[:, :, -1], axis=-1).T
    truth = np.broadcast_to(run.truth[:, None], fr.x.shape)
    return end_dr, end_dv, fr.x[:, -1], nees(fr.x, truth, setup.covariance.P), fr.nis


def _chunk_linear(setup, p, noise):
    H = setup.prepared.H_si[setup.idx]                                 # (M, 6, 30) SI
    z = -np.einsum("mij,bj->bmi", H, p) + noise[:, :-1]                # GNSS − on-board, linear
    fr = _kalman.run_filter(z, setup.H, setup.R, np.zeros(30), setup.P0, form=setup.rules.covariance_form,
                    covariance=setup.covariance)
    truth = -setup.rules.h_sign * p / setup.normalizer
    tb = np.broadcast_to(truth[:, None], fr.x.shape)
    return None, None, fr.x[:, -1], nees(fr.x, tb, setup.covariance.P), fr.nis


_CHUNKS = {"nonlinear": _chunk_nonlinear, "linear": _chunk_linear}

#: The set-up a forked worker process received once at its start (only ever set in a worker).
_WORKER = {}


def _worker_init(fn, setup):
    _WORKER.update(fn=fn, setup=setup)


def _worker_chunk(args):
    p, noise = args
    return _WORKER["fn"](_WORKER["setup"], p, noise)


def map_chunks(fn, setup, p, noise, *, chunk=CHUNK, workers=1, progress=False, desc=None):
    """``fn(setup, p_chunk, noise_chunk)`` over chunks of runs: in this process or in forked workers.

    The one parallel mechanism of the package's Monte Carlo runs (also :mod:`gspnav.aiding`).
    Each worker receives ``setup`` once at its start; the results come back in run order, so
    they do not depend on ``chunk`` or ``workers``.

    Parameters
    ----------
    fn : callable
        A module-level function ``fn(setup, p, noise)`` of one chunk.
    setup : object
        What every chunk shares.
    p : ndarray, shape (B, ...)
    noise : ndarray, shape (B, ...)
        Per-run inputs, split along the first axis.
    chunk, workers : int
        Runs per chunk, processes (``fork``; 1 runs in this process).
    progress : bool
        Show a tqdm progress bar (on stderr), labelled ``desc``.

    Returns
    -------
    list
        ``fn``'s results, one per chunk, in order.
    """
    chunk = _checks.integer(chunk, "chunk", 1, 10**4)
    workers = _checks.integer(workers, "workers", 1, 64)
    jobs = [(p[i:i + chunk], noise[i:i + chunk]) for i in range(0, p.shape[0], chunk)]
    from tqdm.auto import tqdm
    bar = tqdm(total=p.shape[0], disable=not progress, desc=desc, unit="run")
    try:
        if workers == 1:
            results = []
            for p_chunk, noise_chunk in jobs:
                results.append(fn(setup, p_chunk, noise_chunk))
                bar.update(p_chunk.shape[0])
        else:
            ctx = multiprocessing.get_context("fork")
            with ProcessPoolExecutor(workers, mp_context=ctx, initializer=_worker_init,
                                     initargs=(fn, setup)) as ex:
                results = []
                for job, res in zip(jobs, ex.map(_worker_chunk, jobs)):
                    results.append(res)
                    bar.update(job[0].shape[0])
    finally:
        bar.close()
    return results


def run_montecarlo(source, scenario, variant="consistent", n_runs=1000, seed=0, *, injection="nonlinear",
                   preset="listing", t_correction=_correction.T_CORRECTION_S, gnss_sigma_r_m=0.0,
                   gnss_sigma_v_mps=0.0, R_scale=1.0, P0_scale=1.0, update_every=_scenarios.UPDATE_EVERY,
                   chunk=CHUNK, workers=1, progress=False):
    """Run ``n_runs`` seeded experiments of one scenario and variant.

    Parameters
    ----------
    source : gspnav.flight.Flight or gspnav.scenarios.Prepared
        The flight, or its prepared data (:func:`gspnav.scenarios.prepare`; reused when its
        settings are those asked for).
    scenario : str
        A :data:`gspnav.scenarios.THESIS_SCENARIOS` name: its parameters are drawn, the
        others are zero.
    variant : {"listing", "consistent"}
    n_runs : int
        Number of runs, 1 … 10⁶.
    seed : int
        Seed of the one generator every draw comes from.
    injection : {"nonlinear", "linear"}
        See the module docstring.
    preset : {"listing", "table"}
        The 3σ preset drawn from.
    t_correction, gnss_sigma_r_m, gnss_sigma_v_mps, R_scale, P0_scale, update_every
        As in :func:`gspnav.scenarios.run_scenario`; ``P0_scale =``
        :data:`P0_SCALE_MATCHED` makes the prior match the draws.
    chunk : int
        Runs simulated together (memory ≈ 6 MB per run).
    workers : int
        Processes (``fork``); 1 runs in this process.
    progress : bool
        Show a tqdm progress bar (on stderr).

    Returns
    -------
    MonteCarloResult
    """
    _checks.option(injection, "injection", INJECTIONS)
    chunk = _checks.integer(chunk, "chunk", 1, 10**4)
    workers = _checks.integer(workers, "workers", 1, 64)
    setup = _scenarios.filter_setup(source, variant, t_correction, update_every=update_every,
                                    R_scale=R_scale, P0_scale=P0_scale, preset=preset,
                                    gnss_sigma_r_m=gnss_sigma_r_m, gnss_sigma_v_mps=gnss_sigma_v_mps)
    p, noise = draw(scenario, n_runs, seed, preset=preset, n_updates=len(setup.idx), gnss_sigma=setup.gnss_sigma)
    flight = setup.flight
    results = map_chunks(_CHUNKS[injection], setup, p, noise, chunk=chunk, workers=workers, progress=progress,
                         desc=f"{scenario}/{setup.rules.name}/{injection}")
    cat = lambda i: None if results[0][i] is None else np.concatenate([r[i] for r in results])  # noqa: E731
    chosen = setup.prepared.settings
    settings = dict(scenario=scenario, variant=setup.rules.name, n_runs=int(p.shape[0]), seed=int(seed),
                    injection=injection, preset=chosen["preset"], t_correction_s=setup.t_correction,
                    **{k: chosen[k] for k in ("gnss_sigma_r_m", "gnss_sigma_v_mps", "R_scale", "P0_scale",
                                              "update_every")})
    sigma = np.sqrt(np.maximum(np.diagonal(setup.covariance.P, axis1=-2, axis2=-1), 0.0))
    truth = -setup.rules.h_sign * p / setup.normalizer
    return MonteCarloResult(settings=_freeze(settings), p=_freeze(p), end_dr_m=_freeze(cat(0)),
                            end_dv_mps=_freeze(cat(1)), x_hat=_freeze(cat(2)), truth=_freeze(truth),
                            nees=_freeze(cat(3)), nis=_freeze(cat(4)), t_updates_s=_freeze(flight.t[setup.idx]),
                            sigma=_freeze(sigma))


def default_workers():
    """Worker processes for the command line: the machine's CPUs (at most 8)."""
    return max(1, min(8, os.cpu_count() or 1))


# ----------------------------------------------------------------------------- tables and files
def summary_markdown(results):
    """Markdown table of the end-of-flight position errors and reductions, one row per result.

    ``results``: label → :class:`MonteCarloResult` (nonlinear injection).
    """
    rows = []
    for label, res in results.items():
        end, red = res.end_dr_m, res.reduction_pct("r")
        med = np.median(end, axis=0)
        p95 = np.percentile(end, 95, axis=0)
        rows.append([label, res.n_runs, f"{med[0]:.1f} / {p95[0]:.1f}", f"{med[1]:.1f} / {p95[1]:.1f}",
                     f"{med[2]:.2f} / {p95[2]:.2f}", f"{np.median(red[:, 1]):.1f}",
                     f"{np.median(red[:, 2]):.2f}", f"{np.percentile(red[:, 2], 5):.1f}",
                     proportion_text(*worse_than_correction(res))])
    return _errors.markdown_table(
        ["scenario / variant", "runs", "inertial ‖δr‖, m: median / 95 %", "correction only",
         "compensated", "reduction, correction only, % (median)", "reduction, compensated, % (median)",
         "compensated, 5th percentile, %",
         "runs where compensation is worse than correction only, % [95 % Wilson interval]"], rows)


def consistency_markdown(results, prob=0.95):
    """Markdown table of average NEES and NIS against their χ² bands, one row per result."""
    rows = []
    for label, res in results.items():
        c = consistency(res, prob)
        m = model_match(res)
        rows.append([label, res.n_runs, f"{c['anees'][-1]:.2f}",
                     f"[{c['nees_band'][0]:.2f}, {c['nees_band'][1]:.2f}]", f"{c['nees_inside']:.0%}",
                     f"{c['anis'].mean():.3g}", f"[{c['nis_band'][0]:.2f}, {c['nis_band'][1]:.2f}]",
                     f"{c['nis_inside']:.0%}", "yes" if m["matched"] else "no: " + "; ".join(m["mismatches"])])
    return _errors.markdown_table(
        ["set-up", "runs", "average NEES at the correction", "95 % band", "updates inside",
         "average NIS (mean over updates)", "95 % band", "updates inside", "filter model = simulation"], rows)


def results_csv(result):
    """Per-run CSV text: drawn errors (SI), end-of-flight errors, reductions, NIS, NEES."""
    head = ["run"] + [f"{n}_si" for n in _errors.PARAMETER_NAMES]
    cols = [np.arange(result.n_runs)[:, None], result.p]
    if result.end_dr_m is not None:
        head += [f"end_dr_{c}_m" for c in _correction.CURVES] + [f"end_dv_{c}_mps" for c in _correction.CURVES]
        head += [f"reduction_r_{c}_pct" for c in _correction.CURVES[1:]]
        cols += [result.end_dr_m, result.end_dv_mps, result.reduction_pct("r")[:, 1:]]
    head += ["nis_mean", "nees_final"]
    cols += [result.nis.mean(axis=1)[:, None], result.nees[:, -1:]]
    data = np.concatenate([np.asarray(c, float) for c in cols], axis=1)
    lines = [",".join(head)]
    for row in data:
        lines.append(",".join([str(int(row[0]))] + [f"{x:.10g}" for x in row[1:]]))
    return "\n".join(lines) + "\n"


def result_stem(result):
    """The default file stem of a result's output set (:func:`write_results`).

    ``montecarlo_<scenario>_<variant>_<injection>_n<runs>_seed<seed>_<hash>``: ``<hash>`` is the
    first 8 hex digits of the sha256 of the canonical JSON of ``result.settings`` — every setting
    that changes the results (also ``t_correction_s``, the GNSS noise, ``P0_scale`` …), so that two
    runs that differ in any of them never write the same names.
    """
    from gspnav.io import settings_hash
    s = result.settings
    return (f"montecarlo_{s['scenario']}_{s['variant']}_{s['injection']}_n{s['n_runs']}_seed{s['seed']}_"
            f"{settings_hash(_thaw(s))}")


def write_results(result, out_dir, stem=None, *, figures=None, manifest=True):
    """Write a result's output set atomically, its manifest last.

    Files, in this order: ``<stem>.csv`` (:func:`results_csv`, one row per run), ``<stem>.json``
    (:func:`summary`), ``<stem>_<name>.png`` for each of ``figures``, and
    ``<stem>.manifest.json`` (:func:`gspnav.io.write_manifest`: the settings, the versions, the
    sha256 of each file).  A set without its manifest is incomplete: an existing manifest of the
    same stem is removed before anything is written, and the new one is written only after the
    last file.

    Parameters
    ----------
    result : MonteCarloResult
    out_dir : str or os.PathLike
        Created if missing.
    stem : str, optional
        Default: :func:`result_stem` (encodes every setting that changes the results).
    figures : dict of str to bytes, optional
        ``name -> PNG bytes`` written as ``<stem>_<name>.png``.
    manifest : bool
        Write the manifest (default ``True``).

    Returns
    -------
    list of pathlib.Path
        The files written, in order (the manifest last).
    """
    import json
    from pathlib import Path
    from gspnav import io
    stem = stem or result_stem(result)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    manifest_path = out / f"{stem}.manifest.json"
    manifest_path.unlink(missing_ok=True)           # the set is incomplete from here until the end
    paths = [out / f"{stem}.csv", out / f"{stem}.json"]
    io.atomic_write_text(paths[0], results_csv(result))
    io.atomic_write_text(paths[1], json.dumps(summary(result), indent=2, sort_keys=True) + "\n")
    for name, png in (figures or {}).items():
        paths.append(out / f"{stem}_{name}.png")
        io.atomic_write_bytes(paths[-1], png)
    if manifest:
        paths.append(io.write_manifest(manifest_path, "montecarlo", _thaw(result.settings), paths))
    return paths
