# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The smallest enclosing circle of groups of circles (the merge rule's new obstacles).

``enclose_groups`` finds, for every group at once, the smallest circle (C, R) with
R >= |C - c_i| + r_i for every member.  It is exact (to rounding): the farthest-violator
iteration of LP-type problems, vectorised over all groups.  Each group keeps a basis of at
most three support circles; the member that sticks out farthest joins it and the new basis
is the best of the subsets that contain it (the circle itself, the circle of two tangent
circles, or the Apollonius circle of three).  The radius only grows, so the iteration ends;
its final radius is recomputed as max_i(|C - c_i| + r_i) over all members and padded by
_ENCLOSE_PAD, so the circle always encloses them, even after the iteration cap.
"""

from __future__ import annotations

from typing import Tuple

import numpy as np

from . import disks as spatial

#: Farthest-violator iterations per enclosing circle (the result encloses even at the cap).
MAX_ENCLOSE_ITERATIONS = 200

#: Enclosing radii grow by this much (relative) so that rounding never lets a member out.
_ENCLOSE_PAD = 1e-12

#: Below this |quadratic coefficient| the Apollonius equation in R is linear.
_LINEAR = 1e-12

# Candidate supports of the farthest-violator step: slot 3 is the violator, slots 0-2 the
# current basis (repeated indices stand for fewer supports).
_SINGLE = np.array([[3, 3, 3]])
_PAIRS = np.array([[0, 3, 3], [1, 3, 3], [2, 3, 3]])
_TRIPLES = np.array([[0, 1, 3], [0, 2, 3], [1, 2, 3]])


def enclosing_circle(centers: np.ndarray, radii: np.ndarray) -> Tuple[np.ndarray, float]:
    """
    Return (C, R), the smallest circle enclosing every disk: R >= |C - c_i| + r_i for all i.

    Exact up to rounding (see the module docstring); R is padded by a relative 1e-12.
    """
    centers = np.asarray(centers, dtype=float).reshape(-1, 2)
    radii = np.asarray(radii, dtype=float).reshape(-1)
    if radii.size == 0:
        raise ValueError('no circles to enclose')
    c, r = enclose_groups(centers, radii, np.zeros(radii.size, dtype=np.intp), 1,
                          pad_singletons=True)
    return c[0], float(r[0])


def _group_max(values: np.ndarray, starts: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Per contiguous group (starting at ``starts``): the maximum and its first position."""
    top = np.maximum.reduceat(values, starts)
    sizes = np.diff(np.append(starts, values.size))
    hit = values == np.repeat(top, sizes)
    pos = np.where(hit, np.arange(values.size), values.size)
    return top, np.minimum.reduceat(pos, starts)


def enclose_groups(centers: np.ndarray, radii: np.ndarray, group: np.ndarray, count: int,
                   pad_singletons: bool = False) -> Tuple[np.ndarray, np.ndarray]:
    """
    Smallest enclosing circle of every group of circles (``group[i]`` in [0, count)).

    Groups of one circle are copied unchanged (unless ``pad_singletons``); the others run
    the farthest-violator iteration together, each step vectorised over the groups.
    """
    sizes = np.bincount(group, minlength=count)
    order = np.argsort(group, kind='stable')
    x, y, r = centers[order, 0], centers[order, 1], radii[order]
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.intp)
    out_c = np.empty((count, 2))
    out_r = np.empty(count)
    single = sizes == 1
    out_c[single] = np.column_stack([x[starts[single]], y[starts[single]]])
    out_r[single] = r[starts[single]]
    multi = np.flatnonzero(sizes > 1) if not pad_singletons else np.flatnonzero(sizes > 0)
    if multi.size == 0:
        return out_c, out_r

    # Basis: start from each group's largest circle (three slots, repeated).
    _, biggest = _group_max(r, starts)
    basis = np.repeat(biggest[multi, None], 3, axis=1)
    cx, cy, cr = x[basis[:, 0]], y[basis[:, 0]], r[basis[:, 0]].copy()
    active = np.arange(multi.size)
    for _ in range(MAX_ENCLOSE_ITERATIONS):
        g = multi[active]
        row, member = spatial.expand_ranges(starts[g], starts[g] + sizes[g])
        out = np.hypot(x[member] - cx[active][row], y[member] - cy[active][row]) + r[member]
        block = np.concatenate([[0], np.cumsum(sizes[g])[:-1]]).astype(np.intp)
        top, at = _group_max(out, block)
        tol = _ENCLOSE_PAD * 0.01 * (1.0 + cr[active] + np.abs(cx[active]) + np.abs(cy[active]))
        violated = top - cr[active] > tol
        active, violator = active[violated], member[at[violated]]
        if active.size == 0:
            break
        slots = np.column_stack([basis[active], violator])
        best_c, best_r, best_basis = _best_support(x, y, r, slots)
        cx[active], cy[active], cr[active] = best_c[:, 0], best_c[:, 1], best_r
        basis[active] = best_basis

    # The radius that encloses every member, whatever the iteration reached.
    row, member = spatial.expand_ranges(starts[multi], starts[multi] + sizes[multi])
    out = np.hypot(x[member] - cx[row], y[member] - cy[row]) + r[member]
    top, _ = _group_max(out, np.concatenate([[0], np.cumsum(sizes[multi])[:-1]]).astype(np.intp))
    out_c[multi] = np.column_stack([cx, cy])
    out_r[multi] = top + _ENCLOSE_PAD * (1.0 + top + np.abs(cx) + np.abs(cy))
    return out_c, out_r


