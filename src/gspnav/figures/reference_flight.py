"""Figures and tables of the chapter on the reference flight (``notebooks/reference_flight.ipynb``)."""


from gspnav import plots, trajectory
from gspnav.flight import EVENT_SHORT_LABELS, flight_profile
from gspnav.figures._base import _ctx, _flight, entry


#: Load-factor limit drawn on the load figure, g (Arianespace, the checkpoints' accepted range).
G_LOAD_LIMIT = 4.3


def reference_flight_profile(flight=None):
    """Height, inertial and Earth-relative speed and flight-path angle (three panels).

    Parameters
    ----------
    flight : gspnav.flight.Flight, optional
        Default: the reference flight.

    Returns
    -------
    matplotlib.figure.Figure
    """
    flight = _flight(flight)
    p = flight_profile(flight)
    return plots.plot_flight_profile(p.t_s, p.height_m, p.speed_mps, p.ground_speed_mps, p.fpa_deg,
                                     p.ground_fpa_deg, flight.events, EVENT_SHORT_LABELS)


def reference_flight_apparent_acceleration(flight=None):
    """The specific force ``flight.wdot`` (N, 3), m/s², against time.

    Returns
    -------
    matplotlib.figure.Figure
    """
    flight = _flight(flight)
    return plots.plot_apparent_acceleration(flight.t, flight.wdot, flight.events, EVENT_SHORT_LABELS)


def reference_flight_g_load(flight=None):
    """Load factor ``|Ẇ| / g₀`` against time, with :data:`~gspnav.figures.reference_flight.G_LOAD_LIMIT`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    flight = _flight(flight)
    return plots.plot_g_load(flight.t, flight_profile(flight).g_load, flight.events,
                             EVENT_SHORT_LABELS, limit=G_LOAD_LIMIT)


def reference_flight_checkpoints(flight=None, *, generated=None):
    """The checkpoint table (:func:`gspnav.trajectory.checkpoints`) of the generator's ascent.

    Parameters
    ----------
    flight : gspnav.flight.Flight, optional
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


def reference_flight_integrator_residual(flight=None, *, generated=None):
    """The stored trajectory minus the generator's continuous one, δr (m) and δv (m/s).

    Parameters
    ----------
    flight : gspnav.flight.Flight, optional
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
                                          flight.events, EVENT_SHORT_LABELS)


#: The chapter's entries, in the order of the chapter.
ENTRIES = (
    entry('reference_flight.profile', 'figure', 'height, speed and flight-path angle against time',
          reference_flight_profile),
    entry('reference_flight.apparent_acceleration', 'figure', 'apparent acceleration Ẇ in launch axes',
          reference_flight_apparent_acceleration),
    entry('reference_flight.g_load', 'figure', 'load factor |Ẇ|/g₀ with the 4.3 g limit',
          reference_flight_g_load),
    entry('reference_flight.checkpoints', 'markdown', 'checkpoints of the generated ascent beside published values',
          reference_flight_checkpoints),
    entry('reference_flight.integrator_residual', 'figure', 'stored (listing integrator) minus continuous trajectory, position and velocity',
          reference_flight_integrator_residual),
)
