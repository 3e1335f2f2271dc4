# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The grid world: an occupancy-grid belief as the planner's world, and its real free space.

``GridWorld`` stands where a sphere ``World`` (world.py) stands for the planner and the
rollout: the same ``robot_radius``, ``clearance(q)``, ``is_free(q)`` and ``check_free(name, q)``;
``GridFreeSpace`` stands where ``FreeSpace`` (free_space.py) stands for the safety check.
Rules:

1. **Obstacles**: the cells that grid_belief.occupied_mask calls obstacles (at least
   ``occupied_thresh_percent``; UNKNOWN free unless ``unknown_is_free`` is False), taken as
   squares: they are the real shapes.  A ``bounded`` world (the default: with a map the
   workspace is the map) is closed by a ring of obstacle cells just beyond its edge, so
   that no plan and no step leaves the grid; an unbounded one (a rolling window) has no
   edge: beyond it nothing is known, so nothing is there.
2. **Clearance of the body** (``GridFreeSpace.clearance``, the safety check's):

       clearance(q) = |q - c*| - resolution * sqrt(2)/2 - robot_radius

   with c* the nearest obstacle cell's centre (a k-d tree of the obstacle cells that have a
   free 4-neighbour: the nearest obstacle centre to a point outside every obstacle square is
   such a cell), and |q - c*| taken as 0 for a point inside an obstacle cell.  Every point of
   a square lies within half its diagonal of its centre, so this is a lower bound of the
   distance from the body to the nearest square: conservative by at most half a cell
   diagonal (0.035 m at 0.05 m cells), never optimistic.  +inf with no obstacle at all.
3. **Clearance field** (``clearance``, the planner's): grid_belief.clearance_field of the
   obstacles (of rule 1, the ring included): at each cell centre the same bound as rule 2
   before the robot radius; the free cells (``free``) are those whose centre is clear of
   the robot's body by rule 2.  The grid kernel interpolates it (fields/grid_kernel.py).
4. ``num_obstacles`` is 0: a grid has no disks, so the sphere world's automatic k (and its
   pocket and kick rules) do not apply.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Optional

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree

from .free_space import FreeSpace
from .grid_belief import clearance_field, HALF_DIAGONAL, occupied_mask, OCCUPIED_THRESH_PERCENT
from .occupancy import FREE, OCCUPIED, OccupancyGrid
from .world import InvalidWorldError, World


def _ringed(mask: np.ndarray, bounded: bool) -> np.ndarray:
    """Return the obstacle mask padded by one cell: obstacles if ``bounded`` (rule 1)."""
    return np.pad(np.asarray(mask, dtype=bool), 1, constant_values=bool(bounded))


class GridFreeSpace:
    """The real shapes of an obstacle mask (squares), grown by the robot radius (rule 2)."""

    def __init__(self, mask, resolution: float, origin, robot_radius: float = 0.0,
                 bounded: bool = True) -> None:
        """Index the obstacle cells of ``mask`` (row 0 at the smallest y, as OccupancyGrid)."""
        self.resolution = float(resolution)
        self.robot_radius = float(robot_radius)
        self._ringed = _ringed(mask, bounded)
        self._origin = np.asarray(origin, dtype=float).reshape(2) - self.resolution  # ringed
        eroded = ndimage.binary_erosion(np.pad(self._ringed, 1, constant_values=False))
        edge = self._ringed & ~eroded[1:-1, 1:-1]
        cells = np.argwhere(edge)
        self._centres = self._origin + (cells[:, ::-1] + 0.5) * self.resolution
        self._tree = cKDTree(self._centres) if len(cells) else None
        self._margin = HALF_DIAGONAL * self.resolution + self.robot_radius

    @property
    def num_shapes(self) -> int:
        """Return the number of obstacle cells indexed (those with a free 4-neighbour)."""
        return len(self._centres)

    def _inside(self, x: float, y: float) -> bool:
        """Return whether (x, y) lies in an obstacle cell (of the ringed mask)."""
        col = math.floor((x - self._origin[0]) / self.resolution)
        row = math.floor((y - self._origin[1]) / self.resolution)
        height, width = self._ringed.shape
        if not (0 <= row < height and 0 <= col < width):
            return bool(self._ringed[0, 0])  # beyond the ring: outside a bounded world
        return bool(self._ringed[row, col])

    def clearance(self, x: float, y: float) -> float:
        """Return rule 2's lower bound (m) of the body's distance to the nearest square."""
        if self._tree is None:
            return math.inf
        distance = 0.0 if self._inside(x, y) else float(self._tree.query((x, y))[0])
        return distance - self._margin

    def clearances(self, points) -> np.ndarray:
        """Return ``clearance`` of each point (N, 2), vectorised."""
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        if self._tree is None:
            return np.full(len(points), math.inf)
        distance = self._tree.query(points)[0]
        cells = np.floor((points - self._origin) / self.resolution).astype(np.int64)
        height, width = self._ringed.shape
        on = ((cells[:, 1] >= 0) & (cells[:, 1] < height)
              & (cells[:, 0] >= 0) & (cells[:, 0] < width))
        inside = np.full(len(points), bool(self._ringed[0, 0]))
        inside[on] = self._ringed[cells[on, 1], cells[on, 0]]
        return np.where(inside, 0.0, distance) - self._margin

    def is_free(self, x: float, y: float) -> bool:
        """Return True when the robot centred at (x, y) touches no obstacle square."""
        return self.clearance(x, y) > 0.0


