# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The predictive safety check: a step among moving obstacles, with their motion predicted.

One job: decide whether one control period at a velocity v keeps the robot clear of every
moving obstacle (world/moving.py, each keeping its velocity: the prediction rule) and, if
not, which velocity does.  A robot and an obstacle of radii r, r_o touch when the distance
of their centres is at most R = r + r_o + margin; the offset p(t) = q - c + t (v - v_o).

- the contact rule: the first contact of a relative motion p + t u over [0, T] is the
  smaller root of |p + t u|^2 = R^2 (none when the pair does not approach, p.u >= 0, when
  the discriminant is negative or when the root lies outside [0, T]).  Already in contact
  (|p| <= R), the motion is a contact at t = 0 when it approaches (p.u < 0), none when it
  does not: a robot in contact may move apart.
- the contingency rule: after the step (v for the period dt) the robot can either stop,
  at once (the drives' stops are immediate), or keep v.  The step's contact time is the
  later of the two contingencies' first contacts over the horizon T: keep, the first
  contact of v over [0, T]; stop, the first contact of v over [0, dt], else dt plus the
  first contact of the stopped robot (u = -v_o) over [0, T - dt].  The step is safe when
  it has no contact within T: then the robot can still stop, or keep clear, before any
  predicted contact, not only end the step in free space.
- the evasion rule (holonomic): a command that is not comfortable (the comfort rule) is
  replaced by the best comfortable velocity (the arrival rule) among SPEED_FRACTIONS x
  HEADINGS candidates of at most max_speed (headings evenly spaced from the command's, or
  +x for a standing robot) and standing still; when none is comfortable, by the best safe
  one (the command itself when it is safe); when none is safe, by the one whose contact is
  latest (the best on a tie): a robot that an obstacle is about to run into gets out of its
  way if it can, a robot that stands still in a crowd is still hit.  Candidates are tried
  in that order until the caller's static check (the real free space) passes one; standing
  still always does.
- the arrival rule: the best of a tier is the one that reaches the goal g soonest if it is
  kept for the time tau it is checked for, then the goal is driven to straight at max_speed:
  A(v) = tau + |g - q - tau v| / max_speed, tau = min(COMFORT_HORIZON, |g - q| / max_speed)
  (no longer than the straight run to the goal takes, so that no candidate gains by
  overshooting it), plus ARRIVAL_TIE per max_speed of deviation from the command (ties).
  Far from the goal A ranks by the progress along g - q, less the lateral offset's cost
  |offset|^2 / (2 |g - q|): a velocity that makes progress (on the way, slower, or at an
  angle to it) is preferred to one that runs sideways with a human or backs away from one
  that comes head-on, which the closeness to the command ranked as high as waiting (circle
  crossing lost 2.2 s a case to the evasion, case 67 ran 3 m sideways beside a human).
  Without a goal (the caller's choice): the closeness to the
  command alone.  The goal's straight line ignores the static obstacles: the rule ranks
  velocities for the one period that the static check (the caller's) has passed, the plan
  resumes as soon as its command is comfortable again.
- the comfort rule: a step is comfortable when the contingency rule finds it safe also over
  the longer COMFORT_HORIZON about the obstacles that move with the uncertainty rule's
  growing margin (PREDICTION_MARGIN alone about those at rest, below REST_SPEED: a robot
  held off a human standing beside its way stood still until the timeout, cases circle
  220, square 171).  Safety (SAFETY_HORIZON, PREDICTION_MARGIN) is the line that must not
  be crossed; a robot that keeps only to it drives along the edge of the safe set, in the
  middle of a crossing crowd, where one human's swerve (its ORCA velocity change, which the
  constant-velocity prediction does not see) or a second human closing the gap leaves no
  safe velocity at all (the crowd benchmark's collisions: squeezed between converging
  humans, circle case 128 without the comfort rule).  Preferring the comfortable
  velocities, where there are any, keeps the robot off that edge at the cost of a
  deviation, not of a detour planned seconds ahead.
- the uncertainty rule: a constant-velocity prediction that is wrong by a velocity error
  dv is wrong by dv t at the lookahead t, so the comfort margin grows with the contact's
  time: PREDICTION_MARGIN + COMFORT_GROWTH t (the contact rule with radius R + s t: the
  first root of |p + t u|^2 = (R + s t)^2, below).  A contact predicted soon is predicted
  well and needs little room; one predicted seconds ahead needs more.  The fixed
  COMFORT_MARGIN of 0.3 m that this replaces held the robot 0.3 m off a contact 0.1 s
  ahead as off one 3 s ahead: it kept the robot out of gaps that it could safely take
  (circle crossing: 11.22 s a success, against 10.59 s with this rule, no collision
  either way on cases 0-499).

Only obstacles that can reach the robot within T at the fastest candidate are evaluated, so
the cost per tick is bounded by the obstacles near the robot (vectorised: candidates x
obstacles).
"""

from __future__ import annotations

from typing import Callable, Tuple

import numpy as np

from ..world.moving import MovingObstacles

#: The contingency rule's horizon T (s): two seconds of the crowd benchmark's walking, the
#: time a human needs to close a 2 m gap on a robot at rest: a robot that can stop or
#: keep clear for that long has time to evade anything predicted after it.
SAFETY_HORIZON = 2.0
#: Added to the sum of radii (m): the humans' velocities change within a step (ORCA
#: among themselves: up to about 0.4 m/s in 0.25 s on the benchmark, 0.1 m of position),
#: which the constant-velocity prediction does not see.
PREDICTION_MARGIN = 0.1
#: The comfort rule's horizon (s): one more second than the safety horizon, the time in
#: which two humans walking at 1 m/s towards each other close a 2 m gap that the robot
#: would be caught in.
COMFORT_HORIZON = 3.0
#: The uncertainty rule's growth of the comfort margin (m/s): the margin that the fixed
#: comfort rule kept (0.3 m, room for a human's swerve of about 1 m/s over one 0.25 s step)
#: reached at the safety horizon, (0.3 - PREDICTION_MARGIN) / SAFETY_HORIZON: a velocity
#: error of 0.1 m/s, a quarter of ORCA's largest change per step among humans that meet.
COMFORT_GROWTH = (0.3 - PREDICTION_MARGIN) / SAFETY_HORIZON
#: The arrival rule's tie (s): a deviation of max_speed from the command costs this much
#: arrival time, so that the closeness to the command decides only between candidates of
#: about the same arrival (a millisecond: far below a control period).
ARRIVAL_TIE = 1e-3
#: The comfort rule: an obstacle slower than this (m/s) is at rest (1.25 cm in a 0.25 s step;
#: the benchmark's humans at their goals keep ORCA residuals of 1e-6 m/s and less).
REST_SPEED = 0.05
#: The evasion rule's speeds, as fractions of max_speed.
SPEED_FRACTIONS = (1.0, 0.75, 0.5, 0.25)
#: The evasion rule's headings per speed: 15 degrees apart.
HEADINGS = 24


def first_contact(p: np.ndarray, u: np.ndarray, radius, horizon: float,
                  growth=0.0) -> np.ndarray:
    """
    Return the first time in [0, horizon] at which |p + t u| <= radius + growth t.

    The contact rule, with the growing radius of the uncertainty rule (growth 0: a fixed
    radius).  Shapes broadcast: p, u (..., 2), radius, growth (...); inf where there is no
    contact.
    """
    growth = np.asarray(growth, dtype=float)
    radius = np.asarray(radius, dtype=float)
    a = np.sum(u * u, axis=-1) - growth ** 2
    b = np.sum(p * u, axis=-1) - radius * growth
    c = np.sum(p * p, axis=-1) - radius ** 2
    disc = b * b - a * c
    # g(t) = |p + t u| - radius - growth t is convex: from outside (c > 0) its first zero is
    # the smaller root of a t^2 + 2 b t + c, which exists for t > 0 when the pair closes in
    # (b < 0, disc >= 0) or the radius grows faster than the pair can part (a < 0).
    hit = (disc >= 0.0) & ((b < 0.0) | (a < 0.0))
    # The smaller root (-b - sqrt(disc)) / a written as c / (-b + sqrt(disc)): no
    # cancellation, and no division by a vanishing a (a barely moving pair).
    denominator = np.where(hit, np.sqrt(np.maximum(disc, 0.0)) - b, 1.0)
    with np.errstate(over='ignore', divide='ignore'):
        positive = hit & (denominator > 0.0)
        root = np.where(positive, c / np.where(positive, denominator, 1.0), np.inf)
    # in contact already: a contact now when g decreases (p.u < growth |p|), else none
    closing = np.sum(p * u, axis=-1) < growth * np.sqrt(np.sum(p * p, axis=-1))
    root = np.where(c <= 0.0, np.where(closing, 0.0, np.inf), root)
    return np.where(root <= horizon, np.maximum(root, 0.0), np.inf)


def contact_times(position, velocities, period: float, obstacles: MovingObstacles,
                  robot_radius: float, horizon: float = SAFETY_HORIZON,
                  margin: float = PREDICTION_MARGIN, growth=0.0) -> np.ndarray:
    """
    Return the contingency rule's contact time of each velocity (C, 2) -> (C,); inf: safe.

    ``position`` is the robot's centre now, the obstacles' state is the same instant;
    ``margin`` and ``growth`` (m/s: the uncertainty rule's margin growth) a number or one
    per obstacle (M,).
    """
    v = np.asarray(velocities, dtype=float).reshape(-1, 2)
    if not len(obstacles):
        return np.full(len(v), np.inf)
    radius = obstacles.radii + robot_radius + margin
    p = np.asarray(position, dtype=float).reshape(2) - obstacles.centers  # (M, 2)
    u = v[:, None, :] - obstacles.velocities[None, :, :]  # (C, M, 2)
    keep = first_contact(p, u, radius, horizon, growth).min(axis=1)
    during = first_contact(p, u, radius, period, growth)
    after = first_contact(p + period * u, -obstacles.velocities,
                          radius + np.asarray(growth) * period, max(horizon - period, 0.0),
                          growth)
    stop = np.where(np.isfinite(during), during, period + after).min(axis=1)
    return np.maximum(keep, stop)


def reachable(position, obstacles: MovingObstacles, robot_radius: float, max_speed: float,
              horizon: float = SAFETY_HORIZON,
              margin: float = PREDICTION_MARGIN) -> MovingObstacles:
    """Return the obstacles that can touch the robot within ``horizon`` at any candidate."""
    if not len(obstacles):
        return obstacles
    p = np.asarray(position, dtype=float).reshape(2) - obstacles.centers
    gap = np.hypot(p[:, 0], p[:, 1]) - obstacles.radii - robot_radius - margin
    closing = (max_speed + np.hypot(obstacles.velocities[:, 0], obstacles.velocities[:, 1]))
    keep = gap <= closing * horizon
    return MovingObstacles(obstacles.centers[keep], obstacles.velocities[keep],
                           obstacles.radii[keep])


def candidates(command, max_speed: float) -> np.ndarray:
    """Return the evasion rule's candidates, (C, 2): the command, the grid, standing still."""
    command = np.asarray(command, dtype=float).reshape(2)
    heading = float(np.arctan2(command[1], command[0])) if np.any(command) else 0.0
    angles = heading + np.arange(HEADINGS) * (2.0 * np.pi / HEADINGS)
    speeds = max_speed * np.asarray(SPEED_FRACTIONS)
    grid = (speeds[:, None, None]
            * np.stack([np.cos(angles), np.sin(angles)], axis=-1)[None]).reshape(-1, 2)
    return np.vstack([command, grid, np.zeros(2)])


def evade(position, command, period: float, obstacles: MovingObstacles, robot_radius: float,
          max_speed: float, free: Callable[[np.ndarray], bool],
          horizon: float = SAFETY_HORIZON,
          margin: float = PREDICTION_MARGIN,
          comfort_horizon: float = COMFORT_HORIZON,
          comfort_growth: float = COMFORT_GROWTH,
          goal=None) -> Tuple[np.ndarray, bool]:
    """
    Return (the velocity to drive, whether it is safe): the command if comfortable, else evade.

    The evasion, arrival and comfort rules' choice; ``free(velocity)`` is the caller's static
    check of the step; ``goal`` the arrival rule's (None: the closest to the command).
    """
    command = np.asarray(command, dtype=float).reshape(2)
    comfort_horizon = max(comfort_horizon, horizon)
    growth = max(comfort_growth, 0.0)
    near = reachable(position, obstacles, robot_radius, max_speed, comfort_horizon,
                     margin + growth * comfort_horizon)
    # the uncertainty rule's growth is for the obstacles that move; one at rest keeps the
    # safety margin (a robot held off a resting human could not pass it)
    moves = np.hypot(near.velocities[:, 0], near.velocities[:, 1]) > REST_SPEED
    growth = np.where(moves, growth, 0.0)
    if np.isinf(contact_times(position, command, period, near, robot_radius, comfort_horizon,
                              margin, growth)[0]):
        return command, True
    options = candidates(command, max_speed)
    times = contact_times(position, options, period, near, robot_radius, horizon, margin)
    comfortable = np.isinf(contact_times(position, options, period, near, robot_radius,
                                         comfort_horizon, margin, growth))
    tier = np.where(comfortable, 0, np.where(np.isinf(times), 1, 2))
    rank = np.hypot(*(options - command).T)
    if goal is not None:  # the arrival rule
        to_goal = np.asarray(goal, dtype=float).reshape(2) - np.asarray(
            position, dtype=float).reshape(2)
        lead = min(comfort_horizon, float(np.hypot(*to_goal)) / max_speed)
        arrival = lead + np.hypot(*(to_goal - lead * options).T) / max_speed
        rank = arrival + ARRIVAL_TIE * rank / max_speed
    latest = np.where(np.isinf(times), 2.0 * horizon + 1.0, times)  # safe ones first
    # comfortable first, then safe, then the latest contact; the best (the arrival rule)
    order = np.lexsort((rank, -latest, tier))
    for index in order:
        if not np.any(options[index]) or free(options[index]):
            return options[index], bool(np.isinf(times[index]))
    return np.zeros(2), False  # not reached: standing still is always in the options
