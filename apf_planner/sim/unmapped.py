# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Obstacles not on the map: seeded boxes and pillars put into a copy of any grid.

``unmapped_obstacles`` is what a map leaves out (the ``known-extra`` case of benchmarks.maps):
seeded boxes and pillars put into a copy of any grid (generated, sim/map_worlds.py, or
published) on or near the disc's shortest path between a start and a goal.  Rules:
one obstacle per ``UNMAPPED_SPACING`` of that path (at least one), the k-th drawn in the
k-th equal stretch of the path's length (so they spread along it), its centre up to
``UNMAPPED_LATERAL`` to either side; a box (a square of side ``UNMAPPED_SIZE``, any yaw) or
a pillar (a disc of that diameter) with equal odds, rasterised as the cells whose centres
it covers (at least the centre's cell); every cell it takes must be FREE (on the floor, not
on a wall, an unknown cell or another obstacle); its cells keep at least
``UNMAPPED_KEEP_OUT`` plus the radius from the start and the goal (it never covers them and
the body starts and ends clear of it); and the start and goal stay in one component of the
free cells of the new grid of a disc ``UNMAPPED_PASSAGE_MARGIN`` wider than the robot
(sim/grid_paths.DiscGraph: the cells its Dijkstra runs over, 4-connected as its
16-connected moves are), or of the robot's own disc where the map alone does not let the
wider one through (a narrow way of the map is the map's).  So an obstacle the map does not
show never narrows a way to less than the robot's width plus twice the margin: the
planner's world is conservative by up to half a cell diagonal (world/grid_world.py rule
2), and a way between 2 r and 2 r + 0.07 m (at 0.05 m cells) that the exact disc passes is
shut in it (benchmarks/results/maps_known_extra.md: 7 of 28 pairs run with the exact disc).
A draw that breaks a rule is drawn again, up to ``UNMAPPED_TRIES`` times, then that
obstacle is left out (both counted).
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Tuple

import numpy as np

from .grid_paths import DiscGraph
from ..world.occupancy import FREE, OCCUPIED, OccupancyGrid

#: Obstacles not on the map (unmapped_obstacles): a box's side or a pillar's diameter (m),
#: from a chair leg or a bin to a pallet or a parked trolley.
UNMAPPED_SIZE = (0.2, 0.6)
UNMAPPED_SPACING = 3.0   # m of the shortest path per obstacle: a few in a room, more in a hall
UNMAPPED_LATERAL = 0.3   # m: a centre lies at most this far to either side of the path
#: m of floor between the body at the start or the goal and every obstacle cell: none covers
#: them, and the robot is not born touching what it has not yet seen.
UNMAPPED_KEEP_OUT = 0.3
UNMAPPED_TRIES = 30      # draws of one obstacle before it is left out
#: m: an unmapped obstacle leaves the pair a way for a disc this much wider than the robot;
#: more than half a cell diagonal of the maps' cells (0.035 m at 0.05 m, 0.021 m at 0.03 m),
#: the planner's conservative bound, so that every such way is open in the planner's world.
UNMAPPED_PASSAGE_MARGIN = 0.05


@dataclass(frozen=True)
class Unmapped:
    """A grid with obstacles not on its map: the new grid, the shapes, the draws refused."""

    grid: OccupancyGrid
    shapes: Tuple[Tuple[str, float, float, float, float], ...]  # (kind, x, y, size, yaw)
    redrawn: int
    left_out: int


def shape_cells(grid: OccupancyGrid, kind: str, centre, size: float, yaw: float):
    """Return the (row, col) cells whose centres the box or pillar covers, the centre's too."""
    reach = int(math.ceil(size / grid.resolution)) + 1
    row, col = grid.cell_of(centre)[0]
    k = np.arange(-reach, reach + 1)
    cells = np.stack(np.meshgrid(row + k, col + k, indexing='ij'), axis=-1).reshape(-1, 2)
    offset = grid.center_of(cells) - np.asarray(centre, dtype=float)
    if kind == 'pillar':
        inside = np.hypot(offset[:, 0], offset[:, 1]) <= size / 2.0
    else:
        c, s = math.cos(yaw), math.sin(yaw)
        along, across = offset @ np.array([c, s]), offset @ np.array([-s, c])
        inside = (np.abs(along) <= size / 2.0) & (np.abs(across) <= size / 2.0)
    inside |= (cells == (row, col)).all(axis=1)
    return cells[inside]


