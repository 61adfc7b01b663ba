"""End-to-end browser test of the dashboard (step ``e2e`` of ``make test``).

``python tools/check_dashboard.py``
    1. Serves ``notebooks/dashboard.ipynb`` with Voilà (the venv of ``sys.executable``) on a
       free port of 127.0.0.1, waits for it, and runs ``tools/browser/dashboard-test.mjs``:
       Debian's headless Chromium (playwright-core, no browser download, every host other
       than 127.0.0.1 unresolvable) loads the page, moves the correction-time slider and
       requires that both the figure (its PNG bytes) and the reduction table change, and that
       no request left the machine (Voilà runs with the template ``gspnav`` of
       ``tools/jupyter``: its lab template without the Font Awesome CDN links).  When
       Chromium itself fails (a renderer crash, exit code 4 of the script), the check is run
       once more and Chromium's last log lines are printed; any other failure is final.
       Voilà (and its kernels: it runs in its own process group) is stopped by its PID
       afterwards, also on failure.
    2. If the book is built (``_build/html/notebooks/dashboard.html``), runs
       ``tools/browser/static-slider-check.mjs`` on it: moving either kernel-free slider
       must swap the embedded PNG and the table, with no request off the machine.

``python tools/check_dashboard.py --self-test``
    Proves that step 1 fails when the dashboard is broken: serves a copy of the dashboard
    notebook with one more cell at the end (:data:`FAULT_CELLS`) that breaks what every control
    callback calls after the dashboard has been drawn — ``callback``: it raises; ``kernel``: it
    ends the kernel process — and requires, for each, that the dashboard loaded, the slider
    moved and the check failed because the outputs did not change (exit code 3 of the browser
    script).  The package itself has no fault switch.  It also serves
    the dashboard with Voilà's stock ``lab`` template, whose Font Awesome links point to a CDN,
    and requires the check to fail for the requests that left the machine.  If the book is
    built, it also removes the correction-time slider's listener from a copy of the static page
    and requires the static check to fail because the image did not change.

Without Chromium or Node.js the check is skipped with a message, unless ``CI`` is set (then
it fails: ``.ci/run`` installs both).  Logs and screenshots go to ``_build/dashboard-check/``.
"""

import argparse
import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

from browser_env import BROWSER_DIR, CHROMIUM_FAILED, ROOT, find_node, run_once_more_if_chromium_failed

NOTEBOOK = "notebooks/dashboard.ipynb"
#: Voilà's lab template without its CDN stylesheets (tools/jupyter/voila/templates/gspnav)
VOILA_TEMPLATES = ROOT / "tools" / "jupyter"
VOILA_TEMPLATE = "gspnav"
STATIC_PAGE = ROOT / "_build" / "html" / "notebooks" / "dashboard.html"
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
#: exit code of dashboard-test.mjs when the page loaded and the slider moved but nothing changed
NO_CHANGE = 3


def _free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait_port(port, proc, timeout_s):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout_s:
        if proc.poll() is not None:
            return False
        with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
            s.settimeout(0.5)
            if s.connect_ex(("127.0.0.1", port)) == 0:
                return True
        time.sleep(0.25)
    return False


def _stop(proc):
    """Stop Voilà and its kernels: SIGTERM to its process group (its PID), then SIGKILL."""
    if proc.poll() is None:
        try:
            os.killpg(proc.pid, signal.SIGTERM)
        except ProcessLookupError:
            pass
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=10)
    # kernels that outlived Voilà stay in its process group
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


def _faulty_notebook(fault, out):
    """A copy of the dashboard notebook with the fault cell of :data:`FAULT_CELLS` appended."""
    nb = json.loads((ROOT / NOTEBOOK).read_text(encoding="utf-8"))
    nb["cells"].append({"cell_type": "code", "execution_count": None, "metadata": {}, "outputs": [],
                        "source": FAULT_CELLS[fault]})
    path = out / Path(NOTEBOOK).name
    path.write_text(json.dumps(nb), encoding="utf-8")
    return path


