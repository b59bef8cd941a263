"""Bench results are never lost or mixed: the output directory's lock, refusing to write
over an earlier bench, resumes that keep every row, groups by scenario file, names that
come back exactly, workers that end with their parent, full disks, flag limits."""

from __future__ import annotations

import errno
import json
import os
import re
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from test_cli import cli

from pathfollow.cli.main import main
from pathfollow.experiments import bench
from pathfollow.experiments.bench import results as results_module
from pathfollow.model.scenario import resolve_scenario_path

ENV = {**os.environ, "SDL_VIDEODRIVER": "dummy", "SDL_AUDIODRIVER": "dummy"}


def scenario_file(
    path: Path, base: str = "moving", name: str | None = None, time_limit: float = 2.0, **set_: str
) -> Path:
    """A copy of a bundled scenario with its name, time limit and `key = value` lines
    of [follower] replaced."""
    lines = resolve_scenario_path(base).read_text(encoding="utf-8").splitlines()
    out, section = [], ""
    for line in lines:
        if line.startswith("["):
            section = line
        key = line.split("=", 1)[0].strip()
        if section == "[scenario]" and key in ("name", "time_limit"):
            continue
        if section == "[follower]" and key in set_:
            line = f"{key} = {set_[key]}"
        out.append(line)
        if line == "[scenario]":
            out.append(f"name = {json.dumps(base if name is None else name)}")
            out.append(f"time_limit = {time_limit!r}")
    path.write_text("\n".join(out) + "\n", encoding="utf-8")
    return path


def small(scenarios: list[str], out: Path, *extra: str) -> list[str]:
    """A bench of two short episodes per scenario, run in-process."""
    args = ["bench", "--scenarios", *scenarios, "--controllers", "direct"]
    return [*args, "--runs", "2", "--boids", "10", "--jobs", "1", "--out", str(out), *extra]


@pytest.fixture
def short(tmp_path: Path) -> Path:
    return scenario_file(tmp_path / "short.toml")


# ------------------------------------------------------------------- flag limits


