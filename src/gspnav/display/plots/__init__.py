"""Standard figures of the workbook.

Every function takes results (arrays, dicts, result objects) and returns a
:class:`matplotlib.figure.Figure`; none of them computes navigation quantities.  SI arrays
come in; engineering units (km, km/s, deg, g) appear only on the axes.  Modules:
:mod:`~gspnav.display.plots.foundations` (reference flight, derivation, geometry),
:mod:`~gspnav.display.plots.experiments` (three-curve figure, estimates, gains), :mod:`~gspnav.display.plots.analysis`
(observability, Monte Carlo, errata); every function is available here.  Add a new figure to the
module of its chapter, with units on every axis.
"""

from gspnav.display.plots._common import FIGSIZE, mark_events  # noqa: F401
from gspnav.display.plots.analysis import (  # noqa: F401
    plot_column_similarity,
    plot_consistency,
    plot_end_error_histograms,
    plot_errata_estimates,
    plot_errata_gradient,
    plot_information_spectrum,
    plot_observability_degree,
    plot_reduction_histograms,
)
from gspnav.display.plots.experiments import (  # noqa: F401
    SCENARIO_FIGSIZE,
    SCENARIO_WORDS,
    ScenarioCurves,
    estimates_figure,
    gains_figure,
    scenario_figure,
    scenario_title,
)
from gspnav.display.plots.foundations import (  # noqa: F401
    misaligned_axes,
    plot_apparent_acceleration,
    plot_closed_form_examples,
    plot_flight_profile,
    plot_g_load,
    plot_integrator_residual,
    plot_misaligned_axes,
    plot_relative_difference,
    plot_rotation_sequence,
)
