# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The node under floods and dying publishers (stale data, per obstacle source).

Goals faster than the control rate, obstacle messages faster than the control rate, and a
publisher of obstacles that dies and comes back.  The rules: the newest goal and the newest
obstacle data win, a message superseded within one control period is never decoded, a
latched obstacle set stays in force after its publisher is gone unless ``obstacle_timeout``
says that data that old is stale.  Tick rates are measured in benchmarks/hostile.py, never
asserted here: these tests check what the robot does and what the node says.
"""

import itertools
import math
from pathlib import Path
import time

import numpy as np
import pytest
import rclpy
from rclpy.parameter import Parameter

from ros_harness import LATCHED, log_lines, marker_array_bytes, StampRecorder

SLOW = ['-p', 'control_rate:=20.0', '-p', 'max_speed:=1.0']
#: The default world (config/planner.yaml) starts at (2, 8); this goal lies straight below.
GOAL = (2.0, -6.0)

pytestmark = pytest.mark.usefixtures('ros_context')

_names = itertools.count()


def rss_kib(pid: int) -> int:
    """Return the resident set size of a process (KiB)."""
    for line in Path(f'/proc/{pid}/status').read_text().splitlines():
        if line.startswith('VmRSS:'):
            return int(line.split()[1])
    raise AssertionError(f'no VmRSS for {pid}')


def odom_points(probe) -> np.ndarray:
    return np.array([[o.pose.pose.position.x, o.pose.pose.position.y] for o in probe.odom])


class ObstacleSource:
    """A publisher of obstacles in a node of its own (so that it can die), in the probe's loop."""

    def __init__(self, probe, circles, rate: float = 0.0) -> None:
        """Publish ``circles`` latched at once and, with ``rate`` > 0, every 1 / rate s."""
        self.probe = probe
        self.node = rclpy.create_node(f'obstacle_source_{next(_names)}')
        self.publisher = self.node.create_publisher(probe.obstacles_pub.msg_type,
                                                    probe.prefix + 'obstacles', LATCHED)
        self.message = marker_array_bytes(circles)
        self.publisher.publish(self.message)
        if rate > 0.0:
            self.node.create_timer(1.0 / rate, lambda: self.publisher.publish(self.message))
        probe.executor.add_node(self.node)

    def die(self) -> None:
        """Destroy the publisher's node: its writer leaves the graph."""
        self.probe.executor.remove_node(self.node)
        self.node.destroy_node()


def test_a_goal_flood_of_2000_per_second_ends_at_the_last_goal_with_quiet_logs(start_node):
    node, probe = start_node(*SLOW)
    recorder = StampRecorder(probe)
    probe.wait_state('idle')
    probe.send_goal(*GOAL)
    probe.wait_state('moving')
    goals = [probe.goal_pub.msg_type() for _ in range(2)]
    for message, (x, y) in zip(goals, [(-5.0, -5.0), (5.0, -6.0)]):
        message.header.frame_id = 'map'
        message.pose.position.x, message.pose.position.y = x, y
        message.pose.orientation.w = 1.0
    before_rss, before_logs = rss_kib(node.process.pid), len(log_lines(node.output()))
    sent, start = 0, time.monotonic()
    while time.monotonic() < start + 5.0:
        if time.monotonic() >= start + sent / 2000.0:
            probe.goal_pub.publish(goals[sent % 2])
            sent += 1
        probe.executor.spin_once(timeout_sec=0.0)
    last = goals[(sent - 1) % 2].pose.position
    node.wait_for_output(rf'goal \({last.x:.3f}, {last.y:.3f}\) reached', timeout=60)
    probe.spin_until(lambda: math.dist(odom_points(probe)[-1], (last.x, last.y)) <= 0.05,
                     what='the robot at the last goal')
    growth = rss_kib(node.process.pid) - before_rss
    info = log_lines(node.output())[before_logs:]
    gap = recorder.largest_gap(since=time.time() - 70.0)
    print(f'{sent} goals in 5 s; node RSS {growth:+d} KiB; {len(info)} INFO lines; largest '
          f'odom gap {gap:.3f} s')
    # a flood: the probe sends at up to 2000/s (its own loop, not the node, sets the rate: at
    # least about 500/s on a busy 2-core machine: 2525 in 5 s seen under the whole suite)
    assert sent >= 2000
    assert len(info) <= 8, info
    assert gap < 0.5
    assert growth < 8 * 1024  # a queue of 10^4 goals or their paths would show


