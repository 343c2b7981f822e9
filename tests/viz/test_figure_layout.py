"""The figure review (:func:`stridyn.viz.figures.layout_problems`) finds what a reviewer would send
back, and passes a figure that has none of it. Every figure the suite draws goes through it (the
autouse fixture in ``tests/conftest.py``), so this checks the checker."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg", force=True)
import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

from stridyn.viz.figures import layout_problems  # noqa: E402


@pytest.fixture
def fig():
    f, ax = plt.subplots(figsize=(4, 3), layout="constrained")
    ax.plot([0, 1], [0, 1])
    ax.set_xlabel("t [s]")
    ax.set_ylabel("q [rad]")
    ax.set_title("a clean figure")
    yield f
    plt.close(f)


def test_a_clean_figure_passes(fig):
    assert layout_problems(fig) == []


def test_an_unlabelled_axis_is_reported(fig):
    fig.axes[0].set_ylabel("")
    assert layout_problems(fig) == [f"axes 0 ('a clean figure'): the y axis has tick labels but no label"]


def test_a_title_wider_than_the_canvas_is_reported(fig):
    fig.set_layout_engine(None)
    fig.axes[0].set_title("a title far too long for a figure four inches wide, so it is cut on both sides")
    problems = layout_problems(fig)
    assert any("reaches beyond the canvas" in p for p in problems), problems


def test_colliding_labels_are_reported():
    f, axes = plt.subplots(2, 1, figsize=(4, 2.0))  # no layout engine: long y labels run into each other
    for ax in axes:
        ax.plot([0, 1], [0, 1])
        ax.set_xlabel("t [s]")
        ax.set_ylabel("a very long label [m]", fontsize=12)
    problems = layout_problems(f)
    plt.close(f)
    assert any("overlaps" in p for p in problems), problems


def test_a_cut_short_title_and_an_unlabelled_colour_bar_are_reported(fig):
    fig.axes[0].set_title("body centre projected outside the support...")
    im = fig.axes[0].imshow([[0, 1], [1, 0]])
    fig.colorbar(im, ax=fig.axes[0])
    problems = layout_problems(fig)
    assert "colour bar 1 has no label" in problems
    assert any("is cut short" in p for p in problems), problems


def test_shared_axes_without_tick_labels_need_no_label():
    f, axes = plt.subplots(2, 1, sharex=True, figsize=(4, 4), layout="constrained")
    for ax in axes:
        ax.plot([0, 1], [0, 1])
        ax.set_ylabel("q [rad]")
    axes[-1].set_xlabel("t [s]")
    assert layout_problems(f) == []
    plt.close(f)
