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
"""

from __future__ import annotations

import math
from typing import Optional, Sequence

import numpy as np

from ..perception.tracking import Tracker, TrackerConfig
from ..world.moving import MovingObstacles

#: s: the moving set is predicted again at most this often: at the tracker's 3 m/s limit an
#: obstacle moves 1.5 cm in it, well inside the predictive check's 0.1 m margin, and a
#: 1 kHz control loop predicts 200 times a second, not 1000.
REPREDICT_S = 0.005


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
