"""Chains in a kinematic tree: a tip behind a branch point (the joints off the chain held, their bodies
lumped), a root part way along a limb (a sub-chain), and frame names several frames share.

The generated equations of a held chain are checked against Pinocchio twice, independently: on the
reduced model (``pin.buildReducedModel`` locking every joint but the chain's, at the held values) and
on the full model with the held joints at those values and zero rates (the chain's rows and columns of
the full CRBA and RNEA).
"""

import numpy as np
import pinocchio as pin
import pytest

from stridyn import descriptions
from stridyn.cli.generate import parse_hold
from stridyn.errors import InputError
from stridyn.symbolic import derive, load_chain
from stridyn.symbolic.compiled import module_key
from stridyn.symbolic.reference import reference, relative_errors

from .conftest import states

QUANTITIES = ("H", "coriolis", "gravity", "A", "d", "B", "G")
BACKEND = {"panda-hand": "c"}  # the others: "numpy"

#: (id, source, tip, root, hold): held branches (fingers, a gripper, a wrist beyond the tip, both arms
#: and the head on a torso) and sub-chains (a root part way along the arm). panda_hand is the whole
#: 7-joint arm, compiled with the default C backend (derive + compile, empty cache: 6.3 s of CPU with
#: gcc's, 10 s wall at load 5 on 2 cores; the 4-joint numpy case it replaced: 1.4 s); the others use
#: the numpy path, and talos's arm starts part way
#: along (4 joints) to keep the suite short (torso_2_link -> arm_left_7_link agrees too, run by hand).
CASES = (
    ("panda-hand", "panda", "panda_hand", None, {"panda_finger_joint1": 0.03, "panda_finger_joint2": 0.01}),
    ("talos-left-arm", "talos", "arm_left_7_link", "arm_left_3_link", {"gripper_left_joint": -0.6}),
    ("ur5-wrist2", "ur5", "wrist_2_link", None, {"wrist_3_joint": 1.2}),
    ("talos-torso", "talos", "imu_link", None, {"arm_left_4_joint": -1.2, "arm_right_2_joint": -0.5,
                                                "arm_right_4_joint": -0.8, "head_1_joint": 0.4}),
    ("ur5-subchain", "ur5", "wrist_3_link", "upper_arm_link", None),
)


def _load(source):
    return descriptions.load(source, meshes=False)


def _expected_q_hold(model, hold):
    """Neutral configuration with ``hold``'s values written in by hand (1-DoF joints)."""
    q = pin.neutral(model)
    for name, value in (hold or {}).items():
        q[model.joints[model.getJointId(name)].idx_q] = value
    return q


def _reduced_chain(desc, tip, root, hold):
    """The same chain read from Pinocchio's reduced model: every joint but the free flyer and the chain's
    locked (held branches at ``hold``, the rest at neutral), so the root body is the free flyer's."""
    model = desc.model
    chain = load_chain(desc, tip, root=root, hold=hold)
    keep = {1} | {j.pin_id for j in chain.joints}
    lock = [j for j in range(1, model.njoints) if j not in keep]
    reduced = pin.buildReducedModel(model, lock, _expected_q_hold(model, hold))
    assert reduced.nv == 6 + len(chain.joints)
    return load_chain(descriptions.RobotDescription(desc.name, desc.urdf, reduced, meshes=False), tip, root=root)


