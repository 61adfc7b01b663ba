"""Figures and tables of the chapter "Use your own flight" (``notebooks/own_flight.ipynb``), and its command line.

The chapter runs the whole chain on a flight read from telemetry (:mod:`gspnav.model.telemetry`): by
default the committed example (a sun-synchronous ascent from Vostochny), compared with the
reference flight.  Each builder takes ``flight`` — the *reference* flight (or a
:class:`~gspnav.display.figures.context.Context` of it) the own flight is compared with — and ``own``, the
flight read from telemetry (default: the example).  ``python -m gspnav own-flight FILE.csv``
(:mod:`gspnav.commands.own_flight`) puts the same builders together as a Markdown report.
"""

import json

import numpy as np

from gspnav.base.tables import markdown_table
from gspnav.display import measured_report, tables
from gspnav.display.figures.context import _ctx, entry
from gspnav.display.plots.common import PALETTE, mark_events, subplots
from gspnav.display.plots.experiments import scenario_figure
from gspnav.estimation import correction
from gspnav.estimation.prepared import influence_of, prepare
from gspnav.experiments import correlated_noise, measured_run, observability, scenarios
from gspnav.model import ascent, earth, errors, influence, measured, telemetry
from gspnav.model.flight import EVENT_SHORT_LABELS

#: Labels of the two flights in figures and tables.
OWN_LABEL, REFERENCE_LABEL = "own flight", "reference flight"


# ============================================================================ shared data
def _own(ctx, own):
    if own is not None:
        return own
    return ctx._get("own_flight.example", telemetry.load_example)


def own_prepared(flight=None, *, own=None):
    """:func:`gspnav.estimation.prepared.prepare` of the own flight (kept by a
    :class:`~gspnav.display.figures.context.Context`)."""
    ctx = _ctx(flight)
    if own is not None:
        return prepare(own)
    return ctx._get("own_flight.prepared", lambda: prepare(_own(ctx, None)))


def own_observability(flight=None, *, own=None, prepared=None):
    """:func:`gspnav.experiments.observability.analyze` of the own flight (consistent set-up, as the
    observability chapter)."""
    ctx = _ctx(flight)
    if own is None and prepared is None:
        return ctx._get("own_flight.observability",
                        lambda: observability.analyze(own_prepared(ctx), "consistent"))
    prep = own_prepared(ctx, own=own) if prepared is None else prepared
    return observability.analyze(prep, "consistent")


def own_rows(flight=None, *, own=None, prepared=None):
    """:func:`gspnav.experiments.scenarios.reduction_table` of the own flight (the four experiments × two variants)."""
    ctx = _ctx(flight)
    if own is None and prepared is None:
        return ctx._get("own_flight.rows", lambda: scenarios.reduction_table(own_prepared(ctx)))
    return scenarios.reduction_table(own_prepared(ctx, own=own) if prepared is None else prepared)


def _reference_rows(ctx):
    return ctx._get("own_flight.reference_rows", lambda: scenarios.reduction_table(ctx.prepared))


# ============================================================================ the schema
def schema_columns(flight=None):
    """The CSV columns of the schema (Markdown table)."""
    axis = {"x": "x (downrange, along the launch azimuth)", "y": "y (up, geodetic normal at the pad)",
            "z": "z = x × y (across the launch plane)"}
    rows = [(f"`{telemetry.TIME_COLUMN}`", "s", "—", "time from lift-off: 0 in the first row, then a uniform step Δt")]
    for form, words in (("wdot", "apparent acceleration (specific force) at `t_s`"),
                        ("dW", "apparent-velocity increment over the cycle (`t_s` − Δt, `t_s`]; 0 in the first row")):
        for c, a in zip(telemetry.FORMS[form], "xyz"):
            rows.append((f"`{c}`", telemetry.UNITS[c], axis[a], words))
    return markdown_table(("column", "unit", "launch-inertial axis", "meaning"), rows)


def schema_sidecar(flight=None):
    """The keys of the sidecar JSON (Markdown table)."""
    rows = [
        ("`site`", "required¹", "object: `name`, `latitude_deg` (geodetic), `longitude_deg` (east), `height_m` "
         "(above the PZ-90 ellipsoid), `azimuth_deg` (of x, clockwise from north); optional `source` (text)"),
        ("`format`", "optional", f"`\"{telemetry.FORMAT}\"`"),
        ("`title`", "optional", "text"),
        ("`events_s`", "optional", "object: event name → time from lift-off, s, inside the flight"),
        ("`csv_sha256`", "optional", "sha256 of the CSV file; checked if given"),
        ("`provenance`", "optional", "object, free form: where the data come from"),
    ]
    return markdown_table(("key", "", "value"), rows) + (
        "\n¹ or passed to `read_telemetry(..., site=gspnav.model.earth.Site(...))` instead (not both).\n")


