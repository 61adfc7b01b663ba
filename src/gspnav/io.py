"""Small file utilities: atomic writes, content hashes and the manifest of an output set.

An *output set* is the files one command run writes (:mod:`gspnav.cli`).  Its manifest
(:func:`write_manifest`) is written **last**, so a set without its manifest is incomplete (the
run was interrupted, killed or failed); a manifest lists the settings that determine the
files, the versions of the package and its dependencies, and the sha256 of every file of the
set (:func:`verify_manifest` checks them).
"""

import contextlib
import hashlib
import json
import os
import platform
import signal
import tempfile
from importlib import metadata
from pathlib import Path

#: ``format`` field of every manifest.
MANIFEST_FORMAT = "gspnav-output-manifest/1"

#: Distributions whose versions a manifest records (besides Python and gspnav).
DEPENDENCIES = ("numpy", "scipy", "sympy", "matplotlib", "numba", "tqdm")

_DEFERRED = tuple(s for s in (getattr(signal, "SIGINT", None), getattr(signal, "SIGTERM", None)) if s)


@contextlib.contextmanager
def _signals_deferred():
    """Hold SIGINT/SIGTERM (delivered on exit) where an interruption would lose track of a file."""
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, _DEFERRED)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def atomic_write_bytes(path, data):
    """Write ``data`` to ``path`` atomically (temp file in the same folder, then rename).

    Parameters
    ----------
    path : str or os.PathLike
        Destination file.  Its folder must exist.
    data : bytes
        Content.

    Either the old file or the complete new one exists at every moment; a crash
    never leaves a half-written file behind.  On any exception — also ``KeyboardInterrupt``
    and :class:`gspnav.cli.Terminated` (SIGTERM under the command line) — the temp file
    ``.<name>.<random>.tmp`` is removed before the exception propagates.
    """
    path = Path(path)
    tmp = fh = None
    try:
        with _signals_deferred():            # the temp file exists only once its name is known here
            fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
            fh = os.fdopen(fd, "wb")
        # mkstemp creates the file 0600; give it the mode a plain open() would have
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, path.stat().st_mode & 0o7777 if path.exists() else 0o666 & ~umask)
        with fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        if fh is not None:
            fh.close()
        if tmp is not None:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)
        raise


def atomic_write_text(path, text, encoding="utf-8"):
    """Write ``text`` to ``path`` atomically with Unix newlines (see :func:`atomic_write_bytes`)."""
    atomic_write_bytes(path, text.encode(encoding))


def sha256_file(path):
    """Hex sha256 of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def canonical_json(value):
    """``value`` as canonical JSON text (sorted keys, no spaces, no NaN): the input of :func:`settings_hash`."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"), allow_nan=False, ensure_ascii=True)


def settings_hash(settings, n=8):
    """The first ``n`` hex digits of the sha256 of :func:`canonical_json` of ``settings``."""
    return hashlib.sha256(canonical_json(settings).encode("ascii")).hexdigest()[:n]


def versions():
    """``{name: version}`` of Python, gspnav and :data:`DEPENDENCIES` (``None`` if not installed)."""
    out = {"python": platform.python_version()}
    for name in ("gspnav",) + DEPENDENCIES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def manifest(command, settings, files, root):
    """The manifest of an output set (a dict; see :func:`write_manifest`)."""
    root = Path(root)
    entries = {}
    for p in files:
        rel = Path(os.path.relpath(Path(p).resolve(), root.resolve()))
        if rel.parts[:1] == ("..",):
            raise ValueError(f"files: {str(p)!r} is not inside the manifest's folder {str(root)!r}")
        entries[rel.as_posix()] = {"sha256": sha256_file(p), "bytes": Path(p).stat().st_size}
    return {"format": MANIFEST_FORMAT, "command": command, "settings": settings,
            "settings_sha256": settings_hash(settings, 64), "versions": versions(), "files": entries}


def write_manifest(path, command, settings, files):
    """Write the manifest of an output set to ``path`` (JSON, atomically) — after every file of the set.

    Parameters
    ----------
    path : str or os.PathLike
        The manifest file; the file names in it are relative to its folder.
    command : str
        What wrote the set (``"figures"``, ``"montecarlo"``).
    settings : dict
        Every setting that determines the files' content (JSON-serialisable, finite).
    files : iterable of str or os.PathLike
        The files of the set (inside the manifest's folder), already written.

    Returns
    -------
    pathlib.Path
    """
    path = Path(path)
    text = json.dumps(manifest(command, settings, files, path.parent), indent=2, sort_keys=True, allow_nan=False)
    atomic_write_text(path, text + "\n")
    return path


def verify_manifest(path):
    """Names of the files of a manifest that are missing or whose sha256 differs (``[]``: the set is intact)."""
    path = Path(path)
    data = json.loads(path.read_text(encoding="utf-8"))
    bad = []
    for name, entry in data["files"].items():
        f = path.parent / name
        if not f.is_file() or sha256_file(f) != entry["sha256"]:
            bad.append(name)
    return bad


# ----------------------------------------------------------------------------- regeneration checks
def file_differences(files):
    """What differs between generated texts and the files on disk.

    Parameters
    ----------
    files : mapping of path to str
        The texts a generator produces now, by the path they are committed at.

    Returns
    -------
    list of str
        One line per missing or different file (``"MISSING <path>"`` or ``"DIFFERS <path>: first
        difference at line N (A lines stored, B regenerated)"``), empty when all agree byte for byte.
    """
    out = []
    for path, text in files.items():
        path = Path(path)
        old = path.read_text(encoding="utf-8") if path.exists() else None
        if old == text:
            continue
        if old is None:
            out.append(f"MISSING {path}")
            continue
        a, b = old.splitlines(), text.splitlines()
        line = next((i for i, (x, y) in enumerate(zip(a, b)) if x != y), min(len(a), len(b)))
        out.append(f"DIFFERS {path}: first difference at line {line + 1} ({len(a)} lines stored, "
                   f"{len(b)} regenerated)")
    return out


def regeneration_main(prog, description, render, default_dir, argv=None, *, what="the generated files"):
    """The ``--write`` / ``--check`` command line of a generator (``gspnav.derive``, ``gspnav.trajectory``).

    Parameters
    ----------
    prog, description : str
        For ``--help``.
    render : callable
        ``render() -> {file name: text}``: everything the generator writes.
    default_dir : callable
        ``default_dir() -> path`` of the committed files (``--dir`` overrides it).
    argv : list of str, optional
    what : str
        Words for the help of ``--write``.

    Returns
    -------
    int
        0 when written or when every file agrees byte for byte; 1 (the differences on stderr) otherwise.
    """
    import argparse
    import sys
    ap = argparse.ArgumentParser(prog=prog, description=description)
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--write", action="store_true", help=f"regenerate {what}")
    g.add_argument("--check", action="store_true",
                   help="regenerate in memory and compare byte for byte with the files (exit 1 if one differs)")
    ap.add_argument("--dir", "--data-dir", dest="dir", default=None, metavar="DIR",
                    help="folder of the files (default: where the package keeps them)")
    args = ap.parse_args(argv)
    d = Path(args.dir) if args.dir is not None else Path(str(default_dir()))
    files = {d / name: text for name, text in render().items()}
    if args.write:
        d.mkdir(parents=True, exist_ok=True)
        for path, text in files.items():
            atomic_write_text(path, text)
            print(f"wrote {path}")
        return 0
    bad = file_differences(files)
    for line in bad:
        print(line, file=sys.stderr)
    for path in files:
        if not any(str(path) in line for line in bad):
            print(f"ok {path}")
    return 1 if bad else 0
