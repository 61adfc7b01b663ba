"""Accessibility audit of the built book: axe-core over every page, WCAG 2.0/2.1 A and AA (step ``render``).

Two checks of the browser harness (``tools/browser_env.py``; step ``render`` of
``tools/browser_checks.py``): ``tools/browser/axe-check.mjs`` opens every page of the build in
headless Chromium (1400 px, offline, MathJax typeset) and runs axe-core 4.14.1
(``tools/browser/package-lock.json``) with the rules tagged ``wcag2a``, ``wcag2aa``, ``wcag21a``
and ``wcag21aa``.

``axe audit``
    fails when any page has a violation of impact ``critical`` or ``serious``; prints the table of
    violations by rule (rule, impact, failing elements, pages) and writes the report to
    ``_build/axe/axe.json``.  Minor and moderate violations are listed, not failed.  In ``make
    test`` the pages the render check loads are audited in that same load
    (``render_check(axe=TAGS)``, ``axe_check(with_render="render")``); only Sphinx's index pages
    are loaded for the audit alone.
``axe self-test``
    one violation of each kind the book had (:data:`PLANTED`: the kinds of the audit's first
    table, and an image without alternative text) is planted into a copy of a built page, each as
    its own element; the audit must report every one of those rules, as critical or serious, on
    that copy, and none on the page as built.

``keyboard walk`` (step ``explorer``)
    :func:`keyboard_check`: the explorer and a page of kernel-free sliders, keyboard only.

The book's own repairs are ``_static/gspnav-a11y.js`` and ``_static/gspnav-a11y.css`` (the
theme's buttons, the bibliography's roles, focusable scrollable blocks, the link colour).

Usage::

    python tools/check_accessibility.py                 # audit every page of _build/html
    python tools/check_accessibility.py --html DIR      # of another build (DIR/_build/html or DIR)
    python tools/check_accessibility.py --self-test     # each planted violation must fail the audit
    python tools/check_accessibility.py --keyboard      # the keyboard-only walk (step explorer)
"""

import argparse
import json
import sys
from collections import Counter, defaultdict
from pathlib import Path

import check_offline_render
from browser_env import HTML, ROOT, Check, CheckFailed, linked_tree, run_checks

OUT = ROOT / "_build" / "axe"
#: axe-core's tags of the rules audited.
TAGS = ("wcag2a", "wcag2aa", "wcag21a", "wcag21aa")
#: Impacts that fail the audit.
FAILING = ("critical", "serious")
#: The pages of the build besides the book's pages and chapters (the index pages of Sphinx).
EXTRA_PAGES = ("genindex.html", "search.html", "py-modindex.html")
#: The page the self-test copies (small, with the theme's every control).
SELF_TEST_PAGE = "book/intro.html"

#: One planted violation per kind: rule id -> HTML put after the page's first heading.  Each is
#: outside what ``_static/gspnav-a11y.js`` repairs, so the repairs cannot hide it.
PLANTED = {
    # a button whose visible text is not in its accessible name (the theme's three buttons were)
    "label-content-name-mismatch": '<button type="button" aria-label="Close">Open the figure</button>',
    # a scrolling box with nothing focusable in it (scrolling outputs and code blocks were)
    "scrollable-region-focusable": ('<div style="overflow-x: auto; width: 200px"><p style="white-space: nowrap">'
                                    + "a line of text much wider than the box around it " * 4 + "</p></div>"),
    # text under 4.5:1 on its background (the links on tinted backgrounds were)
    "color-contrast": '<p style="color: #9a9a9a; background: #ffffff">Pale grey text on white.</p>',
    # a list role owning no list item (the bibliography was)
    "aria-required-children": '<div role="listbox"><div>an option that is not an option</div></div>',
    # an image without alternative text (every figure must have one)
    "image-alt": '<img src="../_images/{image}">',
}


def pages_of(html):
    """The pages of the build at ``html`` audited: every book page and chapter, and Sphinx's index pages."""
    own = sorted(str(p.relative_to(html)) for d in ("book", "notebooks") for p in (html / d).rglob("*.html"))
    return own + [p for p in EXTRA_PAGES if (html / p).exists()]


