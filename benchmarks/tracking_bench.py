# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The cost of one tracker update (perception/tracking.py) for 50 obstacles, keyed and unkeyed.

    python -m benchmarks.tracking_bench [--updates 3000] [--out benchmarks/results/tracking.md]

Fifty walkers, each on its own lane (lanes 0.8 m apart, so their circles never merge), at
0.3-2 m/s, turning back at the ends of a 16 m corridor (a hard manoeuvre), seen at 25 Hz
with 3 cm Gaussian noise on each centre, radius 0.25 m.  Cases: *keyed* (a MarkerArray: keys
``('people', i)``, the same set every message: the steady-state path), *keyed, churn* (one
key replaced by a new one each message: the general path with a birth and a deletion), and
*unkeyed* (scan circles, shuffled every update: gating, two assignment stages, births).
Each update is timed alone after a warm-up of 100 updates, by the wall clock
(time.perf_counter) and by this thread's CPU time (time.thread_time: on a shared machine it
leaves out the time the process waits for a core); the median, 90th percentile and mean over
``--updates`` updates are printed.  Nothing here asserts; tests never time.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np

from apf_planner.perception.tracking import Tracker

COUNT = 50
RATE = 25.0            # Hz: markers and lidar alike
NOISE = 0.03           # m: the tracker's default measurement_sigma
RADIUS = 0.25          # m: a person
HALF_LENGTH = 8.0      # m: walkers turn back at +-8 m
LANE = 0.8             # m between lanes
WARM_UP = 100


def walkers(updates: int, seed: int = 1) -> np.ndarray:
    """Return (updates, COUNT, 2) noisy centres: each walker moves on a triangle wave."""
    rng = np.random.default_rng(seed)
    speed = rng.uniform(0.3, 2.0, COUNT)
    phase = rng.uniform(0.0, 4.0 * HALF_LENGTH, COUNT)
    t = np.arange(updates)[:, None] / RATE
    s = np.mod(phase + speed * t, 4.0 * HALF_LENGTH)
    x = np.where(s < 2.0 * HALF_LENGTH, s, 4.0 * HALF_LENGTH - s) - HALF_LENGTH
    y = np.broadcast_to(np.arange(COUNT) * LANE, x.shape)
    return np.stack([x, y], axis=-1) + rng.normal(0.0, NOISE, (updates, COUNT, 2))


def run(case: str, updates: int) -> dict:
    """Time ``updates`` updates of one case; return the figures (s) and the final state."""
    total = updates + WARM_UP
    centers = walkers(total)
    radii = np.full(COUNT, RADIUS)
    rng = np.random.default_rng(2)
    tracker = Tracker()
    keys = [('people', i) for i in range(COUNT)]
    times, cpu = [], []
    for k in range(total):
        z, r, message_keys = centers[k], radii, keys
        if case == 'keyed, churn':
            message_keys = list(keys)
            message_keys[k % COUNT] = ('people', COUNT + k)
        elif case == 'unkeyed':
            z, message_keys = z[rng.permutation(COUNT)], None
        start, start_cpu = time.perf_counter(), time.thread_time()
        tracker.update(k / RATE, z, r, message_keys)
        elapsed, elapsed_cpu = time.perf_counter() - start, time.thread_time() - start_cpu
        if k >= WARM_UP:
            times.append(elapsed)
            cpu.append(elapsed_cpu)
    times, cpu = np.array(times), np.array(cpu)
    moving = np.hypot(*tracker.velocities.T) > 0.0
    return dict(case=case, median=float(np.median(times)),
                p90=float(np.quantile(times, 0.9)), mean=float(times.mean()),
                cpu_median=float(np.median(cpu)), cpu_mean=float(cpu.mean()),
                tracks=len(tracker), confirmed=int(tracker.confirmed.sum()),
                moving=int(moving.sum()))


def table(results: list, updates: int) -> str:
    """Return the figures as a markdown table."""
    load = ', '.join(f'{value:.1f}' for value in os.getloadavg())
    lines = [f'{COUNT} obstacles, {updates} updates per case after {WARM_UP} warm-up, '
             f'python {platform.python_version()}, numpy {np.__version__}, '
             f'{os.cpu_count()} cores, load average {load} at the end.', '',
             '| case | median (ms) | p90 (ms) | mean (ms) | CPU median (ms) | CPU mean (ms) '
             '| tracks | confirmed | reporting a velocity |', '|---' * 9 + '|']
    for r in results:
        lines.append(f"| {r['case']} | {1e3 * r['median']:.3f} | {1e3 * r['p90']:.3f} "
                     f"| {1e3 * r['mean']:.3f} | {1e3 * r['cpu_median']:.3f} "
                     f"| {1e3 * r['cpu_mean']:.3f} | {r['tracks']} | {r['confirmed']} "
                     f"| {r['moving']} |")
    lines += ['', 'CPU time is this thread\'s own; a wall-clock mean far above the CPU mean is '
              'time spent waiting for a core on a shared machine.']
    return '\n'.join(lines) + '\n'


def main() -> None:
    """Run every case and print (and optionally write) the table."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--updates', type=int, default=3000)
    parser.add_argument('--out', default=None, help='also write the table to this file')
    args = parser.parse_args()
    results = [run(case, args.updates) for case in ('keyed', 'keyed, churn', 'unkeyed')]
    text = table(results, args.updates)
    print(text, end='')
    if args.out:
        with open(args.out, 'w') as out:
            out.write('## Tracker update cost (python -m benchmarks.tracking_bench)\n\n' + text)


if __name__ == '__main__':
    main()
