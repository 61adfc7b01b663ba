"""Kernel-free sliders for the static book: precomputed frames behind two HTML range sliders.

The static HTML book has no kernel, so an ipywidgets slider there cannot recompute
anything.  This module precomputes the dashboard's three-curve figure and reduction table (the live
dashboard's own figure, :meth:`gspnav.display.workbench.Workbench.curves_figure`, redrawn by
blitting: one background for every frame) over a grid of
two parameters — the correction time and the error magnitude — and embeds them as base64
PNGs with two ``<input type="range">`` sliders and a few lines of vanilla JavaScript that
swap the image and the table.  No external asset, no network request.

The HTML is deterministic (PNG without software/date metadata at a fixed dpi, element ids
from a hash of the content), so nbval's comparison of the stored ``text/html`` output holds
on re-execution.  The frames are drawn at :data:`STATIC_DPI` (an 8-inch figure 768 pixels wide,
its 10-point labels 13 pixels high: they are read while a slider moves) and stored as palette
PNGs (:func:`frame_pngs`: a third of the bytes of the full-colour image).

All frames share their axis limits (those of every frame's curves together,
:func:`shared_envelope`), so moving the magnitude slider shows the curves grow instead of only
relabelling the axis, and nothing but the curves moves from one frame to the next.
"""

import base64
import hashlib
import html
import io
import json
import os
from dataclasses import dataclass, replace

import numpy as np
from IPython.display import HTML

from gspnav.display import workbench as _workbench
from gspnav.experiments import scenarios as _scenarios
from gspnav.model import errors as _errors

#: Default grid of correction times, s (the thesis's 295.5 s included).
T_CORRECTIONS_S = (100.0, 150.0, 200.0, 250.0, 295.5, 350.0, 400.0, 450.0)
#: Default grid of error magnitudes, × 3σ of the listing preset.
SIGMA_MULTIPLIERS = (0.5, 1.0, 1.5, 2.0, 3.0)
#: Resolution of the embedded frames, dpi: the frames' 8-inch figures are 768 pixels wide, at
#: least 760 as the book's column shows them (issue 30: read while a slider moves, they need a
#: larger type than the book's other figures); their smallest text, 9 points, is 12 pixels high.
STATIC_DPI = 96
#: Colours of the frames' palette (:func:`frame_pngs`).
FRAME_COLOURS = 256
#: Upper bounds of the embedded content.
MAX_FRAMES = 40
#: Upper bound of the size of the embedded content, bytes.
MAX_BYTES = 3_000_000


@dataclass(frozen=True)
class FrameGrid:
    """Precomputed frames over a grid of correction times × error magnitudes.

    Attributes
    ----------
    t_corrections_s : tuple of float, length A
    sigma_multipliers : tuple of float, length B
    pngs : tuple of bytes, length A·B
        Frame ``i·B + j`` is correction time ``i`` and magnitude ``j``.
    tables : tuple of str, length A·B
    state : gspnav.display.workbench.State
        The other controls (fixed for every frame).
    """

    t_corrections_s: tuple
    sigma_multipliers: tuple
    pngs: tuple
    tables: tuple
    state: object

    @property
    def n_frames(self):
        """Number of frames A·B."""
        return len(self.pngs)

    @property
    def png_bytes(self):
        """Total size of the PNG frames, bytes (base64 adds a third)."""
        return sum(len(p) for p in self.pngs)


