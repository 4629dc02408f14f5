"""``python -m hgg``: the same command line as the ``hgg`` script."""

import sys

from hgg.cli import main

# The guard matters: spawned worker processes import this module again (as __mp_main__).
if __name__ == "__main__":
    sys.argv[0] = "hgg"  # so that provenance records the command as the user knows it
    raise SystemExit(main())
