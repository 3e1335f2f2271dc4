# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
A short soak of the installed planner_node: its memory must not grow with the ticks.

The node runs at 1 kHz on a 100-obstacle world, the probe sends goals back and forth and
re-sends the obstacle set, and the node's VmRSS is sampled against the tick count (one odom per
tick).  After a warm-up the window is cut in thirds, and the median of their least-squares
slopes must stay under THRESHOLD_KIB per 10^4 ticks (the median: one allocator step in one
third does not fail it, a steady leak raises all three).  The old done-callback leak of rclpy's
spin_until_future_complete grew about 2,500-3,000 KiB per 10^4 ticks (25 MB over 10^5 ticks),
the fixed node 0-150 KiB.  The slope is per tick, not per second, so a slow machine (fewer
ticks) judges the same; every phase has a deadline, and nothing is timed.
benchmarks/soak.py runs the long version.
"""

import os
from pathlib import Path
import time

from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from std_msgs.msg import String
from visualization_msgs.msg import Marker, MarkerArray

from apf_planner.sim.random_worlds import random_scenario
from ros_harness import LATCHED, NodeProcess, write_params

RATE = 1000.0
WARMUP_TICKS = 2500
WINDOW_TICKS = 5000
MIN_WINDOW_TICKS = 3000
#: KiB per 10^4 ticks: ~2.5x under the old leak, ~7x over the fixed node's worst.
THRESHOLD_KIB = 1024.0
GOAL_PERIOD = 0.5       # s: a new goal when reached or stuck, at the latest after this
OBSTACLE_PERIOD = 1.0   # s: the obstacle set is re-sent (same positions)
SAMPLE_PERIOD = 0.1     # s


pytestmark = pytest.mark.usefixtures('ros_context')


def rss_kib(pid: int) -> int:
    """Return the VmRSS (KiB) of a process."""
    for line in Path(f'/proc/{pid}/status').read_text().splitlines():
        if line.startswith('VmRSS:'):
            return int(line.split()[1])
    raise AssertionError(f'no VmRSS for process {pid}')


def yaml_list(values) -> str:
    return '[' + ', '.join(repr(float(v)) for v in values) + ']'


class Driver:
    """A lean probe: counts odom (raw), sends goals back and forth, re-sends the obstacles."""

    def __init__(self, goals, obstacles: MarkerArray):
        self.node = rclpy.create_node(f'soak_probe_{os.getpid()}')
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        self.ticks = 0
        self.states = []
        self.goals = goals
        self.obstacles = obstacles
        self.node.create_subscription(Odometry, 'odom', self._on_odom, 1000, raw=True)
        self.node.create_subscription(String, 'apf_planner/state', self.states.append, LATCHED)
        self.goal_pub = self.node.create_publisher(PoseStamped, 'goal_pose', 10)
        self.obstacles_pub = self.node.create_publisher(MarkerArray, 'obstacles', LATCHED)
        self.goals_sent = 0
        self._goal_time = self._obstacle_time = -np.inf
        self._seen = 0

    def _on_odom(self, data) -> None:
        self.ticks += 1

    def destroy(self) -> None:
        self.executor.remove_node(self.node)
        self.node.destroy_node()

    def _send_goal(self, now: float) -> None:
        message = PoseStamped()
        message.header.frame_id = 'map'
        x, y = self.goals[self.goals_sent % len(self.goals)]
        message.pose.position.x, message.pose.position.y = float(x), float(y)
        message.pose.orientation.w = 1.0
        self.goal_pub.publish(message)
        self.goals_sent += 1
        self._goal_time, self._seen = now, len(self.states)

    def run(self, until, timeout: float, what: str, sample=None) -> None:
        """Drive the node until ``until()``, calling ``sample()`` every SAMPLE_PERIOD s."""
        start = time.monotonic()
        next_sample = start
        while not until():
            now = time.monotonic()
            assert now - start < timeout, f'{what} not within {timeout} s ({self.ticks} ticks)'
            if sample is not None and now >= next_sample:
                sample()
                next_sample += SAMPLE_PERIOD
            if now - self._obstacle_time >= OBSTACLE_PERIOD:
                self.obstacles_pub.publish(self.obstacles)
                self._obstacle_time = now
            done = len(self.states) > self._seen and self.states[-1] in ('reached', 'stuck')
            if self.goals_sent and (done or now - self._goal_time >= GOAL_PERIOD):
                self._send_goal(now)
            self.executor.spin_once(timeout_sec=0.002)

    def start(self, timeout: float = 15.0) -> None:
        """Wait for the node's subscriptions and first tick, then send the first goal."""
        self.run(lambda: (self.goal_pub.get_subscription_count() > 0
                          and self.obstacles_pub.get_subscription_count() > 0
                          and self.ticks > 0), timeout, 'the node started')
        self._send_goal(time.monotonic())


