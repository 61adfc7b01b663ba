"""Standard figures of the workbook.

Every function takes results (arrays, dicts, result objects) and returns a
:class:`matplotlib.figure.Figure`; none of them computes navigation quantities.  SI arrays
come in; engineering units (km, km/s, deg, g) appear only on the axes.  Add new figures
below the section of their chapter, with units on every axis.
"""

import matplotlib.pyplot as plt
from types import MappingProxyType

import numpy as np

#: Default size of a single-panel figure, inches.
FIGSIZE = (8.0, 3.6)


# --- helpers -----------------------------------------------------------------------------------
def mark_events(ax, events_s, labels=None, annotate=True, merge_s=15.0):
    """Draw a dashed vertical line at each event time, with labels.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    events_s : dict of str to float
        Event name -> time, s (events at t <= 0 are not drawn).
    labels : dict of str to str, optional
        Display labels (default: the names).
    annotate : bool
        Write the labels (rotated, at the top of the axes).
    merge_s : float
        Events closer than this to the first event of their group share one label, joined by
        ", " (staging events come in clusters).  Keep labels short (a few characters).
    """
    labels = labels or {}
    groups = []
    for name, t in sorted(events_s.items(), key=lambda kv: kv[1]):
        if t <= 0:
            continue
        ax.axvline(t, color="0.55", lw=0.7, ls="--", zorder=0)
        if groups and t - groups[-1][0] < merge_s:
            groups[-1][1].append(labels.get(name, name))
        else:
            groups.append((t, [labels.get(name, name)]))
    if annotate:
        for t, names in groups:
            ax.text(t, 0.97, ", ".join(names) + " ", rotation=90, va="top", ha="right", fontsize=7,
                    color="0.35", transform=ax.get_xaxis_transform(), clip_on=True)


def _finish(fig):
    fig.tight_layout()
    plt.close(fig)   # returned, not shown twice by the inline backend
    return fig


# --- chapter "The reference flight" ------------------------------------------------------------
def plot_flight_profile(t_s, height_m, speed_mps, ground_speed_mps, fpa_deg, ground_fpa_deg,
                        events_s=None, labels=None):
    """Height, speed and flight-path angle against time (three panels).

    Parameters
    ----------
    t_s : array_like, shape (N,)
    height_m : array_like, shape (N,)
        Geodetic height, m.
    speed_mps, ground_speed_mps : array_like, shape (N,)
        Inertial and Earth-relative speed, m/s.
    fpa_deg, ground_fpa_deg : array_like, shape (N,)
        Inertial and Earth-relative flight-path angle, deg.
    events_s, labels : dict, optional
        Events to mark (see :func:`mark_events`).
    """
    fig, axes = plt.subplots(3, 1, figsize=(8.0, 8.0), sharex=True)
    axes[0].plot(t_s, np.asarray(height_m) / 1e3, color="C0")
    axes[0].set_ylabel("height $h$ above ellipsoid, km")
    axes[1].plot(t_s, np.asarray(speed_mps) / 1e3, color="C1", label="inertial")
    axes[1].plot(t_s, np.asarray(ground_speed_mps) / 1e3, color="C2", label="Earth-relative")
    axes[1].set_ylabel("speed $|v|$, km/s")
    axes[1].legend(loc="upper left", fontsize=9)
    axes[2].plot(t_s, fpa_deg, color="C1", label="inertial")
    axes[2].plot(t_s, ground_fpa_deg, color="C2", label="Earth-relative")
    axes[2].set_ylabel("flight-path angle, deg")
    axes[2].set_xlabel("time from lift-off, s")
    axes[2].legend(loc="upper right", fontsize=9)
    for k, ax in enumerate(axes):
        ax.grid(alpha=0.3)
        if events_s:
            mark_events(ax, events_s, labels, annotate=(k == 0))
    return _finish(fig)


def plot_apparent_acceleration(t_s, wdot_mps2, events_s=None, labels=None):
    """Apparent acceleration (specific force) per launch axis against time.

    Parameters
    ----------
    t_s : array_like, shape (N,)
    wdot_mps2 : array_like, shape (N, 3)
        Apparent acceleration in launch-inertial axes, m/s^2.
    events_s, labels : dict, optional
    """
    w = np.asarray(wdot_mps2)
    fig, ax = plt.subplots(figsize=FIGSIZE)
    for i, name in enumerate("xyz"):
        ax.plot(t_s, w[:, i], lw=1.0, label=rf"$\dot W_{name}$")
    ax.set_xlabel("time from lift-off, s")
    ax.set_ylabel(r"apparent acceleration $\dot W$, m/s$^2$")
    ax.grid(alpha=0.3)
    ax.legend(loc="center left", fontsize=9)
    if events_s:
        mark_events(ax, events_s, labels)
    return _finish(fig)


