# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
A 2-D lidar scan as sphere-world obstacles: conservative circles, fast (numpy only).

``scan_to_obstacles`` turns the fields of a ``sensor_msgs/LaserScan`` (plus the sensor pose
in the planning frame, the workspace disk and the robot radius) into ``ScanObstacles``:
circles that contain every scan point, the points, and the polyline ``segments`` of every
object for the per-step safety check (``ScanObstacles.clearance`` / ``segment_clearance``).
The rules, in the order they are applied (lengths in metres):

1. **Free space.**  A beam gives a point only if ``range_min <= range < range_max``.  NaN,
   inf and ranges outside that interval are free space (no point).  A reading *exactly at*
   ``range_max`` is free too: many drivers report ``range_max`` for "no return".  Beam ``i``
   points along ``yaw + angle_min + i * angle_increment`` from the sensor position.
2. **Workspace.**  Points outside the workspace disk (farther than ``workspace_radius``
   from ``workspace_center``) are dropped one by one: a wall that crosses the workspace
   boundary keeps its inside part.
3. **Objects.**  Consecutive points (in beam order) belong to one object when they are
   closer than ``join = max(cluster_tolerance, 2 * robot_radius)``: two objects closer than
   the robot's diameter are one, since the robot cannot pass between them.  Beams dropped by
   rules 1-2 between two points do not break an object by themselves: only the distance
   does.  In a full scan (``n * |angle_increment| >= 2 pi - |angle_increment| / 2``) the
   last point and the first are consecutive too; if every consecutive pair is joined the
   object is a closed ring (a robot inside a room).  ``segments`` joins the consecutive
   points of every object (a ring closed; an isolated point is a zero-length segment).
4. **Pieces.**  The points of an object are sorted by their position along a moving average
   of its polyline (so that range noise on a wall seen at a grazing angle cannot make two
   pieces interleave), and lengths along it are counted in units of the local piece length
   ``min(max_piece_length, |p - robot| - robot_radius)`` (``max_piece_length`` at points
   within ``robot_radius`` of the robot): pieces get shorter near the robot, so that their
   circles keep off it.  An object of at most one unit is one piece.  A longer object is cut
   into parts at its jumps (gaps wider than ``join / 2`` and three times the gaps next to
   them, e.g. where another object hides part of a wall); a part that is round (rule 5) is
   one piece, any other part is cut into pieces of equal length (at most one unit each),
   and each of those is cut once more at its corner, the point farthest from its chord, if
   that is farther than ``fit_tolerance`` plus four times the local range noise (estimated
   from how far each point lies from the middle of its two neighbours).
5. **One-piece objects and parts** get one circle containing all their points, with the
   unseen back side guessed:

   * *round*: when >= 3 points fit a circle (algebraic least squares) with RMS residual
     <= ``fit_tolerance``, radius <= ``max_fit_radius`` and <= the chord between the first
     and the last point (an arc of >= 60 degrees), centre on the far side of the chord from
     the sensor, the circle is the fitted one, radius enlarged to contain every point: a
     pillar seen from one side comes out as the pillar;
   * otherwise *as deep as wide*: with chord midpoint m, half-chord h, unit normal n of the
     chord pointing away from the sensor and front bulge s (how far the points reach in
     front of the chord, towards the sensor), the object is assumed to reach
     ``2 max(h, min_radius)`` behind its front: centre
     ``m + max(max(h, min_radius) - s, 0) n``, radius the largest centre-point distance.  A
     flat face gets the circle around the square behind it, a box seen as an L the circle
     through its corners, a single point a circle of radius ``min_radius`` just behind it.
6. **Pieces of long objects** (walls, long boxes, rings): each piece owns the slab across
   its axis (the direction of its points' least-squares line; of the smoothed polyline for
   a piece of few points) between the middles of the gaps to its neighbouring pieces, less
   a margin for the angle between their axes; at a free end, or where the next piece turns
   by more than 30 degrees, the slab reaches ``join / 4`` (at most a quarter of the gap to
   the next part) beyond the last point.  The circle is as wide as the slab, centred on its
   middle line, as far behind the wall (away from the sensor) as still contains every point:
   the circles of a wall are disjoint by construction, with gaps of about a tenth of the
   beam spacing.  If no such circle exists (a strongly curved piece, noise wider than the
   slab) the centre's depth is the middle of the two depths that bound it, and the radius
   grows to contain every point.  A piece of one point is a zero-radius circle at it.
