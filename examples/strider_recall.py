"""Recall of the numeric forward-displacement solver, measured against the analytic one (issue 5).

For random feasible stances and every sensing class (leg labels rotated per stance), both methods
solve; recall = distinct poses a method found / distinct poses either found. This is how the recall
table in docs/strider.md was measured (there: --stances 40 --seed 11).

Run: .venv/bin/python examples/strider_recall.py [--stances N] [--seed S] [--tilt DEG]
"""

import argparse
import time

import numpy as np

from stridyn.strider import Strider, forward_displacement, sensed_from_angles
from stridyn.strider.workspace.sampling import random_stance

PATTERNS = {
    "3-3-3": (), "3-3-2": ((3, 4),), "3-3-1 sphere": ((3, 2), (3, 3)), "3-3-1 torus": ((3, 2), (3, 4)),
    "3-3-1 plane": ((3, 3), (3, 4)), "3-2-2": ((2, 2), (3, 3)), "3-2-1 sphere": ((2, 4), (3, 2), (3, 3)),
    "3-2-1 torus": ((2, 3), (3, 2), (3, 4)), "3-2-1 plane": ((2, 2), (3, 3), (3, 4)),
    "2-2-2": ((1, 2), (2, 3), (3, 4)), "2-2-2 knees": ((1, 4), (2, 4), (3, 4)),
}
SAME = 1e-6   # [m] + [rad]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--stances", type=int, default=10)
    ap.add_argument("--seed", type=int, default=11)
    ap.add_argument("--tilt", type=float, default=15.0, help="largest body tilt [deg]")
    args = ap.parse_args()
    robot, rng = Strider(), np.random.default_rng(args.seed)
    stats = {k: np.zeros(6) for k in PATTERNS}      # found numeric, analytic, union, truth, t_num, t_ana
    for n in range(args.stances):
        pose, feet, angles = random_stance(robot, rng, max_tilt_deg=args.tilt)
        for name, unsensed in PATTERNS.items():
            sensed = sensed_from_angles(angles, [((leg - 1 + n) % 3 + 1, j) for leg, j in unsensed])
            t0 = time.process_time()
            num = forward_displacement(robot, sensed, feet, method="numeric").solutions
            t1 = time.process_time()
            ana = forward_displacement(robot, sensed, feet, method="analytic").solutions
            t2 = time.process_time()
            union = list(ana) + [x for x in num if all(x.pose.distance(y.pose) >= SAME for y in ana)]
            found = [sum(any(x.pose.distance(y.pose) < SAME for x in sols) for y in union) for sols in (num, ana)]
            truth = any(x.pose.distance(pose) < 1e-9 for x in num)
            stats[name] += [found[0], found[1], len(union), truth, t1 - t0, t2 - t1]
    print(f"{args.stances} stances, seed {args.seed}, tilt <= {args.tilt} deg")
    print(f"{'case':14s} {'numeric':>12s} {'analytic':>12s} {'truth':>7s} {'numeric ms':>11s} {'analytic ms':>12s}")
    for name, (fn, fa, u, tr, tn, ta) in stats.items():
        print(f"{name:14s} {int(fn):>5d}/{int(u):<6d} {int(fa):>5d}/{int(u):<6d} {int(tr):>3d}/{args.stances:<3d} "
              f"{1000 * tn / args.stances:>11.1f} {1000 * ta / args.stances:>12.1f}")


if __name__ == "__main__":
    main()