def plot_g_load(t_s, g_load, events_s=None, labels=None, limit=None):
    """Load factor (|specific force| / g0) against time.

    Parameters
    ----------
    t_s, g_load : array_like, shape (N,)
    events_s, labels : dict, optional
    limit : float, optional
        A published limit to draw as a horizontal line, g.
    """
    fig, ax = plt.subplots(figsize=FIGSIZE)
    ax.plot(t_s, g_load, color="C3")
    if limit is not None:
        ax.axhline(limit, color="C3", ls=":", lw=1.0, label=f"limit {limit:g} g")
        ax.legend(loc="upper left", fontsize=8)
    ax.set_xlabel("time from lift-off, s")
    ax.set_ylabel(r"load factor $|\dot W|/g_0$")
    ax.grid(alpha=0.3)
    if events_s:
        mark_events(ax, events_s, labels)
    return _finish(fig)


def plot_integrator_residual(t_s, dr_m, dv_mps, label="", events_s=None, labels=None):
    """Norm of a position and a velocity difference against time (two panels, log scale).

    Parameters
    ----------
    t_s : array_like, shape (N,)
    dr_m, dv_mps : array_like, shape (N, 3)
        Position (m) and velocity (m/s) differences.
    label : str
        What the difference is (used in the title).
    events_s, labels : dict, optional
    """
    dr = np.sqrt(np.sum(np.asarray(dr_m) ** 2, axis=-1))
    dv = np.sqrt(np.sum(np.asarray(dv_mps) ** 2, axis=-1))
    t = np.asarray(t_s)
    pos = t > 0                      # the differences start from zero at lift-off
    fig, axes = plt.subplots(2, 1, figsize=(8.0, 5.0), sharex=True)
    axes[0].semilogy(t[pos], np.maximum(dr[pos], 1e-12), color="C0")
    axes[0].set_ylabel(r"$|\Delta r|$, m")
    axes[1].semilogy(t[pos], np.maximum(dv[pos], 1e-15), color="C1")
    axes[1].set_ylabel(r"$|\Delta v|$, m/s")
    axes[1].set_xlabel("time from lift-off, s")
    if label:
        axes[0].set_title(label, fontsize=10)
    for k, ax in enumerate(axes):
        ax.grid(alpha=0.3, which="both")
        if events_s:
            mark_events(ax, events_s, labels, annotate=(k == 0))
    return _finish(fig)


# --- chapter "Derivation of the influence functions" (gspnav.influence) -----------------------
def plot_influence_columns(t_s, H, columns, names, scale=None, units_label="per SI unit",
                           events_s=None, labels=None):
    """Position and velocity influence functions of selected parameters (one row per parameter).

    Parameters
    ----------
    t_s : array_like, shape (N,)
    H : array_like, shape (N, 6, 30)
        Influence functions (rows r_x, r_y, r_z, v_x, v_y, v_z), SI per SI unit.
    columns : sequence of int
        Columns (parameters) to draw.
    names : sequence of str, length 30
        Parameter names (for the titles).
    scale : array_like, shape (30,), optional
        Multiplier per column (e.g. the 3σ values, giving m and m/s per 3σ).
    units_label : str
        What one unit of the drawn columns is (in the axis labels).
    events_s, labels : dict, optional
    """
    H = np.asarray(H)
    sc = np.ones(H.shape[-1]) if scale is None else np.asarray(scale, dtype=float)
    fig, axes = plt.subplots(len(columns), 2, figsize=(9.0, 2.3 * len(columns)), sharex=True, squeeze=False)
    for row, j in enumerate(columns):
        for k, a in enumerate("xyz"):
            axes[row, 0].plot(t_s, H[:, k, j] * sc[j] / 1e3, lw=1.0, label=rf"$\delta r_{a}$")
            axes[row, 1].plot(t_s, H[:, 3 + k, j] * sc[j], lw=1.0, label=rf"$\delta v_{a}$")
        axes[row, 0].set_ylabel(f"{names[j]}\nδr, km {units_label}", fontsize=8)
        axes[row, 1].set_ylabel(f"δv, m/s {units_label}", fontsize=8)
        for ax in axes[row]:
            ax.grid(alpha=0.3)
            if events_s:
                mark_events(ax, events_s, labels, annotate=(row == 0))
    axes[0, 0].legend(fontsize=7, loc="upper left")
    axes[0, 1].legend(fontsize=7, loc="upper left")
    for ax in axes[-1]:
        ax.set_xlabel("time from lift-off, s")
    return _finish(fig)


