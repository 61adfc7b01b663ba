"""Figures and tables of the chapter on the derivation (``notebooks/derivation.ipynb``)."""


from gspnav import correction, errata, errors, influence, plots
from gspnav.figures._base import _flight, entry


#: Influence-function columns shown in the derivation chapter.
INFLUENCE_COLUMNS = ("gamma0", "omega_tau_x", "tau_y", "dv0_x")
#: Columns of the G0-approximation figure.
G0_COLUMNS = ("alpha0", "rho_y", "dv0_y")


def derivation_influence_columns(flight=None, *, H=None):
    """Four columns of H (per 3σ of the listing preset) along the flight.

    Parameters
    ----------
    flight : gspnav.flight.Flight, optional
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


def derivation_g0_relative_difference(flight=None, *, summary=None):
    """Relative difference of the thesis's G₀ approximation and of G = 0 from the full H.

    Parameters
    ----------
    flight : gspnav.flight.Flight, optional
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


def derivation_text_comparisons(flight=None):
    """:func:`gspnav.errata.comparisons_markdown` of :func:`~gspnav.errata.text_comparisons`."""
    return errata.comparisons_markdown(errata.text_comparisons())


def derivation_g0_error(flight=None, *, summary=None):
    """:func:`gspnav.influence.g0_error_markdown` (flight and up to 295.5 s).

    Parameters
    ----------
    flight : gspnav.flight.Flight, optional
    summary : dict, optional
        See :func:`derivation_g0_relative_difference`.

    Returns
    -------
    str
        Markdown table.
    """
    return influence.g0_error_markdown(_g0_summary(flight, summary))


#: The chapter's entries, in the order of the chapter.
ENTRIES = (
    entry('derivation.influence_columns', 'figure', 'influence functions of γ₀, ω_τx, τ_y, dv0_x per 3σ',
          derivation_influence_columns),
    entry('derivation.g0_relative_difference', 'figure', 'relative error of the constant-G₀ and the no-gravity influence functions',
          derivation_g0_relative_difference),
    entry('derivation.text_comparisons', 'markdown', "the thesis text's M matrices against the derivation",
          derivation_text_comparisons),
    entry('derivation.g0_error', 'markdown', 'error of the G₀ and G = 0 approximations per parameter',
          derivation_g0_error),
)
