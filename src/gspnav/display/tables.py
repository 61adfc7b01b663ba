"""The book's Markdown tables of the computing layers' results: the only place they are formatted.

Each function takes what a model, estimation or experiment function returned and gives the text
of one table (:func:`gspnav.base.tables.markdown_table`), with the digits that mean something: a
round-off quantity as the bound it keeps (:func:`gspnav.base.tables.below`), never its digits.
The chapters' figure modules (:mod:`gspnav.display.figures`) and the command line call them.
"""

import numpy as np

from gspnav.base import checks as _checks
from gspnav.base.readonly import freeze
from gspnav.base.tables import below, markdown_table
from gspnav.experiments.aiding.experiments import median_interval, period_label
from gspnav.experiments.aiding.fdcheck import FD_BOUNDS, FD_EFFECT_FLOOR_M
from gspnav.experiments.consistency import consistency, proportion_text
from gspnav.experiments.manoeuvre import NEVER_LEARNT
from gspnav.experiments.montecarlo import model_match, worse_than_correction
from gspnav.experiments.observability import POOR_RATIO, column_cancellation, direction_information
from gspnav.experiments.scenarios import THESIS_CLAIMS
from gspnav.model import errors
from gspnav.model.closed_forms import EXACT_REL
from gspnav.model.derivation_kernels import kernels_using
from gspnav.model.errors import (
    ENGINEERING_UNITS,
    ENGINEERING_UNITS_BY_KIND,
    GROUPS,
    LISTING_3SIGMA_VECTOR,
    LISTING_UNITS,
    PARAMETER_LATEX,
    PARAMETER_NAMES,
    SI_UNITS,
    SI_UNITS_BY_KIND,
    TABLE_3SIGMA_VECTOR,
    to_units,
)

#: What each filter of the repeated-aiding chapter does with the correlated GNSS error, as the
#: chapter's tables and figures label it (:mod:`gspnav.experiments.aiding`).
AIDING_FILTER_LABELS = freeze({"white": "white R (σ² of the GNSS error)",
                               "inflated": "R inflated by (1 + a)/(1 − a)",
                               "augmented": "Gauss–Markov states (augmented)"})


# ---------------------------------------------------------------------------------------------
# from model/closed_forms.py
def closed_forms_markdown(rows):
    """Markdown table of :func:`~gspnav.model.closed_forms.compare` (one line per example, one column group per time).

    H₀ marks the examples compared with the influence functions without gravity.  A relative
    difference below :data:`~gspnav.model.closed_forms.EXACT_REL` (an exact closed form, equal to round-off) is
    printed as that bound.
    """
    header = ["example", "column", "closed form"]
    for ts in rows[0]["t_s"]:
        header += [f"H at {ts:.1f} s", "closed form", "rel. diff."]
    body = []
    for r in rows:
        H = "H₀" if r["against"] != "H" else "H"
        line = [r["key"], f"{H}: `{r['parameter']}`, {r['row']}", f"${r['formula']}$"]
        for k in range(len(r["t_s"])):
            d = r["rel_diff"][k]        # an exact closed form agrees to round-off: say so, not its digits
            line += [f"{r['influence'][k]:.5g}", f"{r['closed'][k]:.5g}",
                     below(d, EXACT_REL) if d < EXACT_REL else f"{d:.2e}"]
        body.append(line)
    return markdown_table(header, body)


# ---------------------------------------------------------------------------------------------
# from model/errors.py
def presets_markdown():
    """Both 3σ presets side by side: listing units, engineering units, SI (Markdown table)."""
    lst_l = to_units(LISTING_3SIGMA_VECTOR, "listing")
    lst_e = to_units(LISTING_3SIGMA_VECTOR, "engineering")
    tab_e = to_units(TABLE_3SIGMA_VECTOR, "engineering")
    rows = []
    for i, n in enumerate(PARAMETER_NAMES):
        rows.append((f"`{n}`", f"${PARAMETER_LATEX[n]}$", f"{_fmt(lst_l[i])} {LISTING_UNITS[n]}",
                     f"{_fmt(lst_e[i])} {ENGINEERING_UNITS[n]}", f"{_fmt(tab_e[i])} {ENGINEERING_UNITS[n]}",
                     f"{_fmt(LISTING_3SIGMA_VECTOR[i])} / {_fmt(TABLE_3SIGMA_VECTOR[i])} {SI_UNITS[n]}"))
    return markdown_table(("name", "symbol", "listing Xzad (listing units)", "listing (engineering)",
                           "Table 1.5.1 (engineering)", "SI: listing / table"), rows)


