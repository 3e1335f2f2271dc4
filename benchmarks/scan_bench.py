# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The cost of turning a lidar scan into obstacles (apf_planner.perception.scan_obstacles).

    python -m benchmarks.scan_bench [--scans 20] [--repeats 10]

A realistic room: a 10 m x 10 m square room with 5 pillars (radius 0.15-0.4 m) and 2 boxes,
a robot of radius 0.2 m at seeded random free poses, a full-turn lidar with 1 cm range noise,
360 and 2000 beams.  Prints, per beam count, the mean time of ``scan_to_obstacles`` over all
calls, over the fastest of 5 batches per scan (less disturbed by other processes) and for
the slowest scan, the time of ``ScanObstacles.clearance`` at one point (fastest batch), the
mean circle count and how many scans kept overlapping circles.  Nothing here asserts;
tests never time.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from apf_planner.perception.scan_obstacles import scan_to_obstacles
from apf_planner.sim.scan_simulation import simulate_scan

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
    """Return the mean time of one call over all calls, and over the fastest batch."""
    function()
    batch = []
    for _ in range(batches):
        start = time.perf_counter()
        for _ in range(repeats):
            function()
        batch.append((time.perf_counter() - start) / repeats)
    return float(np.mean(batch)), float(np.min(batch))


def run(n_beams: int, scans: int, repeats: int) -> dict:
    """Time ``scan_to_obstacles`` (and the clearance check) on ``scans`` scans."""
    means, bests, checks, circles, overlaps = [], [], [], [], 0
    increment = 2.0 * np.pi / n_beams
    for k, pose in enumerate(free_poses(scans)):
        ranges = simulate_scan(pose, PILLARS, BOXES, HALF_SIZE, n_beams, RANGE_MIN, RANGE_MAX,
                               noise=0.01, seed=k)

        def convert():
            return scan_to_obstacles(ranges, -np.pi, increment, RANGE_MIN, RANGE_MAX, pose,
                                     (0.0, 0.0), 7.5, ROBOT_RADIUS, 0.1)

        mean, best = _times(convert, repeats)
        means.append(mean)
        bests.append(best)
        obstacles = convert()
        q = np.array(pose[:2])
        checks.append(_times(lambda: obstacles.clearance(q), 20 * repeats)[1])
        circles.append(len(obstacles.radii))
        overlaps += obstacles.overlapping_pairs > 0
    return {'beams': n_beams, 'mean_ms': 1e3 * float(np.mean(means)),
            'best_ms': 1e3 * float(np.mean(bests)), 'worst_ms': 1e3 * float(np.max(means)),
            'clearance_us': 1e6 * float(np.mean(checks)), 'circles': float(np.mean(circles)),
            'scans_with_overlaps': int(overlaps), 'scans': scans}


def main(argv=None) -> None:
    """Print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--scans', type=int, default=20)
    parser.add_argument('--repeats', type=int, default=10)
    args = parser.parse_args(argv)
    print('| beams | mean (ms) | mean of the fastest batches (ms) | slowest scan (ms) '
          '| clearance(q) (us) | circles | scans with overlaps |')
    print('|---|---|---|---|---|---|---|')
    for n_beams in (360, 2000):
        r = run(n_beams, args.scans, args.repeats)
        print(f"| {r['beams']} | {r['mean_ms']:.3f} | {r['best_ms']:.3f} | "
              f"{r['worst_ms']:.3f} | {r['clearance_us']:.1f} | {r['circles']:.1f} | "
              f"{r['scans_with_overlaps']}/{r['scans']} |")


if __name__ == '__main__':
    main()
