# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The real free space of the safety check: circles as received, scan polylines, workspace."""

import numpy as np
import pytest

from apf_planner.world.free_space import FreeSpace


def test_the_clearance_is_to_the_nearest_circle_or_the_workspace_minus_the_robot_radius():
    free = FreeSpace([0.0, 0.0], 10.0, [[3.0, 0.0], [3.5, 0.0]], [1.0, 1.0], robot_radius=0.2)
    assert free.clearance(0.0, 0.0) == pytest.approx(3.0 - 1.0 - 0.2)
    assert free.clearance(0.0, 9.0) == pytest.approx(10.0 - 0.2 - 9.0)
    assert not free.is_free(3.2, 0.0)  # overlapping circles are fine for the check


def test_a_box_corner_between_two_beams_is_kept_off_by_half_their_chord():
    # Two scan points on either side of a corner at (1, 1): the chord between them cuts the
    # corner, so the robot must keep half the chord's length (plus its radius) from it.
    chord = np.array([[[0.8, 1.0], [1.0, 0.8]]])
    free = FreeSpace([0.0, 0.0], 10.0, robot_radius=0.1, segments=chord)
    corner_gap = np.hypot(0.1, 0.1)  # from the chord's midpoint to the corner
    x = y = 1.0 + 0.05 / np.sqrt(2.0)  # the body (0.1 m) would overlap the real corner
    assert not free.is_free(x, y)
    assert free.clearance(0.0, 0.0) == pytest.approx(
        np.hypot(0.9, 0.9) - 0.5 * np.hypot(0.2, 0.2) - 0.1)
    assert corner_gap <= 0.5 * np.hypot(0.2, 0.2) + 1e-12


def test_the_vectorised_clearances_are_the_clearance_of_each_point():
    from apf_planner.world.free_space import CombinedFreeSpace
    from apf_planner.world.grid_world import GridFreeSpace
    rng = np.random.default_rng(3)
    segments = rng.uniform(-3.0, 3.0, (20, 2, 2))
    shapes = FreeSpace([0.0, 0.0], 4.0, rng.uniform(-3.0, 3.0, (6, 2)), rng.uniform(0.1, 0.5, 6),
                       0.2, segments)
    mask = np.zeros((40, 40), dtype=bool)
    mask[10:14, 5:30] = True
    both = CombinedFreeSpace(GridFreeSpace(mask, 0.1, (-2.0, -2.0), 0.2), shapes)
    points = rng.uniform(-4.5, 4.5, (200, 2))
    for space in (shapes, both):
        np.testing.assert_allclose(space.clearances(points),
                                   [space.clearance(x, y) for x, y in points], atol=1e-12)
