"""``python -m parahaptic.cli``: the ``parahaptic`` command."""

import sys

from . import main

sys.exit(main())
