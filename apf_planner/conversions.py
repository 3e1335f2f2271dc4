# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Conversions between ROS messages and the core's plain numbers (message types only, no rclpy).

Every ``*_from_*`` function either returns plain values or raises ``MessageError`` with a
sentence that names what was wrong, for the node to log as a warning.
"""

from __future__ import annotations

import math
from typing import Sequence

from geometry_msgs.msg import Point, Pose, PoseStamped, Twist
from nav_msgs.msg import Odometry
import numpy as np
from std_msgs.msg import ColorRGBA, Header
from visualization_msgs.msg import Marker, MarkerArray

#: Marker types accepted as obstacles.
OBSTACLE_TYPES = {Marker.CYLINDER: 'CYLINDER', Marker.SPHERE: 'SPHERE'}
#: Points of an influence ring or of the workspace boundary.
RING_POINTS = 48
#: Longest force arrow drawn (m); longer forces are drawn at this length.
MAX_ARROW_LENGTH = 2.0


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


def obstacles_from_markers(message: MarkerArray, frame_id: str, max_obstacles: int):
    """
    Return (centres (M, 2), radii (M,)) of a complete obstacle set.

    CYLINDER and SPHERE markers with action ADD are obstacles: centre = pose.position.x/y,
    radius = scale.x / 2.  A DELETEALL marker clears the markers before it; DELETE markers
    are ignored (each message is the complete set).
    """
    centers, radii = [], []
    for index, marker in enumerate(message.markers):
        label = f"obstacles: marker {index} (ns '{marker.ns}', id {marker.id})"
        if marker.action == Marker.DELETEALL:
            centers, radii = [], []
            continue
        if marker.action == Marker.DELETE:
            continue
        if marker.action != Marker.ADD:
            raise MessageError(f'{label}: unsupported action {marker.action}')
        if marker.type not in OBSTACLE_TYPES:
            raise MessageError(f'{label}: unsupported marker type {marker.type} (use CYLINDER '
                               f'{Marker.CYLINDER} or SPHERE {Marker.SPHERE})')
        check_frame(marker.header, frame_id, label)
        scale = marker.scale.x
        if not (math.isfinite(scale) and scale > 0.0):
            raise MessageError(f'{label}: scale.x {scale} must be a positive finite diameter')
        centers.append(point_from_pose(marker.pose, label))
        radii.append(0.5 * scale)
        if len(radii) > max_obstacles:
            raise MessageError(f'obstacles: more than max_obstacles = {max_obstacles} markers')
    return np.array(centers, dtype=float).reshape(-1, 2), np.array(radii, dtype=float)


def twist(velocity: Sequence[float]) -> Twist:
    """Return the Twist of a planar velocity; the base frame is aligned with the map frame."""
    message = Twist()
    message.linear.x, message.linear.y = float(velocity[0]), float(velocity[1])
    return message


def pose_stamped(point: Sequence[float], header: Header) -> PoseStamped:
    """Return a PoseStamped at [x, y] with identity orientation."""
    message = PoseStamped(header=header)
    message.pose.position.x, message.pose.position.y = float(point[0]), float(point[1])
    message.pose.orientation.w = 1.0
    return message


def odometry(position: Sequence[float], velocity: Sequence[float], header: Header,
             child_frame_id: str) -> Odometry:
    """Return the Odometry of the simulated point robot (orientation stays identity)."""
    message = Odometry(header=header, child_frame_id=child_frame_id)
    message.pose.pose = pose_stamped(position, header).pose
    message.twist.twist = twist(velocity)
    return message


def _colour(r: float, g: float, b: float, a: float = 1.0) -> ColorRGBA:
    return ColorRGBA(r=r, g=g, b=b, a=a)


def _ring(x: float, y: float, radius: float) -> list:
    angles = np.linspace(0.0, 2.0 * np.pi, RING_POINTS + 1)
    return [Point(x=float(x + radius * math.cos(a)), y=float(y + radius * math.sin(a)))
            for a in angles]


def _marker(header: Header, ns: str, marker_id: int, marker_type: int) -> Marker:
    marker = Marker(header=header, ns=ns, id=marker_id, type=marker_type, action=Marker.ADD)
    marker.pose.orientation.w = 1.0
    return marker


def world_markers(world, influence_distance: float, header: Header) -> list:
    """Markers of the world: obstacle cylinders, influence rings, the workspace boundary."""
    markers = []
    for i, ((x, y), r) in enumerate(zip(world.obstacle_centers, world.obstacle_radii)):
        cylinder = _marker(header, 'obstacles', i, Marker.CYLINDER)
        cylinder.pose.position.x, cylinder.pose.position.y = float(x), float(y)
        cylinder.pose.position.z = 0.25
        cylinder.scale.x = cylinder.scale.y = float(2.0 * r)
        cylinder.scale.z = 0.5
        cylinder.color = _colour(0.45, 0.45, 0.45)
        ring = _marker(header, 'influence', i, Marker.LINE_STRIP)
        ring.points = _ring(x, y, r + world.robot_radius + influence_distance)
        ring.scale.x = 0.02
        ring.color = _colour(0.9, 0.6, 0.1, 0.6)
        markers += [cylinder, ring]
    boundary = _marker(header, 'workspace', 0, Marker.LINE_STRIP)
    boundary.points = _ring(world.center[0], world.center[1], world.radius)
    boundary.scale.x = 0.05
    boundary.color = _colour(0.1, 0.1, 0.1)
    return markers + [boundary]


def _arrow(header: Header, marker_id: int, origin, force, colour: ColorRGBA) -> Marker:
    arrow = _marker(header, 'forces', marker_id, Marker.ARROW)
    force = np.asarray(force, dtype=float)
    norm = float(np.hypot(*force))
    if norm > MAX_ARROW_LENGTH:
        force = force * (MAX_ARROW_LENGTH / norm)
    arrow.points = [Point(x=float(origin[0]), y=float(origin[1])),
                    Point(x=float(origin[0] + force[0]), y=float(origin[1] + force[1]))]
    arrow.scale.x, arrow.scale.y, arrow.scale.z = 0.04, 0.1, 0.1
    arrow.color = colour
    return arrow


def robot_markers(position, goal, forces, mode_text: str, header: Header) -> list:
    """
    Markers of the moving parts: robot, goal, force arrows and the mode text.

    ``goal`` and ``forces`` may be None (no goal); those markers are then left out.
    """
    robot = _marker(header, 'robot', 0, Marker.SPHERE)
    robot.pose.position.x, robot.pose.position.y = float(position[0]), float(position[1])
    robot.scale.x = robot.scale.y = robot.scale.z = 0.3
    robot.color = _colour(0.1, 0.4, 0.9)
    text = _marker(header, 'mode', 0, Marker.TEXT_VIEW_FACING)
    text.pose.position.x, text.pose.position.y = float(position[0]), float(position[1]) + 0.6
    text.pose.position.z = 0.5
    text.scale.z = 0.4
    text.color = _colour(0.0, 0.0, 0.0)
    text.text = mode_text
    markers = [robot, text]
    if goal is not None:
        target = _marker(header, 'goal', 0, Marker.SPHERE)
        target.pose.position.x, target.pose.position.y = float(goal[0]), float(goal[1])
        target.scale.x = target.scale.y = target.scale.z = 0.25
        target.color = _colour(1.0, 0.8, 0.0)
        markers.append(target)
    if forces is not None:
        markers += [_arrow(header, 0, position, forces['attractive'], _colour(0.1, 0.7, 0.1)),
                    _arrow(header, 1, position, forces['repulsive'], _colour(0.9, 0.1, 0.1)),
                    _arrow(header, 2, position, forces['total'], _colour(0.1, 0.1, 0.9))]
    return markers


def marker_array(markers: list, previous_keys: set, header: Header):
    """Return (MarkerArray with DELETE for each (ns, id) that went away, the new key set)."""
    keys = {(m.ns, m.id) for m in markers}
    deletes = [Marker(header=header, ns=ns, id=marker_id, action=Marker.DELETE)
               for ns, marker_id in sorted(previous_keys - keys)]
    return MarkerArray(markers=deletes + markers), keys
