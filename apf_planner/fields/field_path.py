# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The path of a grid navigation function, and whether a newer belief blocks it.

A lidar belief changes with every scan; its navigation function (grid_navigation.py) is
costly to rebuild.  The blocked rule decides when it must be: the field's path from the
robot, the steepest descent of its cost-to-go over the cells (``field_path``: from a cell to
its lowest 8-neighbour, until none is lower), is followed in the new world; while every cell
of it (the robot's own left out: it may be off when the robot brushes a wall) is still free
there, the old field still leads the robot to the goal, and is kept.  A field of another
frame (the grid moved or changed size) is always blocked: its cells are not the new ones.
Used by the node's lidar belief (navigation/scan_belief.py) and the offline grid runs
(sim/grid_runs.py).
"""

from __future__ import annotations

import numpy as np

#: The steepest-descent path of a field is followed at most this many cells (a bound far
#: beyond any grid's path: a descent never revisits a cell, its value strictly falls).
MAX_PATH_CELLS = 100000
_NEIGHBOURS = [(dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if (dr, dc) != (0, 0)]


def field_path(cost_to_go: np.ndarray, cell) -> np.ndarray:
    """Return the (K, 2) cells (row, col) of the steepest descent of ``cost_to_go`` from a cell."""
    padded = np.pad(cost_to_go, 1, constant_values=np.inf)
    row, col = int(cell[0]), int(cell[1])
    path = [(row, col)]
    for _ in range(MAX_PATH_CELLS):
        best, step = padded[row + 1, col + 1], None
        for dr, dc in _NEIGHBOURS:
            value = padded[row + 1 + dr, col + 1 + dc]
            if value < best:
                best, step = value, (dr, dc)
        if step is None:
            break
        row, col = row + step[0], col + step[1]
        path.append((row, col))
    return np.array(path)


def same_frame(field, world) -> bool:
    """Return whether a field (GridNavigationFunction) lies on ``world``'s cells (GridWorld)."""
    return (field.cost_to_go.shape == world.free.shape
            and np.allclose(field.origin, world.origin, rtol=0.0, atol=1e-9 * world.resolution)
            and abs(field.resolution - world.resolution) <= 1e-12)


def field_blocked(field, world, position) -> bool:
    """
    Return whether the field's path from ``position`` crosses a cell not free in ``world``.

    The blocked rule of the module: also True for a field of another frame, or a robot
    off the grid (no path to follow).
    """
    if not same_frame(field, world):
        return True
    cell = world.grid.cell_of(np.asarray(position, dtype=float).reshape(1, 2))[0]
    if not world.grid.inside(cell[None])[0]:
        return True
    cells = field_path(field.cost_to_go, cell)[1:]  # the robot's own cell may be off
    return bool(cells.size) and not bool(world.free[cells[:, 0], cells[:, 1]].all())
