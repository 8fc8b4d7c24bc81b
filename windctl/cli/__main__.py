"""``python -m windctl.cli``: the ``windctl`` command."""

import sys

from . import main

sys.exit(main())
