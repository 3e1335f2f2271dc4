# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The dynamic repulsion: its gradient, the closest-approach rule and the lead rule."""

from hypothesis import assume, given, settings, strategies as st
import numpy as np
import pytest

from apf_planner.config.planner_config import PlannerConfig
from apf_planner.fields import dynamic_repulsive as dr
from apf_planner.robot.plant import Pose2D
from apf_planner.robot.rollout import Rollout
from apf_planner.world.moving import MovingObstacles
from finite_differences import central_gradient

GOAL = np.array([0.0, 6.0])
ETA, D0, N = 1.0, 1.0, 2.0
coordinate = st.floats(-4.0, 4.0)
speed = st.floats(-1.5, 1.5)


def _field(centers, velocities, radii, v, horizon=dr.APPROACH_HORIZON):
    def potential(q):
        return dr.dynamic_potential(q, GOAL, v, centers, velocities, radii, ETA, D0, N,
                                    horizon)

    def gradient(q):
        return dr.dynamic_gradient(q, GOAL, v, centers, velocities, radii, ETA, D0, N,
                                   horizon)
    return potential, gradient


@settings(max_examples=200, deadline=None)
@given(st.tuples(coordinate, coordinate), st.lists(st.tuples(coordinate, coordinate, speed,
                                                             speed), min_size=1, max_size=4),
       st.tuples(speed, speed), st.floats(0.5, 3.0))
def test_the_gradient_matches_central_differences(q, obstacles, v, horizon):
    obstacles = np.array(obstacles)
    centers, velocities = obstacles[:, :2], obstacles[:, 2:]
    centers, velocities, radii = dr.lead_rows(centers, velocities, np.full(len(centers), 0.3))
    rho = np.hypot(*dr.closest_approach(q, v, centers, velocities, horizon).T) - radii
    assume(np.all(rho > 0.05))  # off contact at closest approach, where U is smooth
    potential, gradient = _field(centers, velocities, radii, v, horizon)
    analytic = gradient(np.array(q))
    # central differences err by about h^2 |d3U| / 6 and the rounding of U / h: both scale
    # with the field's size, so the tolerance is relative to |grad U| for every component
    np.testing.assert_allclose(analytic, central_gradient(potential, q, 1e-7), rtol=0,
                               atol=1e-5 + 1e-4 * float(np.linalg.norm(analytic)))


@pytest.mark.parametrize('offset, expected_t', [((2.0, -2.0), 2.0), ((-2.0, 2.0), 0.0),
                                                ((10.0, -10.0), 3.0)])
def test_the_closest_approach_is_at_the_clipped_time(offset, expected_t):
    """The closest-approach rule: t* = clip(-p.u / |u|^2, 0, T), delta = p + t* u."""
    u = np.array([-1.0, 1.2])  # v - v_o with v = (0, 1), v_o = (1, -0.2)
    q = np.array([0.0, 0.0])
    center = q - np.array(offset)
    delta = dr.closest_approach(q, (0.0, 1.0), [center], [(1.0, -0.2)], horizon=3.0)[0]
    t = -np.dot(offset, u) / np.dot(u, u)
    np.testing.assert_allclose(delta, np.array(offset) + np.clip(t, 0.0, 3.0) * u)
    assert np.clip(t, 0.0, 3.0) == pytest.approx(expected_t, abs=0.2)


def test_an_obstacle_that_will_pass_far_repels_less_than_one_on_a_collision_course():
    """The closest-approach rule: the same offset now, different relative velocities."""
    center, radius = np.array([[0.0, 1.5]]), np.array([0.6])
    _, gradient = _field(center, np.array([[0.0, -1.0]]), radius, (0.0, 1.0))
    _, passing = _field(center, np.array([[3.0, -1.0]]), radius, (0.0, 1.0))
    q = np.array([0.05, 0.0])
    assert np.linalg.norm(gradient(q)) > 10.0 * np.linalg.norm(passing(q))


def test_the_lead_rule_pushes_the_robot_behind_a_crossing_obstacle():
    """Head-on in the relative frame: the rows ahead of the obstacle decide the side."""
    q, v = np.array([0.0, -4.0]), (0.0, 1.0)  # the robot goes up through (0, 0) at t = 4
    center, velocity = np.array([[-4.0, 0.0]]), np.array([[1.0, 0.0]])  # crosses at t = 4
    rows = dr.lead_rows(center, velocity, [0.6])
    _, gradient = _field(*rows, v, horizon=5.0)
    force = -gradient(q)
    assert force[0] < 0.0  # against the obstacle's motion: behind it
    single = dr.lead_rows(center, velocity, [0.6], points=1)
    _, symmetric = _field(*single, v, horizon=5.0)
    assert -symmetric(q)[0] == pytest.approx(0.0, abs=1e-12)  # no preferred side


