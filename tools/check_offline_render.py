"""Check that the built book renders offline, and reads cleanly, in headless Chromium (``make render-check``).

Two checks of the browser harness (``tools/browser_env.py``; step ``render`` of
``tools/browser_checks.py``): ``tools/browser/render-check.mjs`` opens every page of the build in
headless Chromium, 1400 px wide, with every host other than 127.0.0.1 unresolvable, two pages at
a time in tabs that share one browser cache, the self-test's copies beside them.

A page **fails** outright unless MathJax typesets every equation, every image loads and no
request leaves the machine.

Besides, the faults a reader sees are counted page by page (see ``render-check.mjs``):
``wide_math`` (display equation wider than its column), ``wide_output`` (text output wider than
its column), ``page_overflow`` (the page scrolls sideways), ``pipe_paragraph`` (a ``|`` table
left as a paragraph), ``doubled_number`` ("4.1. 1. …"), and on chapter pages
(``notebooks/*``) ``uncaptioned_image`` (an image outside a numbered, captioned figure) and
``harness_word`` (nbval, self-test, make test, byte for byte, assert), ``wide_code`` (a code
cell that scrolls sideways: a source line wider than the cell's box), and ``small_font`` (a
figure whose smallest text is shown under 9 px, a slider's frames under 12 px or narrower than
760 px: the size the
figure registry records for the figure, ``data/figures/text_sizes.json``
(:mod:`gspnav.display.figures.legibility`), at its dpi and at the scale the page shows its image;
on a chapter page, a figure with no record fails too).  The counts of the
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
import re
import shutil
import sys

from browser_env import HTML, ROOT, Check, CheckFailed, linked_tree, run_checks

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
         "uncaptioned_image", "harness_word", "wide_code", "small_font")

#: The figure registry's record of each figure's smallest text (gspnav.display.figures.legibility).
TEXT_SIZES = ROOT / "data" / "figures" / "text_sizes.json"
#: The figure the self-test plants: recorded at 7 pt and 100 dpi (9.7 px in its PNG), shown at a
#: fifth of its width.
SMALL_FONT_LABEL, SMALL_FONT_SHOWN_PX = "self-test-small-font", 160


def text_sizes(path=TEXT_SIZES):
    """``{"min_text_px": {kind: px}, "figures": {label: record}}`` of the committed record."""
    doc = json.loads(path.read_text(encoding="utf-8"))
    return {"min_text_px": doc["min_text_px"], "min_frame_width_px": doc["min_frame_width_px"],
            "figures": doc["figures"]}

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
        "small_font": (f'<figure class="align-default" id="{SMALL_FONT_LABEL}"><img alt="a figure shown too small '
                       f'to read" src="{image_src}" style="width: {SMALL_FONT_SHOWN_PX}px">'
                       '<figcaption><p><span class="caption-number">Fig. 99 </span>'
                       '<span class="caption-text">A figure shown at a fifth of its width.</span></p>'
                       '</figcaption></figure>'),
        "wide_code": ('<div class="cell docutils container"><div class="cell_input docutils container">'
                      '<div class="highlight-ipython3 notranslate"><div class="highlight"><pre><span></span>'
                      "x = [" + ", ".join(str(i) for i in range(80)) + "]</pre></div></div></div></div>"),
    }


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


def all_pages():
    """The pages the check loads: :data:`PAGES`, then every other page of the book and its chapters."""
    others = sorted(str(p.relative_to(HTML)) for d in ("book", "notebooks") for p in (HTML / d).rglob("*.html"))
    return PAGES + [p for p in others if p not in PAGES]


def render_check(write=False, screenshots="faults", axe=None):
    """The check of every page against the baseline (or, with ``write``, recording the baseline).

    ``screenshots``: of every page (``"all"``) or of those with a problem or a fault (``"faults"``).
    ``axe``: axe-core's rule tags; each loaded page is then audited as well, its entry of the
    report carrying its ``violations`` for :func:`check_accessibility.axe_check` (``with_render``).
    """
    def prepare(session):
        missing = [p for p in ["index.html"] + PAGES if not (HTML / p).exists()]
        if missing:
            raise CheckFailed(f"pages missing from the build: {missing}")
        OUT.mkdir(parents=True, exist_ok=True)
        for old in OUT.glob("*.png"):          # no screenshot of an earlier run is taken for this one's
            old.unlink()
        return [dict(label="render", check="render",
                     args=dict(root=str(HTML), pages=all_pages(), out=str(OUT), screenshots=screenshots,
                                axe=list(axe) if axe else None, fonts=text_sizes()))]

    def judge(results):
        res = results["render"]
        report = res.get("report") or {}
        if not report:
            return False, f"no report from render-check.mjs ({res.get('message')})"
        (OUT / "render-check.json").write_text(json.dumps(report, indent=1) + "\n")
        totals, images, captioned = summary(report)
        shown = sorted((px, label, page) for page, r in report.items() for label, px in r.get("fonts", []))
        least = f"{shown[0][0]:.1f} px ({shown[0][1]}, {shown[0][2]})" if shown else "none"
        print("render check: faults " + ", ".join(f"{k} {totals[k]}" for k in KINDS)
              + f"; chapter images in captioned figures {captioned}/{images}; figures' text measured "
              f"{len(shown)}, the smallest shown {least}", flush=True)
        hard = [p for p, r in report.items() if r["problems"]]
        if write:
            write_baseline(report)
            return res["code"] == 0, (f"baseline written to {BASELINE.relative_to(ROOT)}"
                                      f"{'; hard failures: ' + ', '.join(hard) if hard else ''}")
        over, under = compare(report, load_baseline())
        for page, kind, n, c in over:
            ex = "; ".join(report[page]["examples"].get(kind, [])[:2])
            print(f"render check: FAIL {page}: {kind} {n} > ceiling {c} (e.g. {ex})", flush=True)
        for page, kind, n, c in under:
            print(f"render check: {page}: {kind} {n} < ceiling {c} — lower the baseline "
                  "(python tools/check_offline_render.py --write-baseline)", flush=True)
        return (not hard and not over), (f"{len(report)} pages, {len(hard)} with hard failures"
                                         f"{' (' + ', '.join(hard) + ')' if hard else ''}, "
                                         f"{len(over)} count(s) above the baseline, {len(under)} below it")

    return Check("render check", prepare, judge)


def _self_test_pages():
    """``{"clean" or "faults": page}`` of the self-test's two copies."""
    return {"clean": "notebooks/self-test-clean.html", "faults": "notebooks/self-test-faults.html"}


