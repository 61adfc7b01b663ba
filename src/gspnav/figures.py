"""Every figure and table of the book, by name, reproducible from the shell.

The chapters of the book (``notebooks/*.ipynb``) show figures and tables; this module names each
of them (:data:`FIGURES`, ``chapter.short_name`` → :class:`Entry`) and gives each a *builder*,
a function of the flight that returns what the book shows: a :class:`matplotlib.figure.Figure`,
or a table as a string (Markdown, or the plain text the book prints).  The builders only call
the package (:mod:`gspnav.plots`, :mod:`gspnav.scenarios`, :mod:`gspnav.influence`,
:mod:`gspnav.errata`, …); the notebook cells that show these figures and tables call the same
builders (passing what the chapter has already computed by keyword, so that nothing is computed
twice), so the book and the shell cannot drift apart.

:func:`write` builds a selection and writes it to a folder — figures as ``<name>.png``
(byte-deterministic, :func:`gspnav.widgets.figure_png`), tables as ``<name>.md`` — atomically,
with an ``index.md``; :func:`main` is the ``figures`` command line (``python -m gspnav figures``).

For the pages with precomputed (kernel-free) sliders the registry holds the figure and the table
of the slider's default state (correction at 295.5 s, every parameter at 1 × 3σ), not every frame.
The book's slider frames share their y-limits over the whole grid; the registry's figure is the
same state drawn on its own (:func:`gspnav.widgets.curves`), so its y-limits are its own.

This module is the last of the package's one-way data flow: it imports any module, and only
notebooks import it.
"""

import argparse
import functools
import sys
import textwrap
import time
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

import numpy as np

from gspnav import (correction, derivation, errata, errors, influence, io, montecarlo, observability, plots,
                    scenarios, trajectory, widgets)

#: The chapters, in the order of the book (``_toc.yml``).
CHAPTERS = ("reference_flight", "error_model", "derivation", "injection_correction",
            "kalman_estimation", "dashboard", "observability", "montecarlo", "errata")

#: Kinds of entries: a figure (PNG), a Markdown table, or a plain-text table (printed in the book).
KINDS = ("figure", "markdown", "text")


@dataclass(frozen=True)
class Entry:
    """One figure or table of the book.

    Attributes
    ----------
    name : str
        ``chapter.short_name``.
    chapter : str
        The notebook (one of :data:`CHAPTERS`).
    kind : {"figure", "markdown", "text"}
        What :attr:`builder` returns: a figure, a Markdown table, a plain-text table.
    description : str
        One line.
    builder : callable
        ``builder(flight) -> matplotlib.figure.Figure`` (kind ``figure``) or ``-> str``.
    """

    name: str
    chapter: str
    kind: str
    description: str
    builder: object

    @property
    def filename(self):
        """The file :func:`write` writes: ``<name>.png`` for a figure, ``<name>.md`` for a table."""
        return f"{self.name}.png" if self.kind == "figure" else f"{self.name}.md"


_ENTRIES = {}


def _register(name, kind, description, builder):
    chapter = name.split(".")[0]
    if chapter not in CHAPTERS or kind not in KINDS or name in _ENTRIES:
        raise ValueError(f"registry entry {name!r} ({kind}): bad chapter, kind or duplicate name")
    _ENTRIES[name] = Entry(name, chapter, kind, description, builder)


def _entry(name, kind, description, convert=None):
    """Decorator: register the function as the builder of ``name`` (``convert`` its output)."""
    def deco(fn):
        _register(name, kind, description, fn if convert is None else _converted(fn, convert))
        return fn
    return deco


def _converted(fn, convert):
    @functools.wraps(fn)
    def builder(flight=None):
        return convert(fn(flight))
    return builder


def _markdown(table):
    """The Markdown of an :class:`gspnav.errata.Table` (what the book renders)."""
    return table._repr_markdown_()


class Context:
    """The derived data several builders share, computed on first use and held by the caller.

    :func:`write` and :func:`build` make one per call and pass it to every builder, so a whole
    build computes each analysis once; a builder called with a plain flight (or nothing) makes
    its own.  Nothing is kept between calls at module level.

    Parameters
    ----------
    flight : gspnav.trajectory.Flight, optional
        Default: the reference flight.
    mc_runs : int
        Runs of each Monte Carlo experiment (the chapter's :data:`MC_RUNS`; the unit tests use
        fewer).
    workers : int
        Worker processes of the Monte Carlo runs.
    """

    def __init__(self, flight=None, *, mc_runs=None, workers=None):
        self.flight = trajectory.reference() if flight is None else flight
        self.mc_runs = MC_RUNS if mc_runs is None else int(mc_runs)
        self.workers = _WORKERS if workers is None else int(workers)
        self._memo = {}

    def _get(self, key, make):
        if key not in self._memo:
            self._memo[key] = make()
        return self._memo[key]

    @property
    def prepared(self):
        """:func:`gspnav.scenarios.prepare` of the flight (default filter settings)."""
        return self._get("prepared", lambda: scenarios.prepare(self.flight))

    def generated(self):
        """:func:`gspnav.trajectory.generate` (the generator's own flight)."""
        return self._get("generated", trajectory.generate)

    def observability(self, noisy=False):
        """The consistent set-up's :func:`gspnav.observability.analyze` (``noisy``: GNSS-noise R)."""
        opts = dict(gnss_sigma_r_m=NOISE_R_M, gnss_sigma_v_mps=NOISE_V_MPS) if noisy else {}
        return self._get(("observability", bool(noisy)),
                         lambda: observability.analyze(self.prepared, "consistent", **opts))

    def mc_experiments(self):
        """Every scenario × variant, ``mc_runs`` nonlinear runs."""
        def make():
            return {f"{sc} / {v}": montecarlo.run_montecarlo(self.prepared, sc, v, self.mc_runs, MC_SEED,
                                                              workers=self.workers)
                    for sc in scenarios.THESIS_SCENARIOS for v in correction.VARIANTS}
        return self._get("mc_experiments", make)

    def mc_consistency(self):
        """The consistency runs (scenario ``all``)."""
        def make():
            noisy = dict(gnss_sigma_r_m=NOISE_R_M, gnss_sigma_v_mps=NOISE_V_MPS,
                         P0_scale=montecarlo.P0_SCALE_MATCHED)
            runs = {
                "linear, P0 and R matched": dict(injection="linear", **noisy),
                "nonlinear, P0 and R matched": dict(injection="nonlinear", **noisy),
                "nonlinear, listing variant (P − KHP), matched": dict(injection="nonlinear", variant="listing",
                                                                       **noisy),
                "nonlinear, the thesis's P0 = I, R = 1e-4·I, no noise": dict(injection="nonlinear"),
            }
            return {k: montecarlo.run_montecarlo(self.prepared, "all", o.pop("variant", "consistent"),
                                                 self.mc_runs, MC_SEED + 1, workers=self.workers, **o)
                    for k, o in runs.items()}
        return self._get("mc_consistency", make)


