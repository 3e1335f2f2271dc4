# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
A lidar-only Navigator in generated buildings: the lidar belief's grid against the sphere world.

    python -m benchmarks.belief [--worlds rooms_and_doorways long_corridor rack_between]
                                [--seeds 1 2] [--functions grid sphere_world] [--jobs 2]
                                [--window 12] [--out FILE]
    python -m benchmarks.belief --cost     # one build's parts, per window size

Every run is a Navigator (the node's core, navigation/navigator.py) with the scan source only
(no map), robot_radius 0.22, 0.5 m/s, 20 Hz, holonomic, the default parameters otherwise,
the workspace a disk about the building that holds it; its only view of the building is a
simulated LDS-01 scan (sim/grid_lidar.simulate_grid_scan: 360 beams, 0.12-3.5 m, ray-cast
on the building's grid) at 10 Hz from its pose.  The planning world is built at once
(background off: the same builds as the node's, without the thread).  ``grid``: the lidar
belief (navigation/scan_belief.py, window ``--window`` m); ``sphere_world``: the scan's
circles (world/builder.py), as before.  Each world (sim/map_worlds.py, seeds ``--seeds``) is
run from the centre of its start region to the centre of its goal region, for at most
TIME_FACTOR times the straight line at max_speed plus SLACK seconds.  Reported: reached, the
least true clearance of the body (exact squares, sim/grid_clearance.py), the simulated time,
the fields computed, the wall time.  Nothing here asserts.

``--cost``: the parts of one belief build (navigation/scan_belief.py) at windows of 6, 12 and
24 m in rooms_and_doorways(1) from its start: writing one LDS-01 scan in, the planning
GridWorld, the blocked rule's path check, the field; and the ratio of a build that keeps its
field to one that computes it (one process, so the ratio holds under load).
"""

from __future__ import annotations

import argparse
import math
import multiprocessing
import sys
import time

import numpy as np

from apf_planner.config.planner_config import PlannerConfig
from apf_planner.config.table import default_values
from apf_planner.fields.field_path import field_blocked
from apf_planner.fields.grid_kernel import navigation_field
from apf_planner.navigation import scan_belief
from apf_planner.navigation.navigator import Navigator
from apf_planner.ros.node_parameters import check_node_parameters
from apf_planner.sim import map_worlds
from apf_planner.sim.grid_clearance import true_clearance
from apf_planner.sim.grid_lidar import (LDS01_BEAMS, LDS01_RANGE_MAX, LDS01_RANGE_MIN,
                                        simulate_grid_scan)

RADIUS, SPEED, RATE = 0.22, 0.5, 20.0
#: A scan every this many ticks (10 Hz at 20 Hz).
SCAN_EVERY = 2
#: A run ends after TIME_FACTOR x the straight line at max_speed + SLACK s (the benchmark's).
TIME_FACTOR, SLACK = 4.0, 30.0


def centre(box) -> list:
    """Return the centre [x, y] of a box (x0, y0, x1, y1)."""
    return [(box[0] + box[2]) / 2.0, (box[1] + box[3]) / 2.0]


def run(task) -> dict:
    """Drive one world with one function (the module's rules); return its outcome."""
    name, seed, function, window = task
    world = getattr(map_worlds, name)(seed)
    width, height = world.grid.size
    start, goal = centre(world.start_region), centre(world.goal_region)
    values = default_values(include_node=True)
    values.update({'obstacle_sources': ['scan'], 'robot_radius': RADIUS, 'max_speed': SPEED,
                   'control_rate': RATE, 'start': start, 'goal': [], 'obstacles.x': [],
                   'obstacles.y': [], 'obstacles.radius': [], 'navigation.function': function,
                   'grid.window_size': float(window),
                   'workspace.center': [width / 2.0, height / 2.0],
                   'workspace.radius': float(np.hypot(width, height))})
    nav = Navigator(*check_node_parameters(values))

    def scan(now: float) -> None:
        pose = nav.pose
        ranges = simulate_grid_scan(world.grid, (pose.x, pose.y, pose.yaw))
        nav.take_scan(ranges, 0.0, 2.0 * math.pi / LDS01_BEAMS, LDS01_RANGE_MIN,
                      LDS01_RANGE_MAX, now, now)

    seconds = TIME_FACTOR * math.dist(start, goal) / SPEED + SLACK
    clock, poses, out, now = time.perf_counter(), [], None, 0.0
    scan(0.0)
    nav.set_goal(goal)
    for i in range(int(seconds * RATE)):
        now = i / RATE
        if i % SCAN_EVERY == 0:
            scan(now)
        out = nav.tick(now)
        poses.append(nav.pose.position)
        if out.state.final:
            break
    clearance = float(true_clearance(world.grid, RADIUS, np.array(poses)).min())
    return {'world': f'{name} {seed}', 'function': function, 'state': out.state.value,
            'reason': out.reason, 'time': now, 'clearance': clearance,
            'fields': nav.model.field_builds, 'wall': time.perf_counter() - clock}


def table(results: list) -> str:
    """Markdown: one row per run, then reached per function."""
    lines = ['| world | function | end | sim time (s) | min true clearance (m) | fields | '
             'wall (s) | reason |', '|---|---|---|---|---|---|---|---|']
    for r in results:
        lines.append(f"| {r['world']} | {r['function']} | {r['state']} | {r['time']:.1f} | "
                     f"{r['clearance']:.3f} | {r['fields']} | {r['wall']:.0f} | "
                     f"{r['reason'][:60]} |")
    lines += ['', '| function | reached | min true clearance (m) |', '|---|---|---|']
    for function in sorted({r['function'] for r in results}):
        rows = [r for r in results if r['function'] == function]
        ok = sum(r['state'] == 'reached' for r in rows)
        lines.append(f"| {function} | {ok}/{len(rows)} | "
                     f"{min(r['clearance'] for r in rows):.3f} |")
    return '\n'.join(lines)


def cost(repeats: int = 5) -> None:
    """Print the parts of one belief build per window size (the module's ``--cost``)."""
    world = map_worlds.rooms_and_doorways(1)
    values = default_values()
    values.update({'robot_radius': RADIUS, 'workspace.radius': 50.0, 'obstacles.x': [],
                   'obstacles.y': [], 'obstacles.radius': []})
    config = PlannerConfig.from_parameters(values)
    start, goal = centre(world.start_region), centre(world.goal_region)
    beams = scan_belief.ScanBeams(
        (start[0], start[1], 0.0), 2.0 * math.pi * np.arange(LDS01_BEAMS) / LDS01_BEAMS,
        simulate_grid_scan(world.grid, (start[0], start[1], 0.0)),
        LDS01_RANGE_MIN, LDS01_RANGE_MAX)

    def timed(job) -> float:
        clock = time.perf_counter()
        for _ in range(repeats):
            result = job()
        timed.result = result
        return (time.perf_counter() - clock) / repeats

    for size in (6.0, 12.0, 24.0):
        window = scan_belief.advance(None, size, config.grid_resolution, start, [beams])
        write = timed(lambda: scan_belief.advance(window, size, config.grid_resolution, start,
                                                  [beams]))
        grid = timed(lambda: config.grid_world(scan_belief.planning_grid(
            window, RADIUS, (0.0, 0.0), 50.0, np.zeros((0, 2)), np.zeros(0), [start, goal]),
            bounded=False))
        planning = timed.result

        def field():
            planning.cache.clear()
            return navigation_field(planning, goal)
        build = timed(field)
        made = timed.result
        check = timed(lambda: field_blocked(made, planning, start))
        print(f'window {size:g} m ({window.shape[0]}^2 cells): scan written in '
              f'{1e3 * write:.1f} ms, planning GridWorld {1e3 * grid:.1f} ms, path check '
              f'{1e3 * check:.1f} ms, field {1e3 * build:.1f} ms; a build that keeps its field '
              f'/ one that computes it = {(write + grid + check) / (write + grid + build):.2f}')


def main(argv=None) -> None:
    """Run the worlds (in parallel), print and write the table."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--worlds', nargs='+',
                        default=['rooms_and_doorways', 'long_corridor', 'rack_between'])
    parser.add_argument('--seeds', nargs='+', type=int, default=[1, 2])
    parser.add_argument('--functions', nargs='+', default=['grid', 'sphere_world'])
    parser.add_argument('--window', type=float, default=12.0)
    parser.add_argument('--jobs', type=int, default=2)
    parser.add_argument('--out', default='')
    parser.add_argument('--cost', action='store_true', help='time the parts of one build')
    args = parser.parse_args(argv)
    if args.cost:
        return cost()
    tasks = [(w, s, f, args.window) for w in args.worlds for s in args.seeds
             for f in args.functions]
    started = time.perf_counter()
    if args.jobs > 1:
        with multiprocessing.Pool(args.jobs) as pool:
            results = pool.map(run, tasks, chunksize=1)
    else:
        results = [run(t) for t in tasks]
    print(f'({time.perf_counter() - started:.0f} s wall)', file=sys.stderr)
    text = table(results)
    print(text)
    if args.out:
        with open(args.out, 'w') as handle:
            handle.write('# A lidar-only Navigator in generated buildings '
                         '(python -m benchmarks.belief)\n\n' + text + '\n')


if __name__ == '__main__':
    main()
