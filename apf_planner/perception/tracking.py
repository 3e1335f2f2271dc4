# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Disc obstacles tracked over time: a velocity for each, reported only when it is trustworthy.

``Tracker.update(stamp, centers, radii, keys=None)`` takes the circles of one message: keyed
(MarkerArray cylinders, key ``(ns, id)``) or unkeyed (the circles of one lidar scan).  One
tracker per source: a keyed update touches only keyed tracks, an unkeyed one only unkeyed
tracks.  Times in s, lengths in m, speeds in m/s; all tracks are updated at once (numpy).

**Model.**  Each track is a constant-velocity Kalman filter (``kalman``: the model, the
predict and update of all tracks at once), state ``(x, y, vx, vy)``, measurement the centre.
The radius is the largest measured in the last RADIUS_WINDOW updates of its kind (a
wobbling cluster is covered by its widest recent circle; a missed update leaves an older
radius in its slot, which can only make it larger).

**Association.**  Keyed: by key.  Unkeyed: each track is predicted to the scan's stamp; a
detection is admissible for a track when its squared Mahalanobis distance
``|z - x_pred|^2 / (p00_pred + sigma^2)`` is at most ``gate_chi2`` and it passes rule 3;
``scipy.optimize.linear_sum_assignment`` then picks the pairs of least total distance
(inadmissible pairs cost more than any admissible set, and are discarded), first for the
confirmed tracks, then for the others with the detections left: a newborn's wide covariance
makes every detection look close, and it must not steal a confirmed track's (a wall's noisy
detection that once missed its gate would pass to the newborn, its jump read as motion).
An unmatched detection starts a track; an unkeyed track without a hit for more than
``max_gap_s`` is deleted.  A track is *confirmed* while it has at least ``confirm_hits``
hits in its last ``confirm_window`` updates of its kind.

**Safety rules.**

1. *A full set replaces the set.*  A keyed message is a complete MarkerArray (as the
   navigator treats it): a keyed track whose key is absent is deleted.
2. *Time only goes forward.*  An update whose stamp is not at least ``min_dt`` newer than the
   last update of its kind (a repeat, a jittered repeat, a stamp going backwards) is dropped
   whole (counted in ``dropped_updates``); so every dt is >= min_dt > 0, never 0 or negative.
   A keyed track last updated more than ``max_gap_s`` ago is reset.
3. *No teleports.*  A detection farther than ``max_speed * dt + jump_margin`` from its track's
   newest measured centre (a reused id, a teleport) is another obstacle: a keyed track is
   reset there (new id, velocity 0, unconfirmed); for an unkeyed track it is not admissible,
   so it starts a track of its own.
4. *Splits and merges are new obstacles.*  A matched detection whose radius differs from the
   track's newest one by more than ``radius_jump_abs + radius_jump_rel * max(r_old, r_new)``
   resets the track: the centre of a cluster that split or merged jumps, and that jump is not
   motion.  (A split's other piece, unmatched, is born; a merge's other track misses.)
5. *Physical speed limit.*  After every Kalman update the velocity is projected onto the
   disc ``|v| <= max_speed`` (MAX_OBSTACLE_SPEED by default), so no output exceeds it.
6. *Only significant, certain motion is reported.*  ``velocities`` is the filtered velocity
   where the track is confirmed, its velocity std ``sqrt(p11) <= max_velocity_std`` and the
   velocity is significant, ``|v|^2 / p11 >= velocity_chi2``; else exactly 0.  Noise on a
   static obstacle (a wall) thus reports 0, and ``predict`` places every such (uncertain or
   static) track at its newest measured centre: today's behaviour, no motion guessed; so
   too a track whose last hit is more than ``max_gap_s`` before the time predicted from.

