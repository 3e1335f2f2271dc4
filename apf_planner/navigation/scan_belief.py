# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The lidar belief: without a map, the planning grid is a rolling window of what the scans saw.

With the scan source, no map and the grid function (navigation.function grid, or auto:
config/planner_config.uses_grid), the planning world is not the sphere world of the scan's
circles but a GridWorld (world/grid_world.py) of an occupancy belief, so that walls,
corridors and racks stay walls, corridors and racks.  Rules (pure functions of numpy arrays
and frozen dataclasses: a build may run in any thread or process):

1. **The window** (``advance``): a square of ``grid.window_size`` (m) at ``grid.resolution``,
   all UNKNOWN at first (grid_belief.rolling_window), centred on the robot at its first scan.
   It moves with the robot (grid_belief.shift_window: the cells it shares with the old one
   are kept exactly, those that come into view are UNKNOWN) when the robot is farther than
   SHIFT_FRACTION of its side from its centre along x or y: not at every step, since a moved
   window is a new frame and its field must be recomputed (rule 4), yet the robot always
   keeps at least a quarter of the side of known cells around it.  Its cells are bounded by
   WINDOW_MAX_CELLS (the parameter check refuses a larger window).
2. **The scans**: each scan, placed at its stamp's pose (the stamp rule of pose_history.py),
   is written in (grid_belief.integrate_scan: the cells its beams cross free, their hits
   occupied; the newest scan decides), the scans of one build oldest first.
3. **The planning grid** (``planning_grid``): the window with the markers' disks occupied
   (grid_world.with_disks, conservative), the cells beyond the workspace disk occupied (the
   safety check keeps the robot in it, so the plan must), and the cells that would make a
   kept-free point (the robot, the goal, the plan's head) not free set free, as the sphere
   world clears its circles off them: a point the planner starts from must be free in its
   world (the enclosed rule), while the real free space (the newest scan's shapes, the
   markers) still holds everything.  The world is unbounded (grid_world rule 1): beyond the
   window nothing is known, and unknown is free.
4. **The field** (``planning_world``): the goal's grid navigation function is recomputed
   only when the goal changed (no field for it), the window moved (another frame), the
   field's path from the robot is blocked in the new grid (fields/field_path.py, the blocked
   rule) or the plan stalled since the last build; else the new world keeps the field in
   use (a scan that changes nothing on the path costs no field).
5. **A goal beyond the window**: the window does not grow (its field's cost stays bounded by
   the window's cells, whatever the goal's distance).  The field seeds the window's free
   cells on the sides the goal lies beyond with their straight-line distance to it
   (grid_navigation rule 2): beyond the window nothing is known, and unknown is free, so
   the straight line is the optimist's shortest path there, as it is inside the window
   through unknown cells.  As the robot goes, the window moves with it (rule 1) and the
   field is recomputed (rule 4) until the goal comes into the window.  A goal on an
   occupied cell of the window is refused by the covered rule (the real free space), as
   with the sphere world.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Optional, Tuple

import numpy as np

from ..fields.field_path import field_blocked, same_frame
from ..fields.grid_kernel import keep_navigation_field, navigation_field
from ..world.grid_belief import HALF_DIAGONAL, integrate_scan, rolling_window, shift_window
from ..world.grid_world import disk_cells, with_disks
from ..world.occupancy import FREE, OccupancyGrid, OCCUPIED

#: The default window side (m): a TurtleBot3's LDS-01 sees 3.5 m, so a 12 m window holds
#: everything the scans saw within 6 m (at least 3 m behind the robot when it moves: rule 1)
#: in 240 x 240 cells at 0.05 m (57 600 cells: a field in about 0.06 s here).
WINDOW_SIZE = 12.0
#: The window's cell budget: a field costs about 1 s per 10^6 cells here, and the window is
#: rebuilt as it moves (rule 4); a larger window is refused by the parameter check.
WINDOW_MAX_CELLS = 1_000_000
#: The window moves when the robot is farther than this fraction of its side from its
#: centre along an axis (rule 1): a field every quarter side of travel at most.
SHIFT_FRACTION = 0.25
#: A kept-free point's cells are cleared this many cells beyond the body's reach (rule 3),
#: so that it is free by more than the grid's conservative margin (grid_world rule 2).
KEEP_FREE_CELLS = 1.0


def window_cells(size: float, resolution: float) -> int:
    """Return the cells of a window of side ``size`` (m) at ``resolution`` (m) (rule 1)."""
    side = max(2, int(math.ceil(size / resolution)))
    return side * side


