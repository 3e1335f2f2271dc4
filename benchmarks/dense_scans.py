# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The control rate of the node while a dense, noisy lidar floods it (issue 14's node target).

    python -m benchmarks.dense_scans [--rates 20 200] [--beams 10000] [--scan-rate 10]
                                     [--seconds 20] [--executable PATH] [--loop]

Runs the installed planner_node (or --executable: another install, to compare in the same
run) with ``obstacle_sources: [scan]`` at each control rate, and publishes LaserScans of
--beams noisy ranges (uniform in [0, 1.2 range_max): about a cluster per beam, the worst
case) at --scan-rate Hz, best effort, stamped with the probe's clock, in ``base_scan``.  The
robot is simulated, sent towards a goal 3 m ahead.  Counts the ticks from ``odom`` (one
per tick, stamped by the node) after a warm-up and prints the largest gap between ticks in
control periods (target < 2), the 99th percentile, the ticks per second and the node's
warnings.  DDS stays on this machine (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST), in
ROS_DOMAIN_ID if set, else a domain of its own.

``--loop`` measures the interpreter lock's share alone, without the node or DDS: a loop of
this process ticking at each rate (sleeping to its next deadline, as a timer does) while a
Background (ros/background.py) decodes and converts such a scan (ros/inputs.decoded_scan)
at --scan-rate, once in its thread (the code before the scan lane) and once in the scan
lane's worker process, back to back in one run (and with no scans at all: what the machine
gives a sleeping loop): the largest gap, the 99th percentile and
the gaps of 2 periods or more.  Nothing here asserts; tests never time.
"""

from __future__ import annotations

import argparse
import functools
import json
import math
import os
from pathlib import Path
import struct
import subprocess
import tempfile
import time
from typing import Optional

import numpy as np

from benchmarks.node_bench import _executable, spin_executor, stop_node

RANGE_MIN, RANGE_MAX = 0.12, 12.0


def _params(directory: Path, rate: float) -> Path:
    text = '\n'.join([
        'apf_planner:', '  ros__parameters:',
        f'    control_rate: {rate!r}', '    max_speed: 0.5', '    start: [0.0, 0.0]',
        '    goal: [3.0, 0.0]', '    workspace:', '      center: [0.0, 0.0]',
        '      radius: 8.0', '    obstacles:', '      x: []', '      y: []', '      radius: []',
        "    obstacle_sources: ['scan']", '    obstacle_timeout: 1.0'])
    path = directory / f'dense_scans_{int(rate)}.yaml'
    path.write_text(text + '\n')
    return path


def run(rate: float, beams: int, scan_rate: float, seconds: float, executable: list,
        warmup: float = 3.0) -> dict:
    """Measure the tick gaps of one control rate under the noisy scans."""
    import rclpy
    from nav_msgs.msg import Odometry
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import qos_profile_sensor_data
    from sensor_msgs.msg import LaserScan

    directory = Path(tempfile.mkdtemp(prefix='dense_scans_'))
    log_path = directory / 'node.log'
    log = open(log_path, 'w')
    process = subprocess.Popen(executable + ['--ros-args', '--params-file',
                                             str(_params(directory, rate))],
                               stdout=log, stderr=subprocess.STDOUT)
    node = rclpy.create_node(f'dense_scans_{int(rate)}')
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    stamps = []
    cdr_stamp = struct.Struct('<iI')

    def on_odom(data):
        sec, nanosec = cdr_stamp.unpack_from(data, 4)
        stamps.append(sec + 1e-9 * nanosec)

    node.create_subscription(Odometry, 'odom', on_odom, 100, raw=True)
    scan_pub = node.create_publisher(LaserScan, 'scan', qos_profile_sensor_data)
    rng = np.random.default_rng(14)
    message = LaserScan(angle_min=-math.pi, angle_increment=2.0 * math.pi / beams,
                        range_min=RANGE_MIN, range_max=RANGE_MAX)
    message.angle_max = message.angle_min + (beams - 1) * message.angle_increment
    message.header.frame_id = 'base_scan'
    spin_for = functools.partial(spin_executor, executor)
    sent = 0
    try:
        spin_for(20.0, lambda: scan_pub.get_subscription_count() > 0 and stamps)
        begin = time.monotonic()
        next_scan = begin
        counted_from = None
        while time.monotonic() - begin < warmup + seconds:
            now = time.monotonic()
            if now >= next_scan:
                next_scan += 1.0 / scan_rate
                message.ranges = rng.uniform(0.0, 1.2 * RANGE_MAX, beams).tolist()
                message.header.stamp = node.get_clock().now().to_msg()
                scan_pub.publish(message)
                sent += 1
            if counted_from is None and now - begin >= warmup:
                counted_from = len(stamps)
            spin_for(0.002)
        ticks = np.asarray(stamps[counted_from:])
        if ticks.size < 2:
            raise RuntimeError(f'no ticks counted: see {log_path}')
        periods = np.diff(ticks)
        result = {'rate_hz': rate, 'beams': beams, 'scan_rate_hz': scan_rate,
                  'scans_sent': sent, 'ticks': int(ticks.size),
                  'ticks_per_s': float((ticks.size - 1) / (ticks[-1] - ticks[0])),
                  'largest_gap_periods': float(periods.max() * rate),
                  'gap_p99_periods': float(np.percentile(periods, 99) * rate),
                  'gaps_over_2_periods': int(np.count_nonzero(periods * rate >= 2.0))}
    finally:
        stop_node(process)
        log.close()
        node.destroy_node()
    text = log_path.read_text()
    result['warnings'] = text.count('[WARN]')
    result['errors'] = text.count('[ERROR]')
    return result


def _scan_bytes(beams: int, rng) -> bytes:
    """Return a serialized LaserScan of ``beams`` noisy ranges, in base_scan."""
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import LaserScan
    message = LaserScan(angle_min=-math.pi, angle_increment=2.0 * math.pi / beams,
                        range_min=RANGE_MIN, range_max=RANGE_MAX)
    message.angle_max = message.angle_min + (beams - 1) * message.angle_increment
    message.header.frame_id = 'base_scan'
    message.ranges = rng.uniform(0.0, 1.2 * RANGE_MAX, beams).tolist()
    return serialize_message(message)


def loop_gaps(rate: float, beams: int, scan_rate: float, seconds: float,
              in_worker: Optional[bool]) -> dict:
    """Tick at ``rate`` for ``seconds`` while scans are converted beside it (None: none)."""
    from apf_planner.navigation.scan_placement import ScanJob
    from apf_planner.ros.background import Background, Isolated, Lane
    from apf_planner.ros.inputs import (decoded_scan, SCAN_JOB, SCAN_LANE, SCAN_MODULES,
                                        SCAN_WORKER_NICENESS)
    rng = np.random.default_rng(14)
    scans = [_scan_bytes(beams, rng) for _ in range(4)]
    job = ScanJob((0.0, 0.0, 0.0), (0.0, 0.0), (0.0, 0.0), 8.0, 0.2, 0.3)
    background = Background((SCAN_JOB,), lanes={
        SCAN_LANE: Lane(SCAN_WORKER_NICENESS, SCAN_MODULES if in_worker else None)})
    if in_worker:                       # the node starts the lane at configure
        background.submit(SCAN_JOB, Isolated(decoded_scan, scans[0], job, lane=SCAN_LANE))
        while background.take(SCAN_JOB) is None:
            time.sleep(0.01)
    period, stamps, converted = 1.0 / rate, [], 0
    begin = deadline = next_scan = time.monotonic()
    while time.monotonic() - begin < seconds:
        now = time.monotonic()
        stamps.append(now)
        converted += background.take(SCAN_JOB) is not None
        if now >= next_scan and in_worker is not None:
            next_scan += 1.0 / scan_rate
            data = scans[len(stamps) % len(scans)]
            background.submit(SCAN_JOB, Isolated(decoded_scan, data, job, lane=SCAN_LANE)
                              if in_worker else functools.partial(decoded_scan, data, job))
        deadline += period
        time.sleep(max(0.0, deadline - time.monotonic()))
    background.stop()
    gaps = np.diff(stamps) * rate
    where = {None: 'nowhere (no scans: the machine)', False: 'thread',
             True: 'scan lane (worker process)'}[in_worker]
    return {'rate_hz': rate, 'where': where,
            'converted': converted, 'largest_gap_periods': float(gaps.max()),
            'gap_p99_periods': float(np.percentile(gaps, 99)),
            'gaps_over_2_periods': int(np.count_nonzero(gaps >= 2.0))}


def main_loop(args) -> None:
    """Print the --loop table."""
    import sys
    from apf_planner.ros.background import SWITCH_INTERVAL
    sys.setswitchinterval(SWITCH_INTERVAL)  # as the node (ros/main.py)
    print(f'load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores')
    print('| loop rate (Hz) | conversion in | scans converted | largest gap (periods) | '
          'p99 gap (periods) | gaps >= 2 periods |')
    print('|---|---|---|---|---|---|')
    for rate in args.rates:
        for in_worker in (None, False, True):
            r = loop_gaps(rate, args.beams, args.scan_rate, args.seconds, in_worker)
            print(f"| {rate:g} | {r['where']} | {r['converted']} | "
                  f"{r['largest_gap_periods']:.2f} | {r['gap_p99_periods']:.2f} | "
                  f"{r['gaps_over_2_periods']} |")


def main(argv=None) -> None:
    """Run the benchmark and print a markdown table (and the JSON with --json)."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--rates', type=float, nargs='+', default=[20.0, 200.0])
    parser.add_argument('--beams', type=int, default=10000)
    parser.add_argument('--scan-rate', type=float, default=10.0)
    parser.add_argument('--seconds', type=float, default=20.0)
    parser.add_argument('--executable', default=None,
                        help='another planner_node to measure (default: the installed one)')
    parser.add_argument('--json', type=Path, default=None)
    parser.add_argument('--loop', action='store_true',
                        help='the loop beside the conversion, in this process (no node)')
    args = parser.parse_args(argv)
    if args.loop:
        return main_loop(args)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    os.environ.setdefault('ROS_DOMAIN_ID', str(100 + os.getpid() % 100))
    import rclpy
    rclpy.init()
    executable = [args.executable] if args.executable else _executable()
    try:
        results = [run(rate, args.beams, args.scan_rate, args.seconds, executable)
                   for rate in args.rates]
    finally:
        rclpy.try_shutdown()
    print(f'planner_node: {executable[-1]}')
    print('| control rate (Hz) | beams | scans sent | ticks/s | largest gap (periods) | '
          'p99 gap (periods) | gaps >= 2 periods | warnings | errors |')
    print('|---|---|---|---|---|---|---|---|---|')
    for r in results:
        print(f"| {r['rate_hz']:g} | {r['beams']} | {r['scans_sent']} | "
              f"{r['ticks_per_s']:.1f} | {r['largest_gap_periods']:.2f} | "
              f"{r['gap_p99_periods']:.2f} | {r['gaps_over_2_periods']} | {r['warnings']} | "
              f"{r['errors']} |")
    if args.json:
        args.json.write_text(json.dumps(results, indent=2) + '\n')


if __name__ == '__main__':
    main()
