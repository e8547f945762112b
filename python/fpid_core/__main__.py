"""``python -m fpid_core``: the ``fpid`` command line."""

import sys

from .cli import main

sys.exit(main())
