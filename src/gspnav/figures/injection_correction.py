"""Figures and tables of the chapter on injection and correction (``notebooks/injection_correction.ipynb``)."""

import functools


from gspnav import correction, errors, plots, scenarios
from gspnav.figures._base import _flight, _run, _source, entry, slider_entries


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
    flight : gspnav.flight.Flight, optional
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


def _scenario_entries():
    return tuple(entry(f"injection_correction.{_SCENARIO_SHORT[s]}_{q}", "figure",
                       f"{what} errors, three curves: {title}",
                       functools.partial(injection_correction_scenario, scenario=s, quantity=q))
                 for s, title in _SCENARIO_TITLES.items() for q, what in (("dv", "velocity"), ("dr", "position")))


def injection_correction_reduction(flight=None):
    """:func:`gspnav.scenarios.format_reduction_table` of :func:`~gspnav.scenarios.reduction_table`."""
    return scenarios.format_reduction_table(scenarios.reduction_table(_source(flight)))


def injection_correction_thesis_comparison(flight=None):
    """:func:`gspnav.scenarios.thesis_comparison` of :func:`~gspnav.scenarios.reduction_table`."""
    return scenarios.thesis_comparison(scenarios.reduction_table(_source(flight)))


def injection_correction_listing_fixes(flight=None):
    """The reduction table over :func:`gspnav.correction.listing_fixes`, compensated curve only."""
    rows = scenarios.reduction_table(_source(flight), variants=correction.listing_fixes())
    return scenarios.format_reduction_table(rows, curves=("compensated",))


#: Yaw of the flight of the δ1-sign experiment, deg.
YAW_DEG = 20.0


def injection_correction_yawed(flight=None):
    """The reduction table on :func:`gspnav.scenarios.yawed_flight` for three variants."""
    fixes = {v.name: v for v in correction.listing_fixes()}
    rows = scenarios.reduction_table(scenarios.yawed_flight(_flight(flight), YAW_DEG),
                                     scenarios=["attitude+misalignment"],
                                     variants=[fixes["listing"], fixes["listing + delta1 sign"], fixes["consistent"]])
    return scenarios.format_reduction_table(rows, curves=("correction", "compensated"))


#: The chapter's entries, in the order of the chapter.
ENTRIES = (
    entry('injection_correction.injected', 'text', "the four scenarios' error groups and the listing's 3σ values",
          injection_correction_injected),
    *_scenario_entries(),
    entry('injection_correction.reduction', 'text', 'end-of-flight errors: every scenario × variant × curve',
          injection_correction_reduction),
    entry('injection_correction.thesis_comparison', 'text', "the reductions beside the thesis's claims",
          injection_correction_thesis_comparison),
    entry('injection_correction.listing_fixes', 'text', 'the listing variant with one fix at a time (compensated)',
          injection_correction_listing_fixes),
    entry('injection_correction.yawed', 'text', 'attitude + misalignment on a flight yawed by 20°: the δ1 sign fix',
          injection_correction_yawed),
    *slider_entries("injection_correction", "five_groups", "five groups"),
)