def error_groups_markdown():
    """The ten groups: key, parameters, thesis heading, SI and engineering unit (Markdown)."""
    rows = [(f"`{k}`", ", ".join(f"`{n}`" for n in g["names"]), g["thesis"],
             SI_UNITS_BY_KIND[g["kind"]], ENGINEERING_UNITS_BY_KIND[g["kind"]]) for k, g in GROUPS.items()]
    return markdown_table(("group", "parameters", "thesis", "SI unit", "engineering unit"), rows)


#: The tests that follow a parameter from the derivation to the numbers (the derivation
#: chapter's trail): key → (test id, what it checks).
TRAIL_TESTS = freeze({
    "T1": ("tests/model/test_derivation.py::test_identity_holds",
           "the closed forms are antiderivatives of the integrands"),
    "T2": ("tests/regen/test_derive.py::test_acceleration_jacobian_equals_symbolic", "emitted integrands = SymPy"),
    "T3": ("tests/regen/test_derive.py::test_emitted_kernels_equal_their_programs_and_run_compiled",
           "emitted one-cycle kernel = its program, compiled = Python"),
    "T4": ("tests/model/test_influence_fd.py::test_every_column_matches_finite_differences",
           "each column of H = finite differences of the nonlinear injection"),
})
#: Where each group enters the measurement model (:mod:`gspnav.model.derivation`).
_TRAIL_SOURCE = {"initial_attitude": "θ0 of `measurement_model`", "accel_misalignment": "`misalignment_matrix`",
                 "scale_factor": "ρ of `measurement_model`", "bias": "τ of `measurement_model`",
                 "initial_velocity": "δV0 (initial condition)"}
_TRAIL_START = {"initial_attitude": "A = E + [θ0]×", "initial_velocity": "initial velocity"}


def derivation_trail_markdown():
    """Each parameter group followed through the code: derived by, emitted as, columns of H, tests (Markdown).

    The emitted kernels are read off the programs (:func:`gspnav.model.derivation_kernels.kernels_using`);
    the tests are :data:`TRAIL_TESTS` (their ids listed under the table).
    """
    rows = []
    for key, g in GROUPS.items():
        kernels = sorted({k for n in g["names"] for k in kernels_using(n)})
        truth = ", ".join(f"`{k}`" for k in kernels) or _TRAIL_START[key]
        sl = errors.SLICES[key]
        tests = "T1 T2 T3 T4" if kernels else "T1 T2 T4"
        rows.append((g["title"], " ".join(_symbol(n) for n in g["names"]), _TRAIL_SOURCE.get(key, "`drift_rates`"),
                     truth, f"{sl.start}–{sl.stop - 1}", tests))
    table = markdown_table(("group", "parameters", "enters by", "truth-model kernel", "H columns", "tests"), rows)
    legend = "\n".join(f"- {k}: `{tid}` — {what}" for k, (tid, what) in TRAIL_TESTS.items())
    return table + "\n\n" + legend


# ---------------------------------------------------------------------------------------------
# from model/influence.py
def g0_error_markdown(summary, names=None):
    """Markdown table of :func:`~gspnav.model.influence.g0_error_summary`: max relative error of G0 and of G = 0 per
    column."""
    hz = summary["horizons"]
    header = ["parameter"]
    for label in hz:
        header += [f"G0: r ({label})", f"G0: v ({label})", f"G=0: r ({label})"]
    rows = []
    for j, n in enumerate(PARAMETER_NAMES if names is None else names):
        jj = PARAMETER_NAMES.index(n)
        row = [f"`{n}`"]
        for label, d in hz.items():
            row += [f"{d['g0']['position'][jj]:.2e}", f"{d['g0']['velocity'][jj]:.2e}",
                    f"{d['no_gravity']['position'][jj]:.2e}"]
        rows.append(row)
    return markdown_table(header, rows)


