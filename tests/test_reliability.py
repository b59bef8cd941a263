"""Reliability: stress on random worlds, bounded memory, interrupt and resume."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from test_bench import deterministic
from test_cli import cli

from pathfollow.agents import controllers
from pathfollow.agents.controllers.direct import DirectController
from pathfollow.agents.observation import Observation
from pathfollow.episode.frame import Frame
from pathfollow.episode.metrics import DecisionSample
from pathfollow.episode.runner import run_episode
from pathfollow.experiments import bench, stress
from pathfollow.model.scenario import load_scenario, resolve_scenario_path

STRESS_WORLDS = 36  # random worlds, each run by every controller and once each its own (252)


def test_short_stress_is_clean() -> None:
    """The suite's stress: zero tunnelling, zero non-finite states, zero exceptions."""
    runs = len(controllers.controller_names()) + 1  # each controller, then each its own
    episodes = STRESS_WORLDS * runs
    report = stress.run_stress(episodes, seed=0)
    assert report.episodes == episodes
    assert report.worlds == STRESS_WORLDS
    assert report.steps > 100 * episodes
    assert report.failures == []
    assert (report.tunnelling_events, report.non_finite, report.exceptions) == (0, 0, 0)
    assert report.max_penetration < 0.1  # units: the substep rule's budget is 0.05


def test_random_worlds_are_legal_pinch_free_and_reproducible() -> None:
    for index in range(20):
        world = stress.draw_world(7, index)
        assert stress.pinch_points(world.scenario, exact=False) == []
        assert world.raw == stress.draw_world(7, index).raw
    assert stress.draw_world(7, 0).raw != stress.draw_world(8, 0).raw


class Boom(DirectController):
    name = "boom"

    def act(self, obs: Observation) -> tuple[float, float]:
        if obs.t > 0.5:
            raise ZeroDivisionError("boom")
        return super().act(obs)


