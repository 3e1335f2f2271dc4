# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The benchmark: planners on random sphere worlds, per-step costs, paper worlds, the node.

    python -m benchmarks.run [--worlds 200] [--quick] [--skip-node] [--out benchmarks/results]

Writes results.json, results.md (the tables) and success_ratio.png into --out, and prints the
tables.  Targets are read off the tables; nothing here asserts.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import platform
import sys
import time
import timeit

import numpy as np

from apf_planner.fields import navigation_function
from apf_planner.fields import potential_field
from apf_planner.planner.hybrid import HybridPlanner, Mode
from apf_planner.config.planner_config import PlannerConfig
from apf_planner.config.params_file import load_params_file
from apf_planner.offline.planning import plan
from apf_planner.sim.random_worlds import random_scenario
from apf_planner.sim.shortest_path import visibility_shortest_path

ROOT = Path(__file__).resolve().parent.parent
SIZES = (5, 20, 50)
#: The planners compared: the package's methods with its defaults, and the paper's hybrid
#: (fixed k = 3, switching only in true traps, switch back as soon as the APF agrees).
PAPER_HYBRID = {'method': 'hybrid', 'navigation.k_per_obstacle': 0.0,
                'navigation.k_max': 100000.0, 'local_minimum.detour_ratio': 0.0,
                'navigation.release_alignment': 0.0, 'local_minimum.window_steps': 20,
                'local_minimum.min_displacement': 0.25}
METHODS = {'traditional': {'method': 'traditional'}, 'improved': {'method': 'improved'},
           'hybrid': {'method': 'hybrid'}, 'paper_hybrid': PAPER_HYBRID,
           'hybrid_differential': {'method': 'hybrid', 'robot.kinematics': 'differential'}}


def progress(iterable, **kwargs):
    """Wrap an iterable in a tqdm progress bar when tqdm is installed."""
    try:
        from tqdm import tqdm
    except ImportError:
        return iterable
    return tqdm(iterable, file=sys.stderr, **kwargs)


def world_benchmark(worlds: int, seed0: int = 10000) -> dict:
    """Plan every method on ``worlds`` random worlds per N; return the per-(method, N) stats."""
    results = {}
    for n in SIZES:
        rows = {name: [] for name in METHODS}
        for index in progress(range(worlds), desc=f'N={n:>2} worlds', leave=False):
            scenario = random_scenario(n, seed0 + 1000 * n + index)
            shortest = visibility_shortest_path(scenario.world, scenario.start, scenario.goal)
            for name, values in METHODS.items():
                config = PlannerConfig.from_parameters(
                    {**values, 'start': scenario.start.tolist(), 'goal': scenario.goal.tolist()})
                started = time.perf_counter()
                result = plan(config, world=scenario.world)
                elapsed = time.perf_counter() - started
                path = np.array(result.path)
                clearance = float(min(scenario.world.surface_distances(path).min(),
                                      scenario.world.boundary_distance(path).min()))
                rows[name].append({'reached': result.status == 'reached', 'steps': result.steps,
                                   'length': result.path_length, 'ratio': result.path_length
                                   / shortest, 'clearance': clearance,
                                   'switches': result.switches, 'k': result.k,
                                   'ms': 1000.0 * elapsed,
                                   'drive_s': result.steps * config.period})
        for name, runs in rows.items():
            reached = [r for r in runs if r['reached']]
            ratios = [r['ratio'] for r in reached]
            results[f'{name}/N={n}'] = {
                'method': name, 'N': n, 'worlds': len(runs),
                'success_rate': len(reached) / len(runs),
                'mean_steps': _mean([r['steps'] for r in reached]),
                'mean_path_length': _mean([r['length'] for r in reached]),
                'mean_ratio': _mean(ratios), 'median_ratio': _median(ratios),
                'min_clearance': float(min(r['clearance'] for r in runs)),
                'mean_switches': _mean([r['switches'] for r in runs]),
                'mean_k': _mean([r['k'] for r in runs]), 'max_k': max(r['k'] for r in runs),
                'mean_plan_ms': _mean([r['ms'] for r in runs]),
                'mean_drive_s': _mean([r['drive_s'] for r in reached])}
    return results


def _mean(values):
    return float(np.mean(values)) if len(values) else None


def _median(values):
    return float(np.median(values)) if len(values) else None


def _time_us(function, repeat: int = 7) -> float:
    """Return the best per-call time (us) of ``function`` over ``repeat`` runs."""
    timer = timeit.Timer(function)
    number, _ = timer.autorange()
    return 1e6 * min(timer.repeat(repeat=repeat, number=number)) / number


