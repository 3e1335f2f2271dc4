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

Cost: the first round O(K log K) for K circles (the broad phase of world/disks.py) and
O(N); a later round (the incremental rule of ``Round``, above INCREMENTAL_MIN circles) the
cost of the pieces it cut and the circles they changed (round_pairs.py), plus O(K + N) copies.
"""

from __future__ import annotations

from typing import Optional

import numpy as np

from ..world.disks import jump_to_roots
from .fitting import adjacent, piece_axes, runs, slab_circles, split_points
from .pieces import Pieces
from .round_pairs import gap_rule, INSIDE, NEAR_MARGIN, near_pairs, updated_near_pairs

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
#: Up to this many circles every round is computed afresh (numpy's per-call cost
#: outweighs what the incremental rule saves).
INCREMENTAL_MIN = 256
_TINY = 1e-12


def put_rows(a: np.ndarray, index: np.ndarray, rows: np.ndarray) -> None:
    """
    Set ``a[index] = rows`` for (K, 2) arrays ``a``: the same values, a column at a time.

    numpy's fancy assignment of whole rows costs several times as much for two columns
    (likewise ``np.take(a, index, axis=0)`` in place of ``a[index]`` below).
    """
    a[index, 0] = rows[:, 0]
    a[index, 1] = rows[:, 1]


def overlapping_circles(centers: np.ndarray, radii: np.ndarray) -> tuple:
    """
    Return the pairs (i, j) of overlapping circles (gap <= 0) and whether j contains i.

    A pair is listed once, as (i, j) with the smaller circle first (ties: the higher index
    first), in the order of (min(i, j), max(i, j)).  The broad phase is world/disks.py's
    (O(K log K) for K circles whatever their layout), widened by NEAR_MARGIN so that the
    exact rule (round_pairs.gap_rule) decides every touching pair.
    """
    return smaller_first(centers, radii, *gap_rule(centers, radii,
                                                   *near_pairs(centers, radii)))


def smaller_first(centers: np.ndarray, radii: np.ndarray, a: np.ndarray, b: np.ndarray
                  ) -> tuple:
    """Return the overlapping pairs a < b as (smaller, larger, larger contains smaller)."""
    if a.size == 0:                  # nothing overlaps (the usual round of a clean scan)
        return a, b, np.empty(0, dtype=bool)
    x, y = centers[:, 0], centers[:, 1]
    dist = np.hypot(x[a] - x[b], y[a] - y[b])
    ra, rb = radii[a], radii[b]
    swap = (ra > rb) | ((ra == rb) & (a < b))
    a, b = np.where(swap, b, a), np.where(swap, a, b)
    return a, b, dist + np.minimum(ra, rb) <= np.maximum(ra, rb)


class Round:
    """
    The circles of the pieces as ``Pieces.is_start`` cuts them now, and their conflicts.

    The first round computes every circle and every pair.  A later round (``last``: the
    round before it, whose cuts made this one) recomputes only what the cuts changed (the
    incremental rule): a piece's axes depend on its own points, its slab circle on its
    points and its neighbours' axes (fitting.slab_circles), a pair on its two circles.  So
    the axes of the pieces whose points changed, the circles of those pieces, of their
    neighbours and of whole-object pieces turned slab pieces, and the pairs with one of
    these circles are computed; everything else is carried over from ``last``.  The result
    is the same as computing everything again; the cost of a round is that of the cut
    pieces (and O(K + N) copies), not of the whole scan.  A round after one that cut no piece
    (whole-object circles turned slab pieces only) has the same pieces: its tables are
    copies, and no slab circle is recomputed.
    """

    def __init__(self, p: Pieces, sensor: np.ndarray, robot: np.ndarray, robot_radius: float,
                 join: float, last: Optional['Round'] = None) -> None:
        """Compute the circles (slab rule, whole-object circles) and their conflicts."""
        m = len(p.x)
        self.starts = starts = p.is_start.nonzero()[0]
        self.ends = ends = np.concatenate((starts[1:], [m]))
        self.counts = ends - starts
        self.owner = np.cumsum(p.is_start) - 1       # p.is_start[0]: the first piece
        self.whole = whole = p.whole_at[starts]
        piece_part, piece_obj = p.part[starts], p.labels[starts]
        slack = SLACK_SHARE * join
        if last is None:
            self.axes = piece_axes(p.x, p.y, p.tx, p.ty, starts, ends, self.owner, sensor)
            self.slab_centers, self.slab_radii = slab_circles(
                p.x, p.y, starts, ends, self.owner, self.axes, None, piece_part, piece_obj,
                p.ring, slack)
            self.centers, self.radii = self.slab_centers, self.slab_radii
            if len(starts) > INCREMENTAL_MIN:      # the next round may carry the slabs over
                self.centers, self.radii = self.centers.copy(), self.radii.copy()
            changed = whole.nonzero()[0]
        else:
            slab = self._carry(p, last, sensor)
            which = slab.nonzero()[0]
            if which.size:      # none when the round before cut no piece (only whole ones)
                point, run_starts, run_owner = runs(starts, ends, which)
                slab_c, self.slab_radii[which] = slab_circles(
                    p.x[point], p.y[point], run_starts, run_starts + self.counts[which],
                    run_owner, self.axes, which, piece_part, piece_obj, p.ring, slack)
                put_rows(self.slab_centers, which, slab_c)
            # and whole circles turned slab
            changed = moved = (slab | (last.whole[self._old] & ~whole)).nonzero()[0]
            put_rows(self.centers, changed, np.take(self.slab_centers, changed, axis=0))
            self.radii[changed] = self.slab_radii[changed]
            changed = changed[whole[changed]]
        if changed.size:
            put_rows(self.centers, changed, np.take(p.whole_c, piece_part[changed], axis=0))
            self.radii[changed] = p.whole_r[piece_part[changed]]
        self.half = self.axes[2]
        if last is None:
            self.margin = NEAR_MARGIN
            self.near = near_pairs(self.centers, self.radii)
        else:
            self.margin = last.margin - 2.0 * INSIDE
            self.near = updated_near_pairs(self.centers, self.radii, self._old, last.centers,
                                           last.radii, last.near, self.margin, moved)
        self.pairs = smaller_first(self.centers, self.radii,
                                   *gap_rule(self.centers, self.radii, *self.near))
        dx, dy = self.centers[:, 0] - robot[0], self.centers[:, 1] - robot[1]
        self.robot_bad = np.sqrt(dx * dx + dy * dy) <= self.radii + robot_radius
        if np.count_nonzero(p.robot_near):      # (usually no point is that near the robot)
            self.robot_bad &= ~np.logical_or.reduceat(p.robot_near, starts)

    def _carry(self, p: Pieces, last: 'Round', sensor: np.ndarray) -> np.ndarray:
        """Carry the axes and circles over from ``last``; return the slabs to recompute."""
        starts, k = self.starts, len(self.starts)
        if k == len(last.starts):      # no piece cut (cuts only add pieces): the same pieces
            self._old = np.arange(k)
            self.axes = last.axes      # (never written in place: a later round copies it)
            self.centers, self.radii = last.centers.copy(), last.radii.copy()
            self.slab_centers = last.slab_centers.copy()
            self.slab_radii = last.slab_radii.copy()
            return np.zeros(k, dtype=bool)
        self._old = old = np.searchsorted(last.starts, starts, side='right') - 1  # its piece
        same = self.counts == last.counts[old]                         # not cut since
        self.axes = last.axes[:, old]
        self.centers, self.radii = np.take(last.centers, old, axis=0), last.radii[old]
        self.slab_centers = np.take(last.slab_centers, old, axis=0)
        self.slab_radii = last.slab_radii[old]
        cut = (~same).nonzero()[0]
        slab = ~same
        if cut.size:
            point, run_starts, run_owner = runs(starts, self.ends, cut)
            self.axes[:, cut] = piece_axes(p.x[point], p.y[point], p.tx[point], p.ty[point],
                                           run_starts, run_starts + self.counts[cut],
                                           run_owner, sensor)
            slab[adjacent(cut, k, 1, p.ring)] = True
            slab[adjacent(cut, k, -1, p.ring)] = True
        return slab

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
        put_rows(target, i[act_i], np.take(self.centers, j[act_i], axis=0))
        put_rows(target, j[act_j], np.take(self.centers, i[act_j], axis=0))
        act = np.zeros(len(radii), dtype=bool)
        act[i[act_i]] = True
        act[j[act_j]] = True
        return act & ~self.robot_bad, target

    def cut(self, p: Pieces, act: np.ndarray, target: np.ndarray, robot_radius: float,
            fit_tolerance: float) -> None:
        """Cut the pieces that give way, and those too near the robot (``p.is_start``)."""
        starts, counts, whole, bad = self.starts, self.counts, self.whole, self.robot_bad
        p.whole_at[starts[(act | bad) & whole]] = False
        split = (act & ~whole).nonzero()[0]
        if split.size and len(starts) <= INCREMENTAL_MIN:
            # all pieces at once: for few pieces, fewer numpy calls than gathering some
            p.is_start[split_points(p.x, p.y, starts, self.ends, self.owner, target, p.noise2,
                                    fit_tolerance)[split]] = True
        elif split.size:                # the split points of these pieces alone
            point, run_starts, run_owner = runs(starts, self.ends, split)
            at = split_points(p.x[point], p.y[point], run_starts, run_starts + counts[split],
                              run_owner, np.take(target, split, axis=0), p.noise2[point],
                              fit_tolerance)
            p.is_start[point[at]] = True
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
    now = None
    for round_no in range(max_iterations + 1):
        fresh = (now is None or len(now.radii) <= INCREMENTAL_MIN
                 or now.margin - 2.0 * INSIDE < 0.5 * NEAR_MARGIN)
        now = Round(p, sensor, robot, robot_radius, join, None if fresh else now)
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