def test_stress_counts_exceptions_and_saves_the_world(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The counters can fail: a controller that raises is counted, not fatal, and the
    world is saved as a scenario file that loads back to the same scenario."""
    monkeypatch.setitem(controllers._REGISTRY, "boom", Boom)
    # Two worlds, each run with boom and then with the controllers their files name.
    report = stress.run_stress(4, seed=5, controllers=["boom"], out=tmp_path)
    assert report.exceptions == 2 and not report.clean
    assert report.failures[0]["kind"] == "exception"
    assert "ZeroDivisionError: boom" in report.failures[0]["detail"]
    saved = Path(report.failures[0]["scenario_file"])
    drawn = stress.draw_world(5, 0, ["boom"]).scenario
    assert replace(load_scenario(saved), source=drawn.source) == drawn


def test_non_finite_frames_are_detected() -> None:
    frame = Frame(
        t=0.0,
        player=(1.0, 1.0),
        follower=(2.0, 2.0),
        obstacles=(),
        trail=(),
        reached=False,
        controller="pf",
        boids=np.zeros((3, 2)),
    )
    assert stress.frame_is_finite(frame)
    bad = np.zeros((3, 2))
    bad[1, 0] = np.nan
    assert not stress.frame_is_finite(replace(frame, boids=bad))
    assert not stress.frame_is_finite(replace(frame, follower=(np.inf, 0.0)))


def test_stress_cli_prints_one_json_object() -> None:
    done = cli("stress", "--episodes", "4", "--seed", "2", "--controllers", "pf", "--json")
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert report["episodes"] == 4 and report["clean"] is True
    assert report["rss_after_mb"] > 0
    bad = cli("stress", "--controllers", "nope")
    assert bad.returncode == 2 and "unknown controller" in bad.stderr


def test_decision_sample_is_exact_then_bounded() -> None:
    times = np.random.default_rng(0).exponential(1e-4, 1000)
    exact = DecisionSample(capacity=1000)
    for t in times:
        exact.append(float(t))
    median, p95 = exact.median_p95_ms()
    assert median == float(np.median(times * 1000.0))
    assert p95 == float(np.percentile(times * 1000.0, 95))
    bounded = DecisionSample(capacity=64)
    for i in range(10_000):
        bounded.append(float(i))
    assert bounded.kept <= 64 and bounded.stride == 256
    kept = bounded.times[: bounded.kept]
    assert list(kept) == [float(i) for i in range(0, 10_000, 256)]


# ----------------------------------------------------------------------------- resume

SLOW_BENCH = [
    "--scenarios",
    "u_trap",
    "--controllers",
    "direct",
    "pf",
    "--boids",
    "20",
    "--runs",
    "4",
    "--jobs",
    "1",
]  # direct never escapes the trap, so each of its episodes runs the full 60 s


def _rows(path: Path) -> int:
    try:
        return path.read_text().count("\n") - 1
    except FileNotFoundError:
        return -1


def test_interrupted_bench_keeps_rows_and_resume_finishes_it(tmp_path: Path) -> None:
    out = tmp_path / "bench"
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "pathfollow", "bench", *SLOW_BENCH, "--out", str(out)],
        stderr=subprocess.PIPE,
        stdout=subprocess.DEVNULL,
        text=True,
        env=env,
    )
    deadline = time.monotonic() + 120
    while _rows(out / "results.csv") < 2 and time.monotonic() < deadline:
        time.sleep(0.02)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert f"pathfollow bench --resume {out}" in err
    kept = bench.read_results(out / "results.csv")
    assert 2 <= len(kept) < 8  # finished episodes kept, the rest not run
    assert not (out / "summary.json").exists()

    # A death mid-write leaves half a line; resume drops it and finishes the plan.
    with (out / "results.csv").open("a") as fh:
        fh.write("u_trap,direct,3,20,Fal")
    done = cli("bench", "--resume", str(out), "--json")
    assert done.returncode == 0, done.stderr
    rows = bench.read_results(out / "results.csv")
    assert len(rows) == 8
    assert len({bench.row_key(r) for r in rows}) == 8
    assert deterministic(rows[: len(kept)]) == deterministic(kept)

    fresh = tmp_path / "fresh"
    assert cli("bench", *SLOW_BENCH, "--out", str(fresh)).returncode == 0
    same = json.loads((fresh / "summary.json").read_text())
    resumed = json.loads(done.stdout)
    for group in same + resumed:
        group.pop("decision_ms_median")
    assert resumed == same


def _small_bench(out: Path) -> None:
    jobs = bench.plan(["doorway"], ["pf"], [10], 2, 0, "ideal")
    experiment = bench.experiment_of(["doorway"], ["pf"], [10], 2, 0, "ideal")
    bench.run_bench(jobs, out, workers=1, experiment=experiment)


def test_resume_of_a_finished_bench_runs_nothing(tmp_path: Path) -> None:
    _small_bench(tmp_path)
    before = (tmp_path / "results.csv").read_bytes()
    summary = bench.resume(tmp_path)
    assert (tmp_path / "results.csv").read_bytes() == before
    assert summary[0]["runs"] == 2


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["--runs", "3"], "drop --runs"),
        (["--out", "x"], "drop --out"),
    ],
)
def test_resume_takes_the_experiment_from_the_directory(
    tmp_path: Path, args: list[str], fragment: str
) -> None:
    done = cli("bench", "--resume", str(tmp_path), *args)
    assert done.returncode == 2 and fragment in done.stderr


def test_resume_refuses_what_it_cannot_trust(tmp_path: Path) -> None:
    missing = cli("bench", "--resume", str(tmp_path))
    assert missing.returncode == 2 and "bench.json: not found" in missing.stderr

    scenario = tmp_path / "door.toml"
    scenario.write_text(resolve_scenario_path("doorway").read_text())
    out = tmp_path / "out"
    jobs = bench.plan([str(scenario)], ["pf"], [10], 2, 0, "ideal")
    experiment: dict[str, Any] = bench.experiment_of([str(scenario)], ["pf"], [10], 2, 0, "ideal")
    bench.run_bench(jobs[:1], out, workers=1, experiment=experiment)
    scenario.write_text(scenario.read_text() + "\n# edited\n")
    changed = cli("bench", "--resume", str(out))
    assert changed.returncode == 2
    assert "changed since the bench started" in changed.stderr

    (out / "results.csv").write_text("not,a,results,file\n")
    scenario.write_text(scenario.read_text().removesuffix("\n# edited\n"))
    header = cli("bench", "--resume", str(out))
    assert header.returncode == 2 and "header" in header.stderr


# ----------------------------------------------------------------------------- interrupt


def test_a_signal_inside_a_physics_callback_still_stops_the_episode(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A Ctrl-C that lands while pymunk runs a collision callback (Python inside cffi)
    used to be printed and swallowed by cffi, and the bench went on. The handler now
    only records it; the runner raises at the next step."""
    from pathfollow.base import interrupt
    from pathfollow.sim.contacts import ContactLog

    original = ContactLog._on_contact
    sent = []

    def contact_then_sigint(self: ContactLog, *args: Any) -> None:
        if not sent:
            sent.append(True)
            os.kill(os.getpid(), signal.SIGINT)  # delivered while inside the callback
        original(self, *args)

    monkeypatch.setattr(ContactLog, "_on_contact", contact_then_sigint)
    saved = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    interrupt.install()
    try:
        with pytest.raises(KeyboardInterrupt):
            run_episode(load_scenario("u_trap"), "direct", 0)  # pushes into the trap's wall
    finally:
        signal.signal(signal.SIGINT, saved[0])
        signal.signal(signal.SIGTERM, saved[1])
    assert sent
    interrupt.check()  # the request was used up: no second interrupt
