"""Shared machinery of the command lines (``python -m gspnav figures|montecarlo``).

Every failure of a command is **one line on stderr**, never a traceback:

=========================  ==========  ===========================================================
what                       exit code   line
=========================  ==========  ===========================================================
bad option or input        2           ``<prog>: error: <option>: <what is allowed>, got <value>``
write error (disk full …)  2           ``<prog>: error: <file>: <reason>``
Ctrl-C (SIGINT)            130         ``<prog>: interrupted``
SIGTERM                    143         ``<prog>: terminated``
a Dask worker lost         1           ``<prog>: worker lost; N of M chunks stored; run the same command
                                       again to resume`` (a campaign; :class:`gspnav.base.parallel.ClusterLost`)
the Dask scheduler lost    1           ``<prog>: scheduler lost; N of M chunks stored; run the same command
                                       again to resume once it is back``
internal error (a bug)     1           ``<prog>: internal error: <type>: <message>``
=========================  ==========  ===========================================================

Options are checked (:func:`integer`, :func:`real`, :func:`check_out_dir`) before any
computation starts.  SIGTERM is turned into an exception (:class:`Terminated`) while a command
runs, so that the temp files of :mod:`gspnav.base.io`'s atomic writes are removed on SIGINT and on
SIGTERM alike; SIGKILL cannot be caught: it may leave one hidden ``.<name>.*.tmp`` file, which the
next run of the same command removes, and the output set without its manifest
(:func:`gspnav.base.io.write_manifest`) — incomplete by definition.

Set ``GSPNAV_TRACEBACK=1`` to see the traceback of an internal error.
"""

import argparse
import math
import os
import signal
import sys
import tempfile
from pathlib import Path

from gspnav.base import io, parallel

__all__ = ["Parser", "Terminated", "UsageError", "check_choice", "check_out_dir", "figures_parser", "integer",
           "real", "run"]

#: Exit codes.
EXIT_USAGE, EXIT_INTERNAL, EXIT_LOST, EXIT_SIGINT, EXIT_SIGTERM = 2, 1, 1, 130, 143

#: Allowed resolution of the figures' PNGs, dots per inch (inclusive).
DPI_RANGE = (10.0, 1000.0)


class UsageError(ValueError):
    """A bad option value found after parsing (message starts with the option's name)."""


class Terminated(BaseException):
    """Raised in the main thread when the process receives SIGTERM (while :func:`run` runs)."""


def _one_line(text):
    return " ".join(str(text).split())


class Parser(argparse.ArgumentParser):
    """An :class:`argparse.ArgumentParser` whose errors are one line (no usage block) and exit 2."""

    def error(self, message):
        self.exit(EXIT_USAGE, f"{self.prog}: error: {_one_line(message)}\n")


def integer(lo, hi):
    """argparse ``type``: an integer written as one (``2.5``, ``1e3``, ``''`` refused) in ``[lo, hi]``."""
    def parse(text):
        try:
            value = int(text.strip(), 10)
        except ValueError:
            value = None
        if value is None or not lo <= value <= hi:
            raise argparse.ArgumentTypeError(f"must be an integer in [{lo}, {hi}], got {text!r}")
        return value
    parse.__name__ = "integer"
    return parse


def real(lo, hi, *, lo_open=False, unit=""):
    """argparse ``type``: a finite real number in ``[lo, hi]`` (``(lo, hi]`` if ``lo_open``)."""
    interval = f"{'(' if lo_open else '['}{lo:g}, {hi:g}]" + (f" {unit}" if unit else "")

    def parse(text):
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not (math.isfinite(value) and (lo < value if lo_open else lo <= value) and value <= hi):
            raise argparse.ArgumentTypeError(f"must be a finite number in {interval}, got {text!r}")
        return value
    parse.__name__ = "real"
    return parse


def check_choice(value, option, allowed):
    """``value`` if it is one of ``allowed``, else :class:`UsageError` naming ``option`` and the choices."""
    if value not in allowed:
        raise UsageError(f"{option}: must be one of {list(allowed)}, got {value!r}")
    return value


