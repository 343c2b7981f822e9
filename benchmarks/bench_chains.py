"""Benchmark suite `chains`: the generated equations against chain length, with a figure.

Runs ``stridyn bench --only chains`` with the remaining arguments, e.g.
``python benchmarks/bench_chains.py --quick --json /tmp/chains.json``, then, with ``--json FILE``,
draws ``<FILE stem>_chains.png`` beside it (``stridyn.bench.suites.chains.plot``).
"""

import sys
from pathlib import Path

from stridyn.bench.suites.chains import plot
from stridyn.cli import main

if __name__ == "__main__":
    code = main(["bench", "--only", "chains", *sys.argv[1:]])
    if "--json" in sys.argv:
        out = Path(sys.argv[sys.argv.index("--json") + 1])
        figure = plot(out, out.with_name(out.stem + "_chains.png"))
        if figure is not None:
            print(f"wrote {figure}")
    sys.exit(code)
