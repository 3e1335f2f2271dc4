# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
A real base (sim/real_base.py) and the safety check over its horizon (robot/static_safety.py).

A base holds each command until the next arrives (late by a period, or lost: held two
periods) and its odometry is a 50 Hz sample, late; the check covers that motion, so the body
never touches a real shape, measured along the whole motion (every 2 ms), in sphere worlds,
generated buildings (walls, doorways, a corridor, racks, U traps) and the lidar U worlds of
benchmarks/pockets.py through the Navigator, holonomic and differential.
"""

import math

import numpy as np
import pytest

from apf_planner.config.planner_config import PlannerConfig
from apf_planner.config.table import default_values
from apf_planner.navigation.navigator import Navigator
from apf_planner.offline.planning import plan
from apf_planner.robot import moving_safety
from apf_planner.robot.plant import BodyTwist, Pose2D
from apf_planner.robot.rollout import Rollout
from apf_planner.sim import map_worlds, u_traps
from apf_planner.sim.grid_paths import reachable_pairs
from apf_planner.sim.grid_runs import run_on_grid
from apf_planner.sim.random_worlds import random_scenario
from apf_planner.sim.real_base import drive_rollout, HeldCommandBase
from apf_planner.world.free_space import FreeSpace
from apf_planner.world.moving import MovingObstacles
from apf_planner.world.world import World
from scenarios import config_from, DEFAULTS, PAPER_CHECK, u_trap_navigator

PERIOD = 0.05
FORWARD = BodyTwist(1.0, 0.0, 0.0)


# ----------------------------------------------------------------- the base's rules
def test_an_on_time_command_drives_until_the_next_and_at_most_the_hold():
    base = HeldCommandBase(Pose2D(0.0, 0.0), PERIOD, late=0.0, lost=0.0)
    base.send(FORWARD, 0.0)
    assert base.advance(PERIOD).x == pytest.approx(PERIOD)
    # no newer command arrives: held until two periods after it was sent, then stopped
    assert base.advance(5 * PERIOD).x == pytest.approx(2 * PERIOD)
    assert base.watchdog_stops == 1


def test_a_late_command_starts_a_period_late_and_a_lost_one_never():
    late = HeldCommandBase(Pose2D(0.0, 0.0), PERIOD, late=1.0, lost=0.0)
    late.send(FORWARD, 0.0)
    assert late.advance(PERIOD).x == 0.0
    assert late.advance(5 * PERIOD).x == pytest.approx(PERIOD)  # held to 2 periods after sent
    lost = HeldCommandBase(Pose2D(0.0, 0.0), PERIOD, late=0.0, lost=1.0)
    lost.send(FORWARD, 0.0)
    assert lost.advance(5 * PERIOD).x == 0.0


def test_a_late_command_that_arrives_with_a_newer_one_is_dropped():
    base = HeldCommandBase(Pose2D(0.0, 0.0), PERIOD, late=0.0, lost=0.0)
    base._fates = (0.0, 1.0, 0.0)  # the first command is late
    base.send(FORWARD, 0.0)
    base.advance(PERIOD)
    base._fates = (1.0, 0.0, 0.0)  # the second is on time, sent when the first arrives
    base.send(BodyTwist(0.0, 1.0, 0.0), PERIOD)
    pose = base.advance(2 * PERIOD)
    assert (pose.x, pose.y) == pytest.approx((0.0, PERIOD))


def test_the_odometry_is_a_50_hz_sample_of_the_true_pose_its_latency_late():
    base = HeldCommandBase(Pose2D(0.0, 0.0), PERIOD, late=0.0, lost=0.0)
    for k in range(8):
        base.advance(k * PERIOD)
        base.send(FORWARD, k * PERIOD)
    now = 7 * PERIOD
    pose, stamp = base.odometry(now)
    assert now - 0.02 - 0.005 < stamp <= now - 0.005
    assert pose.x == pytest.approx(stamp)        # 1 m/s from x = 0
    assert base.pose.x == pytest.approx(now)


# ----------------------------------------------------------------- the check's horizon
def wall_ahead(distance: float, goal=(3.0, 0.0), **changes) -> Rollout:
    """A holonomic rollout at the origin, an obstacle ``distance`` ahead on +x, 1 m/s, 20 Hz."""
    config = config_from(DEFAULTS, start=[0.0, 0.0], goal=list(goal), obstacles__x=[],
                         obstacles__y=[], obstacles__radius=[], **changes)
    world = World.from_lists([0.0, 0.0], 10.0, [], [], [], 0.0)
    shapes = FreeSpace([0.0, 0.0], 10.0, [[distance + 1.0, 0.0]], [1.0])
    return Rollout(config, world, goal, Pose2D(0.0, 0.0), shapes)


def test_a_command_is_checked_over_its_hold_and_the_odometry_age():
    # 0.08 m ahead: one period (0.05 m) ends free, two periods (0.1 m) would not
    assert wall_ahead(0.08, **PAPER_CHECK).step(Pose2D(0.0, 0.0)).twist.linear_x == 1.0
    shortened = wall_ahead(0.08).step(Pose2D(0.0, 0.0)).twist.linear_x
    assert 0.0 < shortened < 0.8
    # 0.13 m: two periods are clear by the margin, not with 0.1 s of odometry age
    assert wall_ahead(0.13).step(Pose2D(0.0, 0.0)).twist.linear_x == 1.0
    assert wall_ahead(0.13).step(Pose2D(0.0, 0.0), age=0.1).twist.linear_x < 1.0


def test_a_robot_in_contact_may_only_move_to_a_larger_clearance():
    towards = wall_ahead(-0.005).step(Pose2D(0.0, 0.0)).twist
    assert (towards.linear_x, towards.linear_y) == (0.0, 0.0)
    away = wall_ahead(-0.005, goal=(-3.0, 0.0)).step(Pose2D(0.0, 0.0)).twist
    assert away.linear_x == pytest.approx(-1.0)


def test_a_robot_near_a_wall_creeps_up_to_it_the_margin_shrinking_with_the_speed():
    # 0.01 m from the wall: within the full-speed margin (0.02 m), outside a slow one's
    speed = wall_ahead(0.01).step(Pose2D(0.0, 0.0)).twist.linear_x
    assert 0.0 < speed <= 0.125


def test_a_differential_robot_against_a_wall_may_turn_in_place():
    # the goal 18 degrees off the heading: the drive turns and drives (into the wall)
    rollout = wall_ahead(-0.005, goal=(3.0, 1.0), robot__kinematics='differential')
    twist = rollout.step(Pose2D(0.0, 0.0)).twist
    assert twist.linear_x == 0.0 and twist.angular_z > 0.0


def test_the_navigator_gives_the_rollout_its_odometry_age():
    from apf_planner.ros.node_parameters import check_node_parameters  # imports rclpy

    def speed(age: float) -> float:
        """The first command towards a goal 0.15 m ahead, 0.25 m clear of an obstacle."""
        values = {**u_traps.node_values(default_values(include_node=True), (0.0, 0.0),
                                        'holonomic', 0.2, held=True),
                  'obstacle_sources': ['markers'], 'obstacles.x': [1.45],
                  'obstacles.y': [0.0], 'obstacles.radius': [1.0], 'max_speed': 1.0,
                  'control_rate': 20.0}
        nav = Navigator(*check_node_parameters(values))
        nav.set_odometry(Pose2D(0.0, 0.0), 1.0, stamp=1.0 - age)
        nav.set_goal((0.15, 0.0))
        twist = nav.tick(1.0).twist
        return math.hypot(twist.linear_x, twist.linear_y)

    assert speed(0.0) == pytest.approx(1.0)
    assert speed(0.3) <= 0.5  # 0.4 s of motion at full speed would reach the obstacle


# ----------------------------------------------------------------- never touches
KINEMATICS = ['holonomic', 'differential']


def sphere_run(seed: int, kinematics: str, held: bool, **changes):
    """Drive the defaults in random sphere world 50/seed (pillars): (end state, true points)."""
    scenario = random_scenario(50, seed)
    config = config_from(DEFAULTS, robot__kinematics=kinematics, start=scenario.start.tolist(),
                         goal=scenario.goal.tolist(), **changes)
    pose = Pose2D(*scenario.start, 0.0)
    if not held:
        result = plan(config, world=scenario.world)
        return result.status, np.array(result.path), scenario.world
    rollout = Rollout(config, scenario.world, scenario.goal, pose,
                      FreeSpace.of_world(scenario.world))
    base = HeldCommandBase(pose, config.period, seed=seed)
    tick = drive_rollout(rollout, base, config.max_steps)
    return tick.state.value, base.positions(), scenario.world


@pytest.mark.parametrize('kinematics', KINEMATICS)
@pytest.mark.parametrize('seed', range(6))
def test_the_body_never_touches_a_pillar_with_a_real_base(seed, kinematics):
    # the navigation function hugs the pillars at large k: the one-period check lets a held
    # command or late odometry carry the body into them (every seed here, both drives);
    # without the lead motions (the previous command driven during the lag) seed 5 touches
    _, points, world = sphere_run(seed, kinematics, held=True)
    assert world.surface_distances(points).min() > 0.0
    assert world.boundary_distance(points).min() > 0.0


def grid_config(kinematics: str, speed: float) -> PlannerConfig:
    """The maps benchmark's robot (radius 0.22 m, 20 Hz) at ``speed``, grazing walls."""
    values = default_values()
    values.update({'robot_radius': 0.22, 'max_speed': speed, 'robot.kinematics': kinematics,
                   'grid.wall_cost_gain': 0.0})
    return PlannerConfig.from_parameters(values)


