"""The workbook's test command (``make test``): every step, in order, each one must pass.

Steps
-----
unit    pytest on tests/ (the package's unit and property tests)
nbval   pytest --nbval on every chapter notebook (strict: stored outputs must match a fresh run)
lint    ruff check (pyflakes, pycodestyle errors, import order; pyproject.toml [tool.ruff])
regen   regeneration checks (python -m gspnav.regen --check): generated code byte for byte,
        generated data within the tolerances their modules state
book    strict Jupyter Book build (-W --keep-going) into _build/html
render  every page of the built book renders offline in headless Chromium: MathJax
        typesets, every image loads, no request leaves 127.0.0.1; the rendering faults of each
        page (wide equations and outputs, | tables as text, doubled section numbers, images
        without a numbered caption, harness words) stay within tools/render_baseline.json
        (and must not, in the self-test, with one fault of each kind put into a page)
explorer the book's kernel-free explorer (book/explorer.md): its module's algebra under Node's test
        runner, then the page in headless Chromium from file://:
        for 10 random settings its curves, estimates, figures and table equal the package's linear
        chain (gspnav.display.linear_export.linear_chain) to 1e-9 relative (the estimates and √P to 1e-9 or
        ten times the package's own rounding error there, if larger), each kind of control changes
        its figure, nothing leaves the machine (and, in the self-test, the check fails with one
        sign of the module's covariance update flipped)
wheel   the package as a user gets it: a wheel built from a clean copy of the sources, installed
        (no dependencies, no editable link) into a fresh virtual environment that borrows the
        pinned dependencies of this one through a .pth line; from a temporary folder outside the
        checkout it loads the reference flight from the package data and runs one scenario
e2e     the dashboard served by Voilà: a slider moved in headless Chromium must change the
        figure and the table (and must not, in the self-test, with the callback or the kernel
        broken, nor pass with Voilà's stock template and its CDN links)
sliders the book's kernel-free sliders must change their image (and must not with a slider's
        listener removed)
pdf     the printed edition (tools/make_pdf.py, as make pdf): the single-page build, reusing the
        book step's environment, printed by Chromium; every chapter of _toc.yml in the PDF's
        outline and on the page it points to, each with a page of its own (tools/check_pdf.py)
(render, explorer, e2e, sliders and pdf are skipped with a message when Chromium is absent, unless CI
is set; they are checks of one browser harness, tools/browser_checks.py: their checks and
self-tests side by side in one Chromium, one line and one count each)

``unit`` and ``nbval`` asked together run as one pytest run (:func:`step_unit_nbval`), and so do
``render``, ``explorer``, ``e2e``, ``sliders`` and ``pdf`` as one harness run (:func:`_browser_step`).
``python tools/run_tests.py [step ...]`` runs some steps only.  ``lint``, ``regen`` and ``wheel`` run
beside the book's build (:data:`BESIDE`), their output interleaved with its.  The last line printed is
``summary: N passed, N failed`` over all pytest tests plus one per check command or browser check.
"""

import compileall
import os
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import threading
import time
import traceback
import xml.etree.ElementTree as ET
from pathlib import Path

import browser_checks

ROOT = Path(__file__).resolve().parents[1]
PY = sys.executable
REPORTS = ROOT / "_build" / "test-reports"

#: Regeneration checks: the command exits non-zero and names the file when a rerun differs (the
#: emitted code byte for byte, the flights within their stated tolerances).
REGEN_CHECKS = [
    [PY, "-m", "gspnav.regen", "--check"],
]

counts = {"passed": 0, "failed": 0}
_counts_lock = threading.Lock()
#: Steps that run in a thread beside another one: ``lint``, ``regen`` and ``wheel`` beside the book's build
#: (none needs the book, and the build is one process: the two cores are otherwise half idle).
#: The live dashboard's checks (``e2e``) need no book either, but they stay in the browser harness:
#: beside the book they took 74 s of the book's 39 s lane (mostly waits: Voilà's kernels, 10 s for
#: each broken dashboard not to change), and saved only 21 s of the harness, where those waits
#: overlap the other pages' work (measured here, one after the other: 74 + 90 s against 39 + 112 s).
BESIDE = {"book": ("lint", "regen", "wheel")}
#: Steps of the browser harness: asked together, they run as one step (:func:`_browser_step`), their
#: pages beside each other in one Chromium (measured here 28–39 s together against 41–53 s one after
#: the other; 78–82 s before the harness).
BROWSER_STEPS = ("render", "explorer", "e2e", "sliders", "pdf")