def _best_support(x: np.ndarray, y: np.ndarray, r: np.ndarray, slots: np.ndarray
                  ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """
    Return the smallest circle enclosing the four circles ``slots`` (G, 4), violator in slot 3.

    Candidate centres come from the supports that hold the violator: itself, itself with
    one basis circle (two tangent circles) and itself with two (the two Apollonius roots).
    Each candidate's radius is max_k(|C - c_k| + r_k) over the four circles, so every
    candidate encloses them and the smallest is the exact enclosing circle.
    Returns (centres (G, 2), radii (G,), new basis (G, 3)).
    """
    sx, sy, sr = x[slots], y[slots], r[slots]
    cand = [np.stack([sx[:, 3], sy[:, 3]], axis=-1)[:, None, :]]
    supports = [_SINGLE.repeat(slots.shape[0], axis=0)[:, None, :]]
    a, b = _PAIRS[:, 0], _PAIRS[:, 1]
    cand.append(_pair_center(sx[:, a], sy[:, a], sr[:, a], sx[:, b], sy[:, b], sr[:, b]))
    supports.append(np.broadcast_to(_PAIRS, (slots.shape[0],) + _PAIRS.shape))
    t = _TRIPLES
    roots = _apollonius_centers(*(v[:, t[:, k]] for k in range(3) for v in (sx, sy, sr)))
    cand.append(roots)
    supports.append(np.broadcast_to(np.concatenate([t, t]),
                                    (slots.shape[0], 2 * t.shape[0], 3)))
    cand = np.concatenate(cand, axis=1)
    supports = np.concatenate(supports, axis=1)
    with np.errstate(invalid='ignore'):
        reach = np.hypot(cand[:, :, None, 0] - sx[:, None, :],
                         cand[:, :, None, 1] - sy[:, None, :]) + sr[:, None, :]
    radius = reach.max(axis=2)
    radius[~np.isfinite(radius)] = np.inf
    best = np.argmin(radius, axis=1)
    rows = np.arange(slots.shape[0])
    chosen = supports[rows, best]
    return cand[rows, best], radius[rows, best], slots[rows[:, None], chosen]


def _pair_center(x1: np.ndarray, y1: np.ndarray, r1: np.ndarray,
                 x2: np.ndarray, y2: np.ndarray, r2: np.ndarray) -> np.ndarray:
    """
    Centre of the circle through the far sides of two circles (..., 2).

    C = (c1 + c2) / 2 + (c2 - c1) (r2 - r1) / (2 d), d = |c2 - c1|, radius (d + r1 + r2) / 2;
    NaN for d = 0 (then one circle holds the other and the single candidate wins).
    """
    dx, dy = x2 - x1, y2 - y1
    with np.errstate(invalid='ignore', divide='ignore'):
        t = 0.5 + 0.5 * (r2 - r1) / np.hypot(dx, dy)
    return np.stack([x1 + t * dx, y1 + t * dy], axis=-1)


def _apollonius_centers(x1: np.ndarray, y1: np.ndarray, r1: np.ndarray,
                        x2: np.ndarray, y2: np.ndarray, r2: np.ndarray,
                        x3: np.ndarray, y3: np.ndarray, r3: np.ndarray) -> np.ndarray:
    """
    Centres of the circles internally tangent to three circles: |P - c_k| = R - r_k.

    With c1 at the origin, subtracting the first equation from the others is linear:
    2 P . p_k = |p_k|^2 - r_k^2 + r1^2 + 2 R (r_k - r1), k = 2, 3, so P = P0 + P1 R, and
    |P|^2 = (R - r1)^2 is a quadratic in R.  Both roots are returned (..., 2 * T, 2); NaN
    where the centres are collinear or there is no real root.
    """
    with np.errstate(invalid='ignore', divide='ignore', over='ignore'):
        ax, ay, bx, by = x2 - x1, y2 - y1, x3 - x1, y3 - y1
        det = 2.0 * (ax * by - ay * bx)
        u2 = ax * ax + ay * ay - r2 * r2 + r1 * r1
        u3 = bx * bx + by * by - r3 * r3 + r1 * r1
        w2, w3 = 2.0 * (r2 - r1), 2.0 * (r3 - r1)
        p0x, p0y = (u2 * by - u3 * ay) / det, (u3 * ax - u2 * bx) / det
        p1x, p1y = (w2 * by - w3 * ay) / det, (w3 * ax - w2 * bx) / det
        qa = p1x * p1x + p1y * p1y - 1.0
        qb = 2.0 * (p0x * p1x + p0y * p1y + r1)
        qc = p0x * p0x + p0y * p0y - r1 * r1
        disc = np.sqrt(qb * qb - 4.0 * qa * qc)
        linear = np.abs(qa) < _LINEAR
        root_a = np.where(linear, -qc / qb, (-qb + disc) / (2.0 * qa))
        root_b = np.where(linear, -qc / qb, (-qb - disc) / (2.0 * qa))
        big_r = np.concatenate([root_a, root_b], axis=-1)
        px = np.concatenate([p0x, p0x], axis=-1) + np.concatenate([p1x, p1x], axis=-1) * big_r
        py = np.concatenate([p0y, p0y], axis=-1) + np.concatenate([p1y, p1y], axis=-1) * big_r
        ox, oy = np.concatenate([x1, x1], axis=-1), np.concatenate([y1, y1], axis=-1)
    return np.stack([px + ox, py + oy], axis=-1)
