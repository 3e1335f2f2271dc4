# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The disc on a grid: exact clearance, its free cells, reachable pairs, shortest path lengths."""

import math

import numpy as np
import pytest
from scipy.sparse.csgraph import dijkstra

from apf_planner.sim.grid_clearance import true_clearance
from apf_planner.sim.grid_paths import (_tangent_graph_path, DiscGraph, grid_shortest_path_length,
                                        reachable_pairs)
from apf_planner.sim.map_worlds import rooms_and_doorways
from apf_planner.world.occupancy import OCCUPIED, OccupancyGrid, UNKNOWN


def grid_with(boxes, size=(10.0, 10.0), res=0.05, value=OCCUPIED):
    """Return a free grid with the boxes (xmin, ymin, xmax, ymax), on cell edges, set."""
    data = np.zeros((round(size[1] / res), round(size[0] / res)), dtype=np.int8)
    for x0, y0, x1, y1 in boxes:
        data[round(y0 / res):round(y1 / res), round(x0 / res):round(x1 / res)] = value
    return OccupancyGrid(data, res, (0.0, 0.0))


def brute_distance(points, blocked, res, origin=(0.0, 0.0)):
    """Return each point's distance to the nearest blocked square, over all of them."""
    centres = np.asarray(origin) + (np.argwhere(blocked)[:, ::-1] + 0.5) * res
    gap = np.maximum(np.abs(points[:, None, :] - centres[None]) - res / 2.0, 0.0)
    return np.hypot(gap[..., 0], gap[..., 1]).min(axis=1)


def polyline_length(path):
    return float(np.sum(np.hypot(*np.diff(path, axis=0).T)))


def dense(path, step=0.002):
    seg = np.diff(path, axis=0)
    n = np.maximum(np.ceil(np.hypot(*seg.T) / step), 1).astype(int)
    return np.vstack([a + d * (np.arange(k)[:, None] / k) for a, d, k in zip(path[:-1], seg, n)]
                     + [path[-1:]])


def random_grid(seed, shape=(40, 50), res=0.05, density=0.08):
    rng = np.random.default_rng(seed)
    data = np.where(rng.uniform(size=shape) < density, OCCUPIED, 0).astype(np.int8)
    data[rng.uniform(size=shape) < 0.02] = UNKNOWN
    return OccupancyGrid(data, res, (-1.0, 0.5))


def test_true_clearance_is_the_exact_distance_to_the_squares_minus_the_radius():
    grid = grid_with([(2.0, 2.0, 3.0, 3.0)])
    points = [(1.5, 2.5), (3.3, 3.4), (2.5, 2.5), (2.0, 1.0), (-1.0, 2.5)]
    expected = [0.5, 0.5, 0.0, 1.0, 3.0]
    np.testing.assert_allclose(true_clearance(grid, 0.2, points), np.subtract(expected, 0.2),
                               atol=1e-12)


def test_true_clearance_matches_brute_force_on_random_grids_to_a_nanometre():
    for seed in range(3):
        grid = random_grid(seed)
        rng = np.random.default_rng(seed)
        points = rng.uniform((-1.5, 0.0), (2.0, 3.0), (500, 2))    # some beyond the grid
        expected = brute_distance(points, grid.data == OCCUPIED, grid.resolution, grid.origin)
        np.testing.assert_allclose(true_clearance(grid, 0.1, points), expected - 0.1,
                                   atol=1e-9)


def test_the_free_cells_are_exactly_those_a_radius_from_every_obstacle_and_the_edge():
    for seed in range(3):
        grid = random_grid(seed, density=0.03)
        r = 0.12     # some centres 3 cells from a square are undecided by the EDT, and free
        blocked = np.pad((grid.data == OCCUPIED) | (grid.data == UNKNOWN), 1,
                         constant_values=True)                     # beyond the grid too
        origin = np.subtract(grid.origin, grid.resolution)
        centres = grid.center_of(np.argwhere(np.ones(grid.shape, dtype=bool)))
        clear = brute_distance(centres, blocked, grid.resolution, origin) >= r
        graph = DiscGraph(grid, r)
        assert np.array_equal(graph.free.reshape(-1), clear)
        keep_unknown = DiscGraph(grid, r, unknown_blocks=False)
        assert keep_unknown.free.sum() > graph.free.sum()


