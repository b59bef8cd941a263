"""Worlds that vary with the seed (format v1.3 `[vary]`).

A scenario with a `[vary]` table is a family of worlds: each episode draws its own from
the episode seed, the follower's and the player's starts (uniform in a disc), each
moving obstacle's phase along its path and its speed (a factor range), and the wait
before the player walks. The flock's spawn is drawn from the seed in any case.

Every draw is judged by the loader's own world rules (`legality`); an illegal one
(a start inside a wall, a player path into one, a world past the substep limit) is
drawn again from the same stream, so the result stays a function of the seed, and the
number of redraws is reported. The generator is the episode's: `default_rng(seed)`,
after the children the episode spawns for the flock and each controller, so drawing
the world never shifts their streams (pathfollow.episode.runner).
"""

from __future__ import annotations

import copy
import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from pathfollow.base.errors import InputError
from pathfollow.base.geometry import Vec
from pathfollow.model.legality import check_substeps, check_world_geometry
from pathfollow.model.reader import Reader
from pathfollow.model.types import Obstacle, Scenario, Vary

MAX_DRAWS = 100  # attempts at a legal world before the [vary] table is called impossible


@dataclass(frozen=True)
class Drawn:
    scenario: Scenario  # the world of this episode, with `vary` cleared
    redraws: int  # illegal draws thrown away before it


def world_rng(scenario: Scenario, seed: int) -> np.random.Generator:
    """The generator an episode of `seed` draws its world from: the next child of
    `default_rng(seed)` after the flock's and the controllers' (runner.Episode.start)."""
    rng = np.random.default_rng(seed)
    rng.spawn(1 + len(scenario.followers))
    (child,) = rng.spawn(1)
    return child


def _in_disc(rng: np.random.Generator, centre: Vec, radius: float) -> Vec:
    if radius <= 0.0:
        return centre
    r = radius * math.sqrt(float(rng.random()))
    angle = 2.0 * math.pi * float(rng.random())
    return (centre[0] + r * math.cos(angle), centre[1] + r * math.sin(angle))


def _uniform(rng: np.random.Generator, bounds: Vec) -> float:
    lo, hi = bounds
    return lo if lo == hi else float(rng.uniform(lo, hi))


def _obstacle(rng: np.random.Generator, ob: Obstacle, vary: Vary) -> Obstacle:
    start = ob.start_offset
    if vary.obstacle_phase:
        script = ob.script()
        cycle = script.length if ob.loop else 2.0 * script.length  # units
        start = float(rng.uniform(0.0, cycle))
    speed = ob.speed * _uniform(rng, vary.obstacle_speed)
    return dataclasses.replace(ob, speed=speed, start_offset=start)


def draw_once(scenario: Scenario, rng: np.random.Generator) -> Scenario:
    """One draw of the world (not yet judged)."""
    vary = scenario.vary or Vary()
    followers = tuple(
        dataclasses.replace(f, position=_in_disc(rng, f.position, vary.follower_start))
        for f in scenario.followers
    )
    player = scenario.player
    player = dataclasses.replace(
        player,
        position=_in_disc(rng, player.position, vary.player_start),
        delay=player.delay + _uniform(rng, vary.player_delay),
    )
    obstacles = tuple(_obstacle(rng, ob, vary) for ob in scenario.obstacles)
    return dataclasses.replace(
        scenario, followers=followers, player=player, obstacles=obstacles, vary=None
    )


def problems_of(scenario: Scenario) -> list[str]:
    """What the loader's world rules say about a drawn world (empty: legal)."""
    reader = Reader(scenario.source)
    keys = [f"followers[{i}]" for i in range(len(scenario.followers))]
    check_world_geometry(reader, scenario, keys)
    check_substeps(reader, scenario, keys)
    return [str(p) for p in reader.problems]


def draw(scenario: Scenario, seed: int) -> Drawn:
    """The world episode `seed` of `scenario` runs: the scenario itself when it has no
    `[vary]`, else the first legal draw from `world_rng(scenario, seed)`."""
    if scenario.vary is None:
        return Drawn(scenario, 0)
    if not scenario.vary.draws_anything:
        return Drawn(dataclasses.replace(scenario, vary=None), 0)
    rng = world_rng(scenario, seed)
    last: list[str] = []
    for attempt in range(MAX_DRAWS):
        world = draw_once(scenario, rng)
        last = problems_of(world)
        if not last:
            return Drawn(world, attempt)
    raise InputError.single(
        scenario.source,
        "vary",
        f"no legal world in {MAX_DRAWS} draws for seed {seed} (the last: {last[0]})",
    )


def drawn_document(raw: dict[str, Any], drawn: Scenario) -> dict[str, Any]:
    """The raw TOML document of a drawn world: `raw` (the file the scenario came from)
    with the drawn values written in and `[vary]` removed, so that it loads back to the
    same world as a plain scenario file (`pathfollow check --seed N --print`)."""
    out = copy.deepcopy(raw)
    out.pop("vary", None)
    tables = [out["follower"]] if "follower" in out else out["followers"]
    for table, f in zip(tables, drawn.followers, strict=True):
        table["position"] = list(f.position)
    out["player"]["position"] = list(drawn.player.position)
    if drawn.player.delay:
        out["player"]["delay"] = drawn.player.delay
    for table, ob in zip(out.get("obstacles", []), drawn.obstacles, strict=True):
        table["speed"] = ob.speed
        if ob.start_offset:
            table["start_offset"] = ob.start_offset
    return out