def _count(key, n=1):
    with _counts_lock:
        counts[key] += n


def _run(cmd, **kw):
    print("+", " ".join(str(c) for c in cmd), flush=True)
    return subprocess.run(cmd, cwd=ROOT, **kw).returncode


def _pytest(name, args):
    REPORTS.mkdir(parents=True, exist_ok=True)
    xml = REPORTS / f"{name}.xml"
    rc = _run([PY, "-m", "pytest", "-p", "no:cacheprovider", f"--junitxml={xml}", *args])
    if rc == 5:
        print(f"{name}: pytest collected no tests — that is a failure here", flush=True)
        _count("failed", 1)
        return False
    if xml.exists():
        suite = ET.parse(xml).getroot()
        suites = [suite] if suite.tag == "testsuite" else list(suite)
        tests = sum(int(s.get("tests", 0)) for s in suites)
        bad = sum(int(s.get("failures", 0)) + int(s.get("errors", 0)) for s in suites)
        skipped = sum(int(s.get("skipped", 0)) for s in suites)
        _count("passed", tests - bad - skipped)
        _count("failed", bad)
    if rc != 0 and not xml.exists():
        _count("failed", 1)
    return rc == 0


def _check(cmd):
    ok = _run(cmd) == 0
    _count("passed" if ok else "failed")
    return ok


#: pytest-xdist workers: the machine's two cores (a module's tests stay on one worker, so its
#: module-scoped fixtures are built once; a notebook's cells stay together, in order).  A third
#: worker filled the waits of warm runs here (219/230 s against 250/244 s paired) but not a fresh
#: clone's, where every worker compiles the numba kernels at once (272 s against 240 s).
XDIST = ["-n", os.environ.get("GSPNAV_TEST_WORKERS", "2")]


NBVAL = ["--nbval", "--nbval-sanitize-with", "tools/nbval_sanitize.cfg", "--nbval-current-env"]
#: The files that take longest (seconds of one worker in a clean-clone run), handed out first so
#: that the two workers end together; the rest follow in name order.  Only the order depends on it.
SLOW_FIRST = ["tests/display/test_figures.py", "tests/test_cli.py", "notebooks/montecarlo.ipynb",
              "notebooks/derivation.ipynb", "tests/display/test_workbench.py", "notebooks/aiding.ipynb",
              "notebooks/dashboard.ipynb", "notebooks/errata.ipynb", "notebooks/kalman_estimation.ipynb",
              "tests/display/test_dashboard.py", "tests/model/test_trajectory.py", "tests/regen/test_derive.py",
              "tests/model/test_listing_loop.py"]


def _slow_first(paths):
    return sorted(paths, key=lambda p: (SLOW_FIRST.index(p) if p in SLOW_FIRST else len(SLOW_FIRST), p))


def _unit_files():
    """The test files: the package-wide ones in tests/, each layer's in tests/<layer>/ (not oracles/)."""
    return [str(p.relative_to(ROOT)) for p in (ROOT / "tests").rglob("test_*.py") if "oracles" not in p.parts]


def _notebooks():
    notebooks = [str(p.relative_to(ROOT)) for p in (ROOT / "notebooks").glob("*.ipynb")]
    if not notebooks:
        print("nbval: no notebooks found", flush=True)
        _count("failed", 1)
    return notebooks


#: Each file (a notebook's cells in order) stays on one worker, handed out in the order given.
DIST = [*XDIST, "--dist", "loadfile", "--no-loadscope-reorder"]


def step_unit():
    return _pytest("unit", ["-q", *DIST, *_slow_first(_unit_files())])


def step_nbval():
    notebooks = _notebooks()
    return bool(notebooks) and _pytest("nbval", [*NBVAL, "-q", *DIST, *_slow_first(notebooks)])


