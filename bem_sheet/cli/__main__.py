"""``python -m bem_sheet.cli``: the ``bem-sheet`` command line."""

import sys

from . import main

sys.exit(main())
