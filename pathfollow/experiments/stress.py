"""Stress testing: random valid worlds, every controller, and a count of what went wrong.

The method is the one physics engines use for their own confidence (Box2D's and Bullet's
randomized "pyramid and rain" stress scenes, the MuJoCo and Drake fuzzers): generate
many worlds nobody designed, at the edges of the legal parameter space, run them, and
count the failures that must never happen rather than checking one outcome.

`random_world` draws a raw scenario from a generator: a world 8 to 60 units wide, dt
from 0.1 (the largest legal) to 1/240 s, follower radius 0.05 to 1.5 and max speed 0.5
to 30, one in five worlds a squad of 2 to 4 followers with formation offsets, each
member with its own radius, speed and controller, walls as 0.05-unit polylines, rotated
boxes and convex polygons, up to 3 moving obstacles at up to 12 units/s, a walking or
looping player, flocks of 0 to 300 boids with any legal weights, and a potential field
of any legal size. The loader is the judge of legality: a drawn world it rejects is
drawn again (and counted). So is a world with a pinch point (pinch.py): a follower
crushed between a kinematic obstacle and a wall is the level's fault, and would hide the
simulator's.

World k runs once with every controller driving all its followers, then once with each
follower driving with the controller its file names. Each episode runs to its time limit
(the follower does not stop at the player), and the report counts episodes, physics
steps, tunnelling steps, non-finite states (follower, player, obstacles and boids,
checked every FINITE_CHECK_EVERY steps and at the end; path length is summed every step,
so a single non-finite follower position anywhere shows in it), exceptions, the deepest
penetration, and the resident memory before and after. Worlds are reproducible from
(seed, index): `pathfollow stress --seed S` draws world k from
`numpy.random.default_rng([S, k])`, and `--out DIR` saves every world that failed as a
scenario file that `pathfollow run` replays.
"""

from __future__ import annotations

import math
import os
import resource
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pathfollow.agents.controllers import controller_names
from pathfollow.base.geometry import Vec
from pathfollow.episode.frame import Frame
from pathfollow.episode.runner import FrameOptions, run_episode
from pathfollow.io.atomic import atomic_write_text
from pathfollow.model.controller_names import CONTROLLER_NAMES, DEFAULT_CONTROLLER
from pathfollow.model.scenario import Scenario, ScenarioError, parse_scenario
from pathfollow.model.toml_text import to_toml
from pathfollow.sim.pinch import pinch_points

FINITE_CHECK_EVERY = 10  # steps between full finite-state checks
MAX_DRAWS = 200  # attempts at drawing one legal, pinch-free world
RSS_SAMPLES = 10  # resident-memory samples over a run
FAILURES_KEPT = 50  # failure records kept in the report (all are counted)
DT_CHOICES = (0.1, 1 / 15, 1 / 30, 1 / 60, 1 / 120, 1 / 240)  # s; 0.1 is MAX_DT
OWN = None  # the run in which each follower drives with the controller its file names
SQUAD_SHARE = 0.2  # of worlds with 2 to 4 followers ([[followers]], format v1.1)
BOID_CHOICES = (0, 1, 2, 12, 90, 300)  # flock sizes


def _loguniform(rng: np.random.Generator, low: float, high: float) -> float:
    return float(math.exp(rng.uniform(math.log(low), math.log(high))))


def _point(rng: np.random.Generator, size: tuple[float, float], margin: float) -> list[float]:
    return [
        float(rng.uniform(margin, size[0] - margin)),
        float(rng.uniform(margin, size[1] - margin)),
    ]


