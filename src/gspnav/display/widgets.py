"""The interactive workbench: one ipywidgets dashboard behind every interactive cell.

Controls (all ``continuous_update=False``): the error groups injected (checkboxes, with the
thesis's four experiments as presets), their magnitude in σ of the listing preset or a
seeded random draw, the correction time, the GNSS noise, the filter's R and P₀ scales, the
compensation variant and the quantity shown (position or velocity errors).  Outputs: the
three-curve figure per axis (:func:`gspnav.display.plots.scenario_figure`), the estimates figure
(:func:`gspnav.display.plots.estimates_figure`) and the end-of-flight reduction table
(:func:`gspnav.experiments.scenarios.format_table`).

Every callback calls one tested function, :func:`render` (``State`` → PNGs and the table
text), and writes its result into ``ipywidgets.Image`` widgets and an HTML ``<pre>``; nothing
else happens in a callback but scheduling the idle-time drawing ahead described below.  The
estimates figure (a panel per injected parameter, 30 for
"all") costs several times the three-curve figure to draw, so it sits in a collapsed panel
and is drawn only while the panel is open.  :func:`curves`, the drawing half of
:func:`update`, also builds the frames of the kernel-free fallback
(:mod:`gspnav.display.static_widgets`).

The live figure is fast because little of it is drawn per update (issue 15): its axis limits
are fixed per experiment and magnitude (:meth:`Workbench.envelope`: the range of the curves at a
few correction times, scaled by the magnitude), and its layout is fixed (legend in a row above the
panels, the title's correction time a text of its own: ``fixed_layout`` of
:class:`gspnav.display.plots.ScenarioCurves`), so the axes, ticks, labels, legend and title are drawn once
per set of limits and kept as a background, and only the curves, the correction-time marks and
the time in the title are drawn onto it (:meth:`gspnav.display.plots.ScenarioCurves.draw_rgba`, the
pixels of a full redraw); the PNG is written by :func:`png_bytes` (deflate level 1, by isal).  A
new magnitude needs new axes: while the kernel is idle after an update, those of the two
neighbouring magnitudes are drawn ahead (:meth:`Workbench.draw_ahead`; up to 16 backgrounds are
kept).  The book's figures (:func:`gspnav.display.plots.scenario_figure`) are unchanged.

Sign convention of the curves: ``dr``, ``dv`` are **reference − telemetry** (listing
``dRV = RV − RVp``), as in :mod:`gspnav.experiments.scenarios`.
"""

import asyncio
import functools
import html
import io
import math
import struct
import time
import zlib
from dataclasses import dataclass, fields, replace
from types import MappingProxyType

import ipywidgets as W
import numpy as np

try:
    from isal import isal_zlib as _deflate
except ImportError:                 # pragma: no cover - environment.txt installs isal
    _deflate = zlib

from gspnav.model import errors as _errors
from gspnav.display import plots as _plots
from gspnav.experiments import scenarios as _scenarios
from gspnav.model import flight as _flight

#: Compensation variants (:mod:`gspnav.estimation.correction`).
VARIANTS = ("listing", "consistent")
#: Quantities the three-curve figure can show: position (m) or velocity (m/s) errors.
QUANTITIES = ("dr", "dv")
#: PNG resolution of the dashboard's figures, dots per inch.
DPI = 72
#: Every how many samples the dashboard's curves are drawn (its PNG is 864 pixels wide).
CURVE_STRIDE = 4
#: Correction-time slider range, s (further limited to the flight: see :func:`limits`).
T_CORRECTION_RANGE_S = (60.0, 500.0)
#: Margin kept between the latest correction time and the end of the flight, s.
T_END_MARGIN_S = 5.0
#: Correction times whose curves fix the dashboard's axis limits, as fractions of the slider's
#: range, and the margin added to their range on both sides (:meth:`Workbench.envelope`): on the
#: reference flight the curves of every correction time (2.5 s apart) then fit, for the four
#: experiments, both variants and both quantities.
ENVELOPE_FRACTIONS = (0.0, 1 / 6, 2 / 6, 3 / 6, 4 / 6, 5 / 6, 1.0)
#: The margin of the dashboard's axis limits on both sides, as a fraction of the curves' range.
ENVELOPE_PAD = 0.02
#: Step of the correction-time slider, s (the title's neighbouring times are laid out ahead).
T_CORRECTION_STEP_S = 0.5
#: Step of the magnitude slider (its neighbours' axes are drawn ahead: :meth:`Workbench.draw_ahead`).
MAGNITUDE_STEP = 0.25
#: How long the dashboard's kernel waits after an update before drawing ahead, s (a message that
#: arrives meanwhile is served first).
DRAW_AHEAD_DELAY_S = 0.03
#: Deflate level of the dashboard's PNG (:func:`png_bytes`): 1 is several times faster than 6 for
#: a few per cent more bytes.
PNG_COMPRESS_LEVEL = 1

#: Short checkbox labels of the error groups (the full title is the tooltip).
GROUP_LABELS = MappingProxyType({
    "initial_attitude": "attitude α₀ β₀ γ₀", "accel_misalignment": "misalignment δ",
    "drift_eps": "drift ω_ε (g)", "drift_h": "drift ω_h (g)", "drift_nu": "drift ω_ν (g²)",
    "drift_rho": "drift ω_ρ (g)", "drift_tau": "drift ω_τ", "scale_factor": "scale factor ρ",
    "bias": "bias τ", "initial_velocity": "initial velocity δV₀",
})

