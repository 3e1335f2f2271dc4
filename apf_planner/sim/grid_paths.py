# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Where a disc robot can go on an OccupancyGrid: start/goal pairs, shortest paths, clearance.

The benchmark's yardsticks on grid maps.  Obstacles are cells whose value is at least
``OBSTACLE_MIN``, taken as squares; for the disc's free space also unknown cells (unless
``unknown_blocks`` is False) and everything beyond the grid.  Rules:

* ``true_clearance`` (in ``grid_clearance``, with the exact point-to-squares distance).
* Free cells: cells whose centre is at least the radius from every obstacle square (exactly:
  the distance transform bounds it within a cell, the undecided cells are measured).
* ``reachable_pairs``: seeded start/goal free cell centres in one 4-connected component of the
  free cells; between 4-adjacent free centres the body comes at most ``res**2 / (8 r)`` (1.6 mm
  for r = 0.2 m on 5 cm cells) into an obstacle.  A gap narrower than ``2 r + res`` may hold
  no free centre: the grid may close what the disc could just pass.
* ``grid_shortest_path_length`` (inf if start or goal is not clear or no way joins them):
  Dijkstra over the free cells, 16-connected (every cell a move touches must be free;
  metrication error up to 2.75 %), pulled taut (vertices skipped where the straight shortcut
  keeps clear), then refined over the tangent graph of the obstacle corners near it, since the
  exact shortest path bends only on arcs of radius r around convex corners.  A segment or arc
  is clear if its samples every ``SAMPLE_STEP`` cells are at least r from every square (exact
  distances).  test_grid_paths measures it: within 1e-6 m (found: 4e-15 m) of the exact length
  past a wall's end, over a pillar and through an S-bend (r 0.1-0.3 m, 5 and 3 cm cells), where
  the taut grid path alone is 0.4-1.0 % long and plain Dijkstra 0.8-3.2 %.
