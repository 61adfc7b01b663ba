"""Tests of gspnav.display.static_widgets: the kernel-free sliders embedded in the static book."""

import base64
import io
import json
import re
from dataclasses import replace

import matplotlib.image as mpimg
import matplotlib.pyplot as plt
import numpy as np
import pytest

from gspnav.display import static_widgets, workbench

T_GRID = (200.0, 295.5)
K_GRID = (0.5, 1.0, 2.0)


@pytest.fixture(scope="module")
def grid(flight):
    return static_widgets.frames(flight, scenario="attitude", t_corrections_s=T_GRID,
                                 sigma_multipliers=K_GRID)


def _payload(html):
    m = re.search(r'<script type="application/json" id="([^"]+)-data">(.*?)</script>', html, re.S)
    assert m, "no JSON payload"
    return m.group(1), json.loads(m.group(2))


def test_html_contains_every_frame_and_both_sliders(grid):
    html = static_widgets.slider_html(grid)
    uid, data = _payload(html)
    n = len(T_GRID) * len(K_GRID)
    assert grid.n_frames == n and len(data["frames"]) == n and len(data["tables"]) == n
    assert f'data-frames="{n}"' in html and f'id="{uid}"' in html
    for b64, png in zip(data["frames"], grid.pngs):
        assert base64.b64decode(b64) == png and png.startswith(b"\x89PNG")
    assert len(set(data["frames"])) == n                 # every frame differs
    sliders = re.findall(r'<input type="range" class="(gspnav-static-[tk])" min="0" max="(\d+)"', html)
    assert sliders == [("gspnav-static-t", str(len(T_GRID) - 1)), ("gspnav-static-k", str(len(K_GRID) - 1))]
    assert data["b"] == len(K_GRID)


def test_frames_are_column_wide_palette_pngs_of_the_drawn_pixels(flight, grid):
    """Each frame is a palette PNG (colour type 3) 768 px wide; decoded, it is the full-colour
    drawing of its state within 8 levels on 99.5 % of the pixels (anti-aliased edges aside)."""
    bench = workbench.Workbench(flight)
    state = workbench.validate(grid.state, flight)
    results = [bench.compute(replace(state, t_correction_s=t, sigma_multiplier=k)) for t in T_GRID for k in K_GRID]
    figure = bench.curves_figure(state.quantity, static_widgets.STATIC_DPI)
    envelope = static_widgets.shared_envelope(results, state.quantity)
    for png, result in zip(grid.pngs, results):
        assert png[25] == 3, "colour type 3: a palette"
        drawn = figure.draw_rgba(result, envelope)[..., :3].astype(int)
        got = _pixels(png)[..., :3].astype(int)
        assert got.shape == drawn.shape and got.shape[1] >= 760
        off = np.abs(got - drawn).max(axis=2)
        assert np.mean(off > 8) < 0.005 and off.max() <= 64
    assert grid.png_bytes / grid.n_frames < 30_000


def test_no_external_urls_or_assets(grid):
    html = static_widgets.slider_html(grid)
    assert not re.search(r"https?://|//cdn|<link|\bsrc=\"(?!data:image/png;base64,)", html)


def test_html_is_deterministic(flight, grid):
    again = static_widgets.frames(flight, scenario="attitude", t_corrections_s=T_GRID,
                                  sigma_multipliers=K_GRID)
    assert again.pngs == grid.pngs
    assert static_widgets.slider_html(again) == static_widgets.slider_html(grid)


def test_initial_frame_is_the_thesis_case(grid):
    html = static_widgets.slider_html(grid)
    _, data = _payload(html)
    n0 = 1 * len(K_GRID) + 1                          # 295.5 s, 1 × 3σ
    assert f'data-frame="{n0}"' in html
    assert f'src="data:image/png;base64,{data["frames"][n0]}"' in html


def test_frames_are_ordered_time_major(flight, grid):
    for i, t in enumerate(T_GRID):
        for j, k in enumerate(K_GRID):
            fig, table = workbench.curves(workbench.State(groups=("initial_attitude",), t_correction_s=t,
                                                          sigma_multiplier=k), flight)
            plt.close(fig)
            assert grid.tables[i * len(K_GRID) + j] == table


def _pixels(png):
    return (mpimg.imread(io.BytesIO(png)) * 255).astype(np.uint8)


