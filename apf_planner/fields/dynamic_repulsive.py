# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The dynamic repulsion: a potential on the relative position and velocity of robot and obstacle.

One job: the repulsion of moving obstacles (world/moving.py) for the planner, in the spirit
of Ge and Cui's dynamic potential fields (Autonomous Robots 13, 2002: potentials on the
relative position and velocity), with the planner's own improved repulsion (eq 7) applied to
the distance at the closest approach instead of the distance now.  The rules:

- the closest-approach rule: with p = q - c the obstacle-to-robot offset and u = v - v_o the
  robot's velocity relative to the obstacle (v the robot's velocity, a parameter of the field,
  not a variable), both keep their velocity, and the offset at time t is p + t u.  It is
  smallest at t* = clip(-p.u / |u|^2, 0, T) (t* = 0 for u = 0), T the horizon, where it is

      delta(q) = p + t* u,    rho(q) = |delta| - R   (R = obstacle radius + robot radius)

  and the potential of the obstacle is eq 7 on that distance:

      U(q) = 1/2 eta (1/rho - 1/d0)^2 d^n(q, q_goal)   for rho <= d0, else 0.

  An obstacle that will pass far away repels little even when near now; one that is far but
  on a collision course repels now, before it is close.
- the lead rule: each moving obstacle counts as LEAD_POINTS copies of itself (same radius
  and velocity) at c + tau v, tau evenly from 0 to LEAD_TIME: the space it sweeps in the
  next LEAD_TIME seconds.  A robot that would cross in front of it must clear the whole row,
  one that crosses behind only the obstacle itself, so the field bends the plan behind a
  crossing obstacle (the closest-approach rule alone is symmetric: it only widens the miss
  on whichever side the robot would pass).

The gradient (derived; tested against central differences in test_dynamic_repulsive.py):
grad |delta| = delta / |delta| =: n_delta on every branch of the clip.  Inside (0 < t* < T)
delta = (I - u u^T / |u|^2) p, so d delta / dq = I - u u^T / |u|^2, and (I - u u^T / |u|^2)
n_delta = n_delta because delta is orthogonal to u; at t* = 0 delta = p and at t* = T
delta = p + T u, both with d delta / dq = I.  The branches agree where they meet (p.u = 0
there, so delta = p is orthogonal to u), so U is continuously differentiable.  With
d = |q - q_goal| and for rho <= d0, exactly as eq 8 with n_delta in place of n_OR:

    grad U = - sum eta (1/rho - 1/d0) d^n / rho^2 n_delta
             + (sum n/2 eta (1/rho - 1/d0)^2) d^(n-2) (q - q_goal).

Inside an obstacle's grown disk at closest approach (rho <= 0) rho is clamped to MIN_RHO, as
the static repulsion does; the rollout's predictive safety check keeps the robot off contact.
"""

from __future__ import annotations

import numpy as np

from .repulsive import MIN_RHO

#: The lead rule: the seconds of an obstacle's motion the field treats as occupied ahead of
#: it: about a second of walking, so that passing in front of a human costs a full stride
#: more than passing behind.
LEAD_TIME = 1.0
#: The lead rule: copies per obstacle over LEAD_TIME (0, LEAD_TIME / 2, LEAD_TIME): at
#: 1.5 m/s they are 0.75 m apart, closer than the 0.6 m grown diameter of the crowd
#: benchmark's humans plus their own 0.3 m radius, so the row has no gap to pass through.
LEAD_POINTS = 3
#: The influence distance d0 (m) of the dynamic repulsion, at closest approach: short,
#: because the field only has to choose the side of a close pass (the predictive safety
#: check keeps the robot off contact); the static d0 (2 m) around every human leaves no
#: way through a crowd, and 0.5 m or more made the benchmark's robot wander (tuned on the
#: crowd benchmark's cases 500-539, not its test cases).
DYNAMIC_INFLUENCE = 0.1
#: The exponent n of d^n(q, q_goal), the planner's own (eq 7): the repulsion fades at the
#: goal, so a human standing near it does not keep the robot away (n = 0 timed out there).
DYNAMIC_EXPONENT = 2.0
#: The closest-approach rule's horizon T (s): the humans keep their velocity for a few
#: seconds at most; a closest approach further ahead is treated as at T.
APPROACH_HORIZON = 3.0


def lead_rows(centers, velocities, radii, lead_time: float = LEAD_TIME,
              points: int = LEAD_POINTS):
    """Return (centres, velocities, radii) of the lead rule's copies, (M K, 2) etc."""
    centers = np.asarray(centers, dtype=float).reshape(-1, 2)
    velocities = np.asarray(velocities, dtype=float).reshape(-1, 2)
    taus = np.linspace(0.0, lead_time, points) if points > 1 else np.zeros(1)
    rows = (centers[:, None, :] + taus[None, :, None] * velocities[:, None, :]).reshape(-1, 2)
    return (rows, np.repeat(velocities, len(taus), axis=0),
            np.repeat(np.asarray(radii, dtype=float).reshape(-1), len(taus)))


