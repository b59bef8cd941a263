"""`bench scaling`: steps per second against flock, world, obstacle and squad size.

Five sweeps of `pf` (the default controller) but the last, one episode (seed 0) per
point, run for a fixed number of steps (`stop_on_reach=False`, a time limit of that
many steps) after every controller's compiled kernels are loaded:

- `flock`: boids 70 to 20,000 on the 40-unit lattice world;
- `world`: lattice worlds 40 to 1,000 units square, walls at a constant density;
- `obstacles`: 0 to 500 moving discs in a wall-free lattice world that holds them;
- `squad`: 1 to 64 followers (`pf` each) on the 40-unit lattice world;
- `controller`: every registered controller (`controller_names()`) on the 80-unit
  lattice world with 8 discs.

The lattice worlds (`lattice_world`) are cut into LATTICE x LATTICE cells; every cell
but the start's (lower left) and the goal's (upper right) holds one axis-aligned wall
box or one moving disc, kept CELL_MARGIN inside the cell, so the cell borders are
corridors at least 2 * CELL_MARGIN wide: the player is reachable and no disc can pinch
the follower, by construction, at every size. The layout is drawn from
`default_rng([seed, cells a side])`.

Timing. Follower 0's controller is wrapped (`Timed`) so that every decision records
`time.perf_counter()` on entry: the first decision marks the end of the build
(`Episode.start`: world, distance field, flock, controller resets with their static
navigation grids), the second the end of the first step (whose decision, where the
straight way is blocked, points `pf`'s navigation field at the player: a search over
the whole grid), and the steps after `warmup` more are the measured ones, cut into
blocks of BLOCK_STEPS; a repeat's step cost is the median of its blocks' mean step
times (the machine is shared: the median keeps a block that another job slowed from
moving the figure), and a point's figures are the medians over its repeats.
`parse_s` (loading the document: reader and legality checks) is timed apart.

Each sweep's `exponent` is the least-squares slope of log(step cost) against log(size)
over its points of size > 0 (`loglog.fit_line`; a size of 0 has no logarithm), its
`tail_exponent` the same over its two largest sizes only (where fixed costs weigh
least), its `startup_exponent` the same for the start-up, and `linear_exponent` the exponent of a
cost in proportion to the work the size adds: 1, or 2 for the world side, whose area
the walls and grids grow with. scaling.json, scaling.md and scaling.png are as
docs/cli.md (`pathfollow bench scaling`) describes.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pathfollow.agents.controllers import Controller, controller_names, make_controller
from pathfollow.agents.observation import Observation
from pathfollow.base.geometry import Vec
from pathfollow.episode.runner import run_episode
from pathfollow.experiments.bench.loglog import fit_exponent
from pathfollow.io.atomic import atomic_write_json, atomic_write_text
from pathfollow.model.scenario import Scenario, load_scenario, parse_scenario
from pathfollow.nav.distance_field import clear_cache

LATTICE = 10.0  # units: side of a lattice cell; one wall per cell is 1 per 100 square units
CELL_MARGIN = 1.5  # units a wall box or an obstacle's sweep keeps inside its cell
BOX_SIDES = (1.0, 5.0)  # units: range of a wall box's width and height
DISC_RADII = (0.4, 0.9)  # units: range of a moving disc's radius
DISC_SPEEDS = (0.5, 2.0)  # units/s: range of a moving disc's speed
SQUAD_SPACING = 1.25  # units between squad mates' starts and between their slots
SQUAD_ROW = 8  # squad mates per row of the start block (64 fill 8 x 8)
DT = 1.0 / 60.0  # s: the physics step (the format's default)
WARMUP_STEPS = 30  # steps after the first that are not measured
BLOCK_STEPS = 60  # steps per timing block (four live-field refreshes of `pf`)

FLOCK_WORLD = 40.0  # units: the world of the flock and squad sweeps
CONTROLLER_WORLD = 80.0  # units: the world of the controller sweep
CONTROLLER_DISCS = 8  # moving discs in the controller sweep's world


@dataclass(frozen=True)
class Plan:
    """The sizes of each sweep, and how long each point runs."""

    sizes: dict[str, tuple[int, ...]]
    measured: int  # steps measured per point (after the first and WARMUP_STEPS)
    measured_big: int  # the same for the points marked big (BIG), whose steps cost most
    warmup: int
    repeats: int  # episodes per point; the medians are reported


FULL = Plan(
    {
        "flock": (70, 200, 500, 1000, 2000, 5000, 10000, 20000),
        "world": (40, 80, 160, 320, 640, 1000),
        "obstacles": (0, 4, 16, 64, 125, 250, 500),
        "squad": (1, 2, 4, 8, 16, 32, 64),
    },
    measured=600,
    measured_big=300,
    warmup=WARMUP_STEPS,
    repeats=5,
)
QUICK = Plan(
    {"flock": (70, 300, 1000), "world": (40, 80, 160), "obstacles": (0, 4, 16), "squad": (1, 2, 4)},
    measured=BLOCK_STEPS * 2,
    measured_big=BLOCK_STEPS * 2,
    warmup=10,
    repeats=1,
)
BIG = {"flock": 5000, "world": 640, "obstacles": 250, "squad": 32}  # and larger
SWEEPS = {  # name: (what the size counts, the exponent of a cost linear in the work)
    "flock": ("boids", 1.0),
    "world": ("world side (units)", 2.0),  # walls and grid cells grow with the area
    "obstacles": ("moving obstacles", 1.0),
    "squad": ("followers", 1.0),
    "controller": ("controller", None),
}


# ----------------------------------------------------------------------------- worlds


def lattice_side(cells: int) -> float:
    """The side (units) of the smallest lattice world with at least `cells` cells
    besides the start's and the goal's."""
    return LATTICE * math.ceil(math.sqrt(cells + 2))


def lattice_world(
    side: float,
    *,
    walls: bool = True,
    obstacles: int = 0,
    squad: int = 1,
    boids: int = 70,
    seed: int = 0,
    steps: int = 600,
) -> dict[str, Any]:
    """A side x side world (a multiple of LATTICE) as a raw scenario document.

    Its cells but the start's (lower left) and the goal's (upper right), in row order
    from the lower left: the first `obstacles` hold a moving disc each, the others a
    wall box each when `walls`. `squad` followers start in the start cell (rows of
    SQUAD_ROW, each of a squad aiming at its own slot of the same block round the
    player), the player stands at the centre of the goal cell, the flock's bounds are
    the world, and the episode lasts `steps` physics steps of DT."""
    n = round(side / LATTICE)
    if n < 2 or not math.isclose(n * LATTICE, side):
        raise ValueError(f"side must be a multiple of {LATTICE:g} units >= {2 * LATTICE:g}")
    if not 1 <= squad <= SQUAD_ROW * SQUAD_ROW:
        raise ValueError(f"1 to {SQUAD_ROW * SQUAD_ROW} followers fit the start cell")
    cells = [(i, j) for j in range(n) for i in range(n) if (i, j) not in ((0, 0), (n - 1, n - 1))]
    if obstacles > len(cells):
        raise ValueError(f"{obstacles} obstacles do not fit the {len(cells)} free cells")
    rng = np.random.default_rng([seed, n])
    middle = (SQUAD_ROW - 1) / 2
    followers = []
    for k in range(squad):
        row, col = divmod(k, SQUAD_ROW)
        follower: dict[str, Any] = {
            "position": [1.0 + SQUAD_SPACING * col, 1.0 + SQUAD_SPACING * row]
        }
        if squad > 1:
            follower["offset"] = [(col - middle) * SQUAD_SPACING, (row - middle) * SQUAD_SPACING]
        followers.append(follower)
    raw: dict[str, Any] = {
        "scenario": {
            "name": f"lattice-{side:g}",
            "size": [side, side],
            "time_limit": steps * DT,
            "dt": DT,
        },
        "player": {"position": [side - LATTICE / 2, side - LATTICE / 2]},
        "followers": followers,
        "flock": {"count": boids, "bounds": [side, side]},
    }
    if obstacles:
        raw["obstacles"] = [_disc(rng, i, j) for i, j in cells[:obstacles]]
    if walls:
        raw["walls"] = [_box(rng, i, j) for i, j in cells[obstacles:]]
    return raw


def _box(rng: np.random.Generator, i: int, j: int) -> dict[str, Any]:
    """An axis-aligned box CELL_MARGIN or more inside cell (i, j)."""
    w, h = (float(v) for v in rng.uniform(*BOX_SIDES, 2))
    x = i * LATTICE + float(rng.uniform(CELL_MARGIN + w / 2, LATTICE - CELL_MARGIN - w / 2))
    y = j * LATTICE + float(rng.uniform(CELL_MARGIN + h / 2, LATTICE - CELL_MARGIN - h / 2))
    return {"box": {"center": [x, y], "size": [w, h]}}


def _disc(rng: np.random.Generator, i: int, j: int) -> dict[str, Any]:
    """A disc sliding back and forth across cell (i, j), across or up and down, its
    sweep CELL_MARGIN inside the cell."""
    r = float(rng.uniform(*DISC_RADII))
    lo, hi = CELL_MARGIN + r, LATTICE - CELL_MARGIN - r
    at = float(rng.uniform(lo, hi))
    if rng.random() < 0.5:
        path = [[i * LATTICE + lo, j * LATTICE + at], [i * LATTICE + hi, j * LATTICE + at]]
    else:
        path = [[i * LATTICE + at, j * LATTICE + lo], [i * LATTICE + at, j * LATTICE + hi]]
    return {
        "circle": {"radius": r},
        "path": path,
        "speed": float(rng.uniform(*DISC_SPEEDS)),
        "start_offset": float(rng.uniform(0.0, 2.0 * (hi - lo))),
    }


def sweep_world(sweep: str, size: int, steps: int, most_obstacles: int = 500) -> dict[str, Any]:
    """The world of one point of a size sweep (module docstring); the obstacle sweep's
    world is the one that holds `most_obstacles`, whatever `size` is."""
    if sweep == "flock":
        return lattice_world(FLOCK_WORLD, boids=size, steps=steps)
    if sweep == "world":
        return lattice_world(float(size), steps=steps)
    if sweep == "obstacles":
        side = lattice_side(most_obstacles)
        return lattice_world(side, walls=False, obstacles=size, steps=steps)
    if sweep == "squad":
        return lattice_world(FLOCK_WORLD, squad=size, steps=steps)
    raise ValueError(f"unknown sweep {sweep!r}")


def controller_world(steps: int) -> dict[str, Any]:
    """The world every controller runs in the controller sweep."""
    return lattice_world(CONTROLLER_WORLD, obstacles=CONTROLLER_DISCS, steps=steps)


# ----------------------------------------------------------------------------- timing


class Timed:
    """A controller that stamps `time.perf_counter()` on entry to every decision and
    otherwise is the controller it wraps."""

    def __init__(self, inner: Controller) -> None:
        self.inner = inner
        self.name = inner.name
        self.stamps: list[float] = []

    def reset(self, scenario: Scenario, follower: int, rng: np.random.Generator) -> None:
        self.inner.reset(scenario, follower, rng)

    def act(self, obs: Observation) -> Vec:
        self.stamps.append(time.perf_counter())
        return self.inner.act(obs)

    def debug(self) -> dict[str, Vec | None]:
        return self.inner.debug()


def measure(
    raw: dict[str, Any], controller: str = "pf", warmup: int = WARMUP_STEPS
) -> dict[str, Any]:
    """One episode of the world `raw` with `controller` for every follower, seed 0,
    timed as the module docstring says, from a cold start (the distance-field cache
    cleared): the figures of one repeat of a point."""
    begun = time.perf_counter()
    scenario = parse_scenario(raw, raw["scenario"]["name"])
    parse_s = time.perf_counter() - begun
    clear_cache()  # every point builds its distance field, as a fresh episode does
    timed = Timed(make_controller(controller))
    choices: list[Controller | str | None] = [timed]
    choices += [controller] * (len(scenario.followers) - 1)
    t0 = time.perf_counter()
    result, _ = run_episode(scenario, choices, 0, stop_on_reach=False)
    end = time.perf_counter()
    stamps = [*timed.stamps, end]  # stamps[k]: when step k + 1 began; then the end
    measured = stamps[1 + warmup :]
    if len(measured) < 2:
        raise ValueError(f"{scenario.name}: no steps left to measure after the warm-up")
    blocks = []
    for k in range(0, len(measured) - 1, BLOCK_STEPS):
        last = min(k + BLOCK_STEPS, len(measured) - 1)
        blocks.append((measured[last] - measured[k]) / (last - k))
    step_s = float(np.median(blocks))
    return {
        "steps": len(measured) - 1,
        "step_ms": step_s * 1e3,
        "parse_s": parse_s,
        "startup_s": stamps[1] - t0,
        "build_s": stamps[0] - t0,
        "first_step_s": stamps[1] - stamps[0],
        "wall_s": result.wall_s,
        "walls": len(scenario.walls),
        "obstacles": len(scenario.obstacles),
        "boids": scenario.flock.count,
        "followers": len(scenario.followers),
        "substeps": result.substeps,
    }


def point(raw: dict[str, Any], controller: str, warmup: int, repeats: int) -> dict[str, Any]:
    """`measure` `repeats` times; the medians of the timings."""
    runs = [measure(raw, controller, warmup) for _ in range(repeats)]
    row = dict(runs[0])
    for key in ("step_ms", "parse_s", "startup_s", "build_s", "first_step_s", "wall_s"):
        row[key] = float(np.median([r[key] for r in runs]))
    row["steps_per_second"] = 1e3 / row["step_ms"]
    row["repeats"] = repeats
    return row


# ----------------------------------------------------------------------------- fit


# ----------------------------------------------------------------------------- run


def run_scaling(
    out: Path | None, quick: bool = False, progress: Callable[[object], None] | None = None
) -> dict[str, Any]:
    """Every sweep (module docstring): the figures, scaling.json, scaling.md and
    scaling.png in `out` (docs/cli.md, `bench scaling`)."""
    plan = QUICK if quick else FULL
    started = time.perf_counter()
    names = controller_names()
    for name in names:  # load every controller's compiled kernels before timing
        run_episode(load_scenario("moving", ["scenario.time_limit=0.5"]), name, 0)
    sweeps = []
    for sweep, sizes in plan.sizes.items():
        rows = []
        for size in sizes:
            big = size >= BIG[sweep]
            steps = 1 + plan.warmup + (plan.measured_big if big else plan.measured)
            raw = sweep_world(sweep, size, steps, max(plan.sizes["obstacles"]))
            row = point(raw, "pf", plan.warmup, plan.repeats)
            rows.append({"size": size, "controller": "pf", **row})
            if progress is not None:
                progress((sweep, size))
        sweeps.append(_summary(sweep, rows, _world_name(sweep, plan)))
    rows = []
    steps = 1 + plan.warmup + plan.measured
    for name in names:
        row = point(controller_world(steps), name, plan.warmup, plan.repeats)
        rows.append({"size": None, "controller": name, **row})
        if progress is not None:
            progress(("controller", name))
    sweeps.append(_summary("controller", rows, _world_name("controller", plan)))
    report = {
        "format": 1,
        "quick": quick,
        "seed": 0,
        "dt": DT,
        "warmup_steps": plan.warmup,
        "block_steps": BLOCK_STEPS,
        "repeats": plan.repeats,
        "wall_s": time.perf_counter() - started,
        "sweeps": sweeps,
    }
    if out is not None:
        from pathfollow.experiments.bench.scaling_plot import plot_scaling

        out.mkdir(parents=True, exist_ok=True)
        atomic_write_json(out / "scaling.json", report)
        atomic_write_text(out / "scaling.md", scaling_markdown(report))
        plot_scaling(report, out / "scaling.png")
    return report


def point_count(quick: bool = False) -> int:
    """Points `run_scaling` measures (for a progress bar)."""
    plan = QUICK if quick else FULL
    return sum(len(s) for s in plan.sizes.values()) + len(controller_names())


def _summary(sweep: str, rows: list[dict[str, Any]], world: str) -> dict[str, Any]:
    quantity, linear = SWEEPS[sweep]
    sized = [r for r in rows if r["size"] is not None]
    exponent = fit_exponent([r["size"] for r in sized], [r["step_ms"] for r in sized])
    startup = fit_exponent([r["size"] for r in sized], [r["startup_s"] for r in sized])
    tail = sized[-2:]  # the two largest sizes, where fixed costs weigh least
    last = fit_exponent([r["size"] for r in tail], [r["step_ms"] for r in tail])
    return {
        "name": sweep,
        "quantity": quantity,
        "world": world,
        "linear_exponent": linear,
        "exponent": None if math.isnan(exponent) else exponent,
        "startup_exponent": None if math.isnan(startup) else startup,
        "tail_exponent": None if math.isnan(last) else last,
        "points": rows,
    }


def _world_name(sweep: str, plan: Plan) -> str:
    if sweep in ("flock", "squad"):
        return f"lattice {FLOCK_WORLD:g} x {FLOCK_WORLD:g}, walls"
    if sweep == "world":
        return "lattice S x S, walls (1 per 100 square units)"
    if sweep == "obstacles":
        side = lattice_side(max(plan.sizes["obstacles"]))
        return f"lattice {side:g} x {side:g}, no walls, one disc per cell"
    return f"lattice {CONTROLLER_WORLD:g} x {CONTROLLER_WORLD:g}, walls, {CONTROLLER_DISCS} discs"


def scaling_markdown(report: dict[str, Any]) -> str:
    """scaling.md: the exponents, then one table per sweep."""
    lines = [
        "| sweep | size | exponent (step) | step, two largest sizes | exponent (start-up) "
        "| linear in the work |",
        "|---|---|---|---|---|---|",
    ]
    for s in report["sweeps"]:
        lines.append(
            f"| {s['name']} | {s['quantity']} | {_num(s['exponent'])} "
            f"| {_num(s['tail_exponent'])} | {_num(s['startup_exponent'])} "
            f"| {_num(s['linear_exponent'])} |"
        )
    for s in report["sweeps"]:
        lines += [
            "",
            f"{s['name']}: {s['world']}",
            "",
            f"| {s['quantity']} | steps/s | step (ms) | start-up (s) | build (s) | first step (s) "
            "| parse (s) | walls | obstacles | boids | followers |",
            "|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        for r in s["points"]:
            label = r["controller"] if r["size"] is None else r["size"]
            lines.append(
                f"| {label} | {r['steps_per_second']:.0f} | {r['step_ms']:.3f} "
                f"| {r['startup_s']:.3f} | {r['build_s']:.3f} | {r['first_step_s']:.3f} "
                f"| {r['parse_s']:.3f} | {r['walls']} | {r['obstacles']} | {r['boids']} "
                f"| {r['followers']} |"
            )
    return "\n".join(lines) + "\n"


def _num(value: float | None) -> str:
    return "-" if value is None else f"{value:.2f}"
