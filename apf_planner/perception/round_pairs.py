# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The overlapping circles of a conflict round: found anew, or updated from the round before.

A round keeps its *near pairs*: pairs a < b of finite circles, among them every pair with
``|c_a - c_b| <= r_a + r_b + margin`` (the round's ``margin``, NEAR_MARGIN in a first round);
its overlapping pairs are the near pairs with a gap <= 0 (``gap_rule``, the conflict rule's
exact test), so any superset of them gives the same overlaps.

**The update rule** (a round after a cut, ``updated_near_pairs``).  Every circle of the new
round belongs to one piece of the round before (the piece its points were in, ``old``): it
lies *inside* that piece's circle when ``|c - C| + r <= R + INSIDE`` (a circle not cut and
not changed is inside its own), else it is *new*.  With margin ``m' = m - 2 INSIDE``, the
near pairs of the new round are

1. the pairs of two inside circles whose old circles were a near pair, or one circle cut in
   two or more (siblings): by the triangle inequality, two circles inside A and B within
   ``r_a + r_b + m'`` of each other put A and B within ``R_A + R_B + m`` (a near pair);
2. the pairs of a new circle with any circle, from a broad phase over the new circles alone
   (``near_pairs_of``);

each kept when it is near (``near_rule``).  So every pair within ``m'`` is listed: the
overlaps are exactly those a broad phase over all circles would find.  The margin shrinks by
2 INSIDE per round, so the caller starts afresh (a first round) when it falls below half of
NEAR_MARGIN (after about 250 rounds).