# ---------------------------------------------------------------------------------------------
# from experiments/manoeuvre.py
def smallest_manoeuvre_markdown(rows, levels=(), max_amplitude_deg=None):
    """Markdown table of :func:`~gspnav.experiments.manoeuvre.smallest_observable` rows.

    ``levels``: pairs ``(label, rows)`` of the same function at other noise levels, one column each
    (``"none up to <max_amplitude_deg>°"`` where no manoeuvre of the grid suffices).
    """
    none = "none on the grid" if max_amplitude_deg is None else f"none up to {max_amplitude_deg:g}°"

    def at(r):
        if r["amplitude_deg"] is None:
            return none
        return f"{r['amplitude_deg']:g}° from {r['start_s']:g} s ({r['ratio']:.3f})"
    out = []
    for k, r in enumerate(rows):
        extra = [at(lv[k]) for _, lv in levels]
        if r["amplitude_deg"] is None:
            out.append([_symbol(r["name"]), f"{r['planar_ratio']:.3f}", none] + ["–"] * 6 + extra)
            continue
        below = "–" if r["below_amplitude_deg"] is None else f"{r['below_amplitude_deg']:g}°"
        out.append([_symbol(r["name"]), f"{r['planar_ratio']:.3f}", f"{r['amplitude_deg']:g}° (not at {below})",
                    f"{r['start_s']:g}", f"{r['ratio']:.4f}", f"{r['delta_v_mps']:+.2f}",
                    f"{r['inclination_change_deg']:+.4f}", f"{r['plane_rotation_deg']:.4f}",
                    f"{r['full_plane_change_dv_mps']:.2f}"] + extra)
    return markdown_table(
        ["parameter", "σ ratio, planar", "smallest amplitude", "start, s", "σ ratio", "velocity cost, m/s",
         "Δi, deg", "plane turned, deg", "undo the plane change in orbit, m/s"]
        + [f"smallest, {label}" for label, _ in levels], out, align="lrllrrrrr" + "l" * len(levels))


def manoeuvre_ratio_markdown(result, start_s, names=NEVER_LEARNT):
    """Markdown table: σ ratio at ``t_c`` per parameter (rows) and amplitude (columns) at one start time."""
    i, _ = result.index(result.amplitudes_deg[0], start_s)
    out = [[_symbol(n)] + [f"{result.ratio[i, j, errors.INDEX[n]]:.3f}" for j in range(len(result.amplitudes_deg))]
           for n in names]
    out.append(["observable of 30"] + [f"{int(result.n_observable[i, j])}" for j in range(len(result.amplitudes_deg))])
    return markdown_table(["parameter"] + [f"{a:g}°" for a in result.amplitudes_deg], out,
                                  align="l" + "r" * len(result.amplitudes_deg))


def manoeuvre_cost_markdown(result, start_s):
    """Markdown table of the manoeuvre's cost per amplitude at one start time."""
    i, _ = result.index(result.amplitudes_deg[0], start_s)
    c = result.cost
    out = [[f"{a:g}°", f"{c['propellant_kg'][i, j]:+.2f}", f"{c['delta_v_mps'][i, j]:+.2f}",
            f"{c['out_of_plane_velocity_mps'][i, j]:+.2f}", f"{c['inclination_change_deg'][i, j]:+.4f}",
            f"{c['perigee_change_m'][i, j] / 1e3:+.3f}", f"{c['apogee_change_m'][i, j] / 1e3:+.3f}",
            f"{c['plane_change_dv_mps'][i, j]:.2f}", f"{c['plane_rotation_deg'][i, j]:.4f}",
            f"{c['full_plane_change_dv_mps'][i, j]:.2f}", f"{result.max_wdot_z_mps2[i, j]:.3g}"]
           for j, a in enumerate(result.amplitudes_deg)]
    return markdown_table(
        ["amplitude", "extra propellant, kg", "velocity cost, m/s", "δv_z at cut-off, m/s", "Δi, deg",
         "Δ perigee, km", "Δ apogee, km", "undo Δi in orbit, m/s", "plane turned, deg",
         "undo the plane change in orbit, m/s", "max abs(Ẇ_z) before t_c, m/s²"],
        out, align="l" + "r" * 10)


def manoeuvre_experiments_markdown(rows, curves=("correction", "compensated")):
    """Markdown table of :func:`~gspnav.experiments.manoeuvre.experiments` rows: reductions, planar against
    manoeuvring."""
    out = [(f"`{r['scenario']}`", r["variant"], r["curve"],
            f"{r['planar_end_dr_m']:.3f}", f"{r['manoeuvre_end_dr_m']:.3f}",
            f"{r['planar_reduction_r_pct']:.2f} %", f"{r['manoeuvre_reduction_r_pct']:.2f} %",
            f"{r['planar_reduction_v_pct']:.2f} %", f"{r['manoeuvre_reduction_v_pct']:.2f} %")
           for r in rows if r["curve"] in curves]
    return markdown_table(
        ("scenario", "variant", "curve", "\\|δr\\| end, m: planar", "manoeuvre",
         "δr reduction: planar", "manoeuvre", "δv reduction: planar", "manoeuvre"), out, align="lllrrrrrr")