def test_no_move_squeezes_between_two_cells_that_touch_only_at_a_corner():
    # A checkerboard: every free cell's neighbours across an edge are blocked, so no move,
    # diagonal or knight, may join two free cells (each would touch a blocked cell).
    data = np.where(np.indices((12, 12)).sum(axis=0) % 2 == 0, 0, OCCUPIED).astype(np.int8)
    graph = DiscGraph(OccupancyGrid(data, 0.05, (0.0, 0.0)), 0.001)
    assert graph.free.sum() == 72 and graph.graph().nnz == 0
    assert graph.components == 72                   # 4-connected, as the moves allow


def test_the_grid_is_16_connected_so_knight_directions_have_no_metrication_error():
    grid = grid_with([])
    graph = DiscGraph(grid, 0.2)
    start, goal = graph.snap((2.025, 2.025)), graph.snap((2.025 + 40 * 0.05, 2.025 + 80 * 0.05))
    dist = dijkstra(graph.graph(), indices=start)
    assert dist[goal] == pytest.approx(math.hypot(2.0, 4.0), abs=1e-9)       # 40 knight moves
    dist = dijkstra(graph.graph(), indices=graph.snap((2.025, 2.025)))
    worst = graph.snap((2.025 + 80 * 0.05, 2.025 + 19 * 0.05))          # about 13.4 degrees
    assert dist[worst] / math.hypot(4.0, 0.95) - 1.0 == pytest.approx(0.0275, abs=0.002)


def test_pairs_are_seeded_free_reachable_apart_and_in_their_regions():
    world = rooms_and_doorways(2)
    grid, r = world.grid, 0.2
    pairs = reachable_pairs(grid, r, 12, seed=5, min_distance=3.0)
    assert np.array_equal(pairs, reachable_pairs(grid, r, 12, seed=5, min_distance=3.0))
    assert not np.array_equal(pairs, reachable_pairs(grid, r, 12, seed=6, min_distance=3.0))
    assert pairs.shape == (12, 2, 2)
    assert np.all(np.hypot(*(pairs[:, 1] - pairs[:, 0]).T) >= 3.0)
    assert np.all(true_clearance(grid, r, pairs.reshape(-1, 2)) >= 0.0)
    graph = DiscGraph(grid, r)
    for start, goal in pairs[:4]:
        assert math.isfinite(graph.length(start, goal))
    boxed = reachable_pairs(grid, r, 5, seed=1, start_region=world.start_region,
                            goal_region=world.goal_region)
    x0, y0, x1, y1 = world.start_region
    assert np.all((boxed[:, 0, 0] >= x0) & (boxed[:, 0, 0] <= x1)
                  & (boxed[:, 0, 1] >= y0) & (boxed[:, 0, 1] <= y1))


def test_a_doorway_narrower_than_the_body_parts_the_pairs():
    wall = [(4.0, 0.0, 4.2, 4.0), (4.0, 4.5, 4.2, 10.0)]        # a 0.5 m doorway
    grid = grid_with(wall)
    left, right = (0.5, 0.5, 3.5, 9.5), (4.7, 0.5, 9.5, 9.5)
    pairs = reachable_pairs(grid, 0.2, 3, 0, start_region=left, goal_region=right)
    assert pairs.shape == (3, 2, 2)
    with pytest.raises(RuntimeError, match='0 of 3'):
        reachable_pairs(grid, 0.26, 3, 0, start_region=left, goal_region=right)


