"""The one harness of the headless-Chromium checks (steps ``render``, ``explorer`` and ``e2e``).

A check is a :class:`Check`: a name, a ``prepare`` that writes what it needs and returns its jobs
for ``tools/browser/run-checks.mjs`` (or a command of its own, as Node's test runner), and a
``judge`` that reads the jobs' results and says passed or failed in one line.  :func:`run_checks`
finds Chromium and Node.js once, gives the checks a :class:`Session` (temporary trees and the
servers they share, stopped afterwards), runs every job of every check at once in one Node
process and one Chromium (``tools/browser/common.mjs``: every host but 127.0.0.1 unresolvable,
requests off the machine and page errors recorded, pages side by side), runs once more the jobs
under which Chromium itself failed (:data:`CHROMIUM_FAILED`), and prints one line per check.

Chromium comes from Debian (``/usr/bin/chromium`` or ``$CHROMIUM``), Node.js from the machine,
playwright-core from npm (``tools/browser/package-lock.json``; no browser download).  Without
Chromium or Node.js the checks are skipped with a message, unless ``CI`` is set: then they fail,
because ``.ci/run`` installs both.  The checks themselves live in ``check_offline_render.py``,
``check_linear_explorer.py`` and ``check_dashboard.py``; ``browser_checks.py`` runs a step's.
"""

import contextlib
import json
import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

ROOT = Path(__file__).resolve().parents[1]
BROWSER_DIR = ROOT / "tools" / "browser"
HTML = ROOT / "_build" / "html"
#: The jobs and results of the last run, and Chromium's log (``DEBUG=pw:browser``).
OUT = ROOT / "_build" / "browser-checks"
#: Exit code of ``run-checks.mjs``, and code of a job, when Chromium itself failed (common.mjs).
CHROMIUM_FAILED = 4
#: Places for the pages that load the cores (common.mjs ``slot``): the machine's two cores
#: (``GSPNAV_BROWSER_SLOTS`` overrides).
SLOTS = int(os.environ.get("GSPNAV_BROWSER_SLOTS", "2"))
#: Voilà's lab template without its CDN stylesheets (tools/jupyter/voila/templates/gspnav).
VOILA_TEMPLATES = ROOT / "tools" / "jupyter"
VOILA_TEMPLATE = "gspnav"
#: Seconds one run of the browser jobs may take.
TIMEOUT_S = 1500


def find_node(check_name):
    """Path of ``node`` when Chromium and Node.js are present, else ``None`` (skip).

    Installs the npm packages of ``tools/browser/package.json`` (playwright-core, axe-core) from the
    lock file (``npm ci``) when one is missing.

    Parameters
    ----------
    check_name : str
        Name used in the message.

    Raises
    ------
    SystemExit
        With status 1 under CI when something is missing.
    """
    chromium = os.environ.get("CHROMIUM", "/usr/bin/chromium")
    node = shutil.which("node")
    if Path(chromium).exists() and node:
        wanted = json.loads((BROWSER_DIR / "package.json").read_text(encoding="utf-8"))["dependencies"]
        if not all((BROWSER_DIR / "node_modules" / name).exists() for name in wanted):
            subprocess.run(["npm", "ci", "--no-audit", "--no-fund"], cwd=BROWSER_DIR, check=True)
        return node
    msg = f"{check_name}: needs {chromium} and node (apt-get install chromium nodejs)"
    if os.environ.get("CI"):
        print(msg + " — failing under CI", flush=True)
        raise SystemExit(1)
    print(msg + " — skipped", flush=True)
    return None


def free_port():
    """A free TCP port of 127.0.0.1."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_port(port, proc, timeout_s):
    """True once 127.0.0.1:``port`` accepts a connection; False if ``proc`` ends or time runs out."""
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


def stop_group(proc):
    """Stop a process started with ``start_new_session`` and all it started (Voilà and its kernels):
    SIGTERM to its process group (its PID), then SIGKILL."""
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


class CheckFailed(Exception):
    """Raised by a check's ``prepare`` when it fails before any browser runs (a page not built)."""


