"""Tests of gspnav.display.widgets: the dashboard's update function, its validation and its wiring."""

import struct
from dataclasses import replace

import ipywidgets as W
import matplotlib.pyplot as plt
import numpy as np
import pytest

from gspnav.model import errors
from gspnav.experiments import scenarios
from gspnav.display import widgets
from gspnav.model.flight import load_reference


#: Two groups keep the figures small (the estimates figure has a panel per injected parameter).
GROUPS2 = ("initial_attitude", "accel_misalignment")


def S(**kw):
    return widgets.State(**{"groups": GROUPS2, **kw})


@pytest.fixture(scope="module")
def flight():
    return load_reference()


def _png_size(png):
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", png[16:24])


def test_update_returns_two_figures_and_the_table(flight):
    fig, fig_est, table = widgets.update(S(), flight)
    try:
        assert fig.axes and fig_est.axes
        # the table is that of the same experiment run directly, without the widgets' workbench
        direct = scenarios.run_scenario(flight, "attitude+misalignment", "consistent", 295.5)
        assert table == scenarios.format_table(direct)
        for curve in ("inertial", "correction", "compensated"):
            assert curve in table
    finally:
        plt.close(fig)
        plt.close(fig_est)


def test_changing_the_correction_time_changes_the_curves_and_the_table(flight):
    a, b = S(t_correction_s=295.5), S(t_correction_s=200.0)
    ra, rb = widgets.compute(a, flight), widgets.compute(b, flight)
    # before the earlier correction the curves coincide, after it "correction" differs
    n200 = np.searchsorted(flight.t, 200.0)
    np.testing.assert_array_equal(ra.dr[1, :n200 - 1], rb.dr[1, :n200 - 1])
    assert not np.allclose(ra.dr[1, -1], rb.dr[1, -1])
    # the inertial curve does not depend on the correction time
    np.testing.assert_array_equal(ra.dr[0], rb.dr[0])
    out_a, out_b = widgets.render(a, flight), widgets.render(b, flight)
    assert out_a.table != out_b.table
    assert out_a.figure_png != out_b.figure_png
    assert out_a.estimates_png != out_b.estimates_png    # fewer filter updates before 200 s


def test_render_is_deterministic_png(flight):
    s = S(t_correction_s=250.0)
    a, b = widgets.render(s, flight), widgets.render(s, flight)
    assert a == b
    w, h = _png_size(a.figure_png)
    assert w > 100 and h > 100
    assert b"Software" not in a.figure_png


def test_quantity_changes_only_the_curve_figure(flight):
    a = widgets.render(S(quantity="dr"), flight)
    b = widgets.render(S(quantity="dv"), flight)
    assert a.figure_png != b.figure_png
    assert a.estimates_png == b.estimates_png and a.table == b.table


def test_magnitude_scales_the_injected_errors(flight):
    r1 = widgets.compute(S(sigma_multiplier=1.0), flight)
    r2 = widgets.compute(S(sigma_multiplier=2.0), flight)
    assert abs(r2.table[0]["end_dr_m"] / r1.table[0]["end_dr_m"] - 2.0) < 0.05


def test_random_draw_is_seeded(flight):
    a = widgets.compute(S(random_draw=True, seed=3), flight)
    b = widgets.compute(S(random_draw=True, seed=3, t_correction_s=200.0), flight)
    c = widgets.compute(S(random_draw=True, seed=4), flight)
    # the draw is the seeded draw of the scenario's parameters, whatever the correction time
    _, p3 = scenarios.scenario_errors(S().parameter_names(), random_seed=3)
    np.testing.assert_array_equal(a.p, p3)
    np.testing.assert_array_equal(b.p, p3)
    assert np.count_nonzero(p3) == len(S().parameter_names())
    assert not np.array_equal(a.p, c.p) and a.table != c.table


