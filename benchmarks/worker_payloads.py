# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
What the worker process costs on a map: its payloads, and a loop's gaps beside the build.

    python -m benchmarks.worker_payloads [--map ../shared/maps/warehouse.yaml] [--seed 3]
                                         [--rates 20 200]

The process rule (apf_planner/ros/background.py) sends a map's serialized message and a grid
build's planning grid to the worker process and takes back the decoded map (its grid and
GridFreeSpace) and the GridWorld with the goal's field.  Prints, for each: its pickled size
and the time to pickle and unpickle it here (the parent unpickles in the pool's thread).
Then a loop of this process ticking at each rate (sleeping to its next deadline, as a
timer does) while the world is built by the Background worker, once in its thread (the
code before the process rule) and once in the worker process: the largest gap between
ticks in periods and the build's wall time.  No ROS graph (rclpy only serializes the map).
Nothing here asserts.
"""

from __future__ import annotations

import argparse
import functools
from pathlib import Path
import pickle
import sys
import threading
import time

import numpy as np

from apf_planner.config.table import default_values
from apf_planner.navigation.planning_builds import build_planning_world, grid_planning_world
from apf_planner.ros import background
from apf_planner.ros.background import Background, Isolated
from apf_planner.ros.node_parameters import check_node_parameters
from apf_planner.sim.grid_paths import reachable_pairs
from apf_planner.world.map_file import load_map

RADIUS = 0.22
SHARED_MAPS = Path(__file__).resolve().parent.parent.parent / 'shared' / 'maps'
#: How long to wait for a build at most (s): far beyond a large map's seconds.
WAIT = 300.0


def _config():
    values = default_values()
    values.update({'obstacle_sources': ['map'], 'robot_radius': RADIUS, 'goal': [],
                   'obstacles.x': [], 'obstacles.y': [], 'obstacles.radius': []})
    return check_node_parameters(values)[0]


def _serialized(grid) -> bytes:
    from rclpy.serialization import serialize_message
    from benchmarks.node_map import _map_message
    return serialize_message(_map_message(grid))


def payload(name: str, value) -> dict:
    """Return the pickled size (MB) of ``value`` and the ms to pickle and unpickle it."""
    start = time.perf_counter()
    data = pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL)
    middle = time.perf_counter()
    pickle.loads(data)
    end = time.perf_counter()
    return {'payload': name, 'mb': len(data) / 1e6, 'dump_ms': 1e3 * (middle - start),
            'load_ms': 1e3 * (end - middle)}


def loop_gaps(rate: float, job, kind: str = 'world') -> tuple:
    """Tick at ``rate`` while Background runs ``job``; return (largest gap, build s)."""
    period, stamps = 1.0 / rate, []
    done = threading.Event()
    background = Background((kind,))
    started = time.monotonic()
    background.submit(kind, job)

    def watch():
        while background.take(kind) is None:
            time.sleep(0.001)
        done.set()
    threading.Thread(target=watch, daemon=True).start()
    deadline = time.monotonic()
    while not done.is_set():
        stamps.append(time.monotonic())
        deadline += period
        time.sleep(max(0.0, deadline - time.monotonic()))
        if time.monotonic() - started > WAIT:
            break
    built = time.monotonic() - started
    background.stop()
    gaps = np.diff(stamps) / period if len(stamps) > 1 else np.zeros(1)
    return float(gaps.max()), built


def landing_gap(rate: float, prepare, repeats: int = 3) -> float:
    """Tick at ``rate`` while a thread runs ``prepare()()``; return the largest gap (periods)."""
    largest = 0.0
    for _ in range(repeats):
        period, stamps = 1.0 / rate, []
        thread = threading.Thread(target=prepare(), daemon=True)
        deadline = time.monotonic()
        for tick in range(int(0.2 * rate)):     # 0.2 s of ticks, the landing from 0.05 s
            if tick == int(0.05 * rate):
                thread.start()
            stamps.append(time.monotonic())
            deadline += period
            time.sleep(max(0.0, deadline - time.monotonic()))
        thread.join()
        largest = max(largest, float(np.max(np.diff(stamps)) / period))
    return largest


def main(argv=None) -> None:
    """Measure and print two markdown tables."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--map', type=Path, default=SHARED_MAPS / 'warehouse.yaml')
    parser.add_argument('--seed', type=int, default=3)
    parser.add_argument('--rates', type=float, nargs='+', default=[20.0, 200.0])
    args = parser.parse_args(argv)
    from apf_planner.ros.inputs import decoded_map
    grid, config = load_map(args.map), _config()
    goal = tuple(map(float, reachable_pairs(grid, RADIUS, 1, args.seed, min_distance=3.0)[0, 1]))
    serialized = _serialized(grid)
    decoded = decoded_map(serialized, config, grid.data.size)
    start = time.perf_counter()
    world = grid_planning_world(config, grid, goal)
    build_s = time.perf_counter() - start
    rows = [payload('map job: serialized map, config (to the worker)', (serialized, config)),
            payload('map job: grid and GridFreeSpace (back)', decoded),
            payload('world job: config, planning grid, goal (to the worker)',
                    (config, grid, goal)),
            payload('world job: GridWorld with the field (back)', world)]
    print(f'{args.map.name}: {grid.shape[1]} x {grid.shape[0]} cells; the world and field '
          f'built here in {build_s:.2f} s')
    print('| payload | pickled (MB) | pickle (ms) | unpickle (ms) |')
    print('|---|---|---|---|')
    for r in rows:
        print(f"| {r['payload']} | {r['mb']:.1f} | {r['dump_ms']:.1f} | {r['load_ms']:.1f} |")
    print('| loop rate (Hz) | the GridWorld lands (in the pool\'s thread) | largest tick gap '
          '(periods) |')
    print('|---|---|---|')
    in_band = pickle.dumps(world, protocol=5)
    sys.setswitchinterval(background.SWITCH_INTERVAL)  # as the node (ros/main.py)
    for rate in args.rates:
        for where, land in (
                ('nothing (what the machine gives a sleeping loop)',
                 lambda: (lambda: None)),
                ('unpickled from the pipe\'s message (before the transfer rule)',
                 lambda: functools.partial(pickle.loads, in_band)),
                ('copied out of shared memory in pieces (the transfer rule)',
                 lambda: functools.partial(background._received,
                                           background._shared_call(lambda: world)))):
            print(f'| {rate:g} | {where} | {landing_gap(rate, land):.2f} |')
    request = _request(config, grid, goal)
    print('| loop rate (Hz) | build in | largest tick gap (periods) | build wall time (s) |')
    print('|---|---|---|---|')
    for rate in args.rates:
        for where, job in (('thread', lambda: build_planning_world(request)),
                           ('worker process', Isolated(grid_planning_world, config, grid,
                                                       goal))):
            gap, built = loop_gaps(rate, job)
            print(f'| {rate:g} | {where} | {gap:.2f} | {built:.2f} |')


def _request(config, grid, goal):
    from apf_planner.navigation.planning_builds import BuildInputs
    from apf_planner.perception.scan_memory import ScanMemory
    return BuildInputs(config, np.zeros((0, 2)), np.zeros(0), (goal,), None, ScanMemory(),
                       None, False, (0, 0), 0, 1, grid, goal)


if __name__ == '__main__':
    main()
