# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The incremental rule of perception/conflicts.py and the update rule of round_pairs.py.

A later conflict round recomputes only what the cuts changed: its circles, pairs and the
obstacles it leads to must be those of recomputing every round from scratch; and the near
pairs updated from the round before must hold every overlapping pair.
"""

import math

import numpy as np
import pytest

from apf_planner.perception import conflicts, fitting, pieces, round_pairs
from apf_planner.perception.scan_obstacles import scan_to_obstacles
from apf_planner.sim.scan_simulation import simulate_scan

RANGE_MIN, RANGE_MAX = 0.05, 12.0


def scans():
    """Noisy and clean room scans (seeded) whose conflicts take several rounds."""
    rng = np.random.default_rng(3)
    out = []
    for seed in range(6):
        n = 1500 + 300 * seed
        clean = simulate_scan((0.3, -0.2, 0.4), [(2.0, 1.0, 0.3), (-1.0, -2.0, 0.5)],
                              [(1.0, -3.0, 2.0, -2.0)], 4.0, n, RANGE_MIN, RANGE_MAX,
                              noise=0.01 + 0.01 * seed, seed=seed)
        swap = rng.random(n) < 0.2 * seed
        out.append(np.where(swap, rng.uniform(0.0, 1.2 * RANGE_MAX, n), clean))
    return out


def convert(ranges, max_bins=1 << 20):
    return scan_to_obstacles(ranges, -math.pi, 2.0 * math.pi / ranges.size, RANGE_MIN,
                             RANGE_MAX, (0.3, -0.2, 0.4), (0.0, 0.0), 7.5, 0.2, 0.1,
                             max_bins=max_bins)


def same(a, b):
    return (np.array_equal(a.centers, b.centers) and np.array_equal(a.radii, b.radii)
            and np.array_equal(a.circle_of_point, b.circle_of_point)
            and a.overlapping_pairs == b.overlapping_pairs
            and a.robot_covered == b.robot_covered)


def test_incremental_rounds_give_the_obstacles_of_fresh_rounds(monkeypatch):
    later = []
    real_round = conflicts.Round

    class Counting(real_round):
        def __init__(self, *args, **kwargs):
            later.append(len(args) > 5 and args[5] is not None or 'last' in kwargs)
            super().__init__(*args, **kwargs)

    monkeypatch.setattr(conflicts, 'Round', Counting)
    monkeypatch.setattr(conflicts, 'INCREMENTAL_MIN', 0)
    incremental = [convert(r) for r in scans()]
    assert sum(later) >= 10          # the incremental rule was used, many times
    monkeypatch.setattr(conflicts, 'INCREMENTAL_MIN', 1 << 30)
    fresh = [convert(r) for r in scans()]
    assert all(same(a, b) for a, b in zip(incremental, fresh))


def test_rules_on_the_groups_that_need_them_alone_give_the_obstacles_of_all_groups(
        monkeypatch):
    """fitting.SUBSET_SHARE: circle fits and corners on some groups alone, or on all."""
    counted = []
    real_runs = fitting.runs

    def counting(*args):
        counted.append(1)
        return real_runs(*args)

    monkeypatch.setattr(fitting, 'runs', counting)
    monkeypatch.setattr(pieces, 'runs', counting)
    monkeypatch.setattr(fitting, 'SUBSET_SHARE', 1.0)        # always the groups alone
    alone = [convert(r) for r in scans()]
    subsets = len(counted)
    monkeypatch.setattr(fitting, 'SUBSET_SHARE', -1.0)       # always all groups
    together = [convert(r) for r in scans()]
    assert subsets >= len(alone) and len(counted) == subsets    # runs, then none at all
    assert all(same(a, b) for a, b in zip(alone, together))


def random_circles(rng, k, spread=6.0):
    centers = rng.uniform(-spread, spread, (k, 2))
    radii = rng.uniform(0.0, 0.3, k) * (rng.random(k) < 0.9) + rng.exponential(0.3, k) * (
        rng.random(k) < 0.05)
    return centers, radii


def brute_pairs(centers, radii):
    i, j = np.triu_indices(len(radii), 1)
    a, b = round_pairs.gap_rule(centers, radii, i, j)
    return set(zip(a.tolist(), b.tolist()))


@pytest.mark.parametrize('seed', range(8))
@pytest.mark.parametrize('cut, listed', [(True, False), (False, False), (True, True),
                                         (False, True)])
def test_updated_near_pairs_hold_every_overlap_after_a_cut(seed, cut, listed):
    """After a cut, or a round that cut nothing; ``listed``: the changed circles given."""
    rng = np.random.default_rng(seed)
    last_c, last_r = random_circles(rng, 300)
    last_near = round_pairs.near_pairs(last_c, last_r)
    # every old circle becomes 1-3 circles (one each without a cut): inside it (shrunk,
    # moved within it), or new
    count = rng.integers(1, 4, 300) * (rng.random(300) < 0.3) + (rng.random(300) >= 0.3)
    if not cut:
        count[:] = 1
    old = np.repeat(np.arange(300), count)
    k = len(old)
    shrink = rng.uniform(0.0, 1.0, k)
    angle = rng.uniform(0.0, 2.0 * math.pi, k)
    radii = last_r[old] * shrink
    step = (last_r[old] - radii) * rng.uniform(0.0, 1.0, k)
    centers = last_c[old] + step[:, None] * np.column_stack([np.cos(angle), np.sin(angle)])
    kept = rng.random(k) < 0.5
    centers[kept], radii[kept] = last_c[old[kept]], last_r[old[kept]]
    moved = rng.random(k) < 0.1                    # new circles, anywhere
    centers[moved] = rng.uniform(-6.0, 6.0, (np.count_nonzero(moved), 2))
    radii[moved] = rng.uniform(0.0, 0.5, np.count_nonzero(moved))
    margin = round_pairs.NEAR_MARGIN - 2.0 * round_pairs.INSIDE
    changed = (~kept | moved).nonzero()[0] if listed else None   # the others: their old
    a, b = round_pairs.updated_near_pairs(centers, radii, old, last_c, last_r, last_near,
                                          margin, changed)
    assert np.all(a < b) and np.all(np.diff(a * k + b) > 0)     # sorted, each pair once
    found = round_pairs.gap_rule(centers, radii, a, b)
    assert set(zip(found[0].tolist(), found[1].tolist())) == brute_pairs(centers, radii)


@pytest.mark.parametrize('new_share', [0.005, 0.3, 1.0])
def test_near_pairs_of_new_circles_are_those_of_a_full_search(new_share, monkeypatch):
    rng = np.random.default_rng(11)
    centers, radii = random_circles(rng, 800)
    centers[:200] *= 0.1                                     # a dense cluster
    new = rng.random(800) < new_share
    ia, ib = np.triu_indices(800, 1)
    a, b = round_pairs.near_rule(centers, radii, ia, ib, 1e-6)
    touch = new[a] | new[b]
    want = set(zip(a[touch].tolist(), b[touch].tolist()))
    for budget in (round_pairs._SWEEP_CANDIDATES, 0):      # the grid, then the fallback
        monkeypatch.setattr(round_pairs, '_SWEEP_CANDIDATES', budget)
        got_a, got_b = round_pairs.near_pairs_of(centers, radii, new, 1e-6)
        assert np.all(got_a < got_b)
        got = list(zip(got_a.tolist(), got_b.tolist()))
        assert len(got) == len(set(got)) and set(got) == want
