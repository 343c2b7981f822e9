"""Shared test configuration: hypothesis profiles, and the review every drawn figure must pass.

``ci`` (the default) keeps property tests fast; ``--hypothesis-profile=thorough`` (``make thorough``)
runs at least 10 000 examples per property.
"""

import os

import pytest
from hypothesis import HealthCheck, settings

settings.register_profile("ci", max_examples=40, deadline=None, derandomize=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("dev", max_examples=200, deadline=None)
settings.register_profile("thorough", max_examples=10_000, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


@pytest.fixture(autouse=True)
def _figures_pass_review(monkeypatch):
    """Every figure any test draws is checked before it is written: inside the canvas, every shown
    axis labelled, no colliding or cut-short labels (:func:`stridyn.viz.figures.layout_problems`)."""
    import matplotlib.figure

    original = matplotlib.figure.Figure.savefig

    def savefig(fig, *args, **kwargs):
        from stridyn.viz.figures import layout_problems

        problems = layout_problems(fig)
        assert not problems, "figure a reviewer would send back:\n" + "\n".join(problems)
        return original(fig, *args, **kwargs)

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", savefig)
