"""The API page (book/api.md) documents every public module of the package, once."""

import pkgutil
import re
from pathlib import Path

import gspnav

ROOT = Path(__file__).resolve().parents[1]


def _modules():
    names = {"gspnav"}
    for info in pkgutil.walk_packages(gspnav.__path__, "gspnav."):
        if ".data" not in info.name:
            names.add(info.name)
    return names


def test_every_module_has_one_automodule_section():
    text = (ROOT / "book" / "api.md").read_text(encoding="utf-8")
    documented = re.findall(r"^\.\. automodule:: (\S+)$", text, flags=re.M)
    assert len(documented) == len(set(documented)), "a module documented twice"
    public = {m for m in _modules() if not m.rsplit(".", 1)[-1].startswith("_") or m == "gspnav.__main__"}
    missing = sorted(public - set(documented))
    assert missing == [], f"modules without a section on the API page: {missing}"
    assert sorted(set(documented) - _modules()) == [], "sections for modules that do not exist"
