# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The yardstick: the exact shortest path in a sphere world, and a grid check of it.

``visibility_shortest_path`` builds the tangent visibility graph of the disks (the segments
tangent to two disks or from start/goal tangent to a disk, that cross no disk, and the arcs
between tangent points along each disk) and runs Dijkstra on it: the length is exact up to
floating point.  ``grid_shortest_path`` is an independent, approximate check: Dijkstra on a
fine 16-connected grid of free cells (always a little longer than the exact path).
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from apf_planner.world.world import World

_EPS = 1e-9


def _segments_free(a: np.ndarray, b: np.ndarray, centers: np.ndarray,
                   radii: np.ndarray) -> np.ndarray:
    """Return, for segments a[i] -> b[i], whether each keeps out of every disk's interior."""
    if len(centers) == 0 or len(a) == 0:
        return np.ones(len(a), dtype=bool)
    free = np.ones(len(a), dtype=bool)
    for start in range(0, len(a), 4096):
        sa, sb = a[start:start + 4096], b[start:start + 4096]
        ab = sb - sa
        length2 = np.maximum(np.sum(ab * ab, axis=1), 1e-300)
        ac = centers[None, :, :] - sa[:, None, :]
        t = np.clip(np.einsum('emk,ek->em', ac, ab) / length2[:, None], 0.0, 1.0)
        closest = sa[:, None, :] + t[..., None] * ab[:, None, :]
        gap = np.hypot(*(closest - centers[None]).transpose(2, 0, 1)) - radii[None, :]
        free[start:start + 4096] = np.all(gap > -_EPS * (1.0 + radii[None, :]), axis=1)
    return free


def _unit(angle: np.ndarray) -> np.ndarray:
    return np.stack([np.cos(angle), np.sin(angle)], axis=-1)


# One function (~72 lines): one graph, its points and edges grown in order (tangents,
# bitangents, arcs) in shared lists, then Dijkstra; helpers would pass all of them around.
def visibility_shortest_path(world: World, start, goal) -> float:
    """Return the exact length (m) of the shortest collision-free path from start to goal."""
    centers, radii = world.obstacle_centers, world.effective_radii
    start, goal = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
    m = len(radii)
    points = [start, goal]
    owner = [-1, -1]           # the disk a point lies on (-1: start or goal)
    angle = [0.0, 0.0]
    edges_a, edges_b, lengths = [], [], []

    def add_points(new_points, disks, angles):
        first = len(points)
        points.extend(new_points)
        owner.extend(disks)
        angle.extend(angles)
        return np.arange(first, first + len(new_points))

    a0, b0 = start[None], goal[None]
    if _segments_free(a0, b0, centers, radii)[0]:
        edges_a.append(0)
        edges_b.append(1)
        lengths.append(float(np.hypot(*(goal - start))))
    # Tangents from start and goal to every disk.
    for index, p in ((0, start), (1, goal)):
        offset = p - centers
        dist = np.hypot(offset[:, 0], offset[:, 1])
        theta = np.arctan2(offset[:, 1], offset[:, 0])
        alpha = np.arccos(np.clip(radii / dist, -1.0, 1.0))
        for sign in (1.0, -1.0):
            ang = theta + sign * alpha
            tangent = centers + radii[:, None] * _unit(ang)
            ids = add_points(list(tangent), list(range(m)), list(ang))
            ok = _segments_free(np.repeat(p[None], m, axis=0), tangent, centers, radii)
            edges_a += [index] * int(ok.sum())
            edges_b += list(ids[ok])
            lengths += list(np.hypot(*(tangent[ok] - p).T))
    # Bitangents between every pair of disks.
    i, j = np.triu_indices(m, 1)
    if len(i):
        delta = centers[j] - centers[i]
        d = np.hypot(delta[:, 0], delta[:, 1])
        phi = np.arctan2(delta[:, 1], delta[:, 0])
        for inner in (False, True):
            ratio = (radii[i] + radii[j]) / d if inner else (radii[i] - radii[j]) / d
            beta = np.arccos(np.clip(ratio, -1.0, 1.0))
            for sign in (1.0, -1.0):
                ang_i = phi + sign * beta
                ang_j = ang_i + np.pi if inner else ang_i
                ti = centers[i] + radii[i, None] * _unit(ang_i)
                tj = centers[j] + radii[j, None] * _unit(ang_j)
                ok = _segments_free(ti, tj, centers, radii)
                ids_i = add_points(list(ti[ok]), list(i[ok]), list(ang_i[ok]))
                ids_j = add_points(list(tj[ok]), list(j[ok]), list(ang_j[ok]))
                edges_a += list(ids_i)
                edges_b += list(ids_j)
                lengths += list(np.hypot(*(tj[ok] - ti[ok]).T))
    # Arcs between neighbouring tangent points on each disk.
    owner_arr = np.array(owner)
    angle_arr = np.mod(np.array(angle), 2.0 * np.pi)
    for disk in range(m):
        ids = np.flatnonzero(owner_arr == disk)
        if len(ids) < 2:
            continue
        order = ids[np.argsort(angle_arr[ids])]
        sweep = np.diff(np.append(angle_arr[order], angle_arr[order[0]] + 2.0 * np.pi))
        edges_a += list(order)
        edges_b += list(np.roll(order, -1))
        lengths += list(radii[disk] * sweep)
    n = len(points)
    graph = coo_matrix((np.array(lengths) + 1e-15, (np.array(edges_a), np.array(edges_b))),
                       shape=(n, n)).tocsr()
    distances = dijkstra(graph, directed=False, indices=0)
    return float(distances[1])


