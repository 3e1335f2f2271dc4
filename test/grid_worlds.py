# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Seeded occupancy worlds for the grid tests, the exact clearance, and a batch descent.

Worlds are boolean obstacle masks (row 0 at the smallest y) in a walled room: U traps in
four orientations, corridors cut by walls with doorways, four rooms joined by doorways,
rooms of random boxes.  The exact
clearance of a point is its distance to the nearest obstacle *square* (brute force).
"""

from __future__ import annotations

import numpy as np

from apf_planner.world.grid_belief import clearance_field
from apf_planner.fields.grid_navigation import GridNavigationFunction

RESOLUTION = 0.05
#: A careful descent's step: a quarter cell.
STEP_CELLS = 0.25


def walled(height: int, width: int) -> np.ndarray:
    """Return an empty room: obstacle cells on the grid's border."""
    occupied = np.zeros((height, width), dtype=bool)
    occupied[[0, -1], :] = True
    occupied[:, [0, -1]] = True
    return occupied


def u_trap(rng: np.random.Generator, size: int = 40) -> np.ndarray:
    """Return a room with a U of random depth, width and wall thickness, turned 0-270 deg."""
    occupied = walled(size, size)
    r0, c0 = rng.integers(7, 13, size=2)
    r1, c1 = r0 + rng.integers(11, 19), c0 + rng.integers(9, 19)
    wall = int(rng.integers(1, 3))
    occupied[r0:r1, c0:c0 + wall] = True
    occupied[r0:r0 + wall, c0:c1] = True
    occupied[r1 - wall:r1, c0:c1] = True
    return np.rot90(occupied, int(rng.integers(4))).copy()


def corridor(rng: np.random.Generator, height: int = 32, width: int = 56) -> np.ndarray:
    """Return a corridor cut by 2-3 walls, each with one doorway of 9-13 cells."""
    occupied = walled(height, width)
    for col in np.sort(rng.choice(np.arange(8, width - 8, 4), int(rng.integers(2, 4)),
                                  replace=False)):
        occupied[:, col:col + 2] = True
        door, door_width = int(rng.integers(2, height - 15)), int(rng.integers(9, 14))
        occupied[door:door + door_width, col:col + 2] = False
    return occupied


def rooms(rng: np.random.Generator, size: int = 44) -> np.ndarray:
    """Return four rooms: a cross of walls, a doorway of 9-12 cells in each of its arms."""
    occupied = walled(size, size)
    row, col = rng.integers(size // 3, 2 * size // 3, size=2)
    occupied[row:row + 2, :] = True
    occupied[:, col:col + 2] = True
    for lo, hi, horizontal in ((1, col, True), (col + 2, size - 1, True),
                               (1, row, False), (row + 2, size - 1, False)):
        width = int(rng.integers(9, 13))
        door = int(rng.integers(lo, max(lo + 1, hi - width)))
        if horizontal:
            occupied[row:row + 2, door:door + width] = False
        else:
            occupied[door:door + width, col:col + 2] = False
    occupied[[0, -1], :] = occupied[:, [0, -1]] = True
    return occupied


def boxes(rng: np.random.Generator, size: int = 40, count: int = 7) -> np.ndarray:
    """Return a room with ``count`` random boxes of 2-9 cells a side (they may touch)."""
    occupied = walled(size, size)
    for _ in range(count):
        r, c = rng.integers(2, size - 8, size=2)
        occupied[r:r + rng.integers(2, 10), c:c + rng.integers(2, 10)] = True
    return occupied


GENERATORS = {'u_trap': u_trap, 'corridor': corridor, 'rooms': rooms, 'boxes': boxes}


def exact_clearance(points: np.ndarray, occupied: np.ndarray,
                    resolution: float = RESOLUTION) -> np.ndarray:
    """Return each point's distance (m) to the nearest obstacle square (inf: none)."""
    rows, cols = np.nonzero(occupied)
    cx, cy = (cols + 0.5) * resolution, (rows + 0.5) * resolution
    out = np.full(len(points), np.inf)
    for start in range(0, len(points), 1000):
        p = points[start:start + 1000]
        dx = np.maximum(np.abs(p[:, None, 0] - cx) - 0.5 * resolution, 0.0)
        dy = np.maximum(np.abs(p[:, None, 1] - cy) - 0.5 * resolution, 0.0)
        out[start:start + 1000] = np.hypot(dx, dy).min(axis=1, initial=np.inf)
    return out


def random_goal(rng: np.random.Generator, free: np.ndarray,
                resolution: float = RESOLUTION) -> np.ndarray:
    """Return a random point in a random free cell."""
    rows, cols = np.nonzero(free)
    k = rng.integers(rows.size)
    return (np.array([cols[k], rows[k]]) + rng.random(2)) * resolution


def build(occupied, goal, robot_radius: float, **options) -> GridNavigationFunction:
    """Return the navigation function of ``goal`` in the world (origin (0, 0))."""
    clearance, free = clearance_field(occupied, RESOLUTION, robot_radius)
    return GridNavigationFunction.build(free, clearance, RESOLUTION, (0.0, 0.0), goal,
                                        robot_radius, **options)


def cell_centres(mask: np.ndarray, resolution: float = RESOLUTION) -> np.ndarray:
    """Return the (x, y) centres (N, 2) of the cells of a mask."""
    rows, cols = np.nonzero(mask)
    return (np.stack([cols, rows], axis=1) + 0.5) * resolution


def descend(field: GridNavigationFunction, starts: np.ndarray, step_cells: float = STEP_CELLS,
            tolerance: float = 1e-9):
    """
    Descend ``descent_directions`` from every start at once in steps of ``step_cells``.

    Each step is shortened to the distance to the goal.  Returns (end points, reached the
    goal (within ``tolerance``), the path (steps + 1, N, 2), the value at each step).
    The step budget is four times the longest cost-to-go's worth of steps.
    """
    step = step_cells * field.resolution
    points = np.array(starts, dtype=float)
    reached = np.zeros(len(points), dtype=bool)
    finite = field.cost_to_go[np.isfinite(field.cost_to_go)]
    budget = int(4.0 * finite.max(initial=0.0) / step) + 50
    path, values = [points.copy()], [field.value(points)]
    for _ in range(budget):
        moving = ~reached
        if not moving.any():
            break
        here = points[moving]
        distance = np.hypot(*(field.goal - here).T)
        steps = np.minimum(step, distance)[:, None]
        points[moving] = here + field.descent_directions(here) * steps
        reached[moving] = np.hypot(*(field.goal - points[moving]).T) <= tolerance
        path.append(points.copy())
        values.append(field.value(points))
    return points, reached, np.array(path), np.array(values)
