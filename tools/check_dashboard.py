"""End-to-end browser tests of the dashboard (steps ``e2e`` and ``sliders`` of ``make test``).

Four checks of the browser harness (``tools/browser_env.py``): step ``e2e`` of
``tools/browser_checks.py`` runs the live dashboard's two (:func:`dashboard_check`,
:func:`dashboard_self_test`: one Voilà server, one Chromium, every page at once; they need no built
book), step ``sliders`` the kernel-free sliders' two (:func:`sliders_check`,
:func:`sliders_self_test`, on the built book).

``python tools/check_dashboard.py``
    1. One Voilà server (the venv of ``sys.executable``, directory mode on the repository, on a
       free port of 127.0.0.1, template ``gspnav`` of ``tools/jupyter``: its lab template without
       the Font Awesome CDN links; a random token, as ``make dashboard``'s) serves
       ``notebooks/dashboard.ipynb``; ``tools/browser/dashboard-test.mjs`` loads the page at its
       token URL in headless Chromium (every host other than 127.0.0.1 unresolvable), moves the
       correction-time slider and requires that both the figure (its PNG bytes) and the reduction
       table change, and that no request left the machine.  Beside it, in a browser context of its
       own (no login cookie), the same URL without the token and with a wrong one must be refused:
       a redirect to the login form (or 403), no kernel connection, no figure.  Voilà and its
       kernels (its own process group) are stopped by its PID afterwards, also on failure.
    2. If the book is built (``_build/html/notebooks/dashboard.html``),
       ``tools/browser/static-slider-check.mjs`` opens every built chapter with kernel-free slider
       blocks: moving either slider must swap the embedded PNG and the table, with no request off
       the machine.

``python tools/check_dashboard.py --self-test``
    Proves that step 1 fails when the dashboard is broken: serves copies of the dashboard notebook,
    its cells up to the dashboard itself (:func:`_served_copy`: the chapter's later cells, its
    kernel-free frames among them, are not what the check exercises) and one more cell
    (:data:`FAULT_CELLS`) that breaks what every control callback calls after the dashboard has
    been drawn — ``callback``: it raises; ``kernel``: it ends the kernel process — and requires,
    for each, that the dashboard loaded, the slider moved and the check failed because the outputs
    did not change (code 3 of the browser check).  The package itself has no fault switch.  It
    also serves the dashboard with Voilà's stock ``lab`` template (``?template=lab``), whose Font
    Awesome links point to a CDN, and requires the check to fail for the requests that left the
    machine; and it starts a second Voilà without a token and requires the refusal check to fail
    because that server served a page without it.  If the book is built, it also removes the
    correction-time slider's listener from a copy of the static page (in a tree that links the rest
    of the build) and requires the static check to fail because the image did not change.

When Chromium itself fails under a page (a renderer crash), that page's check is run once more and
Chromium's last log lines are printed; any other failure is final.  Without Chromium or Node.js the
check is skipped with a message, unless ``CI`` is set (then it fails: ``.ci/run`` installs both).
Logs and screenshots go to ``_build/dashboard-check/``.
"""

import argparse
import json
import sys

from browser_env import HTML, ROOT, Check, CheckFailed, linked_tree, run_checks

NOTEBOOK = "notebooks/dashboard.ipynb"
STATIC_PAGE = HTML / "notebooks" / "dashboard.html"
OUT = ROOT / "_build" / "dashboard-check"
#: The self-test's faults: a cell appended to a copy of the dashboard notebook.  The dashboard's
#: callbacks call ``gspnav.display.dashboard.refresh`` by name, so replacing it after the first render
#: breaks every later update and nothing else.
FAULT_CELLS = {
    "callback": ("import gspnav.display.dashboard as _d\n"
                 "def _broken(*args, **kwargs):\n"
                 "    raise RuntimeError('dashboard self-test: callback broken on purpose')\n"
                 "_d.refresh = _broken"),
    "kernel": ("import os\nimport gspnav.display.dashboard as _d\n"
               "_d.refresh = lambda *args, **kwargs: os._exit(17)   # the kernel dies on the first update"),
}
SELF_TEST_FAULTS = tuple(FAULT_CELLS)
#: code of dashboard-test.mjs when the page loaded and the slider moved but nothing changed
NO_CHANGE = 3
#: code of its refusal job when a URL without the token was served
SERVED = 5
#: The notebook the self-test's Voilà without a token serves (nothing to compute: it only has to be
#: served).
OPEN_NOTEBOOK = {"cells": [{"cell_type": "code", "execution_count": None, "metadata": {}, "outputs": [],
                            "source": "print('served without a token')"}],
                 "metadata": {"kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"}},
                 "nbformat": 4, "nbformat_minor": 5}
