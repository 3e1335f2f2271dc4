# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The grid world (world/grid_world.py): its clearance bounds, its edge, its checks."""

import math

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from apf_planner.robot.rollout import Rollout
from apf_planner.sim.grid_clearance import SquareIndex
from apf_planner.world.grid_belief import HALF_DIAGONAL
from apf_planner.world.grid_world import GridWorld, rasterize, real_free_space
from apf_planner.world.occupancy import OccupancyGrid
from apf_planner.world.world import InvalidWorldError, World

RES = 0.05


def boxes(seed: int, size: int = 60) -> np.ndarray:
    """Return int8 cells: a few random occupied boxes in a free square, one thick."""
    rng = np.random.default_rng(seed)
    data = np.zeros((size, size), dtype=np.int8)
    for _ in range(4):
        r, c = rng.integers(0, size - 8, 2)
        h, w = rng.integers(1, 8, 2)
        data[r:r + h, c:c + w] = 100
    data[40:55, 5:20] = 100          # a thick block: points deep inside are far from its edge
    return data


@settings(derandomize=True, max_examples=30, deadline=None)
@given(st.integers(0, 10 ** 6), st.sampled_from([0.0, 0.1, 0.22]))
def test_the_clearance_is_a_lower_bound_at_most_half_a_cell_diagonal_pessimistic(seed, radius):
    data = boxes(seed)
    world = GridWorld(OccupancyGrid(data, RES, (-1.0, 0.5)), radius, bounded=False)
    points = np.random.default_rng(seed).uniform((-1.0, 0.5), (-1.0 + 3.0, 0.5 + 3.0),
                                                 (200, 2))
    exact = SquareIndex(data >= 65, RES, (-1.0, 0.5)).distance(points) - radius
    found = np.array([world.clearance(p) for p in points])
    assert np.all(found <= exact + 1e-12)
    assert np.all(found >= exact - HALF_DIAGONAL * RES - 1e-12)
    assert np.allclose(world.free_space.clearances(points), found)


def test_a_point_deep_inside_a_thick_block_touches_it():
    world = GridWorld(OccupancyGrid(boxes(0), RES, (0.0, 0.0)), 0.2, bounded=False)
    deep = (12.5 * RES, 47.5 * RES)   # 7 cells from the block's edge
    assert world.clearance(deep) < 0.0
    with pytest.raises(InvalidWorldError, match='start .* occupied cell'):
        world.check_free('start', deep)


def test_a_bounded_world_is_walled_at_its_edge_and_an_unbounded_one_is_not():
    grid = OccupancyGrid(np.zeros((40, 40), dtype=np.int8), RES, (0.0, 0.0))
    bounded, unbounded = GridWorld(grid, 0.2), GridWorld(grid, 0.2, bounded=False)
    near_edge = (0.1, 1.0)
    assert bounded.clearance(near_edge) <= 0.1 - 0.2
    assert math.isinf(unbounded.clearance(near_edge))
    assert not bounded.free[:, 0].any() and unbounded.free.all()
    with pytest.raises(InvalidWorldError, match='goal .* outside the map'):
        bounded.check_free('goal', (2.5, 1.0))
    assert bounded.check_free('goal', (1.0, 1.0)).tolist() == [1.0, 1.0]


def test_the_free_cells_are_those_whose_centre_the_body_clears():
    world = GridWorld(OccupancyGrid(boxes(3), RES, (0.0, 0.0)), 0.12)
    rows, cols = np.indices(world.free.shape)
    centres = np.stack([(cols.ravel() + 0.5) * RES, (rows.ravel() + 0.5) * RES], axis=1)
    clear = world.free_space.clearances(centres).reshape(world.free.shape) > 0.0
    assert np.array_equal(clear, world.free)


def test_unknown_cells_are_free_unless_asked_otherwise():
    data = np.full((30, 30), -1, dtype=np.int8)
    optimistic = GridWorld(OccupancyGrid(data, RES, (0.0, 0.0)), 0.1, bounded=False)
    cautious = GridWorld(OccupancyGrid(data, RES, (0.0, 0.0)), 0.1, unknown_is_free=False,
                         bounded=False)
    assert optimistic.is_free((0.7, 0.7)) and not cautious.is_free((0.7, 0.7))


def test_a_rasterised_sphere_world_holds_every_disk_and_the_boundary():
    world = World.from_lists([0.0, 0.0], 3.0, [1.0, -1.2], [0.5, 0.3], [0.4, 0.6], 0.1)
    grid_world = GridWorld(rasterize(world, RES), 0.1)
    points = np.random.default_rng(1).uniform(-3.2, 3.2, (2000, 2))
    for point in points:   # free in the grid: free in the sphere world, and no clearer
        if grid_world.clearance(point) > 0.0:
            assert grid_world.clearance(point) <= world.clearance(point) + 1e-12


def test_the_rollout_checks_its_steps_against_the_grid_world_by_default():
    grid = OccupancyGrid(boxes(5), RES, (0.0, 0.0))
    world = GridWorld(grid, 0.1)
    assert real_free_space(world) is world.free_space
    from apf_planner.config.planner_config import PlannerConfig
    from apf_planner.config.table import default_values
    from apf_planner.robot.plant import Pose2D
    config = PlannerConfig.from_parameters({**default_values(), 'robot_radius': 0.1})
    start, goal = (0.3, 0.3), (2.7, 0.3)
    rollout = Rollout(config, world, goal, Pose2D(*start))
    assert rollout.free_space is world.free_space


@settings(max_examples=60, deadline=None)
@given(cx=st.floats(-1.0, 3.0), cy=st.floats(-1.0, 3.0), r=st.floats(0.0, 1.0),
       res=st.sampled_from([0.05, 0.1, 0.25]))
def test_every_cell_whose_square_meets_a_disk_is_occupied_by_with_disks(cx, cy, r, res):
    """with_disks is conservative: the exact square-disk test never finds a free cell."""
    from apf_planner.world.grid_world import with_disks
    from apf_planner.world.occupancy import FREE, OCCUPIED, OccupancyGrid
    grid = OccupancyGrid(np.full((20, 24), FREE, np.int8), res, (0.0, 0.0))
    burnt = with_disks(grid, [[cx, cy]], [r])
    rows, cols = np.mgrid[0:20, 0:24]
    x0, y0 = cols * res, rows * res
    nearest_x = np.clip(cx, x0, x0 + res)
    nearest_y = np.clip(cy, y0, y0 + res)
    meets = np.hypot(nearest_x - cx, nearest_y - cy) <= r
    assert np.all(burnt.data[meets] == OCCUPIED)
    assert np.all(grid.data == FREE)  # the input is not changed


def test_a_disk_of_radius_0_on_a_cell_corner_occupies_every_cell_it_touches():
    """The corner case Hypothesis found: centres exactly half a diagonal away round either way."""
    from apf_planner.world.grid_world import with_disks
    from apf_planner.world.occupancy import FREE, OCCUPIED, OccupancyGrid
    grid = OccupancyGrid(np.full((20, 24), FREE, np.int8), 0.05, (0.0, 0.0))
    burnt = with_disks(grid, [[1.0, 0.0]], [0.0])
    assert burnt.data[0, 19] == OCCUPIED and burnt.data[0, 20] == OCCUPIED
