# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
U traps and pockets seen by a simulated lidar: the Navigator closed loop, without ROS.

    python -m benchmarks.pockets [--jobs 2] [--only NAME ...] [--kinematics ...] [--out FILE]
    python -m benchmarks.pockets --random N [--seed S] [--jobs 2] [--out FILE]

Every case is a Navigator with the node's settings of test/test_node_lidar.py (scan source
only, robot_radius 0.2, control_rate 50, max_speed 1.5, obstacle_timeout 0.5, workspace
radius 6, square room walls at +-5), a lidar of 360 beams ray-cast at 10 Hz from the pose
(scan_simulation.py), ticks at 50 Hz for at most 90 simulated seconds.  Each geometry is run
from 5 starts: the nominal start, then 4 starts and goals jittered uniformly (start within
0.3 m, goal within 0.2 m; seeded, so the table is reproducible).  A run succeeds when the
plan ends ``reached``; the body clearance is the smallest distance from the robot's centre,
at every tick, to a real shape (box edges, room walls) minus the robot radius: it must stay
positive in every run, reached or not.

Geometries (all boxes; a U is three boxes, base and two arms, 0.3 m thick, inner size w x d
as given, the goal behind its base):

* ``node_u``: the node test's U_TRAP (inner 3.0 x 1.8 m, mouth towards the start);
* ``mouth_down``: a 2.6 x 1.8 U whose mouth faces -y, start below, goal above;
* ``wide``: inner 3.4 x 2.4;  ``narrow_deep``: inner 1.2 x 2.6;
* ``turned_30``, ``turned_135``, ``turned_250``: the 2.6 x 1.8 U turned, start in front of its
  mouth at 3 m, goal behind at 3 m;
* ``by_wall``: the U against the room wall y = 5 (its arm 0.25 m from it, less than the
  robot's diameter): only one way round;
* ``gappy``: a U of 7 separate boxes, gaps of 0.15-0.3 m between them (narrower than the
  robot's diameter, 0.4 m);
* ``inside``: the robot starts inside the node test's U, near its base.

Prints a table and writes it (markdown) to ``--out`` (default benchmarks/results/pockets.md).

Held-out worlds (``--random N --seed S``): N random worlds (``random_case``), none of them
tuned for: one U of three boxes, inner width 1.5-4 m, inner depth 1.5-3.5 m, walls 0.2-0.4 m
thick, turned at random and placed at random in the room (at least 0.1 m from its walls),
the start in front of its mouth (0.6-2.5 m beyond it) or behind its base, the goal on the
far side; 0-3 random pillars (disks of radius 0.15-0.35 m) or small boxes elsewhere (outside
the U's enclosing circle by 0.3 m, 0.3 m from other shapes);
robot_radius 0.2 or 0.3 (drawn per world).  A world is kept only if the start and the goal
are connected for a disc of that radius (a breadth-first search on a 0.04 m grid of the
points farther than the radius plus 0.02 m from every shape and inside the workspace disk),
so a failure is the planner's.  Every world is run holonomic and differential (2 N runs,
``--out`` default: none written).
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
import functools
import math
import multiprocessing
import os
import sys
import time
from typing import List, Optional, Sequence, Tuple

import numpy as np

from apf_planner.navigation.navigator import Navigator
from apf_planner.ros.node_parameters import check_node_parameters
from apf_planner.config.params_file import load_params_file
from apf_planner.sim.scan_simulation import box_edges, room_edges, simulate_scan

ROBOT_RADIUS = 0.2
ROOM = 5.0
BEAMS, RANGE_MIN, RANGE_MAX = 360, 0.1, 12.0
RATE, SCAN_EVERY, SECONDS = 50.0, 5, 90.0
STARTS = 5
START_JITTER, GOAL_JITTER = 0.3, 0.2
DEFAULT_OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'results', 'pockets.md')
DEFAULTS = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                        'config', 'planner.yaml')


@dataclass(frozen=True)
class Case:
    """One geometry: polygons, a nominal start and goal."""

    name: str
    boxes: tuple
    start: Tuple[float, float]
    goal: Tuple[float, float]
    circles: tuple = ()
    radius: float = ROBOT_RADIUS


def rect(x0: float, y0: float, x1: float, y1: float) -> np.ndarray:
    """Return the corners (4, 2) of an axis-aligned box."""
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], float)


