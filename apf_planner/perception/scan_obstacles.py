# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
A 2-D lidar scan as sphere-world obstacles: conservative circles, fast (numpy only).

``scan_to_obstacles`` turns the fields of a ``sensor_msgs/LaserScan`` (plus the sensor pose
in the planning frame, the workspace disk and the robot radius) into ``ScanObstacles``:
circles that contain every scan point (the planner's belief), the points, and the
``segments`` that the per-step safety check (world/free_space.py, ``FreeSpace``) takes as
what the lidar saw.  ``scan_to_obstacles`` is a composition of named steps, one module
each: scan_points.py (the free-space, workspace, bin and object rules), pieces.py (the piece
rule), fitting.py (the whole-object and slab rules), conflicts.py (the conflict rule).  The
rules, in the order they are applied (lengths in metres):

1. **The free-space rule.**  A beam gives a point only if ``range_min <= range < range_max``.  NaN,
   inf and ranges outside that interval are free space (no point).  A reading *exactly at*
   ``range_max`` is free too: many drivers report ``range_max`` for "no return".  Beam ``i``
   points along ``yaw + angle_min + i * angle_increment`` from the sensor position.
2. **The workspace rule.**  Points outside the workspace disk (farther than ``workspace_radius``
   from ``workspace_center``) are dropped one by one: a wall that crosses the workspace
   boundary keeps its inside part.
   **The bin rule.**  A scan of more than ``max_bins`` (MAX_BINS, 1024) beams keeps only the
   nearest point of every bin of consecutive beams; the bin's other points get cover
   segments in ``segments`` so that the safety check still covers them (scan_points.py).
   Everything below then works on at most ``max_bins`` points: a bounded cost per scan.
3. **The object rule.**  Consecutive points (in beam order) belong to one object when they
   are closer than ``join = max(cluster_tolerance, 2 * robot_radius)``: two objects closer
   than the robot's diameter are one, since the robot cannot pass between them.  Beams
   dropped by the rules above between two points do not break an object by themselves: only
   the distance does.  In a full scan (``is_full_scan``: ``n |angle_increment| >= 2 pi -
   |angle_increment| / 2``) the last point and the first are consecutive too; if every
   consecutive pair is joined the object is a closed ring (a robot inside a room).
   ``segments`` joins the consecutive points of every object (a ring closed; an isolated
   point is a zero-length segment).
4. **The piece rule.**  The points of an object are sorted by their position along a moving
   average of its polyline (so that range noise on a wall seen at a grazing angle cannot
   make two pieces interleave), and lengths along it are counted in units of the local piece
   length ``min(max_piece_length, |p - robot| - robot_radius)`` (``max_piece_length`` at
   points within ``robot_radius`` of the robot): pieces get shorter near the robot, so that
   their circles keep off it.  An object of at most one unit is one piece.  A longer object
   is cut into parts at its jumps (gaps wider than ``join / 2`` and three times the gaps
   next to them, e.g. where another object hides part of a wall); a part that is round
   (whole-object rule) is one piece, any other part is cut into pieces of equal length (at
   most one unit each), and each of those is cut once more at its corner, the point farthest
   from its chord, if that is farther than ``fit_tolerance`` plus four times the local range
   noise (estimated from how far each point lies from the middle of its two neighbours).
5. **The whole-object rule.**  One-piece objects and parts get one circle containing all
   their points, with the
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
6. **The slab rule.**  Pieces of long objects (walls, long boxes, rings): each piece owns
   the slab across its axis (the direction of its points' least-squares line; of the
   smoothed polyline for a piece of few points) between the middles of the gaps to its
   neighbouring pieces, less a margin for the angle between their axes; at a free end, or
   where the next piece turns by more than 30 degrees, the slab reaches ``join / 4`` (at
   most a quarter of the gap to the next part) beyond the last point.  The circle is as wide
   as the slab, centred on its middle line, as far behind the wall (away from the sensor) as
   still contains every point: the circles of a wall are disjoint by construction, with gaps
   of about a tenth of the beam spacing.  If no such circle exists (a strongly curved piece,
   noise wider than the slab) the centre's depth is the middle of the two depths that bound
   it, and the radius grows to contain every point.  A piece of one point is a zero-radius
   circle at it.
7. **The conflict rule.**  Then, round after round (at most ``max_iterations``): a circle
   *conflicts* when it overlaps another one (gap <= 0; a circle inside another one is not a
   conflict: it is dropped at the end and its points go to the other), or when it comes
   within ``robot_radius`` of ``robot_position`` (default: the sensor position), that is
   ``|robot - c| <= r + robot_radius``, although none of its own points does.  Of two
   overlapping circles the larger gives way, both when their radii are within 30 % (a
   whole-object circle counts half its radius, so walls give way to pillars); a piece of fewer
   than 3 points, or too noisy to be split usefully (length^2 < 32 noise^2 (points - 1)),
   does not.  A whole-object circle that gives way, or conflicts with the robot, becomes a
   slab-rule piece; a piece that gives way is split in two at its corner if it has one (the
   piece rule),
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
on ``segments`` (world/free_space.py): a robot whose centre keeps more than
``|s| / 2 + robot_radius`` from every segment s cannot pass through any object.  A corridor
narrower than about ``max_piece_length`` plus the robot's diameter is blocked by the circles
although the robot fits: lower ``max_piece_length``
there (more, smaller circles).  Range noise comparable to the point spacing (dense scans)
leaves some overlaps at corners: they are reported, not hidden.

Cost: O(n) memory and O(n log n) time in the n beams up to the bin rule, then a fixed
number of vectorised numpy operations per round (no Python loop over beams, objects or
pieces), O(B log B) in the B <= max_bins points (the broad phase of world/disks.py) for the
first round; a later round recomputes only the circles its cuts changed and their pairs
(conflicts.py, round_pairs.py), so that the 1-4 rounds of a noisy scan cost little more
than its first; at most ``max_iterations``.
``benchmarks/scan_bench.py`` measures it.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence, Union

import numpy as np

from ..world.geometry import is_full_scan, nearest_segment_distance
from .conflicts import drop_inside, resolve
from .pieces import cut_pieces
from .scan_points import bin_points, MAX_BINS, objects, polylines, scan_points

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
        (N, 2) scan points in object order (beam order, rotated so that an object across
        the start of a full scan is contiguous); of a binned scan, the nearest of each bin.
    segments:
        (S, 2, 2) what the safety check (world/free_space.py) takes: the polyline of every
        object (consecutive points of one object joined, a ring closed, an isolated point a
        zero-length segment), then the bin rule's cover segments.
    labels, circle_of_point, beam_indices:
        (N,) object, circle and beam index of every point.
    overlapping_pairs:
        Pairs of circles still overlapping after the last round (0 normally).
    robot_covered:
        True when a circle still comes within robot_radius of the robot although none of
        its points does (False normally).
    polyline_count:
        How many of ``segments`` are polylines (the rest are covers; -1: all).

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


def scan_to_obstacles(ranges: Sequence[float], angle_min: float, angle_increment: float,
                      range_min: float, range_max: float, sensor_pose: Sequence[float],
                      workspace_center: Sequence[float], workspace_radius: float,
                      robot_radius: float, cluster_tolerance: float, *,
                      robot_position: Optional[Sequence[float]] = None,
                      max_piece_length: float = 0.8, min_radius: float = 0.05,
                      max_fit_radius: float = 1.0, fit_tolerance: float = 0.03,
                      max_iterations: int = 8, max_bins: int = MAX_BINS) -> ScanObstacles:
    """
    Return the obstacles of one scan (the rules of the module docstring, in order).

    ``ranges`` are the LaserScan ranges (m), beam i at ``angle_min + i * angle_increment``
    (rad) in the sensor frame; ``sensor_pose = (x, y, yaw)`` places the sensor in the
    planning frame (the robot pose composed with the mounting offset); the workspace is the
    disk ``workspace_center``, ``workspace_radius``; ``robot_position`` (default: the sensor
    position) is the point no circle may come within ``robot_radius`` of; ``max_bins``
    bounds the points the rules after the bin rule see (ValueError below 1).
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
    if len(pts) == 0:
        index = np.empty(0, dtype=int)
        return ScanObstacles(np.empty((0, 2)), np.empty(0), pts, covers, index, index, beams,
                             polyline_count=0)

    join = max(float(cluster_tolerance), 2.0 * robot_radius)
    pts, beams, breaks, closed = objects(pts, beams, join, is_full_scan(r.size, increment))
    obj_starts = np.concatenate(([0], breaks.nonzero()[0] + 1))
    obj_counts = np.concatenate((obj_starts[1:], [len(pts)])) - obj_starts
    labels = np.zeros(len(pts), dtype=int)
    np.cumsum(breaks, out=labels[1:])
    segments = polylines(pts, breaks, closed, obj_starts, obj_counts)

    pieces = cut_pieces(pts, labels, obj_starts, obj_counts, closed, sensor, robot,
                        robot_radius, join, max_piece_length, min_radius, max_fit_radius,
                        fit_tolerance)
    last = resolve(pieces, sensor, robot, robot_radius, join, fit_tolerance, max_iterations)
    keep, host = drop_inside(last)
    renumber = np.cumsum(keep) - 1
    circle_of_point = np.empty(len(pts), dtype=int)
    circle_of_point[pieces.order] = renumber[host[last.owner]]
    return ScanObstacles(np.compress(keep, last.centers, axis=0), last.radii[keep], pts,
                         np.concatenate([segments, covers]), labels, circle_of_point, beams,
                         overlapping_pairs=int(np.count_nonzero(~last.pairs[2])),
                         robot_covered=bool(last.robot_bad[keep].any()),
                         polyline_count=len(segments))
