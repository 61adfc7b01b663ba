"""The repeated-aiding chapter's figures and the frames of its kernel-free sliders
(:mod:`gspnav.experiments.aiding`)."""


import numpy as np

from gspnav.base import checks as _checks
from gspnav.display.plots.common import subplots
from gspnav.display.tables import AIDING_FILTER_LABELS
from gspnav.experiments.aiding.experiments import period_label, schedule_for
from gspnav.experiments.aiding.model import run_aiding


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
        :func:`~gspnav.experiments.aiding.experiments.period_outage_grid`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt
    periods = list(dict.fromkeys(k[0] for k in grid))
    outages = list(dict.fromkeys(k[1] for k in grid))
    fig, ax = subplots(figsize=(8.0, 4.0), layout="constrained")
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
    fig, axes = subplots(2 if velocity else 1, 1, figsize=(8.0, 6.0 if velocity else 3.4), sharex=True,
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
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower center", ncol=3, fontsize=9,
               frameon=False)      # under the panels: the curves fill every corner of the axes
    plt.close(fig)                 # returned, not shown twice by the inline backend
    return fig


def nees_figure(runs, prob=0.95):
    """Average NEES over the runs against time for each filter choice, with the χ² band.

    Parameters
    ----------
    runs : mapping
        :func:`~gspnav.experiments.aiding.experiments.consistency_runs`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt
    fig, ax = subplots(figsize=(8.0, 4.0), layout="constrained")
    for kind, mc in runs.items():
        ax.semilogy(mc.t_updates_s, mc.anees()[1:], lw=1.2, label=AIDING_FILTER_LABELS[kind])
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
