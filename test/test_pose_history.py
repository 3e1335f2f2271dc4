# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The pose history (pose_history.py): interpolation, the stamp rule, times that go back."""

import math

from hypothesis import given, settings, strategies as st
import pytest

from apf_planner.navigation.pose_history import (PoseHistory, STAMP_TOLERANCE,
                                                 StampError)
from apf_planner.robot.plant import Pose2D

NOW = Pose2D(9.0, 9.0, 0.0)  # the robot's pose now (after the newest kept pose)


def history(times, size=500) -> PoseHistory:
    """Return a history with the pose (t, 0, 0) at every time t."""
    result = PoseHistory(size)
    for t in times:
        result.add(t, Pose2D(t, 0.0, 0.0))
    return result


def test_a_pose_between_two_kept_ones_is_interpolated_along_the_shorter_arc():
    poses = PoseHistory()
    poses.add(1.0, Pose2D(0.0, 0.0, 3.0))
    poses.add(2.0, Pose2D(2.0, 4.0, -3.0))
    pose = poses.pose_at(1.5, 2.0, NOW)
    assert (pose.x, pose.y) == pytest.approx((1.0, 2.0))
    assert pose.yaw == pytest.approx(3.0 + 0.5 * (2 * math.pi - 6.0))


def test_after_the_newest_pose_the_pose_now_before_the_oldest_within_tolerance_the_oldest():
    poses = history([1.0, 2.0])
    assert poses.pose_at(2.5, 3.0, NOW) is NOW
    assert poses.pose_at(1.0 - STAMP_TOLERANCE, 3.0, NOW).x == 1.0


def test_the_stamp_rule_refuses_a_time_in_the_future_or_before_the_history():
    poses = history([10.0, 11.0])
    with pytest.raises(StampError, match=r'^stamped 0.100 s after now \(the future\)$'):
        poses.pose_at(11.1 + STAMP_TOLERANCE, 11.0 + STAMP_TOLERANCE, NOW)
    with pytest.raises(StampError, match=r'^stamped 30.000 s before now, before the pose '
                                         r'history \(its oldest pose: 1.000 s before now\)$'):
        poses.pose_at(-19.0, 11.0, NOW)
    with pytest.raises(StampError, match='no pose is kept yet'):
        PoseHistory().pose_at(0.0, 0.0, NOW)


def test_the_history_keeps_only_its_size():
    poses = history([0.0, 1.0, 2.0, 3.0], size=2)
    assert len(poses) == 2
    with pytest.raises(StampError):
        poses.pose_at(1.0, 3.0, NOW)
    assert poses.pose_at(2.5, 3.0, NOW).x == pytest.approx(2.5)


def test_a_reordered_pose_is_dropped_and_a_clock_jump_back_restarts_the_history():
    poses = history([1.0, 2.0])
    poses.add(2.0 - 0.5 * STAMP_TOLERANCE, Pose2D(-5.0, 0.0, 0.0))
    assert len(poses) == 2 and poses.pose_at(1.5, 2.0, NOW).x == pytest.approx(1.5)
    poses.add(0.5, Pose2D(0.5, 0.0, 0.0))  # the clock jumped back
    assert len(poses) == 1
    with pytest.raises(StampError):
        poses.pose_at(0.3, 0.6, NOW)


@settings(deadline=None, max_examples=200)
@given(steps=st.lists(st.floats(0.0, 1.0), min_size=1, max_size=30),
       start=st.floats(-1e3, 1e3), query=st.floats(-50.0, 50.0), late=st.floats(0.0, 2.0),
       size=st.integers(1, 10))
def test_a_pose_is_given_exactly_for_the_times_the_history_knows(steps, start, query, late,
                                                                 size):
    times = [start + sum(steps[:i + 1]) for i in range(len(steps))]
    poses = history(times, size)
    kept = times[-size:]
    now = kept[-1] + late
    stamp = kept[0] + query
    known = kept[0] - STAMP_TOLERANCE <= stamp <= now + STAMP_TOLERANCE
    try:
        pose = poses.pose_at(stamp, now, NOW)
    except StampError:
        assert not known
        return
    assert known
    if stamp >= kept[-1]:
        assert pose is NOW
    else:  # every kept pose is (t, 0): the interpolated one lies at the clamped stamp
        assert pose.x == pytest.approx(max(stamp, kept[0]), abs=1e-9)
