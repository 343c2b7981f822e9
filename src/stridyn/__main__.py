import sys

from stridyn.cli import main

# Guarded so that Dask's spawned worker processes, which re-import this module, do not run the CLI.
if __name__ == "__main__":
    sys.exit(main())