7. **Conflicts.**  Then, round after round (at most ``max_iterations``): a circle
   *conflicts* when it overlaps another one (gap <= 0; a circle inside another one is not a
   conflict: it is dropped at the end and its points go to the other), or when it comes
   within ``robot_radius`` of ``robot_position`` (default: the sensor position), that is
   ``|robot - c| <= r + robot_radius``, although none of its own points does.  Of two
   overlapping circles the larger gives way, both when their radii are within 30 % (a
   rule-5 circle counts half its radius, so walls give way to pillars); a piece of fewer
   than 3 points, or too noisy to be split usefully (length^2 < 32 noise^2 (points - 1)),
   does not.  A rule-5 circle that gives way, or conflicts with the robot, becomes a rule-6
   piece; a piece that gives way is split in two at its corner if it has one (rule 4),
   else at its point nearest the other circle's centre, kept within its middle half; a
   piece that conflicts with the robot is cut into ``2 r / (d - robot_radius)`` equal
   pieces, d its points' distance to the robot.  A one-point piece cannot conflict with
   the robot.  Every point stays inside a circle whatever happens; what is left after the
   last round is reported (``overlapping_pairs``, ``robot_covered``).

What this means in a sphere world (the honest limit): a wall becomes a row of disjoint
circles of radius about ``max_piece_length / 2`` centred a little behind the wall, so a
circle bulges up to that far into the room; near the robot, at concave room corners and next
to other objects the pieces get shorter (the corner of a room is a fan of small circles).
The circles are disjoint, but the gaps between a wall's circles are far narrower than the
robot: grown by ``robot_radius`` they overlap, so a merge rule on *grown* disks would melt a
wall into one huge circle, and even merging overlapping raw circles can cascade along a wall
where some remain (noisy corners).  The gaps are closed for the robot by the per-step check
on ``segments``: a robot whose centre keeps ``segment_clearance > robot_radius`` cannot pass
through any object.  A corridor narrower than about ``max_piece_length`` plus the robot's
diameter is blocked by the circles although the robot fits: lower ``max_piece_length``
there (more, smaller circles).  Range noise comparable to the point spacing (dense scans)
leaves some overlaps at corners: they are reported, not hidden.

Cost: a fixed number of vectorised numpy operations per round (no Python loop over beams,
objects or pieces), O(N log N) in the N points; typically 1-3 rounds.
``benchmarks/scan_bench.py`` measures it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence, Union

import numpy as np

from ..world.disks import jump_to_roots, overlapping_pairs
from ..world.geometry import is_full_scan, nearest_segment_distance, norm
from .scan_points import bin_points, MAX_BINS, objects, polylines, scan_points

#: Of two overlapping circles both give way when their (weighted) radii are this close.
_GIVE_WAY_RATIO = 0.7
#: Weight of a one-circle object's radius when choosing who gives way.
_WHOLE_OBJECT_WEIGHT = 0.5
#: Neighbouring pieces share a slab boundary when their axes differ by less than 30 degrees.
_LINK_COS = np.cos(np.radians(30.0))
#: The broad phase's margin (m) over the exact overlap rule: rounding never drops a pair.
_PAIR_SLACK = 1e-9
#: A piece of length l, n points and noise sigma is split for an overlap only if
#: l^2 >= _NOISE_SPLIT sigma^2 (n - 1): the halves of a noisier one would overlap again.
_NOISE_SPLIT = 32.0
#: A piece of fewer points is not split for an overlap (for the robot it is).
_MIN_SPLIT = 3
#: Half-width (points) of the moving average that smooths an object's polyline.
_SMOOTHING = 4
_TINY = 1e-12

Points = Union[Sequence[float], np.ndarray]


