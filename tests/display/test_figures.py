"""The registry of the book's figures and tables (gspnav.display.figures): coverage, write, command line."""

import html
import importlib.util
import json
from collections import Counter
from pathlib import Path

import matplotlib
import pytest
from matplotlib.figure import Figure

from gspnav.__main__ import main as gspnav_main
from gspnav.base import io
from gspnav.display import figures
from gspnav.display.figures import context, kalman_estimation, legibility
from gspnav.experiments import scenarios

ROOT = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("colour_vision", ROOT / "tests" / "oracles" / "colour_vision.py")
colour_vision = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(colour_vision)
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
#: A small subset with every kind of entry (figure, Markdown table, text table), quick to build.
SUBSET = ["reference_flight.g_load", "error_model.bias", "kalman_estimation.nis", "errata.categories"]


def _stored_outputs(chapter):
    """The stored outputs of a chapter notebook: figure reprs, Markdown, stream text, HTML."""
    nb = json.loads((ROOT / "notebooks" / f"{chapter}.ipynb").read_text(encoding="utf-8"))
    out = {"png": [], "markdown": [], "stream": "", "html": ""}
    for cell in nb["cells"]:
        for o in cell.get("outputs", []):
            data = o.get("data", {})
            if "image/png" in data:
                out["png"].append("".join(data["text/plain"]))
            if "text/markdown" in data:
                out["markdown"].append("".join(data["text/markdown"]))
            if "text/html" in data:
                out["html"] += "".join(data["text/html"])
            if o["output_type"] == "stream":
                out["stream"] += "".join(o["text"])
    return out


#: Runs of each Monte Carlo experiment in the unit test (the chapter's 1000 are checked by nbval,
#: whose notebook calls the same builders).
MC_RUNS_SMALL = 40
#: Entries whose text depends on the number of Monte Carlo runs: compared in form only here.
RUN_COUNT_DEPENDENT = {"montecarlo.summary", "montecarlo.consistency"}


@pytest.fixture(scope="module")
def built(flight):
    """Every entry built once, all from one :class:`gspnav.display.figures.context.Context` (small Monte Carlo)."""
    out = {}
    ctx = context.Context(flight, mc_runs=MC_RUNS_SMALL, workers=1)
    with matplotlib.rc_context({"figure.max_open_warning": 0}):
        for name, entry in figures.FIGURES.items():
            out[name] = entry.builder(ctx)
    yield out
    import matplotlib.pyplot as plt
    for obj in out.values():
        if isinstance(obj, Figure):
            plt.close(obj)


def test_registry_is_read_only_and_well_formed():
    with pytest.raises(TypeError):
        figures.FIGURES["x.y"] = None
    assert set(e.chapter for e in figures.FIGURES.values()) == set(context.CHAPTERS)
    for name, e in figures.FIGURES.items():
        chapter, short = name.split(".")
        assert e.name == name and e.chapter == chapter and short and e.kind in context.KINDS
        assert e.description and "\n" not in e.description and callable(e.builder)
        assert (ROOT / "notebooks" / f"{chapter}.ipynb").exists()
    chapters = [e.chapter for e in figures.FIGURES.values()]
    assert chapters == sorted(chapters, key=context.CHAPTERS.index), "registry not in book order"


@pytest.mark.parametrize("chapter", context.CHAPTERS)
def test_at_least_one_figure_entry_per_stored_image(chapter):
    n_png = len(_stored_outputs(chapter)["png"])
    n_fig = sum(1 for e in figures.FIGURES.values() if e.chapter == chapter and e.kind == "figure")
    assert n_fig >= n_png


