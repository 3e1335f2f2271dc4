# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The bin rule of perception/scan_points.py: a bounded, conservative scan of any size."""

import math
import tracemalloc

from hypothesis import given, HealthCheck, settings, strategies as st
import numpy as np
import pytest

from apf_planner.perception.scan_obstacles import scan_to_obstacles
from apf_planner.perception.scan_points import bin_points, MAX_BINS, MAX_LAYERS
from apf_planner.sim.scan_simulation import simulate_scan
from apf_planner.world.free_space import FreeSpace
from apf_planner.world.geometry import point_segment_distance

RANGE_MIN, RANGE_MAX = 0.05, 12.0
ROBOT_RADIUS = 0.2
WORKSPACE = ((0.0, 0.0), 30.0)
TOL = 1e-9
PROPERTIES = settings(max_examples=40, deadline=None, derandomize=True,
                      suppress_health_check=[HealthCheck.too_slow])


def convert(ranges, pose=(0.0, 0.0, 0.0), **options):
    ranges = np.asarray(ranges, dtype=float)
    return scan_to_obstacles(ranges, -math.pi, 2.0 * math.pi / ranges.size, RANGE_MIN,
                             RANGE_MAX, pose, WORKSPACE[0], WORKSPACE[1], ROBOT_RADIUS, 0.1,
                             **options)


def real_points(ranges, pose=(0.0, 0.0, 0.0)):
    """Every finite in-range return (the workspace holds them all) as (N, 2) points."""
    ranges = np.asarray(ranges, dtype=float)
    theta = pose[2] - math.pi + 2.0 * math.pi / ranges.size * np.arange(ranges.size)
    with np.errstate(invalid='ignore'):
        valid = (ranges >= RANGE_MIN) & (ranges < RANGE_MAX)
    return np.column_stack([pose[0] + ranges[valid] * np.cos(theta[valid]),
                            pose[1] + ranges[valid] * np.sin(theta[valid])])


def outside_segments(points, segments):
    """How far each point lies outside every segment's reach |s| / 2 (<= 0: covered)."""
    half = 0.5 * np.hypot(*(segments[:, 1] - segments[:, 0]).T)
    out = np.full(len(points), np.inf)
    for lo in range(0, len(points), 256):
        d = point_segment_distance(points[lo:lo + 256, None], segments[None, :, 0],
                                   segments[None, :, 1]) - half
        out[lo:lo + 256] = d.min(axis=1)
    return out


def noisy(n, seed=0, share=1.0):
    """A room scan whose ``share`` of beams are replaced by uniform random ranges."""
    rng = np.random.default_rng(seed)
    ranges = simulate_scan((0.3, -0.2, 0.4), [(2.0, 1.0, 0.3), (-1.0, -2.0, 0.5)],
                           [(1.0, -3.0, 2.0, -2.0)], 4.0, n, RANGE_MIN, RANGE_MAX, noise=0.01,
                           seed=seed)
    swap = rng.random(n) < share
    ranges[swap] = rng.uniform(0.0, 1.2 * RANGE_MAX, np.count_nonzero(swap))
    ranges[rng.random(n) < 0.02] = np.nan
    return ranges


def test_a_scan_of_at_most_max_bins_beams_passes_unchanged():
    ranges = noisy(MAX_BINS, share=0.3)
    binned, whole = convert(ranges), convert(ranges, max_bins=10 * MAX_BINS)
    assert binned.covers.shape == (0, 2, 2)
    for name in ('centers', 'radii', 'points', 'segments', 'beam_indices'):
        assert np.array_equal(getattr(binned, name), getattr(whole, name))