#: Allowed ranges of the numeric controls: field -> (label, low, high, unit).
RANGES = MappingProxyType({
    "sigma_multiplier": ("error magnitude", -3.0, 3.0, "× 3σ"),
    "seed": ("random seed", 0, 2**32 - 1, ""),
    "t_correction_s": ("correction time", *T_CORRECTION_RANGE_S, "s"),
    "gnss_sigma_r_m": ("GNSS σ_r", 0.0, 100.0, "m"),
    "gnss_sigma_v_mps": ("GNSS σ_v", 0.0, 1.0, "m/s"),
    "R_scale": ("filter R scale", 1e-3, 1e3, ""),
    "P0_scale": ("filter P0 scale", 1e-2, 1e2, ""),
})


@dataclass(frozen=True)
class State:
    """The values of all controls of the dashboard.

    Attributes
    ----------
    groups : tuple of str
        Keys of :data:`gspnav.model.errors.GROUPS` whose parameters are injected (at least one).
    sigma_multiplier : float
        Magnitude: every injected parameter at ``sigma_multiplier × 3σ`` of the listing preset
        (or, with ``random_draw``, σ of the normal draw = ``sigma_multiplier × 3σ / 3``).
    random_draw : bool
        Seeded normal draw instead of the deterministic ``+3σ`` values.
    seed : int
        Seed of the draw (``numpy.random.default_rng``).
    t_correction_s : float
        GNSS correction time, s (listing ``Tkor``).
    gnss_sigma_r_m, gnss_sigma_v_mps : float
        White GNSS noise per axis, m and m/s (0 in the thesis).
    R_scale, P0_scale : float
        Multipliers of the filter's measurement covariance R and prior covariance P₀ = I.
    variant : {"listing", "consistent"}
        Compensation variant.
    quantity : {"dr", "dv"}
        Curves shown: position or velocity errors, reference − telemetry.
    """

    groups: tuple = tuple(_errors.GROUPS)
    sigma_multiplier: float = 1.0
    random_draw: bool = False
    seed: int = 0
    t_correction_s: float = 295.5
    gnss_sigma_r_m: float = 0.0
    gnss_sigma_v_mps: float = 0.0
    R_scale: float = 1.0
    P0_scale: float = 1.0
    variant: str = "consistent"
    quantity: str = "dr"

    def parameter_names(self):
        """The injected parameter names, in the listing's order, tuple of str."""
        chosen = set(self.groups)
        return tuple(n for g, spec in _errors.GROUPS.items() if g in chosen for n in spec["names"])


@dataclass(frozen=True)
class Rendered:
    """What one update produces: ``figure_png``, ``estimates_png`` (PNG bytes, ``None`` when
    not drawn), ``table`` (str)."""

    figure_png: object
    estimates_png: object
    table: str
    #: True when the frame was rendered before (ahead, while the kernel was idle:
    #: :meth:`Workbench.render_ahead`, or at an earlier visit of the state) and only handed out again.
    reused: bool = False


# ----------------------------------------------------------------------------- inputs
def groups_of(scenario):
    """The error groups of a thesis scenario (or of an iterable of parameter names).

    Parameters
    ----------
    scenario : str or iterable of str
        A name of :data:`gspnav.experiments.scenarios.THESIS_SCENARIOS` or parameter names.

    Returns
    -------
    tuple of str
        Keys of :data:`gspnav.model.errors.GROUPS`, in their order.

    Raises
    ------
    ValueError
        Unknown scenario or parameter name, or a group only partly covered.
    """
    if isinstance(scenario, str):
        if scenario not in _scenarios.THESIS_SCENARIOS:
            raise ValueError(f"scenario: must be one of {list(_scenarios.THESIS_SCENARIOS)}, "
                             f"got {scenario!r}")
        names = set(_scenarios.THESIS_SCENARIOS[scenario])
    else:
        names = set(scenario)
    unknown = sorted(names - set(_errors.PARAMETER_NAMES))
    if unknown:
        raise ValueError(f"scenario: unknown parameter name(s) {unknown}")
    out = []
    for g, spec in _errors.GROUPS.items():
        have = names & set(spec["names"])
        if have and have != set(spec["names"]):
            raise ValueError(f"scenario: group {g!r} only partly selected ({sorted(have)}); "
                             "the dashboard injects whole groups")
        if have:
            out.append(g)
    return tuple(out)


def limits(flight):
    """Correction-time range of the slider for a flight, s: ``(low, high)``."""
    lo, hi = T_CORRECTION_RANGE_S
    return lo, min(hi, float(flight.t[-1]) - T_END_MARGIN_S)


def _number(state, name, flight=None):
    label, lo, hi, unit = RANGES[name]
    if name == "t_correction_s" and flight is not None:
        lo, hi = limits(flight)
    value = getattr(state, name)
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{label} ({name}): must be a number, got {value!r}")
    if not math.isfinite(float(value)) or not lo <= value <= hi:
        raise ValueError(f"{label} ({name}) = {value!r} is outside the allowed range "
                         f"[{lo:g}, {hi:g}]{' ' + unit if unit else ''}")
    return value


