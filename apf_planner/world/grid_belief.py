# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The planner's belief on an occupancy grid: obstacles, clearance, free space, scans.

One job: turn an OccupancyGrid (occupancy.py) and laser scans into what the grid navigation
function (grid_navigation.py) is built from.  Pure functions of numpy arrays (no rclpy).

Rules:

1. **Obstacles** (``occupied_mask``): a cell is an obstacle when its value is at least
   ``occupied_thresh_percent`` (65, map_server's default occupied_thresh of 0.65).  An
   UNKNOWN cell is free by default (``unknown_is_free``): an explorer plans optimistically
   through what it has not seen, and the scan corrects the belief when it gets there; every
   step is still checked against the sensed free space.  A cautious planner passes False.
2. **Clearance** (``clearance_field``): with e the Euclidean distance (in cells, from
   scipy.ndimage.distance_transform_edt) from a cell's centre to the nearest obstacle
   cell's centre,

       clearance = resolution * max(0, e - sqrt(2)/2)      (0 on an obstacle cell),

   a lower bound of the distance from the centre to the nearest obstacle *square*: every
   point of a square lies within resolution * sqrt(2)/2 of its centre (triangle
   inequality).  The bound is never optimistic, and at most 0.21 cell pessimistic.  The
   configuration-space free cells are those with ``clearance > robot_radius`` (the
   obstacles inflated by the robot's radius): a robot centred on such a cell's centre
   touches no obstacle cell.
   Cells beyond the grid's edge are not obstacles (unknown, rule 1).
3. **Scans** (``integrate_scan``): beam i leaves the sensor pose (x, y, yaw) at angle
   yaw + angles[i] (REP-103, counter-clockwise).  A range in [range_min, range_max) is a
   hit; +inf, or a range at or beyond range_max, is no return (REP-117; some drivers report
   range_max); NaN or a range below range_min is invalid and changes nothing.  Every beam
   is sampled from the sensor every resolution * BEAM_STEP_FRACTION metres up to its hit
   (or range_max): the sampled cells become FREE, then the hit cells OCCUPIED: a hit is
   the surface the beam met, so it marks the cell HIT_NUDGE beyond it along the beam (a
   surface on a cell boundary marks the cell behind it, not the free one the beam came
   from, which would grow an obstacle by a cell towards a sensor on its +x/+y side).  The
   newest
   scan decides for the cells it sees (no fusion with the past): a beam through a cell
   marked occupied before clears it; a hit marks its cell even where another beam of the
   same scan passed.  All beams at once, in chunks of at most MAX_SAMPLES samples (bounded
   memory); no beam is followed beyond the grid's farthest corner (bounded cost whatever
   range_max is).
   **The belief bin rule** (``clearing_beams``: a bounded cost per scan whatever its
   size).  A scan of more than MAX_BINS beams (world/beams.py) is cleared along one beam
   of each bin of consecutive beams: its shortest (a real beam, its real length; invalid
   beams say nothing and are passed over).  So the cells cleared are a subset of those the
   whole scan would clear -- never a cell no beam saw through -- and the samples are at
   most MAX_BINS * reach / step however dense the scan (10^4 noisy beams: 300 ms -> 40 ms
   of the build worker).  Every hit is still marked (O(n)).  The price, only for scans
   denser than the bins: cells seen only by the other beams of a bin keep their old value
   until a later scan's kept beam crosses them.
4. **Rolling window** (``rolling_window``, ``shift_window``): without a map the belief is a
   square window of ``size_m`` centred on the robot, all UNKNOWN at first.  Its origin is a
   multiple of the resolution, so that a window moved with the robot keeps the cells it
   shares with the old one exactly (cells that come into view are UNKNOWN).
"""

from __future__ import annotations

import math
from typing import Tuple

import numpy as np
from scipy import ndimage

from .beams import beam_hits, bin_size, MAX_BINS
from .occupancy import FREE, OccupancyGrid, OCCUPIED, UNKNOWN

#: map_server's default occupied_thresh (0.65): a cell at least this likely is an obstacle.
OCCUPIED_THRESH_PERCENT = 65
#: Half a cell's diagonal, in cells: the farthest a point of a square lies from its centre.
HALF_DIAGONAL = math.sqrt(2.0) / 2.0
#: Beams are sampled every this fraction of a cell: a third of a cell sees every cell that
#: a beam crosses over a chord longer than a third of a cell (only corner slivers are missed).
BEAM_STEP_FRACTION = 1.0 / 3.0
#: A hit marks the cell this far (m) beyond it along its beam (rule 3): far below any cell.
HIT_NUDGE = 1e-6
#: At most this many beam samples are held at once (about 16 MB of float64 coordinates).
MAX_SAMPLES = 1_000_000


def occupied_mask(grid: OccupancyGrid, occupied_thresh_percent: int = OCCUPIED_THRESH_PERCENT,
                  unknown_is_free: bool = True) -> np.ndarray:
    """Return the (height, width) obstacle mask of rule 1 (UNKNOWN free by default)."""
    data = np.asarray(grid.data)
    mask = data >= occupied_thresh_percent
    if not unknown_is_free:
        mask |= data == UNKNOWN
    return mask


def clearance_field(mask: np.ndarray, resolution: float,
                    robot_radius: float = 0.0) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return (clearance (m), free) of rule 2 for an obstacle mask.

    ``clearance`` is a lower bound of the distance from each cell centre to the nearest
    obstacle cell (inf when there is none); ``free`` is ``clearance > robot_radius``.
    """
    mask = np.asarray(mask, dtype=bool)
    if resolution <= 0.0:
        raise ValueError(f'the resolution must be positive, got {resolution}')
    if not mask.any():
        clearance = np.full(mask.shape, np.inf)
    else:
        cells = ndimage.distance_transform_edt(~mask)
        clearance = resolution * np.maximum(cells - HALF_DIAGONAL, 0.0)
        clearance[mask] = 0.0
    return clearance, clearance > robot_radius


def _beam_lengths(ranges: np.ndarray, range_min: float, range_max: float) -> np.ndarray:
    """Return how far each beam is cleared (rule 3): its hit, range_max, or 0 (invalid)."""
    hit = beam_hits(ranges, range_min, range_max)
    with np.errstate(invalid='ignore'):
        no_return = ranges >= range_max  # +inf included; NaN compares False
    return np.where(hit, ranges, np.where(no_return, range_max, 0.0)), hit


def clearing_beams(lengths: np.ndarray, max_bins: int = MAX_BINS) -> np.ndarray:
    """
    Return the indices of the beams cleared along (the belief bin rule, rule 3).

    ``lengths`` are the beams' clearing lengths (_beam_lengths: 0 for an invalid beam).
    With at most ``max_bins`` beams every beam of positive length; else the shortest
    positive one of each bin (world/beams.py), bins without one left out.
    """
    lengths = np.asarray(lengths, dtype=float)
    group = bin_size(lengths.size, max_bins)
    if group == 1:
        return np.flatnonzero(lengths > 0.0)
    n_bins = -(-lengths.size // group)
    table = np.full(n_bins * group, np.inf)
    table[:lengths.size] = np.where(lengths > 0.0, lengths, np.inf)
    table = table.reshape(n_bins, group)
    column = np.argmin(table, axis=1)
    rows = np.arange(n_bins)
    keep = table[rows, column] < np.inf
    return (rows * group + column)[keep]


def _grid_reach(grid: OccupancyGrid, x: float, y: float) -> float:
    """Return the distance from (x, y) to the grid's farthest corner: no beam goes farther."""
    width, height = grid.size
    corners_x = np.array([0.0, width, 0.0, width]) + grid.origin[0]
    corners_y = np.array([0.0, 0.0, height, height]) + grid.origin[1]
    return float(np.max(np.hypot(corners_x - x, corners_y - y)))


def _mark(data: np.ndarray, grid: OccupancyGrid, points: np.ndarray, value: int) -> None:
    """Set the cells of the points (N, 2) that lie in the grid to ``value``."""
    cells = grid.cell_of(points)
    cells = cells[grid.inside(cells)]
    data[cells[:, 0], cells[:, 1]] = value


def integrate_scan(grid: OccupancyGrid, origin_pose, angles, ranges, range_min: float,
                   range_max: float, max_bins: int = MAX_BINS) -> OccupancyGrid:
    """
    Return the grid with one laser scan written in (rule 3); ``grid`` is not changed.

    ``origin_pose`` is the sensor's (x, y, yaw) in the grid's frame; ``angles`` the beam
    angles in the sensor's frame (rad), in beam order, ``ranges`` their ranges (m);
    ``max_bins`` the belief bin rule's.
    """
    x, y, yaw = (float(v) for v in origin_pose)
    angles = np.asarray(angles, dtype=float).reshape(-1) + yaw
    ranges = np.asarray(ranges, dtype=float).reshape(-1)
    if angles.shape != ranges.shape:
        raise ValueError(f'{angles.size} angles for {ranges.size} ranges')
    lengths, hit = _beam_lengths(ranges, float(range_min), float(range_max))
    lengths = np.minimum(lengths, _grid_reach(grid, x, y))
    step = grid.resolution * BEAM_STEP_FRACTION
    data = np.array(grid.data, dtype=np.int8, copy=True)
    cleared = clearing_beams(lengths, max_bins)
    lengths, along = lengths[cleared], angles[cleared]
    directions = np.stack([np.cos(along), np.sin(along)], axis=1)
    n_steps = int(math.ceil(float(lengths.max(initial=0.0)) / step)) + 1
    t = np.arange(n_steps) * step
    chunk = max(1, MAX_SAMPLES // n_steps)
    for start in range(0, along.size, chunk):
        beams = slice(start, start + chunk)
        seen = t[None, :] < lengths[beams, None]  # up to the hit, not at it
        reach = t[None, :, None] * directions[beams, None, :]
        _mark(data, grid, reach[seen] + (x, y), FREE)
    hits = np.stack([np.cos(angles[hit]), np.sin(angles[hit])], axis=1) * \
        (ranges[hit, None] + HIT_NUDGE) + (x, y)
    _mark(data, grid, hits, OCCUPIED)
    return OccupancyGrid(data, grid.resolution, grid.origin)


def _window_origin(center, shape, resolution: float) -> Tuple[float, float]:
    """Return the lattice-aligned origin that puts ``center`` in the middle of the window."""
    height, width = shape
    cell = np.floor(np.asarray(center, dtype=float)[:2] / resolution)
    return (float((cell[0] - width // 2) * resolution),
            float((cell[1] - height // 2) * resolution))


def rolling_window(center, size_m: float, resolution: float) -> OccupancyGrid:
    """Return an all-UNKNOWN square window of about ``size_m`` around ``center`` (rule 4)."""
    if size_m <= 0.0 or resolution <= 0.0:
        raise ValueError(f'size and resolution must be positive, got {size_m}, {resolution}')
    n_cells = max(2, int(math.ceil(size_m / resolution)))
    data = np.full((n_cells, n_cells), UNKNOWN, dtype=np.int8)
    return OccupancyGrid(data, resolution, _window_origin(center, data.shape, resolution))


def shift_window(grid: OccupancyGrid, center) -> OccupancyGrid:
    """Return the window of ``grid``'s size around ``center`` that keeps the shared cells."""
    height, width = grid.shape
    origin = _window_origin(center, grid.shape, grid.resolution)
    d_col = int(round((origin[0] - grid.origin[0]) / grid.resolution))
    d_row = int(round((origin[1] - grid.origin[1]) / grid.resolution))
    data = np.full((height, width), UNKNOWN, dtype=np.int8)
    rows_new = slice(max(0, -d_row), min(height, height - d_row))
    cols_new = slice(max(0, -d_col), min(width, width - d_col))
    rows_old = slice(rows_new.start + d_row, rows_new.stop + d_row)
    cols_old = slice(cols_new.start + d_col, cols_new.stop + d_col)
    if rows_new.start < rows_new.stop and cols_new.start < cols_new.stop:
        data[rows_new, cols_new] = np.asarray(grid.data)[rows_old, cols_old]
    return OccupancyGrid(data, grid.resolution, origin)
