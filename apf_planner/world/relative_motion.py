# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
When two discs moving at constant velocity touch, and how close they come: pure numpy.

The planner and its safety check ask these questions of every (robot, obstacle) pair at
once, so both functions broadcast over any leading shape.  Inputs are *relative*: the
obstacle's position minus the robot's, ``p_rel`` (..., 2) in m, its velocity minus the
robot's, ``v_rel`` (..., 2) in m/s; ``radius_sum`` is the robot's radius plus the obstacle's
(m).  The centre distance at time t is ``|p + v t|``, and with ``a = v.v``, ``b = p.v`` and
``c = p.p - R^2`` the discs touch where ``a t^2 + 2 b t + c = 0``:

* ``time_to_collision``: 0 when ``c <= 0`` (already touching or overlapping: the danger is
  now); otherwise the smaller root, ``t = c / (-b + sqrt(D))``, when the discs are closing
  (``b < 0``) and the line of motion meets the disc (``D >= 0``); ``inf`` if never
  (separating, parallel, or passing wide).  The discriminant is taken as
  ``D = b^2 - a c = a R^2 - (p x v)^2`` (Lagrange's identity), which does not cancel two
  huge terms when the obstacle is far; ``c / (-b + sqrt(D))`` is the smaller root without
  the cancellation of ``(-b - sqrt(D)) / a``, and never divides by ``a`` (``v = 0`` gives
  ``b = 0``: ``inf``).
* ``closest_approach``: the time in ``[0, horizon]`` that minimises ``|p + v t|``, which is
  ``clip(-b / a, 0, horizon)`` (0 when ``v = 0``: the distance never changes), and that
  distance.

NaN inputs give NaN outputs (nothing is hidden); the caller checks its data.
"""

from __future__ import annotations

from typing import Tuple, Union

import numpy as np

ArrayLike = Union[float, np.ndarray]


def _dot(u: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Return the dot products of the last axes (length 2) of u and w."""
    return u[..., 0] * w[..., 0] + u[..., 1] * w[..., 1]


def time_to_collision(p_rel: np.ndarray, v_rel: np.ndarray,
                      radius_sum: ArrayLike) -> np.ndarray:
    """
    Return the smallest t >= 0 (s) at which ``|p_rel + v_rel t| = radius_sum`` (broadcast).

    0 where the discs already touch or overlap, ``inf`` where they never will.  Shapes:
    ``p_rel`` and ``v_rel`` (..., 2), ``radius_sum`` (...) or a scalar (>= 0).
    """
    p = np.asarray(p_rel, dtype=float)
    v = np.asarray(v_rel, dtype=float)
    radius = np.asarray(radius_sum, dtype=float)
    a, b = _dot(v, v), _dot(p, v)
    c = _dot(p, p) - radius * radius
    cross = p[..., 0] * v[..., 1] - p[..., 1] * v[..., 0]
    disc = a * radius * radius - cross * cross
    with np.errstate(divide='ignore', invalid='ignore', over='ignore'):  # huge t: inf
        hit = (b < 0.0) & (disc >= 0.0)
        t = np.where(hit, c / (-b + np.sqrt(np.where(hit, disc, 0.0))), np.inf)
    t = np.where(c <= 0.0, 0.0, t)
    nan = np.isnan(c) | np.isnan(b) | np.isnan(a)
    return np.where(nan, np.nan, t)


def closest_approach(p_rel: np.ndarray, v_rel: np.ndarray,
                     horizon: ArrayLike) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return (time, distance) of the closest approach of ``p_rel + v_rel t`` for t in [0, horizon].

    ``time`` in s, ``distance`` the centre distance there in m (broadcast; ``horizon`` >= 0,
    may be ``inf``).  A relative velocity of zero gives time 0.
    """
    p = np.asarray(p_rel, dtype=float)
    v = np.asarray(v_rel, dtype=float)
    a, b = _dot(v, v), _dot(p, v)
    with np.errstate(divide='ignore', invalid='ignore'):
        free = np.where(a > 0.0, -b / np.where(a > 0.0, a, 1.0), 0.0)
    t = np.clip(free, 0.0, np.asarray(horizon, dtype=float))
    closest = p + v * t[..., None]
    return t, np.sqrt(_dot(closest, closest))