def test_every_bin_keeps_its_nearest_return_only():
    n = 5 * MAX_BINS + 3
    ranges = noisy(n, share=1.0)
    obstacles = convert(ranges)
    group = math.ceil(n / MAX_BINS)
    kept = np.sort(obstacles.beam_indices)
    assert len(kept) <= MAX_BINS
    assert len(np.unique(kept // group)) == len(kept)           # one point per bin
    with np.errstate(invalid='ignore'):
        valid = np.where((ranges >= RANGE_MIN) & (ranges < RANGE_MAX), ranges, np.inf)
    nearest = np.minimum.reduceat(valid, np.arange(0, n, group))
    assert np.array_equal(ranges[kept], nearest[kept // group])
    assert np.count_nonzero(np.isfinite(nearest)) == len(kept)  # no bin with a return lost


@pytest.mark.parametrize('seed', range(3))
def test_bins_of_two_beams_keep_the_nearer_return_the_first_on_a_tie(seed):
    """Bins of two beams (their own sort in bin_points) keep what a stable sort keeps."""
    rng = np.random.default_rng(seed)
    n = 400
    ranges = rng.uniform(1.0, 5.0, n)
    tie = rng.random(n // 2) < 0.5
    ranges[1::2][tie] = ranges[0::2][tie]              # equal ranges in half of the bins
    ranges[rng.random(n) < 0.2] = np.nan               # and bins of one or no return
    beams = np.isfinite(ranges).nonzero()[0]
    theta = rng.uniform(-math.pi, math.pi, n)
    pts = np.column_stack([ranges * np.cos(theta), ranges * np.sin(theta)])[beams]
    kept_pts, kept_beams, covers = bin_points(pts, beams, ranges, n, max_bins=n // 2)
    table = np.where(np.isfinite(ranges), ranges, np.inf).reshape(-1, 2)
    first = np.argsort(table, axis=1, kind='stable')[:, 0] + np.arange(0, n, 2)
    want = first[np.isfinite(table).any(axis=1)]
    assert np.array_equal(kept_beams, want)
    assert np.array_equal(kept_pts, np.column_stack([ranges * np.cos(theta),
                                                     ranges * np.sin(theta)])[want])
    lone = np.isfinite(table).sum(axis=1) == 1         # every other return: a cover's
    assert len(covers) == np.count_nonzero(~lone & np.isfinite(table).any(axis=1))


def test_a_wall_behind_an_edge_gets_tight_covers_not_one_long_one():
    # beams of one bin: a pillar's edge at 2 m, then a wall at 8 m
    pts = np.array([[2.0, 0.0], [2.0, 0.001], [8.0, 0.01], [8.0, 0.012]])
    beams = np.arange(4)
    ranges = np.hypot(*pts.T)
    kept, _, covers = bin_points(pts, beams, ranges, 8, max_bins=2)
    assert np.array_equal(kept, pts[:1])
    assert 1 <= len(covers) <= MAX_LAYERS
    assert np.all(np.hypot(*(covers[:, 1] - covers[:, 0]).T) < 0.05)
    assert np.all(outside_segments(pts[1:], covers) <= TOL)    # the kept one: a polyline


def test_a_bin_has_at_most_max_layers_covers():
    pts = np.column_stack([np.linspace(1.0, 11.0, 40), np.zeros(40)])
    _, _, covers = bin_points(pts, np.arange(40), pts[:, 0], 40, max_bins=1)
    assert len(covers) == MAX_LAYERS
    assert np.all(outside_segments(pts, covers) <= TOL)


@pytest.mark.parametrize('group', range(2, MAX_LAYERS + 3))
def test_a_bin_of_distinct_ranges_has_a_layer_each_up_to_max_layers(group):
    """Every gap of a bin cuts while there are at most MAX_LAYERS layers (the widest first)."""
    ranges = 1.0 + np.arange(group) ** 2  # distinct, the widest gaps last
    pts = np.column_stack([ranges, np.zeros(group)])
    kept, _, covers = bin_points(pts, np.arange(group), ranges, group, max_bins=1)
    assert np.array_equal(kept, pts[:1])
    cuts = np.sort(np.argsort(-np.diff(ranges), kind='stable')[:MAX_LAYERS - 1]) + 1
    layers = [(layer[0], layer[-1]) for layer in np.split(ranges, cuts)]
    if layers[0] == (ranges[0], ranges[0]):
        layers = layers[1:]                  # a lone kept point is in the polylines
    np.testing.assert_allclose(covers[:, :, 0], layers, atol=TOL)  # collinear: exact ends
    assert np.all(outside_segments(pts[1:], covers) <= TOL)


def test_max_bins_below_one_is_refused():
    with pytest.raises(ValueError, match='max_bins'):
        convert(noisy(100), max_bins=0)


@st.composite
def scans(draw):
    """Beam count, noise (range noise, share of random ranges) and geometry."""
    n = draw(st.sampled_from([500, 2 * MAX_BINS + 1, 3 * MAX_BINS, 10 ** 4]))
    rng = np.random.default_rng(draw(st.integers(0, 10 ** 6)))
    extent = draw(st.floats(1.5, 6.0))
    circles = [(x, y, r) for x, y, r in zip(rng.uniform(-extent, extent, 4),
                                            rng.uniform(-extent, extent, 4),
                                            rng.uniform(0.05, 0.6, 4))
               if math.hypot(x, y) > r + 0.1][:draw(st.integers(0, 4))]
    room = extent if draw(st.booleans()) else None
    ranges = simulate_scan((0.0, 0.0, 0.0), circles, (), room, n, RANGE_MIN, RANGE_MAX,
                           noise=draw(st.sampled_from([0.0, 0.01, 0.1])),
                           seed=draw(st.integers(0, 100)))
    share = draw(st.sampled_from([0.0, 0.05, 1.0]))
    swap = rng.random(n) < share
    ranges[swap] = rng.uniform(0.0, 1.2 * RANGE_MAX, np.count_nonzero(swap))
    return ranges


@PROPERTIES
@given(scans())
def test_property_every_real_return_is_covered_by_the_safety_shapes(ranges):
    obstacles = convert(ranges)
    points = real_points(ranges)
    if len(points) == 0:
        assert obstacles.segments.shape == (0, 2, 2)
        return
    assert np.all(outside_segments(points, obstacles.segments) <= TOL)
    free = FreeSpace(WORKSPACE[0], WORKSPACE[1], robot_radius=ROBOT_RADIUS,
                     segments=obstacles.segments)
    assert all(free.clearance(x, y) <= TOL - ROBOT_RADIUS for x, y in points[::7])
    # the planning circles hold every point the planning rules were given
    own = obstacles.circle_of_point
    gap = np.hypot(*(obstacles.points - obstacles.centers[own]).T) - obstacles.radii[own]
    assert np.all(gap <= TOL)
    assert len(obstacles.points) <= MAX_BINS
    assert len(obstacles.covers) <= MAX_LAYERS * MAX_BINS


def test_a_noisy_scan_of_10_5_beams_takes_bounded_memory():
    ranges = noisy(10 ** 5, share=1.0)
    tracemalloc.start()
    try:
        obstacles = convert(ranges)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    # 10^5 beams are 0.8 MB per float array: O(n) means a few tens of arrays; the
    # quadratic pipeline asked for 3 GiB here
    assert peak < 64 * 2 ** 20, peak / 2 ** 20
    assert len(obstacles.radii) <= MAX_BINS
    assert len(obstacles.segments) <= (1 + MAX_LAYERS) * MAX_BINS + MAX_BINS


def test_without_bins_a_cluster_per_beam_costs_linear_memory():
    # every beam its own object: thousands of circles through the conflict rounds
    peaks = []
    for n in (4000, 16000):
        ranges = noisy(n, seed=1, share=1.0)
        tracemalloc.start()
        try:
            convert(ranges, max_bins=n)
            peaks.append(tracemalloc.get_traced_memory()[1])
        finally:
            tracemalloc.stop()
    assert peaks[1] < 8.0 * peaks[0], [p / 2 ** 20 for p in peaks]   # quadratic: 16 times