def segment_clearance(q: Points, segments: np.ndarray) -> Union[float, np.ndarray]:
    """Return the distance from q (2,) or (..., 2) to the nearest segment (inf: none)."""
    return nearest_segment_distance(q, segments)


@dataclass(frozen=True)
class ScanObstacles:
    """
    The obstacles seen in one scan, in the planning frame (m).

    Attributes
    ----------
    centers, radii:
        (K, 2) and (K,) circles; point ``p`` lies inside (or on) circle
        ``circle_of_point[p]``.  Disjoint unless ``overlapping_pairs > 0``.
    points:
        (N, 2) valid scan points in object order (beam order, rotated so that an object
        across the start of a full scan is contiguous).
    segments:
        (S, 2, 2) the polyline of every object: consecutive points of one object joined, a
        ring closed, an isolated point a zero-length segment.
    labels, circle_of_point, beam_indices:
        (N,) object, circle and beam index of every point.
    overlapping_pairs:
        Pairs of circles still overlapping after the last round (0 normally).
    robot_covered:
        True when a circle still comes within robot_radius of the robot although none of
        its points does (False normally).

    """

    centers: np.ndarray
    radii: np.ndarray
    points: np.ndarray
    segments: np.ndarray
    labels: np.ndarray
    circle_of_point: np.ndarray
    beam_indices: np.ndarray
    overlapping_pairs: int = 0
    robot_covered: bool = False
    polyline_count: int = -1

    @property
    def polylines(self) -> np.ndarray:
        """Return the objects' polylines: the segments before the bin rule's covers."""
        count = len(self.segments) if self.polyline_count < 0 else self.polyline_count
        return self.segments[:count]

    @property
    def covers(self) -> np.ndarray:
        """Return the bin rule's cover segments (none unless the scan was binned)."""
        return self.segments[len(self.polylines):]

    def clearance(self, q: Points) -> Union[float, np.ndarray]:
        """Return the distance from q (2,) or (..., 2) to the nearest segment (inf: none)."""
        return nearest_segment_distance(q, self.segments)


# --- rule 5: an object in one circle ----------------------------------------------------

def _object_circles(px: np.ndarray, py: np.ndarray, starts: np.ndarray, counts: np.ndarray,
                    owner: np.ndarray, sensor: np.ndarray, min_radius: float,
                    max_fit_radius: float, fit_tolerance: float) -> tuple:
    """
    Rule 5 for every group ``[starts, starts + counts)``: centres, radii, round or not.

    The fit is the algebraic (Kasa) least-squares circle of the centred points.
    """
    ends = starts + counts
    fx, fy, lx, ly = px[starts], py[starts], px[ends - 1], py[ends - 1]
    mx, my = 0.5 * (fx + lx), 0.5 * (fy + ly)
    cx, cy = lx - fx, ly - fy
    half = 0.5 * np.hypot(cx, cy)
    # chord normal away from the sensor (a single point: the view direction)
    vx, vy = mx - sensor[0], my - sensor[1]
    has_chord = half > 5e-10
    nx, ny = np.where(has_chord, -cy, vx), np.where(has_chord, cx, vy)
    flip = np.where(nx * vx + ny * vy < 0.0, -1.0, 1.0) / np.maximum(np.hypot(nx, ny), _TINY)
    nx, ny = nx * flip, ny * flip

    ax, ay = np.add.reduceat(px, starts) / counts, np.add.reduceat(py, starts) / counts
    u, v = px - ax[owner], py - ay[owner]
    uu, vv, uv = u * u, v * v, u * v
    q = uu + vv
    suu, svv, suv = (np.add.reduceat(w, starts) for w in (uu, vv, uv))
    sa, sb = np.add.reduceat(u * q, starts), np.add.reduceat(v * q, starts)
    det = suu * svv - suv * suv
    ok = (counts >= 3) & (det > 1e-9 * (suu + svv) ** 2)
    det = np.where(ok, det, 1.0)
    uc = 0.5 * (svv * sa - suv * sb) / det
    vc = 0.5 * (suu * sb - suv * sa) / det
    fit_x, fit_y = ax + uc, ay + vc
    rho = np.sqrt(uc * uc + vc * vc + (suu + svv) / counts)
    residual = np.hypot(px - fit_x[owner], py - fit_y[owner]) - rho[owner]
    rms = np.sqrt(np.add.reduceat(residual * residual, starts) / counts)
    round_ = (ok & (rho <= np.minimum(max_fit_radius, 2.0 * half)) & (rms <= fit_tolerance)
              & ((fit_x - mx) * nx + (fit_y - my) * ny > 0.0))

    front = np.maximum.reduceat((mx[owner] - px) * nx[owner] + (my[owner] - py) * ny[owner],
                                starts)
    depth = np.maximum(np.maximum(half, min_radius) - np.maximum(front, 0.0), 0.0)
    ccx = np.where(round_, fit_x, mx + depth * nx)
    ccy = np.where(round_, fit_y, my + depth * ny)
    radius = np.sqrt(np.maximum.reduceat((px - ccx[owner]) ** 2 + (py - ccy[owner]) ** 2,
                                         starts))
    radius = np.where(round_, np.maximum(radius, rho), radius)
    return np.column_stack([ccx, ccy]), radius, round_


