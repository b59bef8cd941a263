"""Testing layer: the trace audit, scenario checks and the pytest plugin.

`from pathfollow.testing import run_and_check, audit_trace` loads lazily, so the
pytest11 entry point (`pathfollow.testing.plugin`) imports nothing heavy until a
scenario item is collected.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pathfollow._lazy import lazy_exports

_EXPORTS = {
    name: "pathfollow.testing.checks"
    for name in (
        "CheckedEpisode",
        "Failure",
        "TraceAudit",
        "audit_trace",
        "cases",
        "check",
        "expectations_of",
        "run_and_check",
        "run_checked",
        "write_artifacts",
    )
}
__getattr__ = lazy_exports(__name__, _EXPORTS)
__all__ = [
    "CheckedEpisode",
    "Failure",
    "TraceAudit",
    "audit_trace",
    "cases",
    "check",
    "expectations_of",
    "run_and_check",
    "run_checked",
    "write_artifacts",
]

if TYPE_CHECKING:
    from pathfollow.testing.checks import (
        CheckedEpisode,
        Failure,
        TraceAudit,
        audit_trace,
        cases,
        check,
        expectations_of,
        run_and_check,
        run_checked,
        write_artifacts,
    )
