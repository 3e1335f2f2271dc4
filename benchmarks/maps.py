# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The planner in real maps and generated buildings (issue 16, section 5), through the rollout.

    python -m benchmarks.maps [--pairs 3] [--map-pairs 4] [--seeds 1 2 3] [--processes 2]
    python -m benchmarks.maps --choice 10     # navigation.function on random sphere worlds

Worlds: the two published maps of ../shared/maps (the TurtleBot3 world; Nav2's warehouse, at
its own 0.03 m) and generated buildings (sim/map_worlds.py: rooms_and_doorways, long_corridor,
rack_between; seeds ``--seeds``).  Pairs: seeded start/goal free cell centres that a disc of
ROBOT_RADIUS can travel between (sim/grid_paths.reachable_pairs; in the generated worlds drawn
from their start and goal regions, in the maps anywhere at least MAP_MIN_DISTANCE apart);
pairs whose start or goal lies within the grid world's conservative margin of a wall (half a
cell diagonal: world/grid_world.py rule 2) are drawn again (the count is reported).
Robot: radius 0.22 m, 0.5 m/s, 20 Hz, holonomic and differential, the default parameters
(navigation.function auto: a map is planned on the grid); ``--base held`` (the default): a real
base (sim/real_base.py: commands late or lost, held at most 2 periods, odometry at 50 Hz and
late; the clearance measured along the whole motion), ``--base ideal``: the ideal plant;
``--check paper``: the paper's one-period end-point safety check instead of the defaults'.
Cases (sim/grid_runs.py): ``known`` (the map is the belief), ``lidar`` (a belief at
grid.resolution over the map's extent, all unknown at first; LDS-01 scans at 10 Hz; the field
rebuilt when its path is blocked), ``lidar-scan`` (the same, the field rebuilt on every change
of the belief: the other policy, measured on the smaller worlds), ``known-extra`` (the map
known, but the true world has obstacles that are not on it: seeded boxes and pillars of
0.2-0.6 m on or near the pair's shortest path, never covering the start or goal, the pair
kept reachable for the disc (sim/unmapped.unmapped_obstacles, seeded by EXTRA_SEED, the
world's name and seed and the pair: the same for both drives); the planner's belief is the
map plus the LDS-01 scans ray-cast on the true world, obstacle_sources map + scan; the
clearance and the shortest path of the ratio are the true world's). Reported per world kind,
case and drive: reached, least true clearance of the body (exact squares, sim/grid_clearance.py),
path length over the exact grid shortest path (sim/grid_paths.py), simulated time, wall time,
world and field builds, failure kinds; and the time to build the world (clearance field, safety
index) and the navigation function per map size. Nothing here asserts; the table goes to
benchmarks/results/maps.md (and is copied into docs/benchmarks.md).

``--choice N``: the default of navigation.function measured: N random sphere worlds per
obstacle count (sim/random_worlds.py, the seeds of benchmarks/run.py, robot radius 0), each
planned by plan_path's loop with sphere_world and with grid (the world rasterised at
grid.resolution, every step checked against its circles); reached, path length over the exact
shortest (sim/shortest_path.py), least clearance, time per plan; written to
benchmarks/results/navigation_function.md.
"""

from __future__ import annotations

import argparse
import functools
import json
import math
import multiprocessing
import os
import platform
import sys
import time
import zlib
from typing import List, Tuple

import numpy as np

from apf_planner.config.planner_config import PlannerConfig
from apf_planner.config.table import default_values
from apf_planner.fields.grid_kernel import navigation_field
from apf_planner.sim import map_worlds
from apf_planner.sim.grid_paths import DiscGraph, reachable_pairs
from apf_planner.sim.grid_runs import run_on_grid, unknown_like
from apf_planner.sim.unmapped import Unmapped, unmapped_obstacles
from apf_planner.world.map_file import load_map
from apf_planner.world.occupancy import OccupancyGrid, UNKNOWN
from apf_planner.world.world import InvalidWorldError

ROBOT_RADIUS = 0.22          # m: a TurtleBot3 Waffle's footprint radius, about
SPEED = 0.5                  # m/s
MAPS_DIR = os.path.join(os.path.dirname(__file__), '..', '..', 'shared', 'maps')
MAPS = ('turtlebot3_world', 'warehouse')
GENERATED = ('rooms_and_doorways', 'long_corridor', 'rack_between')
#: In the published maps start and goal are drawn anywhere at least this far apart (m).
MAP_MIN_DISTANCE = 3.0
#: The published maps are cropped to their known cells and this margin (m): unknown beyond.
CROP_MARGIN = 0.5
#: The worlds where the field is also rebuilt on every change of the belief (lidar-scan).
SCAN_POLICY_WORLDS = {('rooms_and_doorways', 1), ('turtlebot3_world', 0)}
#: The pairs' seed (the worlds' seeds are --seeds).
PAIR_SEED = 7
#: The seed of the obstacles not on the map (known-extra), with the world and the pair's.
EXTRA_SEED = 16
RESULTS = os.path.join(os.path.dirname(__file__), 'results', 'maps.md')
#: ``--check paper``: the one-period end-point safety check (the paper_*.yaml files) instead
#: of the defaults' (robot/rollout.py rule 5), to measure what the longer check changes.
PAPER_CHECK = {'safety.command_hold_periods': 1.0, 'safety.margin': 0.0}
#: The run's settings (main sets them; the forked workers inherit them).
SETTINGS = {'check': {}, 'held': True, 'speed': SPEED}


def config(kinematics: str, **changes) -> PlannerConfig:
    """Return the benchmark's configuration (the defaults, radius, speed, drive)."""
    values = default_values()
    values.update({'robot_radius': ROBOT_RADIUS, 'max_speed': SETTINGS['speed'],
                   'robot.kinematics': kinematics, **SETTINGS['check'], **changes})
    return PlannerConfig.from_parameters(values)


def crop(grid: OccupancyGrid, margin: float = CROP_MARGIN) -> OccupancyGrid:
    """Return the grid cut to the bounding box of its known cells and ``margin`` around it."""
    rows, cols = np.nonzero(grid.data != UNKNOWN)
    pad = int(math.ceil(margin / grid.resolution))
    r0, c0 = max(rows.min() - pad, 0), max(cols.min() - pad, 0)
    r1, c1 = min(rows.max() + pad + 1, grid.shape[0]), min(cols.max() + pad + 1, grid.shape[1])
    origin = (grid.origin[0] + c0 * grid.resolution, grid.origin[1] + r0 * grid.resolution)
    return OccupancyGrid(grid.data[r0:r1, c0:c1].copy(), grid.resolution, origin)


@functools.lru_cache(maxsize=None)
def world(name: str, seed: int):
    """Return a named world: its truth grid, start and goal regions, least pair distance."""
    if name in MAPS:
        grid = crop(load_map(os.path.join(MAPS_DIR, f'{name}.yaml')))
        return grid, None, None, MAP_MIN_DISTANCE
    generated = getattr(map_worlds, name)(seed)
    return generated.grid, generated.start_region, generated.goal_region, 2.0


@functools.lru_cache(maxsize=None)
def graph(name: str, seed: int) -> DiscGraph:
    """Return the disc graph of a world's truth (the shortest paths' yardstick)."""
    return DiscGraph(world(name, seed)[0], ROBOT_RADIUS)


@functools.lru_cache(maxsize=None)
def pairs(name: str, seed: int, count: int) -> Tuple[np.ndarray, int]:
    """Return (count seeded pairs the planner's grid world accepts, how many were redrawn)."""
    truth, start_region, goal_region, min_distance = world(name, seed)
    drawn = reachable_pairs(truth, ROBOT_RADIUS, 4 * count, PAIR_SEED + seed, min_distance,
                            start_region, goal_region, graph=graph(name, seed))
    cfg = config('holonomic')
    planning = [cfg.grid_world(truth)]
    if not math.isclose(truth.resolution, cfg.grid_resolution):   # the lidar's belief too
        planning.append(cfg.grid_world(coarse(truth, cfg.grid_resolution)))
    kept, examined = [], 0
    for start, goal in drawn:
        examined += 1
        try:
            for world_ in planning:
                world_.check_free('start', start)
                world_.check_free('goal', goal)
        except InvalidWorldError:
            continue
        kept.append((start, goal))
        if len(kept) == count:
            break
    if len(kept) < count:
        raise RuntimeError(f'{name} {seed}: only {len(kept)} of {count} pairs are clear')
    return np.array(kept), examined - len(kept)


@functools.lru_cache(maxsize=None)
def unmapped(name: str, seed: int, count: int, index: int) -> Unmapped:
    """Return the true world of pair ``index`` in known-extra: the map and what it lacks."""
    start, goal = pairs(name, seed, count)[0][index]
    return unmapped_obstacles(world(name, seed)[0], start, goal, ROBOT_RADIUS,
                              (EXTRA_SEED, zlib.crc32(name.encode()), seed, index))


def coarse(truth: OccupancyGrid, resolution: float) -> OccupancyGrid:
    """Return ``truth``'s occupied cells at ``resolution``: every cell a square overlaps."""
    belief = unknown_at(truth, resolution)
    data = np.zeros(belief.shape, dtype=np.int8)
    rows, cols = np.nonzero(truth.data >= 65)
    inset = 1e-6
    for dx in (inset, truth.resolution - inset):
        for dy in (inset, truth.resolution - inset):
            points = np.stack([truth.origin[0] + cols * truth.resolution + dx,
                               truth.origin[1] + rows * truth.resolution + dy], axis=1)
            cells = belief.cell_of(points)
            cells = cells[belief.inside(cells)]
            data[cells[:, 0], cells[:, 1]] = 100
    return OccupancyGrid(data, resolution, belief.origin)


def failure_kind(status: str, events: List[str]) -> str:
    """Return a short name of why a run did not reach its goal."""
    last = events[-1] if events else ''
    for key, kind in (('did not reach the plan', 'lag'), ('k_max', 'stalls (k_max)'),
                      ('step budget', 'max_steps'), ('trapped at', 'APF trap')):
        if key in last:
            return kind
    return status if status != 'stuck' else 'stuck: ' + last[:40]


def one_run(task) -> dict:
    """Run one (world, seed, pair, case, drive) task; return its figures."""
    name, seed, index, count, case, kinematics = task
    truth = world(name, seed)[0]
    start, goal = pairs(name, seed, count)[0][index]
    lidar = case.startswith('lidar')
    known_map, extras = None, {}
    if case == 'known-extra':      # the truth has more than the map the planner is given
        extra = unmapped(name, seed, count, index)
        known_map, truth = truth, extra.grid
        extras = {'extras': len(extra.shapes), 'left_out': extra.left_out}
    cfg = config(kinematics)
    clock = time.perf_counter()
    try:
        run = run_on_grid(cfg, truth, start, goal, lidar=lidar,
                          replan='scan' if case == 'lidar-scan' else 'blocked',
                          belief=(unknown_at(truth, cfg.grid_resolution) if lidar else None),
                          held=100 * seed + index if SETTINGS['held'] else None,
                          known_map=known_map)
    except InvalidWorldError as error:
        return {'world': name, 'seed': seed, 'case': case, 'drive': kinematics,
                'status': 'invalid', 'ratio': math.nan, 'clearance': math.inf,
                'time': 0.0, 'wall': 0.0, 'world_builds': 0, 'field_builds': 0,
                'kind': f'invalid: {error}'[:60], 'index': index, **extras}
    wall = time.perf_counter() - clock
    shortest = (graph(name, seed) if known_map is None
                else DiscGraph(truth, ROBOT_RADIUS)).length(start, goal)
    return {'world': name, 'seed': seed, 'index': index, **extras,
            'case': case, 'drive': kinematics,
            'status': run.status, 'ratio': run.length / shortest, 'clearance': run.min_clearance,
            'time': run.ticks * cfg.period, 'wall': wall, 'world_builds': run.world_builds,
            'field_builds': run.field_builds,
            'kind': '' if run.reached else failure_kind(run.status, run.events)}


def unknown_at(truth: OccupancyGrid, resolution: float) -> OccupancyGrid:
    """Return an all-unknown belief over ``truth``'s extent at ``resolution``."""
    if math.isclose(truth.resolution, resolution):
        return unknown_like(truth)
    width, height = truth.size
    shape = (int(math.ceil(height / resolution)), int(math.ceil(width / resolution)))
    return OccupancyGrid(np.full(shape, UNKNOWN, dtype=np.int8), resolution, truth.origin)


def build_times(names_seeds, repeats: int = 3) -> List[dict]:
    """Return the world and navigation-function build times (median, s) per world."""
    rows = []
    for name, seed in names_seeds:
        truth = world(name, seed)[0]
        start, goal = pairs(name, seed, 1)[0][0]
        cfg = config('holonomic')
        for label, grid in (('map', truth), ('lidar belief', unknown_at(truth, 0.05))):
            if label == 'lidar belief' and math.isclose(truth.resolution, 0.05):
                continue
            worlds, fields = [], []
            for _ in range(repeats):
                clock = time.perf_counter()
                planning = cfg.grid_world(truth if label == 'map' else grid)
                middle = time.perf_counter()
                navigation_field(planning, goal)
                worlds.append(middle - clock)
                fields.append(time.perf_counter() - middle)
            rows.append({'world': f'{name} ({label})' if name in MAPS else f'{name} {seed}',
                         'cells': f'{grid.shape[1]} x {grid.shape[0]}',
                         'size': f'{grid.size[0]:.1f} x {grid.size[1]:.1f} m @ '
                                 f'{grid.resolution:g} m',
                         'world_ms': 1e3 * float(np.median(worlds)),
                         'field_ms': 1e3 * float(np.median(fields))})
    return rows


def summarise(results: List[dict]) -> List[str]:
    """Return the markdown rows of the results, per world kind, case and drive."""
    lines = ['| world | case | drive | runs | reached | min clearance (m) | mean ratio | '
             'max ratio | mean time (s) | mean wall (s) | world / field builds | failures |',
             '|---|---|---|---|---|---|---|---|---|---|---|---|']
    keys = sorted({(r['world'], r['case'], r['drive']) for r in results},
                  key=lambda k: (k[1], k[0], k[2]))
    for key in keys + sorted({('all', r['case'], r['drive']) for r in results},
                             key=lambda k: (k[1], k[2])):
        group = [r for r in results if (r['world'] if key[0] != 'all' else 'all', r['case'],
                                        r['drive']) == key]
        reached = [r for r in group if r['status'] == 'reached']
        ratios = [r['ratio'] for r in reached]
        kinds = sorted({r['kind'] for r in group if r['kind']})
        name = f'**{key[0]}**' if key[0] == 'all' else key[0]
        lines.append(
            f"| {name} | {key[1]} | {key[2]} | {len(group)} | {len(reached)}/{len(group)} "
            f"({100.0 * len(reached) / len(group):.0f} %) | "
            f"{min(r['clearance'] for r in group):.3f} | "
            f"{np.mean(ratios) if ratios else math.nan:.3f} | "
            f"{max(ratios) if ratios else math.nan:.3f} | "
            f"{np.mean([r['time'] for r in group]):.1f} | "
            f"{np.mean([r['wall'] for r in group]):.1f} | "
            f"{np.mean([r['world_builds'] for r in group]):.0f} / "
            f"{np.mean([r['field_builds'] for r in group]):.1f} | "
            f"{', '.join(kinds) or '-'} |")
    return lines


def choice(worlds: int, out: str) -> None:
    """Write the sphere_world / grid table of ``--choice`` (module docstring)."""
    from apf_planner.offline.planning import plan
    from apf_planner.sim.random_worlds import random_scenario
    from apf_planner.sim.shortest_path import visibility_shortest_path
    lines = ['# navigation.function on random sphere worlds (python -m benchmarks.maps '
             f'--choice {worlds})', '',
             f'{worlds} worlds per N (seeds of benchmarks/run.py), robot radius 0, defaults; '
             'grid: the world rasterised at grid.resolution 0.05 m, every step checked '
             'against its circles. Ratio: length over the exact shortest path (reached runs).',
             '', '| N | navigation.function | reached | mean ratio | max ratio | '
             'min clearance (m) | mean time per plan (ms) |', '|---|---|---|---|---|---|---|']
    for n in (5, 20, 50):
        rows = {'sphere_world': [], 'grid': []}
        for index in range(worlds):
            scenario = random_scenario(n, 10000 + 1000 * n + index)
            shortest = visibility_shortest_path(scenario.world, scenario.start, scenario.goal)
            for function, runs in rows.items():
                values = {**default_values(), 'start': scenario.start.tolist(),
                          'goal': scenario.goal.tolist(), 'navigation.function': function,
                          'obstacles.x': scenario.world.obstacle_centers[:, 0].tolist(),
                          'obstacles.y': scenario.world.obstacle_centers[:, 1].tolist(),
                          'obstacles.radius': scenario.world.obstacle_radii.tolist()}
                clock = time.perf_counter()
                result = plan(PlannerConfig.from_parameters(values))
                elapsed = time.perf_counter() - clock
                path = np.array(result.path)
                clearance = min(scenario.world.surface_distances(path).min(),
                                scenario.world.boundary_distance(path).min())
                runs.append((result.status == 'reached', result.path_length / shortest,
                             float(clearance), elapsed))
        for function, runs in rows.items():
            ratios = [r[1] for r in runs if r[0]]
            lines.append(f'| {n} | {function} | {len(ratios)}/{len(runs)} | '
                         f'{np.mean(ratios):.3f} | {max(ratios):.3f} | '
                         f'{min(r[2] for r in runs):.3f} | '
                         f'{1e3 * np.mean([r[3] for r in runs]):.0f} |')
    lines += ['', f'Load average {os.getloadavg()[0]:.1f} at the end (shared 2-core machine).']
    text = '\n'.join(lines) + '\n'
    with open(out, 'w', encoding='utf-8') as stream:
        stream.write(text)
    print(text)


def main(argv=None) -> None:
    """Run the benchmark and write the tables."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--pairs', type=int, default=3, help='pairs per generated world')
    parser.add_argument('--map-pairs', type=int, default=4, help='pairs per published map')
    parser.add_argument('--seeds', type=int, nargs='+', default=[1, 2, 3])
    parser.add_argument('--processes', type=int, default=2)
    parser.add_argument('--cases', nargs='+', default=['known', 'lidar', 'lidar-scan'],
                        choices=['known', 'known-extra', 'lidar', 'lidar-scan'])
    parser.add_argument('--out', default=RESULTS)
    parser.add_argument('--log', default=RESULTS.replace('.md', '.jsonl'),
                        help='every run as a JSON line, written as it ends')
    parser.add_argument('--resume', action='store_true',
                        help='append to --log, skipping the runs it already holds')
    parser.add_argument('--from-log', action='store_true',
                        help='tabulate the runs of --log (e.g. of an interrupted run)')
    parser.add_argument('--base', choices=('held', 'ideal'), default='held',
                        help='the robot: a real base (sim/real_base.py, seeded by the run) '
                             'or the ideal simulated plant')
    parser.add_argument('--check', choices=('default', 'paper'), default='default',
                        help='the safety check: the defaults\' or the paper\'s one-period one')
    parser.add_argument('--speed', type=float, default=SPEED,
                        help='max_speed (m/s); a TurtleBot3 Burger drives 0.22')
    parser.add_argument('--worlds', nargs='+', default=None, metavar='NAME',
                        help='only these worlds (generated or published)')
    parser.add_argument('--choice', type=int, default=0, metavar='N',
                        help='only the navigation.function table, N worlds per size')
    args = parser.parse_args(argv)
    SETTINGS.update({'check': PAPER_CHECK if args.check == 'paper' else {},
                     'held': args.base == 'held', 'speed': args.speed})
    if args.choice:
        choice(args.choice, os.path.join(os.path.dirname(RESULTS), 'navigation_function.md'))
        return
    names_seeds = [(name, seed) for name in GENERATED for seed in args.seeds]
    names_seeds += [(name, 0) for name in MAPS]
    if args.worlds:
        names_seeds = [(name, seed) for name, seed in names_seeds if name in args.worlds]
    if args.from_log:
        with open(args.log, encoding='utf-8') as log:
            results = [json.loads(line) for line in log if line.strip()]
        write_tables(args, names_seeds, results, math.nan)
        return
    tasks = []
    for name, seed in names_seeds:
        count = args.map_pairs if name in MAPS else args.pairs
        for case in args.cases:
            if case == 'lidar-scan' and (name, seed) not in SCAN_POLICY_WORLDS:
                continue       # the other replanning policy, on the smaller worlds only
            for kinematics in ('holonomic', 'differential'):
                tasks += [(name, seed, i, count, case, kinematics) for i in range(count)]
    order = {'known': 0, 'known-extra': 1, 'lidar': 2, 'lidar-scan': 3}
    tasks.sort(key=lambda t: (order[t[4]], t[0] == 'warehouse'))  # the quickest first
    results = []
    if args.resume:   # skip as many tasks of each (world, seed, case, drive) as the log holds
        with open(args.log, encoding='utf-8') as log:
            results = [json.loads(line) for line in log if line.strip()]
        done = {}
        for r in results:
            key = (r['world'], r['seed'], r['case'], r['drive'])
            done[key] = done.get(key, 0) + 1
        left = []
        for task in tasks:
            key = (task[0], task[1], task[4], task[5])
            if done.get(key, 0):
                done[key] -= 1
            else:
                left.append(task)
        tasks = left
    clock = time.perf_counter()
    with multiprocessing.get_context('fork').Pool(args.processes) as pool, \
            open(args.log, 'a' if args.resume else 'w', encoding='utf-8') as log:
        for result in pool.imap_unordered(one_run, tasks, chunksize=1):
            results.append(result)
            log.write(json.dumps(result) + '\n')
            log.flush()
            print(f'{len(results)} {result["world"]} {result["case"]} '
                  f'{result["drive"]}: {result["status"]} ({result["wall"]:.0f} s)',
                  file=sys.stderr, flush=True)
    total = time.perf_counter() - clock
    write_tables(args, names_seeds, results, total)


def unmapped_lines(results: List[dict]) -> List[str]:
    """Return the sentence on the obstacles not on the map of the known-extra runs, if any."""
    placed = {}                # each pair once (both drives share its obstacles)
    for r in results:
        if r['case'] == 'known-extra':
            placed[(r['world'], r['seed'], r['index'])] = (r['extras'], r['left_out'])
    if not placed:
        return []
    worlds = sorted({key[0] for key in placed})
    counts = {w: [v[0] for k, v in placed.items() if k[0] == w] for w in worlds}
    return ['', f'known-extra: {sum(v[0] for v in placed.values())} obstacles not on the map '
            f'on {len(placed)} pairs (' + ', '.join(
                f'{w} {min(c)}-{max(c)} a pair' for w, c in counts.items())
            + f'), {sum(v[1] for v in placed.values())} left out (no draw kept the rules).']


def write_tables(args, names_seeds, results, total) -> None:
    """Write the results' tables to ``args.out`` and print them."""
    redrawn = {f'{n} {s}': pairs(n, s, args.map_pairs if n in MAPS else args.pairs)[1]
               for n, s in names_seeds}
    builds = build_times([(n, s) for n, s in names_seeds if s in (0, args.seeds[0])])
    lines = ['# The planner in maps and generated buildings (python -m benchmarks.maps)', '',
             f'`python -m benchmarks.maps --pairs {args.pairs} --map-pairs {args.map_pairs} '
             f'--seeds {" ".join(map(str, args.seeds))} --processes {args.processes} '
             f'--cases {" ".join(args.cases)} --base {args.base} --check {args.check}'
             f'{f" --speed {args.speed:g}" if args.speed != SPEED else ""}'
             f'{" --worlds " + " ".join(args.worlds) if args.worlds else ""}`: '
             f'{len(results)} runs in {total / 60.0:.1f} min on {os.cpu_count()} cores '
             f'({platform.python_version()}, load average {os.getloadavg()[0]:.1f} at the '
             f'end: a shared machine, so wall times are upper bounds).', '',
             f'Radius {ROBOT_RADIUS} m, {SETTINGS["speed"]:g} m/s, 20 Hz, default parameters '
             '(navigation.function auto: grid). Ratio: path length over the exact grid '
             'shortest path of the disc (reached runs). Clearance: the body\'s least exact '
             'distance to an occupied square over every pose. Pairs redrawn for the '
             f'conservative margin: {sum(redrawn.values())} '
             f'({", ".join(f"{k}: {v}" for k, v in redrawn.items() if v) or "none"}).', '']
    lines += summarise(results) + unmapped_lines(results)
    lines += ['', 'Build times (median of 3; the world: clearance field and safety index; '
              'the field: the navigation function of one goal):', '',
              '| world | cells | size | world (ms) | navigation function (ms) |',
              '|---|---|---|---|---|']
    lines += [f"| {b['world']} | {b['cells']} | {b['size']} | {b['world_ms']:.0f} | "
              f"{b['field_ms']:.0f} |" for b in builds]
    text = '\n'.join(lines) + '\n'
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    with open(args.out, 'w', encoding='utf-8') as stream:
        stream.write(text)
    print(text)


if __name__ == '__main__':
    main()
