# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
A small 2-D lidar ray-caster (pure numpy) for tests and benchmarks.

``simulate_scan`` casts ``n_beams`` rays from a sensor pose ``(x, y, yaw)``, beam ``i`` at
angle ``yaw + angle_min + i * angle_increment`` (default increment ``2*pi / n_beams``: a full
360-degree scan), against disks, boxes and a square room, and returns the ranges the way a
``sensor_msgs/LaserScan`` holds them.  Rules:

* a beam returns the distance to the first surface it meets (disk, box edge or room wall);
* Gaussian noise of standard deviation ``noise`` (m) is added to every return (seeded);
* a beam that meets nothing, or whose (noisy) return lies beyond ``range_max``, reports
  ``no_return`` (default ``inf``, as REP 117 asks; some drivers report ``range_max``);
* a return shorter than ``range_min`` is reported as measured (a reader treats it as invalid);
* a sensor inside a disk or box sees the surface from inside: nothing special is done.
"""

from __future__ import annotations

from typing import Optional, Sequence, Union

import numpy as np

from ..world.geometry import ray_disk

Box = Union[Sequence[float], np.ndarray]


def box_edges(boxes: Sequence[Box]) -> np.ndarray:
    """
    Return the edges (E, 2, 2) of the boxes.

    A box is either 4 numbers ``(xmin, ymin, xmax, ymax)`` (axis-aligned) or a (V, 2) array
    of polygon vertices, V >= 3, in order (closed automatically).
    """
    edges = []
    for box in boxes:
        b = np.asarray(box, dtype=float)
        if b.shape == (4,):
            x0, y0, x1, y1 = b
            b = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
        if b.ndim != 2 or b.shape[1] != 2 or b.shape[0] < 3:
            raise ValueError(f'a box is (xmin, ymin, xmax, ymax) or (V>=3, 2) vertices, got '
                             f'shape {b.shape}')
        edges.append(np.stack([b, np.roll(b, -1, axis=0)], axis=1))
    return np.concatenate(edges) if edges else np.empty((0, 2, 2))


def room_edges(half_size: Optional[float]) -> np.ndarray:
    """Return the 4 walls (4, 2, 2) of the square room [-a, a]^2 (none for ``None``)."""
    if half_size is None:
        return np.empty((0, 2, 2))
    a = float(half_size)
    return box_edges([(-a, -a, a, a)])


def simulate_scan(pose: Sequence[float], circles: Sequence[Sequence[float]] = (),
                  boxes: Sequence[Box] = (), room: Optional[float] = None,
                  n_beams: int = 360, range_min: float = 0.05, range_max: float = 12.0,
                  angle_min: float = -np.pi, noise: float = 0.0, *,
                  angle_increment: Optional[float] = None, seed: int = 0,
                  no_return: float = np.inf) -> np.ndarray:
    """
    Return the (n_beams,) ranges seen from ``pose = (x, y, yaw)``.

    ``circles`` are ``(x, y, radius)`` disks, ``boxes`` as in ``box_edges``, ``room`` the
    half-size of a square room centred at the origin (or ``None``).  The rules are in the
    module docstring.
    """
    x, y, yaw = (float(v) for v in pose)
    increment = 2.0 * np.pi / n_beams if angle_increment is None else float(angle_increment)
    theta = yaw + angle_min + increment * np.arange(n_beams)
    ux, uy = np.cos(theta), np.sin(theta)
    best = np.full(n_beams, np.inf)

    disks = np.asarray(circles, dtype=float).reshape(-1, 3)
    if len(disks):
        hit = ray_disk(x - disks[:, 0], y - disks[:, 1], ux[:, None], uy[:, None],
                       disks[:, 2])                                 # (B, M)
        t = np.where(hit.k > 0.0, hit.entry, hit.exit)              # outside: entry; inside: exit
        t = np.where((hit.disc >= 0.0) & (t > 0.0), t, np.inf)
        best = np.minimum(best, t.min(axis=1))

    edges = np.concatenate([box_edges(boxes), room_edges(room)])
    if len(edges):
        px, py = edges[:, 0, 0] - x, edges[:, 0, 1] - y
        ex, ey = edges[:, 1, 0] - edges[:, 0, 0], edges[:, 1, 1] - edges[:, 0, 1]
        denom = ux[:, None] * ey - uy[:, None] * ex                 # cross(u, e), (B, E)
        with np.errstate(divide='ignore', invalid='ignore'):
            t = (px * ey - py * ex) / denom                         # cross(p, e) / cross(u, e)
            s = (px * uy[:, None] - py * ux[:, None]) / denom       # cross(p, u) / cross(u, e)
        hit = (denom != 0.0) & (t > 0.0) & (s >= 0.0) & (s <= 1.0)
        best = np.minimum(best, np.where(hit, t, np.inf).min(axis=1))

    if noise > 0.0:
        best = best + noise * np.random.default_rng(seed).standard_normal(n_beams)
    return np.where(np.isfinite(best) & (best <= range_max), best, no_return)
