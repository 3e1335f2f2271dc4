# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
A navigation function on an occupancy grid: one minimum, at the goal, in any geometry.

The Rimon-Koditschek function (navigation_function.py) needs disjoint disks in a disk; walls,
corridors and racks need a grid.  The hybrid follows ``descent_direction`` to escape a local
minimum of the APF.  Rules (numpy and scipy, no rclpy):

1. **Cost-to-go** (``build``): V = the cost of the cheapest path from each free cell
   (grid_belief.py: clearance > robot radius) to the goal, by scipy.sparse.csgraph.dijkstra
   over the free cells joined by ``connectivity`` 8 (axis and diagonal moves) or 16 (also
   the knight's moves), a move only where every cell its segment crosses is free.  A move
   of length L costs

       L (1 + max p over its cells),   p(c) = gain * max(0, 1 - (c - robot_radius) / D)^2

   (its cells: both ends and the cells it crosses; c a cell's clearance, D =
   wall_cost_distance): p is 0 from D beyond contact and ``gain`` at contact, so that the
   paths keep off walls where there is room and to the middle of a passage.  With the
   max, a diagonal (knight's) move never costs less than the axis moves through its cells
   (sqrt 2 > 1, sqrt 5 > 2), which rule 3 needs.
2. **Seeds**: the goal cell must be free (else the goal is unreachable, ``reason`` says
   why); it is seeded with |centre - goal| (1 + p).  A goal beyond the grid (a rolling
   window) seeds the free cells of the sides it lies beyond with their straight-line
   distance to it (from there the straight line to the goal leaves the grid at once).
   Cells not free or not connected to a seed get V = +inf (not ``reachable``).
3. **Interpolation** (``value``, ``gradient``): bilinear between cell centres, of F = V
   where finite, else the largest finite V of the 3 x 3 neighbours plus a knight's move at
   the highest penalty, more than any edge costs (a cell without any: the largest V plus
   twice that).  F is finite, so no gradient
   is inf or NaN, and a filled cell is higher than its neighbours, so it pushes the descent
   away.  Bilinear cells have no interior minimum, and every reachable cell but a seed has a
   lower axis neighbour (its predecessor; or, that being a diagonal or knight's move away,
   the crossed cell beside it, which the axis moves reach for less), so the only minima
   are at the seeds.  Beyond the grid the value is that of the nearest border point.
4. **Descent** (``descent_direction``): -grad F / |grad F|, one-sided on a cell boundary:
   among the cells and boundary segments meeting at the point, the steepest whose descent
   stays in it.  A valley (a boundary whose cells both descend into it) seen within the
   look-ahead is followed along its own slope, closing in on it, instead of zig-zagging
   across it (one whose ends are exactly equal has no slope to follow: not met in the tests,
   and the hybrid's stall rule kicks out of it).  In the goal cell: straight to the goal.
   A field whose goal is beyond the grid points straight to the goal where it has no
   descent (a border minimum; beyond the grid, as at the nearest border point).  Zero
   elsewhere without a descent (the goal; a cell's exact saddle; unreachable cells).

One module though just over 400 lines: one idea, the cost-to-go and the descent on it.
"""

from __future__ import annotations

import math
from typing import Optional, Tuple

import numpy as np
from scipy import ndimage
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

#: The moves (d_row, d_col) of each connectivity: 8 neighbours; 16 adds the knight's moves.
_NEIGHBOURS = [(dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if (dr, dc) != (0, 0)]
_KNIGHT = [(dr, dc) for dr in (-2, -1, 1, 2) for dc in (-2, -1, 1, 2) if abs(dr) != abs(dc)]
MOVES = {8: _NEIGHBOURS, 16: _NEIGHBOURS + _KNIGHT}
#: The default connectivity: 16 leaves 0.3-0.8 % of metrication in the path lengths where 8
#: leaves 1.5-2 %, for 1.7 times the build time, within the budget (grid_field.md).
CONNECTIVITY = 16
#: The default wall cost: nothing from 0.3 m off contact (a TurtleBot's radius and some),
#: up to 2 at contact; it kept the descents 0.26 m off walls where 0 grazed them (0.015 m),
#: for 1-11 % more length; gain 4 kept no more clearance for a little more length.
WALL_COST_DISTANCE = 0.3
WALL_COST_GAIN = 2.0
#: Seed costs are at least this: an edge of weight 0 is no edge for csgraph.
MIN_SEED_COST = 1e-12
#: A point closer than this many cells to a cell boundary is on it (rule 4).
BOUNDARY_EPS = 1e-9
#: The default look-ahead for valleys (cells): longer than a careful descent's steps (a
#: quarter cell), shorter than the cell beyond.
SLIDE_LOOKAHEAD_CELLS = 0.5


def _moves(connectivity: int):
    """Yield (d_row, d_col, length in cells, the cells its segment crosses) of each move."""
    if connectivity not in MOVES:
        raise ValueError(f'connectivity must be 8 or 16, got {connectivity}')
    for dr, dc in MOVES[connectivity]:
        sr, sc = int(np.sign(dr)), int(np.sign(dc))
        crossed = {1: [], 2: [(dr, 0), (0, dc)]}.get(abs(dr) + abs(dc))
        if crossed is None:       # a knight's move crosses the two cells beside its middle
            crossed = [(sr, 0), (sr, dc)] if abs(dr) == 2 else [(0, sc), (dr, sc)]
        yield dr, dc, math.hypot(dr, dc), crossed


def _shifted(array: np.ndarray, dr: int, dc: int, fill) -> np.ndarray:
    """Return b with b[r, c] = array[r + dr, c + dc], ``fill`` where that is off the grid."""
    out = np.full_like(array, fill)
    height, width = array.shape
    out[max(0, -dr):height - max(0, dr), max(0, -dc):width - max(0, dc)] = \
        array[max(0, dr):height - max(0, -dr), max(0, dc):width - max(0, -dc)]
    return out


def wall_penalty(clearance, robot_radius: float, distance: float, gain: float) -> np.ndarray:
    """Return p(c) = gain * max(0, 1 - (c - robot_radius) / distance)^2 (rule 1)."""
    clearance = np.asarray(clearance, dtype=float)
    if distance <= 0.0 or gain <= 0.0:
        return np.zeros_like(clearance)
    closeness = np.clip(1.0 - (clearance - robot_radius) / distance, 0.0, 1.0)
    return gain * closeness * closeness


def _graph(free, penalty, resolution, connectivity, seeds, seed_costs) -> csr_matrix:
    """
    Return the graph of rule 1, plus a virtual source (the last node) joined to the seeds.

    A move and its reverse cost the same, so only the moves to a later cell are stored and
    the graph is searched as undirected.  Every cell's row has one entry per stored move (a
    forbidden move is a self-loop, which changes no distance): the CSR arrays are written
    directly, without a sort.
    """
    height, width = free.shape
    n_cells = height * width
    moves = [move for move in _moves(connectivity) if move[:2] > (0, 0)]
    shifted = {}

    def neighbour(dr, dc):
        if (dr, dc) not in shifted:
            shifted[dr, dc] = (_shifted(free, dr, dc, False), _shifted(penalty, dr, dc, 0.0))
        return shifted[dr, dc]

    base = np.arange(n_cells, dtype=np.int32).reshape(height, width)
    neighbours = np.empty((height, width, len(moves)), dtype=np.int32)
    weights = np.empty((height, width, len(moves)))
    for k, (dr, dc, length, crossed) in enumerate(moves):
        allowed, worst = neighbour(dr, dc)
        allowed, worst = free & allowed, np.maximum(penalty, worst)
        for cr, cc in crossed:
            allowed &= neighbour(cr, cc)[0]
            np.maximum(worst, neighbour(cr, cc)[1], out=worst)
        neighbours[:, :, k] = base + np.int32(dr * width + dc) * allowed
        weights[:, :, k] = (resolution * length) * (1.0 + worst)
    indptr = np.arange(0, n_cells * len(moves) + 1, len(moves), dtype=np.int64)
    indptr = np.append(indptr, indptr[-1] + len(seeds))
    indices = np.concatenate([neighbours.ravel(), np.asarray(seeds, dtype=np.int32)])
    data = np.concatenate([weights.ravel(), np.maximum(seed_costs, MIN_SEED_COST)])
    return csr_matrix((data, indices, indptr), shape=(n_cells + 1, n_cells + 1))


def _seeds(free, penalty, resolution, origin, goal):
    """Return (seed cells (flat indices), their costs, why there are none (or ''))."""
    height, width = free.shape
    u = (goal[0] - origin[0]) / resolution - 0.5
    v = (goal[1] - origin[1]) / resolution - 0.5
    row, col = int(math.floor(v + 0.5)), int(math.floor(u + 0.5))
    if not (0 <= row < height and 0 <= col < width):
        border = np.zeros_like(free)     # the sides that the goal lies beyond
        border[0, :], border[-1, :] = v < 0.0, v > height - 1.0
        border[:, 0] |= u < 0.0
        border[:, -1] |= u > width - 1.0
        rows, cols = np.nonzero(border & free)
        if rows.size == 0:
            return [], [], 'the goal is beyond the grid, no border cell towards it free'
        return rows * width + cols, resolution * np.hypot(cols - u, rows - v), ''
    if not free[row, col]:
        return [], [], 'the goal cell is not free'
    cost = resolution * math.hypot(col - u, row - v) * (1.0 + penalty[row, col])
    return [row * width + col], [cost], ''


def _filled(cost_to_go: np.ndarray, step: float) -> np.ndarray:
    """Return F of rule 3: V where finite, else above every reachable neighbour."""
    finite = np.isfinite(cost_to_go)
    if not finite.any():
        return np.zeros_like(cost_to_go)
    known = np.where(finite, cost_to_go, -np.inf)
    highest = ndimage.maximum_filter(known, size=3, mode='nearest')
    fill = np.where(np.isfinite(highest), highest + step, known.max() + 2.0 * step)
    return np.where(finite, cost_to_go, fill)


def _unit(vectors: np.ndarray) -> np.ndarray:
    """Return each vector (N, 2) divided by its length (zero for a zero vector)."""
    length = np.hypot(vectors[:, 0], vectors[:, 1])
    return np.where(length[:, None] > 0.0,
                    vectors / np.where(length > 0.0, length, 1.0)[:, None], 0.0)


def _along(f, i, j, c, other):
    """Return dF/dc (per cell) of F[other, c]'s bilinear cell (i, j) at (c, other)."""
    t = np.clip(other - i, 0.0, 1.0)
    return (f[i, j + 1] - f[i, j]) * (1.0 - t) + (f[i + 1, j + 1] - f[i + 1, j]) * t


class GridNavigationFunction:
    """The cost-to-go of one goal on one grid (rules 1-2) and its interpolation (rules 3-4)."""

    def __init__(self, cost_to_go, resolution: float, origin, goal, reason: str = '',
                 edge_cost: float = 1.0, seed_cells=()):
        """Keep V (+inf where unreachable) and fill it (rule 3); ``build`` computes V."""
        self.cost_to_go = np.asarray(cost_to_go, dtype=float)
        self.seed_cells = np.asarray(seed_cells, dtype=np.int64).reshape(-1, 2)  # (row, col)
        if min(self.cost_to_go.shape) < 2:
            raise ValueError(f'the grid must be at least 2 x 2, got {self.cost_to_go.shape}')
        self.resolution = float(resolution)
        self.origin = np.array([float(origin[0]), float(origin[1])])
        self.goal = np.asarray(goal, dtype=float).reshape(2)
        self.reason = reason
        self._f = _filled(self.cost_to_go, edge_cost)
        self._goal_uv = (self.goal - self.origin) / self.resolution - 0.5
        height, width = self.cost_to_go.shape
        self.goal_inside = bool(-0.5 <= self._goal_uv[0] < width - 0.5
                                and -0.5 <= self._goal_uv[1] < height - 0.5)
        self._goal_cell = tuple(int(c) for c in np.floor(self._goal_uv + 0.5))  # (col, row)

    @property
    def goal_reachable(self) -> bool:
        """Return whether the field leads anywhere (False: ``reason`` says why)."""
        return not self.reason

    @classmethod
    def build(cls, free_mask, clearance, resolution: float, origin, goal, robot_radius: float,
              wall_cost_distance: float = WALL_COST_DISTANCE,
              wall_cost_gain: float = WALL_COST_GAIN,
              connectivity: int = CONNECTIVITY) -> 'GridNavigationFunction':
        """Return the navigation function of ``goal`` (x, y) on the free cells (rules 1-2)."""
        free = np.asarray(free_mask, dtype=bool)
        penalty = wall_penalty(clearance, robot_radius, wall_cost_distance, wall_cost_gain)
        goal = np.asarray(goal, dtype=float).reshape(2)
        seeds, costs, reason = _seeds(free, penalty, resolution, origin, goal)
        cost_to_go = np.full(free.shape, np.inf)
        if not reason:
            graph = _graph(free, penalty, resolution, connectivity, seeds, costs)
            cost_to_go = dijkstra(graph, directed=False, indices=free.size)[:-1]
        edge_cost = resolution * math.sqrt(5.0) * (1.0 + max(wall_cost_gain, 0.0))
        seed_cells = np.stack(np.unravel_index(np.asarray(seeds, dtype=np.int64), free.shape), 1)
        return cls(cost_to_go.reshape(free.shape), resolution, origin, goal, reason, edge_cost,
                   seed_cells)

    def _lattice(self, q):
        """Return (u, v, raw): q (N, 2) in cell-centre units, clamped to the grid, and not."""
        height, width = self.cost_to_go.shape
        raw = (np.asarray(q, dtype=float).reshape(-1, 2) - self.origin) / self.resolution - 0.5
        u, v = np.clip(raw[:, 0], 0.0, width - 1.0), np.clip(raw[:, 1], 0.0, height - 1.0)
        return u, v, raw

    def _cell_gradient(self, i, j, u, v) -> Tuple[np.ndarray, np.ndarray]:
        """Return grad F (per metre) at (u, v) of the bilinear cell with lower-left node (i, j)."""
        return (_along(self._f, i, j, u, v) / self.resolution,
                _along(self._f.T, j, i, v, u) / self.resolution)

    def _floor_cells(self, u, v) -> Tuple[np.ndarray, np.ndarray]:
        height, width = self.cost_to_go.shape
        return (np.clip(np.floor(v), 0, height - 2).astype(np.int64),
                np.clip(np.floor(u), 0, width - 2).astype(np.int64))

    def value(self, q) -> np.ndarray:
        """Return the interpolant of F (rule 3) at each point q (..., 2): finite everywhere."""
        u, v, _ = self._lattice(q)
        i, j = self._floor_cells(u, v)
        s, t, f = u - j, v - i, self._f
        value = ((f[i, j] * (1.0 - s) + f[i, j + 1] * s) * (1.0 - t)
                 + (f[i + 1, j] * (1.0 - s) + f[i + 1, j + 1] * s) * t)
        return value.reshape(np.shape(q)[:-1])

    def gradient(self, q) -> np.ndarray:
        """Return grad ``value`` (..., 2) exactly, on a boundary that of the cell up and right."""
        u, v, raw = self._lattice(q)
        gx, gy = self._cell_gradient(*self._floor_cells(u, v), u, v)
        gx, gy = np.where(u != raw[:, 0], 0.0, gx), np.where(v != raw[:, 1], 0.0, gy)
        return np.stack([gx, gy], axis=-1).reshape(np.shape(q))

    def reachable(self, q) -> np.ndarray:
        """Return whether each point (..., 2) lies in a free cell connected to the goal."""
        height, width = self.cost_to_go.shape
        _, _, raw = self._lattice(q)
        col, row = np.floor(raw[:, 0] + 0.5), np.floor(raw[:, 1] + 0.5)
        inside = (col >= 0) & (col < width) & (row >= 0) & (row < height)
        cells = (np.where(inside, row, 0).astype(np.int64),
                 np.where(inside, col, 0).astype(np.int64))
        return (inside & np.isfinite(self.cost_to_go[cells])).reshape(np.shape(q)[:-1])

    def descent_direction(self, q, lookahead: Optional[float] = None) -> np.ndarray:
        """
        Return the unit descent direction (2,) at one point (rule 4); zero at the goal.

        The same as ``descent_directions``, in plain floats for the common case (a point in
        a cell's interior, the goal in the grid, not in the final approach).
        """
        x, y = float(q[0]), float(q[1])
        look = SLIDE_LOOKAHEAD_CELLS if lookahead is None else lookahead / self.resolution
        height, width = self.cost_to_go.shape
        u = (x - self.origin[0]) / self.resolution - 0.5
        v = (y - self.origin[1]) / self.resolution - 0.5
        j, i = math.floor(u), math.floor(v)
        s, t = u - j, v - i
        near_goal = (math.floor(u + 0.5), math.floor(v + 0.5)) == self._goal_cell
        if (near_goal or not self.goal_reachable or not self.goal_inside or look < 0.0
                or not (0 <= j < width - 1 and 0 <= i < height - 1)
                or min(s, t, 1.0 - s, 1.0 - t) < BOUNDARY_EPS):
            return self.descent_directions(np.array([[x, y]]), lookahead)[0]
        f = self._f
        f00, f01, f10, f11 = f[i, j], f[i, j + 1], f[i + 1, j], f[i + 1, j + 1]
        gx = float((f01 - f00) * (1.0 - t) + (f11 - f10) * t)
        gy = float((f10 - f00) * (1.0 - s) + (f11 - f01) * s)
        norm = math.hypot(gx, gy)
        if norm == 0.0:
            return np.zeros(2)
        return np.array(self._slide_one(u, v, i, j, -gx / norm, -gy / norm, look))

    def _slide_one(self, u, v, i, j, dx, dy, look) -> Tuple[float, float]:
        """Return ``_slide`` of one point in the interior of cell (i, j), in floats."""
        out = (dx, dy)
        for axis, f in ((0, self._f), (1, self._f.T)):
            c, other, d, d_other = (u, v, dx, dy) if axis == 0 else (v, u, dy, dx)
            ahead = (j if axis == 0 else i) + (1 if d > 0.0 else 0)
            beyond = ahead if d > 0.0 else ahead - 1
            if d == 0.0 or (ahead - c) / d > look or not 0 <= beyond <= f.shape[1] - 2:
                continue
            at = min(max(other + d_other * (ahead - c) / d, 0.0), f.shape[0] - 1.0)
            lower = min(int(at), f.shape[0] - 2)
            w = min(at - lower, 1.0)
            back = d * float((f[lower, beyond + 1] - f[lower, beyond]) * (1.0 - w)
                             + (f[lower + 1, beyond + 1] - f[lower + 1, beyond]) * w)
            slope = float(f[lower + 1, ahead] - f[lower, ahead])
            if back > 0.0 and slope != 0.0:
                along, across = -math.copysign(look, slope), ahead - c
                norm = math.hypot(along, across)
                out = ((across / norm, along / norm) if axis == 0
                       else (along / norm, across / norm))
        return out

    def descent_directions(self, points, lookahead: Optional[float] = None) -> np.ndarray:
        """
        Return the unit descent direction (N, 2) at each point (N, 2) (rule 4).

        ``lookahead`` (m; default SLIDE_LOOKAHEAD_CELLS cells): how far ahead a valley is
        seen and followed; a descent in steps no longer than it never zig-zags across one.
        """
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        if not self.goal_reachable:
            return np.zeros_like(points)
        look = SLIDE_LOOKAHEAD_CELLS if lookahead is None else lookahead / self.resolution
        u, v, raw = self._lattice(points)
        gx, gy = self._one_sided_gradient(u, v)
        directions = self._slide(u, v, _unit(-np.stack([gx, gy], axis=1)), max(look, 0.0))
        if self.goal_inside:
            straight = np.all(np.floor(raw + 0.5) == self._goal_cell, axis=1)
        else:
            straight = ~np.any(directions, axis=1)
        directions[straight] = _unit(self.goal - points[straight])
        return directions

    def _candidates(self, u, v):
        """Yield (gx, gy, valid) of each cell and boundary segment meeting at each point."""
        height, width = self.cost_to_go.shape
        sides = []
        for c, size in ((u, width), (v, height)):
            nearest = np.rint(c)
            on = np.abs(c - nearest) < BOUNDARY_EPS
            inner = np.clip(np.floor(c), 0, size - 2)
            low, high = np.where(on, nearest - 1, inner), np.where(on, nearest, inner)
            sides.append(((np.clip(low, 0, size - 2).astype(np.int64), -1.0, low >= 0),
                          (np.clip(high, 0, size - 2).astype(np.int64), 1.0, high <= size - 2),
                          on, nearest.astype(np.int64)))
        (*columns, on_u, k_u), (*rows, on_v, k_v) = sides
        zero, f, res = np.zeros_like(u), self._f, self.resolution
        for j, sign_u, has_j in columns:
            for i, sign_v, has_i in rows:
                gx, gy = self._cell_gradient(i, j, u, v)
                yield gx, gy, (has_j & has_i & (~on_u | (gx * sign_u <= 0.0))
                               & (~on_v | (gy * sign_v <= 0.0)))
            gx = (f[k_v, j + 1] - f[k_v, j]) / res    # along the row boundary through q
            yield gx, zero, on_v & has_j & (~on_u | (gx * sign_u <= 0.0))
        for i, sign_v, has_i in rows:
            gy = (f[i + 1, k_u] - f[i, k_u]) / res    # along the column boundary through q
            yield zero, gy, on_u & has_i & (~on_v | (gy * sign_v <= 0.0))

    def _one_sided_gradient(self, u, v) -> Tuple[np.ndarray, np.ndarray]:
        """Return the steepest valid gradient of ``_candidates`` (0 where none descends)."""
        best_x, best_y, best = np.zeros_like(u), np.zeros_like(u), np.zeros_like(u)
        for gx, gy, valid in self._candidates(u, v):
            norm = np.hypot(gx, gy)
            better = valid & (norm > best)
            best_x, best_y = np.where(better, gx, best_x), np.where(better, gy, best_y)
            best = np.where(better, norm, best)
        return best_x, best_y

    def _slide(self, u, v, directions: np.ndarray, look: float) -> np.ndarray:
        """
        Return the directions turned along the valleys seen within ``look`` cells ahead.

        The descent crosses a boundary there, beyond which F's descent points back: it
        heads instead for the point ``look`` down the boundary's own slope from its
        projection onto the boundary (so it closes in on the valley and follows it).
        """
        out = directions.copy()
        for axis, f in ((0, self._f), (1, self._f.T)):
            c, other = (u, v) if axis == 0 else (v, u)
            size, other_size = f.shape[1], f.shape[0]
            d, d_other = directions[:, axis], directions[:, 1 - axis]
            ahead = np.where(d > 0.0, np.floor(c + BOUNDARY_EPS) + 1.0,
                             np.ceil(c - BOUNDARY_EPS) - 1.0)
            beyond = np.where(d > 0.0, ahead, ahead - 1.0)
            with np.errstate(divide='ignore', invalid='ignore'):
                t = np.where(d != 0.0, (ahead - c) / d, np.inf)
            cross = (t <= look) & (beyond >= 0) & (beyond <= size - 2)
            at = np.clip(other + d_other * np.where(cross, t, 0.0), 0.0, other_size - 1.0)
            lower = np.clip(np.floor(at), 0, other_size - 2).astype(np.int64)
            k = np.clip(ahead, 0, size - 1).astype(np.int64)
            back = _along(f, lower, np.clip(beyond, 0, size - 2).astype(np.int64), k, at) * d
            slope = f[lower + 1, k] - f[lower, k]
            valley = cross & (back > 0.0) & (slope != 0.0)
            target = np.empty((int(valley.sum()), 2))
            target[:, axis] = (ahead - c)[valley]
            target[:, 1 - axis] = -np.sign(slope[valley]) * look
            out[valley] = _unit(target)
        return out
