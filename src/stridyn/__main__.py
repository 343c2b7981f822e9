import sys

from stridyn.cli import main

sys.exit(main())