``predict(horizon_s)`` returns ``newest centre + velocity * (t - last hit stamp)``, ``t`` the
newest stamp (or ``now``) plus the horizon; the source's staleness is the caller's (the
navigator's obstacle_timeout).  Limits: rule 6 hides slow motion (defaults, 25 Hz: below
about 0.8 m/s; 0.6 m/s with sigma 0.01 m) and reports from the 4th update on; a wall's scan
circles, re-cut as the robot moves, may drift coherently faster than that; Gaussian noise
leaves the gate about 3 times in 10^4, each time leaving a static phantom track beside the
obstacle until ``max_gap_s``.  Cost: no Python loop over tracks (keyed: a dict of the keys
only when the set changed; unkeyed: linear_sum_assignment twice); 50 tracks: about 0.14 ms
per keyed update, 0.5 ms per scan (benchmarks/tracking_bench.py).

One module though just over 400 lines: one idea, a track's life (the filter is kalman.py).
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Hashable, Optional, Sequence, Union

import numpy as np

from . import kalman
from .kalman import (ACCEL_PSD, MAX_OBSTACLE_SPEED, MEASUREMENT_SIGMA, P11, STATE_ROWS, VX, VY,
                     X, Y)

#: Chi-square (2 dof) at 99.9 %: a true detection falls outside its gate once in 1000.
GATE_CHI2 = 13.8
#: Chi-square (2 dof) at 99.99 %; a static obstacle's velocity error is smaller than its
#: covariance (it never accelerates), so its false alarms are rarer still (rule 6).
VELOCITY_CHI2 = 18.4
#: m/s: beyond it a velocity guess errs by more than 0.5 m per second of horizon (rule 6).
MAX_VELOCITY_STD = 0.5
#: m: noise plus the shift of a re-cut cluster's centre, allowed beyond max_speed * dt.
JUMP_MARGIN = 0.25
#: m and fraction: radius changes beyond these are a split or merge (rule 4).
RADIUS_JUMP_ABS, RADIUS_JUMP_REL = 0.05, 0.25
#: Hits within the last updates that confirm a track (3 of 5: one dropout tolerated).
CONFIRM_HITS, CONFIRM_WINDOW = 3, 5
#: s: the longest gap over which two detections are taken for the same obstacle.
MAX_GAP_S = 1.0
#: s: stamps closer than this are a repeat (no obstacle source publishes above 1 kHz).
MIN_DT = 1e-3
#: Measured radii over which the reported radius is the maximum.
RADIUS_WINDOW = 5
#: m: coordinates beyond this are corrupt data, not obstacles (and would overflow squares).
MAX_COORDINATE = 1e9

# Rows of the float block (one column per track): the filter's (``kalman``), newest measured
# centre and radius, stamps of the last hit and of the birth, the radii of the recent updates
# (a ring of RADIUS_WINDOW rows, one written per update of the track's kind).
MX, MY, RN, STAMP, BIRTH, R0 = range(STATE_ROWS, STATE_ROWS + 6)
_ROWS = R0 + RADIUS_WINDOW


@dataclass(frozen=True)
class TrackerConfig:
    """The tracker's parameters (SI units; see the module docstring for each rule)."""

    max_speed: float = MAX_OBSTACLE_SPEED
    accel_psd: float = ACCEL_PSD
    measurement_sigma: float = MEASUREMENT_SIGMA
    gate_chi2: float = GATE_CHI2
    velocity_chi2: float = VELOCITY_CHI2
    max_velocity_std: float = MAX_VELOCITY_STD
    jump_margin: float = JUMP_MARGIN
    radius_jump_abs: float = RADIUS_JUMP_ABS
    radius_jump_rel: float = RADIUS_JUMP_REL
    confirm_hits: int = CONFIRM_HITS
    confirm_window: int = CONFIRM_WINDOW
    max_gap_s: float = MAX_GAP_S
    min_dt: float = MIN_DT

    def __post_init__(self) -> None:
        """Refuse parameters that break a rule's premise."""
        for name in ('max_speed', 'accel_psd', 'measurement_sigma', 'gate_chi2', 'min_dt',
                     'velocity_chi2', 'max_velocity_std', 'max_gap_s'):
            if not (math.isfinite(getattr(self, name)) and getattr(self, name) > 0.0):
                raise ValueError(f'{name} must be positive and finite')
        if not min(self.jump_margin, self.radius_jump_abs, self.radius_jump_rel) >= 0.0:
            raise ValueError('jump_margin, radius_jump_abs and radius_jump_rel must be >= 0')
        if not 1 <= self.confirm_hits <= self.confirm_window <= 16:
            raise ValueError('need 1 <= confirm_hits <= confirm_window <= 16')


