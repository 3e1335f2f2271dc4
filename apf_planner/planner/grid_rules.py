# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The grid rules: how the hybrid descends the grid navigation function instead of the sphere's.

The functions here are asked by one ``HybridPlanner`` (planner/hybrid.py) when its world is a
grid (world/grid_world.py: a map or a lidar belief; fields/grid_kernel.py); the mode machine
stays there.  In a grid world the hybrid's rules run on the grid's fields
(kernels.make_kernel picks them), except its sphere-world rules, which are off: the grid
navigation function has a single minimum, at the goal, over every reachable cell
(fields/grid_navigation.py), so there is no spurious minimum to kick out of and no pocket
whose gaps mislead it.  In their place:

- the grid progress rule: while the plan descends the grid navigation function its trap
  detector measures progress by the field's value (the cost-to-go, which falls along the
  descent) instead of the straight-line distance to the goal, which a way round a rack or
  along a corridor may increase for longer than patience_steps;
- the grid latch rule: the first escape latches the navigation function until the goal (no
  release): the grid field leads along the shortest way kept off the walls, and a release to
  the APF only led into the next doorway's trap (benchmarks/maps.py: in rooms and doorways
  the release rule made the paths 5-8 % longer);
- the grid stall rule: a stall there (the field leads into what the safety check refuses,
  a stale field, an exact tie) gets no pocket exit (a field without a way to the goal, whose
  goal cell is not free, is stuck at once, with the reason): k, which the grid field does
  not use, doubles as before and only counts the stalls, so the plan goes on for a bounded
  number of windows (until k_max: stuck), time for a caller to rebuild the field on a newer
  belief (benchmarks/maps.py measures when);
- the grid tie rule: each grid stall kicks the plan SADDLE_KICK_STEPS steps across the
  descent direction, always to its left (GRID_KICK_SIDE; where the field has no descent at
  all, to the left of the straight line to the goal).  The reason: the field's one minimum
  does not rule out a ridge, the cut locus where two ways round an obstacle cost the same
  (a mirror-symmetric U, the robot on its axis): there the descent runs along the ridge, or
  vanishes at its saddle, and the robot stays on it.  Across the ridge the field falls to
  both sides, so any step off it leads on down one way round; the side is fixed (the field
  has no obstacle centres to take a side of), so that the kicks of successive stalls on the
  same ridge add up instead of cancelling.  Away from a tie a kick of a few steps only
  delays the descent, which comes back to its way.
- the grid slide rule: a step that the safe step rule refuses at every halving (the plan is
  on a surface and its direction points into it) is taken along the surface instead: the
  direction less its component into the surface (-n, n the unit gradient of the planner's
  clearance), turned SLIDE_OUT off it (45 degrees), halved as before; none head-on (less
  than SLIDE_MIN_ALONG left along it).
  The reason: where the free cells' edge is a staircase (a wall seen at a slant), the
  bilinear field's descent between cells that are mostly not free can point into them
  while the field's way runs along the edge; held still there, every planner step of a
  tick is a zero step, and the stall windows use up k_max in a few ticks
  (benchmarks/results/pockets_random_grid_seed2.md, r2_13 differential), before any new
  belief could help.  Sliding follows the way the field's cells take along the edge.
"""

from __future__ import annotations

import math
from typing import Callable, Optional

from .stall import SADDLE_KICK_STEPS, StallKick

#: The grid latch rule: on a grid the first escape latches the navigation function until the
#: goal (a release only led into the next doorway's trap).
LATCH_FIRST_ESCAPE = True

#: The grid tie rule: a grid stall kicks to this side of the descent direction (+1: left),
#: the same side at every stall, so that kicks off one ridge add up.
GRID_KICK_SIDE = 1.0

#: The grid slide rule: the clearance's gradient by central differences this far apart (m),
#: a fraction of a 0.05 m cell (the clearance field is bilinear in cells); and the least
#: part of a unit descent left along the surface that is still slid along (else head-on).
SLIDE_DIFFERENCE = 0.005
SLIDE_MIN_ALONG = 0.05
#: The slid direction also leaves the surface: along it plus this much of n (1: at 45
#: degrees), so that the plan does not hug the surface at zero clearance, where a
#: differential body, inside the safety check's margin, may only move to a larger clearance
#: and cannot follow (seed-1 held-out world r1_32: `lag` with a slide along the surface).
SLIDE_OUT = 1.0


def progress(kernel, x: float, y: float) -> float:
    """Return what the trap detector measures progress by (the grid progress rule): U(x, y)."""
    return kernel.navigation_value(x, y)


def no_way(kernel) -> Optional[str]:
    """
    Return why the grid field has no way to the goal, as the stuck event text, else None.

    The grid stall rule: such a field (its goal cell not free) gets no pocket exit and no
    more stall windows; the plan is stuck at once, with the reason.
    """
    reason = kernel.navigation.reason
    if not reason:
        return None
    return f'the grid navigation function has no way to the goal: {reason}'


def tie_kick(kick: StallKick, trap: str, k: float) -> str:
    """
    Kick off a tie (the grid tie rule: GRID_KICK_SIDE, every stall); return the event text.

    The caller has doubled k already: on the grid it only counts the stalls (the grid stall
    rule).
    """
    kick.start(SADDLE_KICK_STEPS, GRID_KICK_SIDE)
    return (f'grid navigation function stalled ({trap}): kicked off the tie to the '
            f'left of the descent; k = {k:g} counts the stalls')


def saddle_descent(ux: float, uy: float, x: float, y: float, goal_x: float,
                   goal_y: float) -> tuple:
    """
    Return the descent (ux, uy) to kick across, at a saddle the line to the goal.

    The grid tie rule, where the field has no descent at all (ux = uy = 0): the kick goes to
    the left of the straight line from (x, y) to the goal instead.
    """
    if ux == uy == 0.0:
        return goal_x - x, goal_y - y
    return ux, uy


def slide(clearance: Callable[[float, float], float], x: float, y: float,
          direction: tuple) -> Optional[tuple]:
    """
    Return ``direction`` slid along the surface at (x, y), or None (the grid slide rule).

    The component into the surface (along -n, n the unit gradient of ``clearance``, central
    differences SLIDE_DIFFERENCE apart) is taken out and SLIDE_OUT n added; None where the
    direction does not point into the surface or nothing of it is left along it.
    """
    h = SLIDE_DIFFERENCE
    nx = clearance(x + h, y) - clearance(x - h, y)
    ny = clearance(x, y + h) - clearance(x, y - h)
    norm = math.hypot(nx, ny)
    if not norm > 0.0:
        return None
    nx, ny = nx / norm, ny / norm
    into = direction[0] * nx + direction[1] * ny
    if not into < 0.0:
        return None
    tx, ty = direction[0] - into * nx, direction[1] - into * ny
    along = math.hypot(tx, ty)
    if along < SLIDE_MIN_ALONG:
        return None
    tx, ty = tx / along + SLIDE_OUT * nx, ty / along + SLIDE_OUT * ny
    norm = math.hypot(tx, ty)
    return tx / norm, ty / norm
