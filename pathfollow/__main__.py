"""`python -m pathfollow` runs the command line."""

import sys

from pathfollow.cli.main import main

sys.exit(main())