@pytest.fixture(scope="module")
def derived():
    """One derivation per case, shared by the module's tests."""
    cache = {}

    def get(case):
        if case[0] not in cache:
            _, source, tip, root, hold = case
            cache[case[0]] = derive(_load(source), tip, root=root, hold=hold)
        return cache[case[0]]
    return get


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_held_chain_equals_pinocchio_on_the_reduced_and_on_the_full_model(case, derived):
    _, source, tip, root, hold = case
    der = derived(case)
    chain = der.chain
    np.testing.assert_array_equal(chain.q_hold, _expected_q_hold(chain.description.model, hold))
    q, qd, base = states(der, 6, seed=11)
    got = der.compile(BACKEND.get(case[0], "numpy"))(q, qd, base, with_B=True)
    full = reference(chain, q, qd, base, with_B=True)
    red = _reduced_chain(chain.description, tip, root, hold)
    reduced = reference(red, q, qd, base, with_B=True)
    for ref in (full, reduced):
        errors = relative_errors(got, ref, QUANTITIES)
        assert max(errors.values()) <= 1e-9, errors
    assert all(np.abs(getattr(full, k)).max() > 1e-3 for k in QUANTITIES)
    # the lumped bodies are Pinocchio's: the reduced model's bodies of the same joints
    for a, b in zip(chain.joints, red.joints):
        assert a.name == b.name
        np.testing.assert_allclose([a.mass, *a.com, *a.inertia.ravel()], [b.mass, *b.com, *b.inertia.ravel()],
                                   rtol=1e-12, atol=1e-14)


def test_so100_gripper_is_the_link_frame_and_its_jaw_is_held():
    """so100 has a link and a joint both named ``gripper``: the tip is the link (body) frame; the jaw
    joint beyond it is held, and the compiled equations equal Pinocchio on the full model (from the
    lower arm: 2 joints, quick)."""
    desc = _load("so100")
    assert load_chain(desc, "gripper").names[-1] == "wrist_roll"  # the whole arm: the raw Pinocchio error is gone
    der = derive(desc, "gripper", root="lower_arm", hold={"gripper": 0.4})
    chain = der.chain
    frame = desc.model.frames[chain.tip_frame]
    assert frame.name == "gripper" and frame.type == pin.FrameType.BODY
    assert chain.names == ("wrist_flex", "wrist_roll") and chain.held == ("gripper",)
    q, qd, base = states(der, 6, seed=12)
    errors = relative_errors(der.compile("numpy")(q, qd, base, with_B=True), reference(chain, q, qd, base, with_B=True),
                             QUANTITIES)
    assert max(errors.values()) <= 1e-9, errors


@pytest.mark.parametrize("source, tip, root, held", [
    ("panda", "panda_hand", None, ("panda_finger_joint1", "panda_finger_joint2")),
    ("talos", "arm_left_7_link", None, ("gripper_left_joint",) + tuple(f"arm_right_{k}_joint" for k in range(1, 8))
     + ("gripper_right_joint", "head_1_joint", "head_2_joint")),
    ("tiago_no_hand", "arm_tool_link", None, ("head_1_joint", "head_2_joint")),
    ("ur5", "wrist_2_link", None, ("wrist_3_joint",)),
    ("ur5", "wrist_3_link", "forearm_link", ()),
])
def test_chain_bodies_carry_exactly_the_mass_that_moves_with_it(source, tip, root, held):
    """Every body the chain's joints carry (theirs and the held ones) is in the chain's links, once."""
    desc = _load(source)
    model = desc.model
    chain = load_chain(desc, tip, root=root)
    assert chain.held == held
    moving = [j.pin_id for j in chain.joints] + [model.getJointId(n) for n in held]
    assert sum(j.mass for j in chain.joints) == pytest.approx(sum(model.inertias[j].mass for j in moving), rel=1e-12)


def test_hold_values_change_the_numbers_and_the_cache_key():
    desc = _load("ur5")
    rest = load_chain(desc, "wrist_2_link")
    same = load_chain(desc, "wrist_2_link", hold={"wrist_3_joint": 0.0})
    turned = load_chain(desc, "wrist_2_link", hold={"wrist_3_joint": 1.2})
    assert rest.hold == {"wrist_3_joint": 0.0} and turned.hold == {"wrist_3_joint": 1.2}
    assert module_key(rest, "numeric") == module_key(same, "numeric") != module_key(turned, "numeric")
    assert not np.allclose(rest.joints[-1].inertia, turned.joints[-1].inertia)


