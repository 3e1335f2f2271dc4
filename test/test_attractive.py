# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""Attractive potentials (eqs 1, 2, 5, 6): values and gradients."""

import numpy as np
import pytest

from apf_planner.fields import attractive
from finite_differences import central_gradient

GOAL = np.array([6.5, 2.0])
POINTS = [(2.0, 8.0), (6.4, 1.8), (-9.0, -3.0), (6.5, 2.5)]


@pytest.mark.parametrize('q', POINTS)
def test_quadratic_gradient_matches_finite_differences(q):
    numeric = central_gradient(lambda p: attractive.quadratic_potential(p, GOAL, 0.5), q)
    np.testing.assert_allclose(attractive.quadratic_gradient(q, GOAL, 0.5), numeric,
                               rtol=1e-6, atol=1e-8)


@pytest.mark.parametrize('q', POINTS)
@pytest.mark.parametrize('switch_distance', [15.0, 3.0, 0.2])
def test_conic_quadratic_gradient_matches_finite_differences(q, switch_distance):
    numeric = central_gradient(lambda p: attractive.conic_quadratic_potential(
        p, GOAL, 0.5, switch_distance), q)
    np.testing.assert_allclose(
        attractive.conic_quadratic_gradient(q, GOAL, 0.5, switch_distance), numeric,
        rtol=1e-6, atol=1e-8)


def test_conic_quadratic_is_continuous_at_the_switch_distance():
    q_inside = GOAL + np.array([3.0 - 1e-9, 0.0])
    q_outside = GOAL + np.array([3.0 + 1e-9, 0.0])
    values = [attractive.conic_quadratic_potential(q, GOAL, 0.5, 3.0)
              for q in (q_inside, q_outside)]
    forces = [attractive.conic_quadratic_gradient(q, GOAL, 0.5, 3.0)
              for q in (q_inside, q_outside)]
    assert values[0] == pytest.approx(values[1], abs=1e-8)
    np.testing.assert_allclose(forces[0], forces[1], atol=1e-8)


def test_conic_force_saturates_at_gain_times_switch_distance():
    far = GOAL + np.array([60.0, 80.0])
    force = attractive.conic_quadratic_gradient(far, GOAL, 0.5, 3.0)
    assert np.hypot(*force) == pytest.approx(0.5 * 3.0)


def test_quadratic_force_grows_with_the_distance_to_the_goal():
    far = GOAL + np.array([60.0, 80.0])
    assert np.hypot(*attractive.quadratic_gradient(far, GOAL, 0.5)) == pytest.approx(50.0)


def test_gradients_broadcast_over_a_grid_of_points():
    grid = np.stack(np.meshgrid(np.linspace(-9, 9, 7), np.linspace(-9, 9, 5)), axis=-1)
    grad = attractive.conic_quadratic_gradient(grid, GOAL, 0.5, 4.0)
    assert grad.shape == (5, 7, 2)
    np.testing.assert_allclose(grad[2, 3], attractive.conic_quadratic_gradient(
        grid[2, 3], GOAL, 0.5, 4.0))
