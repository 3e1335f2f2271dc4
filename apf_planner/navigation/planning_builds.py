# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The planning-world builds: a snapshot of the world model's inputs made into a planning world.

Pure functions of picklable snapshots (BuildInputs), so that a build runs beside the control
loop, in the worker thread or process (ros/background.py); the world model (world_model.py)
takes the result at install (its freshness rule).  Three builds, by the snapshot: the sphere
world of the circles (world/builder.py, the scan memory's groups added), the map's grid with
the circles occupied (the map rule of world_model.py), the lidar belief's grid (the belief
rule: scan_belief.py).

The same-grid rule.  A build whose planning grid (the map with the kept circles occupied,
``planning_grid``: cheap) is the grid of the GridWorld in use, with the same parameters,
takes that world and its fields (``reused_grid_world``) instead of computing them again
(``grid_planning_world``: the distance transform and the field's Dijkstra, seconds on a large
map): a re-sent scan or marker set whose circles occupy the same cells costs no field.  Any
other change of the grid builds a new world and field; until one is installed the robot
plans on the last world (its real free space, the safety check's, is always the newest), and
a new goal or map holds in planning (navigator.py's planning rule).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

from ..config.planner_config import PlannerConfig
from ..fields.grid_kernel import has_navigation_field, navigation_field
from ..perception.scan_memory import ScanMemory
from ..world.builder import build_sphere_world, SphereWorld
from ..world.grid_world import GridWorld, with_disks
from ..world.occupancy import OccupancyGrid
from ..world.world import Pocket
from . import scan_belief

#: A circle is left out of the map's planning grid when a kept-free point lies within this
#: many cells of the body's reach (the cells it occupies reach half a diagonal beyond it).
KEEP_FREE_CELLS = 2.0


@dataclass(frozen=True)
class BuildInputs:
    """A snapshot of what one planning world is built from (WorldModel.inputs)."""

    config: PlannerConfig
    centers: np.ndarray
    radii: np.ndarray
    keep_free: Tuple
    route: Optional[Tuple]
    memory: ScanMemory  # a copy: the build changes it, the model takes it at install
    forget: Optional[tuple]  # the newest scan (or None) and its beams, for the memory
    remember: bool
    scan_span: Tuple[int, int]
    epoch: int
    number: int
    grid: Optional[OccupancyGrid] = None  # the map, when the planning world is a grid
    goal: Optional[Tuple[float, float]] = None
    previous: Optional[GridWorld] = None  # the grid world in use (the same-grid rule)
    belief: Optional[scan_belief.BeliefInputs] = None  # the belief rule's, when it applies


@dataclass(frozen=True)
class BuiltWorld:
    """A planning world built from a BuildInputs, and the memory after it."""

    world: object  # a sphere World or a GridWorld
    pocket: Optional[Pocket]
    sphere_world: Optional[SphereWorld]  # None for a GridWorld
    memory: ScanMemory
    forgot: Optional[tuple]
    epoch: int
    number: int
    belief: Optional[OccupancyGrid] = None  # the belief rule's window after the build
    field_built: bool = False  # a navigation function was computed in the build


def build_planning_world(inputs: BuildInputs) -> BuiltWorld:
    """
    Build the planning world of a snapshot (a pure function: any thread may run it).

    The memory forgets what the newest scan sees through (the newest-scan rule), adds the
    groups it may use (the use rule), the circles become a sphere world (world/builder.py)
    with the kept-free points cleared, and the new world's scan groups are remembered.
    """
    config, memory = inputs.config, inputs.memory
    if inputs.belief is not None:
        return _belief_world(inputs)
    if inputs.grid is not None:
        return _grid_world(inputs)
    if inputs.forget is not None and len(memory):
        scan, beams = inputs.forget
        memory.forget_unseen(scan.points if scan is not None else None, beams,
                             config.robot_radius)
    centers, radii = inputs.centers, inputs.radii
    if inputs.route is not None:
        centers, radii = memory.added_to(centers, radii, inputs.keep_free,
                                         config.robot_radius)
    built = build_sphere_world(config.workspace_center, config.workspace_radius, centers,
                               radii, config.robot_radius, keep_free=list(inputs.keep_free),
                               clear_keep_free=True, route=inputs.route)
    if inputs.remember:
        memory.remember(built, *inputs.scan_span)
    return BuiltWorld(built.world, built.pocket, built, memory, inputs.forget, inputs.epoch,
                      inputs.number)


def planning_grid(inputs: BuildInputs) -> OccupancyGrid:
    """
    Return the map's planning grid: the map with the circles occupied (the map rule; cheap).

    A circle that would cover a kept-free point (the robot, the goal, the plan's head: the
    body at it would come within KEEP_FREE_CELLS cells of the circle) is left out, as the
    sphere world clears them; the real free space still holds it.
    """
    config = inputs.config
    centers, radii = inputs.centers, inputs.radii
    if radii.size and inputs.keep_free:
        keep = np.ones(radii.size, dtype=bool)
        for point in inputs.keep_free:
            reach = radii + config.robot_radius + KEEP_FREE_CELLS * config.grid_resolution
            keep &= np.hypot(*(centers - np.asarray(point, float)).T) > reach
        centers, radii = centers[keep], radii[keep]
    return with_disks(inputs.grid, centers, radii)


def grid_planning_world(config: PlannerConfig, grid: OccupancyGrid, goal) -> GridWorld:
    """
    Return the GridWorld of a planning grid with the goal's field in its cache (the heavy part).

    A pure function of picklable arguments (arrays and a dataclass), so that it can run in
    another process: the world and its field come back in the result.  No field for a goal
    the body at it would touch (the stop rules say so first).
    """
    world = config.grid_world(grid)
    if goal is not None and world.is_free(goal):
        navigation_field(world, goal)  # computed here, beside the loop: in the cache
    return world


def reused_grid_world(inputs: BuildInputs, grid: OccupancyGrid) -> Optional[GridWorld]:
    """
    Return the grid world in use if ``grid`` is its grid and it holds the field (same-grid rule).

    Its parameters must be those the config gives, and it must hold the goal's field (or
    need none: no goal, or a goal it calls not free), else None.
    """
    world = inputs.previous
    if world is None or world.grid.resolution != grid.resolution \
            or not np.array_equal(world.grid.origin, grid.origin) \
            or not np.array_equal(world.grid.data, grid.data):
        return None
    if any(getattr(world, name) != value
           for name, value in inputs.config.grid_parameters().items()):
        return None
    goal = inputs.goal
    if goal is not None and not has_navigation_field(world, goal) and world.is_free(goal):
        return None
    return world


def grid_built(inputs: BuildInputs, world: GridWorld) -> BuiltWorld:
    """Return the BuiltWorld of a snapshot's grid world (the memory passes through)."""
    return BuiltWorld(world, None, None, inputs.memory, inputs.forget, inputs.epoch,
                      inputs.number)


def _grid_world(inputs: BuildInputs) -> BuiltWorld:
    """Build the map's GridWorld with the circles occupied, and the goal's field (the map rule)."""
    grid = planning_grid(inputs)
    world = reused_grid_world(inputs, grid)
    if world is None:
        world = grid_planning_world(inputs.config, grid, inputs.goal)
    return grid_built(inputs, world)


def _belief_world(inputs: BuildInputs) -> BuiltWorld:
    """Build the lidar belief's GridWorld and its field (the belief rule: scan_belief.py)."""
    window, world, computed = scan_belief.planning_world(
        inputs.belief, inputs.config, inputs.goal, inputs.centers, inputs.radii,
        inputs.keep_free)
    return BuiltWorld(world, None, None, inputs.memory, inputs.forget, inputs.epoch,
                      inputs.number, window, computed)
