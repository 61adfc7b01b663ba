"""Check the book's PDF edition (``make pdf``): every chapter of ``_toc.yml`` in it, in order.

A chapter is found when the PDF's outline (the bookmarks Chromium writes from the headings) has
an entry with its title, numbered as the book numbers it ("6. Injection and correction"; the root
page unnumbered), and the text of the page that entry points to contains the title as well.  The
chapters' first pages must increase in the order of ``_toc.yml``, so that every chapter has at
least one page of its own; a chapter's pages are counted up to the next chapter's first page.
The titles come from the sources: a Markdown page's first ``# `` heading, a notebook's in its
first Markdown cell.  Texts are compared after Unicode NFKC (the ligatures "ﬂ" and "ﬁ" of the
PDF's text), with typographic quotes and dashes as their ASCII forms (Sphinx's smart quotes),
and without their spaces (the outline's titles lose the space where a heading breaks its line).
Most of the text of the pages read must be printed at 9.5 pt or more (``MIN_TEXT_PT``): the book
prints at 10 pt, and a document shrunk to fit something wider than its pages would print small.

Usage: ``python tools/check_pdf.py [PDF] [--toc _toc.yml]`` (the PDF defaults to
``_build/pdf/gspnav-workbook.pdf``).  Prints one line per chapter (first page, pages) and exits
1, naming the chapters at fault, when one is missing, out of order or has no page.
"""

import argparse
import json
import re
import sys
import unicodedata
from collections import Counter
from pathlib import Path

import pypdf
import yaml

ROOT = Path(__file__).resolve().parents[1]
PDF = ROOT / "_build" / "pdf" / "gspnav-workbook.pdf"
TOC = ROOT / "_toc.yml"
_PLAIN = str.maketrans({"’": "'", "‘": "'", "“": '"', "”": '"', "–": "-", "—": "-", "\u00a0": " "})


def normalize(text):
    """``text`` as compared: NFKC, ASCII quotes and dashes, white space collapsed, stripped."""
    return " ".join(unicodedata.normalize("NFKC", text).translate(_PLAIN).split())


def _spaceless(text):
    # Chromium's outline loses the space where a heading breaks its line ("launchvehicle")
    return text.replace(" ", "")


def source_title(path):
    """The title of a page of the book: the first ``# `` heading of a Markdown file, or of the first
    Markdown cell of a notebook, without its Markdown markup (backticks, emphasis)."""
    if path.suffix == ".ipynb":
        cells = json.loads(path.read_text(encoding="utf-8"))["cells"]
        text = next(("".join(c["source"]) for c in cells if c["cell_type"] == "markdown"), "")
    else:
        text = path.read_text(encoding="utf-8")
    for line in text.splitlines():
        if line.startswith("# "):
            return normalize(re.sub(r"[`*]", "", line[2:]))
    raise ValueError(f"{path}: no '# ' title")


def _source(root, name):
    for suffix in ("", ".md", ".ipynb"):
        path = root / (name + suffix)
        if path.is_file():
            return path
    raise ValueError(f"_toc.yml: no source for {name!r} (.md or .ipynb)")


def toc_titles(toc=TOC):
    """The chapters of a Jupyter Book ``_toc.yml`` in order, as the book titles them: the root page
    unnumbered, then the chapters of every part, numbered on across the parts marked
    ``numbered`` ("1. Notation")."""
    toc = Path(toc)
    spec = yaml.safe_load(toc.read_text(encoding="utf-8"))
    titles = [source_title(_source(toc.parent, spec["root"]))]
    number = 0
    for part in spec.get("parts", []):
        for chapter in part.get("chapters", []):
            title = source_title(_source(toc.parent, chapter["file"]))
            if part.get("numbered"):
                number += 1
                title = f"{number}. {title}"
            titles.append(title)
    return titles


def outline_pages(reader):
    """Every entry of the PDF's outline, nested ones included: a list of (title, page index)."""
    out = []

    def walk(items):
        for item in items:
            if isinstance(item, list):
                walk(item)
            else:
                out.append((normalize(item.title), reader.get_destination_page_number(item)))

    walk(reader.outline)
    return out


