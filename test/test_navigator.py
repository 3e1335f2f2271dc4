# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The Navigator (navigator.py), rule by rule, without ROS: stops, parameter changes, teleports.

Then a stateful property: whatever goals, obstacle sets, teleports, odometry, parameter changes
and clock jumps come in, every tick's command is finite, zero unless the state drives, the
state has a reason, and the robot never enters an obstacle of the newest data or leaves the
workspace (an obstacle put on it stops it where it is, as robot_covered, or, in a contact
shallower than half its radius, lets it move only to a larger clearance).
"""

import math
from types import SimpleNamespace

from hypothesis import HealthCheck, settings, strategies as st
from hypothesis.stateful import (initialize, invariant, precondition, rule,
                                 RuleBasedStateMachine)
import numpy as np
import pytest

from apf_planner.config.enums import State
from apf_planner.world.free_space import FreeSpace
from apf_planner.planner.hybrid import Mode
from apf_planner.navigation.navigator import Navigator
from apf_planner.navigation.pose_history import STAMP_TOLERANCE, StampError
from apf_planner.ros.node_parameters import check_node_parameters
from apf_planner.config.table import ParameterError
from apf_planner.config.params_file import load_params_file
from apf_planner.robot.plant import Pose2D, SimulatedPlant
from apf_planner.sim.scan_simulation import simulate_scan
from apf_planner.world.world import InvalidWorldError
from scenarios import CONFIG_DIR, GOAL_FAR, LOCAL_MINIMUM

LIDAR = CONFIG_DIR / 'lidar.yaml'
PERIOD = 0.05  # s: the control period of the paper's params files (20 Hz)
#: The states before robot_covered in the module's stop order.
EARLIER_STOPS = {State.IDLE, State.INVALID, State.NO_ODOMETRY, State.OBSTACLES_STALE}


def params(path=LOCAL_MINIMUM, **changes) -> dict:
    """Return the values of a params file with some changed ('__' stands for '.')."""
    values = load_params_file(str(path))
    values.update({name.replace('__', '.'): value for name, value in changes.items()})
    return values


def navigator(path=LOCAL_MINIMUM, goal=True, **changes) -> Navigator:
    """Return a Navigator as the node builds it; planning to the file's goal if ``goal``."""
    config, values, world = check_node_parameters(params(path, **changes))
    nav = Navigator(config, values, world)
    if goal:
        nav.set_goal(config.goal)
    return nav


def change(nav: Navigator, **changes) -> None:
    """Change parameters as the node does: check the whole set, then apply it."""
    changes = {name.replace('__', '.'): value for name, value in changes.items()}
    config, values, world = check_node_parameters({**nav.values, **changes}, start=False)
    nav.check_change(config, values, world, set(changes))
    nav.reconfigure(config, values, world, set(changes))


def run(nav: Navigator, ticks: int, now: float = 0.0, until=None) -> list:
    """Tick ``ticks`` times from ``now`` (one period apart); stop early when ``until(out)``."""
    outputs = []
    for i in range(ticks):
        outputs.append(nav.tick(now + i * PERIOD))
        if until is not None and until(outputs[-1]):
            break
    return outputs


def empty_scan():
    """Return a scan that saw nothing (the attributes of scan_obstacles.ScanObstacles)."""
    return SimpleNamespace(centers=np.zeros((0, 2)), radii=np.zeros(0),
                           segments=np.zeros((0, 2, 2)))


def stands_still(output) -> bool:
    """Return True for a zero command."""
    return output.twist.is_zero


# ------------------------------------------------------------------ the stop rules, in order
def test_without_a_goal_the_robot_is_idle_and_stands_still():
    nav = navigator(goal=False)
    start = nav.pose
    out = nav.tick(0.0)
    assert (out.state, out.reason) == (State.IDLE, 'no goal')
    assert stands_still(out) and nav.pose == start


def test_a_refused_first_goal_leaves_the_state_invalid_with_the_reason():
    nav = navigator(goal=False)
    with pytest.raises(InvalidWorldError, match='inside obstacle 0'):
        nav.set_goal([4.28, 4.96])
    out = nav.tick(0.0)
    assert out.state is State.INVALID and 'inside obstacle 0' in out.reason
    assert stands_still(out)


def test_a_refused_goal_keeps_the_current_goal():
    nav = navigator()
    run(nav, 3)
    with pytest.raises(InvalidWorldError, match='outside the workspace'):
        nav.set_goal([20.0, 0.0])
    np.testing.assert_array_equal(nav.goal, [6.5, 2.0])
    assert nav.tick(1.0).state is State.MOVING