def by_rule(report):
    """``{(rule, impact): (elements, pages)}`` over every page of ``report``."""
    nodes, pages = Counter(), Counter()
    for entry in report.values():
        for v in entry["violations"]:
            nodes[v["id"], v["impact"]] += v["nodes"]
            pages[v["id"], v["impact"]] += 1
    return {k: (nodes[k], pages[k]) for k in sorted(nodes, key=lambda k: (-nodes[k], k))}


def table(report):
    """The violations by rule as a Markdown table (the issue's before/after table)."""
    rows = [f"| {rule} | {impact} | {n} | {p} |" for (rule, impact), (n, p) in by_rule(report).items()]
    totals = Counter()
    for (_, impact), (n, _) in by_rule(report).items():
        totals[impact] += n
    head = ["| rule | impact | elements | pages |", "|---|---|---:|---:|"]
    foot = [f"| total | {', '.join(f'{i} {totals[i]}' for i in ('critical', 'serious', 'moderate', 'minor'))} "
            f"| {sum(totals.values())} | {len(report)} |"]
    return "\n".join(head + rows + foot)


def failures(report):
    """``{page: [rule, ...]}`` of the violations that fail (impact in :data:`FAILING`)."""
    out = defaultdict(list)
    for page, entry in report.items():
        for v in entry["violations"]:
            if v["impact"] in FAILING:
                out[page].append(v["id"])
    return dict(out)


def axe_check(html=HTML, with_render=None):
    """The audit of every page of the build at ``html``: 0 critical and 0 serious violations.

    ``with_render``: the label of a render-check job (:func:`check_offline_render.render_check`
    with ``axe=TAGS``, on the same build) whose pages carry their audit: that one load of a page
    serves both checks, and the audit's own job loads only the pages the render check does not
    (Sphinx's index pages).  Either way every page of :func:`pages_of` must have been audited.
    """
    def own_pages():
        covered = set(check_offline_render.all_pages()) if with_render else set()
        return [p for p in pages_of(html) if p not in covered]

    def prepare(session):
        if not (html / SELF_TEST_PAGE).exists():
            raise CheckFailed(f"{html} has no {SELF_TEST_PAGE}: build the book first")
        return [dict(label="axe", check="axe", args=dict(root=str(html), pages=own_pages(), tags=list(TAGS)))]

    def judge(results):
        res = results["axe"]
        report = dict(res.get("report") or {})
        if with_render:
            rendered = results[with_render].get("report") or {}
            report.update({p: {"violations": e["violations"]} for p, e in rendered.items() if "violations" in e})
        missing = [p for p in pages_of(html) if p not in report]
        if res["code"] != 0 or not report or missing:
            return False, (f"the audit did not run on every page ({res.get('message')}"
                           f"{'; not audited: ' + ', '.join(missing) if missing else ''})")
        report = {p: report[p] for p in pages_of(html)}
        OUT.mkdir(parents=True, exist_ok=True)
        (OUT / "axe.json").write_text(json.dumps(report, indent=1) + "\n")
        print("axe audit: violations by rule (WCAG 2.0/2.1 A and AA)\n" + table(report), flush=True)
        bad = failures(report)
        for page, rules in sorted(bad.items()):
            where = [f"{v['id']}: {'; '.join(v['targets'][:2])}" for v in report[page]["violations"]
                     if v["id"] in rules]
            print(f"axe audit: FAIL {page}: {' | '.join(where)}", flush=True)
        return not bad, (f"{len(report)} pages, {sum(map(len, bad.values()))} critical or serious violation(s) "
                         f"on {len(bad)} page(s)")

    return Check("axe audit", prepare, judge)


def _planted_pages():
    """``{"clean" or "planted": page}`` of the self-test's two copies."""
    return {"clean": "book/self-test-axe-clean.html", "planted": "book/self-test-axe-planted.html"}