def plot_relative_difference(t_s, H_ref, approximations, columns, names, t_mark_s=None):
    """Error of approximate influence functions relative to the column's maximum, log scale.

    Parameters
    ----------
    t_s : array_like, shape (N,)
    H_ref : array_like, shape (N, 6, 30)
        Reference influence functions.
    approximations : dict of str to array_like (N, 6, 30)
        Label -> approximate influence functions.
    columns : sequence of int
    names : sequence of str, length 30
    t_mark_s : float, optional
        A time to mark (e.g. the correction instant 295.5 s).

    The drawn quantity is max over the 3 components of |H_approx − H_ref|(t) divided by
    max over t and components of |H_ref| (position and velocity separately), dimensionless.
    """
    R = np.asarray(H_ref)
    fig, axes = plt.subplots(1, 2, figsize=(9.0, 3.6), sharex=True)
    styles = ["-", "--", ":", "-."]
    for si, (lab, A) in enumerate(approximations.items()):
        A = np.asarray(A)
        for ci, j in enumerate(columns):
            for k, sl in enumerate((slice(0, 3), slice(3, 6))):
                ref = np.abs(R[:, sl, j]).max()
                d = np.abs(A[:, sl, j] - R[:, sl, j]).max(axis=1) / ref
                axes[k].semilogy(t_s, np.maximum(d, 1e-12), color=f"C{ci}", ls=styles[si % 4], lw=1.0,
                                 label=f"{names[j]}, {lab}")
    axes[0].set_ylabel("relative error of δr (per column max)")
    axes[1].set_ylabel("relative error of δv (per column max)")
    for ax in axes:
        ax.set_xlabel("time from lift-off, s")
        ax.set_ylim(1e-8, 1.0)
        ax.grid(alpha=0.3, which="both")
        if t_mark_s is not None:
            ax.axvline(t_mark_s, color="0.4", lw=0.8, ls="--")
    axes[1].legend(fontsize=6.5, loc="lower right", ncol=1)
    return _finish(fig)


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
    fig, ax = plt.subplots(figsize=FIGSIZE)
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
    from gspnav.errors import PARAMETER_LATEX
    k = len(names)
    fig, axes = plt.subplots(1, k, figsize=(min(3.0 * k, 9.0), 3.4), sharey=True)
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
    axes[-1].legend(fontsize=8)
    if title:
        fig.suptitle(title, fontsize=10)
        return _finish_titled(fig)
    return _finish(fig)


# --- chapters "Injection and correction", "Kalman estimation", dashboard ----------------------
_CURVE_STYLE = {
    "inertial": dict(color="tab:red", lw=1.4, label="1 inertial"),
    "correction": dict(color="tab:blue", lw=1.4, label="2 correction only"),
    "compensated": dict(color="tab:green", lw=1.6, label="3 correction + compensation"),
}


def _finish_titled(fig):
    """Like :func:`_finish`, leaving room for a suptitle."""
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.35 / fig.get_figheight()))
    plt.close(fig)
    return fig