# ---------------------------------------------------------------------------------------------
# from experiments/scenarios.py
def reduction_markdown(rows, curves=None):
    """The end-of-flight table of :func:`~gspnav.experiments.scenarios.reduction_table` rows, as Markdown.

    Parameters
    ----------
    rows : list of dict
        :func:`~gspnav.experiments.scenarios.reduction_table` rows.
    curves : sequence of str, optional
        Only these curves (default all).

    Returns
    -------
    str
        One row per scenario × variant × curve: end-of-flight norms |δr|, m and |δv|, m/s, and
        their reduction against the inertial curve, %.
    """
    out = [(f"`{r['scenario']}`", r["variant"], r["curve"], f"{r['end_dr_m']:.3f}", f"{r['end_dv_mps']:.4f}",
            f"{r['reduction_r_pct']:.2f} %", f"{r['reduction_v_pct']:.2f} %")
           for r in rows if curves is None or r["curve"] in curves]
    return markdown_table(("scenario", "variant", "curve", "\\|δr\\| end, m", "\\|δv\\| end, m/s",
                                  "δr reduction", "δv reduction"), out)


def thesis_comparison_markdown(rows):
    """The reductions of :func:`~gspnav.experiments.scenarios.reduction_table` rows beside the thesis's claims, one
    row per scenario (Markdown).

    Parameters
    ----------
    rows : list of dict
        :func:`~gspnav.experiments.scenarios.reduction_table` rows (both variants).

    Returns
    -------
    str
        The thesis's claim, the reduction by the correction alone and by each compensation
        (position / velocity, % of the inertial end-of-flight error).
    """
    out = []
    for s, claim in THESIS_CLAIMS.items():
        sel = {(r["variant"], r["curve"]): r for r in rows if r["scenario"] == s}
        if not sel:
            continue
        corr = sel.get(("listing", "correction")) or sel.get(("consistent", "correction"))
        cells = [f"`{s}`", claim, f"{corr['reduction_r_pct']:.2f} / {corr['reduction_v_pct']:.2f}"]
        for v in ("listing", "consistent"):
            r = sel.get((v, "compensated"))
            cells.append(f"{r['reduction_r_pct']:.2f} / {r['reduction_v_pct']:.2f}" if r else "–")
        out.append(cells)
    return markdown_table(("scenario", "thesis", "correction alone, % (δr / δv)",
                                  "with estimates, listing, %", "with estimates, consistent, %"), out)


# ---------------------------------------------------------------------------------------------
# from experiments/aiding/experiments.py
def aiding_grid_markdown(grid, what="end_dr_m"):
    """Markdown table of a :func:`~gspnav.experiments.aiding.experiments.period_outage_grid`: end-of-flight |δr| (m)
    or |δv| (m/s) of the aided curve."""
    _checks.option(what, "what", ("end_dr_m", "end_dv_mps"))
    periods = list(dict.fromkeys(k[0] for k in grid))
    outages = list(dict.fromkeys(k[1] for k in grid))
    fmt = "{:.3g}" if what == "end_dr_m" else "{:.3g}"
    first = grid[(periods[0], outages[0])]
    head = ["aiding"] + [("no outage" if L == 0 else f"last {L:g} s without GNSS") for L in outages]
    rows = [[period_label(per)] + [fmt.format(float(getattr(grid[(per, L)], what)[1])) for L in outages]
            for per in periods]
    rows.append(["no aiding (inertial)"] + [fmt.format(float(getattr(first, what)[0]))] * len(outages))
    return markdown_table(head, rows)


def aiding_noise_markdown(runs):
    """Markdown table: median end-of-flight |δr| per aiding period, with its order-statistics interval."""
    rows = []
    any_mc = next(iter(runs.values()))
    cover = None
    for per, mc in list(runs.items()) + [("inertial", any_mc)]:
        e = np.asarray(mc.end_dr_m)[:, 0 if per == "inertial" else 1]
        lo, hi, cover = median_interval(e)
        rows.append(["no aiding (inertial)" if per == "inertial" else period_label(per), f"{np.median(e):.3g}",
                     f"{lo:.3g} … {hi:.3g}"])
    return markdown_table(["aiding", f"median end \\|δr\\|, m ({any_mc.n_runs} runs)",
                                   f"{cover:.1%} interval of the median, m"], rows)