def test_results_do_not_depend_on_what_the_workbench_computed_before(flight):
    s = S(t_correction_s=250.0, R_scale=3.0)
    fresh = widgets.Workbench(flight).compute(s)
    bench = widgets.Workbench(flight, max_prepared=2)
    for other in (S(), S(variant="listing"), S(R_scale=10.0), S(P0_scale=0.5, t_correction_s=120.0)):
        bench.compute(other)
    again = bench.compute(s)
    for name in ("dr", "dv", "estimate_history", "sigma_history", "gains", "nis", "P"):
        np.testing.assert_array_equal(getattr(again, name), getattr(fresh, name), err_msg=name)
    assert len(bench._prepared) == 2                 # bounded


def test_results_handed_out_are_read_only(flight):
    bench = widgets.Workbench(flight)
    r = bench.compute(S())
    end = r.table[2]["end_dr_m"]
    for name in ("dr", "dv", "p", "normalizer", "estimate", "gains", "P", "H", "R", "t"):
        with pytest.raises(ValueError, match="read-only"):
            getattr(r, name)[...] = 0.0
    with pytest.raises(TypeError):
        r.table[2]["end_dr_m"] = 0.0
    assert bench.compute(S()).table[2]["end_dr_m"] == end


def test_parameter_names_follow_the_groups():
    s = widgets.State(groups=("bias", "initial_attitude"))
    assert widgets.validate(s).groups == ("initial_attitude", "bias")
    assert widgets.validate(s).parameter_names() == (errors.GROUPS["initial_attitude"]["names"]
                                                     + errors.GROUPS["bias"]["names"])
    for name, names in scenarios.THESIS_SCENARIOS.items():
        assert set(widgets.State(groups=widgets.groups_of(name)).parameter_names()) == set(names)


@pytest.mark.parametrize("field, value, words", [
    ("t_correction_s", 10.0, "correction time (t_correction_s)"),
    ("t_correction_s", 1e4, "correction time (t_correction_s)"),
    ("t_correction_s", float("nan"), "correction time (t_correction_s)"),
    ("sigma_multiplier", 7.0, "error magnitude (sigma_multiplier)"),
    ("gnss_sigma_r_m", -1.0, "GNSS σ_r (gnss_sigma_r_m)"),
    ("gnss_sigma_v_mps", -0.1, "GNSS σ_v (gnss_sigma_v_mps)"),
    ("R_scale", 0.0, "filter R scale (R_scale)"),
    ("P0_scale", 1e9, "filter P0 scale (P0_scale)"),
    ("seed", -1, "random seed (seed)"),
    ("seed", 1.5, "random seed (seed)"),
    ("variant", "sloppy", "compensation variant (variant)"),
    ("quantity", "dx", "quantity shown (quantity)"),
    ("groups", (), "error groups (groups)"),
    ("groups", ("gyro",), "error groups (groups)"),
    ("random_draw", "yes", "random draw (random_draw)"),
    ("R_scale", "1", "filter R scale (R_scale)"),
])
def test_bad_values_are_rejected_naming_the_control(flight, field, value, words):
    with pytest.raises(ValueError) as exc:
        widgets.update(replace(S(), **{field: value}), flight)
    assert words in str(exc.value)


def test_correction_time_limited_to_the_flight(flight):
    lo, hi = widgets.limits(flight)
    assert lo == widgets.T_CORRECTION_RANGE_S[0] and hi <= flight.t[-1]
    with pytest.raises(ValueError, match="t_correction_s"):
        widgets.validate(S(t_correction_s=flight.t[-1] + 1.0), flight)


def test_groups_of_rejects_partial_groups_and_unknown_names():
    with pytest.raises(ValueError, match="scenario"):
        widgets.groups_of("nonsense")
    with pytest.raises(ValueError, match="partly"):
        widgets.groups_of(["alpha0"])
    with pytest.raises(ValueError, match="unknown"):
        widgets.groups_of(["alpha9"])


def test_dashboard_controls_and_callbacks(flight):
    board = widgets.dashboard(flight, scenario="attitude")
    assert isinstance(board, W.Widget)
    assert widgets.controls_state(board) == widgets.validate(
        widgets.State(groups=("initial_attitude",)), flight)
    for name, w in board.controls.items():
        if hasattr(w, "continuous_update"):
            assert w.continuous_update is False, name
    assert board.updates == 1
    png0, table0 = board.figure.value, board.table.value
    assert png0 and "compensated" in table0
    board.controls["t_correction_s"].value = 150.0
    assert board.updates == 2
    assert board.figure.value != png0 and board.table.value != table0
    expected = widgets.render(widgets.controls_state(board), flight)
    assert board.figure.value == expected.figure_png
    assert board.table.value == widgets._table_html(expected.table)


