"""Sizes of the package's modules and functions (the architecture issue: "module and function sizes").

Limits, over every module under ``src/gspnav`` except the emitted code of ``model/generated/``:

* a module has at most :data:`MAX_MODULE_LINES` lines (physical lines of the file, everything
  counted), and at most :data:`MAX_LONG_MODULES` modules have more than :data:`LONG_MODULE_LINES`;
* a function (or method, at any depth) has at most :data:`MAX_FUNCTION_CODE_LINES` *code lines*.

The code lines of a function (:func:`function_code_lines`)
-----------------------------------------------------------
A line of the function's extent (from its first decorator to the end of its last statement)
counts when it holds part of a statement or expression of the function: its decorators, its
``def`` header (name, arguments, defaults, annotations, over as many lines as it takes) and every
statement of its body, a multi-line statement or expression counting on every line it spans
(a call's closing ``)``, a continuation line, the lines of a multi-line string that is not a
docstring, a lone ``else:`` or ``finally:`` inside the compound statement it belongs to).  It does
not count when it is

* blank, or holds a comment only (also inside a bracketed expression): a line counts only if
  :mod:`tokenize` finds a token on it other than a comment, a newline or an indentation;
* part of a docstring — the string that is the first statement of the function, or of a function
  or class nested in it — unless another statement also starts on that line.

A nested function's code lines count for the function that contains it too (it is code of that
function), and the nested function is checked on its own.  Run ``python tests/test_sizes.py`` for
the table of the largest modules and functions.
"""

import ast
import io
import tokenize
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "gspnav"
#: Folders below ``src/gspnav`` left out: the emitted code, and the link to the data.
EXCLUDED = ("model/generated", "data")

MAX_MODULE_LINES = 700
LONG_MODULE_LINES = 600
MAX_LONG_MODULES = 3
MAX_FUNCTION_CODE_LINES = 100

_NOT_CODE = {tokenize.COMMENT, tokenize.NL, tokenize.NEWLINE, tokenize.INDENT, tokenize.DEDENT,
             tokenize.ENCODING, tokenize.ENDMARKER}
_DEFS = (ast.FunctionDef, ast.AsyncFunctionDef)


def _token_lines(source):
    """Line numbers (1-based) that carry a token other than a comment, a newline or an indentation."""
    lines = set()
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type not in _NOT_CODE:
            lines.update(range(tok.start[0], tok.end[0] + 1))
    return lines


def _docstring(node):
    """The docstring statement of a module, class or function, or ``None``."""
    body = node.body if isinstance(node, (ast.Module, ast.ClassDef, *_DEFS)) else None
    if (body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant)
            and isinstance(body[0].value.value, str)):
        return body[0]
    return None


def function_code_lines(source):
    """Code lines of every function of ``source`` (module docstring rule).

    Parameters
    ----------
    source : str
        Python source of one module.

    Returns
    -------
    list of (str, int, int)
        ``(qualified name, line of the def, code lines)`` in the order of the source; nested
        functions and methods are named ``outer.inner``, ``Class.method``.
    """
    tree = ast.parse(source)
    code = _token_lines(source)
    docs = [d for d in map(_docstring, ast.walk(tree)) if d is not None]
    doc_ids = {id(d) for d in docs}
    starts = {n.lineno for n in ast.walk(tree) if isinstance(n, ast.stmt) and id(n) not in doc_ids}
    doc_only = {ln for d in docs for ln in range(d.lineno, d.end_lineno + 1)} - starts
    out = []

    def visit(node, prefix):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (*_DEFS, ast.ClassDef)):
                name = f"{prefix}{child.name}"
                if isinstance(child, _DEFS):
                    first = min([d.lineno for d in child.decorator_list] + [child.lineno])
                    lines = {ln for ln in range(first, child.end_lineno + 1) if ln in code} - doc_only
                    out.append((name, child.lineno, len(lines)))
                visit(child, name + ".")
            else:
                visit(child, prefix)

    visit(tree, "")
    return sorted(out, key=lambda row: row[1])


