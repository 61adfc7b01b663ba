"""Check that the built book renders offline in headless Chromium (``make render-check``).

Runs ``tools/browser/render-check.mjs`` (playwright-core driving Debian's /usr/bin/chromium,
no browser download) on the pages listed in :data:`PAGES` — display and numbered math, an
equation referenced from another page, a citation, figures — with every host other than
127.0.0.1 unresolvable.  Fails unless MathJax typesets every equation, every image loads and
no request leaves the machine.  Screenshots go to ``_build/render-check/``.

Without Chromium or Node.js the check is skipped with a message, unless ``CI`` is set (then
it fails: ``.ci/run`` installs both).
"""

import sys

from browser_env import BROWSER_DIR, ROOT, find_node, run_once_more_if_chromium_failed

HTML = ROOT / "_build" / "html"

#: Pages that must exist: together they exercise everything the book needs offline
#: (citation and an equation referenced from another page; display and numbered math; figures
#: and math in notebook cells).  Every other page of the build is checked as well.
PAGES = [
    "book/intro.html",
    "book/notation.html",
    "notebooks/reference_flight.html",
]


def main():
    node = find_node("render check")
    if node is None:
        return 0
    missing = [p for p in ["index.html"] + PAGES if not (HTML / p).exists()]
    if missing:
        print(f"render check: pages missing from the build: {missing}", flush=True)
        return 1
    others = sorted(str(p.relative_to(HTML)) for d in ("book", "notebooks") for p in (HTML / d).glob("*.html"))
    pages = PAGES + [p for p in others if p not in PAGES]
    return run_once_more_if_chromium_failed(
        [node, "render-check.mjs", str(HTML), str(ROOT / "_build" / "render-check"), *pages],
        "render check", cwd=BROWSER_DIR).returncode


if __name__ == "__main__":
    sys.exit(main())
