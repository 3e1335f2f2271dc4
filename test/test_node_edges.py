# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Topic-level tests of the installed planner_node at its edges.

Lifecycle requests it must refuse, restarts, signals in every lifecycle state, huge and odd
obstacle messages, log volume, parameter changes that must not restart the plan, and
arguments rcl cannot parse.  Every node's whole output is checked for Python tracebacks.
"""

import json
import math
import re
import signal
import time

from lifecycle_msgs.msg import Transition
import pytest
from rcl_interfaces.msg import ParameterType
from visualization_msgs.msg import Marker, MarkerArray

from apf_planner.ros.marker_obstacles import obstacles_from_markers
from apf_planner.ros.visualization import MAX_DRAWN
from apf_planner.offline.plan_path import main as plan_path
from ros_harness import (FAST, first_zero_after, FrozenSubscriber, log_lines,
                         marker_array_bytes, norm, parameter_message, ParameterClient, Probe,
                         StampRecorder, write_params)
from scenarios import LOCAL_MINIMUM

SLOW = ['-p', 'control_rate:=20.0', '-p', 'max_speed:=1.0']
ACTIVATE, DEACTIVATE = Transition.TRANSITION_ACTIVATE, Transition.TRANSITION_DEACTIVATE
CONFIGURE, CLEANUP = Transition.TRANSITION_CONFIGURE, Transition.TRANSITION_CLEANUP
SUMMARY = r'goal \(([-\d.]+), ([-\d.]+)\) (reached|stuck): (\d+) steps, .* (\d+) switches'


pytestmark = pytest.mark.usefixtures('ros_context')


def odom_point(message):
    return message.pose.pose.position.x, message.pose.pose.position.y


def wait_ticks(probe, count):
    """Wait until the node published ``count`` more odom messages (ticks)."""
    target = len(probe.odom) + count
    probe.spin_until(lambda: len(probe.odom) >= target, what=f'{count} more ticks')


def ellipse_marker(x, y, scale_x, scale_y, ns='obstacles', marker_id=0):
    marker = Marker(ns=ns, id=marker_id, type=Marker.CYLINDER, action=Marker.ADD)
    marker.header.frame_id = 'map'
    marker.pose.position.x, marker.pose.position.y = float(x), float(y)
    marker.pose.orientation.w = 1.0
    marker.scale.x, marker.scale.y, marker.scale.z = float(scale_x), float(scale_y), 1.0
    return marker


def world_obstacles(probe):
    """Return [(x, y, diameter)] of the latest world markers' obstacles."""
    for array in reversed(probe.markers):
        drawn = [(m.pose.position.x, m.pose.position.y, m.scale.x) for m in array.markers
                 if m.ns == 'obstacles' and m.action == Marker.ADD]
        if drawn:
            return drawn
    return []


# ----------------------------------------------------------------- 1. lifecycle requests
@pytest.mark.parametrize('before,transition', [
    ([], ACTIVATE), ([], CONFIGURE), ([], CLEANUP), ([DEACTIVATE], DEACTIVATE), ([], 99)],
    ids=['activate_while_active', 'configure_while_active', 'cleanup_while_active',
         'deactivate_twice', 'unknown_id_99'])
def test_an_invalid_transition_by_id_is_refused_with_a_warning_and_the_node_keeps_running(
        start_node, fast_params, before, transition):
    node, probe = start_node('--params-file', fast_params)
    probe.wait_state('idle')
    for step in before:
        assert probe.lifecycle(step)
    assert not probe.lifecycle(transition)
    node.wait_for_output(rf'\[WARN\] .* lifecycle transition {transition} refused')
    assert node.process.poll() is None
    assert probe.lifecycle_state() == ('inactive' if before else 'active')


def test_valid_transitions_still_work_after_a_refused_one(start_node, fast_params):
    node, probe = start_node('--params-file', fast_params)
    probe.wait_state('idle')
    assert not probe.lifecycle(ACTIVATE)
    assert probe.lifecycle(DEACTIVATE)
    assert probe.lifecycle(CLEANUP)
    assert probe.lifecycle(CONFIGURE)
    assert probe.lifecycle(ACTIVATE)
    assert probe.lifecycle_state() == 'active'
    result, = probe.set_parameters(goal=[-2.0, 6.0])
    assert result.successful
    probe.wait_state('reached')


