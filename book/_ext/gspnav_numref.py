"""Sphinx extension: a ``{numref}`` unpickles the page it points to once a build, not once a reference.

Sphinx 7.4 resolves each ``{numref}`` by unpickling the whole doctree of the target page
(``StandardDomain._resolve_numref_xref`` → ``env.get_doctree``) only to read one node of it: the
book's 90 references into other chapters unpickled 1–2 MB doctrees 159 times per build (a known
cost upstream: sphinx-doc/sphinx#12883).  This extension keeps, for the numref lookups only, the
doctree unpickled from the bytes Sphinx has cached for the page (:func:`doctree_for_numref`); it is
read, never changed, and it is unpickled again as soon as Sphinx's cached bytes for the page are
replaced.  Every other caller of ``env.get_doctree`` (the writers, which change what they get)
still gets a fresh copy.
"""

from sphinx.domains.std import StandardDomain


def doctree_for_numref(env, memo, docname, get_doctree=None):
    """The doctree of ``docname`` for reading one of its nodes: ``memo``'s copy while Sphinx's cached
    bytes of that page are the ones it was unpickled from, else ``get_doctree(docname)`` (default
    ``env.get_doctree``; kept)."""
    held = memo.get(docname)
    serialised = env._pickled_doctree_cache.get(docname)
    if held is not None and serialised is not None and held[0] is serialised:
        return held[1]
    doctree = (get_doctree or env.get_doctree)(docname)     # reads the file into the cache if needed
    memo[docname] = (env._pickled_doctree_cache.get(docname), doctree)
    return doctree


class NumrefOnceDomain(StandardDomain):
    """Sphinx's standard domain, its ``{numref}`` lookups reading each target page's doctree once."""

    def _resolve_numref_xref(self, env, fromdocname, builder, typ, target, node, contnode):
        memo = self.__dict__.setdefault("_gspnav_numref_doctrees", {})   # this build's domain object
        plain = env.get_doctree
        env.get_doctree = lambda docname: doctree_for_numref(env, memo, docname, plain)
        try:
            return super()._resolve_numref_xref(env, fromdocname, builder, typ, target, node, contnode)
        finally:
            del env.get_doctree                           # the class's method again


def setup(app):
    app.add_domain(NumrefOnceDomain, override=True)
    return {"parallel_read_safe": True, "parallel_write_safe": True}

