"""Digests of every bundled scenario's trace under every controller (pathfollow/testing/
golden.py): the check that a change leaves every simulation as it was.

    python tools/trace_digests.py            # print them as JSON
    python tools/trace_digests.py --write    # record them in tests/golden/trace_digests.json

`tests/test_golden_traces.py` fails when a value differs from the recorded digests. A
deliberate change of behaviour records them again, in its own commit saying why.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from pathfollow.agents.controllers import controller_names
from pathfollow.testing.golden import digests

GOLDEN = Path(__file__).resolve().parent.parent / "tests" / "golden" / "trace_digests.json"


def main(argv: list[str]) -> int:
    write = "--write" in argv
    names = [a for a in argv if a != "--write"] or controller_names()
    text = json.dumps(digests(names), indent=1, sort_keys=True) + "\n"
    if write:
        GOLDEN.write_text(text, encoding="utf-8")
        print(f"wrote {GOLDEN}", file=sys.stderr)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
