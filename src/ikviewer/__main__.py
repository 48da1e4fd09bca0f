"""``python -m ikviewer``: same as the ``ikviewer`` command."""

import sys

from .cli import main

sys.exit(main())
