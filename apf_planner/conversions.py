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

from geometry_msgs.msg import Pose, Quaternion, TwistStamped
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


#: The fields of a marker that the obstacles use, as read from a message or its CDR.
FIELDS = ('frame_id', 'ns', 'id', 'type', 'action', 'x', 'y', 'scale_x', 'scale_y')


class _Unsupported(Exception):
    """A CDR encoding that marker_fields does not read (the caller deserializes instead)."""


def _cdr_readers(order: str) -> tuple:
    return (struct.Struct(f'{order}I').unpack_from, struct.Struct(f'{order}iii').unpack_from,
            struct.Struct(f'{order}10d').unpack_from)


_READERS = {'<': _cdr_readers('<'), '>': _cdr_readers('>')}


def marker_fields(serialized: bytes) -> list:
    """
    Return one tuple of FIELDS per marker of a serialized MarkerArray, read from its CDR.

    A MarkerArray of 10^4 markers costs rclpy's deserialize_message half a second (it builds
    every nested message object); this reads only what an obstacle needs and skips the rest
    (points, colors, texture, text, mesh), about ten times faster.  Plain CDR (XCDR1, either
    byte order; alignment counted from the end of the 4-byte encapsulation header) as the
    ROS 2 middlewares send it.  Raise MessageError for a truncated or malformed message and
    _Unsupported for another encapsulation.
    """
    data = bytes(serialized)
    end = len(data)
    if end < 8:
        raise MessageError('obstacles: truncated message')
    if data[0] != 0 or data[1] not in (0, 1):
        raise _Unsupported(f'encapsulation {data[0]:#04x}{data[1]:02x}')
    u32, ints3, doubles = _READERS['<' if data[1] else '>']
    strings: dict = {}

    def string(pos: int) -> tuple:
        pos = (pos + 3) & ~3
        length, = u32(data, pos)
        start, pos = pos + 4, pos + 4 + length
        raw = data[start:pos - 1] if length and data[pos - 1] == 0 else data[start:pos]
        text = strings.get(raw)
        if text is None:
            text = strings[raw] = raw.decode('utf-8', 'replace')
        return text, pos

    def skip_string(pos: int) -> int:
        pos = (pos + 3) & ~3
        return pos + 4 + u32(data, pos)[0]

    def skip_sequence(pos: int, size: int, align8: bool = False) -> int:
        pos = (pos + 3) & ~3
        count, = u32(data, pos)
        pos += 4
        if count and align8:
            pos = ((pos + 3) & ~7) + 4
        return pos + count * size

    try:
        count, = u32(data, 4)
        if count > (end - 8) // 100:  # a marker takes at least 100 bytes of CDR
            raise MessageError(f'obstacles: truncated message ({count} markers announced in '
                               f'{end} bytes)')
        rows = []
        pos = 8
        for _ in range(count):
            pos = ((pos + 3) & ~3) + 8                   # header.stamp
            frame_id, pos = string(pos)                  # header.frame_id
            ns, pos = string(pos)
            pos = (pos + 3) & ~3
            marker_id, marker_type, action = ints3(data, pos)
            pos = ((pos + 12 + 3) & ~7) + 4              # pose: doubles, 8-aligned
            x, y, _, _, _, _, _, sx, sy, _ = doubles(data, pos)  # pose, scale
            pos += 80 + 16 + 8 + 1                       # color, lifetime, frame_locked
            pos = skip_sequence(pos, 24, True)           # points
            pos = skip_sequence(pos, 16)                 # colors
            pos = skip_string(pos)                       # texture_resource
            pos = ((pos + 3) & ~3) + 8                   # texture.header.stamp
            pos = skip_string(skip_string(pos))          # texture frame_id, format
            pos = skip_sequence(pos, 1)                  # texture.data
            pos = skip_sequence(pos, 8)                  # uv_coordinates
            pos = skip_string(skip_string(pos))          # text, mesh_resource
            pos = skip_sequence(skip_string(pos), 1)     # mesh_file filename, data
            pos += 1                                     # mesh_use_embedded_materials
            if pos > end:
                raise IndexError
            rows.append((frame_id, ns, marker_id, marker_type, action, x, y, sx, sy))
    except (struct.error, IndexError) as error:
        raise MessageError('obstacles: truncated or malformed message') from error
    return rows


def _message_fields(message: MarkerArray) -> list:
    """Return one tuple of FIELDS per marker of a MarkerArray message."""
    return [(m.header.frame_id, m.ns, m.id, m.type, m.action, m.pose.position.x,
             m.pose.position.y, m.scale.x, m.scale.y) for m in message.markers]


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
    return _obstacles(_message_fields(message), frame_id)


