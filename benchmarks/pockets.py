# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
U traps and pockets seen by a simulated lidar: the Navigator closed loop, without ROS.

    python -m benchmarks.pockets [--jobs 2] [--only NAME ...] [--kinematics ...] [--out FILE]
    python -m benchmarks.pockets --random N [--seed S] [--jobs 2] [--out FILE] [--only r2_13]
    python -m benchmarks.pockets --function grid ...   # navigation.function (default: auto)

Every case is a Navigator with the node's settings of test/test_node_lidar.py (scan source
only, robot_radius 0.2, control_rate 50, max_speed 1.5, obstacle_timeout 0.5, workspace
radius 6, square room walls at +-5), a lidar of 360 beams ray-cast at 10 Hz from the pose
(apf_planner/sim/scan_simulation.py), ticks at 50 Hz for at most 90 simulated seconds.  Each
geometry is run from 5 starts: the nominal start, then 4 starts and goals jittered uniformly
(start within 0.3 m, goal within 0.2 m; seeded, so the table is reproducible).  A run succeeds
when the plan ends ``reached``; the body clearance is the smallest distance from the robot's
centre, at every tick, to a real shape (box edges, room walls) minus the robot radius: it must
stay positive in every run, reached or not.  The worlds, their starts and the closed loop are
apf_planner/sim/u_traps.py (the tests drive them too); this module runs and tabulates them.

Geometries (all boxes; a U is three boxes, base and two arms, 0.3 m thick, inner size w x d
as given, the goal behind its base):

* ``node_u``: the node test's U_TRAP (inner 3.0 x 1.8 m, mouth towards the start);
* ``mouth_down``: a 2.6 x 1.8 U whose mouth faces -y, start below, goal above;
* ``wide``: inner 3.4 x 2.4;  ``narrow_deep``: inner 1.2 x 2.6;
* ``turned_30``, ``turned_135``, ``turned_250``: the 2.6 x 1.8 U turned, start in front of its
  mouth at 3 m, goal behind at 3 m;
