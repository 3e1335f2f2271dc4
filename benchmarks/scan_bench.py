# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The cost of turning a lidar scan into obstacles (apf_planner.perception.scan_obstacles).

    python -m benchmarks.scan_bench [--scans 20] [--repeats 10]

Clean scans: a 10 m x 10 m square room with 5 pillars (radius 0.15-0.4 m) and 2 boxes, a
robot of radius 0.2 m at seeded random free poses, a full-turn lidar with 1 cm range noise,
360 and 2000 beams.  Noisy scans (the worst case: about one object per beam): every range
uniform in [0, 1.2 range_max), 2000 and 10^4 beams (the bin rule of scan_points.py keeps
the 10^4 beams' nearest return per bin).  Prints, per case, the mean time of
``scan_to_obstacles`` over all calls, over the fastest of 5 batches per scan (less disturbed
by other processes) and for the slowest scan, the CPU time of the process per call
(``time.process_time``, fastest batch: what the machine would give if it were quiet, up to
the caches other processes share), the time of the safety check
(``FreeSpace.clearance`` with the scan's segments, world/free_space.py) at the sensor
(fastest batch), the mean circle and segment counts and how many scans kept overlapping
circles.  Nothing here asserts; tests never time.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from apf_planner.perception.scan_obstacles import scan_to_obstacles
from apf_planner.sim.scan_simulation import simulate_scan
from apf_planner.world.free_space import FreeSpace

HALF_SIZE = 5.0
PILLARS = [(2.0, 1.5, 0.3), (-1.5, 2.5, 0.2), (1.0, -2.5, 0.4), (-3.0, -1.0, 0.15),
           (3.5, -3.0, 0.25)]
BOXES = [(-3.5, -4.0, -2.5, -3.2), [(2.5, -1.0), (3.2, -0.4), (2.8, 0.1), (2.1, -0.5)]]
ROBOT_RADIUS = 0.2
RANGE_MIN, RANGE_MAX = 0.05, 12.0


def free_poses(count: int, seed: int = 7) -> list:
    """Return ``count`` seeded sensor poses at least 0.5 m from every surface."""
    rng = np.random.default_rng(seed)
    poses = []
    while len(poses) < count:
        x, y = rng.uniform(-HALF_SIZE + 0.5, HALF_SIZE - 0.5, 2)
        clear = all(np.hypot(x - cx, y - cy) > r + 0.5 for cx, cy, r in PILLARS)
        clear &= not (-4.0 < x < -2.0 and -4.5 < y < -2.7)
        clear &= not (1.6 < x < 3.7 and -1.5 < y < 0.6)
        if clear:
            poses.append((float(x), float(y), float(rng.uniform(-np.pi, np.pi))))
    return poses


def _times(function, repeats: int, batches: int = 5) -> tuple:
    """Return the mean time of one call: over all calls, the fastest batch, its CPU time."""
    function()
    batch, cpu = [], []
    for _ in range(batches):
        start, start_cpu = time.perf_counter(), time.process_time()
        for _ in range(repeats):
            function()
        batch.append((time.perf_counter() - start) / repeats)
        cpu.append((time.process_time() - start_cpu) / repeats)
    return float(np.mean(batch)), float(np.min(batch)), float(np.min(cpu))


#: The cases: (beam count, noisy).
CASES = ((360, False), (2000, False), (2000, True), (10 ** 4, True))


def ranges_of(pose: tuple, n_beams: int, noisy: bool, seed: int) -> np.ndarray:
    """Return a clean room scan from ``pose``, or uniform random ranges when ``noisy``."""
    if noisy:
        return np.random.default_rng(seed).uniform(0.0, 1.2 * RANGE_MAX, n_beams)
    return simulate_scan(pose, PILLARS, BOXES, HALF_SIZE, n_beams, RANGE_MIN, RANGE_MAX,
                         noise=0.01, seed=seed)


def run(n_beams: int, scans: int, repeats: int, noisy: bool = False) -> dict:
    """Time ``scan_to_obstacles`` (and the safety check) on ``scans`` scans."""
    means, bests, cpus, checks, circles, segments, overlaps = [], [], [], [], [], [], 0
    increment = 2.0 * np.pi / n_beams
    for k, pose in enumerate(free_poses(scans)):
        ranges = ranges_of(pose, n_beams, noisy, k)

        def convert():
            return scan_to_obstacles(ranges, -np.pi, increment, RANGE_MIN, RANGE_MAX, pose,
                                     (0.0, 0.0), 7.5, ROBOT_RADIUS, 0.1)

        mean, best, cpu = _times(convert, repeats)
        means.append(mean)
        bests.append(best)
        cpus.append(cpu)
        obstacles = convert()
        free = FreeSpace((0.0, 0.0), 7.5, robot_radius=ROBOT_RADIUS,
                         segments=obstacles.segments)
        checks.append(_times(lambda: free.clearance(pose[0], pose[1]), 20 * repeats)[1])
        circles.append(len(obstacles.radii))
        segments.append(len(obstacles.segments))
        overlaps += obstacles.overlapping_pairs > 0
    return {'beams': n_beams, 'noisy': noisy, 'mean_ms': 1e3 * float(np.mean(means)),
            'best_ms': 1e3 * float(np.mean(bests)), 'cpu_ms': 1e3 * float(np.mean(cpus)),
            'worst_ms': 1e3 * float(np.max(means)),
            'clearance_us': 1e6 * float(np.mean(checks)), 'circles': float(np.mean(circles)),
            'segments': float(np.mean(segments)),
            'scans_with_overlaps': int(overlaps), 'scans': scans}


def main(argv=None) -> None:
    """Print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--scans', type=int, default=20)
    parser.add_argument('--repeats', type=int, default=10)
    args = parser.parse_args(argv)
    print(f'load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores')
    print('| beams | scan | mean (ms) | mean of the fastest batches (ms) | their CPU time (ms) '
          '| slowest scan (ms) | safety check (us) | circles | segments | scans with overlaps |')
    print('|---|---|---|---|---|---|---|---|---|---|')
    for n_beams, noisy in CASES:
        r = run(n_beams, args.scans, args.repeats, noisy)
        print(f"| {r['beams']} | {'noisy' if noisy else 'clean'} | {r['mean_ms']:.3f} | "
              f"{r['best_ms']:.3f} | {r['cpu_ms']:.3f} | {r['worst_ms']:.3f} | "
              f"{r['clearance_us']:.1f} | "
              f"{r['circles']:.1f} | {r['segments']:.0f} | "
              f"{r['scans_with_overlaps']}/{r['scans']} |")


if __name__ == '__main__':
    main()
