"""Read-only values: what the package hands out cannot be changed by the caller.

Every public result of the package (flights, prepared per-flight data, scenario and Monte Carlo
results, module constants) is frozen with :func:`freeze`, so that mutating a returned value
raises instead of silently changing a later result (issue "no hidden state").

* NumPy arrays are marked ``writeable=False`` (:func:`freeze_array`): an array the function
  owns is frozen in place, a view of somebody else's writable array is copied first (freezing a
  view would not protect its base).  :func:`frozen_array` is stricter: a copy whose flag cannot
  be set back (the :class:`gspnav.model.flight.Flight` arrays).
* Mappings become :class:`FrozenDict` of frozen values, lists and tuples become tuples of
  frozen values; numbers, strings, ``None`` and already-immutable objects (frozen dataclasses,
  named tuples) are returned as they are.

Everything :func:`freeze` returns pickles with the standard ``pickle`` (a
:class:`types.MappingProxyType` would not), so frozen results and constants can be sent to worker
processes (:mod:`gspnav.base.parallel`) as they are.
"""

from collections.abc import Mapping

import numpy as np


class FrozenDict(Mapping):
    """A read-only mapping: no item assignment, no ``pop`` / ``update``, no new attributes.

    Compares equal to a dict with the same items, keeps the insertion order, and pickles (as
    ``FrozenDict(dict)``).  Made by :func:`freeze` from any mapping; its values are not frozen
    by the constructor itself.

    Parameters
    ----------
    data : mapping or iterable of (key, value), optional
        As for ``dict(data)``.
    """

    __slots__ = ("_data", "_deep")

    def __init__(self, data=()):
        object.__setattr__(self, "_data", dict(data))
        object.__setattr__(self, "_deep", False)      # True when freeze() made it: its values are frozen

    def __getitem__(self, key):
        return self._data[key]

    def __iter__(self):
        return iter(self._data)

    def __len__(self):
        return len(self._data)

    def __contains__(self, key):
        return key in self._data

    def get(self, key, default=None):
        """The value of ``key``, or ``default`` when it is absent."""
        return self._data.get(key, default)

    def keys(self):
        """A view of the keys (read-only, as the mapping)."""
        return self._data.keys()

    def values(self):
        """A view of the values."""
        return self._data.values()

    def items(self):
        """A view of the ``(key, value)`` pairs."""
        return self._data.items()

    def __eq__(self, other):
        if isinstance(other, FrozenDict):
            return self._data == other._data
        if isinstance(other, Mapping):
            return self._data == dict(other.items())
        return NotImplemented

    __hash__ = None

    def __repr__(self):
        return f"FrozenDict({self._data!r})"

    def __setattr__(self, name, value):
        raise AttributeError("FrozenDict is read-only")

    def __delattr__(self, name):
        raise AttributeError("FrozenDict is read-only")

    def __reduce__(self):
        return (FrozenDict, (self._data,))


def freeze_array(a, *, copy=False):
    """``a`` as a read-only ndarray.

    Parameters
    ----------
    a : array_like
    copy : bool
        Copy even when ``a`` is an ndarray that owns its data.

    Returns
    -------
    ndarray
        Read-only.  ``a`` itself (marked read-only) when it is an ndarray owning its data and
        ``copy`` is false; otherwise a read-only copy (for a view of a writable base, or any
        other input).
    """
    if isinstance(a, np.ndarray) and not copy and (a.base is None or not _base_writeable(a)):
        a.setflags(write=False)
        return a
    out = np.array(a, copy=True)
    out.setflags(write=False)
    return out


def _base_writeable(a):
    base = a
    while isinstance(base, np.ndarray) and base.base is not None:
        base = base.base
    return not isinstance(base, np.ndarray) or base.flags.writeable


def frozen_array(a):
    """A read-only float copy of ``a`` whose WRITEABLE flag cannot be set again.

    The data live in an immutable ``bytes`` buffer, so ``setflags(write=True)`` raises
    ``ValueError`` (a plain copy with ``writeable=False`` could be made writeable again).

    Parameters
    ----------
    a : array_like
        Converted to float.

    Returns
    -------
    ndarray, the shape of ``a``, dtype float64
    """
    a = np.asarray(a, dtype=float)
    return np.frombuffer(np.ascontiguousarray(a).tobytes(), dtype=float).reshape(a.shape)


def freeze(value):
    """A read-only version of ``value`` (arrays, mappings, lists and tuples recursively).

    Parameters
    ----------
    value : object

    Returns
    -------
    object
        ndarray → :func:`freeze_array`; mapping (``dict``, :class:`FrozenDict`,
        ``types.MappingProxyType``, any ``collections.abc.Mapping``) → :class:`FrozenDict`
        of frozen values; list / tuple (not a named tuple) → tuple of frozen items; anything
        else unchanged.  A :class:`FrozenDict` that ``freeze`` made is returned as it is.
    """
    if isinstance(value, np.ndarray):
        return freeze_array(value)
    if isinstance(value, FrozenDict) and value._deep:
        return value                                 # made by freeze: frozen all the way down
    if isinstance(value, Mapping):
        out = FrozenDict({k: freeze(v) for k, v in value.items()})
        object.__setattr__(out, "_deep", True)
        return out
    if isinstance(value, (list, tuple)) and not hasattr(value, "_fields"):
        return tuple(freeze(v) for v in value)
    return value


def thaw(value):
    """A plain, writable deep copy of a frozen value (dicts, lists, arrays), e.g. for JSON.

    Parameters
    ----------
    value : object
        A value :func:`freeze` made, or any other.

    Returns
    -------
    object
        ndarray → writable copy; mapping (a :class:`FrozenDict` or any other) → ``dict``;
        tuple (not a named tuple) → list; anything else unchanged.
    """
    if isinstance(value, np.ndarray):
        return np.array(value, copy=True)
    if isinstance(value, Mapping):
        return {k: thaw(v) for k, v in value.items()}
    if isinstance(value, tuple) and not hasattr(value, "_fields"):
        return [thaw(v) for v in value]
    return value
