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


# ----------------------------------------------------------------- the leaving rule
def beside_a_box(slope: float, held: bool):
    """
    A differential robot beside a box's face, in the check's margin, facing its next point.

    The maps benchmark's robot (0.22 m, 0.5 m/s) in a 3 m room at 0.03 m cells, a 1.2 x 0.6 m
    box: the robot's centre midway between two of the face's cell centres, its check
    clearance 0.1 mm (it crept up to the face); the next planned point 0.1 m along the face,
    ``slope`` rad away from it, so that the straight motion to it first dips closer (the
    clearance to cell centres scallops along the face) and the contact rule refuses it.
    Returns (the end tick, the robot's positions, the grid, the world's free space).
    """
    from apf_planner.config.planner_config import PlannerConfig
    from apf_planner.config.table import default_values
    from apf_planner.sim.real_base import HeldCommandBase
    from apf_planner.world.occupancy import OccupancyGrid
    values = default_values()
    values.update({'robot_radius': 0.22, 'max_speed': 0.5, 'robot.kinematics': 'differential'})
    config = PlannerConfig.from_parameters(values)
    cells = np.zeros((100, 100), dtype=np.int8)
    cells[[0, -1], :] = cells[:, [0, -1]] = 100
    cells[40:60, 30:70] = 100                       # the box: x 0.9-2.1 m, y 1.2-1.8 m
    grid = OccupancyGrid(cells, 0.03, (0.0, 0.0))
    world = config.grid_world(grid)
    space = world.free_space
    x, low, high = 1.5, 0.3, 1.2                    # x = 1.5: between two cell centres
    for _ in range(60):                             # bisect y to a check clearance of 0.1 mm
        middle = 0.5 * (low + high)
        low, high = (middle, high) if space.clearance(x, middle) > 1e-4 else (low, middle)
    heading = math.pi + slope
    point = (x + 0.1 * math.cos(heading), low + 0.1 * math.sin(heading))
    line = np.linspace((x, low), point, 50)
    assert space.clearances(line).min() < space.clearance(x, low) < space.clearance(*point)
    pose = Pose2D(x, low, heading)
    rollout = Rollout(config, world, (0.5, 0.9), pose)
    rollout.head.points.append(point)               # the plan the robot lags beside
    rollout.head.head = point
    plant = SimulatedPlant(pose)
    base = HeldCommandBase(pose, config.period, seed=1) if held else None
    positions, age = [pose.position], 0.0
    for index in range(1000):
        if base is not None:
            now = index * config.period
            base.advance(now)
            odometry, stamp = base.odometry(now)
            plant.pose, age = odometry, now - stamp
        tick = rollout.step(plant.pose, age)
        if tick.state.final:
            break
        if base is None:
            plant.apply(tick.twist, config.period)
            positions.append(plant.pose.position)
        else:
            base.send(tick.twist, now)
    if base is not None:
        positions = base.positions()
    return tick, np.array(positions), grid, space


@pytest.mark.parametrize('slope, held', [(0.01, False), (0.03, False), (0.02, True)])
def test_a_differential_robot_in_contact_turns_away_and_rejoins_its_plan(slope, held):
    # warehouse pair 0 of the known-extra maps benchmark: without the leaving rule the robot
    # creeps (the margin shrinking with the speed) to 1e-6 m and waits until the lag rule
    from apf_planner.sim.grid_clearance import true_clearance
    tick, positions, grid, space = beside_a_box(slope, held)
    assert tick.state is State.REACHED, tick
    assert true_clearance(grid, 0.22, positions).min() > 0.0  # exact squares
    if not held:
        assert space.clearances(positions).min() > 0.0        # the check's own bound
