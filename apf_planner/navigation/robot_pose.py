# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Where the robot is, and where it was: the navigator's one source of robot poses.

``robot.source`` chooses the pose now: the simulated plant (robot/plant.py, moved by the
navigator's commands) or the newest odometry (its receipt time is what ``odom_timeout``
counts from: stop_rules.odometry_rule).  The recent poses go to a PoseHistory
(pose_history.py), so that a scan is placed at the pose it was taken from (the stamp rule):
the simulated robot's pose at every tick, the odometry poses at their stamps.

The odometry stamp rule: an odometry stamp more than STAMP_TOLERANCE after its receipt, or
more than ``odom_timeout`` before it, is not the ROS clock's; the history then restarts, so
that no scan is placed among poses of another clock (the pose itself is still used now: it
is the newest the node has).  With ``scan.time_source`` receive every time is the receipt.
"""

from __future__ import annotations

from typing import Optional

from ..config.enums import RobotSource
from ..config.numbers import number
from ..robot.plant import BodyTwist, Pose2D, SimulatedPlant, STOP
from ..world.world import InvalidWorldError
from .pose_history import PoseHistory, STAMP_TOLERANCE


class RobotPose:
    """The robot's pose now (simulated or odometry) and its recent history (the module)."""

    def __init__(self, source: RobotSource, start: Pose2D) -> None:
        """Start at ``start`` (simulated), or with no pose until the first odometry."""
        self.source = source
        self.plant = SimulatedPlant(start) if source is RobotSource.SIMULATED else None
        self.odometry: Optional[Pose2D] = None
        #: The receipt time (s) of the newest odometry, None before any.
        self.odometry_time: Optional[float] = None
        #: The time (s) the newest odometry pose was taken at: its stamp when the stamp rule
        #: accepts it (never after its receipt), else its receipt.
        self.odometry_stamp = 0.0
        self._history = PoseHistory()

    @property
    def pose(self) -> Optional[Pose2D]:
        """Return where the robot is: simulated, or the newest odometry (None before any)."""
        return self.plant.pose if self.plant is not None else self.odometry

    def set_odometry(self, pose: Pose2D, now: float, stamp: Optional[float],
                     odom_timeout: float) -> Optional[str]:
        """
        Take the newest odometry ``pose``, received at ``now``, stamped ``stamp``.

        ``stamp`` None is the receipt time.  Return why the pose is kept out of the history
        by the odometry stamp rule, else None.
        """
        self.odometry, self.odometry_time, self.odometry_stamp = pose, now, now
        if stamp is None:
            stamp = now
        if now - odom_timeout <= stamp <= now + STAMP_TOLERANCE:
            self._history.add(stamp, pose)
            self.odometry_stamp = min(stamp, now)
            return None
        self._history.clear()
        when = (f'{number(stamp - now)} s after' if stamp > now else
                f'{number(now - stamp)} s (more than odom_timeout = {odom_timeout:g} s) before')
        return (f'odom: stamped {when} its receipt: not the ROS clock, pose not kept for '
                'placing scans (scan.time_source receive uses the receipt time)')

    def age(self, now: float) -> float:
        """
        Return how old the pose is at ``now`` (s): 0 simulated, else now - odometry_stamp.

        The rollout's safety check and pass rule cover it (rollout.py rules 4 and 5).
        """
        return 0.0 if self.plant is not None else max(0.0, now - self.odometry_stamp)

    def pose_at(self, stamp: float, now: float) -> Pose2D:
        """
        Return the pose at time ``stamp`` (s), interpolated in the recent history.

        Raise StampError unless the history knows that time (the stamp rule of
        pose_history.py).  The simulated robot's history starts at the first clock reading.
        """
        if self.plant is not None and not len(self._history):
            self._history.add(now, self.plant.pose)
        return self._history.pose_at(stamp, now, self.pose)

    def record(self, now: float) -> None:
        """Keep the simulated robot's pose at ``now`` (each tick; odometry keeps its own)."""
        if self.plant is not None:
            self._history.add(now, self.plant.pose)

    def drive(self, twist: BodyTwist, period: float) -> None:
        """Move the simulated robot by ``twist`` for ``period`` s (odometry: nothing to do)."""
        if self.plant is not None:
            self.plant.apply(twist, period)

    def hold(self) -> None:
        """Stop the simulated robot: the next command starts from rest."""
        if self.plant is not None:
            self.plant.twist = STOP

    def teleport(self, pose: Pose2D) -> None:
        """Move the simulated robot to ``pose`` (initialpose); raise InvalidWorldError if not."""
        if self.plant is None:
            raise InvalidWorldError('initialpose: the robot is not simulated (robot.source '
                                    'odometry): its pose comes from odom')
        self.plant.teleport(pose)