def _ctx(source):
    """``source`` if it is a :class:`Context`, else a new one for the flight (or the reference)."""
    return source if isinstance(source, Context) else Context(source)


def _flight(source):
    """The flight of a :class:`Context`, a flight, or the reference flight for ``None``."""
    if isinstance(source, Context):
        return source.flight
    return trajectory.reference() if source is None else source


def _source(source):
    """What :func:`gspnav.scenarios.run_scenario` takes: the context's prepared data, or the flight."""
    return source.prepared if isinstance(source, Context) else _flight(source)


def _check_result(result, scenario, variant, argument="result"):
    if result.scenario != scenario or result.variant != variant:
        raise ValueError(f"{argument}: expected the run of scenario {scenario!r} with variant {variant!r}, "
                         f"got {result.scenario!r} / {result.variant!r}")
    return result


def _run(flight, result, scenario, variant="consistent", **options):
    """``result`` if given (checked), else :func:`gspnav.scenarios.run_scenario`."""
    if result is None:
        return scenarios.run_scenario(_source(flight), scenario, variant=variant, **options)
    return _check_result(result, scenario, variant)


# ============================================================================= reference flight
#: Load-factor limit drawn on the load figure, g (Arianespace, the checkpoints' accepted range).
G_LOAD_LIMIT = 4.3


@_entry("reference_flight.profile", "figure", "height, speed and flight-path angle against time")
def reference_flight_profile(flight=None):
    """Height, inertial and Earth-relative speed and flight-path angle (three panels).

    Parameters
    ----------
    flight : gspnav.trajectory.Flight, optional
        Default: the reference flight.

    Returns
    -------
    matplotlib.figure.Figure
    """
    flight = _flight(flight)
    p = trajectory.flight_profile(flight)
    return plots.plot_flight_profile(p.t_s, p.height_m, p.speed_mps, p.ground_speed_mps, p.fpa_deg,
                                     p.ground_fpa_deg, flight.events, trajectory.EVENT_SHORT_LABELS)


@_entry("reference_flight.apparent_acceleration", "figure", "apparent acceleration Ẇ in launch axes")
def reference_flight_apparent_acceleration(flight=None):
    """The specific force ``flight.wdot`` (N, 3), m/s², against time.

    Returns
    -------
    matplotlib.figure.Figure
    """
    flight = _flight(flight)
    return plots.plot_apparent_acceleration(flight.t, flight.wdot, flight.events, trajectory.EVENT_SHORT_LABELS)


