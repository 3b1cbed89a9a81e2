"""``python -m app``: the walk3lp command line (see ``app.cli``)."""

import sys

from app.cli import main

sys.exit(main())
