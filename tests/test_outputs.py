"""`run`'s and `play`'s outputs: flags and paths refused before anything runs, each
output written on its own, stale temporary files cleaned up, and interruptions that
stop what is running or let the writes finish."""

from __future__ import annotations

import errno
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from pathfollow.cli.main import main
from pathfollow.io import atomic

SHORT = ["--time-limit", "1"]


def no_episode(*args: Any, **kwargs: Any) -> Any:
    raise AssertionError("an episode ran")


@pytest.fixture
def nothing_runs(monkeypatch: pytest.MonkeyPatch) -> None:
    """Any episode `run` or `play` would start fails the test."""
    import pathfollow.viz.render

    monkeypatch.setattr("pathfollow.episode.runner.run_episode", no_episode)
    monkeypatch.setattr(pathfollow.viz.render, "play", no_episode)
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")


@pytest.fixture
def handlers() -> Iterator[None]:
    """`main` installs the SIGINT and SIGTERM handlers: put pytest's back afterwards."""
    saved = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, saved[0])
        signal.signal(signal.SIGTERM, saved[1])
        from pathfollow.base import interrupt

        interrupt.take()


def one_error(capsys: pytest.CaptureFixture[str]) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    return err[0]


# ----------------------------------------------------------------------------- --fps


@pytest.mark.parametrize(
    ("command", "fps", "words"),
    [
        ("run", "1e-9", "from 0.01 to 1000"),
        ("run", "5000", "from 0.01 to 1000"),
        ("play", "0.5", "from 1 to 1000"),
        ("play", "1e9", "from 1 to 1000"),
    ],
)
def test_fps_outside_its_range_is_bad_input(
    nothing_runs: None,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    command: str,
    fps: str,
    words: str,
) -> None:
    gif = ["--gif", str(tmp_path / "x.gif")] if command == "run" else []
    with pytest.raises(SystemExit) as stop:
        main([command, "moving", *gif, "--fps", fps])
    assert stop.value.code == 2
    line = one_error(capsys)
    assert "--fps" in line and words in line and repr(fps) in line, line
    assert list(tmp_path.iterdir()) == []


def test_the_lowest_fps_makes_a_short_gif(tmp_path: Path) -> None:
    from PIL import Image

    gif = tmp_path / "x.gif"
    assert main(["run", "moving", *SHORT, "--gif", str(gif), "--fps", "0.01"]) == 0
    with Image.open(gif) as im:
        assert im.n_frames == 2  # the start and the end


# ----------------------------------------------------------------------------- canvas


WIDE = """
[scenario]
name = "wide"
size = [2000.0, 4.0]
time_limit = 1.0

[player]
position = [10.0, 2.0]

[follower]
position = [3.0, 2.0]
"""


@pytest.mark.parametrize(
    ("command", "world", "scale", "asked"),
    [
        ("run", "moving", "1000", "a 40000 x 40000 px canvas"),
        ("run", "moving", "1e308", "a 4e+309 x 4e+309 px canvas"),
        ("run", "wide", "40", "a 80000 x 160 px canvas"),
        ("play", "moving", "1000", "a 40000 x 40000 px canvas"),
        ("play", "moving", "1e308", "a 4e+309 x 4e+309 px canvas"),
        ("play", "wide", "40", "a 80000 x 160 px canvas"),
    ],
)
def test_a_canvas_too_large_is_bad_input_before_anything_runs(
    nothing_runs: None,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    command: str,
    world: str,
    scale: str,
    asked: str,
) -> None:
    if world == "wide":
        (tmp_path / "wide.toml").write_text(WIDE)
        world = str(tmp_path / "wide.toml")
    outputs = {"run": ["--gif", str(tmp_path / "x.gif")], "play": []}[command]
    assert main([command, world, *outputs, "--scale", scale]) == 2
    line = one_error(capsys)
    assert line.startswith(f"pathfollow: --scale {float(scale):g}: {asked} is too large"), line
    assert "at most 16384 px a side and 50,000,000 px in all" in line
    assert not (tmp_path / "x.gif").exists()


