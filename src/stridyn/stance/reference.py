"""The reference posture of a robot: where the default branch of every leg is chosen.

example-robot-data ships SRDF files whose ``group_state`` elements name postures (solo12 and anymal
have ``standing``). The reference posture is that state when an SRDF of the installed package names
exactly the model's joints; otherwise Pinocchio's neutral configuration. A user can pass their own.
"""

from __future__ import annotations

import functools
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin

from stridyn.errors import DescriptionError

#: Name of the SRDF state used as the reference posture.
STATE = "standing"


@functools.lru_cache(maxsize=1)
def _srdf_states() -> tuple[tuple[frozenset, dict], ...]:
    """Every ``standing`` state of the installed example-robot-data SRDFs: (joint names, values)."""
    from stridyn.descriptions import example_robot_data_share

    try:
        robots = example_robot_data_share() / "example-robot-data" / "robots"
    except DescriptionError:
        return ()
    out = []
    for path in sorted(robots.glob("*/srdf/*.srdf")):
        try:
            root = ET.parse(path).getroot()
        except ET.ParseError:
            continue
        for state in root.iter("group_state"):
            if state.get("name") != STATE:
                continue
            values = {j.get("name"): [float(x) for x in j.get("value", "").split()] for j in state.iter("joint")}
            values.pop("root_joint", None)
            if values and all(len(v) == 1 for v in values.values()):
                out.append((frozenset(values), {k: v[0] for k, v in values.items()}))
    return tuple(out)


def reference_posture(model: pin.Model) -> np.ndarray:
    """The reference configuration (nq,) of ``model``: the SRDF ``standing`` state naming exactly its
    1-DoF joints, else ``pin.neutral``. The free flyer is at the origin (identity)."""
    q = pin.neutral(model)
    names = frozenset(model.names[j] for j in range(2, model.njoints) if model.joints[j].nq == 1)
    for joints, values in _srdf_states():
        if joints == names:
            for name, value in values.items():
                q[model.joints[model.getJointId(name)].idx_q] = value
            break
    return q