def _wall(rng: np.random.Generator, size: tuple[float, float]) -> dict[str, Any]:
    kind = rng.integers(3)
    span = min(size)
    if kind == 0:
        n = int(rng.integers(2, 5))
        thickness = _loguniform(rng, 0.05, 2.0)
        return {
            "polyline": [_point(rng, size, thickness) for _ in range(n)],
            "thickness": thickness,
        }
    if kind == 1:
        w, h = _loguniform(rng, 0.05, span / 3), _loguniform(rng, 0.05, span / 3)
        reach = math.hypot(w, h) / 2
        return {
            "box": {
                "center": _point(rng, size, reach),
                "size": [w, h],
                "angle": float(rng.uniform(-180.0, 180.0)),
            }
        }
    n = int(rng.integers(3, 8))
    rx, ry = _loguniform(rng, 0.1, span / 6), _loguniform(rng, 0.1, span / 6)
    cx, cy = _point(rng, size, max(rx, ry))
    angles = np.sort(rng.uniform(0.0, 2 * math.pi, n))
    return {
        "polygon": [[cx + rx * float(math.cos(a)), cy + ry * float(math.sin(a))] for a in angles]
    }


def _obstacle(rng: np.random.Generator, size: tuple[float, float]) -> dict[str, Any]:
    if rng.random() < 0.5:
        r = float(rng.uniform(0.2, 2.0))
        shape: dict[str, Any] = {"circle": {"radius": r}}
        reach = r
    else:
        w, h = float(rng.uniform(0.2, 3.0)), float(rng.uniform(0.2, 3.0))
        shape = {"box": {"size": [w, h], "angle": float(rng.uniform(-180.0, 180.0))}}
        reach = math.hypot(w, h) / 2
    n = int(rng.integers(2, 5))
    return {
        **shape,
        "path": [_point(rng, size, reach + 0.01) for _ in range(n)],
        "speed": _loguniform(rng, 0.1, 12.0),
        "loop": bool(rng.random() < 0.5),
    }


def _flock(rng: np.random.Generator) -> dict[str, Any]:
    max_speed = _loguniform(rng, 0.5, 20.0)
    return {
        "count": int(rng.choice(BOID_CHOICES)),
        "speed": float(rng.uniform(0.0, max_speed)),
        "max_speed": max_speed,
        "separation": float(rng.uniform(0.0, 20.0)),
        "alignment": float(rng.uniform(0.0, 20.0)),
        "cohesion": float(rng.uniform(0.0, 20.0)),
        "avoidance": float(rng.uniform(0.0, 20.0)),
        "goal": float(rng.uniform(0.0, 20.0)),
        "swarm_radius": _loguniform(rng, 0.5, 100.0),
        "neighbour_radius": _loguniform(rng, 0.1, 10.0),
        "separation_radius": _loguniform(rng, 0.1, 5.0),
        "spawn_radius": _loguniform(rng, 0.1, 10.0),
        "anchor": str(rng.choice(["follower", "player", "spawn"])),
        "max_force": _loguniform(rng, 0.1, 100.0),
        "max_neighbours": int(rng.integers(1, 30)),
    }


def _member(rng: np.random.Generator, size: Vec, controllers: Sequence[str]) -> dict[str, Any]:
    """One follower: its own radius, speed, reach and controller."""
    radius = _loguniform(rng, 0.05, 1.5)
    return {
        "position": _point(rng, size, radius + 0.01),
        "radius": radius,
        "max_speed": _loguniform(rng, 0.5, 30.0),
        "reach_distance": float(rng.uniform(0.1, 3.0)),
        "controller": str(rng.choice(list(controllers))),
    }


