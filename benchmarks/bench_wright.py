"""Benchmark suite `wright`: Wright leg equations of motion and inverse kinematics vs Pinocchio.

Runs ``stridyn bench --only wright`` with the remaining arguments, e.g.
``python benchmarks/bench_wright.py --quick --json /tmp/wright.json``. The suite itself is
``src/stridyn/bench/suites/wright.py`` (see benchmarks/README.md for why it lives in the package).
"""

import sys

from stridyn.cli import main

if __name__ == "__main__":
    sys.exit(main(["bench", "--only", "wright", *sys.argv[1:]]))
