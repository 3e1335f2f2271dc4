# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Topic-level integration tests of the installed planner_node.

Each test runs the node as a subprocess with a params file and drives it from a probe node
over its topics, parameter services and lifecycle services.  The tests run the control loop
fast (400 Hz at 20 m/s: the same 0.05 m step as the paper's 20 Hz at 1 m/s).
"""

import json
import math

from geometry_msgs.msg import TwistStamped
from lifecycle_msgs.msg import Transition
import pytest
from visualization_msgs.msg import Marker

from apf_planner.offline.plan_path import main as plan_path
from ros_harness import FAST, norm, Probe, write_params
from scenarios import GOAL_FAR, GOAL_NEAR_OBSTACLE, LOCAL_MINIMUM

PAPER_OBSTACLES = [(4.28, 4.96, 0.8), (5.3, 6.35, 0.8), (2.66, 4.37, 0.8), (7.38, 3.76, 0.8)]


pytestmark = pytest.mark.usefixtures('ros_context')


def latest_obstacle_ids(probe):
    """Return the obstacle marker ids of the latest array that carried the world."""
    for array in reversed(probe.markers):
        ids = {m.id for m in array.markers if m.ns == 'obstacles' and m.action == Marker.ADD}
        if ids:
            return ids
    return set()


def final_point(probe):
    pose = probe.paths[-1].poses[-1].pose.position
    return pose.x, pose.y


# ----------------------------------------------------------------- the paper's worlds
def start_idle_then_send_goal(start_node, world, fast_params, goal, *ros_args):
    """Start the node without a goal, so that the probe sees every state, then send one."""
    node, probe = start_node('--params-file', world, '--params-file', fast_params,
                             '-p', 'goal:=[]', *ros_args)
    probe.wait_state('idle')
    probe.send_goal(*goal)
    return node, probe


def test_goal_far_from_obstacles_is_reached_with_moving_then_reached(start_node, fast_params):
    node, probe = start_idle_then_send_goal(start_node, GOAL_FAR, fast_params, (5.5, 2.0))
    probe.wait_state('reached')
    assert probe.states[-2:] == ['moving', 'reached']
    assert 'escaping' not in probe.states


def test_local_minimum_state_sequence_moving_escaping_reached(start_node, fast_params):
    node, probe = start_idle_then_send_goal(start_node, LOCAL_MINIMUM, fast_params, (6.5, 2.0))
    probe.wait_state('reached')
    states = probe.states
    assert states[:2] == ['idle', 'moving']
    assert states.index('moving') < states.index('escaping') < len(states) - 1
    assert states[-1] == 'reached'
    node.wait_for_output(r'goal \(6\.500, 2\.000\) reached: \d+ steps, path length [\d.]+ m, '
                         r'1 switches, k = \d+')


def test_goal_near_obstacle_traditional_reports_stuck_and_stops(start_node, fast_params):
    node, probe = start_idle_then_send_goal(start_node, GOAL_NEAR_OBSTACLE, fast_params,
                                            (6.5, 2.0), '-p', 'method:=traditional')
    probe.wait_state('stuck')
    probe.spin_until(lambda: probe.cmd_vel and norm(probe.cmd_vel[-1]) == 0.0)
    probe.spin_until(lambda: probe.paths and math.dist(final_point(probe), (6.4, 1.8)) < 0.06,
                     what='the path ending near (6.4, 1.8)')


def test_node_path_equals_plan_path_point_for_point(start_node, fast_params, capsys):
    node, probe = start_node('--params-file', LOCAL_MINIMUM, '--params-file', fast_params)
    probe.wait_state('reached')
    assert plan_path(['--params-file', str(LOCAL_MINIMUM), '--params-file', str(fast_params),
                      '--json']) == 0
    expected = json.loads(capsys.readouterr().out)['path']
    probe.spin_until(lambda: probe.paths and len(probe.paths[-1].poses) == len(expected),
                     what='the complete path')
    published = [[p.pose.position.x, p.pose.position.y] for p in probe.paths[-1].poses]
    assert published == expected


# ----------------------------------------------------------------- outputs
def test_cmd_vel_is_zero_after_reaching_the_goal(start_node, fast_params):
    node, probe = start_idle_then_send_goal(start_node, GOAL_FAR, fast_params, (5.5, 2.0))
    probe.wait_state('reached')
    probe.spin_until(lambda: probe.cmd_vel and norm(probe.cmd_vel[-1]) == 0.0)
    assert max(norm(t) for t in probe.cmd_vel) == pytest.approx(20.0)


def test_path_grows_and_stays_bounded(start_node, tmp_path):
    params = write_params(tmp_path, **FAST, path_max_poses='50')
    node, probe = start_idle_then_send_goal(start_node, LOCAL_MINIMUM, params, (6.5, 2.0))
    probe.wait_state('reached')
    probe.spin_until(lambda: len(probe.paths) > 3)
    lengths = [len(p.poses) for p in probe.paths]
    assert max(lengths) <= 50
    assert lengths[0] < max(lengths)
    last = probe.paths[-1].poses
    assert (last[0].pose.position.x, last[0].pose.position.y) == (2.0, 8.0)


def test_markers_have_the_expected_namespaces_and_types(start_node, fast_params):
    node, probe = start_node('--params-file', GOAL_FAR, '--params-file', fast_params)
    probe.wait_state('reached')
    expected = {('obstacles', Marker.CYLINDER), ('influence', Marker.CYLINDER),
                ('workspace', Marker.LINE_STRIP), ('goal', Marker.SPHERE),
                ('robot', Marker.SPHERE), ('forces', Marker.ARROW),
                ('mode', Marker.TEXT_VIEW_FACING)}

    def kinds():
        return {(m.ns, m.type) for array in probe.markers for m in array.markers
                if m.action == Marker.ADD}
    # the world's markers are latched, the moving parts' come at the visualization rate:
    # a probe that joins after the goal was reached may see the world's first
    probe.spin_until(lambda: expected <= kinds(), what=f'the markers {sorted(expected)}')
    assert latest_obstacle_ids(probe) == {0, 1, 2}


def test_markers_of_removed_obstacles_are_deleted(start_node, fast_params):
    node, probe = start_node('--params-file', GOAL_FAR, '--params-file', fast_params)
    probe.spin_until(lambda: probe.markers)
    probe.send_obstacles([(1.4, 5.0, 0.8)])
    probe.spin_until(lambda: any(m.action == Marker.DELETE and m.ns == 'obstacles' and m.id == 2
                                 for array in probe.markers for m in array.markers),
                     what='a DELETE marker for obstacle 2')


def test_odom_follows_the_simulated_robot(start_node, fast_params):
    node, probe = start_node('--params-file', GOAL_FAR, '--params-file', fast_params)
    probe.wait_state('reached')
    probe.spin_until(lambda: probe.odom and math.dist(
        (probe.odom[-1].pose.pose.position.x, probe.odom[-1].pose.pose.position.y),
        (5.5, 2.0)) <= 0.05, what='odom at the goal')
    assert probe.odom[-1].header.frame_id == 'map'


def test_stamped_cmd_vel_when_enabled(start_node, fast_params):
    node, probe = start_node('--params-file', GOAL_FAR, '--params-file', fast_params,
                             '-p', 'enable_stamped_cmd_vel:=true', '-p', 'goal:=[]',
                             cmd_vel_type=TwistStamped)
    probe.wait_state('idle')
    probe.send_goal(5.5, 2.0)
    probe.wait_state('reached')
    probe.spin_until(lambda: probe.cmd_vel and norm(probe.cmd_vel[-1].twist) == 0.0)
    assert probe.cmd_vel[0].header.frame_id == 'base_link'
    assert max(norm(t.twist) for t in probe.cmd_vel) == pytest.approx(20.0)


# ----------------------------------------------------------------- goals and obstacles
def test_goal_pose_starts_a_plan_and_a_new_goal_replaces_it(start_node, fast_params):
    node, probe = start_node('--params-file', LOCAL_MINIMUM, '--params-file', fast_params,
                             '-p', 'goal:=[]')
    probe.wait_state('idle')
    probe.send_goal(-2.0, 6.0)
    probe.wait_state('reached')
    probe.send_goal(-4.0, -2.0)
    probe.spin_until(lambda: probe.states[-1] == 'reached' and probe.paths and math.dist(
        final_point(probe), (-4.0, -2.0)) <= 0.05, what='the second goal reached')
    first = probe.paths[-1].poses[0].pose.position
    assert math.dist((first.x, first.y), (-2.0, 6.0)) <= 0.05


def test_latched_obstacles_published_before_the_node_started_are_used(start_node, fast_params):
    probe = Probe()
    try:
        probe.send_obstacles([(4.0, 0.0, 1.0)])
        node, watcher = start_node('--params-file', fast_params, '-p', 'start:=[0.0, 0.0]')
        node.wait_for_output(r'obstacles: 1 received')
        watcher.send_goal(7.0, 0.0)
        node.wait_for_output(r'reached: ')
        watcher.wait_state('reached')
        assert min(math.dist((p.pose.position.x, p.pose.position.y), (4.0, 0.0))
                   for p in watcher.paths[-1].poses) > 1.0
    finally:
        probe.destroy()


def test_delete_all_marker_clears_the_obstacles(start_node, fast_params):
    node, probe = start_node('--params-file', fast_params)
    probe.send_obstacles([], delete_all_first=True)
    node.wait_for_output(r'obstacles: 0 received')


@pytest.mark.parametrize('goal,frame,expected', [
    ((math.nan, 1.0), 'map', r'goal rejected: goal_pose: position \(nan, 1.0\) is not finite'),
    ((math.inf, 1.0), 'map', r'goal rejected: goal_pose: position \(inf, 1.0\) is not finite'),
    ((12.0, 0.0), 'map', r'goal rejected: goal_pose \(12, 0\) is outside the workspace'),
    ((4.28, 4.96), 'map', r'goal rejected: goal_pose \(4.28, 4.96\) is inside obstacle 0'),
    ((1.0, 1.0), 'odom', r"goal rejected: goal_pose: frame_id 'odom' is not 'map'"),
])
def test_a_bad_goal_is_rejected_and_the_current_goal_kept(start_node, fast_params, goal, frame,
                                                          expected):
    node, probe = start_node('--params-file', fast_params, '-p', 'goal:=[-5.0, -5.0]',
                             '-p', 'control_rate:=20.0', '-p', 'max_speed:=1.0')
    probe.wait_state('moving')
    probe.send_goal(*goal, frame_id=frame)
    node.wait_for_output(expected + r'.*; current goal \(-5.000, -5.000\) kept')
    assert probe.states[-1] == 'moving'


def test_a_bad_goal_without_a_current_goal_gives_state_invalid_and_zero_cmd_vel(
        start_node, fast_params):
    node, probe = start_node('--params-file', fast_params)
    probe.wait_state('idle')
    probe.send_goal(4.28, 4.96)
    probe.wait_state('invalid')
    node.wait_for_output('no valid goal')
    probe.spin_until(lambda: probe.cmd_vel and norm(probe.cmd_vel[-1]) == 0.0)


@pytest.mark.parametrize('bad,kwargs,expected', [
    ((0.0, 0.0, 0.0), {}, r'scale.x 0.0 must be a positive finite diameter'),
    ((0.0, 0.0, -1.0), {}, r'scale.x -2.0 must be a positive finite diameter'),
    ((0.0, 0.0, math.nan), {}, r'scale.x nan must be a positive finite diameter'),
    ((math.nan, 0.0, 1.0), {}, r'position \(nan, 0.0\) is not finite'),
    ((0.0, 0.0, 1.0), {'frame_id': 'odom'}, r"frame_id 'odom' is not 'map'"),
    ((0.0, 0.0, 1.0), {'marker_type': Marker.CUBE}, r'unsupported marker type 1'),
])
def test_a_bad_marker_is_dropped_alone_and_the_rest_of_the_message_used(
        start_node, fast_params, bad, kwargs, expected):
    node, probe = start_node('--params-file', LOCAL_MINIMUM, '--params-file', fast_params,
                             '-p', 'control_rate:=20.0', '-p', 'max_speed:=1.0')
    probe.wait_state('moving')
    probe.send_obstacles([(-5.0, 0.0, 0.5), bad, (-5.0, -3.0, 0.5)], bad_index=1, **kwargs)
    node.wait_for_output(r'obstacles: marker 1 .*' + expected + r'.*dropped, the other '
                         r'markers used')
    node.wait_for_output(r'obstacles: 2 received \(2 in the planning world\)')
    probe.spin_until(lambda: latest_obstacle_ids(probe) == {0, 1}, what='two obstacles drawn')


def test_more_markers_than_max_obstacles_are_refused_and_the_robot_stops(
        start_node, fast_params):
    node, probe = start_node('--params-file', LOCAL_MINIMUM, '--params-file', fast_params,
                             '-p', 'max_obstacles:=2', '-p', 'control_rate:=20.0',
                             '-p', 'max_speed:=1.0')
    probe.wait_state('moving')
    probe.send_obstacles([(-5.0, 0.0, 0.3), (-3.0, 0.0, 0.3), (-1.0, 0.0, 0.3)])
    node.wait_for_output(r'3 markers, more than max_obstacles = 2: message refused')
    probe.wait_state('obstacles_stale')
    probe.spin_until(lambda: probe.cmd_vel and norm(probe.cmd_vel[-1]) == 0.0)
    probe.send_obstacles([(-5.0, 0.0, 0.3)])
    probe.wait_state('moving')


def test_overlapping_obstacles_are_merged_into_one(start_node, fast_params):
    node, probe = start_node('--params-file', LOCAL_MINIMUM, '--params-file', fast_params,
                             '-p', 'control_rate:=20.0', '-p', 'max_speed:=1.0')
    probe.wait_state('moving')
    probe.send_obstacles([(-3.0, -3.0, 1.0), (-1.5, -3.0, 1.0)])
    node.wait_for_output(r'obstacles: 2 received \(1 in the planning world\)')
    assert probe.states[-1] == 'moving'


def test_an_obstacle_outside_the_workspace_is_ignored(start_node, fast_params):
    node, probe = start_node('--params-file', LOCAL_MINIMUM, '--params-file', fast_params,
                             '-p', 'control_rate:=20.0', '-p', 'max_speed:=1.0')
    probe.wait_state('moving')
    probe.send_obstacles([(14.0, 0.0, 1.0), (-3.0, -3.0, 1.0)])
    node.wait_for_output(r'obstacles: 2 received \(1 in the planning world\)')


def test_an_obstacle_on_the_robot_stops_it_and_it_resumes_when_free(start_node, fast_params):
    # slow enough that a probe that joined late still finds the robot moving before its trap
    node, probe = start_node('--params-file', LOCAL_MINIMUM, '--params-file', fast_params,
                             '-p', 'control_rate:=20.0', '-p', 'max_speed:=0.2')
    probe.wait_state('moving')
    probe.spin_until(lambda: probe.odom, what='odometry')
    position = probe.odom[-1].pose.pose.position
    probe.send_obstacles([(position.x, position.y, 0.5)])
    probe.wait_state('robot_covered')
    node.wait_for_output(r'the robot \(.*\) is inside obstacle 0')
    probe.spin_until(lambda: probe.cmd_vel and norm(probe.cmd_vel[-1]) == 0.0)
    probe.send_obstacles([(-5.0, -5.0, 0.5)])
    probe.wait_state('moving')


def test_an_obstacle_on_the_goal_stops_the_robot_short(start_node, fast_params):
    # a TurtleBot's speed: the robot is still far from the goal when a probe that joined
    # late sends the obstacle (the same plan as at 1 m/s: the planner's step is a length)
    node, probe = start_node('--params-file', LOCAL_MINIMUM, '--params-file', fast_params,
                             '-p', 'control_rate:=20.0', '-p', 'max_speed:=0.25')
    probe.wait_state('moving')
    probe.send_obstacles([(6.5, 2.0, 0.5)])
    probe.wait_state('goal_covered')
    node.wait_for_output(r'the goal \(6.500, 2.000\) is inside obstacle 0')
    probe.spin_until(lambda: probe.cmd_vel and norm(probe.cmd_vel[-1]) == 0.0)


def test_teleport_moves_the_robot(start_node, fast_params):
    node, probe = start_node('--params-file', fast_params)
    probe.wait_state('idle')
    probe.teleport(-3.0, -3.0)
    node.wait_for_output(r'robot teleported to \(-3.000, -3.000\)')
    probe.spin_until(lambda: probe.odom and probe.odom[-1].pose.pose.position.x == -3.0)


def test_teleport_into_an_obstacle_is_rejected(start_node, fast_params):
    node, probe = start_node('--params-file', fast_params)
    probe.wait_state('idle')
    probe.teleport(4.28, 4.96)
    node.wait_for_output(r'teleport rejected, robot kept at \(2.000, 8.000\): initialpose '
                         r'\(4.28, 4.96\) is inside obstacle 0')


# ----------------------------------------------------------------- parameters
@pytest.mark.parametrize('line,expected', [
    ('attractive_gain: 1', r'attractive_gain: expected a double, got int 1 \(write 1.0\)'),
    ('influence_distance: -2.0', r'influence_distance: -2.0 is out of range \(0, 1000\]'),
    ('method: apf', r"method: unknown value 'apf'"),
    ('influnce_distance: 2.0', r'influnce_distance: unknown parameter'),
    ('obstacles:\n      x: [0.0, 1.0]\n      y: [0.0, 0.0]\n      radius: [0.8, 0.8]',
     r'obstacle 0 .* overlaps obstacle 1'),
])
def test_a_bad_params_file_refuses_to_start_and_names_the_key(
        start_node, tmp_path, line, expected):
    key, _, value = line.partition(': ')
    params = write_params(tmp_path, **{key: value})
    node, _ = start_node('--params-file', params, probe=False)
    assert node.wait_exit() == 1
    node.wait_for_output(r'refusing to start: ' + expected)


def test_yaml_and_p_overrides_are_applied(start_node, tmp_path):
    params = write_params(tmp_path, max_speed='0.5', repulsive_gain='2.0')
    node, probe = start_node('--params-file', params, '-p', 'repulsive_gain:=3.0')
    values = probe.get_parameters('max_speed', 'repulsive_gain', 'attractive_gain')
    assert values == [0.5, 3.0, 0.5]


def test_a_valid_runtime_change_is_accepted_and_applied(start_node, fast_params):
    node, probe = start_node('--params-file', GOAL_FAR, '--params-file', fast_params,
                             '-p', 'control_rate:=20.0', '-p', 'max_speed:=1.0')
    probe.wait_state('moving')
    result, = probe.set_parameters(max_speed=20.0)
    assert result.successful
    probe.spin_until(lambda: probe.cmd_vel and norm(probe.cmd_vel[-1]) == pytest.approx(20.0),
                     what='cmd_vel at the new max_speed')


@pytest.mark.parametrize('changes,reason', [
    ({'influence_distance': -1.0}, 'influence_distance'),
    ({'method': 'apf'}, "method: unknown value 'apf'"),
    ({'obstacles__x': [1.0]}, 'same length'),
    ({'goal': [4.28, 4.96]}, 'goal (4.28, 4.96) is inside obstacle 0'),
    ({'control_rate': 50.0}, 'read-only'),
])
def test_an_invalid_runtime_change_is_refused_with_a_reason(start_node, fast_params, changes,
                                                            reason):
    node, probe = start_node('--params-file', fast_params)
    (name, value), = changes.items()
    before = probe.get_parameters(name)
    result, = probe.set_parameters(**changes)
    assert not result.successful
    assert reason in result.reason
    assert probe.get_parameters(name) == before


def test_a_cross_parameter_rule_refuses_an_atomic_change_as_a_whole(start_node, fast_params):
    node, probe = start_node('--params-file', fast_params)
    result = probe.set_parameters_atomically(navigation_k=100.0, navigation__k_max=50.0)
    assert not result.successful
    assert 'navigation.k_max: 50.0 is below navigation_k 100.0' in result.reason
    assert probe.get_parameters('navigation_k', 'navigation__k_max') == [3.0, 100000.0]


def test_a_change_that_puts_an_obstacle_on_the_robot_is_refused(start_node, fast_params):
    node, probe = start_node('--params-file', fast_params)
    result = probe.set_parameters_atomically(obstacles__x=[2.0], obstacles__y=[8.0],
                                             obstacles__radius=[0.5])
    assert not result.successful and 'robot position (2, 8) would be inside' in result.reason


def test_a_goal_parameter_change_starts_a_plan(start_node, fast_params):
    node, probe = start_node('--params-file', fast_params)
    probe.wait_state('idle')
    result, = probe.set_parameters(goal=[-2.0, 6.0])
    assert result.successful
    probe.wait_state('reached')


# ----------------------------------------------------------------- lifecycle and graph
def test_lifecycle_transitions_and_zero_cmd_vel_on_deactivate(start_node, fast_params):
    node, probe = start_node('--params-file', fast_params, '-p', 'autostart:=false',
                             '-p', 'goal:=[-5.0, -5.0]', '-p', 'control_rate:=20.0',
                             '-p', 'max_speed:=1.0')
    assert probe.lifecycle_state() == 'unconfigured'
    assert probe.lifecycle(Transition.TRANSITION_CONFIGURE)
    assert probe.lifecycle_state() == 'inactive'
    assert probe.lifecycle(Transition.TRANSITION_ACTIVATE)
    probe.wait_state('moving')
    probe.spin_until(lambda: probe.cmd_vel and norm(probe.cmd_vel[-1]) > 0.0)
    assert probe.lifecycle(Transition.TRANSITION_DEACTIVATE)
    probe.spin_until(lambda: norm(probe.cmd_vel[-1]) == 0.0, what='a zero cmd_vel')
    probe.wait_state('idle')
    assert probe.lifecycle_state() == 'inactive'
    assert probe.lifecycle(Transition.TRANSITION_CLEANUP)
    assert probe.lifecycle_state() == 'unconfigured'
    assert probe.lifecycle(Transition.TRANSITION_UNCONFIGURED_SHUTDOWN)
    assert node.wait_exit() == 0


FAST_ARGS = [arg for name, value in FAST.items() for arg in ('-p', f'{name}:={value}')]


def test_a_namespaced_node_with_a_remapped_topic(start_node, tmp_path):
    params = write_params(tmp_path, node_key='/**/apf_planner', obstacles__x='[1.4, 5.6]',
                          obstacles__y='[5.0, 6.4]', obstacles__radius='[0.8, 1.0]')
    node, probe = start_node('--params-file', params, *FAST_ARGS, '-r', '__ns:=/robot1',
                             '-r', 'cmd_vel:=base/cmd_vel', namespace='/robot1',
                             topics={'cmd_vel': '/robot1/base/cmd_vel'})
    probe.wait_state('idle')
    node.wait_for_output(r'2 obstacles')  # the namespaced params file was applied
    probe.send_goal(5.5, 2.0)
    probe.wait_state('reached')
    probe.spin_until(lambda: probe.cmd_vel and norm(probe.cmd_vel[-1]) == 0.0,
                     what='a zero cmd_vel on /robot1/base/cmd_vel')


def test_two_namespaced_nodes_side_by_side_without_cross_talk(start_node):
    one, probe_one = start_node(*FAST_ARGS, '-r', '__ns:=/robot1', namespace='/robot1')
    two, probe_two = start_node(*FAST_ARGS, '-r', '__ns:=/robot2', namespace='/robot2')
    probe_one.wait_state('idle')
    probe_two.wait_state('idle')
    probe_one.send_goal(-2.0, 6.0)
    probe_one.wait_state('reached')
    probe_two.executor.spin_once(timeout_sec=0.2)
    assert probe_two.states == ['idle']
    assert not probe_two.cmd_vel or all(norm(t) == 0.0 for t in probe_two.cmd_vel)


def test_sigint_sends_a_zero_cmd_vel_and_exits_with_status_0(start_node, fast_params):
    node, probe = start_node('--params-file', fast_params, '-p', 'goal:=[-5.0, -5.0]',
                             '-p', 'control_rate:=20.0', '-p', 'max_speed:=1.0')
    probe.wait_state('moving')
    probe.spin_until(lambda: probe.cmd_vel and norm(probe.cmd_vel[-1]) > 0.0)
    node.interrupt()
    probe.spin_until(lambda: norm(probe.cmd_vel[-1]) == 0.0, what='a zero cmd_vel')
    assert node.wait_exit() == 0


def latest_obstacle_centres(probe):
    """Return the (x, y) of the obstacle markers of the latest array that carried the world."""
    for array in reversed(probe.markers):
        centres = {(round(m.pose.position.x, 3), round(m.pose.position.y, 3))
                   for m in array.markers if m.ns == 'obstacles' and m.action == Marker.ADD}
        if centres:
            return centres
    return set()


def test_three_changes_within_one_control_period_are_all_applied_in_order(
        start_node, fast_params):
    # At 2 Hz the three accepted changes land between two ticks: none may be lost.
    node, probe = start_node('--params-file', fast_params, '-p', 'control_rate:=2.0',
                             '-p', 'max_speed:=0.1', '-p', 'visualization_rate:=2.0')
    probe.wait_state('idle')
    assert probe.set_parameters_atomically(obstacles__x=[-6.0], obstacles__y=[0.0],
                                           obstacles__radius=[0.5]).successful
    assert probe.set_parameters(max_speed=0.2)[0].successful
    assert probe.set_parameters(goal=[-2.0, -2.0])[0].successful
    probe.spin_until(lambda: latest_obstacle_centres(probe) == {(-6.0, 0.0)},
                     what='the world markers at the new obstacle')
    probe.wait_state('moving')
    assert probe.get_parameters('max_speed', 'goal') == [0.2, [-2.0, -2.0]]
    node.wait_for_output(r'moving towards \(-2.000, -2.000\)')
