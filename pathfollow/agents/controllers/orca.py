"""`astar-orca`: global A* with ORCA local avoidance, the game-engine follower.

Unity's NavMesh agents, Godot's NavigationAgent and Recast/Detour all plan a global
path and then pick a velocity near it that avoids moving things for a time horizon,
with velocity obstacles. The reference for that local step is ORCA, optimal
reciprocal collision avoidance (van den Berg, Guy, Lin and Manocha, "Reciprocal
n-body collision avoidance", ISRR 2009), in its reference implementation RVO2. We use
RVO2 itself through the PyPI binding `pyrvo` (C++ RVO2 2.0 under pybind11; optional
extra `pathfollow[orca]`), not an imitation of it.

Each decision:
1. the `astar` controller (astar.py: replanning grid A*, string pulling, look-ahead)
   gives the preferred velocity;
2. the RVO2 simulator holds the follower as one agent and every moving obstacle as a
   neighbouring agent placed at its position with its scripted velocity (and that as
   its preferred velocity); the static walls and the world's boundary are RVO2
   obstacles, polygons in counter-clockwise order, processed once per episode;
3. one `do_step` solves ORCA's linear program, and the follower's new velocity is the
   command.

Parameters (RVO2's examples scaled to our units). The examples use agents of radius
1.5-2 moving at 2 units/s with neighbour distance 15, 10 neighbours and time horizons
of 5-10 s. Our follower has radius 0.5 and moves at 5 units/s:
- NEIGHBOUR_DIST = 5 units (15 x 1/3, the radius ratio): an obstacle at 5 units/s
  closing at 10 units/s is seen 0.5 s ahead;
- MAX_NEIGHBOURS = 10, as in the examples;
- TIME_HORIZON = 2 s for agents: the examples' horizon in "own radii per speed" (5 s at
  r/v = 1 s) is 0.5 s for us, which reacts too late to an obstacle crossing at 3
  units/s; 2 s is the shortest that kept the corridor test free of contacts;
- TIME_HORIZON_OBST = 0.5 s for walls (5 x r/v): walls are already avoided by the A*
  path, and a long wall horizon only slows the follower beside walls;
- the follower's ORCA radius is its radius + RADIUS_MARGIN (0.05 units); an obstacle
  agent's radius is its bounding circle (a box's half-diagonal), so a box is avoided as
  a disc, conservatively.

Known limits, by the method: ORCA is reciprocal: it assumes every agent takes half of
the avoidance, and the scripted obstacles take none (they are reset onto their scripts
every decision). ORCA allows small overlaps when its linear program is infeasible (the
crowded centre of the Circle example). Squad mates are not ORCA agents.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from pathfollow.agents.controllers.astar import AStarController
from pathfollow.agents.observation import Observation
from pathfollow.base.geometry import Capsule, Piece, Vec
from pathfollow.model.level import Level
from pathfollow.model.scenario import Scenario
from pathfollow.model.substeps import BOUNDARY_RADIUS
from pathfollow.nav.level_change import LevelChange

NEIGHBOUR_DIST = 5.0  # units
MAX_NEIGHBOURS = 10  # agents
TIME_HORIZON = 2.0  # s, for other agents
TIME_HORIZON_OBST = 0.5  # s, for static obstacles
RADIUS_MARGIN = 0.05  # units added to the follower's radius
CAP_SIDES = 8  # polygon vertices per half circle of a capsule's end


def capsule_polygon(piece: Capsule, sides: int = CAP_SIDES) -> list[Vec]:
    """A convex polygon containing the capsule (its ends' circles circumscribed),
    counter-clockwise."""
    (ax, ay), (bx, by), r = piece.a, piece.b, piece.radius
    angle = math.atan2(by - ay, bx - ax)
    reach = r / math.cos(math.pi / (2 * sides))  # circumscribe each arc's chords
    points: list[Vec] = []
    for (cx, cy), start in (((bx, by), angle - math.pi / 2), ((ax, ay), angle + math.pi / 2)):
        for k in range(sides + 1):
            a = start + math.pi * k / sides
            points.append((cx + reach * math.cos(a), cy + reach * math.sin(a)))
    return points


def piece_polygon(piece: Piece) -> list[Vec]:
    return capsule_polygon(piece) if isinstance(piece, Capsule) else list(piece.vertices)


def boundary_polygons(size: Vec) -> list[list[Vec]]:
    """The world's implicit boundary walls, as four counter-clockwise rectangles."""
    w, h, t = size[0], size[1], BOUNDARY_RADIUS

    def box(x0: float, y0: float, x1: float, y1: float) -> list[Vec]:
        return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]

    return [
        box(-t, -t, w + t, 0.0),
        box(-t, h, w + t, h + t),
        box(-t, 0, 0, h),
        box(w, 0, w + t, h),
    ]


