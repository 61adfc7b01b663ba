"""Large Monte Carlo campaigns: 10⁵–10⁶ runs streamed chunk by chunk to Parquet, resumable.

A campaign is :func:`gspnav.experiments.montecarlo.run_montecarlo` whose runs are not held in memory:
the runs are cut into chunks (``chunk`` runs each), the chunks run on the Monte Carlo workers
(:func:`gspnav.base.parallel.map_tasks`: in this process, a ``LocalCluster`` or an existing dask
cluster), and each finished chunk is written by this process as one Parquet file
``chunks/chunk-NNNNNN.parquet`` of the output folder — atomically, under a temp name then
renamed, so a chunk file that exists is complete.  The folder's ``campaign.json`` records the
settings (written before the first chunk), the flight's name among them
(:func:`gspnav.model.identity.flight_id`); run again with the same settings on the same flight,
the campaign goes on with the chunks that are missing (after an interrupt, a crash, or
``max_chunks``); with other settings or another flight it is refused.  Resuming, it reads every
stored chunk whole: one that is damaged (cut short, a changed byte: every page has its CRC) or not
this campaign's is named (``damaged`` of the status) and computed again; the hidden temp files of
writes killed half-way (SIGKILL) are removed; a lost worker stops the call with one line
(:class:`gspnav.base.parallel.ClusterLost`), the chunks stored kept.  Once every chunk is
stored, ``summary.json`` and, last, ``manifest.json`` (:func:`write_manifest`: the settings, the
versions and the sha256 of every file) are written; a folder without its manifest is incomplete.

A chunk file holds one row per run (:data:`COLUMNS`, the names of the Monte Carlo CSV: the drawn
errors, the end-of-flight errors of the three curves, the run's time-mean NIS and final NEES;
a folder of format 1, written before the flight was recorded, named the errors ``p_<name>_si``:
it is read under the new names, never resumed) and, in its Parquet
metadata, the chunk's per-update sums of NEES and NIS (float64 bytes): the summary
(:func:`campaign_summary`, written as ``summary.json``) is computed from the stored chunks
only.  The runs and their numbers are those of :func:`gspnav.experiments.montecarlo.run_montecarlo`
with the same settings (the same seeds per block of runs, :func:`gspnav.experiments.montecarlo.draw_range`),
whatever the chunk size, the workers or the interruptions; the averaged NEES/NIS curves are
sums of per-chunk sums, so they agree across chunk sizes to rounding (1e-15 relative) and are
identical for the same chunk size.

dask and pyarrow are imported only when a campaign runs or is read.
"""

import json
from pathlib import Path

import numpy as np

from gspnav.base import checks as _checks
from gspnav.base import io as _io
from gspnav.base import parallel as _parallel
from gspnav.base.readonly import freeze as _freeze
from gspnav.estimation import correction as _correction
from gspnav.estimation import prepared as _prepared
from gspnav.experiments import consistency as _consistency
from gspnav.experiments import montecarlo as _mc
from gspnav.experiments import montecarlo_io as _mcio
from gspnav.model import errors as _errors
from gspnav.model import identity as _identity

#: Format of the campaign folder (``campaign.json`` ``format``): 2 records the flight and names the errors
#: ``<name>_si``; a folder of format 1 is read (its ``p_<name>_si`` under the new names) but not resumed.
FORMAT = 2
#: Default runs per chunk file.
CHUNK_RUNS = 1000
#: Largest chunk.
MAX_CHUNK = 10**5
#: The settings file, the folder of the chunk files, the summary, the manifest (written last).
SETTINGS_FILE, CHUNK_DIR, SUMMARY_FILE, MANIFEST_FILE = "campaign.json", "chunks", "summary.json", "manifest.json"

#: Per-run columns of a chunk file (the ``end_*`` ones only for the nonlinear injection): those of the
#: Monte Carlo CSV (:func:`gspnav.experiments.montecarlo_io.run_columns`).
COLUMNS = _mcio.run_columns()
#: The names of format 1 (``p_alpha0_si``) -> today's (``alpha0_si``).
_FORMAT1_NAMES = _freeze({f"p_{n}_si": f"{n}_si" for n in _errors.PARAMETER_NAMES})


