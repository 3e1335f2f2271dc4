# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""A scan's beams (world/beams.py): the hit rule and the bins."""

import math

import numpy as np
import pytest

from apf_planner.world.beams import beam_hits, bin_size, MAX_BINS


def test_a_hit_is_a_range_from_range_min_up_to_but_not_at_range_max():
    ranges = np.array([0.05, 0.1, 1.0, 3.5, 3.6, math.inf, math.nan, -1.0])
    assert beam_hits(ranges, 0.1, 3.5).tolist() == [False, True, True, False, False, False,
                                                    False, False]


def test_a_scan_up_to_max_bins_is_one_beam_a_bin_and_a_denser_one_is_binned():
    assert bin_size(0) == bin_size(1) == bin_size(MAX_BINS) == 1
    assert bin_size(MAX_BINS + 1) == 2
    assert bin_size(10 ** 5) == math.ceil(10 ** 5 / MAX_BINS)
    assert math.ceil(10 ** 5 / bin_size(10 ** 5)) <= MAX_BINS
    with pytest.raises(ValueError):
        bin_size(10, 0)
