"""What the headless-Chromium checks need, found once (used by check_offline_render, check_dashboard).

Chromium comes from Debian (``/usr/bin/chromium`` or ``$CHROMIUM``), Node.js from the machine,
playwright-core from npm (``tools/browser/package-lock.json``; no browser download).  Without
Chromium or Node.js a check is skipped with a message, unless ``CI`` is set: then it fails,
because ``.ci/run`` installs both.
"""

import os
import shutil
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BROWSER_DIR = ROOT / "tools" / "browser"


def find_node(check_name):
    """Path of ``node`` when Chromium and Node.js are present, else ``None`` (skip).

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
        if not (BROWSER_DIR / "node_modules" / "playwright-core").exists():
            subprocess.run(["npm", "ci", "--no-audit", "--no-fund"], cwd=BROWSER_DIR, check=True)
        return node
    msg = f"{check_name}: needs {chromium} and node (apt-get install chromium nodejs)"
    if os.environ.get("CI"):
        print(msg + " — failing under CI", flush=True)
        raise SystemExit(1)
    print(msg + " — skipped", flush=True)
    return None


#: Exit code of the browser scripts when Chromium itself failed (tools/browser/common.mjs).
CHROMIUM_FAILED = 4


def run_once_more_if_chromium_failed(cmd, label, **kw):
    """``subprocess.run(cmd, **kw)``, repeated once if it exits with :data:`CHROMIUM_FAILED`.

    A crashed renderer says nothing about the page under test; a page that fails its check
    fails the same way twice, so nothing else is retried.
    """
    run = subprocess.run(cmd, **kw)
    if run.returncode == CHROMIUM_FAILED:
        print(f"{label}: Chromium failed, not the page; running the check once more", flush=True)
        run = subprocess.run(cmd, **kw)
    return run