def turn(parts: Sequence[np.ndarray], angle: float, shift=(0.0, 0.0)) -> tuple:
    """Return the polygons turned by ``angle`` about the origin, then shifted."""
    c, s = math.cos(angle), math.sin(angle)
    rotation = np.array([[c, -s], [s, c]])
    return tuple(p @ rotation.T + np.asarray(shift, float) for p in parts)


def u_parts(inner_width: float = 2.6, inner_depth: float = 1.8,
            thickness: float = 0.3) -> List[np.ndarray]:
    """Return the three boxes of a U about the origin, mouth towards -x."""
    w, d, t = inner_width, inner_depth, thickness
    return [rect(d / 2, -w / 2 - t, d / 2 + t, w / 2 + t),
            rect(-d / 2, w / 2, d / 2 + t, w / 2 + t),
            rect(-d / 2, -w / 2 - t, d / 2 + t, -w / 2)]


def turned_case(name: str, opening_deg: float, **size) -> Case:
    """Return a U whose mouth faces ``opening_deg``; start 3 m in front of it, goal 3 m behind."""
    a = math.radians(opening_deg)
    mouth = np.array([math.cos(a), math.sin(a)])
    return Case(name, turn(u_parts(**size), a - math.pi), tuple(3.0 * mouth),
                tuple(-3.0 * mouth))


def gappy_parts() -> List[np.ndarray]:
    """Return a 2.6 x 1.8 U (mouth -x) of 7 boxes with gaps of 0.15-0.3 m between them."""
    return [rect(0.9, -1.9, 1.2, -0.75), rect(0.9, -0.5, 1.2, 0.6), rect(0.9, 0.8, 1.2, 1.9),
            rect(-0.9, 1.3, -0.1, 1.6), rect(0.1, 1.3, 0.75, 1.6),
            rect(-0.9, -1.6, -0.05, -1.3), rect(0.2, -1.6, 0.75, -1.3)]


NODE_U = tuple(rect(*b) for b in [(0.6, -1.6, 0.9, 1.6), (-1.2, 1.3, 0.9, 1.6),
                                  (-1.2, -1.6, 0.9, -1.3)])
CASES = [
    Case('node_u', NODE_U, (-3.0, 0.0), (3.0, 0.0)),
    turned_case('mouth_down', -90.0),
    turned_case('wide', 180.0, inner_width=3.4, inner_depth=2.4),
    turned_case('narrow_deep', 180.0, inner_width=1.2, inner_depth=2.6),
    turned_case('turned_30', 30.0),
    turned_case('turned_135', 135.0),
    turned_case('turned_250', 250.0),
    Case('by_wall', turn(u_parts(), 0.0, (0.0, 3.15)), (-3.0, 3.0), (3.0, 3.0)),
    Case('gappy', tuple(gappy_parts()), (-3.0, 0.0), (3.0, 0.0)),
    Case('inside', NODE_U, (-0.1, 0.0), (3.0, 0.0)),
]


def navigator(start, kinematics: str, radius: float = ROBOT_RADIUS) -> Navigator:
    """Return a Navigator with the node settings of test_node_lidar.py's lidar_node."""
    values = load_params_file(DEFAULTS)
    values.update({'obstacle_sources': ['scan'], 'robot_radius': float(radius),
                   'workspace.radius': 6.0, 'obstacles.x': [], 'obstacles.y': [],
                   'obstacles.radius': [], 'start': [float(v) for v in start],
                   'control_rate': RATE, 'max_speed': 1.5, 'obstacle_timeout': 0.5,
                   'robot.kinematics': kinematics})
    config, values, world = check_node_parameters(values)
    return Navigator(config, values, world)


def distances(points: np.ndarray, edges: np.ndarray, circles=()) -> np.ndarray:
    """Return the distance (P,) from each point (P, 2) to the nearest edge or disk surface."""
    p = np.asarray(points, float).reshape(-1, 1, 2)
    a, b = edges[None, :, 0], edges[None, :, 1]
    t = np.clip(np.sum((p - a) * (b - a), -1) / np.sum((b - a) ** 2, -1), 0.0, 1.0)
    d = np.linalg.norm(p - (a + t[..., None] * (b - a)), axis=-1).min(axis=1)
    disks = np.asarray(circles, float).reshape(-1, 3)
    if len(disks):
        d = np.minimum(d, (np.linalg.norm(p - disks[None, :, :2], axis=-1)
                           - disks[None, :, 2]).min(axis=1))
    return d


