"""The check of the book's PDF edition (tools/check_pdf.py) on small PDFs made here: matplotlib
writes the pages' text (PDF core fonts, so that pypdf reads it back; they have no ligatures,
the PDFs Chromium prints have: test_normalize), pypdf adds the outline that
Chromium writes from the headings.  No book build and no browser needed."""

import importlib.util
import json
from pathlib import Path

import matplotlib
import pypdf
import pytest
from matplotlib.backends.backend_pdf import PdfPages
from matplotlib.figure import Figure

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("check_pdf", ROOT / "tools" / "check_pdf.py")
check_pdf = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(check_pdf)


def make_pdf(path, pages, outline, size_pt=10):
    """A PDF with one page per list of text lines of ``pages`` (at ``size_pt``) and the (title, page
    index) entries of ``outline`` as its bookmarks."""
    plain = path.with_suffix(".plain.pdf")
    with matplotlib.rc_context({"pdf.use14corefonts": True}), PdfPages(plain) as out:
        for lines in pages:
            fig = Figure(figsize=(8.27, 11.69))
            for k, line in enumerate(lines):
                fig.text(0.1, 0.9 - 0.05 * k, line, fontsize=size_pt)
            out.savefig(fig)
    writer = pypdf.PdfWriter(clone_from=str(plain))
    for title, page in outline:
        writer.add_outline_item(title=title, page_number=page)
    writer.write(str(path))
    return path


def write_book(tmp_path):
    """A small book: a root page, a numbered part (Markdown and notebook) and an unnumbered one."""
    (tmp_path / "intro.md").write_text("# The book\n\nText.\n", encoding="utf-8")
    (tmp_path / "one.md").write_text("(label)=\n# The `first` flight\n", encoding="utf-8")
    cells = [{"cell_type": "code", "source": ["# not a title\n"]},
             {"cell_type": "markdown", "source": ["# The thesis's figures\n", "\n", "More.\n"]}]
    (tmp_path / "two.ipynb").write_text(json.dumps({"cells": cells}), encoding="utf-8")
    (tmp_path / "api.md").write_text("# API reference\n", encoding="utf-8")
    toc = """format: jb-book
root: intro
parts:
  - caption: Numbered
    numbered: true
    chapters:
      - file: one
      - file: two
  - caption: Plain
    chapters:
      - file: api
"""
    (tmp_path / "_toc.yml").write_text(toc, encoding="utf-8")
    return tmp_path / "_toc.yml"


TITLES = ["The book", "1. The first flight", "2. The thesis's figures", "API reference"]


def test_titles_from_the_sources_numbered_as_the_book_numbers_them(tmp_path):
    assert check_pdf.toc_titles(write_book(tmp_path)) == TITLES


def test_normalize_reads_the_pdf_text_as_the_source_writes_it():
    # the ligature of a PDF's text, Sphinx's smart quote, a line break inside a long title
    text = "The \ufb02ight of the thesis\u2019s\n  figures "
    assert check_pdf.normalize(text) == "The flight of the thesis's figures"


def test_a_complete_book_passes_with_the_pages_of_every_chapter(tmp_path, capsys):
    toc = write_book(tmp_path)
    pages = [["The book", "Contents", "1. The first flight", "2. The thesis\u2019s figures", "API reference"],
             ["1. The first flight", "text"], ["more text"], ["2. The thesis\u2019s figures"],
             ["API reference", "1 / 5"]]
    # Chromium's outline drops the space where a heading breaks its line
    outline = [("The book", 0), ("1. The first flight", 1), ("2. The thesis\u2019sfigures", 3), ("API reference", 4)]
    pdf = make_pdf(tmp_path / "book.pdf", pages, outline)
    rows, problems, n = check_pdf.check(pdf, toc)
    assert problems == [] and n == 5
    assert rows == [("The book", 0, 1), ("1. The first flight", 1, 2), ("2. The thesis's figures", 3, 1),
                    ("API reference", 4, 1)]
    assert check_pdf.main([str(pdf), "--toc", str(toc)]) == 0
    assert "4 of 4 chapters found, each with a page of its own" in capsys.readouterr().out


@pytest.mark.parametrize("case", ["missing", "same page", "not on its page", "out of order"])
def test_a_chapter_missing_or_without_a_page_of_its_own_fails(tmp_path, case, capsys):
    toc = write_book(tmp_path)
    pages = [["The book"], ["1. The first flight"], ["2. The thesis's figures"], ["API reference"]]
    outline = [("The book", 0), ("1. The first flight", 1), ("2. The thesis's figures", 2), ("API reference", 3)]
    if case == "missing":
        pages[2], outline[2] = ["other text"], ("Something else", 2)
    elif case == "same page":
        pages[1].append("2. The thesis's figures")
        outline[2] = ("2. The thesis's figures", 1)
    elif case == "not on its page":
        outline[3] = ("API reference", 2)
    else:
        outline[1], outline[2] = ("1. The first flight", 2), ("2. The thesis's figures", 1)
        pages[1], pages[2] = pages[2], pages[1]
    pdf = make_pdf(tmp_path / "book.pdf", pages, outline)
    rows, problems, _ = check_pdf.check(pdf, toc)
    assert len(problems) == 1, problems
    bad = {"missing": 2, "same page": 2, "not on its page": 3, "out of order": 2}[case]
    assert problems[0].startswith(repr(TITLES[bad]))
    assert rows[bad][1] is None
    assert check_pdf.main([str(pdf), "--toc", str(toc)]) == 1
    assert f"check_pdf: {problems[0]}" in capsys.readouterr().out


def test_no_pdf_is_a_failure_that_says_how_to_make_it(tmp_path, capsys):
    assert check_pdf.main([str(tmp_path / "none.pdf")]) == 1
    assert "make pdf" in capsys.readouterr().out


def test_a_book_printed_small_fails(tmp_path, capsys):
    """A book shrunk to fit (Chromium prints every page small when one line is wider than the
    page) fails; printed at its size it passes."""
    toc = write_book(tmp_path)
    pages = [["The book"], ["1. The first flight"], ["2. The thesis's figures"], ["API reference"]]
    outline = [("The book", 0), ("1. The first flight", 1), ("2. The thesis's figures", 2), ("API reference", 3)]
    for size_pt, passes in ((9.5, True), (8.8, False)):
        pdf = make_pdf(tmp_path / f"book-{size_pt}.pdf", pages, outline, size_pt=size_pt)
        rows, problems, _ = check_pdf.check(pdf, toc)
        assert all(start is not None for _, start, _ in rows)
        assert (problems == []) is passes, problems
    assert problems == [f"the text is printed at 8.8 pt, under {check_pdf.MIN_TEXT_PT} pt: the pages were "
                        "shrunk (something wider than the page?)"]
