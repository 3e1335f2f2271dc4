# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The plane geometry of world/geometry.py, one function per test, against brute force."""

import math

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from apf_planner.world.geometry import (is_full_scan, nearest_segment_distance, norm,
                                        point_segment_distance, principal_axis, ray_disk)

SETTINGS = settings(derandomize=True, max_examples=80, deadline=None)
coords = st.floats(-10.0, 10.0)


def test_norm_is_the_length_of_the_last_axis():
    v = np.array([[3.0, 4.0], [0.0, 0.0], [-5.0, 12.0]])
    assert np.array_equal(norm(v), [5.0, 0.0, 13.0])
    assert norm(np.array([1.0, 1.0])) == pytest.approx(math.sqrt(2.0))


@SETTINGS
@given(coords, coords, st.floats(-math.pi, math.pi), coords, coords, st.floats(0.1, 5.0))
def test_ray_disk_entry_and_exit_lie_on_the_circle(px, py, angle, cx, cy, r):
    ux, uy = math.cos(angle), math.sin(angle)
    hit = ray_disk(px - cx, py - cy, ux, uy, r)
    miss = abs((cx - px) * uy - (cy - py) * ux) - r      # distance of the line to the centre
    assert (hit.disc < 0.0) == (miss > 1e-9) or abs(miss) < 1e-6
    assert (hit.k < 0.0) == (math.hypot(px - cx, py - cy) < r) or \
        abs(math.hypot(px - cx, py - cy) - r) < 1e-9
    assert hit.b == pytest.approx(ux * (px - cx) + uy * (py - cy))
    if hit.disc >= 0.0:
        for t in (hit.entry, hit.exit):
            assert math.hypot(px + t * ux - cx, py + t * uy - cy) == pytest.approx(r, abs=1e-6)
        assert hit.entry <= hit.exit


def test_ray_disk_broadcasts_rays_against_circles():
    ux, uy = np.array([1.0, 0.0]), np.array([0.0, 1.0])          # two rays from the origin
    centers = np.array([[3.0, 0.0], [0.0, -3.0]])
    hit = ray_disk(-centers[:, 0], -centers[:, 1], ux[:, None], uy[:, None], 1.0)
    assert hit.entry.shape == (2, 2)
    assert hit.entry[0, 0] == pytest.approx(2.0) and hit.exit[0, 0] == pytest.approx(4.0)
    assert hit.entry[1, 1] == pytest.approx(-4.0)                 # behind the ray's origin
    assert hit.disc[0, 1] < 0.0 and hit.disc[1, 0] < 0.0          # misses


@SETTINGS
@given(coords, coords, coords, coords, coords, coords)
def test_point_segment_distance_is_the_smallest_distance_to_the_segment(qx, qy, ax, ay, bx, by):
    t = np.linspace(0.0, 1.0, 2001)
    samples = np.column_stack([ax + t * (bx - ax), ay + t * (by - ay)])
    brute = np.hypot(*(samples - [qx, qy]).T).min()
    d = point_segment_distance(np.array([qx, qy]), np.array([ax, ay]), np.array([bx, by]))
    assert d <= brute + 1e-9
    assert d >= brute - math.hypot(bx - ax, by - ay) / 2000.0 - 1e-9


def test_a_zero_length_segment_is_its_point():
    assert point_segment_distance(np.array([3.0, 4.0]), np.zeros(2), np.zeros(2)) == 5.0


def test_nearest_segment_distance_takes_the_nearest_and_keeps_the_shape():
    segments = np.array([[[0.0, 0.0], [1.0, 0.0]], [[5.0, 5.0], [5.0, 6.0]]])
    q = np.array([[0.5, 2.0], [5.0, 7.0], [3.0, 0.0]])
    assert nearest_segment_distance(q, segments) == pytest.approx([2.0, 1.0, 2.0])
    assert nearest_segment_distance(q.reshape(3, 1, 2), segments).shape == (3, 1)
    assert isinstance(nearest_segment_distance(q[0], segments), float)
    assert nearest_segment_distance(q[0], np.empty((0, 2, 2))) == math.inf


@SETTINGS
@given(st.floats(-math.pi, math.pi), st.floats(0.01, 0.5), st.integers(0, 1000))
def test_principal_axis_is_the_direction_of_largest_spread(angle, ratio, seed):
    rng = np.random.default_rng(seed)
    local = rng.standard_normal((200, 2)) * [1.0, ratio]
    axis = np.array([math.cos(angle), math.sin(angle)])
    points = local[:, :1] * axis + local[:, 1:] * [-axis[1], axis[0]]
    d = points - points.mean(axis=0)
    ax, ay = principal_axis((d[:, 0] * d[:, 1]).sum(), (d[:, 0] ** 2 - d[:, 1] ** 2).sum())
    _, vectors = np.linalg.eigh(d.T @ d)
    assert abs(ax * vectors[0, 1] + ay * vectors[1, 1]) == pytest.approx(1.0, abs=1e-9)
    assert math.hypot(ax, ay) == pytest.approx(1.0)


def test_a_full_scan_closes_the_turn_within_half_a_beam():
    assert is_full_scan(360, 2.0 * math.pi / 360)
    assert is_full_scan(360, -2.0 * math.pi / 360)               # clockwise lidars too
    assert is_full_scan(359, 2.0 * math.pi / 359.4)              # rounding: half a beam short
    assert not is_full_scan(359, 2.0 * math.pi / 360)            # one beam short
    assert not is_full_scan(180, 2.0 * math.pi / 360)
