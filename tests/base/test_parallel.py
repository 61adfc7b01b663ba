"""gspnav.base.parallel: the one place that runs jobs on dask workers (the Monte Carlo itself is in
tests/experiments/test_montecarlo.py and tests/experiments/test_campaign.py, bit for bit across chunks and
workers; a TLS cluster of other processes in tests/base/test_security.py).

Who may connect: a plain address of a host that is not loopback is refused before anything
connects; a TLS address needs credentials; the LocalCluster speaks TLS with its own in-memory
credentials and refuses a client without them (a plain client, another cluster's credentials, a
TLS handshake without a certificate)."""

import contextlib
import operator
import os
import signal
import socket
import ssl
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

from gspnav.base import cli, parallel
from gspnav.base.readonly import freeze


def test_chunk_ranges_cover_the_items_in_order():
    assert parallel.chunk_ranges(7, 3) == ((0, 3), (3, 6), (6, 7))
    assert parallel.chunk_ranges(6, 6) == ((0, 6),) and parallel.chunk_ranges(0, 4) == ()
    with pytest.raises(ValueError, match="^chunk:"):
        parallel.chunk_ranges(5, 0)


def _add(shared, a, b):
    return shared["offset"] + a + b


def test_map_tasks_in_this_process_keeps_the_order_and_reports_each_result():
    shared = freeze({"offset": 10})
    assert parallel.map_tasks(_add, shared, [(1, 2), (3, 4)]) == [13, 17]
    seen = []
    assert parallel.map_tasks(_add, shared, [(1, 2), (3, 4)], on_result=lambda i, r: seen.append((i, r))) is None
    assert seen == [(0, 13), (1, 17)]


def test_map_chunks_cuts_every_array_the_same_way():
    a, b = np.arange(7.0), np.arange(7.0) * 10
    out = parallel.map_chunks(lambda s, x, y: (s, x.tolist(), y.tolist()), "S", (a, b), 3)
    assert out == [("S", [0, 1, 2], [0, 10, 20]), ("S", [3, 4, 5], [30, 40, 50]), ("S", [6], [60])]
    with pytest.raises(ValueError, match="^arrays: must share their first dimension"):
        parallel.map_chunks(_add, None, (a, b[:3]), 3)


@pytest.mark.parametrize("scheduler, match", [
    ("nonsense", "^scheduler: must be host:port"), ("", "^scheduler: must be a scheduler address"),
    ("ftp://a:1", "^scheduler: unknown protocol"), ("h:99999", "^scheduler: must be host:port"),
    (8786, "^scheduler: must be a scheduler address"),
])
def test_bad_scheduler_is_one_error_naming_it(scheduler, match):
    with pytest.raises(ValueError, match=match):
        parallel.check_scheduler(scheduler)


def test_scheduler_addresses_and_worker_counts():
    assert parallel.check_scheduler("127.0.0.1:8786") == "tcp://127.0.0.1:8786"
    assert parallel.check_scheduler("10.0.0.5:8786", insecure=True) == "tcp://10.0.0.5:8786"
    assert parallel.check_scheduler("inproc://x", "--scheduler") == "inproc://x"
    assert parallel.check_scheduler(None) is None
    with pytest.raises(ValueError, match="^--scheduler: must be"):
        parallel.check_scheduler("x", "--scheduler")
    with pytest.raises(ValueError, match="^workers: must be 1 with a scheduler"):
        parallel.map_tasks(_add, None, [], workers=2, scheduler="127.0.0.1:1")
    with pytest.raises(ValueError, match=r"^workers: must be an integer in \[1, 64\]"):
        parallel.map_tasks(_add, None, [], workers=0)
    assert 1 <= parallel.default_workers() <= 8 and parallel.default_workers(1) == 1


@pytest.mark.parametrize("host, loopback", [
    ("127.0.0.1", True), ("127.8.9.10", True), ("::1", True), ("[::1]", True), ("localhost", True),
    ("::ffff:127.0.0.1", True), ("0.0.0.0", False), ("10.0.0.5", False), ("::", False), ("fe80::1", False),
    ("no-such-host.invalid", False),
])
def test_loopback_is_this_machine_only(host, loopback):
    assert parallel.is_loopback(host) is loopback