@dataclass
class Check:
    """One check, reported as one pass/fail line.

    Attributes
    ----------
    name : str
        The name of its line.
    prepare : callable
        ``prepare(session) -> list of job dicts`` (``label``, ``check``, ``args``: see
        ``tools/browser/run-checks.mjs``); may raise :class:`CheckFailed`.
    judge : callable
        ``judge(results) -> (passed, summary)`` from ``{label: result}`` of every job of the run.
    command : list of str, optional
        Instead of jobs: a command run beside the browser, passed when it exits with 0
        (``prepare`` and ``judge`` unused).
    summary_line : bool, optional
        For a ``command``: its summary is the last line it prints (default: the command).
    """

    name: str
    prepare: Callable = None
    judge: Callable = None
    command: list = None
    summary_line: bool = False


@dataclass
class Session:
    """What the checks of one run share: ``node``, temporary folders and servers, all stopped and
    removed when the run ends (:attr:`stack`)."""

    node: str
    stack: contextlib.ExitStack
    _voila: dict = field(default_factory=dict)

    def tmp(self, prefix):
        """A temporary folder, removed after the run."""
        return Path(self.stack.enter_context(tempfile.TemporaryDirectory(prefix=prefix)))

    def voila(self, log, token=True):
        """Base URL and token of one Voilà server for the run, started on first use (directory mode
        on the repository: ``{base}/voila/render/<path of a notebook>?token=<token>``; template
        ``gspnav``).

        With ``token`` (the default) the server requires a random token (``--token`` with the token
        in ``JUPYTER_TOKEN``), as ``make dashboard``'s does: a request without it gets the login
        page and no kernel; ``token=False`` starts a second server without one (the self-test of
        that refusal), its token ``None``.  The browser job waits for it to listen
        (``dashboard-test.mjs``), so its start overlaps Chromium's.  It runs in its own process
        group, stopped with its kernels after the run.
        """
        if token not in self._voila:
            voila = Path(sys.executable).with_name("voila")
            if not voila.exists():
                raise CheckFailed(f"{voila} not found (the venv of {sys.executable} has no Voilà)")
            env = dict(os.environ)
            env.setdefault("PYTHONHASHSEED", "0")
            env["JUPYTER_PATH"] = os.pathsep.join(filter(None, [str(VOILA_TEMPLATES), env.get("JUPYTER_PATH")]))
            port, secret = free_port(), secrets.token_urlsafe(24) if token else None
            cmd = [str(voila), "--no-browser", "--Voila.ip=127.0.0.1", f"--port={port}",
                   f"--template={VOILA_TEMPLATE}", "--show_tracebacks=True", str(ROOT)]
            if secret:              # --token takes JUPYTER_TOKEN: the secret stays out of argv (ps)
                cmd.insert(1, "--token")      # before an option: followed by a path, it takes it
                env["JUPYTER_TOKEN"] = secret
            Path(log).parent.mkdir(parents=True, exist_ok=True)
            out = self.stack.enter_context(open(log, "w"))
            print("+", " ".join(cmd), f"(log: {Path(log).relative_to(ROOT)})", flush=True)
            proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=out, stderr=subprocess.STDOUT,
                                    start_new_session=True)
            self.stack.callback(lambda: (stop_group(proc), print(f"Voilà (pid {proc.pid}) stopped", flush=True)))
            self._voila[token] = (f"http://127.0.0.1:{port}", secret)
        return self._voila[token]


def _run_node(node, jobs, name):
    """Run ``jobs`` in one ``run-checks.mjs``; ``{label: result}`` (Chromium's last lines printed
    when it failed or nothing came back)."""
    OUT.mkdir(parents=True, exist_ok=True)
    jobs_file, results_file = OUT / f"{name}-jobs.json", OUT / f"{name}-results.json"
    jobs_file.write_text(json.dumps({"jobs": jobs, "slots": SLOTS}, indent=1), encoding="utf-8")
    results_file.unlink(missing_ok=True)
    cmd = [node, "run-checks.mjs", str(jobs_file), str(results_file)]
    print("+", " ".join(cmd), f"({len(jobs)} jobs: {', '.join(j['label'] for j in jobs)})", flush=True)
    env = dict(os.environ, DEBUG="pw:browser")      # Chromium's stderr and exit, for crashes
    with open(OUT / f"{name}-chromium.log", "w") as log:
        try:
            rc = subprocess.run(cmd, cwd=BROWSER_DIR, env=env, stderr=log, timeout=TIMEOUT_S).returncode
        except subprocess.TimeoutExpired:
            print(f"browser checks: no verdict within {TIMEOUT_S} s", flush=True)
            rc = 1
    results = json.loads(results_file.read_text(encoding="utf-8")) if results_file.exists() else {}
    if rc == CHROMIUM_FAILED or not results:
        lines = (OUT / f"{name}-chromium.log").read_text(encoding="utf-8", errors="replace").splitlines()
        print(f"browser checks: exit {rc}; Chromium's last lines (all in {OUT / f'{name}-chromium.log'}):", flush=True)
        sys.stdout.write("".join(f"  {ln[:300]}\n" for ln in lines[-25:]))
    return results


