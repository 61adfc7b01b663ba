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