def figures_parser(n_entries=None):
    """The parser of ``python -m gspnav figures`` (cheap: imports nothing of the package)."""
    import textwrap
    count = f"{n_entries} entries, " if n_entries else ""
    lo, hi = DPI_RANGE
    p = Parser(
        prog="python -m gspnav figures",
        description=textwrap.fill(
            f"Build the figures and tables of the book ({count}named chapter.short_name; "
            "see --list) from the reference flight and write them to a folder: each figure as "
            "<name>.png (byte-deterministic PNG), each table as <name>.md (Markdown; the plain-text "
            "tables the book prints go inside a fenced text block), index.md listing name, "
            "chapter, kind, description and file, and, last, manifest.json (settings, versions, "
            "sha256 of every file): a folder without manifest.json holds an incomplete set. "
            "Files are written atomically; existing files of the same names are replaced, but a "
            "folder whose manifest records another --dpi is refused (the sets would mix). "
            "Every option is checked before anything is built; an error is one line on stderr "
            "and exit code 2; Ctrl-C exits 130, SIGTERM 143, and neither leaves a temp file. "
            "Matplotlib draws with the Agg backend (no display needed).", 88),
        epilog="examples:  python -m gspnav figures --out _build/figures\n"
               "           python -m gspnav figures --out /tmp/f --only kalman_estimation.nis errata\n"
               "           python -m gspnav figures --list",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", metavar="DIR",
                   help="output folder (created if missing; must not be a file); required unless --list")
    p.add_argument("--only", metavar="NAME", nargs="+",
                   help="build only these entries; a chapter name selects all of its entries")
    p.add_argument("--list", action="store_true", help="print the registry (name, kind, description) and exit")
    p.add_argument("--dpi", type=real(lo, hi), default=100.0,
                   help=f"resolution of the PNG files, {lo:g} … {hi:g} (default: 100)")
    p.add_argument("--quiet", action="store_true", help="do not print a line per file written")
    return p


def _probe_writable(folder, option):
    try:
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=".gspnav-probe.", suffix=".tmp")
    except OSError as exc:
        raise UsageError(f"{option}: folder {str(folder)!r} is not writable ({exc.strerror})") from None
    os.close(fd)
    os.unlink(tmp)


def check_out_dir(value, option="--out", *, create=True):
    """The output folder ``value`` as a ``pathlib.Path``, created (``create``) and writable.

    Parameters
    ----------
    value : str
        What the user gave.
    option : str
        Its name in messages.
    create : bool
        Create the folder (and missing parents).  With ``False`` only check that it could be.

    Raises
    ------
    UsageError
        ``value`` is empty, is (or lies under) an existing file, or cannot be created or
        written (also on a read-only file system: a probe file is created and removed).
    """
    if value is None or not str(value).strip():
        raise UsageError(f"{option}: must name a folder, got {value!r}")
    if "\0" in str(value):
        raise UsageError(f"{option}: must not contain a NUL character, got {value!r}")
    path = Path(value).expanduser()
    if path.exists() and not path.is_dir():
        raise UsageError(f"{option}: {value!r} is an existing file, not a folder")
    ancestor = path
    while not ancestor.exists():          # the first existing folder above (may be path itself)
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise UsageError(f"{option}: cannot create {value!r}: {str(ancestor)!r} is a file")
    if not create:
        _probe_writable(ancestor, option)
        return path
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"{option}: cannot create folder {value!r} ({exc.strerror})") from None
    _probe_writable(path, option)
    return path


def _raise_terminated(signum, frame):
    raise Terminated()


def sigterm_as_exception():
    """While active (main thread only), SIGTERM raises :class:`Terminated`; restored afterwards."""
    return io.signal_state(lambda: signal.signal(signal.SIGTERM, _raise_terminated),
                           lambda old: signal.signal(signal.SIGTERM, old))


def run(prog, command):
    """Run ``command()`` and map every outcome to an exit code and at most one stderr line.

    Parameters
    ----------
    prog : str
        Name printed in front of the line (``python -m gspnav montecarlo``).
    command : callable
        Returns the exit code (``0``).

    Returns
    -------
    int
        ``command()``'s code, or 2 (bad input: :class:`ValueError`, :class:`OSError`), 130
        (SIGINT), 143 (SIGTERM), 1 (a lost worker, :class:`gspnav.base.parallel.ClusterLost`; any
        other exception: a bug).
    """
    try:
        with sigterm_as_exception():
            return command()
    except KeyboardInterrupt:
        line, code = "interrupted", EXIT_SIGINT
    except Terminated:
        line, code = "terminated", EXIT_SIGTERM
    except parallel.ClusterLost as exc:
        line, code = str(exc), EXIT_LOST
    except OSError as exc:
        where = f"{exc.filename}: " if exc.filename else ""
        line, code = f"error: {where}{exc.strerror or exc}", EXIT_USAGE
    except ValueError as exc:
        line, code = f"error: {exc}", EXIT_USAGE
    except Exception as exc:  # noqa: BLE001 - the last resort: one line, not a traceback
        if os.environ.get("GSPNAV_TRACEBACK"):
            raise
        line, code = f"internal error: {type(exc).__name__}: {exc}", EXIT_INTERNAL
    try:
        sys.stdout.flush()
    except (OSError, ValueError):
        pass
    print(f"{prog}: {_one_line(line)}", file=sys.stderr, flush=True)
    return code
