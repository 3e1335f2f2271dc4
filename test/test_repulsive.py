# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""Repulsive potentials (eqs 3, 4, 7-10): values, gradients and the influence distance."""

import numpy as np
import pytest

from apf_planner.fields import repulsive
from finite_differences import central_gradient

CENTERS = np.array([[7.38, 3.76], [4.28, 4.96], [5.3, 6.35]])
RADII = np.array([0.8, 0.8, 0.8])
GOAL = np.array([6.5, 2.0])
ETA, D0, N = 1.0, 2.0, 2.0
# Points inside the influence distance of one, two and three obstacles, and outside all.
POINTS = [(6.4, 1.8), (4.5, 5.9), (3.3, 5.4), (5.2, 3.3), (-5.0, -5.0)]


@pytest.mark.parametrize('q', POINTS)
def test_khatib_gradient_matches_finite_differences(q):
    numeric = central_gradient(
        lambda p: repulsive.khatib_potential(p, CENTERS, RADII, ETA, D0), q)
    np.testing.assert_allclose(repulsive.khatib_gradient(q, CENTERS, RADII, ETA, D0), numeric,
                               rtol=1e-6, atol=1e-7)


@pytest.mark.parametrize('q', POINTS)
@pytest.mark.parametrize('exponent', [1.0, 2.0, 3.5])
def test_ge_cui_gradient_matches_finite_differences(q, exponent):
    numeric = central_gradient(
        lambda p: repulsive.ge_cui_potential(p, GOAL, CENTERS, RADII, ETA, D0, exponent), q)
    np.testing.assert_allclose(
        repulsive.ge_cui_gradient(q, GOAL, CENTERS, RADII, ETA, D0, exponent), numeric,
        rtol=1e-6, atol=1e-7)


def test_eq9_as_printed_is_not_the_gradient_of_eq7():
    """The paper's eq 9 divides by d^2(q, goal); the gradient of eq 7 needs rho^2."""
    q = np.array([6.4, 1.8])
    centre, radius = CENTERS[:1], RADII[:1]
    diff = q - centre[0]
    rho = np.hypot(*diff) - radius[0]
    d_goal = np.hypot(*(q - GOAL))
    n_or = diff / np.hypot(*diff)
    n_rg = (GOAL - q) / d_goal
    excess = 1.0 / rho - 1.0 / D0
    printed_f1 = ETA * excess * d_goal ** N / d_goal ** 2
    f2 = N / 2.0 * ETA * excess ** 2 * d_goal ** (N - 1.0)
    printed_force = printed_f1 * n_or + f2 * n_rg
    numeric_force = -central_gradient(
        lambda p: repulsive.ge_cui_potential(p, GOAL, centre, radius, ETA, D0, N), q)
    corrected_force = (ETA * excess * d_goal ** N / rho ** 2) * n_or + f2 * n_rg
    np.testing.assert_allclose(corrected_force, numeric_force, rtol=1e-6)
    assert np.hypot(*(printed_force - numeric_force)) > 0.1 * np.hypot(*numeric_force)


def test_no_repulsion_beyond_the_influence_distance():
    q = np.array([-5.0, -5.0])
    assert repulsive.khatib_potential(q, CENTERS, RADII, ETA, D0) == 0.0
    np.testing.assert_array_equal(repulsive.khatib_gradient(q, CENTERS, RADII, ETA, D0),
                                  [0.0, 0.0])
    np.testing.assert_array_equal(
        repulsive.ge_cui_gradient(q, GOAL, CENTERS, RADII, ETA, D0, N), [0.0, 0.0])


def test_repulsion_is_continuous_at_the_influence_distance():
    edge = CENTERS[0] + np.array([0.0, RADII[0] + D0])
    inside = repulsive.khatib_potential(edge - [0.0, 1e-7], CENTERS[:1], RADII[:1], ETA, D0)
    assert inside == pytest.approx(0.0, abs=1e-12)


def test_traditional_repulsion_points_away_from_the_obstacle():
    q = CENTERS[0] + np.array([0.0, -1.0])
    force = -repulsive.khatib_gradient(q, CENTERS[:1], RADII[:1], ETA, D0)
    assert force[1] < 0.0 and abs(force[0]) < 1e-12


def test_improved_repulsion_vanishes_at_the_goal():
    """The d^n(q, goal) factor: the goal near an obstacle is an equilibrium (GNRON fixed)."""
    np.testing.assert_allclose(
        repulsive.ge_cui_gradient(GOAL, GOAL, CENTERS, RADII, ETA, D0, N), [0.0, 0.0],
        atol=1e-15)
    assert repulsive.ge_cui_potential(GOAL, GOAL, CENTERS, RADII, ETA, D0, N) == 0.0


def test_traditional_repulsion_does_not_vanish_at_a_goal_near_an_obstacle():
    force = -repulsive.khatib_gradient(GOAL, CENTERS, RADII, ETA, D0)
    assert np.hypot(*force) > 0.1


def test_values_stay_finite_on_contact():
    contact = CENTERS[0] + np.array([RADII[0], 0.0])
    assert np.all(np.isfinite(repulsive.khatib_gradient(contact, CENTERS, RADII, ETA, D0)))
    assert np.all(np.isfinite(
        repulsive.ge_cui_gradient(contact, GOAL, CENTERS, RADII, ETA, D0, N)))
