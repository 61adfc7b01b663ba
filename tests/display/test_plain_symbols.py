"""The parameters' symbols in plain text (gspnav.display.tables.plain_symbol) and where the book uses them."""

import re

import numpy as np
import pytest

from gspnav.display import tables
from gspnav.model import errors


def test_every_parameter_has_a_distinct_plain_symbol_without_latex():
    symbols = [tables.plain_symbol(n) for n in errors.PARAMETER_NAMES]
    assert len(set(symbols)) == len(symbols)
    assert not [s for s in symbols if re.search(r"[\\{}$]|[a-z]{3}", s)], symbols
    assert [tables.plain_symbol(n) for n in ("alpha0", "delta1", "omega_rho_z", "omega_eps_x", "rho_z", "dv0_y")] \
        == ["α₀", "δ₁", "ω_ρz", "ω_εx", "ρ_z", "δV_0y"]
    with pytest.raises(ValueError, match=r"^name: must be one of the 30 parameter names, got 'delta4'$"):
        tables.plain_symbol("delta4")


def test_the_manoeuvre_slider_names_parameters_by_their_symbols():
    """Issue 30, item 7: the precomputed frames' tables in symbols, not code names."""
    from gspnav.display.figures import manoeuvre_observability as chapter

    planar = np.ones(30)
    planar[-1] = 0.1
    ratio = np.ones((1, 1, 30))
    ratio[0, 0, :2], ratio[0, 0, -1] = 0.1, 0.9

    class Sweep:                        # the fields frame_text reads: α₀ and β₀ gained, δV_0z lost
        names = errors.PARAMETER_NAMES
        planar_ratio = planar
        n_observable = np.array([[17]])
        cost = {k: np.zeros((1, 1)) for k in ("delta_v_mps", "propellant_kg", "inclination_change_deg",
                                              "out_of_plane_velocity_mps")}

        def index(self, amplitude_deg, start_s):
            return 0, 0

    Sweep.ratio = ratio
    text = chapter.frame_text(Sweep(), 10.0, 180.0)
    assert "gained: α₀, β₀; lost: δV_0z" in text
    assert not re.search(r"alpha0|beta0|dv0_z", text)
