# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The stall rule's kick: after a navigation-function stall, steps across the descent direction.

``StallKick`` is owned by one ``HybridPlanner`` (planner/hybrid.py), which detects the stall
and raises k; the kick is the rest of the rule:

- the stall rule's kick: after a stall the plan takes SADDLE_KICK_STEPS steps across the
  descent direction, towards its side of the line from the nearest planning obstacle's
  centre to the goal (or the pocket exit it heads for; on that line: the side of the last
  kick, so that the kicks off a saddle add up), and the descent goes on.
"""

from __future__ import annotations

import math

import numpy as np

from ..fields.kernels import FieldKernel
from ..world.world import World

#: After a navigation-function stall the robot steps this many times perpendicular to the
#: descent direction (the stall rule: to its side, kept on a symmetry line): a saddle of the
#: navigation function (on a symmetry line through an obstacle, say) is unstable across that
#: line, a raised k is not.
SADDLE_KICK_STEPS = 3
#: The stall rule: the plan is on the line from the nearest obstacle's centre to the goal when the
#: sine of the angle at the centre between the robot and the goal is at most this.
KICK_TIE = 1e-3


class StallKick:
    """The kick's state: the steps left, their side, and the side of the line last kicked to."""

    def __init__(self) -> None:
        """Start with no kick due."""
        self.steps = 0
        self.sign = 1.0
        self.world_side = 1.0  # the stall rule: the side of the centre-goal line last kicked to

    def start(self, steps: int, sign: float) -> None:
        """Kick for ``steps`` steps to side ``sign`` (+1: left of the descent direction)."""
        self.steps = steps
        self.sign = sign

    def apply(self, direction: tuple) -> tuple:
        """Return the unit ``direction``, turned across itself while a kick is due."""
        if self.steps > 0:
            self.steps -= 1
            direction = (-self.sign * direction[1], self.sign * direction[0])
        return direction

    def side(self, x: float, y: float, world: World, kernel: FieldKernel, k: float,
             target) -> float:
        """
        Return the side of the stall rule's kick (+1: left of the descent direction).

        The kick goes to the robot's side of the line from the nearest planning obstacle's
        centre to the target (the goal, or the pocket exit headed for), so that the robot goes
        on around that obstacle the way it is already off that line; on the line (a saddle)
        the side of the last kick is kept, so that successive kicks add up instead of
        cancelling out.  ``kernel``: the navigation function towards the target, at ``k``.
        """
        ux, uy, _ = kernel.navigation_descent(x, y, k)
        if world.num_obstacles:
            offset = world.obstacle_centers - (x, y)
            nearest = int(np.argmin(np.hypot(offset[:, 0], offset[:, 1])
                                    - world.effective_radii))
            cx, cy = world.obstacle_centers[nearest]
            ax, ay = float(target[0]) - cx, float(target[1]) - cy
            rx, ry = x - cx, y - cy
            cross = ax * ry - ay * rx
            if abs(cross) > KICK_TIE * math.hypot(ax, ay) * math.hypot(rx, ry):
                self.world_side = 1.0 if cross > 0.0 else -1.0
            nx, ny = -self.world_side * ay, self.world_side * ax
        else:
            nx, ny = -uy, ux
        return -1.0 if ux * ny - uy * nx < 0.0 else 1.0