# ============================================================================ the two flights
def flight_summary(f):
    """Numbers that describe a flight: site, grid, the state at its last sample and its orbit.

    Returns
    -------
    dict
        ``site`` (:class:`gspnav.model.earth.Site`), ``n``, ``dt_s``, ``t_end_s``, ``height_end_km``,
        ``speed_end_mps``, ``perigee_km``, ``apogee_km``, ``inclination_deg`` (osculating orbit at
        the last sample, :func:`gspnav.model.ascent.orbit_elements`), ``max_wdot_mps2``,
        ``max_wdot_z_mps2`` (largest out-of-plane apparent acceleration).
    """
    o = ascent.orbit_elements(f.r[-1], f.v[-1], f.site)
    w = np.asarray(f.wdot)
    return {"site": f.site, "n": f.n, "dt_s": f.dt, "t_end_s": float(f.t[-1]),
            "height_end_km": float(earth.geodetic_height(f.r[-1], f.site)) / 1e3,
            "speed_end_mps": float(np.linalg.norm(f.v[-1])),
            "perigee_km": o["perigee_m"] / 1e3, "apogee_km": o["apogee_m"] / 1e3,
            "inclination_deg": o["inclination_deg"], "max_wdot_mps2": float(np.linalg.norm(w, axis=1).max()),
            "max_wdot_z_mps2": float(np.abs(w[:, 2]).max())}


def flights(flight=None, *, own=None):
    """The own flight beside the reference flight (Markdown table)."""
    ctx = _ctx(flight)
    a, b = flight_summary(_own(ctx, own)), flight_summary(ctx.flight)
    rows = [
        ("launch site", a["site"].name, b["site"].name),
        ("latitude, longitude", f"{a['site'].latitude_deg:.4f}° N, {a['site'].longitude_deg:.4f}° E",
         f"{b['site'].latitude_deg:.4f}° N, {b['site'].longitude_deg:.4f}° E"),
        ("launch azimuth", f"{a['site'].azimuth_deg:.3f}°", f"{b['site'].azimuth_deg:.3f}°"),
        ("samples × step", f"{a['n']} × {a['dt_s']:g} s", f"{b['n']} × {b['dt_s']:g} s"),
        ("last sample", f"{a['t_end_s']:.2f} s", f"{b['t_end_s']:.2f} s"),
        ("height, inertial speed at the last sample", f"{a['height_end_km']:.1f} km, {a['speed_end_mps']:.1f} m/s",
         f"{b['height_end_km']:.1f} km, {b['speed_end_mps']:.1f} m/s"),
        ("orbit at the last sample (perigee × apogee)", f"{a['perigee_km']:.1f} × {a['apogee_km']:.1f} km",
         f"{b['perigee_km']:.1f} × {b['apogee_km']:.1f} km"),
        ("inclination", f"{a['inclination_deg']:.3f}°", f"{b['inclination_deg']:.3f}°"),
        ("largest apparent acceleration", f"{a['max_wdot_mps2']:.2f} m/s²", f"{b['max_wdot_mps2']:.2f} m/s²"),
        ("largest out-of-plane apparent acceleration", f"{a['max_wdot_z_mps2']:.2e} m/s²",
         f"{b['max_wdot_z_mps2']:.2e} m/s²"),
    ]
    return markdown_table(("", OWN_LABEL, REFERENCE_LABEL), rows, align="lrr")


def acceleration(flight=None, *, own=None):
    """|Ẇ| and the out-of-plane Ẇ_z of both flights against time (two panels)."""
    import matplotlib.pyplot as plt
    ctx = _ctx(flight)
    mine, ref = _own(ctx, own), ctx.flight
    fig, axes = subplots(2, 1, figsize=(8.0, 6.0), sharex=True)
    for f, label, style in ((mine, OWN_LABEL, dict(color=PALETTE[0])),
                            (ref, REFERENCE_LABEL, dict(color=PALETTE[1], ls="--"))):
        w = np.asarray(f.wdot)
        axes[0].plot(f.t, np.linalg.norm(w, axis=1), lw=1.0, label=label, **style)
        axes[1].plot(f.t, w[:, 2] * 1e3, lw=1.0, label=label, **style)
    axes[0].set_ylabel(r"$|\dot{\mathbf{W}}|$, m/s²")
    axes[1].set_ylabel(r"$\dot W_z$, mm/s²")
    axes[1].set_xlabel("time from lift-off, s")
    axes[0].set_title("Apparent acceleration: magnitude (top) and out-of-plane component (bottom)", fontsize=10)
    axes[0].legend(loc="upper left", fontsize=9)      # one legend: both panels draw the same two flights
    for k, ax in enumerate(axes):
        ax.grid(alpha=0.3)
        mark_events(ax, dict(mine.events), EVENT_SHORT_LABELS, annotate=(k == 0))
    fig.tight_layout()
    plt.close(fig)
    return fig


