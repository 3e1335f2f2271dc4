# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The conflict rule: the pieces' circles, re-cut round after round until none conflicts.

A circle *conflicts* when it overlaps another one (gap <= 0; a circle inside another one is
not a conflict: it is dropped at the end, ``drop_inside``, and its points go to the other),
or when it comes within ``robot_radius`` of the robot although none of its own points does.
Of two overlapping circles the larger gives way, both when their weighted radii are within
_GIVE_WAY_RATIO (a whole-object circle counts _WHOLE_OBJECT_WEIGHT of its radius, so walls
give way to pillars); a piece of fewer than _MIN_SPLIT points, or too noisy to be split
usefully (_NOISE_SPLIT), does not.  A whole-object circle that gives way, or conflicts with
the robot, becomes a slab-rule piece; a piece that gives way is split in two
(``fitting.split_points``); a piece that conflicts with the robot is cut into
``2 r / (d - robot_radius)`` equal pieces, d its points' distance to the robot.  Every point
stays inside a circle whatever happens.  The statement with its reasons is in
scan_obstacles.py's docstring.

Cost per round: O(K log K) for K circles (the broad phase of world/disks.py) and O(N).
"""

from __future__ import annotations

import numpy as np

from ..world.disks import jump_to_roots, overlapping_pairs
from ..world.geometry import norm
from .fitting import slab_circles, split_points
from .pieces import Pieces

#: Of two overlapping circles both give way when their (weighted) radii are this close.
_GIVE_WAY_RATIO = 0.7
#: Weight of a whole-object circle's radius when choosing who gives way.
_WHOLE_OBJECT_WEIGHT = 0.5
#: A piece of length l, n points and noise sigma is split for an overlap only if
#: l^2 >= _NOISE_SPLIT sigma^2 (n - 1): the halves of a noisier one would overlap again.
_NOISE_SPLIT = 32.0
#: A piece of fewer points is not split for an overlap (for the robot it is).
_MIN_SPLIT = 3
#: A piece cut for the robot gets at least this many parts.
_MIN_ROBOT_CUT = 2
#: A free end's slab reaches this share of the join distance beyond its last point.
SLACK_SHARE = 0.25
#: The broad phase's margin (m) over the exact overlap rule: rounding never drops a pair.
_PAIR_SLACK = 1e-9
_TINY = 1e-12


def overlapping_circles(centers: np.ndarray, radii: np.ndarray) -> tuple:
    """
    Return the pairs (i, j) of overlapping circles (gap <= 0) and whether j contains i.

    A pair is listed once, as (i, j) with the smaller circle first (ties: the higher index
    first), in the order of (min(i, j), max(i, j)).  The broad phase is world/disks.py's
    (O(K log K) for K circles whatever their layout), widened by _PAIR_SLACK so that the
    exact rule below decides every touching pair.
    """
    finite = np.isfinite(radii) & np.isfinite(centers).all(axis=1)
    if finite.all():
        a, b = overlapping_pairs(centers, radii, _PAIR_SLACK)
    elif np.count_nonzero(finite) < 2:
        a = b = np.empty(0, dtype=int)
    else:
        index = finite.nonzero()[0]
        a, b = overlapping_pairs(centers[index], radii[index], _PAIR_SLACK)
        a, b = index[a], index[b]
    if a.size == 0:                  # nothing overlaps (the usual round of a clean scan)
        return a, b, np.empty(0, dtype=bool)
    dist = np.hypot(centers[a, 0] - centers[b, 0], centers[a, 1] - centers[b, 1])
    ra, rb = radii[a], radii[b]
    hit = (dist - ra - rb <= 0.0).nonzero()[0]
    a, b, dist, ra, rb = a[hit], b[hit], dist[hit], ra[hit], rb[hit]
    swap = (ra > rb) | ((ra == rb) & (a < b))
    a, b = np.where(swap, b, a), np.where(swap, a, b)
    return a, b, dist + np.minimum(ra, rb) <= np.maximum(ra, rb)


class Round:
    """The circles of the pieces as ``Pieces.is_start`` cuts them now, and their conflicts."""

    def __init__(self, p: Pieces, sensor: np.ndarray, robot: np.ndarray, robot_radius: float,
                 join: float) -> None:
        """Compute the circles (slab rule, whole-object circles) and their conflicts."""
        m = len(p.x)
        self.starts = starts = p.is_start.nonzero()[0]
        self.ends = ends = np.concatenate((starts[1:], [m]))
        self.counts = ends - starts
        self.owner = np.cumsum(p.is_start) - 1       # p.is_start[0]: the first piece
        piece_part = p.part[starts]
        self.whole = whole = p.whole_at[starts]
        self.centers, self.radii, self.half = slab_circles(
            p.x, p.y, p.tx, p.ty, starts, ends, self.owner, piece_part, p.labels[starts],
            sensor, p.ring, SLACK_SHARE * join)
        if np.count_nonzero(whole):
            self.centers[whole] = p.whole_c[piece_part[whole]]
            self.radii[whole] = p.whole_r[piece_part[whole]]
        self.pairs = overlapping_circles(self.centers, self.radii)
        near = np.logical_or.reduceat(p.robot_near, starts)
        self.robot_bad = (norm(self.centers - robot) <= self.radii + robot_radius) & ~near

    def give_way(self, p: Pieces) -> tuple:
        """Return (act, target): the pieces that give way, and where their conflict is."""
        i, j, inside = self.pairs
        i, j = i[~inside], j[~inside]      # one inside another: dropped at the end
        counts, whole, radii, half = self.counts, self.whole, self.radii, self.half
        # too small, or too noisy, to split for an overlap
        sigma2 = np.add.reduceat(p.noise2, self.starts) / counts
        fixed = ~whole & ((counts < _MIN_SPLIT)
                          | (4.0 * half * half < _NOISE_SPLIT * sigma2 * (counts - 1)))
        weight = np.where(whole, _WHOLE_OBJECT_WEIGHT, 1.0) * radii
        act_i = ~fixed[i] & (fixed[j] | (weight[i] >= _GIVE_WAY_RATIO * weight[j]))
        act_j = ~fixed[j] & (fixed[i] | (weight[j] >= _GIVE_WAY_RATIO * weight[i]))
        target = np.zeros((len(radii), 2))  # where each giving-way piece's conflict is
        target[i[act_i]] = self.centers[j[act_i]]
        target[j[act_j]] = self.centers[i[act_j]]
        act = np.zeros(len(radii), dtype=bool)
        act[i[act_i]] = True
        act[j[act_j]] = True
        return act & ~self.robot_bad, target

    def cut(self, p: Pieces, act: np.ndarray, target: np.ndarray, robot_radius: float,
            fit_tolerance: float) -> None:
        """Cut the pieces that give way, and those too near the robot (``p.is_start``)."""
        starts, counts, whole, bad = self.starts, self.counts, self.whole, self.robot_bad
        p.whole_at[starts[(act | bad) & whole]] = False
        split = act & ~whole
        if np.count_nonzero(split):
            p.is_start[split_points(p.x, p.y, starts, self.ends, self.owner, target,
                                    p.noise2, fit_tolerance)[split]] = True
        split = bad & ~whole
        if np.count_nonzero(split):
            # cut into n equal parts, n = 2 r / (distance to the robot - robot_radius)
            room = np.minimum.reduceat(p.robot_dist, starts) - robot_radius
            n = np.minimum(np.maximum(np.ceil(2.0 * self.radii / np.maximum(room, _TINY)),
                                      _MIN_ROBOT_CUT), counts)
            n = np.where(split, n, 1).astype(int)
            piece = np.repeat(np.arange(len(starts)), n - 1)
            nth = np.arange(len(piece)) - np.repeat(np.cumsum(n - 1) - (n - 1), n - 1) + 1
            p.is_start[starts[piece] + (nth * counts[piece]) // n[piece]] = True


def resolve(p: Pieces, sensor: np.ndarray, robot: np.ndarray, robot_radius: float,
            join: float, fit_tolerance: float, max_iterations: int) -> Round:
    """Return the last round of the conflict rule: pieces re-cut until nothing conflicts."""
    for round_no in range(max_iterations + 1):
        now = Round(p, sensor, robot, robot_radius, join)
        conflicts = now.pairs[2].size - np.count_nonzero(now.pairs[2])
        robot_bad = np.count_nonzero(now.robot_bad)
        if (conflicts == 0 and not robot_bad) or round_no == max_iterations:
            break
        act, target = now.give_way(p)
        if not (np.count_nonzero(act) or robot_bad):
            break
        now.cut(p, act, target, robot_radius, fit_tolerance)
    return now


def drop_inside(now: Round) -> tuple:
    """
    Return (keep, host): the circles not inside another one, and every circle's host.

    A circle inside another one is dropped: its points are covered by the other (followed
    along chains: a inside b inside c).
    """
    i, j, inside = now.pairs
    keep = np.ones(len(now.radii), dtype=bool)
    keep[i[inside]] = False
    host = np.arange(len(now.radii))
    host[i[inside]] = j[inside]
    return keep, jump_to_roots(host)
