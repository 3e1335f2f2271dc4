# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""Overlapping disk pairs and their components: the same answers as brute force, no M^2."""

import contextlib
import tracemalloc

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from apf_planner.world import disks as spatial
from apf_planner.world.disks import (connected_components, expand_ranges, iter_overlapping_pairs,
                                     overlap_components, overlapping_pairs)
from apf_planner.world.world import InvalidWorldError, World

SETTINGS = settings(derandomize=True, max_examples=150, deadline=None)


def brute_pairs(centers, radii, margin=0.0):
    """Every pair i < j with |c_i - c_j| <= r_i + r_j + margin, from the full matrix."""
    centers = np.asarray(centers, dtype=float).reshape(-1, 2)
    radii = np.asarray(radii, dtype=float).reshape(-1)
    diff = centers[:, None, :] - centers[None, :, :]
    near = np.hypot(diff[..., 0], diff[..., 1]) <= (radii[:, None] + radii[None, :]) + margin
    i, j = np.nonzero(np.triu(near, 1))
    return i, j


def brute_components(n, i, j):
    """Smallest node of each node's component, by repeated relaxation."""
    label = np.arange(n)
    changed = True
    while changed:
        changed = False
        for a, b in zip(i, j):
            low = min(label[a], label[b])
            if label[a] != low or label[b] != low:
                label[a] = label[b] = low
                changed = True
    return label


@contextlib.contextmanager
def dense_max(value):
    """Use the dense comparison up to ``value`` disks (0: the grids always)."""
    kept = spatial.DENSE_MAX
    spatial.DENSE_MAX = value
    try:
        yield
    finally:
        spatial.DENSE_MAX = kept


#: The grids, and the dense comparison for every set (the two must give the same pairs).
BOTH_WAYS = (0, 10 ** 9)


def assert_same_pairs(centers, radii, margin=0.0):
    want_i, want_j = brute_pairs(centers, radii, margin)
    for limit in BOTH_WAYS:
        with dense_max(limit):
            got_i, got_j = overlapping_pairs(centers, radii, margin)
        np.testing.assert_array_equal(got_i, want_i)
        np.testing.assert_array_equal(got_j, want_j)


# Disks on a half-metre lattice: equal centres, zero radii and exact touching are common.
LATTICE_DISKS = st.lists(st.tuples(st.integers(-8, 8), st.integers(-8, 8), st.integers(0, 6)),
                         max_size=60).map(lambda d: np.array(d, dtype=float).reshape(-1, 3) / 2)
FLOAT_DISKS = st.lists(
    st.tuples(st.floats(-20, 20), st.floats(-20, 20),
              st.one_of(st.floats(0.0, 1.0), st.floats(1.0, 30.0))),
    max_size=60).map(lambda d: np.array(d, dtype=float).reshape(-1, 3))


@SETTINGS
@given(st.one_of(LATTICE_DISKS, FLOAT_DISKS), st.sampled_from([0.0, 0.5, 1e-9]))
def test_pairs_equal_the_brute_force_on_any_disk_set(disks, margin):
    assert_same_pairs(disks[:, :2], disks[:, 2], margin)


@SETTINGS
@given(st.one_of(LATTICE_DISKS, FLOAT_DISKS).flatmap(
    lambda d: st.tuples(st.just(d), st.lists(st.booleans(), min_size=len(d), max_size=len(d)))))
def test_active_disks_give_exactly_the_pairs_that_touch_an_active_disk(case):
    disks, active = case
    active = np.array(active, dtype=bool)
    i, j = brute_pairs(disks[:, :2], disks[:, 2], 0.25)
    want = sorted((int(a), int(b)) for a, b in zip(i, j) if active[a] or active[b])
    for limit in BOTH_WAYS:
        with dense_max(limit):
            chunks = list(iter_overlapping_pairs(disks[:, :2], disks[:, 2], 0.25, active))
        assert sorted((int(a), int(b)) for i, j in chunks for a, b in zip(i, j)) == want


@pytest.mark.parametrize('seed', range(6))
def test_pairs_equal_the_brute_force_on_random_mixed_sizes(seed):
    rng = np.random.default_rng(seed)
    m = 400
    centers = rng.uniform(-10, 10, (m, 2))
    radii = rng.uniform(0.05, 0.5, m) * rng.choice([1.0, 1.0, 1e-3, 8.0], m)
    centers[1] = centers[0]
    radii[2] = 0.0
    assert_same_pairs(centers, radii)


