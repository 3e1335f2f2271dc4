# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""Valid sphere worlds, and the messages that name what makes a world invalid."""

import math

import numpy as np
import pytest

from apf_planner.world.world import InvalidWorldError, World


def make(xs=(3.0,), ys=(0.0,), rs=(1.0,), radius=10.0, robot_radius=0.0):
    return World.from_lists([0.0, 0.0], radius, xs, ys, rs, robot_radius)


def test_surface_distance_is_centre_distance_minus_radius_minus_robot_radius():
    world = make(robot_radius=0.25)
    assert world.surface_distances(np.array([0.0, 0.0]))[0] == pytest.approx(3.0 - 1.25)


def test_clearance_includes_the_workspace_boundary():
    assert make().clearance(np.array([-9.5, 0.0])) == pytest.approx(0.5)


def test_overlapping_obstacles_are_named():
    with pytest.raises(InvalidWorldError, match=r'obstacle 0 .* overlaps obstacle 1'):
        make(xs=(0.0, 1.5), ys=(0.0, 0.0), rs=(1.0, 1.0))


def test_touching_obstacles_are_refused():
    with pytest.raises(InvalidWorldError, match='overlaps'):
        make(xs=(0.0, 2.0), ys=(0.0, 0.0), rs=(1.0, 1.0))


def test_robot_radius_can_make_obstacles_overlap():
    with pytest.raises(InvalidWorldError, match='once grown by robot_radius 0.3'):
        make(xs=(0.0, 2.5), ys=(0.0, 0.0), rs=(1.0, 1.0), robot_radius=0.3)


def test_obstacle_outside_the_workspace_is_named():
    with pytest.raises(InvalidWorldError, match=r'obstacle 1 .* not inside the workspace'):
        make(xs=(0.0, 9.5), ys=(0.0, 0.0), rs=(1.0, 1.0))


@pytest.mark.parametrize('bad', [math.nan, math.inf])
def test_non_finite_obstacle_centre_is_named(bad):
    with pytest.raises(InvalidWorldError, match='obstacle 0: centre .* not finite'):
        make(xs=(bad,))


@pytest.mark.parametrize('bad', [0.0, -1.0, math.nan])
def test_non_positive_or_nan_radius_is_named(bad):
    with pytest.raises(InvalidWorldError, match='obstacle 0: radius'):
        make(rs=(bad,))


def test_mismatched_obstacle_lists_are_refused():
    with pytest.raises(InvalidWorldError, match='same length'):
        World.from_lists([0.0, 0.0], 10.0, [1.0, 2.0], [1.0], [0.5])


def test_goal_inside_an_obstacle_is_named():
    with pytest.raises(InvalidWorldError, match=r'goal \(3.2, 0\) is inside obstacle 0'):
        make().check_free('goal', [3.2, 0.0])


def test_goal_outside_the_workspace_is_named():
    with pytest.raises(InvalidWorldError, match='start .* is outside the workspace'):
        make().check_free('start', [11.0, 0.0])


def test_nan_goal_is_named():
    with pytest.raises(InvalidWorldError, match='goal must be two finite numbers'):
        make().check_free('goal', [math.nan, 0.0])


def test_non_positive_workspace_radius_is_refused():
    with pytest.raises(InvalidWorldError, match='workspace.radius'):
        World.from_lists([0.0, 0.0], -1.0)


def test_overlap_check_scales_to_ten_thousand_obstacles():
    side = np.arange(100) * 0.15 - 7.4
    xs, ys = np.meshgrid(side, side)
    world = World.from_lists([0.0, 0.0], 11.0, xs.ravel(), ys.ravel(), np.full(10000, 0.05))
    assert world.num_obstacles == 10000
