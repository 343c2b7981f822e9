"""Shared input checks: types, shapes, finiteness, angle units, sizes and options, raising
:mod:`stridyn.errors` types.

Centralised so that every public function reports bad input the same way, with the argument's
name and the offending value in the message. The rules, the same everywhere:

- arrays and scalars are real numbers: ``str`` (even ``'0.5'``), ``bytes``, ``bool``, complex and
  object values are refused, never converted;
- radian inputs lie within ±2π (:func:`angle_bound`): a larger angle is almost always degrees passed
  where radians are expected, so it is refused with a message saying so; deliberate multi-turn joints
  opt out with ``with stridyn.multi_turn(): ...`` (the one mechanism, for every radian input);
- joint indices, counts and sizes are integers (``int`` or numpy integers, not ``bool``, not a float
  that ``int()`` would truncate); a size that decides how much memory or time a call takes has a cap
  (:func:`as_count`), so a typo such as ``grid=10**9`` is an error naming the cap, not a 16 GB allocation;
- an empty batch (N = 0) gives an empty result of the right shape (``N = 0`` leading axis), never an error.
"""

from __future__ import annotations

import contextlib
import contextvars
import math
from collections.abc import Iterable, Iterator
from typing import Any

import numpy as np

from stridyn.errors import InputError, UnknownOptionError


def _short(value: Any) -> str:
    text = np.array2string(np.asarray(value), threshold=12, precision=6) if _is_arraylike(value) else repr(value)
    return text if len(text) < 200 else text[:197] + "..."


def _is_arraylike(value: Any) -> bool:
    try:
        return np.asarray(value).dtype.kind in "iufcb"
    except (TypeError, ValueError, OverflowError):
        return False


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
    if arr_in.dtype.kind not in "iuf":                 # bool, complex, str, bytes, objects, dates, voids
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


# ------------------------------------------------------------------------------------------ angles
#: Default bound on |angle| [rad] of every radian input: one turn either way.
DEFAULT_ANGLE_BOUND = 2.0 * math.pi

_ANGLE_BOUND: contextvars.ContextVar[float] = contextvars.ContextVar("stridyn_angle_bound",
                                                                     default=DEFAULT_ANGLE_BOUND)


def current_angle_bound() -> float:
    """The bound on |angle| [rad] in force (``math.inf`` inside :func:`multi_turn`)."""
    return _ANGLE_BOUND.get()


@contextlib.contextmanager
def angle_bound(bound: float | None) -> Iterator[float]:
    """Within the ``with`` block, radian inputs may reach ``±bound`` [rad] (``None``: no bound).

    The bound is per thread / task (a :mod:`contextvars` variable): set it inside a sweep's ``fn``
    for its workers. The default, :data:`DEFAULT_ANGLE_BOUND` = 2π, catches degrees passed as radians.

    Args:
        bound: the largest accepted |angle| [rad], > 0; ``None`` or ``math.inf`` for no bound.

    Raises:
        InputError: ``bound`` not a number > 0.
    """
    if bound is None or type(bound) is float and bound == math.inf:
        value = math.inf
    else:
        value = as_positive(bound, "bound")
    token = _ANGLE_BOUND.set(value)
    try:
        yield value
    finally:
        _ANGLE_BOUND.reset(token)


def multi_turn() -> contextlib.AbstractContextManager[float]:
    """``with stridyn.multi_turn(): ...`` accepts radian inputs of any size (deliberate multi-turn joints).

    The same as ``angle_bound(None)``; outside the block, angles beyond ±2π are refused as probable degrees.
    """
    return angle_bound(None)


def _bound_text(bound: float) -> str:
    return "±2π" if bound == DEFAULT_ANGLE_BOUND else f"±{bound:g} rad"


