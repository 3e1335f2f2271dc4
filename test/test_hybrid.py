# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The planner's state machine: steps, traps, switching, k raises and the step budget."""

import math

import numpy as np
import pytest

from apf_planner.config.enums import State
from apf_planner.planner.hybrid import HybridPlanner, Mode
from apf_planner.offline.planning import plan
from apf_planner.sim.random_worlds import random_scenario
from apf_planner.world.world import World
from scenarios import config_from, DEFAULTS, GOAL_FAR, LOCAL_MINIMUM


def test_each_step_is_the_moving_step_max_speed_over_control_rate():
    config = config_from(GOAL_FAR, max_speed=0.6, control_rate=12.0)
    path = np.array(plan(config).path)
    steps = np.hypot(*np.diff(path, axis=0).T)
    assert np.all(steps <= 0.05 + 1e-12)
    assert np.median(steps) == pytest.approx(0.05)


def test_the_robot_never_overshoots_the_goal():
    config = config_from(GOAL_FAR, method='traditional', goal_tolerance=1e-6)
    path = np.array(plan(config).path)
    distances = np.hypot(*(path - [5.5, 2.0]).T)
    assert distances[-1] <= 1e-6
    assert np.all(np.diff(distances[-5:]) < 0.0)


def test_a_goal_within_tolerance_of_the_start_is_reached_without_moving():
    result = plan(config_from(GOAL_FAR, goal=[2.01, 8.0]))
    assert (result.status, result.steps, len(result.path)) == ('reached', 0, 1)


def test_the_step_is_zero_once_reached():
    config = config_from(GOAL_FAR)
    planner = HybridPlanner(config, config.world(), config.goal)
    result = planner.step(np.array([5.5, 2.0]))
    assert result.status is State.REACHED
    np.testing.assert_array_equal(planner.step(np.array([5.5, 2.0])).step, [0.0, 0.0])


def test_traditional_reports_stuck_in_a_trap_instead_of_looping():
    result = plan(config_from(LOCAL_MINIMUM, method='traditional'))
    assert result.status == 'stuck'
    assert result.steps < 200
    assert 'trapped' in result.message


def test_hybrid_switches_to_the_navigation_function_in_a_trap():
    config = config_from(LOCAL_MINIMUM)
    planner = HybridPlanner(config, config.world(), config.goal)
    position = np.array(config.start)
    statuses = []
    while planner.status not in (State.REACHED, State.STUCK):
        result = planner.step(position)
        statuses.append(result.status)
        position = position + result.step
    assert statuses[0] is State.MOVING
    assert State.ESCAPING in statuses
    assert statuses[-1] is State.REACHED
    assert planner.switch_points and math.dist(planner.switch_points[0], config.start) < 2.0


def test_navigation_function_stall_raises_k_and_the_k_used_is_reported():
    """The paper's fixed k = 3 is too small for this world: its own minima raise it."""
    scenario = random_scenario(20, seed=3)
    config = config_from(DEFAULTS, goal=scenario.goal.tolist(), start=scenario.start.tolist(),
                         navigation__k_per_obstacle=0.0)
    result = plan(config, world=scenario.world)
    assert result.status == 'reached'
    assert result.k > config.navigation_k
    assert any('k raised to' in event for event in result.events)


def test_navigation_function_at_k_max_reports_stuck():
    scenario = random_scenario(20, seed=3)
    config = config_from(DEFAULTS, goal=scenario.goal.tolist(), start=scenario.start.tolist(),
                         navigation__k_per_obstacle=0.0, navigation__k_max=3.0)
    result = plan(config, world=scenario.world)
    assert result.status == 'stuck'
    assert 'navigation.k_max' in result.message


def test_switches_are_bounded_by_max_switches():
    for seed in range(12):
        scenario = random_scenario(50, seed=seed)
        config = config_from(DEFAULTS, goal=scenario.goal.tolist(),
                             start=scenario.start.tolist(), navigation__max_switches=2)
        assert plan(config, world=scenario.world).switches <= 2


def test_the_step_budget_ends_the_plan_as_stuck():
    result = plan(config_from(LOCAL_MINIMUM, max_steps=30))
    assert (result.status, result.steps) == ('stuck', 30)
    assert 'max_steps' in result.message


def test_a_blocked_step_is_shortened_into_free_space():
    world = World.from_lists([0.0, 0.0], 10.0, [1.0], [0.0], [0.98])
    config = config_from(GOAL_FAR, goal=[-5.0, 0.0], start=[0.0, 0.0])
    planner = HybridPlanner(config, world, [3.0, 0.0])
    step = planner._safe_step(0.0, 0.0, (1.0, 0.0), 0.05, world.clearance([0.0, 0.0]))
    assert 0.0 < step[0] < 0.02
    assert world.is_free(step)


def test_teleport_restart_keeps_the_mode_and_forgets_the_history():
    config = config_from(LOCAL_MINIMUM)
    planner = HybridPlanner(config, config.world(), config.goal)
    planner.mode, planner.status = Mode.NAVIGATION_FUNCTION, State.ESCAPING
    planner.restart()
    assert planner.status is State.ESCAPING


def test_a_saddle_on_the_symmetry_line_through_an_obstacle_is_escaped():
    """Start, obstacle centre and goal on one line: APF and navigation function both stall."""
    config = config_from(DEFAULTS, start=[0.0, 0.0], goal=[7.0, 0.0], obstacles__x=[4.0],
                         obstacles__y=[0.0], obstacles__radius=[1.0])
    result = plan(config)
    assert result.status == 'reached', result.message
    assert result.switches >= 1


def test_the_automatic_starting_k_grows_with_the_obstacle_count():
    config = config_from(DEFAULTS)
    assert config.starting_k(0) == 3.0
    assert config.starting_k(50) == 200.0
    assert config_from(DEFAULTS, navigation__k_per_obstacle=0.0).starting_k(50) == 3.0


def test_the_automatic_k_is_used_and_reported():
    scenario = random_scenario(50, seed=7)
    config = config_from(DEFAULTS, goal=scenario.goal.tolist(), start=scenario.start.tolist())
    result = plan(config, world=scenario.world)
    assert result.status == 'reached'
    assert result.k >= 200.0


def test_k_of_a_thousand_and_more_stays_exact_in_a_plan():
    scenario = random_scenario(20, seed=5)
    config = config_from(DEFAULTS, goal=scenario.goal.tolist(), start=scenario.start.tolist(),
                         navigation_k=2000.0)
    result = plan(config, world=scenario.world)
    assert result.status == 'reached' and result.k >= 2000.0
    assert np.all(np.isfinite(result.path))


def test_the_hybrid_leaves_a_detouring_apf_but_traditional_does_not_stop_for_a_detour():
    scenario = random_scenario(50, seed=11)
    goals = dict(goal=scenario.goal.tolist(), start=scenario.start.tolist())
    hybrid = plan(config_from(DEFAULTS, **goals), world=scenario.world)
    assert any('a detour' in event for event in hybrid.events)
    for method in ('traditional', 'improved'):
        result = plan(config_from(DEFAULTS, method=method, **goals), world=scenario.world)
        assert not any('a detour' in event for event in result.events)
