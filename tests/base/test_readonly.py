"""gspnav.base.readonly: one freeze for every read-only value (mappings as FrozenDict, which pickles)."""

import json
import pickle
from collections import namedtuple
from types import MappingProxyType

import numpy as np
import pytest

from gspnav.base.readonly import FrozenDict, freeze, freeze_array, frozen_array, thaw


def test_freeze_is_deep_and_read_only():
    src = {"a": [1, 2, {"b": np.arange(3.0)}], "c": MappingProxyType({"d": (4, [5])}), "e": FrozenDict({"f": 6})}
    f = freeze(src)
    assert isinstance(f, FrozenDict) and isinstance(f["c"], FrozenDict) and isinstance(f["e"], FrozenDict)
    assert f["a"][:2] == (1, 2) and isinstance(f["a"], tuple) and f["c"]["d"] == (4, (5,))
    assert not f["a"][2]["b"].flags.writeable
    with pytest.raises(TypeError):
        f["x"] = 1
    with pytest.raises(AttributeError):
        f.x = 1
    with pytest.raises(AttributeError):
        f.update({})
    assert f == {"a": (1, 2, f["a"][2]), "c": {"d": (4, (5,))}, "e": {"f": 6}}


def test_freezing_a_frozen_value_again_returns_it_and_a_bare_frozen_dict_is_frozen_inside():
    f = freeze({"a": [1, {"b": np.arange(2.0)}]})
    assert freeze(f) is f and freeze({"x": f})["x"] is f          # nothing rebuilt: frozen all the way
    bare = FrozenDict({"a": [1, 2], "p": np.zeros(2)})            # its values as given
    g = freeze(bare)
    assert g is not bare and g["a"] == (1, 2) and not g["p"].flags.writeable and freeze(g) is g
    assert freeze(pickle.loads(pickle.dumps(f)))["a"][0] == 1          # an unpickled one: frozen again


def test_frozen_dict_is_a_plain_read_only_mapping():
    d = FrozenDict({"b": 1, "a": 2})
    assert list(d) == ["b", "a"] and list(d.items()) == [("b", 1), ("a", 2)] and len(d) == 2
    assert "a" in d and d.get("z", 3) == 3 and d == {"a": 2, "b": 1} and d != {"a": 2}
    assert {**d} == {"b": 1, "a": 2} and repr(d) == "FrozenDict({'b': 1, 'a': 2})"
    with pytest.raises(TypeError):
        hash(d)
    assert not isinstance(d, dict)                 # the architecture test's "no writable dict" holds


def test_everything_frozen_pickles_with_the_standard_pickler():
    value = freeze({"settings": {"n": 3, "names": ["x", "y"]}, "p": np.ones((2, 3)), "label": "all"})
    back = pickle.loads(pickle.dumps(value, protocol=5))
    assert isinstance(back, FrozenDict) and isinstance(back["settings"], FrozenDict)
    assert back["settings"] == value["settings"] and np.array_equal(back["p"], value["p"])
    with pytest.raises(TypeError):
        pickle.dumps(MappingProxyType({}))         # why the package does not hand those out


def test_thaw_gives_plain_writable_json_ready_copies():
    f = freeze({"a": {"b": (1, 2)}, "c": np.zeros(2)})
    t = thaw(f)
    assert type(t) is dict and type(t["a"]) is dict and t["a"]["b"] == [1, 2] and t["c"].flags.writeable
    assert json.loads(json.dumps({k: v for k, v in t.items() if k != "c"})) == {"a": {"b": [1, 2]}}


def test_named_tuples_and_other_values_are_kept():
    P = namedtuple("P", "x y")
    p = P(1, [2])
    assert freeze(p) is p and thaw(p) is p and freeze("s") == "s" and freeze(None) is None


def test_arrays():
    base = np.arange(6.0)
    view = base[1:4]
    frozen = freeze_array(view)
    assert frozen is not view and not frozen.flags.writeable and base.flags.writeable   # the base is not frozen
    own = np.arange(3.0)
    assert freeze_array(own) is own and not own.flags.writeable
    strict = frozen_array([[1, 2], [3, 4]])
    assert strict.dtype == float and strict.shape == (2, 2)
    with pytest.raises(ValueError):
        strict.setflags(write=True)
