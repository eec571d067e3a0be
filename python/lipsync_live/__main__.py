"""``python -m lipsync_live``: see :mod:`lipsync_live.cli`."""

import sys

from .cli import main

sys.exit(main())