@dataclass(frozen=True)
class ScanBeams:
    """One scan's beams as the belief takes them (rule 2): a snapshot, picklable."""

    sensor: Tuple[float, float, float]  # the sensor's x, y (m) and yaw (rad) at the scan
    angles: np.ndarray  # beam angles (rad) in the sensor's frame
    ranges: np.ndarray  # as received (grid_belief.integrate_scan reads them: rule 3)
    range_min: float
    range_max: float


@dataclass(frozen=True)
class BeliefInputs:
    """What the belief's next planning world is built from (a snapshot, picklable)."""

    window: Optional[OccupancyGrid]  # the belief so far, None before the first build
    size: float  # grid.window_size (m)
    scans: tuple  # the ScanBeams not yet written in, oldest first
    field: Optional[object]  # the GridNavigationFunction in use for this goal, or None
    stalled: bool  # the plan stalled since the last build: the field is recomputed
    position: Optional[Tuple[float, float]]  # the robot's, or None


def advance(window: Optional[OccupancyGrid], size: float, resolution: float, position,
            scans=()) -> OccupancyGrid:
    """Return the window made, moved to ``position`` (rule 1) and with ``scans`` written in."""
    if window is None:
        window = rolling_window(position, size, resolution)
    elif position is not None:
        height, width = window.shape
        centre = np.asarray(window.origin) + 0.5 * resolution * np.array([width, height])
        offset = np.abs(np.asarray(position, dtype=float) - centre)
        if np.any(offset > SHIFT_FRACTION * resolution * np.array([width, height])):
            window = shift_window(window, position)
    for scan in scans:
        window = integrate_scan(window, scan.sensor, scan.angles, scan.ranges, scan.range_min,
                                scan.range_max)
    return window


def planning_grid(window: OccupancyGrid, robot_radius: float, workspace_center,
                  workspace_radius: float, centers, radii, keep_free=()) -> OccupancyGrid:
    """Return the window with the markers and the workspace's outside occupied (rule 3)."""
    grid = with_disks(window, centers, radii)
    res = float(grid.resolution)
    height, width = grid.shape
    data = grid.data.copy()
    centre = np.asarray(workspace_center, dtype=float)
    corners = np.asarray(grid.origin) + res * np.array([[0, 0], [width, 0], [0, height],
                                                        [width, height]])
    inner = workspace_radius - HALF_DIAGONAL * res
    if np.hypot(*(corners - centre).T).max() > inner:  # part of the window lies outside
        xs = grid.origin[0] + (np.arange(width) + 0.5) * res
        ys = grid.origin[1] + (np.arange(height) + 0.5) * res
        data[np.hypot(xs[None, :] - centre[0], ys[:, None] - centre[1]) > inner] = OCCUPIED
    if len(keep_free):
        # disk_cells: the cells whose centre lies within r + half a diagonal of the point
        rows, cols = disk_cells(grid, keep_free, np.full(len(keep_free), robot_radius
                                                         + KEEP_FREE_CELLS * res))
        near = data[rows, cols]
        data[rows, cols] = np.where(near > FREE, FREE, near)
    return OccupancyGrid(data, res, grid.origin)


def planning_world(inputs: BeliefInputs, config, goal, centers, radii, keep_free=()) -> tuple:
    """
    Return (window, GridWorld, whether its field was computed) of a build (rules 1-4).

    ``config`` is the PlannerConfig (grid.*, robot_radius, workspace); ``goal`` (or None);
    ``centers``, ``radii`` the markers' disks; ``keep_free`` the points of rule 3.
    """
    position = inputs.position
    window = advance(inputs.window, inputs.size, config.grid_resolution,
                     position if position is not None else config.workspace_center,
                     inputs.scans)
    grid = planning_grid(window, config.robot_radius, config.workspace_center,
                         config.workspace_radius, centers, radii, keep_free)
    world = config.grid_world(grid, bounded=False)
    if goal is None:
        return window, world, False
    old = inputs.field
    keep = (old is not None and not inputs.stalled and position is not None
            and np.array_equal(old.goal, np.asarray(goal, dtype=float))
            and same_frame(old, world) and not field_blocked(old, world, position))
    if keep:
        keep_navigation_field(world, old)  # the field in use still leads there (rule 4)
        return window, world, False
    navigation_field(world, goal)  # computed here, beside the loop: in the world's cache
    return window, world, True