"""

from __future__ import annotations

import math
from typing import Optional, Tuple

import numpy as np
from scipy import ndimage
from scipy.sparse import coo_matrix, csr_matrix
from scipy.sparse.csgraph import dijkstra
from scipy.spatial import cKDTree

from .grid_clearance import _blocked, _lookup, SquareIndex
from ..world.occupancy import OccupancyGrid

# Dijkstra's moves (row, col), one of each +/- pair: 16-connectivity (knight moves included).
MOVES = ((0, 1), (1, 0), (1, 1), (1, -1), (1, 2), (2, 1), (2, -1), (1, -2))
SAMPLE_STEP = 0.25      # cells between clearance samples on a taut-path segment
TAUT_TRIES = 64         # shortcuts tried at once from a vertex, spread evenly to the goal
COARSE_STEP = 2.0       # cells between the first samples, that refuse the surely blocked
GOAL_DRAWS = 64         # goals drawn at once for a start; the first that fits is taken
SNAP_CELLS = 2          # a start/goal off the free cells snaps to one within this many cells
SEARCH_SLACK = 1.5      # Dijkstra's first distance limit: this times the straight line, +1 m
TANGENT_ROUNDS = 4      # times the corners near the path are gathered and the path refined
CORNER_REACH = 2.0      # cells beyond the radius within which a corner may touch the path
MAX_CORNERS = 150       # corners beyond which the refinement stops (its graph grows as K^2)
TANGENT_SLACK = 1e-6    # m: a tangent touches its circle exactly; rounding must not refuse it
EXPOSURE_SAMPLES = 32   # points on a corner's circle tried to see whether any of it is clear
ARC_STEP = 0.05         # rad between the drawn points of an arc (chord sagitta r * 3e-4)


def _swept(move: Tuple[int, int]) -> np.ndarray:
    """Return the (row, col) offsets of the cells the segment from (0, 0) to ``move`` touches."""
    t = np.linspace(0.0, 1.0, 401)[:, None] * np.asarray(move, dtype=float)  # quarters hit
    low, high = np.ceil(t - 0.5), np.floor(t + 0.5)          # the closed cells at each point
    cells = [np.stack([rows[:, 0], cols[:, 1]], axis=1) for rows in (low, high)
             for cols in (low, high)]
    return np.unique(np.vstack(cells).astype(np.int64), axis=0)


class DiscGraph:
    """The free cells of a disc robot on a grid, their components and their 16-connected graph."""

    def __init__(self, grid: OccupancyGrid, robot_radius: float, unknown_blocks: bool = True):
        """Find the free cells (module docstring); the graph is built on first use."""
        self.grid = grid
        self.radius = float(robot_radius)
        res = grid.resolution
        blocked = np.pad(_blocked(grid, unknown_blocks), 1, constant_values=True)
        origin = np.asarray(grid.origin, dtype=float) - res        # of the padded grid
        self.index = SquareIndex(blocked, res, origin)
        self.edt = edt = ndimage.distance_transform_edt(~blocked, sampling=res)[1:-1, 1:-1]
        self.free = free = edt - res / math.sqrt(2.0) >= self.radius       # surely clear
        undecided = ~free & (edt - 0.5 * res >= self.radius)
        free[undecided] = self.index.distance(
            grid.center_of(np.argwhere(undecided))) >= self.radius
        self.labels, self.components = ndimage.label(free)           # 4-connected
        self.node = np.full(free.shape, -1, dtype=np.int64)
        self.cells = np.argwhere(free)
        self.node[free] = np.arange(len(self.cells))
        self._graph = self._corners = None

    def graph(self):
        """Return the sparse graph of the free cells (edge weights in metres)."""
        if self._graph is None:
            self._graph = self._build()
        return self._graph

    def _build(self):
        """Return the symmetric CSR graph: each free cell's moves whose swept cells are free."""
        h, w = self.free.shape
        pad = 2
        free = np.pad(self.free, pad, constant_values=False)
        node = np.pad(self.node, pad, constant_values=-1)
        moves = sorted(MOVES + tuple((-dr, -dc) for dr, dc in MOVES))  # columns ascending
        targets = np.empty((len(self.cells), len(moves)), dtype=np.int32)
        for k, (dr, dc) in enumerate(moves):
            ok = self.free.copy()
            for sr, sc in _swept((dr, dc)):
                ok &= free[pad + sr:pad + sr + h, pad + sc:pad + sc + w]
            target = node[pad + dr:pad + dr + h, pad + dc:pad + dc + w]
            targets[:, k] = np.where(ok, target, -1)[self.free]
        valid = targets >= 0
        lengths = np.hypot(*np.array(moves, dtype=float).T) * self.grid.resolution
        indptr = np.concatenate([[0], np.cumsum(valid.sum(axis=1))])
        n = len(self.cells)
        return csr_matrix((np.broadcast_to(lengths, targets.shape)[valid], targets[valid],
                           indptr), shape=(n, n))

    def snap(self, point) -> int:
        """Return the free cell (node) nearest a point within ``SNAP_CELLS``, or -1."""
        row, col = self.grid.cell_of(point)[0]
        k = np.arange(-SNAP_CELLS, SNAP_CELLS + 1)
        near = np.stack(np.meshgrid(row + k, col + k, indexing='ij'), axis=-1).reshape(-1, 2)
        near = near[self.grid.inside(near)]
        near = near[self.free[near[:, 0], near[:, 1]]]
        if len(near) == 0:
            return -1
        best = np.argmin(np.hypot(*(self.grid.center_of(near) - np.asarray(point)).T))
        return int(self.node[near[best, 0], near[best, 1]])

    def segments_clear(self, a: np.ndarray, b: np.ndarray, slack: float = 0.0) -> np.ndarray:
        """
        Return, for segments a[i] -> b[i], whether their samples keep clearance >= -slack.

        Samples every ``COARSE_STEP`` cells first refuse the segments surely blocked; the rest
        are sampled every ``SAMPLE_STEP`` cells.
        """
        ok = np.ones(len(a), dtype=bool)
        for step, exact in ((COARSE_STEP, False), (SAMPLE_STEP, True)):
            todo = np.flatnonzero(ok)
            if len(todo) == 0:
                break
            samples, start = _samples(a[todo], b[todo], step * self.grid.resolution)
            ok[todo] = np.logical_and.reduceat(self._clear(samples, slack, exact), start)
        return ok

    def _clear(self, points: np.ndarray, slack: float = 0.0, exact: bool = True) -> np.ndarray:
        """Return whether each point is the radius (less slack) from every obstacle square."""
        res = self.grid.resolution
        edt = _lookup(self.edt, points, self.grid.origin, res, 0.0)   # beyond the grid: blocked
        need = self.radius - slack
        maybe = edt - 0.5 * res + res / math.sqrt(2.0) >= need   # else surely not
        if not exact:
            return maybe
        clear = edt - math.sqrt(2.0) * res >= need                      # surely clear
        undecided = maybe & ~clear
        clear[undecided] = self.index.distance(points[undecided]) >= need
        return clear

    def corners(self):
        """Return the obstacle squares' convex corners that a path can touch, and a k-d tree."""
        if self._corners is None:
            b = self.index.blocked
            n = b[:-1, :-1].astype(int) + b[:-1, 1:] + b[1:, :-1] + b[1:, 1:]
            convex = (n == 1) | ((n == 2) & (b[:-1, :-1] == b[1:, 1:]))   # or two diagonal
            points = self.index.origin + (np.argwhere(convex)[:, ::-1] + 1) * self.index.res
            # A corner whose circle is everywhere nearer another square is never touched.
            angle = np.linspace(0.0, 2.0 * np.pi, EXPOSURE_SAMPLES, endpoint=False)
            ring = points[:, None, :] + self.radius * np.stack([np.cos(angle),
                                                                np.sin(angle)], axis=1)
            exposed = self._clear(ring.reshape(-1, 2), TANGENT_SLACK).reshape(
                -1, EXPOSURE_SAMPLES).any(axis=1)
            points = points[exposed]
            self._corners = (points, cKDTree(points))
        return self._corners

    def grid_path(self, start, goal) -> Optional[np.ndarray]:
        """
        Return the Dijkstra path (K, 2) from start to goal pulled taut, or None if none.

        Start and goal must be clear (the radius from every obstacle); each is joined to the
        nearest free cell within ``SNAP_CELLS``.
        """
        start, goal = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
        s, g = self.snap(start), self.snap(goal)
        if s < 0 or g < 0 or not self._clear(np.stack([start, goal]), TANGENT_SLACK).all() or (
                self.labels[tuple(self.cells[s])] != self.labels[tuple(self.cells[g])]):
            return None
        limit = SEARCH_SLACK * float(np.hypot(*(goal - start))) + 1.0
        while True:                 # the limit spares most of the map; doubled, then none
            dist, pred = dijkstra(self.graph(), directed=True, indices=s, limit=limit,
                                  return_predecessors=True)
            if np.isfinite(dist[g]) or math.isinf(limit):
                break
            limit = 2.0 * limit if limit < len(self.cells) * self.grid.resolution else math.inf
        chain = [g]
        while chain[-1] != s:
            chain.append(pred[chain[-1]])
        centres = self.grid.center_of(self.cells[chain[::-1]])
        return self.pull_taut(np.vstack([start, centres, goal]))

    def pull_taut(self, points: np.ndarray) -> np.ndarray:
        """Return the polyline with vertices skipped where the shortcut keeps clear (greedy)."""
        keep, last = [0], len(points) - 1
        while keep[-1] < last:
            i = keep[-1]
            reach = np.unique(np.linspace(i + 1, last, min(last - i, TAUT_TRIES)).round())
            reach = reach.astype(np.int64)[1:]                 # i + 1: the grid's own edge
            ok = self.segments_clear(np.repeat(points[i][None], len(reach), 0), points[reach])
            keep.append(reach[ok][-1] if ok.any() else i + 1)
        return points[keep]

    def shortest_path(self, start, goal) -> Tuple[float, Optional[np.ndarray]]:
        """
        Return the disc's shortest path length (m) and polyline (K, 2), or (inf, None).

        The taut grid path is refined over the tangent graph of the corners near it, which
        are updated from the refined path up to ``TANGENT_ROUNDS`` times.
        """
        path = self.grid_path(start, goal)
        if path is None:
            return math.inf, None
        best = (float(np.sum(np.hypot(*np.diff(path, axis=0).T))), path)
        points, tree = self.corners()
        chosen = np.zeros(0, dtype=np.int64)
        for _ in range(TANGENT_ROUNDS if len(points) else 0):
            near = _near(best[1], tree, self.radius + CORNER_REACH * self.grid.resolution,
                         self.grid.resolution)
            grown = np.union1d(chosen, near)
            if len(grown) == len(chosen) or len(grown) > MAX_CORNERS:
                break
            chosen = grown
            best = min(best, _tangent_graph_path(self, path, points[chosen]),
                       key=lambda found: found[0])
        return best

    def length(self, start, goal) -> float:
        """Return the shortest path's length in metres, or inf if the goal cannot be reached."""
        return self.shortest_path(start, goal)[0]


