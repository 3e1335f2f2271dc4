# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The pocket rule: is the robot inside a U of obstacles, and where is the way out.

With ``route = (robot, goal)`` the robot q is *in a pocket* when the shrink rule gave up a
merge because its enclosing circle (C, R) held q deeper than COVER_DEPTH (a U of obstacles
with the robot inside), that circle does not hold the goal (|goal - C| > R + rho: seen from
outside, the group is one obstacle between them), and the group surrounds q: of
POCKET_DIRECTIONS directions u_k = (cos 2 pi k / K, sin 2 pi k / K), more than half are
*closed*, i.e. the ray q + t u_k meets the grown disk (r_i + rho) of an input circle of the
group before the circle |p - C| = R + 2 rho (geometry.ray_disk; a wall beside the robot
closes less than half).  The exit is e = q + t u on that circle, u the middle direction of
the widest fan of open directions whose end point is free in the planning world and inside
the real workspace; without one there is no pocket.  Of several such merges (one per merge
round) the smallest circle is the pocket.  The hybrid planner leaves the pocket by its exit
before it descends to the goal.
"""

from __future__ import annotations

from typing import Optional

import numpy as np

from .geometry import ray_disk
from .world import Pocket, World

#: Directions (evenly spaced) along which the robot looks for the way out of a pocket.
POCKET_DIRECTIONS = 72


def find_pocket(world: World, real_r: float, robot: np.ndarray, goal: np.ndarray,
                given_up: list, centers: np.ndarray, radii: np.ndarray,
                index: np.ndarray) -> Optional[Pocket]:
    """
    Return the pocket rule's pocket: the smallest given-up merge that holds the robot.

    ``given_up`` lists (C, R, members) with members indexing ``centers``/``radii`` (the
    circles as merged, the ignore rule applied), ``index`` maps them to the caller's input indices;
    the exit must be free in ``world`` and inside the real workspace (radius ``real_r``).
    """
    rho = world.robot_radius
    angle = (2.0 * np.pi / POCKET_DIRECTIONS) * np.arange(POCKET_DIRECTIONS)
    ux, uy = np.cos(angle), np.sin(angle)
    for c, r, members in sorted(given_up, key=lambda entry: entry[1]):
        if np.hypot(*(goal - c)) <= r + rho:
            continue                       # the goal is in it too: no obstacle between them
        # the way out: along u_k the circle |p - C| = R + 2 rho is reached at t_exit
        t_exit = ray_disk(robot[0] - c[0], robot[1] - c[1], ux, uy, r + 2.0 * rho).exit
        # ... and the first grown member disk at t_hit (0 when the robot is in one and the
        # direction goes in, inf when missed)
        hit = ray_disk(robot[0] - centers[members, 0], robot[1] - centers[members, 1],
                       ux[:, None], uy[:, None], radii[members] + rho)
        t_hit = np.where(hit.k < 0.0, np.where(hit.b < 0.0, 0.0, np.inf),
                         np.where((hit.disc >= 0.0) & (hit.entry >= 0.0), hit.entry,
                                  np.inf)).min(axis=1)
        ex, ey = robot[0] + t_exit * ux, robot[1] + t_exit * uy
        points = np.column_stack([ex, ey])
        free = real_r - rho - np.hypot(ex - world.center[0], ey - world.center[1]) > 0.0
        if world.num_obstacles:
            free &= world.surface_distances(points).min(axis=1) > 0.0
        closed = t_hit <= t_exit
        if 2 * np.count_nonzero(closed) <= POCKET_DIRECTIONS:
            continue                       # open on more than half: beside it, not inside
        open_ = ~closed & free
        if not open_.any():
            continue
        k = _widest_fan_middle(open_)
        return Pocket(center=np.asarray(c, dtype=float).copy(), radius=r,
                      exit=np.array([ex[k], ey[k]]), members=index[members])
    return None


def _widest_fan_middle(open_: np.ndarray) -> int:
    """Return the middle index of the longest circular run of True (some entry False)."""
    n = open_.size
    shift = int(np.argmin(open_))          # start the scan on a closed direction
    rolled = np.roll(open_, -shift).astype(np.int8)
    edges = np.diff(np.concatenate([[0], rolled, [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    longest = int(np.argmax(ends - starts))
    return int((shift + (starts[longest] + ends[longest] - 1) // 2) % n)