#: (generator, seed, pair, kinematics, speed m/s, lidar): walls and doorways, a corridor,
#: racks, U traps; the one-period check lets the body touch in the first two.
GRID_CASES = [('rooms_and_doorways', 2, 0, 'differential', 2.0, False),
              ('u_traps', 2, 0, 'holonomic', 2.0, True),
              ('long_corridor', 1, 1, 'holonomic', 1.5, False),
              ('long_corridor', 1, 1, 'differential', 1.5, False),
              ('rack_between', 1, 0, 'holonomic', 1.5, False),
              ('rooms_and_doorways', 1, 1, 'holonomic', 2.0, False)]


@pytest.mark.parametrize('name, seed, pair, kinematics, speed, lidar', GRID_CASES)
def test_the_body_never_touches_a_wall_with_a_real_base(name, seed, pair, kinematics, speed,
                                                        lidar):
    world = getattr(map_worlds, name)(seed)
    start, goal = reachable_pairs(world.grid, 0.22, 2, 7 + seed, 2.0, world.start_region,
                                  world.goal_region)[pair]
    run = run_on_grid(grid_config(kinematics, speed), world.grid, start, goal, lidar=lidar,
                      held=10 * seed + pair)
    assert run.min_clearance > 0.0  # exact squares, every 2 ms of the motion


