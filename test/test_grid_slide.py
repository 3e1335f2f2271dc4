# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The hybrid's grid slide rule: a descent into a surface is slid along it, not held still."""

import math

import numpy as np
import pytest

from apf_planner.config.planner_config import PlannerConfig
from apf_planner.config.table import default_values
from apf_planner.planner.hybrid import HybridPlanner
from apf_planner.sim import u_traps
from apf_planner.world.occupancy import FREE, OCCUPIED, OccupancyGrid
from benchmarks import pockets

RES = 0.05


def grid_planner():
    """Return a planner in a 4 x 4 m walled room (0.2 m walls), radius 0.2 m, goal at (3, 3)."""
    values = default_values()
    values.update({'robot_radius': 0.2, 'navigation.function': 'grid'})
    config = PlannerConfig.from_parameters(values)
    data = np.full((80, 80), FREE, dtype=np.int8)
    data[:4], data[-4:], data[:, :4], data[:, -4:] = OCCUPIED, OCCUPIED, OCCUPIED, OCCUPIED
    world = config.grid_world(OccupancyGrid(data, RES, (0.0, 0.0)))
    return HybridPlanner(config, world, (3.0, 3.0)), world


def surface(clearance, x: float) -> float:
    """Return a y above the wall y = 0.2 where the clearance is in (0, 1e-9] (bisection)."""
    low, high = 0.2, 1.0                       # clearance(low) <= 0 < clearance(high)
    while clearance(x, high) > 1e-9:
        middle = 0.5 * (low + high)
        low, high = (middle, high) if clearance(x, middle) <= 0.0 else (low, middle)
    return high


def test_a_step_into_a_wall_from_its_surface_slides_along_it():
    planner, world = grid_planner()
    clearance = planner._kernel.clearance      # the planner's own (the safe step's)
    # A point on the surface of the wall y = 0.2 (clearance just above 0) and a unit
    # direction into the wall at 77 degrees to it: every halving is refused.
    x, y = 2.0, surface(clearance, 2.0)
    direction = (-0.23, -math.sqrt(1.0 - 0.23 ** 2))
    step = planner._safe_step(x, y, direction, 0.05, float(clearance(x, y)))
    assert np.hypot(*step) > 0.01              # it moves along the wall (-x) and off it
    assert step[0] < 0.0 and step[1] > 0.0
    assert math.isclose(step[1], -step[0], rel_tol=0.1)     # at 45 degrees (SLIDE_OUT 1)
    assert clearance(x + step[0], y + step[1]) > clearance(x, y)


def test_a_step_straight_into_a_wall_is_held():
    planner, world = grid_planner()
    clearance = planner._kernel.clearance      # the planner's own (the safe step's)
    x, y = 2.0, surface(clearance, 2.0)
    step = planner._safe_step(x, y, (0.0, -1.0), 0.05, float(clearance(x, y)))
    assert np.hypot(*step) < 1e-3             # head-on: nothing along the wall to slide


@pytest.mark.parametrize('seed, name', [(2, 'r2_13'), (1, 'r1_32')])
def test_held_out_u_worlds_of_the_slide_rule_differential_reach_their_goal(seed, name):
    # benchmarks/results/pockets_random_grid_seed2.md: the plan's head descended the field
    # onto an arm's surface where the descent points into it; every step was refused and
    # the stalls used up k_max in 3 ticks.  Slid along the arm it goes round.  r1_32 (seed
    # 1): slid exactly along a surface, the differential body could not follow (lag).
    cases = u_traps.random_cases(60, seed)
    case = next(c for c in cases if c.name == name)
    run = pockets.run(case, np.array(case.start), np.array(case.goal), 'differential',
                      function='grid', held=cases.index(case))
    assert run['state'] == 'reached', run['reason'][-120:]
    assert run['clearance'] > 0.0