def validate(state, flight=None):
    """Check every control value; return the state with plain Python types.

    Parameters
    ----------
    state : State
    flight : gspnav.model.flight.Flight, optional
        Limits the correction time to the flight (:func:`limits`).

    Returns
    -------
    State

    Raises
    ------
    ValueError
        Naming the control (label and field) and its allowed range or values.
    """
    if not isinstance(state, State):
        raise ValueError(f"state: must be a gspnav.display.widgets.State, got {type(state).__name__}")
    groups = tuple(state.groups) if not isinstance(state.groups, str) else (state.groups,)
    unknown = [g for g in groups if g not in _errors.GROUPS]
    if unknown:
        raise ValueError(f"error groups (groups): unknown {unknown}; allowed: {list(_errors.GROUPS)}")
    if not groups:
        raise ValueError("error groups (groups): select at least one error group")
    if state.variant not in VARIANTS:
        raise ValueError(f"compensation variant (variant): must be one of {VARIANTS}, "
                         f"got {state.variant!r}")
    if state.quantity not in QUANTITIES:
        raise ValueError(f"quantity shown (quantity): must be one of {QUANTITIES}, "
                         f"got {state.quantity!r}")
    if not isinstance(state.random_draw, (bool, np.bool_)):
        raise ValueError(f"random draw (random_draw): must be True or False, got {state.random_draw!r}")
    values = {n: _number(state, n, flight) for n in RANGES}
    if float(values["seed"]) != int(values["seed"]):
        raise ValueError(f"random seed (seed): must be an integer, got {state.seed!r}")
    order = {g: i for i, g in enumerate(_errors.GROUPS)}
    return replace(
        state, groups=tuple(sorted(set(groups), key=order.__getitem__)),
        random_draw=bool(state.random_draw), seed=int(values["seed"]),
        **{n: float(values[n]) for n in RANGES if n != "seed"})


