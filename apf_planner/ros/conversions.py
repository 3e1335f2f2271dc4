# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Conversions between ROS messages and the core's plain numbers (message types only, no rclpy).

Every ``*_from_*`` function either returns plain values or raises ``MessageError`` with a
sentence that names what was wrong, for the node to log as a warning.  Obstacle messages are
judged marker by marker in marker_obstacles.py.  The scan size rule: a LaserScan longer than
MAX_SCAN_BYTES is refused from its length, before it is decoded, and one of more than
MAX_BEAMS beams after (its cost per message stays bounded).
"""

from __future__ import annotations

import math
from typing import Optional

from geometry_msgs.msg import Pose, Quaternion, TwistStamped
from nav_msgs.msg import Odometry
import numpy as np
from std_msgs.msg import Header

from .cdr_reader import MessageError
from ..robot.plant import Pose2D
from ..world.occupancy import OccupancyGrid

#: A quaternion whose norm lies outside this open range is refused as no rotation: within
#: it, a driver's rounding or a float32 round trip (norm 1 +- 1e-7) is accepted, and the yaw
#: formula below is right for any norm; outside it, the message is most likely not a pose.
QUATERNION_NORM_RANGE = (0.5, 1.5)
#: The most beams a scan may have (a 2-D lidar has 10^3..10^4; 10^5 is a margin of ten).
MAX_BEAMS = 100_000
#: The bytes a LaserScan takes besides its two float32 arrays: the CDR header, stamp,
#: seven floats, two lengths, and a frame_id of up to about 4 kB.
SCAN_OTHER_BYTES = 4096
#: A scan longer than this (bytes: ranges and intensities of MAX_BEAMS beams each, and the
#: rest) is refused before it is decoded.
MAX_SCAN_BYTES = SCAN_OTHER_BYTES + 8 * MAX_BEAMS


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
    low, high = QUATERNION_NORM_RANGE
    if not all(math.isfinite(v) for v in values) or not low < norm < high:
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
    return frame_problem(message.header.frame_id, frame_id) or geometry_problem(message)


def frame_problem(frame_id: str, expected: str) -> Optional[str]:
    """Return why a scan of frame ``frame_id`` cannot be used (not scan.frame_id), or None."""
    if frame_id != expected:
        return (f"scan: frame_id '{frame_id}' is not scan.frame_id '{expected}' (no tf2): "
                'scan unused')
    return None


def geometry_problem(message) -> Optional[str]:
    """Return why a LaserScan's angles and range limits describe no scan, or None."""
    numbers = (message.angle_min, message.angle_increment, message.range_min,
               message.range_max)
    if not all(math.isfinite(v) for v in numbers) or message.angle_increment == 0.0 \
            or not 0.0 <= message.range_min < message.range_max:
        return (f'scan: angle_min {message.angle_min}, angle_increment '
                f'{message.angle_increment}, range_min {message.range_min}, range_max '
                f'{message.range_max} do not describe a scan: scan unused')
    return None


def scan_size_problem(size: int) -> Optional[str]:
    """Return why a serialized LaserScan of ``size`` bytes is refused undecoded, or None."""
    if size <= MAX_SCAN_BYTES:
        return None
    return (f'scan: {size} bytes, more than {MAX_SCAN_BYTES} (at most {MAX_BEAMS} beams): '
            'refused before decoding, scan unused')


def beams_problem(message) -> Optional[str]:
    """Return why a decoded LaserScan has too many beams to be used, or None."""
    if len(message.ranges) <= MAX_BEAMS:
        return None
    return f'scan: {len(message.ranges)} beams, more than {MAX_BEAMS}: scan unused'


#: The bytes an OccupancyGrid takes besides its cells: the CDR header, stamp, info (load
#: time, resolution, size, origin pose), the data length and a frame_id of up to about 4 kB.
MAP_OTHER_BYTES = 4096
#: A map origin whose yaw is farther than this from 0 (rad) is refused: without tf2 the node
#: plans in the map's axes (map_server's maps are not rotated).
MAX_MAP_YAW = 1e-6


def map_size_problem(size: int, max_cells: int) -> Optional[str]:
    """Return why a serialized OccupancyGrid of ``size`` bytes is refused undecoded, or None."""
    if size <= MAP_OTHER_BYTES + max_cells:
        return None
    return (f'map: {size} bytes, more than {max_cells} cells (map.max_cells) can take: '
            'refused before decoding')


def grid_from_map(message, frame_id: str, max_cells: int) -> OccupancyGrid:
    """
    Return the core's OccupancyGrid of a nav_msgs/OccupancyGrid, or raise MessageError.

    The map must be in ``frame_id``, hold width x height cells (at most ``max_cells``), have
    a finite resolution > 0 and a finite origin whose yaw is 0 (MAX_MAP_YAW).  Row 0 is the
    smallest y, as in the message (REP-103 map convention).
    """
    check_frame(message.header, frame_id, 'map')
    info = message.info
    width, height, resolution = int(info.width), int(info.height), float(info.resolution)
    if width * height > max_cells:
        raise MessageError(f'map: {width} x {height} cells, more than map.max_cells = '
                           f'{max_cells}')
    if len(message.data) != width * height:
        raise MessageError(f'map: {len(message.data)} cells of data for width x height = '
                           f'{width} x {height}')
    if width < 2 or height < 2:
        raise MessageError(f'map: {width} x {height} cells (at least 2 x 2)')
    if not (math.isfinite(resolution) and resolution > 0.0):
        raise MessageError(f'map: resolution {resolution:g} is not a positive number')
    x, y = point_from_pose(info.origin, 'map origin')
    yaw = yaw_from_quaternion(info.origin.orientation, 'map origin')
    if abs(yaw) > MAX_MAP_YAW:
        raise MessageError(f'map: origin yaw {yaw:.6g} rad (a rotated map needs tf2; the node '
                           'plans in the map axes)')
    data = np.array(message.data, dtype=np.int8).reshape(height, width)
    return OccupancyGrid(data, resolution, (float(x), float(y)))
