"""gspnav.base.tables: Markdown cells, and round-off quantities printed as the bound they keep."""

import math

import pytest

from gspnav.base.tables import below, markdown_table


def test_below_prints_the_bound_not_the_value():
    assert below(3.8e-10, 1e-8, "relative") == "below 1e-8 relative"
    assert below(0.0, 1e-9, "m") == "below 1e-9 m"
    assert below(-2e-12, 1e-9) == "below 1e-9"              # a signed round-off difference
    assert below(4e-4, 1e-3, "m") == "below 0.001 m"
    # two machines' round-off gives the same text
    assert below(1.3e-10, 1e-8) == below(2.1e-10, 1e-8)


@pytest.mark.parametrize("value", [1e-8, 2e-8, math.inf, math.nan, -1e-7])
def test_below_refuses_a_value_that_does_not_keep_its_bound(value):
    with pytest.raises(ValueError, match=r"^dP: .* is not below the stated bound 1e-8$"):
        below(value, 1e-8, what="dP")


def test_markdown_cells_cannot_split_a_row():
    t = markdown_table(["a", "b"], [["|x|", "1\n2"]])
    assert t.splitlines()[2] == "| \\|x\\| | 1 2 |"
