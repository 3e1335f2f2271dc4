# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The cost of the node's tracks on its control tick: the Navigator in-process, tracking on/off.

    python -m benchmarks.tracks_bench [--ticks 20000] [--repeats 3]

The soak's world (benchmarks/soak.py: 100 random obstacles, 1 kHz, 0.05 m steps, goals back
and forth) driven tick by tick without ROS.  Two cases, each with ``tracking.enabled`` off and
on, interleaved ``--repeats`` times (a shared machine's load then falls on both alike):

* static: the 100 obstacles re-sent every 200 ticks (5 Hz, the soak's rate), keyed and
  stamped: every track is static, so the world and the path are those of tracking off;
* moving: MOVING of them drift at 1 m/s (each its own direction), sent every 50 ticks (20 Hz),
  so that MOVING tracks are confirmed moving and go to the rollout every tick.

Prints the mean wall time per tick (us) of each, the ratio on/off, and the message cost.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from apf_planner.config.enums import State
from apf_planner.navigation.navigator import Navigator
from apf_planner.ros.node_parameters import check_node_parameters
from apf_planner.sim.random_worlds import random_scenario

RATE = 1000.0
MOVING = 50


def make(tracking: bool):
    """Return (navigator, goals, centres, radii) on the soak's world."""
    scenario = random_scenario(100, seed=2024, radius_range=(0.2, 0.5))
    world, start = scenario.world, scenario.start
    values = {'control_rate': RATE, 'max_speed': 0.05 * RATE,
              'start': [float(v) for v in start], 'max_obstacles': 1000,
              'obstacles.x': [], 'obstacles.y': [], 'obstacles.radius': [],
              'tracking.enabled': tracking}
    config, node_values, param_world = check_node_parameters(values)
    goals = [tuple(map(float, scenario.goal)), tuple(map(float, start))]
    return (Navigator(config, node_values, param_world), goals,
            world.obstacle_centers.copy(), world.obstacle_radii.copy())


def run(tracking: bool, moving: bool, ticks: int) -> float:
    """Return the mean wall time (s) per tick, messages included."""
    nav, goals, centers, radii = make(tracking)
    keys = [('obstacles', i) for i in range(len(radii))]
    rng = np.random.default_rng(1)
    angles = rng.uniform(0.0, 2.0 * np.pi, MOVING)
    drift = np.zeros_like(centers)
    drift[:MOVING] = np.column_stack([np.cos(angles), np.sin(angles)])  # 1 m/s
    every = 50 if moving else 200
    period = 1.0 / RATE
    nav.set_markers(centers, radii, 0.0, keys, 0.0)
    nav.set_goal(goals[0])
    sent = 1
    begin = time.perf_counter()
    for i in range(1, ticks + 1):
        now = i * period
        if i % every == 0:
            shifted = centers + (drift * now if moving else 0.0)
            nav.set_markers(shifted, radii, now, keys, now)
        out = nav.tick(now)
        if out.state in (State.REACHED, State.STUCK) or i % 300 == 0:
            try:
                nav.set_goal(goals[sent % 2])
            except Exception:  # noqa: B902 - a goal a drifting obstacle covers: skip it
                pass
            sent += 1
    return (time.perf_counter() - begin) / ticks


def main(argv=None) -> int:
    """Print the per-tick times and ratios."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--ticks', type=int, default=20000)
    parser.add_argument('--repeats', type=int, default=3)
    args = parser.parse_args(argv)
    for moving in (False, True):
        times = {False: [], True: []}
        for _ in range(args.repeats):
            for tracking in (False, True):
                times[tracking].append(run(tracking, moving, args.ticks))
        off, on = (min(times[k]) * 1e6 for k in (False, True))
        print(f"{'moving' if moving else 'static'}: tracking off {off:.1f} us/tick, on "
              f'{on:.1f} us/tick (best of {args.repeats}), ratio on/off {on / off:.3f}',
              flush=True)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
