"""Check that the built book renders offline, and reads cleanly, in headless Chromium (``make render-check``).

Runs ``tools/browser/render-check.mjs`` (playwright-core driving Debian's /usr/bin/chromium,
no browser download) on every page of the build, 1400 px wide, with every host other than
127.0.0.1 unresolvable.

A page **fails** outright unless MathJax typesets every equation, every image loads and no
request leaves the machine.

Besides, the faults a reader sees are counted page by page (see ``render-check.mjs``):
``wide_math`` (display equation wider than its column), ``wide_output`` (text output wider than
its column), ``page_overflow`` (the page scrolls sideways), ``pipe_paragraph`` (a ``|`` table
left as a paragraph), ``doubled_number`` ("4.1. 1. …"), and on chapter pages
(``notebooks/*``) ``uncaptioned_image`` (an image outside a numbered, captioned figure) and
``harness_word`` (nbval, self-test, make test, byte for byte, assert).  The counts of the
chapters as they were when the check was introduced are ceilings in
:data:`BASELINE` (``tools/render_baseline.json``): a page fails when a count exceeds its ceiling
(a missing entry is a ceiling of 0), and the check says which counts dropped below theirs so
the baseline can be lowered.

Usage::

    python tools/check_offline_render.py                  # check every page against the baseline
    python tools/check_offline_render.py --write-baseline # record today's counts as the ceilings
    python tools/check_offline_render.py --self-test      # each fault, put into a copy of a page, must fail
    python tools/check_offline_render.py --screenshots    # and photograph every page

The counts of the last run are written to ``_build/render-check/render-check.json`` and
summarized in one line; screenshots of the pages with a problem or a fault (of every page with
``--screenshots``) go to ``_build/render-check/``.

Without Chromium or Node.js the check is skipped with a message, unless ``CI`` is set (then
it fails: ``.ci/run`` installs both).
"""

import argparse
import json
import os
import re
import shutil
import sys
import tempfile
from pathlib import Path

from browser_env import BROWSER_DIR, ROOT, find_node, run_once_more_if_chromium_failed

HTML = ROOT / "_build" / "html"
OUT = ROOT / "_build" / "render-check"
BASELINE = ROOT / "tools" / "render_baseline.json"

#: Pages that must exist: together they exercise everything the book needs offline
#: (citation and an equation referenced from another page; display and numbered math; figures
#: and math in notebook cells).  Every other page of the build is checked as well.
PAGES = [
    "book/intro.html",
    "book/notation.html",
    "notebooks/reference_flight.html",
]

#: The fault kinds render-check.mjs counts, in the order they are reported.
KINDS = ("wide_math", "wide_output", "page_overflow", "pipe_paragraph", "doubled_number",
         "uncaptioned_image", "harness_word")

#: The page the self-test copies and breaks (a chapter: every kind applies to it).
SELF_TEST_PAGE = "notebooks/reference_flight.html"


def _fault_snippets(image_src):
    """One HTML snippet per fault kind, each a single instance of that fault."""
    long_sum = " + ".join(f"a_{{{i}}} x^{{{i}}}" for i in range(160))
    return {
        "wide_math": f'<div class="math notranslate nohighlight">\\[ y = {long_sum} \\]</div>',
        "wide_output": ('<div class="cell_output docutils container"><div class="output stream '
                        'highlight-myst-ansi notranslate"><div class="highlight"><pre><span></span>'
                        + " ".join(f"{i:8d}" for i in range(60)) + "</pre></div></div></div>"),
        # wider than the window, not inside any scrolling box: the page itself overflows
        "page_overflow": '<div style="width: 3000px; height: 4px;"></div>',
        "pipe_paragraph": "<p>| parameter | value |</p>",
        "doubled_number": ('<section id="self-test-doubled"><h2><span class="section-number">9.9. </span>'
                           '1. A heading numbered twice<a class="headerlink" href="#self-test-doubled">#</a>'
                           "</h2></section>"),
        "uncaptioned_image": f'<p><img alt="a plot without a caption" src="{image_src}"></p>',
        "harness_word": "<p>This page is tested by nbval.</p>",
    }