class OrcaController:
    name = "astar-orca"

    def __init__(self) -> None:
        self.planner = AStarController()
        self.command: Vec = (0.0, 0.0)

    def reset(self, scenario: Scenario, follower: int, rng: np.random.Generator) -> None:
        self.planner.reset(scenario, follower, rng)
        self.scenario, self.follower = scenario, follower
        self.sim = self._simulator(scenario.level.at(0.0))
        me = scenario.followers[follower]
        self.max_speed = me.max_speed  # units/s
        self.command = (0.0, 0.0)

    def planned_path(self, start: Vec) -> list[Vec]:
        """For drawing: its A* planner's path."""
        return self.planner.planned_path(start)

    def level_changed(self, change: LevelChange) -> None:
        """The static walls changed: the planner replans over them, and the RVO2
        simulator is built again with the new walls (RVO2 cannot remove an obstacle)."""
        self.planner.level_changed(change)
        self.sim = self._simulator(change.after)

    def _simulator(self, level: Level) -> Any:
        """An RVO2 simulator of this follower, the obstacles, its squad mates and the
        walls of `level` (its agents are placed from each observation)."""
        import pyrvo

        scenario, follower = self.scenario, self.follower
        me = scenario.followers[follower]
        sim = pyrvo.RVOSimulator()
        sim.set_time_step(scenario.dt)
        sim.add_agent(
            list(me.position),
            NEIGHBOUR_DIST,
            MAX_NEIGHBOURS,
            TIME_HORIZON,
            TIME_HORIZON_OBST,
            me.radius + RADIUS_MARGIN,
            me.max_speed,
        )
        for ob in scenario.level.obstacles:
            sim.add_agent(
                list(ob.start),
                NEIGHBOUR_DIST,
                0,  # obstacle agents heed nobody: they follow their scripts
                TIME_HORIZON,
                TIME_HORIZON_OBST,
                ob.shape.bounding_radius,
                max(ob.speed, 1e-6),
            )
        # Squad mates are agents too (they heed nobody here: their own controllers
        # steer them), placed from the observation's `others` each step.
        self.mates = [f for k, f in enumerate(scenario.followers) if k != follower]
        for mate in self.mates:
            sim.add_agent(
                list(mate.position),
                NEIGHBOUR_DIST,
                0,
                TIME_HORIZON,
                TIME_HORIZON_OBST,
                mate.radius,
                mate.max_speed,
            )
        for _, piece in level.wall_pieces():
            sim.add_obstacle([list(v) for v in piece_polygon(piece)])
        for polygon in boundary_polygons(level.size):
            sim.add_obstacle([list(v) for v in polygon])
        sim.process_obstacles()
        return sim

    def debug(self) -> dict[str, Vec | None]:
        hints = self.planner.debug()
        return {"waypoint": hints.get("waypoint"), "force": self.command}

    def act(self, obs: Observation) -> Vec:
        preferred = self.planner.act(obs)
        sim = self.sim
        sim.set_agent_position(0, [float(obs.follower[0]), float(obs.follower[1])])
        sim.set_agent_velocity(
            0, [float(obs.follower_velocity[0]), float(obs.follower_velocity[1])]
        )
        sim.set_agent_pref_velocity(0, [float(preferred[0]), float(preferred[1])])
        for i, (p, v) in enumerate(zip(obs.obstacles, obs.obstacle_velocities, strict=True)):
            velocity = [float(v[0]), float(v[1])]
            sim.set_agent_position(i + 1, [float(p[0]), float(p[1])])
            sim.set_agent_velocity(i + 1, velocity)
            sim.set_agent_pref_velocity(i + 1, velocity)
        first_mate = 1 + len(obs.obstacles)
        for k, p in enumerate(obs.others):
            sim.set_agent_position(first_mate + k, [float(p[0]), float(p[1])])
            sim.set_agent_velocity(first_mate + k, [0.0, 0.0])
            sim.set_agent_pref_velocity(first_mate + k, [0.0, 0.0])
        sim.do_step()
        chosen = sim.get_agent_velocity(0)
        vx, vy = float(chosen.x), float(chosen.y)
        speed = math.hypot(vx, vy)
        if speed > self.max_speed:  # RVO2 computes in single precision: 5.00000003
            vx, vy = vx * self.max_speed / speed, vy * self.max_speed / speed
        self.command = (vx, vy)
        return self.command
