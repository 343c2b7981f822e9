"""Sensing-pattern classification (paper §3.2 naming) and its validation."""

import math

import pytest

from stridyn.errors import SensingError
from stridyn.strider.forward.sensing import classify

ALL = [(leg, j) for leg in (1, 2, 3) for j in (2, 3, 4)]


def _pattern(unsensed):
    return {k: 0.1 * i for i, k in enumerate(ALL) if k not in unsensed}


@pytest.mark.parametrize("unsensed, case, subcase, counts", [
    ((), "3-3-3", None, (3, 3, 3)),
    (((3, 4),), "3-3-2", None, (3, 3, 2)),
    (((3, 2), (3, 3)), "3-3-1", "sphere", (3, 3, 1)),
    (((1, 2), (1, 4)), "3-3-1", "torus", (1, 3, 3)),
    (((2, 3), (2, 4)), "3-3-1", "plane", (3, 1, 3)),
    (((2, 2), (3, 3)), "3-2-2", None, (3, 2, 2)),
    (((1, 2), (2, 3), (3, 4)), "2-2-2", None, (2, 2, 2)),
    (((2, 4), (3, 2), (3, 4)), "3-2-1", "torus", (3, 2, 1)),
])
def test_classify(unsensed, case, subcase, counts):
    p = classify(_pattern(unsensed))
    assert (p.case, p.subcase, p.counts) == (case, subcase, counts)
    for leg in (1, 2, 3):
        assert p.unsensed[leg] == tuple(j for j in (2, 3, 4) if (leg, j) in unsensed)
    assert list(p.sensed) == sorted(p.sensed)


@pytest.mark.parametrize("sensed, fragment", [
    ({k: 0.0 for k in ALL[:5]}, "5"),
    ({k: 0.0 for k in ALL if k[0] != 3}, "leg 3"),
    ({**{k: 0.0 for k in ALL[:8]}, (3, 5): 0.0}, "(3, 5)"),
    ({**{k: 0.0 for k in ALL[:8]}, (0, 2): 0.0}, "(0, 2)"),
    ({**{k: 0.0 for k in ALL[:8]}, (3, 4): math.nan}, "nan"),
    ({**{k: 0.0 for k in ALL[:8]}, (3, 4): "x"}, "'x'"),
    ({**{k: 0.0 for k in ALL[:8]}, 7: 0.0}, "7"),
    ([0.0] * 9, "list"),
])
def test_invalid_sensing(sensed, fragment):
    with pytest.raises(SensingError) as info:
        classify(sensed)
    assert fragment in str(info.value)