def _near(path: np.ndarray, tree: cKDTree, reach: float, step: float) -> np.ndarray:
    """Return the indices of the tree's points within ``reach`` of the polyline."""
    lists = tree.query_ball_point(_samples(path[:-1], path[1:], step)[0], reach)
    return np.unique(np.fromiter((i for found in lists for i in found), dtype=np.int64))


def _tangents(a, rho_a, b, rho_b):
    """
    Return the tangent segments P -> Q from circle (a, rho_a) to circle (b, rho_b), and if any.

    ``rho`` is a signed radius: > 0 keeps the circle on the left (counter-clockwise around
    it), < 0 on the right, 0 for a point.
    """
    d = b - a
    dist = np.hypot(d[:, 0], d[:, 1])
    with np.errstate(divide='ignore', invalid='ignore'):
        sine = (rho_b - rho_a) / dist
        exists = (dist > 0.0) & (np.abs(sine) < 1.0)
        u = d / dist[:, None]
    theta = -np.arcsin(np.where(exists, sine, 0.0))
    w = np.stack([np.cos(theta) * u[:, 0] - np.sin(theta) * u[:, 1],
                  np.sin(theta) * u[:, 0] + np.cos(theta) * u[:, 1]], axis=1)
    left = np.stack([-w[:, 1], w[:, 0]], axis=1)
    return a - rho_a[:, None] * left, b - rho_b[:, None] * left, exists


