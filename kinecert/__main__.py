"""``python -m kinecert``: the command line."""

import sys

from kinecert.cli import main

sys.exit(main())
