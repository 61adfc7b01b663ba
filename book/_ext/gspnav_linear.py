"""Sphinx extension of the book's kernel-free explorer (book/explorer.md).

When the HTML build has finished, it writes into ``_static/gspnav/`` of the output:

* ``gspnav-linear-data.js`` — the arrays of the reference flight's linear chain
  (:func:`gspnav.display.linear_export.write_script`; a script that assigns a global, so the page also
  works from ``file://``, where a page cannot fetch a local file);
* ``gspnav-linear.js``, ``gspnav-explorer.js``, ``gspnav-explorer.css`` — the book's own
  module and page code (``book/_static``);
* ``uPlot.iife.min.js``, ``uPlot.min.css`` and its licence ``uPlot-LICENSE.txt`` — uPlot,
  vendored in ``book/_static/vendor/uplot`` (its version and origin are there): no CDN, and the
  build needs neither Node.js nor the network.
"""

import shutil
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SOURCES = ROOT / "book" / "_static"
UPLOT = SOURCES / "vendor" / "uplot"
OWN = ("gspnav-linear.js", "gspnav-explorer.js", "gspnav-explorer.css")
#: the vendored files and their names in the output (the MIT licence travels with the copy)
VENDORED = {"uPlot.iife.min.js": "uPlot.iife.min.js", "uPlot.min.css": "uPlot.min.css",
            "LICENSE": "uPlot-LICENSE.txt"}


def _uplot():
    missing = [f for f in VENDORED if not (UPLOT / f).exists()]
    if missing:
        raise RuntimeError(f"gspnav_linear: the explorer page needs the vendored uPlot; missing from {UPLOT}: "
                           f"{', '.join(missing)} (a committed folder: restore it with git)")
    return UPLOT


def _write(app, exception):
    if exception is not None or app.builder.format != "html":
        return
    from gspnav.display import linear_export

    out = Path(app.outdir) / "_static" / "gspnav"
    out.mkdir(parents=True, exist_ok=True)
    for name in OWN:
        shutil.copy2(SOURCES / name, out / name)
    src = _uplot()
    for name, target in VENDORED.items():
        shutil.copy2(src / name, out / target)
    info = linear_export.write_script(out / "gspnav-linear-data.js")
    print(f"gspnav_linear: wrote {out / 'gspnav-linear-data.js'} ({info['bytes'] / 1e6:.2f} MB)")


def setup(app):
    app.connect("build-finished", _write)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
