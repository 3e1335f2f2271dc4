# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The grid lidar: exact ranges to cells, disks, the LaserScan conventions, the noise."""

import numpy as np
import pytest

from apf_planner.sim.grid_lidar import REFLECT_MIN, simulate_grid_scan
from apf_planner.world.occupancy import OCCUPIED, OccupancyGrid, UNKNOWN

RES = 0.05


def grid_with(boxes, size=(8.0, 8.0), value=OCCUPIED, origin=(0.0, 0.0)):
    """Return a free grid with the boxes (xmin, ymin, xmax, ymax) on cell edges set."""
    data = np.zeros((round(size[1] / RES), round(size[0] / RES)), dtype=np.int8)
    for x0, y0, x1, y1 in boxes:
        data[round((y0 - origin[1]) / RES):round((y1 - origin[1]) / RES),
             round((x0 - origin[0]) / RES):round((x1 - origin[0]) / RES)] = value
    return OccupancyGrid(data, RES, origin)


def slab(origin, theta, box):
    """Return the analytic range from origin along theta to an axis-aligned box (inf: none)."""
    d = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    with np.errstate(divide='ignore', invalid='ignore'):
        t1 = (np.array(box[:2]) - origin) / d
        t2 = (np.array(box[2:]) - origin) / d
    enter = np.nanmax(np.minimum(t1, t2), axis=1)
    leave = np.nanmin(np.maximum(t1, t2), axis=1)
    return np.where((enter <= leave) & (enter >= 0.0), enter, np.inf)


def beams(n=360, yaw=0.0, angle_min=0.0):
    return yaw + angle_min + 2.0 * np.pi / n * np.arange(n)


def test_a_wall_is_at_its_analytic_range_for_every_beam_that_meets_it():
    grid = grid_with([(5.0, 0.0, 8.0, 8.0)])
    pose = (1.23, 3.71, 0.0)
    ranges = simulate_grid_scan(grid, pose, range_max=20.0)
    theta = beams()
    expected = (5.0 - pose[0]) / np.cos(theta)
    y = pose[1] + expected * np.sin(theta)
    meets = (np.cos(theta) > 0) & (y >= 0.0) & (y < 8.0)
    assert meets.sum() > 80
    np.testing.assert_allclose(ranges[meets], expected[meets], atol=1e-9)
    assert np.all(np.isinf(ranges[~meets]))      # the rest leave the grid: no return


def test_a_box_is_at_its_analytic_range_from_outside_at_any_yaw():
    box = (4.0, 3.0, 5.5, 3.6)
    grid = grid_with([box])
    for pose in ((1.01, 1.02, 0.3), (7.3, 6.9, -2.0), (4.77, 0.4, 1.0)):
        ranges = simulate_grid_scan(grid, pose, range_max=20.0)
        expected = slab(np.array(pose[:2]), beams(yaw=pose[2]), box)
        assert np.isfinite(expected).sum() > 5
        np.testing.assert_allclose(ranges, expected, atol=1e-9)


def test_no_beam_slips_past_a_single_cell_even_grazing_its_corners():
    box = (3.0, 3.0, 3.0 + RES, 3.0 + RES)
    grid = grid_with([box])
    rng = np.random.default_rng(4)
    for _ in range(50):
        target = np.array(box[:2]) + rng.uniform(0.0, RES, 2)
        pose = np.array([1.0, 1.0]) + rng.uniform(-0.5, 0.5, 2)
        yaw = np.arctan2(*(target - pose)[::-1])
        ranges = simulate_grid_scan(grid, (*pose, yaw), beams=1, range_max=20.0)
        assert ranges[0] == pytest.approx(slab(pose, np.array([yaw]), box)[0], abs=1e-9)


def test_beam_angles_are_yaw_plus_angle_min_plus_i_increments():
    grid = grid_with([(5.0, 0.0, 8.0, 8.0)])
    ranges = simulate_grid_scan(grid, (2.0, 4.0, 0.5), beams=3, angle_min=-0.7,
                                angle_increment=0.1, range_max=20.0)
    theta = 0.5 - 0.7 + 0.1 * np.arange(3)
    np.testing.assert_allclose(ranges, 3.0 / np.cos(theta), atol=1e-9)


