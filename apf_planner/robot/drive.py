# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The drive: the plan to a body-frame cmd_vel (REP-103: linear.x forward, angular.z left).

Both drives have one interface, ``follow(pose, target, ahead, previous)``: drive from ``pose``
towards the plan's ``target`` point, ``ahead`` metres along the plan from the robot
(robot/head.py).

- ``HolonomicDrive``: straight to the target, v_q = (target - q) min(max_speed, |target - q| /
  dt) / |target - q| (arrives exactly when it is within one period), in the body frame,
  cmd_vel = R(-yaw) v_q (linear.x, linear.y), angular.z = 0: the paper's point robot.
- ``DifferentialDrive`` (linear.x + angular.z only; linear.y is always 0) tracks the target
  point of the holonomic plan: with the heading error
  e = wrap(atan2(target - q) - yaw) and the distance d to the target,

    w* = sign(e) min(max_angular_speed, sqrt(2 alpha |e|), |e| / dt)   (brakes to e = 0 with
                                                                         no overshoot)
    v* = 0                            if |e| > rotate_in_place_angle   (turn in place)
       = min(max_speed, a / dt) cos e  otherwise                        (drive and turn)

  where a is the length of the plan from the robot to the target.

  and the command moves from the previous one towards (v*, w*) by at most
  max_linear_acceleration dt and max_angular_acceleration dt; slowing down and stopping are
  immediate (the planner's stops and the safety check must not be delayed).
"""

from __future__ import annotations

import math
from typing import Protocol

from ..config.enums import Kinematics
from ..config.planner_config import PlannerConfig
from .plant import BodyTwist, Pose2D, STOP, wrap_angle


def _towards(previous: float, target: float, step: float) -> float:
    """Return ``target`` with an increase of |value| beyond ``previous`` limited to ``step``."""
    if target * previous < 0.0:
        previous = 0.0  # a reversal goes through zero at once (braking is immediate)
    if abs(target) <= abs(previous):
        return target
    return math.copysign(min(abs(target), abs(previous) + step), target)


class Drive(Protocol):
    """What the rollout asks of a drive: the command that follows the plan for one period."""

    def follow(self, pose: Pose2D, target, ahead: float, previous: BodyTwist) -> BodyTwist:
        """Return the body twist from ``pose`` towards ``target``, ``ahead`` m along the plan."""


class HolonomicDrive:
    """Straight to the target at max_speed, in the body frame (R(-yaw) v_q)."""

    def __init__(self, config: PlannerConfig) -> None:
        """Take the speed limit and the control rate from ``config``."""
        self._max_v = config.max_speed
        self._rate = config.control_rate

    def follow(self, pose: Pose2D, target, ahead: float, previous: BodyTwist) -> BodyTwist:
        """Return the body twist that moves towards ``target`` (the module's rule)."""
        dx, dy = target[0] - pose.x, target[1] - pose.y
        distance = math.hypot(dx, dy)
        if distance == 0.0:
            return STOP
        speed = min(self._max_v, distance * self._rate)
        vx, vy = dx / distance * speed, dy / distance * speed
        cos_yaw, sin_yaw = math.cos(pose.yaw), math.sin(pose.yaw)
        return BodyTwist(cos_yaw * vx + sin_yaw * vy, -sin_yaw * vx + cos_yaw * vy, 0.0)


class DifferentialDrive:
    """Track a target point with a unicycle (the module's rule)."""

    def __init__(self, config: PlannerConfig) -> None:
        """Take the speed, acceleration and rotate-in-place limits from ``config``."""
        self._max_v = config.max_speed
        self._max_w = config.max_angular_speed
        self._dv = config.max_linear_acceleration * config.period
        self._dw = config.max_angular_acceleration * config.period
        self._brake = 2.0 * config.max_angular_acceleration
        self._rate = config.control_rate
        self._rotate_angle = config.rotate_in_place_angle

    def follow(self, pose: Pose2D, target, ahead: float, previous: BodyTwist) -> BodyTwist:
        """
        Return (linear.x, 0, angular.z) that drives from ``pose`` towards ``target``.

        ``ahead`` (m) is the length of the plan from the robot to the target: the
        speed is min(max_speed, ahead / dt), so the robot slows down only where the plan ends.
        """
        dx, dy = target[0] - pose.x, target[1] - pose.y
        distance = math.hypot(dx, dy)
        if distance == 0.0:
            return STOP
        speed = min(self._max_v, ahead * self._rate)
        error = wrap_angle(math.atan2(dy, dx) - pose.yaw)
        magnitude = min(self._max_w, math.sqrt(self._brake * abs(error)),
                        abs(error) * self._rate)
        w = _towards(previous.angular_z, math.copysign(magnitude, error), self._dw)
        v = 0.0 if abs(error) > self._rotate_angle else speed * math.cos(error)
        v = _towards(previous.linear_x, v, self._dv)
        return BodyTwist(v, 0.0, w)


def make_drive(config: PlannerConfig) -> Drive:
    """Return the drive of ``config.robot_kinematics``."""
    if config.robot_kinematics == Kinematics.DIFFERENTIAL:
        return DifferentialDrive(config)
    return HolonomicDrive(config)
