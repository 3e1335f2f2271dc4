# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The predictive safety check: the contact, contingency, evasion, arrival, comfort and
uncertainty rules, and the rollout.
"""

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from apf_planner.config.planner_config import PlannerConfig
from apf_planner.robot import moving_safety as ms
from apf_planner.robot.plant import Pose2D
from apf_planner.robot.rollout import Rollout
from apf_planner.world.moving import MovingObstacles

PERIOD, ROBOT_RADIUS = 0.25, 0.3
coordinate = st.floats(-3.0, 3.0)
speed = st.floats(-1.5, 1.5)
SAMPLES = 2001  # brute force: the predicted motion sampled every millisecond or so


def _sampled_contact(position, velocity, obstacles, stop_after, growth=0.0):
    """Return True when the sampled predicted motion touches an obstacle (brute force)."""
    t = np.linspace(0.0, ms.SAFETY_HORIZON, SAMPLES)
    moved = np.minimum(t, PERIOD) if stop_after else t
    robot = np.asarray(position) + moved[:, None] * np.asarray(velocity)
    centers = obstacles.centers[None] + t[:, None, None] * obstacles.velocities[None]
    gaps = (np.hypot(*(robot[:, None, :] - centers).transpose(2, 0, 1))
            - obstacles.radii - ROBOT_RADIUS - ms.PREDICTION_MARGIN - growth * t[:, None])
    return bool(np.any(gaps < -1e-9))


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(coordinate, coordinate, speed, speed), min_size=1, max_size=5),
       st.tuples(speed, speed))
def test_an_accepted_step_is_clear_of_the_sampled_predicted_motion(obstacles, velocity):
    """Accepted: the robot can stop, or keep its velocity, without a sampled contact."""
    obstacles = np.array(obstacles)
    moving = MovingObstacles(obstacles[:, :2], obstacles[:, 2:], np.full(len(obstacles), 0.3))
    start = np.zeros(2)
    here = np.hypot(*(moving.centers - start).T) - 0.6 - ms.PREDICTION_MARGIN
    accepted = np.isinf(ms.contact_times(start, velocity, PERIOD, moving, ROBOT_RADIUS)[0])
    if accepted and np.all(here > 0.0):
        assert not (_sampled_contact(start, velocity, moving, True)
                    and _sampled_contact(start, velocity, moving, False))


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(coordinate, coordinate, speed, speed), min_size=1, max_size=5),
       st.tuples(speed, speed), st.floats(0.0, 1.0))
def test_an_accepted_step_is_clear_of_the_sampled_motion_with_a_growing_margin(
        obstacles, velocity, growth):
    """The contingency rule with the uncertainty rule's margin PREDICTION_MARGIN + growth t."""
    obstacles = np.array(obstacles)
    moving = MovingObstacles(obstacles[:, :2], obstacles[:, 2:], np.full(len(obstacles), 0.3))
    start = np.zeros(2)
    here = np.hypot(*(moving.centers - start).T) - 0.6 - ms.PREDICTION_MARGIN
    accepted = np.isinf(ms.contact_times(start, velocity, PERIOD, moving, ROBOT_RADIUS,
                                         growth=growth)[0])
    if accepted and np.all(here > 0.0):
        assert not (_sampled_contact(start, velocity, moving, True, growth)
                    and _sampled_contact(start, velocity, moving, False, growth))


@settings(max_examples=300, deadline=None)
@given(st.tuples(coordinate, coordinate), st.tuples(speed, speed), st.floats(0.05, 1.0))
def test_the_first_contact_is_the_first_sampled_contact(p, u, radius):
    p, u = np.array(p), np.array(u)
    t = np.linspace(0.0, 2.0, 20001)
    gaps = np.hypot(*(p + t[:, None] * u).T) - radius
    first = ms.first_contact(p, u, radius, 2.0)
    if gaps[0] <= 0.0:
        return  # the in-contact case: its own test
    assert not np.any(gaps[t < first] < -1e-9)  # no sampled contact before it
    if np.isfinite(first):
        assert np.hypot(*(p + first * u)) == pytest.approx(radius, abs=1e-9)  # a contact
    else:
        assert not np.any(gaps < -1e-9)


@settings(max_examples=300, deadline=None)
@given(st.tuples(coordinate, coordinate), st.tuples(speed, speed), st.floats(0.05, 1.0),
       st.floats(0.0, 1.0))
