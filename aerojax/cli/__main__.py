"""``python -m aerojax.cli`` — the same as the ``aerojax`` console script."""

import sys

from . import main

sys.exit(main())
