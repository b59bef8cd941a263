"""Where numba caches the kernels when the install tree and the home are not writable.

The end-to-end test runs a read-only copy of the package from PYTHONPATH with no usable
home, as an unprivileged user: as root (who writes through any permission bits) the
command runs as `nobody` through `setpriv`.
"""

from __future__ import annotations

import os
import shutil
import stat
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

import pytest

from pathfollow.nav import jit_cache
from pathfollow.nav.jit_cache import KERNEL_DIRS, PACKAGE_DIR, Plan, plan, private_dir

NOBODY = 65534


def test_kernel_dirs_name_every_package_with_a_cached_kernel() -> None:
    found = {
        path.parent.relative_to(PACKAGE_DIR).as_posix()
        for path in PACKAGE_DIR.rglob("*.py")
        if "cache=True" in path.read_text(encoding="utf-8") and path.name != "jit_cache.py"
    }
    assert found == set(KERNEL_DIRS)


def test_the_package_dir_or_numba_cache_serves_when_writable(tmp_path: Path) -> None:
    dirs = [tmp_path / "nav"]
    assert plan({}, dirs) == Plan("numba")
    assert plan({"NUMBA_CACHE_DIR": "/somewhere"}, dirs, can_write=lambda p: False) == Plan("numba")
    user = tmp_path / "xdg"
    home_only = plan({"XDG_CACHE_HOME": str(user)}, dirs, can_write=lambda p: user in p.parents)
    assert home_only == Plan("numba")


def test_a_private_temporary_dir_when_nothing_else_is_writable(tmp_path: Path) -> None:
    chosen = plan(
        {"HOME": "/nonexistent"},
        [tmp_path / "nav"],
        can_write=lambda p: False,
        temp_root=lambda: str(tmp_path),
    )
    assert chosen == Plan("dir", tmp_path / f"pathfollow-numba-{os.getuid()}")
    assert chosen.path is not None and chosen.path.is_dir()
    assert stat.S_IMODE(chosen.path.stat().st_mode) == 0o700


def test_uncached_when_no_private_dir_can_be_had(tmp_path: Path) -> None:
    shared = tmp_path / f"pathfollow-numba-{os.getuid()}"
    shared.mkdir()
    shared.chmod(0o777)  # others could plant cache files here: not used
    never = plan({}, [tmp_path], can_write=lambda p: False, temp_root=lambda: str(tmp_path))
    assert never == Plan("uncached")
    assert not private_dir(shared)

    def no_temp() -> str:
        raise FileNotFoundError("no usable temporary directory")

    assert plan({}, [tmp_path], can_write=lambda p: False, temp_root=no_temp) == Plan("uncached")


@pytest.fixture
def read_only_copy() -> Iterator[tuple[Path, list[str], Path]]:
    """(root, argv prefix, temporary dir): a read-only copy of the package under root,
    the way to run a command as a user who cannot write it, and a TMPDIR they can."""
    root = Path(tempfile.mkdtemp(prefix="pathfollow-ro-"))
    try:
        root.chmod(0o755)
        shutil.copytree(
            PACKAGE_DIR, root / "pathfollow", ignore=shutil.ignore_patterns("__pycache__")
        )
        temp = root / "tmp"
        temp.mkdir()
        prefix: list[str] = []
        if os.geteuid() == 0:
            setpriv = shutil.which("setpriv")
            if setpriv is None:
                pytest.skip("running as root without setpriv: cannot drop to an unprivileged user")
            prefix = [setpriv, f"--reuid={NOBODY}", f"--regid={NOBODY}", "--clear-groups"]
            os.chown(temp, NOBODY, NOBODY)
            probe = subprocess.run([*prefix, sys.executable, "-c", "import numba"], check=False)
            if probe.returncode != 0:
                pytest.skip(f"user {NOBODY} cannot run {sys.executable} with numba")
        for path in (root / "pathfollow", *(root / "pathfollow").rglob("*")):
            path.chmod(path.stat().st_mode & ~0o222)
        yield root, prefix, temp
    finally:
        for path in root.rglob("*"):
            if not path.is_symlink():
                path.chmod(path.stat().st_mode | stat.S_IWUSR)
        shutil.rmtree(root)


def test_run_caches_in_a_temporary_dir_without_a_writable_home_or_tree(
    read_only_copy: tuple[Path, list[str], Path],
) -> None:
    root, prefix, temp = read_only_copy
    env = {
        k: v
        for k, v in os.environ.items()
        if k not in ("NUMBA_CACHE_DIR", "XDG_CACHE_HOME", "PYTHONPATH")
    }
    env.update(HOME="/nonexistent", TMPDIR=str(temp), PYTHONPATH=str(root))
    argv = ["-m", "pathfollow", "run", "moving", "--time-limit", "1"]
    argv += ["--controller", "direct", "--boids", "0"]  # fewer kernels to compile
    done = subprocess.run(
        [*prefix, sys.executable, *argv],
        env=env,
        cwd=temp,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert "moving / direct / seed 0" in done.stdout
    uid = NOBODY if prefix else os.getuid()
    cache = temp / f"pathfollow-numba-{uid}"
    note = [line for line in done.stderr.splitlines() if "note:" in line]
    assert note == [
        "pathfollow: note: cannot write numba's kernel cache beside the package "
        f"({root / 'pathfollow'}) or in /nonexistent/.cache/numba; caching in {cache} "
        "(set NUMBA_CACHE_DIR to choose)"
    ]
    assert list(cache.rglob("*.nbi")), "no kernel was cached in the fallback directory"


def test_configure_points_numba_at_the_dir_once(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # In-process, with numba imported already: its configuration is re-read.
    from numba.core import config

    monkeypatch.setattr(jit_cache, "_done", False)
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    target = tmp_path / "cache"
    monkeypatch.setattr(jit_cache, "plan", lambda environ, dirs: Plan("dir", target))
    try:
        jit_cache.configure()
        jit_cache.configure()
        assert os.environ["NUMBA_CACHE_DIR"] == str(target)
        assert str(target) == config.CACHE_DIR
    finally:
        monkeypatch.undo()
        config.reload_config()
    assert capsys.readouterr().err.count("pathfollow: note:") == 1


def test_configure_compiles_uncached_when_nothing_is_writable(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import numba
    from numba.core.dispatcher import Dispatcher

    monkeypatch.setattr(Dispatcher, "enable_caching", Dispatcher.enable_caching)  # restored
    monkeypatch.setattr(jit_cache, "_done", False)
    monkeypatch.setattr(jit_cache, "plan", lambda environ, dirs: Plan("uncached"))
    jit_cache.configure()

    @numba.njit(cache=True)
    def twice(x: float) -> float:
        return 2.0 * x

    assert twice(2.0) == 4.0
    assert type(twice._cache).__name__ == "NullCache"
    err = capsys.readouterr().err
    assert "compiling the kernels on every start" in err