def test_a_latched_set_stays_in_force_after_its_publisher_dies_until_a_new_one_replaces_it(
        start_node):
    node, probe = start_node(*SLOW)
    first = ObstacleSource(probe, [(2.0, 2.0, 1.0)])
    node.wait_for_output(r'obstacles: 1 received')
    first.die()
    probe.send_goal(*GOAL)
    probe.spin_until(lambda: len(probe.odom) and probe.odom[-1].pose.pose.position.y < 0.5,
                     what='the robot past the first set\'s obstacle')
    passed = odom_points(probe)
    second = ObstacleSource(probe, [(2.0, -3.0, 1.0), (8.0, 8.0, 0.5)])
    node.wait_for_output(r'obstacles: 2 received')
    probe.wait_state('reached', timeout=60)
    after = odom_points(probe)[len(passed):]
    print(f'clearance from the dead publisher\'s obstacle: '
          f'{np.hypot(*(passed - [2.0, 2.0]).T).min() - 1.0:.3f} m, from the new one\'s: '
          f'{np.hypot(*(after - [2.0, -3.0]).T).min() - 1.0:.3f} m')
    assert np.hypot(*(passed - [2.0, 2.0]).T).min() > 1.0
    assert np.hypot(*(after - [2.0, -3.0]).T).min() > 1.0
    second.die()


def test_with_obstacle_timeout_a_dead_publisher_stops_the_robot_and_a_new_one_resumes_it(
        start_node):
    node, probe = start_node(*SLOW, '-p', 'obstacle_timeout:=0.5')
    source = ObstacleSource(probe, [(6.0, -4.0, 0.5)], rate=10.0)
    node.wait_for_output(r'obstacles: 1 received')
    probe.send_goal(*GOAL)
    probe.wait_state('moving')
    source.die()
    died = time.monotonic()
    probe.wait_state('obstacles_stale', timeout=5.0)
    print(f'stale {time.monotonic() - died:.2f} s after the publisher died')
    node.wait_for_output('no obstacles message for more than obstacle_timeout = 0.5 s')
    stopped = len(probe.cmd_vel)
    probe.spin_until(lambda: len(probe.cmd_vel) >= stopped + 5, what='5 more cmd_vel')
    assert all(t.linear.x == t.linear.y == 0.0 for t in probe.cmd_vel[stopped:])
    restarted = ObstacleSource(probe, [(6.0, -4.0, 0.5)], rate=10.0)
    probe.wait_state('reached', timeout=60)
    resumed = probe.states[len(probe.states) - probe.states[::-1].index('obstacles_stale'):]
    assert resumed[0] == 'moving' and resumed[-1] == 'reached', probe.states
    restarted.die()


def test_obstacle_messages_within_one_control_period_rebuild_the_world_once_with_the_newest():
    from apf_planner.ros.planner_node import PlannerNode
    node = PlannerNode(namespace='/coalescing', parameter_overrides=[
        Parameter('control_rate', value=1.0)])
    try:
        node.trigger_configure()
        node.trigger_activate()
        navigator = node._navigator
        version = navigator.world_version
        for k in range(50):
            node._on_obstacles(marker_array_bytes([(2.0, -2.0 + 0.01 * k, 0.3)]))
        node._on_tick()
        assert navigator.world_version == version + 1
        np.testing.assert_allclose(navigator.world.obstacle_centers, [[2.0, -1.51]])
    finally:
        node.destroy_node()