def obstacles_from_serialized(serialized: bytes, frame_id: str,
                              deserialize) -> MarkerObstacles:
    """
    Return obstacles_from_markers of a serialized MarkerArray, read by marker_fields.

    ``deserialize(serialized)`` (rclpy's deserialize_message) decodes the encodings that
    marker_fields does not read.
    """
    try:
        rows = marker_fields(serialized)
    except _Unsupported:
        try:
            rows = _message_fields(deserialize(serialized))
        except Exception as error:  # noqa: B902 - rmw's errors on a corrupt message
            raise MessageError(f'obstacles: message cannot be decoded ({error})') from error
    return _obstacles(rows, frame_id)


def _obstacles(rows: list, frame_id: str) -> MarkerObstacles:
    """Judge the markers' FIELDS by the rules of obstacles_from_markers."""
    kept: dict = {}
    problems, duplicates = [], 0
    add, delete, delete_all = Marker.ADD, Marker.DELETE, Marker.DELETEALL
    isfinite = math.isfinite
    for index, (frame, ns, marker_id, marker_type, action, x, y, sx, sy) in enumerate(rows):
        if action == add and marker_type in OBSTACLE_TYPES and frame == frame_id and \
                isfinite(x) and isfinite(y) and isfinite(sx) and sx > 0.0 and \
                isfinite(sy) and sy >= 0.0:
            circle = (float(x), float(y), 0.5 * max(sx, sy))  # the common case, quickly
        elif action == delete_all:
            kept.clear()
            continue
        elif action == delete:
            continue
        else:
            try:
                circle = _circle(frame, marker_type, action, x, y, sx, sy, frame_id,
                                 f"marker {index} (ns '{ns}', id {marker_id})")
            except MessageError as error:
                problems.append(str(error))
                continue
        key = (ns, marker_id)
        if key in kept:
            duplicates += 1
            del kept[key]  # the last one wins, in the order of the message
        kept[key] = circle
    circles = np.array(list(kept.values()), dtype=float).reshape(-1, 3)
    return MarkerObstacles(circles[:, :2], circles[:, 2], problems, duplicates)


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


#: The CDR encapsulation header that serialized_path writes: plain CDR, little endian.
CDR_LITTLE_ENDIAN = b'\x00\x01\x00\x00'
#: Bytes of a geometry_msgs/Pose in CDR: position x, y, z and orientation x, y, z, w.
_POSE_BYTES = 7 * 8


def path_yaws(points: np.ndarray) -> np.ndarray:
    """Return the heading of each pose of a path: towards the next point (the last: as before)."""
    n = len(points)
    if n < 2:
        return np.zeros(n)
    step = np.diff(points, axis=0)
    yaws = np.arctan2(step[:, 1], step[:, 0])
    return np.append(yaws, yaws[-1])


def serialized_path(points, sec: int, nanosec: int, frame_id: str) -> bytes:
    """
    Return the CDR of a nav_msgs/Path through ``points`` (each pose headed along the path).

    Every pose has the path's header (stamp ``sec``/``nanosec``, ``frame_id``), z = 0 and the
    orientation of path_yaws.  Written with numpy: for a 1000-pose path a fraction of a
    millisecond, where building 1000 PoseStamped objects and converting them costs about
    10 ms of the control loop.  Layout (XCDR1, alignment counted after the encapsulation
    header): the header, uint32 pose count, then per pose its header (4-aligned) and 7
    doubles (8-aligned).  A pose ends 8-aligned, so every pose after the first starts
    8-aligned and all of them share one layout: one template row, tiled.
    """
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    n = len(points)
    frame = frame_id.encode('utf-8') + b'\0'
    header = struct.pack('<iII', sec, nanosec, len(frame)) + frame
    out = bytearray(CDR_LITTLE_ENDIAN)

    def pad(size: int) -> None:
        out.extend(bytes(-(len(out) - len(CDR_LITTLE_ENDIAN)) % size))

    out += header
    pad(4)
    out += struct.pack('<I', n)
    if n == 0:
        return bytes(out)
    yaws = path_yaws(points)
    poses = np.zeros((n, 7), dtype='<f8')
    poses[:, 0:2] = points
    poses[:, 5], poses[:, 6] = np.sin(0.5 * yaws), np.cos(0.5 * yaws)
    out += header
    pad(8)
    out += poses[0].tobytes()
    if n > 1:
        start = len(out)
        out += header
        pad(8)
        at = len(out) - start
        rows = np.zeros((n - 1, at + _POSE_BYTES), dtype=np.uint8)
        rows[:, :at] = np.frombuffer(bytes(out[start:]), dtype=np.uint8)
        rows[:, at:] = poses[1:].view(np.uint8).reshape(n - 1, _POSE_BYTES)
        del out[start:]
        out += rows.tobytes()
    return bytes(out)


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
