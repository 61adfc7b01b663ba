"""Tests of gspnav.model.flight: the reference flight as package data, the Flight record deeply
read-only and shareable, and a good copy of the files loading identically (the bad-input cases
of Flight and read_flight are in tests/test_bad_inputs.py)."""

import dataclasses
import json
import pickle
from pathlib import Path

import numpy as np
import pytest

from gspnav.base.readonly import FrozenDict
from gspnav.model import flight as fl
from gspnav.model.flight import Flight, load_reference, read_flight, reference

ROOT = Path(__file__).resolve().parents[1]


def test_reference_data_are_package_data_and_the_files_of_data():
    """``gspnav.data`` is the top-level data/ folder (its home), read through importlib.resources."""
    files = fl.reference_files()
    for name in (fl.CSV_NAME, fl.JSON_NAME):
        assert (files / name).read_bytes() == (ROOT / "data" / name).read_bytes()
    assert Path(str(files)).resolve() == (ROOT / "data").resolve()


def test_good_copy_loads_identically(tmp_path):
    for name in (fl.CSV_NAME, fl.JSON_NAME):
        (tmp_path / name).write_bytes((fl.reference_files() / name).read_bytes())
    a, b = load_reference(tmp_path), reference()
    for name in ("t", "wdot", "r", "v"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert a.dt == b.dt == 0.06 and a.site == b.site and a.events == b.events and a.meta == b.meta


def _mutations(f):
    """Every way a caller might try to change what reference() handed out."""
    yield "t[0] = 1", lambda: f.t.__setitem__(0, 1.0)
    yield "wdot *= 2", lambda: np.multiply(f.wdot, 2, out=f.wdot)
    yield "r[:] = 0", lambda: f.r.__setitem__(slice(None), 0.0)
    yield "v.setflags(write=True)", lambda: f.v.setflags(write=True)
    yield "dt = 1", lambda: setattr(f, "dt", 1.0)
    yield "t = other", lambda: setattr(f, "t", np.zeros(3))
    yield "events[x] = 1", lambda: f.events.__setitem__("liftoff", 5.0)
    yield "del events[x]", lambda: f.events.__delitem__("liftoff")
    yield "events.pop", lambda: f.events.pop("liftoff")
    yield "events.update", lambda: f.events.update(liftoff=5.0)
    yield "events._data[x]", lambda: setattr(f.events, "_data", {})
    yield "meta[x] = 1", lambda: f.meta.__setitem__("dt_s", 1.0)
    yield "meta.site.name", lambda: f.meta["site"].__setitem__("name", "elsewhere")
    yield "meta.events_s[x]", lambda: f.meta["events_s"].__setitem__("liftoff", 9.0)
    yield "meta.checkpoints[0][x]", lambda: f.meta["checkpoints"][0].__setitem__("value", 0.0)
    yield "meta.checkpoints.append", lambda: f.meta["checkpoints"].append({})
    yield "meta.conflicts[0] = x", lambda: f.meta["conflicts"].__setitem__(0, "x")
    yield "meta.programme.pitch_table[0]", lambda: f.meta["programme"]["pitch_table_t_s_deg"][0].__setitem__(0, 1.0)
    yield "meta.vehicle.x.value", lambda: f.meta["vehicle"]["payload_kg"].__setitem__("value", 1.0)


MUTATIONS = [name for name, _ in _mutations(None)]


@pytest.mark.parametrize("what", MUTATIONS)
def test_reference_is_deeply_read_only(what):
    f = reference()
    attempt = dict(_mutations(f))[what]
    with pytest.raises((ValueError, TypeError, AttributeError, dataclasses.FrozenInstanceError)):
        attempt()


def test_a_later_reference_is_unchanged_after_all_mutation_attempts():
    f = reference()
    for _, attempt in _mutations(f):
        try:
            attempt()
        except (ValueError, TypeError, AttributeError, dataclasses.FrozenInstanceError):
            pass
    g, fresh = reference(), load_reference()
    assert g is f
    for name in ("t", "wdot", "r", "v"):
        np.testing.assert_array_equal(getattr(g, name), getattr(fresh, name))
    assert g.dt == fresh.dt and g.events == fresh.events and g.meta == fresh.meta
    assert g.meta["site"]["name"] == "Baikonur Site 31/6" and g.events["liftoff"] == 0.0


def test_flight_copies_its_inputs():
    f = reference()
    t, w = np.array(f.t[:50]), np.array(f.wdot[:50])
    ev, meta = {"liftoff": 0.0}, {"note": ["a", {"b": 1}]}
    g = Flight(t=t, wdot=w, r=f.r[:50], v=f.v[:50], dt=f.dt, site=f.site, events=ev, meta=meta)
    t[1], w[0, 0], ev["liftoff"] = 99.0, 99.0, 99.0
    meta["note"][1]["b"] = 2
    assert g.t[1] == f.t[1] and g.wdot[0, 0] == f.wdot[0, 0] and g.events["liftoff"] == 0.0
    assert g.meta["note"][1]["b"] == 1 and isinstance(g.meta["note"], tuple)


def test_replace_validates_again():
    f = reference()
    g = dataclasses.replace(f, t=f.t[:10], wdot=f.wdot[:10], r=f.r[:10], v=f.v[:10])
    assert g.n == 10 and g.events == f.events
    with pytest.raises(ValueError, match=r"^Flight\.dt: "):
        dataclasses.replace(f, dt=float("nan"))


def test_frozen_containers_compare_and_pickle():
    d = FrozenDict({"a": 1.0, "b": FrozenDict({"c": (1, 2)})})
    assert d == {"a": 1.0, "b": {"c": (1, 2)}} and len(d) == 2 and list(d) == ["a", "b"]
    assert pickle.loads(pickle.dumps(d)) == d
    f = reference()
    g = pickle.loads(pickle.dumps(f))
    np.testing.assert_array_equal(g.r, f.r)
    assert g.meta == f.meta and not g.r.flags.writeable


def test_a_segment_keeps_its_times():
    """The tail after a correction (observability.tail_sensitivity) is a valid Flight on the grid."""
    f = reference()
    n_c = 4925
    g = dataclasses.replace(f, t=f.t[n_c:], wdot=f.wdot[n_c:], r=f.r[n_c:], v=f.v[n_c:])
    assert g.t[0] == f.t[n_c] and g.n == f.n - n_c


def test_event_outside_a_shortened_flight_is_allowed_in_memory():
    """Flight itself does not require events inside it (a head of the flight keeps the events);
    read_flight does, for the files (tests/test_bad_inputs.py)."""
    f = reference()
    g = Flight(t=f.t[:5], wdot=f.wdot[:5], r=f.r[:5], v=f.v[:5], dt=f.dt, site=f.site, events=f.events)
    assert g.events["third_stage_cutoff"] > g.t[-1]


def test_read_flight_names_the_json_line_of_a_syntax_error(tmp_path):
    c = tmp_path / "f.csv"
    c.write_bytes((fl.reference_files() / fl.CSV_NAME).read_bytes())
    j = tmp_path / "f.json"
    j.write_text('{\n "dt_s": 0.06,\n "n_samples" 8800\n}\n')
    with pytest.raises(fl.FlightFileError, match=r"f\.json: row 3, field '-': not valid JSON") as info:
        read_flight(c, j)
    assert info.value.row == 3 and info.value.path.endswith("f.json")
    json.loads((fl.reference_files() / fl.JSON_NAME).read_text(encoding="utf-8"))  # the real one is fine
