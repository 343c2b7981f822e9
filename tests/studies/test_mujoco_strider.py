"""STriDER's posture change in MuJoCo: the PoseTracker's body pose against MuJoCo's own (an
independent engine's integrator and constraints), inside the 3σ band its covariance predicts."""

import numpy as np

from stridyn.studies import mujoco_strider


def test_tracked_pose_stays_inside_the_predicted_band_while_the_body_moves():
    res = mujoco_strider.run(move=0.5, settle=0.15, hold=0.0)
    assert res.body[-1, 0] - res.body[0, 0] < -0.1            # the body went forward (-x), FIG. 2 (b)
    assert not res.branch_lost.any() and not res.failures
    ratio_p = res.position_error / res.position_sigma
    ratio_r = res.rotation_error / res.rotation_sigma
    assert res.within_3sigma >= 0.97
    assert ratio_p.max() < 5.0 and ratio_r.max() < 5.0
    # the band is the encoders' (noise and quantisation), not a catch-all: below a millimetre
    assert np.median(res.position_sigma) < 1e-3


def test_the_papers_sensing_meets_a_singularity_on_this_path():
    """The paper's 2-2-2 pattern is near singular at the start pose: its conditioning along the path is
    two orders below the chosen pattern's (why the study drops J4 of each leg instead)."""
    from stridyn.strider import PAPER_FEET, PAPER_POSE, BodyPose, Strider, posture_path

    robot = Strider()
    goal = BodyPose(PAPER_POSE.rotation, np.asarray(mujoco_strider.GOAL))
    sig = {u: np.nanmin(posture_path(robot, PAPER_FEET, PAPER_POSE, goal, steps=10, sensing=u).map.min_singular_value)
           for u in (mujoco_strider.UNSENSED, mujoco_strider.PAPER_UNSENSED)}
    assert sig[mujoco_strider.PAPER_UNSENSED] < 0.02 < 0.2 < sig[mujoco_strider.UNSENSED]
