"""`bench scaling`: the exponent fit, the generated sweep worlds, the outputs, and the
navigation-field shortcuts the sweeps led to (each the same answer as the long way)."""

from __future__ import annotations

import heapq
import json
import math
from pathlib import Path

import numpy as np
import pytest

from pathfollow.agents.controllers import controller_names
from pathfollow.base.geometry import Capsule, ConvexPolygon
from pathfollow.cli.main import main
from pathfollow.experiments.bench import loglog, scaling
from pathfollow.experiments.families import generate, reachable
from pathfollow.experiments.stress import draw_world
from pathfollow.model.scenario import Scenario, load_scenario, parse_scenario
from pathfollow.nav import distance_field
from pathfollow.nav.navfield import NavigationField, _repair
from pathfollow.nav.navgrid import MOVES, SQRT2, Grid, cell_centres
from pathfollow.sim.pinch import pinch_points

SIZE_SWEEPS = ("flock", "world", "obstacles", "squad")


def test_the_fit_recovers_a_known_exponent() -> None:
    sizes = [40.0, 80.0, 160.0, 320.0, 640.0, 1000.0]
    exact = [3e-4 * s**1.7 for s in sizes]
    assert loglog.fit_exponent(sizes, exact) == pytest.approx(1.7, abs=1e-9)
    wobble = [1.08, 0.93, 1.05, 0.97, 1.02, 0.96]  # +-8 % noise, as on a busy machine
    noisy = [c * w for c, w in zip(exact, wobble, strict=True)]
    assert loglog.fit_exponent(sizes, noisy) == pytest.approx(1.7, abs=0.05)
    slope, intercept = loglog.fit_line(sizes, exact)
    assert slope == pytest.approx(1.7) and math.exp(intercept) == pytest.approx(3e-4)
    # A size of 0 has no logarithm: it is left out of the fit, not an error.
    assert loglog.fit_exponent([0.0, *sizes], [1.0, *exact]) == pytest.approx(1.7)
    assert math.isnan(loglog.fit_exponent([5.0, 5.0], [1.0, 2.0]))


@pytest.mark.parametrize("side", [40, 80, 160])
def test_world_sweep_keeps_the_wall_density_and_the_player_reachable(side: int) -> None:
    scenario = parse_scenario(scaling.sweep_world("world", side, 10), f"lattice {side}")
    n = side // 10
    assert len(scenario.walls) == n * n - 2  # one per cell but the start's and the goal's
    density = len(scenario.walls) / (side * side)
    assert 0.85 * 0.01 <= density <= 0.01  # 1 per 100 square units, less two cells
    assert reachable(scenario)


def test_the_density_holds_at_the_largest_world() -> None:
    raw = scaling.sweep_world("world", 1000, 10)
    assert len(raw["walls"]) / 1000.0**2 == pytest.approx(0.01, rel=1e-3)


def test_obstacle_and_squad_worlds_are_legal_and_pinch_free() -> None:
    obstacles = parse_scenario(scaling.sweep_world("obstacles", 16, 10, 16), "discs")
    assert len(obstacles.obstacles) == 16 and not obstacles.walls
    assert pinch_points(obstacles, exact=False) == []
    squad = parse_scenario(scaling.sweep_world("squad", 64, 10), "squad")  # no overlaps
    assert len(squad.followers) == 64 and reachable(squad)
    mixed = parse_scenario(scaling.controller_world(10), "controllers")
    assert len(mixed.obstacles) == scaling.CONTROLLER_DISCS
    assert pinch_points(mixed, exact=False) == [] and reachable(mixed)


