"""``python -m colavgym.cli``: the ``colavgym`` command line."""

import sys

from colavgym.cli import main

sys.exit(main())
