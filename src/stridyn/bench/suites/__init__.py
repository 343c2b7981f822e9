"""The benchmark suites, one module per area; each defines ``SUITE`` (:class:`stridyn.bench.suite.Suite`).

``wright``: Wright leg equations of motion and inverse kinematics against Pinocchio. ``strider``:
STriDER inverse and forward displacement, analytic against numeric. ``engine``: Pinocchio's own
CRBA / RNEA / ABA per call, for context. ``scaling``: time against batch size for every batched path.
``peers``: the generated leg equations against Pinocchio and MuJoCo. ``chains``: the generated equations
against chain length (3-10 joints). ``sweep``: a Wright design sweep
through ``stridyn.sweep``, 1 vs 2 Dask workers. ``workspace``: STriDER pose maps through
``stridyn.sweep``. ``stance``: the general stance solver (solo12, anymal) against STriDER's numeric method. ``cold``: the
first public calls of fresh processes, with empty caches and after ``stridyn warmup`` (full run only).
"""

#: Suite modules in run order.
NAMES = ("engine", "wright", "strider", "scaling", "peers", "chains", "sweep", "workspace", "stance", "cold")
