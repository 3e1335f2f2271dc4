# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The rollout: the safety check of the driven motion, and a tracking that ignores the rate."""

import math

import numpy as np
import pytest

from apf_planner.config.enums import State
from apf_planner.offline.planning import plan
from apf_planner.robot.plant import Pose2D, SimulatedPlant
from apf_planner.robot.rollout import Rollout
from apf_planner.sim.random_worlds import random_scenario
from scenarios import config_from, LOCAL_MINIMUM


@pytest.mark.parametrize('seed', range(6))
def test_a_differential_robot_never_ends_a_step_inside_an_obstacle(seed):
    # The unicycle's arcs cut the corners of a plan that hugs obstacles at large k: only the
    # check of the motion really driven keeps the robot off them.
    scenario = random_scenario(50, seed)
    config = config_from(LOCAL_MINIMUM, robot__kinematics='differential',
                         start=scenario.start.tolist(), goal=scenario.goal.tolist())
    path = np.array(plan(config, world=scenario.world).path)
    assert np.all(scenario.world.surface_distances(path) > 0.0)
    assert np.all(scenario.world.boundary_distance(path) > 0.0)


@pytest.mark.parametrize('rate', [200.0, 1000.0])
def test_the_differential_drive_takes_the_same_time_at_any_control_rate(rate):
    def drive_time(control_rate):
        config = config_from(LOCAL_MINIMUM, robot__kinematics='differential',
                             control_rate=control_rate, start=[0.0, 0.0], goal=[-5.0, 0.0],
                             obstacles__x=[], obstacles__y=[], obstacles__radius=[])
        result = plan(config)
        assert result.status == 'reached'
        return result.steps / control_rate

    assert drive_time(rate) == pytest.approx(drive_time(20.0), rel=0.1)


@pytest.mark.parametrize('kinematics', ['holonomic', 'differential'])
def test_states_and_reasons_describe_the_robot_not_its_plan(kinematics):
    """The issue's case: 'goal reached (0.048 m away)' while the robot was 0.105 m away."""
    config = config_from(LOCAL_MINIMUM, robot__kinematics=kinematics, start=[0.0, 0.0],
                         goal=[1.5, 0.3], start_yaw=3.0, obstacles__x=[], obstacles__y=[],
                         obstacles__radius=[])
    rollout = Rollout(config, config.world(), config.goal, Pose2D(0.0, 0.0, 3.0))
    plant = SimulatedPlant(Pose2D(0.0, 0.0, 3.0))
    for _ in range(2000):
        tick = rollout.step(plant.pose)
        distance = math.dist(plant.pose.position, config.goal)
        if tick.event and 'reached' in tick.event:
            assert tick.state is State.REACHED
            assert f'({distance:.3f} m away)' in tick.event
            assert distance <= config.goal_tolerance
        if tick.state.final:
            break
        assert tick.state in (State.MOVING, State.ESCAPING)
        plant.apply(tick.twist, config.period)
    assert tick.state is State.REACHED
