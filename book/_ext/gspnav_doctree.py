"""Sphinx extension: a page's doctree is pickled without the build environment.

``{automodule}`` in a MyST page parses each docstring as reStructuredText in a document of its
own (MyST's nested parse); the nodes it returns keep that document, whose settings hold the whole
build environment.  Sphinx clears the environment from the page's own document before it pickles
the page (``Builder.write_doctree``), not from those: each API page's doctree carried a copy of the
environment, the exercise registry's notebook doctrees and their slider frames with it (1.7 MB
per API page in a fresh build, 9–10 MB after a few rebuilds, for pages of 600 nodes), and every
build unpickled them again.  On ``doctree-read`` (before the page is pickled) :func:`rehome` makes
every node of the page belong to the page's document; nothing the page shows changes.
"""


def rehome(app, doctree):
    """Make every node of ``doctree`` belong to ``doctree``: a node that kept the document of a
    nested parse gets its document from its parent again (``node.document`` is the page's)."""
    moved = 0
    for node in doctree.findall():
        if getattr(node, "_document", None) is not None and node._document is not doctree:
            node._document = None
            moved += 1
    return moved


def setup(app):
    app.connect("doctree-read", rehome)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