* ``by_wall``: the U against the room wall y = 5 (its arm 0.25 m from it, less than the
  robot's diameter): only one way round;
* ``gappy``: a U of 7 separate boxes, gaps of 0.15-0.3 m between them (narrower than the
  robot's diameter, 0.4 m);
* ``inside``: the robot starts inside the node test's U, near its base.

The robot (``--base``): ``held`` (the default), a real base (sim/real_base.py: each command
on time, a period late (30 %) or lost (20 %), held at most 2 periods; odometry at 50 Hz,
5 ms late; seeded by the start's index), the Navigator in robot.source odometry, the body's
clearance measured along the whole motion (every 2 ms); ``ideal``, the Navigator's own
simulated robot (exactly one period of each command), the clearance at the ticks.

Prints a table and writes it (markdown) to ``--out`` (default benchmarks/results/pockets.md).

Held-out worlds (``--random N --seed S``): N random worlds (u_traps.random_case), none of them
tuned for: one U of three boxes, inner width 1.5-4 m, inner depth 1.5-3.5 m, walls 0.2-0.4 m
thick, turned at random and placed at random in the room (at least 0.1 m from its walls),
the start in front of its mouth (0.6-2.5 m beyond it) or behind its base, the goal on the
far side; 0-3 random pillars (disks of radius 0.15-0.35 m) or small boxes elsewhere (outside
the U's enclosing circle by 0.3 m, 0.3 m from other shapes);
robot_radius 0.2 or 0.3 (drawn per world).  A world is kept only if the start and the goal
are connected for a disc of that radius (a breadth-first search on a 0.04 m grid of the
points farther than the radius plus 0.02 m from every shape and inside the workspace disk),
so a failure is the planner's.  Every world is run holonomic and differential (2 N runs,
``--out`` default: none written).
"""

from __future__ import annotations

import argparse
import math
import multiprocessing
import os
import sys
import time
from typing import Optional, Sequence

import numpy as np

from apf_planner.config.params_file import load_params_file
from apf_planner.navigation.navigator import Navigator
from apf_planner.ros.node_parameters import check_node_parameters
from apf_planner.sim.u_traps import (CASES, Case, drive, node_values, random_cases, SECONDS,
                                     starts, STARTS)

DEFAULT_OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'results', 'pockets.md')
DEFAULTS = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                        'config', 'planner.yaml')
#: ``--check paper``: the one-period end-point safety check (the paper_*.yaml files) instead
#: of the defaults' (robot/rollout.py rule 5), to measure what the longer check changes.
PAPER_CHECK = {'safety.command_hold_periods': 1.0, 'safety.margin': 0.0}
CHECK: dict = {}


def run(case: Case, start, goal, kinematics: str = 'holonomic',
        seconds: float = SECONDS, function: str = 'auto', held: Optional[int] = None) -> dict:
    """
    Drive one case from ``start`` (u_traps.drive) with a Navigator of the node's settings.

    ``function``: navigation.function (grid: the lidar belief, scan_belief.py).  ``held``:
    the seed of a real base (sim/real_base.py) whose odometry the Navigator gets; None: the
    Navigator's own simulated robot.
    """
    values = node_values(load_params_file(DEFAULTS), start, kinematics, case.radius,
                         held=held is not None)
    values['navigation.function'] = function
    values.update(CHECK)
    return drive(Navigator(*check_node_parameters(values)), case, goal, seconds, held=held)


def _job(args) -> tuple:
    name, k, kinematics, function, held = args
    case = next(c for c in CASES if c.name == name)
    start, goal = starts(case)[k]
    return name, k, kinematics, run(case, start, goal, kinematics, function=function,
                                    held=k if held else None)


def _random_job(args) -> tuple:
    count, seed, i, kinematics, function, held = args
    case = random_cases(count, seed)[i]
    return case, kinematics, run(case, np.array(case.start), np.array(case.goal), kinematics,
                                 function=function, held=i if held else None)


def _run_all(job, jobs: list, workers: int) -> list:
    """Return [job(j) for j in jobs], on ``workers`` processes; print the wall time."""
    started = time.perf_counter()
    if workers > 1:
        with multiprocessing.Pool(workers) as pool:
            results = pool.map(job, jobs, chunksize=1)
    else:
        results = [job(j) for j in jobs]
    print(f'({time.perf_counter() - started:.0f} s wall)', file=sys.stderr)
    return results


def random_table(results: list) -> str:
    """Markdown summary of the held-out runs: per radius and kinematics, then the failures."""
    lines = ['| robot_radius | kinematics | reached | min body clearance (m) | mean time (s) |',
             '|---|---|---|---|---|']
    groups = sorted({(c.radius, k) for c, k, _ in results}, key=lambda g: (g[1], g[0]))
    for radius, kin in groups + [(None, None)]:
        rows = [r for c, k, r in results
                if radius is None or (c.radius == radius and k == kin)]
        ok = [r for r in rows if r['state'] == 'reached']
        mean = np.mean([r['time'] for r in ok]) if ok else float('nan')
        head = ('| **all** | |' if radius is None else f'| {radius:.1f} | {kin} |')
        lines.append(f'{head} {len(ok)}/{len(rows)} ({100.0 * len(ok) / max(len(rows), 1):.0f}'
                     f' %) | {min(r["clearance"] for r in rows):.3f} | {mean:.1f} |')
    lines += ['', '| world | radius | kinematics | start -> goal | end | reason |',
              '|---|---|---|---|---|---|']
    for c, k, r in results:
        if r['state'] != 'reached':
            s = tuple(round(v, 2) for v in c.start)
            g = tuple(round(v, 2) for v in c.goal)
            lines.append(f"| {c.name} | {c.radius} | {k} | {s} -> {g} | {r['end']} | "
                         f"{r['state']}: {r['reason'][:70]} |")
    return '\n'.join(lines)


def table(results: list, kinematics: Sequence[str]) -> str:
    """Markdown table: per geometry and kinematics, reached / runs, worst clearance."""
    lines = ['| geometry | kinematics | reached | min body clearance (m) | mean time (s) |'
             ' failures (end point: reason) |',
             '|---|---|---|---|---|---|']
    total = reached = 0
    worst = math.inf
    for kin in kinematics:
        for case in CASES:
            rows = [r for n, _, k, r in results if n == case.name and k == kin]
            if not rows:
                continue
            ok = [r for r in rows if r['state'] == 'reached']
            total, reached = total + len(rows), reached + len(ok)
            low = min(r['clearance'] for r in rows)
            worst = min(worst, low)
            fails = '; '.join(f"{r['end']}: {r['reason'][:60]}" for r in rows
                              if r['state'] != 'reached')
            mean = np.mean([r['time'] for r in ok]) if ok else float('nan')
            lines.append(f'| {case.name} | {kin} | {len(ok)}/{len(rows)} | {low:.3f} | '
                         f'{mean:.1f} | {fails} |')
    lines.append(f'| **all** | | **{reached}/{total}** ({100.0 * reached / max(total, 1):.0f} %)'
                 f' | {worst:.3f} | | |')
    return '\n'.join(lines)


def main(argv: Optional[Sequence[str]] = None) -> None:
    """Run the cases (in parallel), print and write the table."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--jobs', type=int, default=2)
    parser.add_argument('--only', nargs='*', default=None)
    parser.add_argument('--kinematics', nargs='*', default=['holonomic'])
    parser.add_argument('--differential', nargs='*',
                        default=['node_u', 'mouth_down', 'by_wall', 'gappy'],
                        help='geometries also run with differential kinematics')
    parser.add_argument('--out', default=DEFAULT_OUT)
    parser.add_argument('--random', type=int, default=0, metavar='N',
                        help='run N random held-out U worlds instead of the fixed table')
    parser.add_argument('--seed', type=int, default=1)
    parser.add_argument('--function', default='auto', choices=['auto', 'sphere_world', 'grid'],
                        help='navigation.function (grid: the lidar belief)')
    parser.add_argument('--base', choices=('held', 'ideal'), default='held',
                        help='the robot: a real base (commands held, late or lost; odometry '
                             'at 50 Hz, late: sim/real_base.py, seeded by the run) or the '
                             'ideal simulated one')
    parser.add_argument('--check', choices=('default', 'paper'), default='default',
                        help='the safety check: the defaults\' or the paper\'s one-period one')
    args = parser.parse_args(argv)
    CHECK.clear()
    CHECK.update(PAPER_CHECK if args.check == 'paper' else {})
    if args.random:
        return random_main(args)
    names = [c.name for c in CASES if args.only is None or c.name in args.only]
    held = args.base == 'held'
    jobs = [(n, k, 'holonomic', args.function, held) for n in names for k in range(STARTS)]
    jobs += [(n, k, 'differential', args.function, held) for n in names
             if n in args.differential
             for k in range(STARTS)]
    text = table(_run_all(_job, jobs, args.jobs), ['holonomic', 'differential'])
    print(text)
    if args.out:
        with open(args.out, 'w') as handle:
            handle.write('# U traps and pockets seen by a simulated lidar '
                         f'(python -m benchmarks.pockets --base {args.base} --check '
                         f'{args.check})\n\n'
                         + text + '\n')


def random_main(args) -> None:
    """Run the held-out random worlds, holonomic and differential; print (and write)."""
    names = [c.name for c in random_cases(args.random, args.seed)]
    jobs = [(args.random, args.seed, i, k, args.function, args.base == 'held')
            for i in range(args.random) if args.only is None or names[i] in args.only
            for k in ('holonomic', 'differential')]
    text = random_table(_run_all(_random_job, jobs, args.jobs))
    print(text)
    if args.out and args.out != DEFAULT_OUT:
        with open(args.out, 'w') as handle:
            handle.write(f'# Held-out random U worlds (python -m benchmarks.pockets --random '
                         f'{args.random} --seed {args.seed})\n\n' + text + '\n')


if __name__ == '__main__':
    main()