class ScenarioCurves:
    """The three-curve figure of a scenario, redrawn in place (the dashboard's fast path).

    Building a matplotlib figure costs far more than changing the data of an existing one, so
    the dashboard keeps one of these per quantity and calls :meth:`update` for each new result;
    :func:`scenario_figure` builds a fresh one for the book.

    Parameters
    ----------
    quantity : {"dr", "dv"}
        Position (m) or velocity (m/s) difference, reference − telemetry.
    curves : sequence of str
        Which of :data:`gspnav.correction.CURVES` to draw.
    compare : bool
        Also draw, dashed, the compensated curve of a second result (another variant).
    stride : int
        Draw every ``stride``-th sample (1 = all; the dashboard's 864-pixel-wide PNG does not
        need the 8800 samples of a full flight).
    pyplot : bool
        Create the figure through pyplot (so that Jupyter displays it, as every figure of the
        book); the dashboard uses a bare :class:`matplotlib.figure.Figure` that pyplot never
        tracks.
    """

    def __init__(self, quantity="dr", *, curves=("inertial", "correction", "compensated"),
                 compare=False, stride=1, pyplot=False):
        from matplotlib.figure import Figure

        from gspnav.correction import CURVES
        if quantity not in ("dr", "dv"):
            raise ValueError(f"quantity: must be 'dr' or 'dv', got {quantity!r}")
        bad = [c for c in curves if c not in CURVES]
        if bad:
            raise ValueError(f"curves: unknown {bad}; allowed: {CURVES}")
        if int(stride) < 1:
            raise ValueError(f"stride: must be an integer >= 1, got {stride!r}")
        self.quantity, self.curves, self.stride = quantity, tuple(curves), int(stride)
        self._index = [CURVES.index(c) for c in self.curves]
        self._compensated = CURVES.index("compensated")
        unit, letter = ("m", "r") if quantity == "dr" else ("m/s", "v")
        # three panels stacked (one per launch axis), so that the tick labels keep their size
        # at the book's ~800-pixel content width
        size = SCENARIO_FIGSIZE
        self.figure = fig = plt.figure(figsize=size) if pyplot else Figure(figsize=size)
        self.axes = fig.subplots(3, 1, sharex=True)
        self._lines, self._compare, self._vlines = [], [], []
        for k, ax in enumerate(self.axes):
            self._lines.append([ax.plot([], [], **_CURVE_STYLE[c])[0] for c in self.curves])
            self._compare.append(ax.plot([], [], color="tab:olive", ls="--", lw=1.2)[0] if compare else None)
            self._vlines.append(ax.axvline(0.0, color="0.5", ls=":", lw=1))
            # set once (matplotlib caches the mathtext layout); the title, redrawn, stays plain text
            ax.set_ylabel(rf"$\delta {letter}_{'xyz'[k]}$, {unit}")
            ax.grid(alpha=0.3)
        self.axes[-1].set_xlabel("time from lift-off t, s")
        self._title = fig.suptitle("", fontsize=10)
        fig.subplots_adjust(left=0.13, right=0.98, bottom=0.08, top=0.91, hspace=0.12)

    def update(self, result, compare=None):
        """Show ``result`` (and the compensated curve of ``compare``); returns the figure."""
        sl = slice(None, None, self.stride)
        t = result.t[sl]
        data = getattr(result, self.quantity)
        for k, ax in enumerate(self.axes):
            for line, i in zip(self._lines[k], self._index):
                line.set_data(t, data[i, sl, k])
            cl = self._compare[k]
            if cl is not None:
                if compare is None:
                    cl.set_data([], [])
                else:
                    cl.set_data(compare.t[sl], getattr(compare, self.quantity)[self._compensated, sl, k])
                    cl.set_label(f"3 with the {compare.variant} compensation")
            self._vlines[k].set_xdata([result.t_correction, result.t_correction])
            ax.relim()
            ax.autoscale_view()
        self.axes[0].legend(fontsize=9, loc="best")
        self._title.set_text(scenario_title(result, self.quantity))
        return self.figure


#: Size of the three-curve figure (three stacked panels), inches.
SCENARIO_FIGSIZE = (8.0, 6.4)

#: The thesis scenarios in words, for figure titles.
SCENARIO_WORDS = MappingProxyType({"attitude": "initial attitude errors",
                  "attitude+misalignment": "initial attitude and misalignment errors",
                  "five_groups": "five error groups",
                  "all": "all 30 errors",
                  "custom": "the chosen error groups"})


def scenario_title(result, quantity="dr"):
    """The title of a three-curve figure in words (scenario, variant, correction time).

    Parameters
    ----------
    result : gspnav.scenarios.ScenarioResult
    quantity : {"dr", "dv"}

    Returns
    -------
    str
    """
    what = "Position" if quantity == "dr" else "Velocity"
    errors = SCENARIO_WORDS.get(result.scenario, result.scenario)
    return (f"{what} error, reference − on-board: {errors},\n"
            f"{result.variant} compensation, correction at t = {result.t_correction:g} s")