def test_estimates_drawn_only_while_their_panel_is_open(flight):
    board = widgets.dashboard(flight, scenario="attitude")
    assert not widgets.estimates_shown(board) and board.estimates.value == b""
    png = board.figure.value
    board.estimates_panel.selected_index = 0               # open: the estimates are drawn
    assert board.estimates.value == widgets.render(widgets.controls_state(board), flight).estimates_png
    assert board.figure.value == png
    before = board.estimates.value
    board.controls["t_correction_s"].value = 200.0         # open: every update redraws them
    assert board.estimates.value != before
    board.estimates_panel.selected_index = None
    board.controls["t_correction_s"].value = 250.0         # closed: left as they were
    assert board.estimates.value == widgets.render(
        widgets.State(groups=("initial_attitude",), t_correction_s=200.0), flight).estimates_png
    board2 = widgets.dashboard(flight, scenario="attitude", show_estimates=True)
    assert board2.estimates.value


def test_render_draws_what_is_asked(flight):
    s = S(t_correction_s=250.0)
    full = widgets.render(s, flight)
    assert widgets.render(s, flight, estimates=False) == widgets.Rendered(full.figure_png, None, full.table)
    assert widgets.render(s, flight, curves=False) == widgets.Rendered(None, full.estimates_png, full.table)


def test_dashboard_preset_sets_the_groups(flight):
    board = widgets.dashboard(flight, scenario="all")
    board.controls["preset"].value = "five_groups"
    assert set(widgets.controls_state(board).parameter_names()) == set(
        scenarios.THESIS_SCENARIOS["five_groups"])
    assert board.updates == 2                      # one render for the whole preset
    board.group_boxes["bias"].value = False
    assert board.controls["preset"].value == "custom"


def test_dashboard_shows_rejected_input_and_keeps_outputs(flight):
    board = widgets.dashboard(flight, scenario="attitude")
    png = board.figure.value
    board.group_boxes["initial_attitude"].value = False
    assert "error groups (groups)" in board.status.value
    assert board.figure.value == png and board.updates == 1


def test_apply_state_roundtrip(flight):
    board = widgets.dashboard(flight)
    s = widgets.validate(widgets.State(groups=("bias",), sigma_multiplier=2.0, random_draw=True, seed=7,
                                       t_correction_s=200.0, gnss_sigma_r_m=5.0, gnss_sigma_v_mps=0.1,
                                       R_scale=10.0, P0_scale=0.1, variant="listing", quantity="dv"),
                         flight)
    widgets.apply_state(board, s)
    assert widgets.controls_state(board) == s
    assert board.controls["seed"].disabled is False
    assert board.updates == 2


def test_thesis_experiments_keep_their_name(flight):
    for name in scenarios.THESIS_SCENARIOS:
        assert widgets.compute(widgets.State(groups=widgets.groups_of(name)), flight).scenario == name
    assert widgets.compute(widgets.State(groups=("bias",)), flight).scenario == "custom"


# ----------------------------------------------------------------------------- the fast path
def _pixels(png):
    import io

    from PIL import Image
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))


def _full_redraw(bench, state, dpi=widgets.DPI):
    """The dashboard's figure of ``state`` drawn from scratch: a new figure, every artist drawn by savefig."""
    import io

    from gspnav.display import plots
    s = widgets.validate(state, bench.flight)
    fig = plots.ScenarioCurves(s.quantity, stride=widgets.CURVE_STRIDE, dpi=dpi, fixed_layout=True)
    fig.update(bench.compute(s), envelope=bench.envelope(s))
    buf = io.BytesIO()
    fig.figure.savefig(buf, format="rgba", dpi=dpi)
    w, h = fig.figure.canvas.get_width_height()
    return np.frombuffer(buf.getvalue(), np.uint8).reshape(h, w, 4)[:, :, :3]


