# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The grid navigation function's cost and path quality (apf_planner.fields.grid_navigation).

    python -m benchmarks.grid_field_bench [--repeats 5] [--pairs 6] [--out FILE]

1. Build times: a seeded office (walls round, racks on about 12 % of the floor) of
   10 x 10 m at 0.05 m (200 x 200 cells), 30 x 50 m at 0.05 m (600 x 1000) and at 0.1 m
   (300 x 500), robot radius 0.2 m.  Median over ``repeats`` runs of the belief
   (``clearance_field``: the distance transform) and of ``GridNavigationFunction.build``
   (graph, Dijkstra, fill), for 8 and 16 connectivity; and of one ``descent_direction``.
2. Path ratios: seeded start/goal pairs in four 0.05 m worlds (an open room, a U trap
   with the goal behind it, a corridor with three doorways, a room of racks), robot radius
   0.2 m.  The descent of ``descent_direction`` (steps of a quarter cell, and the hybrid's
   moving step of 0.05 m with that look-ahead) is measured against the straight line and
   against the shortest path through the free cells: the 16-connected Dijkstra path
   without wall cost, shortened where the free cells give straight sight (string pulling),
   so a little longer than the true shortest path, never shorter; and the least body
   clearance (distance to an obstacle square less the radius, a lower bound) on the way,
   but for the first and last 0.3 m.
