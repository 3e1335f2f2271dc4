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
