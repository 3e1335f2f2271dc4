# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The drives (robot/drive.py): one interface, the rule of each, one test per rule."""

import math

import pytest

from apf_planner.robot.drive import DifferentialDrive, HolonomicDrive, make_drive
from apf_planner.robot.plant import BodyTwist, Pose2D, predict, STOP
from scenarios import config_from, DEFAULTS


def config(**changes):
    """Return the default config with some parameters changed."""
    return config_from(DEFAULTS, **changes)


def test_make_drive_follows_the_kinematics():
    assert isinstance(make_drive(config()), HolonomicDrive)
    assert isinstance(make_drive(config(robot__kinematics='differential')), DifferentialDrive)


@pytest.mark.parametrize('yaw', [0.0, 1.0, -2.5])
def test_holonomic_lands_on_a_target_within_one_period(yaw):
    drive = HolonomicDrive(config())  # 1 m/s at 20 Hz: 0.05 m a period
    pose = Pose2D(1.0, 2.0, yaw)
    twist = drive.follow(pose, (1.03, 1.96), 0.05, STOP)
    end = predict(pose, twist, 0.05)
    assert (end.x, end.y) == pytest.approx((1.03, 1.96), abs=1e-12)
    assert twist.angular_z == 0.0


def test_holonomic_goes_at_max_speed_towards_a_far_target():
    drive = HolonomicDrive(config(max_speed=0.22))
    twist = drive.follow(Pose2D(0.0, 0.0, 0.0), (3.0, 4.0), 5.0, STOP)
    assert math.hypot(twist.linear_x, twist.linear_y) == pytest.approx(0.22)
    assert twist.linear_y / twist.linear_x == pytest.approx(4.0 / 3.0)


def test_holonomic_stops_on_its_target():
    assert HolonomicDrive(config()).follow(Pose2D(1.0, 1.0, 0.0), (1.0, 1.0), 0.0, STOP) == STOP


def test_differential_turns_in_place_beyond_the_rotate_angle():
    drive = DifferentialDrive(config(robot__kinematics='differential'))
    twist = drive.follow(Pose2D(0.0, 0.0, 0.0), (-1.0, 0.1), 1.0, BodyTwist(0.0, 0.0, 2.0))
    assert twist.linear_x == 0.0 and twist.linear_y == 0.0 and twist.angular_z > 0.0


def test_differential_accelerates_at_most_max_linear_acceleration():
    cfg = config(robot__kinematics='differential')
    drive = DifferentialDrive(cfg)
    twist = drive.follow(Pose2D(0.0, 0.0, 0.0), (1.0, 0.0), 1.0, STOP)
    assert twist.linear_x == pytest.approx(cfg.max_linear_acceleration * cfg.period)


def test_differential_brakes_at_once():
    drive = DifferentialDrive(config(robot__kinematics='differential'))
    fast = BodyTwist(1.0, 0.0, 0.0)
    twist = drive.follow(Pose2D(0.0, 0.0, 0.0), (0.01, 0.0), 0.01, fast)
    assert twist.linear_x == pytest.approx(0.01 * 20.0)  # the plan ends 1 cm ahead


def test_differential_never_drives_sideways():
    drive = DifferentialDrive(config(robot__kinematics='differential'))
    twist = drive.follow(Pose2D(0.0, 0.0, 0.3), (1.0, 1.0), 2.0, BodyTwist(0.5, 0.0, 0.0))
    assert twist.linear_y == 0.0
