"""pytest plugin: scenario files become regression tests (registered as `pytest11`).

`pytest --pathfollow DIR_OR_FILE ...`, or `pathfollow_scenarios = [...]` in
`[tool.pytest.ini_options]`, collects every scenario file given (a directory: every
*.toml under it). Like `testpaths`, the ini's list applies in full when pytest is run
with no path arguments; with paths, only the scenario files under them are checked.
Each case of its `[expect]` table, controller choice x seed (format v1.2; a file
without one is checked with the defaults: reached, penetration <= 0.1, no tunnelling;
pathfollow.testing.scenario_cases), is one test item, `doorway.toml::pf::seed0`, or
`squad.toml::pf+astar::seed0` for a squad whose followers keep their own controllers.
A failing item reports each failed expectation with its measured value and writes a PNG
of the worst moment, a GIF of the episode and an interactive HTML replay of it
(docs/cli.md, "Replays") into `--pathfollow-artifacts` (default `.pathfollow-failures/`).
An invalid scenario file is one failing item showing the loader's message.

A scenario file inside pytest's own walk is collected there (so
`pytest levels/doorway.toml::pf` selects); the others are added in
`pytest_collection_modifyitems` (tryfirst), before `-k`, `-m`, `--lf` and pytest-xdist
see the list, so all of them apply; every xdist worker builds the same items in the
same order.

Start-up: pytest imports this module (the pytest11 entry point) in every run of every
project that has pathfollow installed, so it imports nothing of pathfollow at import
time or while options are parsed (only pathfollow.base.errors). Collecting a scenario
file imports the loader (pathfollow.model); the simulation (numba, pymunk, pygame) is
imported only when an item runs.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pytest

from pathfollow.base.errors import InputError

if TYPE_CHECKING:
    from pathfollow.model.scenario import Scenario
    from pathfollow.testing.scenario_cases import Case

DEFAULT_ARTIFACTS = ".pathfollow-failures"


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("pathfollow", "pathfollow scenario checks")
    group.addoption(
        "--pathfollow",
        action="append",
        default=[],
        metavar="PATH",
        help="scenario file or directory to check (repeatable)",
    )
    group.addoption(
        "--pathfollow-artifacts",
        default=None,
        metavar="DIR",
        help=f"where failing checks write PNG, GIF and HTML (default {DEFAULT_ARTIFACTS}/)",
    )
    parser.addini("pathfollow_scenarios", "scenario files or directories to check", type="paths")


def _expand(paths: list[Path], base: Path) -> list[Path]:
    files: list[Path] = []
    for path in paths:
        path = path if path.is_absolute() else base / path
        found = sorted(path.rglob("*.toml")) if path.is_dir() else [path]
        files += [f.resolve() for f in found]
    return files


def scenario_files(config: pytest.Config) -> list[Path]:
    """Every scenario file to check, each once, in order: all of `--pathfollow`; of
    the ini's `pathfollow_scenarios`, all when pytest got no path arguments (as with
    `testpaths`), else those under the paths given."""
    base = Path(config.invocation_params.dir)
    files = _expand([Path(p) for p in config.getoption("--pathfollow")], base)
    from_ini = _expand([Path(p) for p in config.getini("pathfollow_scenarios")], base)
    if config.args_source == pytest.Config.ArgsSource.ARGS:
        roots = [(base / arg.split("::")[0]).resolve() for arg in config.args]
        from_ini = [f for f in from_ini if any(f.is_relative_to(r) for r in roots)]
    return list(dict.fromkeys(files + from_ini))


def artifacts_dir(config: pytest.Config) -> Path:
    chosen = config.getoption("--pathfollow-artifacts")
    base = Path(chosen) if chosen else Path(config.rootpath) / DEFAULT_ARTIFACTS
    return base if base.is_absolute() else Path(config.invocation_params.dir) / base


FILES = pytest.StashKey[list[Path]]()
COLLECTED = pytest.StashKey[set[Path]]()


def pytest_configure(config: pytest.Config) -> None:
    config.stash[FILES] = scenario_files(config)
    config.stash[COLLECTED] = set()


def pytest_collect_file(file_path: Path, parent: pytest.Collector) -> pytest.Collector | None:
    """A scenario file pytest meets on its own walk (or is given as an argument, so that
    `pytest levels/doorway.toml::pf` works) is collected where it lies."""
    config = parent.config
    resolved = file_path.resolve()
    if file_path.suffix != ".toml" or resolved not in config.stash[FILES]:
        return None
    config.stash[COLLECTED].add(resolved)
    node: pytest.Collector = ScenarioFile.from_parent(parent, path=file_path)
    return node


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(
    session: pytest.Session, config: pytest.Config, items: list[pytest.Item]
) -> None:
    """The scenario files outside pytest's walk are added here, before -k, -m, --lf and
    xdist filter or distribute the items."""
    for path in config.stash[FILES]:
        if path not in config.stash[COLLECTED]:
            items.extend(_items(ScenarioFile.from_parent(session, path=path)))


def _items(node: pytest.Collector) -> Iterator[pytest.Item]:
    for child in node.collect():
        if isinstance(child, pytest.Item):
            yield child
        else:
            assert isinstance(child, pytest.Collector)
            yield from _items(child)


class ScenarioFile(pytest.File):
    def collect(self) -> Iterator[pytest.Item | pytest.Collector]:
        from pathfollow.experiments.worlds import resolve_world
        from pathfollow.testing.scenario_cases import cases  # light: the model layer only

        try:
            scenario = resolve_world(self.path)
        except InputError as exc:
            yield InvalidScenario.from_parent(self, name="invalid", problems=str(exc))
            return
        by_label: dict[str, list[Case]] = {}
        for case in cases(scenario):
            by_label.setdefault(case.label, []).append(case)
        for label, group in by_label.items():
            yield ControllerCases.from_parent(self, name=label, scenario=scenario, cases=group)


class ControllerCases(pytest.Collector):
    def __init__(self, *, scenario: Scenario, cases: list[Case], **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.scenario = scenario
        self.cases = cases

    def collect(self) -> Iterator[pytest.Item]:
        for case in self.cases:
            yield ScenarioCase.from_parent(
                self, name=f"seed{case.seed}", scenario=self.scenario, case=case
            )


class ScenarioCheckFailed(Exception):
    """An expectation failed; the message is the whole report."""


class ScenarioCase(pytest.Item):
    def __init__(self, *, scenario: Scenario, case: Case, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.scenario = scenario  # loaded once at collection
        self.case = case

    def runtest(self) -> None:
        from pathfollow.testing.checks import run_checked, write_artifacts

        checked = run_checked(self.scenario, self.case.controller, self.case.seed)
        if not checked.failures:
            return
        lines = [checked.message()]
        if len(self.scenario.followers) > 1:  # a squad: say who drove whom
            lines.append(self.case.describe(self.scenario))
        try:
            written = write_artifacts(checked, artifacts_dir(self.config))
        except Exception as exc:  # the check failed either way; say why there is no picture
            lines.append(f"(no artifacts: {type(exc).__name__}: {exc})")
        else:
            lines += [
                f"worst moment: {written[0]}",
                f"episode: {written[1]}",
                f"replay: {written[2]}",
            ]
        raise ScenarioCheckFailed("\n".join(lines))

    def repr_failure(self, excinfo: pytest.ExceptionInfo[BaseException], style: Any = None) -> str:
        if isinstance(excinfo.value, ScenarioCheckFailed):
            return str(excinfo.value)
        return str(super().repr_failure(excinfo))

    def reportinfo(self) -> tuple[Path, int | None, str]:
        # The domain must not hold the file name: pytest turns its dots into "::".
        return self.path, None, f"{self.case.label}::seed{self.case.seed}"


class InvalidScenario(pytest.Item):
    def __init__(self, *, problems: str, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.problems = problems

    def runtest(self) -> None:
        raise ScenarioCheckFailed(f"invalid scenario file:\n{self.problems}")

    def repr_failure(self, excinfo: pytest.ExceptionInfo[BaseException], style: Any = None) -> str:
        return str(excinfo.value)

    def reportinfo(self) -> tuple[Path, int | None, str]:
        return self.path, None, "invalid"
