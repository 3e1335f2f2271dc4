# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Peers on the same worlds, beside the hybrid: pgflow and python-motion-planning's APF.

pgflow (potential-flow / panel-method guidance), mapped as faithfully as its API allows:
- each disk obstacle becomes a 16-gon "building" circumscribing it (pgflow takes polygons);
- the vehicle moves max_speed 1.0 m/s with delta_t 0.05 s (the same 0.05 m step), arrival
  distance = goal_tolerance 0.05 m, sink (goal) strength 5 and source strengths 1 / 0.5
  (pgflow's defaults); pgflow has no bounded arena, a path that leaves the disk fails.

python-motion-planning's APF (a Khatib APF path-tracking controller in its gymnasium toy
simulator with an acceleration-limited robot):
- the obstacles are rasterised into its Grid at 0.05 m with its ESDF; the path to track is
  the straight start-goal segment with a lookahead of 30 m, so the attraction is
  attr_weight * (goal - q) with attr_weight = eps = 0.5, Khatib's;
- its ``_get_dist_to_nearest_obstacle`` multiplies the ESDF, already in metres, by the grid
  resolution again (invisible at its default 1 m cells); so rep_range = d0 * resolution and
  rep_weight = eta * resolution^3 give exactly eta (1/rho - 1/d0) / rho^2 in metres;
- dt 0.05 s, max_lin_speed 1.0 m/s, no friction or noise, goal tolerance 0.05 m, robot radius
  0.05 m (its smallest sensible disk).

Both peers get a 2000-step cap per plan (their per-step cost makes our 20000 impractical).
"""

from __future__ import annotations

import time
import warnings

import numpy as np

from apf_planner.config.planner_config import PlannerConfig
from apf_planner.offline.planning import plan
from apf_planner.sim.random_worlds import random_scenario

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
    return _outcome(world, np.array(vehicle.path)[:, :2], vehicle.state == 1, steps, started)


def motion_planning_plan(world, start, goal, tolerance: float = 0.05,
                         resolution: float = 0.05) -> dict:
    """Plan with python-motion-planning's APF controller; return status, steps, time (ms)."""
    from python_motion_planning.common.env.map.grid import Grid
    from python_motion_planning.common.env.robot.circular_robot import CircularRobot
    from python_motion_planning.common.env.types import TYPES
    from python_motion_planning.common.env.world.toy_simulator import ToySimulator
    from python_motion_planning.controller.path_tracker.apf import APF
    started = time.perf_counter()
    radius = world.radius
    cells = int(round(2 * radius / resolution))
    side = world.center[0] - radius + resolution * (np.arange(cells) + 0.5)
    xs, ys = np.meshgrid(side, side - world.center[0] + world.center[1], indexing='ij')
    types = np.zeros((cells, cells), dtype=np.int8)
    for (cx, cy), r in zip(world.obstacle_centers, world.effective_radii):
        types[np.hypot(xs - cx, ys - cy) <= r] = TYPES.OBSTACLE
    bounds = [[world.center[0] - radius, world.center[0] + radius],
              [world.center[1] - radius, world.center[1] + radius]]
    grid = Grid(bounds=bounds, resolution=resolution, type_map=types)
    grid.update_esdf()
    robot = CircularRobot(dim=2, pose=np.array([start[0], start[1], 0.0]), radius=0.05,
                          max_lin_speed=1.0, action_min=np.full(3, -5.0),
                          action_max=np.full(3, 5.0))
    env = ToySimulator(dim=2, dt=0.05, obstacle_grid=grid, friction=0.0, noise=0.0,
                       max_episode_steps=STEP_CAP + 1)
    env.add_robot(0, robot)
    observation, _ = env.reset()
    spaces = env.build_robot_spaces(robot)
    controller = APF(*spaces, 0.05, path=[(start[0], start[1], 0.0), (goal[0], goal[1], 0.0)],
                     max_lin_speed=1.0, goal_dist_tol=tolerance, lookahead_distance=30.0,
                     robot_model=robot, obstacle_grid=grid, attr_weight=0.5,
                     rep_weight=1.0 * resolution ** 3, rep_range=2.0 * resolution)
    path = [robot.pos[:2].copy()]
    steps = 0
    with warnings.catch_warnings():
        warnings.simplefilter('ignore')
        while steps < STEP_CAP and np.hypot(*(path[-1] - goal)) > tolerance:
            action, _ = controller.get_action(observation[0])
            observation, _, _, _ = env.step({0: action})
            path.append(robot.pos[:2].copy())
            steps += 1
    return _outcome(world, np.array(path), np.hypot(*(path[-1] - goal)) <= tolerance, steps,
                    started)