def clearance(point: np.ndarray, edges: np.ndarray, circles=(),
              radius: float = ROBOT_RADIUS) -> float:
    """Distance from ``point`` to the nearest edge (or disk), minus the robot radius."""
    return float(distances(point, edges, circles)[0]) - radius


def inside_boxes(points: np.ndarray, boxes: Sequence[np.ndarray]) -> np.ndarray:
    """Return whether each point (P, 2) is inside one of the convex polygons (either order)."""
    p = np.asarray(points, float)
    out = np.zeros(len(p), bool)
    for box in boxes:
        e = np.roll(box, -1, axis=0) - box                                   # (V, 2)
        cross = e[None, :, 0] * (p[:, None, 1] - box[None, :, 1]) \
            - e[None, :, 1] * (p[:, None, 0] - box[None, :, 0])              # (P, V)
        out |= np.all(cross >= 0, axis=1) | np.all(cross <= 0, axis=1)
    return out


GRID = 0.04
WORKSPACE = 6.0


def connected(case: Case) -> bool:
    """Whether a disc of ``case.radius`` can go from start to goal (grid BFS, free space)."""
    from scipy import ndimage
    axis = np.arange(-ROOM + GRID / 2, ROOM, GRID)
    gx, gy = np.meshgrid(axis, axis, indexing='ij')
    points = np.stack([gx.ravel(), gy.ravel()], -1)
    edges = np.concatenate([box_edges(case.boxes), room_edges(ROOM)])
    free = (distances(points, edges, case.circles) > case.radius + 0.02) \
        & ~inside_boxes(points, case.boxes) \
        & (np.linalg.norm(points, axis=1) < WORKSPACE - case.radius)
    labels, _ = ndimage.label(free.reshape(gx.shape))

    def label(q) -> int:
        i, j = (int(round((v + ROOM - GRID / 2) / GRID)) for v in q)
        return int(labels[i, j])

    return label(case.start) != 0 and label(case.start) == label(case.goal)


def random_case(rng: np.random.Generator, name: str) -> Case:
    """Return one random U world (rules in the module docstring), reachable for its disc."""
    while True:
        radius = float(rng.choice([0.2, 0.3]))
        w, d, t = rng.uniform(1.5, 4.0), rng.uniform(1.5, 3.5), rng.uniform(0.2, 0.4)
        angle = rng.uniform(0, 2 * math.pi)
        mouth = np.array([math.cos(angle), math.sin(angle)])
        side = np.array([-mouth[1], mouth[0]])
        centre = rng.uniform(-ROOM + 1.0, ROOM - 1.0, 2)
        boxes = turn(u_parts(w, d, t), angle - math.pi, centre)
        corners = np.concatenate(boxes)
        enclosing = float(np.linalg.norm(corners - centre, axis=1).max())
        if np.abs(corners).max() > ROOM - 0.1:
            continue
        front = centre + mouth * (d / 2 + rng.uniform(0.6, 2.5)) \
            + side * rng.uniform(-w / 3, w / 3)
        back = centre - mouth * (d / 2 + t + rng.uniform(0.6, 2.5)) \
            + side * rng.uniform(-w / 3, w / 3)
        start, goal = (front, back) if rng.uniform() < 0.5 else (back, front)
        edges = np.concatenate([box_edges(boxes), room_edges(ROOM)])
        extra, circles = [], []
        for _ in range(int(rng.integers(0, 4))):
            q = rng.uniform(-ROOM + 0.5, ROOM - 0.5, 2)
            size = rng.uniform(0.15, 0.35)
            if distances(q, edges, circles)[0] < size + 0.3 \
                    or np.linalg.norm(q - centre) < enclosing + size + 0.3 \
                    or min(np.linalg.norm(q - start), np.linalg.norm(q - goal)) \
                    < size + radius + 0.4:
                continue
            if rng.uniform() < 0.5:
                circles.append((float(q[0]), float(q[1]), float(size)))
            else:
                extra.append(rect(*(q - size), *(q + size)))
        boxes = tuple(boxes) + tuple(extra)
        edges = np.concatenate([box_edges(boxes), room_edges(ROOM)])
        ends = np.stack([start, goal])
        if (distances(ends, edges, circles) < radius + 0.15).any() \
                or inside_boxes(ends, boxes).any() \
                or (np.linalg.norm(ends, axis=1) > WORKSPACE - radius - 0.3).any():
            continue
        case = Case(name, boxes, tuple(map(float, start)), tuple(map(float, goal)),
                    tuple(circles), radius)
        if connected(case):
            return case


