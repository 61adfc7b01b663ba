"""Parallel map: one function over many jobs, in this process or on Dask worker processes.

The one module of the package that imports ``dask`` and ``distributed``, and only when a cluster
is used (:class:`Cluster`): importing it imports neither.  It knows nothing of what the jobs
compute; the Monte Carlo runs (:mod:`gspnav.experiments.montecarlo`), the campaigns
(:mod:`gspnav.experiments.campaign`) and the repeated-aiding runs use it with their own task
functions and chunk sizes.

Three ways to run, chosen by ``workers`` and ``scheduler``:

* ``workers=1`` and no scheduler: every job runs in this process, in order (no dask);
* ``workers=N > 1``: a ``LocalCluster`` of ``N`` worker processes on 127.0.0.1, one thread and
  one BLAS thread each (:data:`WORKER_ENVIRON`, :data:`CLUSTER_CONFIG`), started for the call
  and closed after it — or held across calls by a :class:`Cluster` whose client is passed as
  ``scheduler``;
* ``scheduler``: an existing cluster, by its scheduler's address (``tls://10.0.0.5:8786``,
  :func:`check_scheduler`, :func:`connect`) or a ``distributed.Client``.

**Who may use a cluster.**  A Dask scheduler runs whatever functions a client sends it, on every
worker, so whoever can connect to it can run code on every machine of the cluster and read the
results.  Hence:

* the ``LocalCluster`` listens on 127.0.0.1 only and speaks TLS with credentials made for it
  and held in memory (:func:`gspnav.base.certs.temporary_credentials`): another user of the
  same machine, or any process without them, cannot join it or submit to it; its diagnostics
  dashboard is off;
* a ``tls://`` (or ``wss://``) scheduler is reached with the cluster's certificates
  (``security``, :func:`tls_security`; ``python -m gspnav certs DIR`` makes a set,
  :mod:`gspnav.base.certs`), or with those of Dask's configuration
  (``distributed.comm.tls.ca-file``, ``distributed.comm.tls.client.cert``,
  ``distributed.comm.tls.client.key``);
* a plain ``tcp://`` (``ws://``, ``ucx://``) address of another machine is refused before any
  connection is tried (:func:`check_scheduler`), unless ``insecure=True`` says that the network
  is trusted; a loopback one (127.0.0.0/8, ::1, ``localhost``) is accepted.

**Faults.**  A job whose worker is lost (killed, out of memory), or a scheduler that stops, ends the
call with :class:`ClusterLost` (the LocalCluster runs no job twice; another cluster after its own
``allowed-failures``): a campaign resumes from the chunks it stored.  A terminal's Ctrl-C reaches
this process only: the LocalCluster's workers start with SIGINT blocked, and print nothing.

What every job shares (``shared``) is sent to each worker once and unpickled there once; the jobs
themselves should be small (they travel with each task).  Everything sent is pickled with the
standard ``pickle`` (the package's read-only containers pickle as they are): in-memory messages
between the processes of one cluster, never files a user hands in.  A job's result does not depend
on where it runs: the caller makes each job draw its own inputs.
"""

import concurrent.futures
import contextlib
import ipaddress
import os
import signal
import socket
from multiprocessing import resource_tracker

from gspnav.base import certs
from gspnav.base import checks as _checks
from gspnav.base import io as _io
from gspnav.base.readonly import freeze as _freeze

