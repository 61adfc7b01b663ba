"""Figures and tables of the chapter on observability against a yaw manoeuvre
(``notebooks/manoeuvre_observability.ipynb``).

The builders share one :func:`gspnav.experiments.manoeuvre.sweep` through the
:class:`~gspnav.display.figures.context.Context` (or take it by keyword, as the chapter passes what it has computed).
"""

import numpy as np

from gspnav.base.tables import markdown_table
from gspnav.display import tables
from gspnav.display.figures.context import _ctx, entry
from gspnav.display.plots.common import PALETTE, subplots
from gspnav.experiments import manoeuvre, manoeuvre_design, observability
from gspnav.model import errors

#: The manoeuvre of the chapter's experiments and of the slider's default frame: peak yaw, deg, and start, s.
EXPERIMENT_AMPLITUDE_DEG, EXPERIMENT_START_S = 10.0, 180.0
#: Parameters drawn beside the seven never-learnt ones: the two that the manoeuvre makes worse.
ALSO_DRAWN = ("tau_x", "tau_y")


def manoeuvre_sweep(flight=None):
    """:func:`gspnav.experiments.manoeuvre.sweep` with its defaults, computed once per
    :class:`~gspnav.display.figures.context.Context`."""
    return _ctx(flight)._get("manoeuvre_sweep", manoeuvre.sweep)


def _sym(name):
    return f"${errors.PARAMETER_LATEX[name]}$"


def _amp_axis(ax, amps):
    """Amplitude axis: log scale, the planar flight (0°) drawn at a third of the smallest amplitude."""
    pos = np.asarray(amps, float).copy()
    small = pos[pos > 0].min()
    pos[pos == 0] = small / 3
    ax.set_xscale("log")
    ax.set_xticks(pos)
    ax.set_xticklabels(["0 (planar)" if a == 0 else f"{a:g}" for a in amps])
    ax.minorticks_off()
    ax.set_xlabel("peak yaw angle A, deg")
    return pos


def ratio(flight=None, *, sweep=None):
    """σ ratio at t_c against the amplitude for the never-learnt parameters, one panel per start before t_c."""
    import matplotlib.pyplot as plt
    sw = manoeuvre_sweep(flight) if sweep is None else sweep
    starts = [s for s in sw.starts_s if s + sw.duration_s <= sw.t_correction]
    fig, axes = subplots(len(starts), 1, figsize=(8, 3.4 * len(starts)), sharex=True, squeeze=False)
    for ax, s in zip(axes[:, 0], starts):
        i, _ = sw.index(sw.amplitudes_deg[0], s)
        pos = None
        for n in manoeuvre.NEVER_LEARNT + ALSO_DRAWN:
            pos = _amp_axis(ax, sw.amplitudes_deg)
            ax.plot(pos, sw.ratio[i, :, errors.INDEX[n]], "o-" if n in manoeuvre.NEVER_LEARNT else "s--",
                    ms=4, label=_sym(n))
        ax.axhline(observability.POOR_RATIO, color="k", lw=0.8, ls=":")
        ax.set_ylim(0, 1.05)
        ax.set_ylabel("posterior σ / prior σ at $t_c$")
        ax.set_title(f"yaw window {s:g}–{s + sw.duration_s:g} s")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(ncol=3, fontsize=9, loc="center left")
    for ax in axes[:-1, 0]:
        ax.set_xlabel("")
    fig.tight_layout()
    plt.close(fig)   # returned, not shown twice by the inline backend
    return fig


def count(flight=None, *, sweep=None):
    """Number of the 30 parameters observable (σ ratio < 0.5) against amplitude, one line per start time."""
    import matplotlib.pyplot as plt
    sw = manoeuvre_sweep(flight) if sweep is None else sweep
    fig, ax = subplots(figsize=(8, 3.6))
    for i, s in enumerate(sw.starts_s):
        pos = _amp_axis(ax, sw.amplitudes_deg)
        after = s >= sw.t_correction
        ax.plot(pos, sw.n_observable[i], "o-" if not after else "x--", ms=5,
                label=f"window {s:g}–{s + sw.duration_s:g} s" + (" (after $t_c$)" if after else ""))
    ax.set_ylabel("parameters with σ ratio < 0.5")
    ax.set_ylim(int(sw.n_observable.min()) - 1, 30)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=9)
    fig.tight_layout()
    plt.close(fig)   # returned, not shown twice by the inline backend
    return fig