@dataclass(frozen=True)
class GridWorld:
    """
    An occupancy-grid belief as the planner's world (the module's rules).

    Attributes
    ----------
    grid:
        The belief (OccupancyGrid: a map, what the lidar saw, or both).
    robot_radius:
        Radius of the robot (m).
    occupied_thresh_percent, unknown_is_free:
        Rule 1 (grid_belief.occupied_mask).
    bounded:
        Whether the grid's edge is a wall (rule 1).
    wall_cost_distance, wall_cost_gain, connectivity:
        The grid navigation function's (fields/grid_navigation.py rule 1).

    """

    grid: OccupancyGrid
    robot_radius: float = 0.0
    occupied_thresh_percent: int = OCCUPIED_THRESH_PERCENT
    unknown_is_free: bool = True
    bounded: bool = True
    wall_cost_distance: float = 0.3
    wall_cost_gain: float = 2.0
    connectivity: int = 16
    #: Fields built on this world, by the fields layer (fields/grid_kernel.py): a world is
    #: immutable, so what is built from it stays valid; ``updated`` may share them.
    cache: dict = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        """Derive the obstacles, the clearance field, the free cells and the free space."""
        res = float(self.grid.resolution)
        if not (math.isfinite(res) and res > 0.0):
            raise InvalidWorldError(f'the grid resolution must be a positive number, got {res}')
        if min(self.grid.shape) < 2:
            raise InvalidWorldError(f'the grid must be at least 2 x 2 cells, got '
                                    f'{self.grid.shape}')
        if not (math.isfinite(self.robot_radius) and self.robot_radius >= 0.0):
            raise InvalidWorldError(f'robot_radius must be a non-negative number, got '
                                    f'{self.robot_radius}')
        mask = occupied_mask(self.grid, self.occupied_thresh_percent, self.unknown_is_free)
        clearance, _ = clearance_field(_ringed(mask, self.bounded), res)
        clearance = clearance[1:-1, 1:-1]
        object.__setattr__(self, 'robot_radius', float(self.robot_radius))
        object.__setattr__(self, 'mask', mask)
        object.__setattr__(self, 'clearance_field', clearance)
        object.__setattr__(self, 'free', clearance > self.robot_radius + 0.0)
        object.__setattr__(self, 'free_space', GridFreeSpace(
            mask, res, self.grid.origin, self.robot_radius, self.bounded))

    @property
    def resolution(self) -> float:
        """Return the cell size (m)."""
        return float(self.grid.resolution)

    @property
    def origin(self) -> np.ndarray:
        """Return the (x, y) of cell (0, 0)'s lower-left corner (m)."""
        return np.asarray(self.grid.origin, dtype=float)

    @property
    def num_obstacles(self) -> int:
        """Return 0: a grid has no disk obstacles (rule 4)."""
        return 0

    def updated(self, grid: OccupancyGrid, keep_fields: bool = False) -> 'GridWorld':
        """
        Return this world with another belief (same parameters).

        ``keep_fields``: the new world shares the fields built on this one (its navigation
        functions), so that a caller can keep a field until it must be rebuilt.
        """
        world = GridWorld(grid, self.robot_radius, self.occupied_thresh_percent,
                          self.unknown_is_free, self.bounded, self.wall_cost_distance,
                          self.wall_cost_gain, self.connectivity)
        if keep_fields:
            world.cache.update(self.cache)
        return world

    def clearance(self, q) -> float:
        """Return the body's clearance at q, metres (rule 2): > 0 free, <= 0 touching."""
        return self.free_space.clearance(float(q[0]), float(q[1]))

    def is_free(self, q) -> bool:
        """Return True when the body at q touches no obstacle square."""
        return self.clearance(q) > 0.0

    def inside(self, q) -> bool:
        """Return whether q lies on the grid."""
        width, height = self.grid.size
        x, y = float(q[0]) - self.origin[0], float(q[1]) - self.origin[1]
        return 0.0 <= x < width and 0.0 <= y < height

    def check_free(self, name: str, q) -> np.ndarray:
        """Return q as an array, or raise InvalidWorldError naming ``name`` and the reason."""
        point = np.asarray(q, dtype=float).reshape(-1)
        if point.shape != (2,) or not np.all(np.isfinite(point)):
            raise InvalidWorldError(f'{name} must be two finite numbers [x, y], got '
                                    f'{np.asarray(q).tolist()}')
        width, height = self.grid.size
        if self.bounded and not self.inside(point):
            raise InvalidWorldError(
                f'{name} ({point[0]:g}, {point[1]:g}) is outside the map (x from '
                f'{self.origin[0]:g} to {self.origin[0] + width:g}, y from '
                f'{self.origin[1]:g} to {self.origin[1] + height:g})')
        clearance = self.clearance(point)
        if clearance <= 0.0:
            raise InvalidWorldError(
                f'{name} ({point[0]:g}, {point[1]:g}) is within robot_radius '
                f'{self.robot_radius:g} (and half a cell diagonal) of an occupied cell '
                f'(clearance {clearance:.3g} m)')
        return point


