# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The fields of a grid world (world/grid_world.py) at one point: FieldKernel's methods on a grid.

``GridKernel`` answers the hybrid (planner/hybrid.py) as ``FieldKernel`` does, with the same
method names and return values; ``kernels.make_kernel`` picks one by the world.  Rules:

1. **Attraction**: as FieldKernel's (kernels.attraction: eqs 1 and 5).
2. **Repulsion** (eqs 3 and 7 with the grid's distance): rho(q) = C(q) - robot_radius, with
   C the bilinear interpolant of the clearance field between cell centres (grid_world
   rule 3) and n_OR = grad rho, the interpolant's exact gradient (|grad rho| is 1 where the
   distance field is smooth, less across a ridge between two walls, where the pushes of the
   two walls cancel, as their sum does in a sphere world):

       traditional: grad U_rep = -eta (1/rho - 1/d0) rho^-2 grad rho
       improved:    grad U_rep = -eta (1/rho - 1/d0) d^n rho^-2 grad rho
                                 + n/2 eta (1/rho - 1/d0)^2 d^(n-2) (q - q_goal)

   for rho <= d0 (rho at least MIN_RHO), else 0: the gradient of U_rep = 1/2 eta
   (1/rho - 1/d0)^2 (d^n), so it is exact (tested against central differences) wherever the
   interpolant is smooth, inside a cell.  One term, the nearest obstacle's (the distance
   field is the minimum over the obstacles), where a sphere world sums one per obstacle.
   Beyond the cell centres at the grid's edge C is constant along the axis it left.