#: How long a broken dashboard is given to change its outputs (a working one updates in a second).
FAULT_CHANGE_MS = 10000
#: The listener the static self-test removes from a copy of the book's dashboard page.
STATIC_HOOK = 'a.addEventListener("input", show);'


def _served_copy(name, fault=None):
    """A copy of the dashboard notebook for the self-test, under :data:`OUT`: its cells up to the
    one that shows the dashboard, then the fault cell of :data:`FAULT_CELLS` (if any); its path
    relative to the repository (the Voilà server's root)."""
    nb = json.loads((ROOT / NOTEBOOK).read_text(encoding="utf-8"))
    shows = [i for i, c in enumerate(nb["cells"])
             if c["cell_type"] == "code" and "dashboard.dashboard(" in "".join(c["source"])]
    if not shows:
        raise CheckFailed(f"no cell of {NOTEBOOK} calls dashboard.dashboard(")
    nb["cells"] = nb["cells"][:shows[0] + 1]
    if fault:
        nb["cells"].append({"cell_type": "code", "execution_count": None, "metadata": {}, "outputs": [],
                            "source": FAULT_CELLS[fault]})
    path = OUT / "served" / f"{name}.ipynb"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(nb), encoding="utf-8")
    return path.relative_to(ROOT).as_posix()


def _open_notebook():
    """:data:`OPEN_NOTEBOOK` written under :data:`OUT`; its path relative to the repository."""
    path = OUT / "served" / "open.ipynb"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(OPEN_NOTEBOOK), encoding="utf-8")
    return path.relative_to(ROOT).as_posix()


def _live_job(session, name, notebook, query="", **args):
    """The job of ``dashboard-test.mjs`` on ``notebook`` (relative to the repository) served by the
    session's Voilà, at its token URL (``query``: more parameters, ``"template=lab"``); its label is
    ``dashboard-<name>``, its screenshots go to ``OUT/<name>``."""
    base, token = session.voila(OUT / "voila.log")
    url = f"{base}/voila/render/{notebook}?token={token}" + (f"&{query}" if query else "")
    return dict(label=f"dashboard-{name}", check="dashboard", args=dict(url=url, out=str(OUT / name), **args))


def _refused_job(session, name, notebook, token=True):
    """The job of ``dashboard-test.mjs`` that requires ``notebook``'s URL without a token and with a
    wrong one to be refused, on the session's Voilà, or (``token=False``, the
    self-test) on a second Voilà started without a token."""
    base, _ = session.voila(OUT / ("voila.log" if token else "voila-no-token.log"), token=token)
    url = f"{base}/voila/render/{notebook}"
    return dict(label=f"dashboard-{name}", check="dashboard",
                args=dict(url=url, out=str(OUT / name), refused=[url, f"{url}?token=not-the-token"]))


def _static_job(label, root, page, out):
    return dict(label=label, check="static-sliders", args=dict(root=str(root), page=page, out=str(out)))


def static_pages():
    """Built book pages that hold kernel-free slider blocks (``.gspnav-static``)."""
    return sorted(p for p in (HTML / "notebooks").glob("*.html")
                  if 'class="gspnav-static' in p.read_text(encoding="utf-8"))


def _static_built():
    """True when the book's dashboard page is built; raises when _toc.yml lists it but it is not."""
    if STATIC_PAGE.exists():
        return True
    toc = (ROOT / "_toc.yml").read_text(encoding="utf-8") if (ROOT / "_toc.yml").exists() else ""
    msg = f"static slider check: {STATIC_PAGE.relative_to(ROOT)} not built"
    if "notebooks/dashboard" in toc:
        raise CheckFailed(msg + " although _toc.yml lists it — build the book first (make book)")
    print(msg + " (not in _toc.yml) — skipped", flush=True)
    return False


def dashboard_check():
    """The live dashboard (step 1): its slider changes the figure and the table; refused without
    its token."""
    def prepare(session):
        return [_live_job(session, "live", NOTEBOOK), _refused_job(session, "no-token", NOTEBOOK)]

    def judge(results):
        live, refused = results["dashboard-live"], results["dashboard-no-token"]
        if live.get("external_requests"):
            print(f"dashboard check: requests off the machine (blocked): {live['external_requests']}", flush=True)
        summary = (f"live: figure and table changed {live['update_s']:.1f} s after the slider moved"
                   if live["code"] == 0 else f"live: FAILED (code {live['code']}, stage {live.get('stage')!r}: "
                                             f"{live['message']})")
        summary += (f"; without its token: refused ({refused['message']})" if refused["code"] == 0 else
                    f"; without its token: NOT refused (code {refused['code']}: {refused['message']})")
        return live["code"] == 0 and refused["code"] == 0, summary

    return Check("dashboard check", prepare, judge)


def _verdict(what, expected, detail):
    print(f"{what}: the check {'failed as required' if expected else 'did NOT fail as required'} {detail}",
          flush=True)
    return expected