@_entry("reference_flight.g_load", "figure", "load factor |Ẇ|/g₀ with the 4.3 g limit")
def reference_flight_g_load(flight=None):
    """Load factor ``|Ẇ| / g₀`` against time, with :data:`G_LOAD_LIMIT`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    flight = _flight(flight)
    return plots.plot_g_load(flight.t, trajectory.flight_profile(flight).g_load, flight.events,
                             trajectory.EVENT_SHORT_LABELS, limit=G_LOAD_LIMIT)


@_entry("reference_flight.checkpoints", "markdown", "checkpoints of the generated ascent beside published values")
def reference_flight_checkpoints(flight=None, *, generated=None):
    """The checkpoint table (:func:`gspnav.trajectory.checkpoints`) of the generator's ascent.

    Parameters
    ----------
    flight : gspnav.trajectory.Flight, optional
        Not used: the checkpoints are those of the generator's continuous solution.
    generated : gspnav.trajectory.GeneratedFlight, optional
        :func:`gspnav.trajectory.generate` output (default: generated here, about a second).

    Returns
    -------
    str
        Markdown table.
    """
    gen = _ctx(flight).generated() if generated is None else generated
    return trajectory.checkpoint_markdown(trajectory.checkpoints(gen))


@_entry("reference_flight.integrator_residual", "figure",
        "stored (listing integrator) minus continuous trajectory, position and velocity")
def reference_flight_integrator_residual(flight=None, *, generated=None):
    """The stored trajectory minus the generator's continuous one, δr (m) and δv (m/s).

    Parameters
    ----------
    flight : gspnav.trajectory.Flight, optional
        Default: the reference flight (the generator's sampled output).
    generated : gspnav.trajectory.GeneratedFlight, optional
        :func:`gspnav.trajectory.generate` output (default: generated here).

    Returns
    -------
    matplotlib.figure.Figure
    """
    gen = _ctx(flight).generated() if generated is None else generated
    flight = _flight(flight)
    return plots.plot_integrator_residual(flight.t, flight.r - gen.r_true, flight.v - gen.v_true,
                                          "stored (listing integrator) minus continuous solution",
                                          flight.events, trajectory.EVENT_SHORT_LABELS)


# ============================================================================= error model
@_entry("error_model.groups", "markdown", "the ten parameter groups, their thesis meaning and units")
def error_model_groups(flight=None):
    """:func:`gspnav.errors.groups_markdown` (the flight is not used)."""
    return errors.groups_markdown()


@_entry("error_model.presets", "markdown", "the two 3σ presets: listing Xzad and Table 1.5.1")
def error_model_presets(flight=None):
    """:func:`gspnav.errors.presets_markdown` (the flight is not used)."""
    return errors.presets_markdown()


@_entry("error_model.misprint", "markdown", "Table 1.5.1's drift unit: literal vs decided reading after 295.5 s")
def error_model_misprint(flight=None):
    """:func:`gspnav.errors.misprint_markdown` at 295.5 s and 4 g (the flight is not used)."""
    return errors.misprint_markdown(t_s=correction.T_CORRECTION_S, load_g=4.0)


@_entry("error_model.bias", "markdown", "the listing's bias: dtau, DP_3S, DP_3S_zad and the comment")
def error_model_bias(flight=None):
    """:func:`gspnav.errors.bias_markdown` (the flight is not used)."""
    return errors.bias_markdown()


# ============================================================================= derivation
#: Influence-function columns shown in the derivation chapter.
INFLUENCE_COLUMNS = ("gamma0", "omega_tau_x", "tau_y", "dv0_x")
#: Columns of the G0-approximation figure.
G0_COLUMNS = ("alpha0", "rho_y", "dv0_y")


@_entry("derivation.influence_columns", "figure", "influence functions of γ₀, ω_τx, τ_y, dv0_x per 3σ")
def derivation_influence_columns(flight=None, *, H=None):
    """Four columns of H (per 3σ of the listing preset) along the flight.

    Parameters
    ----------
    flight : gspnav.trajectory.Flight, optional
    H : ndarray, shape (N, 6, 30), optional
        :func:`gspnav.influence.influence_functions` of the flight (default: computed here).

    Returns
    -------
    matplotlib.figure.Figure
    """
    flight = _flight(flight)
    H = influence.influence_functions(flight) if H is None else H
    return plots.plot_influence_columns(flight.t, H, [errors.INDEX[n] for n in INFLUENCE_COLUMNS],
                                        errors.PARAMETER_NAMES, scale=errors.LISTING_3SIGMA_VECTOR,
                                        units_label="per 3σ")


def _g0_summary(flight, summary):
    if summary is None:
        return influence.g0_error_summary(_flight(flight), g0="thesis", t_marks_s=(correction.T_CORRECTION_S,))
    return summary


@_entry("derivation.g0_relative_difference", "figure",
        "relative error of the constant-G₀ and the no-gravity influence functions")
def derivation_g0_relative_difference(flight=None, *, summary=None):
    """Relative difference of the thesis's G₀ approximation and of G = 0 from the full H.

    Parameters
    ----------
    flight : gspnav.trajectory.Flight, optional
    summary : dict, optional
        :func:`gspnav.influence.g0_error_summary` with ``g0="thesis"`` (default: computed here).

    Returns
    -------
    matplotlib.figure.Figure
    """
    flight = _flight(flight)
    s = _g0_summary(flight, summary)
    return plots.plot_relative_difference(flight.t, s["H"], {"G0 (thesis)": s["H_g0"], "G = 0": s["H_nograv"]},
                                          [errors.INDEX[n] for n in G0_COLUMNS], errors.PARAMETER_NAMES,
                                          t_mark_s=correction.T_CORRECTION_S)


@_entry("derivation.text_comparisons", "markdown", "the thesis text's M matrices against the derivation")
def derivation_text_comparisons(flight=None):
    """:func:`gspnav.derivation.comparisons_markdown` of :func:`~gspnav.derivation.text_comparisons`."""
    return derivation.comparisons_markdown(derivation.text_comparisons())


@_entry("derivation.g0_error", "markdown", "error of the G₀ and G = 0 approximations per parameter")
def derivation_g0_error(flight=None, *, summary=None):
    """:func:`gspnav.influence.g0_error_markdown` (flight and up to 295.5 s).

    Parameters
    ----------
    flight : gspnav.trajectory.Flight, optional
    summary : dict, optional
        See :func:`derivation_g0_relative_difference`.

    Returns
    -------
    str
        Markdown table.
    """
    return influence.g0_error_markdown(_g0_summary(flight, summary))


# ============================================================================= injection and correction
@_entry("injection_correction.injected", "text", "the four scenarios' error groups and the listing's 3σ values")
def injection_correction_injected(flight=None):
    """The scenarios and the injected 3σ values in engineering units, as the chapter prints them.

    Returns
    -------
    str
        Plain text.
    """
    lines = []
    for name, names in scenarios.THESIS_SCENARIOS.items():
        groups = sorted({errors.GROUP_OF[n] for n in names}, key=list(errors.GROUPS).index)
        lines.append(f"{name:22s} {len(names):2d} parameters: " + ", ".join(errors.GROUPS[g]["title"] for g in groups))
    lines += ["", f"{'parameter':12s} {'3σ (listing, as injected)':>28s}"]
    lines += [f"{n:12s} {val:18.6g} {unit}" for n, g, val, unit in errors.table(errors.LISTING_3SIGMA, system="engineering")]
    return "\n".join(lines)


def injection_correction_scenario(flight=None, scenario="attitude", quantity="dr", *, results=None):
    """Three curves of a thesis scenario (consistent variant), listing's compensated curve dashed.

    Parameters
    ----------
    flight : gspnav.trajectory.Flight, optional
    scenario : str
        Key of :data:`gspnav.scenarios.THESIS_SCENARIOS`.
    quantity : {"dr", "dv"}
        Position or velocity difference, reference − telemetry.
    results : dict, optional
        ``{(scenario, variant): ScenarioResult}`` already run (default: run here).

    Returns
    -------
    matplotlib.figure.Figure
    """
    if scenario not in scenarios.THESIS_SCENARIOS:
        raise ValueError(f"scenario: unknown {scenario!r}; allowed: {list(scenarios.THESIS_SCENARIOS)}")
    res = {v: _run(flight, None if results is None else results[scenario, v], scenario, v)
           for v in ("consistent", "listing")}
    return plots.scenario_figure(res["consistent"], quantity, compare=res["listing"])


_SCENARIO_TITLES = {"attitude": "initial attitude (thesis Figs. 3.1, 3.2)",
                    "attitude+misalignment": "attitude and misalignment (Figs. 3.3, 3.4)",
                    "five_groups": "five groups (Figs. 3.5, 3.6)",
                    "all": "all 30 errors (Figs. 3.7–3.12)"}
_SCENARIO_SHORT = {"attitude": "attitude", "attitude+misalignment": "misalignment",
                   "five_groups": "five_groups", "all": "all"}
for _s, _title in _SCENARIO_TITLES.items():
    for _q, _what in (("dv", "velocity"), ("dr", "position")):
        _register(f"injection_correction.{_SCENARIO_SHORT[_s]}_{_q}",
                  "figure", f"{_what} errors, three curves: {_title}",
                  functools.partial(injection_correction_scenario, scenario=_s, quantity=_q))


@_entry("injection_correction.reduction", "text", "end-of-flight errors: every scenario × variant × curve")
def injection_correction_reduction(flight=None):
    """:func:`gspnav.scenarios.format_reduction_table` of :func:`~gspnav.scenarios.reduction_table`."""
    return scenarios.format_reduction_table(scenarios.reduction_table(_source(flight)))


@_entry("injection_correction.thesis_comparison", "text", "the reductions beside the thesis's claims")
def injection_correction_thesis_comparison(flight=None):
    """:func:`gspnav.scenarios.thesis_comparison` of :func:`~gspnav.scenarios.reduction_table`."""
    return scenarios.thesis_comparison(scenarios.reduction_table(_source(flight)))


@_entry("injection_correction.listing_fixes", "text", "the listing variant with one fix at a time (compensated)")
def injection_correction_listing_fixes(flight=None):
    """The reduction table over :func:`gspnav.correction.listing_fixes`, compensated curve only."""
    rows = scenarios.reduction_table(_source(flight), variants=correction.listing_fixes())
    return scenarios.format_reduction_table(rows, curves=("compensated",))


#: Yaw of the flight of the δ1-sign experiment, deg.
YAW_DEG = 20.0


@_entry("injection_correction.yawed", "text", "attitude + misalignment on a flight yawed by 20°: the δ1 sign fix")
def injection_correction_yawed(flight=None):
    """The reduction table on :func:`gspnav.scenarios.yawed_flight` for three variants."""
    fixes = {v.name: v for v in correction.listing_fixes()}
    rows = scenarios.reduction_table(scenarios.yawed_flight(_flight(flight), YAW_DEG),
                                     scenarios=["attitude+misalignment"],
                                     variants=[fixes["listing"], fixes["listing + delta1 sign"], fixes["consistent"]])
    return scenarios.format_reduction_table(rows, curves=("correction", "compensated"))


def slider_default(flight=None, scenario="all"):
    """The three-curve figure and the table of the kernel-free sliders' default frame.

    Correction at 295.5 s, every parameter of ``scenario`` at 1 × 3σ, thesis settings for the
    rest (:class:`gspnav.widgets.State` defaults; :func:`gspnav.static_widgets.frames`).

    Returns
    -------
    fig : matplotlib.figure.Figure
    table : str
    """
    return widgets.curves(widgets.State(groups=widgets.groups_of(scenario)), _flight(flight))


def _slider_figure(flight=None, *, scenario):
    return slider_default(flight, scenario)[0]


def _slider_table(flight=None, *, scenario):
    return slider_default(flight, scenario)[1]


def _register_slider(chapter, scenario, what, figure="slider", table="slider_table"):
    state = f"default frame ({what}, 295.5 s, 1 × 3σ)"
    _register(f"{chapter}.{figure}", "figure", f"kernel-free sliders, {state}: the figure",
              functools.partial(_slider_figure, scenario=scenario))
    _register(f"{chapter}.{table}", "text", f"kernel-free sliders, {state}: the table",
              functools.partial(_slider_table, scenario=scenario))


_register_slider("injection_correction", "five_groups", "five groups")


# ============================================================================= Kalman estimation
@_entry("kalman_estimation.attitude_estimates", "figure", "estimates of α₀, β₀, γ₀ (listing variant, Figs. 3.13–3.21)")
def kalman_estimation_attitude_estimates(flight=None, *, result=None):
    """Normalized estimates of the attitude errors with ±√P bands.

    Parameters
    ----------
    flight : gspnav.trajectory.Flight, optional
    result : gspnav.scenarios.ScenarioResult, optional
        The run of scenario ``attitude``, variant ``listing`` (default: run here).

    Returns
    -------
    matplotlib.figure.Figure
    """
    return plots.estimates_figure(_run(flight, result, "attitude", "listing"), names=["alpha0", "beta0", "gamma0"])


@_entry("kalman_estimation.attitude_gains", "figure", "Kalman gains of α₀ (Figs. 3.14, 3.15)")
def kalman_estimation_attitude_gains(flight=None, *, result=None):
    """Gains of α₀ on the six measurements; ``result`` as in :func:`kalman_estimation_attitude_estimates`."""
    return plots.gains_figure(_run(flight, result, "attitude", "listing"), "alpha0")


@_entry("kalman_estimation.misalignment_estimates", "figure", "estimates of δ₁, δ₂, δ₃ (listing variant, Figs. 3.22–3.30)")
def kalman_estimation_misalignment_estimates(flight=None, *, result=None):
    """Normalized misalignment estimates; ``result``: scenario ``attitude+misalignment``, variant ``listing``."""
    return plots.estimates_figure(_run(flight, result, "attitude+misalignment", "listing"),
                                  names=["delta1", "delta2", "delta3"])


@_entry("kalman_estimation.misalignment_gains", "figure", "Kalman gains of δ₂")
def kalman_estimation_misalignment_gains(flight=None, *, result=None):
    """Gains of δ₂; ``result`` as in :func:`kalman_estimation_misalignment_estimates`."""
    return plots.gains_figure(_run(flight, result, "attitude+misalignment", "listing"), "delta2")


@_entry("kalman_estimation.all_estimates", "figure", "estimates of all 30 parameters (consistent variant)")
def kalman_estimation_all_estimates(flight=None, *, result=None):
    """The 30 normalized estimates; ``result``: scenario ``all``, variant ``consistent``."""
    return plots.estimates_figure(_run(flight, result, "all", "consistent"))


@_entry("kalman_estimation.estimates_table", "text", "estimate, truth, √P and √P₀/√P of the 30 parameters")
def kalman_estimation_estimates_table(flight=None, *, result=None):
    """The chapter's table of the estimates at the correction (scenario ``all``, ``consistent``).

    Returns
    -------
    str
        Plain text.
    """
    res = _run(flight, result, "all", "consistent")
    lines = [f"{'parameter':12s} {'estimate':>9s} {'truth':>7s} {'sqrt(P)':>8s} {'sqrt(P0)/sqrt(P)':>17s}"]
    for i, n in enumerate(errors.PARAMETER_NAMES):
        s = res.sigma_history[-1, i]
        lines.append(f"{n:12s} {res.estimate[i]:9.3f} {res.truth[i]:7.3f} {s:8.4f} {1 / s:17.1f}")
    return "\n".join(lines)


#: GNSS noise levels of the chapter, (σ_r m, σ_v m/s) per axis, and the seed of the noise.
GNSS_NOISE_LEVELS = ((0.0, 0.0), (2.5, 0.1), (5.0, 0.2))
#: Seed of the GNSS noise of the chapter's noisy runs.
GNSS_SEED = 1


@_entry("kalman_estimation.nis", "text", "mean NIS and reductions under GNSS noise, both variants")
def kalman_estimation_nis(flight=None):
    """Mean NIS and % reduction (correction, compensated) for :data:`GNSS_NOISE_LEVELS`, all errors.

    Returns
    -------
    str
        Plain text.
    """
    src = _source(flight)
    lines = [f"{'GNSS noise':>22s} {'variant':>10s} {'mean NIS':>9s} {'correction':>11s} {'compensated':>12s}"]
    for sr, sv in GNSS_NOISE_LEVELS:
        for v in correction.VARIANTS:
            res = scenarios.run_scenario(src, "all", variant=v, gnss_sigma_r_m=sr, gnss_sigma_v_mps=sv,
                                         gnss_seed=GNSS_SEED)
            rows = {r["curve"]: r for r in res.table}
            lines.append(f"{sr:6.1f} m, {sv:4.2f} m/s {v:>10s} {np.mean(res.nis):9.2f} "
                         f"{rows['correction']['reduction_r_pct']:10.2f}% {rows['compensated']['reduction_r_pct']:11.2f}%")
    return "\n".join(lines)


@_entry("kalman_estimation.noisy_estimates", "figure", "six estimates with 5 m / 0.2 m/s GNSS noise")
def kalman_estimation_noisy_estimates(flight=None, *, result=None):
    """Estimates of α₀, γ₀, δ₂, ρ_x, ρ_y, dv0_x under the largest GNSS noise of :data:`GNSS_NOISE_LEVELS`.

    Parameters
    ----------
    flight : gspnav.trajectory.Flight, optional
    result : gspnav.scenarios.ScenarioResult, optional
        The run of scenario ``all`` (consistent) with that noise and :data:`GNSS_SEED`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    sr, sv = GNSS_NOISE_LEVELS[-1]
    res = _run(flight, result, "all", "consistent", gnss_sigma_r_m=sr, gnss_sigma_v_mps=sv, gnss_seed=GNSS_SEED)
    return plots.estimates_figure(res, names=["alpha0", "gamma0", "delta2", "rho_x", "rho_y", "dv0_x"])


_register_slider("kalman_estimation", "all", "all 30 errors")

# ============================================================================= dashboard
_register_slider("dashboard", "all", "all 30 errors", figure="curves", table="table")


# ============================================================================= errata
def _verdicts(flight=None, *, group):
    """The Markdown of :func:`gspnav.errata.verdict_table` of ``group`` (the flight is not used)."""
    return _markdown(errata.verdict_table(group))


def _register_verdicts(*groups):
    titles = dict(errata.ITEM_GROUPS)
    for g in groups:
        _register(f"errata.verdicts_{g}", "markdown", f"verdicts: {titles[g].split(' (')[0]}",
                  functools.partial(_verdicts, group=g))


_register_verdicts("counts", "table")


@_entry("errata.table_vs_listing", "markdown", "Table 1.5.1 (decided reading) against the listing's Xzad, SI",
        convert=_markdown)
def errata_table_vs_listing(flight=None):
    """Table 1.5.1 against ``Xzad`` (:func:`gspnav.errata.table_vs_listing`), the flight not used.

    Returns
    -------
    gspnav.errata.Table
        (The registry's builder returns its Markdown.)
    """
    return errata.Table(
        ("rows", "parameters", "printed", "Table (SI)", "listing Xzad (SI)", "SI unit", "Table / listing"),
        [(f"{r['rows'][0]}-{r['rows'][1]}", ", ".join(r["names"]), r["printed"], f"{r['table_si']:.4e}",
          f"{r['listing_si']:.4e}", r["unit_si"], f"{r['ratio']:.3f}") for r in errata.table_vs_listing()])


_register_verdicts("filter")


def _experiment(flight, experiment):
    return errata.normalization_experiment(_flight(flight)) if experiment is None else experiment


@_entry("errata.normalization", "markdown", "attitude estimates for 3σ/1σ normalization and both measurement signs",
        convert=_markdown)
def errata_normalization(flight=None, *, experiment=None):
    """Final estimates of :func:`gspnav.errata.normalization_experiment`.

    Parameters
    ----------
    flight : gspnav.trajectory.Flight, optional
    experiment : dict, optional
        Its output (default: run here).

    Returns
    -------
    gspnav.errata.Table
    """
    ne = _experiment(flight, experiment)
    return errata.Table(("normalization", "measurement", "alpha0", "beta0", "gamma0"),
                        [(k[0], k[1], *(f"{x:+.3f}" for x in v)) for k, v in ne["estimates"].items()])


#: Legend labels of the four normalization/sign runs.
NORMALIZATION_LABELS = {("3σ", "ETM − TMS"): "3σ, ETM − TMS (listing)", ("3σ", "TMS − ETM"): "3σ, TMS − ETM ((1.3.3))",
                        ("1σ", "ETM − TMS"): "1σ ((1.3.10)), ETM − TMS", ("1σ", "TMS − ETM"): "1σ, TMS − ETM"}


@_entry("errata.normalization_estimates", "figure", "estimate histories of the four normalization/sign runs")
def errata_normalization_estimates(flight=None, *, experiment=None):
    """The histories of :func:`gspnav.errata.normalization_experiment`; ``experiment`` as in
    :func:`errata_normalization`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    ne = _experiment(flight, experiment)
    return plots.plot_errata_estimates(ne["t_updates"], {NORMALIZATION_LABELS[k]: v for k, v in ne["histories"].items()},
                                       ne["names"])


@_entry("errata.printed_h", "markdown", "the printed H columns α0, β0, V_z0 against ours at the last update",
        convert=_markdown)
def errata_printed_h(flight=None, *, t_s=None, comparison=None):
    """Printed H of §2.4 against :func:`gspnav.errata.normalized_h` at the listing's last update.

    Parameters
    ----------
    flight : gspnav.trajectory.Flight, optional
    t_s : float, optional
    comparison : list of dict, optional
        The update time and :func:`gspnav.errata.printed_h_versus` of the normalized H there
        (both or neither; default: computed here).

    Returns
    -------
    gspnav.errata.Table
    """
    if (t_s is None) != (comparison is None):
        raise ValueError("t_s, comparison: give both or neither")
    if comparison is None:
        t_s, Hn = errata.normalized_h(_flight(flight), errata.LISTING_TKOR_S)
        comparison = errata.printed_h_versus(Hn)
    rows = [f"{r} at t = {t_s:.2f} s" for r in ("dx (m)", "dy (m)", "dz (m)", "dVx (m/s)", "dVy (m/s)", "dVz (m/s)")]
    return errata.Table(["row"] + [f"{c['name']} {w}" for c in comparison for w in ("printed", "ours")],
                        [(rows[i], *(f"{c[w][i]:+.4f}" for c in comparison for w in ("printed", "ours")))
                         for i in range(6)])


_register_verdicts("accel", "delta", "drift")


#: The drift formulas of §2.1/§2.2 compared in the errata (labels of
#: :func:`gspnav.derivation.text_comparisons`).
DRIFT_FORMULAS = ("(2.1.19) M_theta", "§2.2 item 3 (α0 β0 γ0)", "(2.1.20) M_omega_tau", "§2.2 item 4 (ω_τ)",
                  "(2.1.21) ΔB_ω_ε (first formula)", "(2.1.21) M_ω_ε (second formula)", "§2.2 item 5 (ω_ε)",
                  "(2.1.22) ΔB_ω_ρ (first formula)", "(2.1.22) M_ω_ρ (second formula)", "§2.2 item 6 (ω_ρ)",
                  "(2.1.23) ΔB_ω_h (first formula)", "(2.1.23) M_ω_h (second formula)", "§2.2 item 7 (ω_h)",
                  "(2.1.24) M_ω_ν (second formula, per g² units)", "§2.2 item 8 (ω_ν)")


@_entry("errata.drift_formulas", "markdown", "the text's drift influence matrices against the derived Jacobian",
        convert=_markdown)
def errata_drift_formulas(flight=None, *, comparisons=None):
    """Which of :data:`DRIFT_FORMULAS` equal the derived Jacobian.

    Parameters
    ----------
    flight : gspnav.trajectory.Flight, optional
        Not used.
    comparisons : dict, optional
        ``{label: comparison}`` of :func:`gspnav.derivation.text_comparisons` (default: computed).

    Returns
    -------
    gspnav.errata.Table
    """
    tc = {c["label"]: c for c in derivation.text_comparisons()} if comparisons is None else comparisons
    return errata.Table(("text formula", "§4 items", "equals the derived Jacobian"),
                        [(lab, ", ".join(map(str, tc[lab]["section4"])) or "-", "yes" if tc[lab]["agrees"] else "NO")
                         for lab in DRIFT_FORMULAS])


_register_verdicts("gravity", "model", "results", "listing", "names", "found")


@_entry("errata.gradient_table", "markdown", "exact J2 gradient along the flight against G0 = λ·diag(−1, 2, −1)",
        convert=_markdown)
def errata_gradient_table(flight=None, *, rows=None):
    """:func:`gspnav.errata.gradient_along_flight` as a table.

    Parameters
    ----------
    flight : gspnav.trajectory.Flight, optional
    rows : list of dict, optional
        Its output (default: computed here).

    Returns
    -------
    gspnav.errata.Table
    """
    ga = errata.gradient_along_flight(_flight(flight)) if rows is None else rows
    return errata.Table(("t (s)", "x/r", "G[x,y]/λ", "(GM/r³)/λ", "max abs(G/λ − diag(−1,2,−1))",
                         "max abs(G/λ − printed G0/λ)"),
                        [(f"{r['t']:.2f}", f"{r['x_over_r']:+.4f}", f"{r['off_xy']:+.4f}", f"{r['scale']:.4f}",
                          f"{r['max_dev']:.4f}", f"{r['max_dev_printed']:.4f}") for r in ga])


#: Times of the gradient figure, s (every 2 s up to the listing's Tkor).
GRADIENT_TIMES_S = np.arange(0.0, 296.0, 2.0)


@_entry("errata.gradient", "figure", "gravity gradient along the flight against the constant G0")
def errata_gradient(flight=None):
    """:func:`gspnav.plots.plot_errata_gradient` of :func:`gspnav.errata.gradient_series`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    gs = errata.gradient_series(_flight(flight), GRADIENT_TIMES_S)
    return plots.plot_errata_gradient(gs["t"], gs["off_xy"], gs["scale"], gs["max_dev"], t_mark_s=errata.LISTING_TKOR_S)


@_entry("errata.categories", "markdown", "items per verdict category", convert=_markdown)
def errata_categories(flight=None):
    """:func:`gspnav.errata.category_counts` with the total, as a :class:`gspnav.errata.Table`."""
    cnt = errata.category_counts()
    return errata.Table(("category", "items"), [(k, v) for k, v in cnt.items()] + [("total", sum(cnt.values()))])


@_entry("errata.summary", "markdown", "every item: group, verdict category, kind of evidence", convert=_markdown)
def errata_summary(flight=None):
    """:func:`gspnav.errata.summary_table`."""
    return errata.summary_table()



# ============================================================================= observability
#: GNSS noise of the noise-matched filter set-up of the observability and Monte Carlo chapters.
NOISE_R_M, NOISE_V_MPS = 5.0, 0.2


def observability_analysis(flight=None, *, noisy=False):
    """:func:`gspnav.observability.analyze` of the consistent set-up (:meth:`Context.observability`).

    ``noisy``: R for GNSS noise of :data:`NOISE_R_M`, :data:`NOISE_V_MPS` instead of ``1e-4·I``.
    ``flight``: a flight or a :class:`Context` (which keeps the analysis for its other builders).
    """
    return _ctx(flight).observability(bool(noisy))


@_entry("observability.spectrum", "figure", "eigenvalues of the information matrix against time")
def observability_spectrum(flight=None, *, obs=None):
    obs = observability_analysis(flight) if obs is None else obs
    return plots.plot_information_spectrum(obs.t_s, obs.eigenvalues, t_mark_s=obs.setup.t_correction)


@_entry("observability.degree", "figure", "posterior σ / prior σ of every parameter against time, by group")
def observability_degree(flight=None, *, obs=None):
    obs = observability_analysis(flight) if obs is None else obs
    return plots.plot_observability_degree(obs.t_s, obs.ratio, errors.GROUPS, errors.PARAMETER_NAMES,
                                           latex=errors.PARAMETER_LATEX)


@_entry("observability.groups", "markdown", "degree of observability per group at the correction, two R")
def observability_groups(flight=None, *, obs=None, obs_noisy=None):
    obs = observability_analysis(flight) if obs is None else obs
    obs_noisy = observability_analysis(flight, noisy=True) if obs_noisy is None else obs_noisy
    a = observability.group_observability(obs.P[-1], obs.P0)
    b = observability.group_observability(obs_noisy.P[-1], obs_noisy.P0)
    rows = [[x["title"], f"{x['rms_ratio']:.3f}", f"{x['best_ratio']:.3f}", f"{x['worst_ratio']:.3f}",
             f"{y['rms_ratio']:.3f}", f"{y['worst_ratio']:.3f}"] for x, y in zip(a, b)]
    return errors.markdown_table(
        ["group", "RMS σ ratio, R = 1e-4·I", "best direction", "worst direction",
         f"RMS, GNSS {NOISE_R_M:g} m / {NOISE_V_MPS:g} m/s", "worst"], rows)


@_entry("observability.similarity", "figure", "|cos| between the measurement columns of the parameters")
def observability_similarity(flight=None, *, obs=None):
    obs = observability_analysis(flight) if obs is None else obs
    return plots.plot_column_similarity(observability.column_similarity(obs.setup), errors.PARAMETER_NAMES,
                                        [errors.GROUP_OF[n] for n in errors.PARAMETER_NAMES])


@_entry("observability.directions", "markdown", "the poorly observable directions at the correction")
def observability_directions(flight=None, *, obs=None):
    obs = observability_analysis(flight) if obs is None else obs
    return observability.directions_markdown(observability.poor_directions(obs.P[-1], obs.P0), obs.setup)


@_entry("observability.information", "markdown",
        "information per parameter: alone, the filter's σ ratio, and what other columns leave to it")
def observability_information(flight=None, *, obs=None):
    obs = observability_analysis(flight) if obs is None else obs
    ratio = obs.ratio[-1]
    rows = sorted(observability.parameter_information(obs.setup), key=lambda r: -ratio[errors.INDEX[r["name"]]])
    return observability.information_markdown(rows, ratio)


def observability_predictions(flight=None, *, obs=None):
    """Linear prediction and nonlinear experiment for the four scenarios (consistent variant)."""
    ctx = _ctx(flight)
    obs = ctx.observability() if obs is None else obs
    T = observability.tail_sensitivity(obs.setup.prepared, obs.setup.t_correction)
    rows = []
    for sc in scenarios.THESIS_SCENARIOS:
        _, p = scenarios.scenario_errors(sc)
        res = scenarios.run_scenario(obs.setup.prepared, sc, "consistent")
        rows.append(dict(scenario=sc, prediction=observability.linear_prediction(obs.setup.prepared, p, obs, T),
                         nonlinear=[r["end_dr_m"] for r in res.table]))
    return rows


@_entry("observability.prediction", "markdown",
        "compensated end-of-flight error: linear theory (x̂ − x = −P P0⁻¹ x) against the experiments")
def observability_prediction(flight=None, *, rows=None):
    return observability.prediction_markdown(observability_predictions(flight) if rows is None else rows)


# ============================================================================= Monte Carlo
#: Runs and seed of the Monte Carlo chapter.
MC_RUNS, MC_SEED = 1000, 0


#: Worker processes of the chapter's Monte Carlo runs.
_WORKERS = 2


def montecarlo_experiments(flight=None):
    """The chapter's runs: every scenario × variant, :data:`MC_RUNS` nonlinear runs (:meth:`Context.mc_experiments`)."""
    return _ctx(flight).mc_experiments()


def montecarlo_consistency_runs(flight=None):
    """The chapter's consistency runs (scenario ``all``; :meth:`Context.mc_consistency`)."""
    return _ctx(flight).mc_consistency()


@_entry("montecarlo.summary", "markdown", "end-of-flight position error and reduction, every scenario × variant")
def montecarlo_summary(flight=None, *, results=None):
    return montecarlo.summary_markdown(montecarlo_experiments(flight) if results is None else results)


@_entry("montecarlo.end_dr", "figure", "histograms of the end-of-flight position error, consistent variant")
def montecarlo_end_dr(flight=None, *, results=None, variant="consistent"):
    results = montecarlo_experiments(flight) if results is None else results
    return plots.plot_end_error_histograms({k: r for k, r in results.items() if k.endswith(variant)})


@_entry("montecarlo.end_dr_listing", "figure", "histograms of the end-of-flight position error, listing variant")
def montecarlo_end_dr_listing(flight=None, *, results=None):
    return montecarlo_end_dr(flight, results=results, variant="listing")


@_entry("montecarlo.reduction", "figure", "histograms of the per-run reduction, every scenario × variant")
def montecarlo_reduction(flight=None, *, results=None):
    return plots.plot_reduction_histograms(montecarlo_experiments(flight) if results is None else results)


@_entry("montecarlo.consistency", "markdown", "average NEES and NIS against their 95 % χ² bands")
def montecarlo_consistency(flight=None, *, runs=None):
    return montecarlo.consistency_markdown(montecarlo_consistency_runs(flight) if runs is None else runs)


def _consistency_plot(flight, runs, key):
    runs = montecarlo_consistency_runs(flight) if runs is None else runs
    first = next(iter(runs.values()))
    stats = {k: montecarlo.consistency(r) for k, r in runs.items()}
    if key == "nees":
        series = {k: s["anees"][1:] for k, s in stats.items()}
        return plots.plot_consistency(first.t_updates_s, series, stats[next(iter(stats))]["nees_band"],
                                      "average NEES (dimensionless)",
                                      f"NEES averaged over {first.n_runs} runs (χ²(30) per run)")
    series = {k: s["anis"] for k, s in stats.items()}
    return plots.plot_consistency(first.t_updates_s, series, stats[next(iter(stats))]["nis_band"],
                                  "average NIS (dimensionless)", f"NIS averaged over {first.n_runs} runs (χ²(6) per run)")


@_entry("montecarlo.nees", "figure", "average NEES against time with its 95 % band")
def montecarlo_nees(flight=None, *, runs=None):
    return _consistency_plot(flight, runs, "nees")


@_entry("montecarlo.nis", "figure", "average NIS against time with its 95 % band")
def montecarlo_nis(flight=None, *, runs=None):
    return _consistency_plot(flight, runs, "nis")


#: The registry: name -> :class:`Entry`, in the order of the book (read-only).
FIGURES = MappingProxyType(dict(sorted(_ENTRIES.items(), key=lambda kv: CHAPTERS.index(kv[1].chapter))))
del _s, _title, _q, _what


# ============================================================================= selection, build, write
def select(names=None):
    """The entries named (registry names or chapter names), in registry order.

    Parameters
    ----------
    names : iterable of str, optional
        Entry names (``chapter.short_name``) or chapter names (all entries of the chapter);
        default: every entry.

    Returns
    -------
    list of Entry

    Raises
    ------
    ValueError
        Naming every unknown name and listing the allowed ones.
    """
    if names is None:
        return list(FIGURES.values())
    if isinstance(names, str):
        names = [names]
    names = list(names)
    bad = [n for n in names if n not in FIGURES and n not in CHAPTERS]
    if bad:
        raise ValueError(f"names: unknown {bad}; allowed: the chapters {list(CHAPTERS)} or the entries "
                         f"{list(FIGURES)}")
    chosen = set(names)
    return [e for e in FIGURES.values() if e.name in chosen or e.chapter in chosen]


def build(name, flight=None):
    """Build one entry: a figure (open; close it when done) or a table string.

    Parameters
    ----------
    name : str
        A key of :data:`FIGURES`.
    flight : gspnav.trajectory.Flight, optional
        Default: the reference flight.

    Returns
    -------
    matplotlib.figure.Figure or str
    """
    if name not in FIGURES:
        raise ValueError(f"name: unknown {name!r}; allowed: {list(FIGURES)}")
    return FIGURES[name].builder(_ctx(flight))


def _md_cell(text):
    return str(text).replace("|", "\\|")


def _table_file(entry, text):
    if entry.kind == "markdown":
        return text.rstrip("\n") + "\n"
    # plain text as the book prints it: monospace, in a fenced block
    return "```text\n" + text.rstrip("\n") + "\n```\n"


def index_markdown(entries):
    """The ``index.md`` of :func:`write`: one row per entry (name, chapter, kind, description, file)."""
    lines = ["# Figures and tables of the book", "",
             "Written by `python -m gspnav figures` (`gspnav.figures.write`).", "",
             "| name | chapter | kind | description | file |", "|---|---|---|---|---|"]
    lines += [f"| `{e.name}` | {e.chapter} | {e.kind} | {_md_cell(e.description)} | [{e.filename}]({e.filename}) |"
              for e in entries]
    return "\n".join(lines) + "\n"


def write(out_dir, names=None, *, flight=None, dpi=100, progress=None):
    """Build entries and write them, atomically, to ``out_dir`` (created if missing).

    Figures go to ``<name>.png`` (byte-deterministic: :func:`gspnav.widgets.figure_png`, no
    software/date metadata; each figure is closed), Markdown tables to ``<name>.md``, plain-text
    tables to ``<name>.md`` inside a fenced ``text`` block, and ``index.md`` lists what was written.

    Parameters
    ----------
    out_dir : str or os.PathLike
    names : iterable of str, optional
        Entry or chapter names (:func:`select`); default: all.
    flight : gspnav.trajectory.Flight, optional
        Default: the reference flight.
    dpi : float
        Resolution of the PNGs, > 0.
    progress : callable, optional
        Called as ``progress(done, total, entry, path, seconds)`` after each entry is written.

    Returns
    -------
    list of pathlib.Path
        The files written, in registry order, ``index.md`` last.

    Raises
    ------
    ValueError
        Unknown names (all of them named, the allowed ones listed) or ``dpi <= 0``.
    """
    entries = select(names)
    try:
        dpi = float(dpi)
    except (TypeError, ValueError):
        raise ValueError(f"dpi: must be a positive number, got {dpi!r}") from None
    if not dpi > 0 or not np.isfinite(dpi):
        raise ValueError(f"dpi: must be a positive number, got {dpi!r}")
    ctx = _ctx(flight)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for k, e in enumerate(entries, 1):
        t0 = time.perf_counter()
        obj = e.builder(ctx)
        path = out / e.filename
        if e.kind == "figure":
            io.atomic_write_bytes(path, widgets.figure_png(obj, dpi, close=True))
        else:
            io.atomic_write_text(path, _table_file(e, obj))
        paths.append(path)
        if progress is not None:
            progress(k, len(entries), e, path, time.perf_counter() - t0)
    index = out / "index.md"
    io.atomic_write_text(index, index_markdown(entries))
    paths.append(index)
    return paths


# ============================================================================= command line
def registry_text(entries=None):
    """The registry as plain text: one line per entry (name, kind, description)."""
    entries = list(FIGURES.values()) if entries is None else entries
    w = max(len(e.name) for e in entries)
    return "\n".join(f"{e.name:<{w}}  {e.kind:<8}  {e.description}" for e in entries)


def _parser():
    p = argparse.ArgumentParser(
        prog="python -m gspnav figures",
        description=textwrap.fill(
            f"Build the figures and tables of the book ({len(FIGURES)} entries, named chapter.short_name; "
            "see --list) from the reference flight and write them to a folder: each figure as "
            "<name>.png (byte-deterministic PNG), each table as <name>.md (Markdown; the plain-text "
            "tables the book prints go inside a fenced text block), and index.md listing name, "
            "chapter, kind, description and file. Files are written atomically; existing files of "
            "the same names are replaced. Matplotlib draws with the Agg backend (no display needed).", 88),
        epilog="examples:  python -m gspnav figures --out _build/figures\n"
               "           python -m gspnav figures --out /tmp/f --only kalman_estimation.nis errata\n"
               "           python -m gspnav figures --list",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", metavar="DIR", help="output folder (created if missing); required unless --list")
    p.add_argument("--only", metavar="NAME", nargs="+",
                   help="build only these entries; a chapter name selects all of its entries")
    p.add_argument("--list", action="store_true", help="print the registry (name, kind, description) and exit")
    p.add_argument("--dpi", type=float, default=100.0, help="resolution of the PNG files (default: 100)")
    p.add_argument("--quiet", action="store_true", help="do not print a line per file written")
    return p


def main(argv=None):
    """The ``figures`` command line (``python -m gspnav figures --help``).

    Parameters
    ----------
    argv : list of str, optional
        Arguments (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        Exit status 0; argument errors exit with status 2 (argparse).
    """
    p = _parser()
    args = p.parse_args(argv)
    if args.list:
        print(registry_text(select(args.only) if args.only else None))
        return 0
    if not args.out:
        p.error("--out DIR is required (or use --list)")
    try:
        select(args.only)
    except ValueError as exc:
        p.error(str(exc))
    if not args.dpi > 0:
        p.error(f"--dpi: must be positive, got {args.dpi:g}")
    import matplotlib
    matplotlib.use("Agg")   # the command line never needs a display; notebooks keep their backend
    t0 = time.perf_counter()

    def report(k, n, entry, path, seconds):
        if not args.quiet:
            print(f"[{k:{len(str(n))}d}/{n}] {path} ({seconds:.2f} s)", flush=True)

    paths = write(args.out, args.only, dpi=args.dpi, progress=report)
    print(f"wrote {len(paths) - 1} files and {paths[-1]} in {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    return 0
