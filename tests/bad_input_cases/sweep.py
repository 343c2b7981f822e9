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