def step_cost_benchmark(sizes=(1, 10, 100, 1000, 10000)) -> dict:
    """Per-call cost (us) of each field and of one hybrid step against the obstacle count."""
    results = {}
    defaults = PlannerConfig.from_parameters({})
    for m in progress(sizes, desc='per-step cost', leave=False):
        scenario = _grid_world(m)
        world, q, goal = scenario
        gains = defaults.gains
        config = defaults.replace(start=q.tolist(), goal=goal.tolist())
        apf = HybridPlanner(config, world, goal)
        nf = HybridPlanner(config, world, goal)
        nf.mode = Mode.NAVIGATION_FUNCTION
        nf._trap_distance = 0.0  # far from the release region, as after a real switch
        results[m] = {
            'attractive_us': _time_us(lambda: potential_field.improved_attractive_gradient(
                q, goal, gains)),
            'repulsive_us': _time_us(lambda: potential_field.improved_repulsive_gradient(
                q, goal, world, gains)),
            'traditional_us': _time_us(lambda: potential_field.traditional_gradient(
                q, goal, world, gains)),
            'navigation_function_us': _time_us(lambda: navigation_function.descent_direction(
                q, goal, world, 100.0)),
            'clearance_us': _time_us(lambda: world.clearance(q)),
            'hybrid_step_apf_us': _time_us(lambda: _fresh_step(apf, q)),
            'hybrid_step_nf_us': _time_us(lambda: _fresh_step(nf, q)),
        }
    return results


def _fresh_step(planner: HybridPlanner, q: np.ndarray):
    """One planner step from q, with the trap detector kept from firing."""
    planner._monitor.reset()
    planner.steps = 0
    return planner.step(q)


def _grid_world(m: int):
    """Return a world of m small disjoint disks on a grid, a free start and a goal."""
    from apf_planner.world.world import World
    side = int(np.ceil(np.sqrt(m)))
    spacing = 14.0 / side
    xs, ys = np.meshgrid(np.arange(side) * spacing - 7.0 + spacing / 2,
                         np.arange(side) * spacing - 7.0 + spacing / 2)
    centers = np.column_stack([xs.ravel(), ys.ravel()])[:m]
    world = World.from_lists([0.0, 0.0], 10.5, centers[:, 0], centers[:, 1],
                             np.full(m, 0.2 * spacing))
    q = np.array([-7.0 + spacing, -7.0 + spacing / 2 + 0.5 * spacing]) if m > 1 \
        else np.array([-3.0, 0.5])
    return world, q, np.array([8.0, 0.3])


def world_building_benchmark(sizes=(100, 1000, 10000)) -> dict:
    """Cost of making n random (overlapping) circles a valid sphere world, as the node does."""
    from apf_planner.world.builder import build_sphere_world
    from apf_planner.world.world import World
    results = {}
    rng = np.random.default_rng(3)
    for n in sizes:
        radius = 10.0 * np.sqrt(n / 100.0)
        centers = rng.uniform(-radius, radius, size=(n, 2))
        radii = rng.uniform(0.05, 0.3, size=n)
        built = build_sphere_world([0.0, 0.0], radius, centers, radii, 0.1)
        world = built.world
        results[n] = {
            'build_ms': 1e3 * min(timeit.repeat(lambda: build_sphere_world(
                [0.0, 0.0], radius, centers, radii, 0.1), number=1, repeat=3)),
            'validate_ms': 1e3 * min(timeit.repeat(lambda: World(
                world.center, world.radius, world.obstacle_centers, world.obstacle_radii,
                world.robot_radius), number=1, repeat=3)),
            'obstacles': world.num_obstacles}
    return results


def scan_benchmark() -> dict:
    """Cost of one scan's conversion to obstacles (benchmarks/scan_bench.py)."""
    from benchmarks import scan_bench
    return {n: scan_bench.run(n, scans=10, repeats=20) for n in (360, 2000)}


def paper_world_benchmark() -> dict:
    """Full plan time (ms) of every method on the paper's worlds (best of 5)."""
    results = {}
    for name in ('paper_goal_far', 'paper_goal_near_obstacle', 'paper_local_minimum'):
        values = load_params_file(str(ROOT / 'config' / f'{name}.yaml'))
        for method in ('traditional', 'improved', 'hybrid'):
            config = PlannerConfig.from_parameters({**values, 'method': method})
            result = plan(config)
            best = min(timeit.repeat(lambda: plan(config), number=1, repeat=5))
            results[f'{name}/{method}'] = {'status': result.status, 'steps': result.steps,
                                           'path_length': result.path_length,
                                           'plan_ms': 1000.0 * best}
    return results


