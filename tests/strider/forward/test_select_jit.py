"""The compiled selection (forward/select_jit.py, behind solution.select) against a plain-Python
statement of its rules."""

import numpy as np
import pinocchio as pin

from stridyn.strider.forward.solution import select
from strider.strider_poses import random_rotations


def _select_reference(angles, R, p, owner, idx, n, tol):
    """The documented rules, written out in Python."""
    reps, twins = [], {}
    for st in range(n):
        mine = [k for k in idx if owner[k] == st]
        groups = []
        for k in mine:
            for g in groups:
                if np.linalg.norm(p[k] - p[g[0]]) + np.linalg.norm(pin.log3(R[k].T @ R[g[0]])) < tol:
                    g.append(k)
                    break
            else:
                groups.append([k])
        chosen = []
        for g in groups:
            key = [(np.round(np.abs(angles[k]).sum(), 9), *np.round(angles[k].ravel(), 9)) for k in g]
            r = g[min(range(len(g)), key=lambda i: key[i])]
            chosen.append(r)
            if len(g) > 1:
                twins[r] = [k for k in g if k != r]
        chosen.sort(key=lambda k: (*np.round(angles[k].ravel(), 9), *np.round(p[k], 9)))
        reps += chosen
    return reps, twins


def test_select_follows_the_rules():
    rng = np.random.default_rng(11)
    m, n = 60, 7
    angles = rng.uniform(-np.pi, np.pi, (m, 3, 3))
    R, p = random_rotations(rng, m), rng.normal(size=(m, 3))
    owner = rng.integers(0, n, m)
    for a, b in ((3, 10), (3, 17), (20, 21), (40, 55)):     # twins: the same pose, other angles
        R[b], p[b] = R[a] @ pin.exp3(np.array([0, 0, 1e-9])), p[a] + 1e-9
        owner[b] = owner[a]
    angles[10] = np.round(angles[10], 12)
    idx = np.sort(rng.choice(m, 50, replace=False).tolist() + [3, 10, 17, 20, 21, 40, 55])
    idx = np.unique(idx)
    reps, offsets, twins = select(angles, R, p, owner, idx, n, 1e-7)
    ref, ref_twins = _select_reference(angles, R, p, owner, idx, n, 1e-7)
    assert reps.tolist() == ref
    assert np.array_equal(np.diff(offsets), np.bincount(owner[reps], minlength=n))
    assert set(twins) == set(ref_twins)
    for r, t in twins.items():
        assert len(t) == len(ref_twins[r])
        assert all(np.array_equal(a, angles[k]) for a, k in zip(t, ref_twins[r]))