def test_bench_scaling_quick_writes_every_sweep(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    assert main(["bench", "scaling", "--quick", "--out", str(out)]) == 0
    assert "| sweep |" in capsys.readouterr().out
    report = json.loads((out / "scaling.json").read_text())
    sweeps = {s["name"]: s for s in report["sweeps"]}
    assert set(sweeps) == {*SIZE_SWEEPS, "controller"}
    for name in SIZE_SWEEPS:
        sweep = sweeps[name]
        assert isinstance(sweep["exponent"], float) and math.isfinite(sweep["exponent"])
        assert math.isfinite(sweep["startup_exponent"]) and math.isfinite(sweep["tail_exponent"])
        assert [p["size"] for p in sweep["points"]] == list(scaling.QUICK.sizes[name])
        for p in sweep["points"]:
            assert p["step_ms"] > 0 and p["steps_per_second"] == pytest.approx(1e3 / p["step_ms"])
            assert p["startup_s"] >= p["build_s"] > 0
    assert [p["controller"] for p in sweeps["controller"]["points"]] == controller_names()
    assert sweeps["world"]["points"][-1]["walls"] == 16 * 16 - 2
    assert (out / "scaling.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "exponent (step)" in (out / "scaling.md").read_text()


def test_quick_and_movingai_need_their_measurement(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    """In the deprecated `bench --speed`/`--scaling` form, as before it was deprecated."""
    assert main(["bench", "--quick"]) == 2
    assert "--quick applies to --speed and --scaling only" in capsys.readouterr().err
    assert main(["bench", "--scaling", "--movingai", str(tmp_path)]) == 2
    assert "--movingai applies to --speed only" in capsys.readouterr().err
    missing = tmp_path / "nowhere"
    assert main(["bench", "--speed", "--movingai", str(missing)]) == 2
    err = capsys.readouterr().err
    assert str(missing) in err and "not a directory" in err


# ---------------------------------------------------------------- the navigation field


def reference_field(free: np.ndarray, nx: int, ny: int, goal: int, cell: float) -> np.ndarray:
    """Dijkstra in plain Python over navgrid's moves: what every field must equal."""
    dist = np.full(nx * ny, np.inf)
    dist[goal] = 0.0
    heap = [(0.0, goal)]
    while heap:
        d, u = heapq.heappop(heap)
        if d > dist[u]:
            continue
        ux, uy = u % nx, u // nx
        for dx, dy in MOVES.tolist():
            vx, vy = ux + dx, uy + dy
            if not (0 <= vx < nx and 0 <= vy < ny) or not free[vy * nx + vx]:
                continue
            diagonal = dx != 0 and dy != 0
            if diagonal and not (free[uy * nx + vx] and free[vy * nx + ux]):
                continue
            nd = d + (SQRT2 if diagonal else 1.0) * cell
            if nd < dist[vy * nx + vx]:
                dist[vy * nx + vx] = nd
                heapq.heappush(heap, (nd, vy * nx + vx))
    return dist


def lattice_field() -> NavigationField:
    return NavigationField(
        parse_scenario(scaling.lattice_world(40.0), "lattice").level, clearance=0.5
    )


def test_the_field_and_its_repair_equal_a_fresh_search_bit_for_bit() -> None:
    rng = np.random.default_rng(7)
    nav = lattice_field()
    goal = (35.0, 35.0)
    static = nav.free
    live = nav.copy()
    for _ in range(12):  # moving blocks, as pf's live field sees obstacles' footprints
        free = static.copy().reshape(nav.ny, nav.nx)
        for _ in range(3):
            x, y = (int(v) for v in rng.integers(0, 80, 2))
            free[max(0, y - 2) : y + 3, max(0, x - 2) : x + 3] = False
        live.restrict(free.ravel())
        live.to(goal)
        g = live.nearest_free(goal)
        expected = reference_field(live.free, live.nx, live.ny, g, live.cell)
        assert live.dist.tobytes() == expected.tobytes()
        fresh = NavigationField.__new__(NavigationField)
        fresh.__dict__.update(live.__dict__)
        fresh._computed = None  # forget the field: a search from nothing
        fresh._goal_cell = -1
        fresh.to(goal)
        assert np.array_equal(fresh.next, live.next)
    assert nav.dist.tobytes() == np.full(nav.nx * nav.ny, np.inf).tobytes()  # untouched


def test_a_repair_that_disturbs_too_much_gives_up() -> None:
    nav = lattice_field()
    nav.to((35.0, 35.0))
    free = nav.free.copy().reshape(nav.ny, nav.nx)
    free[:, 30:34] = False  # a wall across the world: every cost behind it changes
    free[5, 30:34] = True  # bar one door
    dist, nxt = nav.dist.copy(), nav.next.copy()
    changed = np.flatnonzero(free.ravel() != nav.free)
    goal = nav.nearest_free((35.0, 35.0))
    assert not _repair(free.ravel(), changed, nav.nx, nav.ny, goal, nav.cell, dist, nxt, 100)


def test_the_field_is_sampled_as_numpy_samples_it() -> None:
    """`cost` and `cost_at` are one sampler: the cell's value plus the offset to its
    centre, as numpy computes it (np.hypot), inside the grid and clamped outside."""
    nav = lattice_field()
    nav.to((35.0, 35.0))
    points = np.random.default_rng(5).uniform(-2.0, 42.0, size=(20_000, 2))
    i = np.clip((points[:, 0] / nav.cell).astype(np.intp), 0, nav.nx - 1)
    j = np.clip((points[:, 1] / nav.cell).astype(np.intp), 0, nav.ny - 1)
    offset = np.hypot(points[:, 0] - (i + 0.5) * nav.cell, points[:, 1] - (j + 0.5) * nav.cell)
    expected = nav.dist[j * nav.nx + i] + offset
    assert nav.cost(points).tobytes() == expected.tobytes()
    scalar = np.array([nav.cost_at((float(x), float(y))) for x, y in points.tolist()])
    assert scalar.tobytes() == expected.tobytes()
    assert [nav.cell_of(tuple(q)) for q in points[:200].tolist()] == (j * nav.nx + i)[:200].tolist()


def nearest_free_scan(grid: Grid, p: tuple[float, float]) -> int:
    """p's cell if free, else the nearest free centre by a scan of every cell."""
    c = grid.cell_of(p)
    idx = np.flatnonzero(grid.free)
    if grid.free[c] or idx.size == 0:
        return c
    xs = (idx % grid.width + 0.5) * grid.cell
    ys = (idx // grid.width + 0.5) * grid.cell
    return int(idx[np.argmin((xs - p[0]) ** 2 + (ys - p[1]) ** 2)])


def test_nearest_free_is_the_grid_scan() -> None:
    """The windowed search finds the cell a scan of the whole grid finds."""
    rng = np.random.default_rng(3)
    nav = lattice_field()
    sparse = nav.copy()
    sparse.restrict(rng.random(nav.free.size) > 0.98)  # free cells far apart
    single = Grid(np.eye(1, 64, 40, dtype=bool).reshape(8, 8), 0.5)  # one free cell
    for grid in (nav.grid, sparse.grid, single, Grid(np.zeros((3, 4), dtype=bool), 0.5)):
        for _ in range(500):
            p = (float(rng.uniform(-3.0, 43.0)), float(rng.uniform(-3.0, 43.0)))
            assert grid.nearest_free(p) == nearest_free_scan(grid, p)
    assert sparse.nearest_free((20.0, 20.0)) == sparse.grid.nearest_free((20.0, 20.0))


# ---------------------------------------------------------------- the distance field


def reference_sdf(scenario: Scenario) -> np.ndarray:
    """The distance field as numpy built it before the compiled loops (the same code)."""

    def segment(
        px: np.ndarray, py: np.ndarray, a: tuple[float, float], b: tuple[float, float]
    ) -> np.ndarray:
        abx, aby = b[0] - a[0], b[1] - a[1]
        denom = abx * abx + aby * aby
        if denom <= 1e-24:
            return np.hypot(px - a[0], py - a[1])
        t = np.clip(((px - a[0]) * abx + (py - a[1]) * aby) / denom, 0.0, 1.0)
        return np.hypot(px - (a[0] + t * abx), py - (a[1] + t * aby))

    def polygon(
        px: np.ndarray, py: np.ndarray, verts: tuple[tuple[float, float], ...]
    ) -> np.ndarray:
        outside = np.full(px.shape, np.inf)
        inside = np.full(px.shape, -np.inf)
        for i in range(len(verts)):
            a, b = verts[i], verts[(i + 1) % len(verts)]
            outside = np.minimum(outside, segment(px, py, a, b))
            ex, ey = b[0] - a[0], b[1] - a[1]
            length = math.hypot(ex, ey)
            if length > 1e-12:
                inside = np.maximum(inside, ((px - a[0]) * ey - (py - a[1]) * ex) / length)
        return np.where(inside <= 0.0, inside, outside)

    w, h = scenario.size
    reach = distance_field.FIELD_RANGE
    cell = max(distance_field.TARGET_CELL, max(w, h) / (distance_field.MAX_NODES - 1))
    nx, ny = math.ceil(w / cell) + 1, math.ceil(h / cell) + 1
    px, py = np.meshgrid(np.arange(nx) * cell, np.arange(ny) * cell)
    field = np.minimum(np.minimum(np.minimum(px, w - px), np.minimum(py, h - py)), reach)
    for wall in scenario.walls:
        for piece in wall.pieces():
            x0, y0, x1, y1 = piece.bounds()
            i0, i1 = (
                max(0, math.floor((x0 - reach) / cell)),
                min(nx, math.ceil((x1 + reach) / cell) + 1),
            )
            j0, j1 = (
                max(0, math.floor((y0 - reach) / cell)),
                min(ny, math.ceil((y1 + reach) / cell) + 1),
            )
            if i0 >= i1 or j0 >= j1:
                continue
            wx, wy = px[j0:j1, i0:i1], py[j0:j1, i0:i1]
            if isinstance(piece, Capsule):
                d = segment(wx, wy, piece.a, piece.b) - piece.radius
            else:
                assert isinstance(piece, ConvexPolygon)
                d = polygon(wx, wy, piece.vertices)
            np.minimum(field[j0:j1, i0:i1], d, out=field[j0:j1, i0:i1])
    return field


def reference_sample(
    field: distance_field.DistanceField, x: np.ndarray, y: np.ndarray
) -> np.ndarray:
    """Bilinear interpolation of the field in numpy: what `sample` must equal."""
    ny, nx = field.values.shape
    fx = np.clip((x - field.origin[0]) / field.cell, 0.0, nx - 1.000001)
    fy = np.clip((y - field.origin[1]) / field.cell, 0.0, ny - 1.000001)
    ix, iy = fx.astype(np.intp), fy.astype(np.intp)
    tx, ty = fx - ix, fy - iy
    v = field.values
    top = v[iy, ix] * (1 - tx) + v[iy, ix + 1] * tx
    bottom = v[iy + 1, ix] * (1 - tx) + v[iy + 1, ix + 1] * tx
    result: np.ndarray = top * (1 - ty) + bottom * ty
    return result


def sdf_worlds() -> list[Scenario]:
    worlds = [load_scenario(name) for name in ("complex", "moving", "u_trap", "corridor")]
    worlds += [generate(family, 1, 3).scenario for family in ("clutter", "maze", "traps")]
    worlds += [draw_world(0, k).scenario for k in range(12)]  # polylines, turned boxes, polygons
    return [*worlds, parse_scenario(scaling.lattice_world(160.0), "lattice")]


def test_the_compiled_distance_field_is_numpys_bit_for_bit() -> None:
    rng = np.random.default_rng(11)
    for scenario in sdf_worlds():
        distance_field.clear_cache()
        field = distance_field.wall_distance_field(scenario.level)
        assert field.values.tobytes() == reference_sdf(scenario).tobytes(), scenario.name
        w, h = scenario.size
        x, y = rng.uniform(-2.0, w + 2.0, 5000), rng.uniform(-2.0, h + 2.0, 5000)
        x[:20], y[20:40] = -0.0, 0.0  # the clamp's edge, signed zeros included
        for xs, ys in ((x, y), cell_centres(scenario, 0.5)):
            fast, slow = field.sample(xs, ys), reference_sample(field, xs, ys)
            assert fast.shape == slow.shape and fast.tobytes() == slow.tobytes()
    with pytest.raises(IndexError, match="NaN"):
        field.sample(np.array([math.nan]), np.array([1.0]))  # a NaN coordinate
