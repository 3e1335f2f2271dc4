# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The scan's compact objects: the round things a lidar sees whose centre is where they are.

One job: of a converted scan (scan_obstacles.ScanObstacles), the objects that may be tracked
as movers (navigation/tracks.py, ScanTracks): the round rule and the junction rule of
``compact_objects``, pure geometry of the points, vectorised over every object at once.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from .fitting import object_circles
from .scan_obstacles import ScanObstacles

#: m: the largest circle of a scan object tracked as a possible mover: a person with a bag,
#: a robot, a cart; a wider object is taken for a piece of the building (static).
MAX_TRACKED_RADIUS = 0.6
#: A scan object of fewer points is not tracked: the spread of its fitted centre jumps below
#: it (noise 0.01 m, 360 beams, 150 scans each: 5 points 0.035 m, 7 points 0.017 m, 9 or more
#: at most 0.014 m), beyond what the scan tracks' SCAN_POSITION_NOISE assumes.  A person
#: (0.25 m) keeps 7 points out to about 4 m with 1-degree beams (an LDS-01 sees 3.5 m).
MIN_TRACKED_POINTS = 7
#: m: the junction rule splits an object where its outline lies this much farther than its
#: nearest point on each side: half a person's radius (two people side by side meet about a
#: radius, 0.3 m, behind their nearest points), thrice the shallow junctions of a U's walls
#: and corner pieces, whose small corner fits moved as the robot did (0.05 m gave phantom
#: motion of 0.6-0.8 m/s in the U traps of benchmarks/pockets.py).
JUNCTION_DEPTH = 0.15
#: m: the round rule's fit, at scan_to_obstacles' defaults (its min_radius, fit_tolerance).
MIN_RADIUS, FIT_TOLERANCE = 0.05, 0.03


def compact_objects(scan: ScanObstacles, sensor: Sequence[float]) -> tuple:
    """
    Return (centres (K, 2), radii (K,)) of the scan's compact objects (the round rule).

    An object (scan_obstacles.py, its object rule) is compact when it has at least
    MIN_TRACKED_POINTS points and they fit a circle of radius at most MAX_TRACKED_RADIUS:
    the whole-object rule's round fit (perception/fitting.object_circles at the scan
    conversion's tolerances: an arc of 60 degrees or more, a residual within
    FIT_TOLERANCE, the centre behind the points as seen from ``sensor``).  The detection is
    that fitted circle: a pillar's centre is where it is from any side.  A box (its circle
    guessed as deep as wide moves as the robot sees other faces), a wall, a piece of one,
    a single return sliding along a wall are not round, so they are never tracked: their
    centres move as the robot does, not as an obstacle; nor is an object of few points,
    whose fit jumps by centimetres when a beam more or less hits it.

    The junction rule: an object that is not round is split where its outline, seen from
    the sensor, has a junction (junctions: a point farther than the nearest point on each
    side of it by JUNCTION_DEPTH), and its parts are tracked when every part of at least
    MIN_TRACKED_POINTS points is round.  Two people walking side by side, closer than the
    object rule's cluster tolerance, are one object of two arcs; the outline of one round
    object (its range over the beams falls to its nearest point and rises again) has no
    junction, nor a wall's or a box's outside; the inside of a U or a room has, at its
    corners, but its parts are walls, which are not round (a short piece at a corner may
    fit a small circle that moves as the robot does: so a part is taken only with all its
    object's).  A split only adds detections (tracks are additive): it never hides an
    obstacle.
    """
    labels, points = scan.labels, scan.points
    if not labels.size:
        return np.zeros((0, 2)), np.zeros(0)
    if np.any(np.diff(labels) < 0):  # scan_obstacles gives them in object order
        order = np.argsort(labels, kind='stable')
        labels, points = labels[order], points[order]
    sensor = np.asarray(sensor, dtype=float)
    counts = np.bincount(labels)
    counts = counts[counts > 0]
    centers, radii, round_ = _round_fits(points, counts, sensor)
    keep = round_ & (counts >= MIN_TRACKED_POINTS)
    split = ~round_ & (counts >= 2 * MIN_TRACKED_POINTS + 1)
    if not split.any():
        return centers[keep], radii[keep]
    kept, sizes, objects = _junction_parts(points, counts, split, sensor)
    if not sizes.size:
        return centers[keep], radii[keep]
    more_centers, more_radii, more_round = _round_fits(points[kept], sizes, sensor)
    whole = sizes >= MIN_TRACKED_POINTS
    # every whole part of the object round, or none is taken (a wall's corner pieces)
    flawed = np.bincount(objects[whole & ~more_round], minlength=counts.size) > 0
    more = more_round & whole & ~flawed[objects]
    return (np.concatenate([centers[keep], more_centers[more]]),
            np.concatenate([radii[keep], more_radii[more]]))


def _round_fits(points: np.ndarray, counts: np.ndarray, sensor: np.ndarray) -> tuple:
    """Return object_circles' (centres, radii, round) of consecutive groups of ``counts``."""
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    owner = np.repeat(np.arange(counts.size), counts)
    return object_circles(points[:, 0], points[:, 1], starts, counts, owner, sensor,
                          MIN_RADIUS, MAX_TRACKED_RADIUS, FIT_TOLERANCE)


def _junction_parts(points: np.ndarray, counts: np.ndarray, split: np.ndarray,
                    sensor: np.ndarray) -> tuple:
    """
    Return (point indices, part sizes, part objects) of the ``split`` objects' parts.

    Vectorised over every object at once: the nearest range on each side of a point within
    its object is a segmented running minimum (each object's ranges lowered by a step larger
    than any range, so that a minimum never runs on into the next object).  A junction
    point belongs to no part.
    """
    owner = np.repeat(np.arange(counts.size), counts)
    chosen = split[owner]
    index = np.flatnonzero(chosen)
    group = owner[index]
    ranges = np.hypot(*(points[index] - sensor).T)
    step = 2.0 * float(ranges.max()) + 1.0
    rank = np.cumsum(np.r_[0, np.diff(group) != 0])  # 0, 1, ... per chosen object
    left = np.minimum.accumulate(ranges - step * rank) + step * rank
    back = rank[::-1]  # reversed, the last object first: its ranks must grow
    back = back.max() - back
    right = (np.minimum.accumulate(ranges[::-1] - step * back) + step * back)[::-1]
    junction = ranges - np.maximum(left, right) >= JUNCTION_DEPTH
    kept = index[~junction]
    # a new part starts at an object's first kept point and after every junction
    starts_object = np.r_[True, np.diff(group[~junction]) != 0]
    after_junction = np.r_[False, np.diff(np.cumsum(junction)[~junction]) != 0]
    part = np.cumsum(starts_object | after_junction) - 1
    if not part.size:
        return kept, np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    first = np.flatnonzero(np.r_[True, np.diff(part) != 0])
    return kept, np.bincount(part), group[~junction][first]
