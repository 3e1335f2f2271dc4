# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The node's visualization: the MarkerArray of the world and of the moving parts.

Two latched publishers share the ``markers`` topic: the world (the planner's obstacles, their
influence discs, the scan's circles, the workspace) is published when it changes, at most at
the visualization rate; the moving parts (robot, goal, force arrows, mode text, the tracked
obstacles' velocity arrows) at the visualization rate.  A late subscriber (depth 2 or more)
gets the last of both.  Markers that went away are deleted (DELETE with their ns and id).
At most MAX_DRAWN obstacles are drawn.  Both arrays are written as CDR by numpy
(cdr_writer.MarkerArrayWriter), not built from message objects: the control loop pays a
fraction of a millisecond for them.
"""

from __future__ import annotations

import array
import math
from typing import Optional

from nav_msgs.msg import OccupancyGrid, Path
import numpy as np
from std_msgs.msg import Header
from visualization_msgs.msg import Marker, MarkerArray

from .cdr_writer import MarkerArrayWriter, serialized_path
from .conversions import quaternion_from_yaw
from ..world.grid_world import GridWorld

#: Points of the workspace boundary ring.
RING_POINTS = 48
#: Longest force arrow drawn (m); longer forces are drawn at this length.
MAX_ARROW_LENGTH = 2.0
#: Obstacles (and scan circles) drawn at most: a world of 10^4 costs the loop nothing.
MAX_DRAWN = 500
#: ~/belief (the planning grid, a map's size) is published at most this often (s).
BELIEF_PERIOD = 1.0
#: A track's velocity arrow is the way it goes in this time (s): 1 m long per m/s.
TRACK_ARROW_SECONDS = 1.0
#: The velocity arrows' colour (r, g, b, a): cyan, apart from the force arrows.
TRACK_RGBA = (0.0, 0.8, 0.8, 1.0)


def _ring(x: float, y: float, radius: float) -> np.ndarray:
    """Return the (RING_POINTS + 1, 2) points of a closed circle."""
    angles = np.linspace(0.0, 2.0 * np.pi, RING_POINTS + 1)
    return np.column_stack([x + radius * np.cos(angles), y + radius * np.sin(angles)])


#: The world's discs: namespace, height (m), colour (r, g, b, a).
OBSTACLE_DISC = ('obstacles', 0.5, (0.45, 0.45, 0.45, 1.0))
INFLUENCE_DISC = ('influence', 0.01, (0.9, 0.6, 0.1, 0.15))
SCAN_DISC = ('scan_obstacles', 0.02, (0.8, 0.1, 0.8, 0.5))


def world_array(world, influence_distance: float, frame_id: str, workspace=None,
                scan_circles=None, previous: Optional[dict] = None) -> tuple:
    """
    Return (the serialized MarkerArray of the world, its marker count per namespace).

    The planner's obstacles are grey cylinders, their influence zones (radius r +
    robot_radius + d0) flat translucent orange discs, the scan's circles flat purple discs
    (ids 0, 1, ... in each namespace; at most MAX_DRAWN each), and the workspace boundary a
    line strip: written as CDR by numpy (cdr_writer.MarkerArrayWriter), so that a world that
    changes at every message costs the control loop a fraction of a millisecond at the
    visualization rate.  ``previous`` (the counts of the last call) gives a DELETE for every
    id that went away.  ``workspace`` (centre, radius) is the real workspace when the
    planner's has grown over a straddling obstacle; ``scan_circles`` (centres, radii) are the
    scan's own circles.
    """
    if isinstance(world, GridWorld):  # a map's grid: drawn as ~/belief, no disks
        centers, radii = np.zeros((0, 2)), np.zeros(0)
    else:
        centers, radii = world.obstacle_centers[:MAX_DRAWN], world.obstacle_radii[:MAX_DRAWN]
    discs = [(OBSTACLE_DISC, centers, radii),
             (INFLUENCE_DISC, centers, radii + world.robot_radius + influence_distance)]
    if scan_circles is not None:
        discs.append((SCAN_DISC, scan_circles[0][:MAX_DRAWN], scan_circles[1][:MAX_DRAWN]))
    counts = {ns: len(r) for (ns, _, _), _, r in discs}
    center, radius = workspace if workspace is not None else (world.center, world.radius)
    counts['workspace'] = int(math.isfinite(radius))  # none yet: a map source before its map
    writer = MarkerArrayWriter()
    for ns, count in sorted((previous or {}).items()):
        for marker_id in range(counts.get(ns, 0), count):
            writer.marker(frame_id, ns, marker_id, Marker.ARROW, Marker.DELETE)
    for (ns, height, rgba), c, r in discs:
        c = np.asarray(c, float).reshape(-1, 2)
        writer.discs(frame_id, ns, np.arange(len(r)), c[:, 0], c[:, 1], r, height, rgba)
    if counts['workspace']:
        ring = _ring(center[0], center[1], radius)
        writer.marker(frame_id, 'workspace', 0, Marker.LINE_STRIP, Marker.ADD,
                      scale=(0.05, 0.0, 0.0), rgba=(0.1, 0.1, 0.1, 1.0),
                      points=np.column_stack([ring, np.zeros(len(ring))]))
    return writer.data(), counts


def moving_array(position, goal, forces, mode_text: str, frame_id: str, stamp: tuple,
                 yaw: float = 0.0, previous: frozenset = frozenset(), tracks=None,
                 max_tracks: int = MAX_DRAWN) -> tuple:
    """
    Return (the serialized MarkerArray of the moving parts, their (ns, id) keys).

    The robot (a sphere headed ``yaw``), the goal, the force arrows (ids 0 attractive,
    1 repulsive, 2 total; at most MAX_ARROW_LENGTH long) and the mode text, written as CDR
    (cdr_writer.MarkerArrayWriter), each stamped ``stamp`` (sec, nanosec).  ``goal`` and ``forces``
    may be None (no goal): those markers are then left out, as is an arrow whose force is not
    finite.  ``tracks`` (track ids, centres (M, 2), velocities (M, 2)) of the moving obstacles
    gives one ARROW each in namespace ``tracks`` (id: the track's, so a reset track is a new
    arrow), from its centre along its velocity for TRACK_ARROW_SECONDS, at most
    ``max_tracks``.  ``previous`` (the keys of the last call) gives a DELETE for each that
    went away (a track gone).
    """
    x, y = float(position[0]), float(position[1])
    q = quaternion_from_yaw(yaw)
    parts = [('robot', 0, Marker.SPHERE, (x, y, 0.0, q.x, q.y, q.z, q.w), (0.3, 0.3, 0.3),
              (0.1, 0.4, 0.9, 1.0), None, ''),
             ('mode', 0, Marker.TEXT_VIEW_FACING, (x, y + 0.6, 0.5, 0.0, 0.0, 0.0, 1.0),
              (0.0, 0.0, 0.4), (0.0, 0.0, 0.0, 1.0), None, mode_text)]
    if goal is not None:
        parts.append(('goal', 0, Marker.SPHERE,
                      (float(goal[0]), float(goal[1]), 0.0, 0.0, 0.0, 0.0, 1.0),
                      (0.25, 0.25, 0.25), (1.0, 0.8, 0.0, 1.0), None, ''))
    if forces is not None:
        colours = {'attractive': (0.1, 0.7, 0.1, 1.0), 'repulsive': (0.9, 0.1, 0.1, 1.0),
                   'total': (0.1, 0.1, 0.9, 1.0)}
        for marker_id, (name, rgba) in enumerate(colours.items()):
            force = np.asarray(forces[name], dtype=float)
            if not np.all(np.isfinite(force)):
                continue  # never a NaN arrow
            norm = float(np.hypot(*force))
            if norm > MAX_ARROW_LENGTH:
                force = force * (MAX_ARROW_LENGTH / norm)
            tip = (x + force[0], y + force[1], 0.0)
            parts.append(('forces', marker_id, Marker.ARROW, (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0),
                          (0.04, 0.1, 0.1), rgba, np.array([(x, y, 0.0), tip]), ''))
    if tracks is not None:
        ids, centers, velocities = tracks
        tips = centers + TRACK_ARROW_SECONDS * velocities
        for track, (cx, cy), (tx, ty) in zip(ids[:max_tracks].tolist(),
                                             centers[:max_tracks].tolist(),
                                             tips[:max_tracks].tolist()):
            parts.append(('tracks', track % 2 ** 31, Marker.ARROW,
                          (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0), (0.05, 0.12, 0.12), TRACK_RGBA,
                          np.array([(cx, cy, 0.0), (tx, ty, 0.0)]), ''))
    keys = frozenset((ns, marker_id) for ns, marker_id, *_ in parts)
    writer = MarkerArrayWriter()
    for ns, marker_id in sorted(previous - keys):
        writer.marker(frame_id, ns, marker_id, Marker.ARROW, Marker.DELETE, stamp=stamp)
    for ns, marker_id, kind, pose, scale, rgba, points, text in parts:
        writer.marker(frame_id, ns, marker_id, kind, Marker.ADD, pose, scale, rgba, points,
                      stamp, text)
    return writer.data(), keys


class MarkerPublisher:
    """The two latched MarkerArray publishers of ``markers`` (world, moving parts)."""

    def __init__(self, create_publisher, qos) -> None:
        """Create both publishers with ``create_publisher(type, topic, qos)``."""
        self.world_publisher = create_publisher(MarkerArray, 'markers', qos)
        self.moving_publisher = create_publisher(MarkerArray, 'markers', qos)
        self._world_counts: dict = {}
        self._moving_keys: frozenset = frozenset()

    @property
    def publishers(self) -> tuple:
        """Return the world and the moving-parts publisher, for the node to destroy."""
        return self.world_publisher, self.moving_publisher

    def publish_world(self, world, influence_distance: float, frame_id: str, workspace=None,
                      scan_circles=None) -> None:
        """Publish the world's markers, world_array (and DELETE those that went away)."""
        data, self._world_counts = world_array(world, influence_distance, frame_id,
                                               workspace, scan_circles, self._world_counts)
        self.world_publisher.publish(data)

    def publish_moving(self, position, goal, forces, mode_text: str, header: Header,
                       yaw: float = 0.0, tracks=None, max_tracks: int = MAX_DRAWN) -> None:
        """Publish the moving parts' markers, moving_array (and DELETE those that went away)."""
        data, self._moving_keys = moving_array(
            position, goal, forces, mode_text, header.frame_id,
            (header.stamp.sec, header.stamp.nanosec), yaw, self._moving_keys, tracks,
            max_tracks)
        self.moving_publisher.publish(data)


class Visualization:
    """
    The node's visualization outputs: ``path`` and the two ``markers`` writers.

    ``publish`` sends the path travelled, the world (only when the Navigator's world changed)
    and the moving parts; the node calls it at the visualization rate.
    """

    def __init__(self, create_publisher, qos) -> None:
        """Create the path publisher and the marker publishers."""
        self.path_publisher = create_publisher(Path, 'path', qos)
        self.markers = MarkerPublisher(create_publisher, qos)
        self.belief_publisher = create_publisher(OccupancyGrid, '~/belief', qos)
        self._belief_time = -math.inf
        self._world_version = -1

    @property
    def publishers(self) -> tuple:
        """Return the path, marker and belief publishers, for the node to destroy."""
        return (self.path_publisher, *self.markers.publishers, self.belief_publisher)

    def _publish_belief(self, world, header: Header) -> None:
        """
        Publish the planning grid on ~/belief (a GridWorld only), at most every BELIEF_PERIOD.

        The map with the marker and scan circles occupied, as the planner sees it.
        """
        now = header.stamp.sec + 1e-9 * header.stamp.nanosec
        if not isinstance(world, GridWorld) or now - self._belief_time < BELIEF_PERIOD:
            return
        self._belief_time = now
        grid = world.grid
        message = OccupancyGrid(header=header)
        message.info.resolution = float(grid.resolution)
        message.info.height, message.info.width = (int(n) for n in grid.shape)
        message.info.origin.position.x, message.info.origin.position.y = grid.origin
        message.info.origin.orientation.w = 1.0
        message.data = array.array('b', np.ascontiguousarray(grid.data, np.int8).tobytes())
        self.belief_publisher.publish(message)

    def publish(self, navigator, config, header: Header, max_tracks: int = MAX_DRAWN) -> None:
        """Publish the path, the world if it changed, and the moving parts (tracks too)."""
        rollout = navigator.rollout
        points = rollout.points if rollout is not None else []
        self.path_publisher.publish(serialized_path(points, header.stamp.sec,
                                                    header.stamp.nanosec, header.frame_id))
        if navigator.world_version != self._world_version:
            self._world_version = navigator.world_version
            scan = navigator.scan
            self.markers.publish_world(
                navigator.world, config.influence_distance, config.frame_id,
                navigator.model.workspace(),
                (scan.centers, scan.radii) if scan is not None else None)
            self._publish_belief(navigator.world, header)
        pose = navigator.pose
        if pose is None:
            return
        planner = rollout.planner if rollout is not None else None
        # The fields are drawn where they are defined: not inside an obstacle (an obstacle
        # message may cover the robot; at an obstacle's centre the gradient is 0/0).
        forces = planner.forces(pose.position) if planner is not None and \
            navigator.world.clearance(np.asarray(pose.position)) > 0.0 else None
        state = navigator.state.value
        mode = state if planner is None else f'{state} ({planner.mode.value}, k = {planner.k:g})'
        drawn = navigator.drawn_tracks()
        self.markers.publish_moving(pose.position, navigator.goal, forces, mode, header,
                                    pose.yaw, drawn, max_tracks)
