"""The package's one-way data flow (CONTRIBUTING): a module imports only modules to its left."""

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "gspnav"

#: The data flow, left to right (``generated`` is emitted code that imports numpy only, so it sits at
#: the start: gravity uses its gradient; ``derive`` writes it).
ORDER = ["checks", "units", "listing_constants", "readonly", "tables", "generated", "io", "cli", "earth", "gravity", "navigation", "flight", "vehicle",
         "trajectory", "telemetry", "errors", "derivation", "derive", "influence", "closed_forms", "injection", "kalman",
         "correction", "prepared", "scenarios", "observability", "manoeuvre", "montecarlo", "campaign", "aiding", "plots",
         "widgets", "static_widgets", "linear_export", "errata", "figures"]


def _gspnav_imports(path):
    """Names of the gspnav modules a file imports, anywhere in it (also inside functions)."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "gspnav":
            parts = node.module.split(".")
            if len(parts) > 1:
                out.add(parts[1])
            else:
                out.update(a.name.split(".")[0] for a in node.names)
        elif isinstance(node, ast.Import):
            out.update(a.name.split(".")[1] for a in node.names if a.name.startswith("gspnav."))
    return out


#: Subpackages whose modules are checked as ``package.module`` (``__init__`` as ``package``); a
#: subpackage has one place in ORDER and its modules may import each other (not ``generated``).
SUBPACKAGES = ("generated", "errata", "figures", "aiding", "plots")


def _modules():
    mods = {p.stem: p for p in SRC.glob("*.py") if p.stem not in ("__init__", "__main__")}
    for pkg in SUBPACKAGES:
        mods.update({pkg if p.stem == "__init__" else f"{pkg}.{p.stem}": p for p in (SRC / pkg).glob("*.py")})
    return mods


def test_every_module_has_a_place_in_the_flow():
    top = {m.split(".")[0] for m in _modules()}
    assert top <= set(ORDER), f"modules missing from ORDER: {sorted(top - set(ORDER))}"


@pytest.mark.parametrize("name", sorted(_modules()))
def test_imports_only_go_left(name):
    here = ORDER.index(name.split(".")[0])
    for target in _gspnav_imports(_modules()[name]):
        assert target in ORDER, f"{name} imports unknown gspnav.{target}"
        if target == name.split(".")[0] and not name.startswith("generated"):
            continue                                          # within its own subpackage
        if name.startswith("generated"):
            pytest.fail(f"generated code must import numpy only, {name} imports gspnav.{target}")
        assert ORDER.index(target) < here, f"{name} imports gspnav.{target}, which is downstream of it"


def test_public_module_constants_are_read_only():
    """No module hands out a writable array, dict, list or set as a public constant (issue 11)."""
    import importlib
    import pkgutil

    import numpy as np

    import gspnav
    bad = []
    for m in pkgutil.walk_packages(gspnav.__path__, "gspnav."):
        if m.name.endswith("__main__"):
            continue
        for k, v in vars(importlib.import_module(m.name)).items():
            if k.startswith("_"):
                continue
            if (isinstance(v, np.ndarray) and v.flags.writeable) or isinstance(v, (dict, list, set)):
                bad.append(f"{m.name}.{k}")
    assert bad == []