Nothing here asserts; tests never time.  The figures go to benchmarks/results/grid_field.md.
"""

from __future__ import annotations

import argparse
import math
import os
import time

import numpy as np
from scipy.sparse.csgraph import dijkstra
from scipy.spatial import cKDTree

from apf_planner.world.grid_belief import clearance_field
from apf_planner.fields.grid_navigation import _graph, _seeds, GridNavigationFunction

ROBOT_RADIUS = 0.2
#: The hybrid's moving step (max_speed / control_rate = 1.0 / 20).
MOVING_STEP = 0.05
SIZES = [('10 x 10 m @ 0.05 m', 10.0, 10.0, 0.05), ('30 x 50 m @ 0.05 m', 50.0, 30.0, 0.05),
         ('30 x 50 m @ 0.1 m', 50.0, 30.0, 0.1)]
#: The wall cost gains compared.
GAINS = (0.0, 1.0, 2.0, 4.0)
#: The body clearance is measured but for this much (m) of each path's ends.
END_SKIP = 0.3
RESULTS = os.path.join(os.path.dirname(__file__), 'results', 'grid_field.md')


def office(width_m: float, height_m: float, resolution: float, seed: int = 1) -> np.ndarray:
    """Return an obstacle mask: walls round, racks (0.4-2 m) on about 12 % of the floor."""
    rng = np.random.default_rng(seed)
    height, width = int(round(height_m / resolution)), int(round(width_m / resolution))
    occupied = np.zeros((height, width), dtype=bool)
    occupied[[0, -1], :] = occupied[:, [0, -1]] = True
    while occupied.mean() < 0.12:
        w, h = rng.uniform(0.4, 2.0, 2) / resolution
        c, r = rng.uniform(0, width - w), rng.uniform(0, height - h)
        occupied[int(r):int(r + h), int(c):int(c + w)] = True
    return occupied


def worlds(resolution: float = 0.05) -> dict:
    """Return the four path-ratio worlds as obstacle masks (row 0 at the smallest y)."""
    n = int(round(10.0 / resolution))
    room = np.zeros((n, n), dtype=bool)
    room[[0, -1], :] = room[:, [0, -1]] = True
    u_trap = room.copy()
    a, b, t = int(3.5 / resolution), int(6.5 / resolution), int(0.1 / resolution)
    u_trap[a:b, a:a + t] = True                          # the base, at x = 3.5 m
    u_trap[a:a + t, a:b] = u_trap[b - t:b, a:b] = True   # the arms, open towards +x
    corridor = np.zeros((int(4.0 / resolution), int(20.0 / resolution)), dtype=bool)
    corridor[[0, -1], :] = corridor[:, [0, -1]] = True
    for x, door in ((5.0, 0.5), (10.0, 2.4), (15.0, 1.0)):
        col = int(x / resolution)
        corridor[:, col:col + t] = True
        corridor[int(door / resolution):int((door + 1.2) / resolution), col:col + t] = False
    return {'open room': room, 'U trap': u_trap, 'corridor': corridor,
            'racks': office(10.0, 10.0, resolution, seed=4)}


def pairs(occupied: np.ndarray, resolution: float, count: int, seed: int, kind: str):
    """Return ``count`` (start, goal) pairs in cells 0.1 m clearer than the robot needs."""
    rng = np.random.default_rng(seed)
    clearance, _ = clearance_field(occupied, resolution)
    rows, cols = np.nonzero(clearance > ROBOT_RADIUS + 0.1)
    centres = (np.stack([cols, rows], axis=1) + 0.5) * resolution
    out = []
    while len(out) < count:
        start, goal = centres[rng.integers(len(centres), size=2)]
        if kind == 'U trap':     # start in the U's mouth, goal behind its base
            start = np.array([rng.uniform(4.0, 6.0), rng.uniform(4.2, 5.8)])
            goal = np.array([rng.uniform(1.0, 3.0), rng.uniform(3.0, 7.0)])
        if np.hypot(*(goal - start)) > 2.0:
            out.append((start, goal))
    return out


def descend(field: GridNavigationFunction, start, step: float, lookahead: float):
    """Return (reached the goal, the path (N, 2)) of a descent in steps of ``step`` (m)."""
    q = np.array(start, dtype=float)
    path = [q]
    budget = int(20.0 * field.cost_to_go[np.isfinite(field.cost_to_go)].max() / step)
    for _ in range(budget):
        distance = math.hypot(*(field.goal - q))
        if distance <= 1e-9:
            return True, np.array(path)
        q = q + field.descent_direction(q, lookahead) * min(step, distance)
        path.append(q)
    return False, np.array(path)


def body_clearance(occupied: np.ndarray, resolution: float, path: np.ndarray) -> float:
    """
    Return the least distance (m) from the path to an obstacle square, less the radius.

    A lower bound (the nearest obstacle cell centre's distance less half a cell diagonal),
    over the path but for its first and last END_SKIP metres (start and goal are where the
    pairs put them).
    """
    rows, cols = np.nonzero(occupied)
    tree = cKDTree((np.stack([cols, rows], axis=1) + 0.5) * resolution)
    middle = ((np.hypot(*(path - path[0]).T) > END_SKIP)
              & (np.hypot(*(path - path[-1]).T) > END_SKIP))
    if not middle.any():
        return float('inf')
    distance, _ = tree.query(path[middle])
    return float(distance.min() - resolution * math.sqrt(0.5) - ROBOT_RADIUS)


def _line_of_sight(free: np.ndarray, a, b, resolution: float) -> bool:
    """Return whether the segment a-b (m) stays in free cells (sampled every 0.2 cell)."""
    n = int(math.ceil(math.hypot(*(np.subtract(b, a))) / (0.2 * resolution))) + 1
    t = np.linspace(0.0, 1.0, n)[:, None]
    cells = np.floor((np.asarray(a) + t * np.subtract(b, a)) / resolution).astype(int)
    return bool(free[cells[:, 1], cells[:, 0]].all())


def shortest_path(free: np.ndarray, resolution: float, start, goal) -> float:
    """Return the string-pulled 16-connected Dijkstra path length (m) through free cells."""
    zero = np.zeros(free.shape)
    seeds, costs, _ = _seeds(free, zero, resolution, (0.0, 0.0), np.asarray(goal))
    graph = _graph(free, zero, resolution, 16, seeds, costs)
    _, predecessors = dijkstra(graph, directed=False, indices=free.size,
                               return_predecessors=True)
    cell = int(np.floor(start[1] / resolution)) * free.shape[1] + int(start[0] / resolution)
    chain = [np.asarray(start, dtype=float)]
    while cell != free.size and cell >= 0:
        chain.append((np.array([cell % free.shape[1], cell // free.shape[1]]) + 0.5)
                     * resolution)
        cell = predecessors[cell]
    chain.append(np.asarray(goal, dtype=float))
    length, here = 0.0, 0
    while here < len(chain) - 1:      # string pulling: on while the next point is in sight
        k = here + 1
        while k + 1 < len(chain) and _line_of_sight(free, chain[here], chain[k + 1],
                                                    resolution):
            k += 1
        length += math.hypot(*(chain[k] - chain[here]))
        here = k
    return length


def median_time(function, repeats: int) -> float:
    """Return the median wall time (s) of ``repeats`` calls."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def build_times(repeats: int) -> list:
    """Return rows (size, cells, connectivity, belief s, build s, descent_direction us)."""
    rows = []
    for name, width_m, height_m, resolution in SIZES:
        occupied = office(width_m, height_m, resolution)
        clearance, free = clearance_field(occupied, resolution, ROBOT_RADIUS)
        goal = pairs(occupied, resolution, 1, 0, 'racks')[0][1]
        belief = median_time(lambda: clearance_field(occupied, resolution, ROBOT_RADIUS),
                             repeats)
        for connectivity in (8, 16):
            def run():
                return GridNavigationFunction.build(free, clearance, resolution, (0.0, 0.0),
                                                    goal, ROBOT_RADIUS,
                                                    connectivity=connectivity)
            build = median_time(run, repeats)
            field = run()
            q = pairs(occupied, resolution, 1, 1, 'racks')[0][0] + 0.013
            one = median_time(lambda: [field.descent_direction(q) for _ in range(200)], repeats)
            rows.append((name, occupied.shape, connectivity, belief, build, one / 200 * 1e6))
    return rows


def path_ratios(count: int) -> list:
    """Return rows (world, connectivity, gain, step, reached, n, ratios, min body clearance)."""
    rows = []
    for kind, occupied in worlds().items():
        clearance, free = clearance_field(occupied, 0.05, ROBOT_RADIUS)
        cases = pairs(occupied, 0.05, count, 7, kind)
        shortest = np.array([shortest_path(free, 0.05, s, g) for s, g in cases])
        line = np.array([np.hypot(*(g - s)) for s, g in cases])
        for connectivity in (8, 16):
            for gain in GAINS:
                fields = [GridNavigationFunction.build(
                    free, clearance, 0.05, (0.0, 0.0), g, ROBOT_RADIUS, wall_cost_gain=gain,
                    connectivity=connectivity) for _, g in cases]
                for step in (0.25 * 0.05, MOVING_STEP):
                    runs = [descend(f, s, step, step) for f, (s, _) in zip(fields, cases)]
                    lengths = np.array([np.sum(np.hypot(*np.diff(p, axis=0).T)) for _, p in runs])
                    margin = min(body_clearance(occupied, 0.05, p) for _, p in runs)
                    rows.append((kind, connectivity, gain, step, sum(r for r, _ in runs),
                                 len(runs), np.mean(lengths / line),
                                 np.mean(lengths / shortest), np.max(lengths / shortest),
                                 margin))
    return rows


def report(build_rows: list, ratio_rows: list, repeats: int, count: int) -> str:
    """Return the markdown of both tables."""
    load = os.getloadavg()[0] if hasattr(os, 'getloadavg') else float('nan')
    lines = ['# The grid navigation function (python -m benchmarks.grid_field_bench)', '',
             'Written by benchmarks/grid_field_bench.py; the step of 0.05 m is the hybrid\'s '
             'moving step (look-ahead = step), 0.0125 m a quarter cell.', '',
             f'Build times: median of {repeats} runs, robot radius {ROBOT_RADIUS} m, '
             f'{os.cpu_count()} cores, load average {load:.1f} at the end (shared machine).',
             '', '| size | cells | connectivity | clearance_field (ms) | build (ms) | '
             'descent_direction (us) |', '|---|---|---|---|---|---|']
    for name, shape, connectivity, belief, build, one in build_rows:
        lines.append(f'| {name} | {shape[0]} x {shape[1]} | {connectivity} | '
                     f'{belief * 1e3:.0f} | {build * 1e3:.0f} | {one:.0f} |')
    lines += ['', f'Path ratios: {count} seeded start/goal pairs per world, 0.05 m cells, '
              f'robot radius {ROBOT_RADIUS} m, wall_cost_distance 0.3 m; "shortest" is the '
              'string-pulled 16-connected path through the free cells (no wall cost); '
              f'the body clearance leaves out {END_SKIP} m at each end.', '',
              '| world | connectivity | wall gain | step (m) | reached | mean length / line | '
              'mean length / shortest | max length / shortest | min body clearance (m) |',
              '|---|---|---|---|---|---|---|---|---|']
    for kind, connectivity, gain, step, ok, n, line, short, worst, margin in ratio_rows:
        lines.append(f'| {kind} | {connectivity} | {gain:g} | {step:g} | {ok}/{n} | '
                     f'{line:.3f} | {short:.3f} | {worst:.3f} | {margin:.3f} |')
    return '\n'.join(lines) + '\n'


def main() -> None:
    """Run both benchmarks, print the tables and write them to ``--out``."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--repeats', type=int, default=5)
    parser.add_argument('--pairs', type=int, default=6)
    parser.add_argument('--out', default=RESULTS)
    args = parser.parse_args()
    text = report(build_times(args.repeats), path_ratios(args.pairs), args.repeats, args.pairs)
    print(text)
    with open(args.out, 'w') as out:
        out.write(text)


if __name__ == '__main__':
    main()
