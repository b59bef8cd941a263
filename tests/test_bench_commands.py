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


def quick_speed(monkeypatch: pytest.MonkeyPatch) -> None:
    """`bench speed`'s episodes 1 s long and its bare physics 10 steps."""
    from pathfollow.experiments.bench import throughput

    short_episodes(monkeypatch, throughput)
    monkeypatch.setattr(throughput, "BARE_STEPS", 10)


def test_speed_and_its_deprecated_flag_form(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """`bench speed` writes speed.json; `bench --speed` does the same and warns once."""
    quick_speed(monkeypatch)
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


def test_suite_writes_its_sections_and_engines_reads_its_bench(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """`bench suite` (a one-family suite), its `--rewrite`, and `bench engines` on the
    suite's bench directory, printed and written into a page."""
    from pathfollow.experiments.bench import suite_page

    root = checkout(tmp_path / "repo")
    suite = (("clutter",), (1,), 1, ("pf", "astar", "astar-orca"))
    monkeypatch.setattr(suite_page, "SUITES", {"standard": suite})
    monkeypatch.setattr(suite_page, "suite_specs", lambda name: ["gen:clutter:1"])
    monkeypatch.setattr(suite_page, "available", lambda name: name != "astar-orca")
    monkeypatch.setattr(suite_page, "default_jobs", lambda: 1)
    assert main(["bench", "suite", "--runs", "2", "--root", str(root)]) == 0
    assert capsys.readouterr().out.startswith(
        "wrote the suite section of docs/results.md and README.md ("
    )
    page = (root / "docs" / "results.md").read_text()
    assert page.startswith("# Results\n\n<!-- suite:begin -->\n## Generated level families")
    assert "Generated by `make bench-suite` (`pathfollow bench suite`) on" in page
    assert "| clutter-d1 | 1.00 | 1.00 |" in page
    assert page.rstrip().endswith("### Reading (suite)\n<!-- suite:end -->")
    assert "| family | pf | astar |" in (root / "README.md").read_text()
    assert main(["bench", "suite", "--rewrite", "12.5", "--runs", "2", "--root", str(root)]) == 0
    assert "(12.5 min)" in capsys.readouterr().out
    assert "episodes in\n12.5 min." in (root / "docs" / "results.md").read_text()

    bench_dir = root / "out" / "suite"
    assert main(["bench", "engines", str(bench_dir)]) == 0
    table = capsys.readouterr().out.splitlines()
    assert table[0].startswith("| family | worlds | reached pf / astar / astar-orca |")
    assert table[2].startswith("| clutter-d1 | 2 | 2 / 2 / 0 | - | ")
    doc = root / "docs" / "pf.md"
    doc.write_text("# pf\n<!-- engines:begin -->\nold\n<!-- engines:end -->\ntail\n")
    assert main(["bench", "engines", str(bench_dir), "--doc", str(doc), "--boids", "70"]) == 0
    assert doc.read_text() == "# pf\n<!-- engines:begin -->\n" + "\n".join(table) + (
        "\n<!-- engines:end -->\ntail\n"
    )
    doc.write_text("# pf\n")
    assert main(["bench", "engines", str(bench_dir), "--doc", str(doc)]) == 2
    assert capsys.readouterr().err == (
        f"{doc}: no <!-- engines:begin --> ... <!-- engines:end --> region\n"
    )
    assert main(["bench", "engines", str(root)]) == 2
    assert capsys.readouterr().err == f"{root}: has no paired.json: not a bench directory\n"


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
    quick_speed(monkeypatch)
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
        ("follow_table.py", ["pf", "dpc"], "follow", "controllers", ["pf", "dpc"]),
        ("engine_table.py", ["out/x", "--boids", "90"], "engines", "boids", 90),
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


def test_ablation_follow_and_soak_print_their_tables(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import shutil

    from pathfollow.agents.controllers.potential import PAPER, PfOptions
    from pathfollow.experiments.bench import ablation, follow_table
    from pathfollow.model.paths import BUNDLED_DIR

    monkeypatch.setattr(ablation, "VARIANTS", {"pf": PfOptions(), "pf-paper": PAPER})
    monkeypatch.setattr(ablation, "BOIDS", (0,))
    monkeypatch.setattr(ablation, "bundled_scenarios", lambda: ["doorway"])
    assert main(["bench", "ablation", "--runs", "1"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("1 seeds x 1 boid counts per cell;")
    assert lines[2] == "| variant | doorway | all |"
    assert [line.split(" | ")[0] for line in lines[4:6]] == ["| pf", "| pf-paper"]

    shutil.copy(BUNDLED_DIR / "moving.toml", tmp_path / "moving.toml")
    monkeypatch.setattr(follow_table, "SCENARIOS", tmp_path)
    monkeypatch.setattr(follow_table, "HELD", {"moving": 5.0})
    assert main(["bench", "follow", "--controllers", "direct", "pf"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("| scenario | controller | first reach (s) |")
    assert [line.split(" | ")[:2] for line in lines[2:]] == [
        ["| moving", "direct"],
        ["| moving", "pf"],
    ]

    out = tmp_path / "soak"
    assert main(["bench", "soak", "--episodes", "1", "--steps", "120", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "| episodes | 1 |" in text and "| steps | 120 |" in text
    report = json.loads((out / "soak.json").read_text())
    assert report["stress"]["episodes"] == 1 and report["long_run"]["steps"] == 120