def run_live(node, fault=None, label="live", template=VOILA_TEMPLATE):
    """Serve the dashboard with Voilà (``template``) and run the browser script; return (exit code, result)."""
    voila = Path(sys.executable).with_name("voila")
    if not voila.exists():
        print(f"dashboard check: {voila} not found (the venv of {sys.executable} has no Voilà)", flush=True)
        return 1, {}
    out = OUT / label
    out.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ)
    env.setdefault("PYTHONHASHSEED", "0")
    notebook = _faulty_notebook(fault, out) if fault else NOTEBOOK
    env["JUPYTER_PATH"] = os.pathsep.join(filter(None, [str(VOILA_TEMPLATES), env.get("JUPYTER_PATH")]))
    port = _free_port()
    cmd = [str(voila), "--no-browser", "--Voila.ip=127.0.0.1", f"--port={port}",
           f"--template={template}", "--show_tracebacks=True", str(notebook)]
    log = open(out / "voila.log", "w")
    print("+", " ".join(cmd), f"(fault: {fault})" if fault else "", flush=True)
    proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)
    try:
        if not _wait_port(port, proc, 90):
            print(f"dashboard check: Voilà did not listen on 127.0.0.1:{port} (log: {out / 'voila.log'})",
                  flush=True)
            return 1, {}
        node_env = dict(os.environ, DEBUG="pw:browser")   # Chromium's stderr and exit, for crashes
        if fault:   # a working dashboard updates in a few seconds; no need to wait 45 s
            node_env["DASHBOARD_CHANGE_TIMEOUT_MS"] = "10000"
        run = subprocess.run([node, "dashboard-test.mjs", f"http://127.0.0.1:{port}/", str(out)],
                             cwd=BROWSER_DIR, env=node_env, capture_output=True, text=True, timeout=900)
        sys.stdout.write(run.stdout)
        (out / "chromium.log").write_text(run.stderr, encoding="utf-8")
        chromium_lines = [ln for ln in run.stderr.splitlines() if " pw:browser " in ln]
        other = [ln for ln in run.stderr.splitlines() if " pw:browser " not in ln]
        sys.stdout.write("".join(ln + "\n" for ln in other))
        if run.returncode == CHROMIUM_FAILED:
            print(f"dashboard check: Chromium's last lines (all in {out / 'chromium.log'}):", flush=True)
            sys.stdout.write("".join(f"  {ln[:300]}\n" for ln in chromium_lines[-25:]))
        result = {}
        for line in run.stdout.splitlines():
            if line.startswith("RESULT "):
                result = json.loads(line[len("RESULT "):])
        if result.get("external_requests"):
            print(f"dashboard check: requests off the machine (blocked): {result['external_requests']}",
                  flush=True)
        return run.returncode, result
    finally:
        _stop(proc)
        log.close()
        print(f"dashboard check: Voilà (pid {proc.pid}) stopped", flush=True)


def run_live_once_more(node, fault=None, label="live", template=VOILA_TEMPLATE):
    """:func:`run_live`, repeated once when Chromium itself failed (exit 4), never otherwise.

    A crashed renderer says nothing about the dashboard; a dashboard that does not update fails
    the same way twice.  :func:`run_live` prints Chromium's last log lines after a crash.
    """
    rc, result = run_live(node, fault, label, template)
    if rc == CHROMIUM_FAILED:
        print("dashboard check: Chromium failed, not the dashboard; running the check once more", flush=True)
        rc, result = run_live(node, fault, f"{label}-again", template)
    return rc, result


def static_pages():
    """Built book pages that hold kernel-free slider blocks (``.gspnav-static``)."""
    html = STATIC_PAGE.parents[1]
    return sorted(p for p in (html / "notebooks").glob("*.html")
                  if 'class="gspnav-static' in p.read_text(encoding="utf-8"))


