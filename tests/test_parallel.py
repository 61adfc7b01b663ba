"""gspnav.base.parallel: the one place that runs jobs on dask workers (the Monte Carlo itself is in
tests/test_montecarlo.py and tests/test_campaign.py, bit for bit across chunks and workers)."""

import operator

import numpy as np
import pytest

from gspnav.base import parallel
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
    assert parallel.check_scheduler("10.0.0.5:8786") == "tcp://10.0.0.5:8786"
    assert parallel.check_scheduler("inproc://x", "--scheduler") == "inproc://x"
    assert parallel.check_scheduler(None) is None
    with pytest.raises(ValueError, match="^--scheduler: must be"):
        parallel.check_scheduler("x", "--scheduler")
    with pytest.raises(ValueError, match="^workers: must be 1 with a scheduler"):
        parallel.map_tasks(_add, None, [], workers=2, scheduler="127.0.0.1:1")
    with pytest.raises(ValueError, match=r"^workers: must be an integer in \[1, 64\]"):
        parallel.map_tasks(_add, None, [], workers=0)
    assert 1 <= parallel.default_workers() <= 8 and parallel.default_workers(1) == 1


def test_unreachable_scheduler_is_one_error_naming_it():
    pytest.importorskip("distributed")
    with pytest.raises(ValueError, match=r"^--scheduler: cannot connect to 'tcp://127\.0\.0\.1:1' within 1 s"):
        parallel.connect("127.0.0.1:1", timeout=1, name="--scheduler")


def test_a_local_cluster_runs_the_jobs_with_the_shared_payload_pickled_plainly():
    """Two worker processes: the read-only payload arrives whole, the results come back in job
    order, and a job's exception reaches the caller (the cluster is closed after it)."""
    pytest.importorskip("distributed")
    shared = freeze({"a": np.arange(4.0), "b": {"c": (1, 2)}, "d": "text"})
    jobs = [("a",), ("b",), ("d",), ("a",)]
    here = parallel.map_tasks(operator.getitem, shared, jobs)
    with parallel.Cluster(2) as client:
        assert len(client.scheduler_info()["workers"]) == 2
        there = parallel.map_tasks(operator.getitem, shared, jobs, scheduler=client)
        with pytest.raises(KeyError):
            parallel.map_tasks(operator.getitem, shared, [("a",), ("missing",)], scheduler=client)
    assert np.array_equal(there[0], here[0]) and there[1] == {"c": (1, 2)} and there[2] == "text"
    assert np.array_equal(there[3], shared["a"])