def test_an_odometry_robot_waits_for_its_first_odometry_message():
    nav = navigator(robot__source='odometry')
    out = nav.tick(0.0)
    assert out.state is State.NO_ODOMETRY and 'first odometry' in out.reason
    assert stands_still(out)


def test_odometry_older_than_odom_timeout_stops_the_robot_until_it_resumes():
    nav = navigator(robot__source='odometry', odom_timeout=0.5)
    nav.set_odometry(Pose2D(2.0, 8.0), 0.0)
    assert nav.tick(0.5).state is State.MOVING
    out = nav.tick(0.51)
    assert out.state is State.NO_ODOMETRY and 'odom_timeout = 0.5 s' in out.reason
    assert stands_still(out)
    nav.set_odometry(Pose2D(2.0, 8.0), 0.6)
    assert nav.tick(0.6).state is State.MOVING


def test_a_refused_obstacle_message_stops_the_robot_until_a_usable_one_arrives():
    nav = navigator()
    run(nav, 3)
    nav.refuse_obstacles('obstacles: 2000 markers, more than max_obstacles = 1000', 1.0)
    out = nav.tick(1.0)
    assert out.state is State.OBSTACLES_STALE and 'max_obstacles' in out.reason
    assert stands_still(out)
    nav.set_markers([[-5.0, -5.0]], [1.0], 1.1)
    assert nav.tick(1.1).state is State.MOVING


def test_obstacle_messages_older_than_obstacle_timeout_stop_the_robot():
    nav = navigator(obstacle_timeout=1.0)
    nav.set_markers([[-5.0, -5.0]], [1.0], 0.0)
    assert nav.tick(1.0).state is State.MOVING
    out = nav.tick(1.01)
    assert out.state is State.OBSTACLES_STALE
    assert out.reason == 'no obstacles message for more than obstacle_timeout = 1 s'
    assert stands_still(out)
    nav.set_markers([[-5.0, -5.0]], [1.0], 1.02)
    assert nav.tick(1.02).state is State.MOVING


def test_the_obstacles_parameters_never_go_stale():
    nav = navigator(obstacle_timeout=1.0)
    assert nav.tick(100.0).state is State.MOVING


def test_with_the_scan_source_the_robot_waits_for_the_first_scan():
    nav = navigator(obstacle_sources=['markers', 'scan'])
    out = nav.tick(0.0)
    assert (out.state, out.reason) == (State.OBSTACLES_STALE, 'waiting for the first scan')
    nav.set_scan(empty_scan(), 0.0)
    assert nav.tick(0.0).state is State.MOVING


def test_a_scan_older_than_obstacle_timeout_stops_the_robot():
    nav = navigator(obstacle_sources=['scan'], obstacle_timeout=0.2)
    nav.set_scan(empty_scan(), 0.0)
    assert nav.tick(0.2).state is State.MOVING
    out = nav.tick(0.3)
    assert out.state is State.OBSTACLES_STALE
    assert out.reason == 'no scan for more than obstacle_timeout = 0.2 s'


def test_a_scan_point_on_the_robot_covers_it():
    nav = navigator(obstacle_sources=['scan'])
    scan = empty_scan()
    scan.segments = np.array([[[2.0, 8.0], [2.0, 8.0]]])
    nav.set_scan(scan, 0.0)
    out = nav.tick(0.0)
    assert out.state is State.ROBOT_COVERED
    assert 'within robot_radius of a scan point' in out.reason


@pytest.mark.parametrize('causes, first', [
    (('no goal', 'no odometry', 'refused'), State.IDLE),
    (('no odometry', 'refused', 'on robot'), State.NO_ODOMETRY),
    (('refused', 'on robot', 'on goal'), State.OBSTACLES_STALE),
    (('on robot', 'on goal'), State.ROBOT_COVERED),
    (('on goal',), State.GOAL_COVERED),
])
def test_of_several_causes_the_first_in_the_module_order_stops_the_robot(causes, first):
    nav = navigator(goal='no goal' not in causes,
                    robot__source='odometry' if 'no odometry' in causes else 'simulated')
    circles = [((-5.0, -5.0), 1.0)]
    if 'on robot' in causes:
        circles.append(((2.0, 8.0), 0.5))
    if 'on goal' in causes:
        circles.append(((6.5, 2.0), 0.3))
    nav.set_markers([c for c, _ in circles], [r for _, r in circles], 0.0)
    if 'refused' in causes:
        nav.refuse_obstacles('obstacles: truncated message', 0.0)
    out = nav.tick(0.0)
    assert out.state is first and out.reason and stands_still(out)


