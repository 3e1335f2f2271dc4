# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The grid navigation function: one minimum at the goal in U traps, corridors, rooms, boxes."""

import functools

from finite_differences import central_gradient
from grid_worlds import (boxes, build, cell_centres, descend, exact_clearance, GENERATORS,
                         random_goal, RESOLUTION, STEP_CELLS, walled)
from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from apf_planner.world.grid_belief import clearance_field
from apf_planner.fields.grid_navigation import GridNavigationFunction

#: Seeded worlds for the descents from every cell (seconds each, so a fixed list shared by
#: the three tests through the cache): kind, seed, robot radius (m), connectivity.
CASES = [(kind, seed, (0.0, 0.05, 0.1)[seed % 3], (8, 16)[seed % 2])
         for kind in sorted(GENERATORS) for seed in range(6)]
#: Every other world, for the cheap properties.
WORLDS = st.tuples(st.sampled_from(sorted(GENERATORS)), st.integers(0, 10 ** 6),
                   st.sampled_from([0.0, 0.05, 0.1]), st.sampled_from([8, 16]))


@functools.lru_cache(maxsize=None)
def world(kind: str, seed: int, robot_radius: float):
    """Return (obstacles, goal) of one generated world."""
    rng = np.random.default_rng(seed)
    occupied = GENERATORS[kind](rng)
    _, free = clearance_field(occupied, RESOLUTION, robot_radius)
    return occupied, random_goal(rng, free)


@functools.lru_cache(maxsize=None)
def descent_summary(kind: str, seed: int, robot_radius: float, connectivity: int):
    """Descend from every reachable cell centre; return what the property tests check."""
    occupied, goal = world(kind, seed, robot_radius)
    field = build(occupied, goal, robot_radius, connectivity=connectivity)
    starts = cell_centres(np.isfinite(field.cost_to_go))
    _, reached, path, values = descend(field, starts)
    far = np.hypot(*(path - goal).transpose(2, 0, 1)) > 2.0 * RESOLUTION  # off the approach
    # A straight step of h cells in a bilinear cell of twist d = f11 - f10 - f01 + f00
    # changes F by h grad F . e + h^2 d e_x e_y: a descent step may rise by |d| h^2 / 2 at
    # most (near a cell's saddle); a first-order rise (a kink crossed) is a fault.
    f = field._f
    twist = np.abs(f[1:, 1:] - f[1:, :-1] - f[:-1, 1:] + f[:-1, :-1])
    cells = np.floor(path[:-1] / RESOLUTION - 0.5).astype(int)
    rows = cells[..., 1].clip(0, twist.shape[0] - 1)
    cols = cells[..., 0].clip(0, twist.shape[1] - 1)
    allowed = 0.5 * twist[rows, cols] * STEP_CELLS ** 2 + 1e-12
    rise = (np.diff(values, axis=0) - allowed)[far[:-1]]
    clearance = exact_clearance(path[::3].reshape(-1, 2), occupied)
    return {'starts': len(starts), 'stuck': starts[~reached], 'max_rise': rise.max(initial=0.0),
            'min_clearance': clearance.min(), 'free_cells': int(np.isfinite(
                field.cost_to_go).sum())}


@pytest.mark.parametrize('case', CASES)
def test_from_every_reachable_cell_the_descent_reaches_the_goal(case):
    summary = descent_summary(*case)
    assert summary['starts'] > 100
    assert len(summary['stuck']) == 0, summary['stuck'][:5]


@pytest.mark.parametrize('case', CASES)
def test_the_descent_never_climbs_the_field_beyond_a_steps_curvature(case):
    assert descent_summary(*case)['max_rise'] <= 0.0


@pytest.mark.parametrize('case', CASES)
def test_a_descent_that_starts_free_keeps_its_clearance_above_the_robot_radius(case):
    kind, seed, robot_radius, connectivity = case
    assert descent_summary(*case)['min_clearance'] > robot_radius


