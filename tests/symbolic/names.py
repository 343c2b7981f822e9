"""A two-joint test chain written as a URDF with any names (robot, links, joints), for the tests that
names from a file never run as code."""

from __future__ import annotations

from pathlib import Path
from xml.sax.saxutils import quoteattr

PLAIN = {"robot": "chain", "root": "base", "mid": "upper", "tip": "lower", "j1": "j1", "j2": "j2"}


def chain_urdf(names: dict[str, str] = PLAIN) -> str:
    """The chain base -(j1, revolute, generic frame)-> upper -(j2, prismatic)-> lower, names as given
    (XML-escaped: every character a name can have in an attribute)."""
    n = {k: quoteattr(v) for k, v in {**PLAIN, **names}.items()}
    return f"""<?xml version="1.0"?>
<robot name={n['robot']}>
  <link name={n['root']}><inertial><mass value="3.0"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name={n['mid']}><inertial><origin xyz="0.02 0.01 -0.1" rpy="0.2 0.1 -0.3"/><mass value="1.1"/>
    <inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.012" iyz="-0.0005" izz="0.004"/></inertial></link>
  <link name={n['tip']}><inertial><origin xyz="0 0.02 -0.08"/><mass value="0.7"/>
    <inertia ixx="0.004" ixy="0" ixz="0.0002" iyy="0.005" iyz="0" izz="0.002"/></inertial></link>
  <joint name={n['j1']} type="revolute"><parent link={n['root']}/><child link={n['mid']}/>
    <origin xyz="0.1 0.05 -0.02" rpy="0.3 -0.2 0.4"/><axis xyz="0.2 0.9 0.3"/>
    <limit lower="-3" upper="3" effort="10" velocity="10"/></joint>
  <joint name={n['j2']} type="prismatic"><parent link={n['mid']}/><child link={n['tip']}/>
    <origin xyz="0 0.02 -0.25" rpy="0.1 0 0.2"/><axis xyz="0 0 -1"/>
    <limit lower="-0.1" upper="0.1" effort="10" velocity="1"/></joint>
</robot>
"""


def write_chain(folder: Path, file_name: str, names: dict[str, str] = PLAIN) -> Path:
    """The chain's URDF written as ``folder/file_name`` (the file name is data too)."""
    path = folder / file_name
    path.write_text(chain_urdf(names), encoding="utf-8")
    return path
