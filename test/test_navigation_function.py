# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The Rimon-Koditschek navigation function (eq 11) and its gradient (eq 12, derived)."""

import numpy as np
import pytest

from apf_planner.fields import navigation_function as nf
from apf_planner.sim.random_worlds import random_scenario
from apf_planner.world.world import World
from finite_differences import central_gradient

WORLD = World.from_lists([0.0, 0.0], 10.0, [4.28, 5.30, 2.66, 7.38], [4.96, 6.35, 4.37, 3.76],
                         [0.8, 0.8, 0.8, 0.8])
GOAL = np.array([6.5, 2.0])
POINTS = [(2.0, 8.0), (3.4, 6.1), (6.4, 1.8), (-7.0, -6.0), (8.2, 3.0)]
# For k = 1000 the function is flat (phi = 1 to double precision) farther than about 1 m
# from the goal, so its gradient is checked within that range.
NEAR_GOAL = [(6.4, 1.8), (6.9, 2.3), (6.0, 1.5)]


@pytest.mark.parametrize('q', POINTS)
@pytest.mark.parametrize('k', [1.0, 3.0, 12.0])
def test_gradient_matches_finite_differences(q, k):
    numeric = central_gradient(lambda p: nf.navigation_function(p, GOAL, WORLD, k), q)
    np.testing.assert_allclose(nf.gradient(q, GOAL, WORLD, k), numeric, rtol=1e-5, atol=1e-8)


@pytest.mark.parametrize('q,k', [(q, k) for q in POINTS for k in (3.0, 12.0)]
                         + [(q, 1000.0) for q in NEAR_GOAL])
def test_log_gradient_matches_finite_differences(q, k):
    numeric = central_gradient(lambda p: nf.log_navigation_function(p, GOAL, WORLD, k), q)
    np.testing.assert_allclose(nf.log_gradient(q, GOAL, WORLD, k), numeric, rtol=1e-5,
                               atol=1e-9)


@pytest.mark.parametrize('q', POINTS)
def test_grad_log_beta_equals_the_product_rule_of_eq_12(q):
    """sum_i grad beta_i / beta_i == (sum_i grad beta_i prod_{j != i} beta_j) / beta."""
    q = np.asarray(q)
    betas = [WORLD.effective_radius ** 2 - np.sum((q - WORLD.center) ** 2)]
    grads = [-2.0 * (q - WORLD.center)]
    for c, r in zip(WORLD.obstacle_centers, WORLD.effective_radii):
        betas.append(np.sum((q - c) ** 2) - r ** 2)
        grads.append(2.0 * (q - c))
    beta = np.prod(betas)
    product_rule = sum(g * np.prod(betas[:i] + betas[i + 1:]) for i, g in enumerate(grads))
    np.testing.assert_allclose(nf.grad_log_beta(q, WORLD), product_rule / beta, rtol=1e-10)


@pytest.mark.parametrize('q,k', [(q, k) for q in POINTS for k in (3.0, 12.0)]
                         + [(q, 1000.0) for q in NEAR_GOAL])
def test_descent_direction_is_parallel_to_minus_the_gradient(q, k):
    direction = nf.descent_direction(q, GOAL, WORLD, k)
    grad_log = nf.log_gradient(q, GOAL, WORLD, k)
    cosine = -direction @ grad_log / (np.hypot(*direction) * np.hypot(*grad_log))
    assert cosine == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize('q', POINTS)
def test_descent_direction_at_k_1000_points_downhill_where_phi_is_flat(q):
    """
    Where phi = 1 - beta / (k d^2k) to double precision, descending phi means ascending
    log beta - 2k log d: the direction must agree with that gradient (never underflows)."""
    k = 1000.0

    def tail(p):
        return nf.log_beta(p, WORLD) - k * np.log(np.sum((p - GOAL) ** 2))

    direction = nf.descent_direction(q, GOAL, WORLD, k)
    uphill = central_gradient(tail, q)
    cosine = direction @ uphill / (np.hypot(*direction) * np.hypot(*uphill))
    assert cosine == pytest.approx(1.0, abs=1e-6)


def test_value_is_zero_at_the_goal():
    assert nf.navigation_function(GOAL, GOAL, WORLD, 3.0) == 0.0


@pytest.mark.parametrize('k', [3.0, 50.0])
def test_value_tends_to_one_on_every_boundary(k):
    on_obstacle = WORLD.obstacle_centers[1] + np.array([WORLD.effective_radii[1] + 1e-12, 0.0])
    on_boundary = np.array([0.0, -WORLD.radius + 1e-12])
    for q in (on_obstacle, on_boundary):
        assert nf.navigation_function(q, GOAL, WORLD, k) == pytest.approx(1.0, abs=1e-6)


def test_value_lies_in_the_unit_interval_on_free_space():
    rng = np.random.default_rng(3)
    samples = rng.uniform(-10, 10, size=(4000, 2))
    free = samples[[WORLD.is_free(q) for q in samples]]
    values = nf.navigation_function(free, GOAL, WORLD, 3.0)
    assert np.all((values >= 0.0) & (values <= 1.0))


def test_stays_finite_and_exact_for_a_thousand_obstacles_and_k_1000():
    scenario = random_scenario(1000, seed=1, radius_range=(0.05, 0.12), clearance=0.05,
                               endpoint_clearance=0.05)
    world, q, goal = scenario.world, scenario.start, scenario.goal
    beta_terms = np.sum((q - world.obstacle_centers) ** 2, axis=1) - world.effective_radii ** 2
    with np.errstate(over="ignore", under="ignore"):
        direct = np.prod(beta_terms)
    assert direct in (0.0, np.inf)  # the direct product of eq 11 breaks down
    for k in (3.0, 1000.0):
        assert np.isfinite(nf.log_navigation_function(q, goal, world, k))
        grad = nf.log_gradient(q, goal, world, k)
        numeric = central_gradient(lambda p: nf.log_navigation_function(p, goal, world, k), q)
        np.testing.assert_allclose(grad, numeric, rtol=1e-4, atol=1e-9)


def test_descent_direction_is_zero_at_the_goal():
    np.testing.assert_array_equal(nf.descent_direction(GOAL, GOAL, World.from_lists(
        [0.0, 0.0], 10.0), 3.0), [0.0, 0.0])
