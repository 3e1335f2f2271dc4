# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
ORCA (apf_planner/orca.py): its half-planes, its linear programs and agents that use them.

The half-plane's boundary point is the relative velocity that just touches within the time
horizon (one step when overlapping); the current velocity is forbidden exactly when it
collides within the horizon; the 2-d LP returns the allowed velocity closest to the
preferred one and the 3-d LP the least-violating one (both checked against scipy's SLSQP);
an agent alone keeps its preferred velocity; head-on pairs and random crossings of up to 5
agents never overlap; the neighbour rules (distance, count) hold.
"""

import math

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest
from scipy.optimize import minimize

from apf_planner.sim.orca import (half_planes, linear_program_2, neighbours, orca_velocities,
                                  solve_velocity)

TAU, DT = 5.0, 0.25  # CrowdNav's ORCA time horizon and step
coord = st.floats(-4.0, 4.0, allow_nan=False)


def closest_within(p, q, horizon):
    """Return min over t in [0, horizon] of |p - q t| (relative position p, velocity q)."""
    qq = float(q @ q)
    t = 0.0 if qq == 0.0 else min(max(float(p @ q) / qq, 0.0), horizon)
    return float(np.linalg.norm(p - q * t))


def violation(points, directions, x):
    """Return how far x is on the forbidden side of each line (> 0: violated)."""
    rel = points - x
    return directions[:, 0] * rel[:, 1] - directions[:, 1] * rel[:, 0]


@settings(max_examples=200, deadline=None)
@given(coord, coord, coord, coord, st.floats(0.2, 1.0))
def test_boundary_point_just_touches_within_the_horizon(px, py, vx, vy, r):
    """Responsibility 1, other at rest: the line's point is a touching relative velocity."""
    p, v = np.array([px, py]), np.array([vx, vy])
    if abs(np.linalg.norm(p) - r) < 1e-3:
        return  # grazing start: the two cases meet
    if np.linalg.norm(p) < 1e-6:
        return  # coincident centres: no way apart is defined (RVO2 divides by |w| too)
    point, _ = half_planes(p, v, np.array(r), v, TAU, DT, responsibility=1.0)
    if np.linalg.norm(p) > r:
        assert closest_within(p, point, TAU) == pytest.approx(r, abs=1e-7)
    else:  # overlapping: apart by exactly r after one step
        assert np.linalg.norm(p - point * DT) == pytest.approx(r, abs=1e-7)


@settings(max_examples=200, deadline=None)
@given(coord, coord, coord, coord, st.floats(0.2, 1.0))
def test_current_velocity_is_forbidden_iff_it_collides_within_the_horizon(px, py, vx, vy, r):
    """The half-plane (responsibility 1) cuts off v exactly when v hits within tau."""
    p, v = np.array([px, py]), np.array([vx, vy])
    gap = closest_within(p, v, TAU) - r
    if np.linalg.norm(p) <= r + 1e-3 or abs(gap) < 1e-6:
        return
    point, direction = half_planes(p, v, np.array(r), v, TAU, DT, responsibility=1.0)
    forbidden = violation(point[None], direction[None], v)[0] > 0.0
    assert forbidden == (gap < 0.0)


def random_lines(rng, count, inside):
    """Return count random lines all allowing the point `inside` (by a positive margin)."""
    angles = rng.uniform(0.0, 2.0 * math.pi, count)
    directions = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    normals = np.stack([directions[:, 1], -directions[:, 0]], axis=1)  # to the forbidden side
    points = inside + normals * rng.uniform(0.05, 1.5, (count, 1))
    return points, directions


def slsqp_closest(points, directions, radius, pref):
    """Return the closest point to pref in the disc and all half-planes (scipy)."""
    cons = [{'type': 'ineq', 'fun': lambda x: -violation(points, directions, x)},
            {'type': 'ineq', 'fun': lambda x: radius ** 2 - x @ x}]
    best = minimize(lambda x: np.sum((x - pref) ** 2), np.zeros(2), constraints=cons,
                    method='SLSQP', options={'ftol': 1e-12, 'maxiter': 500})
    return best.x


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10 ** 6), st.integers(1, 8))
def test_lp2_returns_the_closest_allowed_velocity_when_feasible(seed, count):
    """Feasible lines: the result satisfies them all, and no allowed point is closer."""
    rng = np.random.default_rng(seed)
    radius = 1.0
    inside = rng.uniform(-0.5, 0.5, 2)
    points, directions = random_lines(rng, count, inside)
    pref = rng.uniform(-2.0, 2.0, 2)
    lines = [tuple(r) for r in np.hstack([points, directions]).tolist()]
    result, fail = linear_program_2(lines, radius, tuple(pref), False)
    result = np.array(result)
    assert fail == count
    assert np.all(violation(points, directions, result) <= 1e-9)
    assert np.linalg.norm(result) <= radius + 1e-9
    reference = slsqp_closest(points, directions, radius, pref)
    assert np.linalg.norm(result - pref) <= np.linalg.norm(reference - pref) + 1e-6


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10 ** 6), st.integers(2, 6))
def test_lp3_minimises_the_largest_violation_when_infeasible(seed, count):
    """Lines with no common point in the disc: the worst violation is as small as can be."""
    rng = np.random.default_rng(seed)
    radius = 1.0
    angles = rng.uniform(0.0, 2.0 * math.pi, count)
    directions = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    normals = np.stack([directions[:, 1], -directions[:, 0]], axis=1)
    points = -normals * rng.uniform(1.2, 2.0, (count, 1))  # each forbids the whole disc
    lines = [tuple(r) for r in np.hstack([points, directions]).tolist()]
    assert linear_program_2(lines, radius, (0.3, 0.1), False)[1] < count  # infeasible
    result = solve_velocity(points, directions, radius, (0.3, 0.1))
    assert np.linalg.norm(result) <= radius + 1e-9
    cons = [{'type': 'ineq', 'fun': lambda z: z[2] - violation(points, directions, z[:2])},
            {'type': 'ineq', 'fun': lambda z: radius ** 2 - z[:2] @ z[:2]}]
    best = minimize(lambda z: z[2], np.array([0.0, 0.0, 10.0]), constraints=cons,
                    method='SLSQP', options={'ftol': 1e-12, 'maxiter': 500})
    assert np.max(violation(points, directions, result)) <= best.x[2] + 1e-6


