# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Peers on the same worlds: pgflow's potential-flow (panel method) guidance, beside the hybrid.

Parameter mapping (as faithful as pgflow's API allows):
- each disk obstacle becomes a 16-gon "building" circumscribing it (pgflow takes polygons);
- the vehicle moves max_speed 1.0 m/s with delta_t 0.05 s (the same 0.05 m step), arrival
  distance = goal_tolerance 0.05 m, sink (goal) strength 5 and source strengths 1 / 0.5
  (pgflow's defaults); the disk workspace is not modelled (pgflow has no bounded arena), a
  path that leaves it counts as a failure;
- a plan ends when the vehicle arrives or after the same 20000-step budget cap as ours (here
  2000 steps: the peer's per-step cost makes the full budget impractical; the cap is
  reported).

python-motion-planning is not run: its APF is a path-tracking controller (it needs a global
path, an ESDF grid and a dynamic robot in its gymnasium toy simulator), not a planner that a
start, a goal and disks map onto.  See the README.
"""

from __future__ import annotations

import time
import warnings

import numpy as np

from apf_planner.parameters import PlannerConfig
from apf_planner.planning import plan
from apf_planner.random_worlds import random_scenario

STEP_CAP = 2000


def _polygon(cx: float, cy: float, r: float, sides: int = 16) -> list:
    angles = np.linspace(0.0, 2.0 * np.pi, sides, endpoint=False)
    outer = r / np.cos(np.pi / sides)  # circumscribed: the polygon contains the disk
    return [[cx + outer * np.cos(a), cy + outer * np.sin(a), 1.0] for a in angles]


def pgflow_plan(world, start, goal, tolerance: float = 0.05) -> dict:
    """Plan with pgflow; return status, steps, path length and time (ms)."""
    from pgflow.arena import ArenaMap
    from pgflow.building import Building
    from pgflow.cases import Case
    from pgflow.utils.simulation_utils import step_simulation
    from pgflow.vehicle import Vehicle
    started = time.perf_counter()
    case = Case('apf_planner_benchmark')
    case.buildings = [Building(_polygon(x, y, r)) for (x, y), r in
                      zip(world.obstacle_centers, world.effective_radii)]
    vehicle = Vehicle(source_strength=1.0, imag_source_strength=0.5)
    vehicle.Set_Goal(goal=[float(goal[0]), float(goal[1]), 0.5], goal_strength=5)
    vehicle.set_initial_position([float(start[0]), float(start[1]), 0.5])
    vehicle.max_speed, vehicle.delta_t, vehicle.ARRIVAL_DISTANCE = 1.0, 0.05, tolerance
    case.vehicle_list = [vehicle]
    case.arena = ArenaMap(buildings=case.buildings)
    with warnings.catch_warnings():
        warnings.simplefilter('ignore')
        steps = 0
        while vehicle.state != 1 and steps < STEP_CAP:
            step_simulation(case)
            steps += 1
    elapsed = 1000.0 * (time.perf_counter() - started)
    path = np.array(vehicle.path)[:, :2]
    free = bool(np.all(world.surface_distances(path) > 0.0)
                and np.all(world.boundary_distance(path) > 0.0))
    reached = vehicle.state == 1 and free
    return {'status': 'reached' if reached else ('collision' if not free else 'stuck'),
            'steps': steps, 'plan_ms': elapsed,
            'path_length': float(np.sum(np.hypot(*np.diff(path, axis=0).T)))}


def _ours(world, start, goal) -> dict:
    config = PlannerConfig.from_parameters({'start': [float(v) for v in start],
                                            'goal': [float(v) for v in goal]})
    plan(config, world=world)  # warm
    started = time.perf_counter()
    result = plan(config, world=world)
    return {'status': result.status, 'steps': result.steps,
            'plan_ms': 1000.0 * (time.perf_counter() - started),
            'path_length': result.path_length}


def benchmark(worlds_per_size: int = 10, sizes=(5, 20)) -> dict:
    """Return pgflow and the hybrid on the paper worlds and on random worlds."""
    try:
        import pgflow  # noqa: F401
    except ImportError:
        return {'pgflow': 'not installed (pip install -r requirements-bench.txt)'}
    from benchmarks.run import ROOT
    from apf_planner.parameters import load_params_file
    results = {}
    cases = []
    for name in ('paper_goal_far', 'paper_goal_near_obstacle', 'paper_local_minimum'):
        config = PlannerConfig.from_parameters(
            load_params_file(str(ROOT / 'config' / f'{name}.yaml')))
        cases.append((name, config.world(), config.start, config.goal))
    for n in sizes:
        for index in range(worlds_per_size):
            scenario = random_scenario(n, 50000 + 100 * n + index)
            cases.append((f'random_N{n}', scenario.world, scenario.start, scenario.goal))
    rows = []
    for name, world, start, goal in cases:
        rows.append((name, pgflow_plan(world, start, goal), _ours(world, start, goal)))
    for name in dict.fromkeys(r[0] for r in rows):
        group = [r for r in rows if r[0] == name]
        peer_ms = [r[1]['plan_ms'] for r in group]
        ours_ms = [r[2]['plan_ms'] for r in group]
        results[name] = {
            'plans': len(group),
            'pgflow_success': sum(r[1]['status'] == 'reached' for r in group) / len(group),
            'hybrid_success': sum(r[2]['status'] == 'reached' for r in group) / len(group),
            'pgflow_mean_ms': float(np.mean(peer_ms)), 'hybrid_mean_ms': float(np.mean(ours_ms)),
            'time_ratio_pgflow_over_hybrid': float(np.mean(np.array(peer_ms)
                                                           / np.array(ours_ms))),
            'pgflow_statuses': [r[1]['status'] for r in group]}
    results['step_cap'] = STEP_CAP
    return results
