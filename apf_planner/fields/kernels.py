# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Single-point kernels of the fields for the control loop (same equations, fewer numpy calls).

The reference implementations (attractive.py, repulsive.py, navigation_function.py)
broadcast over any number of query points; at one point per step their cost is numpy's
per-call overhead, not arithmetic.  These kernels evaluate one point with the obstacle
centres stored as complex numbers c = x + iy, so that a vector sum over obstacles is one
complex dot product, and the point-only terms (attraction, workspace) in plain floats.
They are tested equal to the reference functions (test_field_kernels.py).

Every kernel also returns the point's clearance (the smallest surface distance, obstacles
and boundary), which the planner's safe step needs anyway.

``make_kernel`` is the planner's one way to a kernel: a FieldKernel for a sphere world, a
GridKernel (grid_kernel.py) for a grid world (world/grid_world.py), with the same methods.
"""

from __future__ import annotations

import math
from typing import Optional

import numpy as np

from .repulsive import MIN_RHO
from ..config.planner_config import FieldGains
from ..world.grid_world import GridWorld
from ..world.world import World


def attraction(x: float, y: float, goal_x: float, goal_y: float, gains: FieldGains,
               traditional: bool) -> tuple:
    """
    Return (dU_att/dx, dU_att/dy, x - x_goal, y - y_goal, d) at (x, y).

    Traditional (eq 1): eps (q - g); improved (eq 5): eps (q - g) min(1, d*/d).
    """
    ox, oy = x - goal_x, y - goal_y
    d = math.hypot(ox, oy)
    scale = gains.attractive_gain
    if not traditional and d > gains.goal_switch_distance:
        scale *= gains.goal_switch_distance / d
    return scale * ox, scale * oy, ox, oy, d


def make_kernel(world, goal, gains: FieldGains, traditional: bool,
                lookahead: Optional[float] = None):
    """
    Return the kernel of ``world``: FieldKernel (a sphere World) or GridKernel (a GridWorld).

    ``lookahead`` (m): the grid navigation function's look-ahead for valleys (the planner's
    moving step); a sphere world has none.
    """
    from .grid_kernel import GridKernel  # the grid kernel uses ``attraction`` from here
    if isinstance(world, GridWorld):
        return GridKernel(world, goal, gains, traditional, lookahead)
    return FieldKernel(world, goal, gains, traditional)


class FieldKernel:
    """The fields of one world, goal and set of gains, evaluated at one point at a time."""

    #: The sphere-world rules (pocket exit, stall kicks: planner/hybrid.py) apply.
    sphere_world = True

    def __init__(self, world: World, goal, gains: FieldGains, traditional: bool) -> None:
        """Precompute the obstacle arrays (complex centres, grown radii and their squares)."""
        self._centers = world.obstacle_centers[:, 0] + 1j * world.obstacle_centers[:, 1]
        self._radii = np.ascontiguousarray(world.effective_radii)
        self._radii2 = self._radii ** 2
        self._cx, self._cy = float(world.center[0]), float(world.center[1])
        self._workspace_r = world.effective_radius
        self._gx, self._gy = float(goal[0]), float(goal[1])
        self._gains = gains
        self._traditional = traditional
        self._empty = self._radii.size == 0

    def _boundary_clearance(self, x: float, y: float) -> float:
        return self._workspace_r - math.hypot(x - self._cx, y - self._cy)

    def apf_gradient(self, x: float, y: float) -> tuple:
        """Return (dU/dx, dU/dy, clearance) of the traditional or improved APF at (x, y)."""
        ax, ay, rx, ry, clearance = self.apf_gradient_parts(x, y)
        return ax + rx, ay + ry, clearance

    def apf_gradient_parts(self, x: float, y: float) -> tuple:
        """
        Return (grad U_att, grad U_rep, clearance) at (x, y) as five floats.

        Traditional: grad U = eps (q - g) - sum eta (1/rho - 1/d0) rho^-2 n_OR.
        Improved:    grad U = eps (q - g) min(1, d*/d) - sum eta (1/rho - 1/d0) d^n
                     rho^-2 n_OR + sum n/2 eta (1/rho - 1/d0)^2 d^(n-2) (q - g).
        """
        gains = self._gains
        ax, ay, ox, oy, d = attraction(x, y, self._gx, self._gy, gains, self._traditional)
        gx = gy = 0.0
        clearance = self._boundary_clearance(x, y)
        if self._empty:
            return ax, ay, gx, gy, clearance
        w = (x + 1j * y) - self._centers
        dist = np.abs(w)
        rho = dist - self._radii
        clearance = min(clearance, float(rho.min()))
        near = np.flatnonzero(rho <= gains.influence_distance)
        if near.size:
            rho_n = np.maximum(rho[near], MIN_RHO)
            excess = 1.0 / rho_n - 1.0 / gains.influence_distance
            push = (excess / (rho_n * rho_n * dist[near])) @ w[near]  # sum coef * n_OR |w|
            if self._traditional:
                gx -= gains.repulsive_gain * push.real
                gy -= gains.repulsive_gain * push.imag
            else:
                n = gains.repulsive_exponent
                d_n = d ** n
                gx -= gains.repulsive_gain * d_n * push.real
                gy -= gains.repulsive_gain * d_n * push.imag
                if d > 0.0:
                    pull = 0.5 * n * gains.repulsive_gain * float(excess @ excess) * d ** (n - 2)
                    gx += pull * ox
                    gy += pull * oy
        return ax, ay, gx, gy, clearance

    def navigation_descent(self, x: float, y: float, k: float) -> tuple:
        """Return (u_x, u_y, clearance): -(2 (q - g)/d^2 - grad log beta / k) at (x, y)."""
        ox, oy = x - self._gx, y - self._gy
        d2 = ox * ox + oy * oy
        bx, by = x - self._cx, y - self._cy
        beta0 = self._workspace_r ** 2 - (bx * bx + by * by)
        lx, ly = -2.0 * bx / beta0, -2.0 * by / beta0
        clearance = self._boundary_clearance(x, y)
        if not self._empty:
            w = (x + 1j * y) - self._centers
            dist = np.abs(w)
            s = 2.0 * ((1.0 / (dist * dist - self._radii2)) @ w)  # sum grad beta_i / beta_i
            lx += s.real
            ly += s.imag
            clearance = min(clearance, float((dist - self._radii).min()))
        if d2 == 0.0:
            return 0.0, 0.0, clearance
        return lx / k - 2.0 * ox / d2, ly / k - 2.0 * oy / d2, clearance

    def clearance(self, x: float, y: float) -> float:
        """Return the smallest surface or boundary distance (m) from the point x, y."""
        clearance = self._boundary_clearance(x, y)
        if self._empty:
            return clearance
        return min(clearance, float(np.min(np.abs((x + 1j * y) - self._centers) - self._radii)))