def run_check(node, html_root, pages, json_path, screenshots="all"):
    """Run render-check.mjs on ``pages``; returns (exit code, report dict).

    ``screenshots``: ``"all"`` pages, only those with a problem or a fault (``"faults"``), or ``"none"``.
    """
    cmd = [node, "render-check.mjs", "--json", str(json_path)]
    if screenshots == "none":
        cmd.append("--no-screenshots")
    elif screenshots == "faults":
        cmd.append("--screenshots-of-faults")
    cmd += [str(html_root), str(OUT), *pages]
    if json_path.exists():
        json_path.unlink()
    rc = run_once_more_if_chromium_failed(cmd, "render check", cwd=BROWSER_DIR).returncode
    report = json.loads(json_path.read_text()) if json_path.exists() else {}
    return rc, report


def load_baseline(path=BASELINE):
    """``{page: {kind: ceiling}}`` from the baseline file (empty when there is none)."""
    if not path.exists():
        return {}
    return {p: dict(c) for p, c in json.loads(path.read_text())["ceilings"].items()}


def compare(report, baseline):
    """The counts above their ceilings and those below them.

    Returns
    -------
    over : list of (page, kind, count, ceiling)
        Faults that fail the check.
    under : list of (page, kind, count, ceiling)
        Counts that dropped: the baseline can be lowered.
    """
    over, under = [], []
    for page, res in sorted(report.items()):
        ceil = baseline.get(page, {})
        for kind in KINDS:
            n, c = res["counts"].get(kind, 0), ceil.get(kind, 0)
            if n > c:
                over.append((page, kind, n, c))
            elif n < c:
                under.append((page, kind, n, c))
    return over, under


def summary(report):
    """Totals per kind over all pages, and the figure/caption numbers of the chapter pages."""
    totals = {k: sum(r["counts"].get(k, 0) for r in report.values()) for k in KINDS}
    images = sum(r.get("images", 0) for r in report.values())
    captioned = sum(r.get("captioned", 0) for r in report.values())
    return totals, images, captioned


def write_baseline(report, path=BASELINE):
    ceilings = {p: {k: r["counts"][k] for k in KINDS if r["counts"].get(k, 0)}
                for p, r in sorted(report.items())}
    ceilings = {p: c for p, c in ceilings.items() if c}
    doc = {
        "comment": ("Ceilings of the rendering faults per page that tools/check_offline_render.py "
                    "tolerates: the counts of the build when the check was introduced. A count above "
                    "its ceiling fails the check; lower a ceiling (python tools/check_offline_render.py "
                    "--write-baseline) when a chapter is fixed. A page or kind not listed has ceiling 0."),
        "ceilings": ceilings,
    }
    path.write_text(json.dumps(doc, indent=1, ensure_ascii=False, sort_keys=False) + "\n")


def _all_pages():
    others = sorted(str(p.relative_to(HTML)) for d in ("book", "notebooks") for p in (HTML / d).glob("*.html"))
    return PAGES + [p for p in others if p not in PAGES]


def main_check(node, write, screenshots="faults"):
    missing = [p for p in ["index.html"] + PAGES if not (HTML / p).exists()]
    if missing:
        print(f"render check: pages missing from the build: {missing}", flush=True)
        return 1
    OUT.mkdir(parents=True, exist_ok=True)
    for old in OUT.glob("*.png"):          # no screenshot of an earlier run is taken for this one's
        old.unlink()
    rc, report = run_check(node, HTML, _all_pages(), OUT / "render-check.json", screenshots=screenshots)
    if not report:
        print("render check: no report from render-check.mjs", flush=True)
        return 1
    totals, images, captioned = summary(report)
    print("render check: faults " + ", ".join(f"{k} {totals[k]}" for k in KINDS)
          + f"; chapter images in captioned figures {captioned}/{images}", flush=True)
    if write:
        write_baseline(report)
        print(f"render check: baseline written to {BASELINE.relative_to(ROOT)}", flush=True)
        return rc
    over, under = compare(report, load_baseline())
    for page, kind, n, c in over:
        ex = "; ".join(report[page]["examples"].get(kind, [])[:2])
        print(f"render check: FAIL {page}: {kind} {n} > ceiling {c} (e.g. {ex})", flush=True)
    for page, kind, n, c in under:
        print(f"render check: {page}: {kind} {n} < ceiling {c} — lower the baseline "
              "(python tools/check_offline_render.py --write-baseline)", flush=True)
    print(f"render check: {len(report)} pages, {'hard failures, ' if rc else ''}"
          f"{len(over)} count(s) above the baseline, {len(under)} below it", flush=True)
    return 1 if (rc or over) else 0