# --- rules 4 and 6: pieces of long objects -----------------------------------------------

def _along(px: np.ndarray, py: np.ndarray, starts: np.ndarray, counts: np.ndarray,
           labels: np.ndarray) -> tuple:
    """
    Return every point's position along its object (m) and the unit tangents (tx, ty).

    The position is the arc length of the point's foot on a moving average of the object's
    polyline (2 * _SMOOTHING + 1 points): unlike the raw polyline's arc length it follows the
    object, not the zigzag of noisy points.  The tangents are the smoothed polyline's, in
    beam order.
    """
    m = len(px)
    idx = np.arange(m)
    lo_obj, hi_obj = starts[labels], (starts + counts)[labels]
    lo = np.maximum(idx - _SMOOTHING, lo_obj)
    hi = np.minimum(idx + _SMOOTHING + 1, hi_obj)
    inv = 1.0 / (hi - lo)
    cx, cy = np.zeros(m + 1), np.zeros(m + 1)
    np.cumsum(px, out=cx[1:])
    np.cumsum(py, out=cy[1:])
    qx, qy = (cx[hi] - cx[lo]) * inv, (cy[hi] - cy[lo]) * inv
    tx, ty = qx[hi - 1] - qx[lo], qy[hi - 1] - qy[lo]
    size = np.maximum(np.hypot(tx, ty), _TINY)
    tx /= size
    ty /= size
    step = np.hypot(np.diff(qx), np.diff(qy))
    step[labels[1:] != labels[:-1]] = 0.0
    arc = np.zeros(m)
    np.cumsum(step, out=arc[1:])
    along = arc - arc[lo_obj] + (px - qx) * tx + (py - qy) * ty
    return along, tx, ty