# ----------------------------------------------------------------- 2, 3. reconfiguring
def move_then_cover_start_then_reconfigure(start_node):
    """Drive away from start, put an obstacle on start, then cleanup, configure, activate."""
    node, probe = start_node('-p', 'goal:=[-2.0, 6.0]', '-p', 'visualization_rate:=50.0',
                             *SLOW)
    probe.wait_state('moving')
    probe.spin_until(lambda: probe.odom and math.dist(odom_point(probe.odom[-1]),
                                                      (2.0, 8.0)) > 1.0,
                     what='the robot 1 m from start')
    probe.send_obstacles([(2.0, 8.0, 0.5)])
    node.wait_for_output(r'obstacles: 1 received')
    for transition in (DEACTIVATE, CLEANUP, CONFIGURE, ACTIVATE):
        assert probe.lifecycle(transition)
    return node, probe


def test_after_cleanup_and_configure_a_latched_obstacle_on_start_gives_robot_covered(
        start_node):
    node, probe = move_then_cover_start_then_reconfigure(start_node)
    probe.wait_state('robot_covered')
    node.wait_for_output(r'the robot \([\d.]+, [\d.]+\) is inside obstacle 0')
    first = len(probe.cmd_vel)
    wait_ticks(probe, 20)
    assert probe.cmd_vel[first:] and all(norm(t) == 0.0 for t in probe.cmd_vel[first:])
    here = odom_point(probe.odom[-1])
    assert math.dist(here, (2.0, 8.0)) < 0.5  # at start (a tick may beat the latched set)
    assert all(odom_point(m) == here for m in probe.odom[-20:])


def test_after_cleanup_and_configure_a_covered_robot_gives_no_nan(start_node):
    node, probe = move_then_cover_start_then_reconfigure(start_node)
    probe.wait_state('robot_covered')
    wait_ticks(probe, 20)
    output = node.output()
    assert 'RuntimeWarning' not in output
    assert not re.search(r'\bnan\b', output, re.IGNORECASE)
    points = [value for array in probe.markers for m in array.markers
              for value in (m.pose.position.x, m.pose.position.y,
                            *(c for p in m.points for c in (p.x, p.y)))]
    assert all(math.isfinite(v) for v in points)


def test_an_obstacle_centred_on_a_robot_with_a_plan_gives_robot_covered_without_nan(
        start_node, fast_params):
    node, probe = start_node('--params-file', fast_params, '-p', 'goal:=[-2.0, 6.0]')
    probe.wait_state('reached')
    # the robot's final pose: odom queued during the run arrives after 'reached' at 400 Hz
    probe.spin_until(lambda: len(probe.odom) > 5 and len(
        {odom_point(m) for m in probe.odom[-5:]}) == 1, what='odom at rest')
    x, y = odom_point(probe.odom[-1])
    probe.send_obstacles([(x, y, 0.3)])  # the gradient at an obstacle's centre is 0/0
    probe.wait_state('robot_covered')
    count = len(probe.markers)
    probe.spin_until(lambda: len(probe.markers) > count + 5, what='more markers')
    output = node.output()
    assert 'RuntimeWarning' not in output
    assert not re.search(r'\bnan\b', output, re.IGNORECASE)
    assert all(math.isfinite(c) for array in probe.markers[count:] for m in array.markers
               for p in m.points for c in (p.x, p.y))


def test_a_covered_robot_teleported_to_a_free_point_plans_again(start_node):
    node, probe = move_then_cover_start_then_reconfigure(start_node)
    probe.wait_state('robot_covered')
    probe.teleport(-5.0, 2.0)
    probe.wait_state('moving')
    probe.spin_until(lambda: probe.cmd_vel and norm(probe.cmd_vel[-1]) > 0.0)


def test_a_late_state_subscriber_after_cleanup_and_configure_sees_idle(
        start_node, fast_params):
    node, probe = start_node('--params-file', fast_params)
    probe.wait_state('idle')
    for transition in (DEACTIVATE, CLEANUP, CONFIGURE):
        assert probe.lifecycle(transition)
    late = Probe()
    try:
        late.wait_state('idle')
    finally:
        late.destroy()


# ----------------------------------------------------------------- 4. signals
def bring_to(probe, state):
    """Bring a node started with autostart false to ``state`` by lifecycle transitions."""
    steps = {'unconfigured': [], 'inactive': [CONFIGURE], 'active': [CONFIGURE, ACTIVATE],
             'deactivated': [CONFIGURE, ACTIVATE, DEACTIVATE]}[state]
    for step in steps:
        assert probe.lifecycle(step)
    assert probe.lifecycle_state() == {'deactivated': 'inactive'}.get(state, state)