def test_blitted_figure_has_the_pixels_of_a_full_redraw(flight):
    bench = widgets.Workbench(flight)
    moves = [S(t_correction_s=t) for t in (295.5, 295.0, 294.5, 120.0)] + [S(sigma_multiplier=2.0), S()]
    figure = None
    for s in moves:
        out = widgets.render(s, bench, estimates=False)
        np.testing.assert_array_equal(_pixels(out.figure_png), _full_redraw(bench, s), err_msg=str(s))
        figure = figure or bench.curves_figure("dr")
    assert bench.curves_figure("dr") is figure                    # one persistent figure, redrawn
    assert len(figure._backgrounds) == 2                          # magnitudes 1 and 2: two sets of limits


def test_backgrounds_drawn_ahead_are_those_a_move_draws(flight):
    """draw_ahead draws the axes of the neighbouring magnitudes; a move there draws no new axes and
    shows the pixels of a full redraw."""
    bench = widgets.Workbench(flight)
    shown = widgets.validate(S(sigma_multiplier=1.0), flight)
    before = widgets.render(shown, bench, estimates=False).figure_png
    figure = bench.curves_figure("dr")
    limits = figure.limits()
    drawn = 0
    while bench.draw_ahead(shown):
        drawn += 1
    assert drawn == 4 and len(figure._backgrounds) == 3       # t ± 0.5 s; magnitudes 0.75 and 1.25
    assert figure.limits() == limits
    # what is shown is unchanged: the same state draws the same PNG from the kept background
    assert widgets.render(shown, bench, estimates=False).figure_png == before
    for k in (1.25, 0.75):
        s = S(sigma_multiplier=k)
        out = widgets.render(s, bench, estimates=False)
        assert len(figure._backgrounds) == 3                   # found, not drawn
        np.testing.assert_array_equal(_pixels(out.figure_png), _full_redraw(bench, s), err_msg=str(s))
    assert not bench.draw_ahead(widgets.validate(S(sigma_multiplier=1.0), flight))   # nothing missing
    noisy = widgets.validate(S(gnss_sigma_r_m=5.0), flight)
    while bench.draw_ahead(noisy):                              # the times only: no magnitudes
        pass
    assert len(figure._backgrounds) == 3


def test_correction_times_laid_out_ahead_are_those_a_move_draws(flight):
    bench = widgets.Workbench(flight)
    shown = widgets.validate(S(), flight)
    widgets.render(shown, bench, estimates=False)
    while bench.draw_ahead(shown):
        pass
    texts = bench.curves_figure("dr").figure.canvas.get_renderer()._texts
    n = len(texts)
    for t in (shown.t_correction_s - 0.5, shown.t_correction_s + 0.5):
        s = S(t_correction_s=t)
        out = widgets.render(s, bench, estimates=False)
        assert len(texts) == n                                  # laid out ahead: nothing new
        np.testing.assert_array_equal(_pixels(out.figure_png), _full_redraw(bench, s), err_msg=str(s))


def test_dashboard_draws_ahead_while_its_event_loop_is_idle(flight):
    import asyncio

    async def session():
        board = widgets.dashboard(flight, state=S())        # built inside a running loop, as in a kernel
        figure = board.workbench.curves_figure("dr")
        assert len(figure._backgrounds) == 1
        for _ in range(200):                                 # at most 10 s
            await asyncio.sleep(0.05)
            if board._draw_ahead is None:
                break
        return len(figure._backgrounds)

    assert asyncio.run(session()) == 3                        # and t ± 0.5 s laid out
    board = widgets.dashboard(flight, state=S())            # no event loop: nothing scheduled
    assert getattr(board, "_draw_ahead", None) is None
    assert len(board.workbench.curves_figure("dr")._backgrounds) == 1


