"""Deprecated: `python tools/step_profile.py [BOIDS ...]` is `pathfollow bench profile`."""

import sys

from pathfollow.cli.main import main

if __name__ == "__main__":
    print(
        "pathfollow: tools/step_profile.py is deprecated: use pathfollow bench profile",
        file=sys.stderr,
    )
    sys.exit(main(["bench", "profile", *(["--boids", *sys.argv[1:]] if sys.argv[1:] else [])]))