@pytest.mark.parametrize('upper, feasible', [(0.2, False), (0.8, True)])
def test_lp2_with_opposite_parallel_lines(upper, feasible):
    """y >= 0.5 and y <= upper: no common point below 0.5, else the strip's nearest point."""
    lines = [(0.0, 0.5, 1.0, 0.0), (0.0, upper, -1.0, 0.0)]
    result, fail = linear_program_2(lines, 1.0, (0.0, 0.0), False)
    assert fail == (2 if feasible else 1)
    assert result == pytest.approx((0.0, 0.5))


@settings(max_examples=50, deadline=None)
@given(coord, coord, st.floats(-3.0, 3.0), st.floats(-3.0, 3.0), st.floats(0.3, 2.0))
def test_an_agent_alone_moves_at_its_preferred_velocity(px, py, ux, uy, max_speed):
    """No neighbour: the preferred velocity, cut to max_speed when faster."""
    pref = np.array([ux, uy])
    v = orca_velocities([[px, py]], [[0.0, 0.0]], [0.3], [pref], [max_speed],
                        TAU, 10.0, 10, DT)[0]
    speed = np.linalg.norm(pref)
    expected = pref if speed <= max_speed else pref / speed * max_speed
    assert v == pytest.approx(expected, abs=1e-12)


def simulate(positions, goals, radius, steps, dt=DT, velocities=None):
    """Run ORCA agents to their goals; return (final positions, min swept gap)."""
    p = np.array(positions, dtype=float)
    v = np.zeros_like(p) if velocities is None else np.array(velocities, dtype=float)
    n = len(p)
    gap = math.inf
    for _ in range(steps):
        pref = np.asarray(goals) - p
        norm = np.linalg.norm(pref, axis=1, keepdims=True)
        pref = np.where(norm > 1.0, pref / np.maximum(norm, 1e-12), pref)
        new = orca_velocities(p, v, np.full(n, radius), pref, np.ones(n), TAU, 10.0, 10, dt)
        for i in range(n):
            for j in range(i + 1, n):
                gap = min(gap, closest_within(p[j] - p[i], -(new[j] - new[i]), dt) - 2 * radius)
        p, v = p + new * dt, new
    return p, gap


