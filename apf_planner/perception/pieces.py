# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The piece rule: a scan's objects cut into pieces, each to get one circle.

The points of an object are sorted by their position along a moving average of its polyline
(so that range noise on a wall seen at a grazing angle cannot make two pieces interleave),
and lengths along it are counted in units of the local piece length
``min(max_piece_length, |p - robot| - robot_radius)`` (``max_piece_length`` within
``robot_radius`` of the robot): pieces get shorter near the robot, so that their circles
keep off it.  An object is cut into parts at its jumps (``fitting.parts_and_noise``); a part
that is round, or whose whole-object circle is small (radius at most its local unit over
sqrt 2), is one piece; any other part is cut into pieces of equal length (at most one unit
each), and each of those once more at its corner (``fitting.corners``).  The rules and their
reasons are stated in full in scan_obstacles.py's docstring.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..world.geometry import norm
from . import fitting
from .fitting import along_object, corners, object_circles, parts_and_noise, runs

#: A part whose whole-object circle has at most its local unit / sqrt 2 as radius is one
#: piece: a circle that small already fits the part (its diameter within ~1.4 units).
_SQRT2 = np.sqrt(2.0)
#: Jumps are gaps wider than this share of the join distance (and than their neighbours).
JUMP_SHARE = 0.5
_TINY = 1e-12


@dataclass
class Pieces:
    """The points in along order (``x``, ``y``), their pieces and what the rules need."""

    x: np.ndarray              # (N,) points, sorted by object then along it
    y: np.ndarray
    tx: np.ndarray             # (N,) smoothed unit tangents
    ty: np.ndarray
    order: np.ndarray          # (N,) index into the object-order points
    labels: np.ndarray         # (N,) object of every point
    part: np.ndarray           # (N,) part of every point
    noise2: np.ndarray         # (N,) range noise squared
    robot_dist: np.ndarray     # (N,) distance to the robot
    robot_near: np.ndarray     # (N,) within robot_radius of the robot
    is_start: np.ndarray       # (N,) a piece starts here (the conflict rule adds more)
    whole_at: np.ndarray       # (N,) this piece is a whole part: its whole-object circle
    whole_c: np.ndarray        # (P, 2) and (P,): every part's whole-object circle
    whole_r: np.ndarray
    ring: bool                 # one part closed into a ring


def cut_pieces(pts: np.ndarray, labels: np.ndarray, obj_starts: np.ndarray,
               obj_counts: np.ndarray, closed: bool, sensor: np.ndarray, robot: np.ndarray,
               robot_radius: float, join: float, max_piece_length: float,
               min_radius: float, max_fit_radius: float, fit_tolerance: float) -> Pieces:
    """Return the pieces of the objects (the piece rule; object-order points ``pts``)."""
    m = len(pts)
    px, py = pts[:, 0].copy(), pts[:, 1].copy()
    along, tx, ty = along_object(px, py, obj_starts, obj_counts, labels)
    key = labels * (2.0 * np.abs(along).max() + 1.0) + along
    if np.count_nonzero(key[1:] < key[:-1]):
        order = np.argsort(key, kind='stable')
        spx, spy, along, tx, ty = px[order], py[order], along[order], tx[order], ty[order]
    else:                       # already in along order (a stable sort is the identity)
        order, spx, spy = np.arange(m), px, py
    robot_dist = np.hypot(spx - robot[0], spy - robot[1])
    robot_near = robot_dist <= robot_radius
    local = np.where(robot_near, max_piece_length,
                     np.minimum(max_piece_length, robot_dist - robot_radius))
    units = np.zeros(m)
    units[1:] = np.maximum(along[1:] - along[:-1], 0.0) / np.maximum(local[1:], _TINY)
    units[obj_starts] = 0.0
    units = np.cumsum(units)
    new_part, noise2 = parts_and_noise(spx, spy, labels, JUMP_SHARE * join)
    part = np.cumsum(new_part) - 1
    part_starts = new_part.nonzero()[0]
    part_ends = np.concatenate((part_starts[1:], [m]))
    part_counts = part_ends - part_starts
    whole_c, whole_r, round_ = object_circles(spx, spy, part_starts, part_counts, part,
                                              sensor, min_radius, max_fit_radius,
                                              fit_tolerance)
    part_units = units[part_ends - 1] - units[part_starts]
    ring = closed and len(part_starts) == 1
    if ring:
        part_units = part_units + norm(pts[-1] - pts[0]) / max(local[-1], _TINY)
    whole_part = round_ | (whole_r <= np.minimum.reduceat(local, part_starts) / _SQRT2)
    n_pieces = np.where(whole_part, 1, np.maximum(1, np.ceil(part_units))).astype(int)
    index = np.minimum(np.maximum(np.floor((units - units[part_starts][part])
                                           * (n_pieces / np.maximum(part_units, _TINY))[part]),
                                  0), (n_pieces - 1)[part])
    is_start = new_part.copy()
    is_start[1:] |= index[1:] != index[:-1]
    whole_at = is_start & whole_part[part]   # a whole part: its whole-object circle
    starts = is_start.nonzero()[0]         # pieces cut at their corners (not whole parts)
    ends = np.concatenate((starts[1:], [m]))
    # a corner lies strictly inside its piece: only pieces of 3 points or more have one
    which = ((ends - starts > 2) & ~whole_at[starts]).nonzero()[0]
    if int(np.sum(ends[which] - starts[which])) > fitting.SUBSET_SHARE * m:   # all pieces
        at, corner = corners(spx, spy, starts, ends, np.cumsum(is_start) - 1, noise2,
                             fit_tolerance)
        is_start[at[corner & ~whole_at[starts]]] = True
    elif which.size:            # those pieces alone
        point, run_starts, run_owner = runs(starts, ends, which)
        at, corner = corners(spx[point], spy[point], run_starts,
                             run_starts + (ends - starts)[which], run_owner, noise2[point],
                             fit_tolerance)
        is_start[point[at[corner]]] = True
    return Pieces(spx, spy, tx, ty, order, labels, part, noise2, robot_dist, robot_near,
                  is_start, whole_at, whole_c, whole_r, ring)
