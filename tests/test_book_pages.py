"""The book's navigation and reference pages: the introduction, the course map, the Sources page, the Voilà page.

* The introduction links every page of the table of contents.
* The course map (``book/course-map.md``, :mod:`gspnav.display.course_map`) lists every chapter in the
  book's order under its title, with the prerequisites its objectives name; its generated parts and
  its image are what the module gives, and the image's text is legible at the column's width.
* The Sources page explains every source name the reference flight's data uses, and no page refers
  to the project's research notes ("soyuz-facts").
* The Voilà page of the dashboard chapter (``tools/jupyter/voila/templates/gspnav``) shows no raw MyST
  and no exercise or solution: the cells that hold directives are tagged ``voila-hide``, and the roles
  of the other cells are turned into their text by the template's ``myst.j2``.
"""

import io
import json
import re
import sys
from pathlib import Path

import jinja2
import matplotlib.image as mpimg
import numpy as np
import yaml

from gspnav.display import course_map
from gspnav.display.workbench import figure_png

ROOT = Path(__file__).resolve().parents[1]
#: Chapters in the table of contents whose lines in the introduction and the course map the lead adds.
PENDING_PAGES = frozenset()
#: Pages still quoting the research notes (the errata register's item 65, owned by the errata chapter).
SOYUZ_FACTS_PENDING = frozenset()
#: The book's column (px) at the reference window width, and the smallest legible text there (px).
COLUMN_PX, MIN_TEXT_PX = 784, 9.0
VOILA_TEMPLATE = ROOT / "tools/jupyter/voila/templates/gspnav"
ROLE = re.compile(r"\{[\w:-]+\}`")


def toc_pages():
    """Every document of the table of contents but its root (a chapter's sections after it), in order,
    with its part's caption."""
    toc = yaml.safe_load((ROOT / "_toc.yml").read_text("utf-8"))
    return [(doc["file"], part["caption"]) for part in toc["parts"] for ch in part["chapters"]
            for doc in (ch, *ch.get("sections", ()))]


def doc_links(text, base):
    """The documents that ``{doc}`` links in ``text`` point to, relative to the book's root."""
    out = []
    for m in re.finditer(r"\{doc\}`(?:[^`<]*<)?([^`>]+)>?`", text):
        target = (Path(base) / m.group(1)).as_posix()
        parts = []
        for p in target.split("/"):
            if p == "..":
                parts.pop()
            elif p not in ("", "."):
                parts.append(p)
        out.append("/".join(parts))
    return out


def cells(doc):
    return json.loads((ROOT / f"{doc}.ipynb").read_text("utf-8"))["cells"]


def source(cell):
    return "".join(cell["source"])


# ------------------------------------------------------------------------------------ introduction
def test_the_introduction_links_every_page():
    linked = set(doc_links((ROOT / "book/intro.md").read_text("utf-8"), "book"))
    missing = [doc for doc, _ in toc_pages() if doc not in linked and doc not in PENDING_PAGES]
    assert missing == []


def test_the_link_reader_resolves_relative_targets():
    assert doc_links("{doc}`../notebooks/aiding` and {doc}`the map <course-map>`", "book") == [
        "notebooks/aiding", "book/course-map"]


# -------------------------------------------------------------------------------------- course map
def test_the_course_map_lists_every_chapter_in_the_books_order():
    chapters = [doc for doc, part in toc_pages() if part != "Using the workbook" and doc not in PENDING_PAGES]
    assert [c.doc for c in course_map.CHAPTERS] == chapters


def test_each_chapter_needs_what_its_objectives_name_first():
    for c in course_map.CHAPTERS:
        if not c.doc.startswith("notebooks/"):
            continue
        head = "\n".join(source(x) for x in cells(c.doc)[:3] if x["cell_type"] == "markdown")
        assert head.splitlines()[0].startswith(f"# {c.title}"), c.doc
        sentence = re.search(r"You need first:?\**:?(.*?)(\n```|\n\n)", head, re.S)
        named = doc_links(sentence.group(1), "notebooks") if sentence else []
        if named:      # a chapter that names its prerequisites in words only is not checked
            assert sorted(named) == sorted(c.needs), c.doc


def test_the_graph_draws_each_need_once_and_the_table_lists_them_all():
    mc = course_map.chapter("notebooks/montecarlo")
    assert course_map.direct_needs(mc) == ("notebooks/observability",)
    table = course_map.chapters_markdown()
    assert table.count("\n") == len(course_map.CHAPTERS) + 2
    assert f"**{sum(c.hours for c in course_map.CHAPTERS):g}**" in table


def test_the_course_map_page_and_image_are_generated():
    page = (ROOT / course_map.PAGE).read_text("utf-8")
    assert page == course_map.page_with(page, course_map.blocks()), "python -c 'from gspnav.display import " \
        "course_map; course_map.write(\".\")' regenerates the page"
    stored = mpimg.imread(ROOT / course_map.IMAGE)
    built = mpimg.imread(io.BytesIO(figure_png(course_map.graph(), dpi=course_map.GRAPH_DPI)))
    assert stored.shape == built.shape
    assert np.abs(stored - built).mean() < 0.01


def test_the_graph_is_legible_at_the_column_width():
    width_px = course_map.GRAPH_SIZE_IN[0] * course_map.GRAPH_DPI
    text_px = course_map.GRAPH_FONT_PT / 72 * course_map.GRAPH_DPI * min(1.0, COLUMN_PX / width_px)
    assert text_px >= MIN_TEXT_PX


def test_every_lab_states_its_conditions():
    for lab in course_map.labs():
        assert lab.conditions.startswith("flight csv-") and lab.expected
        assert all(course_map.chapter(d) for d in lab.after)


