# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The exact distance from points to the occupied squares of an OccupancyGrid, and clearance.

The yardstick under ``grid_paths``.  Obstacles are cells whose value is at least
``OBSTACLE_MIN``, taken as squares.  Rules:

* ``SquareIndex``: the exact distance from a point to the nearest square (0 inside one, inf if
  there is none), from a k-d tree of the boundary squares' centres: the nearest square's centre
  is at most (1/sqrt(2) - 1/2) res beyond the nearest centre, so the squares within that of it
  are measured exactly.
* ``true_clearance``: the exact distance from a point to the nearest occupied square (0 inside
  one) minus the robot radius (unknown cells and the grid's edge are not obstacles here).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree

from ..world.occupancy import OccupancyGrid

OBSTACLE_MIN = 50       # a cell at least this likely occupied (of 100) is an obstacle: half way


class SquareIndex:
    """The exact distance from points to a set of grid squares (a k-d tree of boundary cells)."""

    def __init__(self, blocked: np.ndarray, resolution: float, origin: Sequence[float]):
        """Index the squares of the (H, W) ``blocked`` cells; ``origin``: cell (0, 0)'s corner."""
        self.blocked = np.asarray(blocked, dtype=bool)
        self.res = float(resolution)
        self.origin = np.asarray(origin, dtype=float)
        padded = np.pad(self.blocked, 1, constant_values=False)
        edge = self.blocked & ~ndimage.binary_erosion(padded)[1:-1, 1:-1]
        self.cells = np.argwhere(edge)                       # (K, 2) row, col
        self.centres = self.origin + (self.cells[:, ::-1] + 0.5) * self.res
        self.tree = cKDTree(self.centres) if len(self.cells) else None

    def distance(self, points) -> np.ndarray:
        """Return how far (m) each point is from the nearest square: 0 inside one, inf if none."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        out = np.full(len(p), np.inf)
        if self.tree is None:
            return out
        out[_lookup(self.blocked, p, self.origin, self.res, False)] = 0.0
        todo = np.flatnonzero(out > 0.0)
        if len(todo) == 0:
            return out
        nearest, _ = self.tree.query(p[todo])
        # The nearest square's centre is at most (1/sqrt(2) - 1/2) res beyond the nearest centre.
        lists = self.tree.query_ball_point(p[todo], nearest + 0.25 * self.res + 1e-9)
        counts = np.fromiter((len(c) for c in lists), dtype=np.int64, count=len(lists))
        index = np.fromiter((i for c in lists for i in c), dtype=np.int64, count=counts.sum())
        owner = np.repeat(np.arange(len(todo)), counts)
        gap = np.maximum(np.abs(p[todo][owner] - self.centres[index]) - 0.5 * self.res, 0.0)
        out[todo] = np.minimum.reduceat(np.hypot(gap[:, 0], gap[:, 1]),
                                        np.concatenate([[0], np.cumsum(counts)[:-1]]))
        return out


def _lookup(values: np.ndarray, points: np.ndarray, origin, res: float, outside):
    """Return the grid ``values`` at each point's cell (``outside`` beyond the grid)."""
    col, row = np.floor((points - np.asarray(origin)) / res).astype(np.int64).T
    h, w = values.shape
    on = (row >= 0) & (row < h) & (col >= 0) & (col < w)
    out = np.full(len(points), outside, dtype=values.dtype)
    out[on] = values[row[on], col[on]]
    return out


def _blocked(grid: OccupancyGrid, unknown_blocks: bool) -> np.ndarray:
    """Return the obstacle cells: occupied, and unknown if ``unknown_blocks``."""
    return (grid.data >= OBSTACLE_MIN) | ((grid.data < 0) if unknown_blocks else False)


def true_clearance(grid: OccupancyGrid, robot_radius: float, points) -> np.ndarray:
    """Return the (N,) distances (m) from points (N, 2) to the nearest occupied square minus r."""
    index = SquareIndex(_blocked(grid, unknown_blocks=False), grid.resolution, grid.origin)
    return index.distance(points) - float(robot_radius)
