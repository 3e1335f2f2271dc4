# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The grid belief: obstacle mask, clearance, free space, scans written in, rolling window."""

import math

from grid_worlds import exact_clearance
from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from apf_planner.world import grid_belief
from apf_planner.world.grid_belief import (clearance_field, integrate_scan, occupied_mask,
                                           rolling_window, shift_window)
from apf_planner.world.occupancy import FREE, OccupancyGrid, OCCUPIED, UNKNOWN

SETTINGS = settings(derandomize=True, max_examples=60, deadline=None)
RES = 0.05


def grid_of(value, height=40, width=40, origin=(0.0, 0.0)) -> OccupancyGrid:
    """Return a grid of cells all equal to ``value``."""
    return OccupancyGrid(np.full((height, width), value, dtype=np.int8), RES, origin)


def cell_value(grid: OccupancyGrid, x: float, y: float) -> int:
    """Return the value of the cell holding (x, y)."""
    row, col = grid.cell_of([[x, y]])[0]
    return int(grid.data[row, col])


def test_a_cell_is_an_obstacle_from_the_threshold_on_and_unknown_is_free_unless_asked():
    grid = OccupancyGrid(np.array([[0, 64, 65, 100, UNKNOWN]], dtype=np.int8), RES, (0, 0))
    assert occupied_mask(grid).tolist() == [[False, False, True, True, False]]
    assert occupied_mask(grid, unknown_is_free=False).tolist() == [
        [False, False, True, True, True]]
    assert occupied_mask(grid, occupied_thresh_percent=50).tolist() == [
        [False, True, True, True, False]]


@SETTINGS
@given(st.integers(0, 10 ** 6), st.floats(0.0, 0.2))
def test_the_clearance_is_a_lower_bound_of_the_distance_to_the_obstacle_squares(seed, radius):
    rng = np.random.default_rng(seed)
    mask = rng.random((24, 30)) < rng.uniform(0.01, 0.2)
    mask[rng.integers(24), rng.integers(30)] = True
    clearance, free = clearance_field(mask, RES, radius)
    rows, cols = np.nonzero(~mask)
    exact = exact_clearance((np.stack([cols, rows], axis=1) + 0.5) * RES, mask, RES)
    pessimism = clearance[~mask] - exact
    assert np.all(pessimism <= 1e-12)                                     # never optimistic
    assert np.all(pessimism >= -(math.sqrt(2.0) - 1.0) / 2.0 * RES - 1e-12)  # <= 0.21 cell
    assert np.all(clearance[mask] == 0.0)
    assert np.array_equal(free, clearance > radius)                      # inflation


def test_the_free_cells_are_the_obstacles_inflated_by_the_robot_radius():
    mask = np.zeros((15, 15), dtype=bool)
    mask[7, 7] = True
    _, free = clearance_field(mask, RES, 0.1)
    assert free[7, 10] and not free[7, 9]    # (3 - 0.71) * 0.05 = 0.115 m; (2 - 0.71): 0.065
    assert free[9, 9] and not free[9, 8]     # (2.83 - 0.71) * 0.05 = 0.106 m; (2.24 - 0.71)
    _, free = clearance_field(mask, RES, 0.12)
    assert not free[7, 10]


def test_without_obstacles_the_clearance_is_infinite_and_every_cell_free():
    clearance, free = clearance_field(np.zeros((4, 5), dtype=bool), RES, 0.3)
    assert np.all(np.isinf(clearance)) and free.all()


def test_a_hit_marks_its_cell_and_the_beam_clears_the_cells_before_it_only():
    grid = grid_of(UNKNOWN)
    out = integrate_scan(grid, (0.52, 0.52, 0.0), [0.0], [1.0], 0.05, 5.0)
    assert cell_value(out, 1.52, 0.52) == OCCUPIED
    for x in np.arange(0.52, 1.5, 0.02):
        assert cell_value(out, x, 0.52) == FREE
    assert cell_value(out, 1.6, 0.52) == UNKNOWN           # beyond the hit: not seen
    assert cell_value(out, 0.52, 0.7) == UNKNOWN           # beside the beam: not seen
    assert np.all(grid.data == UNKNOWN)                    # the input is not changed


def test_a_beam_through_a_cell_marked_occupied_before_clears_it():
    data = np.full((40, 40), FREE, dtype=np.int8)
    data[10, 20] = OCCUPIED                                # (1.02, 0.52): an old obstacle
    grid = OccupancyGrid(data, RES, (0.0, 0.0))
    out = integrate_scan(grid, (0.52, 0.52, 0.0), [0.0], [1.2], 0.05, 5.0)
    assert out.data[10, 20] == FREE
    assert cell_value(out, 1.72, 0.52) == OCCUPIED


