"""Shared input checks: shapes, finiteness and options, raising :mod:`stridyn.errors` types.

Centralised so that every public function reports bad input the same way, with the argument's
name and the offending value in the message.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import numpy as np

from stridyn.errors import InputError, UnknownOptionError


def _short(value: Any) -> str:
    text = np.array2string(np.asarray(value), threshold=12, precision=6) if _is_arraylike(value) else repr(value)
    return text if len(text) < 200 else text[:197] + "..."


def _is_arraylike(value: Any) -> bool:
    try:
        np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError):
        return False
    return True


def as_float_array(value: Any, name: str, shape: tuple[int | None, ...] | None = None,
                   *, batch: bool = False) -> np.ndarray:
    """Convert ``value`` to a finite float64 array of the expected trailing shape.

    Args:
        value: array-like input.
        name: argument name used in error messages.
        shape: expected trailing shape; ``None`` entries match any size.
        batch: if True, any number of leading (batch) axes is accepted before ``shape``.

    Returns:
        The array (float64).

    Raises:
        InputError: wrong dtype (non-numeric, complex, bool), wrong shape, NaN or inf.
    """
    if type(value) is np.ndarray and value.dtype == np.float64:
        arr = value                                      # the hot path: already a float64 array
    else:
        arr = _converted(value, name)
    if shape is not None:
        n = len(shape)
        tail = arr.shape[arr.ndim - n:] if arr.ndim >= n else None
        ok = tail is not None and all(s is None or s == t for s, t in zip(shape, tail))
        ok = ok and (batch or arr.ndim == n)
        if not ok:
            want = "(..., " + ", ".join("n" if s is None else str(s) for s in shape) + ")" if batch \
                else "(" + ", ".join("n" if s is None else str(s) for s in shape) + ("," if n == 1 else "") + ")"
            raise InputError(f"{name} must have shape {want}, got shape {arr.shape}: {_short(value)}", value)
    # one reduction instead of an isfinite pass: a finite sum means finite entries (an overflowing sum
    # of finite entries falls through to the exact test)
    if not math.isfinite(arr.sum()) and not np.all(np.isfinite(arr)):
        raise InputError(f"{name} must be finite, got {_short(value)}", value)
    return arr


def _converted(value: Any, name: str) -> np.ndarray:
    """``value`` as a float64 array, refusing strings, None, ragged nestings, bool, complex and objects."""
    if isinstance(value, (str, bytes)) or value is None:
        raise InputError(f"{name} must be a numeric array, got {value!r}", value)
    try:
        arr_in = np.asarray(value)
    except ValueError:  # ragged nesting: numpy refuses to build the array
        raise InputError(f"{name} must be a rectangular numeric array, got a ragged nesting: {value!r}",
                         value) from None
    if arr_in.dtype == bool or np.iscomplexobj(arr_in) or arr_in.dtype == object:
        raise InputError(f"{name} must be a real numeric array, got dtype {arr_in.dtype}: {_short(value)}",
                         value)
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a numeric array, got {value!r}", value) from None


def as_positive(value: Any, name: str, *, allow_zero: bool = False) -> float:
    """A finite scalar > 0 (or >= 0 with ``allow_zero``)."""
    if type(value) is float and math.isfinite(value):
        x = value                                        # the hot path: a plain float
    else:
        x = float(as_float_array(value, name, ()))
    if x < 0 or (x == 0 and not allow_zero):
        raise InputError(f"{name} must be {'>= 0' if allow_zero else '> 0'}, got {x!r}", value)
    return x


def check_option(value: Any, name: str, allowed: Iterable[Any]) -> Any:
    """Return ``value`` if it is one of ``allowed``, else raise :class:`UnknownOptionError`."""
    allowed = tuple(allowed)
    try:
        ok = any(type(value) is type(a) and value == a for a in allowed)
    except (TypeError, ValueError):  # arrays and other values without a plain == bool
        ok = False
    if not ok:
        raise UnknownOptionError(f"{name} must be one of {', '.join(map(repr, allowed))}; got {value!r}",
                                 value)
    return value
