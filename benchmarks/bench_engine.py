"""Benchmark suite `engine`: Pinocchio CRBA/RNEA/ABA per call on solo12, anymal and the bundled robots.

Runs ``stridyn bench --only engine`` with the remaining arguments, e.g.
``python benchmarks/bench_engine.py --quick --json /tmp/engine.json``. The suite itself is
``src/stridyn/bench/suites/engine.py`` (see benchmarks/README.md for why it lives in the package).
"""

import sys

from stridyn.cli import main

if __name__ == "__main__":
    sys.exit(main(["bench", "--only", "engine", *sys.argv[1:]]))
