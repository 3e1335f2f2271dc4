# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The real free space: what every step is checked against, whatever the planner's world.

The planner descends its fields in a valid sphere world (builder.py), which encloses the
real obstacles: merged circles, a workspace grown over straddling obstacles.  The safety check
of each step uses the real shapes of the newest data instead:

    clearance(q) = min( R - rr - |q - c0|,                  the real workspace
                        min_i |q - c_i| - r_i - rr,          every obstacle circle as received
                        min_j dist(q, segment_j) - |segment_j|/2 - rr )   the scan's
                                                     polylines (lidar): a surface between two
                                                     beams lies within half their chord

with rr the robot radius: positive in free space, zero on contact, negative inside.  The
circles may overlap each other and straddle the workspace boundary.
"""

from __future__ import annotations

import math
from typing import Optional

import numpy as np

from .world import World


class FreeSpace:
    """The real workspace, obstacle circles and scan segments, grown by the robot radius."""

    def __init__(self, center, radius: float, centers=(), radii=(), robot_radius: float = 0.0,
                 segments: Optional[np.ndarray] = None) -> None:
        """Store the shapes; ``segments`` is an (S, 2, 2) array of scan polyline pieces."""
        centers = np.asarray(centers, dtype=float).reshape(-1, 2)
        self._cx, self._cy = float(center[0]), float(center[1])
        self._workspace_r = float(radius) - float(robot_radius)
        self._centers = centers[:, 0] + 1j * centers[:, 1]
        self._radii = np.asarray(radii, dtype=float).reshape(-1) + float(robot_radius)
        self._robot_radius = float(robot_radius)
        segments = np.zeros((0, 2, 2)) if segments is None else np.asarray(segments, float)
        self._a = segments[:, 0, 0] + 1j * segments[:, 0, 1]
        ab = (segments[:, 1, 0] + 1j * segments[:, 1, 1]) - self._a
        self._ab = ab
        self._ab2 = np.maximum((ab * ab.conjugate()).real, 1e-300)
        # A surface between two scan points may bulge out of their chord (a corner between
        # two beams) by at most half the chord: that is the segment's margin.
        self._half = 0.5 * np.abs(ab) + float(robot_radius)

    @staticmethod
    def of_world(world: World) -> 'FreeSpace':
        """Return the free space of a sphere world (its own obstacles and workspace)."""
        return FreeSpace(world.center, world.radius, world.obstacle_centers,
                         world.obstacle_radii, world.robot_radius)

    @property
    def num_shapes(self) -> int:
        """Return the number of circles and segments."""
        return int(self._radii.size + self._a.size)

    def boundary_clearance(self, x: float, y: float) -> float:
        """Return the distance (m) from (x, y) to the real workspace boundary (shrunk by rr)."""
        return self._workspace_r - math.hypot(x - self._cx, y - self._cy)

    def clearance(self, x: float, y: float) -> float:
        """Return the distance (m) from the robot body at (x, y) to the nearest shape or wall."""
        clearance = self._workspace_r - math.hypot(x - self._cx, y - self._cy)
        q = x + 1j * y
        if self._radii.size:
            clearance = min(clearance, float(np.min(np.abs(q - self._centers) - self._radii)))
        if self._a.size:
            aq = q - self._a
            t = np.clip((aq * self._ab.conjugate()).real / self._ab2, 0.0, 1.0)
            clearance = min(clearance, float(np.min(np.abs(aq - t * self._ab) - self._half)))
        return clearance

    def clearances(self, points) -> np.ndarray:
        """Return ``clearance`` of each point (N, 2), vectorised."""
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        q = points[:, 0] + 1j * points[:, 1]
        clearance = self._workspace_r - np.abs(q - (self._cx + 1j * self._cy))
        if self._radii.size:
            clearance = np.minimum(clearance, np.min(
                np.abs(q[:, None] - self._centers[None]) - self._radii[None], axis=1))
        if self._a.size:
            aq = q[:, None] - self._a[None]
            t = np.clip((aq * self._ab.conjugate()[None]).real / self._ab2[None], 0.0, 1.0)
            clearance = np.minimum(clearance, np.min(
                np.abs(aq - t * self._ab[None]) - self._half[None], axis=1))
        return clearance

    def is_free(self, x: float, y: float) -> bool:
        """Return True when the robot centred at (x, y) touches nothing."""
        return self.clearance(x, y) > 0.0

    def covering(self, x: float, y: float) -> Optional[int]:
        """Return the index of a circle that covers (x, y) (robot radius included), or None."""
        if not self._radii.size:
            return None
        inside = np.flatnonzero(np.abs((x + 1j * y) - self._centers) <= self._radii)
        return int(inside[0]) if inside.size else None


class CombinedFreeSpace:
    """
    The real free space of a map and the shapes beside it (markers, what the lidar saw).

    The map's part (world/grid_world.GridFreeSpace: its occupied cells, and beyond its edge)
    and the shapes' part (a FreeSpace, its workspace as large as the map's disk): a body
    is clear by the smaller of the two clearances.
    """

    def __init__(self, grid_space, shapes: FreeSpace) -> None:
        """Combine the map's free space and the shapes' (FreeSpace)."""
        self.grid_space, self.shapes = grid_space, shapes

    @property
    def num_shapes(self) -> int:
        """Return the number of shapes of both parts."""
        return int(self.grid_space.num_shapes + self.shapes.num_shapes)

    def boundary_clearance(self, x: float, y: float) -> float:
        """Return the clearance from the map (its occupied cells and its edge)."""
        return self.grid_space.clearance(x, y)

    def clearance(self, x: float, y: float) -> float:
        """Return the smaller of the two parts' clearances (m): > 0 free."""
        return min(self.grid_space.clearance(x, y), self.shapes.clearance(x, y))

    def clearances(self, points) -> np.ndarray:
        """Return ``clearance`` of each point (N, 2), vectorised."""
        return np.minimum(self.grid_space.clearances(points), self.shapes.clearances(points))

    def is_free(self, x: float, y: float) -> bool:
        """Return True when the robot centred at (x, y) touches no real shape."""
        return self.clearance(x, y) > 0.0

    def covering(self, x: float, y: float) -> Optional[int]:
        """Return the index of the circle that covers (x, y), or None (FreeSpace.covering)."""
        return self.shapes.covering(x, y)