@pytest.mark.parametrize("chapter", context.CHAPTERS)
def test_registry_reproduces_the_stored_outputs(chapter, built):
    """Every stored image has a built figure of the same size and axes count; every stored Markdown
    table is the output of an entry; every table entry is shown by the chapter, character for character."""
    stored = _stored_outputs(chapter)
    mine = {n: v for n, v in built.items() if figures.FIGURES[n].chapter == chapter}
    for n, v in mine.items():
        kind = figures.FIGURES[n].kind
        assert isinstance(v, Figure) if kind == "figure" else isinstance(v, str), n
    figs = Counter(repr(v) for n, v in mine.items() if figures.FIGURES[n].kind == "figure")
    assert not Counter(stored["png"]) - figs, "stored images without a figure entry of that size"
    md = {v for n, v in mine.items() if figures.FIGURES[n].kind == "markdown" and n not in RUN_COUNT_DEPENDENT}
    heads = {v.splitlines()[0] for n, v in mine.items() if n in RUN_COUNT_DEPENDENT}
    missing = [m for m in stored["markdown"] if m not in md and m.splitlines()[0] not in heads]
    assert missing == [], "stored Markdown tables missing from the registry"
    for n, v in mine.items():
        kind = figures.FIGURES[n].kind
        if n in RUN_COUNT_DEPENDENT:
            # same table (header row) as the chapter's; its numbers at 1000 runs are nbval's to check
            assert v.splitlines()[0] in [m.splitlines()[0] for m in stored["markdown"]], n
            assert f"| {MC_RUNS_SMALL} |" in v, n
        elif kind == "markdown":
            assert v in stored["markdown"], n
        elif kind == "text":
            # printed tables, or the table of a kernel-free slider's default frame (in its HTML)
            assert v in stored["stream"] or html.escape(v) in stored["html"], n


def test_every_figure_is_readable_with_protanopia_and_deuteranopia(built):
    """Two curves of one axes told apart by colour alone stay ``colour_vision.MIN_DIFFERENCE`` (ΔE00)
    apart for a protanope and a deuteranope, in every figure of the registry (issue 31, item 4)."""
    close = {n: colour_vision.close_pairs(v) for n, v in built.items() if isinstance(v, Figure)}
    assert {n: pairs for n, pairs in close.items() if pairs} == {}


#: The book's column at the reference window (px).
COLUMN_PX = 784


def smallest_text_px(fig, column_px=COLUMN_PX):
    """The smallest text of ``fig`` in pixels as the book shows it: its size in points
    (:func:`~gspnav.display.figures.legibility.smallest_text_pt`) at the figure's dpi (the
    chapters' PNGs), scaled down to the column when the PNG is wider than it."""
    return (legibility.smallest_text_pt(fig) * fig.dpi / 72.0
            * min(1.0, column_px / (fig.get_figwidth() * fig.dpi)))


def test_every_figure_s_smallest_text_is_legible_at_the_column_width(built):
    """Issue 30, item 7: no text of a figure (labels, ticks, legends, annotations) under 9 px as
    displayed in the book's 784-px column."""
    small = {n: round(px, 2) for n, v in built.items() if isinstance(v, Figure)
             and (px := smallest_text_px(v)) < legibility.MIN_TEXT_PX}
    assert small == {}


def test_the_recorded_text_sizes_are_the_registry_s(built):
    """``data/figures/text_sizes.json`` (what the render check reads) is the record of the
    registry's figures as they are built now: every figure, its label, smallest size, dpi and width
    (regenerate it with ``python tools/record_figure_text.py``)."""
    committed = legibility.load()
    mine = legibility.record_of(built)
    assert {k: dict(v) for k, v in committed["figures"].items()} == mine
    assert dict(committed["min_text_px"]) == {"figure": legibility.MIN_TEXT_PX,
                                              "frames": legibility.FRAME_MIN_TEXT_PX}
    assert committed["min_frame_width_px"] == legibility.FRAME_MIN_WIDTH_PX
    assert json.loads(legibility.render(built))["figures"] == mine
    assert len(mine) == sum(e.kind == "figure" for e in figures.FIGURES.values())


def test_no_legend_hides_a_curve_and_no_text_overlaps_another(built):
    """Issue 30, item 7: no legend over data, no overlapping labels.  Every figure of the registry
    laid out as the book draws it: no vertex of any curve under a legend (an axes' own or the
    figure's), no two drawn texts (labels, ticks, titles, legends, annotations) over each other."""
    faults = {n: legibility.layout_faults(v) for n, v in built.items() if isinstance(v, Figure)}
    assert {n: f for n, f in faults.items() if f["hidden_points"] or f["overlapping_texts"]} == {}