@dataclass(frozen=True)
class Tracks:
    """A snapshot of every track (copies; row i of each array is track ``ids[i]``)."""

    ids: np.ndarray                 #: (T,) unique int ids; a reset gives a new one
    keys: list                      #: (T,) the key of each track, None if unkeyed
    positions: np.ndarray           #: (T, 2) newest measured centres
    filtered_positions: np.ndarray  #: (T, 2) Kalman centres at the last hit
    velocities: np.ndarray          #: (T, 2) reported velocities (rule 6)
    velocity_estimates: np.ndarray  #: (T, 2) filtered velocities (rule 5 applied)
    covariances: np.ndarray         #: (T, 4, 4) of (x, y, vx, vy) at the last hit
    radii: np.ndarray               #: (T,) largest radius of the recent updates
    confirmed: np.ndarray           #: (T,) bool
    hits: np.ndarray                #: (T,) hits since birth
    misses: np.ndarray              #: (T,) consecutive updates without a hit
    ages: np.ndarray                #: (T,) s from birth to the last hit
    stamps: np.ndarray              #: (T,) stamp of the last hit


class Tracker:
    """Multi-target tracker of disc obstacles (module docstring: model and rules)."""

    def __init__(self, config: Optional[TrackerConfig] = None) -> None:
        """Start with no track."""
        self.config = config or TrackerConfig()
        self._r2 = self.config.measurement_sigma ** 2
        self._mask = (1 << self.config.confirm_window) - 1
        # confirmed, by the hit bits of the last confirm_window updates (a lookup table)
        self._confirming = np.bitwise_count(np.arange(self._mask + 1)) >= self.config.confirm_hits
        self._f = np.zeros((_ROWS, 0))                  # float block, rows X ... R0 + W - 1
        self._ids = np.zeros(0, dtype=np.int64)
        self._hits = np.zeros(0, dtype=np.int64)
        self._misses = np.zeros(0, dtype=np.int64)
        self._history = np.zeros(0, dtype=np.uint16)    # hit bits of the recent updates
        self._keyed = np.zeros(0, dtype=bool)
        self._keys: list = []
        self._next_id = 0
        self._newest = {True: -math.inf, False: -math.inf}
        self._ring = {True: 0, False: 0}                # updates of each kind so far
        self.dropped_updates = 0
        self._index_keys()
        self._refresh()

    # --- public API --------------------------------------------------------------------

    def update(self, stamp: float, centers: np.ndarray, radii: np.ndarray,
               keys: Optional[Sequence[Hashable]] = None) -> None:
        """
        Take the circles of one message: centres (N, 2), radii (N,), keys (N,) or None.

        Detections with a non-finite or huge centre or radius, or a negative radius, are
        ignored (for keys: as if absent).  Raises ValueError only for mismatched lengths.
        """
        centers = np.asarray(centers, dtype=float).reshape(-1, 2)
        radii = np.asarray(radii, dtype=float).reshape(-1)
        count = centers.shape[0]
        if radii.shape[0] != count or (keys is not None and len(keys) != count):
            raise ValueError('centers, radii and keys must have the same length')
        stamp = float(stamp)
        keyed = keys is not None
        if not (math.isfinite(stamp) and stamp >= self._newest[keyed] + self.config.min_dt):
            self.dropped_updates += 1  # rule 2
            return
        previous, self._newest[keyed] = self._newest[keyed], stamp
        self._ring[keyed] += 1
        valid = None  # all detections are valid: the usual case, checked on the whole arrays
        if count and not (np.abs(centers).max() <= MAX_COORDINATE and radii.min() >= 0.0
                          and radii.max() <= MAX_COORDINATE):  # NaN compares False
            valid = ((np.abs(centers).max(axis=1) <= MAX_COORDINATE) & (radii >= 0.0)
                     & (radii <= MAX_COORDINATE))
        if keyed:
            self._update_keyed(stamp, stamp - previous, centers, radii, list(keys), valid)
        elif valid is None:
            self._update_unkeyed(stamp, centers, radii)
        else:
            self._update_unkeyed(stamp, centers[valid], radii[valid])
        self._refresh()

    @property
    def positions(self) -> np.ndarray:
        """Return (T, 2) newest measured centres."""
        return self._f[MX:MY + 1].T.copy()

    @property
    def velocities(self) -> np.ndarray:
        """Return (T, 2) reported velocities: rule 6, exactly 0 unless trustworthy."""
        return self._velocities.T.copy()

    @property
    def radii(self) -> np.ndarray:
        """Return (T,) radii: the largest of the recent measured ones."""
        return self._f[R0:].max(axis=0)

    @property
    def confirmed(self) -> np.ndarray:
        """Return (T,) bool: confirm_hits hits in the last confirm_window updates."""
        return self._confirmed.copy()

    @property
    def ids(self) -> np.ndarray:
        """Return (T,) unique track ids; a reset gives a new one."""
        return self._ids.copy()

    @property
    def keys(self) -> list:
        """Return (T,) the key of each track (None if unkeyed), row by row."""
        return list(self._keys)

    def __len__(self) -> int:
        """Return the number of tracks."""
        return int(self._ids.size)

    def predict(self, horizon_s: float, now: Optional[float] = None) -> np.ndarray:
        """
        Return the centres (T, 2) at ``(now or the newest stamp) + horizon_s``.

        Each track moves from its newest measured centre at its reported velocity for the
        time since its last hit; an uncertain or static track stays where it was last seen,
        and so does one last hit more than max_gap_s before ``now`` (rule 6).
        """
        horizon_s = float(horizon_s)
        if not (math.isfinite(horizon_s) and horizon_s >= 0.0):
            raise ValueError(f'horizon_s must be finite and >= 0, not {horizon_s}')
        if now is None:
            now = max(self._newest.values())
        since = float(now) - self._f[STAMP]
        tau = np.where(since <= self.config.max_gap_s, np.maximum(since + horizon_s, 0.0), 0.0)
        return (self._f[MX:MY + 1] + self._velocities * tau).T

    def tracks(self) -> Tracks:
        """Return a snapshot of every track."""
        f = self._f
        return Tracks(self.ids, list(self._keys), self.positions, f[X:Y + 1].T.copy(),
                      self.velocities, f[VX:VY + 1].T.copy(), kalman.covariances(f),
                      self.radii, self.confirmed, self._hits.copy(), self._misses.copy(),
                      f[STAMP] - f[BIRTH], f[STAMP].copy())

    # --- the two kinds of update ------------------------------------------------------

    def _update_keyed(self, stamp: float, dt: float, centers: np.ndarray, radii: np.ndarray,
                      keys: list, valid: Optional[np.ndarray]) -> None:
        """
        Associate by key, filter or reset (rules 2-4), birth, delete the absent (rule 1).

        Every keyed track was hit, reset or born by the previous keyed update (the others
        were deleted), so ``dt`` since it is the same for all: one float.  ``valid`` None:
        every detection is.
        """
        if valid is None and keys == self._keyed_list:  # the same set as before: no dicts
            if keys:
                self._hit(self._keyed_rows, stamp, dt, centers, radii, keyed=True)
            return
        last = {key: i for i, key in enumerate(keys) if valid is None or valid[i]}  # last wins
        det = np.fromiter(last.values(), dtype=np.int64, count=len(last))
        rows = np.fromiter((self._row_of.get(key, -1) for key in last), dtype=np.int64,
                           count=len(last))
        known = rows >= 0
        present = np.zeros(len(self), dtype=bool)
        present[rows[known]] = True
        if known.any():
            self._hit(rows[known], stamp, dt, centers[det[known]], radii[det[known]], True)
        gone = self._keyed & ~present
        if gone.any():
            self._keep(~gone)  # rule 1
        born = det[~known]
        if born.size:
            self._append(stamp, centers[born], radii[born], [keys[i] for i in born])

    def _update_unkeyed(self, stamp: float, centers: np.ndarray, radii: np.ndarray) -> None:
        """Gate, assign optimally, filter or reset (rules 3, 4), birth, delete the stale."""
        stale = ~self._keyed & (stamp - self._f[STAMP] > self.config.max_gap_s)
        if stale.any():
            self._keep(~stale)
        tracked = np.flatnonzero(~self._keyed)
        t = d = np.zeros(0, dtype=np.int64)
        if tracked.size and radii.size:
            t, d = self._assign(tracked, stamp, centers)
        hit = np.zeros(tracked.size, dtype=bool)
        hit[t] = True
        self._history[tracked[~hit]] = (self._history[tracked[~hit]] << 1) & self._mask
        self._misses[tracked[~hit]] += 1
        if t.size:
            rows = tracked[t]
            self._hit(rows, stamp, stamp - self._f[STAMP, rows], centers[d], radii[d], False)
        born = np.ones(radii.size, dtype=bool)
        born[d] = False
        if born.any():
            self._append(stamp, centers[born], radii[born], [None] * int(born.sum()))

    def _assign(self, tracked: np.ndarray, stamp: float, centers: np.ndarray) -> tuple:
        """Return (track, detection) index pairs: gated (rule 3), least total distance."""
        f = self._f[:, tracked]
        dt = stamp - f[STAMP]
        d2 = kalman.mahalanobis2(f, dt, centers, self.config.accel_psd, self._r2)
        jx = centers[:, 0] - f[MX][:, None]
        jy = centers[:, 1] - f[MY][:, None]
        reach = self.config.max_speed * dt + self.config.jump_margin
        ok = (d2 <= self.config.gate_chi2) & (jx * jx + jy * jy <= (reach * reach)[:, None])
        confirmed = self._confirming.take(self._history[tracked])
        t1, d1 = self._solve(d2, ok, np.flatnonzero(confirmed), np.arange(centers.shape[0]))
        left = np.ones(centers.shape[0], dtype=bool)
        left[d1] = False
        t2, d2_ = self._solve(d2, ok, np.flatnonzero(~confirmed), np.flatnonzero(left))
        return np.concatenate([t1, t2]), np.concatenate([d1, d2_])

    def _solve(self, d2: np.ndarray, ok: np.ndarray, rows: np.ndarray, cols: np.ndarray
               ) -> tuple:
        """Return the admissible pairs of least total d2 among ``rows`` x ``cols``."""
        if rows.size == 0 or cols.size == 0:
            return rows[:0], cols[:0]
        # imported here: a keyed tracker (the node's markers) never loads scipy (~40 MB RSS)
        from scipy.optimize import linear_sum_assignment
        ok = ok[rows][:, cols]
        big = self.config.gate_chi2 * (min(ok.shape) + 1.0)  # more than any admissible set
        t, d = linear_sum_assignment(np.where(ok, d2[rows][:, cols], big))
        keep = ok[t, d]
        return rows[t[keep]], cols[d[keep]]

    # --- a hit: Kalman step, or reset (rules 2-5), all columns at once ------------------

    def _hit(self, rows: Union[slice, np.ndarray], stamp: float, dt: Union[float, np.ndarray],
             centers: np.ndarray, radii: np.ndarray, keyed: bool) -> None:
        """Filter the tracks ``rows`` with their detections, or reset them (rules 2-4)."""
        f = self._f[:, rows]
        z = centers.T
        jump = z - f[MX:MY + 1]
        reach = self.config.max_speed * dt + self.config.jump_margin
        limit = self.config.radius_jump_abs + self.config.radius_jump_rel * np.maximum(
            radii, f[RN])
        reset = (np.hypot(jump[0], jump[1]) > reach) | (np.abs(radii - f[RN]) > limit)
        if keyed:
            reset |= dt > self.config.max_gap_s  # rule 2
        kalman.step(f, dt, z, self.config.accel_psd, self._r2, self.config.max_speed)
        f[MX:MY + 1], f[RN], f[STAMP] = z, radii, stamp
        f[R0 + self._ring[keyed] % RADIUS_WINDOW] = radii
        if not isinstance(rows, slice):  # a slice gave a view: written already
            self._f[:, rows] = f
        self._hits[rows] += 1
        self._misses[rows] = 0
        self._history[rows] = ((self._history[rows] << 1) | 1) & self._mask
        if np.count_nonzero(reset):
            where = np.arange(len(self))[rows][reset]
            self._f[:, where] = self._fresh(stamp, centers[reset], radii[reset])
            self._ids[where] = self._new_ids(where.size)
            self._hits[where], self._history[where] = 1, 1

    def _refresh(self) -> None:
        """Recompute confirmation and the reported velocities (rule 6)."""
        self._confirmed = self._confirming.take(self._history)
        p11 = self._f[P11]
        certain = (self._confirmed & (p11 <= self.config.max_velocity_std ** 2)
                   & (np.hypot(self._f[VX], self._f[VY]) ** 2 >= self.config.velocity_chi2 * p11))
        self._velocities = np.where(certain, self._f[VX:VY + 1], 0.0)

    # --- columns: birth, deletion -------------------------------------------------------

    def _fresh(self, stamp: float, centers: np.ndarray, radii: np.ndarray) -> np.ndarray:
        """Return the float columns of new tracks at the centres: velocity 0 (unknown)."""
        f = np.zeros((_ROWS, radii.size))
        kalman.start(f, centers, self._r2, self.config.max_speed)
        f[MX:MY + 1] = centers.T
        f[STAMP] = f[BIRTH] = stamp
        f[RN] = f[R0:] = radii
        return f

    def _new_ids(self, count: int) -> np.ndarray:
        """Return ``count`` unused ids."""
        self._next_id += count
        return np.arange(self._next_id - count, self._next_id, dtype=np.int64)

    def _append(self, stamp: float, centers: np.ndarray, radii: np.ndarray, keys: list) -> None:
        """Add new tracks (one hit each) at the centres."""
        n = len(keys)
        self._f = np.concatenate([self._f, self._fresh(stamp, centers, radii)], axis=1)
        for name, new in (('_ids', self._new_ids(n)), ('_hits', np.ones(n, np.int64)),
                          ('_misses', np.zeros(n, np.int64)), ('_history', np.ones(n, np.uint16)),
                          ('_keyed', np.array([key is not None for key in keys], dtype=bool))):
            setattr(self, name, np.concatenate([getattr(self, name), new]))
        self._keys = self._keys + keys
        self._index_keys()

    def _keep(self, keep: np.ndarray) -> None:
        """Delete the tracks where ``keep`` is False."""
        self._f = self._f[:, keep]
        for name in ('_ids', '_hits', '_misses', '_history', '_keyed'):
            setattr(self, name, getattr(self, name)[keep])
        self._keys = [key for key, kept in zip(self._keys, keep) if kept]
        self._index_keys()

    def _index_keys(self) -> None:
        """Rebuild the key -> row map and the keyed rows in order (slice if all rows)."""
        self._row_of = {key: row for row, key in enumerate(self._keys) if key is not None}
        self._keyed_list = [key for key in self._keys if key is not None]
        rows = np.flatnonzero(self._keyed)
        self._keyed_rows = slice(None) if rows.size == len(self) else rows
