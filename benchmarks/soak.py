# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
A soak run of the node: memory (RSS) and tick rate over many ticks at a high control rate.

    python -m benchmarks.soak [--ticks 100000] [--rate 1000] [--obstacles 100]
                              [--obstacle-rate 5] [--json benchmarks/results/soak.json]

Runs the installed planner_node on a random world (0.05 m step at every rate), keeps the
robot going back and forth between two goals (a new goal when ~/state says reached or stuck,
at the latest every --goal-period s), re-sends the obstacle set on ``obstacles`` (latched
MarkerArray, the same positions unless --jitter) at --obstacle-rate Hz, counts the ticks from
``odom`` (one per tick, stamped by the node's clock) and samples the node's VmRSS every
second.  Writes the JSON and a markdown summary (same name, .md).  DDS stays on this machine
(ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST), in ROS_DOMAIN_ID if set, else a domain of its own.
"""

from __future__ import annotations

import argparse
from array import array
import contextlib
import functools
import json
import math
import os
from pathlib import Path
import re
import struct
import subprocess
import sys
import tempfile
import time

import numpy as np

from apf_planner.sim.random_worlds import random_scenario
from benchmarks.node_bench import _rss_kib, spin_executor, start_node, stop_node

RESULTS = Path(__file__).resolve().parent / 'results'
#: Node log lines at these severities count as warnings / errors.
WARNING = re.compile(r'^\[WARN\]', re.MULTILINE)
ERROR = re.compile(r'^\[(ERROR|FATAL)\]', re.MULTILINE)


def severe_lines(output: str) -> tuple:
    """Return (the WARN lines, the ERROR and FATAL lines) of a node's log."""
    lines = output.splitlines()
    return ([line for line in lines if WARNING.match(line)],
            [line for line in lines if ERROR.match(line)])


def write_params(directory: Path, rate: float, obstacles: int, seed: int = 2024) -> tuple:
    """Write a params file with a random world; return (path, goals, world)."""
    scenario = random_scenario(obstacles, seed=seed, radius_range=(0.2, 0.5))
    world, start = scenario.world, scenario.start
    goals = [tuple(map(float, scenario.goal)), tuple(map(float, start))]
    text = '\n'.join([
        'apf_planner:', '  ros__parameters:',
        f'    control_rate: {rate!r}', f'    max_speed: {0.05 * rate!r}',
        f'    start: [{float(start[0])!r}, {float(start[1])!r}]',
        f'    max_obstacles: {max(1000, obstacles)}',
        '    obstacles:',
        f'      x: {[float(v) for v in world.obstacle_centers[:, 0]]}',
        f'      y: {[float(v) for v in world.obstacle_centers[:, 1]]}',
        f'      radius: {[float(v) for v in world.obstacle_radii]}'])
    path = directory / 'soak.yaml'
    path.write_text(text + '\n')
    return path, goals, world


def obstacle_markers(world, offset=(0.0, 0.0)):
    """Return the MarkerArray of the world's obstacles (CYLINDERs in map), shifted."""
    from visualization_msgs.msg import Marker, MarkerArray
    markers = []
    for i, ((x, y), radius) in enumerate(zip(world.obstacle_centers, world.obstacle_radii)):
        marker = Marker(ns='obstacles', id=i, type=Marker.CYLINDER, action=Marker.ADD)
        marker.header.frame_id = 'map'
        marker.pose.position.x = float(x) + offset[0]
        marker.pose.position.y = float(y) + offset[1]
        marker.pose.orientation.w = 1.0
        marker.scale.x = marker.scale.y = 2.0 * float(radius)
        marker.scale.z = 1.0
        markers.append(marker)
    return MarkerArray(markers=markers)


def cpu_seconds(pid: int) -> float:
    """Return the CPU time (user + system, s) the process has used so far."""
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def source() -> dict:
    """Return where apf_planner was imported from, and its git commit when known."""
    import apf_planner
    root = Path(apf_planner.__file__).resolve().parent.parent
    info = {'apf_planner': str(root)}
    with contextlib.suppress(OSError, subprocess.CalledProcessError):
        def git(*args):
            return subprocess.run(['git', '-C', str(root), *args], check=True, text=True,
                                  capture_output=True).stdout.strip()
        info['git_commit'] = git('rev-parse', 'HEAD')
        info['git_dirty_files'] = len(git('status', '--porcelain', '--', 'apf_planner',
                                          'setup.py').splitlines())
    return info


def growth_slope(ticks, rss_kib) -> float:
    """Return the least-squares RSS slope in KiB per 10^4 ticks (nan with < 2 samples)."""
    if len(ticks) < 2 or np.ptp(ticks) == 0:
        return float('nan')
    return 1e4 * float(np.polyfit(np.asarray(ticks, float), np.asarray(rss_kib, float), 1)[0])


def soak(ticks: int = 100000, rate: float = 1000.0, obstacles: int = 100,
         obstacle_rate: float = 5.0, warmup: float = 10.0, goal_period: float = 0.3,
         jitter: float = 0.0) -> dict:
    """Run the node for ``ticks`` ticks (rclpy initialised by the caller); return the results."""
    import rclpy
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Odometry
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import String

    directory = Path(tempfile.mkdtemp(prefix='soak_'))
    params, goals, world = write_params(directory, rate, obstacles)
    log_path = directory / 'node.log'
    log = open(log_path, 'w')
    process = start_node(params, log)
    node = rclpy.create_node('soak_probe')
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    stamps = array('d')
    states = []
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    cdr_stamp = struct.Struct('<iI')  # after the 4-byte CDR header: header.stamp

    def on_odom(data):  # raw: the stamp without a Python message per tick
        sec, nanosec = cdr_stamp.unpack_from(data, 4)
        stamps.append(sec + 1e-9 * nanosec)

    node.create_subscription(Odometry, 'odom', on_odom, 1000, raw=True)
    node.create_subscription(String, 'apf_planner/state', lambda m: states.append(m.data),
                             latched)
    goal_pub = node.create_publisher(PoseStamped, 'goal_pose', 10)
    fixed_markers = obstacle_markers(world)
    obstacles_pub = node.create_publisher(type(fixed_markers), 'obstacles', latched)

    spin_for = functools.partial(spin_executor, executor)

    def send_goal(index):
        message = PoseStamped()
        message.header.frame_id = 'map'
        message.pose.position.x, message.pose.position.y = goals[index % len(goals)]
        message.pose.orientation.w = 1.0
        goal_pub.publish(message)

    samples = []  # (seconds since start, ticks, RSS KiB)
    goals_sent = goals_reached = goals_stuck = obstacle_sets = 0
    try:
        spin_for(30.0, lambda: (goal_pub.get_subscription_count() > 0
                                and obstacles_pub.get_subscription_count() > 0 and stamps))
        if not stamps:
            raise RuntimeError(f'the node did not start:\n{log_path.read_text()}')
        begin = time.monotonic()
        first = len(stamps)
        samples.append((0.0, 0, _rss_kib(process.pid)))
        cpu_begin = cpu_seconds(process.pid)
        next_sample, next_obstacles = begin + 1.0, begin
        send_goal(0)
        goals_sent, goal_time, seen = 1, begin, len(states)
        deadline = begin + 60.0 + 3.0 * ticks / rate
        while len(stamps) - first < ticks and process.poll() is None:
            now = time.monotonic()
            if now > deadline:
                raise RuntimeError(f'{len(stamps) - first} of {ticks} ticks by the deadline')
            if now >= next_sample:
                samples.append((now - begin, len(stamps) - first, _rss_kib(process.pid)))
                next_sample += 1.0
            if obstacle_rate > 0 and now >= next_obstacles:
                phase = 2.0 * math.pi * 0.1 * (now - begin)
                obstacles_pub.publish(obstacle_markers(
                    world, (jitter * math.cos(phase), jitter * math.sin(phase)))
                    if jitter else fixed_markers)
                obstacle_sets += 1
                next_obstacles += 1.0 / obstacle_rate
            done = len(states) > seen and states[-1] in ('reached', 'stuck')
            if done or now - goal_time >= goal_period:
                if done:
                    goals_reached += states[-1] == 'reached'
                    goals_stuck += states[-1] == 'stuck'
                send_goal(goals_sent)
                goals_sent, goal_time, seen = goals_sent + 1, now, len(states)
            spin_for(0.005)
        elapsed = time.monotonic() - begin
        samples.append((elapsed, len(stamps) - first, _rss_kib(process.pid)))
        cpu = cpu_seconds(process.pid) - cpu_begin
        counted = len(stamps) - first
        if process.poll() is not None:
            raise RuntimeError(f'the node exited ({process.returncode}) after {counted} ticks')
    finally:
        node.destroy_node()
        stop_node(process)
        log.close()
    warnings, errors = severe_lines(log_path.read_text())
    tick_stamps = np.frombuffer(stamps, dtype=float)[first:]
    periods = np.diff(tick_stamps)
    late = periods[periods > 1.5 / rate]
    warm = next(s for s in samples if s[0] >= warmup) if samples[-1][0] >= warmup \
        else samples[-1]
    after = [s for s in samples if s[0] >= warm[0]]
    result = {
        'ticks': counted, 'rate_hz': rate, 'obstacles': obstacles,
        'obstacle_rate_hz': obstacle_rate, 'obstacle_jitter_m': jitter,
        'warmup_s': warmup, 'elapsed_s': elapsed,
        'ticks_per_s': (len(tick_stamps) - 1) / float(tick_stamps[-1] - tick_stamps[0]),
        'period_p50_ms': 1e3 * float(np.percentile(periods, 50)),
        'period_p99_ms': 1e3 * float(np.percentile(periods, 99)),
        'period_max_ms': 1e3 * float(periods.max()),
        'periods_over_1_5': int(late.size),
        'ticks_missed_estimate': int(np.sum(np.round(late * rate) - 1)),
        'node_cpu_fraction': cpu / elapsed,
        'rss_kib_start': samples[0][2], 'rss_kib_warm': warm[2], 'rss_kib_end': samples[-1][2],
        'rss_kib_max': max(s[2] for s in samples),
        'rss_growth_kib_after_warmup': samples[-1][2] - warm[2],
        'rss_slope_kib_per_1e4_ticks_after_warmup': growth_slope([s[1] for s in after],
                                                                 [s[2] for s in after]),
        'goals_sent': goals_sent, 'goals_reached': goals_reached, 'goals_stuck': goals_stuck,
        'obstacle_sets_sent': obstacle_sets,
        'node_warnings': len(warnings), 'node_errors': len(errors),
        'node_warning_lines': (warnings + errors)[:10],
        'source': source(),
        'rss_samples': [{'t_s': round(t, 3), 'ticks': n, 'rss_kib': r} for t, n, r in samples],
    }
    with contextlib.suppress(OSError):
        log_path.unlink()
        directory.joinpath('soak.yaml').unlink()
        directory.rmdir()
    return result


@contextlib.contextmanager
def ros_session():
    """Initialise rclpy with DDS on this machine, in ROS_DOMAIN_ID or a domain of its own."""
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    import rclpy
    with contextlib.ExitStack() as stack:
        if 'ROS_DOMAIN_ID' not in os.environ:
            import domain_coordinator
            os.environ['ROS_DOMAIN_ID'] = str(stack.enter_context(
                domain_coordinator.domain_id()))
        rclpy.init()
        stack.callback(rclpy.try_shutdown)
        yield


def write_results(result: dict, summary: str, path: Path) -> None:
    """Print the summary; write the JSON at ``path`` and the markdown next to it (.md)."""
    print(summary)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(result, indent=2) + '\n')
    path.with_suffix('.md').write_text(summary)