@functools.lru_cache(maxsize=4)
def random_cases(count: int, seed: int) -> List[Case]:
    """Return ``count`` random U worlds (seeded)."""
    rng = np.random.default_rng(seed)
    return [random_case(rng, f'r{seed}_{i}') for i in range(count)]


def starts(case: Case) -> List[Tuple[np.ndarray, np.ndarray]]:
    """Return the nominal start and goal, then STARTS - 1 jittered ones (seeded by the name)."""
    rng = np.random.default_rng(sum(map(ord, case.name)))
    out = [(np.array(case.start), np.array(case.goal))]
    for _ in range(STARTS - 1):
        ds = START_JITTER * math.sqrt(rng.uniform()) * np.array(
            [math.cos(a := rng.uniform(0, 2 * math.pi)), math.sin(a)])
        dg = GOAL_JITTER * math.sqrt(rng.uniform()) * np.array(
            [math.cos(b := rng.uniform(0, 2 * math.pi)), math.sin(b)])
        out.append((np.array(case.start) + ds, np.array(case.goal) + dg))
    return out


def run(case: Case, start, goal, kinematics: str = 'holonomic',
        seconds: float = SECONDS) -> dict:
    """Drive one case; return its outcome, time and smallest body clearance."""
    edges = np.concatenate([box_edges(case.boxes), room_edges(ROOM)])
    nav = navigator(start, kinematics, case.radius)

    def scan(now: float) -> None:
        pose = nav.pose
        ranges = simulate_scan((pose.x, pose.y, pose.yaw), case.circles, case.boxes, ROOM,
                               BEAMS, RANGE_MIN, RANGE_MAX)
        nav.take_scan(ranges, -math.pi, 2 * math.pi / BEAMS, RANGE_MIN, RANGE_MAX, now, now)

    scan(0.0)
    nav.set_goal(tuple(goal))
    worst, out, now = math.inf, None, 0.0
    for i in range(int(seconds * RATE)):
        now = i / RATE
        if i % SCAN_EVERY == 0:
            scan(now)
        out = nav.tick(now)
        worst = min(worst, clearance(np.array(nav.pose.position), edges, case.circles,
                                     case.radius))
        if out.state.final:
            break
    return {'state': out.state.value, 'time': now, 'clearance': worst,
            'reason': out.reason, 'end': tuple(round(v, 2) for v in nav.pose.position)}


def _job(args) -> tuple:
    name, k, kinematics = args
    case = next(c for c in CASES if c.name == name)
    start, goal = starts(case)[k]
    return name, k, kinematics, run(case, start, goal, kinematics)


def _random_job(args) -> tuple:
    count, seed, i, kinematics = args
    case = random_cases(count, seed)[i]
    return case, kinematics, run(case, np.array(case.start), np.array(case.goal), kinematics)


def random_table(results: list) -> str:
    """Markdown summary of the held-out runs: per radius and kinematics, then the failures."""
    lines = ['| robot_radius | kinematics | reached | min body clearance (m) | mean time (s) |',
             '|---|---|---|---|---|']
    groups = sorted({(c.radius, k) for c, k, _ in results}, key=lambda g: (g[1], g[0]))
    for radius, kin in groups + [(None, None)]:
        rows = [r for c, k, r in results
                if radius is None or (c.radius == radius and k == kin)]
        ok = [r for r in rows if r['state'] == 'reached']
        mean = np.mean([r['time'] for r in ok]) if ok else float('nan')
        head = ('| **all** | |' if radius is None else f'| {radius:.1f} | {kin} |')
        lines.append(f'{head} {len(ok)}/{len(rows)} ({100.0 * len(ok) / max(len(rows), 1):.0f}'
                     f' %) | {min(r["clearance"] for r in rows):.3f} | {mean:.1f} |')
    lines += ['', '| world | radius | kinematics | start -> goal | end | reason |',
              '|---|---|---|---|---|---|']
    for c, k, r in results:
        if r['state'] != 'reached':
            s = tuple(round(v, 2) for v in c.start)
            g = tuple(round(v, 2) for v in c.goal)
            lines.append(f"| {c.name} | {c.radius} | {k} | {s} -> {g} | {r['end']} | "
                         f"{r['state']}: {r['reason'][:70]} |")
    return '\n'.join(lines)