def render_self_test():
    """Each fault kind, put once into a copy of a built chapter page, must make the check fail.

    One copy holds one fault of every kind (each its own element after the page's title, so that
    each detector has exactly its own fault to find: one page loaded, not one per kind), the other
    is the page as built.  They live in a temporary tree that links everything else of the build;
    the clean copy's counts are the ceilings, so the check must fail the faulty copy for every kind,
    each counted by its own detector.
    """
    pages = _self_test_pages()

    def prepare(session):
        src = HTML / SELF_TEST_PAGE
        if not src.exists():
            raise CheckFailed(f"{SELF_TEST_PAGE} missing from the build")
        text = src.read_text()
        img = re.search(r'<figure[^>]*>\s*<img[^>]+src="([^"]+)"', text)
        snippets = _fault_snippets(img.group(1) if img else "../_static/images/logo_binder.svg")
        article = text.find("<article")
        anchor = re.compile(r"</h1>").search(text, article) if article >= 0 else None
        if anchor is None:
            raise CheckFailed(f"no <article> with an <h1> in {SELF_TEST_PAGE}")
        root = linked_tree(session.tmp("render-self-test-"))
        shutil.copyfile(src, root / pages["clean"])
        planted = "".join(snippets[kind] for kind in KINDS)
        (root / pages["faults"]).write_text(text[:anchor.end()] + planted + text[anchor.end():])
        fonts = text_sizes()
        fonts["figures"][SMALL_FONT_LABEL] = {"entry": "self-test", "kind": "figure", "smallest_pt": 7.0,
                                              "dpi": 100.0, "width_px": 800}
        return [dict(label="render-self-test", check="render",
                     args=dict(root=str(root), pages=list(pages.values()), out=str(OUT), screenshots="none",
                               fonts=fonts))]

    def judge(results):
        res = results["render-self-test"]
        report = res.get("report") or {}
        (OUT / "self-test.json").write_text(json.dumps(report, indent=1) + "\n")
        if res["code"] not in (0, 1) or len(report) != len(pages):
            return False, f"the check did not run on both copies (code {res['code']}: {res.get('message')})"
        clean, faulty = report[pages["clean"]]["counts"], report[pages["faults"]]["counts"]
        missed = []
        for kind in KINDS:
            found = faulty[kind] > clean[kind]
            print(f"render self-test: {'ok  ' if found else 'FAIL'} {kind} put in → {kind} "
                  f"{clean[kind]} → {faulty[kind]}, the check {'fails' if found else 'does not fail'}", flush=True)
            if not found:
                missed.append(kind)
        over, _ = compare({pages["faults"]: report[pages["faults"]]}, {pages["faults"]: clean})
        if missed or {k for _, k, _, _ in over} != set(KINDS):
            return False, f"undetected: {', '.join(missed) or 'the comparison with the ceilings'}"
        return True, (f"each of the {len(KINDS)} fault kinds, put into a copy of {SELF_TEST_PAGE}, "
                      "fails the check")

    return Check("render self-test", prepare, judge)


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
    check = (render_self_test() if args.self_test
             else render_check(args.write_baseline, "all" if args.screenshots else "faults"))
    return 0 if all(ok for _, ok in run_checks([check], "render")) else 1


if __name__ == "__main__":
    sys.exit(main())