def chunk_name(i):
    """File name of chunk ``i``: ``chunk-000042.parquet``."""
    return f"chunk-{i:06d}.parquet"


def _chunk_task(shared, spec, start, stop):
    """One chunk on a worker: the runs (:func:`gspnav.experiments.montecarlo.simulate_runs`) reduced to its file."""
    r = _mc.simulate_runs(shared, spec, start, stop)
    cols = {"run": np.arange(start, stop, dtype=np.int64)}
    for j, name in enumerate(_errors.PARAMETER_NAMES):
        cols[f"{name}_si"] = r["p"][:, j]
    if r["end_dr_m"] is not None:
        for j, c in enumerate(_correction.CURVES):
            cols[f"end_dr_{c}_m"] = r["end_dr_m"][:, j]
        for j, c in enumerate(_correction.CURVES):
            cols[f"end_dv_{c}_mps"] = r["end_dv_mps"][:, j]
    cols["nis_mean"] = r["nis"].mean(axis=1)
    cols["nees_final"] = r["nees"][:, -1]
    return dict(columns={k: np.ascontiguousarray(v) for k, v in cols.items()},
                nees_sum=r["nees"].sum(axis=0), nis_sum=r["nis"].sum(axis=0))


def _record(settings, chunk, seed_block):
    return dict(kind="gspnav-campaign", format=FORMAT, settings=settings, chunk=chunk, seed_block=seed_block,
                n_chunks=-(-settings["n_runs"] // chunk))


def _differences(old, new, prefix=""):
    out = []
    for k in sorted(set(old) | set(new)):
        a, b = old.get(k), new.get(k)
        if isinstance(a, dict) and isinstance(b, dict):
            out += _differences(a, b, f"{prefix}{k}.")
        elif a != b:
            out.append(f"{prefix}{k} {a!r} (asked {b!r})")
    return out


def _stored_record(out_dir, flight, name="out_dir"):
    """The ``campaign.json`` of a folder to resume (``None``: no campaign there yet), or one error naming it.

    A folder that is a file, a settings file that is not a campaign's, a campaign of another
    :data:`FORMAT` or on another flight than ``flight`` (its :func:`gspnav.model.identity.flight_id`)
    are refused in one line, before anything is computed.
    """
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ValueError(f"{name}: {str(out_dir)!r} is an existing file, not a folder")
    settings_path = out / SETTINGS_FILE
    if not settings_path.exists():
        return None
    try:
        old = json.loads(settings_path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise ValueError(f"{name}: {str(settings_path)!r} is not a campaign's settings file ({exc})") from None
    if not isinstance(old, dict) or old.get("kind") != "gspnav-campaign" or not isinstance(old.get("settings"), dict):
        raise ValueError(f"{name}: {str(settings_path)!r} is not a campaign's settings file")
    if old.get("format") != FORMAT:
        raise ValueError(f"{name}: {str(out_dir)!r} holds a campaign of format {old.get('format')!r}, not "
                         f"{FORMAT} (written before the flight was recorded): it can be read (read_chunks, "
                         "campaign_summary) but not resumed; use another folder")
    if old["settings"].get("flight") != flight:
        raise ValueError(f"{name}: {str(out_dir)!r} holds a campaign on flight {old['settings'].get('flight')}, "
                         f"not on this flight {flight}: resume it with its own flight or use another folder")
    return old


def _open_folder(out_dir, record, old, name="out_dir"):
    """Create the folder or check that it holds this campaign (``old``: its :func:`_stored_record`)."""
    out = Path(out_dir)
    settings_path = out / SETTINGS_FILE
    if old is not None:
        diff = _differences(old, json.loads(_io.canonical_json(record)))
        if diff:
            raise ValueError(f"{name}: {str(out_dir)!r} holds a campaign with other settings: "
                             + "; ".join(diff) + " — resume with its settings or use another folder")
    elif out.exists() and any(out.iterdir()):
        raise ValueError(f"{name}: {str(out_dir)!r} is not empty and holds no {SETTINGS_FILE} (not a campaign folder)")
    (out / CHUNK_DIR).mkdir(parents=True, exist_ok=True)
    if not settings_path.exists():
        _io.atomic_write_text(settings_path, json.dumps(record, indent=2, sort_keys=True, allow_nan=False) + "\n")
    for folder in (out, out / CHUNK_DIR):                             # writes killed half-way (SIGKILL)
        _mcio.remove_stale_temps(folder)
    (out / MANIFEST_FILE).unlink(missing_ok=True)                     # incomplete until the last chunk
    return out


def _chunk_problem(path, runs, nonlinear, settings_hash):
    """Why the stored chunk ``path`` of the runs ``runs`` (a range) cannot be used, or ``None``.

    It is read whole (as :func:`read_chunks` does, Parquet only, every page against its CRC): a file
    that is not Parquet, is cut short, has a changed byte, is of other settings, or lacks this
    chunk's runs or columns.
    """
    import pyarrow.parquet as pq
    try:
        f = pq.ParquetFile(path, page_checksum_verification=True)
        meta = f.schema_arrow.metadata or {}
        table = f.read()
        run = table.column("run").to_numpy() if "run" in table.column_names else None
    except (OSError, ValueError) as exc:
        return f"not a readable Parquet chunk file: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}"
    if meta.get(b"gspnav.settings_hash") != settings_hash.encode("ascii"):
        return f"belongs to other settings than {SETTINGS_FILE}"
    missing = [c for c in _mcio.run_columns(nonlinear) if c not in table.column_names]
    if missing or not {b"gspnav.nees_sum", b"gspnav.nis_sum"} <= set(meta):
        return f"lacks {', '.join(missing) or 'its NEES/NIS sums'}"
    if run is None or not np.array_equal(run, np.arange(runs.start, runs.stop)):
        return f"does not hold runs {runs.start} … {runs.stop - 1}"
    return None


def _write_chunk(path, res, settings_hash):
    import pyarrow as pa
    import pyarrow.parquet as pq
    table = pa.table(res["columns"])
    meta = {b"gspnav.settings_hash": settings_hash.encode("ascii"),
            b"gspnav.nees_sum": np.asarray(res["nees_sum"], "<f8").tobytes(),
            b"gspnav.nis_sum": np.asarray(res["nis_sum"], "<f8").tobytes()}
    table = table.replace_schema_metadata(meta)
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink, compression="zstd", write_page_checksum=True)   # damage is seen on reading
    _io.atomic_write_bytes(path, sink.getvalue().to_pybytes())


def run_campaign(source, out_dir, scenario="all", variant="consistent", n_runs=100_000, seed=0, *,
                 chunk=CHUNK_RUNS, workers=1, scheduler=None, security=None, insecure=False, progress=False,
                 max_chunks=None, manifest=True, **settings):
    """Run (or resume) a campaign into ``out_dir``; the summary and the manifest once every chunk is stored.

    Parameters
    ----------
    source : gspnav.model.flight.Flight or gspnav.estimation.prepared.Prepared
    out_dir : str or os.PathLike
        The campaign folder: created if missing; an existing one must hold this campaign
        (same settings, flight and chunk size: it is resumed) or be empty.
    scenario, variant, n_runs, seed
        As in :func:`gspnav.experiments.montecarlo.run_montecarlo` (``n_runs`` 1 … 10⁶).
    chunk : int
        Runs per chunk file, 1 … :data:`MAX_CHUNK` (memory of this process and of each worker
        ≈ a few MB plus 0.1 MB per run of a batch of :data:`gspnav.experiments.montecarlo.CHUNK`; the file
        ≈ 0.3 kB per run).
    workers : int
        Worker processes of a ``LocalCluster`` on 127.0.0.1 (1: this process).
    scheduler : None, str or distributed.Client
        An existing dask cluster (:func:`gspnav.base.parallel.map_tasks`): its scheduler's
        address (``tls://host:port``) or a client; ``workers`` must be 1.
    security : distributed.security.Security, optional
        The credentials of a ``tls://`` scheduler (:func:`gspnav.base.parallel.tls_security`).
    insecure : bool
        Accept a plain ``tcp://`` scheduler address of another machine (refused otherwise:
        :func:`gspnav.base.parallel.check_scheduler`).
    progress : bool
        tqdm progress bar (on stderr) over the runs still to do.
    max_chunks : int, optional
        Compute at most this many missing chunks, then stop (the campaign is resumed by the
        next call).
    manifest : bool
        Write ``manifest.json`` once the campaign is complete (default); ``False`` leaves it to the
        caller (:func:`write_manifest` after files of its own, such as figures).
    **settings
        ``injection``, ``preset``, ``t_correction``, ``gnss_sigma_r_m``, ``gnss_sigma_v_mps``,
        ``R_scale``, ``P0_scale``, ``update_interval_s`` of :func:`gspnav.experiments.montecarlo.run_montecarlo`.

    Returns
    -------
    dict
        ``complete`` (bool), ``chunks_done``, ``n_chunks``, ``computed`` (chunks computed by
        this call), ``damaged`` (``file name -> why`` of the stored chunks that could not be read
        or were not this campaign's: removed and computed again), ``summary`` (:func:`campaign_summary`, also written to
        ``summary.json``; ``None`` while chunks are missing) and ``t_updates_s`` (the filter's
        update times, s, shape (M,): the abscissa of the averaged NEES and NIS).

    Raises
    ------
    ValueError
        Naming the argument: bad settings, ``out_dir`` a file / a non-campaign folder / a
        campaign with other settings, on another flight (one line naming both flights) or of
        another format, ``scheduler`` refused or unreachable.
    gspnav.base.parallel.ClusterLost
        A worker lost with a chunk on it: ``"worker lost; N of M chunks stored; run the same command
        again to resume"`` (the chunks stored stay; the next call computes the others); the
        scheduler lost: ``"scheduler lost; …; run the same command again to resume once it is back"``.
    """
    allowed = {"injection", "preset", "t_correction", "gnss_sigma_r_m", "gnss_sigma_v_mps", "R_scale", "P0_scale",
               "update_interval_s"}
    unknown = sorted(set(settings) - allowed)
    if unknown:
        raise ValueError(f"{unknown[0]}: not a campaign setting; allowed: {sorted(allowed)}")
    chunk = _checks.integer(chunk, "chunk", 1, MAX_CHUNK)
    workers = _parallel.check_workers(workers)
    scheduler = _parallel.check_scheduler(scheduler, security=security, insecure=insecure)
    if max_chunks is not None:
        max_chunks = _checks.integer(max_chunks, "max_chunks", 0, 10**6)
    if out_dir is None or not str(out_dir).strip():
        raise ValueError(f"out_dir: must name a folder, got {out_dir!r}")
    old = _stored_record(out_dir, _identity.flight_id(_prepared.flight_of(source)))
    exp, shared, spec = _mc.experiment(source, scenario, variant, n_runs, seed, **settings)
    record = _record(exp, chunk, spec["seed_block"])
    out = _open_folder(out_dir, record, old)
    n, n_chunks = exp["n_runs"], record["n_chunks"]
    folder = out / CHUNK_DIR
    h = _io.settings_hash(exp)
    damaged = {chunk_name(i): why for i in range(n_chunks) if (folder / chunk_name(i)).exists()
               and (why := _chunk_problem(folder / chunk_name(i), range(i * chunk, min((i + 1) * chunk, n)),
                                          exp["injection"] == "nonlinear", h))}
    for name in damaged:                                  # recomputed below (a file that exists is complete)
        (folder / name).unlink()
    todo = [i for i in range(n_chunks) if not (folder / chunk_name(i)).exists()]
    if max_chunks is not None:
        todo = todo[:max_chunks]
    jobs = [(spec, i * chunk, min((i + 1) * chunk, n)) for i in todo]

    def store(j, res):
        _write_chunk(folder / chunk_name(todo[j]), res, h)

    try:
        if jobs:
            _parallel.map_tasks(_chunk_task, shared, jobs, workers=workers, scheduler=scheduler, security=security,
                                insecure=insecure, sizes=[b - a for _, a, b in jobs], progress=progress,
                                desc=f"{scenario}/{exp['variant']}/{exp['injection']}", on_result=store)
    except _parallel.ClusterLost as exc:
        done = sum((folder / chunk_name(i)).exists() for i in range(n_chunks))
        again = "run the same command again to resume" + (" once it is back" if exc.lost == "scheduler" else "")
        raise _parallel.ClusterLost(exc.detail, f"{exc.lost} lost; {done} of {n_chunks} chunks stored; {again}",
                                    lost=exc.lost) from None
    done = sum((folder / chunk_name(i)).exists() for i in range(n_chunks))
    summ = None
    if done == n_chunks:
        summ = campaign_summary(out)
        _io.atomic_write_text(out / SUMMARY_FILE, json.dumps(summ, indent=2, sort_keys=True) + "\n")
        if manifest:
            write_manifest(out)
    return dict(complete=done == n_chunks, chunks_done=done, n_chunks=n_chunks, computed=len(jobs), summary=summ,
                damaged=damaged, t_updates_s=_freeze(shared[0].flight.t[shared[0].idx]))


def write_manifest(out_dir, extra=()):
    """Write the manifest of a complete campaign folder, last (:func:`gspnav.base.io.write_manifest`).

    Parameters
    ----------
    out_dir : str or os.PathLike
        The campaign folder.
    extra : iterable of str or os.PathLike
        Files written into the folder besides the campaign's own (its figures).

    Returns
    -------
    pathlib.Path
        ``out_dir/manifest.json``: command ``campaign``, the settings and the chunk size of
        ``campaign.json``, the versions, and the sha256 of ``campaign.json``, every chunk,
        ``summary.json`` and ``extra``.
    """
    out = Path(out_dir)
    rec = read_record(out)
    files = [out / SETTINGS_FILE, *(out / CHUNK_DIR / chunk_name(i) for i in range(rec["n_chunks"])),
             out / SUMMARY_FILE, *extra]
    return _io.write_manifest(out / MANIFEST_FILE, "campaign", dict(settings=rec["settings"], chunk=rec["chunk"]),
                              files)


def run_sweep(source, out_dir, sweep, *, n_runs=100_000, seed=0, chunk=CHUNK_RUNS, workers=1, scheduler=None,
              security=None, insecure=False, progress=False, max_chunks=None, manifest=True, **common):
    """Several campaigns in one folder: one sub-folder per point of the sweep, each resumable.

    Parameters
    ----------
    source : gspnav.model.flight.Flight or gspnav.estimation.prepared.Prepared
    out_dir : str or os.PathLike
        The sweep's folder; point ``label`` goes to ``out_dir/label``.
    sweep : dict of str to dict
        ``label -> settings`` of the point (any of :func:`run_campaign`'s ``scenario``,
        ``variant`` and ``**settings``, e.g. ``{"tc250": {"t_correction": 250.0}}``); a label is
        a folder name (letters, digits, ``._-``).
    n_runs, seed, chunk, workers, scheduler, security, insecure, progress, max_chunks, manifest
        As in :func:`run_campaign`, the same for every point (``max_chunks`` per point; each point's
        folder gets its own manifest).
    **common
        Settings shared by every point (overridden by the point's own).

    Returns
    -------
    dict of str to dict
        ``label -> run_campaign(...)``'s status, in the order of ``sweep``.

    Raises
    ------
    ValueError
        ``sweep`` empty or not a mapping of labels to dicts, a label that is not a plain folder
        name, or any error of :func:`run_campaign` (naming the point's folder).
    """
    import re
    if not isinstance(sweep, dict) or not sweep:
        raise ValueError(f"sweep: must be a non-empty dict of label -> settings, got {sweep!r}")
    for label, point in sweep.items():
        if not isinstance(label, str) or not re.fullmatch(r"[A-Za-z0-9._-]+", label) or label in (".", ".."):
            raise ValueError(f"sweep: label {label!r} is not a plain folder name (letters, digits, '._-')")
        if not isinstance(point, dict):
            raise ValueError(f"sweep: point {label!r} must be a dict of settings, got {point!r}")
    out = {}
    for label, point in sweep.items():
        kw = dict(common) | point
        try:
            out[label] = run_campaign(source, Path(out_dir) / label, kw.pop("scenario", "all"),
                                      kw.pop("variant", "consistent"), n_runs, seed, chunk=chunk, workers=workers,
                                      scheduler=scheduler, security=security, insecure=insecure, progress=progress,
                                      max_chunks=max_chunks, manifest=manifest, **kw)
        except _parallel.ClusterLost as exc:
            raise _parallel.ClusterLost(exc.detail, f"{exc} (sweep point {label})", lost=exc.lost) from None
    return out


def read_record(out_dir):
    """The ``campaign.json`` of a campaign folder (settings, chunk, n_chunks).

    Raises
    ------
    ValueError
        ``out_dir`` holds no campaign.
    """
    path = Path(out_dir) / SETTINGS_FILE
    try:
        rec = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        raise ValueError(f"out_dir: {str(out_dir)!r} holds no campaign ({SETTINGS_FILE} missing or "
                         "unreadable)") from None
    if not isinstance(rec, dict) or rec.get("kind") != "gspnav-campaign":
        raise ValueError(f"out_dir: {str(path)!r} is not a campaign's settings file")
    return rec


def read_chunks(out_dir, columns=None):
    """The stored runs of a complete campaign, column by column (in run order).

    Parameters
    ----------
    out_dir : str or os.PathLike
    columns : sequence of str, optional
        Names of :data:`COLUMNS` (default all that are stored).

    Returns
    -------
    runs : dict of str to ndarray
        Each of shape (n_runs,), by the names of :data:`COLUMNS` (also for a folder of format 1).
    nees_sum, nis_sum : ndarray, shape (M + 1,), (M,)
        Sums over the runs of NEES and NIS at every update.

    Raises
    ------
    ValueError
        ``columns`` not names of :data:`COLUMNS`; a chunk is missing, is not a Parquet file or
        belongs to other settings.
    """
    import pyarrow.parquet as pq
    if columns is not None:
        columns = [columns] if isinstance(columns, str) else list(columns)
        bad = [c for c in columns if c not in COLUMNS]
        if bad:
            raise ValueError(f"columns: unknown {bad}; allowed: {list(COLUMNS)}")
    rec = read_record(out_dir)
    old_names = {v: k for k, v in _FORMAT1_NAMES.items()} if rec.get("format") == 1 else {}
    h = _io.settings_hash(rec["settings"])
    folder = Path(out_dir) / CHUNK_DIR
    parts, nees_sum, nis_sum = {}, None, None
    for i in range(rec["n_chunks"]):
        path = folder / chunk_name(i)
        if not path.exists():
            raise ValueError(f"out_dir: chunk {path.name} of {rec['n_chunks']} is missing: resume the campaign")
        try:                                         # a chunk is Parquet only: nothing else is read
            f = pq.ParquetFile(path, page_checksum_verification=True)
            meta = f.schema_arrow.metadata or {}
            t = f.read(columns=None if columns is None else [old_names.get(c, c) for c in columns])
        except (OSError, ValueError) as exc:
            raise ValueError(f"out_dir: {path.name} is not a Parquet chunk file ({exc}): run the campaign's "
                             "command again to compute it again") from None
        if meta.get(b"gspnav.settings_hash") != h.encode("ascii"):
            raise ValueError(f"out_dir: {path.name} belongs to other settings than {SETTINGS_FILE}: run the "
                             "campaign's command again to compute it again")
        for name in t.column_names:
            parts.setdefault(_FORMAT1_NAMES.get(name, name) if old_names else name, []).append(
                t.column(name).to_numpy())
        ne = np.frombuffer(meta[b"gspnav.nees_sum"], "<f8")
        ni = np.frombuffer(meta[b"gspnav.nis_sum"], "<f8")
        nees_sum = ne.copy() if nees_sum is None else nees_sum + ne
        nis_sum = ni.copy() if nis_sum is None else nis_sum + ni
    return {k: np.concatenate(v) for k, v in parts.items()}, nees_sum, nis_sum


def stored_result(out_dir):
    """A complete campaign's stored runs as a :class:`~gspnav.experiments.montecarlo.MonteCarloResult`.

    What its figures of the end errors read (``plot_end_error_histograms`` and
    ``plot_reduction_histograms`` of :mod:`gspnav.display.plots.analysis`): ``settings``, the drawn
    errors ``p`` (n, 30) and the end errors ``end_dr_m``, ``end_dv_mps`` (n, 3; ``None`` for the
    linear injection).  A campaign stores no per-update array of each run: ``x_hat``, ``truth``,
    ``nees``, ``nis``, ``t_updates_s`` and ``sigma`` are ``None`` (the averaged NEES and NIS are
    :func:`read_chunks`'s sums).
    """
    rec = read_record(out_dir)
    runs = read_chunks(out_dir)[0]
    end = {q: None if f"end_d{q}_inertial_{u}" not in runs else
           _freeze(np.stack([runs[f"end_d{q}_{c}_{u}"] for c in _correction.CURVES], axis=1))
           for q, u in (("r", "m"), ("v", "mps"))}
    p = np.stack([runs[f"{n}_si"] for n in _errors.PARAMETER_NAMES], axis=1)
    return _mc.MonteCarloResult(settings=_freeze(rec["settings"]), p=_freeze(p), end_dr_m=end["r"],
                                end_dv_mps=end["v"], x_hat=None, truth=None, nees=None, nis=None, t_updates_s=None,
                                sigma=None)


class _Settings:
    def __init__(self, settings):
        self.settings = settings


def campaign_summary(out_dir, prob=0.95):
    """The summary of a complete campaign, from its stored chunks only.

    The keys of :func:`gspnav.experiments.montecarlo_io.summary` (percentiles and means of the end errors and
    reductions of the three curves; the consistency figures: average NEES/NIS against their
    χ² bands) plus ``worse_than_correction``: the runs whose compensated ‖δr‖ is larger than
    with the correction alone, with the 95 % Wilson interval
    (:func:`gspnav.experiments.consistency.wilson_interval`).  It reads the end-error columns and the
    per-update sums, never the whole table.

    Parameters
    ----------
    out_dir : str or os.PathLike
    prob : float
        Probability of the χ² bands.

    Returns
    -------
    dict
        JSON-ready.
    """
    rec = read_record(out_dir)
    s = rec["settings"]
    n = s["n_runs"]
    names = ["nis_mean"]
    nonlinear = s["injection"] == "nonlinear"
    if nonlinear:
        names += [f"end_dr_{c}_m" for c in _correction.CURVES] + [f"end_dv_{c}_mps" for c in _correction.CURVES]
    runs, nees_sum, nis_sum = read_chunks(out_dir, names)
    out = dict(settings=s, n_runs=n, chunk=rec["chunk"])
    q = list(_mcio.PERCENTILES)
    if nonlinear:
        end_dr = np.stack([runs[f"end_dr_{c}_m"] for c in _correction.CURVES], axis=1)
        end_dv = np.stack([runs[f"end_dv_{c}_mps"] for c in _correction.CURVES], axis=1)
        red_r = 100.0 * (1.0 - end_dr / end_dr[:, :1])
        red_v = 100.0 * (1.0 - end_dv / end_dv[:, :1])
        for key, arr in (("end_dr_m", end_dr), ("end_dv_mps", end_dv), ("reduction_r_pct", red_r),
                         ("reduction_v_pct", red_v)):
            pct = np.percentile(arr, q, axis=0)
            out[key] = {curve: {f"p{k}": float(pct[i, c]) for i, k in enumerate(q)}
                        | {"mean": float(arr[:, c].mean())}
                        for c, curve in enumerate(_correction.CURVES)}
        k = int(np.sum(red_r[:, 2] < red_r[:, 1]))
        lo, hi = _consistency.wilson_interval(k, n, 0.95)
        out["worse_than_correction"] = dict(k=k, n=n, fraction=k / n, wilson_95=[lo, hi])
    c = _consistency.average_consistency(nees_sum / n, nis_sum / n, runs["nis_mean"], n,
                                         len(_errors.PARAMETER_NAMES), prob)
    m = _mc.model_match(_Settings(s))
    out["consistency"] = dict(
        model_matched=m["matched"], mismatches=m["mismatches"], notes=m["notes"], prob=prob,
        anees_final=float(c["anees"][-1]), anees_mean=float(c["anees"][1:].mean()), nees_band=c["nees_band"],
        nees_inside_fraction=c["nees_inside"], anis_mean=float(c["anis"].mean()), nis_band=c["nis_band"],
        nis_inside_fraction=c["nis_inside"], nis_per_run_band=c["nis_per_run_band"],
        nis_per_run_inside_fraction=c["nis_per_run_inside"])
    return out
