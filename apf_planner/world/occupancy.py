# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The occupancy grid: a map of cells as nav_msgs/OccupancyGrid holds it (REP-103, metres).

``data[row, col]`` is the cell whose lower-left corner is ``origin + (col, row) * resolution``
(row 0 is the smallest y, as in the ROS message; an image file's row 0 is the largest y and is
flipped when read).  Values as in the message: ``UNKNOWN`` (-1), 0 (free) to 100 (occupied).
The map's yaw is 0 (a rotated map is refused where it is read).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Tuple

import numpy as np

UNKNOWN = -1
FREE = 0
OCCUPIED = 100


@dataclass(frozen=True)
class OccupancyGrid:
    """A 2-D occupancy grid: int8 cells, square cells of ``resolution`` metres."""

    data: np.ndarray            # (height, width) int8, row 0 at the smallest y
    resolution: float           # metres per cell
    origin: Tuple[float, float]  # (x, y) of the lower-left corner of cell (0, 0), metres

    @property
    def shape(self) -> Tuple[int, int]:
        """Return (height, width) in cells."""
        return self.data.shape

    @property
    def size(self) -> Tuple[float, float]:
        """Return (width, height) in metres."""
        return (self.data.shape[1] * self.resolution, self.data.shape[0] * self.resolution)

    def cell_of(self, points) -> np.ndarray:
        """Return the integer (row, col) of each point (N, 2) (may lie outside the grid)."""
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        cols = np.floor((points[:, 0] - self.origin[0]) / self.resolution)
        rows = np.floor((points[:, 1] - self.origin[1]) / self.resolution)
        return np.stack([rows, cols], axis=1).astype(np.int64)

    def center_of(self, cells) -> np.ndarray:
        """Return the (x, y) centre of each (row, col) cell (N, 2)."""
        cells = np.asarray(cells, dtype=float).reshape(-1, 2)
        return np.stack([self.origin[0] + (cells[:, 1] + 0.5) * self.resolution,
                         self.origin[1] + (cells[:, 0] + 0.5) * self.resolution], axis=1)

    def inside(self, cells) -> np.ndarray:
        """Return whether each (row, col) cell lies in the grid."""
        cells = np.asarray(cells).reshape(-1, 2)
        height, width = self.data.shape
        return ((cells[:, 0] >= 0) & (cells[:, 0] < height)
                & (cells[:, 1] >= 0) & (cells[:, 1] < width))
