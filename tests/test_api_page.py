"""The API pages (book/api.md and one page per layer, book/api/<layer>.md) document every public
module of the package once, each on its layer's page."""

import pkgutil
import re
from pathlib import Path

import yaml

import gspnav

ROOT = Path(__file__).resolve().parents[1]
#: The layer pages in the order of the table of contents (the stack, lowest first; regen beside).
LAYER_PAGES = ("base", "model", "estimation", "experiments", "errata", "display", "commands", "regen")


def _modules():
    names = {"gspnav"}
    for info in pkgutil.walk_packages(gspnav.__path__, "gspnav."):
        if ".data" not in info.name:
            names.add(info.name)
    return names


def documented():
    """``{module: page}`` of every ``automodule`` section, ``page`` "api" or a layer's name."""
    out = {}
    for page in ("api", *(f"api/{p}" for p in LAYER_PAGES)):
        text = (ROOT / "book" / f"{page}.md").read_text(encoding="utf-8")
        for module in re.findall(r"^\.\. automodule:: (\S+)$", text, flags=re.M):
            assert module not in out, f"{module} documented twice ({out[module]} and {page})"
            out[module] = page
    return out


def page_of(module):
    """The page a module belongs on: its layer's (``gspnav.__main__`` with the commands)."""
    if module == "gspnav":
        return "api"
    layer = "commands" if module == "gspnav.__main__" else module.split(".")[1]
    return f"api/{layer}"


def test_every_module_has_one_automodule_section_on_its_layers_page():
    docs = documented()
    public = {m for m in _modules() if not m.rsplit(".", 1)[-1].startswith("_") or m == "gspnav.__main__"}
    missing = sorted(public - set(docs))
    assert missing == [], f"modules without a section on the API pages: {missing}"
    assert sorted(set(docs) - _modules()) == [], "sections for modules that do not exist"
    misplaced = {m: p for m, p in docs.items() if p != page_of(m)}
    assert misplaced == {}, "modules documented on another layer's page"


def test_every_layer_has_its_page_in_the_table_of_contents_and_in_the_index():
    toc = yaml.safe_load((ROOT / "_toc.yml").read_text("utf-8"))
    api = next(ch for part in toc["parts"] for ch in part["chapters"] if ch["file"] == "book/api")
    assert [s["file"] for s in api["sections"]] == [f"book/api/{p}" for p in LAYER_PAGES]
    layers = {m.split(".")[1] for m in _modules() if m.count(".") >= 1} - {"__main__"}
    assert layers == set(LAYER_PAGES), "a layer without its page, or a page without its layer"
    index = (ROOT / "book" / "api.md").read_text(encoding="utf-8")
    assert [p for p in LAYER_PAGES if f"<api/{p}>`" not in index] == [], "layer pages the index does not link"


def test_the_page_checks_see_a_misplaced_module():
    assert page_of("gspnav.model.flight") == "api/model"
    assert page_of("gspnav.__main__") == "api/commands" and page_of("gspnav") == "api"
    assert page_of("gspnav.display.figures.aiding") != "api/model"