def wdot_z(flight=None, *, sweep=None, start_s=EXPERIMENT_START_S):
    """Out-of-plane apparent acceleration Ẇ_z of the planar flight and of the manoeuvres of one start time."""
    import matplotlib.pyplot as plt
    sw = manoeuvre_sweep(flight) if sweep is None else sweep
    i, _ = sw.index(sw.amplitudes_deg[0], start_s)
    fig, ax = subplots(figsize=(8, 3.6))
    for j, a in enumerate(sw.amplitudes_deg):
        if a in (0.0, 1.0, 3.0, 10.0):
            f = sw.flights[i][j]
            ax.plot(f.t, f.wdot[:, 2], lw=1, label="planar" if a == 0 else f"A = {a:g}°")
    ax.axvline(sw.t_correction, color="k", lw=0.8, ls=":")
    ax.text(sw.t_correction, ax.get_ylim()[1], " $t_c$", va="top", fontsize=9)
    ax.set_xlabel("t, s")
    ax.set_ylabel(r"$\dot W_z$, m/s²")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=9)
    fig.tight_layout()
    plt.close(fig)   # returned, not shown twice by the inline backend
    return fig


def frame(sweep, amplitude_deg, start_s):
    """One frame of the chapter's sliders: σ ratio of every parameter at t_c for one manoeuvre.

    Returns
    -------
    fig : matplotlib.figure.Figure
    text : str
        The count of observable parameters, the gained and lost ones and the manoeuvre's cost.
    """
    import matplotlib.pyplot as plt
    sw = sweep
    i, j = sw.index(amplitude_deg, start_s)
    r = sw.ratio[i, j]
    fig, ax = subplots(figsize=(8, 3.4))
    x = np.arange(len(sw.names))
    ax.bar(x - 0.2, sw.planar_ratio, 0.4, color="0.7", label="planar")
    ax.bar(x + 0.2, r, 0.4, color=PALETTE[0],
           label=f"A = {amplitude_deg:g}°, window {start_s:g}–{start_s + sw.duration_s:g} s")
    ax.axhline(observability.POOR_RATIO, color="k", lw=0.8, ls=":")
    ax.set_xticks(x)
    ax.set_xticklabels([_sym(n) for n in sw.names], rotation=90, fontsize=9)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("σ ratio at $t_c$")
    ax.legend(fontsize=9, loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=2, frameon=False)
    ax.set_xlim(-0.7, len(x) - 0.3)
    fig.subplots_adjust(left=0.08, right=0.99, bottom=0.2, top=0.88)     # fixed: no layout pass per frame
    plt.close(fig)
    return fig, frame_text(sw, amplitude_deg, start_s)


def frame_text(sweep, amplitude_deg, start_s):
    """The text under a slider frame (plain text): count, gained, lost, cost."""
    sw = sweep
    i, j = sw.index(amplitude_deg, start_s)
    r, r0 = sw.ratio[i, j], sw.planar_ratio
    th = observability.POOR_RATIO
    gained = [tables.plain_symbol(n) for n, a, b in zip(sw.names, r, r0) if a < th <= b]
    lost = [tables.plain_symbol(n) for n, a, b in zip(sw.names, r, r0) if b < th <= a]
    c = {k: float(v[i, j]) for k, v in sw.cost.items()}
    return (f"observable (σ ratio < {th:g}): {int(sw.n_observable[i, j])} of 30 (planar {int(np.sum(r0 < th))})\n"
            f"gained: {', '.join(gained) or 'none'}; lost: {', '.join(lost) or 'none'}\n"
            f"cost: {c['delta_v_mps']:+.2f} m/s ({c['propellant_kg']:+.1f} kg of Blok I propellant), "
            f"Δi {c['inclination_change_deg']:+.3f} deg, δv_z at cut-off {c['out_of_plane_velocity_mps']:+.1f} m/s")


def bars(flight=None, *, sweep=None):
    """The slider's default frame (10°, window from 180 s) as a figure."""
    sw = manoeuvre_sweep(flight) if sweep is None else sweep
    return frame(sw, EXPERIMENT_AMPLITUDE_DEG, EXPERIMENT_START_S)[0]


def ratios(flight=None, *, sweep=None, start_s=EXPERIMENT_START_S):
    sw = manoeuvre_sweep(flight) if sweep is None else sweep
    return tables.manoeuvre_ratio_markdown(sw, start_s, manoeuvre.NEVER_LEARNT + ALSO_DRAWN)


def cost(flight=None, *, sweep=None, start_s=EXPERIMENT_START_S):
    sw = manoeuvre_sweep(flight) if sweep is None else sweep
    return tables.manoeuvre_cost_markdown(sw, start_s)


