# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The benchmark's yardstick: the exact shortest path, checked two independent ways."""

import math

import pytest

from apf_planner.sim.random_worlds import random_scenario
from apf_planner.sim.shortest_path import grid_shortest_path, visibility_shortest_path
from apf_planner.world.world import World


def test_around_one_disk_equals_the_closed_form():
    world = World.from_lists([0.0, 0.0], 10.0, [0.0], [0.0], [2.0])
    tangent = math.sqrt(5.0 ** 2 - 2.0 ** 2)
    arc = 2.0 * (math.pi - 2.0 * math.acos(2.0 / 5.0))
    assert visibility_shortest_path(world, [-5.0, 0.0], [5.0, 0.0]) == pytest.approx(
        2.0 * tangent + arc, rel=1e-12)


def test_a_clear_line_is_the_straight_distance():
    world = World.from_lists([0.0, 0.0], 10.0, [0.0], [5.0], [1.0])
    assert visibility_shortest_path(world, [-5.0, 0.0], [5.0, 0.0]) == pytest.approx(10.0)


@pytest.mark.parametrize('n,seed', [(5, 0), (20, 1), (50, 2)])
def test_the_grid_path_is_a_little_longer_than_the_exact_path(n, seed):
    scenario = random_scenario(n, seed)
    exact = visibility_shortest_path(scenario.world, scenario.start, scenario.goal)
    grid = grid_shortest_path(scenario.world, scenario.start, scenario.goal)
    assert exact <= grid * (1.0 + 1e-9)
    assert grid <= 1.04 * exact
