"""``python -m tuktuk_tui``: the same entry point as the ``tuktuk`` console script."""

import sys

from tuktuk_tui.cli import main

sys.exit(main())