Cost: O(P + Q) for P near pairs of the round before and Q candidates of the new circles, in
place of a broad phase over all K circles (O(K log K) with a large constant).
"""

from __future__ import annotations

from typing import Optional

import numpy as np

from ..world.disks import expand_ranges, iter_overlapping_pairs, overlapping_pairs

#: A first round's near-pair margin (m): far above rounding (1e-13 m at 1 km), far below
#: any length that matters; the near pairs are a superset of the overlaps by that much.
NEAR_MARGIN = 1e-6
#: How far (m) a circle may stick out of its old piece's circle and still count as inside it
#: (rounding: the zero-radius circle of a point on the old circle's edge).
INSIDE = 1e-9
#: The broad phase over new circles (a sweep along x) is taken while it tests at most this
#: many candidates per circle (the broad phase of world/disks.py otherwise).
_SWEEP_CANDIDATES = 96
#: Relative slack of the squared pre-test of ``near_rule`` over the exact rule (rounding).
_SQUARED_SLACK = 1.0 + 1e-9
#: Up to this many comparisons the new circles are compared with every circle at once.
_DENSE_PAIRS = 1 << 15


def finite_circles(centers: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """Return which circles have finite centres and radii (the others overlap nothing)."""
    # three 1-D tests: ``np.isfinite(centers).all(axis=1)`` costs several times as much
    return np.isfinite(radii) & np.isfinite(centers[:, 0]) & np.isfinite(centers[:, 1])


def gap_rule(centers: np.ndarray, radii: np.ndarray, a: np.ndarray, b: np.ndarray) -> tuple:
    """Keep the candidate pairs a < b that overlap: |c_a - c_b| - r_a - r_b <= 0."""
    if a.size == 0:                  # nothing overlaps (the usual round of a clean scan)
        return a, b
    x, y = centers[:, 0], centers[:, 1]
    dist = np.hypot(x[a] - x[b], y[a] - y[b])
    hit = (dist - radii[a] - radii[b] <= 0.0).nonzero()[0]
    return a[hit], b[hit]


def near_rule(centers: np.ndarray, radii: np.ndarray, a: np.ndarray, b: np.ndarray,
              margin: float) -> tuple:
    """Keep the candidate pairs that are near: |c_a - c_b| <= r_a + r_b + margin."""
    x, y = centers[:, 0].copy(), centers[:, 1].copy()     # contiguous: faster gathers
    dx, dy = x[a] - x[b], y[a] - y[b]
    reach = (radii[a] + radii[b]) + margin
    # a cheap squared test with slack first (a superset: hypot's rounding is far below the
    # slack), then the exact rule with hypot on the few candidates it leaves
    keep = (dx * dx + dy * dy <= (reach * _SQUARED_SLACK) ** 2).nonzero()[0]
    keep = keep[np.hypot(dx[keep], dy[keep]) <= reach[keep]]
    return a[keep], b[keep]


def near_pairs(centers: np.ndarray, radii: np.ndarray, margin: float = NEAR_MARGIN) -> tuple:
    """Return the near pairs a < b of all finite circles (world/disks.py's broad phase)."""
    finite = finite_circles(centers, radii)
    if finite.all():
        return overlapping_pairs(centers, radii, margin)
    index = finite.nonzero()[0]
    if index.size < 2:
        return np.empty(0, dtype=int), np.empty(0, dtype=int)
    a, b = overlapping_pairs(centers[index], radii[index], margin)
    return index[a], index[b]


def near_pairs_of(centers: np.ndarray, radii: np.ndarray, new: np.ndarray,
                  margin: float) -> tuple:
    """
    Return the near pairs a < b with a ``new`` circle (in no particular order).

    Few new circles (at most _DENSE_PAIRS comparisons) are compared with every circle.  Else
    boxes in a grid: every finite circle's box (its centre +- r + margin / 2) is listed in
    every cell of side ``h`` it touches, h twice the median radius plus the margin (at most
    4 K + 16 cells); two circles can be near only if their boxes overlap, so only if they
    share a cell.  Every new circle looks at the circles listed in its own cells; a pair is
    taken in one cell only (the one holding the lower left corner of the two boxes'
    overlap), a pair of two new circles from its lower index.  Listing costs O(K) cells for
    radii up to about h; when it would list more than _SWEEP_CANDIDATES cells per circle
    (a few huge circles), the broad phase of world/disks.py restricted to the new circles
    (``active``), which sorts the circles by size first.
    """
    finite = finite_circles(centers, radii)
    k = len(radii)
    query = (new & finite).nonzero()[0]
    if query.size == 0:
        return np.empty(0, dtype=int), np.empty(0, dtype=int)
    if query.size * k <= _DENSE_PAIRS:       # few: every new circle against every circle
        # |dx| within the largest reach first (necessary: the distance is at least |dx|):
        # the circles in that x interval, from the circles sorted by x (a sort and two
        # searches, not a (new, K) table); the exact rule then on the few pairs it leaves
        x = centers[:, 0]
        widest = float((radii if finite.all() else radii[finite]).max(initial=0.0))
        reach = (radii[query] + (widest + margin)) * (1.0 + 1e-9)
        by_x = np.argsort(x, kind='stable')         # non-finite x last, then dropped
        sorted_x = x[by_x]
        row, at = expand_ranges(np.searchsorted(sorted_x, x[query] - reach, side='left'),
                                np.searchsorted(sorted_x, x[query] + reach, side='right'))
        a, b = query[row], by_x[at]
        keep = (finite[b] & (~new[b] | (b > a))).nonzero()[0]
        a, b = a[keep], b[keep]
        return near_rule(centers, radii, np.minimum(a, b), np.maximum(a, b), margin)
    index = finite.nonzero()[0]
    x, y = centers[index, 0], centers[index, 1]
    half = (radii[index] + 0.5 * margin) * (1.0 + 1e-9)
    x0, y0, x1, y1 = x - half, y - half, x + half, y + half
    low_x, low_y = float(x0.min()), float(y0.min())
    wx, wy = float(x1.max()) - low_x, float(y1.max()) - low_y
    most = 4.0 * index.size + 16.0
    cell = max(2.0 * float(np.median(half)), 2.0 * np.sqrt(wx * wy / most),
               4.0 * (wx + wy) / most)
    rows = int(wy / cell) + 1
    c0, c1 = ((x0 - low_x) / cell).astype(int), ((x1 - low_x) / cell).astype(int)
    r0, r1 = ((y0 - low_y) / cell).astype(int), ((y1 - low_y) / cell).astype(int)
    span = r1 - r0 + 1
    listed = int(np.sum((c1 - c0 + 1) * span))
    if listed <= _SWEEP_CANDIDATES * k:
        # every (circle, cell) of the circles' boxes, sorted by cell
        circle, t = expand_ranges(np.zeros(index.size, dtype=int), (c1 - c0 + 1) * span)
        key = (c0[circle] + t // span[circle]) * rows + r0[circle] + t % span[circle]
        order = np.argsort(key, kind='stable')
        key, circle = key[order], circle[order]
        start = np.searchsorted(key, key, side='left')
        stop = np.searchsorted(key, key, side='right')
        mine = new[index[circle]].nonzero()[0]            # the new circles' cells
        slot, pos = expand_ranges(start[mine], stop[mine])
        qa, qb, at = circle[mine[slot]], circle[pos], key[mine[slot]]
        a, b = index[qa], index[qb]
        corner = (((np.maximum(x0[qa], x0[qb]) - low_x) / cell).astype(int) * rows
                  + ((np.maximum(y0[qa], y0[qb]) - low_y) / cell).astype(int))
        keep = ((corner == at) & (~new[b] | (b > a))).nonzero()[0]
        a, b = a[keep], b[keep]
        return near_rule(centers, radii, np.minimum(a, b), np.maximum(a, b), margin)
    found = list(iter_overlapping_pairs(centers[index], radii[index], margin,
                                        active=new[index]))
    if not found:
        return np.empty(0, dtype=int), np.empty(0, dtype=int)
    return (index[np.concatenate([q for q, _ in found])],
            index[np.concatenate([g for _, g in found])])


def updated_near_pairs(centers: np.ndarray, radii: np.ndarray, old: np.ndarray,
                       last_centers: np.ndarray, last_radii: np.ndarray, last_near: tuple,
                       margin: float, changed: Optional[np.ndarray] = None) -> tuple:
    """
    Return the near pairs a < b (sorted) of a round after a cut: the update rule.

    ``old`` is the piece of the round before that every circle belongs to (non-decreasing;
    every piece of the round before has one circle at least: a cut only splits pieces),
    ``last_*`` that round's circles and near pairs, ``margin`` the new round's margin (at
    most the old one less 2 INSIDE).  ``changed`` (optional) lists the circles that may
    differ from their old piece's circle: the others are that circle (inside it).
    """
    k = len(radii)
    if changed is None:
        changed = np.arange(k)
        inside = np.empty(k, dtype=bool)
    else:
        inside = np.ones(k, dtype=bool)
    was = old[changed]
    step = np.hypot(centers[changed, 0] - last_centers[was, 0],
                    centers[changed, 1] - last_centers[was, 1])
    inside[changed] = step + radii[changed] <= last_radii[was] + INSIDE
    pa, pb = last_near
    if k == len(last_radii):     # no piece cut (cuts only add pieces): old is 0 .. k - 1
        a, b, cut = pa, pb, ()
    else:
        # the circles of every old piece: first[o] .. first[o] + count[o] - 1
        count = np.bincount(old, minlength=len(last_radii))
        first = np.cumsum(count) - count
        ca, cb = count[pa], count[pb]
        row, t = expand_ranges(np.zeros(pa.size, dtype=int), ca * cb)
        a = first[pa][row] + t // cb[row]
        b = first[pb][row] + t % cb[row]
        cut = (count > 1).nonzero()[0]
    if len(cut):                                  # siblings: pairs within one old piece
        row, t = expand_ranges(np.zeros(cut.size, dtype=int), count[cut] * count[cut])
        i, j = first[cut][row] + t // count[cut][row], first[cut][row] + t % count[cut][row]
        later = i < j
        a, b = np.concatenate((a, i[later])), np.concatenate((b, j[later]))
    both = (inside[a] & inside[b]).nonzero()[0]
    a, b = near_rule(centers, radii, a[both], b[both], margin)
    c, d = near_pairs_of(centers, radii, ~inside, margin)
    a, b = np.concatenate((a, c)), np.concatenate((b, d))
    order = np.argsort(a * k + b, kind='stable')
    return a[order], b[order]