def _tangent_graph_path(graph: DiscGraph, path: np.ndarray, corners: np.ndarray):
    """Return (length, polyline) of the shortest path over the corners' tangent graph."""
    r, m = graph.radius, len(corners)
    # Ends: 0 the start, 1 the goal (points), then each corner on its left and right side.
    centre = np.vstack([path[0], path[-1], corners, corners])
    rho = np.concatenate([[0.0, 0.0], np.full(m, r), np.full(m, -r)])
    circle = np.concatenate([[-1, -2], np.arange(m), np.arange(m)])
    e1, e2 = np.meshgrid(np.arange(len(centre)), np.arange(len(centre)), indexing='ij')
    pick = (e1 != 1) & (e2 != 0) & (circle[e1] != circle[e2])
    e1, e2 = e1[pick], e2[pick]
    p, q, exists = _tangents(centre[e1], rho[e1], centre[e2], rho[e2])
    keep = np.flatnonzero(exists)
    keep = keep[graph.segments_clear(p[keep], q[keep], slack=TANGENT_SLACK)]
    e1, e2, p, q, k = e1[keep], e2[keep], p[keep], q[keep], len(keep)
    # Nodes: 0 start, 1 goal, 2 + i the tail of segment i, 2 + k + i its head, then the taut
    # grid path's inner vertices (a fallback, so the result is never longer than it).
    tail = np.where(e1 == 0, 0, 2 + np.arange(k))
    head = np.where(e2 == 1, 1, 2 + k + np.arange(k))
    end_of = np.full(2 + 2 * k + len(path) - 2, -1)
    end_of[np.concatenate([tail, head])] = np.concatenate([e1, e2])
    where = np.vstack([path[:1], path[-1:], p, q, path[1:-1]])
    # Arcs: along each end's circle, from each of its points to the next in its sense.
    node = np.flatnonzero(end_of >= 2)
    on = end_of[node]
    angle = np.arctan2(where[node, 1] - centre[on, 1], where[node, 0] - centre[on, 0])
    side = np.sign(rho[on])
    order = np.lexsort((angle * side, on))
    node, on, angle, side = node[order], on[order], angle[order], side[order]
    after = np.arange(len(on)) + 1
    following = np.where(after < np.searchsorted(on, on, side='right'), after,
                         np.searchsorted(on, on, side='left'))     # the last: round to the first
    turn = ((angle[following] - angle) * side) % (2.0 * np.pi)
    arc_ok = _arcs_clear(graph, centre[on], angle, turn, side)
    ids = np.r_[0, 2 + 2 * k + np.arange(len(path) - 2), 1]
    rows = np.concatenate([tail, node[arc_ok], ids[:-1]])
    cols = np.concatenate([head, node[following[arc_ok]], ids[1:]])
    weights = np.concatenate([np.hypot(*(q - p).T), r * turn[arc_ok],
                              np.hypot(*np.diff(path, axis=0).T)])
    matrix = coo_matrix((np.maximum(weights, 1e-12), (rows, cols)), shape=(len(end_of),) * 2)
    dist, pred = dijkstra(matrix.tocsr(), directed=True, indices=0, return_predecessors=True)
    chain = [1]
    while chain[-1] != 0:
        chain.append(pred[chain[-1]])
    return float(dist[1]), _draw(chain[::-1], where, end_of, centre, rho)