# ----------------------------------------------------------------------------- compute
class Workbench:
    """What an interactive session holds between updates (there is no module cache).

    One flight; what :func:`gspnav.experiments.scenarios.prepare` made of it for the filter settings met so
    far (the influence functions are computed once and shared; a new correction time is a
    slice of the prepared gains, a new R, P0, GNSS noise or variant prepares the filter part
    again); and the persistent three-curve figures redrawn in place by :func:`render`.  Every
    result is a function of the state alone: the same state gives the same arrays whatever
    was computed before (tested).

    Parameters
    ----------
    flight : gspnav.model.flight.Flight or gspnav.experiments.scenarios.Prepared, optional
        Default: the reference flight (:func:`gspnav.model.flight.reference`).
    max_prepared : int
        Filter set-ups kept (least recently used dropped first); each holds about 7 MB.
    """

    def __init__(self, flight=None, max_prepared=8):
        source = _flight.reference() if flight is None else flight
        self._base = _scenarios.prepare(source)
        self.flight = self._base.flight
        self.max_prepared = int(max_prepared)
        self._prepared = {}
        self._figures = {}
        self._envelopes = {}
        self._frames = {}

    def prepared(self, state):
        """The :class:`gspnav.experiments.scenarios.Prepared` of a validated state's filter settings."""
        key = (state.variant, state.R_scale, state.P0_scale, state.gnss_sigma_r_m, state.gnss_sigma_v_mps)
        prep = self._prepared.pop(key, None)
        if prep is None:
            prep = _scenarios.prepare(self._base, state.variant, R_scale=state.R_scale, P0_scale=state.P0_scale,
                                      gnss_sigma_r_m=state.gnss_sigma_r_m, gnss_sigma_v_mps=state.gnss_sigma_v_mps)
        self._prepared[key] = prep                       # most recently used last
        while len(self._prepared) > self.max_prepared:
            self._prepared.pop(next(iter(self._prepared)))
        return prep

    def compute(self, state):
        """:func:`compute` with this workbench's prepared data."""
        s = validate(state, self.flight)
        preset = _preset_of(s.groups)                 # a thesis experiment keeps its name
        scenario = preset if preset != "custom" else s.parameter_names()
        return _scenarios.run_scenario(self.prepared(s), scenario, t_correction=s.t_correction_s,
                                       sigma_multiplier=s.sigma_multiplier,
                                       random_seed=s.seed if s.random_draw else None)

    def curves_figure(self, quantity, dpi=DPI):
        """The persistent three-curve figure of ``quantity`` (:class:`gspnav.display.plots.ScenarioCurves`,
        blitting, at ``dpi``)."""
        key = (quantity, float(dpi))
        if key not in self._figures:
            self._figures[key] = _plots.ScenarioCurves(quantity, stride=CURVE_STRIDE, dpi=dpi, blit=True,
                                                         fixed_layout=True)
        return self._figures[key]

    #: Envelopes kept (least recently used dropped first).
    MAX_ENVELOPES = 64

    def envelope(self, state):
        """The range of the curves the dashboard's axes show whatever the correction time.

        Per launch axis, the lowest and highest value of ``state.quantity`` over the three curves
        at the correction times :data:`ENVELOPE_FRACTIONS` of the slider's range, widened by
        :data:`~gspnav.display.widgets.ENVELOPE_PAD` of that range on both sides (the state's own correction time plays
        no part).  Without GNSS noise the curves are proportional to the
        magnitude, so the envelope is that of magnitude 1 scaled by ``state.sigma_multiplier``
        (one envelope per experiment and setting serves every magnitude).  The figure's limits are
        those of this range and the shown curves together (:meth:`gspnav.display.plots.ScenarioCurves.update`),
        so moving the correction time seldom changes them and the axes are not redrawn.

        Parameters
        ----------
        state : State
            Validated.

        Returns
        -------
        ndarray, shape (3, 2)
            ``(low, high)`` per axis, m or m/s.
        """
        k = state.sigma_multiplier
        linear = state.gnss_sigma_r_m == 0.0 and state.gnss_sigma_v_mps == 0.0
        base = replace(state, t_correction_s=0.0, sigma_multiplier=1.0 if linear else k,
                       seed=state.seed if state.random_draw else 0)
        env = self._envelopes.pop(base, None)
        if env is None:
            lo, hi = limits(self.flight)
            data = [getattr(self.compute(replace(base, t_correction_s=lo + f * (hi - lo))), state.quantity)
                    for f in ENVELOPE_FRACTIONS]
            env = np.stack([np.min([d.min(axis=(0, 1)) for d in data], axis=0),
                            np.max([d.max(axis=(0, 1)) for d in data], axis=0)], axis=1)
            env += ENVELOPE_PAD * (env[:, 1:] - env[:, :1]) * np.array([-1.0, 1.0])
            env.flags.writeable = False
        self._envelopes[base] = env                       # most recently used last
        while len(self._envelopes) > self.MAX_ENVELOPES:
            self._envelopes.pop(next(iter(self._envelopes)))
        if not linear:
            return env
        return np.sort(k * env, axis=1)


    def draw_ahead(self, state, dpi=DPI):
        """Draw the background of one magnitude next to ``state``'s, if one is missing.

        What the dashboard does while its kernel is idle (:func:`refresh` schedules it): the
        title's correction time one slider step (:data:`T_CORRECTION_STEP_S`) before and after
        is laid out and kept (:meth:`gspnav.display.plots.ScenarioCurves.draw_time_ahead`), and the axes
        of the magnitudes one step (:data:`MAGNITUDE_STEP`) above and below are drawn and kept
        (:meth:`gspnav.display.plots.ScenarioCurves.draw_background`; only without GNSS noise, where the
        envelope of another magnitude is a scaling and no scenario is run), so that a move of
        either slider only draws the curves.  Nothing shown changes: a figure is the same
        whether its parts were drawn ahead or not (tested).

        Parameters
        ----------
        state : State
            Validated; the state shown.
        dpi : float

        Returns
        -------
        bool
            True if a background was drawn (call again for the other neighbour), False when
            there is nothing left to draw.
        """
        fig = self.curves_figure(state.quantity, dpi)
        t_lo, t_hi = limits(self.flight)
        for t in (state.t_correction_s - T_CORRECTION_STEP_S, state.t_correction_s + T_CORRECTION_STEP_S):
            if t_lo <= t <= t_hi and fig.draw_time_ahead(t):
                return True
        if state.gnss_sigma_r_m != 0.0 or state.gnss_sigma_v_mps != 0.0:
            return False
        _, lo, hi, _ = RANGES["sigma_multiplier"]
        for k in (_on_grid(state.sigma_multiplier + MAGNITUDE_STEP), _on_grid(state.sigma_multiplier - MAGNITUDE_STEP)):
            if lo <= k <= hi and fig.draw_background(self.envelope(replace(state, sigma_multiplier=k))):
                return True
        return False

    #: Frames kept (:meth:`frame`; least recently used dropped first), about 50 kB each.
    MAX_FRAMES = 32

    def frame(self, state, dpi=DPI):
        """The frame (:class:`Rendered`, estimates not drawn) of a validated state, if this workbench
        has rendered it (:func:`render` keeps every such frame), else ``None``."""
        got = self._frames.pop((state, float(dpi)), None)
        if got is not None:
            self._frames[(state, float(dpi))] = got           # most recently used last
        return got

    def keep_frame(self, state, dpi, rendered):
        """Keep the frame of a validated state (called by :func:`render`)."""
        self._frames.pop((state, float(dpi)), None)
        self._frames[(state, float(dpi))] = rendered
        while len(self._frames) > self.MAX_FRAMES:
            self._frames.pop(next(iter(self._frames)))

    def neighbours(self, state, previous=None):
        """The states one slider step from ``state`` that the slider ranges allow.

        The correction time :data:`T_CORRECTION_STEP_S` later and earlier, the magnitude
        :data:`MAGNITUDE_STEP` higher and lower (on the slider's grid), in that order, unless the
        move from ``previous`` to ``state`` says otherwise: the slider moved last comes first, the
        step in the direction it moved first.

        Parameters
        ----------
        state : State
            Validated.
        previous : State, optional
            The state shown before ``state``.

        Returns
        -------
        list of State
            Validated.
        """
        t_lo, t_hi = limits(self.flight)
        _, k_lo, k_hi, _ = RANGES["sigma_multiplier"]
        t = state.t_correction_s
        k = state.sigma_multiplier
        times = [replace(state, t_correction_s=t + d) for d in (T_CORRECTION_STEP_S, -T_CORRECTION_STEP_S)
                 if t_lo <= t + d <= t_hi]
        mags = [replace(state, sigma_multiplier=_on_grid(k + d)) for d in (MAGNITUDE_STEP, -MAGNITUDE_STEP)
                if k_lo <= _on_grid(k + d) <= k_hi]
        if previous is not None and previous.t_correction_s > t:
            times.reverse()
        if previous is not None and previous.sigma_multiplier > k:
            mags.reverse()
        moved_magnitude = previous is not None and previous.sigma_multiplier != k and previous.t_correction_s == t
        return [validate(n, self.flight) for n in (mags + times if moved_magnitude else times + mags)]

    def render_ahead(self, state, previous=None, dpi=DPI):
        """Render the frame of one neighbour of ``state`` (:meth:`neighbours`), if one is missing.

        What the dashboard's kernel does first while it is idle (:func:`refresh` schedules it, then
        :meth:`draw_ahead`): a move of one slider step then finds its frame rendered
        (:meth:`frame`) and only sends it.  The frame is what :func:`render` gives for that state on
        any workbench (tested), so nothing shown depends on whether it was rendered ahead.

        Parameters
        ----------
        state, previous : State
            As in :meth:`neighbours`.
        dpi : float

        Returns
        -------
        bool
            True if a frame was rendered (call again for the next), False when none is missing.
        """
        for n in self.neighbours(state, previous):
            if self.frame(n, dpi) is None:
                render(n, self, dpi, estimates=False)
                return True
        return False


