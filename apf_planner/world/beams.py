# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
A laser scan's beams: which are hits, and the bins that bound a scan's cost.

One job: the two rules every consumer of a LaserScan shares (the obstacle conversion, the
lidar belief, the scan tracks' mover rule), stated once.  Pure numpy, no rclpy.

* **The hit rule** (``beam_hits``, REP-117).  A range r is a hit, a return from a surface,
  exactly when ``range_min <= r < range_max``.  +inf and a range at or beyond range_max are
  no return (free along the whole beam: many drivers report range_max for "no return"); NaN
  and a range below range_min are invalid (they say nothing).
* **The bins** (``bin_size``, bounded cost per scan whatever its size).  A scan of more than
  ``max_bins`` beams is cut into ``ceil(n / g)`` bins of ``g = ceil(n / max_bins)``
  consecutive beams: a fixed angular resolution of ``g * angle_increment``.  What a consumer
  keeps of a bin is its own rule (the obstacle conversion keeps its nearest return and
  covers the others; the belief follows its shortest beam), always the conservative choice.
"""

from __future__ import annotations

import numpy as np

#: The largest number of bins per scan: 1024 bins over a full turn are 0.35 degrees wide
#: (7.4 cm at 12 m), far finer than the robot (0.4 m wide) and than the 360-1000 beams of
#: common 2-D lidars (which therefore pass unchanged); only denser scans (a 3-D lidar
#: flattened, 4000-beam units) are binned, and what follows a bin costs O(bins), not O(beams).
MAX_BINS = 1024


def beam_hits(ranges: np.ndarray, range_min: float, range_max: float) -> np.ndarray:
    """Return the hit rule's mask: ``range_min <= r < range_max`` (NaN: False)."""
    ranges = np.asarray(ranges, dtype=float)
    with np.errstate(invalid='ignore'):
        return (ranges >= range_min) & (ranges < range_max)


def bin_size(n_beams: int, max_bins: int = MAX_BINS) -> int:
    """Return g, the consecutive beams of one bin (1: the scan passes unbinned)."""
    if max_bins < 1:
        raise ValueError(f'max_bins must be at least 1, got {max_bins}')
    return max(1, -(-int(n_beams) // int(max_bins)))
