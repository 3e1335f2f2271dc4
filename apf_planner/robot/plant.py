# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The plant: the robot's pose and how a body-frame velocity command moves it (REP-103).

A pose is (x, y, yaw) in the planning frame (m, m, rad); a command is a body-frame twist
(linear.x forward, linear.y left, angular.z counter-clockwise), as on cmd_vel.

- holonomic: the robot translates by R(yaw) (linear.x, linear.y) dt and turns by angular.z dt
  (the paper's point robot; its yaw stays at start_yaw because the drive never turns it);
- differential (a unicycle): linear.y is always 0 and the robot moves along the exact arc of
  constant (v, w) over dt:  x' = x + v/w (sin(yaw + w dt) - sin yaw),
  y' = y - v/w (cos(yaw + w dt) - cos yaw), yaw' = yaw + w dt  (straight line for w = 0).

``SimulatedPlant`` integrates its own pose (the node's simulated robot and plan_path);
``predict`` is the same motion model for the per-step safety check of any plant, ``sweep``
the positions along it (vectorised), for the check of the whole swept motion.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

#: |w| below which an arc is integrated as a straight line (rad/s).
STRAIGHT_W = 1e-9


@dataclass(frozen=True)
class Pose2D:
    """A planar pose in the planning frame: x, y (m) and yaw (rad, counter-clockwise)."""

    x: float
    y: float
    yaw: float = 0.0

    @property
    def position(self) -> tuple:
        """Return (x, y)."""
        return (self.x, self.y)


@dataclass(frozen=True)
class BodyTwist:
    """A body-frame velocity command: cmd_vel linear.x, linear.y (m/s), angular.z (rad/s)."""

    linear_x: float = 0.0
    linear_y: float = 0.0
    angular_z: float = 0.0

    @property
    def is_zero(self) -> bool:
        """Return True for the stop command."""
        return self.linear_x == 0.0 and self.linear_y == 0.0 and self.angular_z == 0.0


STOP = BodyTwist()


def wrap_angle(angle: float) -> float:
    """Return ``angle`` wrapped into [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def predict(pose: Pose2D, twist: BodyTwist, dt: float) -> Pose2D:
    """Return the pose after ``dt`` s at the constant body twist (the module's equations)."""
    v, w = twist.linear_x, twist.angular_z
    cos_yaw, sin_yaw = math.cos(pose.yaw), math.sin(pose.yaw)
    if twist.linear_y != 0.0 or abs(w) < STRAIGHT_W:
        # Holonomic translation in the frame of the pose (exact when w = 0).
        vy = twist.linear_y
        return Pose2D(pose.x + (v * cos_yaw - vy * sin_yaw) * dt,
                      pose.y + (v * sin_yaw + vy * cos_yaw) * dt, wrap_angle(pose.yaw + w * dt))
    yaw = pose.yaw + w * dt
    radius = v / w
    return Pose2D(pose.x + radius * (math.sin(yaw) - sin_yaw),
                  pose.y - radius * (math.cos(yaw) - cos_yaw), wrap_angle(yaw))


def sweep(pose: Pose2D, twist: BodyTwist, duration: float, count: int) -> np.ndarray:
    """
    Return the (count, 2) positions at times duration i / (count - 1), i = 0 .. count - 1.

    The motion of ``predict`` (the same equations, the same straight-line case), vectorised:
    the points are evenly spaced along the segment or the arc (the speed is constant).
    """
    times = np.linspace(0.0, duration, max(int(count), 2))
    v, w = twist.linear_x, twist.angular_z
    cos_yaw, sin_yaw = math.cos(pose.yaw), math.sin(pose.yaw)
    if twist.linear_y != 0.0 or abs(w) < STRAIGHT_W:
        vy = twist.linear_y
        return np.stack([pose.x + (v * cos_yaw - vy * sin_yaw) * times,
                         pose.y + (v * sin_yaw + vy * cos_yaw) * times], axis=1)
    yaw = pose.yaw + w * times
    radius = v / w
    return np.stack([pose.x + radius * (np.sin(yaw) - sin_yaw),
                     pose.y - radius * (np.cos(yaw) - cos_yaw)], axis=1)


class SimulatedPlant:
    """A simulated robot that integrates its own pose from the commands (no noise, no slip)."""

    def __init__(self, pose: Pose2D) -> None:
        """Place the robot at ``pose``, at rest."""
        self.pose = pose
        self.twist = STOP

    def teleport(self, pose: Pose2D) -> None:
        """Move the robot to ``pose`` at once and stop it."""
        self.pose = pose
        self.twist = STOP

    def apply(self, twist: BodyTwist, dt: float) -> Pose2D:
        """Drive at ``twist`` for ``dt`` s; return the new pose."""
        self.twist = twist
        self.pose = predict(self.pose, twist, dt)
        return self.pose


def start_pose(config) -> Pose2D:
    """Return the simulated robot's start pose from a config's ``start`` and ``start_yaw``."""
    return Pose2D(float(config.start[0]), float(config.start[1]), float(config.start_yaw))