def random_world(
    rng: np.random.Generator, name: str = "stress", controllers: Sequence[str] = ("direct",)
) -> dict[str, Any]:
    """One raw scenario drawn from `rng` (not yet validated; see `draw_world`). Each
    follower names a controller drawn from `controllers`."""
    size = (_loguniform(rng, 8.0, 60.0), _loguniform(rng, 8.0, 60.0))
    dt = float(rng.choice(DT_CHOICES))
    steps = int(rng.integers(60, 400))
    player_radius = float(rng.uniform(0.1, 1.0))
    span = min(size)
    raw: dict[str, Any] = {
        "scenario": {
            "name": name,
            "size": [size[0], size[1]],
            "dt": dt,
            "time_limit": steps * dt,
            "seed": int(rng.integers(2**31)),
        },
        "player": {
            "position": _point(rng, size, player_radius + 0.01),
            "radius": player_radius,
            "speed": _loguniform(rng, 0.2, 10.0),
        },
        "follower": _member(rng, size, controllers),
        "flock": _flock(rng),
        "potential": {
            "k_attract": _loguniform(rng, 0.1, 10.0),
            "radius": _loguniform(rng, 1.0, 100.0),
            "range": _loguniform(rng, 0.2, 20.0),
        },
        "walls": [_wall(rng, size) for _ in range(int(rng.integers(0, 3 + int(span // 4))))],
        "obstacles": [_obstacle(rng, size) for _ in range(int(rng.integers(0, 4)))],
    }
    if rng.random() < SQUAD_SHARE:
        # Members differ in radius, speed and controller: substeps, clearance copies
        # and planning grids must serve every one of them.
        leader = raw.pop("follower")
        raw["followers"] = [leader] + [
            {
                **_member(rng, size, controllers),
                "offset": [float(rng.uniform(-3.0, 3.0)), float(rng.uniform(-3.0, 3.0))],
            }
            for _ in range(int(rng.integers(1, 4)))
        ]
    if rng.random() < 0.6:
        raw["player"]["path"] = [
            _point(rng, size, player_radius + 0.01) for _ in range(int(rng.integers(1, 4)))
        ]
        raw["player"]["loop"] = bool(rng.random() < 0.5)
    return raw


@dataclass
class StressWorld:
    raw: dict[str, Any]
    scenario: Scenario
    rejected: int  # draws the loader or the pinch check refused before this one


def draw_world(seed: int, index: int, controllers: Sequence[str] | None = None) -> StressWorld:
    """World `index` of a stress run: the first legal, pinch-free draw from its own
    generator, its followers naming controllers from `controllers` (default: all
    available). Walls are thinned out when the draws keep failing."""
    rng = np.random.default_rng([seed, index])
    # Files may name only the format's controllers; a test double stays a run option.
    names = [n for n in (controllers or controller_names()) if n in CONTROLLER_NAMES]
    names = names or [DEFAULT_CONTROLLER]
    for attempt in range(MAX_DRAWS):
        raw = random_world(rng, name=f"stress-{seed}-{index}", controllers=names)
        if attempt >= MAX_DRAWS // 2:
            raw["walls"] = raw["walls"][:1]
        try:
            scenario = parse_scenario(raw, f"stress world {index}")
        except ScenarioError:
            continue
        if pinch_points(scenario, exact=False):
            continue
        return StressWorld(raw, scenario, attempt)
    raise RuntimeError(f"no legal world in {MAX_DRAWS} draws (seed {seed}, index {index})")


def resident_bytes() -> int:
    """Current resident set size (Linux /proc), else the peak from getrusage."""
    try:
        with open("/proc/self/statm", encoding="ascii") as fh:
            return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, IndexError):
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def frame_is_finite(frame: Frame) -> bool:
    values = [*frame.player, *frame.follower]
    values += [c for p in frame.obstacles for c in p]
    values += [c for p in frame.others for c in p]
    return all(math.isfinite(v) for v in values) and bool(np.isfinite(frame.boids).all())


@dataclass
class StressReport:
    seed: int
    controllers: list[str]
    episodes: int = 0
    worlds: int = 0
    squad_worlds: int = 0  # worlds with more than one follower
    rejected_draws: int = 0  # draws the loader or the pinch check refused
    steps: int = 0  # physics steps (each dt long)
    tunnelling_events: int = 0  # steps in which a follower entered or crossed a wall
    non_finite: int = 0  # episodes with a NaN or infinite state
    exceptions: int = 0
    max_penetration: float = 0.0  # units
    max_penetration_at: dict[str, Any] | None = None
    substeps_max: int = 0
    rss_before_mb: float = 0.0
    rss_after_mb: float = 0.0
    rss_growth_mb: float = 0.0  # after - before: includes loading the compiled kernels
    rss_samples_mb: list[float] = field(default_factory=list)  # at every tenth of the run
    rss_growth_late_mb: float = 0.0  # end - halfway: what a leak would show
    wall_s: float = 0.0
    failures: list[dict[str, Any]] = field(default_factory=list)

    @property
    def clean(self) -> bool:
        return self.tunnelling_events == 0 and self.non_finite == 0 and self.exceptions == 0

    def to_json(self) -> dict[str, Any]:
        return {**asdict(self), "clean": self.clean}


def run_stress(
    episodes: int,
    seed: int = 0,
    controllers: Sequence[str] | None = None,
    out: Path | None = None,
    on_episode: Callable[[StressReport], None] | None = None,
) -> StressReport:
    """Run `episodes` episodes: world k (k = 0, 1, ...) once with every controller for
    all its followers, then once with each follower its own (OWN)."""
    names = list(controllers or controller_names())
    report = StressReport(seed, names)
    runs: list[str | None] = [*names, OWN]
    wall_start = time.perf_counter()
    report.rss_before_mb = resident_bytes() / 2**20
    world: StressWorld | None = None
    for i in range(episodes):
        index, run = divmod(i, len(runs))
        if run == 0:
            world = draw_world(seed, index, names)
            report.worlds += 1
            report.rejected_draws += world.rejected
            report.squad_worlds += len(world.scenario.followers) > 1
        assert world is not None
        _run_one(report, world, index, runs[run], out)
        if (i + 1) * RSS_SAMPLES // episodes != i * RSS_SAMPLES // episodes:
            report.rss_samples_mb.append(resident_bytes() / 2**20)
        if on_episode is not None:
            on_episode(report)
    report.rss_after_mb = resident_bytes() / 2**20
    report.rss_growth_mb = report.rss_after_mb - report.rss_before_mb
    if report.rss_samples_mb:
        halfway = report.rss_samples_mb[(len(report.rss_samples_mb) - 1) // 2]
        report.rss_growth_late_mb = report.rss_after_mb - halfway
    report.wall_s = time.perf_counter() - wall_start
    return report


def _run_one(
    report: StressReport,
    world: StressWorld,
    index: int,
    controller: str | None,
    out: Path | None,
) -> None:
    finite = [True]

    def check(frame: Frame) -> None:
        if finite[0] and not frame_is_finite(frame):
            finite[0] = False

    report.episodes += 1
    where = {"index": index, "controller": controller or "own", "seed": report.seed}
    try:
        result, _ = run_episode(
            world.scenario,
            controller,
            stop_on_reach=False,
            frames=FrameOptions(check, FINITE_CHECK_EVERY),
        )
    except Exception as exc:  # counted, not raised: the point is to find these
        report.exceptions += 1
        last = traceback.extract_tb(exc.__traceback__)[-1]
        _failure(
            report,
            world,
            out,
            where,
            "exception",
            f"{type(exc).__name__}: {exc} ({Path(last.filename).name}:{last.lineno})",
        )
        return
    report.steps += result.steps
    report.substeps_max = max(report.substeps_max, result.substeps)
    scalars = (result.path_length, result.final_distance, result.max_penetration)
    if not (finite[0] and all(math.isfinite(v) for v in scalars)):
        report.non_finite += 1
        _failure(report, world, out, where, "non-finite", "a state became NaN or infinite")
    if result.tunnel_steps:
        report.tunnelling_events += result.tunnel_steps
        _failure(report, world, out, where, "tunnelling", f"{result.tunnel_steps} steps")
    if result.max_penetration > report.max_penetration:
        report.max_penetration = result.max_penetration
        report.max_penetration_at = {
            **where,
            "t": result.penetration_time,
            "into": result.penetration_into,
        }


def _failure(
    report: StressReport,
    world: StressWorld,
    out: Path | None,
    where: dict[str, Any],
    kind: str,
    detail: str,
) -> None:
    record = {**where, "kind": kind, "detail": detail}
    if out is not None:
        path = out / f"stress-{report.seed}-{where['index']}.toml"
        if not path.exists():
            atomic_write_text(
                path,
                to_toml(
                    world.raw,
                    f"pathfollow stress --seed {report.seed}: world {where['index']}\n"
                    f"failed with {where['controller']}: {kind}: {detail}",
                ),
            )
        record["scenario_file"] = str(path)
    if len(report.failures) < FAILURES_KEPT:
        report.failures.append(record)