def test_the_first_contact_with_a_growing_radius_is_the_first_sampled_contact(p, u, radius,
                                                                              growth):
    """The uncertainty rule's contact: |p + t u| <= radius + growth t, against sampling."""
    p, u = np.array(p), np.array(u)
    t = np.linspace(0.0, 2.0, 20001)
    gaps = np.hypot(*(p + t[:, None] * u).T) - radius - growth * t
    first = ms.first_contact(p, u, radius, 2.0, growth)
    if gaps[0] <= 0.0:
        return  # the in-contact case: its own test
    assert not np.any(gaps[t < first] < -1e-9)  # no sampled contact before it
    if np.isfinite(first):
        assert np.hypot(*(p + first * u)) == pytest.approx(radius + growth * first, abs=1e-9)
    else:
        assert not np.any(gaps < -1e-9)


def test_a_growing_radius_in_contact_is_a_contact_unless_the_pair_parts_faster():
    """In contact with a growing radius: none only while the gap grows (p.u > growth |p|)."""
    p = np.array([0.5, 0.0])
    assert np.isinf(ms.first_contact(p, np.array([1.0, 0.0]), 0.6, 2.0, 0.5))
    assert ms.first_contact(p, np.array([0.2, 0.0]), 0.6, 2.0, 0.5) == 0.0


def test_the_comfort_margin_grows_with_the_contact_s_time():
    """
    The uncertainty rule: the same 0.15 m pass is comfortable soon, not seconds ahead.

    A human walking past the standing robot, 0.75 m beside it: 0.15 m of gap when it
    passes, 0.4 s (near) or 2.5 s (far) from now; the comfort margin is 0.14 m, 0.35 m then.
    """
    command = np.zeros(2)
    near = MovingObstacles([(0.4, 0.75)], [(-1.0, 0.0)], [0.3])
    far = MovingObstacles([(2.5, 0.75)], [(-1.0, 0.0)], [0.3])
    for moving in (near, far):
        assert np.isinf(ms.contact_times((0.0, 0.0), command, PERIOD, moving,
                                         ROBOT_RADIUS, ms.COMFORT_HORIZON)[0])
    assert _comfortable((0.0, 0.0), command, near)[0]
    assert not _comfortable((0.0, 0.0), command, far)[0]


def test_a_step_that_ends_clear_but_cannot_stop_or_keep_clear_is_refused():
    """The contingency rule: the static end-point check alone would accept this step."""
    moving = MovingObstacles([(2.0, 0.0)], [(-1.0, 0.0)], [0.3])  # coming straight at us
    end_gap = 2.0 - 0.25 - 0.25 - 0.6
    assert end_gap > 0.0
    assert np.isfinite(ms.contact_times((0.0, 0.0), (1.0, 0.0), PERIOD, moving,
                                        ROBOT_RADIUS)[0])


def test_a_step_is_safe_when_the_robot_can_still_stop_before_contact():
    """The contingency rule: keeping the velocity would touch the crossing obstacle."""
    crossing = MovingObstacles([(1.0, 1.8)], [(0.0, -1.0)], [0.3])
    keep = ms.first_contact(np.array([-1.0, -1.8]), np.array([1.0, 1.0]),
                            0.6 + ms.PREDICTION_MARGIN, ms.SAFETY_HORIZON)
    assert np.isfinite(keep)
    times = ms.contact_times((0.0, 0.0), [(1.0, 0.0), (0.0, 0.0)], PERIOD, crossing,
                             ROBOT_RADIUS)
    assert np.isinf(times[1])  # stopping keeps clear of it
    assert np.isinf(times[0])  # the step is safe: the robot can still stop after it


def test_a_robot_in_contact_may_move_apart_but_not_closer():
    """The contact rule in contact: moving apart is no contact, approaching is one at once."""
    p = np.array([0.5, 0.0])
    assert np.isinf(ms.first_contact(p, np.array([1.0, 0.0]), 0.6, 2.0))
    assert ms.first_contact(p, np.array([-1.0, 0.0]), 0.6, 2.0) == 0.0


