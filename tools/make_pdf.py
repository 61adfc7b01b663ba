"""The book's printable edition, built, printed and checked (``make pdf``).

1. ``build``: jupyter-book's single-page HTML build (``--builder singlehtml``) under
   ``<build>/_build/singlehtml``; after an HTML build under the same ``<build>`` it reuses that
   build's environment and doctrees (nothing is read again, only written);
2. ``print``: Debian's Chromium prints it through playwright-core (``tools/browser/print-pdf.mjs``,
   offline) into ``<build>/_build/pdf/gspnav-workbook.pdf``;
3. ``check``: ``tools/check_pdf.py`` finds every chapter of ``_toc.yml`` in it, in order, each
   title in the outline and on the page it points to, each chapter with a page of its own.

``make test`` runs it as its check ``pdf`` (``tools/browser_checks.py``), beside the other
browser checks, after the strict HTML build.  Usage: ``python tools/make_pdf.py [--build DIR]``
(default: the repository, as ``make book``).  Prints the command of each of the first two stages
and the check's lines, then one line: the PDF, its pages and chapters found, the seconds of each
stage; exits 1 naming the stage that failed.
"""

import argparse
import subprocess
import sys
import time
from pathlib import Path

import browser_env
import check_pdf

ROOT = Path(__file__).resolve().parents[1]
#: The file of the printed book under ``<build>/_build``.
PDF_NAME = Path("pdf") / "gspnav-workbook.pdf"


def commands(build, node):
    """The commands of the stages ``build`` and ``print`` for the build folder ``build``:
    ``[(name, command)]``."""
    build = Path(build).resolve()
    jupyter_book = Path(sys.executable).with_name("jupyter-book")
    return [
        ("build", [str(jupyter_book), "build", str(ROOT), "--builder", "singlehtml",
                   "--path-output", str(build)]),
        ("print", [node, str(ROOT / "tools" / "browser" / "print-pdf.mjs"),
                   str(build / "_build" / "singlehtml"), str(build / "_build" / PDF_NAME)]),
    ]


def main(argv=None):
    """The command line: build, print, check; 0 when the PDF has every chapter."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--build", default=str(ROOT),
                        help="the folder whose _build/ gets singlehtml/ and pdf/ (default: the repository)")
    args = parser.parse_args(argv)
    node = browser_env.find_node("make pdf")
    if node is None:
        print("make pdf: no PDF: Chromium prints it, through Node.js")
        return 1
    took = []
    for name, cmd in commands(args.build, node):
        print("+", " ".join(cmd), flush=True)
        t0 = time.monotonic()
        rc = subprocess.run(cmd, cwd=ROOT).returncode
        took.append(f"{name} {time.monotonic() - t0:.1f} s")
        if rc != 0:
            print(f"make pdf: the stage {name!r} failed (exit {rc}; {', '.join(took)})", flush=True)
            return 1
    t0 = time.monotonic()
    rc, summary = check_pdf.report(Path(args.build).resolve() / "_build" / PDF_NAME)
    took.append(f"check {time.monotonic() - t0:.1f} s")
    print(f"make pdf: {summary.removeprefix('check_pdf: ')} ({', '.join(took)})", flush=True)
    return rc


if __name__ == "__main__":
    sys.exit(main())