def smallest(flight=None, *, sweep=None):
    """The smallest manoeuvre per never-learnt parameter, R = 1e-4·I with its cost, and at the
    other noise levels of :data:`gspnav.experiments.observability.NOISE_LEVELS` (R matched)."""
    sw = manoeuvre_sweep(flight) if sweep is None else sweep
    levels = [(lev["label"], manoeuvre.smallest_observable(sw, level=lev["key"]))
              for lev in observability.NOISE_LEVELS[1:]]
    return tables.smallest_manoeuvre_markdown(manoeuvre.smallest_observable(sw), levels,
                                              max_amplitude_deg=float(np.max(np.abs(sw.amplitudes_deg))))


def level_counts(flight=None, *, sweep=None, start_s=EXPERIMENT_START_S):
    """Observable parameters at t_c per amplitude (window from ``start_s``) at every noise level and
    threshold (Markdown)."""
    sw = manoeuvre_sweep(flight) if sweep is None else sweep
    i, _ = sw.index(sw.amplitudes_deg[0], start_s)
    rows = []
    for lev, r in zip(observability.NOISE_LEVELS, sw.level_ratio):
        c = observability.level_counts(r[i])
        noise = "none, R = 1e-4·I" if lev["sigma_r_m"] == 0 else f"{lev['label']}, R matched"
        for th in observability.THRESHOLDS:
            rows.append([noise if th == observability.THRESHOLDS[0] else "", f"< {th:g}"]
                        + [str(int(n)) for n in c["observable"][th]])
    return markdown_table(["GNSS noise σ per axis", "σ ratio"] + [f"{a:g}°" for a in sw.amplitudes_deg], rows,
                          align="ll" + "r" * len(sw.amplitudes_deg))


def experiment_rows(flight=None, *, sweep=None):
    """:func:`gspnav.experiments.manoeuvre.experiments` on the batch's planar flight and the chapter's manoeuvre."""
    ctx = _ctx(flight)
    sw = manoeuvre_sweep(ctx) if sweep is None else sweep

    def make():
        i, j = sw.index(EXPERIMENT_AMPLITUDE_DEG, EXPERIMENT_START_S)
        return manoeuvre.experiments(sw.planar, sw.flights[i][j])
    return ctx._get("manoeuvre_experiments", make) if sweep is None else make()


def experiments(flight=None, *, sweep=None, rows=None):
    rows = experiment_rows(flight, sweep=sweep) if rows is None else rows
    return tables.manoeuvre_experiments_markdown(rows)


def design_result(flight=None):
    """The committed designed manoeuvres (:func:`gspnav.experiments.manoeuvre_design.read`); ``flight`` unused: the
    result is of the generated planar flight it names."""
    return manoeuvre_design.read()


def _level_labels(result):
    """Level key -> label, the error-free level named as in the chapter's other tables."""
    free = {lev["key"] for lev in observability.NOISE_LEVELS if lev["sigma_r_m"] == 0}
    return {lev["key"]: ("none, " if lev["key"] in free else "") + lev["label"]
            for lev in result["conditions"]["levels"]}


#: The S yaw of the chapter's table: peak yaw, deg, start and duration of the window, s.
S_YAW = (10.0, 180.0, 100.0)


def s_yaw(flight=None, *, result=None):
    """The S yaw against the one-sided yaw of :data:`S_YAW` at every noise level (Markdown)."""
    res = design_result(flight) if result is None else result
    return tables.s_yaw_markdown(res, _level_labels(res), *S_YAW)


def design_table(flight=None, *, result=None):
    """The designed manoeuvre per budget and noise level (Markdown)."""
    res = design_result(flight) if result is None else result
    return tables.manoeuvre_design_markdown(res, _level_labels(res))


#: The floor of the design figure's gain axis, nats (gains below it are drawn on it; the smallest, -0.008, are
#: yaws that cost a little in-plane information).
GAIN_FLOOR_NATS = 1e-3


def design(flight=None, *, result=None):
    """Information gain over the planar flight against the plane turned, every grid manoeuvre and the designs,
    one panel per noise level (gains below :data:`GAIN_FLOOR_NATS` drawn on it)."""
    import matplotlib.pyplot as plt
    res = design_result(flight) if result is None else result
    levels = res["conditions"]["levels"]
    base = res["planar"]["info_nats"]
    labels = _level_labels(res)
    fig, axes = subplots(len(levels), 1, figsize=(8, 2.2 * len(levels)), sharex=True, sharey=True, squeeze=False)
    for li, (ax, lev) in enumerate(zip(axes[:, 0], levels)):
        for shape, mk in (("one-sided", "o"), ("S", "^")):
            g = [r for r in res["grid"] if r["shape"] == shape]
            ax.plot([r["plane_rotation_deg"] for r in g],
                    [max(r["info_nats"][li] - base[li], GAIN_FLOOR_NATS) for r in g], mk,
                    ms=4, alpha=0.6, label=f"grid, {shape}")
        for d, mk in zip([d for d in res["designs"] if d["level"] == lev["key"]], ("*", "P")):
            b = d["budget"]
            ax.plot(d["best"]["plane_rotation_deg"], max(d["gain_nats"], GAIN_FLOOR_NATS), mk, ms=11, mec="k",
                    color=PALETTE[3], label=f"design ≤ {b['plane_deg']:g}°, ≤ {b['propellant_mps']:g} m/s")
        for b in res["conditions"]["budgets"]:
            ax.axvline(b["plane_deg"], color="k", lw=0.8, ls=":")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_ylim(GAIN_FLOOR_NATS * 0.7, 40.0)
        ax.set_ylabel("gain, nats")
        ax.set_title(labels[lev["key"]], fontsize=10)
        ax.grid(alpha=0.3)
    axes[-1, 0].legend(fontsize=8, ncol=2, loc="upper left")
    axes[-1, 0].set_xlabel("plane turned at cut-off (inclination and node), deg")
    fig.tight_layout()
    plt.close(fig)
    return fig