def _run_jobs(node, jobs, title):
    """:func:`_run_node`, then once more for the jobs under which Chromium failed (or that gave no
    result); ``{label: result}``."""
    name = title.replace(" ", "-")
    results = _run_node(node, jobs, name)
    again = [j for j in jobs if results.get(j["label"], {}).get("code", CHROMIUM_FAILED) == CHROMIUM_FAILED]
    if again:
        print(f"{title}: Chromium failed under {', '.join(j['label'] for j in again)}, not the page; "
              "running those once more", flush=True)
        results.update(_run_node(node, again, name + "-again"))
    return results


def _run_command(check, into):
    """Run a check's own command, its output printed whole when it ends; ``into``: [passed, its
    summary (the command, or with ``summary_line`` the last line it printed)]."""
    run = subprocess.run(check.command, cwd=ROOT, capture_output=True, text=True)
    print("+", " ".join(check.command), f"\n{run.stdout}{run.stderr}", end="", flush=True)
    lines = [ln for ln in run.stdout.splitlines() if ln.strip()]
    summary = lines[-1] if check.summary_line and lines else " ".join(check.command[1:])
    into += [run.returncode == 0, summary]


def _judged(check, results):
    """``check.judge(results)``; a judge that raises fails its check (with the traceback)."""
    try:
        return check.judge(results)
    except Exception as exc:                # a bug of the judge is a failed check, not a lost run
        traceback.print_exc()
        return False, f"its judge raised {exc!r}"


def run_checks(checks, title):
    """Run ``checks`` together; print one line per check; ``[(name, passed)]``.

    Every job of every check runs at once in one Chromium; a job under which Chromium failed is run
    once more, in a fresh Chromium (its page, not the check, was at fault), never a job that failed
    its check.  Without Chromium or Node.js every check is skipped and counts as passed, or, when
    ``CI`` is set, fails.
    """
    try:
        node = find_node(title)
    except SystemExit:
        return [(c.name, False) for c in checks]
    if node is None:
        return [(c.name, True) for c in checks]
    t0 = time.monotonic()
    verdicts = {}
    with contextlib.ExitStack() as stack:
        session = Session(node, stack)
        jobs, owners = [], {}
        for c in checks:
            if c.command:
                continue
            try:
                mine = c.prepare(session)
            except CheckFailed as exc:
                verdicts[c.name] = (False, str(exc))
                continue
            jobs += mine
            owners[c.name] = [j["label"] for j in mine]
        commands = {c.name: [] for c in checks if c.command}
        threads = [threading.Thread(target=_run_command, args=(c, commands[c.name])) for c in checks
                   if c.command]
        for t in threads:
            t.start()
        results = _run_jobs(node, jobs, title) if jobs else {}
        for t in threads:
            t.join()
        for c in checks:
            if c.command:
                ran = commands[c.name] or [False, "did not run"]
                verdicts[c.name] = (ran[0], ran[1])
            elif c.name not in verdicts:
                missing = [label for label in owners[c.name] if label not in results]
                verdicts[c.name] = (False, f"no result from {', '.join(missing)}") if missing else _judged(c, results)
    for c in checks:
        ok, summary = verdicts[c.name]
        print(f"{title}: {'ok    ' if ok else 'FAILED'} {c.name} — {summary}", flush=True)
    print(f"{title}: {sum(ok for ok, _ in verdicts.values())} of {len(checks)} checks passed "
          f"in {time.monotonic() - t0:.1f} s", flush=True)
    return [(c.name, verdicts[c.name][0]) for c in checks]


def linked_tree(root, html=HTML, folder="notebooks"):
    """A copy of the build under ``root`` that links every entry of ``html`` but ``folder``, whose
    entries are links one by one: a page of ``folder`` can be replaced without touching the build.
    """
    for entry in html.iterdir():
        if entry.name != folder:
            os.symlink(entry, root / entry.name)
    (root / folder).mkdir()
    for f in (html / folder).iterdir():
        os.symlink(f, root / folder / f.name)
    return root