#: Largest number of worker processes of a LocalCluster (and of ``workers`` anywhere).
MAX_WORKERS = 64
#: Seconds to wait for an existing scheduler (:func:`connect`).
SCHEDULER_TIMEOUT_S = 10
#: Environment of the LocalCluster's worker processes: one BLAS / OpenMP thread each (the
#: parallelism is the processes).
WORKER_ENVIRON = _freeze({"OMP_NUM_THREADS": 1, "MKL_NUM_THREADS": 1, "OPENBLAS_NUM_THREADS": 1})
#: dask settings of the LocalCluster this module starts (diagnostics polled less often: the
#: event-loop health tick, the system monitor and the memory monitor; no statistical profiler;
#: the HTTP servers of the scheduler and the workers, on 127.0.0.1, answer a health check only:
#: no dashboard, no information pages, no metrics; a lost worker's job fails: :class:`ClusterLost`).
CLUSTER_CONFIG = _freeze({
    "distributed.scheduler.allowed-failures": 0,
    "distributed.admin.tick.interval": "1000ms",
    "distributed.admin.system-monitor.interval": "5000ms",
    "distributed.worker.memory.monitor-interval": "1000ms",
    "distributed.worker.profile.enabled": False,
    "distributed.scheduler.http.routes": ["distributed.http.health"],
    "distributed.worker.http.routes": ["distributed.http.health"],
})
#: Protocols of a scheduler address.
PROTOCOLS = ("tcp", "tls", "inproc", "ucx", "ws", "wss")
#: The protocols that encrypt and authenticate (with the cluster's certificates).
ENCRYPTED = ("tls", "wss")
#: The protocols that do neither: refused to a host that is not loopback (:func:`check_scheduler`).
PLAINTEXT = ("tcp", "ucx", "ws")


class ClusterLost(RuntimeError):
    """A worker lost with a job on it, or the scheduler (``lost``); ``detail``: what Dask said."""

    def __init__(self, detail, message=None, lost="worker"):
        super().__init__(message or f"{lost} lost ({detail})")
        self.detail, self.lost = detail, lost


def default_workers(at_most=8):
    """Worker processes for the command line: ``max(1, min(at_most, os.cpu_count()))``; at_most ≤ MAX_WORKERS."""
    at_most = _checks.integer(at_most, "at_most", 1, MAX_WORKERS)
    return max(1, min(at_most, os.cpu_count() or 1))


def check_workers(workers, name="workers"):
    """``workers`` as an int in 1 … :data:`MAX_WORKERS`, or one ``ValueError`` naming ``name``."""
    return _checks.integer(workers, name, 1, MAX_WORKERS)


def _is_client(obj):
    return type(obj).__name__ == "Client"             # without importing distributed


def is_loopback(host):
    """Whether ``host`` is this machine only: in 127.0.0.0/8 or ``::1``, or a name that resolves only to them.

    Parameters
    ----------
    host : str
        An IP address (``[::1]`` with or without brackets) or a host name (resolved here, first).

    Returns
    -------
    bool
        ``False`` for ``0.0.0.0``, another address, or a name that does not resolve only to loopback.
    """
    h = host[1:-1] if host.startswith("[") and host.endswith("]") else host

    def loopback(text):
        ip = ipaddress.ip_address(text.split("%")[0])
        return (getattr(ip, "ipv4_mapped", None) or ip).is_loopback

    try:
        return loopback(h)
    except ValueError:
        pass
    try:
        found = {info[4][0] for info in socket.getaddrinfo(h, None)}
    except (OSError, UnicodeError):
        return False
    return bool(found) and all(loopback(a) for a in found)


def _credential_options(name):
    """How the caller names the credentials (in a hint, in an error's prefix) and the override:
    options on the command line (``name`` starts with ``--``), keywords in Python."""
    if name.startswith("--"):
        return "--tls-ca-file, --tls-cert and --tls-key", "--tls-ca-file, --tls-cert, --tls-key", "--insecure-scheduler"
    return "security=gspnav.base.parallel.tls_security(ca_file, cert, key)", "security", "insecure=True"


def _configured_tls():
    """Whether Dask's configuration names a CA and a client certificate and key (its YAML files, DASK_* variables)."""
    import dask
    return all(dask.config.get(f"distributed.comm.tls.{k}", None) for k in ("ca-file", "client.cert", "client.key"))