def test_no_disks_and_one_disk_have_no_pairs():
    for m in (0, 1):
        i, j = overlapping_pairs(np.zeros((m, 2)), np.ones(m))
        assert i.shape == j.shape == (0,)
        assert i.dtype.kind == j.dtype.kind == 'i'


def test_touching_disks_are_a_pair_and_a_hair_apart_are_not():
    centers = np.array([[0.0, 0.0], [3.0, 4.0], [0.0, 10.0]])
    radii = np.array([2.0, 3.0, 2.0])
    i, j = overlapping_pairs(centers, radii)
    assert list(zip(i, j)) == [(0, 1)]
    centers[1] = [3.0, 4.0 + 1e-12]
    assert overlapping_pairs(centers, radii)[0].size == 0


def test_margin_widens_touch():
    centers = np.array([[0.0, 0.0], [2.5, 0.0]])
    radii = np.array([1.0, 1.0])
    assert overlapping_pairs(centers, radii)[0].size == 0
    assert overlapping_pairs(centers, radii, margin=0.5)[0].tolist() == [0]


def test_equal_centres_are_a_pair_even_with_zero_radii():
    centers = np.array([[1.0, 1.0], [1.0, 1.0], [5.0, 5.0]])
    i, j = overlapping_pairs(centers, np.zeros(3))
    assert list(zip(i, j)) == [(0, 1)]


def test_one_huge_disk_among_many_small_ones_pairs_with_all_it_touches():
    rng = np.random.default_rng(7)
    centers = rng.uniform(-20, 20, (1500, 2))
    radii = rng.uniform(0.01, 0.05, 1500)
    radii[1234] = 12.0
    assert_same_pairs(centers, radii)
    i, j = overlapping_pairs(centers, radii)
    touched = np.hypot(*(centers - centers[1234]).T) <= radii + 12.0
    touched[1234] = False
    assert np.count_nonzero((i == 1234) | (j == 1234)) == np.count_nonzero(touched)


def test_pairs_come_sorted_by_i_then_j():
    rng = np.random.default_rng(3)
    i, j = overlapping_pairs(rng.uniform(0, 5, (300, 2)), rng.uniform(0.1, 0.6, 300))
    assert i.size > 100
    key = i * 300 + j
    assert np.all(np.diff(key) > 0) and np.all(i < j)


def test_chunks_hold_every_pair_once(monkeypatch):
    monkeypatch.setattr(spatial, 'CHUNK', 64)
    rng = np.random.default_rng(4)
    centers, radii = rng.uniform(0, 4, (200, 2)), rng.uniform(0.1, 0.5, 200)
    with dense_max(0):
        chunks = list(iter_overlapping_pairs(centers, radii))
    assert len(chunks) > 5
    got = sorted(zip(np.concatenate([c[0] for c in chunks]).tolist(),
                     np.concatenate([c[1] for c in chunks]).tolist()))
    assert got == sorted(zip(*(a.tolist() for a in brute_pairs(centers, radii))))


def test_many_sparse_disks_never_allocate_a_pair_matrix():
    rng = np.random.default_rng(5)
    m = 20000  # an (M, M) float matrix would be 3.2 GB
    centers, radii = rng.uniform(0, 2000, (m, 2)), rng.uniform(0.05, 0.5, m)
    tracemalloc.start()
    try:
        overlapping_pairs(centers, radii)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 64e6


@pytest.mark.parametrize('centers, radii, margin', [
    (np.zeros((2, 2)), np.ones(3), 0.0),
    (np.zeros((2, 2)), np.array([1.0, -1.0]), 0.0),
    (np.array([[0.0, np.nan], [0.0, 0.0]]), np.ones(2), 0.0),
    (np.zeros((2, 2)), np.ones(2), -1.0),
])
def test_bad_disks_raise_value_error(centers, radii, margin):
    with pytest.raises(ValueError):
        overlapping_pairs(centers, radii, margin)


def test_expand_ranges_lists_every_index_of_every_range():
    row, k = expand_ranges(np.array([3, 0, 5, 2]), np.array([5, 0, 4, 3]))
    assert row.tolist() == [0, 0, 3]
    assert k.tolist() == [3, 4, 2]


@SETTINGS
@given(st.integers(1, 40).flatmap(lambda n: st.tuples(
    st.just(n), st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)),
                         max_size=60))))
def test_components_label_each_node_with_the_smallest_node_it_is_connected_to(graph):
    n, edges = graph
    i = np.array([e[0] for e in edges], dtype=int)
    j = np.array([e[1] for e in edges], dtype=int)
    np.testing.assert_array_equal(connected_components(n, i, j), brute_components(n, i, j))


