"""Deprecated: `python tools/engine_table.py DIR [FLAGS]` is `pathfollow bench engines`."""

import sys

from pathfollow.cli.main import main

if __name__ == "__main__":
    print(
        "pathfollow: tools/engine_table.py is deprecated: use pathfollow bench engines",
        file=sys.stderr,
    )
    sys.exit(main(["bench", "engines", *sys.argv[1:]]))