def check_scheduler(scheduler, name="scheduler", *, security=None, insecure=False):
    """``scheduler`` if it is ``None``, a ``distributed.Client`` or a scheduler address that may be used.

    Nothing connects here: a refused address is refused before any connection is tried.

    Parameters
    ----------
    scheduler : None, str or distributed.Client
        An address is ``[tcp://]host:port`` (a bare ``host:port`` gets ``tcp://``), ``tls://…``
        (as ``dask scheduler --protocol tls`` prints it), ``inproc://…`` (:data:`PROTOCOLS`).
    name : str
        Its name in the error message (``"--scheduler"`` on the command line, whose options the
        message then names).
    security : distributed.security.Security, optional
        The credentials of a ``tls://`` (``wss://``) scheduler (:func:`tls_security`); without
        them Dask's configuration must name them.  Not with a client (it holds its own) nor
        with a plain address.
    insecure : bool
        Accept a plain (:data:`PLAINTEXT`) address of another machine.

    Returns
    -------
    None, str or distributed.Client
        The address with its protocol, or ``scheduler`` itself.

    Raises
    ------
    ValueError
        Naming ``name``: not a string, empty, an unknown protocol, no port or a port outside
        1 … 65535; a plain address of a host that is not loopback (anyone who reaches that
        scheduler can run code on its workers) without ``insecure``; a ``tls://`` address
        without credentials.  Naming ``security``: not a ``Security``, or given with a client
        or a plain address.
    """
    credentials, security_name, override = _credential_options(name)
    if security is not None and type(security).__name__ != "Security":
        raise ValueError(f"{security_name}: must be a distributed.security.Security "
                         f"(gspnav.base.parallel.tls_security) or None, got {type(security).__name__}")
    if scheduler is None or _is_client(scheduler):
        if security is not None:
            raise ValueError(f"{security_name}: only with a scheduler address (a client holds its own credentials), "
                             f"got {name} {'a client' if scheduler is not None else None}")
        return scheduler
    if not isinstance(scheduler, str) or not scheduler.strip():
        raise ValueError(f"{name}: must be a scheduler address such as tls://10.0.0.5:8786, got {scheduler!r}")
    addr = scheduler.strip()
    if "://" not in addr:
        addr = "tcp://" + addr
    proto, _, rest = addr.partition("://")
    if proto not in PROTOCOLS:
        raise ValueError(f"{name}: unknown protocol {proto!r} in {scheduler!r} (tls://host:port)")
    if proto == "inproc":
        return addr
    host, _, port = rest.rpartition(":")
    if not host or not port.isdigit() or not 1 <= int(port) <= 65535:
        raise ValueError(f"{name}: must be host:port with a port in 1 … 65535 (tls://10.0.0.5:8786), "
                         f"got {scheduler!r}")
    if proto in PLAINTEXT:
        if security is not None:
            raise ValueError(f"{security_name}: TLS credentials with the plain {proto}:// address {scheduler!r}: "
                             f"use tls://{rest}")
        if not insecure and not is_loopback(host):
            raise ValueError(f"{name}: refused the plain {proto}:// address {scheduler!r} (not loopback): anyone "
                             f"who can reach that scheduler can run code on its workers and read the results; use "
                             f"tls://{rest} with {credentials} (python -m gspnav certs DIR makes them), or "
                             f"{override} on a network you trust")
    elif security is None and not _configured_tls():
        raise ValueError(f"{name}: {addr!r} needs the cluster's credentials: {credentials} (python -m gspnav "
                         "certs DIR makes them), or Dask's configuration distributed.comm.tls.ca-file, "
                         ".client.cert and .client.key")
    return addr