def _along(path: np.ndarray, distance: float):
    """Return the point of the polyline ``distance`` along it and the unit tangent there."""
    steps = np.diff(path, axis=0)
    lengths = np.hypot(steps[:, 0], steps[:, 1])
    ends = np.cumsum(lengths)
    i = min(int(np.searchsorted(ends, distance)), len(lengths) - 1)
    before = ends[i] - lengths[i]
    t = 0.0 if lengths[i] == 0.0 else (distance - before) / lengths[i]
    tangent = steps[i] / lengths[i] if lengths[i] > 0.0 else np.array([1.0, 0.0])
    return path[i] + t * steps[i], tangent


def unmapped_obstacles(grid: OccupancyGrid, start, goal, robot_radius: float,
                       seed) -> Unmapped:
    """
    Return ``grid`` with seeded obstacles not on it about the start-goal path (module rules).

    Raises ValueError if the disc cannot travel from ``start`` to ``goal`` on ``grid``.
    ``seed``: an int or a sequence of ints (numpy.random.default_rng).
    """
    start, goal = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
    rng = np.random.default_rng(seed)
    length, path = DiscGraph(grid, robot_radius).shortest_path(start, goal)
    if path is None:
        raise ValueError(f'no way for a disc of {robot_radius} m from {start} to {goal}')
    count = max(1, int(round(length / UNMAPPED_SPACING)))
    wider = robot_radius + UNMAPPED_PASSAGE_MARGIN
    check = wider if _connected(DiscGraph(grid, wider), start, goal) else robot_radius
    data = grid.data.copy()
    shapes, redrawn, left_out = [], 0, 0
    for k in range(count):
        for _ in range(UNMAPPED_TRIES):
            point, tangent = _along(path, rng.uniform(k, k + 1) * length / count)
            centre = point + rng.uniform(-UNMAPPED_LATERAL, UNMAPPED_LATERAL) * np.array(
                [-tangent[1], tangent[0]])
            kind = 'box' if rng.uniform() < 0.5 else 'pillar'
            size, yaw = rng.uniform(*UNMAPPED_SIZE), rng.uniform(0.0, math.pi / 2.0)
            if _placed(grid, data, shape_cells(grid, kind, centre, size, yaw), start, goal,
                       robot_radius, check):
                shapes.append((kind, float(centre[0]), float(centre[1]), float(size),
                               float(yaw) if kind == 'box' else 0.0))
                break
            redrawn += 1
        else:
            left_out += 1
    return Unmapped(OccupancyGrid(data, grid.resolution, grid.origin), tuple(shapes),
                    redrawn, left_out)


def _connected(graph: DiscGraph, start, goal) -> bool:
    """Return whether start and goal snap to free cells of one component of the graph."""
    s, g = graph.snap(start), graph.snap(goal)
    return s >= 0 and g >= 0 and (graph.labels[tuple(graph.cells[s])]
                                  == graph.labels[tuple(graph.cells[g])])


def _placed(grid: OccupancyGrid, data: np.ndarray, cells: np.ndarray, start, goal,
            robot_radius: float, check_radius: float) -> bool:
    """
    Write the cells into ``data`` and return True if the rules allow them, else False.

    ``check_radius``: the disc that must still get from start to goal.
    """
    if not grid.inside(cells).all() or (data[cells[:, 0], cells[:, 1]] != FREE).any():
        return False
    res = grid.resolution
    centres = grid.center_of(cells)          # a square's points: within res / sqrt 2 of it
    near = robot_radius + UNMAPPED_KEEP_OUT + res / math.sqrt(2.0)
    for end in (start, goal):
        if np.hypot(*(centres - end).T).min() < near:
            return False
    trial = data.copy()
    trial[cells[:, 0], cells[:, 1]] = OCCUPIED
    if not _connected(DiscGraph(OccupancyGrid(trial, res, grid.origin), check_radius),
                      start, goal):
        return False
    data[cells[:, 0], cells[:, 1]] = OCCUPIED
    return True