def test_neighbours_are_one_step_away_the_slider_moved_last_first(flight):
    bench = widgets.Workbench(flight)
    shown = widgets.validate(S(t_correction_s=200.0, sigma_multiplier=1.0), flight)

    def steps(previous=None, state=shown):
        return [(n.t_correction_s, n.sigma_multiplier) for n in bench.neighbours(state, previous)]

    assert steps() == [(200.5, 1.0), (199.5, 1.0), (200.0, 1.25), (200.0, 0.75)]
    assert steps(replace(shown, t_correction_s=200.5)) == [(199.5, 1.0), (200.5, 1.0), (200.0, 1.25), (200.0, 0.75)]
    assert steps(replace(shown, sigma_multiplier=1.25)) == [(200.0, 0.75), (200.0, 1.25), (200.5, 1.0), (199.5, 1.0)]
    assert steps(replace(shown, sigma_multiplier=0.75)) == [(200.0, 1.25), (200.0, 0.75), (200.5, 1.0), (199.5, 1.0)]
    t_lo, t_hi = widgets.limits(flight)
    edge = widgets.validate(S(t_correction_s=t_hi, sigma_multiplier=3.0), flight)
    assert steps(state=edge) == [(t_hi - 0.5, 3.0), (t_hi, 2.75)]            # nothing beyond the ranges
    assert all(n == widgets.validate(n, flight) for n in bench.neighbours(shown))


def test_frames_rendered_ahead_are_those_rendered_fresh(flight):
    """A move of one step finds its frame rendered ahead: the bytes any workbench renders for it."""
    bench = widgets.Workbench(flight)
    shown = widgets.validate(S(), flight)
    first = widgets.render(shown, bench, estimates=False)
    assert not first.reused and widgets.render(shown, bench, estimates=False).reused   # kept
    rendered = 0
    while bench.render_ahead(shown):
        rendered += 1
    assert rendered == 4 and not bench.render_ahead(shown)
    for n in bench.neighbours(shown):
        out = widgets.render(n, bench, estimates=False)
        fresh = widgets.render(n, widgets.Workbench(flight), estimates=False)
        assert out.reused and not fresh.reused, n
        assert (out.figure_png, out.table) == (fresh.figure_png, fresh.table), n
    # with the estimates every move computes (they are not kept)
    assert not widgets.render(bench.neighbours(shown)[0], bench).reused
    bench.MAX_FRAMES = 2                                       # the oldest frames are dropped
    widgets.render(S(t_correction_s=100.0), bench, estimates=False)
    assert len(bench._frames) == 2 and bench.frame(shown) is None


def test_a_move_after_idle_sends_the_frame_rendered_ahead(flight):
    import asyncio

    async def session():
        board = widgets.dashboard(flight, state=S())
        for _ in range(400):                                 # at most 20 s
            await asyncio.sleep(0.05)
            if board._draw_ahead is None:
                break
        frames = [board.workbench.frame(n) for n in board.workbench.neighbours(board.shown_state)]
        board.controls["t_correction_s"].value = 296.0         # one step later
        return board, frames

    board, frames = asyncio.run(session())
    assert all(f is not None for f in frames)
    assert board.figure.value == frames[0].figure_png
    assert board.previous_state.t_correction_s == 295.5 and board.shown_state.t_correction_s == 296.0
    fresh = widgets.render(S(t_correction_s=296.0), flight, estimates=False)
    assert board.figure.value == fresh.figure_png and board.table.value == widgets._table_html(fresh.table)


def test_magnitude_from_the_browser_is_the_one_drawn_ahead(flight):
    """The browser's slider arithmetic leaves last-digit errors (1.2500000000000004): the state the
    dashboard reads is on the slider's grid, whose neighbours draw_ahead drew."""
    board = widgets.dashboard(flight, state=S())
    board._quiet = True                                     # set the control without a callback
    board.controls["sigma_multiplier"].value = 1.25 + 4e-16
    assert widgets.controls_state(board).sigma_multiplier == 1.25
    bench, shown = board.workbench, widgets.validate(S(), flight)
    while bench.draw_ahead(shown):
        pass
    figure = bench.curves_figure("dr")
    n = len(figure._backgrounds)
    widgets.render(widgets.controls_state(board), bench, estimates=False)
    assert len(figure._backgrounds) == n                   # its axes were drawn ahead


