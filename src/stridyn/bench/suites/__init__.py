"""The benchmark suites, one module per area; each defines ``SUITE`` (:class:`stridyn.bench.suite.Suite`).

``wright``: Wright leg equations of motion and inverse kinematics against Pinocchio. ``strider``:
STriDER inverse and forward displacement, analytic against numeric. ``engine``: Pinocchio's own
CRBA / RNEA / ABA per call, for context. ``scaling``: time against batch size for every batched path.
"""

#: Suite modules in run order.
NAMES = ("engine", "wright", "strider", "scaling")
NAMES += ("workspace",)  # issue 14: STriDER workspace maps through stridyn.sweep
