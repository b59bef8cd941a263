"""`[[crowds]]` (format v1.7): many followers alike, started on free ground in a region,
deterministic from the file's seed, refused when they do not fit; each member a
follower like any other."""

from __future__ import annotations

import copy
import math
from typing import Any

import pytest

from pathfollow.cli.main import main
from pathfollow.episode.runner import run_episode
from pathfollow.model.scenario import ScenarioError, parse_scenario

RAW: dict[str, Any] = {
    "scenario": {"name": "crowd", "size": [30.0, 30.0], "time_limit": 12.0, "mode": "follow"},
    "player": {"position": [25.0, 25.0]},
    "crowds": [
        {"count": 12, "region": {"center": [7.0, 7.0], "size": [6.0, 5.0], "angle": 20.0}},
        {"count": 6, "region": {"center": [7.0, 20.0], "radius": 2.5}, "radius": 0.4},
    ],
    "walls": [{"box": {"center": [7.0, 7.0], "size": [1.0, 1.0]}}],
}


def raw(**changes: Any) -> dict[str, Any]:
    out = copy.deepcopy(RAW)
    out.update(changes)
    return out


def test_a_crowd_starts_on_free_ground_in_its_region_the_same_way_every_time() -> None:
    scenario = parse_scenario(raw(), "crowd.toml")
    assert len(scenario.followers) == 18 and len(scenario.crowds) == 2
    first, second = scenario.followers[:12], scenario.followers[12:]
    assert all(f.radius == 0.5 for f in first) and all(f.radius == 0.4 for f in second)
    for f in second:  # in its disc
        assert math.dist(f.position, (7.0, 20.0)) <= 2.5 + 1e-9
    members = scenario.followers
    for i, a in enumerate(members):  # clear of each other and of the wall at (7, 7)
        assert max(abs(a.position[0] - 7.0), abs(a.position[1] - 7.0)) >= 0.5 + a.radius - 1e-9 or (
            math.dist(a.position, (7.0, 7.0)) >= a.radius
        )
        for b in members[:i]:
            assert math.dist(a.position, b.position) >= a.radius + b.radius
    again = parse_scenario(raw(), "crowd.toml")
    assert [f.position for f in again.followers] == [f.position for f in members]
    reseeded = raw()
    reseeded["scenario"]["seed"] = 5
    other = parse_scenario(reseeded, "crowd.toml")
    assert [f.position for f in other.followers] != [f.position for f in members]


def test_crowds_mix_with_followers_and_come_after_them() -> None:
    mixed = raw(followers=[{"position": [20.0, 5.0]}])
    scenario = parse_scenario(mixed, "crowd.toml")
    assert len(scenario.followers) == 19 and scenario.followers[0].position == (20.0, 5.0)


@pytest.mark.parametrize(
    ("change", "key", "fragment"),
    [
        (lambda r: r["crowds"][0].update(count=400), "crowds[0].count", "do not fit"),
        (lambda r: r["crowds"][0]["region"].update(radius=2.0), "crowds[0].region", "exactly one"),
        (lambda r: r["crowds"][1]["region"].pop("radius"), "crowds[1].region", "exactly one"),
        (lambda r: r["crowds"][0].update(count=0), "crowds[0].count", "in [1, 10000]"),
        (lambda r: r["crowds"][0].pop("region"), "crowds[0].region", "required"),
        (lambda r: r["crowds"][0].update(controler="pf"), "crowds[0].controler", "unknown"),
    ],
)
def test_bad_crowds_are_refused(change: Any, key: str, fragment: str) -> None:
    bad = raw()
    change(bad)
    with pytest.raises(ScenarioError) as info:
        parse_scenario(bad, "crowd.toml")
    problems = {p.key: p.reason for p in info.value.problems}
    assert key in problems and fragment in problems[key], problems


