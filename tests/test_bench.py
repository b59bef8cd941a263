"""The benchmark: files and fields, paired seeds, serial = parallel = Dask, summaries."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any

import pytest

from pathfollow.cli.main import main
from pathfollow.episode.metrics import EpisodeResult
from pathfollow.episode.runner import Episode
from pathfollow.experiments import bench

from helpers import scenario_from

SMALL = dict(
    scenarios=["moving", "complex"],
    controllers=["pf", "dpc", "astar"],
    boids=[70],
    runs=2,
    seed=0,
    latency="ideal",
)
SUMMARY_FIELDS = {
    "scenario",
    "controller",
    "boids",
    "runs",
    "reached_rate",
    "time_mean",
    "time_ci95",
    "time_lb_ratio_mean",
    "path_length_mean",
    "decision_ms_median",
    "max_penetration",
}


def deterministic(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    return [{k: v for k, v in r.items() if k not in bench.TIMING_FIELDS} for r in rows]


def read_csv(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def serial_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list[dict[str, Any]]]:
    out = tmp_path_factory.mktemp("serial")
    jobs = bench.plan(**SMALL)
    summary = bench.run_bench(jobs, out, workers=1)
    return out, summary


def test_every_file_with_the_documented_columns(serial_run: tuple[Path, Any]) -> None:
    out, summary = serial_run
    assert len(summary) == 2 * 3
    rows = read_csv(out / "results.csv")
    assert len(rows) == 2 * 3 * 2  # scenarios x controllers x runs
    assert set(EpisodeResult.__dataclass_fields__) | {"lower_bound", "latency"} <= set(rows[0])
    moving = [r for r in rows if r["scenario"] == "moving"]
    assert all(float(r["lower_bound"]) > 0 for r in moving)  # the player stands there
    groups = json.loads((out / "summary.json").read_text())
    assert len(groups) == 2 * 3 and all(set(g) >= SUMMARY_FIELDS for g in groups)
    md = (out / "summary.md").read_text()
    assert "Tables 2 and 3" in md and "9.91" in md and "| moving |" in md
    assert (out / "plot.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_paired_differences_and_failure_counting_times(serial_run: tuple[Path, Any]) -> None:
    """paired.json pairs pf with each other controller on the same (varied) worlds;
    summary.json carries Wilson intervals, medians and failure-counting means."""
    out, _ = serial_run
    rows = read_csv(out / "results.csv")
    pairs = json.loads((out / "paired.json").read_text())
    assert {(p["scenario"], p["against"]) for p in pairs} == {
        (s, c) for s in ("moving", "complex") for c in ("dpc", "astar")
    }
    for p in pairs:

        def times(controller: str, scenario: str = p["scenario"]) -> dict[int, float]:
            return {
                int(r["seed"]): float(
                    r["time_to_target"] if r["reached"] == "True" else r["sim_time"]
                )
                for r in rows
                if r["scenario"] == scenario and r["controller"] == controller
            }

        pf, other = times("pf"), times(p["against"])
        diffs = [pf[s] - other[s] for s in sorted(pf)]
        assert p["n"] == 2 and p["diff_mean"] == pytest.approx(sum(diffs) / 2)
        assert p["diff_ci95"] > 0.0  # moving and complex vary with the seed: two worlds
    md = (out / "summary.md").read_text()
    assert "paired worlds" in md and "pf - astar" in md
    for g in json.loads((out / "summary.json").read_text()):
        low, high = g["reached_ci95"]
        assert 0.0 <= low <= g["reached_rate"] <= high <= 1.0
        assert g["time_counting_failures_mean"] >= (g["time_mean"] or 0.0) - 1e-9


def test_wilson_and_paired_intervals() -> None:
    from pathfollow.experiments.bench.stats import paired_difference, wilson

    assert wilson(0, 10) == pytest.approx((0.0, 0.2775), abs=1e-4)
    assert wilson(10, 10) == pytest.approx((0.7225, 1.0), abs=1e-4)
    assert wilson(5, 10) == pytest.approx((0.2366, 0.7634), abs=1e-4)
    mean, half = paired_difference([3.0, 4.0, 5.0], [2.0, 2.0, 2.0])
    assert mean == pytest.approx(2.0) and half == pytest.approx(4.303 * 1.0 / 3**0.5)


def test_an_unreached_run_counts_as_the_time_limit() -> None:
    from pathfollow.experiments.bench.report import summarize

    base = {"scenario": "s", "controller": "c", "boids": 0, "latency": "ideal",
            "path_length": 1.0, "decision_ms_median": 0.0, "max_penetration": 0.0,
            "lower_bound": None}  # fmt: skip
    rows = [
        {**base, "reached": True, "time_to_target": 10.0, "sim_time": 10.0},
        {**base, "reached": True, "time_to_target": 20.0, "sim_time": 20.0},
        {**base, "reached": False, "time_to_target": None, "sim_time": 60.0},
    ]
    (group,) = summarize(rows)
    assert group["time_mean"] == 15.0  # reached runs only: flattering
    assert group["time_counting_failures_mean"] == 30.0 and group["time_median"] == 20.0


def test_summary_agrees_with_results_csv(serial_run: tuple[Path, Any]) -> None:
    out, _ = serial_run
    rows = read_csv(out / "results.csv")
    for group in json.loads((out / "summary.json").read_text()):
        mine = [
            r
            for r in rows
            if (r["scenario"], r["controller"], int(r["boids"]))
            == (group["scenario"], group["controller"], group["boids"])
        ]
        assert len(mine) == group["runs"]
        reached = [float(r["time_to_target"]) for r in mine if r["reached"] == "True"]
        assert group["reached_rate"] == len(reached) / len(mine)
        assert group["time_mean"] == pytest.approx(sum(reached) / len(reached))
        assert group["max_penetration"] == pytest.approx(
            max(float(r["max_penetration"]) for r in mine)
        )


def test_paired_seeds_give_every_controller_the_same_world() -> None:
    from pathfollow.model.scenario import load_scenario

    scenario = load_scenario("moving")
    starts = [Episode.start(scenario, name, 7) for name in ("pf", "dpc", "astar")]
    flocks = [ep.flock.positions().tolist() for ep in starts]
    assert flocks[0] == flocks[1] == flocks[2]
    for _ in range(30):
        for ep in starts:
            ep.step(commands=[(0.0, 0.0)])
    assert starts[0].flock.positions().tolist() == starts[2].flock.positions().tolist()
    assert starts[0].world.obstacle_positions() == starts[1].world.obstacle_positions()


def test_serial_equals_parallel(serial_run: tuple[Path, Any], tmp_path: Path) -> None:
    out, _ = serial_run
    bench.run_bench(bench.plan(**SMALL), tmp_path, workers=2)
    serial = bench.read_results(out / "results.csv")
    parallel = bench.read_results(tmp_path / "results.csv")  # in the order episodes finished
    assert deterministic(serial) == deterministic(sorted(parallel, key=plan_order(SMALL)))
    assert untimed(tmp_path / "summary.json") == untimed(out / "summary.json")


def untimed(summary_json: Path) -> list[dict[str, Any]]:
    groups: list[dict[str, Any]] = json.loads(summary_json.read_text())
    return [{k: v for k, v in g.items() if k != "decision_ms_median"} for g in groups]


def plan_order(experiment: dict[str, Any]) -> Any:
    index = {bench.job_key(job): i for i, job in enumerate(bench.plan(**experiment))}
    return lambda row: index[bench.row_key(row)]


def test_dask_equals_local(serial_run: tuple[Path, Any], tmp_path: Path) -> None:
    distributed = pytest.importorskip("distributed")
    out, _ = serial_run
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None
    ) as cluster:
        bench.run_bench(
            bench.plan(**SMALL),
            tmp_path,
            workers=2,
            executor_kind="dask",
            scheduler=cluster.scheduler_address,
        )
    dask_rows = bench.read_results(tmp_path / "results.csv")
    assert deterministic(bench.read_results(out / "results.csv")) == deterministic(
        sorted(dask_rows, key=plan_order(SMALL))
    )
    assert untimed(tmp_path / "summary.json") == untimed(out / "summary.json")


def test_cli_json_and_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = main(
        [
            "bench",
            "--scenarios",
            "moving",
            "--controllers",
            "pf",
            "--boids",
            "5",
            "--runs",
            "1",
            "--jobs",
            "1",
            "--out",
            str(tmp_path),
            "--json",
        ]
    )
    assert code == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary[0]["controller"] == "pf" and summary[0]["runs"] == 1
    assert main(["bench", "--controllers", "nope", "--out", str(tmp_path)]) == 2
    assert "valid:" in capsys.readouterr().err


class SlowPlanner:
    """Stands still while it plans its first move (a real 0.1 s of wall time), then
    seeks the player at full speed; later decisions are instant."""

    name = "slow-planner"

    def reset(self, scenario: Any, follower: int, rng: Any) -> None:
        self.speed = scenario.followers[follower].max_speed
        self.planned = False

    def act(self, obs: Any) -> tuple[float, float]:
        import time

        from pathfollow.agents.controllers.base import agent_points, seek

        if not self.planned:
            time.sleep(0.1)  # s: six steps of 1/60 s
            self.planned = True
            return (0.0, 0.0)
        f, p = agent_points(obs)
        return seek(f, p, self.speed)

    def debug(self) -> dict[str, Any]:
        return {}


def test_charged_latency_costs_time() -> None:
    """Charged, the 0.1 s of planning is simulated time the follower spends standing:
    at least five more steps than ideal, where thinking is free."""
    from pathfollow.episode.runner import run_episode

    scenario = scenario_from(flock={"count": 0})  # open field: a straight seek
    ideal, _ = run_episode(scenario, SlowPlanner(), 0, latency="ideal")
    charged, _ = run_episode(scenario, SlowPlanner(), 0, latency="charged")
    assert ideal.reached and charged.reached
    assert charged.steps >= ideal.steps + 5, (ideal.steps, charged.steps)
    with pytest.raises(ValueError, match="latency"):
        run_episode(scenario, "dpc", 0, latency="sometimes")


def test_speed_rows(tmp_path: Path) -> None:
    report = bench.speed([5], tmp_path, startup=False)
    (row,) = report["steps"]
    assert row["boids"] == 5 and row["steps_per_second"] > 0 and row["overhead_ratio"] > 1
    assert math.isfinite(row["realtime_factor"])
    written = json.loads((tmp_path / "speed.json").read_text())
    assert written["steps"][0]["boids"] == 5 and written["targets"] == []  # 5 boids: none
    assert "### Step cost" in (tmp_path / "speed.md").read_text()


def test_speed_targets_are_judged_from_the_figures() -> None:
    """Each target is met or not by its own figure and bound, both ways."""
    from pathfollow.experiments.bench.throughput import speed_targets

    def step(boids: int, overhead: float, realtime: float) -> dict[str, float]:
        return {"boids": boids, "overhead_ratio": overhead, "realtime_factor": realtime}

    startup = [
        {"command": "pathfollow list", "baseline": "python -c pass", "ratio": 3.2, "target": 3.0},
        {"command": "floor", "baseline": "import numba", "ratio": 2.0, "target": None},
    ]
    startup[0]["met"] = False
    astar = {"problems": 962, "exact": 961, "ratio": 1.2}
    report = {
        "steps": [step(90, 9.5, 400.0), step(1000, 30.0, 149.0), step(5000, 90.0, 41.0)],
        "startup": startup,
        "grid_astar": astar,
    }
    met = {t["target"].split(":")[0].split(" over")[0]: t["met"] for t in speed_targets(report)}
    assert met == {
        "90 boids, pf, moving.toml": True,
        "1000 boids, pf, moving.toml": False,
        "5000 boids, pf, moving.toml": True,
        "`pathfollow list`": False,
        "grid A* on 962 MovingAI problems": False,  # fast, but one length is wrong
    }
    report["steps"] = [step(90, 10.5, 400.0)]
    astar["exact"] = 962
    (overhead, _, grid) = speed_targets(report)
    assert overhead["met"] is False and grid["met"] is True


def test_t_interval() -> None:
    assert bench.ci95([1.0, 2.0, 3.0]) == pytest.approx(4.303 / math.sqrt(3))  # t(2), sd 1
    assert math.isnan(bench.ci95([1.0]))


def test_a_whole_scen_file_is_benchmarked(tmp_path: Path) -> None:
    (tmp_path / "t.map").write_text(
        "type octile\nheight 3\nwidth 8\nmap\n....@...\n..@.@...\n..@.....\n"
    )
    scen = tmp_path / "t.scen"
    scen.write_text(
        "version 1\n0\tmaps/t.map\t8\t3\t0\t2\t7\t0\t9.41421356\n"
        "0\tmaps/t.map\t8\t3\t7\t2\t0\t0\t7.41421356\n"
    )
    jobs = bench.plan([str(scen)], ["astar"], [5], 1, 0, "ideal")
    assert len(jobs) == 2
    summary = bench.run_bench(jobs, tmp_path / "out", workers=1)
    assert {g["scenario"] for g in summary} == {"t-0", "t-1"}
    assert all(g["reached_rate"] == 1.0 for g in summary)


def episode(spec: str, controller: str, seed: int, reached: bool, **metrics: Any) -> dict[str, Any]:
    """A results row with what the bins read: a 10 s run over a 5 s bound when reached."""
    return {"scenario": spec.replace("gen:", "").replace(":", "-d"), "scenario_file": spec,
            "controller": controller, "seed": seed, "reached": reached,
            "time_to_target": 10.0 if reached else None, "lower_bound": 5.0,
            "sim_time": 60.0, **metrics}  # fmt: skip


def cell(bins: list[dict[str, Any]], metric: str, label: str, controller: str) -> dict[str, Any]:
    (entry,) = [
        b for b in bins if (b["metric"], b["bin"], b["controller"]) == (metric, label, controller)
    ]
    return entry


def test_outcome_by_tortuosity_tercile_over_distinct_worlds() -> None:
    """`weak` fails only the three most tortuous of nine worlds: its high bin is worse
    than its low one. Three extra controllers run only the three least tortuous worlds,
    so counting episodes would put a cut among them; counting worlds gives 3 / 3 / 3."""
    from pathfollow.experiments.bench.bins import difficulty_bins

    rows = []
    for seed in range(9):
        tortuosity = {"difficulty_tortuosity": 1.0 + 0.1 * seed}
        rows.append(episode("a.toml", "good", seed, True, **tortuosity))
        rows.append(episode("a.toml", "weak", seed, seed < 6, **tortuosity))
        if seed < 3:
            rows += [episode("a.toml", f"extra{k}", seed, True, **tortuosity) for k in range(3)]
    bins = difficulty_bins(rows)
    tort = [b for b in bins if b["metric"] == "difficulty_tortuosity"]
    assert [b["bin"] for b in tort if b["controller"] == "weak"] == ["low", "mid", "high"]
    assert all(b["worlds"] == 3 for b in tort)
    low, high = (cell(bins, "difficulty_tortuosity", x, "weak") for x in ("low", "high"))
    assert (low["low"], low["high"]) == pytest.approx((1.0, 1.2))
    assert (high["low"], high["high"]) == pytest.approx((1.6, 1.8))
    assert high["reached_rate"] == 0.0 < low["reached_rate"] == 1.0
    assert high["time_lb_ratio_mean"] is None and low["time_lb_ratio_mean"] == 2.0
    assert cell(bins, "difficulty_tortuosity", "high", "good")["reached_rate"] == 1.0
    assert cell(bins, "difficulty_tortuosity", "low", "extra0")["n"] == 3
    assert cell(bins, "difficulty_tortuosity", "high", "extra0")["reached_rate"] is None
    assert not any(b["metric"] == "generator_difficulty" for b in bins)  # no gen: spec
    assert not any(b["metric"] == "difficulty_clearance" for b in bins)  # no value at all


def test_ties_share_a_bin_and_few_values_give_few_bins() -> None:
    from pathfollow.experiments.bench.bins import tercile_bins

    def split(values: list[float]) -> list[tuple[str, list[float]]]:
        worlds = {("s", i): v for i, v in enumerate(values)}
        return [(label, sorted(worlds[w] for w in ws)) for label, ws in tercile_bins(worlds)]

    assert split([1, 1, 1, 1, 2, 3]) == [("low", [1] * 4), ("mid", [2]), ("high", [3])]
    # Cuts nearest 7/3 and 14/3 worlds below them: after 1 (1 below), after 3 (5 below).
    assert split([3, 1, 2, 2, 2, 5, 4]) == [
        ("low", [1]),
        ("mid", [2, 2, 2, 3]),
        ("high", [4, 5]),
    ]
    assert split([2, 1, 2]) == [("low", [1]), ("high", [2, 2])]
    assert split([7, 7]) == [("all", [7, 7])]
    assert split([]) == []


def test_generated_specs_are_binned_by_their_difficulty_knob() -> None:
    """gen:FAMILY:D worlds get `generator_difficulty` bins, families pooled; a fixed
    file has none; a missing, None or empty metric leaves the world out of that metric."""
    from pathfollow.experiments.bench.bins import bins_markdown, difficulty_bins

    rows = []
    for seed in range(2):
        for d in (1, 3):
            for family in ("maze", "clutter"):
                spec = f"gen:{family}:{d}"
                rows.append(episode(spec, "pf", seed, True, difficulty_tortuosity=float(d)))
                rows.append(episode(spec, "direct", seed, d == 1, difficulty_tortuosity=float(d)))
    rows.append(episode("fixed.toml", "pf", 0, True, difficulty_tortuosity=None))
    rows.append(episode("fixed.toml", "direct", 0, True, difficulty_tortuosity=""))
    rows.append(episode("other.toml", "pf", 0, True))
    bins = difficulty_bins(rows)
    knob = [b for b in bins if b["metric"] == "generator_difficulty"]
    assert [(b["bin"], b["controller"]) for b in knob] == [
        ("1", "pf"), ("1", "direct"), ("3", "pf"), ("3", "direct")
    ]  # fmt: skip
    assert all(b["worlds"] == 4 and b["n"] == 4 for b in knob)  # 2 families x 2 seeds
    assert cell(bins, "generator_difficulty", "3", "direct")["reached_rate"] == 0.0
    assert cell(bins, "generator_difficulty", "1", "direct")["reached_rate"] == 1.0
    tort = {b["bin"]: b["worlds"] for b in bins if b["metric"] == "difficulty_tortuosity"}
    assert tort == {"low": 4, "high": 4}  # two distinct values; the fixed files left out
    md = "\n".join(bins_markdown(bins))
    assert "## Outcome by difficulty bin" in md and "### generator_difficulty" in md
    assert "| 3 | 3 | 4 | 100% / 2.00 | 0% / - |" in md


def test_difficulty_bins_json_after_a_resume_round_trip(
    serial_run: tuple[Path, Any], tmp_path: Path
) -> None:
    """difficulty_bins.json equals the bins of results.csv read back (the resume path),
    every field is documented, and plot.png grows a second row of panels."""
    from pathfollow.experiments.bench.bins import difficulty_bins

    out, summary = serial_run
    written = json.loads((out / "difficulty_bins.json").read_text())
    rows = bench.read_results(out / "results.csv")
    assert written == difficulty_bins(rows)
    assert {b["metric"] for b in written} >= {"difficulty_tortuosity"}
    assert {b["controller"] for b in written} == {"pf", "dpc", "astar"}
    cli = (Path(__file__).resolve().parent.parent / "docs" / "cli.md").read_text()
    assert all(f"`{field}`" in cli for field in written[0]), written[0]
    assert "difficulty_bins.json" in cli and "Outcome by difficulty bin" in cli
    assert "## Outcome by difficulty bin" in (out / "summary.md").read_text()

    def height(png: Path) -> int:
        return int.from_bytes(png.read_bytes()[20:24], "big")  # the IHDR chunk

    bench.plot(summary, tmp_path / "bars.png")
    bench.plot(summary, tmp_path / "both.png", written)
    assert height(tmp_path / "both.png") > 1.5 * height(tmp_path / "bars.png")
