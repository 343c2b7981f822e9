"""solo12 in MuJoCo with two broken encoders: Stance's least-squares pose against MuJoCo's truth, and a
planted foot pushed off its foothold reported (a reason naming the foot, no pose) and re-anchored where
MuJoCo has it."""

import numpy as np

from stridyn.studies import mujoco_solo


def test_pose_within_the_bound_and_a_foot_slip_is_reported_and_reanchored():
    res = mujoco_solo.run(duration=0.7, push_at=0.3, settle=0.2)
    before = res.t < 0.3
    assert np.isfinite(res.position_error[before]).all()
    assert (res.position_error[before] <= 3 * res.position_sigma[before]).all()
    assert (res.rotation_error[before] <= 3 * res.rotation_sigma[before]).all()
    # the slip: MuJoCo's foot moved by centimetres; the first estimate after it refuses, naming the foot
    assert res.slip.max() > 0.01
    t_refused, reason = res.reasons[0]
    assert t_refused > 0.3 and "inconsistent" in reason and mujoco_solo.SLIP_FOOT in reason
    # and is re-anchored on that foot, near where MuJoCo has it
    t, foot, old, new, true = res.reanchored[0]
    assert foot == mujoco_solo.SLIP_FOOT and np.linalg.norm(new - old) > 0.01
    assert np.linalg.norm(new[:2] - true[:2]) < 5e-3
