"""Sphinx extension of the book's API page: the package's numpydoc docstrings through napoleon.

``sphinx.ext.napoleon`` turns the numpydoc sections (Parameters, Returns, Raises, Attributes,
See Also, ...) of functions, classes and modules into reST.  Three adjustments, so that the
nitpicky build checks the cross-references the docstrings write and nothing else:

* Types are shown as written (``ndarray, shape (N, 3)``), not as cross-references: numpydoc
  types mix class names with shapes and words, and none of NumPy's names resolve offline.
  An Attributes entry becomes an ``.. attribute::`` (a target for ``:attr:``) whose body starts
  with the type in italics.
* Data, attribute and property docstrings (the package's ``#:`` comments) are left as plain
  reST: napoleon would read the text before their first colon as a type.
* ``|`` outside inline literals and roles is escaped: the docstrings write absolute values and
  norms (``|cos|``, ``max |H|``), never reST substitutions.

Cross-references inside the text (``:func:``, ``:class:``, ``:data:``, ``:mod:``, ``:attr:``)
are left alone and checked by the nitpicky build.
"""

import re

from sphinx.ext.napoleon import Config, NumpyDocstring

#: napoleon's settings for the package's docstrings (numpydoc only; Parameters and Returns as
#: "**name** (*type*) -- description" without cross-referenced types).
CONFIG = Config(
    napoleon_google_docstring=False,
    napoleon_numpy_docstring=True,
    napoleon_use_param=False,
    napoleon_use_rtype=False,
)

#: Inline literals and interpreted text (roles), inside which ``|`` is left as it is.
_LITERAL = re.compile(r"(``.+?``|:?[\w:.-]*`[^`]+`_?)")


class _Docstring(NumpyDocstring):
    def _parse_attributes_section(self, section):
        lines = []
        for name, type_, desc in self._consume_fields():
            lines += [".. attribute:: " + name, ""]
            lines += self._indent(self._format_field("", type_, desc), 3) + [""]
        return lines


def _escape_bars(line):
    if line.lstrip().startswith(("| ", "+-", "+=")):        # a line block or a grid table
        return line
    parts = _LITERAL.split(line)
    return "".join(p if i % 2 else p.replace("|", r"\|") for i, p in enumerate(parts))


def _numpydoc(app, what, name, obj, options, lines):
    lines[:] = [_escape_bars(ln) for ln in lines]
    if what in ("data", "attribute", "property"):
        return
    lines[:] = _Docstring(lines, CONFIG, app, what, name, obj, options).lines()


def _skip_namedtuple_fields(app, what, name, obj, skip, options):
    # A NamedTuple's fields are documented in its Attributes section, not as "Alias for field
    # number N" a second time.
    if (getattr(obj, "__doc__", None) or "").startswith("Alias for field number"):
        return True
    return None


def setup(app):
    app.setup_extension("sphinx.ext.autodoc")
    app.connect("autodoc-process-docstring", _numpydoc)
    app.connect("autodoc-skip-member", _skip_namedtuple_fields)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
