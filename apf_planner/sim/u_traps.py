# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
U-trap worlds seen by a simulated lidar: the cases, their starts, reachability, the closed loop.

Every world is boxes (polygons) and disks inside square room walls at +-ROOM: ``CASES`` (the
fixed geometries of benchmarks/pockets.py), ``random_cases`` (held-out U worlds, each kept only
if ``connected``), ``starts`` (the nominal start and goal, then jittered ones, seeded).
``drive`` runs the closed loop on a navigation.Navigator (given by the caller: this layer
imports only the core): a lidar of BEAMS beams ray-cast at 10 Hz from the pose, ticks at
RATE Hz until the plan ends, the robot body's clearance to the real shapes at every tick.
With ``held`` the robot is a real base (sim/real_base.py: commands held, late or lost,
odometry at 50 Hz and late; the Navigator in robot.source odometry): the scans are taken from
the true pose at the newest odometry's stamp and stamped so, and the body's clearance is
measured along its whole motion.
``node_values`` holds the node settings of test/test_node_lidar.py that the Navigator gets.
"""

from __future__ import annotations

from dataclasses import dataclass
import functools
import math
from typing import List, Mapping, Optional, Sequence, Tuple

import numpy as np

from ..robot.plant import Pose2D
from .real_base import HeldCommandBase, stop_and_coast
from .scan_simulation import box_edges, room_edges, simulate_scan

ROBOT_RADIUS = 0.2
#: Half the side of the square room (m).
ROOM = 5.0
#: The lidar: beams over 360 degrees, its range (m).
BEAMS, RANGE_MIN, RANGE_MAX = 360, 0.1, 12.0
#: Ticks per second, a scan every SCAN_EVERY ticks (10 Hz), the longest run (simulated s).
RATE, SCAN_EVERY, SECONDS = 50.0, 5, 90.0
#: Runs per geometry: the nominal start, then jittered starts (m) and goals (m).
STARTS = 5
START_JITTER, GOAL_JITTER = 0.3, 0.2
#: The reachability grid (m) and the workspace radius (m) the Navigator gets.
GRID = 0.04
WORKSPACE = 6.0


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


#: The U_TRAP of test/test_node_lidar.py: inner 3.0 x 1.8 m, mouth towards -x.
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
    """
    Return one random U world, reachable for its disc (benchmarks/pockets.py states the rules).

    One U of three boxes turned and placed at random, the start in front of its mouth or
    behind its base, the goal on the far side; 0-3 pillars or small boxes elsewhere;
    robot_radius 0.2 or 0.3.  Drawn again until ``connected``.
    """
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
        boxes, circles = _add_clutter(rng, boxes, centre, enclosing, start, goal, radius)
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


def _add_clutter(rng: np.random.Generator, boxes: tuple, centre: np.ndarray,
                 enclosing: float, start: np.ndarray, goal: np.ndarray,
                 radius: float) -> Tuple[tuple, list]:
    """Return (the U's boxes and 0-3 small boxes, the pillars) away from the U and the ends."""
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
    return tuple(boxes) + tuple(extra), circles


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


def node_values(base: Mapping, start, kinematics: str, radius: float = ROBOT_RADIUS,
                held: bool = False) -> dict:
    """
    Return ``base`` (a params file's values) with test_node_lidar.py's lidar_node settings.

    ``held``: the robot is a real base (``drive(..., held=...)``): robot.source odometry.
    """
    values = dict(base)
    values.update({'obstacle_sources': ['scan'], 'robot_radius': float(radius),
                   'workspace.radius': WORKSPACE, 'obstacles.x': [], 'obstacles.y': [],
                   'obstacles.radius': [], 'start': [float(v) for v in start],
                   'control_rate': RATE, 'max_speed': 1.5, 'obstacle_timeout': 0.5,
                   'robot.kinematics': kinematics,
                   'robot.source': 'odometry' if held else 'simulated'})
    return values


def drive(nav, case: Case, goal, seconds: float = SECONDS, held: Optional[int] = None,
          start_yaw: float = 0.0) -> dict:
    """
    Drive a Navigator (at its start, with ``node_values``) to ``goal`` among the case's shapes.

    ``held``: the seed of a real base (sim/real_base.py) at the Navigator's start, whose
    odometry the Navigator gets (``node_values(..., held=True)``); None: the Navigator's own
    simulated robot.  Return its outcome: the final state, the time, the smallest body
    clearance, the reason and where the robot ended.
    """
    edges = np.concatenate([box_edges(case.boxes), room_edges(ROOM)])
    base = None
    if held is not None:
        start = nav.config.start
        base = HeldCommandBase(Pose2D(float(start[0]), float(start[1]), start_yaw),
                               1.0 / RATE, seed=held)

    def sense(now: float, with_scan: bool) -> None:
        stamp, pose = now, nav.pose
        if base is not None:
            base.advance(now)
            pose, stamp = base.odometry(now)
            nav.set_odometry(pose, now, stamp)
        if with_scan:
            ranges = simulate_scan((pose.x, pose.y, pose.yaw), case.circles, case.boxes, ROOM,
                                   BEAMS, RANGE_MIN, RANGE_MAX)
            nav.take_scan(ranges, -math.pi, 2 * math.pi / BEAMS, RANGE_MIN, RANGE_MAX, stamp,
                          now)

    sense(0.0, True)
    nav.set_goal(tuple(goal))
    worst, out, now = math.inf, None, 0.0
    for i in range(int(seconds * RATE)):
        now = i / RATE
        sense(now, i % SCAN_EVERY == 0)
        out = nav.tick(now)
        if base is None:
            worst = min(worst, clearance(np.array(nav.pose.position), edges, case.circles,
                                         case.radius))
        else:
            base.send(out.twist, now)
        if out.state.final:
            break
    end = nav.pose.position
    if base is not None:
        stop_and_coast(base, now)
        worst = float(distances(base.positions(), edges, case.circles).min()) - case.radius
        end = base.pose.position
    return {'state': out.state.value, 'time': now, 'clearance': worst,
            'reason': out.reason, 'end': tuple(round(v, 2) for v in end)}
