"""STriDER in the browser: the paper's pose on its footholds, then every 2-2-2 forward displacement
solution of Table 6 side by side (green stable, red unstable), both written as self-contained HTML.

    .venv/bin/python examples/view_strider.py            # writes out/strider_pose.html, out/strider_222.html
    .venv/bin/python examples/view_strider.py --serve    # live on http://127.0.0.1:7000/static/ until Ctrl-C
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from stridyn.strider import Strider, forward_displacement, inverse_displacement, sensed_from_angles
from stridyn.strider.paper import PAPER_FEET, PAPER_POSE, TABLE6_UNSENSED
from stridyn.viz import Scene, scenes


def main() -> None:
    robot = Strider()
    # Table 5: the nine joint angles [rad] that put the feet on Table 4's footholds at Table 3's pose
    angles = inverse_displacement(robot, PAPER_POSE, PAPER_FEET, elbow="down")
    # Table 6: sense all but Θ21, Θ32, Θ43 and solve for every body pose that fits
    result = forward_displacement(robot, sensed_from_angles(angles, TABLE6_UNSENSED), PAPER_FEET)
    print(f"{result.case}: {len(result.solutions)} real solutions of {result.n_total}")
    for k, sol in enumerate(result.solutions, start=1):
        print(f"  {k}: body at {sol.pose.translation.round(3)} m, {'stable' if sol.stable else 'unstable'}"
              + (f" ({'; '.join(sol.reasons)})" if sol.reasons else ""))

    if "--serve" in sys.argv:
        with Scene(serve=True) as scene:  # 127.0.0.1 only; Scene(serve=True, host="0.0.0.0") to share
            scenes.show_solutions(scene, robot, result, PAPER_FEET)
            print(f"open {scene.url}  (Ctrl-C to stop)")
            try:
                while True:
                    time.sleep(1)
            except KeyboardInterrupt:
                pass
        return

    out = Path("out")
    out.mkdir(exist_ok=True)
    scene = Scene()
    view = scenes.show_strider(scene, robot, PAPER_POSE, angles, PAPER_FEET)
    view.show_frames(True, frames=["leg1_J2", "leg1_J3", "leg1_J4", "leg1_foot"], axis_length=0.15)
    print("wrote", scene.save_html(out / "strider_pose.html"))
    scene = Scene()
    scenes.show_solutions(scene, robot, result, PAPER_FEET, layout="side_by_side")
    print("wrote", scene.save_html(out / "strider_222.html"))


if __name__ == "__main__":
    main()
