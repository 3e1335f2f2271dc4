# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Moving obstacles: disks with a velocity, seen at one instant (SI units, planning frame).

One job: carry the moving part of the world from the caller (a tracker, the crowd
benchmark) to the planner's dynamic repulsion and the rollout's predictive safety check,
and predict it.  The prediction rule: every obstacle keeps its velocity, so at time t
(s) after the observation its centre is c_i + t v_i (the constant-velocity model: the
humans of the crowd benchmark move so, nearly; any other motion is the caller's to
predict and to send again, as its newest observation).

The radii are the obstacles' own (not grown by the robot radius): the consumers add it.
An obstacle at rest (v = 0) is still an obstacle here; a caller that keeps its resting
obstacles in the sphere world passes only ``moving_only()``, so that a world without motion
plans exactly as before.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class MovingObstacles:
    """M disks: centres (M, 2) m, velocities (M, 2) m/s, radii (M,) m, all at one instant."""

    centers: np.ndarray
    velocities: np.ndarray
    radii: np.ndarray

    def __post_init__(self) -> None:
        """Store float arrays of matching shapes; raise ValueError otherwise."""
        centers = np.asarray(self.centers, dtype=float).reshape(-1, 2)
        velocities = np.asarray(self.velocities, dtype=float).reshape(-1, 2)
        radii = np.asarray(self.radii, dtype=float).reshape(-1)
        if not len(centers) == len(velocities) == len(radii):
            raise ValueError(f'moving obstacles: {len(centers)} centres, {len(velocities)} '
                             f'velocities and {len(radii)} radii')
        if not (np.all(np.isfinite(centers)) and np.all(np.isfinite(velocities))
                and np.all(np.isfinite(radii))):
            raise ValueError('moving obstacles: every number must be finite')
        if np.any(radii < 0.0):
            raise ValueError('moving obstacles: radii must not be negative')
        object.__setattr__(self, 'centers', centers)
        object.__setattr__(self, 'velocities', velocities)
        object.__setattr__(self, 'radii', radii)

    @staticmethod
    def none() -> 'MovingObstacles':
        """Return the empty set."""
        return MovingObstacles(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0))

    def __len__(self) -> int:
        """Return M, the number of obstacles."""
        return int(self.radii.size)

    def at(self, t: float) -> np.ndarray:
        """Return the centres predicted t seconds ahead (the prediction rule), (M, 2)."""
        return self.centers + t * self.velocities

    def moving_only(self) -> 'MovingObstacles':
        """Return the obstacles whose velocity is not zero."""
        keep = np.any(self.velocities != 0.0, axis=1)
        return MovingObstacles(self.centers[keep], self.velocities[keep], self.radii[keep])