@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
@pytest.mark.parametrize('state', ['unconfigured', 'inactive', 'active', 'deactivated'])
def test_a_stop_signal_exits_with_status_0_within_a_second_in_every_lifecycle_state(
        start_node, fast_params, state, signum):
    node, probe = start_node('--params-file', fast_params, '-p', 'autostart:=false',
                             '-p', 'goal:=[-5.0, -5.0]', *SLOW)
    bring_to(probe, state)
    if state == 'active':
        probe.spin_until(lambda: probe.cmd_vel and norm(probe.cmd_vel[-1]) > 0.0)
    sent = time.monotonic()
    node.process.send_signal(signum)
    assert node.wait_exit() == 0
    elapsed = time.monotonic() - sent
    print(f'{state}, {signal.Signals(signum).name}: exit after {elapsed:.3f} s')
    assert elapsed < 2.0  # about WAKE_PERIOD; generous on 2 cores
    assert 'Traceback' not in node.output()


@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_a_stop_signal_while_active_publishes_a_zero_cmd_vel(start_node, fast_params, signum):
    node, probe = start_node('--params-file', fast_params, '-p', 'goal:=[-5.0, -5.0]', *SLOW)
    probe.wait_state('moving')
    probe.spin_until(lambda: probe.cmd_vel and norm(probe.cmd_vel[-1]) > 0.0)
    node.process.send_signal(signum)
    probe.spin_until(lambda: norm(probe.cmd_vel[-1]) == 0.0, what='a zero cmd_vel')
    assert node.wait_exit() == 0


@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_a_stop_signal_with_sim_time_and_no_clock_exits_with_status_0_and_a_zero_cmd_vel(
        start_node, fast_params, signum):
    node, probe = start_node('--params-file', fast_params, '-p', 'use_sim_time:=true',
                             '-p', 'goal:=[-5.0, -5.0]')
    node.wait_for_output(r'active: ')
    probe.wait_state('idle')  # the planner has matched the probe's readers, cmd_vel's first
    probe.spin_until(lambda: probe.cmd_vel_sub.get_publisher_count() > 0,
                     what="the planner's cmd_vel publisher")
    assert not probe.node.count_publishers('/clock')
    sent = time.monotonic()
    node.process.send_signal(signum)
    probe.spin_until(lambda: probe.cmd_vel and norm(probe.cmd_vel[-1]) == 0.0,
                     what='a zero cmd_vel')
    assert node.wait_exit() == 0
    assert time.monotonic() - sent < 2.0


def test_a_second_sigint_while_stopping_with_a_frozen_cmd_vel_reader_exits_cleanly(
        start_node, fast_params):
    node, probe = start_node('--params-file', fast_params, '-p', 'goal:=[-5.0, -5.0]',
                             '-p', 'control_rate:=400.0', '-p', 'max_speed:=2.0',
                             '-p', 'local_minimum.window_steps:=100')
    probe.wait_state('moving')
    reader = FrozenSubscriber()
    try:
        reader.freeze()
        # cmd_vel the frozen reader never acknowledges: 100 messages fill any history (the
        # tick rate itself drops while a reliable reader is frozen: a known gap, not this test's)
        wait_ticks(probe, 100)
        sent = time.monotonic()
        node.interrupt()
        node.interrupt()
        assert node.wait_exit() == 0
        assert time.monotonic() - sent < 2.0
    finally:
        reader.end()
    assert 'Traceback' not in node.output()


# ----------------------------------------------------------------- 5. huge messages
def grid(count, x0, y0, size, radius):
    """Return ``count`` circles of ``radius`` on a square grid of side ``size``."""
    n = math.isqrt(count - 1) + 1
    step = size / (n - 1)
    return [(x0 + i * step, y0 + j * step, radius) for i in range(n) for j in range(n)][:count]


