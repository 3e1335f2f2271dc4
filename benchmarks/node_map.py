# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The node on a published map: the tick gaps while the map's field is computed, and the run.

    python -m benchmarks.node_map [--map ../shared/maps/warehouse.yaml] [--rates 20 200]
                                  [--pairs 2] [--seed 3] [--timeout 120] [--markdown F]

Runs the installed planner_node with ``obstacle_sources: [map]`` (simulated robot, radius
0.22 m, 0.5 m/s), publishes the map once on ``map`` (latched, as map_server does) and sends
seeded goals a disc of the robot's radius can reach (sim/grid_paths.reachable_pairs), one
after the other, each from where the last run ended.  Counts the ticks from ``odom`` and
prints, per control rate and goal: how long the robot held in ``planning`` (the map's and
the goal's fields computed by the background worker) and the largest gap between ticks
then, in control periods, the largest gap over the whole run and when it came (s after the
goal's first tick), the time to ``reached`` and the body's least true clearance
(sim/grid_clearance).  DDS stays on this machine (ROS_AUTOMATIC_DISCOVERY_RANGE=
LOCALHOST), in ROS_DOMAIN_ID if set, else a domain of its own.  Nothing here asserts.
"""

from __future__ import annotations

import argparse
import array
import functools
import os
from pathlib import Path
import struct
import subprocess
import tempfile
import time

import numpy as np

from apf_planner.sim.grid_clearance import true_clearance
from apf_planner.sim.grid_paths import reachable_pairs
from apf_planner.world.map_file import load_map
from benchmarks.node_bench import _executable, spin_executor, stop_node

RADIUS, SPEED = 0.22, 0.5
SHARED_MAPS = Path(__file__).resolve().parent.parent.parent / 'shared' / 'maps'


def _map_message(grid):
    from nav_msgs.msg import OccupancyGrid
    message = OccupancyGrid()
    message.header.frame_id = 'map'
    message.info.resolution = float(grid.resolution)
    message.info.height, message.info.width = (int(n) for n in grid.shape)
    message.info.origin.position.x, message.info.origin.position.y = grid.origin
    message.info.origin.orientation.w = 1.0
    message.data = array.array('b', grid.data.tobytes())
    return message


def run(map_path: Path, rate: float, pairs: np.ndarray, timeout: float) -> list:
    """Run the goals of ``pairs`` (from the first start) at one control rate."""
    from nav_msgs.msg import OccupancyGrid, Odometry
    from geometry_msgs.msg import PoseStamped
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import String

    grid = load_map(map_path)
    directory = Path(tempfile.mkdtemp(prefix='node_map_'))
    start = pairs[0, 0]
    params = directory / 'map.yaml'
    params.write_text('\n'.join([
        'apf_planner:', '  ros__parameters:', f'    control_rate: {rate!r}',
        f'    max_speed: {SPEED!r}', f'    robot_radius: {RADIUS!r}',
        f'    start: [{float(start[0])!r}, {float(start[1])!r}]', '    goal: []',
        '    obstacles:', '      x: []', '      y: []', '      radius: []',
        "    obstacle_sources: ['map']", '    visualization_rate: 2.0']) + '\n')
    log = open(directory / 'node.log', 'w')
    process = subprocess.Popen(_executable() + ['--ros-args', '--params-file', str(params)],
                               stdout=log, stderr=subprocess.STDOUT)
    node = rclpy.create_node(f'node_map_{int(rate)}')
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    ticks, states = [], []
    cdr = struct.Struct('<iI')

    def on_odom(data):
        sec, nanosec = cdr.unpack_from(data, 4)
        ticks.append((sec + 1e-9 * nanosec, time.monotonic()))

    poses = []
    node.create_subscription(Odometry, 'odom', on_odom, 100, raw=True)
    node.create_subscription(Odometry, 'odom', lambda m: poses.append(
        (m.pose.pose.position.x, m.pose.pose.position.y)), 100)
    node.create_subscription(String, 'apf_planner/state',
                             lambda m: states.append((time.monotonic(), m.data)), latched)
    map_pub = node.create_publisher(OccupancyGrid, 'map', latched)
    goal_pub = node.create_publisher(PoseStamped, 'goal_pose', 10)
    spin_for = functools.partial(spin_executor, executor)
    results = []
    try:
        spin_for(20.0, lambda: goal_pub.get_subscription_count() > 0 and ticks)
        map_pub.publish(_map_message(grid))
        for start, goal in pairs:
            poses.clear()
            first_tick = len(ticks)
            message = PoseStamped()
            message.header.frame_id = 'map'
            message.pose.position.x, message.pose.position.y = map(float, goal)
            message.pose.orientation.w = 1.0
            sent = time.monotonic()
            states.append((sent, 'sent'))
            goal_pub.publish(message)
            spin_for(timeout, lambda: states[-1][1] in ('reached', 'stuck'))
            ended = time.monotonic()
            moving = [t for t, s in states if t >= sent and s in ('moving', 'escaping')]
            stamps = np.array([s for s, _ in ticks[first_tick:]])
            gaps = np.diff(stamps) * rate if stamps.size > 1 else np.zeros(1)
            # the ticks while held in planning (the field computed): received before moving
            received = np.array([r for _, r in ticks[first_tick:]])[1:]
            planning = gaps[received <= moving[0]] if moving else gaps
            results.append({
                'rate_hz': rate, 'goal': [round(float(v), 2) for v in goal],
                'planning_s': (moving[0] - sent) if moving else float('nan'),
                'state': states[-1][1], 'time_s': ended - sent,
                'largest_gap_periods': float(gaps.max()),
                'largest_gap_at_s': float(stamps[int(np.argmax(gaps))] - stamps[0])
                if stamps.size > 1 else 0.0,
                'planning_gap_periods': float(planning.max()) if planning.size else 0.0,
                'clearance_m': float(true_clearance(grid, RADIUS, np.array(poses)).min())
                if poses else float('nan')})
    finally:
        stop_node(process)
        log.close()
        node.destroy_node()
    return results


def main(argv=None) -> None:
    """Run the benchmark and print a markdown table."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--map', type=Path, default=SHARED_MAPS / 'warehouse.yaml')
    parser.add_argument('--rates', type=float, nargs='+', default=[20.0, 200.0])
    parser.add_argument('--pairs', type=int, default=2)
    parser.add_argument('--seed', type=int, default=3)
    parser.add_argument('--timeout', type=float, default=120.0)
    parser.add_argument('--markdown', type=Path, default=None, help='also write the table here')
    args = parser.parse_args(argv)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    os.environ.setdefault('ROS_DOMAIN_ID', str(100 + os.getpid() % 100))
    grid = load_map(args.map)
    chain = [reachable_pairs(grid, RADIUS, 1, args.seed, min_distance=3.0)[0]]
    for i in range(1, args.pairs):  # each goal reachable from the last
        x, y = chain[-1][1]
        box = (x - 1e-3, y - 1e-3, x + 1e-3, y + 1e-3)
        chain.append(reachable_pairs(grid, RADIUS, 1, args.seed + i, min_distance=3.0,
                                     start_region=box)[0])
    chain = np.array(chain)
    import rclpy
    rclpy.init()
    try:
        results = [r for rate in args.rates for r in run(args.map, rate, chain, args.timeout)]
    finally:
        rclpy.try_shutdown()
    lines = [f'{args.map.name}: {grid.shape[1]} x {grid.shape[0]} cells of '
             f'{grid.resolution:g} m',
             '| control rate (Hz) | goal | held in planning (s) | largest tick gap while '
             'planning (periods) | end | time (s) | largest tick gap (periods) | at (s) | '
             'least clearance (m) |', '|---|---|---|---|---|---|---|---|---|']
    for r in results:
        lines.append(f"| {r['rate_hz']:g} | {r['goal']} | {r['planning_s']:.2f} | "
                     f"{r['planning_gap_periods']:.2f} | {r['state']} | {r['time_s']:.1f} | "
                     f"{r['largest_gap_periods']:.2f} | {r['largest_gap_at_s']:.1f} | "
                     f"{r['clearance_m']:.3f} |")
    print('\n'.join(lines))
    if args.markdown:
        args.markdown.write_text('\n'.join(lines) + '\n')


if __name__ == '__main__':
    main()