def grid_shortest_path(world: World, start, goal, resolution: float = 0.05) -> float:
    """Return the length (m) of the shortest 16-connected path on a grid of free cells."""
    radius = world.radius
    side = np.arange(world.center[0] - radius, world.center[0] + radius + resolution,
                     resolution)
    xs, ys = np.meshgrid(side, side - world.center[0] + world.center[1], indexing='ij')
    cells = np.stack([xs, ys], axis=-1)
    free = world.boundary_distance(cells) > 0.0
    for c, r in zip(world.obstacle_centers, world.effective_radii):
        free &= np.hypot(xs - c[0], ys - c[1]) > r
    padded = np.pad(free, 2, constant_values=False)
    index = np.pad(np.arange(free.size).reshape(free.shape), 2, constant_values=-1)

    def shifted(array, dx, dy):
        return array[2 + dx:2 + dx + free.shape[0], 2 + dy:2 + dy + free.shape[1]]

    rows, cols, weights = [], [], []
    # 16-connected moves; a knight move also needs the two cells its segment crosses.
    moves = {(1, 0): [], (0, 1): [], (1, 1): [], (1, -1): [],
             (2, 1): [(1, 0), (1, 1)], (1, 2): [(0, 1), (1, 1)],
             (2, -1): [(1, 0), (1, -1)], (1, -2): [(0, -1), (1, -1)]}
    for (dx, dy), crossed in moves.items():
        ok = free & shifted(padded, dx, dy)
        for cx, cy in crossed:
            ok &= shifted(padded, cx, cy)
        rows.append(shifted(index, 0, 0)[ok])
        cols.append(shifted(index, dx, dy)[ok])
        weights.append(np.full(int(ok.sum()), resolution * np.hypot(dx, dy)))
    graph = coo_matrix((np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))),
                       shape=(free.size, free.size)).tocsr()

    def nearest_free(p):
        d = np.hypot(xs - p[0], ys - p[1])
        d[~free] = np.inf
        return int(np.argmin(d)), float(d.min())

    s, ds = nearest_free(start)
    g, dg = nearest_free(goal)
    return float(dijkstra(graph, directed=False, indices=s)[g]) + ds + dg