def main_self_test(node):
    """Each fault kind, put once into a copy of a built chapter page, must make the check fail.

    The copies live in a temporary tree that links everything else of the build; the clean
    copy's counts are the ceilings, so a copy fails exactly when its fault is detected.
    """
    src = HTML / SELF_TEST_PAGE
    if not src.exists():
        print(f"render self-test: {SELF_TEST_PAGE} missing from the build", flush=True)
        return 1
    text = src.read_text()
    img = re.search(r'<img[^>]+src="([^"]+)"', text)
    image_src = img.group(1) if img else "../_static/images/logo_binder.svg"
    snippets = _fault_snippets(image_src)
    article = text.find("<article")
    anchor = re.compile(r"</h1>").search(text, article) if article >= 0 else None
    if anchor is None:
        print(f"render self-test: no <article> with an <h1> in {SELF_TEST_PAGE}", flush=True)
        return 1
    with tempfile.TemporaryDirectory(prefix="render-self-test-") as tmp:
        root = Path(tmp)
        for entry in HTML.iterdir():
            if entry.name != "notebooks":
                os.symlink(entry, root / entry.name)
        (root / "notebooks").mkdir()
        for f in (HTML / "notebooks").iterdir():
            os.symlink(f, root / "notebooks" / f.name)
        pages = {"clean": "notebooks/self-test-clean.html"}
        shutil.copyfile(src, root / pages["clean"])
        for kind, snip in snippets.items():
            pages[kind] = f"notebooks/self-test-{kind}.html"
            (root / pages[kind]).write_text(text[:anchor.end()] + snip + text[anchor.end():])
        OUT.mkdir(parents=True, exist_ok=True)
        rc, report = run_check(node, root, list(pages.values()), OUT / "self-test.json", screenshots="none")
    if rc not in (0, 1) or len(report) != len(pages):
        print(f"render self-test: the check did not run on every copy (exit {rc})", flush=True)
        return 1
    clean = report[pages["clean"]]["counts"]
    ceilings = {pages["clean"]: clean}
    ok = True
    for kind in KINDS:
        page = pages[kind]
        over, _ = compare({page: report[page]}, {page: clean})
        kinds = sorted({k for _, k, _, _ in over})
        caught = kind in kinds
        others = [k for k in kinds if k != kind and not (kind == "wide_math" and k == "page_overflow")]
        print(f"render self-test: {'ok  ' if caught else 'FAIL'} {kind} put in → check fails for "
              f"{', '.join(kinds) or 'nothing'}{' (also ' + ', '.join(others) + ')' if others else ''}",
              flush=True)
        ok &= caught
        ceilings[page] = clean
    clean_over, _ = compare({pages["clean"]: report[pages["clean"]]}, ceilings)
    if clean_over:
        print(f"render self-test: FAIL the clean copy differs from itself: {clean_over}", flush=True)
        ok = False
    print(f"render self-test: {'every fault kind is detected' if ok else 'a fault kind went undetected'}",
          flush=True)
    return 0 if ok else 1


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--write-baseline", action="store_true",
                   help="record the counts of this build as the ceilings in tools/render_baseline.json")
    g.add_argument("--self-test", action="store_true",
                   help="put one fault of each kind into a copy of a built page; each must fail the check")
    ap.add_argument("--screenshots", action="store_true",
                    help="photograph every page (default: only the pages with a problem or a fault)")
    args = ap.parse_args(argv)
    node = find_node("render check")
    if node is None:
        return 0
    if args.self_test:
        return main_self_test(node)
    return main_check(node, args.write_baseline, "all" if args.screenshots else "faults")


if __name__ == "__main__":
    sys.exit(main())