# ------------------------------------------------------------------------------------------ sources
#: The short source names of data/reference_flight.json (each explained on the Sources page).
SOURCE_NAMES = ("Orbitlab", "SpaceBallistics", "SB", "CSG", "Arianespace", "StarSem", "Starsem", "TASS15",
                "SoyCOM", "RSW1", "russianspaceweb", "NASA", "PMS1", "Roscosmos", "Energomash", "KBKhA",
                "LPRE.DE", "Kravchenko", "Wikipedia", "jarautaspace", "Braeunig", "EPSG:7054", "gnss-sdr",
                "RTKLIB", "GOST 4401-81", "PZ-90", "ASSUMPTION", "CHOICE")


def test_the_sources_page_explains_every_source_name_of_the_data():
    data = (ROOT / "data/reference_flight.json").read_text("utf-8")
    page = (ROOT / "book/sources.md").read_text("utf-8")
    assert [n for n in SOURCE_NAMES if n not in data] == [], "a name the data no longer uses"
    assert [n for n in SOURCE_NAMES if n not in page] == []


def test_no_page_refers_to_the_research_notes():
    pages = sorted(ROOT.glob("notebooks/*.ipynb")) + sorted(ROOT.glob("book/*.md"))
    quoting = {p.relative_to(ROOT).as_posix() for p in pages if "soyuz-facts" in p.read_text("utf-8")}
    assert quoting <= SOYUZ_FACTS_PENDING


# ------------------------------------------------------------------------------------------- Voilà
def plain(text):
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(VOILA_TEMPLATE))
    return str(env.get_template("myst.j2").module.plain(text))


def test_the_myst_filter_keeps_the_text_of_each_role():
    text = ("the {term}`GNSS` fix, {doc}`Injection and correction <injection_correction>`, {doc}`../book/explorer`,"
            " {py:func}`gspnav.display.workbench.render`, {numref}`fig-x` and `code`")
    assert plain(text) == ("the GNSS fix, Injection and correction, explorer, `gspnav.display.workbench.render`, "
                           "fig x and `code`")


def test_the_voila_page_shows_no_raw_myst_and_no_solution():
    nb = cells("notebooks/dashboard")
    hidden = ["voila-hide" in c["metadata"].get("tags", []) for c in nb]
    inside = False
    for c, hide in zip(nb, hidden):
        text = source(c)
        inside = inside or "{solution-start}" in text
        assert hide or not inside, "a solution cell shown in Voilà"
        if "{solution-end}" in text:
            inside = False
        if c["cell_type"] == "markdown" and not hide:
            shown = plain(text)
            assert not ROLE.search(shown) and "```{" not in shown and not re.search(r"^\(.*\)=$", shown, re.M)
        if c["cell_type"] == "markdown" and ("```{" in text or ":::" in text):
            assert hide, "a directive shown raw in Voilà"
    index = (VOILA_TEMPLATE / "index.html.j2").read_text("utf-8")
    assert "import 'myst.j2'" in index and index.count("'voila-hide' not in cell.metadata") == 2


def test_a_numref_target_page_is_unpickled_once_while_its_bytes_stay():
    """book/_ext/gspnav_numref.py: the numref lookups unpickle a page once a build; a page whose
    cached bytes Sphinx replaced is unpickled again; other pages are their own."""
    import pickle
    sys.path.insert(0, str(ROOT / "book" / "_ext"))
    try:
        import gspnav_numref
    finally:
        sys.path.remove(str(ROOT / "book" / "_ext"))

    class Env:
        def __init__(self):
            self._pickled_doctree_cache, self.loads = {}, []

        def get_doctree(self, docname):
            self._pickled_doctree_cache.setdefault(docname, pickle.dumps({"page": docname}))
            self.loads.append(docname)
            return pickle.loads(self._pickled_doctree_cache[docname])

    env, memo = Env(), {}
    first = gspnav_numref.doctree_for_numref(env, memo, "a")
    assert gspnav_numref.doctree_for_numref(env, memo, "a") is first and env.loads == ["a"]
    assert gspnav_numref.doctree_for_numref(env, memo, "b") == {"page": "b"} and env.loads == ["a", "b"]
    env._pickled_doctree_cache["a"] = pickle.dumps({"page": "a", "changed": True})
    assert gspnav_numref.doctree_for_numref(env, memo, "a") == {"page": "a", "changed": True}
    assert env.loads == ["a", "b", "a"]


def test_a_page_is_pickled_without_the_document_of_a_nested_parse():
    """book/_ext/gspnav_doctree.py: a node that kept the document of a nested parse (whose settings
    hold the build environment) belongs to the page's document after ``doctree-read``, and the
    page pickles without what that other document held."""
    import pickle

    from docutils import frontend, nodes, utils
    from docutils.parsers.rst import Parser
    sys.path.insert(0, str(ROOT / "book" / "_ext"))
    try:
        import gspnav_doctree
    finally:
        sys.path.remove(str(ROOT / "book" / "_ext"))

    def document():
        return utils.new_document("page", frontend.get_default_settings(Parser))

    page, nested = document(), document()
    nested.settings.env = {"environment": "x" * 100_000}      # what the build environment stands for
    para = nodes.paragraph(text="from a docstring")
    page += para
    para.document = nested                          # as MyST's nested parse leaves it
    assert para.document is nested and len(pickle.dumps(page)) > 100_000
    assert gspnav_doctree.rehome(None, page) == 1
    assert para.document is page and len(pickle.dumps(page)) < 10_000
    assert gspnav_doctree.rehome(None, page) == 0