def test_straight_lines_in_the_open_have_their_euclidean_length():
    grid = grid_with([])
    graph = DiscGraph(grid, 0.2)
    start = np.array([1.02, 1.03])
    for angle in np.linspace(0.0, np.pi / 2.0, 13):
        goal = start + 7.0 * np.array([np.cos(angle), np.sin(angle)])
        assert graph.length(start, goal) == pytest.approx(7.0, abs=1e-9)


def tangent(point, centre, r):
    return math.sqrt((point[0] - centre[0]) ** 2 + (point[1] - centre[1]) ** 2 - r * r)


def around_a_top_edge(start, goal, left, right, r):
    """Return the exact length from start over the top edge (left, right corners) to goal."""
    def heading_to(point, centre, sign):      # sign +1: the circle on the path's right
        d = math.hypot(centre[0] - point[0], centre[1] - point[1])
        return math.atan2(centre[1] - point[1], centre[0] - point[0]) + sign * math.asin(r / d)
    h_in = heading_to(start, left, 1.0)
    h_out = heading_to(goal, right, -1.0) + math.pi       # reversed: from right to goal
    turn = (h_in - 0.0) + (0.0 - h_out) % (2.0 * math.pi)
    return tangent(start, left, r) + (right[0] - left[0]) + tangent(goal, right, r) + r * turn


@pytest.mark.parametrize('res', [0.05, 0.03])
@pytest.mark.parametrize('r', [0.1, 0.2, 0.3])
def test_past_a_walls_end_and_over_a_pillar_the_length_is_exact(res, r):
    for box, start, goal in [((3.9, 0.0, 4.2, 6.0), (2.0, 2.0), (6.1, 2.0)),
                             ((3.9, 3.9, 5.1, 5.1), (2.0, 4.5), (7.0, 4.6))]:
        grid = grid_with([box], res=res)
        exact = around_a_top_edge(start, goal, (box[0], box[3]), (box[2], box[3]), r)
        graph = DiscGraph(grid, r)
        length, path = graph.shortest_path(start, goal)
        assert length == pytest.approx(exact, abs=1e-6)
        assert polyline_length(path) == pytest.approx(exact, abs=1e-3)   # arcs drawn as chords
        assert polyline_length(graph.grid_path(start, goal)) > exact + 0.002  # refined
        assert np.min(true_clearance(grid, r, dense(path))) > -1e-4


def test_through_an_s_bend_the_length_is_exact():
    r = 0.2
    grid = grid_with([(3.0, 0.0, 3.2, 6.0), (5.0, 3.0, 5.2, 9.0)], size=(8.0, 9.0))
    start, goal = (1.5, 1.5), (6.5, 7.5)
    c1, c2, c3, c4 = (3.0, 6.0), (3.2, 6.0), (5.0, 3.0), (5.2, 3.0)
    # Headings: up to c1 (on the right), along the top, the inner tangent c2 -> c3 (c2 on the
    # right, c3 on the left: steeper than the line of centres), along the bottom, up from c4
    # (on the left) to the goal.
    d1 = math.hypot(c1[0] - start[0], c1[1] - start[1])
    h1 = math.atan2(c1[1] - start[1], c1[0] - start[0]) + math.asin(r / d1)
    d23 = math.hypot(c3[0] - c2[0], c3[1] - c2[1])
    h3 = math.atan2(c3[1] - c2[1], c3[0] - c2[0]) - math.asin(2.0 * r / d23)
    d4 = math.hypot(goal[0] - c4[0], goal[1] - c4[1])
    h5 = math.atan2(goal[1] - c4[1], goal[0] - c4[0]) + math.asin(r / d4)
    turns = (h1 - 0.0) + (0.0 - h3) + (0.0 - h3) + (h5 - 0.0)
    exact = (tangent(start, c1, r) + 0.2 + math.sqrt(d23 ** 2 - 4 * r * r) + 0.2
             + tangent(goal, c4, r) + r * turns)
    graph = DiscGraph(grid, r)
    assert graph.length(start, goal) == pytest.approx(exact, abs=1e-6)
    assert graph.length(goal, start) == pytest.approx(exact, abs=1e-6)
    assert grid_shortest_path_length(grid, r, start, goal) == pytest.approx(exact, abs=1e-6)