def influence_at(f, t_s=None, H=None):
    """Norms of the position and velocity influence of each parameter at 3σ of the listing's preset.

    Parameters
    ----------
    f : gspnav.model.flight.Flight
    t_s : float, optional
        Time, s (default: the last sample).
    H : ndarray, shape (N, 6, 30), optional
        The flight's influence functions (default: computed).

    Returns
    -------
    dr_m, dv_mps : ndarray, shape (30,)
        ``|H_r(t) p_i|``, ``|H_v(t) p_i|`` for ``p_i`` = the 3σ value of parameter i alone.
    """
    H = influence.influence_functions(f) if H is None else np.asarray(H)
    k = len(f.t) - 1 if t_s is None else int(np.searchsorted(f.t, float(t_s) - 1e-9))
    cols = H[k] * errors.preset("listing")[None, :]
    return np.linalg.norm(cols[:3], axis=0), np.linalg.norm(cols[3:], axis=0)


def _parameter_axis(ax):
    ax.set_xticks(range(len(errors.PARAMETER_NAMES)))
    ax.set_xticklabels([f"${errors.PARAMETER_LATEX[n]}$" for n in errors.PARAMETER_NAMES], rotation=90, fontsize=10)
    ax.set_xlim(-0.7, len(errors.PARAMETER_NAMES) - 0.3)


def influence_figure(flight=None, *, own=None, H_own=None, H_ref=None):
    """End-of-flight position and velocity error caused by each parameter alone at 3σ, both flights
    (bars, log scale)."""
    import matplotlib.pyplot as plt
    ctx = _ctx(flight)
    mine, ref = _own(ctx, own), ctx.flight
    a = influence_at(mine, H=influence_of(own_prepared(ctx, own=own)) if H_own is None else H_own)
    b = influence_at(ref, H=influence_of(ctx.prepared) if H_ref is None else H_ref)
    x = np.arange(len(errors.PARAMETER_NAMES))
    fig, axes = subplots(2, 1, figsize=(8.0, 6.4), sharex=True)
    for ax, i, unit in ((axes[0], 0, r"$|\delta\mathbf{r}|$ at the end, m"),
                        (axes[1], 1, r"$|\delta\mathbf{v}|$ at the end, m/s")):
        ax.bar(x - 0.2, np.maximum(a[i], 1e-12), 0.4, label=OWN_LABEL, color=PALETTE[0])
        ax.bar(x + 0.2, np.maximum(b[i], 1e-12), 0.4, label=REFERENCE_LABEL, color=PALETTE[1])
        ax.set_yscale("log")
        lo, hi = ax.get_ylim()
        ax.set_ylim(lo, hi * 30.0)            # room for the legend above the bars
        ax.set_ylabel(unit)
        ax.grid(alpha=0.3, axis="y")
        ax.legend(fontsize=9, loc="upper right", ncol=2)
    _parameter_axis(axes[1])
    axes[0].set_title("Influence of each error alone at 3σ (listing preset), inertial navigation, end of flight",
                      fontsize=10)
    fig.tight_layout()
    plt.close(fig)
    return fig


# ============================================================================ the four experiments
def reduction(flight=None, *, own=None, rows=None):
    """End-of-flight table of the four experiments × two variants on the own flight (Markdown)."""
    rows = own_rows(flight, own=own) if rows is None else rows
    return tables.reduction_markdown(rows)


def experiment(flight=None, *, own=None, results=None, scenario="all"):
    """Three curves of the experiment ``scenario`` on the own flight (consistent variant; listing dashed)."""
    ctx = _ctx(flight)
    if results is None:
        prep = own_prepared(ctx, own=own)
        results = {(scenario, v): scenarios.run_scenario(prep, scenario, variant=v) for v in correction.VARIANTS}
    return scenario_figure(results[scenario, "consistent"], "dr", compare=results[scenario, "listing"])


def _by(rows):
    return {(r["scenario"], r["variant"], r["curve"]): r for r in rows}


