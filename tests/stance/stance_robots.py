"""Shared helpers of the stance tests: the robots (loaded once per session) and their foot frames, and a
user's own three-legged URDF with continuous, limited and prismatic leg joints."""

import functools

import numpy as np
import pinocchio as pin

import stridyn

FEET = {"solo12": ("FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"),
        "anymal": ("LF_FOOT", "LH_FOOT", "RF_FOOT", "RH_FOOT"),
        "strider": ("leg1_foot", "leg2_foot", "leg3_foot")}


@functools.lru_cache(maxsize=None)
def description(name: str):
    """The loaded robot ``name`` (one load per test session)."""
    return stridyn.load(name)


INERTIAL = '<inertial><mass value="{m}"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>'


def tele_urdf() -> str:
    """A user's three-legged URDF: continuous hip yaw, limited hip pitch, prismatic shank [0.2, 1.0] m."""
    legs = []
    for i, a in enumerate((0.0, 2 * np.pi / 3, 4 * np.pi / 3), start=1):
        legs.append(f"""
  <joint name="yaw{i}" type="continuous"><parent link="body"/><child link="hip{i}"/>
    <origin xyz="{0.3 * np.cos(a):.6f} {0.3 * np.sin(a):.6f} 0" rpy="0 0 {a:.6f}"/><axis xyz="0 0 1"/></joint>
  <link name="hip{i}">{INERTIAL.format(m=0.2)}</link>
  <joint name="pitch{i}" type="revolute"><parent link="hip{i}"/><child link="thigh{i}"/>
    <origin xyz="0.05 0 0"/><axis xyz="0 1 0"/><limit lower="-1.4" upper="1.4" effort="1" velocity="1"/></joint>
  <link name="thigh{i}">{INERTIAL.format(m=0.3)}</link>
  <joint name="slide{i}" type="prismatic"><parent link="thigh{i}"/><child link="shank{i}"/>
    <origin xyz="0.1 0 0"/><axis xyz="1 0 0"/><limit lower="0.2" upper="1.0" effort="1" velocity="1"/></joint>
  <link name="shank{i}">{INERTIAL.format(m=0.1)}</link>
  <joint name="foot{i}_fixed" type="fixed"><parent link="shank{i}"/><child link="foot{i}"/>
    <origin xyz="0.05 0 0"/></joint>
  <link name="foot{i}"/>""")
    return f'<robot name="tele">\n  <link name="body">{INERTIAL.format(m=2.0)}</link>{"".join(legs)}\n</robot>\n'


TELE_FEET = ("foot1", "foot2", "foot3")


def tele_reference(model):
    """Reference posture of :func:`tele_urdf`: hip pitch 0.9 rad, shanks 0.6 m."""
    q = pin.neutral(model)
    for i in (1, 2, 3):
        q[model.joints[model.getJointId(f"pitch{i}")].idx_q] = 0.9
        q[model.joints[model.getJointId(f"slide{i}")].idx_q] = 0.6
    return q


def joint_values(model, q, names):
    """``{name: value}`` of 1-DoF joints in configuration ``q`` (continuous joints through (cos, sin))."""
    out = {}
    for n in names:
        j = model.joints[model.getJointId(n)]
        out[n] = float(np.arctan2(q[j.idx_q + 1], q[j.idx_q]) if j.nq == 2 else q[j.idx_q])
    return out