def _outcome(world, path: np.ndarray, arrived: bool, steps: int, started: float) -> dict:
    free = bool(np.all(world.surface_distances(path) > 0.0)
                and np.all(world.boundary_distance(path) > 0.0))
    return {'status': 'reached' if arrived and free else ('collision' if not free else 'stuck'),
            'steps': steps, 'plan_ms': 1000.0 * (time.perf_counter() - started),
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


PEERS = {'pgflow': pgflow_plan, 'python_motion_planning': motion_planning_plan}


def benchmark(worlds_per_size: int = 10, sizes=(5, 20)) -> dict:
    """Return the peers and the hybrid on the paper worlds and on random worlds."""
    from benchmarks.run import ROOT
    from apf_planner.config.params_file import load_params_file
    peers = {}
    for name, function in PEERS.items():
        try:
            function(*_tiny_world())
            peers[name] = function
        except ImportError:
            pass
    results = {'step_cap': STEP_CAP,
               'missing': sorted(set(PEERS) - set(peers)) or None}
    cases = []
    for name in ('paper_goal_far', 'paper_goal_near_obstacle', 'paper_local_minimum'):
        config = PlannerConfig.from_parameters(
            load_params_file(str(ROOT / 'config' / f'{name}.yaml')))
        cases.append((name, config.world(), np.array(config.start), np.array(config.goal)))
    for n in sizes:
        for index in range(worlds_per_size):
            scenario = random_scenario(n, 50000 + 100 * n + index)
            cases.append((f'random_N{n}', scenario.world, scenario.start, scenario.goal))
    rows = [(name, {peer: function(world, start, goal) for peer, function in peers.items()},
             _ours(world, start, goal)) for name, world, start, goal in cases]
    for name in dict.fromkeys(row[0] for row in rows):
        group = [row for row in rows if row[0] == name]
        entry = {'plans': len(group),
                 'hybrid_success': _rate([ours for _, _, ours in group]),
                 'hybrid_mean_ms': float(np.mean([ours['plan_ms'] for _, _, ours in group]))}
        for peer in peers:
            both = [(theirs[peer], ours) for _, theirs, ours in group
                    if theirs[peer]['status'] == 'reached' and ours['status'] == 'reached']
            entry[peer] = {
                'success': _rate([theirs[peer] for _, theirs, _ in group]),
                'mean_ms': float(np.mean([theirs[peer]['plan_ms'] for _, theirs, _ in group])),
                'time_ratio_on_plans_both_reach': float(np.mean(
                    [t['plan_ms'] / o['plan_ms'] for t, o in both])) if both else None,
                'statuses': [theirs[peer]['status'] for _, theirs, _ in group]}
        results[name] = entry
    return results


def _rate(outcomes: list) -> float:
    return sum(o['status'] == 'reached' for o in outcomes) / len(outcomes)


def _tiny_world():
    """Return a one-obstacle world, start and goal: a smoke test that a peer imports."""
    from apf_planner.world.world import World
    return World.from_lists([0.0, 0.0], 10.0, [0.0], [5.0], [1.0]), np.array([-1.0, 0.0]), \
        np.array([-0.5, 0.0])