def _crossing_rollout(obstacle_x):
    config = PlannerConfig.from_parameters({
        'control_rate': 4.0, 'max_speed': 1.0, 'robot_radius': 0.3, 'workspace.radius': 12.0,
        'start': [0.0, -4.0], 'goal': [0.0, 4.0], 'obstacles.x': [], 'obstacles.y': [],
        'obstacles.radius': []})
    rollout = Rollout(config, config.world(), (0.0, 4.0), Pose2D(0.0, -4.0))
    pose, center, velocity = Pose2D(0.0, -4.0), np.array([obstacle_x, 0.0]), (1.0, 0.0)
    crossed_behind = None
    for _ in range(60):
        rollout.set_moving(MovingObstacles([center], [velocity], [0.3]))
        tick = rollout.step(pose)
        if tick.state.final:
            break
        new = Pose2D(pose.x + tick.twist.linear_x * 0.25, pose.y + tick.twist.linear_y * 0.25)
        assert np.hypot(new.x - center[0] - 0.25, new.y - center[1]) > 0.6
        if pose.y < 0.0 <= new.y:
            crossed_behind = new.x < center[0]
        pose, center = new, center + (0.25, 0.0)
    return tick.state.value, crossed_behind


@pytest.mark.parametrize('obstacle_x', [-4.0, -3.8, -4.2])
def test_the_robot_passes_behind_a_crossing_obstacle(obstacle_x):
    """The issue's collisions: at full speed into where a crossing obstacle is going."""
    state, behind = _crossing_rollout(obstacle_x)
    assert state == 'reached'
    assert behind


def _planner(moving):
    from apf_planner.planner.hybrid import HybridPlanner
    config = PlannerConfig.from_parameters({
        'robot_radius': 0.3, 'workspace.radius': 12.0, 'start': [0.0, -4.0],
        'goal': [0.0, 4.0], 'obstacles.x': [], 'obstacles.y': [], 'obstacles.radius': []})
    planner = HybridPlanner(config, config.world(), (0.0, 4.0))
    planner.set_moving(moving)
    return planner


def test_the_planner_bends_its_plan_behind_a_crossing_obstacle():
    """The moving-obstacle rule: the plan's own steps, before any safety check."""
    crossing = MovingObstacles([(-2.5, 0.0)], [(1.0, 0.0)], [0.3])  # head-on at (0, 0)
    for moving, behind in [(None, False), (crossing, True)]:
        planner, q = _planner(moving), np.array([0.0, -2.5])
        for k in range(10):  # the obstacle moves on as the plan does, at 1 m/s
            if moving is not None:
                planner.set_moving(MovingObstacles(moving.at(k * 0.05), moving.velocities,
                                                   moving.radii))
            q = q + planner.step(q).step
        assert (q[0] < -0.1) == behind  # against the obstacle's motion: behind it
        assert q[0] <= 0.0


def test_a_detour_for_a_passing_obstacle_is_no_trap():
    """The moving-obstacle rule: no switch to the navigation function for the crowd."""
    crossing = MovingObstacles([(-2.5, 0.0)], [(1.0, 0.0)], [0.3])
    planner, q = _planner(crossing), np.array([0.0, -2.5])
    for tick in range(160):
        planner.set_moving(MovingObstacles(crossing.at(tick * 0.05), crossing.velocities,
                                           crossing.radii))
        q = q + planner.step(q).step
    assert planner.switches == 0 and planner.status.value == 'reached'


def test_the_bend_never_turns_the_plan_back():
    """The bounded bend rule: an obstacle on a collision course bends, it does not reverse."""
    from apf_planner.planner.moving import bend
    direction, apf = (0.0, 1.0), (0.0, -1.0)  # the unit descent and the APF's own gradient
    for dynamic in [(0.0, 1e12), (3e11, 1e12), (-1e12, 1e9), (5.0, 0.2)]:
        bent = bend(direction, dynamic, apf)
        assert np.hypot(*bent) == pytest.approx(1.0)
        assert bent[1] >= -1e-12  # the forward part of the descent is never reversed
    assert bend(direction, (0.0, 0.5), apf) == pytest.approx((0.0, 1.0))  # within the cap
    assert bend(direction, (0.5, 0.0), apf) == pytest.approx(
        (-0.5 / np.hypot(0.5, 1.0), 1.0 / np.hypot(0.5, 1.0)))
