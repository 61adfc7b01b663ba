"""Check that the built book renders offline in headless Chromium (``make render-check``).

Runs ``tools/browser/render-check.mjs`` (playwright-core driving Debian's /usr/bin/chromium,
no browser download) on the pages listed in :data:`PAGES` — display and numbered math, an
equation referenced from another page, a citation, figures — with every host other than
127.0.0.1 unresolvable.  Fails unless MathJax typesets every equation, every image loads and
no request leaves the machine.  Screenshots go to ``_build/render-check/``.

Without Chromium or Node.js the check is skipped with a message, unless ``CI`` is set (then
it fails: ``.ci/run`` installs both).
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
HTML = ROOT / "_build" / "html"
BROWSER_DIR = ROOT / "tools" / "browser"

#: Pages that together exercise everything the book needs offline.
PAGES = [
    "book/intro.html",          # citation, equation referenced from another page
    "book/notation.html",       # display math, numbered equations
    "notebooks/reference_flight.html",  # figures from a notebook, math in Markdown cells
]


def main():
    chromium = os.environ.get("CHROMIUM", "/usr/bin/chromium")
    node = shutil.which("node")
    if not (Path(chromium).exists() and node):
        msg = f"render check: needs {chromium} and node (apt-get install chromium nodejs)"
        if os.environ.get("CI"):
            print(msg + " — failing under CI", flush=True)
            return 1
        print(msg + " — skipped", flush=True)
        return 0
    if not (BROWSER_DIR / "node_modules" / "playwright-core").exists():
        subprocess.run(["npm", "ci", "--no-audit", "--no-fund"], cwd=BROWSER_DIR, check=True)
    pages = [p for p in PAGES if (HTML / p).exists()]
    missing = sorted(set(PAGES) - set(pages))
    if missing:
        print(f"render check: pages missing from the build: {missing}", flush=True)
        return 1
    return subprocess.run([node, "render-check.mjs", str(HTML), str(ROOT / "_build" / "render-check"), *pages],
                          cwd=BROWSER_DIR).returncode


if __name__ == "__main__":
    sys.exit(main())
