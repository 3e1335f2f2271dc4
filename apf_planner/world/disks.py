# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Broad-phase disk geometry: which disks overlap, and which disks are connected.

``overlapping_pairs`` finds every pair (i, j), i < j, of disks with::

    |c_i - c_j| <= r_i + r_j + margin

without an O(M^2) distance matrix once M is large (up to DENSE_MAX disks, one dense
comparison of every pair is faster than building grids: a few numpy calls).

* The sweep (tried first above DENSE_MAX): along the axis of the wider spread of the centres,
  every disk is the interval [u - r - margin / 2, u + r + margin / 2] of its coordinate u;
  sorted by their lower ends, disk p's candidates are the disks after it whose lower end
  lies within its interval (one ``searchsorted``), then the exact rule decides.  It is taken
  when it tests at most SWEEP_CANDIDATES candidates per disk (counted before any is made):
  a single pass of a dozen numpy calls, where the grids cost a fixed sequence of calls per
  radius level.  Many disks stacked across the axis (a long wall along the other one) give
  too many candidates: then the grids.
* Radius levels: level k holds the radii in (r_max / 2^(k+1), r_max / 2^k]; all radii below
  r_max / 2^LEVELS (and zero radii) share the last level.
* One grid per level L, over the disks of L, with cell side s_L = (2 r_top(L) + margin) / 2
  (r_top(L): the largest radius of L), made coarser when the disks are sparse so that the
  grid has at most 4 n_L + 16 cells; a dense table gives the disks of a run of cells.
* Queries: a disk a no bigger than r_top(L) (of level L or a smaller one) looks at the grid
  disks b whose centres lie in the square |x_b - x_a|, |y_b - y_a| <= r_a + r_top(L) + margin
  (one contiguous run of sorted disks per grid column), then keeps those with the exact rule.
  A pair is so found exactly once, from the grid of the larger disk's level; within a level,
  a disk looks only forward (later in its own column, and the columns to its right).
* A huge disk among many small ones is alone in its level's coarse grid: it is compared
  with the small disks near it once, and the small disks keep fine grids of their own.
* ``active`` (optional mask): only the pairs with at least one active disk, e.g. the pairs
  that a few changed disks can make with a set that is known to be pairwise apart.

