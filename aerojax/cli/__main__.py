"""``python -m aerojax.cli`` — the same as the ``aerojax`` console script."""

import sys

from aerojax.cli import main

sys.exit(main())
