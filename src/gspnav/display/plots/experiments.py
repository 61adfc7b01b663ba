"""Figures of the experiments: the three-curve figure, the estimates and the gains (injection, Kalman, dashboard)."""

import math
from types import MappingProxyType

import numpy as np

from gspnav.display.plots.common import PALETTE, _finish, _finish_titled, legend_below, legend_beside, subplots
from gspnav.estimation.correction import CURVES
from gspnav.model.errors import INDEX, PARAMETER_LATEX, PARAMETER_NAMES

# --- chapters "Injection and correction", "Kalman estimation", dashboard ----------------------
_CURVE_STYLE = {
    "inertial": dict(color=PALETTE[3], lw=1.4, label="1 inertial"),
    "correction": dict(color=PALETTE[0], lw=1.4, label="2 correction only"),
    "compensated": dict(color=PALETTE[2], lw=1.6, label="3 correction + compensation"),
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
    dpi : float, optional
        Resolution of the figure (default: matplotlib's); :meth:`draw_rgba` draws at it.
    blit : bool
        Prepare :meth:`draw_rgba` (the dashboard): an Agg canvas, and the artists that change
        from one result to the next (curves, correction-time marks, spines, and the legend and
        title unless ``fixed_layout``) marked animated, so that the axes, ticks and labels are
        drawn once per set of axis limits and kept as a background.  The pixels are those of a
        full redraw (tested).
    fixed_layout : bool
        The dashboard's layout, where little changes from one result to the next: the legend in
        a row above the panels (not ``loc="best"`` inside them, which must be placed and drawn
        again over every new set of curves), the title's second line split so that only the
        correction time is new text (:data:`gspnav.display.plots.experiments.DASHBOARD_TITLE_SPLIT`),
        the axis labels at fixed positions (not moved with the widest tick label) and the
        spines under the curves (:data:`gspnav.display.plots.experiments.DASHBOARD_SPINE_ZORDER`).
        Everything but the curves, the correction-time marks and that number is then part of
        the background.
    """

    def __init__(self, quantity="dr", *, curves=("inertial", "correction", "compensated"),
                 compare=False, stride=1, pyplot=False, dpi=None, blit=False, fixed_layout=False):
        from matplotlib.figure import Figure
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
        if pyplot:
            import matplotlib.pyplot as plt
            self.figure = fig = plt.figure(figsize=size)
        else:
            self.figure = fig = Figure(figsize=size)     # pyplot not even imported (start-up)
        self.axes = fig.subplots(3, 1, sharex=True)
        self._lines, self._compare, self._vlines = [], [], []
        for k, ax in enumerate(self.axes):
            self._lines.append([ax.plot([], [], **_CURVE_STYLE[c])[0] for c in self.curves])
            self._compare.append(ax.plot([], [], color=PALETTE[4], ls="--", lw=1.2)[0] if compare else None)
            self._vlines.append(ax.axvline(0.0, color="0.5", ls=":", lw=1))
            # set once (matplotlib caches the mathtext layout); the title, redrawn, stays plain text
            ax.set_ylabel(rf"$\delta {letter}_{'xyz'[k]}$, {unit}")
            ax.grid(alpha=0.3)
        self.axes[-1].set_xlabel("time from lift-off t, s")
        if dpi is not None:
            fig.set_dpi(dpi)
        self.fixed_layout = bool(fixed_layout)
        self._time_text = None
        if self.fixed_layout:
            # title: line 1 centred; line 2 = a fixed prefix (right-aligned) and the correction
            # time (left-aligned), split where a line ending in DASHBOARD_TIME_WIDEST is centred
            y1 = 1.0 - 0.02 - 10.0 / (72.0 * size[1])                # first baseline, 10-pt font
            y2 = y1 - 1.2 * 10.0 / (72.0 * size[1])
            self._title = fig.text(0.5, y1, "", ha="center", va="baseline", fontsize=10)
            self._title_prefix = fig.text(0.5, y2, "", ha="right", va="baseline", fontsize=10)
            self._time_text = fig.text(0.5, y2, "", ha="left", va="baseline", fontsize=10)
            fig.legend(handles=self._lines[0], loc="lower center", ncols=len(self._lines[0]), fontsize=9,
                       frameon=False, bbox_to_anchor=(0.5, 0.875), borderaxespad=0.0, handlelength=1.8)
            fig.subplots_adjust(left=0.13, right=0.98, bottom=0.08, top=0.875, hspace=0.12)
            for ax in self.axes:
                ax.yaxis.set_label_coords(-0.105, 0.5)
                for spine in ax.spines.values():     # under the curves (above grid and ticks):
                    spine.set_zorder(DASHBOARD_SPINE_ZORDER)     # part of the background
            self.axes[-1].xaxis.set_label_coords(0.5, -0.2)
        else:
            self._title = fig.suptitle("", fontsize=10)
            fig.subplots_adjust(left=0.13, right=0.98, bottom=0.08, top=0.91, hspace=0.12)
        self.blit = bool(blit)
        self._legend_labels = None
        self._datalim = [None] * len(self.axes)   # per axes: data limits of the view shown
        self._view_of = [{} for _ in self.axes]    # per axes: data limits -> view limits autoscaled
        self._backgrounds = {}          # axis limits -> saved pixels of the non-animated artists
        if self.blit:
            from matplotlib.backends.backend_agg import FigureCanvasAgg
            FigureCanvasAgg(fig)                    # copy_from_bbox, restore_region, buffer_rgba
            for a in self._moving(legend=False):
                a.set_animated(True)

    #: Backgrounds kept by :meth:`draw_rgba` (one per set of axis limits met, least recently used
    #: dropped first; each holds the figure's RGBA pixels, about 1 MB at 72 dpi).
    MAX_BACKGROUNDS = 16

    def _moving(self, legend=True):
        """The artists drawn on top of the background, per axes in their drawing order, then the title."""
        out = []
        for k, ax in enumerate(self.axes):
            mine = [*self._lines[k], *[self._compare[k]] * (self._compare[k] is not None),
                    self._vlines[k], *(() if self.fixed_layout else ax.spines.values())]   # get_children order
            if legend and ax.get_legend() is not None:
                mine.append(ax.get_legend())
            out.extend(sorted(mine, key=lambda a: a.get_zorder()))   # stable, as Axes.draw
        return out + ([self._time_text] if self.fixed_layout else [self._title])

    def limits(self):
        """The axis limits now shown: ``((xlim, ylim), ...)`` per axes, tuple of float tuples."""
        return tuple((tuple(map(float, ax.get_xlim())), tuple(map(float, ax.get_ylim()))) for ax in self.axes)

    def draw_rgba(self, result, envelope=None):
        """:meth:`update` and draw, redrawing the axes only when their limits changed (blitting).

        Parameters
        ----------
        result : gspnav.experiments.scenarios.ScenarioResult
        envelope : array_like, shape (3, 2), optional
            See :meth:`update`.

        Returns
        -------
        ndarray, shape (H, W, 4), uint8
            The canvas pixels (a view, valid until the next draw); the same pixels as a full
            redraw of the figure (``savefig``) with this result.
        """
        if not self.blit:
            raise ValueError("draw_rgba: needs a ScenarioCurves made with blit=True")
        self.update(result, envelope=envelope)
        fig, canvas = self.figure, self.figure.canvas
        key = self._background_key()
        background = self._backgrounds.pop(key, None)
        if background is None:
            canvas.draw()                                  # everything but the animated artists
            background = canvas.copy_from_bbox(fig.bbox)
        else:
            canvas.restore_region(background)
        self._keep(key, background)
        renderer = canvas.get_renderer()
        for a in self._moving():
            a.draw(renderer)
        return np.asarray(canvas.buffer_rgba())

    #: Sets of data limits whose view limits are kept per axes (:meth:`update`).
    MAX_VIEWS = 64

    def _remember_view(self, k, datalim):
        if datalim is None:
            return
        views = self._view_of[k]
        views.pop(datalim, None)
        views[datalim] = (self.axes[k].get_xlim(), self.axes[k].get_ylim())
        while len(views) > self.MAX_VIEWS:
            views.pop(next(iter(views)))

    def _background_key(self):
        return (self.limits(), self._title.get_text(),
                self._title_prefix.get_position() if self.fixed_layout else None)

    def _keep(self, key, background):
        self._backgrounds.pop(key, None)
        self._backgrounds[key] = background                # most recently used last
        while len(self._backgrounds) > self.MAX_BACKGROUNDS:
            self._backgrounds.pop(next(iter(self._backgrounds)))

    def draw_background(self, envelope):
        """Draw ahead, and keep, the background :meth:`draw_rgba` uses with another ``envelope``.

        The dashboard calls it while the kernel is idle, for the magnitudes next to the one
        shown (:meth:`gspnav.display.workbench.Workbench.draw_ahead`), so that a move of the magnitude
        slider finds its axes drawn.  The axis limits are those :meth:`update` gives with ``envelope`` for curves that
        lie inside it (the data limits: the shown times by ``envelope``); the title is that of the
        last update.  What is shown (curves, limits) is left as it was.

        Parameters
        ----------
        envelope : array_like, shape (3, 2)
            As in :meth:`update`.

        Returns
        -------
        bool
            True if a background was drawn, False if it was kept already or nothing was shown yet.
        """
        if not self.blit:
            raise ValueError("draw_background: needs a ScenarioCurves made with blit=True")
        t = np.asarray(self._lines[0][0].get_xdata(), dtype=float)
        if t.size == 0:
            return False
        tc = float(self._vlines[0].get_xdata()[0])
        shown = [(ax.get_xlim(), ax.get_ylim()) for ax in self.axes]
        try:
            for k, ax in enumerate(self.axes):
                datalim = (min(float(t.min()), tc), max(float(t.max()), tc),
                           float(envelope[k][0]), float(envelope[k][1]))
                ax.dataLim.set_points(np.array([[datalim[0], datalim[2]], [datalim[1], datalim[3]]]))
                ax.autoscale_view()
                self._remember_view(k, datalim)
            key = self._background_key()
            if key in self._backgrounds:
                return False
            self.figure.canvas.draw()
            self._keep(key, self.figure.canvas.copy_from_bbox(self.figure.bbox))
            return True
        finally:
            for ax, (xlim, ylim) in zip(self.axes, shown):
                ax.set_xlim(xlim, auto=None)
                ax.set_ylim(ylim, auto=None)

    def update(self, result, compare=None, envelope=None):
        """Show ``result`` (and the compensated curve of ``compare``); returns the figure.

        Parameters
        ----------
        result : gspnav.experiments.scenarios.ScenarioResult
        compare : gspnav.experiments.scenarios.ScenarioResult, optional
        envelope : array_like, shape (3, 2), optional
            Per launch axis, a range ``(low, high)`` of ``quantity`` that the y-axis shows in any
            case (the dashboard's fixed limits: :meth:`gspnav.display.workbench.Workbench.envelope`); the
            limits are matplotlib's autoscaling of the curves and this range together.  Default:
            the curves alone.
        """
        sl = slice(None, None, self.stride)
        t = result.t[sl]
        data = getattr(result, self.quantity)
        tc = float(result.t_correction)
        for k, ax in enumerate(self.axes):
            ys = data[self._index, sl, k]
            for line, y in zip(self._lines[k], ys):
                line.set_data(t, y)
            cl = self._compare[k]
            if cl is not None:
                if compare is None:
                    cl.set_data([], [])
                else:
                    cl.set_data(compare.t[sl], getattr(compare, self.quantity)[self._compensated, sl, k])
                    cl.set_label(f"3 with the {compare.variant} compensation")
            self._vlines[k].set_xdata([tc, tc])
            # the data limits relim() + update_datalim() would give: when they are those of the
            # last autoscaling of this axes, so are the view limits, and both are skipped
            datalim = None
            if envelope is not None and cl is None and t.size and ys.size:
                datalim = (min(float(t.min()), tc), max(float(t.max()), tc),
                           min(float(ys.min()), float(envelope[k][0])), max(float(ys.max()), float(envelope[k][1])))
                if not all(map(math.isfinite, datalim)):
                    datalim = None
            if datalim is None or datalim != self._datalim[k]:
                known = self._view_of[k].get(datalim) if datalim is not None else None
                if known is not None:                 # autoscaled before: the same view limits
                    ax.set_xlim(known[0], auto=None)
                    ax.set_ylim(known[1], auto=None)
                else:
                    ax.relim()
                    if envelope is not None:
                        ax.update_datalim([(t[0], envelope[k][0]), (t[0], envelope[k][1])])
                    ax.autoscale_view()
                    self._remember_view(k, datalim)
                self._datalim[k] = datalim
        if self.fixed_layout:
            self._set_fixed_title(result)
            return self.figure
        labels = tuple(line.get_label() for line in self.axes[0].get_lines())
        if self.axes[0].get_legend() is None or labels != self._legend_labels:
            legend_beside(self.axes[0], fontsize=9).set_animated(self.blit)   # beside: the curves fill the axes
            self._legend_labels = labels
        self._title.set_text(scenario_title(result, self.quantity))
        return self.figure

    def _set_fixed_title(self, result):
        """The title of the fixed layout: the words of :func:`scenario_title`, its second line split
        before the correction time."""
        line1, line2 = scenario_title(result, self.quantity).split("\n")
        prefix, number = line2.split(DASHBOARD_TITLE_SPLIT)
        prefix += DASHBOARD_TITLE_SPLIT.rstrip()
        if (line1, prefix) != (self._title.get_text(), self._title_prefix.get_text()):
            fig = self.figure
            width_px = fig.get_figwidth() * fig.dpi
            w_prefix, w_time = (_text_width_px(s, 10, fig.dpi) for s in (prefix, " " + DASHBOARD_TIME_WIDEST))
            x = 0.5 + (w_prefix - w_time) / (2.0 * width_px)
            self._title.set_text(line1)
            self._title_prefix.set_text(prefix)
            self._title_prefix.set_x(x)
            self._time_text.set_x(x)
        self._time_text.set_text(" " + number)


#: Size of the three-curve figure (three stacked panels), inches.
SCENARIO_FIGSIZE = (8.0, 6.4)

#: Where the fixed layout of :class:`ScenarioCurves` splits the title's second line: before the
#: correction time, the only part that changes while the correction-time slider moves.
DASHBOARD_TITLE_SPLIT = " t = "
#: Z-order of the spines in the fixed layout: above the grid and ticks (1.5), below the curves
#: (2), so that nothing inside the axes is drawn over the curves and the spines are background.
DASHBOARD_SPINE_ZORDER = 1.75
#: The widest correction time of the title (DejaVu Sans digits are all as wide): the split is
#: placed so that the line ending in it is centred, whatever the correction time.
DASHBOARD_TIME_WIDEST = "888.8 s"


def _text_width_px(text, fontsize, dpi):
    """Width of a line of plain text in the default font, pixels (Agg's measure)."""
    from matplotlib.backends.backend_agg import RendererAgg
    from matplotlib.font_manager import FontProperties

    width, _, _ = RendererAgg(1, 1, dpi).get_text_width_height_descent(text, FontProperties(size=fontsize),
                                                                       ismath=False)
    return width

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
    result : gspnav.experiments.scenarios.ScenarioResult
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
    result : gspnav.experiments.scenarios.ScenarioResult
    quantity : {"dr", "dv"}
        Position (m) or velocity (m/s) difference.
    curves : sequence of str
        Which of the three curves to draw.
    compare : gspnav.experiments.scenarios.ScenarioResult, optional
        Another variant of the same scenario: its compensated curve is drawn dashed.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt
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
    result : gspnav.experiments.scenarios.ScenarioResult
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
    if names is None:
        names = [n for n, v in zip(PARAMETER_NAMES, result.p) if v != 0] or list(PARAMETER_NAMES)
    ncols = min(ncols, len(names))
    nrows = -(-len(names) // ncols)
    fig, axs = subplots(nrows, ncols, figsize=(3.0 * ncols, 2.2 * nrows + 0.4), sharex=True,
                        squeeze=False)
    tt = np.concatenate([[0.0], result.t_updates])
    for ax, n in zip(axs.flat, names):
        i = INDEX[n]
        x, s = result.estimate_history[:, i], result.sigma_history[:, i]
        ax.fill_between(tt, x - s, x + s, color=PALETTE[0], alpha=0.2, lw=0, label="±√P")
        ax.plot(tt, x, color=PALETTE[0], lw=1.2, label="estimate")
        ax.axhline(result.truth[i], color="k", ls="--", lw=0.8, label="injected")
        ax.set_title(f"${PARAMETER_LATEX[n]}$ / 3σ", fontsize=10)
        ax.grid(alpha=0.3)
    for ax in axs.flat[len(names):]:
        ax.set_visible(False)
    for ax in axs[-1]:
        ax.set_xlabel("t, s")
    bottom_in = legend_below(fig, axs.flat[0], ncol=3)
    fig.suptitle(title or f"Normalized Kalman estimates: {_run_words(result)}", fontsize=10)
    return _finish_titled(fig, bottom_in=bottom_in)


def gains_figure(result, names):
    """Kalman gains of parameters against the six measurements (thesis Figs. 3.14–3.30).

    One row per parameter: its gains on the three position measurements (left, 1/m) and on the
    three velocity measurements (right, s/m), as the thesis's pairs of figures.

    Parameters
    ----------
    result : gspnav.experiments.scenarios.ScenarioResult
    names : str or sequence of str
        Parameter name(s).

    Returns
    -------
    matplotlib.figure.Figure
    """
    names = [names] if isinstance(names, str) else list(names)
    fig, axs = subplots(len(names), 2, figsize=(8.0, 2.5 * len(names) + 0.2), sharex=True, squeeze=False)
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