def scenario_figure(result, quantity="dr", *, curves=("inertial", "correction", "compensated"), compare=None):
    """Reference − telemetry per axis with the three curves (thesis Figs. 3.1–3.12).

    Parameters
    ----------
    result : gspnav.scenarios.ScenarioResult
    quantity : {"dr", "dv"}
        Position (m) or velocity (m/s) difference.
    curves : sequence of str
        Which of the three curves to draw.
    compare : gspnav.scenarios.ScenarioResult, optional
        Another variant of the same scenario: its compensated curve is drawn dashed.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = ScenarioCurves(quantity, curves=curves, compare=compare is not None, pyplot=True).update(result, compare)
    fig.tight_layout()   # leaves room for the two-line title
    plt.close(fig)
    return fig


#: Scenario names in words, for figure titles.
SCENARIO_WORDS = {"attitude": "initial attitude errors", "attitude+misalignment": "initial attitude and misalignment",
                  "five_groups": "five error groups", "all": "all 30 errors"}


def _run_words(result):
    """"all 30 errors, consistent variant" for a scenario result (custom error sets: "custom errors")."""
    sc = result.scenario if isinstance(result.scenario, str) else "custom"
    return f"{SCENARIO_WORDS.get(sc, 'custom errors')}, {result.variant} variant"


def estimates_figure(result, names=None, *, ncols=3, title=None):
    """Normalized estimates with ±√P bands and the value they should reach (thesis Figs. 3.13–3.28).

    Parameters
    ----------
    result : gspnav.scenarios.ScenarioResult
    names : sequence of str, optional
        Parameters to show (default: the injected ones, or all 30 if none was injected).
    ncols : int
        Columns of the subplot grid (3 inches wide each).
    title : str, optional
        Figure title in words (default: "Normalized Kalman estimates: <scenario>, <variant> variant").

    Returns
    -------
    matplotlib.figure.Figure
    """
    from gspnav.errors import INDEX, PARAMETER_LATEX, PARAMETER_NAMES
    if names is None:
        names = [n for n, v in zip(PARAMETER_NAMES, result.p) if v != 0] or list(PARAMETER_NAMES)
    ncols = min(ncols, len(names))
    nrows = -(-len(names) // ncols)
    fig, axs = plt.subplots(nrows, ncols, figsize=(3.0 * ncols, 2.2 * nrows + 0.4), sharex=True,
                            squeeze=False)
    tt = np.concatenate([[0.0], result.t_updates])
    for ax, n in zip(axs.flat, names):
        i = INDEX[n]
        x, s = result.estimate_history[:, i], result.sigma_history[:, i]
        ax.fill_between(tt, x - s, x + s, color="tab:blue", alpha=0.2, lw=0, label="±√P")
        ax.plot(tt, x, color="tab:blue", lw=1.2, label="estimate")
        ax.axhline(result.truth[i], color="k", ls="--", lw=0.8, label="injected")
        ax.set_title(f"${PARAMETER_LATEX[n]}$ / 3σ", fontsize=10)
        ax.grid(alpha=0.3)
    for ax in axs.flat[len(names):]:
        ax.set_visible(False)
    for ax in axs[-1]:
        ax.set_xlabel("t, s")
    axs.flat[0].legend(fontsize=8)
    fig.suptitle(title or f"Normalized Kalman estimates: {_run_words(result)}", fontsize=10)
    return _finish_titled(fig)


def gains_figure(result, names):
    """Kalman gains of parameters against the six measurements (thesis Figs. 3.14–3.30).

    One row per parameter: its gains on the three position measurements (left, 1/m) and on the
    three velocity measurements (right, s/m), as the thesis's pairs of figures.

    Parameters
    ----------
    result : gspnav.scenarios.ScenarioResult
    names : str or sequence of str
        Parameter name(s).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from gspnav.errors import INDEX, PARAMETER_LATEX
    names = [names] if isinstance(names, str) else list(names)
    fig, axs = plt.subplots(len(names), 2, figsize=(8.0, 2.5 * len(names) + 0.2), sharex=True, squeeze=False)
    for row, name in zip(axs, names):
        i = INDEX[name]
        lab = PARAMETER_LATEX[name]
        for k in range(3):
            row[0].plot(result.t_updates, result.gains[:, i, k], lw=1.1, label=f"$r_{'xyz'[k]}$")
            row[1].plot(result.t_updates, result.gains[:, i, 3 + k], lw=1.1, label=f"$v_{'xyz'[k]}$")
        row[0].set_title(f"gain of ${lab}$ on the position measurements", fontsize=10)
        row[1].set_title(f"gain of ${lab}$ on the velocity measurements", fontsize=10)
        row[0].set_ylabel(f"$K_{{{lab},r}}$, 1/m")
        row[1].set_ylabel(f"$K_{{{lab},v}}$, s/m")
        for ax in row:
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
    for ax in axs[-1]:
        ax.set_xlabel("t, s")
    return _finish(fig)


