"""Benchmark suite `scaling`: time vs batch size for the batched paths (writes a plot with --json).

Runs ``stridyn bench --only scaling`` with the remaining arguments, e.g.
``python benchmarks/bench_scaling.py --quick --json /tmp/scaling.json``. The suite itself is
``src/stridyn/bench/suites/scaling.py`` (see benchmarks/README.md for why it lives in the package).
"""

import sys

from stridyn.cli import main

if __name__ == "__main__":
    sys.exit(main(["bench", "--only", "scaling", *sys.argv[1:]]))
