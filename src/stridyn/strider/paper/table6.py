"""Table 6 of the paper, reproduced: the 2-2-2 forward displacement at the §4 example.

The sensed angles are those of Table 5 (computed exactly by the inverse displacement at Table 3's
pose on Table 4's footholds, as the paper did; the printed, rounded Table 5 is the other option), with
Θ21, Θ32, Θ43 unsensed. All 16 roots of the degree-16 polynomial are found, the real ones verified on
the Pinocchio tripod constraints, and every printed value is compared with its computed counterpart
to the printed decimals, together with the loop residual of the printed row itself.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from stridyn._validation import check_option
from stridyn.strider.model import kinematics as kin
from stridyn.strider.model.paper_data import (
    PAPER_FEET, PAPER_POSE, TABLE5, TABLE6_HEADER, TABLE6_HEADER_PRINTED, TABLE6_PRINTED, TABLE6_STABLE,
    TABLE6_UNSENSED)

#: Table 6 is printed with three decimals [deg].
DECIMALS = 3


@dataclass
class Table6Row:
    """One printed row of Table 6 and the computed solution it corresponds to.

    Attributes:
        number: 1-based row ("simulation number").
        printed: (3,) printed Θ21, Θ32, Θ43 [deg].
        computed: (3,) the nearest computed real solution [deg] in (-180, 180].
        match: (3,) bool, the computed value rounds to the printed one (printed values outside
            (-180, 180] compared modulo 360).
        in_range: (3,) bool, printed value within (-180, 180].
        printed_residual: largest foot-distance error [m] of the printed row (all nine angles, the
            printed three), i.e. how far the printed numbers are from closing the tripod.
        rounded_residual: the same for the computed solution rounded to the printed decimals (what
            rounding alone costs) [m].
        computed_residual: the same for the computed solution (Pinocchio tripod residual) [m].
        stable: the computed solution's stability; ``paper_stable``: what the paper says.
        reasons: failed stability criteria of the computed solution.
    """

    number: int
    printed: np.ndarray
    computed: np.ndarray
    match: np.ndarray
    in_range: np.ndarray
    printed_residual: float
    rounded_residual: float
    computed_residual: float
    stable: bool
    paper_stable: bool
    reasons: list = field(default_factory=list)

    @property
    def ok(self) -> bool:
        """Every value matches to the printed decimals."""
        return bool(np.all(self.match))


@dataclass
class Table6Result:
    """Table 6 reproduced.

    Attributes:
        rows: one :class:`Table6Row` per printed row.
        n_total: number of roots of the degree-16 polynomial (all complex solutions).
        n_real: number of verified real solutions.
        roots_deg: (n_total, 3) complex Θ21, Θ32, Θ43 of every root [deg] (polished).
        loop_residuals: (n_total,) largest |loop equation| of each root after back-substitution [m].
        coeffs_tan: (17,) the degree-16 polynomial in t = tan(Θ21/2), normalised (max |coef| = 1).
        unmatched: computed real solutions [deg] not assigned to a printed row.
        sensed_from: ``"inverse"`` or ``"table5"``.
        sensed_deg: (3, 3) the nine angles used [deg] (unsensed entries as in the true pose).
    """

    rows: list
    n_total: int
    n_real: int
    roots_deg: np.ndarray
    loop_residuals: np.ndarray
    coeffs_tan: np.ndarray
    unmatched: list
    sensed_from: str
    sensed_deg: np.ndarray


def _rounds_to(value: float, printed: float, decimals: int) -> bool:
    diff = (value - printed + 180.0) % 360.0 - 180.0
    return abs(diff) <= 0.5 * 10.0 ** -decimals + 1e-9


def _foot_distance_error(geom, angles: np.ndarray, feet: np.ndarray) -> float:
    P = kin.feet_in_body(geom, angles)
    err = [abs(np.linalg.norm(P[j] - P[i]) - np.linalg.norm(feet[j] - feet[i])) for i, j in ((0, 1), (1, 2), (2, 0))]
    return float(max(err))


def sensed_angles(robot, sensed_from: str = "inverse") -> np.ndarray:
    """The nine joint angles [rad] of the example: exact inverse displacement or printed Table 5."""
    check_option(sensed_from, "sensed_from", ("inverse", "table5"))
    if sensed_from == "table5":
        return np.radians(TABLE5)
    from stridyn.strider.inverse import inverse_displacement
    return np.asarray(inverse_displacement(robot, PAPER_POSE, PAPER_FEET))


def reproduce_table6(robot=None, *, sensed_from: str = "inverse") -> Table6Result:
    """Solve the paper's 2-2-2 example and compare with the printed Table 6.

    Args:
        robot: a :class:`~stridyn.strider.model.robot.Strider` (default: the bundled one).
        sensed_from: ``"inverse"`` (Table 5 computed exactly, default) or ``"table5"`` (printed values).

    Returns:
        The :class:`Table6Result`.
    """
    from stridyn.strider.forward.analytic import cases, degree16
    from stridyn.strider.forward.displacement import forward_displacement
    from stridyn.strider.model.robot import Strider
    from stridyn.strider.forward.sensing import sensed_from_angles

    robot = robot if robot is not None else Strider()
    geom = robot.geometry
    th = sensed_angles(robot, sensed_from)
    sensed = sensed_from_angles(th, TABLE6_UNSENSED)
    result = forward_displacement(robot, sensed, PAPER_FEET, method="analytic")
    joints = tuple(j for _, j in TABLE6_UNSENSED)
    _, Gs = cases.loop_matrices(geom, th, joints, PAPER_FEET)
    allr = degree16.solve_loops(*Gs, polish_complex=True)
    roots = allr["theta"][allr["finite"]]
    loop_res = np.abs(degree16.loop_residuals(*Gs, roots)).max(axis=-1)
    cols = [(leg - 1, j - 2) for leg, j in TABLE6_UNSENSED]
    comp = [np.degrees([s.angles[c] for c in cols]) for s in result.solutions]
    # one-to-one assignment of printed rows to computed solutions, least total (wrapped) difference
    from scipy.optimize import linear_sum_assignment
    cost = np.array([[np.abs((c - printed + 180.0) % 360.0 - 180.0).sum() for c in comp] for printed in TABLE6_PRINTED])
    prow, pcol = linear_sum_assignment(cost)
    assign = dict(zip(prow.tolist(), pcol.tolist()))
    used = set(assign.values())
    rows = []
    for k, printed in enumerate(TABLE6_PRINTED, start=1):
        best = assign[k - 1]
        sol = result.solutions[best]
        full, rounded = th.copy(), th.copy()
        for (r, c), v, w in zip(cols, printed, comp[best]):
            full[r, c] = math.radians(v)
            rounded[r, c] = math.radians(round(w, DECIMALS))
        rows.append(Table6Row(
            number=k, printed=np.array(printed), computed=comp[best],
            match=np.array([_rounds_to(c, p, DECIMALS) for c, p in zip(comp[best], printed)]),
            in_range=np.array([-180.0 < p <= 180.0 for p in printed]),
            printed_residual=_foot_distance_error(geom, full, PAPER_FEET),
            rounded_residual=_foot_distance_error(geom, rounded, PAPER_FEET),
            computed_residual=float(sol.residual), stable=bool(sol.stable), paper_stable=k in TABLE6_STABLE,
            reasons=list(sol.reasons)))
    unmatched = [comp[i] for i in range(len(comp)) if i not in used]
    return Table6Result(rows, int(result.n_total), len(result.solutions), roots * (180.0 / math.pi), loop_res,
                        degree16.coeffs_in_tan(allr["coeffs"]), unmatched, sensed_from, np.degrees(th))


def format_table6(res: Table6Result) -> str:
    """Side-by-side text table: printed vs computed, match marks, residual of the printed row, stability."""
    head = TABLE6_HEADER
    lines = [f"Table 6 (2-2-2, unsensed {', '.join(head)}; printed header {', '.join(TABLE6_HEADER_PRINTED)}): "
             f"{res.n_total} roots of the degree-16 polynomial, {res.n_real} real "
             f"(paper: 16, 6); sensed angles from {res.sensed_from}",
             f"{'#':>2}  {'printed [deg]':^30}  {'computed [deg]':^30}  {'match':^5}  {'printed resid [m]':>17}  "
             f"{'rounded [m]':>11}  "
             f"{'stable (paper)':>14}"]
    for r in res.rows:
        pr = " ".join(f"{v:9.3f}" for v in r.printed)
        co = " ".join(f"{v:9.3f}" for v in r.computed)
        mk = "".join(("=" if i else "~") if m else "x" for m, i in zip(r.match, r.in_range))
        lines.append(f"{r.number:>2}  {pr}  {co}  {mk:^5}  {r.printed_residual:17.3g}  {r.rounded_residual:11.3g}  "
                     f"{'yes' if r.stable else 'no':>5} ({'yes' if r.paper_stable else 'no'})")
    lines.append("match: '=' the computed value rounds to the printed one, 'x' it does not, '~' it does modulo "
                 "360 (printed outside (-180, 180]). printed resid: foot-distance error of the printed row; "
                 "rounding the exact solution to 3 decimals alone gives ~1e-5 m.")
    for u in res.unmatched:
        lines.append("computed solution not in the paper: " + " ".join(f"{v:.3f}" for v in u))
    return "\n".join(lines)


def paper_order(solutions, robot=None, *, table: Table6Result | None = None) -> tuple[list, list]:
    """The solutions of the paper's 2-2-2 example in Table 6's row order, with each one's printed row.

    Every view of the example (``stridyn view strider --solutions 2-2-2``, the reproduce scene, the
    posture figure, the Table 6 comparison) numbers the solutions this way: solution k is the paper's
    row k; solutions the paper does not print come last (row ``None``). Solutions of any other
    sensing problem (other sensed joints or angles) keep their order and have no row.

    Args:
        solutions: a :class:`~stridyn.strider.forward.displacement.ForwardResult` or a sequence of its solutions.
        robot: the :class:`~stridyn.strider.model.robot.Strider` (default: the bundled one).
        table: :func:`reproduce_table6`'s result for ``robot`` if already computed.

    Returns:
        ``(ordered, rows)``: the solutions reordered, and the 1-based printed row of each (or None).
        The input order is that of :func:`~stridyn.strider.forward.displacement.forward_displacement`, untouched.
    """
    from stridyn.strider.model.robot import Strider

    sols = list(getattr(solutions, "solutions", solutions))
    robot = robot if robot is not None else Strider()
    th = sensed_angles(robot)
    cols = [(leg - 1, j - 2) for leg, j in TABLE6_UNSENSED]
    sensed = np.ones((3, 3), dtype=bool)
    for r, c in cols:
        sensed[r, c] = False
    if not sols or not all(np.allclose(np.asarray(s.angles)[sensed], th[sensed], atol=1e-9) for s in sols):
        return sols, [None] * len(sols)
    res = table if table is not None else reproduce_table6(robot)

    def row_of(sol) -> int | None:  # the printed row reproduce_table6 assigned to this solution
        deg = np.degrees([sol.angles[c] for c in cols])
        return next((r.number for r in res.rows if np.allclose(r.computed, deg, atol=1e-6)), None)

    rows = [row_of(s) for s in sols]
    order = sorted(range(len(sols)), key=lambda i: (rows[i] is None, rows[i] or 0, i))
    return [sols[i] for i in order], [rows[i] for i in order]