def markdown(results: dict) -> str:
    """Return the results as Markdown tables."""
    lines = ['## Random sphere worlds (success, path ratio to the exact shortest path)', '',
             '| method | N | worlds | success | mean steps | mean length (m) | mean ratio | '
             'median ratio | min clearance (m) | switches | mean k | plan (ms) | drive (s) |',
             '|---|---|---|---|---|---|---|---|---|---|---|---|---|']
    for row in results.get('worlds', {}).values():
        lines.append('| {method} | {N} | {worlds} | {s:.1%} | {st} | {le} | {mr} | {md} | '
                     '{cl:.4f} | {sw:.2f} | {k:.1f} | {ms:.1f} | {dr} |'.format(
                         s=row['success_rate'], st=_fmt(row['mean_steps'], '.0f'),
                         le=_fmt(row['mean_path_length'], '.2f'),
                         mr=_fmt(row['mean_ratio'], '.3f'), md=_fmt(row['median_ratio'], '.3f'),
                         cl=row['min_clearance'], sw=row['mean_switches'], k=row['mean_k'],
                         ms=row['mean_plan_ms'], dr=_fmt(row.get('mean_drive_s'), '.1f'),
                         **row))
    costs = results.get('step_cost', {})
    if costs:
        keys = list(next(iter(costs.values())))
        lines += _table('Per-call cost (us, best of 7) against the obstacle count M',
                        ['M'] + keys, [[m] + [f'{row[k]:.1f}' for k in keys]
                                       for m, row in costs.items()])
    lines += _table('Paper worlds: a full plan',
                    ['world / method', 'status', 'steps', 'path length (m)', 'plan (ms)'],
                    [[name, row['status'], row['steps'], f"{row['path_length']:.2f}",
                      f"{row['plan_ms']:.2f}"]
                     for name, row in results.get('paper_worlds', {}).items()])
    lines += _table('World building: circles to a valid sphere world (ms, best of 3)',
                    ['circles', 'build_sphere_world', 'World validation',
                     'planning obstacles'],
                    [[n, f"{row['build_ms']:.1f}", f"{row['validate_ms']:.1f}",
                      row['obstacles']]
                     for n, row in results.get('world_building', {}).items()])
    lines += _table('Scan to obstacles (a room with pillars and boxes)',
                    ['beams', 'mean (ms)', 'worst (ms)', 'clearance check (us)', 'circles'],
                    [[row['beams'], f"{row['mean_ms']:.3f}", f"{row['worst_ms']:.3f}",
                      f"{row['clearance_us']:.1f}", f"{row['circles']:.1f}"]
                     for row in results.get('scan', {}).values()])
    for section in ('node', 'peers'):
        if results.get(section):
            lines += ['', f'## {section}', '', '```', json.dumps(results[section], indent=2),
                      '```']
    return '\n'.join(lines) + '\n'


def _table(title: str, columns: list, rows: list) -> list:
    """Return the lines of a titled Markdown table (none when there are no rows)."""
    if not rows:
        return []
    return (['', f'## {title}', '', '| ' + ' | '.join(columns) + ' |',
             '|---' * len(columns) + '|']
            + ['| ' + ' | '.join(str(cell) for cell in row) + ' |' for row in rows])


def _fmt(value, spec):
    return '-' if value is None else format(value, spec)


def plot(results: dict, out: Path) -> None:
    """Plot success rate and mean path ratio against N per method."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, (left, right) = plt.subplots(1, 2, figsize=(9, 3.6), dpi=110)
    styles = {'traditional': 'o-', 'improved': 's-', 'hybrid': 'D-', 'paper_hybrid': '^--',
              'hybrid_differential': 'v-.'}
    for method in METHODS:
        rows = [r for r in results['worlds'].values() if r['method'] == method]
        ns = [r['N'] for r in rows]
        width = 3.0 if method == 'hybrid' else 1.5
        left.plot(ns, [100 * r['success_rate'] for r in rows], styles[method], label=method,
                  lw=width, mfc='none')
        right.plot(ns, [r['mean_ratio'] or np.nan for r in rows], styles[method], label=method,
                   lw=width, mfc='none')
    left.set(xlabel='obstacles N', ylabel='success (%)', title='success rate')
    right.set(xlabel='obstacles N', ylabel='mean length / shortest',
              title='path ratio (reached plans)')
    right.axhline(1.2, color='k', ls=':', lw=0.8)
    left.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / 'success_ratio.png')
    plt.close(fig)


def main(argv=None) -> int:
    """Run the benchmark and write the results."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--worlds', type=int, default=200, help='random worlds per N')
    parser.add_argument('--quick', action='store_true', help='20 worlds per N, no node runs')
    parser.add_argument('--skip-node', action='store_true', help='leave out the node runs')
    parser.add_argument('--skip-peers', action='store_true', help='leave out the peers')
    parser.add_argument('--out', default=str(ROOT / 'benchmarks' / 'results'))
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    worlds = 20 if args.quick else args.worlds
    results = {'machine': {'python': platform.python_version(), 'cpus': os.cpu_count(),
                           'numpy': np.__version__, 'worlds_per_N': worlds}}
    results['worlds'] = world_benchmark(worlds)
    results['step_cost'] = step_cost_benchmark()
    results['paper_worlds'] = paper_world_benchmark()
    results['world_building'] = world_building_benchmark()
    results['scan'] = scan_benchmark()
    if not (args.quick or args.skip_peers):
        from benchmarks import peers
        results['peers'] = peers.benchmark()
    if not (args.quick or args.skip_node):
        from benchmarks import node_bench
        results['node'] = node_bench.benchmark()
    (out / 'results.json').write_text(json.dumps(results, indent=2))
    table = markdown(results)
    (out / 'results.md').write_text(table)
    plot(results, out)
    print(table)
    return 0


if __name__ == '__main__':
    sys.exit(main())