@pytest.fixture
def no_connection(monkeypatch):
    """Any attempt to open a connection fails the test (a refusal must come before it)."""
    def refuse(*args, **kwargs):
        raise AssertionError(f"a connection was attempted: {args[1:]}")
    for name in ("connect", "connect_ex"):
        monkeypatch.setattr(socket.socket, name, refuse)
    monkeypatch.setattr(socket, "create_connection", refuse)


@pytest.mark.parametrize("address", ["tcp://10.255.255.1:8786", "10.255.255.1:8786", "tcp://0.0.0.0:8786",
                                     "ws://10.255.255.1:8786", "ucx://10.255.255.1:8786", "tcp://[fe80::1]:8786"])
def test_a_plain_address_of_another_machine_is_refused_before_connecting(address, no_connection):
    """Without the refusal, 10.255.255.1 (routed nowhere) would hang until the 30 s timeout."""
    with pytest.raises(ValueError, match=r"^scheduler: refused the plain \w+:// address .* anyone who can reach that "
                                         r"scheduler can run code on its workers .* use tls://.* insecure=True") as e:
        parallel.connect(address, timeout=30)
    assert "\n" not in str(e.value)
    with pytest.raises(ValueError, match=r"^--scheduler: refused .* --tls-ca-file, --tls-cert and --tls-key .* "
                                         r"--insecure-scheduler"):
        parallel.check_scheduler(address, "--scheduler")
    assert parallel.check_scheduler(address, insecure=True).endswith(":8786")
    with pytest.raises(ValueError, match="^scheduler: refused"):
        parallel.map_tasks(_add, None, [(1, 2)], scheduler=address)


def test_a_loopback_plain_address_is_accepted_and_tls_needs_credentials(no_connection, monkeypatch, tmp_path):
    import dask
    for address in ("tcp://127.0.0.1:8786", "localhost:8786", "tcp://[::1]:8786"):
        assert parallel.check_scheduler(address).startswith("tcp://")
    monkeypatch.setattr(dask, "config", dask.config)
    with dask.config.set({"distributed.comm.tls.ca-file": None, "distributed.comm.tls.client.cert": None,
                          "distributed.comm.tls.client.key": None}):
        with pytest.raises(ValueError, match=r"^scheduler: 'tls://10\.0\.0\.5:8786' needs the cluster's credentials: "
                                             r"security=.* or Dask's configuration"):
            parallel.connect("tls://10.0.0.5:8786", timeout=30)
    with dask.config.set({"distributed.comm.tls.ca-file": "ca.pem", "distributed.comm.tls.client.cert": "c.pem",
                          "distributed.comm.tls.client.key": "k.pem"}):
        assert parallel.check_scheduler("tls://10.0.0.5:8786") == "tls://10.0.0.5:8786"


def test_security_goes_with_a_tls_address_only(no_connection):
    pytest.importorskip("distributed")
    from distributed.security import Security
    sec = Security(require_encryption=True)
    assert parallel.check_scheduler("tls://10.0.0.5:8786", security=sec) == "tls://10.0.0.5:8786"
    with pytest.raises(ValueError, match="^security: TLS credentials with the plain tcp:// address"):
        parallel.check_scheduler("tcp://127.0.0.1:8786", security=sec)
    with pytest.raises(ValueError, match="^security: only with a scheduler address"):
        parallel.check_scheduler(None, security=sec)
    with pytest.raises(ValueError, match="^security: must be a distributed.security.Security"):
        parallel.check_scheduler("tls://10.0.0.5:8786", security=("ca.pem", "c.pem", "k.pem"))


