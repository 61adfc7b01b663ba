"""Sphinx extension of the book's kernel-free explorer (book/explorer.md).

When the HTML build has finished, it writes into ``_static/gspnav/`` of the output:

* ``gspnav-linear-data.js`` — the arrays of the reference flight's linear chain
  (:func:`gspnav.linear_export.write_script`; a script that assigns a global, so the page also
  works from ``file://``, where a page cannot fetch a local file);
* ``gspnav-linear.js``, ``gspnav-explorer.js``, ``gspnav-explorer.css`` — the book's own
  module and page code (``book/_static``);
* ``uPlot.iife.min.js``, ``uPlot.min.css`` — uPlot, pinned in ``tools/browser/package.json``
  (``npm ci`` there if it is missing), vendored: no CDN.
"""

import shutil
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SOURCES = ROOT / "book" / "_static"
NPM_DIR = ROOT / "tools" / "browser"
UPLOT = NPM_DIR / "node_modules" / "uplot" / "dist"
OWN = ("gspnav-linear.js", "gspnav-explorer.js", "gspnav-explorer.css")
VENDORED = ("uPlot.iife.min.js", "uPlot.min.css")


def _uplot():
    if not all((UPLOT / f).exists() for f in VENDORED):
        try:
            subprocess.run(["npm", "ci", "--no-audit", "--no-fund"], cwd=NPM_DIR, check=True)
        except (OSError, subprocess.CalledProcessError) as exc:
            raise RuntimeError(f"gspnav_linear: the explorer page needs uPlot from npm ({UPLOT} is missing and "
                               f"'npm ci' in {NPM_DIR} failed: {exc}); install Node.js and run it there") from exc
    return UPLOT


def _write(app, exception):
    if exception is not None or app.builder.format != "html":
        return
    from gspnav import linear_export

    out = Path(app.outdir) / "_static" / "gspnav"
    out.mkdir(parents=True, exist_ok=True)
    for name in OWN:
        shutil.copy2(SOURCES / name, out / name)
    src = _uplot()
    for name in VENDORED:
        shutil.copy2(src / name, out / name)
    info = linear_export.write_script(out / "gspnav-linear-data.js")
    print(f"gspnav_linear: wrote {out / 'gspnav-linear-data.js'} ({info['bytes'] / 1e6:.2f} MB)")


def setup(app):
    app.connect("build-finished", _write)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
