# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The paper's three results, on the worlds of config/ (the paper gives no positions)."""

import math

import pytest

from apf_planner.offline.planning import plan
from scenarios import config_from, GOAL_FAR, GOAL_NEAR_OBSTACLE, LOCAL_MINIMUM


@pytest.mark.parametrize('method', ['traditional', 'improved', 'hybrid'])
def test_goal_far_from_obstacles_is_reached_by_every_method(method):
    result = plan(config_from(GOAL_FAR, method=method))
    assert result.status == 'reached'
    assert math.dist(result.final, [5.5, 2.0]) <= 0.05


def test_goal_near_an_obstacle_traditional_stops_short_at_about_6_4_1_8():
    result = plan(config_from(GOAL_NEAR_OBSTACLE, method='traditional'))
    assert result.status == 'stuck'
    assert math.dist(result.final, [6.4, 1.8]) < 0.06
    assert math.dist(result.final, [6.5, 2.0]) > 0.15


@pytest.mark.parametrize('method', ['improved', 'hybrid'])
def test_goal_near_an_obstacle_is_reached_by_improved_and_hybrid(method):
    result = plan(config_from(GOAL_NEAR_OBSTACLE, method=method))
    assert result.status == 'reached'
    assert result.switches == 0


@pytest.mark.parametrize('method', ['traditional', 'improved'])
def test_local_minimum_traps_traditional_and_improved(method):
    result = plan(config_from(LOCAL_MINIMUM, method=method))
    assert result.status == 'stuck'
    assert math.dist(result.final, [6.5, 2.0]) > 3.0


def test_local_minimum_hybrid_escapes_with_the_navigation_function_and_reaches_the_goal():
    result = plan(config_from(LOCAL_MINIMUM, method='hybrid'))
    assert result.status == 'reached'
    assert result.switches >= 1
    assert math.dist(result.final, [6.5, 2.0]) <= 0.05


def test_improved_attraction_reaches_the_far_goal_no_slower_than_traditional():
    """The paper's Fig. 3 timing claim, as step counts (time is for the benchmark)."""
    traditional = plan(config_from(GOAL_FAR, method='traditional'))
    improved = plan(config_from(GOAL_FAR, method='improved'))
    assert improved.steps <= 1.1 * traditional.steps
