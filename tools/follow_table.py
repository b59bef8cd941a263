"""Deprecated: `python tools/follow_table.py [CONTROLLER ...]` is `pathfollow bench follow`."""

import sys

from pathfollow.cli.main import main

if __name__ == "__main__":
    print(
        "pathfollow: tools/follow_table.py is deprecated: use pathfollow bench follow",
        file=sys.stderr,
    )
    sys.exit(main(["bench", "follow", *(["--controllers", *sys.argv[1:]] if sys.argv[1:] else [])]))
