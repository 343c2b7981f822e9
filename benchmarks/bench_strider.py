"""Benchmark suite `strider`: STriDER inverse and forward displacement, analytic vs numeric.

Runs ``stridyn bench --only strider`` with the remaining arguments, e.g.
``python benchmarks/bench_strider.py --quick --json /tmp/strider.json``. The suite itself is
``src/stridyn/bench/suites/strider.py`` (see benchmarks/README.md for why it lives in the package).
"""

import sys

from stridyn.cli import main

if __name__ == "__main__":
    sys.exit(main(["bench", "--only", "strider", *sys.argv[1:]]))