def _workbench(source):
    return source if isinstance(source, Workbench) else Workbench(source)


def compute(state, flight=None):
    """Run the scenario a state describes (:func:`gspnav.experiments.scenarios.run_scenario`).

    Parameters
    ----------
    state : State
    flight : gspnav.model.flight.Flight, gspnav.experiments.scenarios.Prepared or Workbench, optional
        Default: the reference flight.  Pass a :class:`Workbench` when computing many states
        of one flight (it keeps the prepared data); the result is the same either way.

    Returns
    -------
    gspnav.experiments.scenarios.ScenarioResult
        Read-only.
    """
    return _workbench(flight).compute(state)


def update(state, flight=None):
    """Compute a state and draw its outputs.

    Parameters
    ----------
    state : State
    flight : gspnav.model.flight.Flight, gspnav.experiments.scenarios.Prepared or Workbench, optional

    Returns
    -------
    fig_curves : matplotlib.figure.Figure
        The three curves per axis of ``state.quantity`` (:func:`gspnav.display.plots.scenario_figure`).
    fig_estimates : matplotlib.figure.Figure
        Estimates in 3σ units (:func:`gspnav.display.plots.estimates_figure`).
    table : str
        End-of-flight errors and % reduction per curve (:func:`gspnav.experiments.scenarios.format_table`).
    """
    bench = _workbench(flight)
    s = validate(state, bench.flight)
    result = bench.compute(s)
    return (_plots.scenario_figure(result, quantity=s.quantity), _plots.estimates_figure(result),
            _scenarios.format_table(result))


def curves(state, flight=None):
    """The three-curve figure and the table of a state (:func:`update` without the estimates).

    ``flight`` as in :func:`compute`.

    Returns
    -------
    fig_curves : matplotlib.figure.Figure
    table : str
    """
    bench = _workbench(flight)
    s = validate(state, bench.flight)
    result = bench.compute(s)
    return _plots.scenario_figure(result, quantity=s.quantity), _scenarios.format_table(result)


def figure_png(fig, dpi=DPI, close=True):
    """PNG bytes of a figure, reproducible byte for byte (no software/date metadata).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    dpi : float
    close : bool
        Close the figure afterwards (figures drawn in callbacks must not pile up in pyplot).

    Returns
    -------
    bytes
    """
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, metadata={"Software": None})
    if close:
        import matplotlib.pyplot as plt
        plt.close(fig)
    return buf.getvalue()


def png_bytes(rgba, compress_level=PNG_COMPRESS_LEVEL):
    """PNG bytes of an RGBA image (colour type RGBA, no row filter, no metadata).

    The dashboard's encoder: matplotlib's ``savefig`` (Pillow, adaptive row filters) takes
    several times longer for the same 576 × 461 pixels and about the same number of bytes.  The
    rows are copied whole (dropping the alpha channel of the opaque figures costs more than
    deflating it) and deflated by ISA-L (``isal.isal_zlib``, about 1 ms here, zlib level 1
    about 5 ms), or by ``zlib`` where isal is not installed: the bytes then differ, the
    pixels do not.

    Parameters
    ----------
    rgba : ndarray, shape (H, W, 4), uint8
        Pixels.
    compress_level : int
        Deflate level: 0 to 3 with isal, 0 to 9 with zlib.

    Returns
    -------
    bytes
    """
    rgba = np.ascontiguousarray(rgba, dtype=np.uint8)
    h, w = rgba.shape[:2]
    raw = np.empty((h, 1 + 4 * w), dtype=np.uint8)
    raw[:, 0] = 0                                        # filter byte 0 ("none") per row
    raw[:, 1:] = rgba.reshape(h, 4 * w)

    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data))

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0))
            + chunk(b"IDAT", _deflate.compress(raw, compress_level)) + chunk(b"IEND", b""))