def test_a_robot_that_is_about_to_be_run_into_gets_out_of_the_way():
    """The evasion rule: standing still is hit, so the robot moves, safely."""
    moving = MovingObstacles([(-2.0, 0.0)], [(1.0, 0.0)], [0.3])
    still = np.zeros(2)
    assert np.isfinite(ms.contact_times(still, still, PERIOD, moving, ROBOT_RADIUS)[0])
    velocity, safe = ms.evade(still, still, PERIOD, moving, ROBOT_RADIUS, 1.0,
                              lambda v: True)
    assert safe and np.any(velocity != 0.0)
    assert np.isinf(ms.contact_times(still, velocity, PERIOD, moving, ROBOT_RADIUS)[0])


def _comfortable(position, velocities, moving):
    return np.isinf(ms.contact_times(position, velocities, PERIOD, moving, ROBOT_RADIUS,
                                     ms.COMFORT_HORIZON, ms.PREDICTION_MARGIN,
                                     ms.COMFORT_GROWTH))


def test_the_evasion_takes_the_comfortable_velocity_closest_to_the_command():
    moving = MovingObstacles([(0.9, 0.0)], [(0.0, 0.2)], [0.3])  # a slow obstacle ahead
    command = np.array([1.0, 0.0])
    assert np.isfinite(ms.contact_times((0.0, 0.0), command, PERIOD, moving,
                                        ROBOT_RADIUS)[0])
    velocity, safe = ms.evade((0.0, 0.0), command, PERIOD, moving, ROBOT_RADIUS, 1.0,
                              lambda v: True)
    options = ms.candidates(command, 1.0)
    best = np.min(np.hypot(*(options[_comfortable((0.0, 0.0), options, moving)]
                             - command).T))
    assert safe and np.hypot(*(velocity - command)) == pytest.approx(best)


def test_the_evasion_takes_the_safe_velocity_closest_to_the_command_without_comfort():
    """Where no candidate is comfortable (comfort = safety here), the closest safe one."""
    moving = MovingObstacles([(0.9, 0.0)], [(0.0, 0.0)], [0.3])
    command = np.array([1.0, 0.0])
    velocity, safe = ms.evade((0.0, 0.0), command, PERIOD, moving, ROBOT_RADIUS, 1.0,
                              lambda v: True, comfort_horizon=ms.SAFETY_HORIZON,
                              comfort_growth=0.0)
    options = ms.candidates(command, 1.0)
    times = ms.contact_times((0.0, 0.0), options, PERIOD, moving, ROBOT_RADIUS)
    best = np.min(np.hypot(*(options[np.isinf(times)] - command).T))
    assert safe and np.hypot(*(velocity - command)) == pytest.approx(best)


def test_a_safe_command_that_is_not_comfortable_is_replaced_by_a_comfortable_one():
    """The comfort rule: a pass at the safety margin gives way to a wider one."""
    # a human walking head-on on a line 0.75 m beside the robot's: a gap of 0.15 m when
    # they pass, safe (0.1 m margin), not comfortable (0.3 m)
    moving = MovingObstacles([(3.0, 0.75)], [(-1.0, 0.0)], [0.3])
    command = np.array([1.0, 0.0])
    assert np.isinf(ms.contact_times((0.0, 0.0), command, PERIOD, moving, ROBOT_RADIUS)[0])
    assert not _comfortable((0.0, 0.0), command, moving)[0]
    velocity, safe = ms.evade((0.0, 0.0), command, PERIOD, moving, ROBOT_RADIUS, 1.0,
                              lambda v: True)
    assert safe and np.any(velocity != command)
    assert _comfortable((0.0, 0.0), velocity, moving)[0]


def test_the_evasion_takes_the_comfortable_velocity_that_arrives_soonest():
    """
    The arrival rule: of the comfortable candidates, the one with the smallest A(v).

    A human crossing from the left 1 m ahead: the closest comfortable velocity to the
    command slows down on the line, the arrival rule goes on diagonally, sooner at the goal.
    """
    moving = MovingObstacles([(-1.5, 1.0)], [(1.0, 0.0)], [0.3])
    command, goal = np.array([0.0, 1.0]), np.array([0.0, 8.0])
    velocity, safe = ms.evade((0.0, 0.0), command, PERIOD, moving, ROBOT_RADIUS, 1.0,
                              lambda v: True, goal=goal)
    closest, _ = ms.evade((0.0, 0.0), command, PERIOD, moving, ROBOT_RADIUS, 1.0,
                          lambda v: True)
    options = ms.candidates(command, 1.0)
    options = options[_comfortable((0.0, 0.0), options, moving)]
    lead = ms.COMFORT_HORIZON  # the goal is farther than the horizon's run

    def arrival(v):
        return lead + np.hypot(*(goal - lead * np.asarray(v)).T)

    assert safe and _comfortable((0.0, 0.0), velocity, moving)[0]
    assert arrival(velocity) == pytest.approx(arrival(options).min(), abs=2e-3)
    assert arrival(velocity) < arrival(closest) - 0.1


