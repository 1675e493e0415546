"""``python -m benchtwin``: the command line (see :mod:`benchtwin.cli`)."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