def test_an_extra_disk_is_at_its_analytic_range_and_the_nearer_surface_wins():
    grid = grid_with([(5.0, 0.0, 8.0, 8.0)])
    centre, radius = np.array([3.0, 4.0]), 0.5
    ranges = simulate_grid_scan(grid, (1.0, 4.0, 0.0), range_max=20.0,
                                extra_disks=([centre], [radius]))
    assert ranges[0] == pytest.approx(1.5, abs=1e-12)
    theta = beams()
    f = np.array([1.0, 4.0]) - centre
    b = np.cos(theta) * f[0] + np.sin(theta) * f[1]
    disc = b * b - (f @ f - radius ** 2)
    to_disk = np.where(disc >= 0, -b - np.sqrt(np.maximum(disc, 0.0)), np.inf)
    to_disk[to_disk < 0] = np.inf
    wall = simulate_grid_scan(grid, (1.0, 4.0, 0.0), range_max=20.0)
    np.testing.assert_allclose(ranges, np.minimum(to_disk, wall), atol=1e-9)
    assert np.count_nonzero(np.isfinite(to_disk)) > 10


def test_from_inside_a_disk_the_beams_see_its_far_side():
    grid = grid_with([])
    ranges = simulate_grid_scan(grid, (4.0, 4.0, 0.0), extra_disks=([[4.2, 4.0]], [0.5]))
    assert ranges[0] == pytest.approx(0.7) and ranges[180] == pytest.approx(0.3)


def test_beyond_range_max_is_no_return_and_below_range_min_is_reported():
    grid = grid_with([(5.0, 0.0, 8.0, 8.0)])
    assert np.isinf(simulate_grid_scan(grid, (1.0, 4.0, 0.0), range_max=3.5)[0])
    assert simulate_grid_scan(grid, (1.6, 4.0, 0.0), range_max=3.5)[0] == pytest.approx(3.4)
    near = simulate_grid_scan(grid, (4.95, 4.0, 0.0), range_min=0.12)
    assert near[0] == pytest.approx(0.05)
    assert np.all(simulate_grid_scan(grid, (6.0, 4.0, 0.0)) == 0.0)   # inside a wall


def test_unknown_and_weakly_occupied_cells_do_not_reflect_and_strong_ones_do():
    for value, reflects in ((UNKNOWN, False), (REFLECT_MIN - 1, False), (REFLECT_MIN, True)):
        grid = grid_with([(3.0, 0.0, 4.0, 8.0)], value=value)
        first = simulate_grid_scan(grid, (1.0, 4.0, 0.0), range_max=20.0)[0]
        assert (first == pytest.approx(2.0)) if reflects else np.isinf(first)


def test_the_grid_origin_is_honoured():
    grid = grid_with([(-1.0, -4.0, 0.0, 4.0)], origin=(-4.0, -4.0))
    assert simulate_grid_scan(grid, (-3.0, 0.0, 0.0))[0] == pytest.approx(2.0)


def test_the_lds01_defaults():
    grid = grid_with([(5.0, 0.0, 8.0, 8.0)])
    ranges = simulate_grid_scan(grid, (1.6, 4.0, 0.0))
    assert ranges.shape == (360,)
    assert ranges[0] == pytest.approx(3.4) and ranges[1] == pytest.approx(3.4 / np.cos(
        np.pi / 180.0))                                                # one beam a degree
    assert np.isinf(simulate_grid_scan(grid, (1.4, 4.0, 0.0))[0])      # 3.6 m: beyond 3.5


def test_noise_is_seeded_gaussian_and_needs_a_generator():
    grid = grid_with([(5.0, 0.0, 8.0, 8.0)])
    pose = (4.0, 4.0, 0.0)
    clean = simulate_grid_scan(grid, pose, beams=2000, range_max=20.0)
    noisy = simulate_grid_scan(grid, pose, beams=2000, range_max=20.0, noise_std=0.02,
                               rng=np.random.default_rng(7))
    again = simulate_grid_scan(grid, pose, beams=2000, range_max=20.0, noise_std=0.02,
                               rng=np.random.default_rng(7))
    np.testing.assert_array_equal(noisy, again)
    seen = np.isfinite(clean)
    error = noisy[seen] - clean[seen]
    assert len(error) > 500
    assert abs(np.mean(error)) < 0.003 and 0.018 < np.std(error) < 0.022
    with pytest.raises(ValueError, match='rng'):
        simulate_grid_scan(grid, pose, noise_std=0.02)


def test_a_wall_just_beyond_range_max_can_be_noised_into_range():
    grid = grid_with([(5.0, 0.0, 8.0, 8.0)])
    hits = [simulate_grid_scan(grid, (1.49, 4.0, 0.0), beams=1, range_max=3.5,
                               noise_std=0.05, rng=np.random.default_rng(seed))[0]
            for seed in range(40)]
    assert 0 < np.count_nonzero(np.isfinite(hits)) < 40      # true range 3.51 m