@pytest.mark.parametrize('offset, speed', [(0.0, 1.0), (0.05, 0.0)])
def test_two_agents_head_on_avoid_each_other(offset, speed):
    """Head-on (on one line already moving, or 5 cm apart from rest): pass, reach goals."""
    starts, goals = [(-3.0, 0.0), (3.0, offset)], [(3.0, 0.0), (-3.0, offset)]
    final, gap = simulate(starts, goals, 0.3, steps=60,
                          velocities=[(speed, 0.0), (-speed, 0.0)])
    assert gap >= -1e-9
    assert np.linalg.norm(final - np.array(goals), axis=1) == pytest.approx([0, 0], abs=0.05)


def test_exactly_symmetric_head_on_from_rest_stops_without_touching():
    """ORCA's known symmetric deadlock (no perturbation, as CrowdNav): they stop, apart."""
    starts, goals = [(-3.0, 0.0), (3.0, 0.0)], [(3.0, 0.0), (-3.0, 0.0)]
    final, gap = simulate(starts, goals, 0.3, steps=60)
    assert gap >= 0.0
    assert final[:, 1] == pytest.approx([0.0, 0.0], abs=1e-12)
    assert np.all(np.abs(final[:, 0]) < 3.0)  # neither got past the other


@settings(max_examples=25, deadline=None)
@given(st.integers(2, 5), st.integers(0, 10 ** 6), st.floats(1.5, 4.0))
def test_no_collision_among_orca_agents_in_random_crossings(n, seed, circle):
    """Agents on a noisy circle crossing to the antipodes: no overlap along any step."""
    rng = np.random.default_rng(seed)
    angles = rng.uniform(0.0, 2.0 * math.pi, n)
    starts = np.stack([np.cos(angles), np.sin(angles)], axis=1) * circle
    starts += rng.uniform(-0.3, 0.3, (n, 2))
    d = np.linalg.norm(starts[:, None] - starts[None], axis=-1) + 9.0 * np.eye(n)
    if d.min() < 0.61:
        return  # overlapping start: outside the property
    _, gap = simulate(starts, -starts, 0.3, steps=60)
    assert gap >= -1e-9


def test_overlapping_agents_separate_in_one_step():
    """The overlap case: two agents at rest, 0.4 m apart (radii 0.3), touch after one step."""
    p = np.array([[0.0, 0.0], [0.4, 0.0]])
    v = orca_velocities(p, np.zeros((2, 2)), [0.3, 0.3], np.zeros((2, 2)), [2.0, 2.0],
                        TAU, 10.0, 10, DT)
    assert np.linalg.norm((p[1] + v[1] * DT) - (p[0] + v[0] * DT)) >= 0.6 - 1e-9
    assert v[0] == pytest.approx(-v[1])  # each takes half


def test_neighbours_are_the_nearest_within_the_distance():
    """Strictly closer than neighbor_dist, the max_neighbors nearest, nearest first."""
    dist_sq = np.array([0.0, 9.0, 1.0, 4.0, 100.0])
    assert neighbours(dist_sq, 0, 10.0, 10).tolist() == [2, 3, 1]
    assert neighbours(dist_sq, 0, 10.0, 2).tolist() == [2, 3]
    assert neighbours(dist_sq, 0, 2.0, 10).tolist() == [2]  # 4 m^2 is not < (2 m)^2


def test_an_agent_beyond_the_neighbour_distance_is_ignored():
    """A collision course with an agent farther than neighbor_dist is not avoided."""
    p = [[0.0, 0.0], [6.0, 0.0]]
    v = [[1.0, 0.0], [-1.0, 0.0]]
    near = orca_velocities(p, v, [0.3, 0.3], v, [1.0, 1.0], TAU, 10.0, 10, DT)[0]
    far = orca_velocities(p, v, [0.3, 0.3], v, [1.0, 1.0], TAU, 5.0, 10, DT)[0]
    assert far == pytest.approx([1.0, 0.0])
    assert not np.allclose(near, [1.0, 0.0])


def test_solve_velocity_without_lines_is_the_capped_preference():
    """No half-plane: the preferred velocity projected on the speed disc."""
    v = solve_velocity(np.zeros((0, 2)), np.zeros((0, 2)), 1.0, (3.0, 4.0))
    assert v == pytest.approx([0.6, 0.8])