def test_tls_security_checks_its_files(tmp_path):
    pytest.importorskip("distributed")
    from gspnav.base import certs
    a = certs.make_cluster_certificates(tmp_path / "a")
    b = certs.make_cluster_certificates(tmp_path / "b")
    sec = parallel.tls_security(a["ca"], a["client_cert"], a["client_key"])
    assert sec.require_encryption and sec.tls_client_cert == str(a["client_cert"]) and sec.tls_ca_file == str(a["ca"])
    names = ("--tls-ca-file", "--tls-cert", "--tls-key")
    with pytest.raises(ValueError, match="^--tls-ca-file: must be an existing PEM file, got '.*missing.pem'"):
        parallel.tls_security(tmp_path / "missing.pem", a["client_cert"], a["client_key"], names=names)
    with pytest.raises(ValueError, match="^--tls-ca-file: .* is not a readable PEM certificate"):
        parallel.tls_security(a["client_key"], a["client_cert"], a["client_key"], names=names)
    with pytest.raises(ValueError, match="^--tls-cert, --tls-key: .* are not a readable PEM certificate and its "
                                         "private key"):
        parallel.tls_security(a["ca"], a["client_cert"], b["client_key"], names=names)
    with pytest.raises(ValueError, match="^key: must be an existing PEM file, got None"):
        parallel.tls_security(a["ca"], a["client_cert"], None)


def _refused_handshake(address):
    """A TLS connection that shows no certificate: the server's alert (or its closing) ends it."""
    host, port = address.removeprefix("tls://").rsplit(":", 1)
    ctx = ssl.create_default_context()
    ctx.check_hostname, ctx.verify_mode = False, ssl.CERT_NONE
    with socket.create_connection((host, int(port)), timeout=5) as raw:
        try:
            with ctx.wrap_socket(raw) as tls:
                return tls.recv(1) == b""
        except (ssl.SSLError, ConnectionError):
            return True


def _http_status(port, path):
    import urllib.error
    import urllib.request
    try:
        with urllib.request.urlopen(f"http://127.0.0.1:{port}{path}", timeout=5) as r:
            return r.status
    except urllib.error.HTTPError as exc:
        return exc.code


def test_unreachable_scheduler_is_one_error_naming_it():
    pytest.importorskip("distributed")
    with pytest.raises(ValueError, match=r"^--scheduler: cannot connect to 'tcp://127\.0\.0\.1:1' within 1 s"):
        parallel.connect("127.0.0.1:1", timeout=1, name="--scheduler")


def test_a_local_cluster_runs_the_jobs_with_the_shared_payload_pickled_plainly():
    """Two worker processes: the read-only payload arrives whole, the results come back in job
    order, and a job's exception reaches the caller (the cluster is closed after it).  The
    cluster speaks TLS on 127.0.0.1 with credentials of its own, without a dashboard, and refuses
    whoever does not hold them."""
    distributed = pytest.importorskip("distributed")
    from distributed.security import Security

    from gspnav.base import certs
    shared = freeze({"a": np.arange(4.0), "b": {"c": (1, 2)}, "d": "text"})
    jobs = [("a",), ("b",), ("d",), ("a",)]
    here = parallel.map_tasks(operator.getitem, shared, jobs)
    local = parallel.Cluster(2)
    with local as client:
        assert len(client.scheduler_info()["workers"]) == 2
        there = parallel.map_tasks(operator.getitem, shared, jobs, scheduler=client)
        with pytest.raises(KeyError):
            parallel.map_tasks(operator.getitem, shared, [("a",), ("missing",)], scheduler=client)
        address = client.scheduler.address
        assert address.startswith("tls://127.0.0.1:") and local.security.require_encryption
        port = client.scheduler_info()["services"]["dashboard"]        # dask's HTTP server: /health only
        assert _http_status(port, "/health") == 200 and _http_status(port, "/info/main/workers.html") == 404
        assert _http_status(port, "/status") == 404
        with parallel.connect(address, security=local.security, timeout=5) as again:
            assert again.submit(operator.add, 1, 2).result() == 3
        other = certs.temporary_credentials()
        stranger = Security(require_encryption=True, tls_ca_file=other[0], tls_client_cert=other[0],
                            tls_client_key=other[1])
        with pytest.raises(ValueError, match="^scheduler: cannot connect to 'tls://127.0.0.1:.*' within 5 s"):
            parallel.connect(address, security=stranger, timeout=5)
        with pytest.raises(OSError):
            distributed.Client(address.replace("tls://", "tcp://"), timeout=5)
        assert _refused_handshake(address)
    assert local.security is None
    assert np.array_equal(there[0], here[0]) and there[1] == {"c": (1, 2)} and there[2] == "text"
    assert np.array_equal(there[3], shared["a"])


