"""`pathfollow bench SUBCOMMAND`: every subcommand parses and has help, one cheap real
run of each family writes what docs/cli.md says, and the deprecated flag forms still
run and say so once. Sizes are tiny: these check the wiring, never the figures."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pytest

from pathfollow.cli.bench import COMMANDS
from pathfollow.cli.bench_parser import DEPRECATED, SUBCOMMANDS
from pathfollow.cli.main import main
from pathfollow.cli.parser import build_parser


def bench_parsers() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    top = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    bench = top.choices["bench"]
    sub = next(a for a in bench._actions if isinstance(a, argparse._SubParsersAction))
    return dict(sub.choices)


def test_every_subcommand_has_a_command_and_help(capsys: pytest.CaptureFixture[str]) -> None:
    assert list(bench_parsers()) == list(SUBCOMMANDS)
    assert set(COMMANDS) == set(SUBCOMMANDS) - {"run"}  # run is the experiment's own
    with pytest.raises(SystemExit) as done:
        main(["bench", "--help"])
    assert done.value.code == 0
    text = capsys.readouterr().out
    assert all(f"    {name} " in text for name in SUBCOMMANDS), text
    for name in SUBCOMMANDS:
        with pytest.raises(SystemExit) as done:
            main(["bench", name, "--help"])
        assert done.value.code == 0
        assert capsys.readouterr().out.startswith(f"usage: pathfollow bench {name} ")


@pytest.mark.parametrize(
    ("argv", "line"),
    [
        (
            ["bench", "--out", "x", "speed"],
            "pathfollow bench: error: argument --out: give it after the subcommand "
            "(pathfollow bench speed --out ...)",
        ),
        (
            ["bench", "--json", "run"],
            "pathfollow bench: error: argument --json: give it after the subcommand "
            "(pathfollow bench run --json ...)",
        ),
        (
            ["bench", "speed", "--boids", "-1"],
            "pathfollow bench speed: error: argument --boids: expected an integer >= 0, got '-1'",
        ),
        (
            ["bench", "scaling", "--movingai", "x"],
            "pathfollow: error: unrecognized arguments: --movingai x",
        ),
        (
            ["bench", "run", "--speed"],
            "pathfollow: error: unrecognized arguments: --speed",
        ),
        (
            ["bench", "nope"],
            "pathfollow bench: error: argument SUBCOMMAND: invalid choice: 'nope' (choose from "
            + ", ".join(repr(n) for n in SUBCOMMANDS)
            + ")",
        ),
    ],
)
def test_bad_arguments_are_one_line(
    argv: list[str], line: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as done:
        main(argv)
    assert done.value.code == 2
    assert capsys.readouterr().err.splitlines() == [line]


def test_speed_and_its_deprecated_flag_form(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """`bench speed` writes speed.json; `bench --speed` does the same and warns once."""
    new, old = tmp_path / "new", tmp_path / "old"
    assert main(["bench", "speed", "--quick", "--boids", "0", "--out", str(new), "--json"]) == 0
    out, err = capsys.readouterr()
    assert json.loads(out)["steps"][0]["boids"] == 0 and "deprecated" not in err
    assert main(["bench", "--speed", "--quick", "--boids", "0", "--out", str(old)]) == 0
    out, err = capsys.readouterr()
    assert "### Step cost" in out
    assert err.count("deprecated") == 1
    assert "pathfollow: bench --speed is deprecated: use pathfollow bench speed\n" in err
    for out_dir in (new, old):
        assert json.loads((out_dir / "speed.json").read_text())["steps"][0]["boids"] == 0


def test_deprecated_scaling_runs_bench_scaling(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    """The flags of the old form reach the subcommand as its own (the real run is
    tests/test_scaling.py's)."""
    seen: list[argparse.Namespace] = []
    monkeypatch.setitem(COMMANDS, "scaling", lambda args: seen.append(args) or 0)
    assert main(["bench", "--scaling", "--quick", "--json", "--out", str(tmp_path)]) == 0
    (args,) = seen
    assert args.quick and args.json and args.out == tmp_path
    assert capsys.readouterr().err == (
        "pathfollow: bench --scaling is deprecated: use pathfollow bench scaling\n"
    )
    assert DEPRECATED == {"--speed": "speed", "--scaling": "scaling"}


def checkout(root: Path) -> Path:
    """A stand-in checkout: the pages `bench suite` and `bench results` rewrite."""
    (root / "docs").mkdir(parents=True)
    (root / "tools").mkdir()
    (root / "docs" / "results.md").write_text(
        "# Results\n\n<!-- suite:begin -->\nold\n<!-- suite:end -->\n"
    )
    (root / "README.md").write_text(
        "# pathfollow\n\n<!-- suite:begin -->\nold\n<!-- suite:end -->\n"
    )
    (root / "tools" / "results_reading.md").write_text("## Reading\n\nby hand\n")
    (root / "tools" / "suite_reading.md").write_text("### Reading (suite)\n")
    return root


def test_suite_writes_its_sections_and_rewrites_them(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from pathfollow.experiments.bench import suite_page

    root = checkout(tmp_path / "repo")
    monkeypatch.setattr(
        suite_page, "SUITES", {"standard": (("clutter",), (1,), 1, ("pf", "direct"))}
    )
    monkeypatch.setattr(suite_page, "suite_specs", lambda name: ["gen:clutter:1"])
    monkeypatch.setattr(suite_page, "default_jobs", lambda: 1)
    assert main(["bench", "suite", "--root", str(root)]) == 0
    assert capsys.readouterr().out.startswith(
        "wrote the suite section of docs/results.md and README.md ("
    )
    page = (root / "docs" / "results.md").read_text()
    assert page.startswith("# Results\n\n<!-- suite:begin -->\n## Generated level families")
    assert "Generated by `make bench-suite` (`pathfollow bench suite`) on" in page
    assert "| clutter-d1 | 1.00 |" in page and page.rstrip().endswith(
        "### Reading (suite)\n<!-- suite:end -->"
    )
    assert "| family | pf | direct |" in (root / "README.md").read_text()
    assert main(["bench", "suite", "--rewrite", "12.5", "--root", str(root)]) == 0
    assert "(12.5 min)" in capsys.readouterr().out
    assert "episodes in\n12.5 min." in (root / "docs" / "results.md").read_text()


def test_results_writes_the_page_and_keeps_the_suite(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from pathfollow.experiments.bench import results_page

    root = checkout(tmp_path / "repo")
    for name, value in (
        ("CONTROLLERS", ["direct"]),
        ("DEFAULT_SCENARIOS", ("moving",)),
        ("DEFAULT_BOIDS", (0,)),
        ("CONTACT_SCENARIOS", ["moving"]),
        ("CONTACT_RUNS", 1),
        ("SPEED_BOIDS", (0,)),
    ):
        monkeypatch.setattr(results_page, name, value)
    monkeypatch.setattr(results_page, "default_jobs", lambda: 1)
    assert main(["bench", "results", "--runs", "1", "--root", str(root)]) == 0
    assert capsys.readouterr().out == "wrote {0}/results.md and {0}/results.png\n".format(
        root / "docs"
    )
    page = (root / "docs" / "results.md").read_text()
    assert "Generated by `make bench` (`pathfollow bench results`) on" in page
    assert "## Speed (`pathfollow bench speed`)" in page and "by hand" in page
    assert page.endswith("<!-- suite:begin -->\nold\n<!-- suite:end -->\n")
    assert (root / "docs" / "results.png").read_bytes()[:4] == b"\x89PNG"


def test_pages_need_a_checkout(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    for name in ("suite", "results"):
        assert main(["bench", name, "--root", str(tmp_path)]) == 2
        assert capsys.readouterr().err == (
            f"{tmp_path}: --root: has no docs/results.md: "
            "give the checkout whose docs are written\n"
        )
    checkout(tmp_path / "repo")
    assert main(["bench", "suite", "--rewrite", "1", "--root", str(tmp_path / "repo")]) == 2
    assert capsys.readouterr().err == (
        f"{tmp_path}/repo/out/suite: --rewrite: has no results.csv to write the sections from\n"
    )


def short_episodes(monkeypatch: pytest.MonkeyPatch, module: object, seconds: float = 1.0) -> None:
    """Every scenario `module` loads ends after `seconds` of simulated time."""
    from pathfollow.model.scenario import load_scenario

    def load(spec: object, overrides: list[str] | None = None) -> object:
        return load_scenario(spec, [*(overrides or []), f"scenario.time_limit={seconds}"])

    monkeypatch.setattr(module, "load_scenario", load)


def test_profile_core_and_pf_print_their_tables(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from pathfollow.experiments.bench import core_speed, pf_speed, step_profile

    for module in (step_profile, core_speed, pf_speed):
        short_episodes(monkeypatch, module)
    monkeypatch.setattr(step_profile, "REPEATS", 1)
    assert main(["bench", "profile", "--boids", "0", "5"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "| boids | observe | decide | world | flock | record | follow | sum |"
    assert [line.split(" | ")[0] for line in lines[2:]] == ["| 0", "| 5"]

    monkeypatch.setattr(core_speed, "REPEATS", 1)
    monkeypatch.setattr(core_speed, "FRAMES", 3)
    assert main(["bench", "core"]) == 0
    out = capsys.readouterr().out
    assert "| draw one 800x800 frame |" in out and "| encode a 3-frame GIF |" in out

    monkeypatch.setattr(pf_speed, "FLOCK_STEPS", 2)
    monkeypatch.setattr(pf_speed, "EPISODE_SIZES", (0,))
    monkeypatch.setattr(pf_speed, "EPISODE_REPEATS", 1)
    monkeypatch.setattr(pf_speed, "QUALITY_SEEDS", range(1))
    monkeypatch.setattr(pf_speed, "bundled_scenarios", lambda: ["doorway"])
    assert main(["bench", "pf", "--boids", "3"]) == 0
    out = capsys.readouterr().out
    assert "| 3 | " in out and "\n| 0 | " in out and "\n| doorway | " in out


def test_controllers_prints_every_controller_and_the_replan(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from pathfollow.experiments.bench import controller_cost

    short_episodes(monkeypatch, controller_cost)
    monkeypatch.setattr(controller_cost, "SEEDS", range(1))
    monkeypatch.setattr(controller_cost, "SCENARIOS", ("moving",))
    monkeypatch.setattr(controller_cost, "REPLANS", 2)
    monkeypatch.setattr(controller_cost, "controller_names", lambda: ["direct", "astar"])
    assert main(["bench", "controllers"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [line.split(" | ")[0] for line in lines if line.startswith("| d")] == ["| direct"]
    assert lines[-1].startswith("A* replan on moving (") and lines[-1].endswith(" over 2")


def test_env_speed_prints_its_table(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    pytest.importorskip("gymnasium")
    from pathfollow.experiments.bench import env_speed

    monkeypatch.setattr(env_speed, "REPEATS", 1)
    monkeypatch.setattr(env_speed, "BOIDS", (0,))
    assert main(["bench", "env-speed", "--steps", "5"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].endswith("; 5 steps")
    assert [line.rsplit(" | ", 1)[0] for line in lines[-2:]] == [
        "| 1 env, in-process | 0",
        "| 2 envs, async | 0",
    ]


TOOLS = Path(__file__).resolve().parent.parent / "tools"


@pytest.mark.parametrize(
    ("script", "argv", "name", "field", "value"),
    [
        ("step_profile.py", ["90", "1000"], "profile", "boids", [90, 1000]),
        ("step_profile.py", [], "profile", "boids", None),
        ("env_speed.py", ["200"], "env-speed", "steps", 200),
    ],
)
def test_a_deprecated_tool_runs_its_subcommand(
    script: str,
    argv: list[str],
    name: str,
    field: str,
    value: object,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    """`python tools/X.py ARGS` is the subcommand with ARGS as its flags, after one line."""
    import runpy
    import sys

    seen: list[argparse.Namespace] = []
    monkeypatch.setitem(COMMANDS, name, lambda args: seen.append(args) or 0)
    monkeypatch.setattr(sys, "argv", [script, *argv])
    with pytest.raises(SystemExit) as done:
        runpy.run_path(str(TOOLS / script), run_name="__main__")
    assert done.value.code == 0
    assert [getattr(args, field) for args in seen] == [value]
    assert capsys.readouterr().err == (
        f"pathfollow: tools/{script} is deprecated: use pathfollow bench {name}\n"
    )
