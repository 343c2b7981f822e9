"""Bad inputs of stridyn.sweep."""

from bad_input_cases import Case
from stridyn import sweep
from stridyn.errors import InputError, UnknownOptionError


def _fn(p):
    return {"y": p["x"]}


CASES = [
    Case("sweep.grid.empty-axis", lambda: sweep.grid(x=[1.0], y=[]), InputError, "'y' is empty"),
    Case("sweep.grid.2d-axis", lambda: sweep.grid(x=[[1.0, 2.0]]), InputError, "(1, 2)"),
    Case("sweep.run.columns-mismatch", lambda: sweep.run(_fn, {"x": [1.0, 2.0], "z": [3.0]}, scheduler="serial"),
         InputError, "'z': 1"),
    Case("sweep.run.non-dict-result", lambda: sweep.run(lambda p: 3.5, [{"x": 1.0}], scheduler="serial"),
         InputError, "3.5"),
    Case("sweep.run.chunk-size", lambda: sweep.run(_fn, [{"x": 1.0}], scheduler="serial", chunk_size=-3),
         InputError, "-3"),
    Case("sweep.run.scheduler", lambda: sweep.run(_fn, [{"x": 1.0}], scheduler="local"), UnknownOptionError,
         "'local'"),
    Case("sweep.load.missing", lambda: sweep.SweepResult.load("/nonexistent-dir/s.npz"), InputError,
         "/nonexistent-dir/s.npz"),
]

# issue 21: options of the right type
CASES += [
    Case("sweep.run.connect-timeout-bool", lambda: sweep.run(_fn, [{"x": 1.0}], scheduler="tcp://127.0.0.1:1",
                                                             connect_timeout=True), InputError, "bool True"),
    Case("sweep.run.resubmits-negative", lambda: sweep.run(_fn, [{"x": 1.0}], scheduler="serial", resubmits=-1),
         InputError, "resubmits must be an integer >= 0, got -1"),
    Case("sweep.run.worker-timeout-nan", lambda: sweep.run(_fn, [{"x": 1.0}], scheduler="serial",
                                                           worker_timeout=float("nan")), InputError, "worker_timeout"),
    Case("sweep.run.batch-not-bool", lambda: sweep.run(_fn, [{"x": 1.0}], scheduler="serial", batch="yes"),
         InputError, "batch must be True or False, got str 'yes'"),
]