#: The chapter's entries, in the order of the chapter.
ENTRIES = (
    entry("manoeuvre_observability.wdot_z", "figure",
          "out-of-plane apparent acceleration of the planar and manoeuvring flights",
          wdot_z,
          alt=('The out-of-plane apparent acceleration against time for the planar flight and for yaw manoeuvres'
               ' of 1, 3 and 10 degrees between 180 and 280 s: the planar curve stays at zero and each manoeuvre'
               ' adds a bump whose height grows with the yaw amplitude; the correction at 295.5 s is dotted.')),
    entry("manoeuvre_observability.cost", "markdown", "the manoeuvre's cost and the orbit reached, per amplitude",
          cost),
    entry("manoeuvre_observability.ratio", "figure",
          "σ ratio at the correction of the never-learnt parameters against the yaw amplitude",
          ratio,
          alt=('Two panels, for the yaw windows 120 to 220 s (top) and 180 to 280 s (bottom), of the posterior '
               'over prior sigma at the correction against the peak yaw angle, for the seven parameters the '
               'planar flight never learns (solid) and the biases tau x and tau y (dashed), with a dotted line '
               'at 0.5: how far each ratio falls as the yaw grows.')),
    entry("manoeuvre_observability.ratios", "markdown",
          "σ ratio at the correction per parameter and amplitude (window from 180 s)",
          ratios),
    entry("manoeuvre_observability.count", "figure", "number of observable parameters against amplitude and timing",
          count,
          alt=('The number of the 30 parameters with a sigma ratio below 0.5 at the correction against the peak '
               'yaw angle, one line per yaw window of 100 s, showing how many more parameters a larger or '
               'differently timed manoeuvre makes observable.')),
    entry("manoeuvre_observability.level_counts", "markdown",
          "observable parameters per amplitude at four GNSS noise levels and three thresholds", level_counts),
    entry("manoeuvre_observability.smallest", "markdown",
          "the smallest manoeuvre of the grid that makes each never-learnt parameter observable",
          smallest),
    entry("manoeuvre_observability.bars", "figure",
          "σ ratio of every parameter, planar against 10° (the sliders' default frame)",
          bars,
          alt=('Bars of the posterior over prior sigma at the correction for every parameter, the planar flight '
               'beside a flight with a 10 degree yaw manoeuvre, showing which parameters the manoeuvre makes '
               'better observed. The two sliders above change the amplitude and the window of the '
               'manoeuvre; the text below counts the parameters gained and lost.'),
          label="fig-manoeuvre-observability-slider"),
    entry("manoeuvre_observability.experiments", "markdown",
          "the four experiments' end-of-flight reductions, planar against manoeuvring",
          experiments),
    entry("manoeuvre_observability.s_yaw", "markdown",
          "the S (out-and-back) yaw against the one-sided yaw at every noise level", s_yaw),
    entry("manoeuvre_observability.design_table", "markdown",
          "the designed manoeuvre per budget and noise level", design_table),
    entry("manoeuvre_observability.design", "figure",
          "information gain against the plane turned: the grid and the designed manoeuvres",
          design,
          alt=('Five panels, one per GNSS noise level from error-free with R = 1e-4 I down to the realistic '
               'correlated errors, of the information gain over the planar flight in nats (log scale, gains '
               'below a thousandth drawn on the floor) against the angle the orbit plane is turned at cut-off '
               '(log scale), for every manoeuvre of the coarse grid (circles one-sided, triangles S-shaped) with '
               'dotted lines at the 0.5 and 2 degree budgets and the two designed manoeuvres as large markers: '
               'at a given plane change the S yaws gain more than the one-sided ones, and the '
               'gains shrink from about ten nats with error-free GNSS to below one nat at code-grade noise and '
               'below a tenth under the realistic correlated errors.')),
)
