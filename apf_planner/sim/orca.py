# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
ORCA (optimal reciprocal collision avoidance) for holonomic disc agents, without obstacles.

One job: given the discs' positions, velocities and radii, return each agent's new velocity
the way RVO2 (van den Berg, Guy, Lin, Manocha, "Reciprocal n-body collision avoidance",
ISRR 2009; the library's Agent::computeNewVelocity) computes it, so that the crowd benchmark
(crowd.py) drives its humans with the same rule as CrowdNav's humans.

Half-plane per neighbour j of agent i (p = p_j - p_i, v = v_i - v_j, r = r_i + r_j,
tau the time horizon, dt the simulation step):

* no overlap (|p| > r): the velocity obstacle is the cone of the disc of radius r about p,
  truncated by the disc of radius r / tau about p / tau.  w = v - p / tau.  If w points away
  from p and lies inside the cut-off angle (w . p < 0 and (w . p)^2 > r^2 |w|^2), v is
  closest to the cut-off circle: u = (r / tau - |w|) w / |w|, the line's direction is w / |w|
  turned by -90 degrees.  Otherwise v is closest to a leg: the left leg if det(p, w) > 0,
  else the right one, with leg = sqrt(|p|^2 - r^2); the direction is the leg's unit vector
  and u = (v . d) d - v;
* overlap (|p| <= r): the same with the cut-off circle of time dt (p / dt, r / dt), so that
  the pair separates within one step;
* the half-plane passes through v_i + responsibility u (responsibility 1/2: each agent takes
  half of the avoidance, the reciprocal rule) with direction d; a velocity x is allowed when
  det(d, point - x) <= 0 (x on the left of d).

New velocity: the allowed velocity of speed <= max_speed closest to the preferred one, by
RVO2's incremental 2-d linear program (linear_program_2: add the half-planes one by one,
re-optimising on the boundary line of a violated one with linear_program_1).  When the
half-planes have no common point within the speed disc, linear_program_3 returns the
velocity that minimises the largest violation (a 3-d LP solved as a sequence of 2-d ones
on the bisectors of the violated lines).  Neighbours: the other agents closer than
neighbor_dist (centre to centre, strictly), the max_neighbors nearest, nearest first.