# ----------------------------------------------------------------------------- faults (issue 26)
def test_a_lost_worker_stops_the_map_in_one_error():
    """A job that ends its worker process (``os._exit``): the LocalCluster does not run it again on
    the other worker, the call raises ClusterLost, and the cluster goes on (the nanny restarts it)."""
    pytest.importorskip("distributed")
    with parallel.Cluster(2) as client:
        with pytest.raises(parallel.ClusterLost, match=r"^worker lost \(.+\)$"):
            parallel.map_tasks(os._exit, 17, [()], scheduler=client)
        assert parallel.map_tasks(operator.add, 1, [(2,), (3,)], scheduler=client) == [3, 4]


def _sleep_then(shared, i):
    time.sleep(0.5)
    return i


def test_a_lost_scheduler_stops_the_map_in_one_error_naming_the_scheduler():
    """The scheduler closed while jobs run (an external cluster's scheduler stopped): the client
    reconnects in vain and Dask cancels the futures; the call raises ClusterLost naming the
    scheduler, not a worker (the command line: "scheduler lost; N of M chunks stored; …")."""
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None)
    client = distributed.Client(cluster)
    try:
        threading.Timer(1.0, lambda: client.sync(cluster.scheduler.close)).start()
        with pytest.raises(parallel.ClusterLost, match=r"^scheduler lost") as info:
            parallel.map_tasks(_sleep_then, None, [(i,) for i in range(40)], scheduler=client)
        assert info.value.lost == "scheduler"
    finally:
        for close in (client.close, cluster.close):     # the scheduler is gone: do not wait for it
            with contextlib.suppress(Exception):
                close(timeout=0.5)


def test_the_command_line_says_a_lost_worker_in_its_one_line(capsys):
    line = "worker lost; 3 of 9 chunks stored; run the same command again to resume"

    def command():
        raise parallel.ClusterLost("what Dask said", line)
    assert cli.run("prog", command) == 1 and capsys.readouterr().err == f"prog: {line}\n"


#: A command on a LocalCluster of 2 workers that run 40 jobs of 2 s (a worker interrupted in one
#: ends it, closes and prints its traceback before the cluster is closed); "running" once they are
#: up.  Few, long jobs: the submission is over at once, so the signal finds the command waiting for
#: them (4000 jobs of 0.05 s took longer to submit than the test waited on a loaded machine), and
#: a command that ignored it would run 40 s and exit 0.
_SLEEPING_CLUSTER = textwrap.dedent("""
    import sys, time
    from gspnav.base import cli, parallel

    def command():
        with parallel.Cluster(2) as client:
            print("running", flush=True)
            parallel.map_tasks(time.sleep, 2.0, [()] * 40, scheduler=client)

    if __name__ == "__main__":
        sys.exit(cli.run("prog", command))
""")


def _default_sigint():
    """In the child: Ctrl-C as in an interactive shell (a pytest-xdist worker ignores SIGINT, and a
    process started with SIGINT ignored keeps ignoring it, as a shell's background job does: the
    command then ran to its end and exited 0 in CI)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_ctrl_c_on_a_local_cluster_prints_the_one_line_only(tmp_path):
    """Ctrl-C as a terminal sends it, to the whole process group, while the workers run: the
    command's one line and exit 130, no traceback of a worker (they start with SIGINT blocked)."""
    pytest.importorskip("distributed")
    script = tmp_path / "sleeping_cluster.py"
    script.write_text(_SLEEPING_CLUSTER)
    proc = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True, preexec_fn=_default_sigint)
    try:
        assert proc.stdout.readline() == "running\n"
        time.sleep(3.0)                                     # the jobs are on the workers
        os.killpg(proc.pid, signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert (proc.returncode, err) == (130, "prog: interrupted\n")
