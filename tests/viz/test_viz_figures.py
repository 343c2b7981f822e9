"""Figures: the stick drawings are Pinocchio's joint placements, the errata bars are the records'
errors, and every figure is a real picture (not a blank canvas)."""

from __future__ import annotations

import numpy as np
from PIL import Image

from stridyn.errata import ErrataRecord, reported_number
from stridyn.viz import figures, scenes


def _drawn_fraction(path) -> float:
    img = np.asarray(Image.open(path).convert("RGB")).astype(int)
    return float((img.min(axis=2) < 200).mean())


def test_stick_segments_follow_the_kinematic_chain():
    """Wright leg: body -> q1 -> q2 -> q3 -> q4 -> foot point, end to end, with the link lengths."""
    from stridyn.wright import LegParameters

    params = LegParameters.example()
    robot = scenes.wright_description(params)
    model, data = robot.model, robot.model.createData()
    q = scenes.wright_q(model, [0.2, 0.5, -0.9, 0.3])
    segs = figures.stick_segments(model, data, q)
    assert segs.shape == (5, 2, 3)
    np.testing.assert_allclose(segs[1:, 0], segs[:-1, 1], atol=1e-15)  # a connected chain
    np.testing.assert_allclose(segs[-1, 1], data.oMf[model.getFrameId("foot_point")].translation, atol=1e-15)
    lengths = np.linalg.norm(segs[1:, 1] - segs[1:, 0], axis=1)
    np.testing.assert_allclose(lengths, params.L, atol=1e-12)


def test_errata_figure_bars_are_the_errors(tmp_path):
    recs = [ErrataRecord("H[1,1]", "a", "ok", "a", 1e-15), ErrataRecord("H[2,2]", "b", "wrong", "c", 0.25),
            ErrataRecord("d[1]", "-", "missing", "e", None)]
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    captured = {}
    original = plt.Figure.savefig

    def spy(fig, *args, **kwargs):
        captured["fig"] = fig
        return original(fig, *args, **kwargs)

    plt.Figure.savefig = spy
    try:
        path = figures.errata_figure({"p": recs, "q": recs[:2]}, tmp_path / "e.png")
    finally:
        plt.Figure.savefig = original
    axes = captured["fig"].axes
    widths = [[bar.get_width() for bar in ax.patches if bar.get_height() == 0.75] for ax in axes[:2]]
    # bars are the errors as reported (errata.reported_number: rounding noise is 0), at the floor if below;
    # an entry without a number gets no bar (it would read as a tiny error) but a hollow marker
    def bar(err):
        return max(reported_number(err), figures.ERROR_FLOOR)

    numbered = [r for r in recs if r.max_abs_error is not None]
    assert widths[0] == [bar(r.max_abs_error) for r in numbered] == [figures.ERROR_FLOOR, 0.25]
    assert widths[1] == [bar(r.max_abs_error) for r in recs[:2]]
    markers = np.concatenate([c.get_offsets() for c in axes[0].collections])
    ticks = {t.get_text(): y for t, y in zip(axes[0].get_yticklabels(), axes[0].get_yticks())}
    assert markers[:, 1].tolist() == [ticks[r.entry] for r in recs if r.max_abs_error is None]
    assert [t.get_text() for t in axes[0].texts] == ["no number"]
    assert sorted(t.get_text() for t in axes[0].get_yticklabels()) == sorted(r.entry for r in recs)
    assert _drawn_fraction(path) > 0.02


def test_posture_and_branch_figures_are_drawn(tmp_path):
    from types import SimpleNamespace

    from stridyn.strider import Strider, inverse_displacement
    from stridyn.strider.model.paper_data import PAPER_FEET, PAPER_POSE

    robot = Strider()
    angles = inverse_displacement(robot, PAPER_POSE, PAPER_FEET)
    sols = [SimpleNamespace(pose=PAPER_POSE, angles=angles, stable=True)]
    p1 = figures.strider_postures_figure(robot, sols, PAPER_FEET, tmp_path / "s.png")
    p2 = figures.wright_ik_branches_figure(None, tmp_path / "w.png")
    assert _drawn_fraction(p1) > 0.02 and _drawn_fraction(p2) > 0.02
    # the posture's feet are on the footholds: the last point of each leg's stick is a foothold
    segs = figures.stick_segments(robot.model, robot.model.createData(), robot.q_from(PAPER_POSE, angles))
    tips = segs[:, 1]
    for foot in PAPER_FEET:
        assert np.min(np.linalg.norm(tips - foot, axis=1)) < 1e-9


def test_ik_branches_come_in_mirror_pairs():
    """What the branch figure labels: q1 + pi with q2..q4 negated puts every joint at the same point,
    so the four corrected branches are two distinct postures (checked on Pinocchio's joint placements)."""
    from stridyn.wright import LegParameters
    from stridyn.wright.kinematics import inverse_kinematics_all

    robot = scenes.wright_description()
    model, data = robot.model, robot.model.createData()
    sols = inverse_kinematics_all(LegParameters.example(), [0.05, 0.12, 0.8], 0.0)
    pts = [figures.stick_segments(model, data, scenes.wright_q(model, q)) for q in sols.q]
    same = [[np.allclose(a, b, atol=1e-9) for b in pts] for a in pts]
    assert sum(map(sum, same)) == 8  # each posture equals itself and exactly one other
    assert not same[0][1]  # knee+ and knee- differ


def test_roots_figure_does_not_depend_on_the_last_bits_of_the_roots(tmp_path):
    """The tracked docs/figures/table6_degree16_roots.png must come out byte for byte on any CPU: roots
    that differ in their last bits (another vector unit's sin/cos) draw the same PNG; a real change does not."""
    rng = np.random.default_rng(7)
    roots = (rng.uniform(-170, 170, (16, 3)) + 1j * rng.uniform(-80, 80, (16, 3))).round(3) + (1 + 1j) * 0.1234567
    paths = [tmp_path / f"{k}.png" for k in range(3)]
    figures.degree16_roots_figure(roots, paths[0])
    figures.degree16_roots_figure(roots * (1 + 4e-16) + 1e-13, paths[1])
    figures.degree16_roots_figure(roots + 0.7, paths[2])  # a shift of more than a pixel
    assert paths[0].read_bytes() == paths[1].read_bytes()
    assert paths[0].read_bytes() != paths[2].read_bytes()