def test_no_return_clears_up_to_range_max_and_marks_nothing():
    grid = grid_of(UNKNOWN)
    for no_return in (np.inf, 1.0, 7.0):                   # REP-117 +inf, or >= range_max
        out = integrate_scan(grid, (0.52, 0.52, 0.0), [0.0], [no_return], 0.05, 1.0)
        assert not np.any(out.data == OCCUPIED)
        assert cell_value(out, 1.48, 0.52) == FREE
        assert cell_value(out, 1.58, 0.52) == UNKNOWN


def test_a_huge_range_max_costs_no_more_than_the_grid_extent():
    # Beams are cut where they leave the grid: 1e12 m would be 6e13 samples otherwise.
    out = integrate_scan(grid_of(UNKNOWN), (1.0, 1.0, 0.0), [0.0, 2.0], [np.inf, np.inf],
                         0.05, 1e12)
    assert cell_value(out, 1.97, 1.02) == FREE
    assert not np.any(out.data == OCCUPIED)


def test_invalid_ranges_change_nothing():
    grid = grid_of(UNKNOWN)
    out = integrate_scan(grid, (0.5, 0.5, 0.0), [0.0, 1.0, 2.0], [np.nan, 0.01, -1.0],
                         0.05, 5.0)
    assert np.array_equal(out.data, grid.data)


def test_the_beam_angle_is_the_sensor_yaw_plus_the_beam_angle_counter_clockwise():
    out = integrate_scan(grid_of(UNKNOWN), (1.02, 1.02, 0.5 * math.pi), [0.5 * math.pi],
                         [0.5], 0.05, 5.0)                 # pointing along -x
    assert cell_value(out, 0.52, 1.02) == OCCUPIED
    assert cell_value(out, 1.52, 1.02) == UNKNOWN


def test_a_full_scan_of_a_round_room_clears_its_inside_and_marks_its_wall():
    grid = grid_of(UNKNOWN, 80, 80, origin=(-2.0, -2.0))
    angles = np.linspace(-math.pi, math.pi, 2000, endpoint=False)
    radius = 1.5
    out = integrate_scan(grid, (0.0, 0.0, 0.0), angles, np.full(angles.size, radius),
                         0.05, 10.0)
    rows, cols = np.mgrid[0:80, 0:80]
    centres = np.hypot(*grid.center_of(np.stack([rows.ravel(), cols.ravel()], 1)).T)
    data = out.data.ravel()
    assert np.all(data[centres < radius - RES] == FREE)
    assert np.all(data[centres > radius + RES] == UNKNOWN)
    wall = grid.cell_of(radius * np.stack([np.cos(angles), np.sin(angles)], 1))
    assert np.all(out.data[wall[:, 0], wall[:, 1]] == OCCUPIED)


def test_a_scan_written_in_chunks_is_the_same_scan(monkeypatch):
    rng = np.random.default_rng(2)
    grid = OccupancyGrid(rng.choice([UNKNOWN, FREE, OCCUPIED], (60, 60)).astype(np.int8),
                         RES, (-1.5, -1.5))
    angles = rng.uniform(-math.pi, math.pi, 300)
    ranges = rng.uniform(0.0, 4.0, 300)
    ranges[::7] = np.inf
    whole = integrate_scan(grid, (0.1, -0.2, 0.3), angles, ranges, 0.1, 3.0)
    monkeypatch.setattr(grid_belief, 'MAX_SAMPLES', 1000)     # 5 beams a chunk
    chunked = integrate_scan(grid, (0.1, -0.2, 0.3), angles, ranges, 0.1, 3.0)
    assert np.array_equal(whole.data, chunked.data)
    assert np.any(whole.data != grid.data)


def test_a_sensor_beyond_the_grid_writes_only_what_lies_in_it():
    out = integrate_scan(grid_of(UNKNOWN), (-1.0, 0.52, 0.0), [0.0, math.pi],
                         [1.99, 1.0], 0.05, 5.0)
    assert cell_value(out, 0.98, 0.52) == OCCUPIED
    assert cell_value(out, 0.5, 0.52) == FREE
    assert np.count_nonzero(out.data != UNKNOWN) == 20


def test_a_rolling_window_is_unknown_centred_on_the_robot_and_on_the_cell_lattice():
    window = rolling_window((3.21, -1.07), 10.0, RES)
    assert window.shape == (200, 200) and np.all(window.data == UNKNOWN)
    assert window.origin[0] / RES == pytest.approx(round(window.origin[0] / RES))
    assert window.origin[1] / RES == pytest.approx(round(window.origin[1] / RES))
    row, col = window.cell_of([[3.21, -1.07]])[0]
    assert abs(row - 100) <= 1 and abs(col - 100) <= 1