def real_free_space(world) -> object:
    """Return the real free space of a world: a GridWorld's own, else FreeSpace.of_world."""
    if isinstance(world, GridWorld):
        return world.free_space
    return FreeSpace.of_world(world)


def rasterize(world: World, resolution: float, margin: Optional[float] = None) -> OccupancyGrid:
    """
    Return the OccupancyGrid of a sphere world (its disks and its workspace's outside occupied).

    A cell is OCCUPIED if its square meets a disk or lies beyond the workspace disk, else FREE.
    Conservative (rule 2's direction): a square meets a disk of radius r about c when its
    centre is within r + resolution * sqrt(2)/2 of c; it lies beyond the workspace when its
    centre is farther than R - resolution * sqrt(2)/2.  The grid covers the workspace disk
    and ``margin`` (default two cells) around it.
    """
    res = float(resolution)
    margin = 2.0 * res if margin is None else float(margin)
    low = world.center - world.radius - margin
    n = int(math.ceil((2.0 * (world.radius + margin)) / res))
    steps = (np.arange(n) + 0.5) * res
    xs, ys = np.meshgrid(low[0] + steps, low[1] + steps)  # rows: y, columns: x
    outside = np.hypot(xs - world.center[0], ys - world.center[1]) > \
        world.radius - HALF_DIAGONAL * res
    grid = OccupancyGrid(np.where(outside, OCCUPIED, FREE).astype(np.int8), res,
                         (float(low[0]), float(low[1])))
    return with_disks(grid, world.obstacle_centers, world.obstacle_radii)


#: m: disk_cells reaches this much beyond half a diagonal: a square whose corner is exactly on
#: a disk of radius 0 (or tangent to it) has its centre at half a diagonal, which rounding puts
#: on either side of the test; a nanometre more keeps it (more cells occupied, never fewer).
RASTER_SLACK = 1e-9


def disk_cells(grid: OccupancyGrid, centers, radii) -> tuple:
    """
    Return (rows, cols) of the cells of ``grid`` whose square meets one of the disks.

    Conservative as rasterize: a square meets a disk of radius r about c when its centre is
    within r + resolution * sqrt(2)/2 of c.  Each disk visits the cells of its bounding
    box only, so the cost is the disks' area in cells, not the grid's.
    """
    centers = np.asarray(centers, dtype=float).reshape(-1, 2)
    radii = np.asarray(radii, dtype=float).reshape(-1)
    res = float(grid.resolution)
    height, width = grid.shape
    half = HALF_DIAGONAL * res
    rows, cols = [], []
    for (cx, cy), r in zip(centers, radii):
        reach = r + half + RASTER_SLACK
        c0 = max(int(math.floor((cx - reach - grid.origin[0]) / res)), 0)
        c1 = min(int(math.ceil((cx + reach - grid.origin[0]) / res)), width)
        r0 = max(int(math.floor((cy - reach - grid.origin[1]) / res)), 0)
        r1 = min(int(math.ceil((cy + reach - grid.origin[1]) / res)), height)
        if c0 >= c1 or r0 >= r1:
            continue
        ys = grid.origin[1] + (np.arange(r0, r1) + 0.5) * res
        xs = grid.origin[0] + (np.arange(c0, c1) + 0.5) * res
        inside = np.hypot(xs[None, :] - cx, ys[:, None] - cy) <= reach
        r_idx, c_idx = np.nonzero(inside)
        rows.append(r_idx + r0)
        cols.append(c_idx + c0)
    if not rows:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    return np.concatenate(rows), np.concatenate(cols)


def with_disks(grid: OccupancyGrid, centers, radii) -> OccupancyGrid:
    """Return ``grid`` with the cells that meet the disks occupied (disk_cells)."""
    if np.asarray(radii).size == 0:
        return grid
    data = grid.data.copy()
    data[disk_cells(grid, centers, radii)] = OCCUPIED
    return OccupancyGrid(data, grid.resolution, grid.origin)