def comparison(flight=None, *, own=None, rows=None, reference_rows=None):
    """δr reduction at the end of flight (correction only; compensated, both variants) on both flights (Markdown)."""
    ctx = _ctx(flight)
    a = _by(own_rows(ctx, own=own) if rows is None else rows)
    b = _by(_reference_rows(ctx) if reference_rows is None else reference_rows)
    out = []
    for s in scenarios.THESIS_SCENARIOS:
        cells = [f"`{s}`"]
        for variant, curve in (("consistent", "correction"), ("listing", "compensated"), ("consistent", "compensated")):
            cells.append(f"{a[s, variant, curve]['reduction_r_pct']:.2f} % / "
                         f"{b[s, variant, curve]['reduction_r_pct']:.2f} %")
        cells.append(f"{a[s, 'consistent', 'compensated']['end_dr_m']:.3f} / "
                     f"{b[s, 'consistent', 'compensated']['end_dr_m']:.3f}")
        out.append(cells)
    return markdown_table(("experiment", "correction only", "compensated, listing", "compensated, consistent",
                                  "compensated \\|δr\\| end, m (consistent)"), out, align="lrrrr") + (
        f"\nEach cell: {OWN_LABEL} / {REFERENCE_LABEL}; reductions of the end-of-flight \\|δr\\| against the "
        "inertial curve.\n")


# ============================================================================ observability
def observability_figure(flight=None, *, own=None, obs=None, reference_obs=None):
    """σ ratio at the correction of every parameter on both flights (markers), the 0.5 line dashed."""
    import matplotlib.pyplot as plt
    ctx = _ctx(flight)
    a = (own_observability(ctx, own=own) if obs is None else obs).ratio[-1]
    b = (ctx.observability() if reference_obs is None else reference_obs).ratio[-1]
    x = np.arange(len(errors.PARAMETER_NAMES))
    fig, ax = subplots(figsize=(8.0, 4.0))
    ax.plot(x, a, "o", color=PALETTE[0], label=OWN_LABEL)
    ax.plot(x, b, "x", color=PALETTE[1], ms=8, label=REFERENCE_LABEL)
    ax.axhline(observability.POOR_RATIO, color="0.4", ls="--", lw=0.8)
    ax.set_ylim(-0.03, 1.05)
    ax.set_ylabel(r"$\sigma_i / \sigma_{0,i}$ at $t_c$")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=9, loc="center left")
    _parameter_axis(ax)
    ax.set_title("Posterior over prior σ of each parameter at the correction (consistent set-up)", fontsize=10)
    fig.tight_layout()
    plt.close(fig)
    return fig


def observability_counts(obs):
    """Counts of parameters by σ ratio at the correction: ``observable`` (< 0.5), ``well`` (< 0.1),
    ``never`` (> 0.999) and the names of the never-learnt ones."""
    r = dict(zip(errors.PARAMETER_NAMES, obs.ratio[-1]))
    return {"observable": sum(bool(observability.observable(v)) for v in r.values()),
            "well": sum(v < 0.1 for v in r.values()),
            "never": [n for n, v in r.items() if v > 0.999], "ratio": r}


def observability_table(flight=None, *, own=None, obs=None, reference_obs=None):
    """How many of the 30 parameters each flight reveals by the correction (Markdown)."""
    ctx = _ctx(flight)
    a = observability_counts(own_observability(ctx, own=own) if obs is None else obs)
    b = observability_counts(ctx.observability() if reference_obs is None else reference_obs)
    names = lambda c: ", ".join(f"${errors.PARAMETER_LATEX[n]}$" for n in c["never"]) or "none"  # noqa: E731
    rows = [(f"observable (σ ratio < {observability.POOR_RATIO:g})", a["observable"], b["observable"]),
            ("known to 10 % of the prior (σ ratio < 0.1)", a["well"], b["well"]),
            ("not learnt at all (σ ratio > 0.999)", len(a["never"]), len(b["never"])),
            ("the parameters not learnt", names(a), names(b))]
    return markdown_table(("of the 30 parameters", OWN_LABEL, REFERENCE_LABEL), rows, align="lrr")