@SETTINGS
@given(st.floats(-3.0, 3.0), st.floats(-3.0, 3.0))
def test_a_shifted_window_keeps_every_cell_it_shares_with_the_old_one(dx, dy):
    rng = np.random.default_rng(0)
    old = rolling_window((0.3, 0.4), 4.0, RES)
    old = OccupancyGrid(rng.choice([UNKNOWN, FREE, OCCUPIED], old.shape).astype(np.int8),
                        RES, old.origin)
    new = shift_window(old, (0.3 + dx, 0.4 + dy))
    assert new.shape == old.shape
    rows, cols = np.mgrid[0:new.shape[0], 0:new.shape[1]]
    cells = np.stack([rows.ravel(), cols.ravel()], 1)
    in_old = old.cell_of(new.center_of(cells))
    shared = old.inside(in_old)
    assert np.array_equal(new.data.ravel()[shared], old.data[in_old[shared, 0],
                                                             in_old[shared, 1]])
    assert np.all(new.data.ravel()[~shared] == UNKNOWN)
    row, col = new.cell_of([[0.3 + dx, 0.4 + dy]])[0]
    assert abs(row - 40) <= 1 and abs(col - 40) <= 1


def test_a_hit_on_a_cell_boundary_marks_the_cell_behind_the_surface():
    # A wall whose face is the boundary x = 0.5 m between cells 9 and 10, seen along -x
    # from x = 1.02 m: the hit (0.5 m) marks cell 9, beyond the face, not the free cell 10.
    out = integrate_scan(grid_of(UNKNOWN), (1.02, 0.52, math.pi), [0.0], [0.52], 0.05, 5.0)
    assert cell_value(out, 0.48, 0.52) == OCCUPIED
    assert cell_value(out, 0.52, 0.52) == FREE


def dense_scan(rng, n, share_short=0.3):
    """Return (angles, ranges) of a full turn of ``n`` beams: no returns, some short hits."""
    angles = -math.pi + 2.0 * math.pi * np.arange(n) / n
    ranges = np.full(n, np.inf)
    short = rng.random(n) < share_short
    ranges[short] = rng.uniform(0.1, 0.8, np.count_nonzero(short))
    ranges[rng.random(n) < 0.05] = np.nan                     # invalid: says nothing
    return angles, ranges


@SETTINGS
@given(st.integers(0, 10 ** 6), st.integers(50, 3000), st.integers(8, 200))
def test_a_binned_scan_clears_only_cells_the_whole_scan_clears_and_marks_every_hit(
        seed, n, max_bins):
    rng = np.random.default_rng(seed)
    angles, ranges = dense_scan(rng, n)
    grid = grid_of(UNKNOWN)
    pose = (1.0, 1.0, float(rng.uniform(-math.pi, math.pi)))
    binned = integrate_scan(grid, pose, angles, ranges, 0.05, 0.9, max_bins=max_bins)
    whole = integrate_scan(grid, pose, angles, ranges, 0.05, 0.9, max_bins=n)
    assert np.all(whole.data[binned.data == FREE] == FREE)     # a subset of the cleared
    assert np.array_equal(binned.data == OCCUPIED, whole.data == OCCUPIED)  # every hit


def test_a_dense_scan_is_cleared_along_the_shortest_beam_of_each_bin():
    # 4 beams a bin: a short hit among three no-returns clears only up to the hit
    n = 4 * grid_belief.MAX_BINS
    angles = -math.pi + 2.0 * math.pi * np.arange(n) / n
    ranges = np.full(n, np.inf)
    ranges[0::4] = 0.3
    grid = integrate_scan(grid_of(UNKNOWN, 80, 80), (2.0, 2.0, 0.0), angles, ranges, 0.05, 1.5)
    assert cell_value(grid, 2.0 + 0.2, 2.0) == FREE
    assert cell_value(grid, 2.0 + 1.0, 2.0) == UNKNOWN        # the longer beams not followed
    whole = integrate_scan(grid_of(UNKNOWN, 80, 80), (2.0, 2.0, 0.0), angles, ranges, 0.05,
                           1.5, max_bins=n)
    assert cell_value(whole, 2.0 + 1.0, 2.0) == FREE


def test_the_samples_of_a_dense_scan_are_bounded_by_the_bins(monkeypatch):
    counted = []
    mark = grid_belief._mark

    def counting(data, grid, points, value):
        if value == FREE:
            counted.append(len(points))
        mark(data, grid, points, value)

    monkeypatch.setattr(grid_belief, '_mark', counting)
    rng = np.random.default_rng(3)
    n = 20 * grid_belief.MAX_BINS
    integrate_scan(grid_of(UNKNOWN, 80, 80), (2.0, 2.0, 0.0),
                   -math.pi + 2.0 * math.pi * np.arange(n) / n, rng.uniform(0.5, 3.0, n),
                   0.05, 3.0)
    steps = math.ceil(3.0 / (RES * grid_belief.BEAM_STEP_FRACTION)) + 1
    assert 0 < sum(counted) <= grid_belief.MAX_BINS * steps