3. **Navigation function** (``navigation_descent``): the unit descent direction of the grid
   navigation function (grid_navigation.py, rules 3-4) of the goal on the world's free cells,
   with a look-ahead of ``lookahead`` (the hybrid's moving step).  It has a single minimum,
   at the goal, over the reachable cells, so ``k`` is unused (the argument is the sphere
   world's): no k to raise, no spurious minimum to kick out of.  The field is built once
   per world and goal and kept in the world's cache (so a world that shares its cache keeps
   the field: grid_world.GridWorld.updated).  ``navigation_value`` is the field's value
   (the cost-to-go, m), which decreases along the descent.
4. **Clearance**: the world's (grid_world rule 2, conservative by half a cell diagonal),
   which the hybrid's safe step needs.
"""

from __future__ import annotations

import math
from typing import Optional

from .grid_navigation import GridNavigationFunction
from .kernels import attraction
from .repulsive import MIN_RHO
from ..config.planner_config import FieldGains
from ..world.grid_world import GridWorld

#: A FieldKernel's flag: the sphere-world rules (pocket exit, stall kicks) do not apply here.
SPHERE_WORLD = False


def _field_key(goal) -> tuple:
    return ('navigation', float(goal[0]), float(goal[1]))


def has_navigation_field(world, goal) -> bool:
    """Return whether ``world`` (a GridWorld) holds the navigation function of ``goal``."""
    return isinstance(world, GridWorld) and _field_key(goal) in world.cache


def cached_navigation_field(world, goal) -> Optional[GridNavigationFunction]:
    """Return the navigation function of ``goal`` that ``world`` holds (built), or None."""
    if goal is None or not isinstance(world, GridWorld):
        return None
    return world.cache.get(_field_key(goal))


def keep_navigation_field(world: GridWorld, field: GridNavigationFunction) -> None:
    """Give ``world`` a field built on another world of the same cells (its caller's rule)."""
    world.cache[_field_key(field.goal)] = field


def navigation_field(world: GridWorld, goal) -> GridNavigationFunction:
    """Return the grid navigation function of ``goal`` on ``world``, built once (rule 3)."""
    key = _field_key(goal)
    field = world.cache.get(key)
    if field is None:
        field = GridNavigationFunction.build(
            world.free, world.clearance_field, world.resolution, world.origin, goal,
            world.robot_radius, world.wall_cost_distance, world.wall_cost_gain,
            world.connectivity)
        world.cache[key] = field
    return field


class GridKernel:
    """The fields of one grid world, goal and set of gains, evaluated at one point at a time."""

    sphere_world = SPHERE_WORLD

    def __init__(self, world: GridWorld, goal, gains: FieldGains, traditional: bool,
                 lookahead: Optional[float] = None) -> None:
        """Keep the clearance field; the navigation function is built on its first use."""
        self._world = world
        self._c = world.clearance_field
        self._finite = bool(math.isfinite(float(self._c.max())))
        self._res = world.resolution
        self._ox, self._oy = float(world.origin[0]), float(world.origin[1])
        self._height, self._width = self._c.shape
        self._r = world.robot_radius
        self._free_space = world.free_space
        self._gx, self._gy = float(goal[0]), float(goal[1])
        self._gains = gains
        self._traditional = traditional
        self._lookahead = lookahead
        self._field: Optional[GridNavigationFunction] = None

    @property
    def navigation(self) -> GridNavigationFunction:
        """Return the navigation function of the goal (rule 3), built on first use."""
        if self._field is None:
            self._field = navigation_field(self._world, (self._gx, self._gy))
        return self._field

    def surface_distance(self, x: float, y: float) -> tuple:
        """Return (rho, d rho/dx, d rho/dy) of rule 2 at (x, y) (rho inf without obstacles)."""
        if not self._finite:
            return math.inf, 0.0, 0.0
        res = self._res
        u = (x - self._ox) / res - 0.5
        v = (y - self._oy) / res - 0.5
        cu = min(max(u, 0.0), self._width - 1.0)
        cv = min(max(v, 0.0), self._height - 1.0)
        j, i = min(int(cu), self._width - 2), min(int(cv), self._height - 2)
        s, t = cu - j, cv - i
        c = self._c
        c00, c01, c10, c11 = (float(c[i, j]), float(c[i, j + 1]), float(c[i + 1, j]),
                              float(c[i + 1, j + 1]))
        value = (c00 * (1.0 - s) + c01 * s) * (1.0 - t) + (c10 * (1.0 - s) + c11 * s) * t
        dx = ((c01 - c00) * (1.0 - t) + (c11 - c10) * t) / res if cu == u else 0.0
        dy = ((c10 - c00) * (1.0 - s) + (c11 - c01) * s) / res if cv == v else 0.0
        return value - self._r, dx, dy

    def apf_potential(self, x: float, y: float) -> float:
        """Return U_att + U_rep at (x, y) (rules 1-2), whose gradient apf_gradient is."""
        gains = self._gains
        d = math.hypot(x - self._gx, y - self._gy)
        eps, d_star = gains.attractive_gain, gains.goal_switch_distance
        if self._traditional or d <= d_star:
            u = 0.5 * eps * d * d
        else:
            u = d_star * eps * d - 0.5 * eps * d_star * d_star
        rho, _, _ = self.surface_distance(x, y)
        if rho <= gains.influence_distance:
            excess = 1.0 / max(rho, MIN_RHO) - 1.0 / gains.influence_distance
            weight = 1.0 if self._traditional else d ** gains.repulsive_exponent
            u += 0.5 * gains.repulsive_gain * excess * excess * weight
        return u

    def apf_gradient(self, x: float, y: float) -> tuple:
        """Return (dU/dx, dU/dy, clearance) of the traditional or improved APF at (x, y)."""
        ax, ay, rx, ry, clearance = self.apf_gradient_parts(x, y)
        return ax + rx, ay + ry, clearance

    def apf_gradient_parts(self, x: float, y: float) -> tuple:
        """Return (grad U_att, grad U_rep, clearance) at (x, y) as five floats (rules 1-2)."""
        gains = self._gains
        ax, ay, ox, oy, d = attraction(x, y, self._gx, self._gy, gains, self._traditional)
        clearance = self._free_space.clearance(x, y)
        rho, nx, ny = self.surface_distance(x, y)
        if rho > gains.influence_distance:
            return ax, ay, 0.0, 0.0, clearance
        rho_n = max(rho, MIN_RHO)
        excess = 1.0 / rho_n - 1.0 / gains.influence_distance
        push = gains.repulsive_gain * excess / (rho_n * rho_n)
        if self._traditional:
            return ax, ay, -push * nx, -push * ny, clearance
        n = gains.repulsive_exponent
        d_n = d ** n
        gx, gy = -push * d_n * nx, -push * d_n * ny
        if d > 0.0:
            pull = 0.5 * n * gains.repulsive_gain * excess * excess * d ** (n - 2)
            gx += pull * ox
            gy += pull * oy
        return ax, ay, gx, gy, clearance

    def navigation_descent(self, x: float, y: float, k: float) -> tuple:
        """Return (u_x, u_y, clearance): the grid navigation function's descent (k unused)."""
        ux, uy = self.navigation.descent_direction((x, y), self._lookahead)
        return float(ux), float(uy), self._free_space.clearance(x, y)

    def navigation_value(self, x: float, y: float) -> float:
        """Return the navigation function's value (cost-to-go, m) at (x, y) (rule 3)."""
        return float(self.navigation.value((x, y)))

    def clearance(self, x: float, y: float) -> float:
        """Return the world's clearance of the body (m) at (x, y) (rule 4)."""
        return self._free_space.clearance(x, y)