def markdown(result: dict) -> str:
    """Return a short markdown summary of a soak result."""
    r = result
    mib = 1.0 / 1024.0
    lines = [
        '## Node soak (memory and tick rate)', '',
        f"{r['ticks']} ticks at {r['rate_hz']:g} Hz, {r['obstacles']} obstacles re-sent at "
        f"{r['obstacle_rate_hz']:g} Hz (jitter {r['obstacle_jitter_m']:g} m), goals back and "
        f"forth ({r['goals_sent']} sent, {r['goals_reached']} reached, {r['goals_stuck']} "
        f"stuck), {r['elapsed_s']:.1f} s.", '',
        '| RSS start (MiB) | after warm-up (MiB) | end (MiB) | growth after warm-up (MiB) '
        '| slope (KiB / 10^4 ticks) | ticks/s | period p99 (ms) | warnings | errors |',
        '|---|---|---|---|---|---|---|---|---|',
        f"| {r['rss_kib_start'] * mib:.1f} | {r['rss_kib_warm'] * mib:.1f} "
        f"| {r['rss_kib_end'] * mib:.1f} | {r['rss_growth_kib_after_warmup'] * mib:+.2f} "
        f"| {r['rss_slope_kib_per_1e4_ticks_after_warmup']:+.1f} | {r['ticks_per_s']:.1f} "
        f"| {r['period_p99_ms']:.2f} | {r['node_warnings']} | {r['node_errors']} |", '',
        *([r['note'], ''] if r.get('note') else []),
        f"Warm-up: the first {r['warmup_s']:g} s.  Targets: growth <= 2 MiB after warm-up, "
        f">= 990 ticks/s.  Periods over 1.5 control periods: {r['periods_over_1_5']} "
        f"(about {r['ticks_missed_estimate']} ticks missed); the node used "
        f"{100 * r['node_cpu_fraction']:.0f}% of a core.", '']
    return '\n'.join(lines)