def aiding_consistency_markdown(rows):
    """Markdown table of :func:`~gspnav.experiments.aiding.experiments.consistency_summary`."""
    return markdown_table(
        ["filter", "average NEES, last update", "average NEES, mean over updates", "95 % band",
         "updates inside", "mean NIS (6 expected)", "median end \\|δr\\|, m", "median reduction"],
        [[AIDING_FILTER_LABELS[r["kind"]], f"{r['anees_end']:.1f}", f"{r['anees_mean']:.1f}",
          f"{r['band'][0]:.2f} … {r['band'][1]:.2f}", f"{r['inside']:.0%}", f"{r['anis']:.2f}",
          f"{r['median_end_dr_m']:.1f}", f"{r['reduction_pct']:.1f} %"] for r in rows])


def aiding_fd_markdown(fd):
    """Markdown table of :func:`~gspnav.experiments.aiding.fdcheck.finite_difference_check`.

    The differences are round-off and the finite-difference step's truncation, so they are given
    as the bounds of :data:`~gspnav.experiments.aiding.fdcheck.FD_BOUNDS` (checked: :func:`gspnav.base.tables.below`),
    not as digits that differ from one machine to another."""
    big = np.asarray(fd["effect_m"]) >= FD_EFFECT_FLOOR_M
    comp = np.asarray(fd["comp_rel"])[:, big]
    b = FD_BOUNDS
    return markdown_table(
        ["quantity", "compared with", "largest difference"],
        [["∂(telemetry − reference)/∂p after the resets", f"T_k, {int(big.sum())} columns with ≥ 1 mm of effect",
          below(np.max(np.asarray(fd["T_rel"])[big]), b["T_rel"], "relative", "T_rel")],
         ["the same, the other columns", "T_k (position, for a 3σ error)",
          below(np.max(np.asarray(fd["T_err_m"])[~big]), b["T_err_m"], "m", "T_err_m")],
         ["∂/∂(compensated estimate), every reset", "−σ (T_k − C_k), then −σ C_{k+1}",
          below(comp.max(), b["comp_rel"], "relative", "comp_rel")],
         ["the same, two resets later", "0 (first order)",
          below(np.max(fd["comp_leak"]), b["comp_leak"], "m per 3σ", "comp_leak")],
         ["∂/∂(reset error)", "Φ(t, t_k)", below(np.max(fd["Phi_rel"]), b["Phi_rel"], "relative", "Phi_rel")]])


# ---------------------------------------------------------------------------------------------
# from experiments/observability.py
# ----------------------------------------------------------------------------- tables
def observability_groups_markdown(rows):
    """Markdown table of :func:`~gspnav.experiments.observability.group_observability`."""
    return markdown_table(
        ["group", "RMS σ ratio", "best direction", "worst direction"],
        [[r["title"], f"{r['rms_ratio']:.3f}", f"{r['best_ratio']:.3f}", f"{r['worst_ratio']:.3f}"]
         for r in rows])


def poor_directions_markdown(directions, setup):
    """Markdown table of :func:`~gspnav.experiments.observability.poor_directions`, their
    :func:`~gspnav.experiments.observability.direction_information` and
    :func:`~gspnav.experiments.observability.column_cancellation`."""
    return markdown_table(
        ["σ ratio", "direction (normalized parameters)", "groups", "information vᵀYv", "‖W v‖ / Σⱼ abs(vⱼ) ‖Wⱼ‖"],
        [[f"{d['ratio']:.3f}", d["combination"].replace("_", r"\_"), ", ".join(d["groups"]).replace("_", r"\_"),
          f"{direction_information(setup, d['vector']):.1e}", f"{column_cancellation(setup, d['vector']):.1e}"]
         for d in directions])


def information_markdown(rows, ratio):
    """Markdown table of :func:`~gspnav.experiments.observability.parameter_information` rows beside the filter's σ
    ``ratio`` (30,)."""
    out = []
    for r in rows:
        out.append([r["name"].replace("_", r"\_"), f"{r['information']:.3g}", f"{r['ratio_alone']:.3f}",
                    f"{ratio[errors.INDEX[r['name']]]:.3f}", f"{r['ratio_free']:.3f}", f"{r['exclusive']:.1e}",
                    f"{r['most_similar']} ({r['cos']:.4f})".replace("_", r"\_")])
    return markdown_table(
        ["parameter", "information $Y_{ii}$ (prior = 1)", "σ ratio, others known", "σ ratio, filter",
         "σ ratio, others free", "exclusive information", "closest column (abs cos)"], out)