def test_an_obstacle_on_the_robot_stops_it_and_it_resumes_when_the_obstacle_moves_away():
    nav = navigator()
    run(nav, 5)
    rollout, here = nav.rollout, nav.pose
    nav.set_markers([[here.x + 0.2, here.y]], [0.5], 1.0)
    outs = run(nav, 3, 1.0)
    assert all(o.state is State.ROBOT_COVERED and stands_still(o) for o in outs)
    assert 'is inside obstacle 0' in outs[0].reason
    assert nav.pose == here
    nav.set_markers([[-5.0, -5.0]], [1.0], 2.0)
    out = nav.tick(2.0)
    assert out.state is State.MOVING and not stands_still(out)
    assert nav.rollout is rollout  # the same plan goes on


def test_an_obstacle_on_the_goal_stops_the_robot_short_and_it_resumes_when_it_leaves():
    nav = navigator()
    run(nav, 5)
    nav.set_markers([[6.5, 2.3]], [0.5], 1.0)
    out = nav.tick(1.0)
    assert out.state is State.GOAL_COVERED and stands_still(out)
    assert out.reason.startswith('the goal (6.500, 2.000) is inside obstacle 0')
    nav.set_markers([[-5.0, -5.0]], [1.0], 2.0)
    assert nav.tick(2.0).state is State.MOVING


def test_the_paper_local_minimum_is_reached_once_and_the_robot_then_holds_still():
    nav = navigator()
    outs = run(nav, 2000, until=lambda o: o.ended)
    assert outs[-1].state is State.REACHED and outs[-1].reason.startswith('goal reached')
    assert math.dist(nav.pose.position, (6.5, 2.0)) <= 0.05
    later = run(nav, 3, 200.0)
    assert all(o.state is State.REACHED and stands_still(o) and not o.ended for o in later)


def test_a_trapped_traditional_apf_ends_stuck_and_holds_still():
    nav = navigator(method='traditional')
    outs = run(nav, 2000, until=lambda o: o.ended)
    assert outs[-1].state is State.STUCK and 'trapped' in outs[-1].reason
    here = nav.pose
    assert stands_still(nav.tick(200.0)) and nav.pose == here


def test_an_obstacle_put_on_a_robot_that_reached_its_goal_covers_it():
    """robot_covered comes before reached in the stop order."""
    nav = navigator(GOAL_FAR)
    run(nav, 2000, until=lambda o: o.ended)
    here = nav.pose
    nav.set_markers([[here.x, here.y + 0.1]], [0.3], 100.0)
    assert nav.tick(100.0).state is State.ROBOT_COVERED


def test_an_ended_plan_keeps_its_own_reason_after_a_stop():
    nav = navigator(GOAL_FAR, obstacle_timeout=1.0)
    for i in range(2000):
        nav.set_markers([[-5.0, -5.0]], [1.0], i * PERIOD)
        reached = nav.tick(i * PERIOD)
        if reached.ended:
            break
    assert reached.state is State.REACHED
    assert nav.tick(1000.0).state is State.OBSTACLES_STALE
    nav.set_markers([[-5.0, -5.0]], [1.0], 1000.0)
    out = nav.tick(1000.0)
    assert (out.state, out.reason) == (State.REACHED, reached.reason)


def test_the_reason_names_a_new_goal():
    nav = navigator()
    run(nav, 3)
    nav.set_goal([-3.0, -3.0])
    assert nav.tick(1.0).reason == 'moving towards (-3.000, -3.000)'


def test_a_reason_prints_a_huge_odometry_coordinate_readably():
    nav = navigator(robot__source='odometry')
    nav.set_odometry(Pose2D(1e300, 2.0), 0.0)
    out = nav.tick(0.0)
    assert out.state is State.ROBOT_COVERED
    assert out.reason.startswith('the robot (1e+300, 2.000) is outside the workspace')
    assert len(out.reason) < 120


# ------------------------------------------------------------------ the stamp rule
PILLAR = (0.0, 0.0, 0.4)  # x, y, radius (m): on the straight line from the start to the goal