def step_unit_nbval():
    """``unit`` and ``nbval`` in one pytest run: the two workers fill each other's tail (one run of
    both took 455 s here against 548 s, 320 + 228, for the two in a row)."""
    notebooks = _notebooks()
    return bool(notebooks) and _pytest("unit+nbval", [*NBVAL, "-q", *DIST,
                                                      *_slow_first(_unit_files() + notebooks)])


def step_lint():
    return _check([str(Path(PY).with_name("ruff")), "check", "--no-cache", "."])


def step_regen():
    return all([_check(c) for c in REGEN_CHECKS])


#: What the wheel check runs inside the fresh environment (from a folder outside the checkout).
WHEEL_SMOKE = """
import sys, pathlib
import gspnav
from gspnav.model import flight
from gspnav.experiments import scenarios
here = pathlib.Path(gspnav.__file__).resolve()
assert pathlib.Path(sys.prefix).resolve() in here.parents, f"gspnav imported from {here}, not the wheel"
f = flight.reference()
r = scenarios.run_scenario(f, "attitude")
ends = ", ".join(f"{row['curve']} {row['end_dr_m']:.6g} m" for row in r.table)
print(f"wheel: gspnav from {here.parent}; reference flight N={f.n} from {flight.reference_files()}")
print(f"wheel: scenario 'attitude', end |dr|: {ends}")
"""


