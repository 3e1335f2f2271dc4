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

from geometry_msgs.msg import Pose, Quaternion, TwistStamped
from nav_msgs.msg import Odometry
import numpy as np
from std_msgs.msg import Header
from visualization_msgs.msg import Marker, MarkerArray

from .cdr_reader import marker_columns, MarkerColumns, MessageError, UnsupportedEncoding
from ..robot.plant import Pose2D

#: Marker types accepted as obstacles.
OBSTACLE_TYPES = {Marker.CYLINDER: 'CYLINDER', Marker.SPHERE: 'SPHERE'}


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
    # atan2 of the rotated x axis: right for any norm (not only a unit quaternion).
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y),
                      q.w * q.w + q.x * q.x - q.y * q.y - q.z * q.z)


def quaternion_from_yaw(yaw: float) -> Quaternion:
    """Return the quaternion of a rotation by ``yaw`` about z."""
    return Quaternion(z=math.sin(0.5 * yaw), w=math.cos(0.5 * yaw))


def pose_from_odometry(message: Odometry, frame_id: str) -> Pose2D:
    """Return the planar pose of an odometry message in ``frame_id``, or raise MessageError."""
    check_frame(message.header, frame_id, 'odom')
    x, y = point_from_pose(message.pose.pose, 'odom')
    return Pose2D(float(x), float(y), yaw_from_quaternion(message.pose.pose.orientation,
                                                          'odom'))


def _message_columns(message: MarkerArray) -> MarkerColumns:
    """Return the MarkerColumns of a MarkerArray message."""
    return MarkerColumns.from_rows([
        (m.header.frame_id, m.ns, m.id, m.type, m.action, m.pose.position.x,
         m.pose.position.y, m.scale.x, m.scale.y) for m in message.markers])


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
    return obstacles_from_columns(_message_columns(message), frame_id)


def obstacles_from_serialized(serialized: bytes, frame_id: str,
                              deserialize) -> MarkerObstacles:
    """
    Return obstacles_from_markers of a serialized MarkerArray, read by cdr.marker_columns.

    ``deserialize(serialized)`` (rclpy's deserialize_message) decodes the encodings that
    the CDR reader does not read.
    """
    try:
        columns = marker_columns(serialized)
    except UnsupportedEncoding:
        try:
            columns = _message_columns(deserialize(serialized))
        except Exception as error:  # noqa: B902 - rmw's errors on a corrupt message
            raise MessageError(f'obstacles: message cannot be decoded ({error})') from error
    return obstacles_from_columns(columns, frame_id)


def obstacles_from_columns(columns: MarkerColumns, frame_id: str) -> MarkerObstacles:
    """
    Judge every marker at once by the rules of obstacles_from_markers (numpy, no loop).

    Segments: a DELETEALL starts a new one; only the last segment's obstacles are kept.  A
    repeat is an obstacle whose (ns, id) came before in its own segment; of each (ns, id) the
    last one is kept, in the order of the last ones.  Only a dropped marker costs Python work
    (the sentence that names it).
    """
    actions, types = columns.actions, columns.types
    x, y, sx, sy = columns.x, columns.y, columns.scale_x, columns.scale_y
    frame = columns.frame_names.index(frame_id) if frame_id in columns.frame_names else -1
    with np.errstate(invalid='ignore'):
        good = ((actions == Marker.ADD) & ((types == Marker.CYLINDER) | (types == Marker.SPHERE))
                & (columns.frame_codes == frame) & np.isfinite(x) & np.isfinite(y)
                & np.isfinite(sx) & (sx > 0.0) & np.isfinite(sy) & (sy >= 0.0))
    delete_all = actions == Marker.DELETEALL
    problems = []
    if not good.all():
        for index in np.flatnonzero(~good & ~delete_all & (actions != Marker.DELETE)):
            try:  # only the bad markers cost Python work
                _circle(columns.frame_names[columns.frame_codes[index]], int(types[index]),
                        int(actions[index]), float(x[index]), float(y[index]),
                        float(sx[index]), float(sy[index]), frame_id,
                        f"marker {index} (ns '{columns.ns_names[columns.ns_codes[index]]}', "
                        f'id {columns.ids[index]})')
            except MessageError as error:
                problems.append(str(error))
    obstacles = np.flatnonzero(good)
    segment = np.cumsum(delete_all)[obstacles]
    ns, ids = columns.ns_codes[obstacles], columns.ids[obstacles]
    # Sort by (segment, ns, id, position); the last of each run of equal keys is kept.
    order = np.lexsort((obstacles, ids, ns, segment))
    key_changes = ((segment[order][1:] != segment[order][:-1]) | (ns[order][1:] != ns[order][:-1])
                   | (ids[order][1:] != ids[order][:-1]))
    last = order[np.append(key_changes, True)] if order.size else order
    duplicates = obstacles.size - last.size
    kept = np.sort(obstacles[last[segment[last] == delete_all.sum()]])
    return MarkerObstacles(np.stack([x[kept], y[kept]], axis=1).astype(float).reshape(-1, 2),
                           0.5 * np.maximum(sx[kept], sy[kept]).astype(float), problems,
                           int(duplicates))