def pillar_drive(lag: float, time_source: str = 'stamp', seconds: float = 30.0) -> tuple:
    """
    Drive past a pillar seen by a 10 Hz lidar whose stamps are ``lag`` s old (20 Hz ticks).

    Return (last output, smallest body clearance from the real pillar, last scan refusal).
    """
    values = load_params_file(str(LIDAR))
    values.update({'start': [-3.5, -0.2], 'control_rate': 20.0, 'max_speed': 1.0,
                   'scan.time_source': time_source})
    config, values, world = check_node_parameters(values)
    nav = Navigator(config, values, world)
    nav.set_goal([3.5, 0.2])
    worst, refused = math.inf, None
    for i in range(int(seconds / PERIOD)):
        now = 1000.0 + i * PERIOD
        if i % 2 == 0:
            pose = nav.pose
            ranges = simulate_scan((pose.x, pose.y, pose.yaw), [PILLAR], (), 5.0, 360, 0.1,
                                   12.0)
            refused = nav.take_scan(ranges, -math.pi, 2 * math.pi / 360, 0.1, 12.0,
                                    now - lag, now) or refused
        out = nav.tick(now)
        body = math.dist(nav.pose.position, PILLAR[:2]) - PILLAR[2] - config.robot_radius
        worst = min(worst, body)
        if out.state.final:
            break
    return out, worst, refused


def test_a_scan_stamped_before_the_pose_history_is_refused_and_the_robot_waits():
    """The stamp rule: placed at the oldest pose, the pillar would be metres off (-0.5 m)."""
    out, worst, refused = pillar_drive(30.0)
    assert refused.startswith('scan: stamped 30.000 s before now, before the pose history')
    assert (out.state, out.reason) == (State.OBSTACLES_STALE, 'waiting for the first scan')
    assert worst > 0.0


def test_with_correct_stamps_or_the_receive_time_the_robot_passes_the_pillar():
    for lag, source in ((0.0, 'stamp'), (30.0, 'receive')):
        out, worst, refused = pillar_drive(lag, source)
        assert out.state is State.REACHED and refused is None
        assert worst > 0.0


def test_a_scan_refused_after_good_ones_stops_the_robot_after_obstacle_timeout():
    nav = navigator(obstacle_sources=['scan'], obstacle_timeout=0.2)
    assert nav.take_scan([], 0.0, 0.01, 0.1, 10.0, 0.0, 0.0) is None
    assert nav.tick(0.05).state is State.MOVING
    refused = nav.take_scan([], 0.0, 0.01, 0.1, 10.0, 0.3, 0.1)  # 0.2 s in the future
    assert refused == 'scan: stamped 0.200 s after now (the future): scan unused'
    assert nav.tick(0.2).state is State.MOVING
    out = nav.tick(0.25)
    assert (out.state, out.reason) == (State.OBSTACLES_STALE,
                                       'no scan for more than obstacle_timeout = 0.2 s')


def test_a_scan_within_the_stamp_tolerance_of_now_or_the_history_is_placed():
    nav = navigator(obstacle_sources=['scan'])
    nav.tick(10.0)
    assert nav.take_scan([], 0.0, 0.01, 0.1, 10.0, 10.0 + STAMP_TOLERANCE, 10.0) is None
    assert nav.take_scan([], 0.0, 0.01, 0.1, 10.0, 10.0 - STAMP_TOLERANCE, 10.0) is None
    assert nav.take_scan([], 0.0, 0.01, 0.1, 10.0, 10.0 - 2 * STAMP_TOLERANCE, 10.0)


def test_a_scan_is_placed_at_the_odometry_pose_of_its_stamp():
    nav = navigator(obstacle_sources=['scan'], robot__source='odometry')
    for i in range(11):
        assert nav.set_odometry(Pose2D(0.1 * i, 0.0), 0.1 * i + 0.01, 0.1 * i) is None
    pose = nav.pose_at(0.55, 1.02)
    assert (pose.x, pose.y) == pytest.approx((0.55, 0.0))
    with pytest.raises(StampError, match='before the pose history'):
        nav.pose_at(-0.1, 1.02)


def test_odometry_stamped_by_another_clock_places_no_scan():
    """The odometry stamp rule: its stamp keys the pose history, which places the scans."""
    nav = navigator(obstacle_sources=['scan'], robot__source='odometry', odom_timeout=0.5)
    assert nav.set_odometry(Pose2D(2.0, 8.0), 100.0, 99.9) is None
    why = nav.set_odometry(Pose2D(2.0, 8.0), 100.1, 30.0)  # a clock since boot
    assert why.startswith('odom: stamped 70.100 s (more than odom_timeout = 0.5 s) before')
    assert nav.take_scan([], 0.0, 0.01, 0.1, 10.0, 100.1, 100.1).endswith(
        'no pose is kept yet: scan unused')
    assert nav.tick(100.1).state is State.OBSTACLES_STALE  # the robot itself keeps its pose
    assert 'after its receipt' in nav.set_odometry(Pose2D(2.0, 8.0), 100.2, 101.0)


