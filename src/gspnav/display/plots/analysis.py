"""Figures of the analyses: observability, Monte Carlo and the errata."""


import numpy as np

from gspnav.display.plots.common import FIGSIZE, PALETTE, _finish, _finish_titled, legend_below, subplots
from gspnav.display.plots.experiments import _CURVE_STYLE, SCENARIO_WORDS
from gspnav.estimation.correction import CURVES
from gspnav.model.errors import PARAMETER_LATEX


# --- chapter "Errata" --------------------------------------------------------------------------
def plot_errata_gradient(t_s, off_xy, scale, max_dev, t_mark_s=None):
    """The exact J2 gravity gradient along the flight against the thesis's constant G0.

    Parameters
    ----------
    t_s : array_like, shape (M,)
        Times, s.
    off_xy : array_like, shape (M,)
        G[x, y]/λ (the term (2.3.3) sets to zero), dimensionless.
    scale : array_like, shape (M,)
        (GM/r³)/λ (the factor (R/r)³ that (2.3.3) sets to one), dimensionless.
    max_dev : array_like, shape (M,)
        max |G/λ − diag(−1, 2, −1)|, dimensionless.
    t_mark_s : float, optional
        A time to mark (the correction instant).
    """
    fig, ax = subplots(figsize=FIGSIZE)
    ax.plot(t_s, off_xy, label="G[x,y] / λ  (G0: 0)")
    ax.plot(t_s, np.asarray(scale) - 1.0, label="(GM/r³)/λ − 1  (G0: 0)")
    ax.plot(t_s, max_dev, "k--", lw=1.0, label="max |G/λ − diag(−1, 2, −1)|")
    if t_mark_s is not None:
        ax.axvline(t_mark_s, color="0.4", lw=0.8, ls=":")
    ax.set_xlabel("time from lift-off, s")
    ax.set_ylabel("departure from G0, units of λ")
    ax.set_title("Exact gravity gradient along the flight against the constant G0 (λ = 1.54e-6 1/s²)", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _finish(fig)


def plot_errata_estimates(t_updates_s, histories, names, title=None):
    """Normalized estimates against time for several filter set-ups (one panel per parameter).

    Parameters
    ----------
    t_updates_s : array_like, shape (M,)
        Update times, s (the prior, row 0 of each history, is drawn at t = 0).
    histories : dict of str to array_like, shape (M+1, k)
        Label -> normalized estimates of the k parameters.
    names : sequence of str, length k
        Parameter names (panel titles).
    title : str, optional
        Figure title in words.
    """
    t = np.concatenate([[0.0], np.asarray(t_updates_s, dtype=float)])
    k = len(names)
    fig, axes = subplots(1, k, figsize=(min(3.0 * k, 9.0), 3.4), sharey=True)
    axes = np.atleast_1d(axes)
    for lab, X in histories.items():
        X = np.asarray(X)
        for i in range(k):
            axes[i].plot(t, X[:, i], lw=1.0, label=lab)
    for i, ax in enumerate(axes):
        ax.set_title(f"${PARAMETER_LATEX[names[i]]}$" if names[i] in PARAMETER_LATEX else names[i], fontsize=10)
        ax.set_xlabel("t, s")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("normalized estimate")
    bottom_in = legend_below(fig, axes[-1], ncol=2)
    if title:
        fig.suptitle(title, fontsize=10)
        return _finish_titled(fig, bottom_in=bottom_in)
    return _finish(fig, bottom_in=bottom_in)

# --- chapter "Observability" -------------------------------------------------------------------
def plot_information_spectrum(t_s, eigenvalues, t_mark_s=None):
    """Eigenvalues of the information matrix against time (log scale, one line per rank).

    Parameters
    ----------
    t_s : array_like, shape (K,)
        Times, s.
    eigenvalues : array_like, shape (K, n)
        Eigenvalues of ``Y`` (normalized state), descending, as squared singular values of the
        square-root information factor (:func:`gspnav.experiments.observability.information_factor`).
    t_mark_s : float, optional
        A time to mark (the correction).
    """
    t = np.asarray(t_s, float)
    w = np.asarray(eigenvalues, float)
    fig, ax = subplots(figsize=FIGSIZE)
    n = w.shape[1]
    # a singular value of the factor below n·ε·σ_max is indistinguishable from zero: λ < (n·ε)²·λ_max
    floor = (n * np.finfo(float).eps) ** 2 * w.max(axis=1, keepdims=True)
    for i in range(n):
        y = np.where(w[:, i] > floor[:, 0], w[:, i], np.nan)
        ax.semilogy(t, y, color=PALETTE[0], ls="-", lw=0.9)   # sorted at every time: they never cross
    ax.semilogy(t, floor[:, 0], color="0.3", lw=0.8, ls="--")
    ax.text(t[-1], floor[-1, 0], f"accuracy limit ({n}·ε)²·λ_max (below: zero) ", va="top", ha="right",
            fontsize=7)
    ax.axhline(1.0, color="k", lw=0.8, ls=":")
    ax.text(t[-1], 1.0, " prior information (P0 = I)", va="bottom", ha="right", fontsize=7)
    if t_mark_s is not None:
        ax.axvline(t_mark_s, color="0.3", lw=0.8, ls="--")
    ax.set_xlabel("time from lift-off, s")
    ax.set_ylabel("eigenvalue of Y (dimensionless)")
    ax.set_title(f"{n} eigenvalues of the information matrix, one line per rank, descending",
                 fontsize=9)
    ax.grid(alpha=0.3, which="both")
    return _finish(fig)


#: Top of the degree-of-observability panels' y-axis: the ratios end at 1, the band above holds
#: the legend.
RATIO_TOP = 1.32


def plot_observability_degree(t_s, ratio, groups, names, latex=None):
    """Posterior σ / prior σ against time, one panel per error group.

    Parameters
    ----------
    t_s : array_like, shape (K,)
    ratio : array_like, shape (K, n)
    groups : mapping
        Group key → dict with ``title`` and ``names``.
    names : sequence of str, length n
    latex : mapping, optional
        Parameter name → label.
    """
    t = np.asarray(t_s, float)
    ratio = np.asarray(ratio, float)
    idx = {nm: i for i, nm in enumerate(names)}
    keys = list(groups)
    ncols = 3
    nrows = -(-len(keys) // ncols)
    fig, axes = subplots(nrows, ncols, figsize=(9.0, 2.3 * nrows), sharex=True, sharey=True)
    for ax, key in zip(axes.flat, keys):
        for nm in groups[key]["names"]:
            lab = f"${latex[nm]}$" if latex and nm in latex else nm
            ax.plot(t, ratio[:, idx[nm]], lw=1.1, label=lab)
        ax.set_title(groups[key]["title"], fontsize=8)
        # a ratio is at most 1 (a posterior σ never exceeds its prior): the legend, one row
        # above 1, never covers a curve (in "lower left" it covered the early drop of some)
        ax.set_ylim(-0.03, RATIO_TOP)
        ax.set_yticks([0.0, 0.25, 0.5, 0.75, 1.0])
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7.5, loc="upper center", ncol=len(groups[key]["names"]), frameon=False,
                  borderaxespad=0.1, columnspacing=1.2, handlelength=1.5)
    for ax in axes.flat[len(keys):]:
        ax.set_visible(False)
    for ax in axes.flat[len(keys) - ncols:len(keys)]:
        ax.set_xlabel("t, s")
        ax.xaxis.set_tick_params(labelbottom=True)
    for ax in axes[:, 0]:
        ax.set_ylabel(r"$\sigma_i / \sigma_{0,i}$")
    fig.suptitle("Degree of observability: posterior σ over prior σ of each parameter", fontsize=10)
    return _finish_titled(fig)


def plot_column_similarity(C, names, groups_of=None):
    """|cosine| between the whitened measurement columns of the parameters (heat map).

    Parameters
    ----------
    C : array_like, shape (n, n)
        Cosines (NaN, drawn blank, for a column that is identically zero).
    names : sequence of str
    groups_of : sequence of str, optional
        Group key per parameter; group boundaries are drawn.
    """
    C = np.abs(np.asarray(C, float))
    n = len(names)
    labels = [f"${PARAMETER_LATEX[nm]}$" if nm in PARAMETER_LATEX else nm for nm in names]
    fig, ax = subplots(figsize=(8.0, 7.0))
    im = ax.imshow(np.ma.masked_invalid(C), vmin=0, vmax=1, cmap="magma_r")
    ax.set_xticks(range(n), labels, rotation=90, fontsize=8)
    ax.set_yticks(range(n), labels, fontsize=8)
    if groups_of is not None:
        for i in range(1, n):
            if groups_of[i] != groups_of[i - 1]:
                ax.axhline(i - 0.5, color="0.6", lw=0.5)
                ax.axvline(i - 0.5, color="0.6", lw=0.5)
    fig.colorbar(im, ax=ax, shrink=0.8, label="abs cos of the two columns (dimensionless)")
    ax.set_title("How alike the parameters look in GNSS − on-board up to the correction", fontsize=10)
    return _finish(fig)


# --- chapter "Monte Carlo" ---------------------------------------------------------------------
def plot_end_error_histograms(results, quantity="r"):
    """Histograms of the end-of-flight error of the three curves, one panel per result.

    Parameters
    ----------
    results : dict of str to gspnav.experiments.montecarlo.MonteCarloResult
        Label → result (nonlinear injection).
    quantity : {"r", "v"}
    """
    k = len(results)
    ncols = min(k, 2)
    nrows = -(-k // ncols)
    fig, axes = subplots(nrows, ncols, figsize=(8.0, 2.8 * nrows), sharey=True, squeeze=False)   # 800 px at 100 dpi
    axes = axes.ravel()
    for ax in axes[k:]:
        ax.set_visible(False)
    axes = axes[:k]
    unit = "m" if quantity == "r" else "m/s"
    for ax, (label, res) in zip(axes, results.items()):
        end = res.end_dr_m if quantity == "r" else res.end_dv_mps
        pos = end[end > 0]
        bins = np.geomspace(max(pos.min(), 1e-4), pos.max(), 40)
        for c, curve in enumerate(CURVES):
            st = _CURVE_STYLE[curve]
            ax.hist(end[:, c], bins=bins, histtype="step", color=st["color"], lw=1.2, label=st["label"])
        ax.set_xscale("log")
        sc, _, var = label.partition(" / ")
        ax.set_title(f"{SCENARIO_WORDS.get(sc, sc)}, {var} variant" if var else label, fontsize=9)
        ax.set_xlabel(f"end-of-flight ‖δ{quantity}‖, {unit}")
        ax.grid(alpha=0.3)
    for ax in axes[::ncols]:
        ax.set_ylabel(f"runs (of {next(iter(results.values())).n_runs})")
    axes[0].legend(fontsize=7)
    return _finish(fig)


def plot_reduction_histograms(results):
    """Histograms of the per-run end-of-flight position error left by the compensation, % of the inertial one.

    ``100 − reduction`` on a log axis: 1 % is a 99 % reduction; above 100 % the compensated
    flight ends worse than the uncorrected one.
    """
    fig, ax = subplots(figsize=(8.0, 4.4))
    left = {label: 100.0 - res.reduction_pct("r")[:, 2] for label, res in results.items()}
    allv = np.concatenate(list(left.values()))
    bins = np.geomspace(max(allv[allv > 0].min(), 1e-4), allv.max() * 1.01, 60)
    for label, x in left.items():
        sc, _, var = label.partition(" / ")
        words = f"{SCENARIO_WORDS.get(sc, sc)}, {var}" if var else label
        ax.hist(x, bins=bins, histtype="step", lw=1.2, label=f"{words} (median {np.median(x):.2g} %)")
    ax.set_xscale("log")
    ax.set_xlabel("end-of-flight ‖δr‖ left by the compensation, % of the inertial ‖δr‖")
    ax.set_ylabel("runs")
    ax.set_title("Position error left by the compensation, per run", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    return _finish(fig)


def plot_consistency(t_updates_s, series, band, ylabel, title):
    """Average NEES or NIS over the runs against time, with the two-sided χ² band.

    Top: every series, log scale.  Bottom: the series that come near the band, on a linear
    scale around it.

    Parameters
    ----------
    t_updates_s : array_like, shape (M,)
    series : dict of str to array_like, shape (M,)
        Label → average over the runs at each update.
    band : tuple of float
        (low, high) of the average under a consistent filter.
    """
    t = np.asarray(t_updates_s, float)
    fig, axes = subplots(2, 1, figsize=(8.0, 6.4), sharex=True)
    lo, hi = band
    width = hi - lo
    for ax in axes:
        ax.axhspan(lo, hi, color=PALETTE[2], alpha=0.2, label=f"95 % band [{lo:.2f}, {hi:.2f}]")
    for i, (label, y) in enumerate(series.items()):
        y = np.asarray(y, float)
        axes[0].semilogy(t, y, lw=1.0, color=PALETTE[i % len(PALETTE)], label=label)
        if lo / 2 < np.median(y) < 2 * hi:
            axes[1].plot(t, y, lw=1.0, color=PALETTE[i % len(PALETTE)], label=label)
    axes[1].set_ylim(lo - 3 * width, hi + 3 * width)
    axes[0].set_title(title, fontsize=9)
    axes[1].set_title("the series near the band, linear scale", fontsize=9)
    for ax in axes:
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3, which="both")
    axes[1].set_xlabel("time from lift-off, s")
    axes[0].legend(fontsize=7)
    return _finish(fig)