def test_the_layout_measure_sees_a_legend_over_a_curve_and_texts_over_each_other():
    fig = Figure(figsize=(6.0, 3.0), dpi=100)
    ax = fig.subplots()
    ax.plot([0.0, 1.0], [0.0, 1.0], label="rising")
    ax.plot([0.0, 1.0], [1.0, 1.0], label="flat at the top")
    ax.legend(loc="upper right")
    assert legibility.layout_faults(fig) == {"hidden_points": {"axes 0": 2}, "overlapping_texts": []}
    ax.get_legend().remove()
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.legend(loc="center")                                            # the centre: no vertex there
    assert legibility.layout_faults(fig) == {"hidden_points": {}, "overlapping_texts": []}
    ax.plot([0.5], [0.5], "o", label="a point in the middle")
    assert legibility.layout_faults(fig)["hidden_points"] == {"figure legend 0": 1}
    ax.text(0.1, 0.8, "a note")
    ax.text(0.12, 0.8, "another note")
    assert [(a, b) for a, b, _, _ in legibility.layout_faults(fig)["overlapping_texts"]] == [("a note", "another note")]
    # a tick beyond the limits keeps a label that is not drawn: a text in its place overlaps nothing
    ax.set_yticks([0.0, 0.5, 1.0, 1.08])
    ax.set_ylim(0.0, 1.0)
    ax.text(-0.03, 1.08, "1.08", transform=ax.get_yaxis_transform(), ha="right", va="center")
    assert len(legibility.layout_faults(fig)["overlapping_texts"]) == 1


def test_the_sliders_frames_are_column_wide_with_a_larger_type(built):
    """The frames are drawn at ``static_widgets.STATIC_DPI``: as wide as the column (shown at that
    size, not scaled down) and every text at least 12 px high."""
    from gspnav.display import static_widgets
    dpi = static_widgets.STATIC_DPI
    for name in legibility.SLIDER_FRAMES:
        fig = built[name]
        width_px = fig.get_figwidth() * dpi
        assert legibility.FRAME_MIN_WIDTH_PX <= width_px <= COLUMN_PX, (name, width_px)
        assert legibility.smallest_text_pt(fig) * dpi / 72.0 >= legibility.FRAME_MIN_TEXT_PX, name


def test_the_font_measure_sees_a_small_text_and_the_column_s_scale():
    fig = Figure(figsize=(7.0, 3.0), dpi=100)
    ax = fig.subplots()
    ax.plot([0, 1], [0, 1])
    ax.set_title("title", fontsize=12)
    assert smallest_text_px(fig) >= legibility.MIN_TEXT_PX                 # 700 px: shown as it is
    ax.text(0.5, 0.5, "a note", fontsize=6)
    assert smallest_text_px(fig) == pytest.approx(6 * 100 / 72) and 6 * 100 / 72 < legibility.MIN_TEXT_PX
    fig.set_figwidth(15.68)                                                  # 1568 px: shown at half
    assert smallest_text_px(fig) == pytest.approx(6 * 100 / 72 / 2)


def test_write_subset_atomic_valid_and_deterministic(tmp_path, flight, monkeypatch):
    written = []
    real = io.atomic_write_bytes
    monkeypatch.setattr(io, "atomic_write_bytes", lambda path, data: (written.append(Path(path)), real(path, data)))
    seen = []
    a = figures.write(tmp_path / "a", SUBSET, flight=flight, dpi=50,
                      progress=lambda k, n, e, p, s: seen.append((k, n, e.name, p)))
    b = figures.write(tmp_path / "b", reversed(SUBSET), flight=flight, dpi=50)
    assert [p.name for p in a] == [f"{n}.png" if figures.FIGURES[n].kind == "figure" else f"{n}.md"
                                   for n in SUBSET] + ["index.md", "manifest.json"]
    assert [p.name for p in a] == [p.name for p in b]
    assert set(written) == set(a) | set(b), "every file goes through gspnav.base.io.atomic_write_bytes"
    assert [s[:3] for s in seen] == [(k, len(SUBSET), n) for k, n in enumerate(SUBSET, 1)]
    for pa, pb in zip(a, b):
        assert pa.read_bytes() == pb.read_bytes(), f"{pa.name} differs between two runs"
    assert sorted(p.name for p in (tmp_path / "a").iterdir()) == sorted(p.name for p in a), "stray files"
    png = (tmp_path / "a" / "reference_flight.g_load.png").read_bytes()
    assert png.startswith(PNG_MAGIC) and b"Software" not in png
    assert (tmp_path / "a" / "error_model.bias.md").read_text(encoding="utf-8").startswith("| listing value |")
    nis = (tmp_path / "a" / "kalman_estimation.nis.md").read_text(encoding="utf-8")
    assert nis.startswith("| GNSS noise") and "mean NIS" in nis
    index = (tmp_path / "a" / "index.md").read_text(encoding="utf-8")
    for n in SUBSET:
        e = figures.FIGURES[n]
        assert f"`{n}`" in index and f"]({e.filename})" in index and e.chapter in index