def render(state, flight=None, dpi=DPI, *, curves=True, estimates=True, timings=None):
    """What a dashboard callback does: compute a state, draw its figures as PNG bytes.

    Parameters
    ----------
    state : State
    flight : gspnav.model.flight.Flight, gspnav.experiments.scenarios.Prepared or Workbench, optional
        A :class:`Workbench` also keeps the persistent figure that is redrawn in place.
    dpi : float
    curves, estimates : bool
        Draw the three-curve figure / the estimates figure (``None`` in their place otherwise).
    timings : dict, optional
        Filled with the wall time of each phase, s (the benchmarks' instrumentation):
        ``compute`` (validation and scenario), ``limits`` (:meth:`Workbench.envelope`),
        ``draw`` (the three-curve figure, :meth:`gspnav.display.plots.ScenarioCurves.draw_rgba`),
        ``encode`` (its PNG), ``estimates`` (the estimates figure, drawn and encoded) and
        ``table``.

    Returns
    -------
    Rendered
        The three-curve figure of ``state.quantity`` with the dashboard's fixed axis limits
        (:meth:`Workbench.envelope`), drawn by blitting on the workbench's persistent figure
        (the pixels of a full redraw) and encoded by :func:`png_bytes`; the estimates figure of
        :func:`update` (:func:`figure_png`); and the table.  Without the estimates, the frame
        the workbench rendered before for this state (:meth:`Workbench.frame`, the same bytes),
        when it has one.
    """
    clock = time.perf_counter
    marks = [("start", clock())]
    bench = _workbench(flight)
    s = validate(state, bench.flight)
    kept = bench.frame(s, dpi) if curves and not estimates else None
    if kept is not None:                     # rendered before, or ahead while the kernel was idle
        if timings is not None:
            timings.update(dict.fromkeys(("compute", "limits", "draw", "encode", "estimates", "table"), 0.0),
                           compute=clock() - marks[0][1])
        return kept
    result = bench.compute(s)
    marks.append(("compute", clock()))
    png = None
    if curves:
        # the fast path: one persistent figure per quantity, fixed limits, only the curves redrawn
        env = bench.envelope(s)
        marks.append(("limits", clock()))
        rgba = bench.curves_figure(s.quantity, dpi).draw_rgba(result, env)
        marks.append(("draw", clock()))
        png = png_bytes(rgba)
        marks.append(("encode", clock()))
    est = figure_png(_plots.estimates_figure(result), dpi) if estimates else None
    marks.append(("estimates", clock()))
    table = _scenarios.format_table(result)
    marks.append(("table", clock()))
    if timings is not None:
        timings.update({name: t - marks[i][1] for i, (name, t) in enumerate(marks[1:])})
    out = Rendered(png, est, table)
    if curves and not estimates:
        bench.keep_frame(s, dpi, replace(out, reused=True))
    return out


# ----------------------------------------------------------------------------- the widget
def _table_html(text):
    return ('<pre class="gspnav-table-text" style="font-family: monospace; font-size: 12px; '
            f'line-height: 1.3; margin: 0; white-space: pre">{html.escape(text)}</pre>')


class Dashboard(W.VBox):
    """The dashboard widget (built by :func:`dashboard`).

    Attributes
    ----------
    controls : dict of str to ipywidgets.Widget
        One entry per :class:`State` field except ``groups``, plus ``preset``.
    group_boxes : dict of str to ipywidgets.Checkbox
        One checkbox per error group.
    figure, estimates : ipywidgets.Image
        The rendered figures (PNG); ``estimates`` only while ``estimates_panel`` is open.
    estimates_panel : ipywidgets.Accordion
        Collapsible panel holding ``estimates``.
    table : ipywidgets.HTML
        The reduction table (``<pre>``).
    status : ipywidgets.HTML
        The message of the last rejected input, empty otherwise.
    flight : gspnav.model.flight.Flight
    workbench : Workbench
        The prepared data and persistent figures of this dashboard.
    updates : int
        Number of completed renders.
    shown_state, previous_state : State or None
        The validated state of the last completed render and of the one before it.
    """

    def __repr__(self):
        # the text/plain fallback of the widget view (e.g. in the static book): short, stable
        return "gspnav dashboard (live controls need a kernel: make lab, or make dashboard)"


def controls_state(board):
    """The :class:`State` the dashboard's controls describe."""
    c = board.controls
    return State(
        groups=tuple(g for g, box in board.group_boxes.items() if box.value),
        sigma_multiplier=_on_grid(c["sigma_multiplier"].value), random_draw=bool(c["random_draw"].value),
        seed=int(c["seed"].value), t_correction_s=float(c["t_correction_s"].value),
        gnss_sigma_r_m=float(c["gnss_sigma_r_m"].value),
        gnss_sigma_v_mps=float(c["gnss_sigma_v_mps"].value),
        R_scale=float(c["R_scale"].value), P0_scale=float(c["P0_scale"].value),
        variant=c["variant"].value, quantity=c["quantity"].value)


