# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Conversions between ROS messages and the core's plain numbers (message types only, no rclpy).

Every ``*_from_*`` function either returns plain values or raises ``MessageError`` with a
sentence that names what was wrong, for the node to log as a warning.  Obstacle messages are
judged per marker: a bad marker is dropped alone and named, the rest is used.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
import struct

from geometry_msgs.msg import Pose, PoseStamped, Quaternion
from nav_msgs.msg import Odometry
import numpy as np
from std_msgs.msg import Header
from visualization_msgs.msg import Marker, MarkerArray

from .plant import Pose2D

#: Marker types accepted as obstacles.
OBSTACLE_TYPES = {Marker.CYLINDER: 'CYLINDER', Marker.SPHERE: 'SPHERE'}


class MessageError(ValueError):
    """A message that is rejected; the text says why."""


def check_frame(header: Header, frame_id: str, what: str) -> None:
    """Raise MessageError unless the header's frame is ``frame_id`` (no tf2: no guessing)."""
    if header.frame_id != frame_id:
        raise MessageError(f"{what}: frame_id '{header.frame_id}' is not '{frame_id}' "
                           '(transforms are not supported: publish in the planning frame)')


def point_from_pose(pose: Pose, what: str) -> np.ndarray:
    """Return [x, y] of a pose, or raise MessageError if it is not finite."""
    x, y = pose.position.x, pose.position.y
    if not (math.isfinite(x) and math.isfinite(y)):
        raise MessageError(f'{what}: position ({x}, {y}) is not finite')
    return np.array([x, y])


def yaw_from_quaternion(q: Quaternion, what: str) -> float:
    """Return the yaw (rad) of a quaternion; raise MessageError unless it is a rotation."""
    values = (q.x, q.y, q.z, q.w)
    norm = math.sqrt(sum(v * v for v in values))
    if not all(math.isfinite(v) for v in values) or not 0.5 < norm < 1.5:
        raise MessageError(f'{what}: orientation {values} is not a unit quaternion')
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def quaternion_from_yaw(yaw: float) -> Quaternion:
    """Return the quaternion of a rotation by ``yaw`` about z."""
    return Quaternion(z=math.sin(0.5 * yaw), w=math.cos(0.5 * yaw))


def pose_from_odometry(message: Odometry, frame_id: str) -> Pose2D:
    """Return the planar pose of an odometry message in ``frame_id``, or raise MessageError."""
    check_frame(message.header, frame_id, 'odom')
    x, y = point_from_pose(message.pose.pose, 'odom')
    return Pose2D(float(x), float(y), yaw_from_quaternion(message.pose.pose.orientation,
                                                          'odom'))


def marker_count(serialized: bytes) -> int:
    """
    Return the number of markers of a serialized MarkerArray without deserializing it.

    CDR: a 4-byte encapsulation header (byte 1: 0 big-endian, 1 little-endian), then the
    sequence length of ``markers`` as a uint32.
    """
    if len(serialized) < 8:
        raise MessageError('obstacles: truncated message')
    order = '<' if serialized[1] & 1 else '>'
    return struct.unpack_from(f'{order}I', serialized, 4)[0]


@dataclass
class MarkerObstacles:
    """The obstacles of one MarkerArray: the circles and what was dropped, marker by marker."""

    centers: np.ndarray
    radii: np.ndarray
    problems: list = field(default_factory=list)
    duplicates: int = 0


def obstacles_from_markers(message: MarkerArray, frame_id: str) -> MarkerObstacles:
    """
    Return the circles of a complete obstacle set, judged marker by marker.

    CYLINDER and SPHERE markers with action ADD are obstacles: centre = pose.position.x/y,
    radius = max(scale.x, scale.y) / 2 (an ellipse is covered by its enclosing circle).  A
    DELETEALL marker clears the markers before it; DELETE markers are ignored (each message is
    the complete set).  A repeated (ns, id) replaces the earlier marker (as RViz does).  A
    marker with another action or type, another frame, a position that is not finite or a
    scale that is not a positive finite diameter is dropped and named in ``problems``.
    """
    kept: dict = {}
    problems, duplicates = [], 0
    for index, marker in enumerate(message.markers):
        if marker.action == Marker.DELETEALL:
            kept.clear()
            continue
        if marker.action == Marker.DELETE:
            continue
        label = f"marker {index} (ns '{marker.ns}', id {marker.id})"
        try:
            circle = _circle(marker, frame_id, label)
        except MessageError as error:
            problems.append(str(error))
            continue
        key = (marker.ns, marker.id)
        if key in kept:
            duplicates += 1
            del kept[key]  # the last one wins, in the order of the message
        kept[key] = circle
    circles = np.array(list(kept.values()), dtype=float).reshape(-1, 3)
    return MarkerObstacles(circles[:, :2], circles[:, 2], problems, duplicates)


def _circle(marker: Marker, frame_id: str, label: str) -> tuple:
    """Return (x, y, radius) of one obstacle marker, or raise MessageError naming it."""
    if marker.action != Marker.ADD:
        raise MessageError(f'{label}: unsupported action {marker.action}')
    if marker.type not in OBSTACLE_TYPES:
        raise MessageError(f'{label}: unsupported marker type {marker.type} (use CYLINDER '
                           f'{Marker.CYLINDER} or SPHERE {Marker.SPHERE})')
    check_frame(marker.header, frame_id, label)
    x, y = point_from_pose(marker.pose, label)
    sx, sy = marker.scale.x, marker.scale.y
    if not (math.isfinite(sx) and sx > 0.0):
        raise MessageError(f'{label}: scale.x {sx} must be a positive finite diameter')
    if not (math.isfinite(sy) and sy >= 0.0):
        raise MessageError(f'{label}: scale.y {sy} must be a finite diameter (or 0)')
    return float(x), float(y), 0.5 * max(sx, sy)


def pose_stamped(point, header: Header, yaw: float = 0.0) -> PoseStamped:
    """Return a PoseStamped at [x, y] with the orientation of ``yaw``."""
    message = PoseStamped(header=header)
    message.pose.position.x, message.pose.position.y = float(point[0]), float(point[1])
    message.pose.orientation = quaternion_from_yaw(yaw)
    return message
