"""Testing layer: the trace audit, scenario checks and the pytest plugin.

`from pathfollow.testing import run_and_check, audit_trace` loads lazily, so the
pytest11 entry point (`pathfollow.testing.plugin`) imports nothing heavy until a
scenario item runs.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pathfollow._lazy import lazy_exports

_CHECKS = (
    "CheckedEpisode",
    "Failure",
    "TraceAudit",
    "audit_trace",
    "check",
    "expectations_of",
    "run_and_check",
    "run_checked",
    "write_artifacts",
)
_EXPORTS = {
    "Case": "pathfollow.testing.scenario_cases",
    "cases": "pathfollow.testing.scenario_cases",
    **{name: "pathfollow.testing.checks" for name in _CHECKS},
}
__getattr__ = lazy_exports(__name__, _EXPORTS)
__all__ = [
    "Case",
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
        check,
        expectations_of,
        run_and_check,
        run_checked,
        write_artifacts,
    )
    from pathfollow.testing.scenario_cases import Case, cases
