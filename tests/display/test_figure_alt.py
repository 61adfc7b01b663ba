"""Every figure of the registry has a real alternative text, and every figure of the book gets one.

The alternative text lives beside the figure's registry entry
(:attr:`gspnav.display.figures.context.Entry.alt`); the book's build copies it into the ``<img alt>``
of the chapter figure named by the entry's label (``book/_ext/gspnav_alt.py``).  A text fails when
it is empty, is a file path, repeats the figure's caption, or has fewer than :data:`MIN_WORDS` words.
"""

import json
import re
import sys
from pathlib import Path

import pytest
from docutils import nodes
from docutils.frontend import get_default_settings
from docutils.parsers.rst import Parser
from docutils.utils import new_document

from gspnav.display import figures

ROOT = Path(__file__).resolve().parents[2]
#: The fewest words of an alternative text (one real sentence).
MIN_WORDS = 6
FIGURE_ENTRIES = [e for e in figures.FIGURES.values() if e.kind == "figure"]


def _words(text):
    return re.findall(r"\w+", text.lower())


#: A figure directive of a Markdown cell (``{figure}`` or ``{glue:figure}``): its options, its caption.
_FIGURE_DIRECTIVE = re.compile(r"```\{(?:glue:)?figure\}[^\n]*\n((?::[^\n]*\n)*)(.*?)```", re.S)


def _book_figures():
    """``{label: caption}`` of every figure of the chapters: a code cell's (``mystnb.figure.name``)
    and a Markdown cell's figure directive with a ``:name:``."""
    out = {}
    for nb in sorted((ROOT / "notebooks").glob("*.ipynb")):
        for cell in json.loads(nb.read_text(encoding="utf-8"))["cells"]:
            fig = cell.get("metadata", {}).get("mystnb", {}).get("figure")
            if fig and fig.get("name"):
                out[fig["name"]] = fig.get("caption", "")
            if cell["cell_type"] == "markdown":
                for options, caption in _FIGURE_DIRECTIVE.findall("".join(cell["source"])):
                    name = re.search(r"^:name:\s*(\S+)", options, re.M)
                    if name:
                        out[name.group(1)] = " ".join(caption.split())
    return out


def alt_problems(alt, caption):
    """What is wrong with the alternative text ``alt`` of a figure captioned ``caption`` (empty: nothing)."""
    text = (alt or "").strip()
    if not text:
        return ["empty"]
    problems = []
    if re.search(r"\.(png|svg|jpe?g|gif)\b|_images/|\.\./|[0-9a-f]{16,}", text, re.I):
        problems.append("a file path")
    words, cap = _words(text), _words(caption or "")
    if cap and (words == cap or " ".join(words) in " ".join(cap) or " ".join(cap) in " ".join(words)):
        problems.append("the caption repeated")
    if len(words) < MIN_WORDS:
        problems.append(f"{len(words)} words, fewer than {MIN_WORDS}")
    return problems


@pytest.mark.parametrize("entry", FIGURE_ENTRIES, ids=[e.name for e in FIGURE_ENTRIES])
def test_every_registered_figure_has_a_real_alternative_text(entry):
    caption = _book_figures().get(entry.label, entry.description)
    assert alt_problems(entry.alt, caption) == [], f"{entry.name}: alternative text {entry.alt!r}"


def test_every_figure_of_the_book_is_a_registered_figure():
    labels = {e.label for e in FIGURE_ENTRIES}
    assert sorted(set(_book_figures()) - labels) == [], "chapter figures without a registry entry (no alt text)"
    assert len(labels) == len(FIGURE_ENTRIES), "two registry figures share a label"


@pytest.mark.parametrize("alt, bad", [
    ("", "empty"), ("../_images/5c3415b16c04080f1d04969a26306f39.png", "a file path"),
    ("Load factor of the reference flight.", "the caption repeated"), ("a plot of errors", "fewer than"),
])
def test_the_check_fails_each_kind_of_bad_text(alt, bad):
    problems = alt_problems(alt, "Load factor of the reference flight.")
    assert any(bad in p for p in problems), problems
    assert alt_problems("The load factor rises through each stage and drops at staging.",
                        "Load factor of the reference flight.") == []


def test_the_build_writes_the_registry_text_into_the_figure():
    sys.path.insert(0, str(ROOT / "book" / "_ext"))
    try:
        import gspnav_alt
    finally:
        sys.path.remove(str(ROOT / "book" / "_ext"))
    entry = next(e for e in FIGURE_ENTRIES if e.label == "fig-aiding-static-sliders")
    doc = new_document("test", get_default_settings(Parser))
    fig = nodes.figure(ids=[entry.label])
    fig += nodes.image(uri="../_images/x.png", alt="../_images/x.png")
    fig += nodes.raw("", '<img class="gspnav-static-figure" alt="short" src="data:">', format="html")
    doc += fig

    class App:
        pass
    gspnav_alt._set_alt(App(), doc, "notebooks/aiding")
    assert next(iter(doc.findall(nodes.image)))["alt"] == entry.alt
    assert 'alt="short"' not in next(iter(doc.findall(nodes.raw))).astext()
