# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Attractive potentials towards the goal (paper eqs 1-2 and 5-6).

All functions take q with shape (..., 2) and broadcast over leading axes.
"""

import numpy as np


def _goal_offset(q: np.ndarray, goal: np.ndarray):
    """Return (q - goal, d(q, goal)) for q of shape (..., 2)."""
    offset = np.asarray(q, dtype=float) - np.asarray(goal, dtype=float)
    return offset, np.hypot(offset[..., 0], offset[..., 1])


def quadratic_potential(q: np.ndarray, goal: np.ndarray, gain: float) -> np.ndarray:
    """Khatib's quadratic attraction, eq 1: U_att(q) = 1/2 * eps * d^2(q, q_goal)."""
    _, d = _goal_offset(q, goal)
    return 0.5 * gain * d * d


def quadratic_gradient(q: np.ndarray, goal: np.ndarray, gain: float) -> np.ndarray:
    """Gradient of eq 1 (the negative of eq 2): grad U_att(q) = eps * (q - q_goal)."""
    offset, _ = _goal_offset(q, goal)
    return gain * offset


def conic_quadratic_potential(q: np.ndarray, goal: np.ndarray, gain: float,
                              switch_distance: float) -> np.ndarray:
    """
    Conic-quadratic attraction, eq 5, switching at d*_goal = ``switch_distance``.

    U_att(q) = 1/2 eps d^2                          if d <= d*_goal
             = d*_goal eps d - 1/2 eps (d*_goal)^2  otherwise
    (continuous with a continuous gradient at d = d*_goal).
    """
    _, d = _goal_offset(q, goal)
    return np.where(d <= switch_distance, 0.5 * gain * d * d,
                    switch_distance * gain * d - 0.5 * gain * switch_distance ** 2)


def conic_quadratic_gradient(q: np.ndarray, goal: np.ndarray, gain: float,
                             switch_distance: float) -> np.ndarray:
    """
    Gradient of eq 5 (the negative of eq 6).

    grad U_att(q) = eps (q - q_goal)                 if d <= d*_goal
                  = d*_goal eps (q - q_goal) / d     otherwise
    i.e. eps (q - q_goal) * min(1, d*_goal / d): the force saturates at eps * d*_goal.
    """
    offset, d = _goal_offset(q, goal)
    with np.errstate(divide='ignore'):
        scale = np.where(d <= switch_distance, 1.0, switch_distance / np.maximum(d, 1e-300))
    return gain * offset * scale[..., None]
