# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The sphere world: a disk workspace with disjoint disk obstacles (SI units, metres).

Every field in this package works in the robot's configuration space: a point robot of
radius ``robot_radius`` is the same as a point among obstacles grown by ``robot_radius``
inside a workspace shrunk by ``robot_radius``.  ``World`` stores both the given geometry
and the grown ("effective") radii used by the fields.

The distance that the repulsive fields call ``rho`` (the paper's d(q, q_obs)) is the
distance from q to an obstacle's grown surface::

    rho_i(q) = |q - c_i| - (r_i + robot_radius)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from . import disks as spatial


class InvalidWorldError(ValueError):
    """A world, start or goal that breaks the sphere-world rules; the message names it."""


@dataclass(frozen=True)
class World:
    """
    A disk workspace with M disk obstacles.

    Attributes
    ----------
    center, radius:
        The workspace disk (m).
    obstacle_centers:
        (M, 2) array of obstacle centres (m).
    obstacle_radii:
        (M,) array of obstacle radii (m).
    robot_radius:
        Radius of the robot (m); obstacles grow and the workspace shrinks by it.

    """

    center: np.ndarray
    radius: float
    obstacle_centers: np.ndarray
    obstacle_radii: np.ndarray
    robot_radius: float = 0.0

    def __post_init__(self) -> None:
        """Store the numbers as float arrays and validate: a World is always valid."""
        object.__setattr__(self, 'center', np.asarray(self.center, dtype=float).reshape(-1))
        object.__setattr__(self, 'radius', float(self.radius))
        object.__setattr__(self, 'obstacle_centers',
                           np.asarray(self.obstacle_centers, dtype=float).reshape(-1, 2))
        object.__setattr__(self, 'obstacle_radii',
                           np.asarray(self.obstacle_radii, dtype=float).reshape(-1))
        object.__setattr__(self, 'robot_radius', float(self.robot_radius))
        self.validate()

    @staticmethod
    def from_lists(center: Sequence[float], radius: float,
                   obstacles_x: Sequence[float] = (), obstacles_y: Sequence[float] = (),
                   obstacles_radius: Sequence[float] = (),
                   robot_radius: float = 0.0) -> 'World':
        """Build a validated world from the parameter lists (obstacles.x/y/radius)."""
        if not len(obstacles_x) == len(obstacles_y) == len(obstacles_radius):
            raise InvalidWorldError(
                'obstacles.x, obstacles.y and obstacles.radius must have the same length '
                f'(got {len(obstacles_x)}, {len(obstacles_y)}, {len(obstacles_radius)})')
        centers = np.column_stack([np.asarray(obstacles_x, dtype=float),
                                   np.asarray(obstacles_y, dtype=float)]).reshape(-1, 2)
        return World(center, radius, centers, obstacles_radius, robot_radius)

    @property
    def effective_radii(self) -> np.ndarray:
        """Obstacle radii grown by the robot radius (m)."""
        return self.obstacle_radii + self.robot_radius

    @property
    def effective_radius(self) -> float:
        """Workspace radius shrunk by the robot radius (m)."""
        return self.radius - self.robot_radius

    @property
    def num_obstacles(self) -> int:
        """Return M, the number of obstacles."""
        return int(self.obstacle_radii.shape[0])

    def with_obstacles(self, centers: np.ndarray, radii: np.ndarray) -> 'World':
        """Return a validated copy of this world with another obstacle set."""
        return World(self.center, self.radius, centers, radii, self.robot_radius)

    def surface_distances(self, q: np.ndarray) -> np.ndarray:
        """Return rho_i(q) = |q - c_i| - (r_i + robot_radius), shape (..., M)."""
        q = np.asarray(q, dtype=float)
        diff = q[..., None, :] - self.obstacle_centers
        return np.hypot(diff[..., 0], diff[..., 1]) - self.effective_radii

    def boundary_distance(self, q: np.ndarray) -> np.ndarray:
        """Distance from q to the (shrunk) workspace boundary; negative outside."""
        q = np.asarray(q, dtype=float)
        diff = q - self.center
        return self.effective_radius - np.hypot(diff[..., 0], diff[..., 1])

    def clearance(self, q: np.ndarray) -> float:
        """
        Smallest distance from the point q to an obstacle or the boundary (m).

        Positive in free space, zero on a surface, negative inside an obstacle or outside
        the workspace.
        """
        q = np.asarray(q, dtype=float)
        boundary = float(self.boundary_distance(q))
        if self.num_obstacles == 0:
            return boundary
        return min(boundary, float(self.surface_distances(q).min()))

    def is_free(self, q: np.ndarray) -> bool:
        """Return True when q lies strictly in free space."""
        return self.clearance(q) > 0.0

    def validate(self) -> None:
        """
        Raise InvalidWorldError unless this is a valid sphere world.

        Rules: finite numbers; positive radii; a non-negative robot radius smaller than the
        workspace; every grown obstacle strictly inside the shrunk workspace; grown obstacles
        pairwise disjoint.
        """
        center, radius = self.center, self.radius
        if center.shape != (2,) or not np.all(np.isfinite(center)):
            raise InvalidWorldError(f'workspace.center must be two finite numbers, got '
                                    f'{center.tolist()}')
        if not np.isfinite(radius) or radius <= 0.0:
            raise InvalidWorldError(f'workspace.radius must be a positive number, got {radius}')
        if not np.isfinite(self.robot_radius) or self.robot_radius < 0.0:
            raise InvalidWorldError(
                f'robot_radius must be a non-negative number, got {self.robot_radius}')
        if self.effective_radius <= 0.0:
            raise InvalidWorldError(f'robot_radius {self.robot_radius} does not fit in '
                                    f'workspace.radius {radius}')
        centers, radii = self.obstacle_centers, self.obstacle_radii
        if centers.shape != (radii.shape[0], 2):
            raise InvalidWorldError('obstacle centres and radii have different lengths')
        for i in np.flatnonzero(~np.all(np.isfinite(centers), axis=1))[:1]:
            raise InvalidWorldError(f'obstacle {i}: centre {centers[i].tolist()} is not finite')
        for i in np.flatnonzero(~np.isfinite(radii) | (radii <= 0.0))[:1]:
            raise InvalidWorldError(
                f'obstacle {i}: radius {radii[i]} must be a positive finite number')
        grown = self.effective_radii
        outside = np.hypot(*(centers - center).T) + grown >= self.effective_radius
        for i in np.flatnonzero(outside)[:1]:
            raise InvalidWorldError(
                f'obstacle {i} (x={centers[i, 0]:g}, y={centers[i, 1]:g}, '
                f'radius={radii[i]:g}) is not inside the workspace (centre '
                f'{center.tolist()}, radius {radius:g}, robot_radius {self.robot_radius:g})')
        self._check_disjoint(centers, grown)

    def _check_disjoint(self, centers: np.ndarray, grown: np.ndarray) -> None:
        """Raise for the first pair (lowest i, then lowest j) of grown obstacles that touch."""
        first, second = spatial.overlapping_pairs(centers, grown)
        if first.size:
            i, j = int(first[0]), int(second[0])
            raise InvalidWorldError(
                f'obstacle {i} (x={centers[i, 0]:g}, y={centers[i, 1]:g}, '
                f'radius={self.obstacle_radii[i]:g}) overlaps obstacle {j} '
                f'(x={centers[j, 0]:g}, y={centers[j, 1]:g}, '
                f'radius={self.obstacle_radii[j]:g})'
                + (f' once grown by robot_radius {self.robot_radius:g}'
                   if self.robot_radius > 0.0 else ''))

    def check_free(self, name: str, q: Sequence[float]) -> np.ndarray:
        """Return q as an array, or raise InvalidWorldError naming ``name`` and the reason."""
        point = np.asarray(q, dtype=float).reshape(-1)
        if point.shape != (2,) or not np.all(np.isfinite(point)):
            raise InvalidWorldError(f'{name} must be two finite numbers [x, y], got '
                                    f'{np.asarray(q).tolist()}')
        if self.boundary_distance(point) <= 0.0:
            raise InvalidWorldError(
                f'{name} ({point[0]:g}, {point[1]:g}) is outside the workspace (centre '
                f'{self.center.tolist()}, radius {self.radius:g}, robot_radius '
                f'{self.robot_radius:g})')
        if self.num_obstacles:
            rho = self.surface_distances(point)
            i = int(np.argmin(rho))
            if rho[i] <= 0.0:
                raise InvalidWorldError(
                    f'{name} ({point[0]:g}, {point[1]:g}) is inside obstacle {i} '
                    f'(x={self.obstacle_centers[i, 0]:g}, y={self.obstacle_centers[i, 1]:g}, '
                    f'radius={self.obstacle_radii[i]:g})')
        return point


@dataclass(frozen=True)
class Pocket:
    """
    The robot inside a group of circles that would be one obstacle but for it.

    Attributes
    ----------
    center, radius:
        The enclosing circle (m) of the group that the shrink rule did not merge.
    exit:
        (2,) the way out: a point on the circle of radius ``radius + 2 robot_radius`` about
        ``center``, in straight sight of the robot past the group's grown circles.
    members:
        The input indices of the group's circles.

    """

    center: np.ndarray
    radius: float
    exit: np.ndarray
    members: np.ndarray
