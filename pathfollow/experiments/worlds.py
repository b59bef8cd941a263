"""One resolve: a user's reference to a world, as a `Scenario`.

Every command, the bench, both environments, the pytest plugin and the checks turn a
reference into a scenario here, with one error style (`REFERENCE: KEY: reason`, exit 2
at the command line). A reference is one of:
- a scenario file's path, or a bundled scenario's name (`moving`);
- `gen:FAMILY:D`: a generated level family at difficulty D; the seed picks the world
  (world S is the episode of seed S, as in `bench --scenarios gen:gates:2`);
- a MovingAI map: `MAP.map` (with a problem given as `scen` and `index`), or the one
  string `MAP.map#SCEN.scen#INDEX` the bench writes for each problem of a .scen file.
`--set` style overrides (`table.key=value`) apply to every form before the world is
judged, so a bad override is named like a bad key of the file.

Families (experiments/families.py) and the MovingAI importer (io/mapimport.py) are
imported only when a reference needs them, so resolving a scenario file stays light.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from pathfollow.base.errors import InputError
from pathfollow.model.scenario import Scenario, apply_overrides, load_scenario, parse_scenario

GENERATED = "gen:"  # `gen:FAMILY:D`: world S of a generated family is the episode of seed S
MAP_PROBLEM = "#"  # separates map, .scen file and index in a map-problem reference
MAP_SUFFIX = ".map"


def generated_family(reference: str) -> tuple[str, int]:
    """The family and difficulty of a `gen:FAMILY:D` reference (InputError naming the
    reference unless it has that shape and names a family and a difficulty it has)."""
    family, _, difficulty = reference.removeprefix(GENERATED).partition(":")
    if not difficulty.isdigit():
        raise InputError.single(reference, None, "expected gen:FAMILY:DIFFICULTY, e.g. gen:gates:2")
    from pathfollow.experiments.families import check_family

    check_family(family, int(difficulty), source=reference)
    return family, int(difficulty)


def is_generated(reference: str | Path) -> bool:
    """Whether `reference` names a generated family (`gen:FAMILY:D`)."""
    return isinstance(reference, str) and reference.startswith(GENERATED)


def resolve_world(
    reference: str | Path,
    overrides: Sequence[str] = (),
    seed: int = 0,
    *,
    scen: str | Path | None = None,
    index: int = 0,
    cell: float | None = None,
) -> Scenario:
    """The scenario `reference` names (module docstring), with `overrides` applied.

    `seed` picks the world of a generated family (a scenario file's own `[vary]` is
    drawn by the episode, from its seed). `scen`, `index` and `cell` choose the problem
    of a MovingAI map and its scale (None: io.mapimport's default, one unit a cell);
    `scen` is refused for any other reference."""
    text = str(reference)
    if is_generated(text):
        _only_maps(text, scen)
        family, difficulty = generated_family(text)
        from pathfollow.experiments.families import generate

        made = generate(family, seed, difficulty)
        if not overrides:
            return made.scenario
        apply_overrides(made.raw, overrides, text)
        return parse_scenario(made.raw, text)
    if MAP_PROBLEM in text and text.split(MAP_PROBLEM)[0].endswith(MAP_SUFFIX):
        _only_maps(text, scen)
        map_path, scen_path, problem = _map_problem(text)
        return _from_map(map_path, scen_path, problem, cell, overrides, text)
    if text.endswith(MAP_SUFFIX):
        return _from_map(text, scen, index, cell, overrides, text)
    _only_maps(text, scen)
    return load_scenario(reference, overrides)


def _only_maps(reference: str, scen: str | Path | None) -> None:
    if scen is not None:
        raise InputError.single(
            reference, None, "--scen and --index apply to a MovingAI .map, not a scenario file"
        )


def _map_problem(reference: str) -> tuple[str, str, int]:
    parts = reference.split(MAP_PROBLEM)
    if len(parts) != 3 or not parts[2].isdigit():
        raise InputError.single(reference, None, "expected MAP.map#SCEN.scen#INDEX")
    return parts[0], parts[1], int(parts[2])


def _from_map(
    map_path: str,
    scen: str | Path | None,
    index: int,
    cell: float | None,
    overrides: Sequence[str],
    source: str,
) -> Scenario:
    from pathfollow.io.mapimport import import_map

    if cell is None:
        _, raw = import_map(map_path, scen, index)
    else:
        _, raw = import_map(map_path, scen, index, cell)
    apply_overrides(raw, overrides, source)
    return parse_scenario(raw, source)
