# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The marker obstacles tracked across messages, split into the static and the moving ones.

One job: feed every markers message to one tracker (perception/tracking.py: keys (ns, id),
its rules of birth, confirmation, reset and the physical speed limit) and say, marker by
marker, which obstacle the planner may treat as moving.  The rules:

- the stamp rule: a message's time is the newest header stamp of its markers, or its
  receipt time when no marker sets one (a stamp of 0 is "unset" in ROS); the tracker drops
  an update whose time is not newer than the last (its rule 2: a repeat, a stamp going
  backwards), and then no marker of that message is moving (the split rule), unless the
  message is the previous one again (the same keys, circles and stamp: a re-sent set), which
  changes nothing.
- the split rule: a marker is *moving* when the tracker took its message and reports a
  velocity for its track (rule 6 of the tracker: confirmed, certain, significant; never above
  its physical limit).  Every other marker, a new, unconfirmed, reset (an id that jumped),
  uncertain or resting one, is *static*: an ordinary obstacle at its newest position, as
  without tracking.  So walls never move, and an uncertain track is never treated less
  conservatively than a static obstacle where it was last seen.
- the prediction rule: a moving obstacle is at its newest measured centre plus its velocity
  times the time since its message (as tracker.predict), with the tracker's radius (the
  largest of its recent ones); the rollout then predicts it at constant velocity
  (world/moving.py).  The set is predicted again at most every REPREDICT_S (between two,
  the rollout's set is at most that old).
- the expiry rule: when no message was taken for more than the tracker's max_gap_s, every
  marker is static again (a publisher that died leaves its obstacles where they were last
  seen, not moving on by a guess).

Costs: no Python loop over the markers but the key map, built only when the set of keys
changed (as the tracker's own); nothing at all per tick without a moving obstacle.

The scan's objects are tracked too (ScanTracks, ``tracking.scan``), unkeyed: the tracker
associates the circles of one scan with the tracks of the last (its assignment and gates).
Only *compact* objects are tracked (perception/compact_objects.py: the round and junction
rules): an object whose points fit a circle of at most MAX_TRACKED_RADIUS (a person's legs or
body, a round robot, a post), whose centre is where it is from any view.  Walls, racks, rooms
and boxes, whose circles are re-cut or re-guessed as the robot moves, are never tracked, so
that their circles' drift can never become a velocity.  A scan track is *additive*: the scan's
circles and segments stay in the planning world and in the safety check where the scan saw them
(the newest scan decides), and a moving track adds its predicted motion (the rollout's
predictive check and dynamic repulsion): an obstacle seen moving is avoided where it is and
where it goes, never less conservatively than a static one.  Its prediction starts at its last
hit (the scan's time by the stamp rule); the expiry rule is the tracker's max_gap_s.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Optional, Sequence

import numpy as np
from scipy.spatial import cKDTree

from ..perception.compact_objects import compact_objects
from ..perception.scan_obstacles import ScanObstacles
from ..perception.tracking import Tracker, TrackerConfig
from ..world.beams import beam_hits
from ..world.moving import MovingObstacles

#: s: the moving set is predicted again at most this often: at the tracker's 3 m/s limit an
#: obstacle moves 1.5 cm in it, well inside the predictive check's 0.1 m margin, and a
#: 1 kHz control loop predicts 200 times a second, not 1000.
REPREDICT_S = 0.005
#: m: the standard deviation of a tracked scan object's centre, for its tracker.  The round
#: rule bounds it: a fit passes only with a residual within FIT_TOLERANCE, and the fitted
#: centre of a 0.25 m pillar at 1-3.5 m then varies by at most 0.021 m (range noise 0.01:
#: 0.008, 0.02: 0.016, 0.03: 0.021, 200 scans each; noisier fits are not round).  At 10 Hz
#: the tracker then reports motion from about 0.5 m/s on (SCAN_VELOCITY_CHI2); slower stays
#: static.
SCAN_POSITION_NOISE = 0.02
#: The scan tracks' significance test (the tracker's rule 6): chi-square (2 dof) at 99 %, not
#: the markers' 99.99 %: a scan track is additive (its obstacle stays where the scan saw it),
#: so a false motion only adds a prediction, while a real one missed leaves a person static;
#: at 10 Hz and SCAN_POSITION_NOISE people are then reported moving from about 0.5 m/s (at
#: 99.99 %: 0.73 m/s, so that people slowing down in a crowd were static to the planner).
SCAN_VELOCITY_CHI2 = 9.21
#: m: the mover rule leaves out of the lidar belief the returns within a moving track's
#: radius plus this: the fitted centre's spread (SCAN_POSITION_NOISE, about 3 sigma at 5
#: points) and the range noise, so that no return of the person is written in as a wall.
MOVER_MARGIN = 0.1


class MarkerTracks:
    """The tracker of the marker obstacles and the static/moving split (the module's rules)."""

    def __init__(self, config: Optional[TrackerConfig] = None) -> None:
        """Start with no track and no marker."""
        self.tracker = Tracker(config)
        self.forget()

    def forget(self) -> None:
        """Forget every track (the markers were replaced by something else)."""
        self.tracker = Tracker(self.tracker.config)
        self.centers, self.radii = np.zeros((0, 2)), np.zeros(0)
        self.keys: list = []
        #: Per marker of the newest message: moving (the split rule).
        self.moving_mask = np.zeros(0, dtype=bool)
        self._rows = np.zeros(0, dtype=np.int64)  # tracker rows of the moving markers
        self._time = -math.inf                    # the newest message's time (the stamp rule)
        self._moving = None                       # (centres, velocities, radii) of the rows
        self._predicted = (-math.inf, None)       # (time, MovingObstacles) predicted last

    @property
    def any_moving(self) -> bool:
        """Return whether a marker of the newest message is moving."""
        return bool(self._rows.size)

    def update(self, centers, radii, keys: Sequence, stamp: float, now: float) -> np.ndarray:
        """
        Take one markers message; return the (N,) mask of its moving markers.

        The message's circles, their keys (ns, id) and its newest stamp (s, 0 if unset),
        received at ``now``: the stamp and split rules.
        """
        centers = np.asarray(centers, dtype=float).reshape(-1, 2)
        radii = np.asarray(radii, dtype=float).reshape(-1)
        keys = list(keys)
        time = float(stamp) if stamp else float(now)
        if (stamp and time == self._time and keys == self.keys
                and np.array_equal(centers, self.centers) and np.array_equal(radii, self.radii)):
            return self.moving_mask  # the previous message again: nothing new
        self.centers, self.radii, self.keys = centers, radii, keys
        tracker = self.tracker
        dropped = tracker.dropped_updates
        tracker.update(time, centers, radii, keys)
        self.moving_mask = np.zeros(self.radii.size, dtype=bool)
        self._rows = np.zeros(0, dtype=np.int64)
        self._predicted = (-math.inf, None)
        if tracker.dropped_updates != dropped:
            return self.moving_mask  # the tracker does not describe this message
        self._time = time
        velocities = tracker.velocities
        if not np.any(velocities):
            return self.moving_mask
        track_keys = tracker.keys
        if track_keys == self.keys:  # the usual case: the same set in the same order
            rows = np.arange(self.radii.size)
        else:
            row_of = {key: row for row, key in enumerate(track_keys)}
            rows = np.fromiter((row_of[key] for key in self.keys), dtype=np.int64,
                               count=len(self.keys))
        self.moving_mask = np.any(velocities[rows] != 0.0, axis=1)
        self._rows = rows = rows[self.moving_mask]
        # every keyed track was hit at this message's time: the prediction starts there
        self._moving = (tracker.positions[rows], velocities[rows], tracker.radii[rows])
        return self.moving_mask

    def expire(self, now: float) -> bool:
        """
        Apply the expiry rule at ``now``; return True when it made every marker static.

        Then the caller puts the moving markers back among the static obstacles.
        """
        if not self._rows.size or now - self._time <= self.tracker.config.max_gap_s:
            return False
        self.moving_mask = np.zeros(self.radii.size, dtype=bool)
        self._rows = np.zeros(0, dtype=np.int64)
        return True

    def moving(self, now: float) -> Optional[MovingObstacles]:
        """Return the moving obstacles at ``now`` (the prediction rule), None if there are none."""
        if not self._rows.size:
            return None
        last, predicted = self._predicted
        if predicted is not None and 0.0 <= now - last < REPREDICT_S:
            return predicted
        centers, velocities, radii = self._moving
        predicted = MovingObstacles(centers + max(now - self._time, 0.0) * velocities,
                                    velocities, radii)
        self._predicted = (now, predicted)
        return predicted

    def moving_keys(self) -> list:
        """Return the (ns, id) of the moving markers, in the order of ``moving``."""
        return [key for key, moving in zip(self.keys, self.moving_mask) if moving]

    def drawn(self) -> tuple:
        """Return (track ids, newest centres (M, 2), velocities (M, 2)) of the moving tracks."""
        rows, tracker = self._rows, self.tracker
        return tracker.ids[rows], tracker.positions[rows], tracker.velocities[rows]


class ScanTracks:
    """The scan's compact objects tracked from scan to scan (the module's scan rules)."""

    def __init__(self, config: Optional[TrackerConfig] = None) -> None:
        """Start with no track."""
        self.config = config or TrackerConfig(measurement_sigma=SCAN_POSITION_NOISE,
                                              velocity_chi2=SCAN_VELOCITY_CHI2)
        self.forget()

    def forget(self) -> None:
        """Forget every track (a new goal does not forget them: only a new tracker does)."""
        self.tracker = Tracker(self.config)
        self._ids = np.zeros(0, dtype=np.int64)
        self._moving = (np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0), np.zeros(0))
        self._predicted = (-math.inf, None)

    @property
    def any_moving(self) -> bool:
        """Return whether a track of the newest scans is moving."""
        return bool(self._ids.size)

    def update(self, scan: ScanObstacles, sensor: Sequence[float], time: float) -> None:
        """Take one scan's obstacles, seen from ``sensor`` at ``time`` (s): the round rule."""
        centers, radii = compact_objects(scan, sensor)
        self.tracker.update(time, centers, radii)
        tracks = self.tracker.tracks()
        moving = np.any(tracks.velocities != 0.0, axis=1)
        self._ids = tracks.ids[moving]
        self._moving = (tracks.positions[moving], tracks.velocities[moving],
                        tracks.radii[moving], tracks.stamps[moving])
        self._predicted = (-math.inf, None)

    def without_movers(self, beams, time: float):
        """
        Return the scan's beams (scan_belief.ScanBeams) less the hits on moving tracks.

        The mover rule: a beam whose return lies within a moving track's disc (its radius
        plus MOVER_MARGIN, at its last hit: this scan's, at ``time``) is left out of the lidar
        belief (its range NaN: the beam neither clears nor marks a cell), so that a person
        walking past is not written in as a wall behind it: the belief's field would route
        round where the crowd was and the blocked rule recompute it scan after scan.  The
        person stays in the safety check (the scan's shapes) and in the predictive check
        (its track); its cells from before its track was confirmed are cleared by the
        beams that later see through them.  Without a moving track: ``beams`` itself.
        """
        centers, _, radii, stamps = self._moving
        fresh = np.abs(stamps - time) <= self.config.min_dt
        if not fresh.any():
            return beams
        x, y, yaw = beams.sensor
        ranges = np.asarray(beams.ranges, dtype=float)
        hit = beam_hits(ranges, beams.range_min, beams.range_max)
        index = np.flatnonzero(hit)
        if not index.size:
            return beams
        angles = np.asarray(beams.angles, dtype=float)[index] + yaw
        points = np.column_stack([x + ranges[index] * np.cos(angles),
                                  y + ranges[index] * np.sin(angles)])
        near = cKDTree(points).query_ball_point(centers[fresh], radii[fresh] + MOVER_MARGIN)
        movers = np.unique(np.concatenate([np.asarray(n, dtype=np.int64) for n in near]))
        if not movers.size:
            return beams
        ranges = ranges.copy()
        ranges[index[movers]] = np.nan
        return dataclasses.replace(beams, ranges=ranges)

    def moving(self, now: float) -> Optional[MovingObstacles]:
        """
        Return the moving scan tracks at ``now`` (the prediction rule), None if none.

        A track whose last hit is more than the tracker's max_gap_s old is static again (the
        expiry rule: the scans stopped, or it was not seen).
        """
        if not self._ids.size:
            return None
        last, predicted = self._predicted
        if predicted is not None and 0.0 <= now - last < REPREDICT_S:
            return predicted
        centers, velocities, radii, stamps = self._moving
        since = now - stamps
        fresh = since <= self.config.max_gap_s
        if not fresh.any():
            predicted = None
        else:
            predicted = MovingObstacles(
                centers[fresh] + np.maximum(since[fresh], 0.0)[:, None] * velocities[fresh],
                velocities[fresh], radii[fresh])
        self._predicted = (now, predicted)
        return predicted

    def moving_keys(self, now: float) -> list:
        """Return the keys ('scan', track id) of the moving tracks, in the order of ``moving``."""
        fresh = now - self._moving[3] <= self.config.max_gap_s
        return [('scan', int(i)) for i in self._ids[fresh]]

    def drawn(self) -> tuple:
        """Return (track ids, newest centres (M, 2), velocities (M, 2)) of the moving tracks."""
        return self._ids, self._moving[0], self._moving[1]


class MovingSources:
    """The moving obstacles of every tracked source (markers, scan) as one set, in that order."""

    def __init__(self, markers: Optional[MarkerTracks], scans: Optional[ScanTracks]) -> None:
        """Join the two sources (either None when its tracking is off)."""
        self.markers, self.scans = markers, scans
        self._union = (None, None, None)  # (marker set, scan set, their union) last given

    def moving(self, now: float) -> Optional[MovingObstacles]:
        """
        Return the moving obstacles at ``now``, None if there are none.

        The same object for the same two predicted sets: the rollout takes a new set only
        when one is new (its prediction rule).
        """
        markers = self.markers.moving(now) if self.markers is not None else None
        scans = self.scans.moving(now) if self.scans is not None else None
        if scans is None or markers is None:
            return scans if markers is None else markers
        last_markers, last_scans, union = self._union
        if markers is not last_markers or scans is not last_scans:
            union = MovingObstacles(np.concatenate([markers.centers, scans.centers]),
                                    np.concatenate([markers.velocities, scans.velocities]),
                                    np.concatenate([markers.radii, scans.radii]))
            self._union = (markers, scans, union)
        return union

    def keys(self, now: float) -> list:
        """Return the keys of the moving obstacles ((ns, id); ('scan', track)), as moving."""
        keys = self.markers.moving_keys() if self.markers is not None \
            and self.markers.any_moving else []
        if self.scans is not None and self.scans.any_moving:
            keys += self.scans.moving_keys(now)
        return keys

    def drawn(self) -> Optional[tuple]:
        """Return (ids, centres, velocities) of every moving track, for RViz, or None."""
        drawn = [tracks.drawn() for tracks in (self.markers, self.scans)
                 if tracks is not None and tracks.any_moving]
        if not drawn:
            return None
        return tuple(np.concatenate(parts) for parts in zip(*drawn))