def test_sub_chain_root_need_not_be_on_the_free_flyer():
    chain = load_chain(_load("ur5"), "wrist_3_link", root="upper_arm_link")
    assert chain.names == ("elbow_joint", "wrist_1_joint", "wrist_2_joint", "wrist_3_joint")
    assert chain.description.model.names[chain.root_joint] == "shoulder_lift_joint"


@pytest.mark.parametrize("source, tip, root", [
    ("ur5", "upper_arm_link", "forearm_link"),  # root below the tip
    ("talos", "arm_left_7_link", "arm_right_1_link"),  # root on another limb
])
def test_a_root_that_is_not_an_ancestor_of_the_tip_is_an_input_error_naming_both(source, tip, root):
    with pytest.raises(InputError, match="not an ancestor") as info:
        load_chain(_load(source), tip, root=root)
    assert repr(tip) in str(info.value) and repr(root) in str(info.value)


def _with_probes(*joints):
    """ur5 with a frame named ``probe`` on each of ``joints`` (an operational frame, then a sensor frame:
    Pinocchio keeps one frame per name and type)."""
    desc = _load("ur5")
    model = desc.model
    for name, kind in zip(joints, (pin.FrameType.OP_FRAME, pin.FrameType.SENSOR)):
        jid = model.getJointId(name)
        parent = next(i for i, f in enumerate(model.frames) if f.parentJoint == jid and f.type == pin.FrameType.JOINT)
        model.addFrame(pin.Frame("probe", jid, parent, pin.SE3(np.eye(3), np.array([0.0, 0.0, 0.05])),
                                 kind))
    assert sum(f.name == "probe" for f in model.frames) == len(joints)
    return desc


def test_a_frame_name_several_frames_share_is_an_input_error_listing_them():
    desc = _with_probes("wrist_1_joint", "wrist_3_joint")
    with pytest.raises(InputError, match="2 frames are named 'probe'") as info:
        load_chain(desc, "probe")
    assert "joint 'wrist_1_joint'" in str(info.value) and "joint 'wrist_3_joint'" in str(info.value)


def test_a_shared_frame_name_resolves_to_the_only_one_that_makes_a_chain():
    desc = _with_probes("wrist_1_joint", "wrist_3_joint")
    chain = load_chain(desc, "wrist_2_link", root="probe")  # the probe on wrist_3 is below the tip
    assert chain.names == ("wrist_2_joint",)
    assert desc.model.names[desc.model.frames[chain.root_frame].parentJoint] == "wrist_1_joint"


@pytest.mark.parametrize("hold, message", [
    ({"wrist_1_joint": 0.1}, "joint of the chain itself"),
    ({"shoulder_pan_joint": 0.1}, "joint of the chain itself"),
    ({"nope": 0.1}, "not a joint of this robot"),
    ({"wrist_3_joint": float("nan")}, "finite number"),
    ({"wrist_3_joint": "0.1"}, "finite number"),
    ({"wrist_3_joint": True}, "finite number"),
    ({"wrist_3_joint": 90.0}, r"outside its limits \[-6.28319, 6.28319\] rad"),
    ([("wrist_3_joint", 0.1)], "must be a mapping"),
])
def test_bad_hold_is_an_input_error_naming_it(hold, message):
    with pytest.raises(InputError, match=message):
        load_chain(_load("ur5"), "wrist_2_link", hold=hold)


def test_holding_a_joint_that_does_not_move_with_the_chain_is_an_input_error():
    with pytest.raises(InputError, match="'leg_left_1_joint': it does not move with the chain.*gripper_left_joint"):
        load_chain(_load("talos"), "arm_left_7_link", hold={"leg_left_1_joint": 0.1})


def test_cli_hold_option_parses_joint_equals_value():
    assert parse_hold(["wrist_3_joint=1.25", "a = -0.5"]) == {"wrist_3_joint": 1.25, "a": -0.5}
    for bad in (["wrist_3_joint"], ["wrist_3_joint=abc"], ["=1"], ["j=inf"], ["j=1", "j=2"]):
        with pytest.raises(InputError):
            parse_hold(bad)
