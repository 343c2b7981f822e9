"""Wright's leg on a walking body: computed-torque control with each model, then a leg optimised for a
stride's peak torque, and a small design sweep on Dask.

Run: python examples/wright_control.py
"""

import numpy as np

from stridyn import sweep
from stridyn.wright import LegParameters
from stridyn.wright.control import MODELS, track
from stridyn.wright.design import optimise
from stridyn.studies.wright import design_study, design_table
from stridyn.wright.trajectory import BodyTrajectory, Stride, joint_motion

if __name__ == "__main__":  # Dask's worker processes re-import this script
    params = LegParameters.example()
    body = BodyTrajectory.gait(scale=1.0, frequency=1.25)  # 20 mm heave, 0.05 rad pitch, ... at 1.25 Hz
    motion = joint_motion(params, Stride.nominal(params, period=0.8))
    for model in MODELS:
        r = track(params, motion, body, model=model, t_final=0.3)
        print(f"{model:>15}: max |q - q_ref| of q1-q3 = {r.max_error:.2e} rad")

    best = optimise(params, Stride.nominal(params), body, variables=("L2", "L3"))
    print(f"L2, L3 {best.x0} -> {np.round(best.x, 4)} m: peak motor torque {best.f0_pinocchio:.2f} -> "
          f"{best.f_pinocchio:.2f} N m (Pinocchio RNEA)")

    res = design_study({"L2": np.linspace(0.3, 0.5, 5), "L3": np.linspace(0.3, 0.5, 5)})  # embedded cluster
    print(design_table(res, top=3))
    res.save("wright-design.npz")
    print(sweep.SweepResult.load("wright-design.npz"))
