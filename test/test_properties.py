# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""Properties over random valid sphere worlds (seeded): the hybrid always gets there, safely."""

import numpy as np
from hypothesis import given, HealthCheck, settings, strategies as st

from apf_planner.offline.planning import plan
from apf_planner.sim.random_worlds import random_scenario
from scenarios import config_from, DEFAULTS

WORLDS = st.builds(random_scenario, num_obstacles=st.integers(5, 50),
                   seed=st.integers(0, 2 ** 31 - 1))
SETTINGS = settings(max_examples=40, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow])


def _plan(scenario, method='hybrid'):
    config = config_from(DEFAULTS, method=method, goal=scenario.goal.tolist(),
                         start=scenario.start.tolist())
    return plan(config, world=scenario.world)


@SETTINGS
@given(WORLDS)
def test_hybrid_reaches_the_goal_of_every_valid_world_within_the_step_budget(scenario):
    result = _plan(scenario)
    assert result.status == 'reached', result.message
    assert result.steps < 20000


@SETTINGS
@given(WORLDS, st.sampled_from(['traditional', 'improved', 'hybrid']))
def test_no_path_enters_an_obstacle_or_leaves_the_workspace(scenario, method):
    path = np.array(_plan(scenario, method).path)
    world = scenario.world
    assert np.all(world.surface_distances(path) > 0.0)
    assert np.all(world.boundary_distance(path) > 0.0)


@SETTINGS
@given(WORLDS, st.sampled_from(['traditional', 'improved', 'hybrid']))
def test_every_output_is_finite(scenario, method):
    result = _plan(scenario, method)
    assert result.status in ('reached', 'stuck')
    assert np.all(np.isfinite(result.path))
    assert np.isfinite(result.path_length) and np.isfinite(result.k)