def _on_grid(value):
    """A slider's value without the last-digit error of the browser's step arithmetic
    (1.2499999999999998 for 1 + 0.25): rounded to 12 decimals, so that the magnitude the browser
    sends is the one whose axes were drawn ahead."""
    return round(float(value), 12)


def estimates_shown(board):
    """True while the estimates panel is open."""
    return board.estimates_panel.selected_index == 0


def refresh(board, curves=True):
    """Render the dashboard's current state into its outputs (the body of every callback).

    Draws the estimates only while their panel is open.  A rejected input (``ValueError``)
    is shown in ``board.status`` and leaves the outputs as they were.
    """
    try:
        out = render(controls_state(board), board.workbench, curves=curves,
                     estimates=estimates_shown(board))
    except ValueError as exc:
        board.status.value = f'<span style="color: #b00">{html.escape(str(exc))}</span>'
        return
    board.previous_state, board.shown_state = board.shown_state, validate(controls_state(board), board.flight)
    if out.figure_png is not None:
        board.figure.value = out.figure_png
    if out.estimates_png is not None:
        board.estimates.value = out.estimates_png
    board.table.value = _table_html(out.table)
    board.status.value = ""
    board.updates += 1
    _schedule_draw_ahead(board)


def _schedule_draw_ahead(board):
    """Have the kernel's event loop, once it is idle, render the frames of the neighbouring slider
    steps (:meth:`Workbench.render_ahead`; not while the estimates are shown, which every move
    draws anyway), then draw the backgrounds still missing (:meth:`Workbench.draw_ahead`): one
    frame or background per call, so that a message never waits for more than one, until none is
    missing.

    Without a running event loop (a script, the tests) nothing is scheduled.
    """
    try:
        loop = asyncio.get_running_loop()
    except RuntimeError:
        return
    pending = getattr(board, "_draw_ahead", None)
    if pending is not None:
        pending.cancel()
    state, previous = board.shown_state, board.previous_state
    updates = board.updates

    def step():
        board._draw_ahead = None
        if board.updates != updates:            # a newer update came first: it schedules its own
            return
        bench = board.workbench
        if (not estimates_shown(board) and bench.render_ahead(state, previous)) or bench.draw_ahead(state):
            board._draw_ahead = loop.call_later(DRAW_AHEAD_DELAY_S, step)

    board._draw_ahead = loop.call_later(DRAW_AHEAD_DELAY_S, step)


def apply_state(board, state):
    """Set every control from a :class:`State` and render once."""
    s = validate(state, board.flight)
    board._quiet = True
    try:
        for g, box in board.group_boxes.items():
            box.value = g in s.groups
        for f in fields(State):
            if f.name != "groups":
                board.controls[f.name].value = getattr(s, f.name)
        board.controls["preset"].value = _preset_of(s.groups)
        board.controls["seed"].disabled = not s.random_draw
    finally:
        board._quiet = False
    refresh(board)


def _preset_of(groups):
    for name in _scenarios.THESIS_SCENARIOS:
        if groups_of(name) == tuple(groups):
            return name
    return "custom"


def _on_change(board, change):
    if board._quiet:
        return
    if change is not None and change.get("owner") is board.estimates_panel:
        if estimates_shown(board):
            refresh(board, curves=False)        # only the newly visible estimates
        return
    if change is not None and change.get("owner") is board.controls["preset"]:
        if change["new"] == "custom":
            return
        board._quiet = True
        try:
            chosen = set(groups_of(change["new"]))
            for g, box in board.group_boxes.items():
                box.value = g in chosen
        finally:
            board._quiet = False
    elif change is not None and change.get("owner") in board.group_boxes.values():
        board._quiet = True
        try:
            board.controls["preset"].value = _preset_of(controls_state(board).groups)
        finally:
            board._quiet = False
    board.controls["seed"].disabled = not board.controls["random_draw"].value
    refresh(board)