def test_an_arc_around_a_corner_is_checked_too():
    # A cell beside the arc round a wall's corner, clear of the arc's ends and of the segments
    # to them, but within r of the arc's middle.  The corners gathered near a path seldom
    # hold such an arc, so the refinement is given every corner of the map here.
    r, start, goal = 0.2, (2.0, 2.0), (6.2, 2.0)
    wall = (4.0, 0.0, 4.2, 6.0)
    bare = grid_shortest_path_length(grid_with([wall]), r, start, goal)
    grid = grid_with([wall, (3.75, 6.3, 3.8, 6.35)])
    graph = DiscGraph(grid, r)
    length, path = _tangent_graph_path(graph, graph.grid_path(start, goal), graph.corners()[0])
    assert np.min(true_clearance(grid, r, dense(path))) > -1e-4
    assert length > bare + 0.1
    assert graph.length(start, goal) == pytest.approx(length, abs=1e-9)


def test_no_way_through_is_an_infinite_length():
    grid = grid_with([(4.0, 0.0, 4.2, 10.0)])
    assert math.isinf(grid_shortest_path_length(grid, 0.2, (2.0, 5.0), (7.0, 5.0)))
    assert math.isinf(grid_shortest_path_length(grid, 0.2, (4.1, 5.0), (7.0, 5.0)))


def test_start_and_goal_must_be_clear_but_need_not_be_free_cell_centres():
    grid = grid_with([(4.0, 0.0, 10.0, 10.0)])
    graph = DiscGraph(grid, 0.2)
    # x = 3.8: exactly 0.2 m clear, in a cell whose centre (3.825) is not: joined to 3.775.
    assert graph.length((3.8, 5.0), (1.0, 5.0)) == pytest.approx(2.8, abs=1e-9)
    assert math.isinf(graph.length((3.81, 5.0), (1.0, 5.0)))      # 0.19 m: the body touches


def test_unknown_cells_block_the_body_unless_told_otherwise():
    grid = grid_with([(4.0, 0.0, 4.2, 10.0)], value=UNKNOWN)
    assert math.isinf(grid_shortest_path_length(grid, 0.2, (2.0, 5.0), (7.0, 5.0)))
    assert grid_shortest_path_length(grid, 0.2, (2.0, 5.0), (7.0, 5.0),
                                     unknown_blocks=False) == pytest.approx(5.0, abs=1e-9)


def test_the_body_stays_inside_the_map():
    grid = grid_with([(0.0, 4.0, 9.6, 4.2)])             # a wall leaving 0.4 m at the edge
    assert math.isinf(grid_shortest_path_length(grid, 0.21, (5.0, 2.0), (5.0, 7.0)))
    # A gap passes on the grid when a cell centre has the clearance: 0.4 m >= 2 r + 0.05 m.
    assert math.isfinite(grid_shortest_path_length(grid, 0.17, (5.0, 2.0), (5.0, 7.0)))


def test_paths_in_a_generated_building_are_clear_and_between_euclid_and_the_grid_path():
    world = rooms_and_doorways(7)
    graph = DiscGraph(world.grid, 0.2)
    for start, goal in reachable_pairs(world.grid, 0.2, 6, 3, min_distance=4.0, graph=graph):
        length, path = graph.shortest_path(start, goal)
        assert np.hypot(*(goal - start)) <= length <= polyline_length(
            graph.grid_path(start, goal)) + 1e-9
        assert np.min(true_clearance(world.grid, 0.2, dense(path))) > -1e-4
        assert np.allclose(path[0], start) and np.allclose(path[-1], goal)