def _parts_and_noise(px: np.ndarray, py: np.ndarray, labels: np.ndarray,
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
    dx, dy = np.diff(px), np.diff(py)
    if m > 2:
        inner = same[:-1] & same[1:]
        ddx, ddy = dx[:-1] - dx[1:], dy[:-1] - dy[1:]
        noise2[1:-1] = np.where(inner, (ddx * ddx + ddy * ddy) * (0.25 / 1.5), 0.0)
    gap = np.where(same, np.hypot(dx, dy), np.inf)           # gap[i]: from point i to i + 1
    near = np.minimum(np.append(np.inf, gap[:-1]), np.append(gap[1:], np.inf))
    new[1:] |= np.isfinite(gap) & (gap > jump) & (gap > 3.0 * near)
    return new, noise2


def _slab_circles(px: np.ndarray, py: np.ndarray, tx: np.ndarray, ty: np.ndarray,
                  starts: np.ndarray, ends: np.ndarray, owner: np.ndarray, part: np.ndarray,
                  obj: np.ndarray, sensor: np.ndarray, closed: bool, slack: float) -> tuple:
    """
    Rule 6 for every piece: centres (K, 2), radii and half-chords.

    ``px, py`` are the points, ``tx, ty`` their smoothed tangents (along order); pieces are
    ``[starts, ends)``, ``owner`` the piece of every point, ``part`` and ``obj`` the part and
    object of every piece.
    """
    k = len(starts)
    counts = ends - starts
    fx, fy, lx, ly = px[starts], py[starts], px[ends - 1], py[ends - 1]
    mx, my = 0.5 * (fx + lx), 0.5 * (fy + ly)
    half = 0.5 * np.hypot(lx - fx, ly - fy)
    # the axis: the direction of the piece's least-squares line; for a piece of few points
    # the mean smoothed tangent (the line through a few noisy points can point anywhere)
    ux = px - (np.add.reduceat(px, starts) / counts)[owner]
    uy = py - (np.add.reduceat(py, starts) / counts)[owner]
    angle = 0.5 * np.arctan2(2.0 * np.add.reduceat(ux * uy, starts),
                             np.add.reduceat(ux * ux - uy * uy, starts))
    ax, ay = np.cos(angle), np.sin(angle)
    few = counts <= 2 * _SMOOTHING
    if few.any():
        sx, sy = np.add.reduceat(tx, starts), np.add.reduceat(ty, starts)
        size = np.maximum(np.hypot(sx, sy), _TINY)
        ax, ay = np.where(few, sx / size, ax), np.where(few, sy / size, ay)
    flip = np.where((lx - fx) * ax + (ly - fy) * ay < 0.0, -1.0, 1.0)
    ax, ay = ax * flip, ay * flip
    flip = np.where(ax * (my - sensor[1]) - ay * (mx - sensor[0]) < 0.0, -1.0, 1.0)
    nx, ny = -ay * flip, ax * flip               # the normal, away from the sensor

    # junction between piece p and the next one: the middle of the gap.  The two circles
    # stay on their sides of the line through it across the mean of the two axes when each
    # keeps tan(a / 2) * (its half-width) from it, a the angle between the axes (plus a tenth
    # of the gap for rounding).  Pieces at a corner (a > 30 degrees) are not linked.
    index = np.arange(k)
    nxt, prv = index + 1, index - 1
    nxt[-1], prv[0] = (0, k - 1) if closed else (k - 1, 0)
    jx, jy = 0.5 * (lx + fx[nxt]), 0.5 * (ly + fy[nxt])
    gap = np.hypot(fx[nxt] - lx, fy[nxt] - ly)
    cos_a = ax * ax[nxt] + ay * ay[nxt]
    tan_half = np.abs(ax * ay[nxt] - ay * ax[nxt]) / np.maximum(1.0 + cos_a, _TINY)
    margin_here = tan_half * (half + 0.5 * gap) + 0.1 * gap      # for this piece's end
    margin_next = tan_half * (half[nxt] + 0.5 * gap) + 0.1 * gap  # for the next one's start
    neighbour = nxt != index
    linked = neighbour & (part[nxt] == part) & (cos_a > _LINK_COS)
    # a free end gets ``slack`` beyond its last point; if another part of the object
    # follows, a quarter of the gap to it at most
    end_slack = np.where(neighbour & (obj[nxt] == obj), np.minimum(slack, 0.25 * gap), slack)

    rx, ry = px - mx[owner], py - my[owner]
    axo, ayo = ax[owner], ay[owner]
    x = rx * axo + ry * ayo
    e = ry * axo - rx * ayo
    e *= flip[owner]
    x_min, x_max = np.minimum.reduceat(x, starts), np.maximum.reduceat(x, starts)
    has_prev = prv != index
    s0 = np.where(linked[prv] & has_prev,
                  (jx[prv] - mx) * ax + (jy[prv] - my) * ay + margin_next[prv],
                  x_min - np.where(has_prev, end_slack[prv], slack))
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
    ccx = mx + cx * ax + depth * nx
    ccy = my + cx * ay + depth * ny
    radii = np.sqrt(np.maximum.reduceat((px - ccx[owner]) ** 2 + (py - ccy[owner]) ** 2,
                                        starts))
    return np.column_stack([ccx, ccy]), radii, half


# --- rule 7: conflicts ------------------------------------------------------------------

def _overlapping_pairs(centers: np.ndarray, radii: np.ndarray) -> tuple:
    """
    Return the pairs (i, j) of overlapping circles (gap <= 0) and whether j contains i.

    A pair is listed once, as (i, j) with the smaller circle first (ties: the higher index
    first), in the order of (min(i, j), max(i, j)).  The broad phase is world/disks.py's
    (O(K log K) for K circles whatever their layout), widened by _PAIR_SLACK so that the
    exact rule below decides every touching pair.
    """
    none = np.empty(0, dtype=int)
    finite = np.isfinite(radii) & np.all(np.isfinite(centers), axis=1)
    if np.count_nonzero(finite) < 2:
        return none, none, np.empty(0, dtype=bool)
    index = np.flatnonzero(finite)
    a, b = overlapping_pairs(centers[index], radii[index], _PAIR_SLACK)
    a, b = index[a], index[b]
    dist = np.hypot(centers[a, 0] - centers[b, 0], centers[a, 1] - centers[b, 1])
    hit = dist - radii[a] - radii[b] <= 0.0
    a, b, dist = a[hit], b[hit], dist[hit]
    swap = (radii[a] > radii[b]) | ((radii[a] == radii[b]) & (a < b))
    a, b = np.where(swap, b, a), np.where(swap, a, b)
    return a, b, dist + radii[a] <= radii[b]


def _corners(px: np.ndarray, py: np.ndarray, starts: np.ndarray, ends: np.ndarray,
             owner: np.ndarray, noise2: np.ndarray, tolerance: float) -> tuple:
    """
    Return every piece's corner and whether it has one.

    The corner is the point farthest from the chord; it counts when it is farther than
    ``tolerance`` plus four times the piece's noise (``noise2``: per-point noise squared).
    """
    counts = ends - starts
    fx, fy = px[starts], py[starts]
    cx, cy = px[ends - 1] - fx, py[ends - 1] - fy
    scale = 1.0 / np.maximum(np.hypot(cx, cy), 1e-9)
    cx, cy = (cx * scale)[owner], (cy * scale)[owner]
    dev = np.abs(cx * (py - fy[owner]) - cy * (px - fx[owner]))
    top = np.maximum.reduceat(dev, starts)
    m = len(px)
    at = np.minimum.reduceat(np.where(dev >= top[owner], np.arange(m), m), starts)
    sigma = np.sqrt(np.add.reduceat(noise2, starts) / counts)
    return at, (top > tolerance + 4.0 * sigma) & (at > starts) & (at < ends - 1)


def _split_points(px: np.ndarray, py: np.ndarray, starts: np.ndarray, ends: np.ndarray,
                  owner: np.ndarray, target: np.ndarray, noise2: np.ndarray,
                  corner_tolerance: float) -> np.ndarray:
    """
    Return where to split every piece (the first point of its second part).

    At its corner (``_corners``) if it has one; otherwise at its point nearest the conflict
    ``target``, kept within the piece's middle half.
    """
    counts = ends - starts
    corner, is_corner = _corners(px, py, starts, ends, owner, noise2, corner_tolerance)
    dist = np.hypot(px - target[owner, 0], py - target[owner, 1])
    m = len(px)
    nearest = np.minimum.reduceat(
        np.where(dist <= np.minimum.reduceat(dist, starts)[owner], np.arange(m), m), starts)
    nearest = np.clip(nearest, starts + counts // 4, ends - counts // 4)
    return np.clip(np.where(is_corner, corner, nearest), starts + 1, ends - 1)


def scan_to_obstacles(ranges: Sequence[float], angle_min: float, angle_increment: float,
                      range_min: float, range_max: float, sensor_pose: Sequence[float],
                      workspace_center: Sequence[float], workspace_radius: float,
                      robot_radius: float, cluster_tolerance: float, *,
                      robot_position: Optional[Sequence[float]] = None,
                      max_piece_length: float = 0.8, min_radius: float = 0.05,
                      max_fit_radius: float = 1.0, fit_tolerance: float = 0.03,
                      max_iterations: int = 8, max_bins: int = MAX_BINS) -> ScanObstacles:
    """
    Return the obstacles of one scan (rules 1-7 of the module docstring).

    ``ranges`` are the LaserScan ranges (m), beam i at ``angle_min + i * angle_increment``
    (rad) in the sensor frame; ``sensor_pose = (x, y, yaw)`` places the sensor in the
    planning frame (the robot pose composed with the mounting offset); the workspace is the
    disk ``workspace_center``, ``workspace_radius``; ``robot_position`` (default: the sensor
    position) is the point no circle may come within ``robot_radius`` of.
    """
    r = np.asarray(ranges, dtype=float).reshape(-1)
    increment = float(angle_increment)
    sx, sy, yaw = (float(v) for v in sensor_pose)
    sensor = np.array([sx, sy])
    robot = sensor if robot_position is None else np.asarray(robot_position, float).reshape(2)
    robot_radius = float(robot_radius)

    pts, beams = scan_points(r, float(angle_min), increment, float(range_min),
                             float(range_max), sensor, yaw,
                             np.asarray(workspace_center, dtype=float).reshape(2),
                             float(workspace_radius))
    pts, beams, covers = bin_points(pts, beams, r, r.size, max_bins)
    m = len(pts)
    if m == 0:
        index = np.empty(0, dtype=int)
        return ScanObstacles(np.empty((0, 2)), np.empty(0), pts, np.empty((0, 2, 2)), index,
                             index, beams)

    join = max(float(cluster_tolerance), 2.0 * robot_radius)
    full = is_full_scan(r.size, increment)
    pts, beams, breaks, closed = objects(pts, beams, join, full)
    obj_starts = np.concatenate([[0], np.flatnonzero(breaks) + 1])
    obj_counts = np.diff(np.append(obj_starts, m))
    labels = np.repeat(np.arange(len(obj_starts)), obj_counts)
    segments = polylines(pts, breaks, closed, obj_starts, obj_counts)

    # Rule 4: pieces.
    px, py = pts[:, 0].copy(), pts[:, 1].copy()
    along, tx, ty = _along(px, py, obj_starts, obj_counts, labels)
    order = np.argsort(labels * (2.0 * np.abs(along).max() + 1.0) + along, kind='stable')
    spx, spy, along, tx, ty = px[order], py[order], along[order], tx[order], ty[order]
    robot_dist = np.hypot(spx - robot[0], spy - robot[1])
    robot_near = robot_dist <= robot_radius
    local = np.where(robot_near, max_piece_length,
                     np.minimum(max_piece_length, robot_dist - robot_radius))
    units = np.zeros(m)
    units[1:] = np.maximum(np.diff(along), 0.0) / np.maximum(local[1:], _TINY)
    units[obj_starts] = 0.0
    units = np.cumsum(units)
    new_part, noise2 = _parts_and_noise(spx, spy, labels, 0.5 * join)
    part = np.cumsum(new_part) - 1
    part_starts = np.flatnonzero(new_part)
    part_counts = np.diff(np.append(part_starts, m))
    whole_c, whole_r, round_ = _object_circles(spx, spy, part_starts, part_counts, part,
                                               sensor, min_radius, max_fit_radius,
                                               fit_tolerance)         # rule 5
    part_units = units[part_starts + part_counts - 1] - units[part_starts]
    if closed and len(part_starts) == 1:
        part_units = part_units + norm(pts[-1] - pts[0]) / max(local[-1], _TINY)
    whole_part = round_ | (whole_r <= np.minimum.reduceat(local, part_starts) / np.sqrt(2.0))
    n_pieces = np.where(whole_part, 1, np.maximum(1, np.ceil(part_units))).astype(int)
    index = np.clip(np.floor((units - units[part_starts][part])
                             * (n_pieces / np.maximum(part_units, _TINY))[part]),
                    0, (n_pieces - 1)[part])
    is_start = new_part.copy()
    is_start[1:] |= index[1:] != index[:-1]
    whole_at = is_start & whole_part[part]   # the piece is a whole part: its rule 5 circle
    starts = np.flatnonzero(is_start)      # pieces cut at their corners (not whole parts)
    ends = np.append(starts[1:], m)
    at, corner = _corners(spx, spy, starts, ends,
                          np.repeat(np.arange(len(starts)), ends - starts), noise2,
                          fit_tolerance)
    is_start[at[corner & ~whole_at[starts]]] = True

    # Rules 6-7: the pieces' circles, conflicts resolved round after round.

    for round_no in range(max_iterations + 1):
        starts = np.flatnonzero(is_start)
        k = len(starts)
        ends = np.append(starts[1:], m)
        counts = ends - starts
        owner = np.repeat(np.arange(k), counts)
        piece_part = part[starts]
        whole = whole_at[starts]
        centers, radii, half = _slab_circles(spx, spy, tx, ty, starts, ends, owner,
                                             piece_part, labels[starts], sensor,
                                             closed and len(part_starts) == 1, 0.25 * join)
        centers[whole] = whole_c[piece_part[whole]]
        radii[whole] = whole_r[piece_part[whole]]

        pairs = _overlapping_pairs(centers, radii)
        i, j = pairs[0][~pairs[2]], pairs[1][~pairs[2]]    # one inside another: dropped below
        near = np.logical_or.reduceat(robot_near, starts)
        robot_bad = (norm(centers - robot) <= radii + robot_radius) & ~near
        if (len(i) == 0 and not robot_bad.any()) or round_no == max_iterations:
            break
        # too small, or too noisy, to split for an overlap
        sigma2 = np.add.reduceat(noise2, starts) / counts
        fixed = ~whole & ((counts < _MIN_SPLIT)
                          | (4.0 * half * half < _NOISE_SPLIT * sigma2 * (counts - 1)))
        weight = np.where(whole, _WHOLE_OBJECT_WEIGHT, 1.0) * radii
        act_i = ~fixed[i] & (fixed[j] | (weight[i] >= _GIVE_WAY_RATIO * weight[j]))
        act_j = ~fixed[j] & (fixed[i] | (weight[j] >= _GIVE_WAY_RATIO * weight[i]))
        target = np.zeros((k, 2))          # where each giving-way piece's conflict is
        target[i[act_i]] = centers[j[act_i]]
        target[j[act_j]] = centers[i[act_j]]
        act = np.zeros(k, dtype=bool)
        act[i[act_i]] = True
        act[j[act_j]] = True
        act &= ~robot_bad
        if not (act.any() or robot_bad.any()):
            break
        whole_at[starts[(act | robot_bad) & whole]] = False
        split = act & ~whole
        if split.any():
            is_start[_split_points(spx, spy, starts, ends, owner, target, noise2,
                                   fit_tolerance)[split]] = True
        split = robot_bad & ~whole
        if split.any():
            # cut into n equal parts, n = 2 r / (distance to the robot - robot_radius)
            room = np.minimum.reduceat(robot_dist, starts) - robot_radius
            n = np.clip(np.ceil(2.0 * radii / np.maximum(room, _TINY)), 2, counts)
            n = np.where(split, n, 1).astype(int)
            piece = np.repeat(np.arange(k), n - 1)
            nth = np.arange(len(piece)) - np.repeat(np.cumsum(n - 1) - (n - 1), n - 1) + 1
            is_start[starts[piece] + (nth * counts[piece]) // n[piece]] = True

    # drop the circles inside another one: their points are covered by it
    i, j, inside = pairs
    keep = np.ones(len(radii), dtype=bool)
    keep[i[inside]] = False
    host = np.arange(len(radii))
    host[i[inside]] = j[inside]
    host = jump_to_roots(host)             # follow chains: a inside b inside c
    renumber = np.cumsum(keep) - 1
    circle_of_point = np.empty(m, dtype=int)
    circle_of_point[order] = renumber[host[owner]]
    centers, radii = centers[keep], radii[keep]
    return ScanObstacles(centers, radii, pts, np.concatenate([segments, covers]), labels,
                         circle_of_point, beams,
                         overlapping_pairs=int(np.count_nonzero(~inside)),
                         robot_covered=bool(robot_bad[keep].any()),
                         polyline_count=len(segments))
