# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""A lidar scan as obstacle circles: the rules of perception/scan_obstacles.py, one per test."""

import math

from hypothesis import assume, given, HealthCheck, settings, strategies as st
import numpy as np
import pytest

from apf_planner.perception.fitting import object_circles
from apf_planner.perception.pieces import cut_pieces
from apf_planner.perception.scan_obstacles import (scan_to_obstacles, ScanObstacles,
                                                   segment_clearance)
from apf_planner.sim.scan_simulation import simulate_scan

ROBOT_RADIUS = 0.2
TOLERANCE = 0.1
RANGE_MIN, RANGE_MAX = 0.05, 10.0
EPS = 1e-9
PROPERTIES = settings(max_examples=60, deadline=None, derandomize=True,
                      suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


def convert(ranges, pose=(0.0, 0.0, 0.0), angle_min=-math.pi, increment=None,
            workspace=((0.0, 0.0), 20.0), robot_radius=ROBOT_RADIUS, **options):
    ranges = np.asarray(ranges, dtype=float)
    increment = 2.0 * math.pi / len(ranges) if increment is None else increment
    return scan_to_obstacles(ranges, angle_min, increment, RANGE_MIN, RANGE_MAX, pose,
                             workspace[0], workspace[1], robot_radius, TOLERANCE, **options)


def see(pose=(0.0, 0.0, 0.0), circles=(), boxes=(), room=None, n_beams=360, noise=0.0,
        seed=0, **options):
    ranges = simulate_scan(pose, circles, boxes, room, n_beams, RANGE_MIN, RANGE_MAX,
                           noise=noise, seed=seed)
    return convert(ranges, pose, **options)


def gap_to_circles(obstacles, q):
    """Distance from each point q (M, 2) to the union of the circles (0 inside)."""
    d = np.hypot(*(q[:, None, :] - obstacles.centers[None]).transpose(2, 0, 1))
    return np.maximum(d - obstacles.radii, 0.0).min(axis=1)


def covered_share(obstacles, inside, low, high, step=0.005):
    """Share of the grid points in [low, high]^2 where inside(q) that lie in some circle."""
    axis_x = np.arange(low[0], high[0], step)
    axis_y = np.arange(low[1], high[1], step)
    grid = np.stack(np.meshgrid(axis_x, axis_y), axis=-1).reshape(-1, 2)
    grid = grid[inside(grid)]
    return float(np.mean(gap_to_circles(obstacles, grid) <= 0.0))


def assert_points_covered(obstacles):
    own = obstacles.circle_of_point
    gap = (np.hypot(*(obstacles.points - obstacles.centers[own]).T) - obstacles.radii[own])
    assert np.all(gap <= EPS), gap.max()


def wall(x=2.0, half_length=3.0, thickness=0.1):
    return (x, -half_length, x + thickness, half_length)


# --- rule 1: free space ---------------------------------------------------------------------

def test_a_reading_at_range_max_is_free_space():
    ranges = simulate_scan((0.0, 0.0, 0.0), boxes=[wall()], n_beams=360, range_min=RANGE_MIN,
                           range_max=RANGE_MAX, no_return=RANGE_MAX)
    obstacles = convert(ranges)
    hits = np.flatnonzero(ranges < RANGE_MAX)
    assert 0 < len(hits) < 360
    assert sorted(obstacles.beam_indices) == list(hits)


def test_nan_inf_and_ranges_outside_the_interval_are_free_space():
    ranges = np.full(360, np.nan)
    ranges[:6] = [np.inf, -np.inf, 0.5 * RANGE_MIN, 2.0 * RANGE_MAX, -1.0, np.nan]
    ranges[100:110] = 3.0
    obstacles = convert(ranges)
    assert sorted(obstacles.beam_indices) == list(range(100, 110))
    assert np.allclose(np.hypot(*obstacles.points.T), 3.0)


# --- rule 2: the workspace ------------------------------------------------------------------

def test_points_outside_the_workspace_are_dropped_but_a_crossing_wall_keeps_its_inside():
    obstacles = see(boxes=[wall(half_length=5.0)], workspace=((0.0, 0.0), 3.0))
    distance = np.hypot(*obstacles.points.T)
    assert np.all(distance <= 3.0)
    assert len(distance) > 20 and distance.max() > 2.9    # the inside part, up to the rim
    assert len(set(obstacles.labels)) == 1


# --- rule 3: objects ------------------------------------------------------------------------

@pytest.mark.parametrize('surface_gap, objects', [(0.3, 1), (0.6, 2)])
def test_two_objects_closer_than_the_robot_diameter_are_one(surface_gap, objects):
    offset = 0.15 + 0.5 * surface_gap
    obstacles = see(circles=[(2.0, offset, 0.15), (2.0, -offset, 0.15)], n_beams=720)
    assert TOLERANCE < surface_gap
    assert len(set(obstacles.labels)) == objects
    between = obstacles.clearance(np.array([2.0 - 0.1, 0.0]))
    assert (between < 0.1) == (objects == 1)     # the robot cannot pass between the two


def test_dropped_beams_inside_an_object_do_not_break_it():
    ranges = simulate_scan((0.0, 0.0, 0.0), boxes=[wall()], n_beams=360,
                           range_min=RANGE_MIN, range_max=RANGE_MAX)
    ranges[175:180] = np.nan                      # 5 beams, 0.17 m of wall: < 2 robot radii
    obstacles = convert(ranges)
    assert len(set(obstacles.labels)) == 1
    samples = np.column_stack([np.full(50, 2.0), np.linspace(-0.3, 0.0, 50)])
    assert obstacles.clearance(samples).max() < 0.02


def test_a_full_scan_joins_its_last_and_first_beams():
    # a wall behind the sensor, across the scan's start (angle -pi)
    obstacles = see(boxes=[(-2.1, -1.0, -2.0, 1.0)])
    assert len(set(obstacles.labels)) == 1
    assert {0, 359} <= set(obstacles.beam_indices)
    assert obstacles.clearance(np.array([-2.0, 0.0])) < 0.02


def test_a_partial_scan_does_not_join_its_last_and_first_beams():
    increment = math.radians(1.0)
    angle_min = -math.pi + 5.0 * increment        # 350 beams: 10 degrees missing behind
    ranges = simulate_scan((0.0, 0.0, 0.0), boxes=[(-2.1, -1.0, -2.0, 1.0)], n_beams=350,
                           range_min=RANGE_MIN, range_max=RANGE_MAX, angle_min=angle_min,
                           angle_increment=increment)
    obstacles = convert(ranges, angle_min=angle_min, increment=increment)
    assert len(set(obstacles.labels)) == 2


# --- rules 4-6: the circles -----------------------------------------------------------------

def test_a_pillar_seen_from_one_side_comes_out_as_the_whole_pillar():
    pillar = (1.0, 0.3, 0.3)
    obstacles = see(circles=[pillar], noise=0.003)

    def inside(q):
        return np.hypot(q[:, 0] - pillar[0], q[:, 1] - pillar[1]) <= pillar[2]

    assert len(obstacles.radii) == 1
    assert_points_covered(obstacles)
    assert covered_share(obstacles, inside, (0.6, -0.1), (1.4, 0.7)) > 0.97


@pytest.mark.parametrize('turn', [0.0, 45.0])
def test_a_box_comes_out_as_one_circle_around_the_whole_box(turn):
    center, half = np.array([2.0, 0.4]), 0.3
    angle = np.radians(turn) + np.pi / 4.0 * np.arange(1, 8, 2)
    corners = center + half * math.sqrt(2.0) * np.column_stack([np.cos(angle), np.sin(angle)])
    obstacles = see(boxes=[corners])
    rotation = np.array([[math.cos(math.radians(turn)), -math.sin(math.radians(turn))],
                         [math.sin(math.radians(turn)), math.cos(math.radians(turn))]])

    def inside(q):
        return np.all(np.abs((q - center) @ rotation) <= half, axis=1)

    assert len(obstacles.radii) == 1
    assert_points_covered(obstacles)
    assert covered_share(obstacles, inside, center - 0.5, center + 0.5) > 0.95


def test_pieces_follow_the_object_not_the_beam_order():
    # a straight wall whose beam order zigzags along it (range noise at a grazing angle
    # swaps neighbours): the piece rule sorts the points along the object
    x = np.linspace(0.0, 3.0, 61)
    for k in (10, 30, 47):
        x[k], x[k + 1] = x[k + 1], x[k]
    pts = np.column_stack([x, np.ones_like(x)])
    one = np.zeros(1, dtype=int)
    pieces = cut_pieces(pts, np.zeros(61, dtype=int), one, one + 61, False,
                        np.zeros(2), np.zeros(2), ROBOT_RADIUS, 0.4, 0.8, 0.05, 1.0, 0.03)
    assert np.all(np.diff(pieces.x) > 0.0)
    assert np.array_equal(pts[pieces.order, 0], pieces.x)


def test_a_long_wall_becomes_a_row_of_bounded_circles():
    obstacles = see(boxes=[wall()], max_piece_length=0.8)
    assert len(obstacles.radii) >= 8
    assert obstacles.radii.max() < 0.6
    assert np.all(np.abs(obstacles.centers[:, 0] - 2.0) < 0.2)    # on the wall, not the room


def test_a_wall_s_circles_are_disjoint_yet_leave_no_gap_the_robot_fits_through():
    obstacles = see(boxes=[wall()], noise=0.005)
    c, r = obstacles.centers, obstacles.radii
    gap = np.hypot(*(c[:, None, :] - c[None]).transpose(2, 0, 1)) - r[:, None] - r[None]
    np.fill_diagonal(gap, np.inf)
    assert obstacles.overlapping_pairs == 0 and gap.min() > 0.0
    y = obstacles.points[:, 1]
    along = np.column_stack([np.full(400, 2.0), np.linspace(y.min(), y.max(), 400)])
    assert gap_to_circles(obstacles, along).max() < ROBOT_RADIUS
    assert obstacles.clearance(along).max() < 0.02


def test_every_scan_point_is_inside_a_circle():
    obstacles = see((0.3, -0.2, 0.4), circles=[(1.5, 1.0, 0.3), (-1.0, -1.5, 0.2)],
                    boxes=[(-2.0, 1.0, -1.4, 1.8), wall(3.0)], room=3.5, n_beams=2000,
                    noise=0.01, max_bins=2000)         # every point, none binned
    assert len(obstacles.points) > 1500
    assert_points_covered(obstacles)


# --- rule 7: the robot ----------------------------------------------------------------------

@pytest.mark.parametrize('sensor_offset', [0.0, 0.1])
def test_no_circle_comes_within_robot_radius_of_the_robot(sensor_offset):
    robot = np.array([1.7, 0.4])                  # 0.3 m from the wall, robot radius 0.2
    pose = (robot[0] - sensor_offset, robot[1], 0.0)
    obstacles = see(pose, boxes=[wall()], robot_position=robot)
    assert_points_covered(obstacles)
    reach = np.hypot(*(obstacles.centers - robot).T) - obstacles.radii
    assert reach.min() > ROBOT_RADIUS
    assert not obstacles.robot_covered


def test_a_robot_touching_a_wall_keeps_the_wall_covered_and_reports_nothing():
    robot = np.array([1.85, 0.4])                 # 0.15 m from the wall: points within 0.2
    obstacles = see((robot[0], robot[1], 0.0), boxes=[wall()])
    assert_points_covered(obstacles)
    reach = np.hypot(*(obstacles.centers - robot).T) - obstacles.radii
    assert reach.min() <= ROBOT_RADIUS            # the circles of the touched wall may
    assert not obstacles.robot_covered


# --- the per-step safety check --------------------------------------------------------------

def brute_clearance(q, segments):
    a, b = segments[:, 0], segments[:, 1]
    best = np.inf
    for k in range(len(segments)):
        ab = b[k] - a[k]
        length2 = float(np.dot(ab, ab))
        t = 0.0 if length2 <= 1e-12 else np.clip(np.dot(q - a[k], ab) / length2, 0.0, 1.0)
        best = min(best, float(np.hypot(*(q - a[k] - t * ab))))
    return best


COORD = st.floats(-5.0, 5.0, allow_nan=False)
POINT = st.tuples(COORD, COORD)


@PROPERTIES
@given(st.lists(st.tuples(POINT, POINT), min_size=1, max_size=12),
       st.lists(POINT, min_size=1, max_size=5))
def test_segment_clearance_is_the_distance_to_the_nearest_segment(segments, queries):
    segments = np.array(segments, dtype=float)
    queries = np.array(queries, dtype=float)
    expected = [brute_clearance(q, segments) for q in queries]
    assert segment_clearance(queries, segments) == pytest.approx(expected, abs=1e-6)
    assert segment_clearance(queries[0], segments) == pytest.approx(expected[0], abs=1e-6)
    assert isinstance(segment_clearance(queries[0], segments), float)


def test_clearance_without_segments_is_infinite():
    empty = np.empty((0, 2, 2))
    assert segment_clearance(np.zeros(2), empty) == math.inf
    assert np.all(np.isinf(segment_clearance(np.zeros((3, 2)), empty)))


def test_an_empty_scan_has_no_obstacles():
    obstacles = convert(np.full(360, np.inf))
    assert isinstance(obstacles, ScanObstacles)
    assert obstacles.centers.shape == (0, 2) and obstacles.segments.shape == (0, 2, 2)
    assert obstacles.clearance(np.zeros(2)) == math.inf


# --- properties over random scans -----------------------------------------------------------

@st.composite
def scenes(draw):
    """Draw a room (or open space) with pillars and boxes, and a sensor pose in free space."""
    extent = draw(st.floats(2.0, 6.0))
    room = extent if draw(st.integers(0, 3)) else None
    place = st.floats(-extent, extent)
    circles = draw(st.lists(st.tuples(place, place, st.floats(0.05, 0.6)), max_size=4))
    boxes = [(x, y, x + w, y + h) for x, y, w, h in draw(st.lists(
        st.tuples(place, place, st.floats(0.1, 1.5), st.floats(0.1, 1.5)), max_size=3))]
    pose = (draw(st.floats(-extent + 0.3, extent - 0.3)),
            draw(st.floats(-extent + 0.3, extent - 0.3)), draw(st.floats(-math.pi, math.pi)))
    assume(all(math.hypot(pose[0] - x, pose[1] - y) > r + 0.05 for x, y, r in circles))
    assume(all(not (x0 - 0.05 < pose[0] < x1 + 0.05 and y0 - 0.05 < pose[1] < y1 + 0.05)
               for x0, y0, x1, y1 in boxes))
    n_beams = draw(st.sampled_from([90, 360, 720]))
    noise = draw(st.sampled_from([0.0, 0.005, 0.02]))
    robot_radius = draw(st.floats(0.05, 0.4))
    ranges = simulate_scan(pose, circles, boxes, room, n_beams, RANGE_MIN, RANGE_MAX,
                           noise=noise, seed=draw(st.integers(0, 1000)))
    workspace = ((0.0, 0.0), draw(st.floats(1.05, 1.5)) * extent)
    return ranges, pose, workspace, robot_radius


@PROPERTIES
@given(scenes())
def test_property_every_point_is_a_valid_range_inside_the_workspace_and_a_circle(scene):
    ranges, pose, workspace, robot_radius = scene
    obstacles = convert(ranges, pose, workspace=workspace, robot_radius=robot_radius)
    assert_points_covered(obstacles)
    r = ranges[obstacles.beam_indices]
    assert np.all((r >= RANGE_MIN) & (r < RANGE_MAX))
    assert np.all(np.hypot(*obstacles.points.T) <= workspace[1] + EPS)
    valid = (ranges >= RANGE_MIN) & (ranges < RANGE_MAX)
    assert len(obstacles.points) <= np.count_nonzero(valid)


@PROPERTIES
@given(scenes())
def test_property_no_circle_reaches_the_robot_unless_one_of_its_points_does(scene):
    ranges, pose, workspace, robot_radius = scene
    obstacles = convert(ranges, pose, workspace=workspace, robot_radius=robot_radius)
    robot = np.array(pose[:2])
    reach = np.hypot(*(obstacles.centers - robot).T) - obstacles.radii
    near = np.zeros(len(obstacles.radii), dtype=bool)
    close = np.hypot(*(obstacles.points - robot).T) <= robot_radius
    near[obstacles.circle_of_point[close]] = True
    assert np.all((reach > robot_radius) | near)
    assert not obstacles.robot_covered


@PROPERTIES
@given(scenes())
def test_property_segments_join_close_points_of_one_object_and_miss_none(scene):
    ranges, pose, workspace, robot_radius = scene
    obstacles = convert(ranges, pose, workspace=workspace, robot_radius=robot_radius)
    join = max(TOLERANCE, 2.0 * robot_radius)
    length = np.hypot(*(obstacles.segments[:, 1] - obstacles.segments[:, 0]).T)
    assert np.all(length < join)
    ends = obstacles.segments.reshape(-1, 2)
    if len(obstacles.points):
        assert np.all(obstacles.clearance(obstacles.points) <= EPS)
        assert len(np.unique(ends, axis=0)) == len(np.unique(obstacles.points, axis=0))


@pytest.mark.parametrize('singles', [0.1, 0.95])
def test_whole_object_circles_of_groups_are_those_of_each_group_alone(singles):
    """The circles of many groups at once are those of every group alone (both fit paths)."""
    rng = np.random.default_rng(5)
    sizes = np.where(rng.random(60) < singles, rng.integers(1, 3, 60), rng.integers(3, 12, 60))
    groups = []
    for size in sizes:
        centre, radius = rng.uniform(-5.0, 5.0, 2), rng.uniform(0.1, 0.6)
        angle = rng.uniform(0.0, 2.0, size) + np.arange(size) * 0.2
        groups.append(centre + radius * np.column_stack([np.cos(angle), np.sin(angle)])
                      + rng.normal(0.0, 0.01, (size, 2)) * (rng.random() < 0.5))
    pts = np.concatenate(groups)
    starts = np.concatenate(([0], np.cumsum(sizes)[:-1]))
    owner = np.repeat(np.arange(len(sizes)), sizes)
    options = (np.zeros(2), 0.05, 1.0, 0.03)
    centers, radii, round_ = object_circles(pts[:, 0].copy(), pts[:, 1].copy(), starts,
                                            sizes, owner, *options)
    assert round_.any() and not round_.all()
    for g, points in enumerate(groups):
        alone = object_circles(points[:, 0].copy(), points[:, 1].copy(), np.array([0]),
                               sizes[g:g + 1], np.zeros(len(points), dtype=int), *options)
        assert np.array_equal(centers[g], alone[0][0]) and radii[g] == alone[1][0]
        assert round_[g] == alone[2][0]
