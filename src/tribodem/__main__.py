"""``python -m tribodem``."""

import sys

from tribodem.cli import main

sys.exit(main())