def prediction_markdown(rows):
    """Markdown table: linear prediction against the nonlinear experiment, per scenario.

    ``rows``: dicts with ``scenario``, ``prediction`` (:func:`~gspnav.experiments.observability.linear_prediction`),
    ``nonlinear`` (the three end-of-flight |δr| of :func:`gspnav.experiments.scenarios.run_scenario`, m).
    """
    out = []
    for r in rows:
        lp, nl = r["prediction"], r["nonlinear"]
        top = lp["contributions"][0]
        out.append([r["scenario"], f"{np.linalg.norm(lp['residual']):.3f}",
                    f"{lp['correction_m']:.1f} / {nl[1]:.1f}", f"{lp['compensated_m']:.3f} / {nl[2]:.3f}",
                    f"{top['combination']} (σ ratio {top['ratio']:.2f}): {top['end_m']:.3f} m".replace("_", r"\_")])
    return markdown_table(
        ["scenario", "‖x̂ − x‖ (normalized)", "correction only, m: linear / nonlinear",
         "compensated, m: linear / nonlinear", "largest contribution to the compensated error"], out)


# ---------------------------------------------------------------------------------------------
# from model/errors.py
def _fmt(x):
    return f"{x:.6g}"


# ---------------------------------------------------------------------------------------------
# from experiments/manoeuvre.py
# ----------------------------------------------------------------------------- tables
def _symbol(name):
    return f"${errors.PARAMETER_LATEX[name]}$"


#: Plain-text letters of the parameters' LaTeX symbols (:data:`gspnav.model.errors.PARAMETER_LATEX`).
_GREEK = {r"\alpha": "α", r"\beta": "β", r"\gamma": "γ", r"\delta": "δ", r"\omega": "ω",
          r"\varepsilon": "ε", r"\nu": "ν", r"\rho": "ρ", r"\tau": "τ"}
_SUBSCRIPT_DIGITS = str.maketrans("0123456789", "₀₁₂₃₄₅₆₇₈₉")


def plain_symbol(name):
    """A parameter's symbol in plain text, for text that cannot hold mathematics (a slider's
    table, a screen reader's announcement): ``δ₁``, ``ω_ρz``, ``ρ_z``, ``δV_0x``.

    Parameters
    ----------
    name : str
        One of :data:`gspnav.model.errors.PARAMETER_NAMES`.

    Returns
    -------
    str
        The letters of its LaTeX symbol; a subscript of digits only in subscript digits.

    Raises
    ------
    ValueError
        ``name`` is not a parameter's name.
    """
    if name not in errors.PARAMETER_LATEX:
        raise ValueError(f"name: must be one of the 30 parameter names, got {name!r}")
    tex = errors.PARAMETER_LATEX[name]
    for command, letter in sorted(_GREEK.items(), key=lambda kv: -len(kv[0])):
        tex = tex.replace(command + " ", letter).replace(command, letter)
    base, _, sub = tex.partition("_")
    sub = sub.strip("{}")
    return base + (sub.translate(_SUBSCRIPT_DIGITS) if sub.isdigit() else f"_{sub}") if sub else base


# ---------------------------------------------------------------------------------------------
# from experiments/montecarlo.py
# ----------------------------------------------------------------------------- tables
def montecarlo_summary_markdown(results):
    """Markdown table of the end-of-flight position errors and reductions, one row per result.

    ``results``: label → :class:`~gspnav.experiments.montecarlo.MonteCarloResult` (nonlinear injection).
    """
    rows = []
    for label, res in results.items():
        end, red = res.end_dr_m, res.reduction_pct("r")
        med = np.median(end, axis=0)
        p95 = np.percentile(end, 95, axis=0)
        rows.append([label, res.n_runs, f"{med[0]:.1f} / {p95[0]:.1f}", f"{med[1]:.1f} / {p95[1]:.1f}",
                     f"{med[2]:.2f} / {p95[2]:.2f}", f"{np.median(red[:, 1]):.1f}",
                     f"{np.median(red[:, 2]):.2f}", f"{np.percentile(red[:, 2], 5):.1f}",
                     proportion_text(*worse_than_correction(res))])
    return markdown_table(
        ["scenario / variant", "runs", "inertial ‖δr‖, m: median / 95 %", "correction only",
         "compensated", "reduction, correction only, % (median)", "reduction, compensated, % (median)",
         "compensated, 5th percentile, %",
         "runs where compensation is worse than correction only, % [95 % Wilson interval]"], rows)