def table(results: list, kinematics: Sequence[str]) -> str:
    """Markdown table: per geometry and kinematics, reached / runs, worst clearance."""
    lines = ['| geometry | kinematics | reached | min body clearance (m) | mean time (s) |'
             ' failures (end point: reason) |',
             '|---|---|---|---|---|---|']
    total = reached = 0
    worst = math.inf
    for kin in kinematics:
        for case in CASES:
            rows = [r for n, _, k, r in results if n == case.name and k == kin]
            if not rows:
                continue
            ok = [r for r in rows if r['state'] == 'reached']
            total, reached = total + len(rows), reached + len(ok)
            low = min(r['clearance'] for r in rows)
            worst = min(worst, low)
            fails = '; '.join(f"{r['end']}: {r['reason'][:60]}" for r in rows
                              if r['state'] != 'reached')
            mean = np.mean([r['time'] for r in ok]) if ok else float('nan')
            lines.append(f'| {case.name} | {kin} | {len(ok)}/{len(rows)} | {low:.3f} | '
                         f'{mean:.1f} | {fails} |')
    lines.append(f'| **all** | | **{reached}/{total}** ({100.0 * reached / max(total, 1):.0f} %)'
                 f' | {worst:.3f} | | |')
    return '\n'.join(lines)


def main(argv: Optional[Sequence[str]] = None) -> None:
    """Run the cases (in parallel), print and write the table."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--jobs', type=int, default=2)
    parser.add_argument('--only', nargs='*', default=None)
    parser.add_argument('--kinematics', nargs='*', default=['holonomic'])
    parser.add_argument('--differential', nargs='*',
                        default=['node_u', 'mouth_down', 'by_wall', 'gappy'],
                        help='geometries also run with differential kinematics')
    parser.add_argument('--out', default=DEFAULT_OUT)
    parser.add_argument('--random', type=int, default=0, metavar='N',
                        help='run N random held-out U worlds instead of the fixed table')
    parser.add_argument('--seed', type=int, default=1)
    args = parser.parse_args(argv)
    if args.random:
        return random_main(args)
    names = [c.name for c in CASES if args.only is None or c.name in args.only]
    jobs = [(n, k, 'holonomic') for n in names for k in range(STARTS)]
    jobs += [(n, k, 'differential') for n in names if n in args.differential
             for k in range(STARTS)]
    started = time.perf_counter()
    if args.jobs > 1:
        with multiprocessing.Pool(args.jobs) as pool:
            results = pool.map(_job, jobs, chunksize=1)
    else:
        results = [_job(j) for j in jobs]
    text = table(results, ['holonomic', 'differential'])
    print(text)
    print(f'({time.perf_counter() - started:.0f} s wall)', file=sys.stderr)
    if args.out:
        with open(args.out, 'w') as handle:
            handle.write('# U traps and pockets seen by a simulated lidar '
                         '(python -m benchmarks.pockets)\n\n' + text + '\n')


def random_main(args) -> None:
    """Run the held-out random worlds, holonomic and differential; print (and write)."""
    jobs = [(args.random, args.seed, i, k) for i in range(args.random)
            for k in ('holonomic', 'differential')]
    started = time.perf_counter()
    if args.jobs > 1:
        with multiprocessing.Pool(args.jobs) as pool:
            results = pool.map(_random_job, jobs, chunksize=1)
    else:
        results = [_random_job(j) for j in jobs]
    text = random_table(results)
    print(text)
    print(f'({time.perf_counter() - started:.0f} s wall)', file=sys.stderr)
    if args.out and args.out != DEFAULT_OUT:
        with open(args.out, 'w') as handle:
            handle.write(f'# Held-out random U worlds (python -m benchmarks.pockets --random '
                         f'{args.random} --seed {args.seed})\n\n' + text + '\n')


if __name__ == '__main__':
    main()
