# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The control loop's single-point kernels equal the reference (broadcasting) fields."""

import dataclasses

import numpy as np
import pytest

from apf_planner.fields import navigation_function
from apf_planner.fields import potential_field
from apf_planner.fields.kernels import FieldKernel
from apf_planner.config.planner_config import PlannerConfig
from apf_planner.sim.random_worlds import random_scenario
from apf_planner.world.world import World

SCENARIO = random_scenario(30, seed=4)
WORLD, GOAL = SCENARIO.world, SCENARIO.goal
RNG = np.random.default_rng(0)
POINTS = [p for p in RNG.uniform(-9.5, 9.5, size=(300, 2)) if WORLD.clearance(p) > 0][:60]
DEFAULT_GAINS = PlannerConfig.from_parameters({}).gains
GAINS = [DEFAULT_GAINS,
         dataclasses.replace(DEFAULT_GAINS, goal_switch_distance=3.0, repulsive_exponent=3.0)]


@pytest.mark.parametrize('gains', GAINS)
@pytest.mark.parametrize('traditional', [True, False])
def test_apf_kernel_equals_the_reference_gradient(gains, traditional):
    kernel = FieldKernel(WORLD, GOAL, gains, traditional)
    reference = (potential_field.traditional_gradient if traditional
                 else potential_field.improved_gradient)
    for q in POINTS:
        gx, gy, clearance = kernel.apf_gradient(*q)
        np.testing.assert_allclose([gx, gy], reference(q, GOAL, WORLD, gains), rtol=1e-9,
                                   atol=1e-12)
        assert clearance == pytest.approx(WORLD.clearance(q), abs=1e-12)


@pytest.mark.parametrize('k', [3.0, 200.0, 5000.0])
def test_navigation_kernel_equals_the_reference_descent_direction(k):
    kernel = FieldKernel(WORLD, GOAL, DEFAULT_GAINS, False)
    for q in POINTS:
        ux, uy, _ = kernel.navigation_descent(*q, k)
        np.testing.assert_allclose(
            [ux, uy], navigation_function.descent_direction(q, GOAL, WORLD, k), rtol=1e-9,
            atol=1e-12)


def test_kernels_work_without_obstacles():
    world = World.from_lists([0.0, 0.0], 10.0)
    kernel = FieldKernel(world, np.array([1.0, 2.0]), DEFAULT_GAINS, False)
    gx, gy, clearance = kernel.apf_gradient(0.0, 0.0)
    assert (gx, gy, clearance) == pytest.approx((-0.5, -1.0, 10.0))
    assert kernel.navigation_descent(1.0, 2.0, 3.0)[:2] == (0.0, 0.0)
