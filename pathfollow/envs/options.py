"""The world an environment builds at each reset, and the options that choose it.

Both envs take their world from the constructor (`scenario`, or `family` and
`difficulty` for Follow-v0; `boids`, `max_episode_seconds`) and let one episode choose
another through `reset(options=...)`, whose keys are these same arguments
(FOLLOW_RESET_OPTIONS, SQUAD_RESET_OPTIONS; docs/envs.md). Every value is checked
where it is given, the constructor's at construction, and refused with a ValueError in
the words of the Python argument (`difficulty=7: must be 1, 2 or 3`).
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pathfollow.experiments.families import family_problems
from pathfollow.experiments.worlds import GENERATED, resolve_world
from pathfollow.model.scenario import Scenario

FOLLOW_RESET_OPTIONS = ("scenario", "family", "difficulty", "boids", "max_episode_seconds")
SQUAD_RESET_OPTIONS = ("scenario", "boids", "max_episode_seconds")
# PettingZoo's `parallel_api_test` checks that `reset` takes options by passing exactly
# this; the squad env takes it as no options, so the standard API test passes on it.
PETTINGZOO_API_PROBE: dict[str, Any] = {"options": 1}
OPTION = "reset option "  # how a reset option is named in an error: `reset option boids=-1`


def with_options(
    scenario: Scenario, max_episode_seconds: float | None, boids: int | None
) -> Scenario:
    """The scenario with the env's time limit and flock size, where given."""
    if max_episode_seconds is not None:
        scenario = dataclasses.replace(scenario, time_limit=float(max_episode_seconds))
    if boids is not None:
        scenario = dataclasses.replace(
            scenario, flock=dataclasses.replace(scenario.flock, count=int(boids))
        )
    return scenario


def check_family_arguments(family: str | None, difficulty: object, prefix: str = "") -> None:
    """ValueError unless `family` (None: no family) and `difficulty` are good generator
    arguments; `prefix` goes before the argument's name (OPTION for a reset option)."""
    problems = family_problems("maze" if family is None else family, difficulty)
    values = {"family": family, "difficulty": difficulty}
    if problems:
        raise ValueError(
            "; ".join(f"{prefix}{arg}={values[arg]!r}: {why}" for arg, why in problems.items())
        )


def check_boids(boids: object, prefix: str = "") -> None:
    """ValueError unless `boids` is None (the scenario's flock) or an integer >= 0."""
    if boids is None:
        return
    if isinstance(boids, bool) or not isinstance(boids, numbers.Integral) or int(boids) < 0:
        raise ValueError(f"{prefix}boids={boids!r}: must be None or an integer >= 0")


def check_seconds(seconds: object, prefix: str = "") -> None:
    """ValueError unless `seconds` is None (the scenario's time limit) or a finite
    number > 0."""
    if seconds is None:
        return
    good = (
        not isinstance(seconds, bool)
        and isinstance(seconds, numbers.Real)
        and math.isfinite(float(seconds))
        and float(seconds) > 0
    )
    if not good:
        raise ValueError(
            f"{prefix}max_episode_seconds={seconds!r}: must be None or a number of seconds > 0"
        )


def scenario_of(source: object, prefix: str = "") -> Scenario:
    """A loaded scenario from a `Scenario` or any world reference of
    `experiments.worlds.resolve_world` (a file, a bundled name, a MovingAI map problem;
    a `gen:FAMILY:D` reference is its world 0: give `family` for a world per seed). A
    bad reference is the resolver's InputError."""
    if isinstance(source, Scenario):
        return source
    if isinstance(source, str | Path):
        return resolve_world(source)
    raise ValueError(
        f"{prefix}scenario={source!r}: must be a scenario file, a bundled name or a Scenario"
    )


def checked_options(options: Mapping[str, Any] | None, valid: tuple[str, ...]) -> dict[str, Any]:
    """The options of one `reset`, as a dict; ValueError naming every unknown key and
    the valid ones, or a bad value (as the constructor's argument of that name)."""
    if options is None:
        return {}
    if not isinstance(options, Mapping):
        raise ValueError(f"options must be a dict or None, got {type(options).__name__}")
    unknown = [repr(k) for k in options if k not in valid]
    if unknown:
        which = "option" if len(unknown) == 1 else "options"
        raise ValueError(f"unknown reset {which} {', '.join(unknown)} (valid: {', '.join(valid)})")
    chosen = dict(options)
    if "scenario" in chosen and "family" in chosen:
        raise ValueError("reset options scenario and family: give one, not both")
    if "family" in chosen or "difficulty" in chosen:
        check_family_arguments(chosen.get("family"), chosen.get("difficulty", 2), OPTION)
        if "family" in chosen and chosen["family"] is None:
            raise ValueError(f"{OPTION}family=None: must be a level family (or leave it out)")
    check_boids(chosen.get("boids"), OPTION)
    check_seconds(chosen.get("max_episode_seconds"), OPTION)
    if "scenario" in chosen:
        chosen["scenario"] = scenario_of(chosen["scenario"], OPTION)
    return chosen


@dataclass(frozen=True)
class WorldChoice:
    """Where an episode's world comes from: a loaded scenario (its `[vary]` drawn by
    the episode seed) or a family (world `seed` of it at `difficulty`), then the flock
    size and the time limit (None: the scenario's own)."""

    scenario: Scenario | None
    family: str | None
    difficulty: int
    boids: int | None
    max_episode_seconds: float | None

    def updated(self, chosen: Mapping[str, Any]) -> WorldChoice:
        """This choice with one reset's `checked_options` applied (a scenario replaces
        the family and the other way round)."""
        out = self
        if "scenario" in chosen:
            out = dataclasses.replace(out, scenario=chosen["scenario"], family=None)
        if "family" in chosen:
            out = dataclasses.replace(out, family=chosen["family"], scenario=None)
        if "difficulty" in chosen:
            if out.family is None:
                raise ValueError(
                    f"{OPTION}difficulty={chosen['difficulty']!r}: applies to a family's "
                    "worlds (give family too, or make the env with family=...)"
                )
            out = dataclasses.replace(out, difficulty=int(chosen["difficulty"]))
        for key in ("boids", "max_episode_seconds"):
            if key in chosen:
                out = dataclasses.replace(out, **{key: chosen[key]})
        return out

    def world(self, seed: int) -> Scenario:
        """The scenario an episode of `seed` starts from (a family's world `seed`)."""
        if self.family is not None:
            scenario = resolve_world(f"{GENERATED}{self.family}:{self.difficulty}", (), seed)
        else:
            assert self.scenario is not None
            scenario = self.scenario
        return with_options(scenario, self.max_episode_seconds, self.boids)
