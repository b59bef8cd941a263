"""`astar`: grid A* with dynamic replanning, string pulling and look-ahead following.

The comparator of the paper (Harsadi et al. 2021, Tables 2 and 3), built as a strong
game-AI baseline rather than a strawman:
- the occupancy grid (navgrid.py, cells `cell` = 0.5 units by default) holds the static
  walls and the *current* footprints of the moving obstacles, inflated by the follower
  radius;
- A* is 8-connected with diagonal cost sqrt(2), no corner cutting and the octile
  heuristic (Hart, Nilsson and Raphael 1968; the MovingAI convention);
- it replans when the path becomes blocked (a moving obstacle now covers a cell of the
  remaining path, or the next leg is out of sight), when the player leaves the goal
  cell, and every `REPLAN_S`;
- the cell path is smoothed by string pulling with the world's swept-disc line of sight
  (the "simple smoothing" of Botea, Mueller and Schaeffer, JoGD 1(1), 2004), and
  followed with look-ahead: the follower heads for the farthest smoothed waypoint it
  can see, at full speed.
When no path exists (the player or the follower boxed in by obstacles for a moment)
the follower heads straight for the player, as pure attraction would.
"""

from __future__ import annotations

import math
import time

import numpy as np

from pathfollow.agents.controllers.base import agent_points, seek
from pathfollow.agents.observation import Observation, Sensing
from pathfollow.base.geometry import Vec
from pathfollow.model.scenario import Scenario
from pathfollow.nav.level_change import LevelChange, free_after
from pathfollow.nav.navgrid import Grid, WorldGrid

DEFAULT_CELL = 0.5  # units
REPLAN_S = 0.5  # s between periodic replans
LOOK_AHEAD = 6  # smoothed waypoints checked for sight each decision


class AStarController:
    name = "astar"

    def __init__(self, cell: float = DEFAULT_CELL) -> None:
        self.cell = cell
        self.command: Vec = (0.0, 0.0)
        self.waypoints: list[Vec] = []
        self.replan_ms: list[float] = []  # wall-clock cost of every replan

    def reset(self, scenario: Scenario, follower: int, rng: np.random.Generator) -> None:
        me = scenario.followers[follower]
        self.grids = WorldGrid(scenario.level.at(0.0), self.cell, clearance=me.radius)
        self.max_speed = me.max_speed
        self.reach = me.radius  # units: a waypoint counts as passed
        self.waypoints = []
        self.path_cells = np.empty(0, dtype=np.int64)
        self.goal_cell = -1
        self.next_replan = 0.0
        self.command = (0.0, 0.0)
        self.replan_ms = []
        self.grid: Grid | None = None

    def debug(self) -> dict[str, Vec | None]:
        return {"waypoint": self.waypoints[0] if self.waypoints else None, "force": self.command}

    def planned_path(self, start: Vec) -> list[Vec]:
        """For drawing: from `start` along the waypoints still ahead."""
        return [start, *self.waypoints] if self.waypoints else []

    def level_changed(self, change: LevelChange) -> None:
        """The static walls changed: the grid's free cells are recomputed where the
        change reaches (`nav.level_change.free_after`), and the path is planned again."""
        grids = self.grids
        grids.static_free = free_after(change, grids.static_free, grids.cell, grids.clearance)
        grids.level = change.after
        self.grid = None  # replan at the next decision
        self.waypoints = []

    def act(self, obs: Observation) -> Vec:
        world = obs.sensing
        f, p = agent_points(obs)
        if world.clear_path(f, p):
            self.waypoints = []
            return self._toward(f, p)
        obstacles = [(float(x), float(y)) for x, y in obs.obstacles.tolist()]
        if self._needs_replan(obs.t, f, p, world, obstacles):
            self._replan(obs.t, f, p, world, obstacles)
        target = self._look_ahead(f, world)
        return self._toward(f, target if target is not None else p)

    # ------------------------------------------------------------------ planning

    def _needs_replan(self, t: float, f: Vec, p: Vec, world: Sensing, obstacles: list[Vec]) -> bool:
        if not self.waypoints or t >= self.next_replan or self.grid is None:
            return True
        if self.grid.cell_of(p) != self.goal_cell:
            return True
        if obstacles and self.path_cells.size:
            current = self.grids.grid(obstacles)  # what the obstacles cover now
            if not current.free[self.path_cells].all():
                return True
        return not world.clear_path(f, self.waypoints[0])

    def _replan(self, t: float, f: Vec, p: Vec, world: Sensing, obstacles: list[Vec]) -> None:
        t0 = time.perf_counter()
        grid = self.grids.grid(obstacles)
        start, goal = grid.nearest_free(f), grid.nearest_free(p)
        cells = grid.astar(start, goal)
        self.replan_ms.append((time.perf_counter() - t0) * 1e3)
        self.grid, self.goal_cell = grid, grid.cell_of(p)
        self.next_replan = t + REPLAN_S
        self.path_cells = cells
        self.waypoints = [*self._smooth(f, [grid.centre(int(c)) for c in cells[1:]], world), p]
        if cells.size == 0:
            self.waypoints = [p]

    def _smooth(self, f: Vec, points: list[Vec], world: Sensing) -> list[Vec]:
        """String pulling: from each anchor keep only the farthest point still in sight."""
        out: list[Vec] = []
        anchor, i = f, 0
        while i < len(points):
            j = len(points) - 1
            while j > i and not world.clear_path(anchor, points[j]):
                j -= 1
            out.append(points[j])
            anchor, i = points[j], j + 1
        return out

    def _look_ahead(self, f: Vec, world: Sensing) -> Vec | None:
        wps = self.waypoints
        while len(wps) > 1 and math.dist(f, wps[0]) <= self.reach:
            wps.pop(0)
        best = None
        for k in range(min(LOOK_AHEAD, len(wps)) - 1, -1, -1):
            if world.clear_path(f, wps[k]):
                best = k
                break
        if best is None:
            return wps[0] if wps else None
        del wps[:best]
        return wps[0]

    def _toward(self, f: Vec, target: Vec) -> Vec:
        self.command = seek(f, target, self.max_speed)
        return self.command
