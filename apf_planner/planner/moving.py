# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The planner's view of the obstacles that move: the moving-obstacle rule's field and its bend.

The moving-obstacle rule (stated in full in planner/hybrid.py): in either mode the step
direction n (the mode's unit descent) is bent by the dynamic repulsion U_dyn
(fields/dynamic_repulsive.py, its gradient derived there and tested against central
differences) to n - w, w = grad U_dyn / |grad U|, normalised, with grad U the APF's own
gradient at the point: in APF mode exactly the descent of U + U_dyn.  Each obstacle counts
with the lead rule's copies of itself ahead along its path, so that passing in front of it
costs more than passing behind.

The bounded bend rule: |w| is cut to BEND_CAP (w's direction kept).  The closest-approach
distance of an obstacle on a collision course is clamped to MIN_RHO, so |w| is then of the
order of 1/MIN_RHO^2 and the bent direction is w's own, at right angles to the relative motion
or backwards: the plan ran sideways for as long as the obstacle's predicted path crossed the
plan's, metres for a human 3 s away (the crowd benchmark's slow successes: circle case 1
ran 4 m sideways and took 16 s).  With |w| <= 1 the bend still chooses the side (and turns the
plan up to a right angle, behind a crossing obstacle), but never turns it back: n.(n - w) >=
1 - |w| >= 0.  Waiting or backing away from an obstacle that does come is the predictive
safety check's (robot/moving_safety.py: its evasion and comfort rules), which sees the
actual contact times, not the plan's.
"""

from __future__ import annotations

import math
from typing import Optional

from ..config.planner_config import FieldGains
from ..fields import dynamic_repulsive
from ..world.moving import MovingObstacles

#: The bounded bend rule: the largest |grad U_dyn| / |grad U|, the weight of the unit descent
#: itself: the bend may cancel the descent's forward part, never reverse it.
BEND_CAP = 1.0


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
    """Return ``direction`` bent by grad U_dyn, weighed against grad U (the rules above)."""
    scale = math.hypot(apf_gradient[0], apf_gradient[1])
    if not scale > 0.0:
        return direction
    wx, wy = dynamic[0] / scale, dynamic[1] / scale
    weight = math.hypot(wx, wy)
    if weight > BEND_CAP:  # the bounded bend rule
        wx, wy = wx * (BEND_CAP / weight), wy * (BEND_CAP / weight)
    bx, by = direction[0] - wx, direction[1] - wy
    norm = math.hypot(bx, by)
    return (bx / norm, by / norm) if norm > 0.0 else direction
