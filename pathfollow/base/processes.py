"""Whether a process still exists, for the files and workers a dead process leaves.

POSIX `kill(pid, 0)` sends no signal and only asks: no such process means it is gone;
any other answer (another user's process, a pid out of range) is taken as alive, so a
caller never removes what a live process may still own. Elsewhere (Windows, where
`os.kill` would end the process) every process is taken as alive.
"""

from __future__ import annotations

import os


def process_alive(pid: int) -> bool:
    """False only when process `pid` is known to be gone (module doc)."""
    if os.name != "posix":
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (OSError, OverflowError):  # it exists as another user's, or not ours to judge
        return True
    return True
