"""What the commands share: exit codes, output-path and canvas checks, and loading any
world spec.

Light: the world resolver (and through it the loader, the families and the MovingAI
importer) is imported by `load_world` when it runs, so the parser and `pathfollow
list` do not pay for them.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path
from typing import TYPE_CHECKING

from pathfollow.base.errors import InputError

if TYPE_CHECKING:
    from pathfollow.model.scenario import Scenario

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2  # 1: an internal error, or a failure found
EXIT_INTERRUPTED = 130  # 128 + SIGINT, the shell's convention


def _name_max(directory: Path) -> int:
    """The longest file name (bytes) the filesystem of `directory` takes."""
    try:
        return os.pathconf(directory, "PC_NAME_MAX")
    except (OSError, ValueError, AttributeError):  # no pathconf (Windows), or no answer
        return 255


def _check_name(path: Path, flag: str, name: str, directory: Path, extra: int) -> None:
    """`name`, with `extra` bytes of temporary suffix, must fit the filesystem's NAME_MAX."""
    size, limit = len(os.fsencode(name)), _name_max(directory)
    if size + extra <= limit:
        return
    if extra:
        raise InputError.message(
            f"{flag} {path}: a file name of {size} bytes is too long here: the filesystem "
            f"takes names of at most {limit} bytes and the temporary file written beside "
            f"it adds {extra} (at most {limit - extra} bytes)"
        )
    raise InputError.message(
        f"{flag} {path}: a folder name of {size} bytes is too long here: the filesystem "
        f"takes names of at most {limit} bytes"
    )


def _kind(path: Path) -> str:
    """ "dir", "other" (a file, a device...) or "missing" (also: a name too long to exist)."""
    try:
        mode = os.stat(path).st_mode
    except OSError:  # no such file, a file on the way, a name too long: nothing there
        return "missing"
    return "dir" if stat.S_ISDIR(mode) else "other"


def _nearest_existing(path: Path) -> Path:
    probe = path
    while _kind(probe) == "missing" and probe != probe.parent:
        probe = probe.parent
    return probe


def check_writable_file(path: Path, flag: str) -> None:
    """A file flag must name a writable file, not a directory, whose folder exists or
    can be made (as a directory flag's, `check_writable_dir`), with a name that still
    fits the filesystem once the temporary suffix of an atomic write
    (pathfollow.io.atomic) is added to it."""
    from pathfollow.io.atomic import temp_name_extra

    parent = path.parent if str(path.parent) else Path(".")
    if _kind(path) == "dir":
        raise InputError.message(f"{flag} {path}: is a directory")
    if _kind(parent) != "dir":  # made at the write: its nearest ancestor must allow it
        ancestor = _nearest_existing(parent)
        if _kind(ancestor) != "dir":
            raise InputError.message(f"{flag} {path}: {ancestor} is not a directory")
        if not os.access(ancestor, os.W_OK):
            raise InputError.message(f"{flag} {path}: not writable")
        for part in parent.relative_to(ancestor).parts:
            _check_name(path, flag, part, ancestor, 0)
        _check_name(path, flag, path.name, ancestor, temp_name_extra())
        return
    if not os.access(parent, os.W_OK) or (
        _kind(path) != "missing" and not os.access(path, os.W_OK)
    ):
        raise InputError.message(f"{flag} {path}: not writable")
    _check_name(path, flag, path.name, parent, temp_name_extra())


def check_writable_dir(path: Path, flag: str) -> None:
    """A directory flag must not name a non-directory, nor lie under one; its nearest
    existing ancestor must be writable, and each folder still to create must have a
    name the filesystem takes."""
    if _kind(path) == "other":
        raise InputError.message(f"{flag} {path}: exists and is not a directory")
    probe = _nearest_existing(path if str(path) else Path("."))
    if _kind(probe) != "dir":
        raise InputError.message(f"{flag} {path}: {probe} is not a directory")
    if not os.access(probe, os.W_OK):
        raise InputError.message(f"{flag} {path}: not writable")
    for part in path.relative_to(probe).parts if path != probe else ():
        _check_name(path, flag, part, probe, 0)


def check_canvas(world: tuple[float, float], scale: float, flag: str = "--scale") -> None:
    """The canvas `world` is drawn on at `scale` px a unit must fit the limits of
    pathfollow.viz.canvas (docs/cli.md, "Pictures")."""
    from pathfollow.viz.canvas import canvas_problem

    problem = canvas_problem(world, scale)
    if problem is not None:
        raise InputError.message(f"{flag} {scale:g}: {problem}")


def load_world(
    spec: str,
    overrides: list[str],
    scen: Path | None,
    index: int,
    cell: float,
    seed: int | None = None,
) -> Scenario:
    """The world a command's reference names: a scenario file or bundled name, a
    generated family (`gen:FAMILY:D`, world `seed`) or a MovingAI .map (with --scen and
    --index); `experiments.worlds.resolve_world`, the one resolve."""
    from pathfollow.experiments.worlds import resolve_world

    return resolve_world(
        spec, overrides, 0 if seed is None else seed, scen=scen, index=index, cell=cell
    )
