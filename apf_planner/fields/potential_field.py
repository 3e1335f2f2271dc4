# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The two artificial potential fields of the paper: attraction plus repulsion.

- traditional (Khatib): quadratic attraction (eq 1) + repulsion inside d0 (eq 3);
- improved: conic-quadratic attraction (eq 5) + Ge-Cui repulsion times d^n(q, goal) (eq 7).

The workspace boundary is not repulsive here (as in the paper): only the obstacles are.
The planner's safe step keeps the robot inside the workspace.
"""

import numpy as np

from . import attractive
from . import repulsive
from ..config.planner_config import FieldGains
from ..world.world import World


def traditional_attractive_gradient(q: np.ndarray, goal: np.ndarray,
                                    gains: FieldGains) -> np.ndarray:
    """Gradient of the quadratic attraction of eq 1."""
    return attractive.quadratic_gradient(q, goal, gains.attractive_gain)


def traditional_repulsive_gradient(q: np.ndarray, goal: np.ndarray, world: World,
                                   gains: FieldGains) -> np.ndarray:
    """Gradient of the repulsion of eq 3 (``goal`` is unused: same signature as improved)."""
    return repulsive.khatib_gradient(q, world.obstacle_centers, world.effective_radii,
                                     gains.repulsive_gain, gains.influence_distance)


def traditional_gradient(q: np.ndarray, goal: np.ndarray, world: World,
                         gains: FieldGains) -> np.ndarray:
    """
    Return grad U = -(F_att + F_rep) of eqs 2 and 4 (Khatib).

    U(q) = 1/2 eps d^2(q, goal) + sum_i 1/2 eta (1/rho_i - 1/d0)^2 [rho_i <= d0].
    """
    return (traditional_attractive_gradient(q, goal, gains)
            + traditional_repulsive_gradient(q, goal, world, gains))


def improved_attractive_gradient(q: np.ndarray, goal: np.ndarray,
                                 gains: FieldGains) -> np.ndarray:
    """Gradient of the conic-quadratic attraction of eq 5."""
    return attractive.conic_quadratic_gradient(q, goal, gains.attractive_gain,
                                               gains.goal_switch_distance)


def improved_repulsive_gradient(q: np.ndarray, goal: np.ndarray, world: World,
                                gains: FieldGains) -> np.ndarray:
    """Gradient of the Ge-Cui repulsion of eq 7."""
    return repulsive.ge_cui_gradient(q, goal, world.obstacle_centers, world.effective_radii,
                                     gains.repulsive_gain, gains.influence_distance,
                                     gains.repulsive_exponent)


def improved_potential(q: np.ndarray, goal: np.ndarray, world: World,
                       gains: FieldGains) -> np.ndarray:
    """U(q) = U_att of eq 5 + U_rep of eq 7."""
    return (attractive.conic_quadratic_potential(q, goal, gains.attractive_gain,
                                                 gains.goal_switch_distance)
            + repulsive.ge_cui_potential(q, goal, world.obstacle_centers,
                                         world.effective_radii, gains.repulsive_gain,
                                         gains.influence_distance, gains.repulsive_exponent))


def improved_gradient(q: np.ndarray, goal: np.ndarray, world: World,
                      gains: FieldGains) -> np.ndarray:
    """Return grad U of ``improved_potential``: -(F_att + F_rep) of eqs 6 and 8."""
    return (improved_attractive_gradient(q, goal, gains)
            + improved_repulsive_gradient(q, goal, world, gains))
