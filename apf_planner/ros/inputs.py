# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The planner node's input intake: obstacle messages, scans and odometry to the Navigator.

``Inputs`` is owned by one PlannerNode (planner_node.py), whose navigator, parameters, clock
and logger it uses; the node subscribes its callbacks and calls ``take_pending`` each tick.

The newest-message rule: of the obstacle messages and scans that come within one control
period, only the newest is decoded, by the next tick, so the control rate holds under any
flood; both come serialized, and one too large is refused from its length, undecoded (the
marker count against max_obstacles; the scan size rule of conversions.py).
"""

from __future__ import annotations

from typing import Optional

from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import LaserScan
from visualization_msgs.msg import MarkerArray

from . import cdr_reader as cdr
from . import conversions
from .conversions import MessageError
from .marker_obstacles import obstacles_from_serialized

#: Warnings about input that repeats at the input's rate are throttled to one per this (s).
THROTTLE = 2.0


class Inputs:
    """Keep the newest obstacle message and scan for the next tick; take odometry at once."""

    def __init__(self, node) -> None:
        """Take input for ``node`` (a PlannerNode: its navigator, parameters, clock, logger)."""
        self._node = node
        self._obstacle_count = None
        #: The newest obstacle message and scan not yet handed to the Navigator (with their
        #: receipt times): each tick takes them (take_pending).
        self.pending_obstacles: Optional[tuple] = None
        self.pending_scan: Optional[tuple] = None

    def get_logger(self):
        """Return the node's logger."""
        return self._node.get_logger()

    def clear(self) -> None:
        """Forget the pending obstacle message and scan."""
        self.pending_obstacles = self.pending_scan = None

    def on_obstacles(self, serialized: bytes) -> None:
        """Keep the newest obstacle message (and when it came) for the next tick."""
        self.pending_obstacles = (serialized, self._node._now())

    def on_scan(self, serialized: bytes) -> None:
        """Keep the newest scan, serialized (and when it came), for the next tick."""
        self.pending_scan = (serialized, self._node._now())

    def take_pending(self) -> None:
        """
        Hand the Navigator the newest obstacle message and scan that came since the last tick.

        A message superseded within one control period is never decoded: at 500 obstacle
        messages per second the world is rebuilt at most once per tick and source, so the
        newest data always wins and the control rate holds.  (Goals, initial poses and
        parameter changes that come in between are checked against the world of the last
        tick.)
        """
        if self.pending_obstacles is not None:
            (serialized, received), self.pending_obstacles = self.pending_obstacles, None
            self._take_obstacles(serialized, received)
        if self.pending_scan is not None:
            (serialized, received), self.pending_scan = self.pending_scan, None
            self._take_scan(serialized, received)

    def _take_obstacles(self, serialized: bytes, now: float) -> None:
        """
        Take an obstacle set, marker by marker.

        The count is checked before anything is decoded, and only the fields an obstacle
        needs are read from the CDR (cdr.marker_columns): 10^4 markers cost the control
        loop a few tens of milliseconds, not the half second of deserialize_message.
        """
        limit = self._node._values['max_obstacles']
        try:
            count = cdr.marker_count(serialized)
            if count > limit:
                raise MessageError(f'obstacles: {count} markers, more than max_obstacles = '
                                   f'{limit}: message refused, robot stopped until a usable '
                                   'one arrives')
            result = obstacles_from_serialized(
                serialized, self._node._config.frame_id,
                lambda data: deserialize_message(data, MarkerArray))
        except MessageError as error:
            self.get_logger().warning(str(error), throttle_duration_sec=THROTTLE)
            return self._node._navigator.refuse_obstacles(str(error), now)
        for problem in result.problems[:3]:
            self.get_logger().warning(f'obstacles: {problem}: dropped, the other markers used',
                                      throttle_duration_sec=THROTTLE)
        if result.duplicates:
            self.get_logger().warning(f'obstacles: {result.duplicates} repeated (ns, id): the '
                                      'last of each is used (as RViz)', once=True)
        self._node._navigator.set_markers(result.centers, result.radii, now, result.keys,
                                          result.stamp)
        count = (len(result.radii), self._node._navigator.world.num_obstacles)
        log = self.get_logger().info if count != self._obstacle_count else \
            self.get_logger().debug
        self._obstacle_count = count
        log(f'obstacles: {count[0]} received ({count[1]} in the planning world)')

    def _take_scan(self, serialized: bytes, now: float) -> None:
        """
        Take a scan's obstacles (placed with the robot's pose at its stamp and the offset).

        A scan too large (the scan size rule) is dropped with a warning, never decoded: the
        obstacles go stale after obstacle_timeout, as when the lidar stops.
        """
        why = conversions.scan_size_problem(len(serialized))
        if why is not None:
            return self.get_logger().warning(why, throttle_duration_sec=THROTTLE)
        try:
            message = deserialize_message(serialized, LaserScan)
        except Exception as error:  # noqa: B902 - rmw's errors on a corrupt message
            return self.get_logger().warning(f'scan: message cannot be decoded ({error}): '
                                             'scan unused', throttle_duration_sec=THROTTLE)
        navigator = self._node._navigator
        expected = self._node._values['scan.frame_id']
        pose = navigator.pose
        why = conversions.beams_problem(message) or conversions.scan_problem(message, expected)
        if why is None and pose is None:
            why = 'scan: no robot pose yet: scan unused'
        if why is not None:
            return self.get_logger().warning(why, throttle_duration_sec=THROTTLE)
        stamp = message.header.stamp.sec + 1e-9 * message.header.stamp.nanosec
        why = navigator.take_scan(message.ranges, message.angle_min, message.angle_increment,
                                  message.range_min, message.range_max, stamp, now)
        if why is not None:
            self.get_logger().warning(why, throttle_duration_sec=THROTTLE)

    def on_odometry(self, message: Odometry) -> None:
        """Take the robot's pose from odom (robot.source odometry)."""
        try:
            pose = conversions.pose_from_odometry(message, self._node._config.frame_id)
        except MessageError as error:
            return self.get_logger().warning(f'{error}: odometry unused (set frame_id to the '
                                             'odometry frame to plan in it)',
                                             throttle_duration_sec=THROTTLE)
        stamp = message.header.stamp.sec + 1e-9 * message.header.stamp.nanosec
        why = self._node._navigator.set_odometry(pose, self._node._now(), stamp)
        if why is not None:
            self.get_logger().warning(why, throttle_duration_sec=THROTTLE)