# --- chapter "Observability" -------------------------------------------------------------------
def plot_information_spectrum(t_s, eigenvalues, t_mark_s=None):
    """Eigenvalues of the information matrix against time (log scale, one line per rank).

    Parameters
    ----------
    t_s : array_like, shape (K,)
        Times, s.
    eigenvalues : array_like, shape (K, n)
        Eigenvalues of ``Y`` (normalized state), descending, as squared singular values of the
        square-root information factor (:func:`gspnav.observability.information_factor`).
    t_mark_s : float, optional
        A time to mark (the correction).
    """
    t = np.asarray(t_s, float)
    w = np.asarray(eigenvalues, float)
    fig, ax = plt.subplots(figsize=FIGSIZE)
    cmap = plt.get_cmap("viridis")
    n = w.shape[1]
    # a singular value of the factor below n·ε·σ_max is indistinguishable from zero: λ < (n·ε)²·λ_max
    floor = (n * np.finfo(float).eps) ** 2 * w.max(axis=1, keepdims=True)
    for i in range(n):
        y = np.where(w[:, i] > floor[:, 0], w[:, i], np.nan)
        ax.semilogy(t, y, color=cmap(i / max(n - 1, 1)), lw=0.9)
    ax.semilogy(t, floor[:, 0], color="0.3", lw=0.8, ls="--")
    ax.text(t[-1], floor[-1, 0], f"accuracy limit ({n}·ε)²·λ_max (below: zero) ", va="top", ha="right",
            fontsize=7)
    ax.axhline(1.0, color="k", lw=0.8, ls=":")
    ax.text(t[-1], 1.0, " prior information (P0 = I)", va="bottom", ha="right", fontsize=7)
    if t_mark_s is not None:
        ax.axvline(t_mark_s, color="0.4", lw=0.8, ls="--")
    ax.set_xlabel("time from lift-off, s")
    ax.set_ylabel("eigenvalue of Y (dimensionless)")
    ax.set_title(f"{n} eigenvalues of the information matrix, largest (purple) to smallest (yellow)",
                 fontsize=9)
    ax.grid(alpha=0.3, which="both")
    return _finish(fig)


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
    fig, axes = plt.subplots(nrows, ncols, figsize=(9.0, 2.3 * nrows), sharex=True, sharey=True)
    for ax, key in zip(axes.flat, keys):
        for nm in groups[key]["names"]:
            lab = f"${latex[nm]}$" if latex and nm in latex else nm
            ax.plot(t, ratio[:, idx[nm]], lw=1.1, label=lab)
        ax.set_title(groups[key]["title"], fontsize=8)
        ax.set_ylim(-0.03, 1.05)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="lower left")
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
    from gspnav.errors import PARAMETER_LATEX
    C = np.abs(np.asarray(C, float))
    n = len(names)
    labels = [f"${PARAMETER_LATEX[nm]}$" if nm in PARAMETER_LATEX else nm for nm in names]
    fig, ax = plt.subplots(figsize=(8.0, 7.0))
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
    results : dict of str to gspnav.montecarlo.MonteCarloResult
        Label → result (nonlinear injection).
    quantity : {"r", "v"}
    """
    from gspnav.correction import CURVES
    k = len(results)
    ncols = min(k, 2)
    nrows = -(-k // ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(4.0 * ncols, 2.8 * nrows), sharey=True, squeeze=False)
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
    fig, ax = plt.subplots(figsize=(8.0, 4.4))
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
    fig, axes = plt.subplots(2, 1, figsize=(8.0, 6.4), sharex=True)
    lo, hi = band
    width = hi - lo
    for ax in axes:
        ax.axhspan(lo, hi, color="tab:green", alpha=0.2, label=f"95 % band [{lo:.2f}, {hi:.2f}]")
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, (label, y) in enumerate(series.items()):
        y = np.asarray(y, float)
        axes[0].semilogy(t, y, lw=1.0, color=colors[i % len(colors)], label=label)
        if lo / 2 < np.median(y) < 2 * hi:
            axes[1].plot(t, y, lw=1.0, color=colors[i % len(colors)], label=label)
    axes[1].set_ylim(lo - 3 * width, hi + 3 * width)
    axes[0].set_title(title, fontsize=9)
    axes[1].set_title("the series near the band, linear scale", fontsize=9)
    for ax in axes:
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3, which="both")
    axes[1].set_xlabel("time from lift-off, s")
    axes[0].legend(fontsize=7)
    return _finish(fig)


# --- chapter "Derivation": worked examples (gspnav.closed_forms) ----------------------------------
def plot_closed_form_examples(t_s, panels, t_mark_s=None):
    """Closed forms (dashed) against influence functions (solid), one panel per example, stacked.

    Parameters
    ----------
    t_s : array_like, shape (N,)
    panels : sequence of (title, ylabel, curves)
        ``curves`` a sequence of (label, values (N,), closed) with ``closed`` True for a
        closed form (drawn dashed).
    t_mark_s : float, optional
        A time to mark with a vertical line (the correction instant).

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = plt.subplots(len(panels), 1, figsize=(8.0, 2.6 * len(panels)), sharex=True, squeeze=False)
    for ax, (title, ylabel, curves) in zip(axes[:, 0], panels):
        for label, y, closed in curves:
            ax.plot(t_s, y, ls="--" if closed else "-", lw=1.6 if closed else 1.1, label=label)
        if t_mark_s is not None:
            ax.axvline(t_mark_s, color="0.5", lw=0.8, ls=":")
        ax.set_title(title, fontsize=11)
        ax.set_ylabel(ylabel, fontsize=10)
        ax.tick_params(labelsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=9, loc="upper left")
    axes[-1, 0].set_xlabel("time from lift-off, s", fontsize=10)
    return _finish(fig)


