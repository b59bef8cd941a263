"""Deferred interruption: Ctrl-C and SIGTERM set a flag; the episode loops raise
KeyboardInterrupt at their next step boundary.

Python runs a signal handler between bytecodes of whatever is executing, and pymunk's
collision callbacks run Python inside C (cffi). A KeyboardInterrupt raised there is
printed and swallowed by cffi ("Exception ignored from cffi callback"), and the run
goes on: a fresh-clone test caught a bench that finished with exit 0 after Ctrl-C.
So the handler only records the request, and `check()` (called by the runner every
step, by `play` every frame and by the bench while it waits for workers) raises it
where Python is in charge. This is the pattern CPython's own docs recommend for
handlers that must not interrupt foreign code (the "set a flag" idiom of `signal`).
"""

from __future__ import annotations

import signal
import threading

_requested = False


def request(signum: int = signal.SIGINT, frame: object = None) -> None:
    """Signal handler: ask the running loop to stop at its next step."""
    global _requested
    _requested = True


def check() -> None:
    """Raise KeyboardInterrupt once for a pending request."""
    global _requested
    if _requested:
        _requested = False
        raise KeyboardInterrupt


def take() -> bool:
    """Consume a pending request without raising: True when there was one. For the
    phases that finish what they do whatever comes (`run` writing its outputs) and
    then say that a request came."""
    global _requested
    requested, _requested = _requested, False
    return requested


def install() -> None:
    """Route SIGINT and SIGTERM to `request` (main thread only, as `signal` requires)."""
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, request)
        signal.signal(signal.SIGTERM, request)
