"""Figures and tables of the chapter on Kalman estimation (``notebooks/kalman_estimation.ipynb``)."""

import numpy as np

from gspnav import correction, errors, plots, scenarios
from gspnav.figures._base import _run, _source, entry, slider_entries


def kalman_estimation_attitude_estimates(flight=None, *, result=None):
    """Normalized estimates of the attitude errors with ±√P bands.

    Parameters
    ----------
    flight : gspnav.flight.Flight, optional
    result : gspnav.scenarios.ScenarioResult, optional
        The run of scenario ``attitude``, variant ``listing`` (default: run here).

    Returns
    -------
    matplotlib.figure.Figure
    """
    return plots.estimates_figure(_run(flight, result, "attitude", "listing"), names=["alpha0", "beta0", "gamma0"])


def kalman_estimation_attitude_gains(flight=None, *, result=None):
    """Gains of α₀ on the six measurements; ``result`` as in :func:`kalman_estimation_attitude_estimates`."""
    return plots.gains_figure(_run(flight, result, "attitude", "listing"), "alpha0")


def kalman_estimation_misalignment_estimates(flight=None, *, result=None):
    """Normalized misalignment estimates; ``result``: scenario ``attitude+misalignment``, variant ``listing``."""
    return plots.estimates_figure(_run(flight, result, "attitude+misalignment", "listing"),
                                  names=["delta1", "delta2", "delta3"])


def kalman_estimation_misalignment_gains(flight=None, *, result=None):
    """Gains of δ₂; ``result`` as in :func:`kalman_estimation_misalignment_estimates`."""
    return plots.gains_figure(_run(flight, result, "attitude+misalignment", "listing"), "delta2")


def kalman_estimation_all_estimates(flight=None, *, result=None):
    """The 30 normalized estimates; ``result``: scenario ``all``, variant ``consistent``."""
    return plots.estimates_figure(_run(flight, result, "all", "consistent"))


def kalman_estimation_estimates_table(flight=None, *, result=None):
    """The chapter's table of the estimates at the correction (scenario ``all``, ``consistent``).

    Returns
    -------
    str
        Plain text.
    """
    res = _run(flight, result, "all", "consistent")
    lines = [f"{'parameter':12s} {'estimate':>9s} {'truth':>7s} {'sqrt(P)':>8s} {'sqrt(P0)/sqrt(P)':>17s}"]
    for i, n in enumerate(errors.PARAMETER_NAMES):
        s = res.sigma_history[-1, i]
        lines.append(f"{n:12s} {res.estimate[i]:9.3f} {res.truth[i]:7.3f} {s:8.4f} {1 / s:17.1f}")
    return "\n".join(lines)


#: GNSS noise levels of the chapter, (σ_r m, σ_v m/s) per axis, and the seed of the noise.
GNSS_NOISE_LEVELS = ((0.0, 0.0), (2.5, 0.1), (5.0, 0.2))
GNSS_SEED = 1


def kalman_estimation_nis(flight=None):
    """Mean NIS and % reduction (correction, compensated) for :data:`GNSS_NOISE_LEVELS`, all errors.

    Returns
    -------
    str
        Plain text.
    """
    src = _source(flight)
    lines = [f"{'GNSS noise':>22s} {'variant':>10s} {'mean NIS':>9s} {'correction':>11s} {'compensated':>12s}"]
    for sr, sv in GNSS_NOISE_LEVELS:
        for v in correction.VARIANTS:
            res = scenarios.run_scenario(src, "all", variant=v, gnss_sigma_r_m=sr, gnss_sigma_v_mps=sv,
                                         gnss_seed=GNSS_SEED)
            rows = {r["curve"]: r for r in res.table}
            lines.append(f"{sr:6.1f} m, {sv:4.2f} m/s {v:>10s} {np.mean(res.nis):9.2f} "
                         f"{rows['correction']['reduction_r_pct']:10.2f}% {rows['compensated']['reduction_r_pct']:11.2f}%")
    return "\n".join(lines)


def kalman_estimation_noisy_estimates(flight=None, *, result=None):
    """Estimates of α₀, γ₀, δ₂, ρ_x, ρ_y, dv0_x under the largest GNSS noise of :data:`GNSS_NOISE_LEVELS`.

    Parameters
    ----------
    flight : gspnav.flight.Flight, optional
    result : gspnav.scenarios.ScenarioResult, optional
        The run of scenario ``all`` (consistent) with that noise and :data:`GNSS_SEED`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    sr, sv = GNSS_NOISE_LEVELS[-1]
    res = _run(flight, result, "all", "consistent", gnss_sigma_r_m=sr, gnss_sigma_v_mps=sv, gnss_seed=GNSS_SEED)
    return plots.estimates_figure(res, names=["alpha0", "gamma0", "delta2", "rho_x", "rho_y", "dv0_x"])


#: The chapter's entries, in the order of the chapter.
ENTRIES = (
    entry('kalman_estimation.attitude_estimates', 'figure', 'estimates of α₀, β₀, γ₀ (listing variant, Figs. 3.13–3.21)',
          kalman_estimation_attitude_estimates),
    entry('kalman_estimation.attitude_gains', 'figure', 'Kalman gains of α₀ (Figs. 3.14, 3.15)',
          kalman_estimation_attitude_gains),
    entry('kalman_estimation.misalignment_estimates', 'figure', 'estimates of δ₁, δ₂, δ₃ (listing variant, Figs. 3.22–3.30)',
          kalman_estimation_misalignment_estimates),
    entry('kalman_estimation.misalignment_gains', 'figure', 'Kalman gains of δ₂',
          kalman_estimation_misalignment_gains),
    entry('kalman_estimation.all_estimates', 'figure', 'estimates of all 30 parameters (consistent variant)',
          kalman_estimation_all_estimates),
    entry('kalman_estimation.estimates_table', 'text', 'estimate, truth, √P and √P₀/√P of the 30 parameters',
          kalman_estimation_estimates_table),
    entry('kalman_estimation.nis', 'text', 'mean NIS and reductions under GNSS noise, both variants',
          kalman_estimation_nis),
    entry('kalman_estimation.noisy_estimates', 'figure', 'six estimates with 5 m / 0.2 m/s GNSS noise',
          kalman_estimation_noisy_estimates),
    *slider_entries("kalman_estimation", "all", "all 30 errors"),
)
