# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The node under hostile input: its tick rate and memory, phase by phase, in one run.

    python -m benchmarks.hostile [--rate 1000] [--seconds 5] [--json PATH]

Runs the installed planner_node on the soak's 100-obstacle world (0.05 m step) with the robot
going back and forth between two goals, and measures each phase for --seconds:

* ``calm``: a new goal when the last is reached (the reference);
* ``goal flood``: 2000 goals per second, alternating between the two goals;
* ``obstacles 500 Hz``: the 100-obstacle set re-sent 500 times per second, every message
  moved by 1 cm (each one a new world);
* ``huge messages`` (twice, to show that the memory they take is taken once): one message of
  10^4 markers (within max_obstacles, used), then after half the phase one of 10^5 (over it:
  refused, robot stopped), then the 100 again;
* ``publisher restarts``: the set published at 10 Hz by a node that is destroyed and made
  again every 0.5 s (its latched sample arrives with every new writer);
* ``calm again``: the memory after all of it.

After WARMUP s of calm, unmeasured.  The tick rate is counted from ``odom`` (one per tick,
stamped by the node's clock), compared with the calm phase of the same run.  DDS stays on
this machine (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST), in ROS_DOMAIN_ID if set, else a
domain of its own.
"""

from __future__ import annotations

import argparse
from array import array
import contextlib
import math
from pathlib import Path
import struct
import sys
import tempfile
import time

import numpy as np

from apf_planner.ros.cdr_writer import MarkerArrayWriter
from benchmarks.node_bench import _rss_kib, start_node, stop_node
from benchmarks.soak import (cpu_seconds, obstacle_markers, RESULTS, ros_session,
                             severe_lines, source, write_params, write_results)

PHASES = ('calm', 'goal flood', 'obstacles 500 Hz', 'huge messages', 'huge messages again',
          'publisher restarts', 'calm again')
#: Unmeasured seconds at the start (the node's first ticks, the first goals).
WARMUP = 3.0
#: The height (m) and colour (rgba) of the obstacle CYLINDERs sent: the node reads neither.
OBSTACLE_HEIGHT, NO_COLOUR = 1.0, (0.0, 0.0, 0.0, 0.0)


def _grid(count: int, x0: float, y0: float, size: float, radius: float) -> list:
    n = math.isqrt(count - 1) + 1
    step = size / (n - 1)
    return [(x0 + i * step, y0 + j * step, radius) for i in range(n) for j in range(n)][:count]


def marker_array_bytes(circles) -> bytes:
    """Return the CDR of a MarkerArray of CYLINDERs (map, ns obstacles, ids 0, 1, ...)."""
    circles = np.asarray(circles, dtype=float).reshape(-1, 3)
    writer = MarkerArrayWriter()
    writer.discs('map', 'obstacles', np.arange(len(circles)), circles[:, 0], circles[:, 1],
                 circles[:, 2], OBSTACLE_HEIGHT, NO_COLOUR)
    return writer.data()


def hostile(rate: float = 1000.0, seconds: float = 5.0) -> dict:
    """Run every phase (rclpy initialised by the caller); return the results."""
    import rclpy
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Odometry
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import String

    directory = Path(tempfile.mkdtemp(prefix='hostile_'))
    params, goals, world = write_params(directory, rate, 100)
    params.write_text(params.read_text().replace('max_obstacles: 1000', 'max_obstacles: 20000'))
    log_path = directory / 'node.log'
    log = open(log_path, 'w')
    process = start_node(params, log)
    node = rclpy.create_node('hostile_probe')
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    stamps = array('d')
    cdr_stamp = struct.Struct('<iI')
    node.create_subscription(Odometry, 'odom', lambda data: stamps.append(
        sum(a * b for a, b in zip(cdr_stamp.unpack_from(data, 4), (1.0, 1e-9)))), 5000,
        raw=True)
    states: list = []
    node.create_subscription(String, 'apf_planner/state', lambda m: states.append(m.data),
                             latched)
    goal_pub = node.create_publisher(PoseStamped, 'goal_pose', 10)
    obstacles_pub = node.create_publisher(type(obstacle_markers(world)), 'obstacles', latched)
    goal_messages = []
    for x, y in goals:
        message = PoseStamped()
        message.header.frame_id = 'map'
        message.pose.position.x, message.pose.position.y = x, y
        message.pose.orientation.w = 1.0
        goal_messages.append(message)
    fixed = marker_array_bytes([(float(x), float(y), float(r)) for (x, y), r in
                                zip(world.obstacle_centers, world.obstacle_radii)])
    moved = [marker_array_bytes([(float(x) + 0.01 * math.cos(0.1 * k),
                                  float(y) + 0.01 * math.sin(0.1 * k), float(r))
                                 for (x, y), r in zip(world.obstacle_centers,
                                                      world.obstacle_radii)])
             for k in range(63)]
    ten_thousand = marker_array_bytes(_grid(10000, -9.5, -9.5, 3.0, 0.01))
    hundred_thousand = marker_array_bytes(_grid(100000, -9.5, -9.5, 3.0, 0.001))
    sent = {'goals': 0, 'obstacle messages': 0, 'publisher restarts': 0}
    goal_index = [0]
    seen = [0]

    def next_goal() -> None:
        goal_index[0] += 1
        goal_pub.publish(goal_messages[goal_index[0] % 2])
        sent['goals'] += 1

    def calm(now: float, t: float) -> None:
        if len(states) > seen[0] and states[-1] in ('reached', 'stuck'):
            seen[0] = len(states)
            next_goal()

    def goal_flood(now: float, t: float) -> None:
        while sent['goals'] - flood_start[0] < 2000.0 * t:
            next_goal()

    def obstacles_500(now: float, t: float) -> None:
        while sent['obstacle messages'] - burst_start[0] < 500.0 * t:
            obstacles_pub.publish(moved[sent['obstacle messages'] % len(moved)])
            sent['obstacle messages'] += 1

    def huge(now: float, t: float) -> None:
        calm(now, t)
        if huge_stage[0] == 0:
            obstacles_pub.publish(ten_thousand)
            huge_stage[0] = 1
        elif huge_stage[0] == 1 and t >= 0.5 * seconds:
            obstacles_pub.publish(hundred_thousand)
            huge_stage[0] = 2
        elif huge_stage[0] == 2 and t >= 0.75 * seconds:
            obstacles_pub.publish(fixed)
            huge_stage[0] = 3

    restarter = {'node': None, 'made': -1.0}

    def restarts(now: float, t: float) -> None:
        calm(now, t)
        if restarter['node'] is None or t - restarter['made'] >= 0.5:
            if restarter['node'] is not None:
                executor.remove_node(restarter['node'])
                restarter['node'].destroy_node()
            source_node = rclpy.create_node(f"obstacle_source_{sent['publisher restarts']}")
            publisher = source_node.create_publisher(type(obstacle_markers(world)),
                                                     'obstacles', latched)
            publisher.publish(fixed)
            source_node.create_timer(0.1, lambda: publisher.publish(fixed))
            executor.add_node(source_node)
            restarter.update(node=source_node, made=t)
            sent['publisher restarts'] += 1

    flood_start, burst_start, huge_stage = [0], [0], [0]
    actions = dict(zip(PHASES, (calm, goal_flood, obstacles_500, huge, huge, restarts, calm)))
    phases = []
    try:
        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline and not (
                stamps and goal_pub.get_subscription_count() > 0
                and obstacles_pub.get_subscription_count() > 0):
            executor.spin_once(timeout_sec=0.01)
        if not stamps:
            raise RuntimeError(f'the node did not start:\n{log_path.read_text()}')
        obstacles_pub.publish(fixed)
        next_goal()
        warm = time.monotonic() + WARMUP
        while time.monotonic() < warm:
            calm(0.0, 0.0)
            executor.spin_once(timeout_sec=0.0005)
        for name in PHASES:
            flood_start[0], burst_start[0] = sent['goals'], sent['obstacle messages']
            huge_stage[0] = 0
            begin = time.monotonic()
            first_stamp, count_before = time.time(), len(stamps)
            cpu_before = cpu_seconds(process.pid)
            while (t := time.monotonic() - begin) < seconds and process.poll() is None:
                actions[name](time.monotonic(), t)
                executor.spin_once(timeout_sec=0.0005)
            if restarter['node'] is not None and name == 'publisher restarts':
                executor.remove_node(restarter['node'])
                restarter['node'].destroy_node()
                restarter['node'] = None
            window = np.frombuffer(stamps, dtype=float)[count_before:]
            window = window[window >= first_stamp]
            periods = np.diff(window) if window.size > 1 else np.zeros(1)
            phases.append({
                'phase': name,
                'ticks_per_s': (window.size - 1) / float(window[-1] - window[0])
                if window.size > 1 else 0.0,
                'largest_gap_ms': 1e3 * float(periods.max()),
                'rss_kib': _rss_kib(process.pid),
                'node_cpu_fraction': (cpu_seconds(process.pid) - cpu_before) / seconds,
                'sent': dict(sent)})
            if process.poll() is not None:
                raise RuntimeError(f'the node exited ({process.returncode}) in {name}')
    finally:
        node.destroy_node()
        stop_node(process)
        log.close()
    warnings, errors = severe_lines(log_path.read_text())
    calm_rate = phases[0]['ticks_per_s']
    for phase in phases:
        phase['ratio_to_calm'] = phase['ticks_per_s'] / calm_rate if calm_rate else 0.0
    result = {'rate_hz': rate, 'phase_s': seconds, 'obstacles': 100, 'phases': phases,
              'node_warnings': warnings, 'node_errors': errors,
              'source': source()}
    with contextlib.suppress(OSError):
        log_path.unlink()
        params.unlink()
        directory.rmdir()
    return result


def markdown(result: dict) -> str:
    """Return the phases as a markdown table."""
    lines = ['## The node under hostile input', '',
             f"planner_node at {result['rate_hz']:g} Hz, {result['obstacles']} obstacles, "
             f"{result['phase_s']:g} s per phase, one run (python -m benchmarks.hostile).", '',
             '| phase | ticks/s | vs calm | largest gap (ms) | RSS (MiB) | node CPU |',
             '|---|---|---|---|---|---|']
    for p in result['phases']:
        lines.append(f"| {p['phase']} | {p['ticks_per_s']:.1f} | {p['ratio_to_calm']:.3f} "
                     f"| {p['largest_gap_ms']:.1f} | {p['rss_kib'] / 1024:.1f} "
                     f"| {100 * p['node_cpu_fraction']:.0f}% |")
    last = result['phases'][-1]['sent']
    lines += ['', f"Sent: {last['goals']} goals, {last['obstacle messages']} obstacle messages "
              f"at 500 Hz, {last['publisher restarts']} publisher restarts.  Node warnings: "
              f"{len(result['node_warnings'])} (the refused 10^5-marker message gives one), "
              f"errors: {len(result['node_errors'])}.", '']
    lines += [f'    {line}' for line in result['node_warnings'][:5]]
    return '\n'.join(lines) + '\n'


def main(argv=None) -> int:
    """Run the phases, print the table, write the JSON and the markdown."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--rate', type=float, default=1000.0, help='control_rate (Hz)')
    parser.add_argument('--seconds', type=float, default=5.0, help='length of each phase (s)')
    parser.add_argument('--json', type=Path, default=RESULTS / 'hostile.json',
                        help='output JSON (the markdown goes next to it, .md)')
    args = parser.parse_args(argv)
    with ros_session():
        result = hostile(args.rate, args.seconds)
    write_results(result, markdown(result), args.json)
    return 0


if __name__ == '__main__':
    sys.exit(main())
