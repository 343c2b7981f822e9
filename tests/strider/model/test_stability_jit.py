"""The compiled stability margins (model/stability_jit.py) against the numpy reference of stability.py."""

import numpy as np

from stridyn.strider.model.stability import support_plane_height, triangle_margin
from stridyn.strider.model.stability_jit import support_margins


def test_support_margins_match_numpy_reference():
    rng = np.random.default_rng(10)
    for _ in range(5):
        feet = rng.normal(size=(3, 3))
        body, com = rng.normal(size=(20, 3)), rng.normal(size=(20, 3))
        h, b, c = support_margins(body, com, feet)
        assert np.abs(h - support_plane_height(body, feet)).max() < 1e-14
        assert np.abs(b - triangle_margin(body[:, :2], feet[:, :2])).max() < 1e-14
        assert np.abs(c - triangle_margin(com[:, :2], feet[:, :2])).max() < 1e-14
