"""``python -m artery_dae.cli``: the command line (as ``artery-dae``)."""

import sys

from . import main

sys.exit(main())