@pytest.mark.parametrize('name, kinematics', [('node_u', 'holonomic'), ('by_wall', 'holonomic'),
                                              ('gappy', 'differential')])
def test_the_navigator_never_touches_a_u_trap_with_a_real_base(name, kinematics):
    from apf_planner.ros.node_parameters import check_node_parameters  # imports rclpy
    from apf_planner.config.params_file import load_params_file
    case = next(c for c in u_traps.CASES if c.name == name)
    start, goal = u_traps.starts(case)[1]
    values = u_traps.node_values(load_params_file(str(DEFAULTS)), start, kinematics,
                                 case.radius, held=True)
    outcome = u_traps.drive(Navigator(*check_node_parameters(values)), case, goal, held=1)
    assert outcome['clearance'] > 0.0, outcome


@pytest.mark.parametrize('kinematics', KINEMATICS)
def test_the_longer_horizon_does_not_stop_the_robot_short_of_a_plan_that_hugs(kinematics):
    # the margin shrinks with the speed: a shortened robot creeps up to a plan within the
    # margin of a pillar (a fixed 0.02 m stopped every differential run here, lag rule)
    for seed in range(4):
        status, _, _ = sphere_run(seed, kinematics, held=False)
        assert status == 'reached', seed


@pytest.mark.parametrize('start', [0, 1])
def test_a_robot_whose_odometry_is_late_passes_its_plan_s_points_and_reaches(start):
    # the wide U of benchmarks/pockets.py at 1.5 m/s, 50 Hz: the robot is up to 25 ms of travel
    # (1.25 periods) further on than its odometry; without the age in the catch distance it
    # trailed its plan's points and the navigation function stalled up to navigation.k_max
    navigator, case, goal = u_trap_navigator('wide', start, 'holonomic', held=True)
    outcome = u_traps.drive(navigator, case, goal, held=start)
    assert outcome['state'] == 'reached', outcome


# ----------------------------------------------------------------- moving obstacles
@pytest.mark.parametrize('centre, speed', [((0.0, -0.8), 1.5), ((0.3, -0.9), 1.0),
                                           ((0.0, -0.7), 1.5)])
def test_an_evasion_is_checked_against_the_real_shapes_over_the_whole_horizon(centre, speed):
    # a person closing from -y, a wall 0.08 m ahead on the way to the goal: running on at
    # 1 m/s ends its first period free (0.05 m) but reaches the wall in the second, which
    # a real base may still drive; the evasion's velocity must pass the swept check
    rollout = wall_ahead(0.08)
    rollout.set_moving(MovingObstacles(np.array([centre]), np.array([[0.0, speed]]),
                                       np.array([0.3])))
    pose = Pose2D(0.0, 0.0)
    twist = rollout.step(pose).twist
    assert rollout.static_check.passes(pose, twist, 0.0), twist


def test_the_predictive_check_lets_a_command_run_as_long_as_the_base_may_hold_it():
    # an obstacle creeping towards a differential robot 0.08 m beyond the predictive check's
    # reach: 1 m/s for one period and then a stop keeps clear, for the two periods a real
    # base may hold the command it does not (the command is halved)
    robot_radius = config_from(DEFAULTS).robot_radius
    reach = 0.3 + robot_radius + moving_safety.PREDICTION_MARGIN
    creeping = MovingObstacles(np.array([[reach + 0.08, 0.0]]), np.array([[-0.01, 0.0]]),
                               np.array([0.3]))
    for changes, kept in (({}, False), (PAPER_CHECK, True)):
        rollout = wall_ahead(5.0, robot__kinematics='differential', **changes)
        rollout.set_moving(creeping)
        twist = rollout._guard(Pose2D(0.0, 0.0), FORWARD)
        assert (twist.linear_x == 1.0) is kept, (changes, twist)
        assert twist.linear_x > 0.0