@pytest.mark.parametrize(
    ("argv", "limit"),
    [
        (["bench", "--runs", "-1"], "--runs: expected an integer >= 1, got '-1'"),
        (["bench", "--runs", "0"], "--runs: expected an integer >= 1, got '0'"),
        (["bench", "--runs", "x"], "--runs: expected an integer >= 1, got 'x'"),
        (["bench", "--jobs", "-1"], "--jobs: expected an integer >= 1, got '-1'"),
        (["bench", "--jobs", "0"], "--jobs: expected an integer >= 1, got '0'"),
        (["bench", "--jobs", "1.5"], "--jobs: expected an integer >= 1, got '1.5'"),
        (["stress", "--episodes", "-1"], "--episodes: expected an integer >= 1, got '-1'"),
        (["stress", "--episodes", "0"], "--episodes: expected an integer >= 1, got '0'"),
        (["bench", "--seed", "-1"], "--seed: expected an integer >= 0, got '-1'"),
        (["bench", "--boids", "x"], "--boids: expected an integer >= 0, got 'x'"),
    ],
)
def test_every_bad_value_is_told_the_flags_own_limit(
    argv: list[str], limit: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as exit_:
        main(argv)
    assert exit_.value.code == 2
    assert capsys.readouterr().err.strip().endswith(f"argument {limit}")


def test_resume_or_out_given_twice_is_refused(capsys: pytest.CaptureFixture[str]) -> None:
    for flag in ("--resume", "--out"):
        with pytest.raises(SystemExit) as exit_:
            main(["bench", flag, "a", flag, "b"])
        assert exit_.value.code == 2
        assert f"argument {flag}: given twice (a, b)" in capsys.readouterr().err


@pytest.mark.parametrize(("flag", "value"), [("--force", None), ("--mode", "follow")])
def test_resume_refuses_flags_it_would_ignore(
    tmp_path: Path, flag: str, value: str | None, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["bench", "--resume", str(tmp_path), flag, *([value] if value else [])]) == 2
    assert f"--resume takes the experiment from {tmp_path}/bench.json; drop {flag}" in (
        capsys.readouterr().err
    )


def test_jobs_above_the_cpu_count_warn_once(tmp_path: Path, short: Path) -> None:
    assert cli(*small([str(short)], tmp_path / "b")).returncode == 0
    cpus = os.cpu_count() or 1
    many = cli("bench", "--resume", str(tmp_path / "b"), "--jobs", str(cpus + 1))
    assert many.returncode == 0, many.stderr
    assert many.stderr.splitlines() == [
        f"pathfollow: warning: --jobs {cpus + 1} is more than the {cpus} CPUs; "
        "the extra workers add memory, not speed"
    ]
    fine = cli("bench", "--resume", str(tmp_path / "b"), "--jobs", str(cpus))
    assert fine.returncode == 0 and fine.stderr == ""


# ------------------------------------------------------------------- output paths


def test_out_under_a_file_is_refused_before_anything_runs(tmp_path: Path, short: Path) -> None:
    (tmp_path / "afile").write_text("mine\n")
    done = cli(*small([str(short)], tmp_path / "afile" / "sub"))
    assert done.returncode == 2
    sub = tmp_path / "afile" / "sub"
    assert done.stderr == f"pathfollow: --out {sub}: {tmp_path / 'afile'} is not a directory\n"
    assert (tmp_path / "afile").read_text() == "mine\n"


# ------------------------------------------------------------------- an earlier bench


def test_a_new_bench_over_an_earlier_one_is_refused_and_force_replaces_it(
    tmp_path: Path, short: Path
) -> None:
    out = tmp_path / "b"
    assert cli(*small([str(short)], out)).returncode == 0
    before = (out / "results.csv").read_bytes()
    (out / "report.html").write_text("old report")
    (out / "replays").mkdir()
    (out / "replays" / "old-direct-b10-ideal-seed0.html").write_text("old replay")
    (out / "replays" / "mine.txt").write_text("the user's")
    (out / "notes.txt").write_text("the user's")
    (out / ".summary.json.4194305.0123abcd.tmp").write_text("a killed write")

    again = cli(*small([str(short)], out, "--runs", "1"))
    assert again.returncode == 2
    assert again.stderr.startswith(f"{out}: holds an earlier bench's outputs (bench.json, ")
    assert again.stderr.rstrip().endswith(
        f"finish it with: pathfollow bench --resume {out}, or replace it with --force"
    )
    assert (out / "results.csv").read_bytes() == before

    forced = cli(*small([str(short)], out, "--force"))
    assert forced.returncode == 0, forced.stderr
    assert len(bench.read_results(out / "results.csv")) == 2
    assert not (out / "report.html").exists()
    assert not (out / ".summary.json.4194305.0123abcd.tmp").exists()
    assert sorted(p.name for p in (out / "replays").iterdir()) == ["mine.txt"]
    assert (out / "notes.txt").read_text() == "the user's"
    assert sorted(p.name for p in out.iterdir() if p.name.startswith(".")) == []  # no lock left


def test_an_interrupted_bench_is_refused_too(tmp_path: Path, short: Path) -> None:
    out = tmp_path / "b"
    jobs = bench.plan([str(short)], ["direct"], [10], 2, 0, "ideal")
    experiment = bench.experiment_of([str(short)], ["direct"], [10], 2, 0, "ideal")
    bench.run_bench(jobs, out, experiment=experiment)
    whole = (out / "results.csv").read_bytes()
    cut = whole[: whole.index(b"\n", whole.index(b"\n") + 1) + 1]  # the header and one row
    (out / "results.csv").write_bytes(cut)
    for name in bench.OUTPUTS[2:]:  # what a finished bench adds
        (out / name).unlink(missing_ok=True)
    again = cli(*small([str(short)], out))
    assert again.returncode == 2 and "(bench.json, results.csv)" in again.stderr
    assert (out / "results.csv").read_bytes() == cut


# ------------------------------------------------------------------- resume


def test_a_resume_matching_no_row_is_refused_and_keeps_them(tmp_path: Path, short: Path) -> None:
    out = tmp_path / "b"
    assert cli(*small([str(short)], out)).returncode == 0
    before = (out / "results.csv").read_bytes()
    manifest = json.loads((out / "bench.json").read_text())
    manifest["controllers"] = ["pf"]  # bench.json of another experiment
    (out / "bench.json").write_text(json.dumps(manifest))
    done = cli("bench", "--resume", str(out))
    assert done.returncode == 2
    assert done.stderr.startswith(
        f"{out / 'results.csv'}: none of its 2 rows is an episode of the experiment in "
        f"{out / 'bench.json'} (row 2 is {short}, direct, 10 boids, seed 0, ideal)"
    )
    assert (out / "results.csv").read_bytes() == before


def test_a_resume_keeps_rows_its_plan_does_not_name(tmp_path: Path, short: Path) -> None:
    out = tmp_path / "b"
    assert cli(*small([str(short)], out)).returncode == 0
    before = (out / "results.csv").read_bytes()
    manifest = json.loads((out / "bench.json").read_text())
    manifest["runs"] = 1  # plans seed 0 only: the row of seed 1 is not the plan's
    (out / "bench.json").write_text(json.dumps(manifest))
    done = cli("bench", "--resume", str(out), "--json")
    assert done.returncode == 0, done.stderr
    assert (out / "results.csv").read_bytes() == before  # nothing ran, nothing dropped
    assert json.loads(done.stdout)[0]["runs"] == 1


@pytest.mark.parametrize("state", ["missing", "empty"])
def test_a_resume_without_results_starts_afresh_with_a_note(
    tmp_path: Path, short: Path, state: str
) -> None:
    out = tmp_path / "b"
    assert cli(*small([str(short)], out)).returncode == 0
    if state == "missing":
        (out / "results.csv").unlink()
    else:
        (out / "results.csv").write_bytes(b"")
    done = cli("bench", "--resume", str(out))
    assert done.returncode == 0
    assert done.stderr == (
        f"pathfollow: {out / 'results.csv'} is {state}: starting the bench afresh\n"
    )
    assert len(bench.read_results(out / "results.csv")) == 2


# ------------------------------------------------------------------- groups and names


def test_two_files_sharing_a_name_are_two_groups(tmp_path: Path) -> None:
    fast = scenario_file(tmp_path / "fast.toml")
    slow = scenario_file(tmp_path / "slow.toml", max_speed="1.0")
    out = tmp_path / "b"
    done = cli(*small([str(fast), str(slow)], out, "--json"))
    assert done.returncode == 0, done.stderr
    groups = json.loads(done.stdout)
    assert [(g["scenario"], g["scenario_file"], g["runs"]) for g in groups] == [
        ("moving", str(fast), 2),
        ("moving", str(slow), 2),
    ]
    assert groups[0]["path_length_mean"] != groups[1]["path_length_mean"]
    md = (out / "summary.md").read_text(encoding="utf-8")
    assert f"| moving ({fast}) |" in md and f"| moving ({slow}) |" in md


def test_a_file_listed_twice_is_refused(tmp_path: Path, short: Path) -> None:
    same = cli(*small([str(short), str(tmp_path / "." / "short.toml")], tmp_path / "b"))
    assert same.returncode == 2
    assert "bench --scenarios: " in same.stderr and "give each once" in same.stderr
    assert not (tmp_path / "b").exists()
    link = tmp_path / "link.toml"
    link.symlink_to(short)
    linked = cli(*small([str(short), str(link)], tmp_path / "b"))
    assert linked.returncode == 2
    assert f"{short} and {link} are one file" in linked.stderr
    twice = cli(*small([str(short)], tmp_path / "b", "--controllers", "direct", "direct"))
    assert twice.returncode == 2 and "bench --controllers: direct is given twice" in twice.stderr


AWKWARD = 'a|b\nc\u2028d\x85e\r\nf, "g"\x1b\x00h'.replace("\x00", "")


def test_names_come_back_exactly_and_show_safely(tmp_path: Path) -> None:
    short = scenario_file(tmp_path / "odd.toml", name=AWKWARD)
    out = tmp_path / "b"
    jobs = bench.plan([str(short)], ["direct"], [10], 2, 0, "ideal")
    experiment = bench.experiment_of([str(short)], ["direct"], [10], 2, 0, "ideal")
    bench.run_bench(jobs[:1], out, experiment=experiment)  # interrupted after one episode
    assert [r["scenario"] for r in bench.read_results(out / "results.csv")] == [AWKWARD]
    done = cli("bench", "--resume", str(out), "--json")
    assert done.returncode == 0, done.stderr
    (group,) = json.loads(done.stdout)  # one group, not one per piece of the name
    assert group["scenario"] == AWKWARD and group["runs"] == 2
    shown = 'a\\|b\\nc\\u2028d\\x85e\\r\\nf, "g"\\x1bh'
    md = (out / "summary.md").read_text(encoding="utf-8")
    assert f"| {shown} | - |" in md  # one row, two cells: mean time of none reached
    assert md.count("\u2028") == 0 and md.count("\x85") == 0 and md.count("\x1b") == 0
    text = cli("bench", "--resume", str(out)).stdout
    assert f"| {shown} |" in text and "\r" not in text


def test_a_row_cut_inside_a_quoted_line_break_is_dropped(tmp_path: Path, short: Path) -> None:
    path = tmp_path / "results.csv"
    row = bench.run_job(bench.Job(str(short), "direct", 10, 0, "ideal"))
    row["scenario"] = "two\nlines"
    appender = bench.CsvAppender(path)
    appender(row)
    appender({**row, "seed": 1})
    appender.close()
    whole = path.read_bytes()
    second = whole.index(b"two\nlines", whole.index(b"two\nlines") + 1)
    path.write_bytes(whole[: second + 4])  # cut just after the quoted line break
    rows = bench.read_results(path)
    assert [(r["scenario"], r["seed"]) for r in rows] == [("two\nlines", 0)]
    assert path.read_bytes() == whole[: second - 1]  # up to the second row's opening quote


# ------------------------------------------------------------------- full disk


def test_a_full_disk_mid_bench_is_exit_2_and_leaves_no_half_row(
    tmp_path: Path, short: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "b"
    real_write = os.write
    calls = []

    def full_disk(fd: int, data: Any) -> int:
        if not os.readlink(f"/proc/self/fd/{fd}").endswith("results.csv"):
            return real_write(fd, data)
        calls.append(len(data))
        if len(calls) == 3:  # the second row: half of it fits
            return real_write(fd, bytes(data[: len(data) // 2]))
        if len(calls) > 3:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real_write(fd, data)

    if not Path("/proc/self/fd").is_dir():
        pytest.skip("needs /proc")
    monkeypatch.setattr(results_module.os, "write", full_disk)
    code = main(small([str(short)], out))
    monkeypatch.undo()
    assert code == 2
    assert capsys.readouterr().err == (
        f"{out / 'results.csv'}: cannot write: No space left on device; the finished "
        f"episodes are kept: free some space, then continue with: pathfollow bench "
        f"--resume {out}\n"
    )
    text = (out / "results.csv").read_bytes()
    assert text.endswith(b"\r\n") and len(bench.read_results(out / "results.csv")) == 1
    assert (out / "results.csv").read_bytes() == text  # nothing to cut: no half row
    assert main(["bench", "--resume", str(out)]) == 0
    assert len(bench.read_results(out / "results.csv")) == 2


def test_a_full_disk_at_the_summary_is_exit_2_with_the_way_on(
    tmp_path: Path, short: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from pathfollow.experiments.bench import driver

    def full_disk(*args: Any) -> None:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(tmp_path / "b" / "x.tmp"))

    monkeypatch.setattr(driver, "write_summary", full_disk)
    out = tmp_path / "b"
    assert main(small([str(short)], out)) == 2
    assert capsys.readouterr().err == (
        f"{out}: cannot write the summary files: No space left on device; every episode "
        f"is in results.csv: free some space, then run: pathfollow bench --resume {out}\n"
    )
    assert len(bench.read_results(out / "results.csv")) == 2


# ------------------------------------------------------------------- long names


def test_html_report_with_a_very_long_name(tmp_path: Path) -> None:
    long = scenario_file(tmp_path / "long.toml", name="n" * 300)
    out = tmp_path / "b"
    args = ["bench", "--scenarios", str(long), "--controllers", "direct", "--runs", "1"]
    done = cli(*args, "--boids", "10", "--jobs", "1", "--out", str(out), "--html")
    assert done.returncode == 0, done.stderr
    (replay,) = (out / "replays").iterdir()
    assert len(replay.name) < 255 and replay.name.startswith("n" * 64 + "-")
    assert f'href="replays/{replay.name}"' in (out / "report.html").read_text(encoding="utf-8")


def test_replays_of_files_sharing_a_name_do_not_collide() -> None:
    from pathfollow.viz.bench_report import replay_name

    row = {"scenario": "moving", "controller": "pf", "boids": 70, "latency": "ideal", "seed": 0}
    assert replay_name({**row, "scenario_file": "a.toml"}) == "moving-pf-b70-ideal-seed0.html"
    a = replay_name({**row, "scenario_file": "a.toml"}, shared=True)
    b = replay_name({**row, "scenario_file": "b.toml"}, shared=True)
    assert a != b and a.startswith("moving-") and b.endswith("-pf-b70-ideal-seed0.html")


# ------------------------------------------------------------------- one bench at a time


def test_a_held_directory_is_refused_and_a_dead_holders_lock_is_not(
    tmp_path: Path, short: Path
) -> None:
    out = tmp_path / "b"
    assert cli(*small([str(short)], out)).returncode == 0
    before = (out / "results.csv").read_bytes()
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import sys, time; from pathlib import Path; "
            "from pathfollow.experiments.bench import locked\n"
            f"with locked(Path({str(out)!r})):\n"
            "    print('held', flush=True); time.sleep(600)",
        ],
        stdout=subprocess.PIPE,
        text=True,
        env=ENV,
    )
    try:
        assert holder.stdout is not None and holder.stdout.readline() == "held\n"
        busy = f"{out}: in use by another bench (process {holder.pid}, lock {out / bench.LOCK})"
        for argv in (["bench", "--resume", str(out)], small([str(short)], out, "--force")):
            refused = cli(*argv)
            assert refused.returncode == 2 and refused.stderr.startswith(busy), refused.stderr
        assert (out / "results.csv").read_bytes() == before
    finally:
        holder.kill()
        holder.wait()
    assert (out / bench.LOCK).read_text() == f"{holder.pid}\n"  # left behind by a kill
    assert cli("bench", "--resume", str(out)).returncode == 0  # but not blocking
    assert not (out / bench.LOCK).exists()


def _children(pid: int) -> set[int]:
    found = set()
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid and fields[0] != "Z":
            found.add(int(stat.parent.name))
    return found


def _alive(pids: set[int]) -> set[int]:
    alive = set()
    for pid in pids:
        try:
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if state != "Z":
            alive.add(pid)
    return alive


def _wait_for(what: Any, seconds: float = 120.0) -> Any:
    deadline = time.monotonic() + seconds
    while not (value := what()) and time.monotonic() < deadline:
        time.sleep(0.05)
    return value


@pytest.fixture
def long_bench(tmp_path: Path) -> Iterator[tuple[subprocess.Popen[str], Path, set[int]]]:
    """A bench on two workers whose episodes last minutes (direct never leaves the
    trap), started and running: (its process, its --out, its workers)."""
    if not Path("/proc/self/stat").exists():
        pytest.skip("needs /proc")
    trap = scenario_file(tmp_path / "trap.toml", base="u_trap", time_limit=5000.0)
    out = tmp_path / "b"
    args = ["--scenarios", str(trap), "--controllers", "direct", "--boids", "10", "--runs", "4"]
    proc = subprocess.Popen(
        [sys.executable, "-m", "pathfollow", "bench", *args, "--jobs", "2", "--out", str(out)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        env=ENV,
    )
    workers: set[int] = _wait_for(lambda: w if len(w := _children(proc.pid)) >= 2 else set())
    try:
        assert len(workers) >= 2 and (out / "bench.json").exists()
        yield proc, out, workers
    finally:
        for pid in _alive(workers | {proc.pid}):
            os.kill(pid, signal.SIGKILL)
        proc.wait()


def test_a_second_bench_while_one_runs_is_refused_and_sigterm_stops_it_at_once(
    long_bench: tuple[subprocess.Popen[str], Path, set[int]],
) -> None:
    proc, out, workers = long_bench
    second = cli("bench", "--resume", str(out))
    assert second.returncode == 2
    assert second.stderr.startswith(f"{out}: in use by another bench (process {proc.pid}, ")
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)  # an episode runs for minutes: not waited for
    assert proc.returncode == 130, err
    assert f"continue with: pathfollow bench --resume {out}" in err
    assert _wait_for(lambda: not _alive(workers), 30.0)
    assert sorted(p.name for p in out.iterdir()) == ["bench.json", "results.csv"]
    assert bench.read_results(out / "results.csv") == []  # the header, whole, and no row
    assert (out / "results.csv").read_bytes().endswith(b"\r\n")


def test_workers_end_when_the_bench_is_killed(
    long_bench: tuple[subprocess.Popen[str], Path, set[int]],
) -> None:
    proc, out, workers = long_bench
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert _wait_for(lambda: not _alive(workers), 30.0), _alive(workers)
    with bench.locked(out):  # the killed bench's lock does not hold the directory
        assert re.fullmatch(r"\d+\n", (out / bench.LOCK).read_text())


def test_the_html_report_reads_an_escaped_pipe_as_part_of_its_cell() -> None:
    from pathfollow.experiments.bench.report import safe_text
    from pathfollow.viz.bench_report import markdown_html, table_cells

    row = f"| {safe_text('a|b')} | 1.00 |"
    assert table_cells(row) == ["a|b", "1.00"]
    page = markdown_html(f"| scenario | 10 pf |\n|---|---|\n{row}\n")
    assert "<td>a|b</td><td>1.00</td>" in page
