"""``python -m dastar_rs.sweep``: see :func:`dastar_rs.sweep.main`."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
