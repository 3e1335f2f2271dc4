# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The node under load: control rate, tick jitter, goal latency and memory.

    python -m benchmarks.node_bench [--seconds 5] [--rss-ticks 100000]

Runs the installed planner_node on a 100-obstacle world at 20 Hz, 200 Hz and 1 kHz (moving
step 0.05 m each), keeps the robot busy going back and forth between two goals, and reads
the tick times from the odometry stamps (one odom per tick, stamped by the node's clock).
DDS stays on this machine (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST) in a domain of its own.
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import json
import os
from pathlib import Path
import re
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import time

import numpy as np

from apf_planner.sim.random_worlds import random_scenario

RATES = (20.0, 200.0, 1000.0)


def _executable() -> list:
    prefix = Path(sys.executable).parent.parent
    found = shutil.which('planner_node', path=os.pathsep.join(
        [str(prefix / 'lib' / 'apf_planner'), str(prefix / 'bin')]))
    return [found] if found else [sys.executable, '-m', 'apf_planner.ros.planner_node']


def _params(directory: Path, rate: float) -> tuple:
    """Write a params file with a 100-obstacle world; return (path, start, goals)."""
    scenario = random_scenario(100, seed=2024, radius_range=(0.2, 0.5))
    world = scenario.world
    goals = [tuple(map(float, scenario.goal)), tuple(map(float, scenario.start))]
    start = scenario.start
    text = '\n'.join([
        'apf_planner:', '  ros__parameters:',
        f'    control_rate: {rate!r}', f'    max_speed: {0.05 * rate!r}',
        f'    start: [{float(start[0])!r}, {float(start[1])!r}]', '    max_obstacles: 1000',
        '    obstacles:',
        f'      x: {[float(v) for v in world.obstacle_centers[:, 0]]}',
        f'      y: {[float(v) for v in world.obstacle_centers[:, 1]]}',
        f'      radius: {[float(v) for v in world.obstacle_radii]}'])
    path = directory / f'node_bench_{int(rate)}.yaml'
    path.write_text(text + '\n')
    return path, goals


def start_node(params: Path, log) -> subprocess.Popen:
    """Start the installed planner_node on a params file, its output to the file ``log``."""
    return subprocess.Popen(_executable() + ['--ros-args', '--params-file', str(params)],
                            stdout=log, stderr=subprocess.STDOUT)


def stop_node(process: subprocess.Popen) -> None:
    """Stop a planner_node process: SIGINT (a zero cmd_vel, exit 0), killed after 10 s."""
    process.send_signal(signal.SIGINT)
    with contextlib.suppress(subprocess.TimeoutExpired):
        process.wait(timeout=10)
    if process.poll() is None:
        process.kill()
        process.wait()


def spin_executor(executor, duration: float, until=None) -> None:
    """Spin ``executor`` for ``duration`` s, or until ``until()`` returns true."""
    deadline = time.monotonic() + duration
    while time.monotonic() < deadline and not (until and until()):
        executor.spin_once(timeout_sec=0.001)


def _rss_kib(pid: int) -> int:
    for line in Path(f'/proc/{pid}/status').read_text().splitlines():
        if line.startswith('VmRSS:'):
            return int(line.split()[1])
    return -1


def run_rate(rate: float, seconds: float, rss_ticks: int = 0) -> dict:
    """Measure one control rate; with rss_ticks also the RSS after that many ticks."""
    import rclpy
    from geometry_msgs.msg import PoseStamped, Twist
    from nav_msgs.msg import Odometry
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import String

    directory = Path(tempfile.mkdtemp(prefix='node_bench_'))
    params, goals = _params(directory, rate)
    log = open(directory / 'node.log', 'w')
    process = start_node(params, log)
    node = rclpy.create_node(f'node_bench_{int(rate)}')
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    stamps, first_cmd, states = [], [], []
    goal_sent = [0.0]

    cdr_stamp = struct.Struct('<iI')  # after the 4-byte CDR header: header.stamp

    def on_odom(data):
        # raw: the stamp without a Python message per tick (at 1 kHz, decoding every odom in
        # the probe takes the CPU the node needs on this 2-core machine)
        sec, nanosec = cdr_stamp.unpack_from(data, 4)
        stamps.append(sec + 1e-9 * nanosec)

    def on_cmd(message):
        if not first_cmd and goal_sent[0] and (message.linear.x or message.linear.y):
            first_cmd.append(time.monotonic() - goal_sent[0])

    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    node.create_subscription(Odometry, 'odom', on_odom, 100, raw=True)
    cmd_sub = node.create_subscription(Twist, 'cmd_vel', on_cmd, 100)
    node.create_subscription(String, 'apf_planner/state', lambda m: states.append(m.data),
                             latched)
    goal_pub = node.create_publisher(PoseStamped, 'goal_pose', 10)

    spin_for = functools.partial(spin_executor, executor)

    def send(index):
        message = PoseStamped()
        message.header.frame_id = 'map'
        message.pose.position.x, message.pose.position.y = goals[index % len(goals)]
        goal_pub.publish(message)

    try:
        spin_for(20.0, lambda: goal_pub.get_subscription_count() > 0 and stamps)
        goal_sent[0] = time.monotonic()
        send(0)
        spin_for(10.0, lambda: first_cmd)
        node.destroy_subscription(cmd_sub)  # the probe listens to odom only from here
        stamps.clear()
        begin = time.monotonic()
        index = 0
        while time.monotonic() - begin < seconds:
            spin_for(0.05)
            if states and states[-1] in ('reached', 'stuck'):
                index += 1
                states.append('sent')
                send(index)
        elapsed = stamps[-1] - stamps[0] if len(stamps) > 1 else float('nan')
        log.flush()
        node_rates = [float(m) for m in re.findall(r'\(([\d.]+) ticks/s\)',
                                                   (directory / 'node.log').read_text())]
        periods = np.diff(stamps)
        result = {'rate_hz': rate, 'obstacles': 100,
                  'odom_received_per_s': (len(stamps) - 1) / elapsed,
                  'node_ticks_per_s_per_goal_median': float(np.median(node_rates))
                  if node_rates else None,
                  'period_p50_ms': 1e3 * float(np.percentile(periods, 50)),
                  'period_p99_ms': 1e3 * float(np.percentile(periods, 99)),
                  'jitter_p50_ms': 1e3 * float(np.percentile(np.abs(periods - 1 / rate), 50)),
                  'jitter_p99_ms': 1e3 * float(np.percentile(np.abs(periods - 1 / rate), 99)),
                  'goal_to_first_cmd_vel_ms': 1e3 * first_cmd[0] if first_cmd else None,
                  'goals_completed': index}
        if rss_ticks:
            result['rss_kib_start'] = _rss_kib(process.pid)
            counted = len(stamps)
            while counted < rss_ticks and process.poll() is None:
                spin_for(0.05)
                counted = len(stamps)
                if states and states[-1] in ('reached', 'stuck'):
                    index += 1
                    states.append('sent')
                    send(index)
            result['rss_ticks'] = counted
            result['rss_kib_end'] = _rss_kib(process.pid)
        return result
    finally:
        node.destroy_node()
        stop_node(process)
        log.close()
        shutil.rmtree(directory, ignore_errors=True)


def benchmark(seconds: float = 5.0, rss_ticks: int = 100000) -> dict:
    """Run every rate in a ROS domain of its own; return the results."""
    import domain_coordinator
    import rclpy
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    with domain_coordinator.domain_id() as domain:
        os.environ['ROS_DOMAIN_ID'] = str(domain)
        rclpy.init()
        try:
            return {f'{int(rate)}_hz': run_rate(rate, seconds,
                                                rss_ticks if rate == RATES[-1] else 0)
                    for rate in RATES}
        finally:
            rclpy.try_shutdown()


def main(argv=None) -> int:
    """Run the node benchmark and print the JSON."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--seconds', type=float, default=5.0)
    parser.add_argument('--rss-ticks', type=int, default=100000)
    args = parser.parse_args(argv)
    print(json.dumps(benchmark(args.seconds, args.rss_ticks), indent=2))
    return 0


if __name__ == '__main__':
    sys.exit(main())