def world_and_markers():
    """Return (params, goals, obstacle markers) of a seeded 100-obstacle world."""
    scenario = random_scenario(100, seed=2024, radius_range=(0.2, 0.5))
    world = scenario.world
    centers, radii = world.obstacle_centers, world.obstacle_radii
    params = {'control_rate': repr(RATE), 'max_speed': repr(0.05 * RATE),
              'start': yaml_list(scenario.start), 'obstacles__x': yaml_list(centers[:, 0]),
              'obstacles__y': yaml_list(centers[:, 1]), 'obstacles__radius': yaml_list(radii)}
    markers = []
    for i, ((x, y), radius) in enumerate(zip(centers, radii)):
        marker = Marker(ns='obstacles', id=i, type=Marker.CYLINDER, action=Marker.ADD)
        marker.header.frame_id = 'map'
        marker.pose.position.x, marker.pose.position.y = float(x), float(y)
        marker.pose.orientation.w = 1.0
        marker.scale.x = marker.scale.y = 2.0 * float(radius)
        marker.scale.z = 1.0
        markers.append(marker)
    return params, [scenario.goal, scenario.start], MarkerArray(markers=markers)


def test_rss_does_not_grow_with_the_ticks_at_1khz(tmp_path):
    params, goals, markers = world_and_markers()
    node = NodeProcess(['--params-file', write_params(tmp_path, 'soak.yaml', **params)])
    driver = Driver(goals, markers)
    samples = []  # (ticks, RSS KiB)
    try:
        driver.start()
        warm = driver.ticks + WARMUP_TICKS
        # the deadlines only bound the test: the rate is the soak benchmark's to measure
        driver.run(lambda: driver.ticks >= warm, 30.0, f'{WARMUP_TICKS} warm-up ticks')
        begin = driver.ticks
        driver.run(lambda: driver.ticks - begin >= WINDOW_TICKS, 40.0, 'the window',
                   lambda: samples.append((driver.ticks, rss_kib(node.process.pid))))
        samples.append((driver.ticks, rss_kib(node.process.pid)))
        assert node.process.poll() is None, f'the node exited:\n{node.output()}'
    finally:
        driver.destroy()
        output = node.output()
        node.stop()
    ticks, rss = np.array(samples, dtype=float).T
    window = ticks[-1] - ticks[0]
    assert window >= MIN_WINDOW_TICKS, f'only {window:.0f} ticks in the window'
    overall = 1e4 * np.polyfit(ticks, rss, 1)[0]
    thirds = [1e4 * np.polyfit(t, r, 1)[0]
              for t, r in zip(np.array_split(ticks, 3), np.array_split(rss, 3))]
    slope = float(np.median(thirds))
    summary = (f'RSS {rss[0]:.0f} -> {rss[-1]:.0f} KiB over {window:.0f} ticks after '
               f'{WARMUP_TICKS} warm-up ticks: median of thirds {slope:+.0f} KiB per 10^4 ticks '
               f"(thirds {', '.join(f'{s:+.0f}' for s in thirds)}, whole window "
               f'{overall:+.0f}; threshold {THRESHOLD_KIB:.0f}); {driver.goals_sent} goals')
    print(summary)
    assert slope <= THRESHOLD_KIB, f'memory grows with the ticks: {summary}\n{output[-2000:]}'
