"""The pytest plugin and pathfollow.testing.checks, tested with pytest's pytester."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

from pathfollow.episode.runner import run_episode
from pathfollow.model.scenario import ScenarioError, load_scenario, parse_scenario
from pathfollow.testing import checks as testing

OPEN = """
[scenario]
name = "open"
size = [12.0, 12.0]
time_limit = 10.0

[player]
position = [10.0, 10.0]

[follower]
position = [2.0, 2.0]
controller = "direct"

[flock]
count = 5
"""
# The follower comes within reach after 2.47 s (measured; it accelerates from rest).
PASSING = OPEN + '[expect]\ncontrollers = ["direct", "pf"]\nseeds = [0, 1]\nmax_time = 3.0\n'
LATE = OPEN + '[expect]\ncontrollers = ["direct"]\nmax_time = 1.0\n'
# A box sweeping at 8 units/s crushes the follower through a 0.1-thick wall.
CRUSHER = """
[scenario]
name = "crusher"
size = [20.0, 10.0]
time_limit = 4.0

[player]
position = [18.0, 5.0]

[follower]
position = [9.0, 5.0]
radius = 0.3
max_speed = 0.5
controller = "direct"

[[walls]]
polyline = [[10.0, 1.0], [10.0, 9.0]]
thickness = 0.1

[[obstacles]]
box = { size = [1.0, 6.0] }
path = [[3.0, 5.0], [16.0, 5.0]]
speed = 8.0