Double precision throughout (RVO2 computes in single precision: trajectories diverge from
RVO2's after a few chaotic steps, the statistics do not).
"""

from __future__ import annotations

import math
from typing import List, Optional, Sequence, Tuple

import numpy as np

# RVO2's RVO_EPSILON: below this |det| two lines count as parallel.
PARALLEL_EPSILON = 1e-5
# Each agent takes half the avoidance (the reciprocal assumption of ORCA).
RECIPROCAL_RESPONSIBILITY = 0.5

Vec = Tuple[float, float]
Line = Tuple[float, float, float, float]  # point x, point y, direction x, direction y


def half_planes(rel_pos: np.ndarray, rel_vel: np.ndarray, combined_radius: np.ndarray,
                velocity: np.ndarray, time_horizon: float, dt: float,
                responsibility: float = RECIPROCAL_RESPONSIBILITY
                ) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return the ORCA half-planes (points, unit directions), one per neighbour.

    rel_pos = p_other - p_self and rel_vel = v_self - v_other have shape (..., 2),
    combined_radius shape (...), velocity (v_self) broadcasts against (..., 2).
    """
    px, py = rel_pos[..., 0], rel_pos[..., 1]
    dist_sq = px * px + py * py
    r = np.asarray(combined_radius, dtype=float)
    r_sq = r * r
    colliding = dist_sq <= r_sq
    # The cut-off disc: of time tau when apart, of one step when overlapping.
    inv_t = np.where(colliding, 1.0 / dt, 1.0 / time_horizon)
    w = rel_vel - inv_t[..., None] * rel_pos
    w_len_sq = np.sum(w * w, axis=-1)
    dot1 = np.sum(w * rel_pos, axis=-1)
    on_cutoff = colliding | ((dot1 < 0.0) & (dot1 * dot1 > r_sq * w_len_sq))
    w_len = np.sqrt(w_len_sq)
    safe_len = np.where(w_len > 0.0, w_len, 1.0)
    unit_w = w / safe_len[..., None]
    # w = 0 only when overlapping with v = p / dt exactly: push straight apart instead.
    apart = -rel_pos / np.sqrt(np.where(dist_sq > 0.0, dist_sq, 1.0))[..., None]
    apart = np.where((dist_sq > 0.0)[..., None], apart, np.array([1.0, 0.0]))
    unit_w = np.where((w_len > 0.0)[..., None], unit_w, apart)
    cut_dir = np.stack([unit_w[..., 1], -unit_w[..., 0]], axis=-1)
    cut_u = ((r * inv_t - w_len)[..., None]) * unit_w

    leg = np.sqrt(np.maximum(dist_sq - r_sq, 0.0))
    safe_d = np.where(dist_sq > 0.0, dist_sq, 1.0)
    left = np.stack([px * leg - py * r, px * r + py * leg], axis=-1) / safe_d[..., None]
    right = -np.stack([px * leg + py * r, -px * r + py * leg], axis=-1) / safe_d[..., None]
    is_left = (px * w[..., 1] - py * w[..., 0]) > 0.0
    leg_dir = np.where(is_left[..., None], left, right)
    leg_u = np.sum(rel_vel * leg_dir, axis=-1)[..., None] * leg_dir - rel_vel

    directions = np.where(on_cutoff[..., None], cut_dir, leg_dir)
    u = np.where(on_cutoff[..., None], cut_u, leg_u)
    points = velocity + responsibility * u
    return points, directions


def _det(ax: float, ay: float, bx: float, by: float) -> float:
    return ax * by - ay * bx


def linear_program_1(lines: Sequence[Line], line_no: int, radius: float, opt: Vec,
                     direction_opt: bool) -> Optional[Vec]:
    """
    Optimise on the boundary of line line_no, within the disc and lines[:line_no].

    Returns the best point of that boundary segment (closest to opt, or farthest along opt
    when direction_opt), or None when the segment is empty.
    """
    qx, qy, dx, dy = lines[line_no]
    dot = qx * dx + qy * dy
    disc = dot * dot + radius * radius - (qx * qx + qy * qy)
    if disc < 0.0:
        return None  # the speed disc misses this line altogether
    root = math.sqrt(disc)
    t_left, t_right = -dot - root, -dot + root
    for i in range(line_no):
        pix, piy, dix, diy = lines[i]
        denominator = _det(dx, dy, dix, diy)
        numerator = _det(dix, diy, qx - pix, qy - piy)
        if abs(denominator) <= PARALLEL_EPSILON:
            if numerator < 0.0:
                return None  # parallel and wholly on the forbidden side of line i
            continue
        t = numerator / denominator
        if denominator >= 0.0:
            t_right = min(t_right, t)  # line i bounds this one on the right
        else:
            t_left = max(t_left, t)
        if t_left > t_right:
            return None
    if direction_opt:
        t = t_right if opt[0] * dx + opt[1] * dy > 0.0 else t_left
    else:
        t = min(max(dx * (opt[0] - qx) + dy * (opt[1] - qy), t_left), t_right)
    return (qx + t * dx, qy + t * dy)


def linear_program_2(lines: Sequence[Line], radius: float, opt: Vec,
                     direction_opt: bool) -> Tuple[Vec, int]:
    """
    Return (the optimum over the disc and all lines, the index of the first failing line).

    The index is len(lines) when feasible; otherwise the result is the optimum over the
    lines before the failing one.  direction_opt: maximise along the unit vector opt.
    """
    ox, oy = opt
    if direction_opt:
        result = (ox * radius, oy * radius)
    elif ox * ox + oy * oy > radius * radius:
        norm = math.hypot(ox, oy)
        result = (ox / norm * radius, oy / norm * radius)
    else:
        result = (ox, oy)
    for i, (qx, qy, dx, dy) in enumerate(lines):
        if _det(dx, dy, qx - result[0], qy - result[1]) > 0.0:
            new = linear_program_1(lines, i, radius, opt, direction_opt)
            if new is None:
                return result, i
            result = new
    return result, len(lines)


def _bisector_lines(lines: Sequence[Line], i: int) -> List[Line]:
    """Return lines[j] (j < i) projected onto line i: where they are violated as much as i."""
    pix, piy, dix, diy = lines[i]
    projected = []
    for j in range(i):
        pjx, pjy, djx, djy = lines[j]
        determinant = _det(dix, diy, djx, djy)
        if abs(determinant) <= PARALLEL_EPSILON:
            if dix * djx + diy * djy > 0.0:
                continue  # same direction: line j adds nothing
            point = (0.5 * (pix + pjx), 0.5 * (piy + pjy))
        else:
            s = _det(djx, djy, pix - pjx, piy - pjy) / determinant
            point = (pix + s * dix, piy + s * diy)
        bx, by = djx - dix, djy - diy
        norm = math.hypot(bx, by)
        projected.append((point[0], point[1], bx / norm, by / norm))
    return projected


def linear_program_3(lines: Sequence[Line], begin: int, radius: float, result: Vec) -> Vec:
    """Return the velocity within the disc minimising the largest violation of the lines."""
    distance = 0.0
    for i in range(begin, len(lines)):
        pix, piy, dix, diy = lines[i]
        if _det(dix, diy, pix - result[0], piy - result[1]) > distance:
            projected = _bisector_lines(lines, i)
            new, fail = linear_program_2(projected, radius, (-diy, dix), True)
            if fail == len(projected):
                result = new  # else floating-point trouble: keep the current result
            distance = _det(dix, diy, pix - result[0], piy - result[1])
    return result


def solve_velocity(points: np.ndarray, directions: np.ndarray, max_speed: float,
                   pref_velocity: Sequence[float]) -> np.ndarray:
    """Return the ORCA velocity: linear_program_2, then linear_program_3 if infeasible."""
    lines = [tuple(row) for row in np.hstack([points, directions]).tolist()]
    opt = (float(pref_velocity[0]), float(pref_velocity[1]))
    result, fail = linear_program_2(lines, max_speed, opt, False)
    if fail < len(lines):
        result = linear_program_3(lines, fail, max_speed, result)
    return np.array(result)


def neighbours(dist_sq_row: np.ndarray, self_index: int, neighbor_dist: float,
               max_neighbors: int) -> np.ndarray:
    """Return the indices of the max_neighbors nearest agents closer than neighbor_dist."""
    order = np.argsort(dist_sq_row, kind='stable')
    order = order[(order != self_index) & (dist_sq_row[order] < neighbor_dist ** 2)]
    return order[:max_neighbors]


def orca_velocities(positions, velocities, radii, pref_velocities, max_speeds,
                    time_horizon: float, neighbor_dist: float, max_neighbors: int,
                    dt: float, responsibility: float = RECIPROCAL_RESPONSIBILITY,
                    agents: Optional[Sequence[int]] = None) -> np.ndarray:
    """
    Return the new ORCA velocities (len(agents), 2) of the agents (default: all).

    positions, velocities, pref_velocities: (N, 2); radii, max_speeds: (N,).  Every agent
    sees every other within neighbor_dist; each assumes the others take `responsibility`.
    """
    positions = np.asarray(positions, dtype=float).reshape(-1, 2)
    velocities = np.asarray(velocities, dtype=float).reshape(-1, 2)
    radii = np.broadcast_to(np.asarray(radii, dtype=float), positions.shape[:1])
    max_speeds = np.broadcast_to(np.asarray(max_speeds, dtype=float), positions.shape[:1])
    pref = np.asarray(pref_velocities, dtype=float).reshape(-1, 2)
    agents = range(len(positions)) if agents is None else agents
    rel_pos = positions[None, :, :] - positions[:, None, :]  # [i, j] = p_j - p_i
    rel_vel = velocities[:, None, :] - velocities[None, :, :]  # [i, j] = v_i - v_j
    points, directions = half_planes(rel_pos, rel_vel, radii[:, None] + radii[None, :],
                                     velocities[:, None, :], time_horizon, dt,
                                     responsibility)
    dist_sq = np.sum(rel_pos * rel_pos, axis=-1)
    out = np.empty((len(agents), 2))
    for k, i in enumerate(agents):
        near = neighbours(dist_sq[i], i, neighbor_dist, max_neighbors)
        out[k] = solve_velocity(points[i, near], directions[i, near], max_speeds[i], pref[i])
    return out