def tls_security(ca_file, cert, key, *, names=("ca_file", "cert", "key")):
    """The credentials of a client of a TLS cluster: ``Security(require_encryption=True, …)``.

    Parameters
    ----------
    ca_file : str or os.PathLike
        The cluster's CA certificate, PEM (``ca.pem`` of :func:`gspnav.base.certs.make_cluster_certificates`).
    cert, key : str or os.PathLike
        The client's certificate, signed by that CA, and its private key, PEM
        (``client.pem``, ``client-key.pem``).
    names : tuple of str
        The three arguments' names in an error message (``("--tls-ca-file", "--tls-cert",
        "--tls-key")`` on the command line).

    Returns
    -------
    distributed.security.Security
        Encryption required; the client's certificate and key, the CA that the scheduler's and
        the workers' certificates must be signed by.

    Raises
    ------
    ValueError
        Naming the argument: a file that does not exist or cannot be read, a CA file without a
        certificate, a certificate and a key that are not a PEM pair.
    """
    import ssl
    paths = []
    for value, name in zip((ca_file, cert, key), names):
        if value is None or not str(value).strip() or not os.path.isfile(value):
            raise ValueError(f"{name}: must be an existing PEM file, got {None if value is None else str(value)!r}")
        paths.append(os.path.abspath(value))
    try:
        ctx = ssl.create_default_context(ssl.Purpose.SERVER_AUTH, cafile=paths[0])
    except (OSError, ssl.SSLError) as exc:
        raise ValueError(f"{names[0]}: {str(ca_file)!r} is not a readable PEM certificate ({exc})") from None
    if not ctx.cert_store_stats()["x509"]:
        raise ValueError(f"{names[0]}: {str(ca_file)!r} holds no certificate")
    try:
        ctx.load_cert_chain(paths[1], paths[2])
    except (OSError, ssl.SSLError) as exc:
        raise ValueError(f"{names[1]}, {names[2]}: {str(cert)!r} and {str(key)!r} are not a readable PEM certificate "
                         f"and its private key ({exc})") from None
    from distributed.security import Security
    return Security(require_encryption=True, tls_ca_file=paths[0], tls_client_cert=paths[1], tls_client_key=paths[2])


def _local_security():
    """Credentials made for one LocalCluster and held in memory (every role the same pair)."""
    from distributed.security import Security

    cert, key = certs.temporary_credentials()
    roles = {f"tls_{role}_{kind}": value for role in ("client", "scheduler", "worker")
             for kind, value in (("cert", cert), ("key", key))}
    return Security(require_encryption=True, tls_ca_file=cert, **roles)


def connect(address, *, security=None, insecure=False, timeout=None, name="scheduler", quiet=False):
    """A ``distributed.Client`` of the scheduler at ``address``.

    Parameters
    ----------
    address : str
        A scheduler address (:func:`check_scheduler`).
    security : distributed.security.Security, optional
        The credentials of a ``tls://`` scheduler (:func:`tls_security`); default those of
        Dask's configuration.
    insecure : bool
        Accept a plain ``tcp://`` address of another machine (:func:`check_scheduler`).
    timeout : float, optional
        Seconds to wait; default :data:`SCHEDULER_TIMEOUT_S` (read at the call).
    name : str
        The argument's name in the error message (``"--scheduler"`` on the command line).
    quiet : bool
        After a failure, silence the ``distributed`` logger (its retries and shutdown would
        print after the one-line error of the command line).

    Returns
    -------
    distributed.Client

    Raises
    ------
    ValueError
        ``"<name>: cannot connect to '<address>' within <timeout> s (<error>)"`` when the
        scheduler does not answer in time, the address is refused or the scheduler refuses the
        credentials; a bad or refused address as :func:`check_scheduler` (before any
        connection is tried).
    """
    import logging

    address = check_scheduler(address, name, security=security, insecure=insecure)
    import distributed
    from distributed.security import Security
    if security is None and address.partition("://")[0] in ENCRYPTED:
        security = Security(require_encryption=True)               # Dask's configuration (checked above)
    timeout = SCHEDULER_TIMEOUT_S if timeout is None else timeout
    try:
        client = distributed.Client(address, timeout=timeout, security=security)
        if quiet:        # a scheduler lost later is the command line's one line, not the client's log
            logging.getLogger("distributed.client").setLevel(logging.CRITICAL)
        return client
    except (OSError, TimeoutError, ValueError) as exc:
        if quiet:
            logging.getLogger("distributed").setLevel(logging.CRITICAL)
        detail = str(exc).splitlines()[0] if str(exc) else ""
        raise ValueError(f"{name}: cannot connect to {address!r} within {timeout:g} s "
                         f"({type(exc).__name__}{': ' + detail if detail else ''})") from None


