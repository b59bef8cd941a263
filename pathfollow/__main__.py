"""`python -m pathfollow` runs the command line."""

import sys

from pathfollow.cli import main

sys.exit(main())