@settings(derandomize=True, max_examples=40, deadline=None)
@given(WORLDS, st.sampled_from([(0.3, 2.0), (0.3, 10.0), (0.1, 4.0)]))
def test_every_reachable_cell_but_a_seed_has_a_lower_axis_neighbour(case, wall_cost):
    # Rule 3: the bilinear interpolant then has its minima at the seeds only.  Steep wall
    # costs too (rule 1's max over a move's cells is what makes it hold for any).
    kind, seed, robot_radius, connectivity = case
    occupied, goal = world(kind, seed, robot_radius)
    field = build(occupied, goal, robot_radius, connectivity=connectivity,
                  wall_cost_distance=wall_cost[0], wall_cost_gain=wall_cost[1])
    f = np.pad(field._f, 1, constant_values=np.inf)
    lowest = np.minimum.reduce([f[:-2, 1:-1], f[2:, 1:-1], f[1:-1, :-2], f[1:-1, 2:]])
    reachable = np.isfinite(field.cost_to_go)
    seeds = np.zeros_like(reachable)
    seeds[tuple(field.seed_cells.T)] = True
    assert np.all(lowest[reachable & ~seeds] < field.cost_to_go[reachable & ~seeds])


@pytest.mark.parametrize('width', [11, 12])
@pytest.mark.parametrize('connectivity', [8, 16])
def test_a_symmetric_u_trap_with_the_goal_behind_it_on_its_axis(width, connectivity):
    # Two ways round the U cost the same: the cost-to-go has ties on the axis, where a
    # descent must still choose a side (rule 1's tie-break, rule 4's one-sided gradient).
    occupied = walled(40, 40)
    top = 8 + width + 2
    occupied[8:top, 14:16] = True           # the base, at x = 0.7..0.8 m
    occupied[8:10, 14:30] = True
    occupied[top - 2:top, 14:30] = True     # the arms, open towards +x
    goal = np.array([0.35, 0.5 * (8 + top) * RESOLUTION])
    field = build(occupied, goal, 0.0, connectivity=connectivity)
    inside = np.zeros_like(occupied)
    inside[10:top - 2, 16:30] = True
    _, reached, _, _ = descend(field, cell_centres(inside & np.isfinite(field.cost_to_go)))
    assert reached.all()


def test_the_wall_cost_keeps_the_descent_off_walls_where_there_is_room():
    # A 2.4 m room with a pillar between start and goal: the shortest path grazes the
    # pillar's corners; with the (default) wall cost the descent keeps off them.
    occupied = walled(48, 48)
    occupied[14:34, 20:28] = True
    start, goal = np.array([[0.5, 1.2]]), np.array([1.9, 1.2])
    margins = {}
    for name, options in (('none', {'wall_cost_gain': 0.0}), ('default', {})):
        field = build(occupied, goal, 0.1, **options)
        _, reached, path, _ = descend(field, start)
        assert reached.all()
        margins[name] = exact_clearance(path[:, 0], occupied).min() - 0.1
    assert margins['none'] < 0.05                             # grazes the corners
    assert margins['default'] > 0.15


@pytest.mark.parametrize('connectivity', [8, 16])
def test_cells_that_touch_at_a_corner_only_are_no_passage(connectivity):
    # A diagonal line of single obstacle cells: the cells either side of it meet only at
    # corners, where no robot passes (rule 1: a move's crossed cells must be free).
    occupied = walled(20, 20)
    occupied[np.arange(1, 19), np.arange(1, 19)] = True
    field = build(occupied, (0.2, 0.8), 0.0, connectivity=connectivity)   # above the line
    assert field.reachable(np.array([0.3, 0.9]))
    assert not field.reachable(np.array([0.8, 0.2]))                      # below it


def test_an_occupied_goal_is_reported_unreachable():
    occupied = walled(20, 20)
    occupied[8:12, 8:12] = True
    field = build(occupied, (0.5, 0.5), 0.0)
    assert not field.goal_reachable
    assert 'not free' in field.reason
    points = cell_centres(np.ones_like(occupied))
    assert not field.reachable(points).any()
    assert np.all(np.isinf(field.cost_to_go))
    assert np.all(field.descent_directions(points) == 0.0)
    assert np.all(np.isfinite(field.value(points)))


def test_a_goal_walled_off_from_the_robot_is_not_reachable_from_it():
    occupied = walled(20, 30)
    occupied[:, 14:16] = True                # two rooms, no door
    field = build(occupied, (0.3, 0.5), 0.0)
    assert field.goal_reachable
    robot = np.array([1.2, 0.5])
    assert not field.reachable(robot)
    assert field.reachable(np.array([0.4, 0.4]))
    assert np.isinf(field.cost_to_go[10, 24])
    assert np.all(field.descent_direction(robot) == 0.0)


