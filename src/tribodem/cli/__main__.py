"""``python -m tribodem.cli``."""

import sys

from tribodem.cli import main

sys.exit(main())
