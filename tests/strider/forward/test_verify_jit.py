"""The kinematic batch verification (forward/verify_jit.py's two stages): ForwardBatch's arrays are its
solutions, for both verification kinds, and the per-pose path's."""

import numpy as np
import pytest

from stridyn.strider import Strider, forward_displacement, forward_displacement_batch, sensed_from_angles
from stridyn.strider.forward.solution import ForwardBatch
from strider.strider_poses import random_stance


@pytest.fixture(scope="module")
def robot():
    return Strider()


def test_forward_batch_arrays_are_its_solutions(robot):
    rng = np.random.default_rng(12)
    stances = [random_stance(robot, rng) for _ in range(6)]
    uns = ((1, 2), (2, 3), (3, 4))
    keep = [(l, j) for l in (1, 2, 3) for j in (2, 3, 4) if (l, j) not in uns]
    sensed = {k: np.array([th[k[0] - 1, k[1] - 2] for _, _, th in stances]) for k in keep}
    feet = np.array([f for _, f, _ in stances])
    for verify in ("kinematic", "pinocchio"):
        out = forward_displacement_batch(robot, sensed, feet, verify=verify)
        assert isinstance(out, ForwardBatch) and len(out) == 6
        sols = [s for r in out for s in r.solutions]
        assert np.array_equal(out.counts, [len(r.solutions) for r in out])
        assert np.array_equal(out.stance, np.repeat(np.arange(6), out.counts))
        assert np.array_equal(out.angles, np.array([s.angles for s in sols]))
        assert np.array_equal(out.translations, np.array([s.pose.translation for s in sols]))
        assert np.array_equal(out.min_singular_value, [s.min_singular_value for s in sols])
        assert np.array_equal(out.stable, [s.stable for s in sols])
        assert np.array_equal(out.com_margin, [s.margins["com_margin"] for s in sols])
        assert out[-1] is out[5] and [r.n_total for r in out[1:3]] == out.n_total[1:3].tolist()
        with pytest.raises(IndexError):
            out[6]
    # each pose's solutions are the per-pose path's (the arrays hold the same numbers)
    pose, f, th = stances[0]
    single = forward_displacement(robot, sensed_from_angles(th, uns), f)
    assert np.abs(out.angles[:out.counts[0]] - np.array([s.angles for s in single.solutions])).max() < 1e-9
