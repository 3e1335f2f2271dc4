# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""Driving a real robot: differential drive, and a robot that reports its pose on odom."""

import json
import math

import pytest

from apf_planner.offline.plan_path import main as plan_path
from ros_harness import FAST, RobotPlayer, write_params
from scenarios import LOCAL_MINIMUM

#: ros_harness.FAST with a differential base that keeps up with it.
FAST_DIFFERENTIAL = {**FAST, 'robot__kinematics': 'differential',
                     'max_angular_speed': '40.0', 'max_linear_acceleration': '400.0',
                     'max_angular_acceleration': '800.0'}


pytestmark = pytest.mark.usefixtures('ros_context')


def test_differential_drive_in_simulation_sends_no_linear_y_and_bounded_turns(start_node,
                                                                              tmp_path):
    params = write_params(tmp_path, 'fast.yaml', **FAST_DIFFERENTIAL)
    # Without a goal at start, so that the probe's cmd_vel has matched before the robot moves
    # (a 400 Hz run is over in about half a second: a late probe sees only the final stop).
    node, probe = start_node('--params-file', LOCAL_MINIMUM, '--params-file', params,
                             '-p', 'goal:=[]')
    probe.wait_state('idle')
    probe.send_goal(6.5, 2.0)
    probe.wait_state('reached', timeout=30)
    assert probe.cmd_vel and all(t.linear.y == 0.0 for t in probe.cmd_vel)
    assert max(abs(t.angular.z) for t in probe.cmd_vel) <= 40.0
    assert any(abs(t.angular.z) > 0.0 for t in probe.cmd_vel)


def test_differential_node_path_equals_plan_path_point_for_point(start_node, tmp_path, capsys):
    params = write_params(tmp_path, 'fast.yaml', **FAST_DIFFERENTIAL)
    node, probe = start_node('--params-file', LOCAL_MINIMUM, '--params-file', params)
    probe.wait_state('reached', timeout=30)
    assert plan_path(['--params-file', str(LOCAL_MINIMUM), '--params-file', str(params),
                      '--json']) == 0
    expected = json.loads(capsys.readouterr().out)['path']
    probe.spin_until(lambda: probe.paths and len(probe.paths[-1].poses) == len(expected),
                     what='the complete path')
    got = [[p.pose.position.x, p.pose.position.y] for p in probe.paths[-1].poses]
    assert got == expected


def odometry_node(start_node, tmp_path, **values):
    values = {'robot__source': 'odometry', 'control_rate': '50.0', 'max_speed': '2.0',
              **values}
    params = write_params(tmp_path, 'odom.yaml', **values)
    node, probe = start_node('--params-file', LOCAL_MINIMUM, '--params-file', params,
                             '-p', 'goal:=[]')
    robot = RobotPlayer(probe, 2.0, 8.0)
    return node, probe, robot


@pytest.mark.parametrize('kinematics', ['holonomic', 'differential'])
def test_odometry_mode_drives_the_robot_that_publishes_odom_to_the_goal(
        start_node, tmp_path, kinematics):
    node, probe, robot = odometry_node(start_node, tmp_path, robot__kinematics=kinematics)
    node.wait_for_output('start parameter is ignored')
    probe.wait_state('idle')
    probe.send_goal(6.5, 2.0)
    probe.wait_state('reached', timeout=40)
    assert math.dist(robot.pose.position, (6.5, 2.0)) <= 0.05 + 0.05


def test_before_the_first_odometry_the_node_does_not_move(start_node, tmp_path):
    params = write_params(tmp_path, 'odom.yaml', robot__source='odometry')
    node, probe = start_node('--params-file', LOCAL_MINIMUM, '--params-file', params,
                             '-p', 'goal:=[6.5, 2.0]')
    probe.wait_state('no_odometry')
    node.wait_for_output('waiting for the first odometry message')
    probe.spin_until(lambda: len(probe.cmd_vel) >= 5, what='a few cmd_vel')
    assert all(t.linear.x == 0.0 and t.angular.z == 0.0 for t in probe.cmd_vel)


def test_an_odometry_outage_stops_the_robot_within_odom_timeout_and_it_resumes(
        start_node, tmp_path):
    node, probe, robot = odometry_node(start_node, tmp_path, odom_timeout='0.3',
                                       max_speed='0.5')
    probe.send_goal(6.5, 2.0)
    probe.wait_state('moving')
    probe.spin_until(lambda: probe.cmd_vel and probe.cmd_vel[-1].linear.x != 0.0,
                     what='the robot driving')
    robot.paused = True
    probe.wait_state('no_odometry', timeout=2.0)
    probe.spin_until(lambda: probe.cmd_vel[-1].linear.x == 0.0, timeout=1.0,
                     what='a zero cmd_vel')
    robot.paused = False
    probe.spin_until(lambda: probe.states[-1] in ('moving', 'escaping'), timeout=3.0,
                     what='the robot driving again by itself')
    probe.wait_state('reached', timeout=60)


@pytest.mark.parametrize('bad, warning', [('nan', 'is not finite'),
                                          ('frame', "frame_id 'other' is not 'map'")])
def test_bad_odometry_is_answered_with_a_clear_warning_and_no_motion(start_node, tmp_path, bad,
                                                                     warning):
    node, probe, robot = odometry_node(start_node, tmp_path)
    robot.bad = bad
    probe.send_goal(6.5, 2.0)
    probe.spin_until(lambda: warning in node.output(), what=f'the warning {warning!r}')
    probe.wait_state('no_odometry')
    probe.spin_until(lambda: len(probe.cmd_vel) >= 5, what='a few cmd_vel')
    assert all(t.linear.x == 0.0 for t in probe.cmd_vel)