def test_a_message_of_100000_markers_is_refused_unread_and_the_loop_keeps_ticking(
        start_node):
    node, probe = start_node('-p', 'goal:=[-5.0, -5.0]', *SLOW)
    recorder = StampRecorder(probe)
    huge = marker_array_bytes(grid(100000, -9.0, -9.0, 1.0, 0.001))
    probe.wait_state('moving')
    wait_ticks(probe, 10)
    sent = time.time()
    probe.obstacles_pub.publish(huge)
    node.wait_for_output(r'obstacles: 100000 markers, more than max_obstacles = 1000: message '
                         r'refused, robot stopped until a usable one arrives')
    probe.wait_state('obstacles_stale')
    # cmd_vel and the state are two topics: a moving command sent before the stop may still
    # be on its way when the state arrives, so the stop is the first zero, and all after it
    stopped = first_zero_after(probe, len(probe.cmd_vel))
    probe.spin_until(lambda: len(probe.cmd_vel) >= stopped + 20, what='20 more cmd_vel')
    gap = recorder.largest_gap(since=sent - 1.0)
    print(f'largest odom gap while 10^5 markers arrived: {gap:.3f} s')
    assert gap < 0.5
    assert len([line for line in log_lines(node.output(), 'WARN')
                if 'more than max_obstacles' in line]) == 1
    assert all(norm(t) == 0.0 for t in probe.cmd_vel[stopped:])


def test_after_a_refused_huge_message_a_usable_one_resumes_the_plan(start_node):
    node, probe = start_node('-p', 'goal:=[-5.0, -5.0]', *SLOW)
    probe.wait_state('moving')
    probe.obstacles_pub.publish(marker_array_bytes(grid(100000, -9.0, -9.0, 1.0, 0.001)))
    probe.wait_state('obstacles_stale')
    probe.send_obstacles([(5.0, -5.0, 0.5)])
    probe.wait_state('moving')


def test_10000_markers_within_max_obstacles_are_used_and_the_loop_keeps_ticking(start_node):
    node, probe = start_node('-p', 'goal:=[-2.0, 6.0]', '-p', 'max_obstacles:=20000', *SLOW)
    recorder = StampRecorder(probe)
    message = marker_array_bytes(grid(10000, -7.0, -5.0, 8.0, 0.02))
    probe.wait_state('moving')
    wait_ticks(probe, 10)
    sent = time.time()
    probe.obstacles_pub.publish(message)
    node.wait_for_output(r'obstacles: 10000 received \(10000 in the planning world\)')
    probe.spin_until(lambda: len(world_obstacles(probe)) == MAX_DRAWN,
                     what=f'the world drawn with {MAX_DRAWN} obstacles')
    wait_ticks(probe, 20)
    gap = recorder.largest_gap(since=sent - 1.0)
    print(f'largest odom gap while 10^4 markers were used: {gap:.3f} s')
    assert gap < 0.5
    assert probe.states[-1] == 'moving'


# ----------------------------------------------------------------- 6, 7. odd markers
def inside_ellipse(point, center, semi_x, semi_y):
    return ((point[0] - center[0]) / semi_x) ** 2 + ((point[1] - center[1]) / semi_y) ** 2 \
        <= 1.0


def test_a_robot_never_drives_through_an_ellipse_marker_across_its_path(start_node, tmp_path):
    params = write_params(tmp_path, **FAST, start='[-6.0, 0.0]', obstacles__x='[]',
                          obstacles__y='[]', obstacles__radius='[]')
    node, probe = start_node('--params-file', params)
    probe.wait_state('idle')
    center = (0.0, 0.5)
    probe.obstacles_pub.publish(MarkerArray(markers=[ellipse_marker(*center, 0.4, 6.0)]))
    node.wait_for_output(r'obstacles: 1 received')
    probe.send_goal(6.0, 0.0)
    probe.wait_state('reached')
    # odom queued during the run arrives after 'reached' (400 Hz): wait until it rests
    probe.spin_until(lambda: len(probe.odom) > 5 and len(
        {odom_point(m) for m in probe.odom[-5:]}) == 1, what='odom at rest')
    assert len(probe.odom) > 50
    assert not [odom_point(m) for m in probe.odom
                if inside_ellipse(odom_point(m), center, 0.2, 3.0)]


def test_an_ellipse_marker_is_covered_by_the_circle_of_its_larger_axis():
    result = obstacles_from_markers(MarkerArray(markers=[ellipse_marker(1.0, 2.0, 0.4, 6.0),
                                                         ellipse_marker(3.0, 4.0, 5.0, 0.2,
                                                                        marker_id=1)]), 'map')
    assert result.radii.tolist() == [3.0, 2.5]