def find_chapters(titles, outline, page_text, n_pages):
    """Match chapter ``titles`` (normalized, in order) to an outline.

    Parameters
    ----------
    titles : list of str
        The chapters in the book's order (:func:`toc_titles`).
    outline : list of tuple
        (title, page index) of the PDF's outline entries (:func:`outline_pages`).
    page_text : callable
        The normalized text of a page, from its index.
    n_pages : int
        The number of pages of the PDF.

    Returns
    -------
    rows : list of tuple
        (title, first page index or None, number of pages or None) per chapter.
    problems : list of str
        What is wrong, one line each; empty when every chapter is there, in order, with a page.
    """
    problems, starts, last = [], [], -1
    for title in titles:
        key = _spaceless(title)
        pages = sorted(p for t, p in outline if _spaceless(t) == key and key in _spaceless(page_text(p)))
        after = [p for p in pages if p > last]
        if not pages:
            problems.append(f"{title!r}: no outline entry with this title whose page shows it")
        elif not after:
            problems.append(f"{title!r}: starts on page {pages[0] + 1}, not after the chapter before it "
                            f"(page {last + 1}): no page of its own")
        starts.append(after[0] if after else None)
        last = after[0] if after else last
    rows = []
    for k, (title, start) in enumerate(zip(titles, starts)):
        following = [s for s in starts[k + 1:] if s is not None]
        end = following[0] if following else n_pages
        rows.append((title, start, None if start is None else end - start))
    return rows, problems


#: The least size of the text (pt): the size most of the characters of the chapters' first pages
#: have.  The book prints at 10 pt; Chromium shrinks every page of a document that has something
#: wider than the page (a wide table or signature printed the whole book at 8.8 pt).
MIN_TEXT_PT = 9.5


def text_size_pt(sizes):
    """The size (pt, to 0.1) most characters have, from a ``Counter`` of characters by size."""
    return max(sizes, key=sizes.get) if sizes else None


def check(pdf=PDF, toc=TOC):
    """Read ``pdf`` and match the chapters of ``toc``: (rows, problems, number of pages).  The
    pages read (those the outline points to) must show most of their text at ``MIN_TEXT_PT`` or
    more."""
    reader = pypdf.PdfReader(str(pdf))
    texts, sizes = {}, Counter()

    def count(text, cm, tm, font, size):
        # the size on the page: the font's size times the text and the page matrices' scale
        if text.strip():
            sizes[round(size * tm[0] * cm[0], 1)] += len(text.strip())

    def page_text(index):
        if index not in texts:
            texts[index] = normalize(reader.pages[index].extract_text(visitor_text=count) or "")
        return texts[index]

    rows, problems = find_chapters(toc_titles(toc), outline_pages(reader), page_text, len(reader.pages))
    size = text_size_pt(sizes)
    if size is not None and size < MIN_TEXT_PT:
        problems.append(f"the text is printed at {size} pt, under {MIN_TEXT_PT} pt: the pages were shrunk "
                        "(something wider than the page?)")
    return rows, problems, len(reader.pages)


def report(pdf=PDF, toc=TOC):
    """Check ``pdf`` against ``toc``, printing one line per chapter and one per problem: (exit code,
    the summary line: pages and chapters found)."""
    if not Path(pdf).is_file():
        return 1, f"check_pdf: no {pdf} (make pdf prints it)"
    rows, problems, n_pages = check(pdf, toc)
    for title, start, pages in rows:
        where = "missing" if start is None else f"page {start + 1:4d}, {pages:3d} pages"
        print(f"  {where:>22}  {title}")
    for line in problems:
        print(f"check_pdf: {line}")
    found = sum(start is not None for _, start, _ in rows)
    return (1 if problems else 0), (f"check_pdf: {pdf}: {n_pages} pages, {found} of {len(rows)} chapters found"
                                    f"{'' if problems else ', each with a page of its own'}")


def main(argv=None):
    """The command line: print the chapters' pages, exit 1 on a problem."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("pdf", nargs="?", default=str(PDF), help="the printed book (default %(default)s)")
    parser.add_argument("--toc", default=str(TOC), help="the table of contents (default %(default)s)")
    args = parser.parse_args(argv)
    code, summary = report(args.pdf, args.toc)
    print(summary)
    return code


if __name__ == "__main__":
    sys.exit(main())
