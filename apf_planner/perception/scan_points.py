# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
A scan's ranges as points and objects: the free-space, workspace, bin and object rules.

* **The free-space rule** (world/beams.py's hit rule).  A beam gives a point only if
  ``range_min <= range < range_max``:
  NaN, inf and ranges outside that interval are free space; a reading *exactly at*
  ``range_max`` is free too (many drivers report ``range_max`` for "no return").  Beam ``i``
  points along ``yaw + angle_min + i * angle_increment`` from the sensor.
* **The workspace rule.**  Points outside the workspace disk are dropped one by one: a wall
  that crosses the workspace boundary keeps its inside part.
* **The bin rule** (bounded cost per scan whatever its size).  A scan of more than
  ``max_bins`` (default MAX_BINS, world/beams.py) beams is cut into ``ceil(n / g)`` bins of
  ``g = ceil(n / max_bins)`` consecutive beams (a fixed angular resolution of
  ``g * angle_increment``); of every bin only the nearest point goes on (conservative: in
  every direction of the bin the nearest return stays, nothing nearer is invented).  The
  other points of a bin (behind the nearest one, within the bin's width) must stay covered
  by the safety check (world/free_space.py: a segment ``s`` blocks the robot's centre within
  ``|s| / 2 + robot_radius`` of it): the bin's points, sorted by range, are cut into at most
  MAX_LAYERS *layers* at their largest range gaps (a pillar's edge in front of a far wall:
  two layers), and each layer gets one *cover segment* from its nearest to its farthest
  point, lengthened at both ends until every point of the layer lies within half its length
  of it.  So every valid point inside the workspace lies within ``|s| / 2`` of some segment
  (exactly: a point of the polylines is an end of one), with at most
  ``MAX_LAYERS * max_bins`` cover segments.  The price, only for scans denser than the bins:
  a layer whose points spread far in range (pure noise) gets a long segment, whose half
  length blocks free space around it -- conservative, never unsafe.
* **The object rule.**  Consecutive points (in beam order) belong to one object when they
  are closer than ``join``; beams dropped between them do not break an object by
  themselves.  In a full scan (``is_full_scan``) the last point and the first are
  consecutive too; if every consecutive pair is joined, the object is a closed ring.  The
  polyline of every object joins its consecutive points (a ring closed; an isolated point is
  a zero-length segment).

Cost: O(n) memory and O(n log g) time in the n beams (the bin rule sorts the g beams of each
bin, one row of a (bins, g) table per bin), then O(B) with B <= max_bins points for
everything after it.
"""

from __future__ import annotations

import numpy as np

from ..world.beams import beam_hits, bin_size, MAX_BINS
from ..world.geometry import norm, point_segment_distance

#: The bin rule's largest number of range layers per bin (each with one cover segment): a
#: bin is rarely crossed by more than a few surfaces (an edge in front of a wall, a mixed
#: return between them); more layers would only tighten the covers of pure noise.
MAX_LAYERS = 4

#: Relative slack of a cover segment's half length over its farthest point (rounding).
_COVER_SLACK = 1e-9


def scan_points(ranges: np.ndarray, angle_min: float, increment: float, range_min: float,
                range_max: float, sensor: np.ndarray, yaw: float, center: np.ndarray,
                radius: float) -> tuple:
    """Return the valid points (N, 2) and their beam indices (free-space, workspace rules)."""
    beams = beam_hits(ranges, range_min, range_max).nonzero()[0]
    theta = (angle_min + yaw) + increment * beams
    r = ranges[beams]
    pts = np.empty((beams.size, 2))
    x, y = pts[:, 0], pts[:, 1]
    np.add(sensor[0], r * np.cos(theta), out=x)
    np.add(sensor[1], r * np.sin(theta), out=y)
    dx, dy = x - center[0], y - center[1]
    inside = dx * dx + dy * dy <= radius * radius
    if np.count_nonzero(inside) == beams.size:
        return pts, beams
    return np.compress(inside, pts, axis=0), beams[inside]


def bin_points(pts: np.ndarray, beams: np.ndarray, ranges: np.ndarray, n_beams: int,
               max_bins: int = MAX_BINS) -> tuple:
    """
    Return (points, beams, cover segments (C, 2, 2)) of the bin rule.

    ``pts``, ``beams`` are the valid points and their beam indices (ascending), ``ranges``
    the scan's ranges, ``n_beams`` its beam count.  With at most ``max_bins`` beams the
    points pass unchanged, with no cover segment.
    """
    group = bin_size(n_beams, max_bins)
    if group <= 1 or len(beams) == 0:
        return pts, beams, np.empty((0, 2, 2))
    # one row per bin, one column per beam of the bin: its range, inf without a point; each
    # row sorted by range (ties: beam order) with one small sort per row, not a global one
    n_bins = -(-int(n_beams) // group)
    table = np.full(n_bins * group, np.inf)
    table[beams] = ranges[beams]
    table = table.reshape(n_bins, group)
    if group == 2:      # (n / max_bins in (1, 2]): the stable sort of two, 10 times faster
        column = np.empty((n_bins, 2), dtype=np.intp)
        column[:, 0] = table[:, 1] < table[:, 0]     # the second first only if nearer
        column[:, 1] = 1 - column[:, 0]
    else:
        column = np.argsort(table, axis=1, kind='stable')
    beam = column + (group * np.arange(n_bins))[:, None]   # the beams of every row, sorted
    table = table.reshape(-1)[beam]      # (np.take_along_axis by a flat gather: faster)
    valid = table < np.inf                       # the valid points, nearest first per row
    point_of_beam = np.empty(n_bins * group, dtype=np.intp)
    point_of_beam[beams] = np.arange(len(beams))
    order = point_of_beam[beam.reshape(-1)[valid.reshape(-1)]]   # by bin, then range (ties:
    kept = point_of_beam[beam[:, 0][valid[:, 0]]]    # beam order); every bin's nearest point
    # (np.take: numpy's fancy indexing of (N, 2) rows costs several times as much)
    return (np.take(pts, kept, axis=0), beams[kept],
            _covers(np.take(pts, order, axis=0), table, valid))


def _covers(pts: np.ndarray, table: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """
    Cover segments of the layers of every bin.

    ``pts`` are the valid points sorted by bin, then range; ``table`` (bins, beams per bin)
    their ranges in the same order, row by row (inf after the last point of a row).
    """
    m = len(pts)
    # the MAX_LAYERS - 1 widest gaps of every bin cut it (ties: the nearer gap first)
    with np.errstate(invalid='ignore'):         # inf - inf after a row's last point
        gap = table[:, 1:] - table[:, :-1]
    candidate = valid[:, 1:] & (gap > 0.0)
    cut = np.zeros(table.shape, dtype=bool)
    cut[:, 0] = True
    if table.shape[1] <= MAX_LAYERS:    # at most MAX_LAYERS - 1 gaps a bin: every one cuts
        cut[:, 1:] = candidate
    else:
        by_gap = np.argsort(np.where(candidate, -gap, np.inf), axis=1, kind='stable')
        rank = np.empty_like(by_gap)
        np.put_along_axis(rank, by_gap, np.arange(by_gap.shape[1]), axis=1)
        cut[:, 1:] = candidate & (rank < MAX_LAYERS - 1)
    valid = valid.reshape(-1)       # flat boolean masks (faster than 2-D ones)
    first = np.zeros(valid.size, dtype=bool)
    first[::table.shape[1]] = True
    first = first[valid]
    starts = cut.reshape(-1)[valid].nonzero()[0]
    ends = np.concatenate((starts[1:], [m]))
    layer = np.repeat(np.arange(len(starts)), ends - starts)
    a, b = np.take(pts, starts, axis=0), np.take(pts, ends - 1, axis=0)
    need = np.maximum.reduceat(point_segment_distance(pts, np.take(a, layer, axis=0),
                                                      np.take(b, layer, axis=0)), starts)
    chord = b - a
    length = np.hypot(chord[:, 0], chord[:, 1])
    extra = np.maximum(need * (1.0 + _COVER_SLACK) - 0.5 * length, 0.0)
    unit = chord / np.maximum(length, np.finfo(float).tiny)[:, None]
    point = (length == 0.0).nonzero()[0]
    unit[point, 0] = 1.0
    unit[point, 1] = 0.0
    # a layer of one point that is its bin's kept point is in the polylines already
    keep = ~((ends - starts == 1) & first[starts])
    if not keep.all():
        keep = keep.nonzero()[0]
        a, b = np.take(a, keep, axis=0), np.take(b, keep, axis=0)
        extra, unit = extra[keep], np.take(unit, keep, axis=0)
    covers = np.empty((len(extra), 2, 2))
    np.subtract(a, extra[:, None] * unit, out=covers[:, 0])
    np.add(b, extra[:, None] * unit, out=covers[:, 1])
    return covers


def objects(pts: np.ndarray, beams: np.ndarray, join: float, full: bool) -> tuple:
    """Return the object rule's points (an object across the start rotated), breaks, ring."""
    m = len(pts)
    step = pts[1:] - pts[:-1]
    breaks = ~(step[:, 0] * step[:, 0] + step[:, 1] * step[:, 1] < join * join)
    closed = False
    if full and m > 2 and norm(pts[-1] - pts[0]) < join:
        if breaks.any():
            shift = int(np.argmax(breaks)) + 1
            pts = np.concatenate([pts[shift:], pts[:shift]])
            beams = np.concatenate([beams[shift:], beams[:shift]])
            breaks = np.concatenate([breaks[shift:], [False], breaks[:shift - 1]])
        else:
            closed = True
    return pts, beams, breaks, closed


def polylines(pts: np.ndarray, breaks: np.ndarray, closed: bool, starts: np.ndarray,
              counts: np.ndarray) -> np.ndarray:
    """Return the polyline of every object as (S, 2, 2) segments (the object rule)."""
    joined = (~breaks).nonzero()[0]
    single = starts[counts == 1]
    last, first = ((np.array([len(pts) - 1]), np.array([0])) if closed
                   else (np.empty(0, dtype=np.intp),) * 2)
    a = np.concatenate([joined, last, single])
    b = np.concatenate([joined + 1, first, single])
    segments = np.empty((len(a), 2, 2))
    np.take(pts, a, axis=0, out=segments[:, 0])
    np.take(pts, b, axis=0, out=segments[:, 1])
    return segments
