# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
CrowdNav's crossings seen through a lidar only: the humans are what the scans show.

    python -m benchmarks.crowd_lidar [--cases 100] [--first 0] [--scenario circle]
                                     [--function auto] [--beams 360] [--range-max 8.0]
                                     [--scan-rate 10] [--noise 0.01] [--jobs 2]
                                     [--out benchmarks/results/crowd_lidar.md]

The cases and the scoring are benchmarks/crowd_node.py's ``--core`` (CrowdNav's test case i:
seed 1000 + i, 5 ORCA humans, the robot invisible to them, radius 0.3 m, 1 m/s holonomic,
20 Hz, simulated time), but the node's core is given no marker: ``obstacle_sources: [scan]``,
and every 1 / --scan-rate s a LaserScan ray-cast (sim/scan_simulation.py) from the robot's
pose against the humans' true disks at that time, Gaussian range noise of --noise m (seeded
per case and scan), no return beyond --range-max.  So the humans reach the planner as the
scan's shapes (at once, as static obstacles where the scan saw them) and, once the scan
tracker (navigation/tracks.py, ScanTracks: round objects of at least 7 points) has
confirmed their motion, as moving tracks.  --function chooses navigation.function (auto: a
lidar-only robot plans on the lidar belief's grid, world_model.AUTO_LIDAR_GRID).

The defaults are a 2-D lidar such as a TurtleBot4's RPLIDAR A1 (360 beams, 10 Hz, about 8 m
range in practice), not the LDS-01 of issue 16 (3.5 m), whose range sees a human 4 m away
only when it is already close.  Nothing here asserts; the figures are the measurement.
"""

from __future__ import annotations

import argparse
import math
import multiprocessing
from pathlib import Path
import tempfile

import numpy as np

from benchmarks.crowd_node import human_motion, humans_at, RESULTS, write_params
from benchmarks.crowd_node import _score, drive_core, table

#: The scan's smallest range (m): the RPLIDAR A1's 0.15 m.
RANGE_MIN = 0.15


def run_lidar(case: int, scenario_kind: str = 'circle', function: str = 'auto',
              beams: int = 360, range_max: float = 8.0, scan_rate: float = 10.0,
              noise: float = 0.01) -> dict:
    """Run one case through an in-process Navigator seeing the humans by lidar only."""
    from apf_planner.config.params_file import load_params_file
    from apf_planner.navigation.navigator import Navigator
    from apf_planner.ros.node_parameters import check_node_parameters
    from apf_planner.sim.scan_simulation import simulate_scan

    scenario, times, positions = human_motion(case, scenario_kind)
    radii = np.asarray(scenario.human_radii, dtype=float)
    with tempfile.TemporaryDirectory() as directory:
        values = load_params_file(str(write_params(Path(directory), scenario, True)))
    values.update({'obstacle_sources': ['scan'], 'navigation.function': function,
                   'obstacle_timeout': 1.0})
    config, node_values, param_world = check_node_parameters(values)
    navigator = Navigator(config, node_values, param_world)
    every = max(1, int(round(1.0 / (scan_rate * config.period))))
    increment = 2.0 * math.pi / beams

    def sense(i: int, t: float) -> None:  # a scan every 1 / scan_rate s, from the robot
        if i % every == 0:
            pose = navigator.pose
            disks = np.column_stack([humans_at(times, positions, t)[0], radii])
            ranges = simulate_scan((pose.x, pose.y, pose.yaw), disks, (), None, beams,
                                   RANGE_MIN, range_max, -math.pi, noise,
                                   seed=case * 100003 + i)
            navigator.take_scan(ranges, -math.pi, increment, RANGE_MIN, range_max, t, t)

    return _score(case, True, scenario, times, positions,
                  *drive_core(navigator, tuple(map(float, scenario.robot_goal)), sense))


def _job(args) -> dict:
    case, scenario, function, beams, range_max, scan_rate, noise = args
    return run_lidar(case, scenario, function, beams, range_max, scan_rate, noise)


def failure_kinds(rows: list) -> str:
    """Return the failed cases with the states they went through."""
    failed = [r for r in rows if r['status'] != 'success']
    return '\n'.join(f"- case {r['case']}: {r['status']}, gap {r['min_gap']:+.3f} m, states "
                     f"{' -> '.join(r['states'])}" for r in failed) or '- none'


def main(argv=None) -> int:
    """Run the cases, print and write the table."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--cases', type=int, default=100)
    parser.add_argument('--first', type=int, default=0)
    parser.add_argument('--scenario', default='circle', choices=('circle', 'square'))
    parser.add_argument('--function', default='auto',
                        choices=('auto', 'grid', 'sphere_world'))
    parser.add_argument('--beams', type=int, default=360)
    parser.add_argument('--range-max', type=float, default=8.0)
    parser.add_argument('--scan-rate', type=float, default=10.0)
    parser.add_argument('--noise', type=float, default=0.01)
    parser.add_argument('--jobs', type=int, default=2)
    parser.add_argument('--out', default=str(RESULTS / 'crowd_lidar.md'))
    args = parser.parse_args(argv)
    jobs = [(case, args.scenario, args.function, args.beams, args.range_max, args.scan_rate,
             args.noise) for case in range(args.first, args.first + args.cases)]
    if args.jobs > 1:
        with multiprocessing.get_context('spawn').Pool(args.jobs) as pool:
            rows = pool.map(_job, jobs)
    else:
        rows = [_job(job) for job in jobs]
    command = ('python -m benchmarks.crowd_lidar ' + ' '.join(
        f'--{name.replace("_", "-")} {value}' for name, value in vars(args).items()
        if name not in ('jobs', 'out')))
    text = (f'## CrowdNav {args.scenario} crossing through a lidar only (`{command}`)\n\n'
            + table(rows).replace('| tracking |', '| scan tracking |') + '\n\nFailures:\n'
            + failure_kinds(rows) + '\n')
    print(text)
    if args.out:
        Path(args.out).write_text(text)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