class Cluster:
    """A ``distributed.Client`` for one or several calls: a given one, a connection, or a LocalCluster.

    As a context manager it gives the client and closes what it opened; :meth:`start` and
    :meth:`close` do the same for a caller that keeps it across several calls (a chapter's
    :class:`gspnav.display.figures.context.Context`), so that the worker processes start once.

    Parameters
    ----------
    workers : int
        Worker processes of the LocalCluster (on 127.0.0.1, one thread each) when ``scheduler``
        is ``None``, 1 … :data:`MAX_WORKERS`.
    scheduler : None, str or distributed.Client
        See :func:`check_scheduler`; a client is used as it is (and not closed).
    security : distributed.security.Security, optional
        The credentials of a ``tls://`` scheduler address (:func:`tls_security`).
    insecure : bool
        Accept a plain ``tcp://`` address of another machine (:func:`check_scheduler`).

    Attributes
    ----------
    client : distributed.Client or None
        The client this object opened (``None`` before :meth:`start` and after :meth:`close`).
    security : distributed.security.Security or None
        The credentials of the connection: those given, or those made for the LocalCluster
        while it runs (in memory; a process without them cannot join it or submit to it).
    """

    def __init__(self, workers, scheduler=None, *, security=None, insecure=False):
        self.workers = check_workers(workers)
        self.scheduler = check_scheduler(scheduler, security=security, insecure=insecure)
        self.security, self.insecure = security, insecure
        self.client = self.cluster = None

    def start(self):
        """The client (the LocalCluster's workers start now); see :meth:`close`."""
        return self.__enter__()

    def close(self):
        """Close the client and the cluster this object opened (nothing that was passed in)."""
        self.__exit__(None, None, None)

    def __enter__(self):
        if _is_client(self.scheduler):
            return self.scheduler
        if self.scheduler is not None:
            self.client = connect(self.scheduler, security=self.security, insecure=self.insecure)
            return self.client
        import logging

        import dask
        import distributed
        # dask's nannies give their workers MALLOC_TRIM_THRESHOLD_=65536, which turns off glibc's dynamic mmap
        # threshold: every numpy temporary above 128 kB is then a fresh mmap (page faults), and a run costs twice as
        # long as in this process; one BLAS thread per worker. The cluster's own bookkeeping polls less often
        # (CLUSTER_CONFIG): with dask's defaults an idle LocalCluster of 2 workers took ~0.2 s of CPU per second here
        # (the servers' 20 ms event-loop health tick, the workers' 10 ms statistical profiler), 0.025 s with these.  TLS
        # with credentials made for this cluster (_local_security): 127.0.0.1 keeps the network out, the credentials the
        # other users of this machine; no dashboard (the HTTP server every dask server starts answers /health only,
        # CLUSTER_CONFIG); no logs (a fault is an exception: ClusterLost).  A terminal's Ctrl-C goes to the process
        # group: blocked while the cluster starts, it stays so in its loop's thread and every worker that spawns
        # (restarts too); raised once up.
        self.security = _local_security()
        try:
            with _sigint_held(), dask.config.set({"distributed.nanny.pre-spawn-environ": dict(WORKER_ENVIRON),
                                                  **CLUSTER_CONFIG}):
                self.cluster = distributed.LocalCluster(
                    n_workers=self.workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                    protocol="tls://", security=self.security, dashboard_address="127.0.0.1:0",
                    scheduler_kwargs={"dashboard": False}, silence_logs=logging.CRITICAL)
                self.client = distributed.Client(self.cluster, security=self.security)
        except BaseException:
            self.__exit__(None, None, None)
            raise
        return self.client

    def __exit__(self, *exc):
        if self.client is not None:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()
            self.security = None
        self.client = self.cluster = None
        return False


