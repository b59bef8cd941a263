"""Where numba caches the compiled kernels, chosen before the first one is defined.

numba caches a `cache=True` kernel beside its source (`__pycache__`), else in the
user's cache directory (`$XDG_CACHE_HOME/numba`, `~/.cache/numba`); when neither is
writable (a read-only install and no writable home, as in some containers and CI
sandboxes) it refuses to define the kernel at all ("cannot cache function ...: no
locator available"). `configure` runs first, from the `pathfollow.nav` and
`pathfollow.agents` packages (the two that define kernels), and in that case points
`NUMBA_CACHE_DIR` at a private per-user directory under the temporary directory, or,
when there is none to be had, makes numba compile without caching; either way with a
one-line note on stderr. A `NUMBA_CACHE_DIR` already set is left alone, and child
processes (bench workers) inherit the choice.
"""

from __future__ import annotations

import os
import stat
import sys
import tempfile
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent.parent  # pathfollow/
# Every package directory with a module that defines a `cache=True` kernel (a test
# holds this list to the sources).
KERNEL_DIRS = ("nav", "agents", "agents/controllers", "episode")


@dataclass(frozen=True)
class Plan:
    """What to do: `numba` (its own locations serve), `dir` (set NUMBA_CACHE_DIR to
    `path`) or `uncached` (compile on every start)."""

    action: str
    path: Path | None = None


def writable(path: Path) -> bool:
    """Whether `path` is, or can be made, a directory this process can write into (the
    test numba's locators make: create it, then a temporary file in it)."""
    try:
        path.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=path).close()
    except OSError:
        return False
    return True


def user_cache_dir(environ: Mapping[str, str]) -> Path:
    """numba's user-wide cache directory (numba.misc.appdirs, for this platform)."""
    if sys.platform == "darwin":
        return Path(os.path.expanduser("~/Library/Caches")) / "numba"
    base = environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache")
    return Path(base) / "numba"


def private_dir(path: Path) -> bool:
    """Whether `path` is (or was just made) a real directory of this user's that no one
    else can write: a cache others could plant files in would run their code."""
    try:
        path.mkdir(mode=0o700, exist_ok=True)
        info = path.lstat()
    except OSError:
        return False
    owner = getattr(os, "getuid", None)
    return (
        stat.S_ISDIR(info.st_mode)
        and (owner is None or info.st_uid == owner())
        and not info.st_mode & (stat.S_IWGRP | stat.S_IWOTH)
        and writable(path)
    )


def user_tag() -> str:
    """Who runs this, for the per-user directory's name (the uid where there is one)."""
    getuid = getattr(os, "getuid", None)
    if getuid is not None:
        return str(getuid())
    return os.environ.get("USERNAME", "user")


def plan(
    environ: Mapping[str, str],
    kernel_dirs: Sequence[Path],
    *,
    can_write: Callable[[Path], bool] = writable,
    is_private: Callable[[Path], bool] = private_dir,
    temp_root: Callable[[], str] = tempfile.gettempdir,
) -> Plan:
    """Where the kernels of `kernel_dirs` can be cached, in numba's order of preference,
    then a per-user directory under the temporary directory, then nowhere."""
    if environ.get("NUMBA_CACHE_DIR"):
        return Plan("numba")
    if all(can_write(d / "__pycache__") for d in kernel_dirs):
        return Plan("numba")
    if can_write(user_cache_dir(environ)):
        return Plan("numba")
    try:
        fallback = Path(temp_root()) / f"pathfollow-numba-{user_tag()}"
    except OSError:  # no usable temporary directory at all
        return Plan("uncached")
    return Plan("dir", fallback) if is_private(fallback) else Plan("uncached")


_done = False


def configure() -> None:
    """Apply the plan once per process, before numba defines the first kernel."""
    global _done
    if _done:
        return
    _done = True
    chosen = plan(os.environ, [PACKAGE_DIR / d for d in KERNEL_DIRS])
    where = f"beside the package ({PACKAGE_DIR}) or in {user_cache_dir(os.environ)}"
    if chosen.action == "dir":
        os.environ["NUMBA_CACHE_DIR"] = str(chosen.path)
        config = sys.modules.get("numba.core.config")
        if config is not None:  # numba imported already: it read its environment then
            config.reload_config()
        print(
            f"pathfollow: note: cannot write numba's kernel cache {where}; caching in "
            f"{chosen.path} (set NUMBA_CACHE_DIR to choose)",
            file=sys.stderr,
        )
    elif chosen.action == "uncached":
        _disable_caching()
        print(
            f"pathfollow: note: cannot write numba's kernel cache {where} or in a "
            "temporary directory; compiling the kernels on every start (set "
            "NUMBA_CACHE_DIR to a writable directory)",
            file=sys.stderr,
        )


def _disable_caching() -> None:
    """Make `cache=True` a no-op: numba's dispatchers then compile in memory only."""
    from numba.core.dispatcher import Dispatcher

    Dispatcher.enable_caching = lambda self: None  # type: ignore[method-assign]