def _modules():
    """``{dotted module name: path}`` of the modules checked (``__init__`` named as its package)."""
    out = {}
    for p in sorted(SRC.rglob("*.py")):
        rel = p.relative_to(SRC)
        if "__pycache__" in rel.parts or any(rel.as_posix().startswith(e + "/") for e in EXCLUDED):
            continue
        parts = rel.with_suffix("").parts
        parts = parts[:-1] if parts[-1] == "__init__" else parts
        out[".".join(("gspnav",) + parts)] = p
    return out


def module_sizes():
    """``{module: number of lines}`` of every module checked, largest first."""
    sizes = {m: len(p.read_text(encoding="utf-8").splitlines()) for m, p in _modules().items()}
    return dict(sorted(sizes.items(), key=lambda kv: -kv[1]))


def function_sizes():
    """``[(module.function, code lines)]`` of every function of every module checked, largest first."""
    rows = [(f"{m}.{name}", n) for m, p in _modules().items()
            for name, _, n in function_code_lines(p.read_text(encoding="utf-8"))]
    return sorted(rows, key=lambda row: -row[1])


# ----------------------------------------------------------------------------- the rule itself
_EXAMPLE = '''
import numba


@numba.njit(cache=True)
def f(a,
      b=(1,
         2)):
    """Docstring: not counted,

    however long.
    """
    # a comment: not counted

    x = [a,        # counted (the list spans this line)
         # a comment inside the brackets: not counted
         b]
    if x:
        y = 1
    else:
        y = 2
    s = """a string that is not a docstring:

    every line counted"""

    def g():
        """Nested docstring: not counted."""
        return y
    return g, s
'''


def test_the_counting_rule():
    rows = {name: (line, n) for name, line, n in function_code_lines(_EXAMPLE)}
    # decorator 1, header 3, x = [...] 2 (its comment line not), if/else 4, s 3, def g + return 2, return 1
    assert rows["f"] == (6, 1 + 3 + 2 + 4 + 3 + 2 + 1)
    assert rows["f.g"] == (26, 2)
    one_line = function_code_lines('def h(): return 1\n\n\nclass C:\n    """Doc."""\n\n    def m(self):\n'
                                   '        """Doc."""; return 2\n')
    assert one_line == [("h", 1, 1), ("C.m", 7, 2)]      # a docstring line that also starts a statement counts


def test_the_modules_are_found():
    mods = _modules()
    assert "gspnav.model.injection" in mods and "gspnav" in mods
    assert not any(m.startswith("gspnav.model.generated") or m.startswith("gspnav.data") for m in mods)


# ----------------------------------------------------------------------------- the limits
def test_no_module_is_too_long():
    sizes = module_sizes()
    too_long = {m: n for m, n in sizes.items() if n > MAX_MODULE_LINES}
    long = {m: n for m, n in sizes.items() if n > LONG_MODULE_LINES}
    report = ", ".join(f"{m} ({n})" for m, n in long.items())
    assert not too_long, f"modules over {MAX_MODULE_LINES} lines: {too_long}; all over {LONG_MODULE_LINES}: {report}"
    assert len(long) <= MAX_LONG_MODULES, f"{len(long)} modules over {LONG_MODULE_LINES} lines " \
                                          f"(at most {MAX_LONG_MODULES}): {report}"


def test_no_function_is_too_long():
    over = [(name, n) for name, n in function_sizes() if n > MAX_FUNCTION_CODE_LINES]
    assert over == [], f"functions over {MAX_FUNCTION_CODE_LINES} code lines: " + ", ".join(
        f"{name} ({n})" for name, n in over)


if __name__ == "__main__":
    print(f"modules over {LONG_MODULE_LINES} lines (limit {MAX_MODULE_LINES}, at most {MAX_LONG_MODULES} over "
          f"{LONG_MODULE_LINES}):")
    for m, n in module_sizes().items():
        if n > LONG_MODULE_LINES:
            print(f"  {n:5d}  {m}")
    print(f"largest functions (code lines, limit {MAX_FUNCTION_CODE_LINES}):")
    for name, n in function_sizes()[:15]:
        print(f"  {n:5d}  {name}{'   <- over' if n > MAX_FUNCTION_CODE_LINES else ''}")
