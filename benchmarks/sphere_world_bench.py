# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Timing of the broad phase and of the sphere-world builder on random circles.

    python -m benchmarks.sphere_world_bench [--repeat 3] [--sizes 1000 10000 100000]

Circles have radii uniform in [0.05, 0.5] m.  Rows:

* ``pairs dense``: ``overlapping_pairs`` on N disks in a square of side 20 sqrt(N / 10^4) m
  (25 disks per m^2, every disk overlaps about 13 others); ``pairs 20 m`` keeps the 20 m
  square for every N (for 10^5 disks, 1.3 * 10^7 pairs: the output dominates).
* ``build ...``: ``build_sphere_world`` (robot radius 0.2 m) on N circles spread over a disk
  of radius 1.1 R, so some lie outside or straddle the workspace of radius R; R is chosen for
  0.03 (scattered: a few merges), 0.25 (cascading: the merges cascade into one circle in
  about 12 rounds) or 2.5 (dense: one circle in 2 rounds) circles per m^2.

Prints the best time of ``--repeat`` runs in ms; nothing here asserts.
"""

from __future__ import annotations

import argparse
import math
import time
from typing import Callable, List, Optional, Tuple

import numpy as np

from apf_planner.world.disks import overlapping_pairs
from apf_planner.world.builder import build_sphere_world


def _best_ms(run: Callable[[], object], repeat: int) -> Tuple[float, object]:
    """Best wall time of ``repeat`` calls (ms) and the last result."""
    best, result = math.inf, None
    for _ in range(repeat):
        start = time.perf_counter()
        result = run()
        best = min(best, (time.perf_counter() - start) * 1e3)
    return best, result


def _disks_in_square(n: int, side: float, seed: int) -> Tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return rng.uniform(0.0, side, (n, 2)), rng.uniform(0.05, 0.5, n)


def _circles_in_disk(n: int, radius: float, seed: int) -> Tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    rho = radius * np.sqrt(rng.uniform(0.0, 1.0, n))
    angle = rng.uniform(0.0, 2.0 * np.pi, n)
    return np.column_stack([rho * np.cos(angle), rho * np.sin(angle)]), rng.uniform(0.05, 0.5, n)


def pairs_row(n: int, side: float, repeat: int) -> str:
    """Time ``overlapping_pairs`` on n disks in a square of the given side."""
    centers, radii = _disks_in_square(n, side, seed=n)
    ms, (i, _) = _best_ms(lambda: overlapping_pairs(centers, radii), repeat)
    return f'{ms:10.1f} ms  {i.size:>10d} pairs'


def build_row(n: int, density: float, repeat: int) -> str:
    """Time ``build_sphere_world`` on n circles at ``density`` circles per m^2."""
    workspace = math.sqrt(n / (math.pi * density))
    centers, radii = _circles_in_disk(n, 1.1 * workspace, seed=n)
    ms, result = _best_ms(lambda: build_sphere_world(
        [0.0, 0.0], workspace, centers, radii, robot_radius=0.2,
        keep_free=[[0.0, 0.0]]), repeat)
    return (f'{ms:10.1f} ms  {result.world.num_obstacles:>10d} obstacles, '
            f'{result.rounds} rounds, {result.ignored.size} ignored, '
            f'R {workspace:.1f} -> {result.world.radius:.1f} m')


def main(argv: Optional[List[str]] = None) -> int:
    """Print the timing table."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--repeat', type=int, default=3)
    parser.add_argument('--sizes', type=int, nargs='+', default=[1000, 10000, 100000])
    args = parser.parse_args(argv)
    rows = [
        ('pairs dense', lambda n: pairs_row(n, 20.0 * math.sqrt(n / 1e4), args.repeat)),
        ('pairs 20 m', lambda n: pairs_row(n, 20.0, args.repeat)),
        ('build scattered', lambda n: build_row(n, 0.03, args.repeat)),
        ('build cascading', lambda n: build_row(n, 0.25, args.repeat)),
        ('build dense', lambda n: build_row(n, 2.5, args.repeat)),
    ]
    for name, row in rows:
        for n in args.sizes:
            print(f'{name:<16s} N={n:<7d}{row(n)}', flush=True)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
