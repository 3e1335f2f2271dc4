# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The planner's view of the obstacles that move: the moving-obstacle rule's field and its bend.

The moving-obstacle rule (stated in full in planner/hybrid.py): in either mode the step
direction n (the mode's unit descent) is bent by the dynamic repulsion U_dyn
(fields/dynamic_repulsive.py, its gradient derived there and tested against central
differences) to n - grad U_dyn / |grad U|, normalised, with grad U the APF's own gradient at
the point: in APF mode exactly the descent of U + U_dyn.  Each obstacle counts with the lead
rule's copies of itself ahead along its path, so that passing in front of it costs more than
passing behind.
"""

from __future__ import annotations

import math
from typing import Optional

from ..config.planner_config import FieldGains
from ..fields import dynamic_repulsive
from ..world.moving import MovingObstacles


class MovingRepulsion:
    """The dynamic repulsion of a set of moving obstacles, for a robot of a given radius."""

    def __init__(self, moving: MovingObstacles, robot_radius: float) -> None:
        """Keep the lead rule's copies of ``moving``, their radii grown by the robot's."""
        centers, velocities, radii = dynamic_repulsive.lead_rows(
            moving.centers, moving.velocities, moving.radii)
        self.moving = moving
        self._rows = (centers, velocities, radii + robot_radius)

    def gradient(self, q: tuple, goal, velocity: tuple,
                 gains: FieldGains) -> Optional[tuple]:
        """Return grad U_dyn at q for a robot moving at ``velocity``, None where it is zero."""
        centers, velocities, radii = self._rows
        gx, gy = dynamic_repulsive.dynamic_gradient(
            q, goal, velocity, centers, velocities, radii, gains.repulsive_gain,
            dynamic_repulsive.DYNAMIC_INFLUENCE, dynamic_repulsive.DYNAMIC_EXPONENT)
        return None if gx == 0.0 and gy == 0.0 else (float(gx), float(gy))


def bend(direction: tuple, dynamic: tuple, apf_gradient: tuple) -> tuple:
    """Return ``direction`` bent by grad U_dyn, weighed against grad U (the rule above)."""
    scale = math.hypot(apf_gradient[0], apf_gradient[1])
    if not scale > 0.0:
        return direction
    bx, by = direction[0] - dynamic[0] / scale, direction[1] - dynamic[1] / scale
    norm = math.hypot(bx, by)
    return (bx / norm, by / norm) if norm > 0.0 else direction