def test_a_long_chain_is_one_component():
    n = 10000
    order = np.random.default_rng(6).permutation(n)
    label = connected_components(n, order[:-1], order[1:])
    assert np.all(label == 0)


@pytest.mark.parametrize('seed', range(3))
def test_overlap_components_equal_components_of_the_pairs(seed, monkeypatch):
    monkeypatch.setattr(spatial, 'CHUNK', 50)
    rng = np.random.default_rng(seed)
    centers, radii = rng.uniform(0, 20, (500, 2)), rng.uniform(0.1, 0.6, 500)
    i, j = brute_pairs(centers, radii, 0.1)
    np.testing.assert_array_equal(overlap_components(centers, radii, 0.1),
                                  brute_components(500, i, j))


def test_world_names_the_first_overlapping_pair_lowest_i_then_lowest_j():
    xs, ys, rs = [0.0, 5.0, 0.0, 5.5, 5.0], [0.0, 0.0, 6.0, 0.0, 0.6], [1.0] * 5
    with pytest.raises(InvalidWorldError, match=r'^obstacle 1 \(x=5, y=0, radius=1\) '
                       r'overlaps obstacle 3 \(x=5\.5, y=0, radius=1\)$'):
        World.from_lists([0.0, 0.0], 20.0, xs, ys, rs)
    with pytest.raises(InvalidWorldError, match='obstacle 0 .* overlaps obstacle 2 .* once '
                       'grown by robot_radius 2'):
        World.from_lists([0.0, 0.0], 20.0, [0.0, 9.0, 0.0], [0.0, 0.0, 5.5], [1.0] * 3, 2.0)


@contextlib.contextmanager
def broad_phase(way):
    """Force the sweep ('sweep') or the grids ('grids') above DENSE_MAX = 0."""
    kept = spatial.SWEEP_CANDIDATES
    spatial.SWEEP_CANDIDATES = 10 ** 9 if way == 'sweep' else 0
    try:
        with dense_max(0):
            yield
    finally:
        spatial.SWEEP_CANDIDATES = kept


@SETTINGS
@given(st.one_of(LATTICE_DISKS, FLOAT_DISKS), st.sampled_from([0.0, 0.5, 1e-9]),
       st.sampled_from(['sweep', 'grids']))
def test_the_sweep_and_the_grids_each_give_the_brute_force_pairs(disks, margin, way):
    want_i, want_j = brute_pairs(disks[:, :2], disks[:, 2], margin)
    with broad_phase(way):
        got_i, got_j = overlapping_pairs(disks[:, :2], disks[:, 2], margin)
    np.testing.assert_array_equal(got_i, want_i)
    np.testing.assert_array_equal(got_j, want_j)


@SETTINGS
@given(st.one_of(LATTICE_DISKS, FLOAT_DISKS).flatmap(
    lambda d: st.tuples(st.just(d), st.lists(st.booleans(), min_size=len(d), max_size=len(d)))),
    st.sampled_from(['sweep', 'grids']))
def test_the_sweep_and_the_grids_each_keep_exactly_the_active_pairs(case, way):
    disks, active = case
    active = np.array(active, dtype=bool)
    i, j = brute_pairs(disks[:, :2], disks[:, 2], 0.25)
    want = sorted((int(a), int(b)) for a, b in zip(i, j) if active[a] or active[b])
    with broad_phase(way):
        chunks = list(iter_overlapping_pairs(disks[:, :2], disks[:, 2], 0.25, active))
    assert sorted((int(a), int(b)) for i, j in chunks for a, b in zip(i, j)) == want


def test_disks_stacked_across_the_sweep_go_to_the_grids(monkeypatch):
    # a cross of tiny disks: along either axis half of them share one coordinate
    line = np.linspace(-10.0, 10.0, 1000)
    centers = np.concatenate([np.column_stack([line, np.zeros(1000)]),
                              np.column_stack([np.full(1000, 0.5), line])])
    radii = np.full(2000, 0.004)
    used = []
    grids = spatial._grid_pairs
    monkeypatch.setattr(spatial, '_grid_pairs', lambda *a: used.append(1) or grids(*a))
    assert_same_pairs(centers, radii)
    assert used
    used.clear()
    rng = np.random.default_rng(8)      # scattered disks: the sweep alone
    assert_same_pairs(rng.uniform(-10, 10, (2000, 2)), rng.uniform(0.0, 0.1, 2000))
    assert not used