def test_odometry_of_another_clock_with_the_receive_time_places_scans():
    nav = navigator(obstacle_sources=['scan'], robot__source='odometry',
                    scan__time_source='receive')
    assert nav.set_odometry(Pose2D(2.0, 8.0), 100.0, 30.0) is None
    assert nav.take_scan([], 0.0, 0.01, 0.1, 10.0, 5.0, 100.0) is None
    assert nav.tick(100.0).state is State.MOVING


def test_without_the_scan_source_odometry_stamps_are_not_judged():
    nav = navigator(robot__source='odometry')
    assert nav.set_odometry(Pose2D(2.0, 8.0), 100.0, 30.0) is None
    assert nav.tick(100.0).state is State.MOVING


# ------------------------------------------------------------------ parameter changes
def test_a_world_change_goes_on_with_the_plan_and_keeps_its_counters():
    nav = navigator()
    run(nav, 300, until=lambda o: o.state is State.ESCAPING)
    run(nav, 5, 20.0)
    planner, rollout = nav.rollout.planner, nav.rollout
    before = (planner.mode, planner.switches, planner.steps, rollout.length)
    change(nav, obstacles__x=[4.28, 5.30, 2.66, 7.38, -6.0],
           obstacles__y=[4.96, 6.35, 4.37, 3.76, -6.0],
           obstacles__radius=[0.8, 0.8, 0.8, 0.8, 1.0])
    assert nav.world.num_obstacles == 5
    assert nav.rollout is rollout
    assert (planner.mode, planner.switches, planner.steps, rollout.length) == before
    assert before[0] is Mode.NAVIGATION_FUNCTION
    assert nav.tick(30.0).state is State.ESCAPING


def test_a_max_speed_change_goes_on_with_the_plan_at_the_new_step():
    nav = navigator(GOAL_FAR)
    run(nav, 5)
    rollout = nav.rollout
    change(nav, max_speed=0.5)
    out = nav.tick(1.0)
    assert nav.rollout is rollout
    assert math.hypot(out.twist.linear_x, out.twist.linear_y) == pytest.approx(0.5)


def test_a_method_change_replans_from_where_the_robot_is():
    nav = navigator()
    run(nav, 10)
    here = nav.pose.position
    change(nav, method='traditional')
    assert nav.rollout is None
    nav.tick(1.0)
    assert nav.rollout.planner.method == 'traditional'
    assert nav.rollout.points[0] == here and nav.rollout.planner.steps == 1


def test_an_empty_goal_parameter_clears_the_goal():
    nav = navigator()
    run(nav, 3)
    change(nav, goal=[6.5, 2.0])
    change(nav, goal=[])
    out = nav.tick(1.0)
    assert nav.goal is None and (out.state, out.reason) == (State.IDLE, 'no goal')
    assert stands_still(out)


def test_a_goal_parameter_starts_a_plan_to_it():
    nav = navigator(goal=False)
    change(nav, goal=[-3.0, -3.0])
    np.testing.assert_array_equal(nav.goal, [-3.0, -3.0])
    assert nav.tick(0.0).reason == 'moving towards (-3.000, -3.000)'


def test_a_goal_parameter_is_checked_in_the_world_of_the_same_change():
    """The goal moves to where an obstacle was, and the obstacles move away, in one change."""
    nav = navigator()
    change(nav, goal=[4.28, 4.96], obstacles__x=[-6.0], obstacles__y=[-6.0],
           obstacles__radius=[1.0])
    np.testing.assert_array_equal(nav.goal, [4.28, 4.96])
    assert nav.world.num_obstacles == 1 and nav.free_space.is_free(4.28, 4.96)


def test_an_obstacles_parameter_change_replaces_the_markers():
    nav = navigator()
    nav.set_markers([[-5.0, -5.0], [5.0, -5.0]], [1.0, 1.0], 0.0)
    change(nav, obstacles__x=[-6.0], obstacles__y=[6.0], obstacles__radius=[0.5])
    centers, radii = nav.circles()
    np.testing.assert_array_equal(centers, [[-6.0, 6.0]])
    np.testing.assert_array_equal(radii, [0.5])
    assert nav.world.num_obstacles == 1