def test_frames_differ_in_their_curves_only(grid):
    """One figure redrawn for every frame, its limits those of all frames' curves: the tick labels
    and the axis labels (the figure's left margin, 12 % of its width) are the same pixels in every
    frame; the curves (inside the axes) are not."""
    frames = [_pixels(png) for png in grid.pngs]
    margin = int(0.12 * frames[0].shape[1])
    assert all(f.shape == frames[0].shape for f in frames)
    assert all(np.array_equal(f[:, :margin], frames[0][:, :margin]) for f in frames[1:])
    assert all(not np.array_equal(f[:, margin:], frames[0][:, margin:]) for f in frames[1:])


def test_shared_envelope_holds_every_curve(flight):
    results = [workbench.compute(workbench.State(groups=("initial_attitude",), t_correction_s=t,
                                                 sigma_multiplier=k), flight) for t, k in ((200.0, 0.5), (295.5, 2.0))]
    env = static_widgets.shared_envelope(results, "dr")
    assert env.shape == (3, 2)
    for r in results:
        assert np.all(r.dr.min(axis=(0, 1)) >= env[:, 0]) and np.all(r.dr.max(axis=(0, 1)) <= env[:, 1])
    big = results[1].dr
    assert np.allclose(env[:, 1], np.maximum(big.max(axis=(0, 1)), results[0].dr.max(axis=(0, 1))))


def test_frames_share_the_y_limits():
    figs = []
    for scale in (1.0, 5.0):
        fig, axes = plt.subplots(1, 2)
        for ax in axes:
            ax.plot([0, 1], [0, scale])
        figs.append(fig)
    static_widgets._share_ylim(figs)
    for k in range(2):
        assert figs[0].axes[k].get_ylim() == figs[1].axes[k].get_ylim()
        assert figs[0].axes[k].get_ylim()[1] >= 5.0
    for f in figs:
        plt.close(f)


def test_static_dashboard_returns_html(flight):
    out = static_widgets.static_dashboard(flight, scenario="attitude", t_corrections_s=(295.5,),
                                          sigma_multipliers=(1.0, 2.0))
    assert out._repr_html_().startswith('<div class="gspnav-static"')


def test_default_grid_is_modest():
    assert len(static_widgets.T_CORRECTIONS_S) * len(static_widgets.SIGMA_MULTIPLIERS) <= static_widgets.MAX_FRAMES
    assert 295.5 in static_widgets.T_CORRECTIONS_S and 1.0 in static_widgets.SIGMA_MULTIPLIERS


@pytest.mark.parametrize("kw, words", [
    (dict(t_corrections_s=(10.0, 295.5)), "t_corrections_s"),
    (dict(t_corrections_s=(295.5, 200.0)), "t_corrections_s"),
    (dict(t_corrections_s=()), "t_corrections_s"),
    (dict(sigma_multipliers=(1.0, 9.0)), "sigma_multipliers"),
    (dict(t_corrections_s=tuple(range(100, 421, 20)), sigma_multipliers=(0.5, 1.0, 2.0)), "at most"),
])
def test_bad_grids_rejected(flight, kw, words):
    with pytest.raises(ValueError, match=words):
        static_widgets.frames(flight, scenario="attitude", **kw)


def test_left_out_under_voila(flight, monkeypatch):
    monkeypatch.setenv(static_widgets.VOILA_ENV, "http://127.0.0.1:8866/")
    assert static_widgets.in_voila()
    out = static_widgets.static_dashboard(flight)._repr_html_()
    assert "gspnav-static-skipped" in out and "data:image" not in out
    assert "gspnav-static" in static_widgets.static_dashboard(
        flight, t_corrections_s=(295.5,), sigma_multipliers=(1.0,), skip_in_voila=False)._repr_html_()


def test_two_slider_html_is_the_mechanism_for_any_two_parameters():
    """Any chapter's frames (gspnav.experiments.aiding: period × outage) go through the same HTML and script."""
    html = static_widgets.two_slider_html([b"a", b"b", b"c", b"d", b"e", b"f"], list("uvwxyz"), ["p1", "p2", "p3"],
                                          ["o1", "o2"], title="T", fixed="F", a_index=1, b_index=1,
                                          a_name="aiding", b_name="GNSS outage")
    assert 'data-frames="6"' in html and 'data-frame="3"' in html and 'aria-label="GNSS outage"' in html
    assert html == static_widgets.two_slider_html([b"a", b"b", b"c", b"d", b"e", b"f"], list("uvwxyz"),
                                                  ["p1", "p2", "p3"], ["o1", "o2"], title="T", fixed="F",
                                                  a_index=1, b_index=1, a_name="aiding", b_name="GNSS outage")
    with pytest.raises(ValueError, match="^pngs, tables:"):
        static_widgets.two_slider_html([b"a"], ["u"], ["p1", "p2"], ["o1"], title="T", fixed="F")
