# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The simulated kinematic point robot: position integrated from the commanded velocity."""

import numpy as np


def integrate(position: np.ndarray, velocity: np.ndarray, dt: float) -> np.ndarray:
    """Return the position after ``dt`` seconds at constant ``velocity``: p + v dt."""
    return position + velocity * dt


class PointRobot:
    """A holonomic point robot in the map frame (REP-103: x forward, y left, metres)."""

    def __init__(self, position) -> None:
        """Place the robot at ``position`` [x, y] (m), at rest."""
        self.position = np.array(position, dtype=float).reshape(2)
        self.velocity = np.zeros(2)

    def teleport(self, position) -> None:
        """Move the robot to ``position`` at once and stop it."""
        self.position = np.array(position, dtype=float).reshape(2)
        self.velocity = np.zeros(2)

    def apply(self, velocity: np.ndarray, dt: float) -> np.ndarray:
        """Drive at ``velocity`` (m/s) for ``dt`` (s); return the new position."""
        self.velocity = np.array(velocity, dtype=float).reshape(2)
        self.position = integrate(self.position, self.velocity, dt)
        return self.position
