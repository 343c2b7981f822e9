"""STriDER in the browser: the paper's pose on its footholds, then every 2-2-2 forward displacement
solution of Table 6 side by side (green stable, red unstable), both written as self-contained HTML.

    .venv/bin/python examples/view_strider.py            # writes stridyn-out/strider_pose.html, strider_222.html
    .venv/bin/python examples/view_strider.py --serve    # live on http://127.0.0.1:7000/static/ until Ctrl-C
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from stridyn.strider import Strider, forward_displacement, inverse_displacement, sensed_from_angles
from stridyn.strider.model.paper_data import PAPER_FEET, PAPER_POSE, TABLE6_UNSENSED
from stridyn.strider.paper.table6 import paper_order
from stridyn.viz import Scene, scenes


def main() -> None:
    robot = Strider()
    # Table 5: the nine joint angles [rad] that put the feet on Table 4's footholds at Table 3's pose
    angles = inverse_displacement(robot, PAPER_POSE, PAPER_FEET, elbow="down")
    # Table 6: sense all but Θ21, Θ32, Θ43 and solve for every body pose that fits
    result = forward_displacement(robot, sensed_from_angles(angles, TABLE6_UNSENSED), PAPER_FEET)
    print(f"{result.case}: {len(result.solutions)} real solutions of {result.n_total}")
    # numbered as the rows of the paper's Table 6, like stridyn view, the reproduce scene and the figure
    solutions, rows = paper_order(result, robot)
    labels = [scenes.solution_title(k, row, sol, paper=True, reason=False)
              for k, (sol, row) in enumerate(zip(solutions, rows), start=1)]
    for label, sol in zip(labels, solutions):
        print(f"  {label}: body at {sol.pose.translation.round(3)} m"
              + (f" ({'; '.join(sol.reasons)})" if sol.reasons else ""))

    if "--serve" in sys.argv:
        with Scene(serve=True) as scene:  # 127.0.0.1 only; Scene(serve=True, host="0.0.0.0") to share
            scenes.show_solutions(scene, robot, solutions, PAPER_FEET, labels=labels)
            print(f"open {scene.url}  (Ctrl-C to stop)")
            try:
                while True:
                    time.sleep(1)
            except KeyboardInterrupt:
                pass
        return

    out = Path("stridyn-out")  # stridyn's default output folder; save_html creates it
    scene = Scene()
    view = scenes.show_strider(scene, robot, PAPER_POSE, angles, PAPER_FEET)
    view.show_frames(True, frames=["leg1_J2", "leg1_J3", "leg1_J4", "leg1_foot"], axis_length=0.15)
    print("wrote", scene.save_html(out / "strider_pose.html"))
    scene = Scene()
    scenes.show_solutions(scene, robot, solutions, PAPER_FEET, layout="side_by_side", labels=labels)
    print("wrote", scene.save_html(out / "strider_222.html"))


if __name__ == "__main__":
    main()