def noise_counts(flight=None, *, own=None, obs=None, reference_obs=None):
    """Observable parameters at t_c on both flights at every GNSS noise level of
    :data:`gspnav.experiments.observability.NOISE_LEVELS` (R matched) and the realistic correlated one
    (:mod:`gspnav.experiments.correlated_noise`, matched filter), at every threshold (Markdown)."""
    ctx = _ctx(flight)

    def ratios(o):
        return np.concatenate([observability.ratio_at_levels(o.setup),
                               correlated_noise.ratio_at_correction(o.setup.prepared)[None]])
    a = ratios(own_observability(ctx, own=own) if obs is None else obs)
    b = ratios(ctx.observability() if reference_obs is None else reference_obs)
    rows = []
    for lev, ra, rb in zip(tuple(observability.NOISE_LEVELS) + (correlated_noise.LEVEL,), a, b):
        ca, cb = observability.level_counts(ra), observability.level_counts(rb)
        cells = [" / ".join(str(int(c["observable"][t])) for t in observability.THRESHOLDS) for c in (ca, cb)]
        noise = {0.0: "none, R = 1e-4·I", None: lev["label"]}.get(lev.get("sigma_r_m"), f"{lev['label']}, R matched")
        rows.append([noise] + cells + [f"{int(ca['never'])} / {int(cb['never'])}"])
    th = " / ".join(f"{t:g}" for t in observability.THRESHOLDS)
    return markdown_table(("GNSS noise σ per axis", f"observable, {OWN_LABEL} (σ ratio < {th})",
                           f"observable, {REFERENCE_LABEL} (< {th})", "not learnt (> 0.999), own / reference"),
                          rows, align="lrrr")


def measured_estimate(flight=None, *, own=None):
    """The filters on the committed synthetic measured differences of the example flight
    (:func:`gspnav.experiments.measured_run.estimate`, R from the file's σ columns)."""
    ctx = _ctx(flight)
    own = _own(ctx, own)

    def make():
        c, j, _ = measured.example_files()
        return measured_run.estimate(own, measured.read_measured(c, own, j))
    return ctx._get("own_flight.measured_estimate", make)


def measured_truth(flight=None, *, own=None, result=None):
    """The errors the example's fixes reveal beside their truth (read from its separate truth file)."""
    res = measured_estimate(flight, own=own) if result is None else result
    truth = json.loads(measured.example_files()[2].read_text(encoding="utf-8"))
    return measured_report.truth_markdown(measured_run.against_truth(res, truth["p_si"]))


ENTRIES = (
    entry("own_flight.schema_columns", "markdown", "the CSV columns of the telemetry schema",
          schema_columns),
    entry("own_flight.schema_sidecar", "markdown", "the keys of the telemetry sidecar JSON", schema_sidecar),
    entry("own_flight.flights", "markdown", "the example telemetry flight beside the reference flight",
          flights),
    entry("own_flight.acceleration", "figure",
          "apparent acceleration |Ẇ| and Ẇ_z of the example and the reference flight",
          acceleration,
          alt=('Two panels against time comparing the Vostochny sun-synchronous example (solid) and the '
               'reference flight (dashed): the magnitude of the apparent acceleration (top) with its staging '
               'steps, and the small out-of-plane component (bottom, in millimetres per second squared).')),
    entry("own_flight.influence", "figure", "end-of-flight error of each parameter alone at 3σ, both flights",
          influence_figure,
          alt=('Two panels, position (top) and velocity (bottom), of the end-of-flight error caused by each '
               'instrument error alone at 3 sigma on a logarithmic scale, for the Vostochny example beside the '
               "reference flight, so the two flights' rankings of the errors can be compared.")),
    entry("own_flight.reduction", "markdown", "end-of-flight table of the four experiments on the example flight",
          reduction),
    entry("own_flight.experiment", "figure", "three curves of the experiment with all 30 errors on the example flight",
          experiment,
          alt=('Three panels, one per launch axis, of the position error caused by all 30 errors at +3 sigma on '
               'the Vostochny example: inertial, correction only at 295.5 s, and correction with compensation by'
               " the Kalman estimates; the listing's compensation is dashed.")),
    entry("own_flight.comparison", "markdown",
          "δr reductions of the four experiments: example against reference flight",
          comparison),
    entry("own_flight.observability", "figure", "σ ratio at the correction of every parameter, both flights",
          observability_figure,
          alt=('The posterior over prior sigma at the correction of each of the 30 errors, dots for the '
               'Vostochny example and crosses for the reference flight, with a dashed line at 0.5 below which a '
               'parameter counts as observable, comparing which parameters each flight observes.')),
    entry("own_flight.observability_table", "markdown", "observable parameters at the correction, both flights",
          observability_table),
    entry("own_flight.noise_counts", "markdown", "observable parameters at five GNSS noise levels, both flights",
          noise_counts),
    entry("own_flight.measured_truth", "markdown",
          "the example's measured differences: observable errors, smoothed estimates beside their truth",
          measured_truth),
)