def test_unknown_names_raise_one_value_error_naming_them(tmp_path):
    with pytest.raises(ValueError) as err:
        figures.write(tmp_path, ["kalman_estimation.nis", "no.such", "nope"])
    msg = str(err.value)
    assert "'no.such'" in msg and "'nope'" in msg and "kalman_estimation.nis" in msg
    assert not any(tmp_path.iterdir()), "nothing is written for a bad selection"
    with pytest.raises(ValueError, match="dpi"):
        figures.write(tmp_path, SUBSET, dpi=0)
    with pytest.raises(ValueError, match="name"):
        figures.build("nope")


def test_chapter_names_select_whole_chapters():
    sel = figures.select(["error_model", "kalman_estimation.nis"])
    assert [e.name for e in sel] == ["error_model.groups", "error_model.presets", "error_model.misprint",
                                     "error_model.bias", "kalman_estimation.nis"]


def test_precomputed_result_of_the_wrong_run_is_refused(flight):
    wrong = scenarios.run_scenario(flight, "attitude", variant="consistent")
    with pytest.raises(ValueError, match="result"):
        kalman_estimation.attitude_gains(flight, result=wrong)


def test_list_prints_the_registry(capsys):
    assert gspnav_main(["figures", "--list"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [ln.split()[0] for ln in lines] == list(figures.FIGURES)


def test_help_exits_zero_and_describes_the_output(capsys):
    with pytest.raises(SystemExit) as ex:
        gspnav_main(["figures", "--help"])
    assert ex.value.code == 0
    text = capsys.readouterr().out
    for word in ("--out", "--only", "--list", "--dpi", ".png", ".md", "index.md"):
        assert word in text


def test_command_line_writes_with_agg(tmp_path, capsys):
    assert gspnav_main(["figures", "--out", str(tmp_path), "--only", "error_model.bias", "errata.gradient",
                        "--dpi", "40"]) == 0
    assert matplotlib.get_backend().lower() == "agg"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["errata.gradient.png", "error_model.bias.md", "index.md",
                                                           "manifest.json"]
    with pytest.raises(SystemExit) as ex:
        gspnav_main(["figures", "--only", "error_model.bias"])          # --out missing
    assert ex.value.code == 2
    with pytest.raises(SystemExit) as ex:
        gspnav_main(["figures", "--out", str(tmp_path), "--only", "bogus"])
    assert ex.value.code == 2 and "bogus" in capsys.readouterr().err


def test_written_figures_name_their_flight_and_code_and_are_800_px_wide(tmp_path, flight):
    """Provenance (issue 26): the manifest's settings and index.md name the flight, the version and the commit;
    at the default resolution a figure is at least 800 px wide; another flight in the folder is refused."""
    import dataclasses

    import gspnav
    from gspnav.model import identity
    paths = figures.write(tmp_path, ["reference_flight.g_load"], flight=flight)
    assert int.from_bytes(paths[0].read_bytes()[16:20], "big") >= 800
    data = json.loads(paths[-1].read_text())
    assert data["settings"] == {"dpi": 100.0, "flight": identity.flight_id(flight)}
    index = paths[-2].read_text(encoding="utf-8")
    assert f"Flight `{identity.flight_id(flight)}`, 100 dpi; gspnav {gspnav.__version__}" in index
    if "commit" in data:
        assert f"commit `{data['commit']}`" in index
    other = dataclasses.replace(flight, wdot=flight.wdot * (1 + 1e-12))
    with pytest.raises(ValueError, match=rf"^out_dir: .* other settings \(flight '{identity.flight_id(flight)}' "
                                         rf"\(asked '{identity.flight_id(other)}'\), see manifest.json\)"):
        figures.write(tmp_path, ["reference_flight.g_load"], flight=other)
    (tmp_path / "manifest.json").write_text('{"settings": [1]}')
    with pytest.raises(ValueError, match=r"^out_dir: .*manifest.json' is not a readable manifest"):
        figures.write(tmp_path, ["reference_flight.g_load"], flight=flight)