def _draw(chain, where, end_of, centre, rho) -> np.ndarray:
    """Return the polyline of a tangent graph path, its arcs drawn every ``ARC_STEP``."""
    points = [where[chain[0]]]
    for a, b in zip(chain[:-1], chain[1:]):
        if end_of[a] >= 2 and end_of[a] == end_of[b]:          # an arc around a corner
            c, s = centre[end_of[a]], np.sign(rho[end_of[a]])
            begin = math.atan2(*(where[a] - c)[::-1])
            sweep = ((math.atan2(*(where[b] - c)[::-1]) - begin) * s) % (2.0 * np.pi)
            t = np.linspace(0.0, 1.0, 2 + int(sweep / ARC_STEP))[1:]
            angle = begin + s * sweep * t
            points.extend(c + abs(rho[end_of[a]]) * np.stack([np.cos(angle), np.sin(angle)], 1))
        else:
            points.append(where[b])
    return np.array(points)


def _arcs_clear(graph: DiscGraph, centres, angle, turn, side) -> np.ndarray:
    """Return whether each arc (centre, start angle, turn, sense) keeps clear at its samples."""
    r = graph.radius
    t, start = _samples(np.zeros((len(angle), 1)), (r * turn)[:, None],
                        SAMPLE_STEP * graph.grid.resolution)
    owner = np.repeat(np.arange(len(angle)), np.diff(np.r_[start, len(t)]))
    theta = angle[owner] + side[owner] * t[:, 0] / r
    samples = centres[owner] + r * np.stack([np.cos(theta), np.sin(theta)], axis=1)
    return np.logical_and.reduceat(graph._clear(samples, TANGENT_SLACK), start)


def _samples(a: np.ndarray, b: np.ndarray, step: float):
    """Return points every ``step`` or less along segments a[i] -> b[i] (both ends included)."""
    if len(a) == 0:
        return np.empty((0, a.shape[1])), np.empty(0, dtype=np.int64)
    counts = np.maximum(np.ceil(np.linalg.norm(b - a, axis=1) / step).astype(np.int64), 1) + 1
    owner = np.repeat(np.arange(len(a)), counts)
    start = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.int64)
    t = (np.arange(counts.sum()) - np.repeat(start, counts)) / np.repeat(counts - 1, counts)
    return a[owner] + t[:, None] * (b - a)[owner], start


def grid_shortest_path_length(grid: OccupancyGrid, robot_radius: float, start, goal,
                              unknown_blocks: bool = True) -> float:
    """Return the disc's shortest path length (m) from start to goal, inf if unreachable."""
    return DiscGraph(grid, robot_radius, unknown_blocks).length(start, goal)


def reachable_pairs(grid: OccupancyGrid, robot_radius: float, count: int, seed: int,
                    min_distance: float = 2.0, start_region=None, goal_region=None,
                    unknown_blocks: bool = True, max_tries: int = 1000,
                    graph: Optional[DiscGraph] = None) -> np.ndarray:
    """
    Return (count, 2, 2) seeded [start, goal] free cell centres the disc can travel between.

    Start and goal lie in the same component, at least ``min_distance`` apart (straight line),
    inside ``start_region`` / ``goal_region`` (``(xmin, ymin, xmax, ymax)``) if given.
    """
    graph = graph or DiscGraph(grid, robot_radius, unknown_blocks)
    rng = np.random.default_rng(seed)
    centres = grid.center_of(graph.cells)
    labels = graph.labels[graph.cells[:, 0], graph.cells[:, 1]]
    starts = np.flatnonzero(_in_box(centres, start_region))
    goals = np.flatnonzero(_in_box(centres, goal_region))
    pairs = []
    for _ in range(max_tries):
        if len(pairs) == count or len(starts) == 0 or len(goals) == 0:
            break
        s = starts[rng.integers(len(starts))]
        drawn = goals[rng.integers(len(goals), size=GOAL_DRAWS)]   # uniform among the goals
        ok = drawn[(labels[drawn] == labels[s])
                   & (np.hypot(*(centres[drawn] - centres[s]).T) >= min_distance)]
        if len(ok):
            pairs.append([centres[s], centres[ok[0]]])
    if len(pairs) < count:
        raise RuntimeError(f'found {len(pairs)} of {count} reachable pairs at least '
                           f'{min_distance} m apart (radius {robot_radius} m, seed {seed})')
    return np.array(pairs)


def _in_box(points: np.ndarray, box) -> np.ndarray:
    """Return whether each point lies in the box (xmin, ymin, xmax, ymax); all if None."""
    if box is None:
        return np.ones(len(points), dtype=bool)
    x0, y0, x1, y1 = box
    return ((points[:, 0] >= x0) & (points[:, 0] <= x1)
            & (points[:, 1] >= y0) & (points[:, 1] <= y1))