def axe_self_test(html=HTML):
    """Every violation of :data:`PLANTED`, put into a copy of a built page (each its own element after
    the title: one page audited, not one per rule), must fail the audit; the page as built must not."""
    pages = _planted_pages()

    def prepare(session):
        src = html / SELF_TEST_PAGE
        if not src.exists():
            raise CheckFailed(f"{SELF_TEST_PAGE} missing from {html}")
        text = src.read_text(encoding="utf-8")
        article = text.find("<article")
        anchor = text.find("</h1>", article) if article >= 0 else -1
        if anchor < 0:
            raise CheckFailed(f"no <article> with an <h1> in {SELF_TEST_PAGE}")
        anchor += len("</h1>")
        root = linked_tree(session.tmp("axe-self-test-"), html=html, folder="book")
        (root / pages["clean"]).write_text(text, encoding="utf-8")
        image = min(p.name for p in (html / "_images").glob("*.png"))
        planted = "".join(snippet.replace("{image}", image) for snippet in PLANTED.values())
        (root / pages["planted"]).write_text(text[:anchor] + planted + text[anchor:], encoding="utf-8")
        return [dict(label="axe-self-test", check="axe",
                     args=dict(root=str(root), pages=list(pages.values()), tags=list(TAGS)))]

    def judge(results):
        res = results["axe-self-test"]
        report = res.get("report") or {}
        if res["code"] != 0 or len(report) != len(pages):
            return False, f"the audit did not run on both copies ({res.get('message')})"
        bad = failures(report)
        found = bad.get(pages["planted"], [])
        missed = []
        for rule in PLANTED:
            print(f"axe self-test: {'ok  ' if rule in found else 'FAIL'} {rule} planted → the audit "
                  f"{'fails for it' if rule in found else 'does not see it'}", flush=True)
            if rule not in found:
                missed.append(rule)
        if pages["clean"] in bad:
            return False, f"the clean copy fails: {', '.join(bad[pages['clean']])}"
        return not missed, (f"undetected: {', '.join(missed)}" if missed else
                            f"each of the {len(PLANTED)} planted violations fails the audit; the clean copy passes")

    return Check("axe self-test", prepare, judge)


#: The pages of the keyboard walk: the explorer, and a chapter with kernel-free sliders.
KEYBOARD_PAGES = {"explorer": "book/explorer.html", "sliders": "notebooks/dashboard.html"}


def keyboard_check(html=HTML):
    """A keyboard-only walk (``tools/browser/keyboard-check.mjs``): on the explorer page and on a page
    of kernel-free sliders, Tab to the correction-time slider (a visible focus), ArrowRight, then the
    announced value names the new time in seconds, the end-of-flight table changed and the polite live
    region announces its numbers."""
    def prepare(session):
        missing = [p for p in KEYBOARD_PAGES.values() if not (html / p).exists()]
        if missing:
            raise CheckFailed(f"pages missing from {html}: {missing}")
        return [dict(label="keyboard", check="keyboard", args=dict(root=str(html), **KEYBOARD_PAGES))]

    def judge(results):
        res = results["keyboard"]
        walks = res.get("walks") or {}
        for name, w in walks.items():
            print(f"keyboard walk: {name}: {w.get('tabs')} Tab presses; {w.get('before')!r} → {w.get('after')!r}; "
                  f"announced {w.get('live', '')[:100]!r}", flush=True)
        return res["code"] == 0, res.get("message", "")

    return Check("keyboard walk", prepare, judge)


def _html_dir(arg):
    path = Path(arg).resolve()
    return path / "_build" / "html" if (path / "_build" / "html").is_dir() else path


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--html", type=_html_dir, default=HTML, help="the built book (default: _build/html)")
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--self-test", action="store_true", help="plant one violation of each kind; each must fail")
    g.add_argument("--keyboard", action="store_true", help="the keyboard-only walk of the interactive pages")
    args = ap.parse_args(argv)
    check = (axe_self_test(args.html) if args.self_test else keyboard_check(args.html) if args.keyboard
             else axe_check(args.html))
    return 0 if all(ok for _, ok in run_checks([check], "axe")) else 1


if __name__ == "__main__":
    sys.exit(main())