def _sigint_held():
    """SIGINT blocked in this thread while active (the threads and processes it starts inherit that;
    multiprocessing's resource tracker starts first: started later, it unblocks SIGINT in its thread)."""
    if not hasattr(signal, "pthread_sigmask"):
        return contextlib.nullcontext()
    resource_tracker.ensure_running()
    return _io.signal_state(lambda: signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT}),
                            lambda old: signal.pthread_sigmask(signal.SIG_SETMASK, old))


def chunk_ranges(n, chunk):
    """The ranges ``(start, stop)`` that cut the ``n`` ≥ 0 items ``0 … n − 1`` into pieces of ``chunk`` ≥ 1:
    ``((0, chunk), (chunk, 2·chunk), …, (…, n))``, the last may be shorter; empty for ``n = 0``."""
    n, chunk = _checks.integer(n, "n", 0), _checks.integer(chunk, "chunk", 1)
    return tuple((i, min(i + chunk, n)) for i in range(0, n, chunk))


def _call(fn, shared, job):
    return fn(shared, *job)


def _n_workers(client):
    return max(1, len(client.scheduler_info().get("workers", {})))


def map_tasks(fn, shared, jobs, *, workers=1, scheduler=None, security=None, insecure=False, sizes=None,
              progress=False, desc=None, on_result=None, unit="run"):
    """``fn(shared, *job)`` for every job: in this process, or on Dask worker processes.

    ``shared`` goes to every worker once (``Client.scatter(..., broadcast=True)``); at most two
    jobs per worker are in flight, so results do not pile up in the workers.

    A lost worker (:class:`ClusterLost`), an exception raised by a job, or in this process while it
    waits (``KeyboardInterrupt``, the command line's SIGTERM, :func:`gspnav.base.cli.sigterm_as_exception`),
    cancels the jobs in flight, releases ``shared`` on the cluster, closes a LocalCluster started
    for the call, and propagates; results already handed to ``on_result`` stay handed.

    Parameters
    ----------
    fn : callable
        A module-level function (workers import it by name), ``fn(shared, *job)``.
    shared : object
        What every job shares; picklable with ``pickle``.
    jobs : iterable of tuple
        The further arguments of each call; small (they are sent with each task).
    workers : int
        Worker processes of a LocalCluster on 127.0.0.1, 1 … :data:`MAX_WORKERS`; 1 (and
        ``scheduler`` ``None``) runs everything in this process, in job order.
    scheduler : None, str or distributed.Client
        An existing cluster: its scheduler's address (:func:`check_scheduler`) or a client
        (e.g. of a :class:`Cluster` held across calls); then ``workers`` must be 1.
    security : distributed.security.Security, optional
        The credentials of a ``tls://`` scheduler address (:func:`tls_security`; default those
        of Dask's configuration).
    insecure : bool
        Accept a plain ``tcp://`` address of another machine (:func:`check_scheduler`).
    sizes : sequence of int, optional
        Items per job, for the progress bar (default 1 each).
    progress : bool
        Show a tqdm progress bar (on stderr), labelled ``desc``, counting ``unit``.
    desc, unit : str, optional
        The progress bar's label and unit.
    on_result : callable, optional
        ``on_result(i, result)`` as each job ``i`` finishes (in any order on a cluster); the
        results are then not kept.

    Returns
    -------
    list or None
        ``fn``'s results in job order; ``None`` with ``on_result``.

    Raises
    ------
    ValueError
        ``workers`` out of range, a bad or refused ``scheduler`` (:func:`check_scheduler`),
        ``workers`` > 1 with a scheduler, an unreachable scheduler (:func:`connect`).
    ClusterLost
        A worker was lost with a job on it (the jobs finished before stay handed to ``on_result``).
    """
    workers = check_workers(workers)
    scheduler = check_scheduler(scheduler, security=security, insecure=insecure)
    if scheduler is not None and workers != 1:
        raise ValueError(f"workers: must be 1 with a scheduler (its workers run the jobs), got {workers}")
    jobs = list(jobs)
    sizes = [1] * len(jobs) if sizes is None else list(sizes)
    results = None if on_result is not None else [None] * len(jobs)

    def done(i, res):
        if on_result is not None:
            on_result(i, res)
        else:
            results[i] = res
        bar.update(sizes[i])

    from tqdm.auto import tqdm
    bar = tqdm(total=sum(sizes), disable=not progress, desc=desc, unit=unit)
    try:
        if scheduler is None and workers == 1:
            for i, job in enumerate(jobs):
                done(i, fn(shared, *job))
        else:
            with Cluster(workers, scheduler, security=security, insecure=insecure) as client:
                _map_on(client, fn, shared, jobs, done)
    finally:
        bar.close()
    return results