def dashboard(flight=None, *, scenario="all", state=None, show_estimates=False):
    """Build the interactive dashboard.

    Parameters
    ----------
    flight : gspnav.model.flight.Flight, gspnav.experiments.scenarios.Prepared or Workbench, optional
        Default: the reference flight (:func:`gspnav.model.flight.reference`).
    scenario : str or iterable of str
        Initial error groups: a thesis scenario name or parameter names (whole groups).
    state : State, optional
        Initial values of every control (overrides ``scenario``).
    show_estimates : bool
        Open the estimates panel from the start (each update then also draws the estimates).

    Returns
    -------
    Dashboard
        An ``ipywidgets.VBox``; display it.  Its controls call :func:`refresh` on every change.
    """
    bench = _workbench(flight)
    flight = bench.flight
    s = validate(state if state is not None else State(groups=groups_of(scenario)), flight)
    t_lo, t_hi = limits(flight)
    style = {"description_width": "9em"}
    wide = W.Layout(width="100%")

    def slider(cls, name, description, **kw):
        w = cls(value=getattr(s, name), description=description, continuous_update=False,
                style=style, layout=wide, **kw)
        return w

    c = {}
    c["preset"] = W.Dropdown(options=[*_scenarios.THESIS_SCENARIOS, "custom"],
                             value=_preset_of(s.groups), description="experiment",
                             style=style, layout=wide)
    boxes = {g: W.Checkbox(value=g in s.groups, description=GROUP_LABELS.get(g, spec["title"]),
                           tooltip=spec["title"], indent=False, layout=W.Layout(width="48%"))
             for g, spec in _errors.GROUPS.items()}
    c["sigma_multiplier"] = slider(W.FloatSlider, "sigma_multiplier", "magnitude, ×3σ",
                                   min=RANGES["sigma_multiplier"][1], max=RANGES["sigma_multiplier"][2],
                                   step=MAGNITUDE_STEP, readout_format=".2f")
    c["sigma_multiplier"].add_class("gspnav-magnitude")
    c["random_draw"] = W.Checkbox(value=s.random_draw, description="seeded random draw", indent=False)
    c["seed"] = W.BoundedIntText(value=s.seed, min=RANGES["seed"][1], max=RANGES["seed"][2],
                                 description="seed", continuous_update=False, disabled=not s.random_draw,
                                 style={"description_width": "3em"}, layout=W.Layout(width="12em"))
    c["t_correction_s"] = slider(W.FloatSlider, "t_correction_s", "correction time, s",
                                 min=t_lo, max=t_hi, step=T_CORRECTION_STEP_S, readout_format=".1f")
    c["t_correction_s"].add_class("gspnav-t-correction")
    c["gnss_sigma_r_m"] = slider(W.FloatSlider, "gnss_sigma_r_m", "GNSS σ_r, m",
                                 min=0.0, max=RANGES["gnss_sigma_r_m"][2], step=0.5, readout_format=".1f")
    c["gnss_sigma_v_mps"] = slider(W.FloatSlider, "gnss_sigma_v_mps", "GNSS σ_v, m/s",
                                   min=0.0, max=RANGES["gnss_sigma_v_mps"][2], step=0.01,
                                   readout_format=".2f")
    c["R_scale"] = slider(W.FloatLogSlider, "R_scale", "filter R scale", base=10,
                          min=math.log10(RANGES["R_scale"][1]), max=math.log10(RANGES["R_scale"][2]),
                          step=0.25, readout_format=".3g")
    c["P0_scale"] = slider(W.FloatLogSlider, "P0_scale", "filter P₀ scale", base=10,
                           min=math.log10(RANGES["P0_scale"][1]), max=math.log10(RANGES["P0_scale"][2]),
                           step=0.25, readout_format=".3g")
    c["variant"] = W.ToggleButtons(options=list(VARIANTS), value=s.variant, description="compensation",
                                   style={**style, "button_width": "7em"})
    c["quantity"] = W.ToggleButtons(options=[("position δr", "dr"), ("velocity δv", "dv")],
                                    value=s.quantity, description="curves",
                                    style={**style, "button_width": "7em"})

    def head(text):
        return W.HTML(f"<b>{html.escape(text)}</b>")

    controls = W.VBox([
        head("Injected instrument errors"), c["preset"],
        W.HBox(list(boxes.values()), layout=W.Layout(flex_flow="row wrap")),
        c["sigma_multiplier"], W.HBox([c["random_draw"], c["seed"]]),
        head("GNSS correction"), c["t_correction_s"], c["gnss_sigma_r_m"], c["gnss_sigma_v_mps"],
        head("Kalman filter and compensation"), c["R_scale"], c["P0_scale"], c["variant"],
        head("Display"), c["quantity"],
    ], layout=W.Layout(width="420px", min_width="360px", padding="0 12px 0 0"))

    figure = W.Image(format="png", layout=W.Layout(width="100%", max_width="900px"))
    figure.add_class("gspnav-figure")
    estimates = W.Image(format="png", layout=W.Layout(width="100%", max_width="900px"))
    estimates.add_class("gspnav-estimates")
    table = W.HTML()
    table.add_class("gspnav-table")
    status = W.HTML()
    status.add_class("gspnav-status")
    panel = W.Accordion(children=[estimates], titles=("Kalman estimates in 3σ units, ±√P "
                                                      "(open to draw; slower)",),
                        selected_index=0 if show_estimates else None, layout=W.Layout(max_width="900px"))
    panel.add_class("gspnav-estimates-panel")
    outputs = W.VBox([head("Reference − telemetry, three curves per axis"), figure,
                      head("End of flight"), table, status, panel],
                     layout=W.Layout(flex="1 1 auto", min_width="420px"))

    board = Dashboard([W.HBox([controls, outputs], layout=W.Layout(flex_flow="row wrap"))])
    board.add_class("gspnav-dashboard")
    board.controls, board.group_boxes = c, boxes
    board.figure, board.estimates, board.table, board.status = figure, estimates, table, status
    board.estimates_panel = panel
    board.flight, board.workbench, board.updates, board._quiet = flight, bench, 0, False
    board.previous_state = board.shown_state = None
    refresh(board)
    callback = functools.partial(_on_change, board)
    for w in [*c.values(), *boxes.values()]:
        w.observe(callback, names="value")
    panel.observe(callback, names="selected_index")
    return board