def test_frames_are_checked_too_and_a_scale_without_pictures_is_not(
    nothing_runs: None,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    frames = tmp_path / "frames"
    assert main(["run", "moving", "--frames", str(frames), "--scale", "1000"]) == 2
    assert "40000 x 40000" in one_error(capsys) and not frames.exists()
    monkeypatch.delenv("PATHFOLLOW_DEBUG", raising=False)
    assert main(["run", "moving", "--scale", "1000"]) == 1  # no picture: the episode starts
    assert "an episode ran" in one_error(capsys)


# ----------------------------------------------------------------------------- output paths


def test_a_name_too_long_with_the_temporary_suffix_is_refused_before_the_run(
    nothing_runs: None, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    limit = os.pathconf(tmp_path, "PC_NAME_MAX")
    extra = atomic.temp_name_extra()
    name = "t" * (limit - extra + 1)  # fits alone, not with the suffix
    assert main(["run", "moving", "--trace", str(tmp_path / name)]) == 2
    line = one_error(capsys)
    assert f"--trace {tmp_path / name}: a file name of {len(name)} bytes is too long" in line
    assert f"at most {limit} bytes" in line and f"at most {limit - extra} bytes" in line
    assert list(tmp_path.iterdir()) == []


def test_the_longest_name_that_fits_is_written(tmp_path: Path) -> None:
    name = "t" * (os.pathconf(tmp_path, "PC_NAME_MAX") - atomic.temp_name_extra())
    assert main(["run", "moving", *SHORT, "--trace", str(tmp_path / name)]) == 0
    assert (tmp_path / name).read_text().startswith("t,player_x")


@pytest.mark.parametrize("flag", ["--frames", "--trace", "--gif", "--html"])
def test_a_parent_that_is_a_file_is_refused_before_the_run(
    nothing_runs: None, tmp_path: Path, capsys: pytest.CaptureFixture[str], flag: str
) -> None:
    afile = tmp_path / "afile"
    afile.write_text("x")
    assert main(["run", "moving", flag, str(afile / "sub")]) == 2
    assert one_error(capsys) == f"pathfollow: {flag} {afile / 'sub'}: {afile} is not a directory"


def test_a_folder_name_too_long_is_refused_before_the_run(
    nothing_runs: None, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / ("d" * (os.pathconf(tmp_path, "PC_NAME_MAX") + 1)) / "frames"
    assert main(["run", "moving", "--frames", str(folder)]) == 2
    assert "a folder name of" in one_error(capsys)


def test_missing_folders_of_every_output_are_made_and_each_path_is_reported(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    where = {flag: tmp_path / flag.strip("-") / "deeper" / f"x.{flag.strip('-')}"
             for flag in ("--trace", "--gif", "--html")}  # fmt: skip
    args = [a for flag, path in where.items() for a in (flag, str(path))]
    assert main(["run", "moving", *SHORT, *args, "--frames", str(tmp_path / "f" / "g")]) == 0
    out = capsys.readouterr().out
    for flag, path in where.items():
        assert path.stat().st_size > 0
        assert f"  {flag.strip('-')}: {path}" in out
    assert (tmp_path / "f" / "g" / "frame_00000.png").is_file()
    folder = tmp_path / "made" / "here" / "x.json"
    assert atomic.atomic_write_json(folder, {"a": [1]}) == folder
    assert folder.read_text() == '{\n  "a": [\n    1\n  ]\n}\n'


def full_disk_on_fsync(fd: int) -> None:
    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


def test_a_full_disk_for_one_output_loses_none_of_the_others(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """The GIF is written with fsync (sync=True) and fails there; the trace and the
    replay are not, and are written."""
    gif, trace, page = tmp_path / "x.gif", tmp_path / "x.csv", tmp_path / "x.html"
    gif.write_bytes(b"old gif")
    monkeypatch.setattr(atomic.os, "fsync", full_disk_on_fsync)
    args = ["--gif", str(gif), "--trace", str(trace), "--html", str(page)]
    assert main(["run", "moving", *SHORT, *args]) == 2
    out, err = capsys.readouterr()
    assert err.strip().splitlines() == [f"{gif}: cannot write: No space left on device"]
    assert f"trace: {trace}" in out and f"html: {page}" in out and "gif:" not in out
    assert trace.read_text().startswith("t,player_x") and page.stat().st_size > 10_000
    assert gif.read_bytes() == b"old gif"  # the earlier file is kept
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.csv", "x.gif", "x.html"]


def test_a_frame_that_cannot_be_written_ends_the_frames_only(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from pathfollow.viz.frames import FrameDirWriter

    real_add = FrameDirWriter.add

    def add(self: FrameDirWriter, renderer: Any) -> None:
        if self.frame_count == 3:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        real_add(self, renderer)

    monkeypatch.setattr(FrameDirWriter, "add", add)
    frames, trace, gif = tmp_path / "frames", tmp_path / "x.csv", tmp_path / "x.gif"
    args = ["--frames", str(frames), "--trace", str(trace), "--gif", str(gif)]
    assert main(["run", "moving", *SHORT, *args]) == 2
    out, err = capsys.readouterr()
    assert err.strip() == f"{frames / 'frame_00003.png'}: cannot write: No space left on device"
    assert sorted(p.name for p in frames.iterdir()) == [f"frame_0000{k}.png" for k in range(3)]
    assert trace.exists() and gif.exists() and "frames:" not in out


# ----------------------------------------------------------------------------- stale temps


def dead_pid() -> int:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def test_temporary_files_of_dead_writers_are_removed(tmp_path: Path) -> None:
    target = tmp_path / "x.csv"
    stale = tmp_path / f".x.csv.{dead_pid()}.0123abcd.tmp"
    live = tmp_path / f".x.csv.{os.getppid()}.0123abcd.tmp"  # a process that is running
    other = tmp_path / f".y.csv.{dead_pid()}.0123abcd.tmp"  # another target's: not now
    mine = tmp_path / ".x.csv.notes"  # not a temporary name
    for path in (stale, live, other, mine):
        path.write_text("half")
    atomic.atomic_write_text(target, "whole")
    assert target.read_text() == "whole"
    assert not stale.exists() and live.exists() and other.exists() and mine.exists()
    atomic.atomic_write_text(tmp_path / "y.csv", "whole")
    assert not other.exists()


KILLED_MID_WRITE = """
import os, signal, sys
from pathfollow.io.atomic import atomic_write

def write(fh):
    fh.write(b"half a trace")
    fh.flush()
    os.kill(os.getpid(), signal.SIGKILL)

atomic_write(sys.argv[1], write, sync=False)
"""


def test_a_run_cleans_up_after_a_writer_killed_mid_write(tmp_path: Path) -> None:
    trace = tmp_path / "x.csv"
    proc = subprocess.run([sys.executable, "-c", KILLED_MID_WRITE, str(trace)], timeout=120)
    assert proc.returncode == -signal.SIGKILL
    (left,) = tmp_path.iterdir()
    assert left.name.startswith(".x.csv.") and left.name.endswith(".tmp")
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy"}
    run = [sys.executable, "-m", "pathfollow", "run", "moving", *SHORT, "--trace", str(trace)]
    assert subprocess.run(run, capture_output=True, env=env, timeout=300).returncode == 0
    assert [p.name for p in tmp_path.iterdir()] == ["x.csv"]


# ----------------------------------------------------------------------------- interrupts


def test_an_interrupt_while_outputs_are_written_lets_them_finish(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    handlers: None,
) -> None:
    """SIGINT arrives while the trace is written (the first output): every output is
    written in full, the command says the interrupt came, and exits 0: it stopped
    nothing. A second signal later changes nothing either."""
    import pathfollow.cli.episodes as episodes

    real = episodes.atomic_write_text

    def write_with_signals(path: str | Path, text: str) -> None:
        os.kill(os.getpid(), signal.SIGINT)
        real(path, text)
        os.kill(os.getpid(), signal.SIGTERM)

    monkeypatch.setattr(episodes, "atomic_write_text", write_with_signals)
    gif, trace, page = tmp_path / "x.gif", tmp_path / "x.csv", tmp_path / "x.html"
    args = ["--gif", str(gif), "--trace", str(trace), "--html", str(page)]
    assert main(["run", "moving", *SHORT, *args]) == 0
    out, err = capsys.readouterr()
    assert err.strip().splitlines() == [
        "pathfollow: interrupt received after the episode ended; its outputs were written in full"
    ]
    assert all(f"{label}: " in out for label in ("gif", "trace", "html"))
    assert trace.read_text().count("\n") == 62  # header, row 0, 60 steps
    assert gif.read_bytes()[:6] == b"GIF89a" and page.read_text().endswith("</html>\n")


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_while_frames_are_drawn_stops_the_run_leaving_no_file(
    tmp_path: Path, sig: signal.Signals
) -> None:
    frames, gif = tmp_path / "frames", tmp_path / "x.gif"
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy"}
    args = ["--time-limit", "600", "--mode", "follow", "--fps", "60"]
    args += ["--frames", str(frames), "--gif", str(gif)]
    proc = subprocess.Popen(
        [sys.executable, "-m", "pathfollow", "run", "moving", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(list(frames.glob("frame_*.png"))) < 3:
        time.sleep(0.05)
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert err.strip() == "pathfollow: interrupted" and out == ""
    assert [p.name for p in tmp_path.iterdir()] == ["frames"]  # no GIF, no temporary file
    assert not [p for p in frames.iterdir() if not p.name.startswith("frame_")]