def _map_on(client, fn, shared, jobs, done):
    """The jobs on ``client``'s workers, a window of two per worker; ``done(i, result)`` as each finishes."""
    import distributed
    [shared_f] = client.scatter([shared], broadcast=True, hash=False)
    window = 2 * _n_workers(client)
    queue = iter(enumerate(jobs))
    pending = {}
    ac = distributed.as_completed()

    def submit():
        for i, job in queue:
            fut = client.submit(_call, fn, shared_f, job, pure=False)
            pending[fut.key] = (i, fut)
            ac.add(fut)
            return True
        return False

    try:
        for _ in range(window):
            if not submit():
                break
        for fut in ac:
            try:
                res = fut.result()
            except (distributed.KilledWorker, concurrent.futures.CancelledError) as exc:
                lost = "worker" if client.status == "running" else "scheduler"   # reconnecting: gone
                raise ClusterLost((str(exc).splitlines() or [type(exc).__name__])[0], lost=lost) from None
            i, _ = pending.pop(fut.key)
            fut.release()
            done(i, res)
            submit()
    finally:
        if pending:
            client.cancel([f for _, f in pending.values()])
        shared_f.release()


def map_chunks(fn, shared, arrays, chunk, *, workers=1, scheduler=None, security=None, insecure=False, progress=False,
               desc=None):
    """``fn(shared, *pieces)`` over chunks of per-item arrays, cut along their first axis (:func:`map_tasks`).

    Parameters
    ----------
    fn : callable
        A module-level function ``fn(shared, a0[i:j], a1[i:j], …)`` of one chunk.
    shared : object
        What every chunk shares (sent to each worker once).
    arrays : sequence of ndarray, each of shape (B, ...)
        Per-item inputs with the same first dimension ``B``; the chunks are their slices
        (:func:`chunk_ranges`), sent with each task.
    chunk : int
        Items per chunk, ≥ 1.
    workers, scheduler, security, insecure, progress, desc
        As in :func:`map_tasks` (the bar counts items).

    Returns
    -------
    list
        ``fn``'s results, one per chunk, in order.
    """
    arrays = tuple(arrays)
    n = arrays[0].shape[0] if arrays else 0
    if any(a.shape[0] != n for a in arrays):
        raise ValueError(f"arrays: must share their first dimension, got {[a.shape for a in arrays]}")
    ranges = chunk_ranges(n, chunk)
    jobs = [tuple(a[i:j] for a in arrays) for i, j in ranges]
    return map_tasks(fn, shared, jobs, workers=workers, scheduler=scheduler, security=security, insecure=insecure,
                     sizes=[j - i for i, j in ranges], progress=progress, desc=desc)
