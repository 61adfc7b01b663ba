"""gspnav — navigation errors of a gyro-stabilized-platform (GSP) inertial system.

The package computes; the notebooks of the book narrate.  Data flow (one way):

    trajectory -> errors -> influence functions -> injection
               -> kalman / correction -> scenarios -> observability / montecarlo
               -> plots / widgets -> figures (every figure and table of the book)

The command line ``python -m gspnav {figures,montecarlo}`` is in :mod:`gspnav.__main__`.

All quantities inside the package are SI (m, s, rad, m/s, m/s^2).  Engineering
units (arcsec, deg/h, ppm, micro-g) appear only at the edges, through
:mod:`gspnav.base.units`.

Importing the package fixes NumPy's print options once (see
:func:`set_print_options`) so that printed numbers in the executed notebooks
are reproducible and nbval can compare them.
"""

import numpy as np

__version__ = "0.1.0"

#: Print options used everywhere in the book (fixed so stored notebook outputs compare).
PRINT_OPTIONS = dict(precision=6, suppress=True, linewidth=100, floatmode="maxprec")


def set_print_options():
    """Apply :data:`PRINT_OPTIONS` to NumPy (idempotent)."""
    np.set_printoptions(**PRINT_OPTIONS)


set_print_options()
