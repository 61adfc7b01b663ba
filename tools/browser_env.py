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