def main(argv=None) -> int:
    """Run the soak, print the summary, write the JSON and the markdown."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--ticks', type=int, default=100000)
    parser.add_argument('--rate', type=float, default=1000.0, help='control_rate (Hz)')
    parser.add_argument('--obstacles', type=int, default=100)
    parser.add_argument('--obstacle-rate', type=float, default=5.0,
                        help='obstacle set re-sends per second (0: never)')
    parser.add_argument('--jitter', type=float, default=0.0,
                        help='obstacles move on a circle of this radius (m)')
    parser.add_argument('--warmup', type=float, default=10.0, help='warm-up (s)')
    parser.add_argument('--goal-period', type=float, default=0.3,
                        help='a new goal at the latest after this long (s)')
    parser.add_argument('--note', default='', help='a note kept in the results')
    parser.add_argument('--json', type=Path, default=RESULTS / 'soak.json',
                        help='output JSON (the markdown goes next to it, .md)')
    args = parser.parse_args(argv)
    with ros_session():
        result = soak(args.ticks, args.rate, args.obstacles, args.obstacle_rate, args.warmup,
                      args.goal_period, args.jitter)
    if args.note:
        result['note'] = args.note
    write_results(result, markdown(result), args.json)
    return 0


if __name__ == '__main__':
    sys.exit(main())
