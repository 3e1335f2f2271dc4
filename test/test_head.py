# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The plan's head (robot/head.py): the head, passing and anchor rules, one test each."""

import math

import numpy as np
import pytest

from apf_planner.config.enums import State
from apf_planner.planner.hybrid import HybridPlanner
from apf_planner.robot.head import MAX_STEPS_PER_TICK, PlanHead, point_along
from apf_planner.world.world import World
from scenarios import config_from, DEFAULTS

EMPTY = World.from_lists([0.0, 0.0], 20.0, [], [], [])


def head_towards(goal=(10.0, 0.0), **changes) -> PlanHead:
    """Return a head of the improved APF in an empty world."""
    config = config_from(DEFAULTS, method='improved', start=[0.0, 0.0], goal=list(goal),
                         **changes)
    return PlanHead(HybridPlanner(config, EMPTY, goal))


def test_whole_steps_fill_the_lookahead_and_no_more():
    head = head_towards()
    head.extend((0.0, 0.0), 0.2, whole_steps=True)
    assert len(head.points) == 4
    assert head.points[-1] == pytest.approx((0.2, 0.0))
    head.extend((0.0, 0.0), 0.2, whole_steps=True)
    assert len(head.points) == 4  # nothing fits: the plan is already a lookahead long


def test_one_step_when_no_point_is_left_even_if_it_does_not_fit():
    head = head_towards()
    head.extend((0.0, 0.0), 0.011, whole_steps=True)  # a TurtleBot at 20 Hz
    assert len(head.points) == 1 and head.points[0] == pytest.approx((0.05, 0.0))


def test_the_planner_steps_from_the_head_not_from_the_robot():
    head = head_towards()
    head.extend((0.0, 0.0), 0.05, whole_steps=True)
    head.extend((0.0, 0.3), 0.5)  # the robot elsewhere: the plan goes on from its head
    assert head.points[-1][1] == pytest.approx(0.0, abs=1e-9)
    assert head.points[-1][0] > 0.05


def test_a_tick_takes_at_most_max_steps_per_tick():
    head = head_towards()
    head.extend((0.0, 0.0), 100.0)
    assert len(head.points) == MAX_STEPS_PER_TICK


def test_the_plan_reaching_the_goal_is_not_reported_as_the_robot_reaching_it():
    head = head_towards(goal=(0.12, 0.0))
    event = head.extend((0.0, 0.0), 1.0)
    assert head.status is State.REACHED
    assert event is None or 'reached' not in event
    assert head.points[-1] == pytest.approx((0.1, 0.0))  # the plan ends at its last step
    other = head_towards(goal=(0.12, 0.0))
    other.extend((0.0, 0.0), 1.0, end_at_goal=True)
    assert other.points[-1] == pytest.approx((0.12, 0.0))


@pytest.mark.parametrize('robot, left', [((0.0, 0.0), 3), ((0.05, 0.0), 2), ((0.07, 0.01), 2),
                                         ((0.15, 0.0), 0), ((0.151, 0.0), 1)])
def test_points_are_passed_within_catch_or_beyond_them(robot, left):
    """The last point has no next to be beyond: it is passed within catch only."""
    head = head_towards()
    head.extend((0.0, 0.0), 0.15, whole_steps=True)
    head.pass_points(robot, 1e-6)
    assert len(head.points) == left


def test_a_zigzag_is_passed_where_the_robot_is():
    head = head_towards()
    head.points.extend([(0.05, 0.0), (0.0, 0.0), (0.05, 0.0), (0.0, 0.0)])
    assert head.pass_points((0.05, 0.0), 1e-6) == 3  # up to the last point it is on


def test_anchor_forgets_the_plan():
    head = head_towards()
    head.extend((0.0, 0.0), 0.2, whole_steps=True)
    head.anchor((1.0, 1.0))
    assert not head.points and head.head == (1.0, 1.0)
    head.extend((1.0, 1.0), 0.05, whole_steps=True)
    assert math.dist(head.points[0], (1.0, 1.0)) == pytest.approx(0.05)


@pytest.mark.parametrize('distance, point, along', [
    (0.0, (0.0, 0.0), 0.0), (0.5, (0.5, 0.0), 0.5), (1.0, (1.0, 0.0), 1.0),
    (1.5, (1.0, 0.5), 1.5), (1.0 + 1e-12, (1.0, 0.0), 1.0 + 1e-12), (5.0, (1.0, 1.0), 2.0)])
def test_point_along_a_polyline(distance, point, along):
    target, travelled = point_along((0.0, 0.0), [(1.0, 0.0), (1.0, 1.0)], distance)
    np.testing.assert_allclose(target, point, atol=1e-12)
    assert travelled == pytest.approx(along)
