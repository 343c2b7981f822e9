"""Robot files as untrusted input: a URDF runs nothing and broken physics or trees are refused with
their own reason (naming the link or joint and the value) before Pinocchio sees them; a .xacro is a
program, expanded in a child process whose time and memory limits end a bomb with a DescriptionError
naming the limit. Every crafted file lives under tmp_path; every fault ends within the limit it sets."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from stridyn import description_checks, descriptions, xacro_sandbox
from stridyn.errors import DescriptionError, InputError, XacroArgumentError

INERTIA = '<inertia ixx="{i}" ixy="0" ixz="0" iyy="{i}" iyz="0" izz="{i}"/>'


def link(name: str, mass: str = "1.0", inertia: str = "0.01") -> str:
    return (f'<link name="{name}"><inertial><origin xyz="0 0 -0.1"/><mass value="{mass}"/>'
            f'{INERTIA.format(i=inertia)}</inertial></link>')


def joint(name: str, parent: str, child: str, axis: str = "0 1 0", xyz: str = "0 0 -0.3",
          kind: str = "revolute", limit: bool = True) -> str:
    lim = '<limit lower="-1" upper="1" effort="10" velocity="5"/>' if limit else ""
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{xyz}"/><axis xyz="{axis}"/>{lim}</joint>')


def leg(**change) -> str:
    """A three-link leg (base, thigh, shank); ``change`` replaces one piece (``thigh=link(...)``)."""
    parts = {"base": link("base", "2.0", "0.05"), "thigh": link("thigh"), "shank": link("shank"),
             "hip": joint("hip", "base", "thigh"), "knee": joint("knee", "thigh", "shank")}
    parts.update(change)
    return '<?xml version="1.0"?>\n<robot name="leg">' + "".join(parts.values()) + "</robot>\n"


def load_text(tmp_path, text: str, suffix: str = ".urdf"):
    path = tmp_path / f"crafted{suffix}"
    path.write_text(text)
    return descriptions.load(path)


def test_the_reference_leg_loads_and_matches_its_numbers(tmp_path):
    robot = load_text(tmp_path, leg())
    assert robot.model.nq == 7 + 2 and robot.model.inertias[robot.model.getJointId("knee")].mass == 1.0


@pytest.mark.parametrize("change, fragments", [
    ({"thigh": link("thigh", mass="nan")}, ["link 'thigh'", "'nan'", "not finite"]),
    ({"thigh": link("thigh", mass="inf")}, ["link 'thigh'", "'inf'"]),
    ({"thigh": link("thigh", mass="1.0;2")}, ["link 'thigh'", "'1.0;2'", "not 1 number"]),
    ({"thigh": link("thigh", mass="-1")}, ["link 'thigh'", "negative mass -1.0"]),
    ({"shank": link("shank", inertia="inf")}, ["link 'shank'", "'inf'"]),
    ({"shank": link("shank", inertia="")}, ["link 'shank'", "ixx"]),
    ({"knee": joint("knee", "thigh", "shank", axis="0 0 0")}, ["joint 'knee'", "'0 0 0'", "zero"]),
    ({"knee": joint("knee", "thigh", "shank", axis="0 nan 1")}, ["joint 'knee'", "'0 nan 1'"]),
    ({"knee": joint("knee", "thigh", "shank", axis="0 1")}, ["joint 'knee'", "2 values"]),
    ({"knee": joint("knee", "thigh", "shank", xyz="0 0 1e300")}, ["joint 'knee'", "1e300", "farther"]),
    ({"knee": joint("knee", "thigh", "shank", kind="hinge")}, ["joint 'knee'", "'hinge'"]),
    ({"knee": joint("knee", "thigh", "ghost")}, ["joint 'knee'", "'ghost'"]),
    ({"knee": joint("hip", "thigh", "shank")}, ["two joints are named 'hip'"]),
    ({"shank": link("thigh")}, ["two links are named 'thigh'"]),
    ({"loop": joint("loop", "base", "shank")}, ["link 'shank'", "'knee'", "'loop'", "closed loop"]),
    ({"foot": link("foot")}, ["2 root links", "'foot'"]),
    ({"hip": joint("hip", "shank", "thigh"), "base": ""}, ["closed loop"]),
])
def test_broken_physics_or_tree_is_refused_naming_the_element_and_value(tmp_path, change, fragments):
    with pytest.raises(DescriptionError) as info:
        load_text(tmp_path, leg(**change))
    message = str(info.value)
    assert all(f in message for f in fragments), message


def test_a_silently_dropped_inertial_would_have_changed_the_model():
    """Why the NaN check matters: urdfdom drops the bad inertial and Pinocchio builds a massless thigh."""
    model = pin.buildModelFromXML(leg(thigh=link("thigh", mass="nan")).replace("<?xml version=\"1.0\"?>\n", ""))
    assert model.inertias[model.getJointId("hip")].mass != 1.0
    with pytest.raises(DescriptionError, match="thigh"):
        description_checks.check_urdf(leg(thigh=link("thigh", mass="nan")))


@pytest.mark.parametrize("text, fragment", [
    ("", "empty"), ("   \n", "empty"), (leg()[: len(leg()) // 2], "truncated"),
    ("<robot name='r'><link name='a'/>", "truncated"), ("<sdf><model/></sdf>", "<sdf>"),
    ("<robot name='r'></robot>", "no <link>"),
])
def test_empty_truncated_or_foreign_files_say_so(tmp_path, text, fragment):
    with pytest.raises(DescriptionError, match=None) as info:
        load_text(tmp_path, text)
    assert fragment in str(info.value)


def test_a_chain_past_the_joint_limit_is_refused_before_pinocchio(tmp_path):
    """A 6000-joint chain crashed the process inside Pinocchio; past MAX_JOINTS it never gets there."""
    n = description_checks.MAX_JOINTS + 1
    parts = {f"l{i}": link(f"l{i}") for i in range(n + 1)}
    parts |= {f"j{i}": joint(f"j{i}", f"l{i}", f"l{i + 1}") for i in range(n)}
    text = '<robot name="chain">' + "".join(parts.values()) + "</robot>"
    with pytest.raises(DescriptionError, match=f"{n} joints, more than the {n - 1}"):
        load_text(tmp_path, text)


def test_urdfdoms_own_reason_reaches_the_exception(tmp_path):
    """A revolute joint without <limit> passes stridyn's checks; urdfdom refuses it and says why on the
    C++ standard error, which is captured into the message."""
    with pytest.raises(DescriptionError, match="urdfdom: .*limits"):
        load_text(tmp_path, leg(knee=joint("knee", "thigh", "shank", limit=False)))


def test_a_non_physical_moving_body_is_still_refused(tmp_path):
    with pytest.raises(DescriptionError, match="knee.*principal moments"):
        load_text(tmp_path, leg(shank=link("shank").replace('izz="0.01"', 'izz="0.5"')))


def test_a_urdf_runs_nothing_its_names_are_kept_as_text(tmp_path):
    marker = tmp_path / "MARKER"
    evil = f"${{python.open('{marker}', 'w')}}$(eval open('{marker}', 'w'))"
    robot = load_text(tmp_path, leg(shank=link(evil), knee=joint("knee", "thigh", evil)))
    assert not marker.exists()
    assert evil in [f.name for f in robot.model.frames]


# --- Xacro: a program, expanded under limits ------------------------------------------------------

XACRO = '<?xml version="1.0"?>\n<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">\n{}\n' \
        '<link name="base"/>\n</robot>\n'


def expand(tmp_path, body: str, **limits):
    path = tmp_path / "crafted.urdf.xacro"
    path.write_text(XACRO.format(body))
    return descriptions.expand_xacro(path, **limits)


def test_an_endless_xacro_expression_ends_at_the_time_limit(tmp_path):
    body = '<link name="l${python.len(python.str(9**9**9))}"/>'
    with pytest.raises(DescriptionError, match="time limit of 3 s"):
        expand(tmp_path, body, timeout=3)


def test_a_macro_bomb_ends_at_a_limit(tmp_path):
    body = "".join(f'<xacro:macro name="m{i}"><xacro:m{i + 1}/><xacro:m{i + 1}/></xacro:macro>' for i in range(40))
    body += '<xacro:macro name="m40"><link name="x"/></xacro:macro><xacro:m0/>'
    with pytest.raises(DescriptionError, match="(time|memory) limit"):
        expand(tmp_path, body, timeout=3, memory_mib=256)


def test_a_string_doubling_property_ends_at_the_memory_limit(tmp_path):
    body = '<xacro:property name="s0" value="xxxxxxxxxxxxxxxx"/>'
    body += "".join(f'<xacro:property name="s{i + 1}" value="${{s{i}+s{i}}}"/>' for i in range(45))
    body += '<link name="${s45}"/>'
    with pytest.raises(DescriptionError, match="memory limit of 256 MiB"):
        expand(tmp_path, body, memory_mib=256, timeout=300)


def test_a_xacro_error_is_reported_with_xacros_reason(tmp_path):
    with pytest.raises(XacroArgumentError, match="undefined_thing"):
        expand(tmp_path, '<link name="${undefined_thing}"/>')


def test_a_users_xacro_expands_in_the_child_to_the_same_urdf_as_in_process(tmp_path):
    """The bundled wright leg copied to tmp_path is a user's file: expanded in the child, with an
    override, it gives the text the in-process expansion of the bundled file gives."""
    src = descriptions.urdf_dir() / descriptions.BUNDLED["wright"]
    copy = tmp_path / src.name
    copy.write_text(src.read_text())
    assert descriptions.expand_xacro(copy, {"L3": 0.6}) == descriptions.expand_xacro("wright", {"L3": 0.6})


@pytest.mark.parametrize("bad", [0, -1, "soon", True, float("inf")])
def test_a_bad_limit_is_an_input_error(bad):
    with pytest.raises(InputError, match="limit must be a positive number"):
        xacro_sandbox.limits(timeout=bad)


def test_the_limits_come_from_the_environment(monkeypatch):
    monkeypatch.setenv("STRIDYN_XACRO_TIMEOUT", "7.5")
    monkeypatch.setenv("STRIDYN_XACRO_MEMORY_MIB", "300")
    assert xacro_sandbox.limits() == (7.5, 300.0)
    monkeypatch.setenv("STRIDYN_XACRO_TIMEOUT", "never")
    with pytest.raises(InputError, match="STRIDYN_XACRO_TIMEOUT"):
        xacro_sandbox.limits()


def test_every_example_robot_passes_the_checks_and_loads_as_before():
    """The checks refuse nothing example-robot-data ships that Pinocchio builds (its ur3.urdf has no
    link at all, which urdfdom refuses too)."""
    catalogue = descriptions._example_catalogue()
    refused = {}
    for name, path in catalogue.items():
        try:
            description_checks.check_urdf(path.read_text(), name)
        except DescriptionError as exc:
            refused[name] = str(exc)
    assert set(refused) <= {"ur/ur3"}, refused
    if "ur/ur3" in refused:
        with pytest.raises(ValueError):
            pin.buildModelFromXML(catalogue["ur/ur3"].read_text())
    robot = descriptions.load("solo12")
    reference = pin.buildModelFromXML(robot.urdf, pin.JointModelFreeFlyer())
    assert robot.model.nq == reference.nq and np.allclose(
        [i.mass for i in robot.model.inertias], [i.mass for i in reference.inertias])
