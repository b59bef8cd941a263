"""A level's walls changing at run time: the patched distance field, the grids and each
controller's plans equal what a build for the new level from scratch gives."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from pathfollow.agents.controllers import make_controller
from pathfollow.episode.runner import Episode
from pathfollow.model.level import Level
from pathfollow.model.scenario import BoxWall, load_scenario
from pathfollow.nav import distance_field
from pathfollow.nav.level_change import free_after, level_change
from pathfollow.nav.navfield import NavigationField
from pathfollow.nav.navgrid import WorldGrid, static_grid

DOOR = BoxWall((20.0, 20.0), (1.0, 6.0))


def _levels() -> tuple[Level, Level]:
    level = load_scenario("complex").level
    return level, dataclasses.replace(level, walls=(*level.walls, DOOR))


@pytest.mark.parametrize("shut", [True, False], ids=["wall added", "wall removed"])
def test_patched_field_and_grid_equal_a_fresh_build(shut: bool) -> None:
    before, after = _levels() if shut else _levels()[::-1]
    distance_field.clear_cache()
    grid = static_grid(before, 0.5, 0.5)
    change = level_change(before, after)
    assert change.walls_changed
    free = free_after(change, grid.free, 0.5, 0.5)
    assert (free != grid.free).sum() > 0  # the door is on free ground: cells flip
    patched = change.field.values
    distance_field.clear_cache()
    assert np.array_equal(patched, distance_field.wall_distance_field(after).values)
    assert np.array_equal(free, static_grid(after, 0.5, 0.5).free)


def test_no_change_touches_nothing() -> None:
    before, _ = _levels()
    change = level_change(before, before)
    assert not change.walls_changed
    free = static_grid(before, 0.5, 0.5).free
    assert free_after(change, free, 0.5, 0.5) is free


@pytest.mark.parametrize("name", ["pf", "dpc", "astar"])
def test_each_planner_matches_one_built_for_the_new_level(name: str) -> None:
    scenario = load_scenario("complex")
    before, after = _levels()
    ctrl = make_controller(name)
    ctrl.reset(scenario, 0, np.random.default_rng(0))
    goal = scenario.player.position
    fresh: NavigationField | WorldGrid
    if name == "astar":
        ctrl.level_changed(level_change(before, after))  # type: ignore[attr-defined]
        fresh = WorldGrid(after, ctrl.grids.cell, ctrl.grids.clearance)  # type: ignore[attr-defined]
        assert np.array_equal(ctrl.grids.static_free, fresh.static_free)  # type: ignore[attr-defined]
        return
    nav = ctrl.nav  # type: ignore[attr-defined]
    nav.to(goal)  # a field computed before the change is repaired, not searched again
    ctrl.level_changed(level_change(before, after))  # type: ignore[attr-defined]
    nav.to(goal)
    fresh = NavigationField(after, clearance=scenario.followers[0].radius, cell=nav.cell)
    fresh.to(goal)
    assert np.array_equal(nav.free, fresh.free)
    assert np.array_equal(nav.dist, fresh.dist)
    old = NavigationField(before, clearance=scenario.followers[0].radius, cell=nav.cell)
    old.to(goal)
    assert not np.array_equal(fresh.dist, old.dist)  # the door lengthens some paths


def test_episode_tells_the_flock_and_each_controller_once() -> None:
    scenario = load_scenario("complex")
    ep = Episode.start(scenario, ["pf"], seed=0)
    _before, after = _levels()
    ep.change_level(after)
    assert ep.level == after and ep.level_changes == 1
    assert np.array_equal(ep.flock.field.values, distance_field.wall_distance_field(after).values)
    ep.step()
    assert ep.world.steps == 1


def test_a_level_change_that_resizes_the_world_is_refused() -> None:
    before, _ = _levels()
    bigger = dataclasses.replace(before, size=(before.size[0] + 10.0, before.size[1]))
    with pytest.raises(ValueError, match="keeps the world's size"):
        level_change(before, bigger)
