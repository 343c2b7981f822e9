"""Robust summary statistics of timing samples.

Timings on a shared machine have a long right tail (other processes, frequency changes), so a
benchmark reports the median and a robust spread (interquartile range and median absolute
deviation) rather than the mean and standard deviation.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from stridyn._validation import as_float_array
from stridyn.errors import InputError


@dataclass(frozen=True)
class Summary:
    """Robust statistics of a set of samples (same unit as the samples, e.g. [s] per call).

    Attributes:
        n: number of samples.
        median: the median (50th percentile).
        q1, q3: 25th and 75th percentiles (linear interpolation, numpy's default).
        iqr: ``q3 - q1``.
        mad: median absolute deviation from the median (unscaled).
        min, max: extremes.
    """

    n: int
    median: float
    q1: float
    q3: float
    iqr: float
    mad: float
    min: float
    max: float

    @property
    def relative_iqr(self) -> float:
        """``iqr / median`` (dimensionless); ``inf`` when the median is 0."""
        return self.iqr / self.median if self.median > 0 else float("inf")

    def scaled(self, factor: float) -> Summary:
        """The same statistics multiplied by a positive ``factor`` (e.g. per call -> per unit)."""
        if not factor > 0:
            raise InputError(f"scale factor must be > 0, got {factor!r}", factor)
        return Summary(self.n, *(factor * x for x in (self.median, self.q1, self.q3, self.iqr, self.mad,
                                                         self.min, self.max)))

    def to_dict(self) -> dict:
        """The fields as a dict (same unit as the samples)."""
        return asdict(self)


def summarize(samples) -> Summary:
    """Median, quartiles, IQR and MAD of a 1-D set of samples.

    Args:
        samples: at least one finite number (e.g. seconds per call).

    Returns:
        The :class:`Summary`.

    Raises:
        InputError: empty, non-finite or not one-dimensional.
    """
    x = as_float_array(samples, "samples", (None,))
    if x.size == 0:
        raise InputError("samples must not be empty, got []", samples)
    q1, med, q3 = np.percentile(x, [25.0, 50.0, 75.0])
    mad = float(np.median(np.abs(x - med)))
    return Summary(int(x.size), float(med), float(q1), float(q3), float(q3 - q1), mad, float(x.min()),
                   float(x.max()))


def speed_ratio(baseline: Summary, case: Summary) -> tuple[float, float, float]:
    """How many times faster ``case`` is than ``baseline`` (both times per unit of work).

    Returns:
        ``(ratio, low, high)``: the ratio of medians, and a conservative range from the quartiles
        (``baseline.q1 / case.q3`` .. ``baseline.q3 / case.q1``).

    Raises:
        InputError: a time that is not > 0.
    """
    for name, s in (("baseline", baseline), ("case", case)):
        if not (s.median > 0 and s.q1 > 0):
            raise InputError(f"{name} times must be > 0 to form a ratio, got median {s.median!r}", s.median)
    return baseline.median / case.median, baseline.q1 / case.q3, baseline.q3 / case.q1