def montecarlo_consistency_markdown(results, prob=0.95):
    """Markdown table of average NEES and NIS against their χ² bands, one row per result."""
    rows = []
    for label, res in results.items():
        c = consistency(res, prob)
        m = model_match(res)
        rows.append([label, res.n_runs, f"{c['anees'][-1]:.2f}",
                     f"[{c['nees_band'][0]:.2f}, {c['nees_band'][1]:.2f}]", f"{c['nees_inside']:.0%}",
                     f"{c['anis'].mean():.3g}", f"[{c['nis_band'][0]:.2f}, {c['nis_band'][1]:.2f}]",
                     f"{c['nis_inside']:.0%}", "yes" if m["matched"] else "no: " + "; ".join(m["mismatches"])])
    return markdown_table(
        ["set-up", "runs", "average NEES at the correction", "95 % band", "updates inside",
         "average NIS (mean over updates)", "95 % band", "updates inside", "filter model = simulation"], rows)


def _window(r):
    return (f"{'S' if r['shape'] == 'S' else 'one-sided'} {r['amplitude_deg']:.3g}°, "
            f"{r['start_s']:.4g}–{r['start_s'] + r['duration_s']:.4g} s")


def manoeuvre_design_markdown(result, labels):
    """Markdown table of :func:`gspnav.experiments.manoeuvre_design.design`: per budget and noise level,
    the designed manoeuvre, its cost, its information gain over the planar flight against the best grid
    point's, and the count observable; ``labels`` maps a level key to its label."""
    keys = [lev["key"] for lev in result["conditions"]["levels"]]
    out = []
    for d in result["designs"]:
        b, li = d["budget"], keys.index(d["level"])
        best = d["best"]
        n = int(np.sum(np.asarray(best["ratio"][li]) < POOR_RATIO))
        n0 = int(np.sum(np.asarray(result["planar"]["ratio"][li]) < POOR_RATIO))
        out.append([f"≤ {b['plane_deg']:g}°, ≤ {b['propellant_mps']:g} m/s" if li == 0 else "", labels[d["level"]],
                    _window(best), f"{best['plane_rotation_deg']:.3f}", f"{best['delta_v_mps']:+.2f}",
                    f"{d['gain_nats']:.2f}", f"{d['start_gain_nats']:.2f} ({_window(d['start'])})", f"{n} ({n0})"])
    return markdown_table(["budget: plane turned, propellant", "GNSS noise (R matched)", "designed manoeuvre",
                           "plane turned, deg", "propellant, m/s", "information gain, nats",
                           "best grid point's gain, nats", "observable of 30 (planar)"], out, align="lllrrrlr")


def s_yaw_markdown(result, labels, amplitude_deg, start_s, duration_s, names=NEVER_LEARNT):
    """Markdown table: the S yaw against the one-sided yaw of the same amplitude and window, per noise level:
    plane turned, propellant, the σ ratios of ``names`` at ``t_c`` and the count observable."""
    keys = [lev["key"] for lev in result["conditions"]["levels"]]
    recs = {r["shape"]: r for r in result["grid"]
            if (r["amplitude_deg"], r["start_s"], r["duration_s"]) == (amplitude_deg, start_s, duration_s)}
    seven = list(NEVER_LEARNT)
    out = []
    for li, key in enumerate(keys):
        for shape in ("one-sided", "S"):
            r = recs[shape]
            ratios = [f"{r['ratio_never_learnt'][li][seven.index(n)]:.3f}" for n in names]
            out.append([labels[key] if shape == "one-sided" else "", shape, f"{r['plane_rotation_deg']:.3f}",
                        f"{r['delta_v_mps']:+.2f}"] + ratios + [str(r["n_observable"][li])])
    return markdown_table(["GNSS noise (R matched)", "shape", "plane turned, deg", "propellant, m/s"]
                          + [_symbol(n) for n in names] + ["observable of 30"], out,
                          align="llrr" + "r" * len(names) + "r")