Cost: the sweep O(M log M + K') time for K' <= SWEEP_CANDIDATES M candidate pairs; the
grids O(L M + M log M + K') for L non-empty levels (L <= LEVELS + 1, usually 3-5) and K'
candidate pairs, a small multiple (about 3) of the K pairs found; memory O(M + K), and
O(M + CHUNK) for ``iter_overlapping_pairs`` and ``overlap_components``.  K itself is
Theta(M^2) only when Theta(M^2) pairs overlap.

``connected_components`` and ``overlap_components`` label the components of the overlap
graph (hook-and-jump union-find, vectorised), so that callers can merge overlapping disks
without a Python loop per disk.

One module though just over 400 lines: one idea, the broad phase the components build on.
"""

from __future__ import annotations

import functools
from typing import Iterator, Optional, Tuple

import numpy as np

#: Radius levels below the largest radius (factor 2 each); smaller radii share the last one.
LEVELS = 24

#: Candidate pairs tested per chunk (bounds the temporary memory to a few tens of MB).
CHUNK = 1 << 19

#: Up to this many disks the pairs come from one dense (M, M) comparison (same rule, same
#: pairs): for the tens to hundreds of obstacles of a live world it costs a fraction of the
#: grids' fixed cost (benchmarks/run.py, world building).
DENSE_MAX = 200

#: The sweep is taken while it tests at most this many candidate pairs per disk: on the
#: 1500 circles of a noisy scan (benchmarks/scan_bench.py) the grids cost as much as a sweep
#: of about 100 candidates per disk; a wall of tiny circles across the axis gives hundreds.
SWEEP_CANDIDATES = 96

#: Disks in the cached table of the dense comparison's pairs (DENSE_MAX's default): smaller
#: sets use a slice of it.
_PAIR_TABLE = 200

#: Grid cells per level are this many times finer than the largest reach in the level.
_CELLS_PER_REACH = 2.0

#: Relative growth of every candidate box, so that rounding never drops a touching pair.
_SLACK = 1e-9


def _as_disks(centers: np.ndarray, radii: np.ndarray, margin: float
              ) -> Tuple[np.ndarray, np.ndarray, float]:
    """Return (M, 2) and (M,) float arrays; raise ValueError on bad shapes or numbers."""
    centers = np.asarray(centers, dtype=float).reshape(-1, 2)
    radii = np.asarray(radii, dtype=float).reshape(-1)
    margin = float(margin)
    if centers.shape[0] != radii.shape[0]:
        raise ValueError(f'{centers.shape[0]} centres but {radii.shape[0]} radii')
    if not (np.all(np.isfinite(centers)) and np.all(np.isfinite(radii))):
        raise ValueError('disk centres and radii must be finite')
    if np.any(radii < 0.0):
        raise ValueError('disk radii must be non-negative')
    if not np.isfinite(margin) or margin < 0.0:
        raise ValueError(f'margin must be a non-negative finite number, got {margin}')
    return centers, radii, margin


def _levels(radii: np.ndarray) -> np.ndarray:
    """Radius level of every disk: floor(log2(r_max / r)), clipped to [0, LEVELS]."""
    r_max = float(radii.max())
    if r_max <= 0.0:
        return np.zeros(radii.shape, dtype=np.int64)
    ratio = np.full(radii.shape, float(LEVELS))
    positive = radii > 0.0
    ratio[positive] = np.log2(r_max) - np.log2(radii[positive])
    return np.clip(np.floor(ratio), 0, LEVELS).astype(np.int64)


def expand_ranges(start: np.ndarray, stop: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return (row, k): every k in [start[row], stop[row]) for every row, row-major.

    The vectorised form of ``[(row, k) for row in ... for k in range(start[row], stop[row])]``;
    empty ranges (stop <= start) give nothing.
    """
    count = np.maximum(stop - start, 0)
    row = np.repeat(np.arange(count.size), count)
    first = np.cumsum(count) - count
    return row, np.arange(row.size) - np.repeat(first - start, count)


class _Grid:
    """
    The disks ``members`` binned in square cells of side ``cell``, keyed column-major.

    The members are sorted by cell key, so all members of one column whose rows lie in
    [r0, r1] form one contiguous slice of ``sorted``, read off the dense table ``start``:
    a box query costs one slice per column.  The grid spans the members' bounding box with
    at most 4 n + 16 cells (coarser cells than asked for when the members are sparse).
    """

    def __init__(self, x: np.ndarray, y: np.ndarray, members: np.ndarray, cell: float) -> None:
        """Bin the members in cells of side at least ``cell``."""
        mx, my = x[members], y[members]
        self.low = np.array([mx.min(), my.min()])
        wx, wy = float(mx.max() - self.low[0]), float(my.max() - self.low[1])
        most = 4.0 * members.size + 16.0
        cell = max(cell, 2.0 * np.sqrt(wx * wy / most), 4.0 * (wx + wy) / most)
        self.cell = cell if cell > 0.0 else 1.0
        self.cols = int(wx / self.cell) + 1
        self.rows = int(wy / self.cell) + 1
        col, row = self.cells(mx, my)
        key = col * self.rows + row
        order = np.argsort(key, kind='stable')
        self.sorted = members[order]
        self.keys = key[order]
        self.start = np.concatenate(
            [[0], np.cumsum(np.bincount(key, minlength=self.cols * self.rows))])

    def cells(self, x: np.ndarray, y: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Column and row of the points (x, y); -1 or cols/rows just outside the grid."""
        col = np.clip(np.floor((x - self.low[0]) / self.cell), -1, self.cols)
        row = np.clip(np.floor((y - self.low[1]) / self.cell), -1, self.rows)
        return col.astype(np.int64), row.astype(np.int64)

    def box_slices(self, x: np.ndarray, y: np.ndarray, reach: np.ndarray,
                   from_col: Optional[np.ndarray] = None
                   ) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """
        Return (query, col, lo, hi): positions [lo, hi) of ``sorted`` near each query point.

        One slice per grid column in the box [x - reach, x + reach] x [y - reach, y + reach]
        (columns from ``from_col`` on, when given).
        """
        c0, r0 = self.cells(x - reach, y - reach)
        c1, r1 = self.cells(x + reach, y + reach)
        c0 = np.maximum(c0, 0)
        if from_col is not None:
            c0 = np.maximum(c0, from_col)
        c1 = np.where((r1 < 0) | (r0 >= self.rows), -1, np.minimum(c1, self.cols - 1))
        query, col = expand_ranges(c0, c1 + 1)
        base = col * self.rows
        lo = self.start[base + np.maximum(r0[query], 0)]
        hi = self.start[base + np.minimum(r1[query], self.rows - 1) + 1]
        return query, col, lo, hi


def _chunks(query: np.ndarray, lo: np.ndarray, hi: np.ndarray
            ) -> Iterator[Tuple[np.ndarray, np.ndarray]]:
    """Yield (query row, position) chunks of every [lo, hi) slice, CHUNK pairs at most."""
    ends = np.cumsum(np.maximum(hi - lo, 0))
    if ends.size == 0 or ends[-1] == 0:
        return
    if ends[-1] <= CHUNK:                         # one chunk (the usual case)
        row, pos = expand_ranges(lo, hi)
        yield query[row], pos
        return
    cuts = np.searchsorted(ends, np.arange(CHUNK, int(ends[-1]), CHUNK))
    bounds = np.unique(np.concatenate([[0], cuts, [query.size]]))
    for a, b in zip(bounds[:-1], bounds[1:]):
        row, pos = expand_ranges(lo[a:b], hi[a:b])
        yield query[a:b][row], pos


def _once_per_active_pair(chunks: Iterator[Tuple[np.ndarray, np.ndarray]],
                          active: np.ndarray) -> Iterator[Tuple[np.ndarray, np.ndarray]]:
    """Drop the (q, g) candidates of two active disks but for q < g: one of each pair."""
    for q, g in chunks:
        keep = ~active[g] | (g > q)
        yield q[keep], g[keep]


@functools.lru_cache(maxsize=2)
def _lower_pairs(m: int) -> Tuple[np.ndarray, np.ndarray]:
    """Return (i, j) of every i < j < m, sorted by j then i (cached: built once)."""
    j, i = np.tril_indices(m, -1)
    i.flags.writeable = j.flags.writeable = False
    return i, j


def _upper_pairs(m: int) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return (i, j) of every i < j < m, sorted by j then i.

    Sorted by j, the pairs of m disks are the first m (m - 1) / 2 pairs of any larger set:
    one cached table of _PAIR_TABLE disks serves every m up to it (slices, no copy).
    """
    i, j = _lower_pairs(max(int(m), _PAIR_TABLE))
    count = m * (m - 1) // 2
    return i[:count], j[:count]


def _dense_pairs(centers: np.ndarray, radii: np.ndarray, margin: float,
                 active: Optional[np.ndarray]) -> Iterator[Tuple[np.ndarray, np.ndarray]]:
    """Yield the pairs i < j with hypot(c_i - c_j) <= r_i + r_j + margin, all at once."""
    i, j = _upper_pairs(radii.shape[0])
    if active is not None:
        keep = active[i] | active[j]
        i, j = i[keep], j[keep]
    x, y = centers[:, 0], centers[:, 1]
    dx, dy = x[i] - x[j], y[i] - y[j]
    reach = (radii[i] + radii[j]) + margin
    # Cheap squared test with slack first, then the exact hypot rule (as the grids do).
    k = ((dx * dx + dy * dy) <= (reach * (1.0 + 1e-9)) ** 2).nonzero()[0]
    k = k[np.hypot(dx[k], dy[k]) <= reach[k]]
    if k.size:
        yield i[k], j[k]


def _exact(x: np.ndarray, y: np.ndarray, radii: np.ndarray, margin: float, q: np.ndarray,
           g: np.ndarray, index: Optional[np.ndarray] = None,
           across: Optional[np.ndarray] = None) -> Tuple[np.ndarray, np.ndarray]:
    """
    Keep the candidate pairs (q, g) that obey the exact rule, as (min, max).

    ``index`` (optional) maps the positions q, g to disk numbers (the sweep works on sorted
    copies).  ``across`` (optional: ``x`` or ``y``) is tested first, |across_q - across_g|
    <= reach: a necessary condition (the distance is at least that difference) that drops
    most of a sweep's candidates, which lie side by side only along the sweep's axis, with
    one difference instead of the squared distance; the pairs kept are the same.
    """
    reach = (radii[q] + radii[g]) + margin
    grown = reach * (1.0 + _SLACK)
    if across is not None:
        keep = (np.abs(across[q] - across[g]) <= grown).nonzero()[0]
        q, g, reach, grown = q[keep], g[keep], reach[keep], grown[keep]
    dx, dy = x[q] - x[g], y[q] - y[g]
    # Cheap squared test with slack first, then the exact hypot rule.
    keep = (dx * dx + dy * dy <= grown ** 2).nonzero()[0]
    keep = keep[np.hypot(dx[keep], dy[keep]) <= reach[keep]]
    q, g = q[keep], g[keep]
    if index is not None:
        q, g = index[q], index[g]
    return np.minimum(q, g), np.maximum(q, g)


def _sweep(centers: np.ndarray, radii: np.ndarray, margin: float,
           active: Optional[np.ndarray]) -> Optional[list]:
    """Return the sweep's pair chunks, or None when it would test too many candidates."""
    m = radii.shape[0]
    x, y = centers[:, 0], centers[:, 1]     # (a column at a time: axis-0 reductions are slow)
    axis = 0 if x.max() - x.min() >= y.max() - y.min() else 1
    u = centers[:, axis]
    tiny = 1e-15 * float(np.abs(u).max()) + np.finfo(float).tiny
    half = (radii + 0.5 * margin) * (1.0 + _SLACK) + tiny
    order = np.argsort(u - half, kind='stable')
    low = (u - half)[order]
    end = np.searchsorted(low, (u + half)[order], side='right')
    rank = np.arange(1, m + 1)
    if int(np.sum(end - rank)) > SWEEP_CANDIDATES * m:
        return None
    # sorted copies: candidates are positions in sweep order (neighbours in memory)
    xs, ys, rs = centers[order, 0], centers[order, 1], radii[order]
    live = None if active is None else active[order]
    found = []
    for q, g in _chunks(rank - 1, rank, end):
        if live is not None:
            keep = live[q] | live[g]
            q, g = q[keep], g[keep]
        q, g = _exact(xs, ys, rs, margin, q, g, index=order, across=ys if axis == 0 else xs)
        if q.size:
            found.append((q, g))
    return found


def iter_overlapping_pairs(centers: np.ndarray, radii: np.ndarray, margin: float = 0.0,
                           active: Optional[np.ndarray] = None
                           ) -> Iterator[Tuple[np.ndarray, np.ndarray]]:
    """
    Yield chunks (i, j) of the pairs i < j with |c_i - c_j| <= r_i + r_j + margin.

    Each pair is yielded exactly once, in no particular order; see ``overlapping_pairs``.
    With ``active`` (an (M,) bool mask), only the pairs with at least one active disk.
    """
    centers, radii, margin = _as_disks(centers, radii, margin)
    if radii.shape[0] < 2:
        return
    if active is not None:
        active = np.asarray(active, dtype=bool).reshape(-1)
        if active.shape != radii.shape:
            raise ValueError(f'active has shape {active.shape}, expected {radii.shape}')
    if radii.shape[0] <= DENSE_MAX:
        yield from _dense_pairs(centers, radii, margin, active)
        return
    swept = _sweep(centers, radii, margin, active)
    if swept is not None:
        yield from swept
        return
    yield from _grid_pairs(centers, radii, margin, active)


def _grid_pairs(centers: np.ndarray, radii: np.ndarray, margin: float,
                active: Optional[np.ndarray]) -> Iterator[Tuple[np.ndarray, np.ndarray]]:
    """Yield the pairs from one grid per radius level (the module docstring)."""
    x, y = np.ascontiguousarray(centers[:, 0]), np.ascontiguousarray(centers[:, 1])
    # Box half-sides grow a little so that rounding never drops a touching pair.
    slack = _SLACK
    tiny = 1e-15 * float(np.abs(centers).max()) + np.finfo(float).tiny
    level = _levels(radii)

    def search(grid: _Grid, query: np.ndarray, r_top: float, forward: bool = False
               ) -> Iterator[Tuple[np.ndarray, np.ndarray]]:
        """Candidate (query disk, grid disk) chunks; ``forward``: query is grid.sorted."""
        reach = (radii[query] + r_top + margin) * (1.0 + slack) + tiny
        if not forward:
            qrow, _, lo, hi = grid.box_slices(x[query], y[query], reach)
        else:
            # Sorted position p looks only at positions > p in its own column and at the
            # columns to its right, so each pair of the level is seen once.
            own_col = grid.keys // grid.rows
            qrow, col, lo, hi = grid.box_slices(x[query], y[query], reach, from_col=own_col)
            lo = np.where(col == own_col[qrow], np.maximum(lo, qrow + 1), lo)
        for q, pos in _chunks(query[qrow], lo, hi):
            yield q, grid.sorted[pos]

    for lv in np.unique(level):
        members = np.flatnonzero(level == lv)
        r_top = float(radii[members].max())
        cell = (2.0 * r_top + margin) / _CELLS_PER_REACH
        grid = _Grid(x, y, members, cell)
        smaller = np.flatnonzero(level > lv)
        if active is None:
            searches = [search(grid, grid.sorted, r_top, forward=True)]
            if smaller.size:
                searches.append(search(grid, smaller, r_top))
        else:
            # Same level: active disks look everywhere; a pair of two active disks is kept
            # from its smaller index.  Smaller levels: active ones look at every disk of the
            # level, inactive ones only at the active disks of the level.
            searches = [_once_per_active_pair(search(grid, members[active[members]], r_top),
                                              active)]
            if smaller.size:
                searches.append(search(grid, smaller[active[smaller]], r_top))
                lively = members[active[members]]
                if lively.size:
                    searches.append(search(_Grid(x, y, lively, cell),
                                           smaller[~active[smaller]], r_top))
        for chunks in searches:
            for q, g in chunks:
                q, g = _exact(x, y, radii, margin, q, g)
                if q.size:
                    yield q, g


def overlapping_pairs(centers: np.ndarray, radii: np.ndarray, margin: float = 0.0
                      ) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return (i, j), i < j, of every pair of disks that overlap or touch.

    The rule is ``|c_i - c_j| <= r_i + r_j + margin`` (``margin >= 0`` widens "touch"), with
    ``hypot`` for the distance.  ``centers`` is (M, 2), ``radii`` is (M,) and non-negative.
    The pairs come sorted by i, then j.  Time O(M log M + K) for K pairs on typical inputs;
    an (M, M) array only for M <= DENSE_MAX (see the module docstring).
    """
    m = int(np.asarray(radii).size)
    keys = [i * m + j for i, j in iter_overlapping_pairs(centers, radii, margin)]
    key = np.concatenate(keys) if keys else np.zeros(0, dtype=np.intp)
    key.sort()
    return key // max(m, 1), key % max(m, 1)


def _hook_and_jump(parent: np.ndarray, i: np.ndarray, j: np.ndarray) -> np.ndarray:
    """Join the components of the edges (i, j) in the forest ``parent`` (roots: parent[v] = v)."""
    while i.size:
        pi, pj = parent[i], parent[j]
        unsettled = np.flatnonzero(pi != pj)
        if unsettled.size == 0:
            break
        i, j, pi, pj = i[unsettled], j[unsettled], pi[unsettled], pj[unsettled]
        parent[np.maximum(pi, pj)] = np.minimum(pi, pj)
        parent = jump_to_roots(parent)
    return parent


def jump_to_roots(parent: np.ndarray) -> np.ndarray:
    """
    Return the root of every node of the forest ``parent`` (roots: parent[v] = v).

    Pointer jumping: parent <- parent[parent] until nothing changes, O(n log depth).
    """
    while True:
        jumped = parent[parent]
        if np.array_equal(jumped, parent):
            return parent
        parent = jumped


def connected_components(n: int, i: np.ndarray, j: np.ndarray) -> np.ndarray:
    """
    Label the connected components of the graph on n nodes with the edges (i[k], j[k]).

    Returns ``label`` of shape (n,): ``label[v]`` is the smallest node of v's component.
    Hook-and-jump union-find: every round hooks, for each unsettled edge, the larger of the
    two roots under the smaller one, then jumps pointers (parent <- parent[parent]) until
    every node points at its root.  Parents only decrease, so the rounds end (in practice
    after a few rounds, each O(n + edges)); the smallest node of a component is its root.
    """
    parent = np.arange(int(n), dtype=np.intp)
    return _hook_and_jump(parent, np.asarray(i, dtype=np.intp).reshape(-1),
                          np.asarray(j, dtype=np.intp).reshape(-1))


def overlap_components(centers: np.ndarray, radii: np.ndarray, margin: float = 0.0,
                       active: Optional[np.ndarray] = None) -> np.ndarray:
    """
    Label the components of the overlap graph (edges: ``iter_overlapping_pairs``).

    ``label[v]`` is the smallest disk index in v's component.  The pairs are joined chunk
    by chunk as they are found, so the memory stays O(M + CHUNK) even when K is huge.
    With ``active``, only the edges that touch an active disk count.
    """
    parent = np.arange(np.asarray(radii).size, dtype=np.intp)
    for i, j in iter_overlapping_pairs(centers, radii, margin, active):
        parent = _hook_and_jump(parent, i, j)
        if not parent.any():
            break  # one component already: the remaining pairs cannot change it
    return parent
