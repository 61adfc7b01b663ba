"""The browser steps of ``make test`` — ``render``, ``explorer``, ``e2e``, ``sliders``, ``pdf`` — through one harness.

``python tools/browser_checks.py [step ...]`` (default: all five) runs the checks of the steps
together, in one Chromium (:func:`browser_env.run_checks`: Voilà's kernels and the dashboard's
waits beside the book's pages), and prints one line per check; the exit code is 0 when every check
passed.  ``tools/run_tests.py`` calls :func:`run_steps` with the browser steps it was asked for and
counts every check into its summary.

render
    :func:`check_offline_render.render_check` (every page of the built book against
    ``tools/render_baseline.json``) and :func:`check_offline_render.render_self_test`;
    :func:`check_accessibility.axe_check` (axe-core over every page: 0 critical, 0 serious; on the
    pages the render check loads, in the same load) and :func:`check_accessibility.axe_self_test`.
explorer
    the explorer module's algebra under Node's test runner, :func:`check_linear_explorer.explorer_checks`
    (the page against the package's linear chain, and its self-test), and
    :func:`check_accessibility.keyboard_check` (a keyboard-only walk of the explorer and of a page of
    kernel-free sliders).
e2e
    :func:`check_dashboard.dashboard_check` (the live dashboard served by Voilà) and
    :func:`check_dashboard.dashboard_self_test`; they need no built book.
sliders
    :func:`check_dashboard.sliders_check` (the book's kernel-free sliders) and
    :func:`check_dashboard.sliders_self_test`.
pdf
    the printed edition, as ``make pdf`` makes it (``tools/make_pdf.py``: the single-page build,
    reusing the strict build's environment, printed by its own Chromium, then
    ``tools/check_pdf.py``), a command beside the other steps' pages: the two cores are shared,
    the single-page build's one process and Chromium's printing fill what the pages leave.
"""

import shutil
import sys

import check_accessibility
import check_dashboard
import check_linear_explorer
import check_offline_render
from browser_env import Check, run_checks


def _explorer():
    node = shutil.which("node") or "node"
    module = Check("explorer module (node --test)", command=[node, "--test", "tools/browser/gspnav-linear.test.mjs"])
    return [module, *check_linear_explorer.explorer_checks(), check_accessibility.keyboard_check()]


#: The checks of each step, made when the step runs.
STEPS = {
    "render": lambda: [check_offline_render.render_check(axe=check_accessibility.TAGS),
                       check_offline_render.render_self_test(),
                       check_accessibility.axe_check(with_render="render"), check_accessibility.axe_self_test()],
    "explorer": _explorer,
    "e2e": lambda: [check_dashboard.dashboard_check(), check_dashboard.dashboard_self_test()],
    "sliders": lambda: [check_dashboard.sliders_check(), check_dashboard.sliders_self_test()],
    "pdf": lambda: [Check("PDF edition (make pdf)", command=[sys.executable, "tools/make_pdf.py"],
                          summary_line=True)],
}


def run_steps(names):
    """Run the checks of the steps ``names`` together (one Chromium, every page at once);
    ``[(check, passed)]``."""
    return run_checks([c for n in names for c in STEPS[n]()], "+".join(names))


def main(argv):
    names = argv or list(STEPS)
    unknown = [n for n in names if n not in STEPS]
    if unknown:
        sys.exit(f"unknown step(s) {unknown}; allowed: {list(STEPS)}")
    return 0 if all(ok for _, ok in run_steps(names)) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
