# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
From any circles to a valid sphere world, without losing occupied space.

One rule per test (see apf_planner/sphere_world.py), then properties over random circle sets.
"""

import math

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from apf_planner.world.builder import build_sphere_world, GROW_MARGIN, SphereWorld
from apf_planner.world.enclosing import enclosing_circle
from apf_planner.world.world import InvalidWorldError, World

SETTINGS = settings(derandomize=True, max_examples=120, deadline=None)


def build(circles, radius=10.0, robot_radius=0.0, keep_free=(),
          max_inflation=np.inf) -> SphereWorld:
    """Build with rule 2 alone (no shrinking) unless ``max_inflation`` is given."""
    circles = np.asarray(circles, dtype=float).reshape(-1, 3)
    return build_sphere_world([0.0, 0.0], radius, circles[:, :2], circles[:, 2],
                              robot_radius=robot_radius, keep_free=keep_free,
                              max_inflation=max_inflation)


def obstacles(result: SphereWorld) -> list:
    world = result.world
    return np.column_stack([world.obstacle_centers, world.obstacle_radii]).tolist()


def encloses(center, radius, circles) -> bool:
    circles = np.asarray(circles, dtype=float).reshape(-1, 3)
    return bool(np.all(np.hypot(*(circles[:, :2] - center).T) + circles[:, 2] <= radius))


# Rule 2: merging.

def test_a_disjoint_input_comes_back_unchanged_in_the_same_order():
    circles = [[3.0, 0.0, 1.0], [-4.0, 2.0, 0.5], [0.0, -5.0, 2.0]]
    result = build(circles)
    assert obstacles(result) == circles
    assert result.merged == 0 and result.rounds == 0
    assert [s.tolist() for s in result.source_index] == [[0], [1], [2]]
    assert result.world.radius == 10.0 and not result.grown_workspace


def test_two_overlapping_circles_become_their_smallest_enclosing_circle():
    result = build([[0.0, 0.0, 1.0], [1.5, 0.0, 1.0]])
    (x, y, r), = obstacles(result)
    assert (x, y, r) == pytest.approx((0.75, 0.0, 1.75))
    assert result.merged == 1
    assert result.source_index[0].tolist() == [0, 1]


def test_touching_circles_merge():
    result = build([[0.0, 0.0, 1.0], [3.0, 4.0, 4.0]])
    assert result.world.num_obstacles == 1


def test_a_circle_inside_another_merges_into_the_outer_one():
    result = build([[1.0, 1.0, 3.0], [1.5, 1.0, 0.5]])
    assert obstacles(result) == [pytest.approx([1.0, 1.0, 3.0])]


def test_a_chain_of_three_overlapping_in_sequence_becomes_one_circle():
    circles = [[-3.0, 0.0, 1.0], [-1.0, 0.0, 1.3], [1.2, 0.0, 1.0]]
    assert 4.2 > 1.0 + 1.0  # the two ends do not overlap each other
    result = build(circles)
    (x, y, r), = obstacles(result)
    assert (x, y, r) == pytest.approx((-0.9, 0.0, 3.1))  # spans x in [-4, 2.2]
    assert result.source_index[0].tolist() == [0, 1, 2]


def test_a_merge_whose_circle_swallows_a_third_circle_cascades():
    # The first two merge into the circle about (0, 0) of radius 1.9, which then overlaps the
    # third circle, though neither of the first two does.
    circles = [[-0.9, 0.0, 1.0], [0.9, 0.0, 1.0], [0.0, 2.3, 0.5]]
    assert np.all(np.hypot(*(np.array(circles)[:2, :2] - [0.0, 2.3]).T) > 1.5)
    result = build(circles)
    assert result.world.num_obstacles == 1
    assert result.rounds == 2
    assert encloses(result.world.obstacle_centers[0], result.world.obstacle_radii[0], circles)


def test_robot_radius_makes_near_touching_circles_merge():
    circles = [[0.0, 0.0, 1.0], [2.1, 0.0, 1.0]]  # a 0.1 m gap
    assert build(circles, robot_radius=0.04).world.num_obstacles == 2
    assert build(circles, robot_radius=0.05).world.num_obstacles == 1


def test_planning_obstacles_follow_their_smallest_input_index():
    circles = [[0.0, 0.0, 1.0], [5.0, 5.0, 0.5], [1.5, 0.0, 1.0], [-5.0, 5.0, 0.5]]
    result = build(circles)
    assert [s.tolist() for s in result.source_index] == [[0, 2], [1], [3]]
    assert obstacles(result)[1:] == [circles[1], circles[3]]


# Rule 3: straddling the workspace boundary.

def test_a_straddling_pillar_grows_the_workspace_and_stays_a_whole_obstacle():
    result = build([[9.5, 0.0, 1.0], [0.0, 0.0, 1.0]], robot_radius=0.2)
    assert result.grown_workspace
    assert obstacles(result) == [[9.5, 0.0, 1.0], [0.0, 0.0, 1.0]]
    assert result.world.radius == pytest.approx(9.5 + 1.0 + 2 * 0.2 + GROW_MARGIN)
    assert result.workspace_radius == 10.0


def test_a_pillar_that_only_its_grown_disk_pushes_out_still_grows_the_workspace():
    result = build([[8.6, 0.0, 1.0]], robot_radius=0.25)  # 9.6 < 10, but 9.85 >= 9.75
    assert result.grown_workspace
    assert result.world.radius > 8.6 + 1.0 + 0.5


# Rule 1: outside the workspace.

def test_a_circle_entirely_outside_the_workspace_is_ignored():
    result = build([[0.0, 0.0, 1.0], [12.0, 0.0, 2.0], [0.0, -15.0, 3.0]])
    assert result.ignored.tolist() == [1, 2]  # the second one touches the boundary outside
    assert obstacles(result) == [[0.0, 0.0, 1.0]]
    assert result.owner.tolist() == [0, -1, -1]
    assert not result.grown_workspace


def test_a_circle_that_reaches_barely_inside_is_kept():
    result = build([[13.0, 0.0, 3.0 + 1e-6]])
    assert result.ignored.size == 0 and result.world.num_obstacles == 1


# Rule 0: defensive dropping.

def test_non_finite_and_non_positive_inputs_are_dropped_and_reported():
    circles = [[0.0, 0.0, 1.0], [np.nan, 0.0, 1.0], [3.0, 0.0, 0.0], [3.0, 3.0, -1.0],
               [5.0, 0.0, np.inf], [-4.0, 0.0, 1.0]]
    result = build(circles)
    assert result.dropped.tolist() == [1, 2, 3, 4]
    assert obstacles(result) == [[0.0, 0.0, 1.0], [-4.0, 0.0, 1.0]]


# keep_free and covering.

def test_keep_free_reports_a_goal_inside_an_input_and_no_merge_swallows_the_robot():
    # The robot at (0, 1.2) is free beside the two circles, but would be 0.7 m deep inside
    # their merged circle (rule 2b shrinks them apart instead); the goal is in the third.
    circles = [[-0.9, 0.0, 1.0], [0.9, 0.0, 1.0], [6.0, 6.0, 1.0]]
    robot, goal, elsewhere = [0.0, 1.2], [6.0, 6.5], [-6.0, -6.0]
    result = build(circles, keep_free=[robot, goal, elsewhere])
    third = result.owner[2]
    assert result.covered == {1: third}
    assert result.covering(robot) == []
    assert result.covering(goal) == [2]
    assert result.covering(elsewhere) == []


def test_keep_free_counts_the_robot_radius():
    result = build([[0.0, 0.0, 1.0]], robot_radius=0.3, keep_free=[[1.25, 0.0], [1.35, 0.0]])
    assert result.covered == {0: 0}


# The workspace itself.

def test_no_circles_give_an_empty_world():
    result = build(np.zeros((0, 3)), keep_free=[[0.0, 0.0]])
    assert result.world.num_obstacles == 0 and result.covered == {}


def test_a_robot_that_does_not_fit_is_an_invalid_world():
    with pytest.raises(InvalidWorldError, match='does not fit'):
        build([[0.0, 0.0, 1.0]], radius=1.0, robot_radius=1.0)


def test_mismatched_centres_and_radii_raise():
    with pytest.raises(ValueError, match='2 circle centres but 3 radii'):
        build_sphere_world([0.0, 0.0], 10.0, np.zeros((2, 2)), np.ones(3))


# The enclosing circle.

def test_the_enclosing_circle_of_three_equal_circles_is_their_circumcircle_grown():
    corners = [[math.cos(a), math.sin(a)] for a in (0.3, 0.3 + 2 * math.pi / 3,
                                                    0.3 + 4 * math.pi / 3)]
    center, radius = enclosing_circle(np.array(corners) * 2.0 + [1.0, -1.0], [0.5] * 3)
    assert center.tolist() == pytest.approx([1.0, -1.0])
    assert radius == pytest.approx(2.5)


def test_the_enclosing_circle_ignores_circles_well_inside():
    center, radius = enclosing_circle([[0.0, 0.0], [4.0, 0.0], [2.0, 0.3], [1.0, -0.2]],
                                      [1.0, 1.0, 0.2, 0.5])
    assert center.tolist() == pytest.approx([2.0, 0.0])
    assert radius == pytest.approx(3.0)


CIRCLE_SETS = st.lists(st.tuples(st.floats(-10, 10), st.floats(-10, 10), st.floats(0.01, 5)),
                       min_size=1, max_size=25).map(lambda c: np.array(c).reshape(-1, 3))


@SETTINGS
@given(CIRCLE_SETS)
def test_the_enclosing_circle_encloses_and_no_nearby_centre_does_better(circles):
    center, radius = enclosing_circle(circles[:, :2], circles[:, 2])
    assert encloses(center, radius, circles)
    # The enclosing radius is convex in the centre: a local minimum is the global one.
    step = 1e-5 * (1.0 + radius)
    for angle in np.linspace(0.0, 2 * np.pi, 16, endpoint=False):
        moved = center + step * np.array([math.cos(angle), math.sin(angle)])
        reach = np.max(np.hypot(*(circles[:, :2] - moved).T) + circles[:, 2])
        assert reach >= radius - 1e-9 * (1.0 + radius)


# Properties over random circle sets.

CIRCLES = st.one_of(
    st.lists(st.tuples(st.floats(-14, 14), st.floats(-14, 14), st.floats(0.05, 4)),
             max_size=40),
    # Half-metre lattice: exact touching, equal circles and exact boundary cases.
    st.lists(st.tuples(st.integers(-24, 24), st.integers(-24, 24), st.integers(1, 6)),
             max_size=40).map(lambda c: [(x / 2, y / 2, r / 2) for x, y, r in c]),
).map(lambda c: np.array(c, dtype=float).reshape(-1, 3))
CASES = st.tuples(CIRCLES, st.floats(3.0, 12.0), st.sampled_from([0.0, 0.1, 0.35]))


def boundary_points(circles, count=8):
    """Points on the rim of every circle, (N, count, 2)."""
    angle = np.linspace(0.0, 2 * np.pi, count, endpoint=False)
    rim = np.stack([np.cos(angle), np.sin(angle)], axis=-1)
    return circles[:, None, :2] + circles[:, 2, None, None] * rim


@SETTINGS
@given(CASES)
def test_every_kept_input_lies_inside_its_planning_disk(case):
    circles, radius, robot_radius = case
    result = build(circles, radius, robot_radius)
    world = result.world
    kept = np.flatnonzero(result.owner >= 0)
    assert sorted(kept.tolist() + result.ignored.tolist()) == list(range(len(circles)))
    owner = result.owner[kept]
    center, big = world.obstacle_centers[owner], world.obstacle_radii[owner]
    assert np.all(np.hypot(*(circles[kept, :2] - center).T) + circles[kept, 2] <= big)
    rim = boundary_points(circles[kept])
    rounding = 1e-12 * (1.0 + np.abs(center).max(axis=1, initial=0.0) + big)
    assert np.all(np.hypot(*(rim - center[:, None, :]).transpose(2, 0, 1))
                  <= (big + rounding)[:, None])
    assert result.merged == len(kept) - world.num_obstacles


@SETTINGS
@given(CASES)
def test_the_planning_world_is_valid_disjoint_and_inside_its_workspace(case):
    circles, radius, robot_radius = case
    world = build(circles, radius, robot_radius).world
    World(world.center, world.radius, world.obstacle_centers, world.obstacle_radii,
          world.robot_radius)
    grown = world.effective_radii
    diff = world.obstacle_centers[:, None, :] - world.obstacle_centers[None, :, :]
    gap = np.hypot(diff[..., 0], diff[..., 1]) - (grown[:, None] + grown[None, :])
    np.fill_diagonal(gap, np.inf)
    assert np.all(gap > 0.0)
    assert np.all(np.hypot(*(world.obstacle_centers).T) + grown < world.effective_radius)
    assert world.radius >= radius


@SETTINGS
@given(CASES)
def test_exactly_the_circles_entirely_outside_are_ignored(case):
    circles, radius, robot_radius = case
    result = build(circles, radius, robot_radius)
    outside = np.hypot(*circles[:, :2].T) - circles[:, 2] >= radius
    assert result.ignored.tolist() == np.flatnonzero(outside).tolist()


@SETTINGS
@given(CASES)
def test_the_workspace_grows_only_when_an_obstacle_would_not_fit(case):
    circles, radius, robot_radius = case
    result = build(circles, radius, robot_radius)
    world = result.world
    if not result.grown_workspace:
        assert world.radius == radius
        return
    reach = np.hypot(*world.obstacle_centers.T) + world.obstacle_radii + 2 * robot_radius
    assert np.any(reach >= radius)
    assert world.radius == pytest.approx(reach.max() + GROW_MARGIN)


@SETTINGS
@given(CASES)
def test_an_input_that_is_already_a_valid_world_comes_back_unchanged(case):
    circles, radius, robot_radius = case
    keep = []
    for k, (x, y, r) in enumerate(circles):
        grown = r + robot_radius
        fits = math.hypot(x, y) + grown < radius - robot_radius - 1e-6
        apart = all(math.hypot(x - circles[m, 0], y - circles[m, 1])
                    > grown + circles[m, 2] + robot_radius + 1e-6 for m in keep)
        if fits and apart:
            keep.append(k)
    valid = circles[keep]
    result = build(valid, radius, robot_radius)
    assert obstacles(result) == valid.tolist()
    assert result.world.radius == radius and result.rounds == 0


# ----------------------------------------------------------------- rule 2b: shrink apart
def test_a_wall_seen_as_a_chain_of_circles_is_not_merged_into_one_circle():
    # Ten circles of radius 0.3 along y = 4, 0.55 m apart: they touch once grown by 0.2 m.
    wall = [[x, 4.0, 0.3] for x in np.arange(-2.5, 3.0, 0.55)]
    result = build(wall, robot_radius=0.2, max_inflation=4.0)
    world = result.world
    assert world.num_obstacles == len(wall) and result.merged == 0
    assert np.allclose(world.obstacle_centers, np.array(wall)[:, :2])
    assert np.all(world.obstacle_radii < 0.3) and world.is_free(np.array([0.0, 0.0]))


def test_a_merge_that_would_cover_the_robot_shrinks_the_circles_apart_instead():
    circles = [[-0.9, 0.0, 1.0], [0.9, 0.0, 1.0]]
    robot = [0.0, 1.2]
    result = build(circles, keep_free=[robot], max_inflation=4.0)
    assert result.world.num_obstacles == 2 and result.covered == {}
    assert result.world.is_free(np.array(robot))


def test_two_overlapping_pillars_are_still_merged_by_default():
    result = build_sphere_world([0.0, 0.0], 10.0, np.array([[0.0, 0.0], [1.5, 0.0]]),
                                np.array([1.0, 1.0]))
    assert result.world.num_obstacles == 1 and result.shrunk == 0


@SETTINGS
@given(CASES)
def test_with_shrinking_the_planning_world_is_valid_and_keeps_the_robot_free(case):
    circles, radius, robot_radius = case
    robot = np.array([0.0, 0.0])
    free = np.hypot(*circles[:, :2].T) - circles[:, 2] - robot_radius > 1e-6
    circles = circles[free]
    result = build_sphere_world([0.0, 0.0], radius, circles[:, :2], circles[:, 2],
                                robot_radius=robot_radius, keep_free=[robot],
                                clear_keep_free=True)
    assert result.covered == {}
    assert result.world.num_obstacles <= len(circles)


def test_a_robot_at_the_surface_of_a_merged_obstacle_does_not_dissolve_it():
    # The robot at (0, 1.5) is 0.4 m inside the enclosing circle (0, 0, 1.9) of the two: less
    # than COVER_DEPTH, so they merge and rule 2c shrinks the merged circle off the robot.
    circles = np.array([[-0.9, 0.0, 1.0], [0.9, 0.0, 1.0]])
    result = build_sphere_world([0.0, 0.0], 10.0, circles[:, :2], circles[:, 2],
                                keep_free=[[0.0, 1.5]], clear_keep_free=True)
    assert result.world.num_obstacles == 1
    assert result.world.obstacle_radii[0] == pytest.approx(1.5, abs=1e-5)
