"""Deprecated: `python tools/env_speed.py [STEPS]` is `pathfollow bench env-speed`."""

import sys

from pathfollow.cli.main import main

if __name__ == "__main__":
    print(
        "pathfollow: tools/env_speed.py is deprecated: use pathfollow bench env-speed",
        file=sys.stderr,
    )
    sys.exit(main(["bench", "env-speed", *(["--steps", *sys.argv[1:2]] if sys.argv[1:] else [])]))
