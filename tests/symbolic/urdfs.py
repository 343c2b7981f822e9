"""Small URDF chains written by the tests: generic (skew) joint frames and axes, and a prismatic joint;
every body's mass, centre of mass and inertia (rotated principal axes) random and physical."""

from __future__ import annotations

from pathlib import Path

import numpy as np

#: (type, rpy [rad], xyz [m], axis) per joint, root to tip
GENERIC = (("revolute", (0.3, -0.2, 0.5), (0.1, 0.02, -0.03), (0.3, 0.5, 0.81)),
           ("revolute", (-0.4, 0.7, 0.1), (0.05, -0.2, 0.1), (0.0, 0.6, 0.8)),
           ("revolute", (0.2, 0.1, -0.6), (0.0, 0.15, -0.25), (0.6, 0.0, -0.8)))
PRISMATIC = (("revolute", (0.0, 0.0, 0.0), (0.1, 0.0, 0.0), (0.0, 0.0, 1.0)),
             ("prismatic", (1.5707963267948966, 0.0, 0.0), (0.2, 0.0, 0.05), (1.0, 0.0, 0.0)))


def _inertial(rng) -> str:
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    I = 0.01 * Q @ np.diag(rng.uniform(1.0, 1.5, 3)) @ Q.T  # principal moments meet the triangle inequality
    c, rpy = rng.uniform(-0.1, 0.1, 3), rng.uniform(-1, 1, 3)
    return (f'<inertial><mass value="{rng.uniform(0.5, 2):.6f}"/><origin xyz="{c[0]:.6f} {c[1]:.6f} {c[2]:.6f}" '
            f'rpy="{rpy[0]:.6f} {rpy[1]:.6f} {rpy[2]:.6f}"/><inertia ixx="{I[0, 0]:.8f}" iyy="{I[1, 1]:.8f}" '
            f'izz="{I[2, 2]:.8f}" ixy="{I[0, 1]:.8f}" ixz="{I[0, 2]:.8f}" iyz="{I[1, 2]:.8f}"/></inertial>')


def write_chain(path: Path, name: str, joints, seed: int = 0) -> str:
    """Write the chain body -> j1 -> ... -> tip (fixed tip frame) to ``path``; returns the path as text."""
    rng = np.random.default_rng(seed)
    out = [f'<robot name="{name}">', f'<link name="body">{_inertial(rng)}</link>']
    parent = "body"
    for k, (kind, rpy, xyz, axis) in enumerate(joints, 1):
        out.append(f'<joint name="j{k}" type="{kind}"><parent link="{parent}"/><child link="l{k}"/>'
                   f'<origin xyz="{" ".join(map(str, xyz))}" rpy="{" ".join(map(str, rpy))}"/>'
                   f'<axis xyz="{" ".join(map(str, axis))}"/>'
                   '<limit lower="-3" upper="3" effort="10" velocity="10"/></joint>')
        out.append(f'<link name="l{k}">{_inertial(rng)}</link>')
        parent = f"l{k}"
    out.append(f'<joint name="tip_joint" type="fixed"><parent link="{parent}"/><child link="tip"/>'
               '<origin xyz="0.05 0.1 -0.2" rpy="0 0 0"/></joint><link name="tip"/></robot>')
    Path(path).write_text("\n".join(out))
    return str(path)
