"""What the commands share: exit codes, output-path checks, and loading any world spec.

Light: the scenario loader and the MovingAI importer are imported by `load_world` when
it runs, so the parser and `pathfollow list` do not pay for them.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

from pathfollow.base.errors import InputError

if TYPE_CHECKING:
    from pathfollow.model.scenario import Scenario

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2  # 1: an internal error, or a failure found
EXIT_INTERRUPTED = 130  # 128 + SIGINT, the shell's convention


def check_writable_file(path: Path, flag: str) -> None:
    """A file flag must name a writable file in an existing directory (docs/cli.md)."""
    parent = path.parent if str(path.parent) else Path(".")
    if path.is_dir():
        raise InputError.message(f"{flag} {path}: is a directory")
    if not parent.is_dir():
        raise InputError.message(f"{flag} {path}: directory {parent} does not exist")
    if not os.access(parent, os.W_OK) or (path.exists() and not os.access(path, os.W_OK)):
        raise InputError.message(f"{flag} {path}: not writable")


def check_writable_dir(path: Path, flag: str) -> None:
    """A directory flag must not name a non-directory; its nearest existing ancestor must
    be a writable directory."""
    if path.exists() and not path.is_dir():
        raise InputError.message(f"{flag} {path}: exists and is not a directory")
    probe = path
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir():
        raise InputError.message(f"{flag} {path}: {probe} is not a directory")
    if not os.access(probe, os.W_OK):
        raise InputError.message(f"{flag} {path}: not writable")


def load_world(
    spec: str, overrides: list[str], scen: Path | None, index: int, cell: float
) -> Scenario:
    """A scenario file, a bundled name, or a MovingAI .map (with --scen/--index)."""
    from pathfollow.model.scenario import apply_overrides, load_scenario, parse_scenario

    if spec.endswith(".map"):
        from pathfollow.io.mapimport import import_map

        _, raw = import_map(spec, scen, index, cell)
        apply_overrides(raw, overrides, spec)
        return parse_scenario(raw, spec)
    if scen is not None:
        raise InputError.message("--scen and --index apply to a MovingAI .map, not a scenario file")
    return load_scenario(spec, overrides)