def frame_pngs(images):
    """PNG bytes of precomputed frames, their colours reduced to one palette.

    A frame of the three-curve figure has about 1800 colours, nearly all of them the
    anti-aliased edges of its lines and letters.  Pillow's median cut, over all the frames
    together, chooses :data:`FRAME_COLOURS` of them; every frame is mapped onto that one palette
    without dithering, so that a pixel that is the same in two frames (an axis label, a tick) is
    the same in their PNGs, and each PNG is a third as large (19 kB against 61 kB for the RGBA
    PNG of the same 768 × 614 pixels): a page carries 40 frames at the book's column width.
    Deflated at zlib's default level (Pillow's ``optimize`` would save 12 % of the bytes for
    twice the time: 1.5 s against 0.75 s for the dashboard's 40 frames).  Deterministic: the same
    pixels give the same bytes.

    Parameters
    ----------
    images : sequence of ndarray of shape (H, W, 3 or 4), uint8, or of bytes
        The frames' pixels (RGB or opaque RGBA), or PNGs of them; all of one size.

    Returns
    -------
    tuple of bytes
    """
    from PIL import Image
    rgb = [np.asarray(Image.open(io.BytesIO(im)).convert("RGB")) if isinstance(im, (bytes, bytearray))
           else np.ascontiguousarray(np.asarray(im, dtype=np.uint8)[..., :3]) for im in images]
    palette = Image.fromarray(np.concatenate(rgb, axis=0), "RGB").quantize(
        colors=FRAME_COLOURS, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    out = []
    for frame in rgb:
        buf = io.BytesIO()
        Image.fromarray(frame, "RGB").quantize(palette=palette, dither=Image.Dither.NONE).save(buf, format="PNG")
        out.append(buf.getvalue())
    return tuple(out)


def _check_grid(name, values, lo, hi):
    values = tuple(float(v) for v in values)
    if not values:
        raise ValueError(f"{name}: at least one value is required")
    bad = [v for v in values if not lo <= v <= hi]
    if bad:
        raise ValueError(f"{name}: values {bad} outside the allowed range [{lo:g}, {hi:g}]")
    if list(values) != sorted(set(values)):
        raise ValueError(f"{name}: values must be strictly increasing, got {list(values)}")
    return values


def frames(flight=None, *, scenario="all", t_corrections_s=T_CORRECTIONS_S,
           sigma_multipliers=SIGMA_MULTIPLIERS, state=None, dpi=STATIC_DPI):
    """Precompute the frames of the static sliders.

    Parameters
    ----------
    flight : gspnav.model.flight.Flight, gspnav.estimation.prepared.Prepared or Workbench, optional
        Default: the reference flight; a :class:`gspnav.display.workbench.Workbench` is used as it is.
    scenario : str or iterable of str
        Error groups (:func:`gspnav.display.workbench.groups_of`); ignored when ``state`` is given.
    t_corrections_s : sequence of float, length A
        Correction times, s, increasing, inside the flight (:func:`gspnav.display.workbench.limits`).
    sigma_multipliers : sequence of float, length B
        Error magnitudes, × 3σ, increasing.
    state : gspnav.display.workbench.State, optional
        The other controls; its correction time and magnitude are replaced by the grid's.
    dpi : float
        Resolution of the frames.

    Returns
    -------
    FrameGrid

    Raises
    ------
    ValueError
        A grid value outside its control's range, or more than :data:`MAX_FRAMES` frames.
    """
    bench = flight if isinstance(flight, _workbench.Workbench) else _workbench.Workbench(flight)
    flight = bench.flight
    base = state if state is not None else _workbench.State(groups=_workbench.groups_of(scenario))
    lo, hi = _workbench.limits(flight)
    ts = _check_grid("t_corrections_s", t_corrections_s, lo, hi)
    _, slo, shi, _ = _workbench.RANGES["sigma_multiplier"]
    ks = _check_grid("sigma_multipliers", sigma_multipliers, slo, shi)
    if len(ts) * len(ks) > MAX_FRAMES:
        raise ValueError(f"t_corrections_s × sigma_multipliers: {len(ts) * len(ks)} frames, "
                         f"at most {MAX_FRAMES} allowed")
    base = _workbench.validate(base, flight)
    results = [bench.compute(replace(base, t_correction_s=t, sigma_multiplier=k)) for t in ts for k in ks]
    # one figure for every frame (the live dashboard's: fixed layout, redrawn by blitting), its
    # axes limits those of every frame's curves together: the frames differ in their curves only
    figure = bench.curves_figure(base.quantity, dpi)
    envelope = shared_envelope(results, base.quantity)
    pngs = frame_pngs([figure.draw_rgba(r, envelope).copy() for r in results])
    tables = tuple(_scenarios.format_table(r) for r in results)
    return FrameGrid(ts, ks, pngs, tables, base)


def shared_envelope(results, quantity):
    """Per launch axis, the range ``(low, high)`` of ``quantity`` over the three curves of every result.

    Parameters
    ----------
    results : sequence of gspnav.experiments.scenarios.ScenarioResult
    quantity : {"dr", "dv"}

    Returns
    -------
    ndarray, shape (3, 2)
        Given as the ``envelope`` of :meth:`gspnav.display.plots.experiments.ScenarioCurves.update`,
        it gives every frame the same axis limits.
    """
    data = [getattr(r, quantity) for r in results]
    return np.stack([np.min([d.min(axis=(0, 1)) for d in data], axis=0),
                     np.max([d.max(axis=(0, 1)) for d in data], axis=0)], axis=1)


def _share_ylim(figs):
    """Give subplot ``k`` of every figure the union of their y-limits."""
    n_axes = min(len(f.axes) for f in figs)
    for k in range(n_axes):
        axes = [f.axes[k] for f in figs]
        if not all(ax.lines for ax in axes):
            continue
        lims = [ax.get_ylim() for ax in axes]
        lo, hi = min(min(a, b) for a, b in lims), max(max(a, b) for a, b in lims)
        for ax in axes:
            ax.set_ylim(lo, hi)


_SCRIPT = """(function () {
  var root = document.getElementById(%(id)s);
  if (!root || root.dataset.ready) return;
  root.dataset.ready = "1";
  var data = JSON.parse(document.getElementById(%(data_id)s).textContent);
  var a = root.querySelector("input.gspnav-static-t"), b = root.querySelector("input.gspnav-static-k");
  var img = root.querySelector("img.gspnav-static-figure"), pre = root.querySelector("pre.gspnav-static-table");
  var va = root.querySelector(".gspnav-static-t-value"), vb = root.querySelector(".gspnav-static-k-value");
  function show() {
    var i = +a.value, j = +b.value, n = i * data.b + j;
    img.src = "data:image/png;base64," + data.frames[n];
    pre.textContent = data.tables[n];
    va.textContent = data.t_labels[i];
    vb.textContent = data.k_labels[j];
    root.dataset.frame = String(n);
  }
  a.addEventListener("input", show);
  b.addEventListener("input", show);
})();"""


#: Caption under the frames of the kernel-free sliders.
FRAME_CAPTION = ("Reference − on-board error per launch axis (x, y, z) on the reference flight: "
                 "1 inertial (no correction), 2 correction only (GNSS reset at the correction time, "
                 "dotted line), 3 correction plus compensation of the Kalman estimates. "
                 "Below: the end-of-flight errors and their reduction against curve 1.")


def slider_html(grid, *, title="Precomputed frames", t_index=None, k_index=None, caption=FRAME_CAPTION):
    """The HTML of the two sliders, the image and the table of a :class:`FrameGrid`.

    Parameters
    ----------
    grid : FrameGrid
    title : str
        Heading shown above the sliders.
    t_index, k_index : int, optional
        Initial frame; default the grid value nearest the thesis's 295.5 s and 1 × 3σ.
    caption : str or None
        The figure caption under the frames (``<figcaption>``); ``None``: no caption.

    Returns
    -------
    str
        Self-contained HTML (inline PNGs and script, no URL), deterministic for given frames.

    Raises
    ------
    ValueError
        When the embedded content exceeds :data:`MAX_BYTES`.
    """
    ta, kb = len(grid.t_corrections_s), len(grid.sigma_multipliers)
    if t_index is None:
        t_index = min(range(ta), key=lambda i: abs(grid.t_corrections_s[i] - 295.5))
    if k_index is None:
        k_index = min(range(kb), key=lambda j: abs(grid.sigma_multipliers[j] - 1.0))
    s = grid.state
    groups = ("all 30 parameters" if len(s.groups) == len(_errors.GROUPS)
              else ", ".join(_errors.GROUPS[g]["title"] for g in s.groups))
    draw = f"seeded random draw (seed {s.seed})" if s.random_draw else "every parameter at +k × 3σ"
    fixed = (f"errors: {groups}; {draw}; "
             f"GNSS σ_r = {s.gnss_sigma_r_m:g} m, σ_v = {s.gnss_sigma_v_mps:g} m/s; "
             f"R × {s.R_scale:g}, P₀ × {s.P0_scale:g}; {s.variant} compensation")
    return two_slider_html(grid.pngs, grid.tables, [f"{t:g} s" for t in grid.t_corrections_s],
                           [f"{k:g} × 3σ" for k in grid.sigma_multipliers], title=title, fixed=fixed,
                           a_index=t_index, b_index=k_index, caption=caption,
                           alt="reference minus on-board position error per launch axis, three curves")


def two_slider_html(pngs, tables, a_labels, b_labels, *, title, fixed, a_index=0, b_index=0,
                    a_name="correction time", b_name="error magnitude",
                    alt="reference minus telemetry, three curves per axis", caption=None):
    """Precomputed frames over two parameters behind two HTML range sliders (the mechanism of :func:`slider_html`).

    Parameters
    ----------
    pngs : sequence of bytes, length A·B
        Frame ``i·B + j`` shows value ``i`` of the first slider and ``j`` of the second.
    tables : sequence of str, length A·B
        The text shown under each frame.
    a_labels, b_labels : sequence of str, lengths A, B
        The slider values as shown.
    title : str
        Caption shown above the sliders.
    fixed : str
        What every frame shares (shown after the caption).
    a_index, b_index : int
        Initial frame.
    a_name, b_name : str
        The two sliders' labels.
    alt : str
        The image's alternative text.
    caption : str, optional
        A caption under the image (the image and it in a ``<figure>``).

    Returns
    -------
    str
        Self-contained HTML (inline PNGs and script, no URL), deterministic for given frames.

    Raises
    ------
    ValueError
        Inconsistent lengths, or embedded content beyond :data:`MAX_BYTES`.
    """
    ta, kb = len(a_labels), len(b_labels)
    if len(pngs) != ta * kb or len(tables) != ta * kb:
        raise ValueError(f"pngs, tables: need {ta} × {kb} = {ta * kb} frames, got {len(pngs)} and {len(tables)}")
    if not (0 <= a_index < ta and 0 <= b_index < kb):
        raise ValueError(f"a_index, b_index: must lie in [0, {ta - 1}] and [0, {kb - 1}], got {a_index}, {b_index}")
    b64 = [base64.b64encode(p).decode("ascii") for p in pngs]
    payload = dict(b=kb, frames=b64, tables=list(tables), t_labels=list(a_labels), k_labels=list(b_labels))
    data = json.dumps(payload, separators=(",", ":"), ensure_ascii=True).replace("</", "<\\/")
    uid = "gspnav-static-" + hashlib.sha256(data.encode("ascii")).hexdigest()[:12]
    n0 = a_index * kb + b_index
    label = 'style="display: inline-block; min-width: 11em"'
    figure = (f'<img class="gspnav-static-figure" alt="{html.escape(alt)}" style="max-width: 100%" '
              f'src="data:image/png;base64,{b64[n0]}">')
    if caption:
        figure = (f'<figure class="gspnav-static-frame" style="margin: 4px 0">\n{figure}\n'
                  f'<figcaption style="font-size: 90%">{html.escape(caption)}</figcaption>\n</figure>')

    def slider(cls, name, top, index, value):
        return (f'<div><label><span {label}>{html.escape(name)}</span> <input type="range" class="{cls}" '
                f'min="0" max="{top}" step="1" value="{index}" aria-label="{html.escape(name)}"></label> '
                f'<span class="{cls}-value">{html.escape(value)}</span></div>')

    head = (f'<p style="margin: 0 0 4px 0"><b>{html.escape(title)}</b> — {len(pngs)} precomputed frames, '
            f'no kernel needed ({html.escape(fixed)}).</p>')
    out = f"""<div class="gspnav-static" id="{uid}" data-frames="{len(pngs)}" data-frame="{n0}">
{head}
{slider("gspnav-static-t", a_name, ta - 1, a_index, payload['t_labels'][a_index])}
{slider("gspnav-static-k", b_name, kb - 1, b_index, payload['k_labels'][b_index])}
{figure}
<pre class="gspnav-static-table" style="font-size: 12px">{html.escape(tables[n0])}</pre>
<script type="application/json" id="{uid}-data">{data}</script>
<script>{_SCRIPT % dict(id=json.dumps(uid), data_id=json.dumps(uid + '-data'))}</script>
</div>"""
    if len(out) > MAX_BYTES:
        raise ValueError(f"frames: the embedded HTML is {len(out)} bytes, more than {MAX_BYTES}; "
                         "use fewer frames or a lower dpi")
    return out


def frames_html(frame, a_values, b_values, *, a_labels, b_labels, a_name, b_name, title, fixed,
                alt="precomputed figure", dpi=STATIC_DPI, a_index=0, b_index=0):
    """Precompute ``frame(a, b)`` over a grid of two parameters and put it behind two sliders.

    The same mechanism as :func:`static_dashboard` (shared y-limits, reproducible PNGs,
    :func:`two_slider_html`) for any chapter's figure.

    Parameters
    ----------
    frame : callable
        ``frame(a, b) -> (matplotlib.figure.Figure, str)``: the figure and the text under it.
    a_values, b_values : sequence, lengths A, B
        The grid (A·B ≤ :data:`MAX_FRAMES`).
    a_labels, b_labels : sequence of str
        The values as shown.
    a_name, b_name, title, fixed, alt, a_index, b_index
        See :func:`two_slider_html`.
    dpi : float
        Resolution of the frames.

    Returns
    -------
    IPython.display.HTML
    """
    import matplotlib
    import matplotlib.pyplot as plt
    a_values, b_values = list(a_values), list(b_values)
    if len(a_values) * len(b_values) > MAX_FRAMES:
        raise ValueError(f"a_values × b_values: {len(a_values) * len(b_values)} frames, at most {MAX_FRAMES} allowed")
    figs, tables = [], []
    with matplotlib.rc_context({"figure.max_open_warning": 0}):
        try:
            for a in a_values:
                for b in b_values:
                    fig, table = frame(a, b)
                    figs.append(fig)
                    tables.append(table)
            _share_ylim(figs)
            pngs = frame_pngs([_workbench.figure_png(f, dpi, close=False) for f in figs])
        finally:
            for f in figs:
                plt.close(f)
    return HTML(two_slider_html(pngs, tables, a_labels, b_labels, title=title, fixed=fixed, a_index=a_index,
                                b_index=b_index, a_name=a_name, b_name=b_name, alt=alt))


#: Environment variable Voilà sets in the kernels it starts (``voila.utils.ENV_VARIABLE``).
VOILA_ENV = "VOILA_REQUEST_URL"


def in_voila():
    """True in a kernel started by Voilà (the standalone dashboard page)."""
    return VOILA_ENV in os.environ


def static_dashboard(flight=None, *, scenario="all", t_corrections_s=T_CORRECTIONS_S,
                     sigma_multipliers=SIGMA_MULTIPLIERS, state=None, dpi=STATIC_DPI,
                     title="Kernel-free sliders", caption=FRAME_CAPTION, skip_in_voila=True):
    """The kernel-free fallback of the dashboard for the static book.

    Parameters
    ----------
    flight, scenario, t_corrections_s, sigma_multipliers, state, dpi
        See :func:`frames`.
    title : str
        Heading shown above the sliders.
    caption : str or None
        The caption under the frames; ``None`` when the book numbers and captions the cell's
        output as a figure (myst-nb ``figure`` metadata of the cell).
    skip_in_voila : bool
        On the Voilà page (:func:`in_voila`) return a one-line note instead: that page has the
        live dashboard, and precomputing the frames would delay it by seconds.

    Returns
    -------
    IPython.display.HTML
        Display it (its ``_repr_html_`` is the output of :func:`slider_html`).
    """
    if skip_in_voila and in_voila():
        return HTML('<p class="gspnav-static-skipped"><i>The precomputed sliders of the static book '
                    'are left out of this live page: use the dashboard above.</i></p>')
    grid = frames(flight, scenario=scenario, t_corrections_s=t_corrections_s,
                  sigma_multipliers=sigma_multipliers, state=state, dpi=dpi)
    return HTML(slider_html(grid, title=title, caption=caption))
