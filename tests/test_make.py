"""The Makefile's targets do what the docs say.

`make browser` (run by `make test`): it says what it installs and why, shows apt's
messages when apt fails, and PATHFOLLOW_NO_APT=1 skips it. Each case runs the real
Makefile target with a PATH of its own: the few tools the recipe uses, and stand-ins
for `id` and `apt-get`, so nothing is installed and whether this machine has chromium
does not matter.

The commands the docs' ```sh blocks give (`make demo`, `make test`, `make docs`,
`. .venv/bin/activate`): each recipe as `make -n` prints it, and what it does.
"""

from __future__ import annotations

import os
import shlex
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
from PIL import Image

ROOT = Path(__file__).resolve().parent.parent
MAKE = shutil.which("make")
TOOLS = ("sh", "mktemp", "grep", "tail", "rm", "cat")

pytestmark = pytest.mark.skipif(MAKE is None, reason="make is not installed")


def stub(path: Path, body: str) -> None:
    path.write_text(f"#!/bin/sh\n{body}\n", encoding="utf-8")
    path.chmod(0o755)


def make_browser(tmp_path: Path, *, apt: str, uid: int = 0, **env: str) -> tuple[int, str, str]:
    """(exit code, stdout, stderr) of `make -s browser` with stand-in `apt-get` (`apt` is
    its script body; it logs each call to apt.log) and `id -u` printing `uid`."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    for tool in TOOLS:
        real = shutil.which(tool)
        assert real is not None, tool
        (bin_dir / tool).symlink_to(real)
    stub(bin_dir / "id", f"echo {uid}")
    stub(bin_dir / "apt-get", f'echo "$@" >> {tmp_path / "apt.log"}\n{apt}')
    assert MAKE is not None
    done = subprocess.run(
        [MAKE, "-s", "-C", str(ROOT), "browser"],
        env={"PATH": str(bin_dir), "HOME": str(tmp_path), **env},
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    return done.returncode, done.stdout, done.stderr


def apt_calls(tmp_path: Path) -> list[str]:
    log = tmp_path / "apt.log"
    return log.read_text(encoding="utf-8").splitlines() if log.exists() else []


def test_it_says_what_it_installs_and_why_before_installing(tmp_path: Path) -> None:
    code, out, err = make_browser(tmp_path, apt="echo 'Setting up chromium ...'")
    assert code == 0, err
    assert out.splitlines() == [
        "pathfollow: installing chromium chromium-driver with apt-get, for the replay's "
        "browser tests (PATHFOLLOW_NO_APT=1 skips this)"
    ]
    assert "Setting up" not in out + err  # apt's own chatter stays quiet when it works
    assert apt_calls(tmp_path) == ["install -y -q chromium chromium-driver"]


def test_apt_errors_are_shown_when_it_fails(tmp_path: Path) -> None:
    failing = (  # the package lists update, the package is still not found
        'if [ "$1" = install ]; then echo "Reading package lists..."; '
        'echo "E: Unable to locate package chromium"; exit 100; fi'
    )
    code, out, err = make_browser(tmp_path, apt=failing)
    assert code == 0  # make test goes on; the browser tests skip
    assert out.startswith("pathfollow: installing chromium chromium-driver with apt-get")
    assert "E: Unable to locate package chromium" in err
    assert err.splitlines()[-1] == (
        "pathfollow: could not install chromium chromium-driver (apt-get's messages above); "
        "the replay's browser tests will be skipped"
    )
    assert apt_calls(tmp_path) == [
        "install -y -q chromium chromium-driver",
        "update -q",
        "install -y -q chromium chromium-driver",
    ]


def test_pathfollow_no_apt_skips_the_install(tmp_path: Path) -> None:
    code, out, err = make_browser(tmp_path, apt="exit 0", PATHFOLLOW_NO_APT="1")
    assert code == 0, err
    assert apt_calls(tmp_path) == []
    assert out.strip() == (
        "pathfollow: PATHFOLLOW_NO_APT is set: not installing chromium chromium-driver; "
        "the replay's browser tests will be skipped"
    )


def test_not_root_installs_nothing(tmp_path: Path) -> None:
    code, out, _ = make_browser(tmp_path, apt="exit 0", uid=1000)
    assert code == 0
    assert apt_calls(tmp_path) == []
    assert "not root" in out


# ----------------------------------------------------------------------------- the docs' commands
# The commands the docs give in ```sh blocks (tests/test_doc_coverage.py, COMMANDS), each
# checked for what it does: the recipe `make -n` prints, and the recipe's effect.


def recipe(target: str) -> list[str]:
    """The commands `make TARGET` would run (`make -n`), one per line."""
    assert MAKE is not None
    env = {k: v for k, v in os.environ.items() if k not in ("MAKEFLAGS", "MFLAGS", "MAKELEVEL")}
    done = subprocess.run(
        [MAKE, "-n", "-s", "-C", str(ROOT), target],
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    return done.stdout.splitlines()


def test_make_demo_writes_the_follow_patrol_gif(tmp_path: Path) -> None:
    runs = [shlex.split(line) for line in recipe("demo") if " run " in line]
    assert len(runs) == 1, runs
    args = runs[0]
    assert args[:3] == [".venv/bin/pathfollow", "run", "scenarios/follow_patrol.toml"], args
    assert args[args.index("--gif") + 1] == "out/demo.gif"
    # The same command, 2 simulated seconds of it, into a temporary folder.
    args[2] = str(ROOT / args[2])
    args[args.index("--time-limit") + 1] = "2"
    args[args.index("--gif") + 1] = str(tmp_path / "demo.gif")
    done = subprocess.run(
        [sys.executable, "-m", "pathfollow", *args[1:]],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("follow_patrol / pf / seed 0:"), done.stdout
    with Image.open(tmp_path / "demo.gif") as gif:
        assert gif.format == "GIF" and gif.n_frames >= 20  # 20 frames per simulated second


def test_make_test_runs_this_suite() -> None:
    lines = recipe("test")
    assert lines[-1] == ".venv/bin/python -m pytest -q -n auto", lines[-1]
    with open(ROOT / "pyproject.toml", "rb") as f:
        assert tomllib.load(f)["tool"]["pytest"]["ini_options"]["testpaths"] == ["tests"]


def test_make_docs_builds_the_site_strictly() -> None:
    builds = [line for line in recipe("docs") if "mkdocs build" in line]
    assert builds == ["NO_MKDOCS_2_WARNING=1 .venv/bin/mkdocs build --strict"], builds
    # (tests/test_site.py builds the site the same way and fails on any warning; with
    # --quiet the warnings would not be logged, and strict mode would pass them)


def test_activating_the_venv_puts_pathfollow_on_the_path() -> None:
    venv = ROOT / ".venv"
    if not (venv / "bin" / "activate").exists():
        pytest.skip("no .venv in the checkout (make install makes it)")
    done = subprocess.run(
        ["bash", "-c", ". .venv/bin/activate && command -v pathfollow"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == str(venv / "bin" / "pathfollow")