def step_wheel():
    with tempfile.TemporaryDirectory(prefix="gspnav-wheel-") as tmp:
        tmp = Path(tmp)
        src = tmp / "src"
        src.mkdir()
        skip = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info", "build")
        for name in ("pyproject.toml", "README.md"):
            shutil.copy2(ROOT / name, src / name)
        for name in ("src", "data"):
            shutil.copytree(ROOT / name, src / name, symlinks=True, ignore=skip)
        wheels = tmp / "wheels"
        if _run([PY, "-m", "pip", "wheel", "--quiet", "--disable-pip-version-check", "--no-deps",
                 "--no-build-isolation", "--wheel-dir", str(wheels), str(src)]) != 0:
            _count("failed", 1)
            return False
        venv = tmp / "venv"
        if _run([PY, "-m", "venv", "--without-pip", str(venv)]) != 0:
            _count("failed", 1)
            return False
        vpy = venv / "bin" / "python"
        purelib = Path(subprocess.check_output(
            [str(vpy), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], text=True).strip())
        env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
        if _run([PY, "-m", "pip", "--python", str(vpy), "install", "--quiet", "--disable-pip-version-check",
                 "--no-deps", "--no-index", *map(str, wheels.glob("*.whl"))], env=env) != 0:
            _count("failed", 1)
            return False
        # then the pinned dependencies (numpy, scipy, ...) of this environment, but not its editable
        # gspnav: a path line in a .pth adds the folder after the venv's own site-packages, without
        # running the .pth files inside it
        (purelib / "_gspnav_test_deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
        run_dir = tmp / "elsewhere"
        run_dir.mkdir()
        print("+", vpy, "-c WHEEL_SMOKE  (in", run_dir, ")", flush=True)
        ok = subprocess.run([str(vpy), "-c", WHEEL_SMOKE], cwd=run_dir, env=env).returncode == 0
        _count("passed" if ok else "failed")
        return ok


def step_book():
    jb = str(Path(PY).with_name("jupyter-book"))
    return _check([jb, "build", ".", "--builder", "html", "-W", "--keep-going"])


def _browser_step(*names):
    """Browser steps: their checks run together by the one harness (tools/browser_checks.py: one
    Chromium, every page at once, Voilà's kernels and waits beside the book's pages), each counted
    as one test."""
    results = browser_checks.run_steps(list(names))
    for _, ok in results:
        _count("passed" if ok else "failed")
    return all(ok for _, ok in results)


def step_render():
    # every page against the fault ceilings of tools/render_baseline.json, and the self-test
    # that each fault kind, put into a copy of a built page, fails the check
    return _browser_step("render")


def step_explorer():
    # the module's algebra under Node's test runner, the explorer page against the package, and
    # the self-test with the page's module broken
    return _browser_step("explorer")


def step_e2e():
    # the live dashboard in headless Chromium, and the self-test that the same check fails with
    # the callback or the kernel broken
    return _browser_step("e2e")


def step_sliders():
    # the built book's kernel-free sliders, and the self-test with a slider's listener removed
    return _browser_step("sliders")


def step_pdf():
    # the printed edition (make pdf: the single-page build, printed by Chromium, checked), after
    # the book's build (it reuses its environment), beside the other browser checks
    return _browser_step("pdf")


STEPS = {"unit": step_unit, "nbval": step_nbval, "lint": step_lint, "regen": step_regen, "wheel": step_wheel,
         "book": step_book, "render": step_render, "explorer": step_explorer, "e2e": step_e2e,
         "sliders": step_sliders, "pdf": step_pdf}


def _runner(n):
    """The function of step ``n``, or of the steps run as one (``unit+nbval``, ``render+explorer+e2e+sliders``)."""
    if n == "unit+nbval":
        return step_unit_nbval
    if "+" in n:
        return lambda: _browser_step(*n.split("+"))
    return STEPS[n]


def _compile_sources():
    """The bytecode of the package, the tests and the tools, written once before the steps start.

    With ``PYTHONDONTWRITEBYTECODE`` set (as on this machine) no process writes it, and every one
    of the ~60 processes of a run (test workers, notebook kernels, the command-line tests'
    subprocesses, Voilà's kernels) compiled every module of the package it imported from source:
    6.8 s of CPU in the unit and nbval step alone, measured by sampling (py-spy).  The dependencies'
    bytecode is compiled at install (``make env``).
    """
    for folder in ("src", "tests", "tools"):
        compileall.compile_dir(str(ROOT / folder), quiet=1, workers=1)


def main(argv):
    names = argv or list(STEPS)
    unknown = [n for n in names if n not in STEPS]
    if unknown:
        sys.exit(f"unknown step(s) {unknown}; allowed: {list(STEPS)}")
    os.environ.setdefault("PYTHONHASHSEED", "0")
    os.environ.setdefault("MPLBACKEND", "Agg")
    # One BLAS thread per process: the steps already run two processes on the two cores (pytest
    # workers, Voilà beside Chromium), and OpenBLAS's threads fighting them over the cores make a
    # 1872×30 QR 30× slower (4 ms against 120 ms measured on this machine under load).
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    _compile_sources()
    if "unit" in names and "nbval" in names:          # one pytest run for both (step_unit_nbval)
        names = [n for n in names if n != "nbval"]
        names[names.index("unit")] = "unit+nbval"
    browser = [n for n in names if n in BROWSER_STEPS]
    if len(browser) > 1:                              # one harness run for them (_browser_step)
        names = [n for n in names if n not in browser[1:]]
        names[names.index(browser[0])] = "+".join(browser)
    beside = {main: [n for n in side if n in names] for main, side in BESIDE.items() if main in names}
    aside = {n for side in beside.values() for n in side}
    done, took = {}, {}
    t_start = time.monotonic()

    def run(n):
        t0 = time.monotonic()
        try:
            passed = _runner(n)()
        except Exception:                       # a step that raises is a failed step, not a lost one
            traceback.print_exc()
            _count("failed")
            passed = False
        took[n] = time.monotonic() - t0
        print(f"== step {n}: {'ok' if passed else 'FAILED'} ({took[n]:.1f} s)", flush=True)
        done[n] = passed

    for n in names:
        if n in aside:
            continue
        if beside.get(n):
            side = threading.Thread(target=lambda steps=beside[n]: [run(b) for b in steps], name=f"beside-{n}")
            side.start()
            run(n)
            side.join()
        else:
            run(n)
    ok = all(done.get(n, False) for n in names)
    print("steps (wall time; " + ", ".join(f"{b} beside {m}" for m, side in beside.items() for b in side)
          + "):" if aside else "steps (wall time):")
    width = max(12, *map(len, names))
    for n in names:
        print(f"  {n:<{width}} {'ok' if done.get(n) else 'FAILED':<7} {took.get(n, 0.0):7.1f} s")
    print(f"  {'total':<{width}} {'':<7} {time.monotonic() - t_start:7.1f} s", flush=True)
    print(f"summary: {counts['passed']} passed, {counts['failed']} failed", flush=True)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
