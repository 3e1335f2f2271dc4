# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The generated buildings: seeded, their walls, doorways, racks and traps as documented."""

import numpy as np
import pytest
from scipy import ndimage

from apf_planner.sim.grid_clearance import SquareIndex
from apf_planner.sim.grid_paths import DiscGraph, reachable_pairs
from apf_planner.sim.map_worlds import (GeneratedWorld, long_corridor, rack_between,
                                        RESOLUTION, rooms_and_doorways, u_traps)
from apf_planner.sim.unmapped import (shape_cells, UNMAPPED_KEEP_OUT, UNMAPPED_LATERAL,
                                      unmapped_obstacles, UNMAPPED_PASSAGE_MARGIN,
                                      UNMAPPED_SIZE, UNMAPPED_SPACING)
from apf_planner.world.occupancy import FREE, OCCUPIED, UNKNOWN

GENERATORS = (rooms_and_doorways, long_corridor, rack_between, u_traps)
SEEDS = range(4)


def cells_in(grid, box):
    """Return the grid values of the cells whose centres lie in the box."""
    centres = grid.center_of(np.argwhere(np.ones(grid.shape, dtype=bool)))
    inside = ((centres[:, 0] >= box[0]) & (centres[:, 0] <= box[2])
              & (centres[:, 1] >= box[1]) & (centres[:, 1] <= box[3]))
    return grid.data.reshape(-1)[inside]


def runs(line, value):
    """Return the lengths of the runs of ``value`` in a 1-D array, the ends left out."""
    padded = np.concatenate([[value + 1], line, [value + 1]]) == value
    edges = np.flatnonzero(np.diff(padded.astype(int)))
    lengths = edges[1::2] - edges[0::2]
    starts = edges[0::2]
    return lengths[(starts > 0) & (starts + lengths < len(line))]


@pytest.mark.parametrize('generate', GENERATORS)
def test_the_same_seed_gives_the_same_world_and_another_seed_another(generate):
    first, again, other = generate(1), generate(1), generate(2)
    assert isinstance(first, GeneratedWorld) and first.seed == 1
    assert np.array_equal(first.grid.data, again.grid.data)
    assert first.start_region == again.start_region
    assert first.grid.shape != other.grid.shape or not np.array_equal(first.grid.data,
                                                                      other.grid.data)


@pytest.mark.parametrize('generate', GENERATORS)
def test_a_world_is_free_floor_walled_in_with_free_start_and_goal_regions(generate):
    for seed in SEEDS:
        world = generate(seed)
        grid = world.grid
        assert grid.origin == (0.0, 0.0) and grid.resolution == 0.05
        assert set(np.unique(grid.data)) <= {UNKNOWN, FREE, OCCUPIED}
        for region in (world.start_region, world.goal_region):
            inside = cells_in(grid, region)
            assert len(inside) > 100 and np.mean(inside == FREE) > 0.95
        # No free cell touches the grid's edge or an unknown cell: walls surround the floor.
        free = grid.data == FREE
        assert not (free[0].any() or free[-1].any() or free[:, 0].any() or free[:, -1].any())
        near_unknown = ndimage.binary_dilation(grid.data == UNKNOWN, np.ones((3, 3)))
        assert not (free & near_unknown).any()


@pytest.mark.parametrize('generate', GENERATORS)
def test_the_goal_region_is_reachable_from_the_start_region_for_a_035_m_disc(generate):
    for seed in SEEDS:
        world = generate(seed)
        pairs = reachable_pairs(world.grid, 0.35, 3, seed, min_distance=1.0,
                                start_region=world.start_region,
                                goal_region=world.goal_region)
        assert pairs.shape == (3, 2, 2)


def test_the_resolution_is_a_parameter():
    coarse = rooms_and_doorways(3, resolution=0.1)
    fine = rooms_and_doorways(3)
    assert coarse.grid.resolution == 0.1
    assert coarse.grid.size == pytest.approx(fine.grid.size, abs=0.1)


