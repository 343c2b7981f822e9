"""Exceptions raised by stridyn.

Every exception derives from :class:`StridynError`, itself a :class:`ValueError`, so callers can
catch one type. Each carries the offending value in ``.value`` and names it in its message: a bad
input must fail loudly, never turn into a silent NaN or a wrong answer.
"""

from __future__ import annotations

from typing import Any


class StridynError(ValueError):
    """Base class of every stridyn error.

    Args:
        message: human-readable explanation; should name the offending value.
        value: the offending value itself (kept for programmatic inspection).
    """

    def __init__(self, message: str, value: Any = None):
        super().__init__(message)
        self.value = value


class InputError(StridynError):
    """An argument has the wrong shape, dtype, or a non-finite / out-of-range value."""


class ParameterError(InputError):
    """Physical parameters are invalid (non-positive mass or length, non-physical inertia, ...)."""


class DescriptionError(StridynError):
    """A robot description cannot be found, expanded or parsed."""


class UnknownRobotError(DescriptionError):
    """A robot name is not one of the bundled or example-robot-data robots."""


class XacroArgumentError(DescriptionError):
    """A xacro argument override names an unknown argument or has an invalid value."""


class UnreachableError(StridynError):
    """A target position is outside the workspace; the message says by how much [m]."""


class SensingError(InputError):
    """A STriDER sensing pattern is invalid (too few joints, a leg without any, bad index)."""


class DegenerateGeometryError(InputError):
    """Geometry is degenerate: coincident or collinear footholds, zero-length axes, ..."""


class SingularityError(StridynError):
    """A computation was asked for at a singular configuration where it is undefined."""


class SolverError(StridynError):
    """A numerical solver failed to converge or produced an inconsistent result."""


class UnknownOptionError(InputError):
    """An option (``form=``, ``method=``, ``elbow=``, ...) has a value that is not accepted."""


class ServerError(StridynError):
    """The meshcat server could not start (address not available, port in use) or died."""


class SchedulerError(StridynError):
    """A Dask scheduler cannot be reached, has no workers, or the cluster failed (not the swept function)."""


class GenerationError(StridynError):
    """The equation generator could not write, check or build the code of a chain (non-finite numbers,
    a compile failure, a generated module whose structure is not the one meant)."""


class CacheError(StridynError):
    """The cache of generated modules cannot be trusted (a folder writable by others) or written."""


class SweepError(SchedulerError):
    """A sweep could not finish on its cluster (every worker lost, the scheduler lost mid-run).

    ``.result`` holds what completed: a :class:`stridyn.sweep.SweepResult` whose points that did not
    run are failures (NaN rows), so the work done is never lost (``err.result.save(path)``).
    """

    def __init__(self, message: str, value: Any = None, result: Any = None):
        super().__init__(message, value)
        self.result = result
