# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
CrowdNav's circle crossing through the node's topics: the humans as stamped markers at 20 Hz.

    python -m benchmarks.crowd_node [--cases 5] [--first 0] [--tracking on off] [--core]
                                    [--scenario circle] [--jobs 1]
                                    [--out benchmarks/results/crowd_node.md]

Each case is CrowdNav's test case i (apf_planner/sim/crowd.py: seed 1000 + i, 5 ORCA humans,
the robot invisible to them, so their motion does not depend on the robot's and is computed
first, at the benchmark's dt of 0.25 s).  A fresh planner_node per case drives its simulated
holonomic robot (radius 0.3 m, 1 m/s, 20 Hz, goal_tolerance 0.3 m: CrowdNav's success
radius) from (0, -4) to (0, 4); the humans are published on ``obstacles`` as CYLINDER
markers with stable (ns, id) and header stamps (the ROS clock) at 20 Hz, where they really
are (piecewise linear between the benchmark's steps, as they move).  Scored from ``odom``
(one pose per tick, stamped) against the humans' true positions at each stamp, the
segment between two poses sampled SUBSAMPLES times: collision = a gap below 0 before the
goal, success = ``reached`` within the time limit (25 s; CrowdNav's timeout once t >= 24 s),
else timeout.  The time is the node's reach time from the goal's send.  DDS on this machine
(ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST), in ROS_DOMAIN_ID if set, else a domain of its own.
Wall-clock driven: a loaded machine delays the node's ticks and the figures with them.

``--core``: the same cases through the node's core in-process (navigation/navigator.py, no
ROS): one markers message per tick at the tick's time, stamped, the simulated robot, the same
scoring on the robot's poses (simulated time: fast, deterministic).  The resend rule: a goal
that the node refuses (square crossing may start a human on the robot's goal; a human not yet
tracked is a static obstacle there) is sent again every tick until taken, as an operator
would; the robot holds meanwhile and the time runs from t = 0.
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import math
import multiprocessing
from pathlib import Path
import tempfile
import time

import numpy as np

from apf_planner.sim import crowd
from benchmarks.node_bench import spin_executor, start_node, stop_node
from benchmarks.soak import ros_session

RESULTS = Path(__file__).resolve().parent / 'results'
#: The humans' publication rate (Hz), as the issue's measurement of the node before tracks.
MARKER_RATE = 20.0
#: Odometry segments are checked at this many points each (a 20 Hz pose: 5 cm at 1 m/s).
SUBSAMPLES = 8
#: The node's tracking.position_noise (m): the benchmark publishes the humans' exact centres,
#: so the tracker is told a millimetre (a motion-capture system's noise), not the default
#: 0.01 m of a noisy detector, under which the humans' slow walking while they give way to
#: each other (below about 0.6 m/s at 20 Hz) is not reported and they stay static
#: obstacles that walk into the robot (cases 599 and 573 of circle crossing).
MARKER_POSITION_NOISE = 0.001
#: CrowdNav's episode: timeout once t >= TIME_LIMIT - TIMEOUT_MARGIN.
TIME_LIMIT = crowd.TIME_LIMIT - crowd.TIMEOUT_MARGIN


def human_motion(case: int, scenario: str = 'circle') -> tuple:
    """Return (scenario, step times (K,), human positions (K, N, 2)) over the time limit."""
    case_scenario = crowd.crowdnav_case(scenario, case)
    sim = crowd.CrowdSim(case_scenario)
    times, positions = [0.0], [sim.human_positions.copy()]
    while sim.time < crowd.TIME_LIMIT + 1.0:
        sim.step(np.zeros(2))  # the robot is invisible: its action moves no human
        times.append(sim.time)
        positions.append(sim.human_positions.copy())
    return case_scenario, np.array(times), np.array(positions)


def humans_at(times: np.ndarray, positions: np.ndarray, t) -> np.ndarray:
    """Return the humans' positions at times t (M,) -> (M, N, 2), linear between steps."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    out = np.empty((t.size, positions.shape[1], 2))
    for h in range(positions.shape[1]):
        for axis in range(2):
            out[:, h, axis] = np.interp(t, times, positions[:, h, axis])
    return out


def write_params(directory: Path, scenario, tracking: bool) -> Path:
    """Write the node's params file for one case."""
    start = scenario.robot_start
    text = '\n'.join([
        'apf_planner:', '  ros__parameters:',
        '    control_rate: 20.0', f'    max_speed: {float(scenario.robot_v_pref)!r}',
        f'    robot_radius: {float(scenario.robot_radius)!r}',
        f'    goal_tolerance: {float(scenario.robot_radius)!r}',
        '    workspace:', '      center: [0.0, 0.0]', '      radius: 12.0',
        f'    start: [{float(start[0])!r}, {float(start[1])!r}]', '    goal: []',
        '    obstacles:', '      x: []', '      y: []', '      radius: []',
        '    tracking:', f"      enabled: {'true' if tracking else 'false'}",
        f'      position_noise: {MARKER_POSITION_NOISE!r}',
        '    visualization_rate: 5.0'])
    path = directory / 'crowd.yaml'
    path.write_text(text + '\n')
    return path


def run_case(case: int, tracking: bool, scenario_kind: str = 'circle') -> dict:
    """Run one case through a fresh node; return its status, time and smallest gap."""
    import rclpy
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Odometry
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import String
    from visualization_msgs.msg import Marker, MarkerArray

    scenario, times, positions = human_motion(case, scenario_kind)
    radii = np.asarray(scenario.human_radii, dtype=float)
    directory = Path(tempfile.mkdtemp(prefix='crowd_node_'))
    params = write_params(directory, scenario, tracking)
    log_path = directory / 'node.log'
    log = open(log_path, 'w')
    process = start_node(params, log)
    node = rclpy.create_node(f'crowd_probe_{case}')
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    spin_for = functools.partial(spin_executor, executor)
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    odom, states = [], []

    def on_odom(message):
        stamp = message.header.stamp.sec + 1e-9 * message.header.stamp.nanosec
        odom.append((stamp, message.pose.pose.position.x, message.pose.pose.position.y))

    node.create_subscription(Odometry, 'odom', on_odom, 1000)
    node.create_subscription(String, 'apf_planner/state', lambda m: states.append(m.data),
                             latched)
    goal_pub = node.create_publisher(PoseStamped, 'goal_pose', 10)
    obstacles_pub = node.create_publisher(MarkerArray, 'obstacles', latched)
    clock = node.get_clock()
    started = None

    def publish_humans():
        now = clock.now()
        seconds = now.nanoseconds * 1e-9
        where = humans_at(times, positions, 0.0 if started is None else seconds - started)[0]
        markers = []
        for h, ((x, y), radius) in enumerate(zip(where, radii)):
            marker = Marker(ns='humans', id=h, type=Marker.CYLINDER, action=Marker.ADD)
            marker.header.frame_id = 'map'
            marker.header.stamp = now.to_msg()
            marker.pose.position.x, marker.pose.position.y = float(x), float(y)
            marker.pose.orientation.w = 1.0
            marker.scale.x = marker.scale.y = 2.0 * float(radius)
            marker.scale.z = 1.7
            markers.append(marker)
        obstacles_pub.publish(MarkerArray(markers=markers))

    timer = node.create_timer(1.0 / MARKER_RATE, publish_humans)
    try:
        spin_for(30.0, lambda: (goal_pub.get_subscription_count() > 0 and odom
                                and obstacles_pub.get_subscription_count() > 0))
        if not odom:
            raise RuntimeError(f'the node did not start:\n{log_path.read_text()}')
        spin_for(1.0)  # a few marker messages at the humans' starts
        message = PoseStamped()
        message.header.frame_id = 'map'
        message.pose.position.x, message.pose.position.y = map(float, scenario.robot_goal)
        message.pose.orientation.w = 1.0
        seen = len(states)
        started = clock.now().nanoseconds * 1e-9
        goal_pub.publish(message)
        reached_at = None

        def ended():
            return any(s in ('reached', 'stuck') for s in states[seen:])

        spin_for(TIME_LIMIT + 1.0, ended)
        if 'reached' in states[seen:]:
            reached_at = clock.now().nanoseconds * 1e-9 - started
    finally:
        node.destroy_timer(timer)
        stop_node(process)
        log.close()
        node.destroy_node()
    stamps = np.array([o[0] for o in odom]) - started
    poses = np.array([o[1:] for o in odom])
    keep = stamps >= 0.0
    return _score(case, tracking, scenario, times, positions, stamps[keep], poses[keep],
                  reached_at, states[seen:])


def run_core(case: int, tracking: bool, scenario_kind: str = 'circle') -> dict:
    """Run one case through an in-process Navigator (--core); the result as run_case's."""
    from apf_planner.navigation.navigator import Navigator
    from apf_planner.ros.node_parameters import check_node_parameters
    from apf_planner.config.params_file import load_params_file

    scenario, times, positions = human_motion(case, scenario_kind)
    radii = np.asarray(scenario.human_radii, dtype=float)
    with tempfile.TemporaryDirectory() as directory:
        values = load_params_file(str(write_params(Path(directory), scenario, tracking)))
    config, node_values, param_world = check_node_parameters(values)
    navigator = Navigator(config, node_values, param_world)
    keys = [('humans', h) for h in range(len(radii))]

    def sense(i: int, t: float) -> None:  # one markers message a tick, stamped
        navigator.set_markers(humans_at(times, positions, t)[0], radii, t, keys, t)

    return _score(case, tracking, scenario, times, positions,
                  *drive_core(navigator, tuple(map(float, scenario.robot_goal)), sense))


def drive_core(navigator, goal, sense) -> tuple:
    """
    Tick ``navigator`` to ``goal`` until reached or the time limit; ``sense(i, t)`` feeds it.

    Return (pose stamps, poses, states, reach time or None) for _score.  The resend rule
    (module docstring): a refused goal is sent again every tick.
    """
    from apf_planner.config.enums import State
    from apf_planner.world.world import InvalidWorldError

    period = navigator.config.period
    stamps, poses, states, reached_at = [0.0], [navigator.pose.position], [], None
    for i in range(int(TIME_LIMIT / period) + 2):
        t = i * period
        sense(i, t)
        if navigator.goal is None:
            with contextlib.suppress(InvalidWorldError):
                navigator.set_goal(goal)
        out = navigator.tick(t)
        stamps.append(t + period)
        poses.append(navigator.pose.position)
        if not states or states[-1] != out.state.value:
            states.append(out.state.value)
        if out.state is State.REACHED:
            reached_at = t
            break
    return np.array(stamps), np.array(poses), reached_at, states


def _score(case, tracking, scenario, times, positions, stamps, poses, reached_at,
           states) -> dict:
    """Return the case's status, time and smallest gap from the robot's stamped poses."""
    radii = np.asarray(scenario.human_radii, dtype=float)
    fractions = np.linspace(0.0, 1.0, SUBSAMPLES, endpoint=False)
    t = (stamps[:-1, None] + fractions * np.diff(stamps)[:, None]).reshape(-1)
    p = (poses[:-1, None, :] + fractions[None, :, None] * np.diff(poses, axis=0)[:, None, :]
         ).reshape(-1, 2)
    end = reached_at if reached_at is not None and reached_at < TIME_LIMIT else TIME_LIMIT
    inside = t <= end
    gaps = (np.linalg.norm(humans_at(times, positions, t[inside]) - p[inside][:, None, :],
                           axis=-1) - radii - scenario.robot_radius)
    min_gap = float(gaps.min()) if gaps.size else math.inf
    if min_gap < 0.0:
        status = crowd.COLLISION
    elif reached_at is not None and reached_at < TIME_LIMIT:
        status = crowd.SUCCESS
    else:
        status = crowd.TIMEOUT
    return {'case': case, 'tracking': tracking, 'status': status, 'time': reached_at,
            'min_gap': min_gap, 'states': [s for i, s in enumerate(states)
                                           if i == 0 or states[i - 1] != s]}


def table(rows: list) -> str:
    """Return the markdown table of the runs, one line per tracking mode."""
    lines = ['| tracking | cases | success | collision | timeout | mean success time (s) '
             '| smallest gap (m) | cases (status, time s, gap m; of more than 10, the failures) |',
             '|---|---|---|---|---|---|---|---|']
    for tracking in sorted({r['tracking'] for r in rows}, reverse=True):
        mine = [r for r in rows if r['tracking'] is tracking]
        n = len(mine)
        rate = {s: sum(r['status'] == s for r in mine) / n
                for s in (crowd.SUCCESS, crowd.COLLISION, crowd.TIMEOUT)}
        times = [r['time'] for r in mine if r['status'] == crowd.SUCCESS]
        cases = ', '.join(f"{r['case']}: {r['status']}"
                          + (f" {r['time']:.2f}" if r['time'] is not None else '')
                          + f" {r['min_gap']:+.3f}" for r in mine
                          if r['status'] != crowd.SUCCESS or n <= 10) or 'none'
        lines.append(f"| {'on' if tracking else 'off'} | {n} | {rate[crowd.SUCCESS]:.2f} | "
                     f"{rate[crowd.COLLISION]:.2f} | {rate[crowd.TIMEOUT]:.2f} | "
                     f"{np.mean(times) if times else float('nan'):.2f} | "
                     f"{min(r['min_gap'] for r in mine):+.3f} | {cases} |")
    return '\n'.join(lines)


def main(argv=None) -> int:
    """Run the cases in each tracking mode, print and write the table."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--cases', type=int, default=5)
    parser.add_argument('--first', type=int, default=0)
    parser.add_argument('--scenario', choices=sorted(crowd.SCENARIOS), default='circle')
    parser.add_argument('--tracking', nargs='+', choices=('on', 'off'), default=['on', 'off'])
    parser.add_argument('--core', action='store_true',
                        help='through an in-process Navigator (no ROS, simulated time)')
    parser.add_argument('--jobs', type=int, default=1,
                        help='worker processes for --core (the topics run one case at a time)')
    parser.add_argument('--out', default=None,
                        help="markdown file (default benchmarks/results/crowd_node[_core].md; "
                        "'-' for none)")
    args = parser.parse_args(argv)
    out = args.out or str(RESULTS / f"crowd_node{'_core' if args.core else ''}.md")
    rows = []
    work = [(case, mode == 'on', args.scenario)
            for case in range(args.first, args.first + args.cases)
            for mode in args.tracking]  # interleaved: both modes see the same machine load
    if args.core and args.jobs > 1:
        with multiprocessing.Pool(args.jobs) as pool:
            rows = pool.starmap(run_core, work, chunksize=4)
    else:
        with contextlib.nullcontext() if args.core else ros_session():
            for job in work:
                began = time.monotonic()
                rows.append((run_core if args.core else run_case)(*job))
                r = rows[-1]
                print(f"case {r['case']} tracking {'on' if r['tracking'] else 'off'}: "
                      f"{r['status']} time {r['time']} gap {r['min_gap']:+.3f} "
                      f"states {r['states']} ({time.monotonic() - began:.0f} s)", flush=True)
    where = "the node's core in-process" if args.core else "the node's topics"
    text = (f'## CrowdNav {args.scenario} crossing through {where} (`python -m '
            f"benchmarks.crowd_node --cases {args.cases} --first {args.first} "
            f"--scenario {args.scenario} --tracking {' '.join(args.tracking)}"
            f"{' --core' if args.core else ''}`)\n\n" + table(rows) + '\n')
    print(text)
    if out != '-':
        Path(out).write_text(text)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