def test_interior_walls_are_01_to_02_m_thick_and_outer_walls_02_m():
    for seed in SEEDS:
        grid = rooms_and_doorways(seed, rows=2, cols=4).grid
        for line in (grid.data[grid.shape[0] // 4], grid.data[:, grid.shape[1] // 3]):
            walls = runs(line, OCCUPIED)
            if len(walls):
                assert np.all((walls >= 2) & (walls <= 4))       # 0.10-0.20 m of 0.05 m cells
        assert np.all(grid.data[:4] == OCCUPIED) and np.all(grid.data[:, -4:] == OCCUPIED)


def doorway_widths(grid):
    """Return the lengths (cells) of the free runs along the middle of every interior wall."""
    widths = []
    for data in (grid.data[4:-4, 4:-4], grid.data[4:-4, 4:-4].T):
        wall = np.mean(data == OCCUPIED, axis=0) > 0.5           # a column that is a wall
        edges = np.flatnonzero(np.diff(np.concatenate([[0], wall.astype(int), [0]])))
        for first, last in zip(edges[0::2], edges[1::2]):
            widths.extend(runs(data[:, (first + last - 1) // 2], FREE))
    return np.array(widths)


def test_doorways_are_08_to_12_m_wide():
    widths = np.concatenate([doorway_widths(rooms_and_doorways(seed).grid)
                             for seed in range(8)])
    assert len(widths) >= 8 * 8                   # a spanning tree: 8 doorways for 9 rooms
    assert widths.min() >= 15 and widths.max() <= 25   # 16-24 cells, edges rounded to cells
    assert widths.min() <= 18 and widths.max() >= 22   # the range is used, not one width


def test_a_disc_too_wide_for_every_doorway_is_shut_in_the_first_room():
    for seed in SEEDS:
        world = rooms_and_doorways(seed)
        narrow = DiscGraph(world.grid, 0.65)              # 1.3 m: wider than 1.2 m
        centres = world.grid.center_of(narrow.cells)
        x0, y0, x1, y1 = world.start_region
        assert np.any((centres[:, 0] > x0) & (centres[:, 0] < x1)
                      & (centres[:, 1] > y0) & (centres[:, 1] < y1))   # it fits in the room
        with pytest.raises(RuntimeError):
            reachable_pairs(world.grid, 0.65, 1, seed, min_distance=0.0,
                            start_region=world.start_region, goal_region=world.goal_region,
                            graph=narrow)


def test_every_room_is_reachable_through_the_doorways():
    for seed in SEEDS:
        world = rooms_and_doorways(seed, rows=3, cols=4)
        graph = DiscGraph(world.grid, 0.3)
        labels = graph.labels[graph.free]
        assert len(np.unique(labels)) == 1                      # one component: every room


def test_the_long_corridor_has_side_rooms_alcoves_and_unknown_beyond_its_walls():
    doors = alcoves = 0
    for seed in SEEDS:
        world = long_corridor(seed, length=20.0)
        grid = world.grid
        assert world.goal_region[0] - world.start_region[2] >= 20.0 - 4.0
        assert np.count_nonzero(grid.data == UNKNOWN) > 1000
        # Openings in the corridor's walls: a doorway has a room 1 m behind it (free), an
        # alcove (0.3-0.9 m deep) has wall or unknown there.
        y0, y1 = world.start_region[1], world.start_region[3]
        for row, outward in ((int(round(y0 / 0.05)) - 1, -1), (int(round(y1 / 0.05)), 1)):
            line = grid.data[row, 4:-4] == FREE
            edges = np.flatnonzero(np.diff(np.concatenate([[0], line.astype(int), [0]])))
            for first, last in zip(edges[0::2], edges[1::2]):
                behind = grid.data[row + outward * 20, 4 + (first + last) // 2]
                doors += behind == FREE
                alcoves += behind != FREE
    assert doors >= 4 * 4 and alcoves >= 4


def test_the_middle_rack_stands_between_the_start_and_goal_aisles():
    for seed in SEEDS:
        world = rack_between(seed)
        s = np.mean(np.reshape(world.start_region, (2, 2)), axis=0)
        g = np.mean(np.reshape(world.goal_region, (2, 2)), axis=0)
        straight = np.hypot(*(g - s))
        line = world.grid.cell_of(s + np.linspace(0.0, 1.0, 200)[:, None] * (g - s))
        assert np.any(world.grid.data[line[:, 0], line[:, 1]] == OCCUPIED)
        assert DiscGraph(world.grid, 0.3).length(s, g) > 4.0 * straight   # around its end


def test_u_traps_open_toward_the_start_side():
    for seed in SEEDS:
        world = u_traps(seed, count=3)
        grid = world.grid
        inner = grid.data[5:-5, 5:-5] == OCCUPIED
        labels, count = ndimage.label(inner, np.ones((3, 3)))
        assert count == 3
        for found in ndimage.find_objects(labels):
            rows, cols = found
            middle = inner[(rows.start + rows.stop) // 2, cols]
            assert not middle[0] and middle[-1]            # open at -x, closed at +x
            assert middle.sum() <= 4                       # only the back wall, 0.1-0.2 m
            # 1 m from the walls (5 cells in) and from the 2 m start and goal bands.
            assert rows.start * 0.05 >= 1.0 - 0.05 and (inner.shape[0] - rows.stop) * 0.05 >= 0.95
            assert cols.start * 0.05 >= 3.0 - 0.05 and (inner.shape[1] - cols.stop) * 0.05 >= 2.95


def test_u_traps_refuse_what_does_not_fit():
    with pytest.raises(RuntimeError, match='could not place'):
        u_traps(0, count=40, max_tries=200)


def unmapped_case(name, seed):
    """Return (map grid, start, goal, Unmapped) of a generated world's first reachable pair."""
    generated = {'rooms_and_doorways': rooms_and_doorways, 'long_corridor': long_corridor,
                 'rack_between': rack_between}[name](seed)
    start, goal = reachable_pairs(generated.grid, 0.22, 1, seed, 2.0, generated.start_region,
                                  generated.goal_region)[0]
    return generated.grid, start, goal, unmapped_obstacles(generated.grid, start, goal, 0.22,
                                                           (16, seed))


def polyline_distance(path, point) -> float:
    """Return the distance from a point to a polyline (K, 2)."""
    a, b, p = path[:-1], path[1:], np.asarray(point, dtype=float)
    d = b - a
    t = np.clip(np.sum((p - a) * d, axis=1) / np.maximum(np.sum(d * d, axis=1), 1e-300), 0, 1)
    return float(np.hypot(*(a + t[:, None] * d - p).T).min())


UNMAPPED_CASES = [(name, seed) for name in ('rooms_and_doorways', 'long_corridor')
                  for seed in (1, 2, 3)]


def test_unmapped_obstacles_are_seeded():
    grid, start, goal, first = unmapped_case('rooms_and_doorways', 1)
    again = unmapped_obstacles(grid, start, goal, 0.22, (16, 1))
    other = unmapped_obstacles(grid, start, goal, 0.22, (16, 2))
    assert np.array_equal(first.grid.data, again.grid.data) and first.shapes == again.shapes
    assert not np.array_equal(first.grid.data, other.grid.data)


@pytest.mark.parametrize('name, seed', UNMAPPED_CASES)
def test_unmapped_obstacles_take_only_floor_near_the_path_and_keep_off_start_and_goal(
        name, seed):
    grid, start, goal, unmapped = unmapped_case(name, seed)
    added = unmapped.grid.data != grid.data
    assert (grid.data[added] == FREE).all() and (unmapped.grid.data[added] == OCCUPIED).all()
    taken = np.zeros_like(added)
    for kind, x, y, size, yaw in unmapped.shapes:   # each shape on the floor, none on another
        cells = shape_cells(grid, kind, (x, y), size, yaw)
        assert len(cells) and (grid.data[cells[:, 0], cells[:, 1]] == FREE).all()
        assert not taken[cells[:, 0], cells[:, 1]].any()
        taken[cells[:, 0], cells[:, 1]] = True
    assert np.array_equal(taken, added)
    length, path = DiscGraph(grid, 0.22).shortest_path(start, goal)
    assert len(unmapped.shapes) + unmapped.left_out == max(1, round(length / UNMAPPED_SPACING))
    assert len(unmapped.shapes) >= 1
    for kind, x, y, size, _ in unmapped.shapes:    # on or near the shortest path
        assert kind in ('box', 'pillar') and UNMAPPED_SIZE[0] <= size <= UNMAPPED_SIZE[1]
        assert polyline_distance(path, (x, y)) <= UNMAPPED_LATERAL + 1e-9
    squares = SquareIndex(added, RESOLUTION, grid.origin)
    assert squares.distance(np.stack([start, goal])).min() >= 0.22 + UNMAPPED_KEEP_OUT


@pytest.mark.parametrize('name, seed', UNMAPPED_CASES)
def test_unmapped_obstacles_leave_a_way_for_a_disc_wider_than_the_robot(name, seed):
    grid, start, goal, unmapped = unmapped_case(name, seed)
    wider = DiscGraph(unmapped.grid, 0.22 + UNMAPPED_PASSAGE_MARGIN)
    assert np.isfinite(wider.length(start, goal))