def test_the_arrival_rule_does_not_overshoot_the_goal():
    """
    Near the goal the lead is the straight run's time: full speed at a goal 0.42 m away.

    With the whole horizon as the lead, the velocity that ends 3 s on the goal (a seventh of
    the speed) would arrive soonest.
    """
    moving = MovingObstacles([(-1.5, 1.0)], [(1.0, 0.0)], [0.3])
    command, goal = np.array([0.0, 1.0]), np.array([0.3, 0.3])
    assert not _comfortable((0.0, 0.0), command, moving)[0]
    velocity, _ = ms.evade((0.0, 0.0), command, PERIOD, moving, ROBOT_RADIUS, 1.0,
                           lambda v: True, goal=goal)
    assert np.hypot(*velocity) == pytest.approx(1.0)
    assert np.dot(velocity, goal) > 0.99 * np.hypot(*goal)


def test_the_evasion_respects_the_static_check():
    moving = MovingObstacles([(-2.0, 0.0)], [(1.0, 0.0)], [0.3])
    velocity, _ = ms.evade((0.0, 0.0), (0.0, 0.0), PERIOD, moving, ROBOT_RADIUS, 1.0,
                           lambda v: v[1] < 0.0)  # a wall above the robot
    assert velocity[1] < 0.0


def _rollout():
    config = PlannerConfig.from_parameters({
        'control_rate': 4.0, 'max_speed': 1.0, 'robot_radius': 0.3, 'workspace.radius': 12.0,
        'start': [0.0, 0.0], 'goal': [5.0, 0.0], 'obstacles.x': [], 'obstacles.y': [],
        'obstacles.radius': []})
    return Rollout(config, config.world(), (5.0, 0.0), Pose2D(0.0, 0.0))


def test_the_rollout_refuses_a_step_into_an_obstacle_s_way_and_re_anchors():
    rollout = _rollout()
    moving = MovingObstacles([(2.0, 0.0)], [(-1.0, 0.0)], [0.3])
    rollout.set_moving(moving)
    tick = rollout.step(Pose2D(0.0, 0.0))
    velocity = (tick.twist.linear_x, tick.twist.linear_y)
    assert velocity != (1.0, 0.0)
    assert np.isinf(ms.contact_times((0.0, 0.0), velocity, PERIOD, moving, ROBOT_RADIUS)[0])
    assert rollout.head.head is None or not rollout.head.points  # the anchor rule


@pytest.mark.parametrize('moving', [None, MovingObstacles.none()])
def test_without_moving_obstacles_the_rollout_is_unchanged(moving):
    plain, fed = _rollout(), _rollout()
    pose_a = pose_b = Pose2D(0.0, 0.0)
    for _ in range(30):
        fed.set_moving(moving)
        a, b = plain.step(pose_a), fed.step(pose_b)
        assert a == b
        pose_a = pose_b = Pose2D(pose_a.x + a.twist.linear_x * 0.25,
                                 pose_a.y + a.twist.linear_y * 0.25)


def test_a_resting_obstacle_is_passed_at_the_safety_margin():
    """The comfort rule's growing margin is for the obstacles that move, not one at rest."""
    # at rest (an ORCA residual) beside the robot's way: a 0.11 m pass in 0.2 s, where the
    # growing margin is 0.12 m
    resting = MovingObstacles([(0.2, 0.71)], [(0.0, 1e-7)], [0.3])
    command = np.array([1.0, 0.0])
    assert np.isinf(ms.contact_times((0.0, 0.0), command, PERIOD, resting, ROBOT_RADIUS)[0])
    assert not _comfortable((0.0, 0.0), command, resting)[0]  # with the wider margin
    velocity, safe = ms.evade((0.0, 0.0), command, PERIOD, resting, ROBOT_RADIUS, 1.0,
                              lambda v: True)
    assert safe and np.array_equal(velocity, command)