def test_a_crowd_follows_and_every_member_is_measured_and_audited() -> None:
    scenario = parse_scenario(raw(), "crowd.toml")
    result, _ = run_episode(scenario, "pf", 0)
    assert len(result.followers) == 18
    assert not result.tunnelled and result.max_follower_overlap <= 0.05
    assert result.max_penetration <= 0.1
    near = sum(f["final_distance"] <= 6.0 for f in result.followers)
    assert near >= 15, [round(f["final_distance"], 2) for f in result.followers]


def test_check_reads_a_crowd_file(tmp_path: Any, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "crowd.toml"
    path.write_text(
        """
[scenario]
name = "crowd"
size = [30.0, 30.0]
mode = "follow"
[player]
position = [25.0, 25.0]
[[crowds]]
count = 30
region = { center = [8.0, 8.0], radius = 4.0 }
follow_distance = 3.0
"""
    )
    assert main(["check", str(path)]) == 0
    assert capsys.readouterr().out.strip().endswith("ok")


def test_bench_crowd_times_each_size_and_judges_the_targets(
    capsys: pytest.CaptureFixture[str], tmp_path: Any
) -> None:
    args = ["bench", "crowd", "--sizes", "4", "16", "--controllers", "direct", "flowfield"]
    assert main([*args, "--steps", "6", "--out", str(tmp_path)]) == 0
    lines = capsys.readouterr().out.splitlines()
    rows = [line.split("|")[1:-1] for line in lines if line.startswith("| ") and "x |" in line]
    assert [(int(r[0]), r[1].strip()) for r in rows] == [
        (4, "direct"),
        (16, "direct"),
        (4, "flowfield"),
        (16, "flowfield"),
    ]
    for r in rows:  # the ratio is the step over the space.step inside it, as printed
        step, bare, ratio = float(r[2]), float(r[4]), float(r[5].strip().rstrip("x"))
        assert step > bare > 0 and ratio == pytest.approx(step / bare, rel=0.1)
    assert any(line.startswith("scaling exponent, flowfield:") for line in lines)
    assert "target 1000 pf, a whole step at most 3x the bare space.step: not measured" in lines
    boid = [line for line in lines if line.startswith("target one follower with 90 boids")]
    assert len(boid) == 1 and ("met (" in boid[0] or "not met (" in boid[0])
    assert (tmp_path / "crowd.md").read_text().splitlines()[2:] == [
        line for line in lines if line.startswith("| ") and "x |" in line
    ]
    assert (tmp_path / "crowd.png").read_bytes()[:4] == b"\x89PNG"
    assert main(["bench", "crowd", "--controllers", "nosuch"]) == 2


def test_a_crowd_trace_is_written_as_a_numpy_archive_with_the_csv_values(
    tmp_path: Any, capsys: pytest.CaptureFixture[str]
) -> None:
    import csv

    import numpy as np

    path = tmp_path / "crowd.toml"
    path.write_text(
        '[scenario]\nname = "c"\nsize = [20.0, 20.0]\ntime_limit = 1.0\nmode = "follow"\n'
        "[player]\nposition = [17.0, 10.0]\n"
        "[[crowds]]\ncount = 20\nregion = { center = [5.0, 10.0], radius = 3.5 }\n"
    )
    npz, text = tmp_path / "t.npz", tmp_path / "t.csv"
    assert main(["run", str(path), "--trace", str(npz)]) == 0
    assert main(["run", str(path), "--trace", str(text)]) == 0
    archive = np.load(npz)
    with text.open() as fh:
        rows = list(csv.reader(fh))
    assert archive["columns"].tolist() == rows[0]
    assert archive["trace"].tolist() == [[float(v) for v in row] for row in rows[1:]]
    assert npz.stat().st_size < text.stat().st_size


def test_a_squad_label_writes_a_run_of_alike_controllers_once() -> None:
    from pathfollow.model.controller_names import squad_label

    assert squad_label(["pf", "pf"]) == "pf"
    assert squad_label(["pf", "astar", "dpc"]) == "pf+astar+dpc"
    assert squad_label(["astar"] + ["flowfield"] * 60 + ["pf", "pf"]) == "astar+flowfield*60+pf*2"