[expect]
controllers = ["direct"]
"""
INVALID = OPEN.replace('name = "open"', 'nmae = "open"')


@pytest.fixture(scope="module", autouse=True)
def _import_everything_first(tmp_path_factory: pytest.TempPathFactory) -> None:
    """In-process pytester runs drop the modules they import when they end; numba cannot
    be imported twice in one process. Running the whole path once here (episode, check,
    pictures) imports every module before the first inner run, so they stay."""
    scenario = parse_scenario(tomllib.loads(LATE), "late.toml")
    for controller in ("direct", "pf"):
        checked = testing.run_checked(scenario, controller, 0)
    testing.write_artifacts(checked, tmp_path_factory.mktemp("warm"))


def _levels(pytester: pytest.Pytester, **files: str) -> Path:
    levels = pytester.mkdir("levels")
    for name, text in files.items():
        (levels / f"{name}.toml").write_text(text)
    return levels


def test_a_passing_scenario_passes(pytester: pytest.Pytester) -> None:
    levels = _levels(pytester, open=PASSING)
    result = pytester.runpytest("--pathfollow", str(levels), "-v")
    result.assert_outcomes(passed=4)
    result.stdout.fnmatch_lines(["*open.toml::direct::seed0 PASSED*", "*open.toml::pf::seed1*"])


def test_late_arrival_fails_with_the_measured_time_and_artifacts(
    pytester: pytest.Pytester,
) -> None:
    levels = _levels(pytester, late=LATE)
    artifacts = pytester.path / "pics"
    result = pytester.runpytest("--pathfollow", str(levels), "--pathfollow-artifacts", "pics")
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(
        [
            "*late.toml::direct::seed0: reached after 2.4? s, expected <= 1 s*",
            f"worst moment: {artifacts}/late-direct-seed0-worst.png",
            f"episode: {artifacts}/late-direct-seed0.gif",
            f"replay: {artifacts}/late-direct-seed0.html",
        ]
    )
    assert (artifacts / "late-direct-seed0-worst.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (artifacts / "late-direct-seed0.gif").read_bytes()[:6] == b"GIF89a"
    page = (artifacts / "late-direct-seed0.html").read_text(encoding="utf-8")
    assert "const DATA = {" in page and '"controller":"direct"' in page


def test_tunnelling_fails_with_depth_time_and_wall(pytester: pytest.Pytester) -> None:
    levels = _levels(pytester, crusher=CRUSHER)
    result = pytester.runpytest("--pathfollow", str(levels))
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(
        [
            "*crusher.toml::direct::seed0: penetration 0.3?? units at t=0.?? s into walls[[]0],"
            " expected <= 0.1; tunnelled in 1 step(s), first at t=0.?? s*"
        ]
    )
    assert (pytester.path / ".pathfollow-failures" / "crusher-direct-seed0-worst.png").exists()


def test_an_invalid_file_is_one_failing_item(pytester: pytest.Pytester) -> None:
    levels = _levels(pytester, bad=INVALID, open=PASSING)
    result = pytester.runpytest("--pathfollow", str(levels), "-p", "no:cacheprovider")
    result.assert_outcomes(passed=4, failed=1)
    result.stdout.fnmatch_lines(
        ["*invalid scenario file:*", "*bad.toml: scenario.nmae: unknown key*"]
    )
    assert "Traceback" not in result.stdout.str()


def test_k_selects_by_controller(pytester: pytest.Pytester) -> None:
    levels = _levels(pytester, open=PASSING)
    result = pytester.runpytest("--pathfollow", str(levels), "-k", "direct", "-v")
    result.assert_outcomes(passed=2, deselected=2)
    assert "::pf::" not in result.stdout.str().replace("deselected", "")


def test_ini_option_and_last_failed(pytester: pytest.Pytester) -> None:
    _levels(pytester, open=PASSING, late=LATE)
    pytester.makepyprojecttoml('[tool.pytest.ini_options]\npathfollow_scenarios = ["levels"]\n')
    pytester.runpytest().assert_outcomes(passed=4, failed=1)
    again = pytester.runpytest("--lf", "-v")
    again.assert_outcomes(failed=1, deselected=4)


def test_xdist_gives_the_same_outcomes(pytester: pytest.Pytester) -> None:
    pytest.importorskip("xdist")
    levels = _levels(pytester, open=PASSING, late=LATE, crusher=CRUSHER)
    serial = pytester.runpytest_subprocess("--pathfollow", str(levels), "-rA")
    parallel = pytester.runpytest_subprocess("--pathfollow", str(levels), "-n", "2", "-rA")
    serial.assert_outcomes(passed=4, failed=2)
    parallel.assert_outcomes(passed=4, failed=2)

    def outcomes(result: pytest.RunResult) -> set[str]:
        return {
            " ".join(line.split()[:2])
            for line in result.stdout.lines
            if line.startswith(("PASSED ", "FAILED "))
        }

    assert outcomes(serial) == outcomes(parallel)
    assert len(outcomes(serial)) == 6


def test_x_stops_at_the_first_failure(pytester: pytest.Pytester) -> None:
    levels = _levels(pytester, a_late=LATE, b_open=PASSING)
    result = pytester.runpytest("--pathfollow", str(levels), "-x")
    result.assert_outcomes(failed=1)


# ----------------------------------------------------------------------------- API


def test_run_and_check_returns_the_result_or_raises(tmp_path: Path) -> None:
    path = tmp_path / "open.toml"
    path.write_text(OPEN)
    result = testing.run_and_check(path, controller="direct", max_time=3.0)
    assert result.reached and result.time_to_target is not None
    with pytest.raises(AssertionError, match=r"open.toml::direct::seed0: reached after 2\.4"):
        testing.run_and_check(path, controller="direct", max_time=1.0)
    with pytest.raises(AssertionError, match="expected not to reach"):
        testing.run_and_check(path, reached=False)
    with pytest.raises(TypeError, match="unknown expectation"):
        testing.run_and_check(path, max_tim=1.0)


def test_trace_audit_agrees_with_the_physics_and_catches_tunnelling(tmp_path: Path) -> None:
    crusher = parse_scenario(tomllib.loads(CRUSHER), "crusher.toml")
    result, recorder = run_episode(crusher, "direct", 0, record_trace=True)
    audit = testing.audit_trace(crusher, recorder)
    assert audit.rows == result.steps + 1
    assert audit.tunnel_steps >= 1
    # The trace holds step ends; the world also measures inside substeps, so it sees more.
    assert 0.1 < audit.max_penetration <= result.max_penetration + 1e-9
    assert audit.penetration_into == "walls[0]"

    trace = tmp_path / "trace.csv"
    moving = load_scenario("moving")
    result, recorder = run_episode(moving, "pf", 0, record_trace=True)
    trace.write_text(recorder.trace_csv())
    clean = testing.audit_trace(moving, trace, seed=0)  # moving varies: the seed's world
    assert clean.tunnel_steps == 0 and clean.max_penetration <= 0.1
    # A trace written with follower 0's old unnumbered names reads the same.
    header, rest = recorder.trace_csv().split("\n", 1)
    assert header.split(",")[3:5] == ["follower0_x", "follower0_y"]
    legacy = tmp_path / "legacy.csv"
    legacy.write_text(
        header.replace("0_", "_").replace("penetration0", "penetration") + "\n" + rest
    )
    assert testing.audit_trace(moving, legacy, seed=0) == clean


@pytest.mark.parametrize(
    ("table", "fragment"),
    [
        ('controllers = ["nope"]', "expect.controllers[0]: unknown controller 'nope'"),
        ('controllers = ["pf", "pf"]', "expect.controllers: expected distinct"),
        ("seeds = [-1]", "expect.seeds: expected distinct integers >= 0"),
        ("seeds = []", "expect.seeds"),
        ("max_time = 0", "expect.max_time: expected a number > 0"),
        ("reached = false\nmax_time = 5.0", "a time to reach needs reached = true"),
        ("max_penetration = nan", "expect.max_penetration: expected a finite number"),
        ('no_tunnelling = "yes"', "expect.no_tunnelling: expected true or false"),
        ("maxtime = 3.0", "expect.maxtime: unknown key"),
    ],
)
def test_expect_is_validated_strictly(table: str, fragment: str) -> None:
    raw = tomllib.loads(OPEN + "[expect]\n" + table + "\n")
    with pytest.raises(ScenarioError) as err:
        parse_scenario(raw, "open.toml")
    assert fragment in str(err.value)


def test_every_bundled_scenario_carries_expectations(bundled_path: Path) -> None:
    expect = load_scenario(bundled_path).expect
    assert expect is not None and expect.max_time is not None
    assert set(expect.controllers) >= {"pf", "astar"}