def test_markers_replace_the_obstacles_parameters():
    nav = navigator()
    nav.set_markers([[-5.0, -5.0]], [1.0], 0.0)
    np.testing.assert_array_equal(nav.circles()[0], [[-5.0, -5.0]])


def test_a_robot_radius_that_would_touch_the_robot_is_refused():
    nav = navigator(GOAL_FAR)
    nav.set_markers([[2.0, 7.6]], [0.3], 0.0)
    with pytest.raises(InvalidWorldError, match='robot position'):
        change(nav, robot_radius=0.15)
    assert nav.config.robot_radius == 0.0


def test_an_output_parameter_change_leaves_the_world_and_the_plan_alone():
    nav = navigator()
    run(nav, 3)
    version, rollout = nav.world_version, nav.rollout
    change(nav, path_max_poses=10)
    assert nav.world_version == version and nav.rollout is rollout


# ------------------------------------------------------------------ teleport
def test_a_teleport_restarts_the_path_at_the_new_point():
    nav = navigator()
    run(nav, 20)
    nav.teleport(Pose2D(-3.0, 3.0))
    run(nav, 2, 10.0)
    assert nav.rollout.points[0] == (-3.0, 3.0) and len(nav.rollout.points) == 2
    assert nav.rollout.length == pytest.approx(0.05)


def test_a_teleport_away_from_the_goal_is_not_a_detour():
    """The trap window restarts: pre-teleport positions would make the jump back a detour."""
    nav = navigator(GOAL_FAR)
    run(nav, 20)
    here, goal = np.array(nav.pose.position), nav.goal
    back = here + (here - goal) / np.linalg.norm(here - goal)
    nav.teleport(Pose2D(*back))
    outs = run(nav, 40, 10.0)
    assert all(o.state is State.MOVING for o in outs)


def test_a_teleport_mid_escape_starts_a_new_trap_window():
    nav = navigator()
    run(nav, 300, until=lambda o: o.state is State.ESCAPING)
    run(nav, 5, 20.0)
    nav.teleport(Pose2D(-4.0, 6.0))
    run(nav, 3, 30.0)
    planner = nav.rollout.planner
    window = [(x, y) for x, y, _ in planner._monitor._window]
    assert planner.mode is Mode.NAVIGATION_FUNCTION and nav.state is State.ESCAPING
    # the planner steps from the plan's head, which the simulated robot lands on (rounding)
    assert window and np.allclose(window, nav.rollout.points[:len(window)], rtol=0, atol=1e-9)
    assert window[0] == (-4.0, 6.0)


def test_the_first_step_after_a_teleport_descends_from_the_new_point():
    """No bisector across the jump: the previous direction belongs to the old place."""
    nav = navigator(GOAL_FAR)
    nav.set_markers([], [], 0.0)
    last = run(nav, 5)[-1].twist
    heading = math.atan2(last.linear_y, last.linear_x) + math.radians(120.0)
    goal = np.array([5.5, 2.0])
    point = goal - 3.0 * np.array([math.cos(heading), math.sin(heading)])
    nav.teleport(Pose2D(*point))  # to where the descent turns 120 degrees from the last step
    out = nav.tick(1.0)
    direction = np.array([out.twist.linear_x, out.twist.linear_y])
    towards = (goal - point) / np.linalg.norm(goal - point)
    assert direction / np.linalg.norm(direction) @ towards == pytest.approx(1.0)


def test_a_teleport_into_an_obstacle_is_refused_and_the_robot_kept():
    nav = navigator()
    run(nav, 3)
    here = nav.pose
    with pytest.raises(InvalidWorldError, match='initialpose .* inside obstacle 1'):
        nav.teleport(Pose2D(5.3, 6.35))
    assert nav.pose == here


def test_a_teleport_after_the_goal_was_reached_plans_to_it_again():
    nav = navigator(GOAL_FAR)
    run(nav, 2000, until=lambda o: o.ended)
    nav.teleport(Pose2D(-3.0, 3.0))
    out = nav.tick(100.0)
    assert out.state is State.MOVING and nav.rollout.points[0] == (-3.0, 3.0)


def test_an_odometry_robot_cannot_be_teleported():
    nav = navigator(robot__source='odometry')
    with pytest.raises(InvalidWorldError, match='not simulated'):
        nav.teleport(Pose2D(0.0, 0.0))


