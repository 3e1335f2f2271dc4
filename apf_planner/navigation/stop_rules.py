# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The stop rules: when the robot must not move this tick, as pure functions of the state.

Each rule returns (state, reason) when it stops the robot, else None; the Navigator applies
them in this order, the first that stops wins:

* the goal rule: no goal (idle, or invalid after a refused goal);
* the odometry rule: odometry missing, or older than odom_timeout by receipt (no_odometry;
  the simulated robot is always known);
* the stale rule: the newest obstacle message unusable, obstacle data older than
  obstacle_timeout by receipt, or no scan yet with the scan source (obstacles_stale);
* the covered rule: an obstacle on the robot over more than COVERED_DEPTH of its radius
  (robot_covered: a shallower contact is left to the safety check of the rollout, which lets
  the robot move only to a larger clearance), or on the goal (goal_covered);
* the enclosed rule: a point the planner starts from (the goal, the holonomic robot) inside
  the planning world's enclosing circle of overlapping obstacles (robot_covered,
  goal_covered).  The planning world was built for where the robot or the goal was then:
  the Navigator rebuilds it once and asks again before it stops;
* the moving-cover rule: a moving obstacle (navigation/tracks.py) on the goal, where it is
  now: goal_covered, the robot holds and goes on when it has passed (a goal it covers is
  accepted, not refused: it covers it only for a while).  A moving obstacle on the robot is
  no stop: the rollout's predictive check lets the robot move out of its way.

No rule changes anything: the Navigator, not a rule, rebuilds the world.
"""

from __future__ import annotations

from typing import Callable, Optional

import numpy as np

from ..config.enums import ObstacleSource, State
from ..world.free_space import FreeSpace
from ..world.grid_world import GridWorld
from ..world.moving import MovingObstacles
from ..world.world import World
from ..config.numbers import point as point_text

#: Covered: an obstacle overlaps more than this fraction of the robot's radius (a shallower
#: contact is one the rollout's safety check can leave, moving only to a larger clearance).
COVERED_DEPTH = 0.5


def goal_rule(goal, goal_refused: Optional[str]) -> Optional[tuple]:
    """Apply the goal rule: no goal is idle, or invalid with the refusal's reason."""
    if goal is not None:
        return None
    if goal_refused:
        return State.INVALID, goal_refused
    return State.IDLE, 'no goal'


def odometry_rule(simulated: bool, odometry_time: Optional[float], now: float,
                  odom_timeout: float) -> Optional[tuple]:
    """Apply the odometry rule: no odometry yet, or none for more than odom_timeout (s)."""
    if simulated:
        return None
    if odometry_time is None:
        return State.NO_ODOMETRY, 'waiting for the first odometry message'
    if now - odometry_time > odom_timeout:
        return State.NO_ODOMETRY, f'no odometry for more than odom_timeout = {odom_timeout:g} s'
    return None


def stale_rule(refused: Optional[str], sources, scan_time: Optional[float],
               markers_time: Optional[float], now: float,
               timeout: float, map_time: Optional[float] = None) -> Optional[tuple]:
    """
    Apply the stale rule: an unusable newest obstacle message, or data older than timeout.

    A map (latched, as map_server publishes it once) is never stale: only its absence stops.
    """
    if refused:
        return State.OBSTACLES_STALE, refused
    sources = set(sources)
    if ObstacleSource.SCAN in sources:
        if scan_time is None:
            return State.OBSTACLES_STALE, 'waiting for the first scan'
        if timeout > 0.0 and now - scan_time > timeout:
            return State.OBSTACLES_STALE, (f'no scan for more than obstacle_timeout = '
                                           f'{timeout:g} s')
    if ObstacleSource.MAP in sources and map_time is None:
        return State.OBSTACLES_STALE, 'waiting for the first map'
    if (ObstacleSource.MARKERS in sources and timeout > 0.0
            and markers_time is not None and now - markers_time > timeout):
        return State.OBSTACLES_STALE, (f'no obstacles message for more than obstacle_timeout '
                                       f'= {timeout:g} s')
    return None


def covered_rule(name: str, point, state: State, free_space: FreeSpace, robot_radius: float,
                 where: Callable) -> Optional[tuple]:
    """
    Apply the covered rule to the robot or the goal (``name``) at ``point``.

    The robot is covered below -COVERED_DEPTH * robot_radius of clearance, the goal at
    clearance <= 0 (a goal in contact cannot be reached).  ``where(point)`` says what covers
    it.
    """
    limit = -COVERED_DEPTH * robot_radius if name == 'robot' else 0.0
    clearance = free_space.clearance(point[0], point[1])
    if clearance < limit or (clearance <= 0.0 and limit == 0.0):
        return state, f'the {name} {point_text(point)} is {where(point)}'
    return None


def enclosed_rule(name: str, point, state: State, world: World) -> Optional[tuple]:
    """Apply the enclosed rule: ``point`` (planned from) inside the planning world's obstacles."""
    if world.clearance(np.asarray(point)) <= 0.0:
        if isinstance(world, GridWorld):
            return state, (f'the {name} {point_text(point)} is on an occupied cell of the '
                           'planning grid')
        return state, (f'the {name} {point_text(point)} is inside the enclosing circle of '
                       'overlapping obstacles')
    return None


def moving_covered_rule(goal, moving: MovingObstacles, robot_radius: float,
                        keys: Callable) -> Optional[tuple]:
    """
    Apply the moving-cover rule: a moving obstacle within its radius + robot_radius of the goal.

    The goal's clearance to obstacle i is |g - c_i| - r_i - robot_radius (c_i where it is
    now); at <= 0 a robot at the goal would touch it, as the covered rule's.  ``keys()``
    names the obstacles (ns, id), called only when one covers the goal.
    """
    gaps = (np.hypot(moving.centers[:, 0] - goal[0], moving.centers[:, 1] - goal[1])
            - moving.radii - robot_radius)
    index = int(np.argmin(gaps))
    if gaps[index] > 0.0:
        return None
    ns, marker_id = keys()[index]
    return State.GOAL_COVERED, (f"the goal {point_text(goal)} is under moving obstacle (ns "
                                f"'{ns}', id {marker_id}): waiting until it has passed")
