# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Repulsive potentials of the obstacles inside the influence distance d0 (eqs 3-4, 7-10).

rho_i = |q - c_i| - r_i is the distance from q to obstacle i's (grown) surface, the paper's
d(q, q_obs); ``n_OR = grad rho_i = (q - c_i) / |q - c_i|`` is the unit vector from the
obstacle to the robot.  Every obstacle inside the influence distance contributes (the sum
over obstacles is vectorised; obstacles outside d0 contribute exactly zero).

The functions take q with shape (..., 2), centres (M, 2) and grown radii (M,).  Inside an
obstacle (rho <= 0) the fields are undefined: rho is clamped to ``MIN_RHO`` so that the
numbers stay finite, and the planner never steps there.
"""

import numpy as np

#: Smallest surface distance used in the formulas (m), to keep values finite on contact.
MIN_RHO = 1e-9


def _surface_geometry(q: np.ndarray, centers: np.ndarray, radii: np.ndarray):
    """Return (rho, n_OR) with shapes (..., M) and (..., M, 2)."""
    diff = np.asarray(q, dtype=float)[..., None, :] - centers
    dist = np.hypot(diff[..., 0], diff[..., 1])
    unit = diff / np.maximum(dist, 1e-300)[..., None]
    return np.maximum(dist - radii, MIN_RHO), unit


def _inverse_excess(rho: np.ndarray, influence_distance: float) -> np.ndarray:
    """Return (1/rho - 1/d0) inside the influence distance and 0 outside."""
    return np.where(rho <= influence_distance, 1.0 / rho - 1.0 / influence_distance, 0.0)


def khatib_potential(q: np.ndarray, centers: np.ndarray, radii: np.ndarray, gain: float,
                     influence_distance: float) -> np.ndarray:
    """
    Traditional repulsion, eq 3, summed over obstacles.

    U_rep(q) = sum_i 1/2 eta (1/rho_i - 1/d0)^2   for rho_i <= d0, else 0.
    """
    rho, _ = _surface_geometry(q, centers, radii)
    excess = _inverse_excess(rho, influence_distance)
    return 0.5 * gain * np.sum(excess * excess, axis=-1)


def khatib_gradient(q: np.ndarray, centers: np.ndarray, radii: np.ndarray, gain: float,
                    influence_distance: float) -> np.ndarray:
    """
    Gradient of eq 3 (the negative of eq 4).

    grad U_rep(q) = - sum_i eta (1/rho_i - 1/d0) (1 / rho_i^2) n_OR,i   (rho_i <= d0).
    """
    rho, unit = _surface_geometry(q, centers, radii)
    magnitude = gain * _inverse_excess(rho, influence_distance) / (rho * rho)
    return -np.sum(magnitude[..., None] * unit, axis=-2)


def ge_cui_potential(q: np.ndarray, goal: np.ndarray, centers: np.ndarray, radii: np.ndarray,
                     gain: float, influence_distance: float, exponent: float) -> np.ndarray:
    """
    Improved (Ge-Cui) repulsion, eq 7, summed over obstacles.

    U_rep(q) = sum_i 1/2 eta (1/rho_i - 1/d0)^2 d^n(q, q_goal)   for rho_i <= d0, else 0.
    """
    rho, _ = _surface_geometry(q, centers, radii)
    excess = _inverse_excess(rho, influence_distance)
    offset = np.asarray(q, dtype=float) - goal
    d_goal = np.hypot(offset[..., 0], offset[..., 1])
    return 0.5 * gain * np.sum(excess * excess, axis=-1) * d_goal ** exponent


def ge_cui_gradient(q: np.ndarray, goal: np.ndarray, centers: np.ndarray, radii: np.ndarray,
                    gain: float, influence_distance: float, exponent: float) -> np.ndarray:
    """
    Gradient of eq 7; its negative is eq 8, F_rep = F_rep1 n_OR + F_rep2 n_RG.

    With d = d(q, q_goal), n_RG = -(q - q_goal)/d and, for rho_i <= d0:

        F_rep1,i = eta (1/rho_i - 1/d0) d^n / rho_i^2        (eq 9 corrected: the paper
                                                             prints d^2(q, q_goal) where
                                                             rho_i^2 belongs)
        F_rep2,i = n/2 eta (1/rho_i - 1/d0)^2 d^(n-1)        (eq 10)

    so grad U_rep = -sum_i F_rep1,i n_OR,i + (sum_i F_rep2,i) (q - q_goal)/d.  The second
    term is written as d^(n-2) (q - q_goal), which is finite at the goal for n >= 2; for
    n < 2 it is set to zero at d = 0 (where the gradient does not exist).
    """
    rho, unit = _surface_geometry(q, centers, radii)
    excess = _inverse_excess(rho, influence_distance)
    offset = np.asarray(q, dtype=float) - goal
    d_goal = np.hypot(offset[..., 0], offset[..., 1])
    d_n = d_goal ** exponent
    f_rep1 = gain * excess * d_n[..., None] / (rho * rho)
    with np.errstate(divide='ignore', invalid='ignore'):
        d_n_minus_2 = np.where(d_goal > 0.0, d_goal ** (exponent - 2.0), 0.0)
    f_rep2_over_d = 0.5 * exponent * gain * np.sum(excess * excess, axis=-1) * d_n_minus_2
    return (-np.sum(f_rep1[..., None] * unit, axis=-2) + f_rep2_over_d[..., None] * offset)
