# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The local-minimum (trap) detector: no progress over a window.

A robot that descends a field with a fixed step does not stop in a local minimum: it
oscillates around it, one step back and forth.  So the detector watches positions, not
forces (Nav2's progress checker works the same way):

- trapped when the robot moved less than ``min_displacement`` over the last
  ``window_steps`` steps (oscillation in a minimum, or a blocked step);
- trapped when the distance to the goal has not improved for ``patience_steps`` steps
  (a limit cycle that keeps moving but gets nowhere);
- optionally (the hybrid's APF), a detour: the robot got less than ``min_progress`` closer
  to the goal over the window;
- the caller also declares a trap at once when the field's force vanishes.
"""

from collections import deque
import math
from typing import Optional

import numpy as np

from ..config.numbers import number


class ProgressMonitor:
    """Detect that the robot makes no progress towards the goal."""

    def __init__(self, window_steps: int, min_displacement: float, patience_steps: int,
                 min_progress: float = 0.0):
        """
        Create a monitor; see the module docstring for the rules.

        ``min_progress`` (m, 0 = off) is the smallest decrease of the distance to the goal
        over the window that is not a detour.
        """
        self._window: deque = deque(maxlen=window_steps + 1)
        self._min_displacement = min_displacement
        self._min_progress = min_progress
        self._patience = patience_steps
        self._best = math.inf
        self._since_best = 0

    def reset(self) -> None:
        """Forget the history (after a mode change, a new goal or a teleport)."""
        self._window.clear()
        self._best = math.inf
        self._since_best = 0

    def update(self, position: np.ndarray, distance_to_goal: float) -> Optional[str]:
        """Record one step; return the reason when the robot is trapped, else None."""
        self._window.append((float(position[0]), float(position[1]), distance_to_goal))
        if distance_to_goal < self._best - 1e-9:
            self._best = distance_to_goal
            self._since_best = 0
        else:
            self._since_best += 1
            if self._since_best >= self._patience:
                return (f'no progress towards the goal for {self._since_best} steps '
                        f'(best distance {number(self._best)} m)')
        if len(self._window) == self._window.maxlen:
            (x0, y0, d0), (x1, y1, d1) = self._window[0], self._window[-1]
            moved = math.hypot(x1 - x0, y1 - y0)
            steps = self._window.maxlen - 1
            if moved < self._min_displacement:
                return f'moved {number(moved)} m in {steps} steps (< {self._min_displacement:g} m)'
            if self._min_progress > 0.0 and d0 - d1 < self._min_progress:
                return (f'a detour: {number(d0 - d1)} m closer to the goal in {steps} steps '
                        f'(< {self._min_progress:g} m)')
        return None
