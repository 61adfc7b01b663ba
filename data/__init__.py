"""Package data of gspnav: the committed reference flight (``reference_flight.{csv,json}``).

Installed as ``gspnav.data`` (``src/gspnav/data`` links here); read it through
:func:`gspnav.flight.reference_files` / :func:`gspnav.flight.load_reference`.
"""