def run_static(node):
    """Run the kernel-free slider check on every built page that has sliders; return an exit code."""
    if not STATIC_PAGE.exists():
        toc = (ROOT / "_toc.yml").read_text(encoding="utf-8") if (ROOT / "_toc.yml").exists() else ""
        msg = f"static slider check: {STATIC_PAGE.relative_to(ROOT)} not built"
        if "notebooks/dashboard" in toc:
            print(msg + " although _toc.yml lists it — build the book first (make book)", flush=True)
            return 1
        print(msg + " (not in _toc.yml) — skipped", flush=True)
        return 0
    html_root = STATIC_PAGE.parents[1]
    rc = 0
    for page in static_pages():
        cmd = [node, "static-slider-check.mjs", str(html_root), str(page.relative_to(html_root)),
               str(OUT / "static" / page.stem)]
        print("+", " ".join(cmd), flush=True)
        rc |= run_once_more_if_chromium_failed(cmd, "static slider check", cwd=BROWSER_DIR).returncode
    return rc


def self_test_static(node):
    """Break the static page's slider script on purpose; the static check must then fail."""
    if not STATIC_PAGE.exists():
        print("static slider self-test: page not built — skipped", flush=True)
        return True
    import tempfile
    text = STATIC_PAGE.read_text(encoding="utf-8")
    hook = 'a.addEventListener("input", show);'
    if hook not in text:
        print(f"static slider self-test: {hook!r} not found in the page", flush=True)
        return False
    with tempfile.TemporaryDirectory() as tmp:
        page = Path(tmp) / "notebooks" / STATIC_PAGE.name
        page.parent.mkdir()
        page.write_text(text.replace(hook, ""), encoding="utf-8")
        run = run_once_more_if_chromium_failed([node, "static-slider-check.mjs", tmp, f"notebooks/{page.name}",
                                                str(OUT / "self-test-static")], "static slider self-test",
                                               cwd=BROWSER_DIR, capture_output=True, text=True)
    sys.stdout.write(run.stdout + run.stderr)
    expected = run.returncode != 0 and "slider gspnav-static-t" in run.stdout and "image did not change" in run.stdout
    print(f"static slider self-test (correction-time slider's listener removed): the check "
          f"{'failed as required' if expected else 'did NOT fail as required'} (exit {run.returncode})",
          flush=True)
    return expected


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--self-test", action="store_true",
                    help="require the live check to fail with the dashboard broken on purpose")
    ap.add_argument("--live-only", action="store_true", help="skip the static book check")
    args = ap.parse_args(argv)

    node = find_node("dashboard check")
    if node is None:
        return 0

    if args.self_test:
        ok = True
        for fault in SELF_TEST_FAULTS:
            rc, result = run_live_once_more(node, fault, label=f"self-test-{fault}")
            expected = rc == NO_CHANGE and result.get("stage") == "change"
            print(f"dashboard self-test (fault: {fault}): the check "
                  f"{'failed as required' if expected else 'did NOT fail as required'} "
                  f"(exit {rc}, stage {result.get('stage')!r}: {result.get('message')})", flush=True)
            ok &= expected
        # Voilà's stock lab template links Font Awesome from a CDN: the check must refuse it.
        rc, result = run_live_once_more(node, label="self-test-cdn", template="lab")
        expected = rc == 1 and "requests left the machine" in (result.get("message") or "")
        print(f"dashboard self-test (Voilà's stock template, with its CDN links): the check "
              f"{'failed as required' if expected else 'did NOT fail as required'} "
              f"(exit {rc}: {result.get('message')})", flush=True)
        ok &= expected
        if not args.live_only:
            ok &= self_test_static(node)
        return 0 if ok else 1

    rc, result = run_live_once_more(node)
    if rc != 0:
        print(f"dashboard check: FAILED (exit {rc}, stage {result.get('stage')!r})", flush=True)
        return 1
    if args.live_only:
        return 0
    return 1 if run_static(node) != 0 else 0


if __name__ == "__main__":
    sys.exit(main())
