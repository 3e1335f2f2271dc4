# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The Rimon-Koditschek navigation function on a sphere world (paper eq 11, eq 12 derived).

    phi(q)  = d^2 / (d^(2k) + beta(q))^(1/k),      d = |q - q_goal|
    beta(q) = prod_{i=0..M} beta_i(q)
    beta_0  = r_0^2 - |q - c_0|^2   (the workspace disk, r_0 shrunk by the robot radius)
    beta_i  = |q - c_i|^2 - r_i^2   (obstacle i, r_i grown by the robot radius)

beta is a product of M + 1 factors, which over- or underflows float64 for a few hundred
obstacles, so everything here works in log space:

    log phi = 2 log d - (1/k) logaddexp(2k log d, log beta),   log beta = sum_i log beta_i

and the gradient (the paper's eq 12 is garbled; this is derived from eq 11):

    grad log beta = sum_i grad beta_i / beta_i      (O(M), never a product over j != i)
    grad log phi  = w * (2 (q - q_goal) / d^2 - (1/k) grad log beta)
    w             = beta / (d^(2k) + beta)  in (0, 1]
    grad phi      = phi * grad log phi

Since w > 0, the descent direction of phi is that of ``-(2 (q - q_goal)/d^2 - grad log
beta / k)`` for every k: ``descent_direction`` returns it without evaluating phi at all, so
k = 1000 or 10^4 stays exact.  phi is 0 at the goal, 1 on every boundary, and for k large
enough (Rimon and Koditschek) its only minimum is the goal.
"""

import numpy as np

from ..world.world import World


def _beta_terms(q: np.ndarray, world: World):
    """Return (beta_i for i = 0..M, grad beta_i) with shapes (..., M+1) and (..., M+1, 2)."""
    q = np.asarray(q, dtype=float)
    to_center = q - world.center
    diff = q[..., None, :] - world.obstacle_centers
    beta_obstacles = np.sum(diff * diff, axis=-1) - world.effective_radii ** 2
    beta_workspace = world.effective_radius ** 2 - np.sum(to_center * to_center, axis=-1)
    beta = np.concatenate([beta_workspace[..., None], beta_obstacles], axis=-1)
    grad = np.concatenate([-2.0 * to_center[..., None, :], 2.0 * diff], axis=-2)
    return beta, grad


def log_beta(q: np.ndarray, world: World) -> np.ndarray:
    """Return log beta(q) = sum_i log beta_i(q); -inf on a boundary, nan outside free space."""
    beta, _ = _beta_terms(q, world)
    with np.errstate(divide='ignore', invalid='ignore'):
        return np.sum(np.log(beta), axis=-1)


def grad_log_beta(q: np.ndarray, world: World) -> np.ndarray:
    """Return grad beta / beta = sum_i grad beta_i / beta_i, shape (..., 2)."""
    beta, grad = _beta_terms(q, world)
    return np.sum(grad / beta[..., None], axis=-2)


def log_navigation_function(q: np.ndarray, goal: np.ndarray, world: World,
                            k: float) -> np.ndarray:
    """Return log phi(q) = 2 log d - (1/k) logaddexp(2k log d, log beta) (-inf at the goal)."""
    offset = np.asarray(q, dtype=float) - goal
    with np.errstate(divide='ignore'):
        log_d = 0.5 * np.log(np.sum(offset * offset, axis=-1))
    return 2.0 * log_d - np.logaddexp(2.0 * k * log_d, log_beta(q, world)) / k


def navigation_function(q: np.ndarray, goal: np.ndarray, world: World, k: float) -> np.ndarray:
    """Return phi(q) of eq 11, in [0, 1] on free space (computed as exp(log phi))."""
    return np.exp(log_navigation_function(q, goal, world, k))


def descent_direction(q: np.ndarray, goal: np.ndarray, world: World, k: float) -> np.ndarray:
    """
    Return -(2 (q - q_goal)/d^2 - grad log beta / k), a positive multiple of -grad phi.

    Zero at the goal, where phi has its minimum.
    """
    offset = np.asarray(q, dtype=float) - goal
    d2 = np.sum(offset * offset, axis=-1)[..., None]
    at_goal = d2 == 0.0
    safe_d2 = np.where(at_goal, 1.0, d2)
    return np.where(at_goal, 0.0, grad_log_beta(q, world) / k - 2.0 * offset / safe_d2)


def log_gradient(q: np.ndarray, goal: np.ndarray, world: World, k: float) -> np.ndarray:
    """Return grad log phi = w * (2 (q - q_goal)/d^2 - grad log beta / k), w = beta/(d^2k+beta)."""
    offset = np.asarray(q, dtype=float) - goal
    with np.errstate(divide='ignore'):
        log_d = 0.5 * np.log(np.sum(offset * offset, axis=-1))
    lb = log_beta(q, world)
    weight = np.exp(lb - np.logaddexp(2.0 * k * log_d, lb))
    return -weight[..., None] * descent_direction(q, goal, world, k)


def gradient(q: np.ndarray, goal: np.ndarray, world: World, k: float) -> np.ndarray:
    """Return grad phi = phi * grad log phi (the corrected eq 12)."""
    phi = navigation_function(q, goal, world, k)
    return phi[..., None] * log_gradient(q, goal, world, k)