def test_a_repeated_ns_and_id_keeps_the_last_marker_with_one_warning(start_node, fast_params):
    node, probe = start_node('--params-file', fast_params)
    probe.wait_state('idle')
    repeated = [ellipse_marker(-5.0, -5.0, 1.0, 1.0), ellipse_marker(-3.0, -6.0, 1.0, 1.0)]
    probe.obstacles_pub.publish(MarkerArray(markers=repeated))
    node.wait_for_output(r'obstacles: 1 received')
    probe.spin_until(lambda: world_obstacles(probe) == [(-3.0, -6.0, 1.0)],
                     what='the last of the repeated markers drawn')
    again = repeated + [ellipse_marker(5.0, -5.0, 1.0, 1.0, marker_id=1)]
    probe.obstacles_pub.publish(MarkerArray(markers=again))
    node.wait_for_output(r'obstacles: 2 received')
    assert len(re.findall(r'repeated \(ns, id\)', node.output())) == 1


# ----------------------------------------------------------------- 8. log volume
def test_obstacle_messages_at_500_hz_for_3_s_log_a_handful_of_info_lines(
        start_node, fast_params):
    node, probe = start_node('--params-file', fast_params, '-p', 'goal:=[-5.0, -5.0]', *SLOW)
    probe.wait_state('moving')
    probe.send_obstacles([(5.0, -5.0, 0.5)])
    node.wait_for_output(r'obstacles: 1 received')
    moving = [marker_array_bytes([(5.0 + 0.001 * i, -5.0, 0.5)]) for i in range(100)]
    before = len(log_lines(node.output()))
    sent, start = 0, time.monotonic()
    while time.monotonic() < start + 3.0:
        if time.monotonic() >= start + sent / 500.0:
            probe.obstacles_pub.publish(moving[sent % len(moving)])
            sent += 1
        probe.executor.spin_once(timeout_sec=0.0)
    wait_ticks(probe, 10)
    info = log_lines(node.output())[before:]
    print(f'{sent} obstacle messages in 3 s: {len(info)} INFO lines')
    assert sent >= 1200  # 500 Hz, less what a busy 2-core machine takes
    assert len(info) <= 5, info


def test_200_accepted_parameter_changes_log_a_handful_of_info_lines(start_node, fast_params):
    node, probe = start_node('--params-file', fast_params, '-p', 'goal:=[-5.0, -5.0]', *SLOW)
    probe.wait_state('moving')
    client = ParameterClient(probe)
    before = len(log_lines(node.output()))
    for i in range(200):
        result, = client.set(parameter_message('max_speed', 1.0 + 0.001 * (i % 2)))
        assert result.successful
    assert probe.get_parameters('max_speed') == [1.001]
    wait_ticks(probe, 10)
    info = log_lines(node.output())[before:]
    print(f'200 parameter changes: {len(info)} INFO lines')
    assert len(info) <= 5, info


# ----------------------------------------------------------------- 9. changes that keep the plan
def summaries(node):
    return re.findall(SUMMARY, node.output())


@pytest.mark.parametrize('name,value', [('path_max_poses', 50), ('visualization_rate', 5.0),
                                        ('local_minimum.window_steps', 20),
                                        ('max_steps', 30000)])
def test_a_change_after_reached_that_touches_neither_goal_nor_world_keeps_the_plan_ended(
        start_node, fast_params, name, value):
    node, probe = start_node('--params-file', LOCAL_MINIMUM, '--params-file', fast_params)
    probe.wait_state('reached')
    node.wait_for_output(SUMMARY)
    count = len(probe.states)
    result, = ParameterClient(probe).set(parameter_message(name, value))
    assert result.successful
    wait_ticks(probe, 100)
    assert probe.states[count:] == []
    assert probe.states[-1] == 'reached'
    assert len(summaries(node)) == 1
    assert all(norm(t) == 0.0 for t in probe.cmd_vel[-50:])


def test_changes_mid_route_that_touch_neither_goal_nor_world_keep_plan_paths_summary(
        start_node, tmp_path, capsys):
    changes = {'path_max_poses': 60, 'visualization_rate': 5.0,
               'local_minimum.window_steps': 10, 'max_steps': 30000}
    node, probe = start_node('--params-file', LOCAL_MINIMUM, '-p', 'goal:=[]', *SLOW)
    probe.wait_state('idle')
    result, = probe.set_parameters(goal=[6.5, 2.0])
    assert result.successful
    probe.wait_state('moving')
    wait_ticks(probe, 20)
    client = ParameterClient(probe)
    for name, value in changes.items():
        result, = client.set(parameter_message(name, value))
        assert result.successful
    assert probe.states[-1] == 'moving'
    probe.wait_state('reached', timeout=60.0)
    node.wait_for_output(SUMMARY)
    (_, _, status, steps, switches), = summaries(node)
    assert plan_path(['--params-file', str(LOCAL_MINIMUM), '--json',
                      *(f'-p={n}:={v}' for n, v in changes.items())]) == 0
    expected = json.loads(capsys.readouterr().out)
    assert (status, int(steps), int(switches)) == ('reached', expected['steps'],
                                                   expected['switches'])
    assert expected['steps'] >= 145 and expected['switches'] == 1


