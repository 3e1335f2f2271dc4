# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The planner as a crowd-benchmark policy: the node's rollout among the benchmark's humans."""

import numpy as np
import pytest

from apf_planner.config.enums import State
from apf_planner.robot.rollout import Rollout
from apf_planner.sim import crowd
from apf_planner.sim.crowd_policy import ApfCrowdPolicy
from benchmarks.crowd import POLICIES


def test_the_policy_is_registered_and_drives_the_node_s_rollout():
    policy = POLICIES['apf']()
    policy.reset(crowd.crowdnav_case('circle', 500))
    assert isinstance(policy.rollout, Rollout)
    assert policy.config.period == crowd.TIME_STEP  # the rate rule
    assert policy.config.max_speed == crowd.V_PREF and policy.config.robot_radius == 0.3


def test_the_policy_sees_the_humans_as_moving_obstacles():
    scenario = crowd.crowdnav_case('circle', 501)
    sim, policy = crowd.CrowdSim(scenario), ApfCrowdPolicy()
    policy.reset(scenario)
    for _ in range(4):
        observation = sim.observation()
        sim.step(policy.act(observation))
    moving = policy.rollout.moving
    np.testing.assert_array_equal(moving.centers, observation.human_positions)
    np.testing.assert_array_equal(moving.velocities, observation.human_velocities)
    np.testing.assert_array_equal(moving.radii, observation.human_radii)
    assert np.any(moving.velocities != 0.0)


@pytest.mark.parametrize('kind, case', [('circle', 500), ('circle', 502), ('square', 500)])
def test_a_crowd_case_is_crossed_without_contact(kind, case):
    """Cases of the tuning range (500+), never the test seeds 0-499."""
    result = crowd.run_episode(crowd.crowdnav_case(kind, case), ApfCrowdPolicy())
    assert result.status == crowd.SUCCESS
    assert result.min_separation > 0.0


def test_a_stuck_rollout_is_started_again():
    """The retry rule: the robot keeps trying the goal while the episode lasts."""
    scenario = crowd.crowdnav_case('circle', 503)
    sim, policy = crowd.CrowdSim(scenario), ApfCrowdPolicy()
    policy.reset(scenario)
    policy.rollout._finish(State.STUCK, 'test')
    sim.step(policy.act(sim.observation()))
    assert policy.retries == 1 and not policy.rollout.done
