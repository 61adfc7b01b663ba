"""Figures of the experiments: the three-curve figure, the estimates and the gains (injection, Kalman, dashboard)."""

import matplotlib.pyplot as plt
from types import MappingProxyType

import numpy as np

from gspnav.plots._common import _finish, _finish_titled


# --- chapters "Injection and correction", "Kalman estimation", dashboard ----------------------
_CURVE_STYLE = {
    "inertial": dict(color="tab:red", lw=1.4, label="1 inertial"),
    "correction": dict(color="tab:blue", lw=1.4, label="2 correction only"),
    "compensated": dict(color="tab:green", lw=1.6, label="3 correction + compensation"),
}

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
        Which of ``CURVES`` to draw.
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
