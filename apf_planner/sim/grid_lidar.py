# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
A 2-D lidar ray-caster on an OccupancyGrid (vectorised numpy), with optional unmapped disks.

``simulate_grid_scan`` returns the ranges a ``sensor_msgs/LaserScan`` would hold for a sensor at
``pose = (x, y, yaw)`` on the map; beam ``i`` points at ``yaw + angle_min + i *
angle_increment``.  The defaults are the TurtleBot3's LDS-01: 360 beams over a full turn,
0.12 to 3.5 m.  Rules:

* a beam returns the exact distance to the boundary of the first reflecting cell it enters
  (cells are squares; every crossing of a cell boundary by every beam is computed at once, so
  no cell is skipped, unlike marching in sub-cell steps);
* a cell reflects if its value is at least ``REFLECT_MIN``; unknown (-1) and free cells do not
  (a ray passes through the unknown), nor does anything beyond the grid;
* ``extra_disks``, disks (centres, radii) not on the map (moving or unmapped obstacles), are
  intersected analytically; a beam returns the nearer of the map and the disks;
* Gaussian noise of standard deviation ``noise_std`` (m) is added to every return, drawn from
  the caller's ``rng`` (a seeded numpy Generator, required when the noise is not zero);
* a beam that meets nothing, or whose (noisy) return lies beyond ``range_max``, reports
  ``inf`` (REP 117's no return); a return below ``range_min`` is reported as measured (a reader
  treats it as invalid), as ``scan_simulation`` does;
* a sensor inside a reflecting cell reads 0; inside a disk it sees the disk's surface from
  inside.
"""

from __future__ import annotations

from typing import Optional, Sequence

import numpy as np

from ..world.occupancy import OccupancyGrid

LDS01_BEAMS = 360            # the LDS-01: one beam a degree
LDS01_RANGE_MIN = 0.12       # m, the LDS-01's datasheet minimum
LDS01_RANGE_MAX = 3.5        # m, the LDS-01's datasheet maximum
REFLECT_MIN = 50             # a cell at least this likely occupied (of 100) reflects: half way
# A beam is cast this many noise standard deviations beyond range_max, so that a wall just
# beyond range_max can be noised back in range (and one just inside out of it).
NOISE_REACH = 5.0


def simulate_grid_scan(grid: OccupancyGrid, pose: Sequence[float], beams: int = LDS01_BEAMS,
                       angle_min: float = 0.0, angle_increment: Optional[float] = None,
                       range_min: float = LDS01_RANGE_MIN, range_max: float = LDS01_RANGE_MAX,
                       noise_std: float = 0.0, rng: Optional[np.random.Generator] = None,
                       extra_disks=None) -> np.ndarray:
    """
    Return the (beams,) ranges seen from ``pose = (x, y, yaw)`` (rules in the module docstring).

    ``angle_increment`` defaults to ``2 pi / beams``; ``extra_disks`` is ``(centres (M, 2),
    radii (M,))`` or None.
    """
    x, y, yaw = (float(v) for v in pose)
    increment = 2.0 * np.pi / beams if angle_increment is None else float(angle_increment)
    theta = yaw + angle_min + increment * np.arange(beams)
    direction = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    if noise_std > 0.0 and rng is None:
        raise ValueError('noise_std > 0 needs rng (a numpy Generator), so the noise is seeded')
    reach = range_max + NOISE_REACH * max(noise_std, 0.0)
    ranges = grid_ranges(grid, (x, y), direction, reach)
    if extra_disks is not None:
        ranges = np.minimum(ranges, disk_ranges((x, y), direction, *extra_disks))
    if noise_std > 0.0:
        ranges = ranges + rng.normal(0.0, noise_std, beams)
    return np.where(ranges <= range_max, ranges, np.inf)


def grid_ranges(grid: OccupancyGrid, origin: Sequence[float], direction: np.ndarray,
                reach: float) -> np.ndarray:
    """Return the distance along each unit ``direction`` (B, 2) to the first reflecting cell."""
    res = grid.resolution
    height, width = grid.data.shape
    p = (np.asarray(origin, dtype=float) - np.asarray(grid.origin, dtype=float)) / res
    d = np.asarray(direction, dtype=float)
    reflects = grid.data >= REFLECT_MIN
    start = np.floor(p).astype(np.int64)
    if 0 <= start[0] < width and 0 <= start[1] < height and reflects[start[1], start[0]]:
        return np.zeros(len(d))
    n = int(np.ceil(reach / res)) + 1            # grid lines a beam can cross per axis
    best = np.full(len(d), np.inf)
    for axis in (0, 1):                           # crossings of x = const, then y = const
        step = np.sign(d[:, axis])
        k = np.arange(1, n + 1)
        # the k-th line crossed: just beyond the start cell in the beam's direction
        line = np.where(step[:, None] > 0, start[axis] + k[None, :],
                        start[axis] + 1 - k[None, :])
        with np.errstate(divide='ignore', invalid='ignore'):
            t = (line - p[axis]) / d[:, axis:axis + 1]               # (B, n) cells
        t[step == 0] = np.inf
        entered = np.where(step[:, None] > 0, line, line - 1)         # the cell beyond the line
        other = np.floor(p[1 - axis] + t * d[:, 1 - axis:2 - axis])
        other = np.where(np.isfinite(other), other, -1).astype(np.int64)
        col, row = (entered, other) if axis == 0 else (other, entered)
        inside = (col >= 0) & (col < width) & (row >= 0) & (row < height) & (t <= reach / res)
        hit = np.zeros(t.shape, dtype=bool)
        hit[inside] = reflects[row[inside], col[inside]]
        best = np.minimum(best, np.where(hit, t, np.inf).min(axis=1))
    return best * res


def disk_ranges(origin: Sequence[float], direction: np.ndarray, centres, radii) -> np.ndarray:
    """Return the distance along each unit ``direction`` (B, 2) to the first disk it meets."""
    centres = np.asarray(centres, dtype=float).reshape(-1, 2)
    radii = np.asarray(radii, dtype=float).reshape(-1)
    if len(radii) != len(centres):
        raise ValueError(f'{len(centres)} disk centres but {len(radii)} radii')
    if len(radii) == 0:
        return np.full(len(direction), np.inf)
    f = np.asarray(origin, dtype=float) - centres                   # (M, 2)
    b = direction @ f.T                                               # (B, M)
    c = np.sum(f * f, axis=1) - radii ** 2                           # (M,)
    disc = b * b - c
    root = np.sqrt(np.maximum(disc, 0.0))
    near, far = -b - root, -b + root
    t = np.where(near >= 0.0, near, far)          # from inside a disk: its far side
    t = np.where((disc >= 0.0) & (t >= 0.0), t, np.inf)
    return t.min(axis=1)