def dashboard_self_test():
    """The live check must fail with each fault of :data:`FAULT_CELLS`, with Voilà's stock
    template, and the refusal check with a Voilà that requires no token."""
    def prepare(session):
        jobs = [_live_job(session, f"self-test-{fault}", _served_copy(f"dashboard-{fault}", fault),
                          changeMs=FAULT_CHANGE_MS) for fault in SELF_TEST_FAULTS]
        # Voilà's stock lab template links Font Awesome from a CDN: the check must refuse it.
        jobs.append(_live_job(session, "self-test-cdn", _served_copy("dashboard-stock-template"), "template=lab"))
        # A Voilà without the token requirement: the refusal check must see the page served.
        jobs.append(_refused_job(session, "self-test-no-token", _open_notebook(), token=False))
        return jobs

    def judge(results):
        verdicts = []
        for fault in SELF_TEST_FAULTS:
            r = results[f"dashboard-self-test-{fault}"]
            verdicts.append((f"fault {fault}", _verdict(
                f"dashboard self-test (fault: {fault})", r["code"] == NO_CHANGE and r.get("stage") == "change",
                f"(code {r['code']}, stage {r.get('stage')!r}: {r.get('message')})")))
        r = results["dashboard-self-test-cdn"]
        verdicts.append(("stock template", _verdict(
            "dashboard self-test (Voilà's stock template, with its CDN links)",
            r["code"] == 1 and "requests left the machine" in (r.get("message") or ""),
            f"(code {r['code']}: {r.get('message')})")))
        r = results["dashboard-self-test-no-token"]
        verdicts.append(("no token required", _verdict(
            "dashboard self-test (Voilà without a token, the refusal check)", r["code"] == SERVED,
            f"(code {r['code']}: {r.get('message')})")))
        return _self_test_summary(verdicts)

    return Check("dashboard self-test", prepare, judge)


def _self_test_summary(verdicts):
    missed = [what for what, ok in verdicts if not ok]
    return not missed, (f"did not fail for: {', '.join(missed)}" if missed else
                        "the checks fail for " + ", ".join(what for what, _ in verdicts))


def sliders_check():
    """The book's kernel-free sliders (step 2): on every built chapter with slider blocks, moving
    either slider swaps the embedded PNG and the table."""
    statics = []

    def prepare(session):
        if not _static_built():
            return []
        pages = static_pages()
        statics.extend(f"sliders-{p.stem}" for p in pages)
        return [_static_job(label, HTML, f"notebooks/{p.name}", OUT / "static" / p.stem)
                for label, p in zip(statics, pages)]

    def judge(results):
        bad = [label for label in statics if results[label]["code"] != 0]
        return not bad, (f"kernel-free sliders: {len(statics) - len(bad)} of {len(statics)} pages respond"
                         + (f" (failed: {', '.join(bad)})" if bad else ""))

    return Check("kernel-free sliders check", prepare, judge)


def sliders_self_test():
    """The sliders check must fail with the correction-time slider's listener removed from a copy
    of the book's dashboard page (in a tree that links the rest of the build)."""
    def prepare(session):
        if not _static_built():
            return []
        text = STATIC_PAGE.read_text(encoding="utf-8")
        if STATIC_HOOK not in text:
            raise CheckFailed(f"static slider self-test: {STATIC_HOOK!r} not found in the page")
        root = linked_tree(session.tmp("static-self-test-"))
        page = root / "notebooks" / STATIC_PAGE.name
        page.unlink()
        page.write_text(text.replace(STATIC_HOOK, ""), encoding="utf-8")
        return [_static_job("sliders-self-test", root, f"notebooks/{page.name}", OUT / "self-test-static")]

    def judge(results):
        if "sliders-self-test" not in results:          # the book is not built and not in _toc.yml
            return True, "skipped: the book's dashboard page is not built"
        r = results["sliders-self-test"]
        expected = r["code"] != 0 and any("slider gspnav-static-t" in p and "image did not change" in p
                                          for p in r.get("problems", []))
        return _self_test_summary([("static listener removed", _verdict(
            "static slider self-test (correction-time slider's listener removed)", expected,
            f"(code {r['code']})"))])

    return Check("kernel-free sliders self-test", prepare, judge)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--self-test", action="store_true",
                    help="require the live check to fail with the dashboard broken on purpose")
    ap.add_argument("--live-only", action="store_true", help="skip the kernel-free sliders of the book")
    args = ap.parse_args(argv)
    checks = [dashboard_self_test()] if args.self_test else [dashboard_check()]
    if not args.live_only:
        checks.append(sliders_self_test() if args.self_test else sliders_check())
    return 0 if all(ok for _, ok in run_checks(checks, "e2e")) else 1


if __name__ == "__main__":
    sys.exit(main())