def check_angles(arr: np.ndarray, name: str, value: Any = None) -> np.ndarray:
    """``arr`` (finite float array of angles [rad]) if every |angle| is within :func:`angle_bound`.

    Raises:
        InputError: an angle beyond the bound; the message names it and suggests degrees.
    """
    bound = _ANGLE_BOUND.get()
    if arr.size and bound != math.inf:
        big = np.abs(arr)
        if big.max() > bound:
            i = np.unravel_index(int(np.argmax(big)), arr.shape)
            at = f"{name}[{', '.join(map(str, i))}]" if arr.ndim else name
            raise InputError(f"{at} = {float(arr[i])!r} rad is beyond {_bound_text(bound)}: degrees? use "
                             f"np.radians(...) (or stridyn.multi_turn() for a deliberate multi-turn joint)",
                             arr if value is None else value)
    return arr


def as_angles(value: Any, name: str, shape: tuple[int | None, ...] | None = None, *,
              batch: bool = False) -> np.ndarray:
    """:func:`as_float_array` of angles [rad], also within :func:`angle_bound` (see the module docstring).

    Raises:
        InputError: as :func:`as_float_array`, or an angle beyond the bound (probably degrees).
    """
    return check_angles(as_float_array(value, name, shape, batch=batch), name, value)


def as_angle(value: Any, name: str) -> float:
    """One angle [rad]: a real number (not str, not bool), finite, within :func:`angle_bound`."""
    if type(value) is float and math.isfinite(value) and abs(value) <= _ANGLE_BOUND.get():
        return value                                     # the hot path
    return float(as_angles(value, name, ()))


# ------------------------------------------------------------------------------------------ integers
def as_int(value: Any, name: str, *, low: int | None = None, high: int | None = None) -> int:
    """An integer (``int`` or numpy integer; not ``bool``, not a float or a string) in ``[low, high]``.

    Raises:
        InputError: not an integer, or out of range (the message names the value and the range).
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise InputError(f"{name} must be an integer, got {type(value).__name__} {value!r}", value)
    i = int(value)
    if low is not None and i < low or high is not None and i > high:
        rng = f">= {low}" if high is None else f"<= {high}" if low is None else f"in [{low}, {high}]"
        raise InputError(f"{name} must be an integer {rng}, got {i!r}", value)
    return i


def as_count(value: Any, name: str, *, low: int = 1, cap: int, what: str = "") -> int:
    """A size argument (samples, steps, starts ...): an integer >= ``low`` and <= ``cap``.

    The cap keeps one call's memory and time bounded; the message names the value and the cap.

    Raises:
        InputError: not an integer, below ``low``, or above ``cap``.
    """
    i = as_int(value, name, low=low)
    if i > cap:
        raise InputError(f"{name}={i!r} is above the cap of {cap}{' ' + what if what else ''} (it bounds the "
                         f"call's memory and time; split the work into several calls)", value)
    return i


def as_flag(value: Any, name: str) -> bool:
    """A boolean option: ``True``/``False`` (or numpy bools) only, not ``1``, ``'yes'`` or ``None``."""
    if not isinstance(value, (bool, np.bool_)):
        raise InputError(f"{name} must be True or False, got {type(value).__name__} {value!r}", value)
    return bool(value)


def as_seconds(value: Any, name: str) -> float:
    """A duration [s]: a real number > 0, finite, not a ``bool`` (``True`` is not a timeout)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InputError(f"{name} must be a number of seconds > 0, got {type(value).__name__} {value!r}", value)
    return as_positive(float(value), name)


def as_joint_pairs(pairs: Any, name: str) -> list[tuple[int, int]]:
    """``(leg, joint)`` pairs with integer entries (a float such as 1.7 is refused, not truncated)."""
    from stridyn.errors import SensingError

    if isinstance(pairs, (str, bytes)) or not isinstance(pairs, Iterable):
        raise SensingError(f"{name} must be an iterable of (leg, joint) pairs, got {pairs!r}", pairs)
    out = []
    for item in pairs:
        if isinstance(item, (str, bytes)) or not isinstance(item, Iterable):
            raise SensingError(f"{name} must hold (leg, joint) pairs, got {item!r} in {pairs!r}", item)
        item = tuple(item)
        if len(item) != 2 or any(isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer))
                                 for v in item):
            raise SensingError(f"{name}: {item!r} is not a (leg, joint) pair of integers", item)
        out.append((int(item[0]), int(item[1])))
    return out
