# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The planner's pocket-exit rule: which pocket exit the navigation function heads for, if any.

``PocketExit`` is owned by one ``HybridPlanner`` (planner/hybrid.py), which asks it, in
navigation-function mode, for the exit to head for and the distance to it.  The rule:

- the pocket-exit rule: in a pocket (the pocket rule of world/builder.py: the robot inside a
  group of obstacles that would be one obstacle but for it, such as a U, the goal outside),
  the navigation function leads to the pocket's exit first, a point outside the group's
  enclosing circle in straight sight of the robot: inside the pocket the group's circles are
  shrunk apart, and their gaps, which the real shapes close, would lead the descent to the
  goal into the pocket's walls.  The newest exit wins; once no pocket is reported the last
  exit is kept until the plan is within a moving step of it (or it is no longer free), so the
  robot leaves the pocket by more than COVER_DEPTH and the group is one obstacle again, which
  the navigation function goes around to the goal.  While it heads for an exit the trap
  detector measures progress towards the exit and there is no release.
"""

from __future__ import annotations

import math
from typing import Optional

import numpy as np

from ..config.numbers import point as point_text
from ..fields.kernels import FieldKernel
from .progress import ProgressMonitor
from ..world.world import Pocket, World


class PocketExit:
    """The pocket exit a plan heads for (``point``, None if none) and its field (``kernel``)."""

    def __init__(self, pocket: Optional[Pocket] = None) -> None:
        """Start heading for no exit; ``pocket``: the robot's pocket, or None."""
        self.pocket = pocket
        #: The pocket exit the navigation function heads for (the pocket-exit rule), and its field.
        self.point: Optional[np.ndarray] = None
        self.kernel: Optional[FieldKernel] = None

    def reconfigure(self, world: World, gains, pocket: Optional[Pocket]) -> None:
        """Take the new world's pocket (or None); the exit kept gets the new world's field."""
        self.pocket = pocket
        if self.point is not None:
            self.kernel = FieldKernel(world, self.point, gains, False)

    def clear(self) -> None:
        """Head for no exit."""
        self.point = self.kernel = None

    def target_distance(self, x: float, y: float, distance: float) -> float:
        """Return the distance to what the robot heads for: the pocket exit, else the goal."""
        if self.point is None:
            return distance
        return math.hypot(float(self.point[0]) - x, float(self.point[1]) - y)

    def update(self, x: float, y: float, world: World, gains, goal_kernel: FieldKernel,
               step_length: float, monitor: ProgressMonitor) -> Optional[str]:
        """
        Head for the newest pocket exit, or keep the last one until it is reached.

        The pocket-exit rule; ``monitor`` (the trap detector) is reset when the robot starts
        or stops heading for an exit.

        Returns the event text when the robot starts or stops heading for an exit.
        """
        pocket = self.pocket
        if pocket is not None:
            if self.point is not None and np.array_equal(pocket.exit, self.point):
                return None
            started = self.point is None
            self.point = np.array(pocket.exit, dtype=float)
            self.kernel = FieldKernel(world, self.point, gains, False)
            if not started:
                return None
            monitor.reset()
            return (f'{point_text((x, y))} is in a pocket of {len(pocket.members)} obstacles: '
                    f'leaving it by {point_text((self.point[0], self.point[1]))}')
        if self.point is None:
            return None
        ex, ey = float(self.point[0]), float(self.point[1])
        if (math.hypot(ex - x, ey - y) > step_length
                and goal_kernel.clearance(ex, ey) > 0.0):
            return None
        self.point = self.kernel = None
        monitor.reset()
        return f'out of the pocket at {point_text((x, y))}: on to the goal'