def test_the_gradient_equals_central_differences_of_the_value_off_cell_boundaries():
    rng = np.random.default_rng(3)
    occupied = boxes(rng)
    field = build(occupied, random_goal(rng, ~occupied), 0.05)
    cells = rng.integers(0, occupied.shape, size=(300, 2))
    offsets = rng.uniform(0.05, 0.95, size=(300, 2))   # away from the cell boundaries
    points = (cells[:, ::-1] + 0.5 + offsets) * RESOLUTION
    points = points[np.all(points < (np.array(occupied.shape[::-1]) - 0.5) * RESOLUTION,
                           axis=1)]
    near_walls = 0
    for q in points:
        numeric = central_gradient(lambda p: float(field.value(p)), q, h=1e-7)
        assert field.gradient(q) == pytest.approx(numeric, rel=1e-5, abs=1e-5)
        near_walls += not field.reachable(q)
    assert near_walls > 10      # the filled cells (rule 3) are tested too


def test_nothing_is_nan_or_infinite_anywhere():
    rng = np.random.default_rng(5)
    for kind in sorted(GENERATORS):
        occupied = GENERATORS[kind](rng)
        field = build(occupied, random_goal(rng, ~occupied), 0.1)
        x = np.linspace(-0.3, occupied.shape[1] * RESOLUTION + 0.3, 157)
        y = np.linspace(-0.3, occupied.shape[0] * RESOLUTION + 0.3, 143)
        points = np.stack(np.meshgrid(x, y), axis=-1).reshape(-1, 2)
        points = np.concatenate([points, cell_centres(np.ones_like(occupied))])
        directions = field.descent_directions(points)
        assert np.all(np.isfinite(field.value(points)))
        assert np.all(np.isfinite(field.gradient(points)))
        assert np.all(np.isfinite(directions))
        norms = np.hypot(*directions.T)
        assert np.all((np.abs(norms - 1.0) < 1e-9) | (norms == 0.0))


@settings(derandomize=True, max_examples=20, deadline=None)
@given(st.integers(0, 10 ** 6))
def test_the_one_point_descent_equals_the_batch_one(seed):
    rng = np.random.default_rng(seed)
    occupied = GENERATORS[sorted(GENERATORS)[seed % len(GENERATORS)]](rng)
    field = build(occupied, random_goal(rng, ~occupied), 0.05)
    points = rng.uniform(-0.1, 1.05 * occupied.shape[1] * RESOLUTION, size=(200, 2))
    points[:50] = cell_centres(np.ones_like(occupied))[rng.integers(0, occupied.size, 50)]
    batch = field.descent_directions(points)
    for q, expected in zip(points, batch):
        assert field.descent_direction(q) == pytest.approx(expected, abs=1e-12)


def test_a_goal_beyond_a_window_leads_out_of_it_towards_the_goal():
    occupied = walled(40, 40)
    occupied[[0, -1], :] = occupied[:, [0, -1]] = False     # a window: no walls at its edge
    occupied[10:30, 25:27] = True                            # a wall between robot and goal
    goal = np.array([5.0, 1.0])                              # 3 m beyond the +x edge
    field = build(occupied, goal, 0.1)
    assert field.goal_reachable and not field.goal_inside
    starts = cell_centres(np.isfinite(field.cost_to_go))
    _, reached, path, _ = descend(field, starts)
    assert reached.all()
    outside = np.any((path < 0.0) | (path > 2.0), axis=2)
    left_at = np.argmax(outside, axis=0)                 # the first step beyond the window
    assert np.all(path[left_at, np.arange(len(starts)), 0] > 2.0)   # on the goal's side


def test_a_bad_connectivity_or_a_grid_smaller_than_two_cells_is_refused():
    free = np.ones((5, 5), dtype=bool)
    with pytest.raises(ValueError):
        GridNavigationFunction.build(free, np.ones((5, 5)), 0.1, (0, 0), (0.2, 0.2), 0.0,
                                     connectivity=4)
    with pytest.raises(ValueError):
        GridNavigationFunction(np.zeros((1, 5)), 0.1, (0, 0), (0.0, 0.0))