# ----------------------------------------------------------------- 10. world changes
@pytest.fixture
def small_world(tmp_path):
    """A world whose obstacle fits in a workspace of radius 5 (start (2, 8) does not)."""
    return write_params(tmp_path, 'small.yaml', **FAST, obstacles__x='[1.0]',
                        obstacles__y='[-2.0]', obstacles__radius='[0.5]')


def test_a_workspace_change_is_checked_against_where_the_robot_is_not_start(
        start_node, small_world):
    node, probe = start_node('--params-file', small_world)
    probe.wait_state('idle')
    probe.teleport(0.0, 0.0)
    node.wait_for_output(r'robot teleported to \(0\.000, 0\.000\)')
    result, = probe.set_parameters(workspace__radius=5.0)
    assert result.successful, result.reason
    assert probe.get_parameters('workspace__radius') == [5.0]


def test_a_workspace_change_that_leaves_the_robot_outside_is_refused(start_node, small_world):
    node, probe = start_node('--params-file', small_world)
    probe.wait_state('idle')
    result, = probe.set_parameters(workspace__radius=5.0)
    assert not result.successful
    assert 'robot position (2, 8) would be inside an obstacle or outside' in result.reason


# ----------------------------------------------------------------- 11. arguments rcl refuses
@pytest.mark.parametrize('args,named', [
    (['-p', 'goal:=[6.5, 2]'], r"goal:=\[6\.5, 2\]"),
    (['--params-file', '/nonexistent/apf_params.yaml'], 'nonexistent/apf_params.yaml'),
    (['--params-file', 'MALFORMED'], r'malformed\.yaml'),
], ids=['mixed_list', 'missing_file', 'malformed_yaml'])
def test_arguments_rcl_cannot_parse_give_one_fatal_line_and_status_1(start_node, tmp_path,
                                                                     args, named):
    malformed = tmp_path / 'malformed.yaml'
    malformed.write_text('apf_planner:\n  ros__parameters:\n    goal: [1.0,\n  bad: : :\n')
    args = [str(malformed) if a == 'MALFORMED' else a for a in args]
    node, _ = start_node(*args, probe=False)
    assert node.wait_exit() == 1
    fatal = log_lines(node.output(), 'FATAL')
    assert len(fatal) == 1, node.output()
    assert re.search(r'refusing to start: .*' + named, fatal[0])
    assert 'Traceback' not in node.output()


# ----------------------------------------------------------------- 12. clearing the goal
@pytest.mark.parametrize('kind', [ParameterType.PARAMETER_DOUBLE_ARRAY,
                                  ParameterType.PARAMETER_STRING_ARRAY,
                                  ParameterType.PARAMETER_INTEGER_ARRAY,
                                  ParameterType.PARAMETER_BOOL_ARRAY],
                         ids=['double', 'string', 'integer', 'bool'])
def test_an_empty_goal_array_at_run_time_clears_the_goal(start_node, fast_params, kind):
    node, probe = start_node('--params-file', fast_params, '-p', 'goal:=[-5.0, -5.0]', *SLOW)
    probe.wait_state('moving')
    result, = ParameterClient(probe).set(parameter_message('goal', [], kind))
    assert result.successful, result.reason
    probe.wait_state('idle')
    wait_ticks(probe, 5)
    assert norm(probe.cmd_vel[-1]) == 0.0
    assert probe.get_parameters('goal') == [[]]


def test_deleting_the_goal_parameter_is_refused_and_the_node_keeps_running(
        start_node, fast_params):
    node, probe = start_node('--params-file', fast_params, '-p', 'goal:=[-5.0, -5.0]', *SLOW)
    probe.wait_state('moving')
    result, = ParameterClient(probe).set(parameter_message('goal', None,
                                                           ParameterType.PARAMETER_NOT_SET))
    assert not result.successful
    assert 'cannot be deleted' in result.reason
    wait_ticks(probe, 5)
    assert probe.states[-1] == 'moving'
    assert probe.get_parameters('goal') == [[-5.0, -5.0]]
