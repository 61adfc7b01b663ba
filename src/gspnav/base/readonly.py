"""Read-only values: what the package hands out cannot be changed by the caller.

Every public result of the package (flights, prepared per-flight data, scenario and Monte Carlo
results, module constants) is frozen with :func:`freeze`, so that mutating a returned value
raises instead of silently changing a later result (issue "no hidden state").

* NumPy arrays are marked ``writeable=False``: an array the function owns is frozen in place,
  a view of somebody else's writable array is copied first (freezing a view would not protect
  its base).
* Mappings become :class:`types.MappingProxyType` of frozen values, lists and tuples become
  tuples of frozen values; numbers, strings, ``None`` and already-immutable objects (frozen
  dataclasses) are returned as they are.
"""

from types import MappingProxyType

import numpy as np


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


def freeze(value):
    """A read-only version of ``value`` (arrays, mappings, lists and tuples recursively).

    Parameters
    ----------
    value : object

    Returns
    -------
    object
        ndarray → :func:`freeze_array`; mapping → ``MappingProxyType`` of a frozen copy;
        list / tuple → tuple of frozen items; anything else unchanged.
    """
    if isinstance(value, np.ndarray):
        return freeze_array(value)
    if isinstance(value, (dict, MappingProxyType)):
        return MappingProxyType({k: freeze(v) for k, v in value.items()})
    if isinstance(value, (list, tuple)) and not hasattr(value, "_fields"):
        return tuple(freeze(v) for v in value)
    return value


def thaw(value):
    """A plain, writable deep copy of a frozen value (dicts, lists, arrays), e.g. for JSON.

    Parameters
    ----------
    value : object

    Returns
    -------
    object
    """
    if isinstance(value, np.ndarray):
        return np.array(value, copy=True)
    if isinstance(value, (dict, MappingProxyType)):
        return {k: thaw(v) for k, v in value.items()}
    if isinstance(value, tuple) and not hasattr(value, "_fields"):
        return [thaw(v) for v in value]
    return value
