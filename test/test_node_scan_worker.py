# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The node's scan lane (ros/inputs.py, background.py's lane rule), through its input path.

The node runs in this process, its ticks called by the test (no timer spun), its scans
handed to ``_on_scan`` serialized as the subscription gives them.  The conversion is
replaced by module-level functions of this file (a spawned worker imports them by name):
one that says where it ran, one that raises.  Nothing is timed: every wait has a deadline.
"""

import itertools
import math
import os
from pathlib import Path
import time

import pytest
from rclpy.serialization import serialize_message
from sensor_msgs.msg import LaserScan

from apf_planner.ros import inputs
from apf_planner.sim.scan_simulation import simulate_scan
from ros_harness import write_params

pytestmark = pytest.mark.usefixtures('ros_context')

#: The conversion of the node (kept before any test replaces it).
REAL_CONVERSION = inputs.decoded_scan
#: Where ``conversion_that_reports`` writes (an environment variable: the worker is spawned
#: with the test's environment).
REPORT = 'APF_TEST_SCAN_WORKER_REPORT'
PILLAR = (0.0, 0.0, 0.4)
BEAMS, RANGE_MIN, RANGE_MAX = 360, 0.1, 12.0
DEADLINE = 30.0
OBSTACLE_TIMEOUT = 0.3

_names = itertools.count()


def conversion_that_reports(serialized: bytes, job):
    """The node's conversion, after writing this process's pid and niceness to REPORT."""
    path = Path(os.environ[REPORT])
    path.with_suffix('.tmp').write_text(f'{os.getpid()} {os.nice(0)}')
    path.with_suffix('.tmp').rename(path)
    return REAL_CONVERSION(serialized, job)


def conversion_that_raises(serialized: bytes, job):
    """A conversion with a bug."""
    raise RuntimeError('a bug in the conversion')


class Recorder:
    """The node's logger, every line also kept as (level, text)."""

    def __init__(self, logger) -> None:
        """Wrap ``logger``."""
        self.logger, self.lines = logger, []

    def __getattr__(self, level):
        def log(text, **kwargs):
            self.lines.append((level, text))
            return getattr(self.logger, level)(text, **kwargs)
        return log


def lidar_node(directory: Path):
    """Return an active node on the lidar alone (sphere world), its states and commands."""
    from apf_planner.ros.planner_node import PlannerNode
    params = write_params(directory, node_key='/**', obstacle_sources='[scan]',
                          obstacles__x='[]', obstacles__y='[]', obstacles__radius='[]',
                          workspace__center='[0.0, 0.0]', workspace__radius='6.0',
                          robot_radius='0.2', start='[-3.5, -0.2]', goal='[3.5, 0.2]',
                          control_rate='20.0', max_speed='0.5',
                          navigation__function='sphere_world',
                          obstacle_timeout=repr(OBSTACLE_TIMEOUT))
    node = PlannerNode(namespace=f'/scan_worker_{next(_names)}',
                       cli_args=['--ros-args', '--params-file', str(params)])
    states, commands = [], []
    publish_state, publish_cmd_vel = node._publish_state, node._publish_cmd_vel
    node._publish_state = lambda state, reason: (states.append(state.value)
                                                 or publish_state(state, reason))
    node._publish_cmd_vel = lambda twist: (commands.append(twist) or publish_cmd_vel(twist))
    node.trigger_configure()
    node.trigger_activate()
    log = Recorder(node.get_logger())
    node._inputs.get_logger = lambda: log
    return node, states, commands, log


def send_scan(node) -> None:
    """Hand the node a scan of the pillar from the robot's pose, stamped now."""
    pose = node._navigator.pose
    ranges = simulate_scan((pose.x, pose.y, pose.yaw), [PILLAR], (), 5.0, BEAMS, RANGE_MIN,
                           RANGE_MAX)
    message = LaserScan(angle_min=-math.pi, angle_increment=2.0 * math.pi / BEAMS,
                        angle_max=math.pi - 2.0 * math.pi / BEAMS, range_min=RANGE_MIN,
                        range_max=RANGE_MAX, ranges=[float(r) for r in ranges])
    message.header.frame_id = 'base_scan'
    message.header.stamp = node.get_clock().now().to_msg()
    node._on_scan(serialize_message(message))


def tick_until(node, done, what: str) -> None:
    """Send a scan and tick until ``done()`` (the worker's results come on later ticks)."""
    end = time.monotonic() + DEADLINE
    while not done():
        assert time.monotonic() < end, f'never {what}'
        send_scan(node)
        node._on_tick()
        time.sleep(0.01)


def test_a_scan_is_converted_in_the_scan_lanes_worker_and_reaches_the_safety_check(
        tmp_path, monkeypatch):
    report = tmp_path / 'worker'
    monkeypatch.setenv(REPORT, str(report))  # before the worker starts (configure)
    monkeypatch.setattr(inputs, 'decoded_scan', conversion_that_reports)
    node, states, _, _ = lidar_node(tmp_path)
    try:
        surface = (PILLAR[0] - PILLAR[2] - 0.05, PILLAR[1])  # just off the pillar
        tick_until(node, lambda: node._navigator.free_space.clearance(*surface) <= 0.0,
                   'the pillar in the safety check')
        pid, niceness = map(int, report.read_text().split())
        assert pid != os.getpid()  # not the control loop's interpreter
        assert niceness == min(os.nice(0) + inputs.SCAN_WORKER_NICENESS, 19)  # its own lane
        tick_until(node, lambda: 'moving' in states, 'moving')
    finally:
        node.destroy_node()


def test_a_conversion_that_raises_is_reported_and_the_robot_stops_as_for_a_lidar_that_stops(
        tmp_path, monkeypatch):
    node, states, commands, log = lidar_node(tmp_path)
    try:
        tick_until(node, lambda: 'moving' in states, 'moving')
        monkeypatch.setattr(inputs, 'decoded_scan', conversion_that_raises)

        def failed():
            return [text for level, text in log.lines
                    if level == 'error' and text.startswith('scan: conversion failed')]
        tick_until(node, lambda: states[-1] == 'obstacles_stale' and failed(),
                   'stale with the failure reported')  # and no tick raises
        assert 'a bug in the conversion' in failed()[0]
        stopped = len(commands)
        tick_until(node, lambda: len(commands) >= stopped + 10, '10 more commands')
        assert all((t.linear_x, t.linear_y, t.angular_z) == (0.0, 0.0, 0.0)
                   for t in commands[stopped - 1:])
        assert states[-1] == 'obstacles_stale'
    finally:
        node.destroy_node()