def closest_approach(q, velocity, centers, velocities, horizon: float = APPROACH_HORIZON):
    """
    Return delta, the offset from each obstacle to the robot at closest approach (..., M, 2).

    The closest-approach rule: delta = p + t* u with p = q - c, u = v - v_o and
    t* = clip(-p.u / |u|^2, 0, horizon).
    """
    p = np.asarray(q, dtype=float)[..., None, :] - np.asarray(centers, dtype=float)
    u = np.asarray(velocity, dtype=float).reshape(2) - np.asarray(velocities, dtype=float)
    speed2 = np.sum(u * u, axis=-1)
    moving = speed2 > 0.0
    t = np.where(moving, -np.sum(p * u, axis=-1) / np.where(moving, speed2, 1.0), 0.0)
    t = np.clip(t, 0.0, horizon)
    return p + t[..., None] * u


def _geometry(q, velocity, centers, velocities, radii, horizon):
    """Return (rho, n_delta) at closest approach, shapes (..., M) and (..., M, 2)."""
    delta = closest_approach(q, velocity, centers, velocities, horizon)
    norm = np.hypot(delta[..., 0], delta[..., 1])
    unit = delta / np.maximum(norm, 1e-300)[..., None]
    return np.maximum(norm - np.asarray(radii, dtype=float), MIN_RHO), unit


def dynamic_potential(q, goal, velocity, centers, velocities, radii, gain: float,
                      influence_distance: float, exponent: float,
                      horizon: float = APPROACH_HORIZON) -> np.ndarray:
    """
    Return U(q), the closest-approach rule's eq 7 summed over the obstacles given.

    ``radii`` are grown (obstacle + robot radius); apply ``lead_rows`` first for the lead
    rule.
    """
    rho, _ = _geometry(q, velocity, centers, velocities, radii, horizon)
    excess = np.where(rho <= influence_distance, 1.0 / rho - 1.0 / influence_distance, 0.0)
    offset = np.asarray(q, dtype=float) - np.asarray(goal, dtype=float)
    d_goal = np.hypot(offset[..., 0], offset[..., 1])
    return 0.5 * gain * np.sum(excess * excess, axis=-1) * d_goal ** exponent


def dynamic_gradient(q, goal, velocity, centers, velocities, radii, gain: float,
                     influence_distance: float, exponent: float,
                     horizon: float = APPROACH_HORIZON) -> np.ndarray:
    """Return grad U of ``dynamic_potential`` with respect to q (the module's derivation)."""
    rho, unit = _geometry(q, velocity, centers, velocities, radii, horizon)
    excess = np.where(rho <= influence_distance, 1.0 / rho - 1.0 / influence_distance, 0.0)
    offset = np.asarray(q, dtype=float) - np.asarray(goal, dtype=float)
    d_goal = np.hypot(offset[..., 0], offset[..., 1])
    push = gain * excess * (d_goal ** exponent)[..., None] / (rho * rho)
    with np.errstate(divide='ignore', invalid='ignore'):
        d_n_minus_2 = np.where(d_goal > 0.0, d_goal ** (exponent - 2.0), 0.0)
    pull = 0.5 * exponent * gain * np.sum(excess * excess, axis=-1) * d_n_minus_2
    return -np.sum(push[..., None] * unit, axis=-2) + pull[..., None] * offset