def _circle(frame: str, marker_type: int, action: int, x: float, y: float, sx: float,
            sy: float, frame_id: str, label: str) -> tuple:
    """Return (x, y, radius) of one obstacle marker, or raise MessageError naming it."""
    if action != Marker.ADD:
        raise MessageError(f'{label}: unsupported action {action}')
    if marker_type not in OBSTACLE_TYPES:
        raise MessageError(f'{label}: unsupported marker type {marker_type} (use CYLINDER '
                           f'{Marker.CYLINDER} or SPHERE {Marker.SPHERE})')
    if frame != frame_id:
        raise MessageError(f"{label}: frame_id '{frame}' is not '{frame_id}' (transforms "
                           'are not supported: publish in the planning frame)')
    if not (math.isfinite(x) and math.isfinite(y)):
        raise MessageError(f'{label}: position ({x}, {y}) is not finite')
    if not (math.isfinite(sx) and sx > 0.0):
        raise MessageError(f'{label}: scale.x {sx} must be a positive finite diameter')
    if not (math.isfinite(sy) and sy >= 0.0):
        raise MessageError(f'{label}: scale.y {sy} must be a finite diameter (or 0)')
    return float(x), float(y), 0.5 * max(sx, sy)


def fill_cmd_vel(message, twist, stamp) -> None:
    """Write a body twist (plant.BodyTwist) into a Twist or TwistStamped (stamped ``stamp``)."""
    body = message.twist if isinstance(message, TwistStamped) else message
    body.linear.x, body.linear.y = twist.linear_x, twist.linear_y
    body.angular.z = twist.angular_z
    if isinstance(message, TwistStamped):
        message.header.stamp = stamp


def fill_odometry(message: Odometry, pose: Pose2D, twist, stamp) -> None:
    """Write the simulated robot's pose and body twist into an Odometry (stamped ``stamp``)."""
    message.header.stamp = stamp
    message.pose.pose.position.x, message.pose.pose.position.y = pose.x, pose.y
    message.pose.pose.orientation = quaternion_from_yaw(pose.yaw)
    message.twist.twist.linear.x, message.twist.twist.linear.y = (twist.linear_x,
                                                                  twist.linear_y)
    message.twist.twist.angular.z = twist.angular_z


def scan_problem(message, frame_id: str):
    """Return why a LaserScan cannot be used (another frame, broken geometry), or None."""
    if message.header.frame_id != frame_id:
        return (f"scan: frame_id '{message.header.frame_id}' is not scan.frame_id "
                f"'{frame_id}' (no tf2): scan unused")
    numbers = (message.angle_min, message.angle_increment, message.range_min,
               message.range_max)
    if not all(math.isfinite(v) for v in numbers) or message.angle_increment == 0.0 \
            or not 0.0 <= message.range_min < message.range_max:
        return (f'scan: angle_min {message.angle_min}, angle_increment '
                f'{message.angle_increment}, range_min {message.range_min}, range_max '
                f'{message.range_max} do not describe a scan: scan unused')
    return None
