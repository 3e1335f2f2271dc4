# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Plane geometry used by several layers, one function per piece (vectorised numpy).

* ``norm``: the length sqrt(x^2 + y^2) of (..., 2) vectors.
* ``ray_disk``: a ray ``p + t u`` (unit u) against the circle ``|x - c| = r``: with
  ``f = p - c``, ``b = u . f`` and ``k = |f|^2 - r^2`` the ray meets it where
  ``t^2 + 2 b t + k = 0``, i.e. at ``t = -b -+ sqrt(b^2 - k)`` (entry, exit) when the
  discriminant ``b^2 - k >= 0``; ``k < 0`` means p is inside the circle.
* ``point_segment_distance``: the distance from q to the segment [a, b]: the foot
  ``a + t (b - a)`` with ``t = (q - a).(b - a) / |b - a|^2`` clipped to [0, 1] (a
  zero-length segment is its point).
* ``nearest_segment_distance``: the distance from each query point to the nearest of many
  segments (chunked: bounded temporary memory).
* ``principal_axis``: the unit direction of a point spread's least-squares line from its
  centred second moments: ``theta = atan2(2 Sxy, Sxx - Syy) / 2`` (the major axis of the
  moment ellipse).
* ``is_full_scan``: whether a scan of n beams ``increment`` apart closes the turn:
  ``n |increment| >= 2 pi - |increment| / 2`` (half a beam of slack for rounding).
"""

from __future__ import annotations

from typing import NamedTuple, Union

import numpy as np

#: Query-segment pairs per chunk of ``nearest_segment_distance`` (a few MB of temporaries).
_PAIRS_PER_CHUNK = 1 << 18

#: Squared segment lengths below this are points (no division by ~0).
_TINY = 1e-12


def norm(v: np.ndarray) -> np.ndarray:
    """Return sqrt(x^2 + y^2) of the (..., 2) vectors ``v``."""
    return np.sqrt(v[..., 0] * v[..., 0] + v[..., 1] * v[..., 1])


class RayDisk(NamedTuple):
    """Where rays meet circles (``ray_disk``); arrays of the broadcast shape."""

    entry: np.ndarray          # -b - sqrt(max(disc, 0))
    exit: np.ndarray           # -b + sqrt(max(disc, 0))
    b: np.ndarray              # u . (p - c): -b is the ray parameter nearest the centre
    disc: np.ndarray           # b^2 - k: < 0 when the line misses the circle
    k: np.ndarray              # |p - c|^2 - r^2: < 0 when the origin is inside


def ray_disk(fx, fy, ux, uy, radius) -> RayDisk:
    """
    Return where the rays ``p + t u`` meet the circles ``|x - c| = radius`` (broadcast).

    ``(fx, fy)`` is the ray's origin minus the circle's centre, ``(ux, uy)`` its unit
    direction; see ``RayDisk`` for the fields (entry and exit are meaningful where
    ``disc >= 0``).
    """
    b = ux * fx + uy * fy
    k = fx * fx + fy * fy - radius ** 2
    disc = b * b - k
    root = np.sqrt(np.maximum(disc, 0.0))
    return RayDisk(-b - root, -b + root, b, disc, k)


def point_segment_distance(q: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Return |q - foot on [a, b]| for (..., 2) arrays broadcast together (elementwise)."""
    q, a, b = (np.asarray(v, dtype=float) for v in (q, a, b))
    ex, ey = b[..., 0] - a[..., 0], b[..., 1] - a[..., 1]
    dx, dy = q[..., 0] - a[..., 0], q[..., 1] - a[..., 1]
    length2 = ex * ex + ey * ey
    inv = np.divide(1.0, length2, out=np.zeros_like(length2), where=length2 > _TINY)
    t = np.clip((dx * ex + dy * ey) * inv, 0.0, 1.0)
    dx = dx - t * ex
    dy = dy - t * ey
    return np.sqrt(dx * dx + dy * dy)


def nearest_segment_distance(q, segments: np.ndarray) -> Union[float, np.ndarray]:
    """
    Return the distance from q to the nearest segment (inf when there is none).

    ``q`` is one point (2,) (returns a float) or an array (..., 2) (returns (...,));
    ``segments`` is (S, 2, 2), segment i from ``segments[i, 0]`` to ``segments[i, 1]``.
    """
    q = np.asarray(q, dtype=float)
    segments = np.asarray(segments, dtype=float).reshape(-1, 2, 2)
    flat = q.reshape(-1, 2)
    out = np.full(flat.shape[0], np.inf)
    if segments.shape[0]:
        a, b = segments[None, :, 0], segments[None, :, 1]
        chunk = max(1, _PAIRS_PER_CHUNK // segments.shape[0])
        for lo in range(0, flat.shape[0], chunk):
            d = point_segment_distance(flat[lo:lo + chunk, None], a, b)
            out[lo:lo + chunk] = d.min(axis=1)
    return float(out[0]) if q.ndim == 1 else out.reshape(q.shape[:-1])


def principal_axis(sum_xy, sum_xx_minus_yy) -> tuple:
    """Return the unit axis (ax, ay) of spreads with centred moments Sxy and Sxx - Syy."""
    theta = 0.5 * np.arctan2(2.0 * sum_xy, sum_xx_minus_yy)
    return np.cos(theta), np.sin(theta)


def is_full_scan(n_beams: int, increment: float) -> bool:
    """Return whether ``n_beams`` beams ``increment`` apart (rad) cover the whole turn."""
    step = abs(float(increment))
    return bool(n_beams * step >= 2.0 * np.pi - 0.5 * step)
