"""Readability of the chapter figures (the reference-flight, injection and observability chapters').

At the book's content width (about 800 pixels) every tick label must be at least 9 pixels high,
and titles and labels must be words and symbols, not the package's internal names.
"""

import matplotlib
import numpy as np
import pytest

from gspnav.display import figures
from gspnav.display.figures import legibility
from gspnav.display.plots.experiments import ScenarioCurves, scenario_figure
from gspnav.experiments import scenarios
from gspnav.model import errors

#: The book's content width, pixels, and the dpi at which the notebooks store their figures.
CONTENT_WIDTH_PX = 800
NOTEBOOK_DPI = 100
MIN_TICK_PX = 9.0


def _tick_px(fig, dpi=NOTEBOOK_DPI):
    """Smallest tick-label height, pixels, once the figure is scaled to the content width."""
    scale = min(1.0, CONTENT_WIDTH_PX / (fig.get_figwidth() * dpi))
    sizes = [label.get_fontsize() for ax in fig.axes for axis in (ax.xaxis, ax.yaxis)
             for label in axis.get_ticklabels()]
    return min(sizes) * dpi / 72.0 * scale


@pytest.fixture(scope="module")
def result(flight):
    return scenarios.run_scenario(flight, "attitude", variant="consistent")


def test_scenario_figure_stacks_the_axes_and_keeps_ticks_readable(result):
    fig = scenario_figure(result, "dv")
    assert len(fig.axes) == 3
    xs = {round(ax.get_position().x0, 3) for ax in fig.axes}
    assert len(xs) == 1, "the three axes are stacked in one column"
    assert _tick_px(fig) >= MIN_TICK_PX


def test_scenario_figure_titles_are_words(result):
    fig = scenario_figure(result, "dr")
    title = fig._suptitle.get_text()
    assert "initial attitude errors" in title and "'" not in title and "_" not in title
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert labels == [r"$\delta r_x$, m", r"$\delta r_y$, m", r"$\delta r_z$, m"]


def test_static_frames_keep_ticks_readable():
    from gspnav.display import static_widgets
    fig = ScenarioCurves("dr").figure
    # a frame is shown at its natural size (max-width 100 %); read while a slider moves, its
    # ticks are larger than the other figures' (issue 30: 12 px)
    assert _tick_px(fig, static_widgets.STATIC_DPI) >= 12.0


@pytest.mark.parametrize("name", ["profile", "apparent_acceleration", "g_load", "integrator_residual"])
def test_reference_flight_figures_keep_ticks_readable(flight, name):
    matplotlib.use("Agg")
    fig = figures.build(f"reference_flight.{name}", flight)
    assert _tick_px(fig) >= MIN_TICK_PX


def test_correction_factors_norm_row_is_the_table_ratio(result):
    from gspnav.display.figures.injection_correction import correction_factors
    rows = {(r["quantity"], r["axis"]): r for r in correction_factors(result)}
    assert len(rows) == 8
    table = {r["curve"]: r for r in result.table}
    assert rows["dr", "norm"]["end"] == pytest.approx(table["inertial"]["end_dr_m"] / table["correction"]["end_dr_m"])
    assert rows["dv", "norm"]["end"] == pytest.approx(table["inertial"]["end_dv_mps"]
                                                      / table["correction"]["end_dv_mps"])
    # the peak after t_c of the inertial curve bounds its end value, so the peak ratio is finite and positive
    assert all(r["peak"] > 0 and r["end"] > 0 for r in rows.values())


def test_reduction_markdown_is_a_table_with_one_row_per_input_row(result):
    from gspnav.display.tables import reduction_markdown
    rows = [dict(r, scenario=result.scenario, variant=result.variant) for r in result.table]
    md = reduction_markdown(rows).splitlines()
    assert len(md) == 2 + len(rows)
    n_cols = md[0].count(" | ") + 1
    # escaped pipes in the header do not split cells: every line has the same number of cells
    assert all(line.replace("\\|", "").count("|") == n_cols + 1 for line in md)
    assert len(reduction_markdown(rows, curves=("compensated",)).splitlines()) == 3


def test_observability_degree_legends_cover_no_curve():
    """Issue 30, item 7: no legend over data.  Ratios over their whole range [0, 1] — curves at 1
    throughout, falling at once to 0, falling slowly — and no vertex of any curve under a legend."""
    from gspnav.display.plots.analysis import plot_observability_degree
    t = np.linspace(0.0, 528.0, 400)
    shapes = [np.ones_like(t), np.where(t > 1.0, 0.0, 1.0), 1.0 - t / t[-1], np.exp(-t / 30.0)]
    ratio = np.stack([shapes[i % len(shapes)] for i in range(len(errors.PARAMETER_NAMES))], axis=1)
    fig = plot_observability_degree(t, ratio, errors.GROUPS, errors.PARAMETER_NAMES, errors.PARAMETER_LATEX)
    assert sum(ax.get_legend() is not None for ax in fig.axes) == len(errors.GROUPS)
    assert legibility.layout_faults(fig)["hidden_points"] == {}
