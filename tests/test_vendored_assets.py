"""The vendored uPlot of the book's explorer page (book/_static/vendor/uplot) and the Sphinx
extension that copies it (book/_ext/gspnav_linear.py): the book build needs Python only."""

import ast
import hashlib
import importlib.util
import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
VENDOR = ROOT / "book" / "_static" / "vendor" / "uplot"
EXT = ROOT / "book" / "_ext" / "gspnav_linear.py"
BANNER = re.compile(r"/\*! https://github\.com/leeoniya/uPlot \(v(\d+\.\d+\.\d+)\) \*/")


@pytest.fixture(scope="module")
def ext():
    spec = importlib.util.spec_from_file_location("gspnav_linear_under_test", EXT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _note():
    return (VENDOR / "README.md").read_text(encoding="utf-8")


def test_the_vendored_files_exist_and_the_extension_reads_them(ext):
    assert ext.UPLOT == VENDOR
    for name in (*ext.VENDORED, "README.md"):
        assert (VENDOR / name).is_file() and (VENDOR / name).stat().st_size > 0, name
    assert ext._uplot() == VENDOR
    licence = (VENDOR / "LICENSE").read_text(encoding="utf-8")
    assert licence.startswith("The MIT License") and "Leon Sorokin" in licence


def test_the_version_note_is_the_version_of_the_file():
    head = (VENDOR / "uPlot.iife.min.js").read_text(encoding="utf-8")[:200]
    banner = BANNER.match(head)
    assert banner, f"no uPlot version banner at the start of uPlot.iife.min.js: {head[:80]!r}"
    noted = re.match(r"uPlot (\d+\.\d+\.\d+) ", _note())
    assert noted, "the first line of README.md names the version ('uPlot X.Y.Z ...')"
    assert noted.group(1) == banner.group(1)
    assert f"uplot@{banner.group(1)}" in _note()


def test_the_noted_hashes_are_the_files():
    hashes = dict((name, h) for h, name in re.findall(r"`([0-9a-f]{64})  ([\w.]+)`", _note()))
    assert set(hashes) == {"uPlot.iife.min.js", "uPlot.min.css"}
    for name, h in hashes.items():
        assert hashlib.sha256((VENDOR / name).read_bytes()).hexdigest() == h, name


def test_the_extension_calls_no_npm():
    tree = ast.parse(EXT.read_text(encoding="utf-8"))
    imported = {a.name.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    imported |= {n.module.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    # no subprocess, os or the like: copying files and the package's export are all it does
    assert imported <= {"shutil", "pathlib", "gspnav"}, imported
    strings = [n.value for n in ast.walk(tree) if isinstance(n, ast.Constant) and isinstance(n.value, str)]
    assert not [s for s in strings if re.search(r"\b(npm|npx|node)\b", s)], "a string names npm or node"
    calls = [ast.unparse(n.func) for n in ast.walk(tree) if isinstance(n, ast.Call)]
    assert not [c for c in calls if c.startswith(("subprocess", "os.system", "os.popen"))], calls


def test_the_page_loads_what_the_extension_writes(ext):
    page = (ROOT / "book" / "explorer.md").read_text(encoding="utf-8")
    loaded = set(re.findall(r'(?:src|href)="\.\./_static/gspnav/([^"]+)"', page))
    written = set(ext.OWN) | set(ext.VENDORED.values()) | {"gspnav-linear-data.js"}
    assert {"uPlot.iife.min.js", "uPlot.min.css"} <= loaded <= written


def test_uplot_is_not_also_an_npm_dependency():
    # one copy only: the browser tests' npm packages (tools/browser) do not pin a second uPlot
    for name in ("package.json", "package-lock.json"):
        assert "uplot" not in json.dumps(json.loads((ROOT / "tools" / "browser" / name).read_text())).lower()