# --- page "The thesis's figures": the geometry of §2.1 ------------------------------------------
def misaligned_axes(delta1_rad, delta2_rad, delta3_rad):
    """Unit vectors of the accelerometers' sensitive axes in platform axes, thesis (2.1.8).

    Parameters
    ----------
    delta1_rad, delta2_rad, delta3_rad : float
        Misalignment angles δ₁, δ₂, δ₃, rad.

    Returns
    -------
    ndarray, shape (3, 3)
        Rows: the sensitive axes x, y, z as components along x_П, y_П, z_П
        (Ẇ_a = rows · Ẇ_П, as (2.1.8) writes it).
    """
    d1, d2, d3 = (float(x) for x in (delta1_rad, delta2_rad, delta3_rad))
    return np.array([[1.0, 0.0, 0.0],
                     [-np.sin(d2) * np.cos(d3), np.cos(d2) * np.cos(d3), np.sin(d3)],
                     [np.sin(d1), 0.0, np.cos(d1)]])


def plot_misaligned_axes(delta1_rad, delta2_rad, delta3_rad):
    """Thesis Fig. 2.1.1: the platform axes and the misaligned sensitive axes of the accelerometers.

    Three projections (x_П–y_П, y_П–z_П, x_П–z_П) of the platform axes (grey) and of the
    sensitive axes of :func:`misaligned_axes` (blue), with the angles marked.  Draw with angles of
    about ten degrees: real misalignments (arcseconds) would not be visible.
    """
    A = misaligned_axes(delta1_rad, delta2_rad, delta3_rad)
    views = (((0, 1), "$x_\\Pi$", "$y_\\Pi$", "seen along $z_\\Pi$"),
             ((2, 1), "$z_\\Pi$", "$y_\\Pi$", "seen along $x_\\Pi$"),
             ((0, 2), "$x_\\Pi$", "$z_\\Pi$", "seen along $y_\\Pi$"))
    fig, axes = plt.subplots(1, 3, figsize=(9.0, 3.4))
    names = ("x", "y", "z")
    for ax, ((i, j), li, lj, title) in zip(axes, views):
        for k, lab in ((i, li), (j, lj)):
            e = np.zeros(2)
            e[0 if k == i else 1] = 1.0
            ax.annotate("", xy=e, xytext=(0, 0), arrowprops=dict(arrowstyle="->", color="0.55", lw=1.2))
            ax.text(*(1.08 * e), lab, color="0.35", fontsize=11, ha="center", va="center")
        for r, nm in enumerate(names):
            v = np.array([A[r, i], A[r, j]])
            if np.linalg.norm(v) < 0.3:
                continue                                   # the axis points out of this view
            ax.annotate("", xy=v, xytext=(0, 0), arrowprops=dict(arrowstyle="->", color="tab:blue", lw=1.6))
            ax.text(*(0.8 * v + np.array([0.06, 0.06])), f"${nm}$", color="tab:blue", fontsize=11)
        ax.set_xlim(-0.35, 1.25)
        ax.set_ylim(-0.35, 1.25)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_title(title, fontsize=10)
    # the angles: δ2 between y and y_Π in the x–y view, δ3 in the z–y view, δ1 between z and z_Π in the x–z view
    for ax, (row, (i, j)), label in zip(axes, ((1, (0, 1)), (1, (2, 1)), (2, (0, 2))),
                                        (r"$\delta_2$", r"$\delta_3$", r"$\delta_1$")):
        _angle_arc(ax, np.pi / 2, np.arctan2(A[row, j], A[row, i]), label, r=0.6)
    fig.suptitle("Misaligned sensitive axes of the accelerometers (blue) in the platform axes (grey), "
                 "angles exaggerated", fontsize=10)
    return _finish_titled(fig)


