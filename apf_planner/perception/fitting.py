# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Circles fitted to the points of a scan's objects: the whole-object, piece and slab rules.

The rules themselves (what each circle is, and why) are stated in scan_obstacles.py's
docstring; this module computes them for every group of points at once, groups being runs
``[starts, ends)`` of an array (numpy ``reduceat``, no Python loop over groups):

* ``object_circles``: the whole-object rule (a round object's fitted circle, else one as
  deep as wide behind the chord);
* ``along_object``, ``parts_and_noise``: the piece rule's positions along an object, its
  jumps and every point's range noise;
* ``piece_axes``, ``slab_circles``: the slab rule (each piece of a long object owns the slab
  between the middles of the gaps to its neighbours), for all pieces or for a few of them
  (``runs``: their points), with the same numbers either way;
* ``corners``, ``split_points``: where a piece is cut (its corner, or its point nearest a
  conflict).
"""

from __future__ import annotations

import numpy as np

from ..world.disks import expand_ranges
from ..world.geometry import principal_axis

#: Half-width (points) of the moving average that smooths an object's polyline.
SMOOTHING = 4
#: Neighbouring pieces share a slab boundary when their axes differ by less than 30 degrees.
_LINK_COS = np.cos(np.radians(30.0))
#: A chord shorter than this (m) is a point: its normal is the view direction instead.
_POINT_CHORD = 5e-10
#: The least-squares circle needs this many points (two fit any circle through them).
_MIN_FIT = 3
#: A fit whose normal matrix has det below this share of its trace^2 is degenerate (points
#: on a line): no circle.
_DEGENERATE_FIT = 1e-9
#: With independent range noise sigma on a straight object the second difference
#: 2 p_i - p_{i-1} - p_{i+1} has variance 6 sigma^2: a quarter of its square, over 1.5, is an
#: estimate of sigma^2.
_NOISE_OF_BEND = 0.25 / 1.5
#: A gap starts a new part when it is this many times wider than the gaps next to it.
_JUMP_RATIO = 3.0
#: Share of the gap between two slabs left free for rounding (a tenth: gaps of about a tenth
#: of the beam spacing between a wall's circles).
_ROUNDING_SHARE = 0.1
#: A free end's slab reaches at most this share of the gap to the object's next part.
_END_SHARE = 0.25
#: A corner counts when it is farther from the chord than the tolerance plus this many
#: times the piece's noise (noise alone rarely reaches 4 sigma).
_CORNER_SIGMAS = 4.0
#: A piece is split for a conflict within its middle half: not within 1/_MIDDLE of an end.
_MIDDLE = 4
#: Chords shorter than this (m) are not normalised by their length (no division by ~0).
_SHORT_CHORD = 1e-9
#: A per-group rule that only some groups need (3 points or more) runs on their points
#: alone (``runs``) when they hold at most this share of all points (a noisy scan's groups
#: are mostly single points), else on all groups at once: the same numbers either way.
SUBSET_SHARE = 0.5
_TINY = 1e-12


def object_circles(px: np.ndarray, py: np.ndarray, starts: np.ndarray, counts: np.ndarray,
                   owner: np.ndarray, sensor: np.ndarray, min_radius: float,
                   max_fit_radius: float, fit_tolerance: float) -> tuple:
    """
    Return the whole-object circles of the groups ``[starts, starts + counts)``.

    Centres (G, 2), radii and whether each group is round.

    The fit is the algebraic (Kasa) least-squares circle of the centred points.
    """
    last = starts + counts - 1
    fx, fy, lx, ly = px[starts], py[starts], px[last], py[last]
    mx, my = 0.5 * (fx + lx), 0.5 * (fy + ly)
    cx, cy = lx - fx, ly - fy
    half = 0.5 * np.hypot(cx, cy)
    # chord normal away from the sensor (a single point: the view direction)
    vx, vy = mx - sensor[0], my - sensor[1]
    has_chord = half > _POINT_CHORD
    nx, ny = np.where(has_chord, -cy, vx), np.where(has_chord, cx, vy)
    flip = np.where(nx * vx + ny * vy < 0.0, -1.0, 1.0) / np.maximum(np.hypot(nx, ny), _TINY)
    nx, ny = nx * flip, ny * flip

    fit = counts >= _MIN_FIT
    fitted = counts[fit].sum()
    if fitted > SUBSET_SHARE * len(px):     # most points in groups that can be round
        fit_x, fit_y, rho, rms, ok = _circle_fits(px, py, starts, counts, owner)
    else:
        # only the groups of _MIN_FIT points or more (the others cannot be round)
        fit_x, fit_y, rho, rms = np.zeros((4, len(starts)))
        ok = np.zeros(len(starts), dtype=bool)
        if fitted:
            which = fit.nonzero()[0]
            point, run_starts, run_owner = runs(starts, starts + counts, which)
            fit_x[which], fit_y[which], rho[which], rms[which], ok[which] = _circle_fits(
                px[point], py[point], run_starts, counts[which], run_owner)
    round_ = (ok & (rho <= np.minimum(max_fit_radius, 2.0 * half)) & (rms <= fit_tolerance)
              & ((fit_x - mx) * nx + (fit_y - my) * ny > 0.0))

    front = np.maximum.reduceat((mx[owner] - px) * nx[owner] + (my[owner] - py) * ny[owner],
                                starts)
    depth = np.maximum(np.maximum(half, min_radius) - np.maximum(front, 0.0), 0.0)
    centers = np.empty((len(starts), 2))
    ccx, ccy = centers[:, 0], centers[:, 1]
    np.copyto(ccx, np.where(round_, fit_x, mx + depth * nx))
    np.copyto(ccy, np.where(round_, fit_y, my + depth * ny))
    radius = np.sqrt(np.maximum.reduceat((px - ccx[owner]) ** 2 + (py - ccy[owner]) ** 2,
                                         starts))
    radius = np.where(round_, np.maximum(radius, rho), radius)
    return centers, radius, round_


def _circle_fits(px: np.ndarray, py: np.ndarray, starts: np.ndarray, counts: np.ndarray,
                 owner: np.ndarray) -> tuple:
    """
    Return the Kasa circles of the groups: centres (fx, fy), radii, RMS residuals, whether ok.

    The algebraic least-squares circle of the centred points; not ok below _MIN_FIT points
    or when the points lie on a line (_DEGENERATE_FIT).  A group's numbers depend on its own
    points alone (in their order).
    """
    ax, ay = np.add.reduceat(px, starts) / counts, np.add.reduceat(py, starts) / counts
    u, v = px - ax[owner], py - ay[owner]
    uu, vv, uv = u * u, v * v, u * v
    q = uu + vv
    suu, svv, suv = (np.add.reduceat(w, starts) for w in (uu, vv, uv))
    sa, sb = np.add.reduceat(u * q, starts), np.add.reduceat(v * q, starts)
    det = suu * svv - suv * suv
    ok = (counts >= _MIN_FIT) & (det > _DEGENERATE_FIT * (suu + svv) ** 2)
    det = np.where(ok, det, 1.0)
    uc = 0.5 * (svv * sa - suv * sb) / det
    vc = 0.5 * (suu * sb - suv * sa) / det
    fit_x, fit_y = ax + uc, ay + vc
    rho = np.sqrt(uc * uc + vc * vc + (suu + svv) / counts)
    residual = np.hypot(px - fit_x[owner], py - fit_y[owner]) - rho[owner]
    rms = np.sqrt(np.add.reduceat(residual * residual, starts) / counts)
    return fit_x, fit_y, rho, rms, ok


def along_object(px: np.ndarray, py: np.ndarray, starts: np.ndarray, counts: np.ndarray,
                 labels: np.ndarray) -> tuple:
    """
    Return every point's position along its object (m) and the unit tangents (tx, ty).

    The position is the arc length of the point's foot on a moving average of the object's
    polyline (2 * SMOOTHING + 1 points): unlike the raw polyline's arc length it follows the
    object, not the zigzag of noisy points.  The tangents are the smoothed polyline's, in
    beam order.
    """
    m = len(px)
    idx = np.arange(m)
    lo_obj, hi_obj = starts[labels], (starts + counts)[labels]
    lo = np.maximum(idx - SMOOTHING, lo_obj)
    hi = np.minimum(idx + SMOOTHING + 1, hi_obj)
    inv = 1.0 / (hi - lo)
    cx, cy = np.zeros(m + 1), np.zeros(m + 1)
    np.cumsum(px, out=cx[1:])
    np.cumsum(py, out=cy[1:])
    qx, qy = (cx[hi] - cx[lo]) * inv, (cy[hi] - cy[lo]) * inv
    tx, ty = qx[hi - 1] - qx[lo], qy[hi - 1] - qy[lo]
    size = np.maximum(np.hypot(tx, ty), _TINY)
    tx /= size
    ty /= size
    step = np.hypot(qx[1:] - qx[:-1], qy[1:] - qy[:-1])
    step[labels[1:] != labels[:-1]] = 0.0
    arc = np.zeros(m)
    np.cumsum(step, out=arc[1:])
    along = arc - arc[lo_obj] + (px - qx) * tx + (py - qy) * ty
    return along, tx, ty


def parts_and_noise(px: np.ndarray, py: np.ndarray, labels: np.ndarray,
                    jump: float) -> tuple:
    """
    Return where the parts start (bool (N,)) and every point's noise squared.

    The points are in along order.  An object starts a part, and so does a jump: a gap
    between consecutive points wider than ``jump`` and three times the gaps next to it.  The
    noise is |p_i - (p_{i-1} + p_{i+1}) / 2|^2 / 1.5 (sigma^2 for range noise sigma on a
    straight object; 0 at an object's ends).
    """
    m = len(px)
    new = np.ones(m, dtype=bool)
    noise2 = np.zeros(m)
    if m < 2:
        return new, noise2
    same = labels[1:] == labels[:-1]
    new[1:] = ~same
    dx, dy = px[1:] - px[:-1], py[1:] - py[:-1]
    if m > 2:
        inner = same[:-1] & same[1:]
        ddx, ddy = dx[:-1] - dx[1:], dy[:-1] - dy[1:]
        noise2[1:-1] = np.where(inner, (ddx * ddx + ddy * ddy) * _NOISE_OF_BEND, 0.0)
    gap = np.where(same, np.hypot(dx, dy), np.inf)           # gap[i]: from point i to i + 1
    near = np.full(m - 1, np.inf)    # near[i]: the narrower of the gaps next to gap[i]
    near[1:] = gap[:-1]
    np.minimum(near[:-1], gap[1:], out=near[:-1])
    new[1:] |= np.isfinite(gap) & (gap > jump) & (gap > _JUMP_RATIO * near)
    return new, noise2


def runs(starts: np.ndarray, ends: np.ndarray, which: np.ndarray) -> tuple:
    """
    Return the points of the groups ``which`` of ``[starts, ends)``, one run after another.

    (point indices, the runs' starts in that list, the run of every listed point): the
    per-group rules computed on a few groups see exactly the points they would see among
    all groups, in the same order, so they give the same numbers.
    """
    owner, point = expand_ranges(starts[which], ends[which])
    counts = ends[which] - starts[which]
    return point, np.cumsum(counts) - counts, owner


def piece_axes(px: np.ndarray, py: np.ndarray, tx: np.ndarray, ty: np.ndarray,
               starts: np.ndarray, ends: np.ndarray, owner: np.ndarray,
               sensor: np.ndarray) -> np.ndarray:
    """
    Return the pieces' axes table (AXES rows, one column per piece).

    The chord middles, half-chords, axes and normals away from the sensor of the pieces
    ``[starts, ends)`` (``owner``: the piece of every point).  The axis is the direction of
    the piece's least-squares line; for a piece of few points the mean smoothed tangent (the
    line through a few noisy points can point anywhere); it runs from the piece's first point
    towards its last.  ``flip`` is the sign that turns (-ay, ax) into the normal; then the
    pieces' first and last points.  A column depends on its piece's points alone.
    """
    counts = ends - starts
    last = ends - 1
    fx, fy, lx, ly = px[starts], py[starts], px[last], py[last]
    mx, my = 0.5 * (fx + lx), 0.5 * (fy + ly)
    cx, cy = lx - fx, ly - fy
    half = 0.5 * np.hypot(cx, cy)
    ux = px - (np.add.reduceat(px, starts) / counts)[owner]
    uy = py - (np.add.reduceat(py, starts) / counts)[owner]
    ax, ay = principal_axis(np.add.reduceat(ux * uy, starts),
                            np.add.reduceat(ux * ux - uy * uy, starts))
    few = counts <= 2 * SMOOTHING
    if np.count_nonzero(few):
        sx, sy = np.add.reduceat(tx, starts), np.add.reduceat(ty, starts)
        size = np.maximum(np.hypot(sx, sy), _TINY)
        ax, ay = np.where(few, sx / size, ax), np.where(few, sy / size, ay)
    flip = np.where(cx * ax + cy * ay < 0.0, -1.0, 1.0)
    ax *= flip
    ay *= flip
    flip = np.where(ax * (my - sensor[1]) - ay * (mx - sensor[0]) < 0.0, -1.0, 1.0)
    return np.array((mx, my, half, ax, ay, -ay * flip, ax * flip, flip, fx, fy, lx, ly))


def adjacent(index: np.ndarray, k: int, step: int, closed: bool) -> np.ndarray:
    """Return the next (step 1) or previous (-1) piece of ``index`` of k (a ring wraps)."""
    other = index + step
    end, wrap = (k - 1, 0) if step > 0 else (0, k - 1)
    other[index == end] = wrap if closed else end
    return other


def _junctions(axes: np.ndarray, here, index: np.ndarray, nxt: np.ndarray, part: np.ndarray,
               obj: np.ndarray, slack: float) -> tuple:
    """
    Return the junctions between the pieces ``index`` (``here``: they, or a slice) and ``nxt``.

    (jx, jy, margin here, margin next, linked, end slack), by the slab rule of
    ``slab_circles``: a junction depends on its two pieces' axes alone.
    """
    half, ax, ay, lx, ly = (axes[row, here] for row in (2, 3, 4, 10, 11))
    fxn, fyn, axn, ayn = (axes[row, nxt] for row in (8, 9, 3, 4))
    jx, jy = 0.5 * (lx + fxn), 0.5 * (ly + fyn)
    gap = np.hypot(fxn - lx, fyn - ly)
    cos_a = ax * axn + ay * ayn
    tan_half = np.abs(ax * ayn - ay * axn) / np.maximum(1.0 + cos_a, _TINY)
    rounding, half_gap = _ROUNDING_SHARE * gap, 0.5 * gap
    margin_here = tan_half * (half + half_gap) + rounding                 # this end
    margin_next = tan_half * (axes[2, nxt] + half_gap) + rounding         # next start
    neighbour = nxt != index
    linked = neighbour & (part[nxt] == part[here]) & (cos_a > _LINK_COS)
    # a free end gets ``slack`` beyond its last point; if another part of the object
    # follows, a quarter of the gap to it at most
    end_slack = np.where(neighbour & (obj[nxt] == obj[here]),
                         np.minimum(slack, _END_SHARE * gap), slack)
    return jx, jy, margin_here, margin_next, linked, end_slack


def slab_circles(px: np.ndarray, py: np.ndarray, starts: np.ndarray, ends: np.ndarray,
                 owner: np.ndarray, axes: np.ndarray, which, part: np.ndarray, obj: np.ndarray,
                 closed: bool, slack: float) -> tuple:
    """
    Return the slab-rule circles of the pieces ``which``: centres (K', 2) and radii.

    ``axes`` is the table of all K pieces (``piece_axes``), ``part`` and ``obj`` the part and
    object of every piece; ``which`` the pieces wanted (None: all, in order), ``px, py``
    their points one piece after another (``runs``), ``[starts, ends)`` every piece's run
    there and ``owner`` the piece (0 to K' - 1) of every point.  A circle depends on the
    points of its piece and the axes of its piece and its two neighbours, so a few circles
    can be recomputed alone.  (One function of ~50 lines: the slab and the circle in it are
    one computation on the same per-piece arrays.)
    """
    k = axes.shape[1]
    index = np.arange(k) if which is None else which
    nxt, prv = adjacent(index, k, 1, closed), adjacent(index, k, -1, closed)
    # junction between piece p and the next one: the middle of the gap.  The two circles
    # stay on their sides of the line through it across the mean of the two axes when each
    # keeps tan(a / 2) * (its half-width) from it, a the angle between the axes (plus a tenth
    # of the gap for rounding).  Pieces at a corner (a > 30 degrees) are not linked.
    here = _junctions(axes, slice(None) if which is None else index, index, nxt, part, obj,
                      slack)
    if which is None:                       # the junctions before the pieces: one table
        before = tuple(v[prv] for v in here)
    else:
        before = _junctions(axes, prv, prv, adjacent(prv, k, 1, closed), part, obj, slack)
    jx, jy, margin_here, _, linked, end_slack = here
    pjx, pjy, _, pmargin, plinked, pslack = before
    mx, my, half, ax, ay, nx, ny, flip = axes[:8] if which is None else axes[:8, which]
    counts = ends - starts

    rx, ry = px - mx[owner], py - my[owner]
    axo, ayo = ax[owner], ay[owner]
    x = rx * axo + ry * ayo
    e = ry * axo - rx * ayo
    e *= flip[owner]
    x_min, x_max = np.minimum.reduceat(x, starts), np.maximum.reduceat(x, starts)
    has_prev = prv != index
    s0 = np.where(plinked & has_prev, (pjx - mx) * ax + (pjy - my) * ay + pmargin,
                  x_min - np.where(has_prev, pslack, slack))
    s1 = np.where(linked, (jx - mx) * ax + (jy - my) * ay - margin_here, x_max + end_slack)
    cx, width = 0.5 * (s0 + s1), 0.5 * (s1 - s0)
    # centre (cx, d) in the piece's frame: every point needs |e - d| <= sqrt(W^2 - (x - cx)^2)
    w2 = width[owner] ** 2 - (x - cx[owner]) ** 2
    w = np.sqrt(np.maximum(w2, 0.0))
    d_lo, d_hi = np.maximum.reduceat(e - w, starts), np.minimum.reduceat(e + w, starts)
    fits = (np.minimum.reduceat(w2, starts) >= 0.0) & (d_lo <= d_hi)
    depth = np.where(fits, d_hi, 0.5 * (d_lo + d_hi))
    single = counts == 1
    cx[single] = depth[single] = 0.0
    centers = np.empty((len(index), 2))
    ccx, ccy = centers[:, 0], centers[:, 1]
    np.add(mx + cx * ax, depth * nx, out=ccx)
    np.add(my + cx * ay, depth * ny, out=ccy)
    radii = np.sqrt(np.maximum.reduceat((px - ccx[owner]) ** 2 + (py - ccy[owner]) ** 2,
                                        starts))
    return centers, radii


def corners(px: np.ndarray, py: np.ndarray, starts: np.ndarray, ends: np.ndarray,
            owner: np.ndarray, noise2: np.ndarray, tolerance: float) -> tuple:
    """
    Return every piece's corner and whether it has one.

    The corner is the point farthest from the chord; it counts when it is farther than
    ``tolerance`` plus four times the piece's noise (``noise2``: per-point noise squared).
    """
    counts = ends - starts
    fx, fy = px[starts], py[starts]
    cx, cy = px[ends - 1] - fx, py[ends - 1] - fy
    scale = 1.0 / np.maximum(np.hypot(cx, cy), _SHORT_CHORD)
    cx, cy = (cx * scale)[owner], (cy * scale)[owner]
    dev = np.abs(cx * (py - fy[owner]) - cy * (px - fx[owner]))
    top = np.maximum.reduceat(dev, starts)
    m = len(px)
    at = np.minimum.reduceat(np.where(dev >= top[owner], np.arange(m), m), starts)
    sigma = np.sqrt(np.add.reduceat(noise2, starts) / counts)
    return at, (top > tolerance + _CORNER_SIGMAS * sigma) & (at > starts) & (at < ends - 1)


def split_points(px: np.ndarray, py: np.ndarray, starts: np.ndarray, ends: np.ndarray,
                 owner: np.ndarray, target: np.ndarray, noise2: np.ndarray,
                 corner_tolerance: float) -> np.ndarray:
    """
    Return where to split every piece (the first point of its second part).

    At its corner (``_corners``) if it has one; otherwise at its point nearest the conflict
    ``target``, kept within the piece's middle half.
    """
    counts = ends - starts
    corner, is_corner = corners(px, py, starts, ends, owner, noise2, corner_tolerance)
    dist = np.hypot(px - target[owner, 0], py - target[owner, 1])
    m = len(px)
    nearest = np.minimum.reduceat(
        np.where(dist <= np.minimum.reduceat(dist, starts)[owner], np.arange(m), m), starts)
    quarter = counts // _MIDDLE
    nearest = np.minimum(np.maximum(nearest, starts + quarter), ends - quarter)
    return np.minimum(np.maximum(np.where(is_corner, corner, nearest), starts + 1), ends - 1)