def test_fixed_layout_draws_only_the_curves_marks_and_time_over_the_background():
    from gspnav.display import plots
    fig = plots.ScenarioCurves("dr", blit=True, fixed_layout=True)
    moving = fig._moving()
    assert {type(a).__name__ for a in moving} == {"Line2D", "Text"}
    assert [a for a in moving if type(a).__name__ == "Text"] == [fig._time_text]
    assert all(a.get_animated() for a in moving)
    assert fig.axes[0].get_legend() is None and len(fig.figure.legends) == 1


def test_fixed_title_keeps_the_words_of_the_book_title(flight):
    from gspnav.display import plots
    bench = widgets.Workbench(flight)
    s = widgets.validate(S(t_correction_s=123.5, variant="listing"), flight)
    result = bench.compute(s)
    fig = plots.ScenarioCurves("dr", fixed_layout=True)
    fig.update(result)
    line1, line2 = plots.scenario_title(result, "dr").split("\n")
    assert fig._title.get_text() == line1
    assert fig._title_prefix.get_text() + fig._time_text.get_text() == line2
    assert fig._time_text.get_text() == " 123.5 s"


def test_figure_after_moves_equals_the_figure_drawn_fresh(flight):
    final = S(t_correction_s=200.0, sigma_multiplier=-1.5)
    bench = widgets.Workbench(flight)
    for s in (S(variant="listing"), S(t_correction_s=450.0), S(sigma_multiplier=3.0), S(quantity="dv"),
              S(groups=("bias",)), S(sigma_multiplier=-1.5), S(t_correction_s=201.0, sigma_multiplier=-1.5)):
        widgets.render(s, bench, estimates=False)
    assert widgets.render(final, bench) == widgets.render(final, widgets.Workbench(flight))


def test_axis_limits_do_not_follow_the_correction_time_and_never_clip(flight):
    bench = widgets.Workbench(flight)
    seen = set()
    for t in np.arange(60.0, 490.0, 17.5):
        s = widgets.validate(S(t_correction_s=float(t)), flight)
        fig = bench.curves_figure("dr")
        result = bench.compute(s)
        fig.update(result, envelope=bench.envelope(s))
        seen.add(fig.limits())
        for k, (_, (lo, hi)) in enumerate(fig.limits()):
            assert lo <= result.dr[:, :, k].min() and result.dr[:, :, k].max() <= hi
    assert len(seen) == 1                          # the axes are drawn once for the whole slider


def test_envelope_scales_with_the_magnitude(flight):
    bench = widgets.Workbench(flight)
    one = bench.envelope(widgets.validate(S(), flight))
    np.testing.assert_allclose(bench.envelope(widgets.validate(S(sigma_multiplier=-2.0), flight)),
                               -2.0 * one[:, ::-1])
    # the magnitude-1 curves at every correction time of the envelope, scaled, are inside it
    r = bench.compute(widgets.validate(S(sigma_multiplier=-2.0, t_correction_s=widgets.limits(flight)[1]),
                                       flight))
    env = bench.envelope(widgets.validate(S(sigma_multiplier=-2.0), flight))
    assert np.all(r.dr.min(axis=(0, 1)) >= env[:, 0]) and np.all(r.dr.max(axis=(0, 1)) <= env[:, 1])


@pytest.mark.parametrize("deflate", ["default", "zlib"])
def test_png_bytes_round_trip(deflate, monkeypatch):
    import io
    import zlib

    from PIL import Image
    if deflate == "zlib":                          # the encoder where isal is not installed
        monkeypatch.setattr(widgets, "_deflate", zlib)
    rng = np.random.default_rng(0)
    rgba = rng.integers(0, 256, (7, 5, 4), dtype=np.uint8)
    png = widgets.png_bytes(rgba[:, ::-1])         # a non-contiguous view as well
    np.testing.assert_array_equal(np.asarray(Image.open(io.BytesIO(png))), rgba[:, ::-1])


def test_render_reports_its_phases(flight):
    timings = {}
    widgets.render(S(), widgets.Workbench(flight), estimates=False, timings=timings)
    assert set(timings) == {"compute", "limits", "draw", "encode", "estimates", "table"}
    assert all(v >= 0.0 for v in timings.values())