# ------------------------------------------------------------------ any sequence of inputs
COORDINATE = st.floats(-11.0, 11.0, allow_nan=False)
POINTS = st.tuples(COORDINATE, COORDINATE)
#: A circle across the workspace boundary (radius 10 about the origin).
STRADDLING = st.builds(lambda angle, distance, r: (distance * math.cos(angle),
                                                   distance * math.sin(angle), r),
                       st.floats(-math.pi, math.pi), st.floats(9.0, 11.0),
                       st.floats(0.5, 2.0))
CIRCLES = st.lists(st.tuples(COORDINATE, COORDINATE, st.floats(0.05, 3.0)) | STRADDLING,
                   max_size=6)


class NavigatorMachine(RuleBasedStateMachine):
    """The node's inputs in any order; the invariants of the module after every tick."""

    @initialize(world=st.sampled_from([LOCAL_MINIMUM, GOAL_FAR]),
                kinematics=st.sampled_from(['holonomic', 'differential']),
                source=st.sampled_from(['simulated', 'odometry']),
                timeout=st.sampled_from([0.0, 1.0]))
    def start(self, world, kinematics, source, timeout):
        self.nav = navigator(world, robot__kinematics=kinematics, robot__source=source,
                             obstacle_timeout=timeout, odom_timeout=0.5, max_steps=3000)
        config = self.nav.config
        self.plant = SimulatedPlant(Pose2D(*config.start)) if source == 'odometry' else None
        self.odometry_live = True
        self.now = 0.0
        self.markers = None  # the newest markers message, if it replaced obstacles.*

    # ---- what the test knows independently of the Navigator
    @property
    def robot(self) -> Pose2D:
        return self.plant.pose if self.plant is not None else self.nav.pose

    def free_space(self) -> FreeSpace:
        """Return the real free space of the newest data, from the test's own copy."""
        config = self.nav.config
        if self.markers is None:
            centers = np.column_stack([config.obstacles_x, config.obstacles_y])
            radii = config.obstacles_radius
        else:
            centers, radii = self.markers
        return FreeSpace(config.workspace_center, config.workspace_radius, centers, radii,
                         config.robot_radius)

    # ---- inputs
    @rule(point=POINTS | st.sampled_from([(4.28, 4.96), (6.5, 2.0), (5.5, 2.0), (10.0, 0.0)]))
    def set_goal(self, point):
        free = self.free_space().is_free(*point)
        try:
            self.nav.set_goal(point)
        except InvalidWorldError:
            assert not free
        else:
            assert free

    @rule(offset=st.tuples(st.floats(-1.0, 1.0), st.floats(-1.0, 1.0)))
    def set_a_goal_near_the_robot(self, offset):
        self.set_goal((self.robot.x + offset[0], self.robot.y + offset[1]))

    @rule(circles=CIRCLES)
    def set_markers(self, circles):
        self._send(circles)

    @rule(offset=st.tuples(st.floats(-0.3, 0.3), st.floats(-0.3, 0.3)),
          radius=st.floats(0.05, 1.0), others=CIRCLES)
    def cover_the_robot(self, offset, radius, others):
        robot = self.robot
        self._send([(robot.x + offset[0], robot.y + offset[1], radius)] + others)

    @rule(gap=st.floats(0.0, 0.2), angle=st.floats(-math.pi, math.pi),
          radius=st.floats(0.1, 1.0))
    def put_an_obstacle_beside_the_robot(self, gap, angle, radius):
        robot, reach = self.robot, radius + self.nav.config.robot_radius + gap
        self._send([(robot.x + reach * math.cos(angle), robot.y + reach * math.sin(angle),
                     radius)])

    @precondition(lambda self: self.markers is not None and len(self.markers[1]))
    @rule(step=st.floats(0.005, 0.3))
    def move_the_markers_towards_the_robot(self, step):
        centers, radii = self.markers
        towards = np.array(self.robot.position) - centers
        distance = np.maximum(np.hypot(*towards.T), 1e-9)[:, None]
        centers = centers + step * towards / distance
        self._send([(x, y, r) for (x, y), r in zip(centers, radii)])

    def _send(self, circles):
        centers = np.array([c[:2] for c in circles], dtype=float).reshape(-1, 2)
        radii = np.array([c[2] for c in circles], dtype=float)
        self.nav.set_markers(centers, radii, self.now)
        self.markers = (centers, radii)

    @rule()
    def refuse_obstacles(self):
        self.nav.refuse_obstacles('obstacles: truncated message', self.now)

    @rule(point=POINTS, yaw=st.floats(-math.pi, math.pi))
    def teleport(self, point, yaw):
        free = self.free_space().is_free(*point)
        before = self.robot
        try:
            self.nav.teleport(Pose2D(point[0], point[1], yaw))
        except InvalidWorldError:
            assert self.plant is not None or not free
            assert self.robot == before
        else:
            assert self.plant is None and free
            assert self.robot == Pose2D(point[0], point[1], yaw)

    @precondition(lambda self: self.plant is not None)
    @rule(live=st.booleans())
    def odometry_goes_silent_or_resumes(self, live):
        if self.odometry_live and not live:  # the last message: where the robot stays
            self.nav.set_odometry(self.plant.pose, self.now)
        self.odometry_live = live

    @rule(name=st.sampled_from(['max_speed', 'method', 'robot_radius', 'goal']), data=st.data())
    def reconfigure(self, name, data):
        value = data.draw({
            'max_speed': st.floats(0.2, 2.0),
            'method': st.sampled_from(['traditional', 'improved', 'hybrid']),
            'robot_radius': st.floats(0.0, 0.4),
            'goal': st.just([]) | st.lists(COORDINATE, min_size=2, max_size=2)}[name])
        try:
            change(self.nav, **{name: value})
        except (ParameterError, InvalidWorldError):
            pass  # refused as the node refuses it (the goal: logged, the old one kept)

    @rule(ticks=st.integers(1, 150), gap=st.sampled_from([PERIOD, PERIOD, PERIOD, 0.3, 2.0]))
    def tick(self, ticks, gap):
        self.now += gap - PERIOD
        for _ in range(ticks):
            self.now += PERIOD
            self._tick()

    @rule()
    def tick_until_the_robot_stops(self):
        for _ in range(400):
            self.now += PERIOD
            if not self._tick().state.drives:
                break

    def _tick(self):
        nav, plant = self.nav, self.plant
        if plant is not None and self.odometry_live:
            nav.set_odometry(plant.pose, self.now)
        free = self.free_space()
        before = self.robot
        out = nav.tick(self.now)
        if plant is not None and self.odometry_live:
            plant.apply(out.twist, nav.config.period)  # a silent robot stands still
        after = self.robot
        twist = (out.twist.linear_x, out.twist.linear_y, out.twist.angular_z)
        assert all(math.isfinite(v) for v in twist), out
        assert out.reason, out
        assert out.state.drives or out.twist.is_zero, out
        assert free.boundary_clearance(after.x, after.y) > 0.0, (after, out)
        here, there = free.clearance(before.x, before.y), free.clearance(after.x, after.y)
        if after != before:  # in contact, the robot may only move out
            assert there > 0.0 or there > here, 'the robot moved into an obstacle'
        radius = nav.config.robot_radius
        if here < -0.5 * radius or (radius == 0.0 and here < 0.0):  # covered: it stays
            assert out.state in EARLIER_STOPS | {State.ROBOT_COVERED}, out
            assert out.twist.is_zero and after == before
        if out.state is State.ROBOT_COVERED:
            assert there <= 0.0 or nav.world.clearance(np.array(after.position)) <= 0.0
        if out.state is State.REACHED:
            assert math.dist(after.position, nav.goal) <= nav.config.goal_tolerance
        if out.state is State.NO_ODOMETRY:
            assert plant is not None
        return out

    @invariant()
    def the_state_has_a_reason(self):
        assert self.nav.reason


NavigatorMachine.TestCase.settings = settings(
    derandomize=True, deadline=None, max_examples=100, stateful_step_count=25,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
test_navigator_machine = NavigatorMachine.TestCase


def test_a_teleport_beside_merged_obstacles_rebuilds_the_planner_world_around_the_robot():
    # Two markers 0.4 m apart, grown by 0.3 m, merge; the robot is then teleported into the
    # merged circle but off both real markers: the planner's belief must give way.
    nav = navigator(goal=False, robot_radius=0.3, obstacles__x=[], obstacles__y=[],
                    obstacles__radius=[])
    nav.set_markers([[0.0, 0.0], [2.4, 0.0]], [1.0, 1.0], 0.0)
    nav.teleport(Pose2D(1.2, 1.5))
    nav.set_goal([-5.0, 5.0])
    nav.set_markers([[0.0, 0.0], [2.4, 0.0]], [1.0, 1.0], 0.0)  # re-sent unchanged
    output = nav.tick(0.0)
    assert output.state is not State.ROBOT_COVERED, output.reason
