"""Fixtures shared by the test files.

``flight`` (the committed reference flight) and ``H`` (its influence functions, 12.7 MB) are
loaded once per test session; ``H`` is read-only, so that no test can change what another one
sees.  The ``slow`` marker (registered in ``pyproject.toml``) labels tests that take more than a
few seconds: ``-m "not slow"`` leaves them out.
"""

import numpy as np
import pytest

from gspnav.model import influence
from gspnav.model.flight import load_reference


@pytest.fixture(scope="session")
def flight():
    """The committed reference flight (:func:`gspnav.model.flight.load_reference`)."""
    try:
        return load_reference()
    except (OSError, ValueError) as exc:          # data/ not generated yet
        pytest.skip(f"reference flight not available: {exc}")


@pytest.fixture(scope="session")
def H(flight):
    """Influence functions of the reference flight, (N, 6, 30), read-only."""
    h = np.asarray(influence.influence_functions(flight))
    if h.flags.writeable:
        h = h.copy()
        h.setflags(write=False)
    return h
