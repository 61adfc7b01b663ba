"""The only layer that draws or formats for the reader: plots, figures and tables by chapter, widgets and exports.

:data:`PRINT_OPTIONS` are NumPy's print options of the book's chapters: each chapter's first cell
applies them (``np.set_printoptions(**PRINT_OPTIONS)``), so that its printed arrays read the
same on every run and nbval can compare them; importing the package never changes them.
"""

from gspnav.base.readonly import freeze as _freeze

#: NumPy print options of the chapters (six significant decimals, no scientific notation for
#: small entries, 100 columns).
PRINT_OPTIONS = _freeze(dict(precision=6, suppress=True, linewidth=100, floatmode="maxprec"))
