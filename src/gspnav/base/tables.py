"""The package's one table helper: Markdown tables from headers and rows.

Every table the book renders from the package goes through :func:`markdown_table` (MyST parses
the Markdown outputs of the notebooks as tables).  Cells are formatted with ``str``; a ``|``
inside a cell is escaped and a line break becomes a space, so that a cell such as ``|cos|``
cannot split the row or turn the table into a paragraph of raw text.
"""

from gspnav.base.readonly import freeze as _freeze

#: Column alignments accepted by :func:`markdown_table`: left, right, centre.
ALIGNMENTS = _freeze({"l": "---", "r": "---:", "c": ":---:"})


def cell(value):
    """The Markdown text of one cell: ``str(value)`` with ``|`` escaped and line breaks as spaces."""
    return str(value).replace("|", "\\|").replace("\n", " ")


def markdown_table(header, rows, align=None):
    """A Markdown table.

    Parameters
    ----------
    header : sequence
        Column titles.
    rows : iterable of sequences
        One cell per column, formatted with :func:`~gspnav.base.tables.cell`.
    align : str, optional
        One letter per column from :data:`~gspnav.base.tables.ALIGNMENTS` (``"lrl"``); default all left.

    Returns
    -------
    str
        The table, one line per row, no trailing newline.

    Raises
    ------
    ValueError
        A row with another number of cells than ``header``, or a bad ``align``.
    """
    header = list(header)
    n = len(header)
    align = "l" * n if align is None else str(align)
    if len(align) != n or any(a not in ALIGNMENTS for a in align):
        raise ValueError(f"align: must be {n} letters from {sorted(ALIGNMENTS)}, got {align!r}")
    rows = [list(r) for r in rows]
    bad = [i for i, r in enumerate(rows) if len(r) != n]
    if bad:
        raise ValueError(f"rows: rows {bad} do not have {n} cells (the header has {n})")
    lines = ["| " + " | ".join(cell(h) for h in header) + " |",
             "|" + "|".join(ALIGNMENTS[a] for a in align) + "|"]
    lines += ["| " + " | ".join(cell(c) for c in r) + " |" for r in rows]
    return "\n".join(lines)


def below(value, bound, unit="", what="value"):
    """A round-off quantity as the bound it keeps: ``"below 1e-09 m"`` — never its digits.

    The last bits of a sum depend on the CPU and the BLAS kernel, so the difference of two
    methods that agree, or the asymmetry of a covariance, differs from one machine to another;
    printed as a value it would make the book true only where it was made.  The bound is the
    claim, and it is checked here: a value at or above it is an error, not a table.

    Parameters
    ----------
    value : float
        The quantity (finite, >= 0).
    bound : float
        The stated bound (> 0), chosen with a margin above the values seen on any machine.
    unit : str
        Appended after a space (e.g. ``"m"``, ``"relative"``).
    what : str
        Named in the error.

    Returns
    -------
    str
    """
    v, b = float(value), f"{float(bound):g}"
    if "e" in b:
        mantissa, exponent = b.split("e")
        b = f"{mantissa}e{int(exponent)}"
    if not (v == v and abs(v) < float(bound)):
        raise ValueError(f"{what}: {v:.3g} is not below the stated bound {b}")
    return f"below {b}" + (f" {unit}" if unit else "")