def _angle_arc(ax, a0, a1, label, r=0.45):
    a = np.linspace(min(a0, a1), max(a0, a1), 30)
    ax.plot(r * np.cos(a), r * np.sin(a), color="tab:red", lw=1.0)
    m = 0.5 * (a0 + a1)
    ax.text(1.22 * r * np.cos(m), 1.22 * r * np.sin(m), label, color="tab:red", fontsize=11, ha="center",
            va="center")


def plot_rotation_sequence(alpha_rad, beta_rad, gamma_rad):
    """Thesis Fig. 2.1.2: the three successive rotations (α), (β), (γ) of (2.1.13).

    (α) turns the platform about z by α (x, y move), (β) about x by β (y, z move), (γ) about y by
    γ (z, x move), each positive by the right-hand rule, as the matrices of (2.1.13) read (the
    platform axes in launch axes are the columns of B).  One panel per rotation: launch axes grey,
    the rotated platform axes red.
    """
    rots = ((alpha_rad, ("x", "y"), "z", r"\alpha"), (beta_rad, ("y", "z"), "x", r"\beta"),
            (gamma_rad, ("z", "x"), "y", r"\gamma"))
    fig, axes = plt.subplots(1, 3, figsize=(9.0, 3.4))
    for ax, (ang, (u, v), about, sym) in zip(axes, rots):
        c, s = np.cos(ang), np.sin(ang)
        for e, lab in (((1, 0), u), ((0, 1), v)):
            ax.annotate("", xy=e, xytext=(0, 0), arrowprops=dict(arrowstyle="->", color="0.55", lw=1.2))
            ax.text(1.1 * e[0], 1.1 * e[1], f"${lab}$", color="0.35", fontsize=11, ha="center", va="center")
        for e, lab in (((c, s), u), ((-s, c), v)):
            ax.annotate("", xy=e, xytext=(0, 0), arrowprops=dict(arrowstyle="->", color="tab:red", lw=1.6))
            ax.text(1.12 * e[0] + 0.04, 1.12 * e[1], f"${lab}_\\Pi$", color="tab:red", fontsize=11, ha="center",
                    va="center")
        _angle_arc(ax, 0.0, ang, f"${sym}$", r=0.55)
        ax.plot([0], [0], "o", color="k", ms=4)
        ax.text(-0.08, -0.1, f"${about}$ (towards you)", fontsize=9, ha="left", va="top")
        ax.set_xlim(-0.45, 1.3)
        ax.set_ylim(-0.35, 1.3)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_title(f"rotation (${sym}$) about ${about}$", fontsize=10)
    fig.suptitle("Platform axes (red) against launch axes (grey): the rotations (α), (β), (γ) of (2.1.13), "
                 "angles exaggerated", fontsize=10)
    return _finish_titled(fig)
