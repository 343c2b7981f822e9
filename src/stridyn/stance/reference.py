"""The reference posture of a robot: where the default branch of every leg is chosen.

example-robot-data ships SRDF files whose ``group_state`` elements name postures (solo12, anymal and
bolt have ``standing``, talos ``half_sitting``: knees bent, away from the straight-leg singularity of
the neutral configuration). The reference posture is the first of :data:`STATES` that an SRDF of the
installed package names with exactly the model's joints; else the state that sets most of them while
naming no other joint, if it sets at least :data:`COVERAGE` of them (talos's leaves out its two
grippers, which stay neutral); otherwise Pinocchio's neutral configuration. A user can pass their own.
"""

from __future__ import annotations

import functools
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin

from stridyn.errors import DescriptionError

#: Names of the SRDF states used as the reference posture, in order of preference.
STATES = ("standing", "half_sitting")
#: Smallest share of the model's 1-DoF joints a state naming only some of them must set.
COVERAGE = 0.9


@functools.lru_cache(maxsize=1)
def _srdf_states() -> tuple[tuple[frozenset, dict], ...]:
    """Every :data:`STATES` state of the installed example-robot-data SRDFs: (joint names, values), in the
    order of :data:`STATES`."""
    from stridyn.descriptions import example_robot_data_share

    try:
        robots = example_robot_data_share() / "example-robot-data" / "robots"
    except DescriptionError:
        return ()
    found = {name: [] for name in STATES}
    for path in sorted(robots.glob("*/srdf/*.srdf")):
        try:
            root = ET.parse(path).getroot()
        except ET.ParseError:
            continue
        for state in root.iter("group_state"):
            if state.get("name") not in found:
                continue
            values = {j.get("name"): [float(x) for x in j.get("value", "").split()] for j in state.iter("joint")}
            values.pop("root_joint", None)
            if values and all(len(v) == 1 for v in values.values()):
                found[state.get("name")].append((frozenset(values), {k: v[0] for k, v in values.items()}))
    return tuple(item for name in STATES for item in found[name])


def reference_posture(model: pin.Model) -> np.ndarray:
    """The reference configuration (nq,) of ``model``: the first SRDF state of :data:`STATES` naming
    exactly its 1-DoF joints, else the one setting most of them (at least :data:`COVERAGE`, no other
    joint), else ``pin.neutral``. The free flyer is at the origin (identity)."""
    q = pin.neutral(model)
    names = frozenset(model.names[j] for j in range(2, model.njoints) if model.joints[j].nq == 1)
    states = _srdf_states()
    exact = [values for joints, values in states if joints == names]
    partial = sorted((-len(joints), i) for i, (joints, _) in enumerate(states)
                     if joints < names and len(joints) >= COVERAGE * len(names))
    chosen = exact[0] if exact else (states[partial[0][1]][1] if partial else {})
    for name, value in chosen.items():
        q[model.joints[model.getJointId(name)].idx_q] = value
    return q
